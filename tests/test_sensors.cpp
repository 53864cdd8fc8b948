#include "nexting/critterbot/sensors.hpp"

#include <catch2/catch.hpp>

namespace cb = nexting::critterbot;

TEST_CASE("sensor names and log columns", "[sensors]") {
  CHECK(cb::sensors().size() == 53);
  CHECK(cb::sensor_index("Light0") == cb::index::light);
  CHECK(cb::sensor_index("OverheatingFlag") == cb::index::overheating_flag);
  CHECK(cb::sensors()[cb::index::motor_voltage].log_column == "MotorCommand0");
  CHECK(cb::sensors()[cb::index::last_action + 2].log_column == "a[2]");
  CHECK_THROWS_WITH(cb::sensor_index("Sonar"), Catch::Contains("no sensor named 'Sonar'"));
}

TEST_CASE("every sensor has raw limits lo < hi and the groups tile the 53 indices", "[sensors]") {
  for (const auto& info : cb::sensors()) CHECK(info.lo < info.hi);
  CHECK(cb::index::last_action + 3 == cb::sensor_count);
  CHECK(cb::sensors()[cb::index::thermal + 7].name == "Thermal7");
  CHECK(cb::sensors()[cb::index::motor_temperature + 2].name == "MotorTemperature2");
}
