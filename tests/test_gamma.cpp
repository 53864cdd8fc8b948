#include "nexting/gvf/gamma.hpp"

#include <catch2/catch.hpp>
#include <cmath>

using namespace nexting;

TEST_CASE("gamma is a constant or a named function of the next observation", "[gamma]") {
  Eigen::VectorXd sensors(1);
  const sparse_features phi(4);
  sensors << 1.0;  // saturated light
  const auto light_gamma = make_state_gamma("light", [](const observation& o) { return o.sensor(0) >= 1.0 ? 0.1 : 0.95; });
  CHECK(light_gamma(observation{sensors, phi}) == 0.1);
  sensors << 0.3;
  CHECK(light_gamma(observation{sensors, phi}) == 0.95);
  CHECK(constant_gamma{0.8}(observation{sensors, phi}) == 0.8);

  STATIC_REQUIRE(is_constant_gamma_v<constant_gamma>);
  STATIC_REQUIRE(is_state_gamma_v<decltype(light_gamma)>);
  STATIC_REQUIRE_FALSE(is_state_gamma_v<constant_gamma>);
}

TEST_CASE("gamma parameters are validated", "[gamma][errors]") {
  CHECK_NOTHROW(constant_gamma{0.0}.validate());
  CHECK_NOTHROW(constant_gamma{1.0}.validate());
  CHECK_THROWS_WITH(constant_gamma{1.5}.validate(), Catch::Contains("constant_gamma must be a finite number in [0, 1], got 1.5"));
  CHECK_THROWS_WITH(constant_gamma{std::nan("")}.validate(), Catch::Contains("constant_gamma"));
  CHECK_THROWS_WITH(make_state_gamma("", [](const observation&) { return 0.5; }).validate(), Catch::Contains("needs a name"));
}
