#include "nexting/critterbot/adapter.hpp"
#include "nexting/critterbot/wide_horde.hpp"
#include "nexting/distributed/shards.hpp"
#include "nexting/critterbot/pen_simulator.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <set>

using namespace nexting;
namespace cb = nexting::critterbot;

TEST_CASE("the Critterbot layout gives the paper's n = 6065 and 457 active features", "[adapter]") {
  tile_coder coder = cb::make_tile_coder(3);
  CHECK(coder.dimension() == cb::paper_feature_count);
  CHECK(coder.active_count() == cb::paper_active_count);
  CHECK(coder.input_count() == cb::sensor_count);
  CHECK_FALSE(coder.hashed());

  std::size_t tiles = 0, active = 0;
  for (const tiling_spec& spec : cb::paper_layout()) {
    tiles += spec.tile_count();
    active += spec.active_count();
  }
  CHECK(tiles + 1 == 6065);  // + the bias
  CHECK(active + 1 == 457);

  // Every observation activates exactly 457 features, the bias among them.
  Eigen::VectorXd raw(cb::sensor_count);
  for (double level : {0.0, 0.37, 1.0}) {
    for (std::size_t s = 0; s < cb::sensor_count; ++s) raw[s] = cb::sensors()[s].lo + level * (cb::sensors()[s].hi - cb::sensors()[s].lo);
    const sparse_features phi = coder.encode(raw);
    CHECK(phi.active_count() == 457);
    CHECK(phi.contains(6064));
  }
}

TEST_CASE("skip tilings pair ring neighbours, wrapping around", "[adapter]") {
  const auto layout = cb::paper_layout();
  // IRDistance skip(0): (0,1), (1,2), ..., (9,0); skip(1): (0,2), ..., (8,0), (9,1).
  const tiling_spec& skip0 = layout[2];
  const tiling_spec& skip1 = layout[3];
  REQUIRE(skip0.type == tiling_spec::kind::joint);
  REQUIRE(skip0.units() == 10);
  CHECK(skip0.inputs[18] == 9);
  CHECK(skip0.inputs[19] == 0);
  CHECK(skip1.inputs[0] == 0);
  CHECK(skip1.inputs[1] == 2);
  CHECK(skip1.inputs[19] == 1);
  // Thermal: 8 sensors with (8, 2) strip tilings, the one change from the paper's table.
  CHECK(layout[10].inputs.front() == cb::index::thermal);
  CHECK(layout[10].tilings == 2);
  CHECK(layout[10].resolution == 8);
}

TEST_CASE("the paper's horde: 2160 GVFs at four timescales plus the power GVF", "[adapter]") {
  const auto targets = cb::choose_feature_targets(cb::paper_feature_count, 5);
  REQUIRE(targets.size() == 487);
  CHECK(std::set<std::size_t>(targets.begin(), targets.end()).size() == 487);  // no repeats
  CHECK(*std::max_element(targets.begin(), targets.end()) < 6064);              // never the bias
  CHECK(targets == cb::choose_feature_targets(cb::paper_feature_count, 5));     // deterministic
  CHECK(targets != cb::choose_feature_targets(cb::paper_feature_count, 6));

  const cb::nexting_horde with_power = cb::make_paper_horde(targets);
  CHECK(cb::make_paper_horde(targets, false).size() == 2160);
  CHECK(with_power.size() == 2161);
  CHECK(cb::paper_gvf_count == 2160);
  CHECK(with_power.trace_groups().size() == 5);  // four γ and the state-dependent one, all with λ = 0.9
  for (const trace_group& group : with_power.trace_groups()) CHECK(group.lambda == 0.9);

  // The index helpers agree with what the horde computes.
  const tile_coder coder = cb::make_tile_coder(5);
  Eigen::VectorXd unit = Eigen::VectorXd::LinSpaced(cb::sensor_count, 0.0, 1.0);
  unit[cb::index::light] = 0.5;  // no light saturated
  const sparse_features phi = tile_coder(coder).encode(unit);
  Eigen::VectorXd r, gammas;
  with_power.evaluate(observation{unit, phi}, r, gammas);
  CHECK(r[cb::sensor_gvf(7, 2)] == unit[7]);
  CHECK(r[cb::feature_gvf(10, 3)] == (phi.contains(targets[10]) ? 1.0 : 0.0));
  CHECK(gammas[with_power.group_of()[cb::sensor_gvf(7, 3)]] == 0.9875);
  CHECK(gammas[with_power.group_of()[cb::feature_gvf(3, 1)]] == 0.8);
  CHECK(gammas[with_power.group_of()[cb::power_gvf]] == 0.95);
  CHECK(cb::paper_td_lambda().alpha == Approx(0.1 / 457));
}

TEST_CASE("section 6: motor power and the light-saturation gamma", "[adapter]") {
  Eigen::VectorXd unit = Eigen::VectorXd::Constant(cb::sensor_count, 0.5);
  const sparse_features phi(10);
  // Voltage +25 (unit 1), -25 (unit 0) and 0 (unit 0.5); currents 255, 127.5, 255.
  unit[cb::index::motor_voltage + 0] = 1.0;
  unit[cb::index::motor_voltage + 1] = 0.0;
  unit[cb::index::motor_current + 0] = 1.0;
  unit[cb::index::motor_current + 1] = 0.5;
  unit[cb::index::motor_current + 2] = 1.0;
  CHECK(cb::motor_power{}(observation{unit, phi}) == Approx(1.5));
  CHECK(cb::light_saturation_gamma{}(observation{unit, phi}) == 0.95);
  unit[cb::index::light + 2] = 1.0;
  CHECK(cb::light_saturation_gamma{}(observation{unit, phi}) == 0.1);
}

TEST_CASE("the paper's coder scales raw sensor limits to [0, 1] and counts clamps", "[adapter][errors]") {
  tile_coder coder = cb::make_tile_coder(4);
  Eigen::VectorXd raw(cb::sensor_count);
  for (std::size_t s = 0; s < cb::sensor_count; ++s) raw[s] = cb::sensors()[s].lo;
  raw[cb::index::thermal] = 65535;          // the top of its range
  raw[cb::index::accel] = 0.0;              // the middle of ±2048
  raw[cb::index::light] = 2000;             // above 1023: clamped
  raw[cb::index::motor_voltage] = -30;      // below -25: clamped
  sparse_features phi;
  coder.encode(raw, phi);
  const Eigen::VectorXd& unit = coder.scaled();
  CHECK(unit[0] == 0.0);
  CHECK(unit[cb::index::thermal] == 1.0);
  CHECK(unit[cb::index::accel] == Approx(2048.0 / 4095.0));
  CHECK(unit[cb::index::light] == 1.0);
  CHECK(unit[cb::index::motor_voltage] == 0.0);
  CHECK(coder.clamp_counts()[cb::index::light] == 1);
  CHECK(coder.clamp_counts()[cb::index::motor_voltage] == 1);
  CHECK(coder.clamp_counts()[cb::index::thermal] == 0);

  const Eigen::VectorXd before = unit;
  raw[cb::index::mag + 1] = std::nan("");
  CHECK_THROWS_WITH(coder.encode(raw, phi), Catch::Contains("input 32 is not finite"));
  CHECK(coder.scaled() == before);
  CHECK(coder.clamp_counts()[cb::index::light] == 1);  // unchanged by the rejected call
  CHECK_THROWS_WITH(coder.encode(Eigen::VectorXd::Zero(52), phi), Catch::Contains("has 52 inputs, expected 53"));
  CHECK_THROWS_WITH(cb::make_tile_coder(1, std::vector<input_range>(52)), Catch::Contains("got 52 input ranges"));
}

TEST_CASE("the paper's pipeline: the coder, the 2161 questions and a bank that fits them", "[adapter][pipeline]") {
  cb::nexting_pipeline<float> p = cb::make_paper_pipeline<float>(3);
  CHECK(p.coder().dimension() == cb::paper_feature_count);
  CHECK(p.learner().size() == cb::paper_gvf_count + 1);
  CHECK(p.learner().group_count() == 5);
  Eigen::VectorXd raw(cb::sensor_count);
  for (std::size_t s = 0; s < cb::sensor_count; ++s) raw[s] = 0.5 * (cb::sensors()[s].lo + cb::sensors()[s].hi);
  p.start(raw);
  raw[cb::index::light + 1] = 1023;  // saturated: the power GVF's γ_{t+1} is 0.1
  p.step(raw);
  CHECK(p.cumulants()[cb::sensor_gvf(cb::index::light + 1, 2)] == 1.0f);  // the scaled reading
  CHECK(p.next_gammas()[p.learner().group_of(cb::power_gvf)] == Approx(0.1f));
  CHECK(p.features().active_count() == cb::paper_active_count);
  CHECK(cb::make_paper_pipeline<double>(3, cb::sensor_ranges(), false).learner().size() == cb::paper_gvf_count);
}

TEST_CASE("missing sensor readings: an error naming the sensor and step, or held and counted",
          "[critterbot][errors]") {
  namespace cb = nexting::critterbot;
  Eigen::VectorXd raw = Eigen::VectorXd::Constant(cb::sensor_count, 5.0);
  cb::missing_values strict;
  strict.apply(raw, 0);
  raw[cb::index::light + 2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(strict.apply(raw, 17), Catch::Contains("sensor Light2 is not finite (nan) at step 17"));
  CHECK(std::isnan(raw[cb::index::light + 2]));  // nothing changed

  cb::missing_values hold(cb::missing_policy::hold);
  Eigen::VectorXd first = Eigen::VectorXd::Constant(cb::sensor_count, 5.0);
  first[0] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(hold.apply(first, 0), Catch::Contains("IRDistance0 is not finite (inf) at step 0 and has no earlier"));
  first[0] = 7.0;
  hold.apply(first, 0);
  Eigen::VectorXd next = Eigen::VectorXd::Constant(cb::sensor_count, 6.0);
  next[0] = std::numeric_limits<double>::quiet_NaN();
  hold.apply(next, 1);
  CHECK(next[0] == 7.0);
  CHECK(next[1] == 6.0);
  CHECK(hold.held_counts()[0] == 1);
  CHECK(hold.held_counts()[1] == 0);
  cb::missing_values copy(cb::missing_policy::hold);
  copy.restore(hold.last(), hold.held_counts());
  next[0] = std::numeric_limits<double>::quiet_NaN();
  copy.apply(next, 2);
  CHECK(next[0] == 7.0);
  CHECK(copy.held_counts()[0] == 2);
}


TEST_CASE("measure_ranges: each sensor's span in the readings, or its limits where it never changes",
          "[adapter][errors]") {
  Eigen::MatrixXd rows = Eigen::MatrixXd::Constant(4, cb::sensor_count, 3.0);
  rows.col(cb::index::thermal) << 14700, 14750, 14690, 14720;
  rows(2, cb::index::light) = std::numeric_limits<double>::quiet_NaN();  // ignored
  rows.col(cb::index::light) << 10, 20, 0, 5;
  rows(2, cb::index::light) = std::numeric_limits<double>::infinity();
  const cb::measured_ranges m = cb::measure_ranges(rows);
  CHECK(m.measured_from[cb::index::thermal]);
  CHECK(m.ranges[cb::index::thermal].lo == 14690);
  CHECK(m.ranges[cb::index::thermal].hi == 14750);
  CHECK(m.ranges[cb::index::light].lo == 5);   // the infinite reading left out
  CHECK(m.ranges[cb::index::light].hi == 20);
  CHECK_FALSE(m.measured_from[0]);             // constant: keeps its limits
  CHECK(m.ranges[0].lo == cb::sensors()[0].lo);
  CHECK(m.ranges[0].hi == cb::sensors()[0].hi);
  // A coder over them scales Thermal's span to [0, 1]: the middle reading is 0.5.
  tile_coder coder = cb::make_tile_coder(1, m.ranges);
  Eigen::VectorXd x = rows.row(0).transpose();
  x[cb::index::light] = 10;
  x[cb::index::thermal] = 14720;
  coder.encode(x);
  CHECK(coder.scaled()[cb::index::thermal] == Approx(0.5));
  CHECK_THROWS_WITH(cb::measure_ranges(Eigen::MatrixXd::Zero(3, 52)), Catch::Contains("52 columns, expected one per sensor"));
}

TEST_CASE("the wide Horde asks the paper's kinds of questions at many timescales, one block per trace", "[adapter][shards]") {
  const auto gammas = nexting::critterbot::wide_gammas(5);
  REQUIRE(gammas.size() == 5);
  CHECK(gammas.front() == 0.0);
  CHECK(gammas.back() == Approx(0.999));
  CHECK(std::is_sorted(gammas.begin(), gammas.end()));
  const std::size_t per = nexting::critterbot::sensor_count + nexting::critterbot::paper_feature_count;
  CHECK(nexting::critterbot::wide_timescales_for(1'000'000) == 164);  // 164 × 6118 ≥ 10^6 > 163 × 6118
  const auto whole = nexting::critterbot::make_wide_horde(5);
  CHECK(whole.size() == 5 * per);
  REQUIRE(whole.trace_groups().size() == 5);
  for (std::size_t i = 0; i < whole.size(); ++i) REQUIRE(whole.group_of()[i] == i / per);  // contiguous blocks
  const auto cut = nexting::critterbot::make_wide_horde(5, 2 * per + 10);
  CHECK(cut.size() == 2 * per + 10);
  CHECK(cut.trace_groups().size() == 3);
  // Shards of it cut at the blocks' edges.
  const auto ranges = nexting::distributed::shard_ranges(whole.group_of(), 5);
  for (std::size_t r = 0; r < 5; ++r) CHECK(ranges[r].first == r * per);
  CHECK_THROWS_WITH(nexting::critterbot::wide_gammas(0), Catch::Contains("timescales must be > 0"));
}
