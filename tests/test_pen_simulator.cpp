#include "nexting/critterbot/pen_simulator.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "nexting/critterbot/sensors.hpp"

using nexting::invalid_input;
using nexting::critterbot::pen_action;
using nexting::critterbot::pen_options;
using nexting::critterbot::pen_simulator;
using nexting::critterbot::sensor_count;
using nexting::critterbot::sensors;
namespace sensor = nexting::critterbot::index;

namespace {

constexpr double pi = 3.14159265358979323846;

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return false;
  return true;
}

double wrapped(double a) {
  while (a > pi) a -= 2 * pi;
  while (a < -pi) a += 2 * pi;
  return a;
}

bool light_saturated(const Eigen::VectorXd& s) {
  for (std::size_t k = 0; k < 4; ++k)
    if (s[sensor::light + k] >= 1023) return true;
  return false;
}

// What a run shows: loops of the pen, light saturations, cooling stops.
struct run_summary {
  std::size_t steps = 0, moving_steps = 0;
  double loops = 0;  // net turns of the robot's position around the pen centre (+ = counter-clockwise)
  double heading_loops = 0;     // net turns of its heading
  std::size_t saturations = 0;  // rising edges of "some Light sensor reads 1023"
  std::size_t saturated_steps = 0;
  std::vector<std::size_t> cooling_starts, cooling_ends;
  std::size_t random_actions = 0;

  double loop_period_s(double dt) const { return static_cast<double>(moving_steps) * dt / loops; }
};

// Runs `steps` steps, calling `each` after every one.
run_summary run(pen_simulator& sim, std::size_t steps,
                const std::function<void(const pen_simulator&)>& each = nullptr) {
  run_summary r;
  const double c = 0.5 * sim.options().pen_size;
  double angle = std::atan2(sim.pose().y - c, sim.pose().x - c), heading = sim.pose().heading;
  double turned = 0, headed = 0;
  bool was_saturated = light_saturated(sim.sensors()), was_cooling = sim.cooling();
  for (std::size_t t = 0; t < steps; ++t) {
    const Eigen::VectorXd& s = sim.step();
    const double a = std::atan2(sim.pose().y - c, sim.pose().x - c);
    turned += wrapped(a - angle);
    headed += wrapped(sim.pose().heading - heading);
    angle = a;
    heading = sim.pose().heading;
    if (sim.action_kind() != pen_action::stop) ++r.moving_steps;
    if (sim.action_was_random()) ++r.random_actions;
    const bool saturated = light_saturated(s);
    if (saturated && !was_saturated) ++r.saturations;
    if (saturated) ++r.saturated_steps;
    was_saturated = saturated;
    if (sim.cooling() && !was_cooling) r.cooling_starts.push_back(t);
    if (!sim.cooling() && was_cooling) r.cooling_ends.push_back(t);
    was_cooling = sim.cooling();
    if (each) each(sim);
  }
  r.steps = steps;
  r.loops = turned / (2 * pi);
  r.heading_loops = headed / (2 * pi);
  return r;
}

}  // namespace

TEST_CASE("pen_simulator: the same seed gives bit-identical streams and another seed a different one",
          "[pen_simulator]") {
  pen_simulator a(7), b(7), c(8);
  REQUIRE(a.sensors().size() == static_cast<Eigen::Index>(sensor_count));
  CHECK(same_bits(a.sensors(), b.sensors()));
  std::size_t identical = 0, differing = 0;
  for (int t = 0; t < 2000; ++t) {
    a.step();
    b.step();
    c.step();
    if (same_bits(a.sensors(), b.sensors()) && a.pose().x == b.pose().x && a.pose().y == b.pose().y &&
        a.pose().heading == b.pose().heading && a.action() == b.action())
      ++identical;
    if (!same_bits(a.sensors(), c.sensors())) ++differing;
  }
  CHECK(identical == 2000);
  CHECK(differing > 1900);  // independent noise: the streams share almost no whole vector
  CHECK(a.step_count() == 2000);
}

TEST_CASE("pen_simulator: a restored state continues bit-identically", "[pen_simulator]") {
  pen_simulator sim(11);
  for (int t = 0; t < 1500; ++t) sim.step();
  const std::string state = sim.save_state();

  std::vector<Eigen::VectorXd> expected;
  for (int t = 0; t < 1000; ++t) expected.push_back(sim.step());
  const double x = sim.pose().x, y = sim.pose().y;

  SECTION("into the same simulator") {
    sim.restore_state(state);
    CHECK(sim.step_count() == 1500);
  }
  SECTION("into a fresh simulator made with another seed") {
    pen_simulator other(999);
    other.restore_state(state);
    sim = other;
  }
  std::size_t identical = 0;
  for (int t = 0; t < 1000; ++t)
    if (same_bits(sim.step(), expected[static_cast<std::size_t>(t)])) ++identical;
  CHECK(identical == 1000);
  CHECK(sim.pose().x == x);
  CHECK(sim.pose().y == y);
  CHECK(sim.save_state() != state);  // the state moved on
}

TEST_CASE("pen_simulator: restore_state rejects bad states and leaves the simulator unchanged",
          "[pen_simulator]") {
  pen_simulator sim(3);
  for (int t = 0; t < 100; ++t) sim.step();
  const std::string state = sim.save_state();

  CHECK_THROWS_AS(sim.restore_state(""), invalid_input);
  CHECK_THROWS_AS(sim.restore_state("hello\n1 2 3"), invalid_input);
  CHECK_THROWS_AS(sim.restore_state(state.substr(0, state.size() / 2)), invalid_input);
  std::string garbled = state;
  garbled[garbled.size() - 40] = 'x';
  CHECK_THROWS_AS(sim.restore_state(garbled), invalid_input);

  pen_options other;
  other.random_action_probability = 0.1;
  pen_simulator different(3, other);
  CHECK_THROWS_WITH(different.restore_state(state), Catch::Matchers::Contains("different options"));

  CHECK(sim.save_state() == state);
  CHECK(sim.step_count() == 100);
}

TEST_CASE("pen_simulator: every sensor stays within its raw limits in whole counts", "[pen_simulator]") {
  pen_simulator sim(5);
  const auto& table = sensors();
  std::vector<double> lo(sensor_count, std::numeric_limits<double>::infinity()), hi(sensor_count, -lo[0]);
  std::size_t outside = 0, fractional = 0, bad_commands = 0;
  const auto check = [&](const pen_simulator& s) {
    const Eigen::VectorXd& v = s.sensors();
    for (std::size_t i = 0; i < sensor_count; ++i) {
      const double x = v[static_cast<Eigen::Index>(i)];
      if (!(x >= table[i].lo && x <= table[i].hi)) ++outside;
      if (x != std::round(x)) ++fractional;
      lo[i] = std::min(lo[i], x);
      hi[i] = std::max(hi[i], x);
    }
    for (Eigen::Index k = 0; k < 3; ++k) {
      const double command = s.action()[k];
      if (std::abs(command) > 25 || v[static_cast<Eigen::Index>(sensor::motor_voltage) + k] != command ||
          v[static_cast<Eigen::Index>(sensor::last_action) + k] != command)
        ++bad_commands;
    }
    if (v[sensor::overheating_flag] != (s.cooling() ? 1.0 : 0.0)) ++bad_commands;
  };
  check(sim);
  run(sim, 30000, check);
  CHECK(outside == 0);
  CHECK(fractional == 0);
  CHECK(bad_commands == 0);

  // And every reading is alive: each sensor, the overheating flag included, takes more than one value.
  for (std::size_t i = 0; i < sensor_count; ++i) {
    INFO(table[i].name << " ranged over [" << lo[i] << ", " << hi[i] << "]");
    CHECK(hi[i] > lo[i]);
  }
  // Some sensors reach their ends: the near IR saturates at walls, the lamp saturates Light.
  CHECK(hi[sensor::ir_distance + pen_simulator::side_sensor] == 255);
  CHECK(hi[sensor::light + 3] == 1023);
  // Levels like the real log's.
  for (std::size_t k = 0; k < 8; ++k) {
    CHECK(lo[sensor::thermal + k] > 14500);
    CHECK(hi[sensor::thermal + k] < 15200);
  }
  CHECK(lo[sensor::mag + 0] > 420);
  CHECK(hi[sensor::mag + 0] < 820);
  CHECK(lo[sensor::motor_temperature + 0] < 65);    // it overheated
  CHECK(hi[sensor::motor_temperature + 0] >= 128);  // it started cool
}

TEST_CASE("pen_simulator: other valid options keep the sensors in their limits and the robot in the pen",
          "[pen_simulator]") {
  std::vector<pen_options> variants(5);
  variants[0].pen_size = 0.8;  // a tiny pen, its lamp in the middle of an edge
  variants[0].lamp_x = 0.4;
  variants[1].lamp_x = 0;  // the lamp in a corner
  variants[1].lamp_y = 0;
  variants[2].random_action_probability = 1;  // a random walk
  variants[3].initial_heat = 70;              // starts overheated
  variants[4].light_gain = 5000;              // a blinding lamp, noisy sensors
  variants[4].ir_distance_noise = 40;
  variants[4].accel_noise = 3000;
  const auto& table = sensors();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    pen_simulator sim(v, variants[v]);
    const double r = sim.options().robot_radius, side = sim.options().pen_size;
    std::size_t outside = 0, out_of_pen = 0;
    run(sim, 5000, [&](const pen_simulator& s) {
      for (std::size_t i = 0; i < sensor_count; ++i) {
        const double x = s.sensors()[static_cast<Eigen::Index>(i)];
        if (!(x >= table[i].lo && x <= table[i].hi)) ++outside;
      }
      const auto& p = s.pose();
      if (!(p.x >= r && p.x <= side - r && p.y >= r && p.y <= side - r)) ++out_of_pen;
    });
    INFO("variant " << v);
    CHECK(outside == 0);
    CHECK(out_of_pen == 0);
    if (v == 3) CHECK(sim.step_count() == 5000);
  }
}

TEST_CASE("pen_simulator: the robot stays inside the pen and near its walls", "[pen_simulator]") {
  pen_simulator sim(21);
  const double r = sim.options().robot_radius, side = sim.options().pen_size;
  std::size_t outside = 0, near_wall = 0;
  double total_path = 0, last_x = sim.pose().x, last_y = sim.pose().y;
  run(sim, 20000, [&](const pen_simulator& s) {
    const auto& p = s.pose();
    if (!(p.x >= r && p.x <= side - r && p.y >= r && p.y <= side - r)) ++outside;
    if (!(p.heading >= -pi && p.heading < pi)) ++outside;
    const double wall = std::min(std::min(p.x, side - p.x), std::min(p.y, side - p.y)) - r;
    if (wall < 0.3) ++near_wall;
    total_path += std::hypot(p.x - last_x, p.y - last_y);
    last_x = p.x;
    last_y = p.y;
  });
  INFO(near_wall << " of 20000 steps within 30 cm of a wall; path " << total_path << " m");
  CHECK(outside == 0);
  CHECK(near_wall > 19000);        // it follows the walls (within 30 cm) more than 95% of the time
  CHECK(total_path > 0.1 * 2000);  // and keeps moving: 2,000 s at more than 0.1 m/s
}

TEST_CASE("pen_simulator: the robot loops the pen about every 40 seconds", "[pen_simulator]") {
  for (std::uint64_t seed : {1u, 2u}) {
    pen_simulator sim(seed);
    const run_summary r = run(sim, 20000);
    const double period = r.loop_period_s(sim.options().time_step);
    INFO("seed " << seed << ": " << r.loops << " loops in " << r.moving_steps << " moving steps, period "
                 << period << " s; heading turned " << r.heading_loops << " times");
    CHECK(period >= 30.0);
    CHECK(period <= 50.0);
    CHECK(std::abs(r.heading_loops - r.loops) < 2.0);  // the heading goes round with it (counter-clockwise)
  }
}

TEST_CASE("pen_simulator: the light saturates once per loop", "[pen_simulator]") {
  pen_simulator sim(4);
  const run_summary r = run(sim, 20000);
  INFO(r.saturations << " saturations in " << r.loops << " loops; saturated " << r.saturated_steps
                     << " steps");
  CHECK(static_cast<double>(r.saturations) >= 0.75 * r.loops);
  CHECK(static_cast<double>(r.saturations) <= 1.25 * r.loops);
  // It rises to saturation and falls again: saturated for a few seconds of each ~40 s loop.
  CHECK(r.saturated_steps > 20 * r.saturations);
  CHECK(r.saturated_steps < r.steps / 4);
}

TEST_CASE("pen_simulator: the motors heat up under load then stop to cool and recover", "[pen_simulator]") {
  pen_simulator sim(6);
  const double dt = sim.options().time_step;
  std::size_t moved_while_cooling = 0, cooling_steps = 0;
  double coolest_before = 255;  // lowest motor temperature before the first stop
  std::vector<double> at_stop_end;
  bool seen_stop = false;
  const run_summary r = run(sim, 30000, [&](const pen_simulator& s) {
    const Eigen::VectorXd& v = s.sensors();
    if (s.action_kind() == pen_action::stop) {
      seen_stop = true;
      ++cooling_steps;
      if (s.action() != Eigen::Vector3d::Zero()) ++moved_while_cooling;
    }
    if (!seen_stop)
      for (std::size_t i = 0; i < 3; ++i)
        coolest_before = std::min(coolest_before, v[sensor::motor_temperature + i]);
    if (seen_stop && !s.cooling() && at_stop_end.empty())
      for (std::size_t i = 0; i < 3; ++i) at_stop_end.push_back(v[sensor::motor_temperature + i]);
  });
  INFO("cooling stops start at steps " << ::Catch::Detail::stringify(r.cooling_starts) << " and end at "
                                       << ::Catch::Detail::stringify(r.cooling_ends));
  REQUIRE(r.cooling_starts.size() >= 1);
  REQUIRE(r.cooling_ends.size() >= 1);
  // It starts cool (~130) and heats under load until a motor reads below 65.
  CHECK(coolest_before < 65);
  CHECK(r.cooling_starts[0] * dt > 5 * 60);  // not at once: the first stop comes after many minutes
  // While the flag is set the motors get no command; the stop lasts on the order of a minute.
  CHECK(moved_while_cooling == 0);
  const double stop_s = static_cast<double>(r.cooling_ends[0] - r.cooling_starts[0]) * dt;
  CHECK(stop_s >= 20);
  CHECK(stop_s <= 180);
  // At rest the temperatures rise back: every motor has recovered when the flag clears.
  REQUIRE(at_stop_end.size() == 3);
  for (double t : at_stop_end) CHECK(t >= sim.options().recover_temperature);
  CHECK(cooling_steps < r.steps / 5);
}

TEST_CASE("pen_simulator: the motors stop to cool about every 14 minutes", "[pen_simulator][.long]") {
  // 200,000 steps (5.5 hours of robot time) on each of three seeds: about 20 intervals each.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    pen_simulator sim(seed);
    const double dt = sim.options().time_step;
    const run_summary r = run(sim, 200000);
    REQUIRE(r.cooling_starts.size() >= 3);
    REQUIRE(r.cooling_ends.size() >= r.cooling_starts.size() - 1);
    const double interval_min = static_cast<double>(r.cooling_starts.back() - r.cooling_starts.front()) * dt /
                                60 / static_cast<double>(r.cooling_starts.size() - 1);
    double stop_s = 0;
    for (std::size_t k = 0; k + 1 < r.cooling_starts.size(); ++k)
      stop_s += static_cast<double>(r.cooling_ends[k] - r.cooling_starts[k]) * dt;
    stop_s /= static_cast<double>(r.cooling_starts.size() - 1);
    INFO("seed " << seed << ": " << r.cooling_starts.size() << " stops, every " << interval_min
                 << " min on average, lasting " << stop_s << " s; first at "
                 << r.cooling_starts.front() * dt / 60 << " min; loop period " << r.loop_period_s(dt)
                 << " s; " << r.saturations << " saturations in " << r.loops << " loops");
    CHECK(interval_min >= 11);
    CHECK(interval_min <= 17);
    CHECK(stop_s >= 30);
    CHECK(stop_s <= 120);
    CHECK(static_cast<double>(r.saturations) >= 0.75 * r.loops);
    CHECK(static_cast<double>(r.saturations) <= 1.25 * r.loops);
  }
}

TEST_CASE("pen_simulator: about 5% of the actions are random", "[pen_simulator]") {
  SECTION("the paper's p = 0.05") {
    pen_simulator sim(9);
    std::vector<std::size_t> random_kinds(pen_simulator::action_count, 0);
    const run_summary r = run(sim, 20000, [&](const pen_simulator& s) {
      if (s.action_was_random()) ++random_kinds[static_cast<std::size_t>(s.action_kind())];
    });
    const double rate = static_cast<double>(r.random_actions) / static_cast<double>(r.moving_steps);
    INFO(r.random_actions << " random actions in " << r.moving_steps << " moving steps");
    CHECK(rate > 0.045);  // ±3.3 standard deviations of a binomial rate over ~19,000 steps
    CHECK(rate < 0.055);
    // Uniform over the seven moving actions, never "stop".
    CHECK(random_kinds[static_cast<std::size_t>(pen_action::stop)] == 0);
    for (std::size_t k = 1; k < pen_simulator::action_count; ++k) {
      CHECK(random_kinds[k] > r.random_actions / 7 / 2);
      CHECK(random_kinds[k] < r.random_actions / 7 * 2);
    }
  }
  SECTION("p = 0 and p = 1") {
    for (double p : {0.0, 1.0}) {
      pen_options o;
      o.random_action_probability = p;
      pen_simulator sim(9, o);
      const run_summary r = run(sim, 3000);
      CHECK(r.random_actions == (p == 0.0 ? 0 : r.moving_steps));
    }
  }
}

TEST_CASE("pen_simulator: bad options throw invalid_input naming the option", "[pen_simulator]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct bad_case {
    const char* name;
    std::function<void(pen_options&)> spoil;
  };
  const std::vector<bad_case> cases = {
      {"pen_size", [](pen_options& o) { o.pen_size = 0; }},
      {"pen_size", [](pen_options& o) { o.pen_size = -2; }},
      {"pen_size", [&](pen_options& o) { o.pen_size = nan; }},
      {"time_step", [](pen_options& o) { o.time_step = 0; }},
      {"time_step", [&](pen_options& o) { o.time_step = inf; }},
      {"robot_radius", [](pen_options& o) { o.robot_radius = -0.1; }},
      {"robot_radius", [](pen_options& o) { o.robot_radius = 0.6; }},
      {"random_action_probability", [](pen_options& o) { o.random_action_probability = 1.5; }},
      {"random_action_probability", [](pen_options& o) { o.random_action_probability = -0.01; }},
      {"random_action_probability", [&](pen_options& o) { o.random_action_probability = nan; }},
      {"forward_speed", [](pen_options& o) { o.forward_speed = 0; }},
      {"forward_speed", [](pen_options& o) { o.forward_speed = 1.0; }},  // needs commands beyond ±25
      {"cooling_time_constant", [](pen_options& o) { o.cooling_time_constant = 0; }},
      // Positive but smaller than a step: the explicit updates overflowed to NaN readings (2026-12-24).
      {"cooling_time_constant", [](pen_options& o) { o.cooling_time_constant = 1e-300; }},
      {"light_ambient_time_constant", [](pen_options& o) { o.light_ambient_time_constant = 0.05; }},
      {"wheel_radius", [](pen_options& o) { o.wheel_radius = 5e-324; }},
      {"wheel_radius", [](pen_options& o) { o.wheel_radius = 0.0079; }},  // half a turn a step at full speed
      {"heating_gain", [](pen_options& o) { o.heating_gain = -1e-5; }},
      {"light_noise", [&](pen_options& o) { o.light_noise = nan; }},
      {"lamp_x", [](pen_options& o) { o.lamp_x = 3; }},
      {"side_low", [](pen_options& o) { o.side_low = 250; }},
      {"recover_temperature", [](pen_options& o) { o.recover_temperature = 60; }},
  };
  for (const bad_case& c : cases) {
    pen_options o;
    c.spoil(o);
    INFO("spoiled " << c.name);
    CHECK_THROWS_AS(pen_simulator(1, o), invalid_input);
    CHECK_THROWS_WITH(pen_simulator(1, o), Catch::Matchers::Contains(c.name));
  }
  // The defaults and the extremes of the valid range are accepted.
  CHECK_NOTHROW(pen_simulator(1));
  pen_options edge;
  edge.random_action_probability = 1;
  edge.motion_noise = 0;
  CHECK_NOTHROW(pen_simulator(1, edge));
  // At the edges of the rules above every reading stays finite.
  pen_options fast;
  fast.cooling_time_constant = fast.time_step;
  fast.light_ambient_time_constant = fast.time_step;
  fast.wheel_radius = 25 * fast.command_speed * fast.time_step / 3.14159 * 1.001;
  fast.random_action_probability = 1;  // turning often
  pen_simulator sim(4, fast);
  for (int t = 0; t < 3000; ++t) REQUIRE(sim.step().allFinite());
}

TEST_CASE("pen_simulator: a step costs microseconds", "[pen_simulator][.perf]") {
  pen_simulator sim(1);
  const auto start = std::chrono::steady_clock::now();
  for (int t = 0; t < 100000; ++t) sim.step();
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() / 1e5;
  INFO(us << " µs per step");
  CHECK(us < 10);
}

TEST_CASE("pen_simulator: the behaviour's probabilities are those of the actions it takes", "[pen_simulator][policy]") {
  pen_simulator sim(3);
  std::size_t rule = 0, taken_rule = 0, cooling = 0;
  const int steps = 60000;
  for (int t = 0; t < steps; ++t) {
    double total = 0.0;
    for (std::size_t a = 0; a < pen_simulator::action_count; ++a) total += sim.behaviour_probability(static_cast<pen_action>(a));
    REQUIRE(total == Approx(1.0));
    const pen_action expected = sim.rule_action();
    const bool cools = sim.cooling();
    const double mu_rule = sim.behaviour_probability(expected);
    sim.step();
    if (cools) {
      ++cooling;
      REQUIRE(sim.action_kind() == pen_action::stop);
      continue;
    }
    REQUIRE(mu_rule > 0.9);
    ++rule;
    taken_rule += sim.action_kind() == expected;
  }
  // Not cooling, the rule's action comes with 1 − p + p/7 (the rule never says stop).
  const double p = pen_options{}.random_action_probability;
  CHECK(static_cast<double>(taken_rule) / static_cast<double>(rule) == Approx(1.0 - p + p / 7).margin(0.003));
  CHECK(cooling > 0);
}

TEST_CASE("pen_simulator: a forced action is taken, and a reseeded copy continues from the same state with other noise",
          "[pen_simulator][policy]") {
  pen_simulator sim(5);
  for (int t = 0; t < 300; ++t) sim.step();
  pen_simulator a = sim, b = sim, c = sim;
  a.step(pen_action::turn_left);
  CHECK(a.action_kind() == pen_action::turn_left);
  CHECK(a.action() == a.action_commands(pen_action::turn_left));
  CHECK(a.pose().heading != sim.pose().heading);
  b.reseed(11);
  c.reseed(11);
  for (int t = 0; t < 50; ++t) {
    b.step(pen_action::forward);
    c.step(pen_action::forward);
  }
  CHECK(b.save_state() == c.save_state());  // the same seed: the same roll-out
  pen_simulator d = sim;
  d.reseed(12);
  for (int t = 0; t < 50; ++t) d.step(pen_action::forward);
  CHECK(d.sensors() != b.sensors());  // other noise
  CHECK(d.step_count() == b.step_count());
}
