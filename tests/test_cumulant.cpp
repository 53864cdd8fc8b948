#include "nexting/gvf/cumulant.hpp"

#include <catch2/catch.hpp>

using namespace nexting;

TEST_CASE("cumulants read a sensor, a feature component or any function", "[cumulant]") {
  Eigen::VectorXd sensors(4);
  sensors << 1.0, 2.0, 3.0, 4.0;
  const sparse_features phi(8, {1, 6});
  const observation next{sensors, phi};

  CHECK(sensor_cumulant{2}(next) == 3.0);
  CHECK(feature_cumulant{6}(next) == 1.0);
  CHECK(feature_cumulant{5}(next) == 0.0);
  // The paper's power cumulant: Σ voltage_i × current_i, here sensors (0, 1) and (2, 3).
  const auto power = make_cumulant([](const observation& o) { return o.sensor(0) * o.sensor(1) + o.sensor(2) * o.sensor(3); });
  CHECK(power(next) == 14.0);

  STATIC_REQUIRE(is_cumulant_v<sensor_cumulant>);
  STATIC_REQUIRE(is_cumulant_v<decltype(power)>);
  STATIC_REQUIRE_FALSE(is_cumulant_v<int>);
}

TEST_CASE("cumulants check their index against the observation's shape", "[cumulant][errors]") {
  CHECK_NOTHROW(detail::validate_if_possible(sensor_cumulant{3}, 4, 8));
  CHECK_THROWS_WITH(detail::validate_if_possible(sensor_cumulant{4}, 4, 8),
                    Catch::Contains("sensor 4 is out of range for 4 sensors"));
  CHECK_THROWS_WITH(detail::validate_if_possible(feature_cumulant{8}, 4, 8),
                    Catch::Contains("feature 8 is out of range for 8 features"));
  // A function cumulant has no validate(): the hook costs nothing and accepts it.
  CHECK_NOTHROW(detail::validate_if_possible(make_cumulant([](const observation&) { return 0.0; }), 4, 8));
}
