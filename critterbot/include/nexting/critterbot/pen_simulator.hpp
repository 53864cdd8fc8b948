#pragma once
// A deterministic 2-D simulator of the paper's experiment: a Critterbot wall-following in a square pen
// with a lamp on one edge (Modayil, White & Sutton 2012, "Multi-timescale Nexting in a Reinforcement
// Learning Robot", the section on the robot's pen and policy). It produces the 53 raw sensor readings of
// sensors.hpp every 100 ms, in the same order and raw units, each within its sensor's [lo, hi].
//
//   nexting::critterbot::pen_simulator sim(42);
//   for (int t = 0; t < 1000; ++t) {
//     const Eigen::VectorXd& raw = sim.step();   // 53 raw values, sensors() order
//     ...
//   }
//
// The model of the world, the policy and each sensor, and how the settings were tuned to match the paper,
// are in docs/pen_simulator.md. Every random number comes from one std::mt19937_64 with this header's
// own uniform and normal, so a seed gives bit-identical streams with any standard library;
// save_state() / restore_state() continue bit for bit.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ios>
#include <random>
#include <sstream>
#include <string>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/sensors.hpp"

namespace nexting::critterbot {

/// The simulator's settings; the defaults match the paper (docs/pen_simulator.md says how). Lengths in
/// metres, times in seconds, angles in radians, sensor values in raw units.
struct pen_options {
  // --- The pen and the robot ------------------------------------------------------------------------
  double pen_size = 2.0;  ///< side of the square pen ("approximately two meters on a side")
  double lamp_x = 1.0;    ///< lamp position: the middle of the edge y = 0
  double lamp_y = 0.0;
  double robot_radius = 0.17;  ///< the Critterbot's body is a disc of about 34 cm
  double wheel_radius = 0.15;  ///< distance from the centre to each omni-wheel
  double time_step = 0.1;      ///< one step: 100 ms, as on the robot

  // --- The wall-following policy --------------------------------------------------------------------
  double random_action_probability = 0.05;  ///< the paper's p
  double side_low = 50;  ///< keep IRDistance8 within [side_low, side_high] (the paper's 50-200)
  double side_high = 200;
  double front_threshold = 60;  ///< IRDistance0 above this (surface ~25 cm from a wall) means a corner
  double forward_speed = 0.26;  ///< forward drive, m/s
  double slide_speed = 0.20;    ///< sideways slide, m/s
  double backup_speed = 0.08;   ///< reversing speed while turning at a corner, m/s
  double turn_rate = 1.0;       ///< turn rate while backing up at a corner (and of the turn actions), rad/s
  double command_speed = 0.01;  ///< wheel surface speed per command unit, m/s (commands are in [-25, 25])

  // --- Motors ---------------------------------------------------------------------------------------
  double motor_time_constant = 0.15;  ///< wheel speed follows the command through this lag, s
  double motor_speed_gain = 1.2;      ///< MotorSpeed counts per command unit (real log: ±20 → up to ~±30)
  double motor_speed_noise = 1.0;
  double current_per_command = 0.8;  ///< MotorCurrent counts per unit of |command|
  double current_per_acceleration =
      1.5;                    ///< counts per unit of |command - wheel speed| (torque to accelerate)
  double stall_current = 25;  ///< extra current while a driven robot is pushing against a wall
  double motor_current_noise = 2.0;

  // --- Motor heating and the overheating protection -------------------------------------------------
  double heating_gain = 6.4e-5;          ///< raw counts per second per (current count)²: tuned for ~14 min
  double cooling_time_constant = 480;    ///< τ, s
  double overheat_temperature = 65;      ///< the firmware's threshold: flag when any motor reads below this
  double recover_temperature = 73;       ///< cleared once every motor reads at least this
  double motor_base_temperature0 = 129;  ///< the cool readings of the three motors (real log: 129, 131, 132)
  double motor_base_temperature1 = 131;
  double motor_base_temperature2 = 132;
  double initial_heat = 0;  ///< heat of every motor at the start, counts (0: a cool robot)
  double motor_temperature_noise = 0.4;

  // --- Exteroceptive sensors ------------------------------------------------------------------------
  double ir_gain = 17.35;  ///< IRDistance = ir_gain / (d + ir_offset) - ir_floor: 255 at 4 cm, 50 at 30 cm
  double ir_offset = 0.0272;
  double ir_floor = 3.0;
  double ir_distance_noise = 1.5;            ///< plus 2% of the reading
  double light_ambient = 110;                ///< mean ambient (daylight) level of Light0-3
  double light_ambient_sd = 20;              ///< its stationary standard deviation
  double light_ambient_time_constant = 120;  ///< its correlation time, s
  double light_gain = 160;                   ///< lamp brightness: counts × m²
  double lamp_height = 0.1;                  ///< softens the 1/d² law near the lamp, m
  double light_noise = 3.0;
  double ir_light_ambient = 12;
  double ir_light_gain = 10;  ///< the lamp in IR: weaker than the visible light
  double ir_light_noise = 2.0;
  double thermal_base = 14730;  ///< mean Thermal level (real log 14,690-14,830)
  double thermal_bump = 250;    ///< extra counts when a pixel faces the lamp up close
  double thermal_range = 0.7;   ///< the bump halves at this distance, m
  double thermal_noise = 12;
  double gyro_gain = 200;  ///< RotationalVelocity counts per rad/s
  double gyro_noise = 3.0;
  double mag_noise = 2.0;
  double accel_per_mps2 = 102;  ///< Accel counts per m/s² (1 g ≈ 1000 counts, as AccelZ in the log)
  double accel_noise = 100;     ///< vibration, counts (real log: sd 125-290)
  double motion_noise = 0.01;   ///< wheel slip: sd of the velocity error, m/s (turn: / wheel_radius)
};

/// The actions of the policy: wheel-velocity commands made from a body motion (see pen_simulator).
enum class pen_action : std::uint8_t {
  stop,  ///< all commands 0: only while the motors cool
  forward,
  slide_left,
  slide_right,
  backup_turn_left,  ///< the corner manoeuvre: reverse while turning left
  backup_turn_right,
  turn_left,
  turn_right,
};

/// The robot's true pose: position in the pen (m) and heading (rad, in [-π, π), 0 = along +x).
struct pen_pose {
  double x, y, heading;
};

class pen_simulator {
 public:
  static constexpr std::size_t front_sensor = 0;         ///< IRDistance0 looks straight ahead
  static constexpr std::size_t side_sensor = 8;          ///< IRDistance8 looks 72° to the right
  static constexpr std::size_t action_count = 8;         ///< number of pen_action values
  static constexpr std::size_t moving_action_count = 7;  ///< the random actions: every one but stop

  /// Throws nexting::invalid_input, naming the option, if an option is bad (non-finite, a non-positive
  /// size or time, a probability outside [0, 1], thresholds out of order, a speed that needs a command
  /// outside [-25, 25], a lamp outside the pen).
  explicit pen_simulator(std::uint64_t seed, const pen_options& options = pen_options{})
      : options_(validated(options)), rng_(seed), sensors_(static_cast<Eigen::Index>(sensor_count)) {
    build_tables();
    // A random pose, at least 10 cm clear of the walls (less in a tiny pen); the policy finds a wall.
    const double margin =
        options_.robot_radius + std::min(0.1, 0.25 * (options_.pen_size - 2 * options_.robot_radius));
    pose_.x = margin + (options_.pen_size - 2 * margin) * uniform();
    pose_.y = margin + (options_.pen_size - 2 * margin) * uniform();
    pose_.heading = wrap_angle(two_pi * uniform());
    for (std::size_t i = 0; i < 3; ++i) heat_[i] = options_.initial_heat;
    ambient_ = options_.light_ambient;
    measure();
    update_overheating();
  }

  /// Advances 100 ms (one time_step): picks the action from the current sensors, moves the robot and
  /// returns the new raw sensor vector (the same object as sensors()).
  const Eigen::VectorXd& step() {
    choose_action();
    return advance();
  }

  /// Advances 100 ms with wheel commands from outside (a client of pen_server that drives): each a whole
  /// number in [-25, 25], as the robot takes them; else invalid_input naming it, and nothing changes.
  /// action_kind() is then the table's action with these commands, or stop if none has them.
  const Eigen::VectorXd& step(const std::array<double, 3>& wheels) {
    for (std::size_t i = 0; i < 3; ++i)
      nexting::detail::require(std::isfinite(wheels[i]) && std::abs(wheels[i]) <= 25 && std::nearbyint(wheels[i]) == wheels[i],
                               "pen_simulator: wheel command ", i, " is ", wheels[i],
                               "; it must be a whole number in [-25, 25]");
    command_ = {wheels[0] + 0.0, wheels[1] + 0.0, wheels[2] + 0.0};  // + 0.0: no -0
    action_kind_ = pen_action::stop;
    for (std::size_t a = 0; a < action_count; ++a)
      if (action_table_[a] == command_) action_kind_ = static_cast<pen_action>(a);
    action_random_ = false;
    return advance();
  }

  /// Advances 100 ms taking `forced` instead of the policy's choice: a target policy's roll-out.
  const Eigen::VectorXd& step(pen_action forced) {
    command_ = action_table_[static_cast<std::size_t>(forced)];
    action_kind_ = forced;
    action_random_ = false;
    return advance();
  }

  /// The behaviour's probability μ(a|s) of taking action a at the next step, from the current sensors:
  /// while the motors cool, stop for certain; otherwise the wall-following rule's action with 1 − p, and
  /// each of the 7 moving actions with p/7 (the paper's p, random_action_probability).
  double behaviour_probability(pen_action a) const {
    if (cooling_) return a == pen_action::stop ? 1.0 : 0.0;
    const double p = options_.random_action_probability;
    return (a == rule_action() ? 1.0 - p : 0.0) + (a == pen_action::stop ? 0.0 : p / moving_action_count);
  }

  /// The wheel commands of an action under these options (what a client that drives pen_server sends).
  static std::array<double, 3> action_commands(pen_action a, const pen_options& o) {
    switch (a) {
      case pen_action::stop: return {0, 0, 0};
      case pen_action::forward: return wheel_commands(o, o.forward_speed, 0, 0);
      case pen_action::slide_left: return wheel_commands(o, 0, o.slide_speed, 0);
      case pen_action::slide_right: return wheel_commands(o, 0, -o.slide_speed, 0);
      case pen_action::backup_turn_left: return wheel_commands(o, -o.backup_speed, 0, o.turn_rate);
      case pen_action::backup_turn_right: return wheel_commands(o, -o.backup_speed, 0, -o.turn_rate);
      case pen_action::turn_left: return wheel_commands(o, 0, 0, o.turn_rate);
      case pen_action::turn_right: return wheel_commands(o, 0, 0, -o.turn_rate);
    }
    nexting::detail::fail("pen_simulator: no action ", static_cast<int>(a));
  }

  /// The wall-following rule's action for the current sensors (what the policy takes when it neither
  /// cools nor explores).
  pen_action rule_action() const { return rule_action(sensors_, options_); }

  /// The rule's action for raw sensor readings (sensors() order): back up and turn at a corner, else keep
  /// the side sensor within [side_low, side_high], else forward.
  static pen_action rule_action(const Eigen::Ref<const Eigen::VectorXd>& raw, const pen_options& o) {
    const double front = raw[static_cast<Eigen::Index>(index::ir_distance + front_sensor)];
    const double side = raw[static_cast<Eigen::Index>(index::ir_distance + side_sensor)];
    if (front > o.front_threshold) return pen_action::backup_turn_left;
    if (side < o.side_low) return pen_action::slide_right;
    if (side > o.side_high) return pen_action::slide_left;
    return pen_action::forward;
  }

  /// Restarts the random numbers from `seed`, keeping the physical state: a copy of the simulator then
  /// continues from the same state with fresh noise (the Monte Carlo roll-outs of a target policy).
  void reseed(std::uint64_t seed) {
    rng_.seed(seed);
    has_spare_ = false;  // a Box-Muller value drawn from the old numbers
  }

 private:
  /// Moves the robot for 100 ms with the current command and measures.
  const Eigen::VectorXd& advance() {
    const double dt = options_.time_step;
    const double lag = 1.0 - std::exp(-dt / options_.motor_time_constant);

    // Motors: the wheel speed follows the command; the current rises with the command and with the
    // torque needed to accelerate.
    std::array<double, 3> old_speed = wheel_speed_;
    for (std::size_t i = 0; i < 3; ++i) wheel_speed_[i] += lag * (command_[i] - wheel_speed_[i]);

    // Body motion from the wheels (inverse kinematics of the three omni-wheels), plus slip.
    const double k = options_.command_speed;
    const double s0 = wheel_speed_[0] * k, s1 = wheel_speed_[1] * k, s2 = wheel_speed_[2] * k;
    double vx = (s1 - s0) / std::sqrt(3.0);
    double vy = (s0 + s1 - 2.0 * s2) / 3.0;
    double omega = (s0 + s1 + s2) / (3.0 * options_.wheel_radius);
    const bool driving = command_[0] != 0 || command_[1] != 0 || command_[2] != 0;
    if (driving) {
      vx += options_.motion_noise * normal();
      vy += options_.motion_noise * normal();
      omega += options_.motion_noise / options_.wheel_radius * normal();
    }

    // Integrate (heading at the mid-point), then keep the disc inside the pen.
    const double mid = pose_.heading + 0.5 * omega * dt;
    const double cm = std::cos(mid), sm = std::sin(mid);
    const double old_x = pose_.x, old_y = pose_.y;
    double x = pose_.x + (vx * cm - vy * sm) * dt;
    double y = pose_.y + (vx * sm + vy * cm) * dt;
    const double lo = options_.robot_radius, hi = options_.pen_size - options_.robot_radius;
    const bool bumped = x < lo || x > hi || y < lo || y > hi;
    x = clamp(x, lo, hi);
    y = clamp(y, lo, hi);
    pose_ = {x, y, wrap_angle(pose_.heading + omega * dt)};
    omega_ = omega;

    // The velocity actually achieved, in the new body frame; the accelerometer sees its change.
    const double ch = std::cos(pose_.heading), sh = std::sin(pose_.heading);
    const double wx = (x - old_x) / dt, wy = (y - old_y) / dt;
    const double bx = wx * ch + wy * sh, by = -wx * sh + wy * ch;
    accel_[0] = (bx - body_velocity_[0]) / dt - omega * by;
    accel_[1] = (by - body_velocity_[1]) / dt + omega * bx;
    body_velocity_ = {bx, by};

    // Currents and heating.
    for (std::size_t i = 0; i < 3; ++i) {
      double current = options_.current_per_command * std::abs(command_[i]) +
                       options_.current_per_acceleration * std::abs(command_[i] - old_speed[i]);
      if (bumped && command_[i] != 0) current += options_.stall_current;
      current_[i] = current;
      heat_[i] +=
          dt * (options_.heating_gain * current * current - heat_[i] / options_.cooling_time_constant);
    }

    // Daylight: an Ornstein-Uhlenbeck process around light_ambient.
    const double a = dt / options_.light_ambient_time_constant;
    ambient_ +=
        a * (options_.light_ambient - ambient_) + options_.light_ambient_sd * std::sqrt(2.0 * a) * normal();

    measure();
    update_overheating();
    ++steps_;
    return sensors_;
  }

 public:
  /// The latest raw sensor vector: 53 values in sensors() order, each within its [lo, hi].
  const Eigen::VectorXd& sensors() const { return sensors_; }
  /// The true pose.
  const pen_pose& pose() const { return pose_; }
  /// The wheel commands of the latest step (each in [-25, 25]; all 0 before the first step).
  Eigen::Vector3d action() const { return Eigen::Vector3d(command_[0], command_[1], command_[2]); }
  /// Which action the latest step took, and whether it was the policy's random one.
  pen_action action_kind() const { return action_kind_; }
  bool action_was_random() const { return action_random_; }
  /// The overheating flag: the motors stand still from the next step until it clears.
  bool cooling() const { return cooling_; }
  /// Steps taken so far.
  std::uint64_t step_count() const { return steps_; }
  const pen_options& options() const { return options_; }
  /// The wheel commands the policy uses for each action (stop, forward, ...), in pen_action order.
  Eigen::Vector3d action_commands(pen_action kind) const {
    const auto& c = action_table_[static_cast<std::size_t>(kind)];
    return Eigen::Vector3d(c[0], c[1], c[2]);
  }

  /// Everything needed to continue bit-identically: the generator, the physical state, the latest
  /// sensors, and the options (to check against on restore).
  std::string save_state() const {
    std::ostringstream out;
    out << state_tag << '\n' << rng_ << '\n';
    // for_each_state_value only reads here.
    const_cast<pen_simulator*>(this)->for_each_state_value([&](const auto& v) { put(out, v); });
    out << "options";
    for (double v : options_values(options_)) put(out, v);
    out << '\n';
    return out.str();
  }

  /// Restores a save_state() string. Throws nexting::invalid_input, leaving the simulator unchanged, if
  /// the string is malformed or was saved by a simulator with different options.
  void restore_state(const std::string& state) {
    std::istringstream in(state);
    std::string tag;
    std::getline(in, tag);
    nexting::detail::require(tag == state_tag, "pen_simulator::restore_state: not a pen_simulator state");
    pen_simulator copy(*this);
    in >> copy.rng_;
    bool ok = static_cast<bool>(in);
    copy.for_each_state_value([&](auto& v) { ok = ok && get(in, v); });
    std::string word;
    ok = ok && (in >> word) && word == "options";
    nexting::detail::require(ok, "pen_simulator::restore_state: malformed state");
    for (double mine : options_values(options_)) {
      double theirs = 0;
      nexting::detail::require(static_cast<bool>(get(in, theirs)),
                               "pen_simulator::restore_state: malformed state");
      nexting::detail::require(bits(theirs) == bits(mine),
                               "pen_simulator::restore_state: the state was saved with different options");
    }
    *this = std::move(copy);
  }

  // --- Options ----------------------------------------------------------------------------------------
  /// Every option by name, with the check validated() applies (for bindings and config files).
  enum class rule { positive, nonnegative, probability, finite };
  struct option_field {
    const char* name;
    double pen_options::*member;
    rule check;
  };
  static constexpr std::size_t option_count = 54;
  static const std::array<option_field, option_count>& option_fields() {
    using o = pen_options;
    static const std::array<option_field, option_count> fields = {{
        {"pen_size", &o::pen_size, rule::positive},
        {"lamp_x", &o::lamp_x, rule::finite},
        {"lamp_y", &o::lamp_y, rule::finite},
        {"robot_radius", &o::robot_radius, rule::positive},
        {"wheel_radius", &o::wheel_radius, rule::positive},
        {"time_step", &o::time_step, rule::positive},
        {"random_action_probability", &o::random_action_probability, rule::probability},
        {"side_low", &o::side_low, rule::finite},
        {"side_high", &o::side_high, rule::finite},
        {"front_threshold", &o::front_threshold, rule::finite},
        {"forward_speed", &o::forward_speed, rule::positive},
        {"slide_speed", &o::slide_speed, rule::positive},
        {"backup_speed", &o::backup_speed, rule::nonnegative},
        {"turn_rate", &o::turn_rate, rule::positive},
        {"command_speed", &o::command_speed, rule::positive},
        {"motor_time_constant", &o::motor_time_constant, rule::positive},
        {"motor_speed_gain", &o::motor_speed_gain, rule::positive},
        {"motor_speed_noise", &o::motor_speed_noise, rule::nonnegative},
        {"current_per_command", &o::current_per_command, rule::nonnegative},
        {"current_per_acceleration", &o::current_per_acceleration, rule::nonnegative},
        {"stall_current", &o::stall_current, rule::nonnegative},
        {"motor_current_noise", &o::motor_current_noise, rule::nonnegative},
        {"heating_gain", &o::heating_gain, rule::nonnegative},
        {"cooling_time_constant", &o::cooling_time_constant, rule::positive},
        {"overheat_temperature", &o::overheat_temperature, rule::finite},
        {"recover_temperature", &o::recover_temperature, rule::finite},
        {"motor_base_temperature0", &o::motor_base_temperature0, rule::finite},
        {"motor_base_temperature1", &o::motor_base_temperature1, rule::finite},
        {"motor_base_temperature2", &o::motor_base_temperature2, rule::finite},
        {"initial_heat", &o::initial_heat, rule::nonnegative},
        {"motor_temperature_noise", &o::motor_temperature_noise, rule::nonnegative},
        {"ir_gain", &o::ir_gain, rule::positive},
        {"ir_offset", &o::ir_offset, rule::positive},
        {"ir_floor", &o::ir_floor, rule::finite},
        {"ir_distance_noise", &o::ir_distance_noise, rule::nonnegative},
        {"light_ambient", &o::light_ambient, rule::nonnegative},
        {"light_ambient_sd", &o::light_ambient_sd, rule::nonnegative},
        {"light_ambient_time_constant", &o::light_ambient_time_constant, rule::positive},
        {"light_gain", &o::light_gain, rule::nonnegative},
        {"lamp_height", &o::lamp_height, rule::positive},
        {"light_noise", &o::light_noise, rule::nonnegative},
        {"ir_light_ambient", &o::ir_light_ambient, rule::nonnegative},
        {"ir_light_gain", &o::ir_light_gain, rule::nonnegative},
        {"ir_light_noise", &o::ir_light_noise, rule::nonnegative},
        {"thermal_base", &o::thermal_base, rule::finite},
        {"thermal_bump", &o::thermal_bump, rule::nonnegative},
        {"thermal_range", &o::thermal_range, rule::positive},
        {"thermal_noise", &o::thermal_noise, rule::nonnegative},
        {"gyro_gain", &o::gyro_gain, rule::positive},
        {"gyro_noise", &o::gyro_noise, rule::nonnegative},
        {"mag_noise", &o::mag_noise, rule::nonnegative},
        {"accel_per_mps2", &o::accel_per_mps2, rule::positive},
        {"accel_noise", &o::accel_noise, rule::nonnegative},
        {"motion_noise", &o::motion_noise, rule::nonnegative},
    }};
    return fields;
  }

 private:
  static constexpr double pi = 3.14159265358979323846;
  static constexpr double two_pi = 2 * pi;
  static constexpr const char* state_tag = "nexting::critterbot::pen_simulator state v1";

  static std::array<double, option_count> options_values(const pen_options& o) {
    std::array<double, option_count> values{};
    const auto& fields = option_fields();
    for (std::size_t i = 0; i < option_count; ++i) values[i] = o.*(fields[i].member);
    return values;
  }

  static pen_options validated(const pen_options& o) {
    using nexting::detail::require;
    for (const option_field& f : option_fields()) {
      const double v = o.*(f.member);
      switch (f.check) {
        case rule::positive:
          require(std::isfinite(v) && v > 0, "pen_simulator: option ", f.name,
                  " must be finite and > 0, got ", v);
          break;
        case rule::nonnegative:
          require(std::isfinite(v) && v >= 0, "pen_simulator: option ", f.name,
                  " must be finite and >= 0, got ", v);
          break;
        case rule::probability:
          nexting::detail::require_unit_interval(v, (std::string("pen_simulator: option ") + f.name).c_str());
          break;
        case rule::finite:
          require(std::isfinite(v), "pen_simulator: option ", f.name, " must be finite, got ", v);
          break;
      }
    }
    require(o.robot_radius < 0.25 * o.pen_size,
            "pen_simulator: option robot_radius must be < pen_size / 4, got ", o.robot_radius);
    require(o.wheel_radius <= o.robot_radius,
            "pen_simulator: option wheel_radius must be <= robot_radius, got ", o.wheel_radius);
    require(o.lamp_x >= 0 && o.lamp_x <= o.pen_size && o.lamp_y >= 0 && o.lamp_y <= o.pen_size,
            "pen_simulator: options lamp_x, lamp_y must lie in the pen [0, pen_size]², got (", o.lamp_x, ", ",
            o.lamp_y, ")");
    require(o.side_low >= 0 && o.side_low < o.side_high && o.side_high <= 255,
            "pen_simulator: options side_low < side_high must lie in [0, 255], got ", o.side_low, " and ",
            o.side_high);
    require(o.front_threshold >= 0 && o.front_threshold <= 255,
            "pen_simulator: option front_threshold must lie in [0, 255], got ", o.front_threshold);
    require(o.overheat_temperature < o.recover_temperature && o.overheat_temperature >= 0 &&
                o.recover_temperature <= 255,
            "pen_simulator: options overheat_temperature < recover_temperature must lie in [0, 255], got ",
            o.overheat_temperature, " and ", o.recover_temperature);
    require(o.light_ambient <= 1023, "pen_simulator: option light_ambient must be <= 1023, got ",
            o.light_ambient);
    // The heat and the daylight take explicit Euler steps of dt/τ: beyond 1 they overshoot, and soon
    // overflow to NaN readings (a tiny positive τ passed the rule above).
    require(o.cooling_time_constant >= o.time_step, "pen_simulator: option cooling_time_constant must be >= "
            "time_step (", o.time_step, "), got ", o.cooling_time_constant);
    require(o.light_ambient_time_constant >= o.time_step, "pen_simulator: option light_ambient_time_constant "
            "must be >= time_step (", o.time_step, "), got ", o.light_ambient_time_constant);
    // The fastest turn, every wheel at command 25, 25 * command_speed / wheel_radius rad/s, must stay under
    // half a turn a step (the heading is integrated at the step's mid-point); a tiny wheel_radius made it
    // infinite, and the readings NaN.
    const double smallest_wheel_radius = 25.0 * o.command_speed * o.time_step / pi;
    require(o.wheel_radius > smallest_wheel_radius, "pen_simulator: option wheel_radius must be > 25 * "
            "command_speed * time_step / pi (", smallest_wheel_radius, " m), so that the robot turns less than "
            "half a turn a step, got ", o.wheel_radius);
    // Each action's commands must fit the robot's [-25, 25] (checked by building the table).
    check_command("forward_speed", wheel_commands(o, o.forward_speed, 0, 0));
    check_command("slide_speed", wheel_commands(o, 0, o.slide_speed, 0));
    check_command("backup_speed or turn_rate", wheel_commands(o, -o.backup_speed, 0, o.turn_rate));
    check_command("turn_rate", wheel_commands(o, 0, 0, o.turn_rate));
    return o;
  }
  static void check_command(const char* what, const std::array<double, 3>& c) {
    for (double v : c)
      nexting::detail::require(std::abs(v) <= 25, "pen_simulator: option ", what,
                               " needs a wheel command outside [-25, 25] (", v,
                               "); lower it or raise command_speed");
  }

  /// Wheel commands (rounded to whole units, as the robot takes them) for a body motion.
  static std::array<double, 3> wheel_commands(const pen_options& o, double vx, double vy, double omega) {
    // Wheels at 60°, 300°, 180°; wheel i drives along (-sin β_i, cos β_i).
    const double h = std::sqrt(3.0) / 2.0, r = o.wheel_radius * omega;
    const std::array<double, 3> s = {-h * vx + 0.5 * vy + r, h * vx + 0.5 * vy + r, -vy + r};
    std::array<double, 3> c{};
    for (std::size_t i = 0; i < 3; ++i) c[i] = std::nearbyint(s[i] / o.command_speed) + 0.0;  // + 0.0: no -0
    return c;
  }

  void build_tables() {
    const pen_options& o = options_;
    for (std::size_t a = 0; a < action_count; ++a) action_table_[a] = action_commands(static_cast<pen_action>(a), o);
    for (std::size_t k = 0; k < 10; ++k) ray_dir_[k] = unit(two_pi * static_cast<double>(k) / 10.0);
    for (std::size_t k = 0; k < 4; ++k) light_dir_[k] = unit(0.5 * pi * static_cast<double>(k));
    for (std::size_t k = 0; k < 8; ++k) ir_light_dir_[k] = unit(0.25 * pi * static_cast<double>(k));
    // Thermal pixels from 35° left (Thermal0) to 35° right (Thermal7), and per-pixel offsets around
    // thermal_base taken from the real log's means.
    static constexpr std::array<double, 8> offsets = {-5, -38, 1, -18, 17, 99, 4, -10};
    for (std::size_t k = 0; k < 8; ++k) {
      thermal_dir_[k] = unit((35.0 - 10.0 * static_cast<double>(k)) * pi / 180.0);
      thermal_offset_[k] = offsets[k];
    }
    base_temperature_ = {o.motor_base_temperature0, o.motor_base_temperature1, o.motor_base_temperature2};
  }

  // --- Policy -----------------------------------------------------------------------------------------
  void choose_action() {
    pen_action kind = pen_action::forward;
    bool random = false;
    if (cooling_) {
      kind = pen_action::stop;
    } else if (uniform() < options_.random_action_probability) {
      random = true;
      const auto pick = static_cast<std::size_t>(uniform() * static_cast<double>(moving_action_count));
      kind = static_cast<pen_action>(1 + (pick < moving_action_count ? pick : moving_action_count - 1));
    } else {
      kind = rule_action();
    }
    command_ = action_table_[static_cast<std::size_t>(kind)];
    action_kind_ = kind;
    action_random_ = random;
  }

  // --- Sensors ----------------------------------------------------------------------------------------
  void measure() {
    const pen_options& o = options_;
    double* s = sensors_.data();
    const double ch = std::cos(pose_.heading), sh = std::sin(pose_.heading);
    const auto to_world = [&](const vec2& b) { return vec2{b.x * ch - b.y * sh, b.x * sh + b.y * ch}; };

    // IRDistance: ray-cast from the centre to the walls, measured from the body's edge.
    for (std::size_t k = 0; k < 10; ++k) {
      const vec2 d = to_world(ray_dir_[k]);
      double t = 1e9;
      if (d.x > 1e-12) t = std::min(t, (o.pen_size - pose_.x) / d.x);
      if (d.x < -1e-12) t = std::min(t, -pose_.x / d.x);
      if (d.y > 1e-12) t = std::min(t, (o.pen_size - pose_.y) / d.y);
      if (d.y < -1e-12) t = std::min(t, -pose_.y / d.y);
      const double gap = std::max(0.0, t - o.robot_radius);
      const double clean = o.ir_gain / (gap + o.ir_offset) - o.ir_floor;
      s[index::ir_distance + k] =
          reading(clean + (o.ir_distance_noise + 0.02 * std::abs(clean)) * normal(), 0, 255);
    }

    // Lamp: each sensor sits on the body's edge and sees the lamp through a lobe around its axis.
    const auto lamp = [&](const vec2& body_dir, double& distance2, double& cosine) {
      const vec2 d = to_world(body_dir);
      const double px = pose_.x + o.robot_radius * d.x - o.lamp_x,
                   py = pose_.y + o.robot_radius * d.y - o.lamp_y;
      distance2 = px * px + py * py;
      const double r = std::sqrt(distance2);
      cosine = r > 1e-12 ? -(d.x * px + d.y * py) / r : 1.0;
    };
    const double h2 = o.lamp_height * o.lamp_height;
    for (std::size_t k = 0; k < 4; ++k) {
      double d2, c;
      lamp(light_dir_[k], d2, c);
      // A wide, smooth lobe ((1 + cos) / 2)²: the body shades only the sensors facing away.
      const double lobe = 0.25 * (1.0 + c) * (1.0 + c);
      const double clean = ambient_ + o.light_gain * lobe / (d2 + h2);
      s[index::light + k] = reading(clean + o.light_noise * normal(), 0, 1023);
    }
    for (std::size_t k = 0; k < 8; ++k) {
      double d2, c;
      lamp(ir_light_dir_[k], d2, c);
      const double lobe = std::max(0.0, c);
      const double clean = o.ir_light_ambient + o.ir_light_gain * lobe * lobe / (d2 + h2);
      s[index::ir_light + k] = reading(clean + o.ir_light_noise * normal(), 0, 1023);
    }
    const double r2 = o.thermal_range * o.thermal_range;
    for (std::size_t k = 0; k < 8; ++k) {
      double d2, c;
      lamp(thermal_dir_[k], d2, c);
      // A pixel's field: exp(-(1 - cos)/w), about ±15° wide.
      const double field = std::exp(-(1.0 - c) / 0.034);
      const double clean = o.thermal_base + thermal_offset_[k] + o.thermal_bump * field / (1.0 + d2 / r2);
      s[index::thermal + k] = reading(clean + o.thermal_noise * normal(), 0, 65535);
    }

    s[index::rotational_velocity] = reading(o.gyro_gain * omega_ + o.gyro_noise * normal(), -512, 511);
    // Magnetometer (real log: MagX 446-789 with the heading, MagY ~631, MagZ 379-487).
    s[index::mag + 0] = reading(617 + 170 * ch + o.mag_noise * normal(), 0, 1023);
    s[index::mag + 1] = reading(631 + 0.5 * o.mag_noise * normal(), 0, 1023);
    s[index::mag + 2] = reading(433 + 54 * sh + o.mag_noise * normal(), 0, 1023);
    s[index::accel + 0] = reading(o.accel_per_mps2 * accel_[0] + o.accel_noise * normal(), -2047, 2047);
    s[index::accel + 1] = reading(o.accel_per_mps2 * accel_[1] + o.accel_noise * normal(), -2047, 2047);
    s[index::accel + 2] = reading(o.accel_per_mps2 * 9.81 + o.accel_noise * normal(), -2047, 2047);

    for (std::size_t i = 0; i < 3; ++i) {
      s[index::motor_speed + i] =
          reading(o.motor_speed_gain * wheel_speed_[i] + o.motor_speed_noise * normal(), -128, 127);
      s[index::motor_voltage + i] = command_[i];
      s[index::motor_current + i] = reading(current_[i] + o.motor_current_noise * normal(), 0, 255);
      s[index::motor_temperature + i] =
          reading(base_temperature_[i] - heat_[i] + o.motor_temperature_noise * normal(), 0, 255);
      s[index::last_action + i] = command_[i];
    }
  }

  void update_overheating() {
    const double* t = sensors_.data() + index::motor_temperature;
    if (!cooling_) {
      cooling_ = t[0] < options_.overheat_temperature || t[1] < options_.overheat_temperature ||
                 t[2] < options_.overheat_temperature;
    } else {
      cooling_ = !(t[0] >= options_.recover_temperature && t[1] >= options_.recover_temperature &&
                   t[2] >= options_.recover_temperature);
    }
    sensors_.data()[index::overheating_flag] = cooling_ ? 1.0 : 0.0;
  }

  // --- Random numbers: our own conversions of mt19937_64's raw bits ----------------------------------
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {                                                           // Box-Muller, both values used
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(two_pi * u2);
    has_spare_ = true;
    return r * std::cos(two_pi * u2);
  }

  // --- Helpers ----------------------------------------------------------------------------------------
  struct vec2 {
    double x, y;
  };
  static vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }
  static double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
  /// A raw reading: rounded to a whole count and clamped to [lo, hi].
  static double reading(double v, double lo, double hi) { return clamp(std::nearbyint(v), lo, hi) + 0.0; }
  static double wrap_angle(double a) {
    a = std::fmod(a + pi, two_pi);
    if (a < 0) a += two_pi;
    return a - pi;
  }

  static std::uint64_t bits(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  }
  static void put(std::ostream& out, double v) { out << ' ' << bits(v); }
  static void put(std::ostream& out, bool v) { out << ' ' << (v ? 1 : 0); }
  static void put(std::ostream& out, std::uint64_t v) { out << ' ' << v; }
  static void put(std::ostream& out, pen_action v) { out << ' ' << static_cast<unsigned>(v); }
  static bool get(std::istream& in, double& v) {
    std::uint64_t b;
    if (!(in >> b)) return false;
    std::memcpy(&v, &b, sizeof v);
    return std::isfinite(v);
  }
  static bool get(std::istream& in, bool& v) {
    unsigned b;
    if (!(in >> b) || b > 1) return false;
    v = b == 1;
    return true;
  }
  static bool get(std::istream& in, std::uint64_t& v) { return static_cast<bool>(in >> v); }
  static bool get(std::istream& in, pen_action& v) {
    unsigned b;
    if (!(in >> b) || b >= action_count) return false;
    v = static_cast<pen_action>(b);
    return true;
  }

  /// Calls f on every piece of dynamic state, in a fixed order (save_state / restore_state).
  template <class F>
  void for_each_state_value(F&& f) {
    f(steps_);
    f(pose_.x), f(pose_.y), f(pose_.heading), f(omega_);
    for (double& v : body_velocity_) f(v);
    for (double& v : accel_) f(v);
    for (double& v : wheel_speed_) f(v);
    for (double& v : command_) f(v);
    for (double& v : current_) f(v);
    for (double& v : heat_) f(v);
    f(ambient_);
    f(cooling_), f(action_random_), f(action_kind_), f(has_spare_), f(spare_);
    for (Eigen::Index i = 0; i < sensors_.size(); ++i) f(sensors_[i]);
  }

  pen_options options_;
  std::mt19937_64 rng_;
  Eigen::VectorXd sensors_;
  std::array<std::array<double, 3>, action_count> action_table_{};
  std::array<vec2, 10> ray_dir_{};
  std::array<vec2, 4> light_dir_{};
  std::array<vec2, 8> ir_light_dir_{}, thermal_dir_{};
  std::array<double, 8> thermal_offset_{};
  std::array<double, 3> base_temperature_{};

  std::uint64_t steps_ = 0;
  pen_pose pose_{0, 0, 0};
  double omega_ = 0;
  std::array<double, 2> body_velocity_{};
  std::array<double, 2> accel_{};
  std::array<double, 3> wheel_speed_{}, command_{}, current_{}, heat_{};
  double ambient_ = 0;
  bool cooling_ = false, action_random_ = false;
  pen_action action_kind_ = pen_action::stop;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace nexting::critterbot
