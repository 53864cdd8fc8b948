#include "nexting/gvf/observation.hpp"

#include <catch2/catch.hpp>

TEST_CASE("an observation exposes sensors and feature components", "[observation]") {
  Eigen::VectorXd sensors(3);
  sensors << 0.5, -2.0, 7.0;
  const nexting::sparse_features phi(10, {2, 9});
  const nexting::observation next{sensors, phi};
  CHECK(next.sensor(1) == -2.0);
  CHECK(next.sensor(2) == 7.0);
  CHECK(next.feature(2) == 1.0);
  CHECK(next.feature(3) == 0.0);
  CHECK(next.feature(9) == 1.0);
  CHECK(next.feature(10) == 0.0);  // beyond n: not active
}
