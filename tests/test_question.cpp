#include "nexting/gvf/question.hpp"

#include <catch2/catch.hpp>

using namespace nexting;

TEST_CASE("a GVF question holds a cumulant, a gamma and a lambda", "[question]") {
  const auto q = make_gvf(sensor_cumulant{3}, constant_gamma{0.9875}, 0.9);
  STATIC_REQUIRE(std::is_same_v<decltype(q), const gvf<sensor_cumulant, constant_gamma>>);
  CHECK(q.cumulant.sensor == 3);
  CHECK(q.gamma.value == 0.9875);
  CHECK(q.lambda == 0.9);
  CHECK_NOTHROW(q.validate());
}

TEST_CASE("a GVF question rejects gamma or lambda outside [0, 1]", "[question][errors]") {
  CHECK_THROWS_WITH((gvf<sensor_cumulant>{{0}, {0.9}, 1.2}.validate()), Catch::Contains("gvf: lambda must be a finite number in [0, 1], got 1.2"));
  CHECK_THROWS_WITH((gvf<sensor_cumulant>{{0}, {-0.1}, 0.9}.validate()), Catch::Contains("constant_gamma"));
}
