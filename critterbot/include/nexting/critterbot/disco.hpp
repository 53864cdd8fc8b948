#pragma once
// The Critterbot's Disco protocol, as RLPark's client reads and writes it (docs/live.md has the layout
// with hex dumps): frames on a TCP stream, each an int32 name length, the ASCII name (no terminator), an
// int32 payload size and the payload, all little-endian (RLPark's CritterbotConnection asks for that
// byte order). The robot streams a "CritterStateDrop" (the observation) without a handshake; the client
// sends a "CritterControlDrop" (the action) whenever it likes.
//
// The observation's payload is 372 bytes: DataSource, an 8-byte Time slot, then 89 int32 fields. RLPark's
// DropTime declares 8 bytes but writes 4; its reader skips 8, so a server that RLPark's client decodes
// must send 8, and this one does (the time as int32 seconds, int32 microseconds, as the robot's driver
// keeps it). The action's payload is 68 bytes: MotorMode, three velocity commands, LedMode and 16 LED
// colours of three bytes (R, G, B) each.
//
// This header is only the codec: bytes in, checked values out, and back. frame_reader takes a stream's
// bytes in any pieces and yields whole frames; a frame whose name length or size cannot be a Disco
// frame means the stream has lost its framing, which only a new connection recovers.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/sensors.hpp"

namespace nexting::critterbot::disco {

inline constexpr std::string_view state_drop_name = "CritterStateDrop";
inline constexpr std::string_view control_drop_name = "CritterControlDrop";
inline constexpr std::size_t state_payload_size = 372;
inline constexpr std::size_t control_payload_size = 68;
/// RLPark's client refuses a name length outside [1, 100]; so does frame_reader.
inline constexpr std::size_t max_name_length = 100;
/// The largest payload frame_reader accepts (anything larger cannot be a Critterbot drop).
inline constexpr std::size_t max_payload_size = 65536;
/// The robot's default port (RLPark's CritterbotRobot and the robot's driver).
inline constexpr int default_port = 2330;

/// DataSource values of the robot's driver.
enum class data_source : std::int32_t { robot = 0, simulator = 1, log_file = 2 };

/// The observation drop's fields, in wire order (the Time slot after data_source).
struct critter_state {
  std::int32_t data_source = static_cast<std::int32_t>(disco::data_source::simulator);
  std::int32_t time_seconds = 0, time_microseconds = 0;  // the 8-byte Time slot; RLPark's client ignores it
  std::int32_t power_source = 0, charge_state = 0, bus_voltage = 0;
  std::array<std::int32_t, 3> battery{};
  struct motor {
    std::int32_t command = 0, speed = 0, current = 0, temperature = 0;
  };
  std::array<motor, 3> motors{};
  std::array<std::int32_t, 3> accel{}, mag{};
  std::int32_t rotation_velocity = 0;
  std::array<std::int32_t, 10> ir_distance{};
  std::array<std::int32_t, 8> ir_light{};
  std::array<std::int32_t, 4> light{};
  std::array<std::int32_t, 8> thermal{};
  std::array<std::int32_t, 32> bump{};
  std::int32_t error_flags = 0, cycle_time = 0, monitor_state = 0;

  bool operator==(const critter_state& o) const { return fields() == o.fields(); }

  /// The 93 int32 words of the payload, in wire order (the Time slot is two of them).
  std::array<std::int32_t, state_payload_size / 4> fields() const {
    std::array<std::int32_t, state_payload_size / 4> out{};
    std::size_t k = 0;
    const auto put = [&](std::int32_t v) { out[k++] = v; };
    put(data_source);
    put(time_seconds);
    put(time_microseconds);
    put(power_source);
    put(charge_state);
    put(bus_voltage);
    for (auto v : battery) put(v);
    for (const motor& m : motors) {
      put(m.command);
      put(m.speed);
      put(m.current);
      put(m.temperature);
    }
    for (auto v : accel) put(v);
    for (auto v : mag) put(v);
    put(rotation_velocity);
    for (auto v : ir_distance) put(v);
    for (auto v : ir_light) put(v);
    for (auto v : light) put(v);
    for (auto v : thermal) put(v);
    for (auto v : bump) put(v);
    put(error_flags);
    put(cycle_time);
    put(monitor_state);
    return out;
  }

  /// The inverse of fields().
  static critter_state from_fields(const std::array<std::int32_t, state_payload_size / 4>& in) {
    critter_state s;
    std::size_t k = 0;
    const auto get = [&](std::int32_t& v) { v = in[k++]; };
    get(s.data_source);
    get(s.time_seconds);
    get(s.time_microseconds);
    get(s.power_source);
    get(s.charge_state);
    get(s.bus_voltage);
    for (auto& v : s.battery) get(v);
    for (motor& m : s.motors) {
      get(m.command);
      get(m.speed);
      get(m.current);
      get(m.temperature);
    }
    for (auto& v : s.accel) get(v);
    for (auto& v : s.mag) get(v);
    get(s.rotation_velocity);
    for (auto& v : s.ir_distance) get(v);
    for (auto& v : s.ir_light) get(v);
    for (auto& v : s.light) get(v);
    for (auto& v : s.thermal) get(v);
    for (auto& v : s.bump) get(v);
    get(s.error_flags);
    get(s.cycle_time);
    get(s.monitor_state);
    return s;
  }
};

/// The names of the observation's 91 fields as RLPark labels them (the Time slot has none), in wire order.
inline const std::vector<std::string>& state_labels() {
  static const std::vector<std::string> labels = [] {
    std::vector<std::string> l = {"DataSource", "PowerSource", "ChargeState", "BusVoltage"};
    for (int i = 0; i < 3; ++i) l.push_back("Bat" + std::to_string(i));
    for (int i = 0; i < 3; ++i)
      for (const char* f : {"MotorCommand", "MotorSpeed", "MotorCurrent", "MotorTemperature"})
        l.push_back(f + std::to_string(i));
    for (const char* f : {"AccelX", "AccelY", "AccelZ", "MagX", "MagY", "MagZ", "RotationVel"}) l.emplace_back(f);
    const auto group = [&](const char* name, int n) {
      for (int i = 0; i < n; ++i) l.push_back(name + std::to_string(i));
    };
    group("IRDistance", 10);
    group("IRLight", 8);
    group("Light", 4);
    group("Thermal", 8);
    group("Bump", 32);
    for (const char* f : {"ErrorFlags", "CycleTime", "MonitorState"}) l.emplace_back(f);
    return l;
  }();
  return labels;
}

/// The 91 labelled values of a state, in state_labels() order (the Time slot left out).
inline std::vector<std::int32_t> labelled_values(const critter_state& s) {
  const auto f = s.fields();
  std::vector<std::int32_t> out;
  out.push_back(f[0]);
  out.insert(out.end(), f.begin() + 3, f.end());
  return out;
}

/// CritterbotAction.MotorMode's ordinals.
enum class motor_mode : std::int32_t { wheel_space = 0, xytheta_space = 1, wheel_voltage = 2 };
/// CritterbotLabels.LedMode's ordinals.
enum class led_mode : std::int32_t { none = 0, clear = 1, battery = 2, ball = 3, error = 4, emergency = 5, busy = 6, custom = 7 };

/// The action drop. In wheel_space and wheel_voltage modes the three commands are the three wheels'
/// (m100, m220, m340); in xytheta_space they are x, y and θ velocities.
struct critter_control {
  std::int32_t mode = static_cast<std::int32_t>(motor_mode::wheel_space);
  std::array<std::int32_t, 3> command{};
  std::int32_t led = static_cast<std::int32_t>(led_mode::clear);
  std::array<std::array<std::uint8_t, 3>, 16> colours{};  // R, G, B per LED

  bool operator==(const critter_control& o) const {
    return mode == o.mode && command == o.command && led == o.led && colours == o.colours;
  }
};

namespace wire {
inline void put_int32(std::string& out, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((u >> (8 * b)) & 0xffu));
}
inline std::int32_t get_int32(const unsigned char* p) {
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  std::int32_t v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}
}  // namespace wire

/// One whole frame: the drop's name and its payload bytes.
struct frame {
  std::string name, payload;
};

/// A frame's bytes: name length, name, payload size, payload (little-endian).
inline std::string encode_frame(std::string_view name, std::string_view payload) {
  detail::require(!name.empty() && name.size() <= max_name_length, "disco: a drop's name must have 1 to ",
                  max_name_length, " characters, got ", name.size());
  std::string out;
  out.reserve(8 + name.size() + payload.size());
  wire::put_int32(out, static_cast<std::int32_t>(name.size()));
  out.append(name);
  wire::put_int32(out, static_cast<std::int32_t>(payload.size()));
  out.append(payload);
  return out;
}

inline std::string encode_state(const critter_state& s) {
  std::string payload;
  payload.reserve(state_payload_size);
  for (std::int32_t v : s.fields()) wire::put_int32(payload, v);
  return encode_frame(state_drop_name, payload);
}

inline std::string encode_control(const critter_control& c) {
  std::string payload;
  payload.reserve(control_payload_size);
  wire::put_int32(payload, c.mode);
  for (std::int32_t v : c.command) wire::put_int32(payload, v);
  wire::put_int32(payload, c.led);
  for (const auto& rgb : c.colours)
    for (std::uint8_t v : rgb) payload.push_back(static_cast<char>(v));
  return encode_frame(control_drop_name, payload);
}

/// The state in a CritterStateDrop's payload; throws invalid_input unless it is 372 bytes.
inline critter_state decode_state(std::string_view payload) {
  detail::require(payload.size() == state_payload_size, "disco: a ", state_drop_name, " payload has ",
                  payload.size(), " bytes, expected ", state_payload_size);
  std::array<std::int32_t, state_payload_size / 4> f{};
  const auto* p = reinterpret_cast<const unsigned char*>(payload.data());
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = wire::get_int32(p + 4 * k);
  return critter_state::from_fields(f);
}

/// The action in a CritterControlDrop's payload; throws invalid_input unless it is 68 bytes.
inline critter_control decode_control(std::string_view payload) {
  detail::require(payload.size() == control_payload_size, "disco: a ", control_drop_name, " payload has ",
                  payload.size(), " bytes, expected ", control_payload_size);
  const auto* p = reinterpret_cast<const unsigned char*>(payload.data());
  critter_control c;
  c.mode = wire::get_int32(p);
  for (std::size_t k = 0; k < 3; ++k) c.command[k] = wire::get_int32(p + 4 + 4 * k);
  c.led = wire::get_int32(p + 16);
  for (std::size_t k = 0; k < 16; ++k)
    for (std::size_t b = 0; b < 3; ++b) c.colours[k][b] = p[20 + 3 * k + b];
  return c;
}

/// Splits a stream's bytes into frames. feed() takes bytes as they arrive, in pieces of any size; next()
/// gives each whole frame once. A name length outside [1, 100], a name that is not printable ASCII, or a
/// size outside [0, max_payload_size] cannot begin a Disco frame: the stream has lost its framing, and
/// next() throws invalid_input naming it (a reader then drops the connection). Buffers at most one frame.
class frame_reader {
 public:
  void feed(const char* data, std::size_t size) {
    // Drop what has been consumed before growing (amortised O(1) per byte).
    if (start_ > 0 && start_ >= buffer_.size() / 2) {
      buffer_.erase(0, start_);
      start_ = 0;
    }
    buffer_.append(data, size);
  }

  /// The next whole frame, if the bytes so far hold one.
  bool next(frame& out) {
    const std::size_t available = buffer_.size() - start_;
    if (available < 4) return false;
    const auto* p = reinterpret_cast<const unsigned char*>(buffer_.data() + start_);
    const std::int32_t name_length = wire::get_int32(p);
    detail::require(name_length >= 1 && name_length <= static_cast<std::int32_t>(max_name_length),
                    "disco: a frame's name length is ", name_length, "; it must be in [1, ", max_name_length,
                    "] (the stream has lost its framing)");
    const auto n = static_cast<std::size_t>(name_length);
    if (available < 4 + n) return false;
    for (std::size_t k = 0; k < n; ++k)
      detail::require(p[4 + k] >= 0x20 && p[4 + k] < 0x7f, "disco: a frame's name has byte ",
                      static_cast<int>(p[4 + k]), " at ", k, ", not printable ASCII (the stream has lost its framing)");
    if (available < 8 + n) return false;
    const std::int32_t size = wire::get_int32(p + 4 + n);
    detail::require(size >= 0 && size <= static_cast<std::int32_t>(max_payload_size), "disco: drop '",
                    std::string_view(buffer_.data() + start_ + 4, n), "' declares a payload of ", size,
                    " bytes; it must be in [0, ", max_payload_size, "] (the stream has lost its framing)");
    const auto total = 8 + n + static_cast<std::size_t>(size);
    if (available < total) return false;
    out.name.assign(buffer_.data() + start_ + 4, n);
    out.payload.assign(buffer_.data() + start_ + 8 + n, static_cast<std::size_t>(size));
    start_ += total;
    return true;
  }

  /// Bytes received and not yet given out as a frame.
  std::size_t pending() const { return buffer_.size() - start_; }
  void clear() {
    buffer_.clear();
    start_ = 0;
  }

 private:
  std::string buffer_;
  std::size_t start_ = 0;
};

/// The 53 sensor readings of the paper (sensors.hpp order) from one observation and the last action
/// sent (a[0..2], the three commands), as the log reader maps a log row: MotorCommand is the motor
/// voltage, and the overheating flag bit 0x1 of MonitorState.
inline Eigen::VectorXd to_sensors(const critter_state& s, const std::array<double, 3>& last_action) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(sensor_count));
  const auto set = [&](std::size_t first, std::size_t k, double v) { x[static_cast<Eigen::Index>(first + k)] = v; };
  for (std::size_t k = 0; k < 10; ++k) set(index::ir_distance, k, s.ir_distance[k]);
  for (std::size_t k = 0; k < 4; ++k) set(index::light, k, s.light[k]);
  for (std::size_t k = 0; k < 8; ++k) set(index::ir_light, k, s.ir_light[k]);
  for (std::size_t k = 0; k < 8; ++k) set(index::thermal, k, s.thermal[k]);
  set(index::rotational_velocity, 0, s.rotation_velocity);
  for (std::size_t k = 0; k < 3; ++k) {
    set(index::mag, k, s.mag[k]);
    set(index::accel, k, s.accel[k]);
    set(index::motor_speed, k, s.motors[k].speed);
    set(index::motor_voltage, k, s.motors[k].command);
    set(index::motor_current, k, s.motors[k].current);
    set(index::motor_temperature, k, s.motors[k].temperature);
    set(index::last_action, k, last_action[k]);
  }
  set(index::overheating_flag, 0, (s.monitor_state & 1) != 0 ? 1.0 : 0.0);
  return x;
}

/// The 53 readings of a drop on its own, as a live link sees them: the last action is the drop's motor
/// command fields, as a log's a[0..2] are when the robot drives itself (in pen_server they are the same).
inline Eigen::VectorXd to_sensors(const critter_state& s) {
  return to_sensors(s, {static_cast<double>(s.motors[0].command), static_cast<double>(s.motors[1].command),
                        static_cast<double>(s.motors[2].command)});
}

/// The observation drop of 53 sensor readings (to_sensors' inverse, each rounded to a whole count; the last
/// action is not part of an observation drop): what a robot with these readings would send. The fields
/// the readings do not hold keep the values of `base` (its DataSource, time, batteries, bumps, flags).
inline critter_state from_sensors(const Eigen::Ref<const Eigen::VectorXd>& x, critter_state base = {}) {
  detail::require(x.size() == static_cast<Eigen::Index>(sensor_count), "disco: got ", x.size(),
                  " sensor readings, expected ", sensor_count);
  const auto at = [&](std::size_t first, std::size_t k) {
    const double v = x[static_cast<Eigen::Index>(first + k)];
    detail::require(std::isfinite(v) && std::abs(v) < 2147483647.0, "disco: sensor ", sensors()[first + k].name,
                    " is ", v, ", not a value an int32 field holds");
    return static_cast<std::int32_t>(std::lround(v));
  };
  critter_state& s = base;
  for (std::size_t k = 0; k < 10; ++k) s.ir_distance[k] = at(index::ir_distance, k);
  for (std::size_t k = 0; k < 4; ++k) s.light[k] = at(index::light, k);
  for (std::size_t k = 0; k < 8; ++k) s.ir_light[k] = at(index::ir_light, k);
  for (std::size_t k = 0; k < 8; ++k) s.thermal[k] = at(index::thermal, k);
  s.rotation_velocity = at(index::rotational_velocity, 0);
  for (std::size_t k = 0; k < 3; ++k) {
    s.mag[k] = at(index::mag, k);
    s.accel[k] = at(index::accel, k);
    s.motors[k].speed = at(index::motor_speed, k);
    s.motors[k].command = at(index::motor_voltage, k);
    s.motors[k].current = at(index::motor_current, k);
    s.motors[k].temperature = at(index::motor_temperature, k);
  }
  s.monitor_state = (s.monitor_state & ~1) | (at(index::overheating_flag, 0) != 0 ? 1 : 0);
  return s;
}

}  // namespace nexting::critterbot::disco
