#pragma once
// The 53 Critterbot sensor readings of the nexting paper, in the order the adapter, the log reader and
// the pen simulator all use, with each sensor's raw limits and its column in RLPark's .crtrlog logs.
//
// Raw limits come from the widths in the robot's serial-link driver (shared/data/critterbot/README.md):
// IRDistance 8-bit; Light and IRLight 10-bit; Thermal 16-bit; RotationVel 10-bit signed; Mag 10-bit;
// Accel 12-bit signed; MotorSpeed a signed byte; MotorCommand (the motor voltage) and the last action
// are commands that RLPark clamps to ±25; MotorCurrent and MotorTemperature unsigned bytes. The
// overheating flag is bit 0x1 of MonitorState.

#include <array>
#include <cstddef>
#include <string_view>

#include "nexting/core/check.hpp"

namespace nexting::critterbot {

inline constexpr std::size_t sensor_count = 53;

struct sensor_info {
  std::string_view name;        ///< the paper's name
  std::string_view log_column;  ///< the .crtrlog column it is read from
  double lo, hi;                ///< raw limits, mapped to [0, 1]
};

/// First index of each group of sensors in the observation vector.
namespace index {
inline constexpr std::size_t ir_distance = 0;          // 10: IRDistance0-9
inline constexpr std::size_t light = 10;               // 4: Light0-3
inline constexpr std::size_t ir_light = 14;            // 8: IRLight0-7
inline constexpr std::size_t thermal = 22;             // 8: Thermal0-7
inline constexpr std::size_t rotational_velocity = 30;  // 1
inline constexpr std::size_t mag = 31;                 // 3: X, Y, Z
inline constexpr std::size_t accel = 34;               // 3: X, Y, Z
inline constexpr std::size_t motor_speed = 37;         // 3
inline constexpr std::size_t motor_voltage = 40;       // 3 (MotorCommand)
inline constexpr std::size_t motor_current = 43;       // 3
inline constexpr std::size_t motor_temperature = 46;   // 3
inline constexpr std::size_t overheating_flag = 49;    // 1
inline constexpr std::size_t last_action = 50;         // 3: a[0..2]
}  // namespace index

inline const std::array<sensor_info, sensor_count>& sensors() {
  static const std::array<sensor_info, sensor_count> table = {{
      {"IRDistance0", "IRDistance0", 0, 255},   {"IRDistance1", "IRDistance1", 0, 255},
      {"IRDistance2", "IRDistance2", 0, 255},   {"IRDistance3", "IRDistance3", 0, 255},
      {"IRDistance4", "IRDistance4", 0, 255},   {"IRDistance5", "IRDistance5", 0, 255},
      {"IRDistance6", "IRDistance6", 0, 255},   {"IRDistance7", "IRDistance7", 0, 255},
      {"IRDistance8", "IRDistance8", 0, 255},   {"IRDistance9", "IRDistance9", 0, 255},
      {"Light0", "Light0", 0, 1023},            {"Light1", "Light1", 0, 1023},
      {"Light2", "Light2", 0, 1023},            {"Light3", "Light3", 0, 1023},
      {"IRLight0", "IRLight0", 0, 1023},        {"IRLight1", "IRLight1", 0, 1023},
      {"IRLight2", "IRLight2", 0, 1023},        {"IRLight3", "IRLight3", 0, 1023},
      {"IRLight4", "IRLight4", 0, 1023},        {"IRLight5", "IRLight5", 0, 1023},
      {"IRLight6", "IRLight6", 0, 1023},        {"IRLight7", "IRLight7", 0, 1023},
      {"Thermal0", "Thermal0", 0, 65535},       {"Thermal1", "Thermal1", 0, 65535},
      {"Thermal2", "Thermal2", 0, 65535},       {"Thermal3", "Thermal3", 0, 65535},
      {"Thermal4", "Thermal4", 0, 65535},       {"Thermal5", "Thermal5", 0, 65535},
      {"Thermal6", "Thermal6", 0, 65535},       {"Thermal7", "Thermal7", 0, 65535},
      {"RotationalVelocity", "RotationVel", -512, 511},
      {"MagX", "MagX", 0, 1023},                {"MagY", "MagY", 0, 1023},
      {"MagZ", "MagZ", 0, 1023},                {"AccelX", "AccelX", -2048, 2047},
      {"AccelY", "AccelY", -2048, 2047},        {"AccelZ", "AccelZ", -2048, 2047},
      {"MotorSpeed0", "MotorSpeed0", -128, 127}, {"MotorSpeed1", "MotorSpeed1", -128, 127},
      {"MotorSpeed2", "MotorSpeed2", -128, 127}, {"MotorVoltage0", "MotorCommand0", -25, 25},
      {"MotorVoltage1", "MotorCommand1", -25, 25}, {"MotorVoltage2", "MotorCommand2", -25, 25},
      {"MotorCurrent0", "MotorCurrent0", 0, 255}, {"MotorCurrent1", "MotorCurrent1", 0, 255},
      {"MotorCurrent2", "MotorCurrent2", 0, 255}, {"MotorTemperature0", "MotorTemperature0", 0, 255},
      {"MotorTemperature1", "MotorTemperature1", 0, 255}, {"MotorTemperature2", "MotorTemperature2", 0, 255},
      {"OverheatingFlag", "MonitorState", 0, 1},  {"LastAction0", "a[0]", -25, 25},
      {"LastAction1", "a[1]", -25, 25},         {"LastAction2", "a[2]", -25, 25},
  }};
  return table;
}

/// The index of the sensor with this paper name; throws if there is none.
inline std::size_t sensor_index(std::string_view name) {
  for (std::size_t i = 0; i < sensor_count; ++i)
    if (sensors()[i].name == name) return i;
  detail::fail("critterbot: there is no sensor named '", name, "'");
}

}  // namespace nexting::critterbot
