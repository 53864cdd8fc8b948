// The sharded Horde against one process, run under mpirun with 1, 2 and 3 ranks (tests/CMakeLists.txt):
// over 2,000 steps of the pen simulator, every learner's gathered predictions and TD errors (every 100
// steps and at the end) and its weights (at the end) equal those of one pipeline over the whole Horde,
// bit for bit. Rank 0 runs that pipeline beside its shard. Also: a bad observation is refused on every
// rank alike, with nothing changed. Prints every mismatch and exits 1 if there was one.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_policies.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/distributed/sharded_pipeline.hpp>
#include <nexting/nexting.hpp>

namespace cb = nexting::critterbot;
namespace nd = nexting::distributed;

namespace {

using on_question = nexting::gvf<nexting::scaled_sensor_cumulant>;
using feature_question = nexting::gvf<nexting::feature_cumulant>;
using off_question = nexting::gvf<nexting::scaled_sensor_cumulant, nexting::constant_gamma,
                                  nexting::target_policy<cb::exploring_rule>>;
using test_horde = nexting::horde<on_question, feature_question, off_question>;

/// Sensor and feature questions at three timescales, interleaved, and an off-policy group: 5 trace
/// groups, so that the shards' cuts fall inside groups as well as between them.
test_horde make_horde(double lambda) {
  test_horde h(cb::sensor_count, cb::paper_feature_count);
  for (std::size_t s = 0; s < cb::sensor_count; s += 2)
    for (double gamma : {0.0, 0.8, 0.95}) h.add(on_question{{s}, {gamma}, lambda});
  for (std::size_t f = 0; f < cb::paper_feature_count; f += 97)
    for (double gamma : {0.8, 0.95}) h.add(feature_question{{f}, {gamma}, lambda});
  for (std::size_t s = cb::index::light; s < cb::index::light + 4; ++s)
    h.add(off_question{{s}, {0.9}, lambda, {"explore", cb::exploring_rule{0.5}}});
  return h;
}

int failures = 0;
void expect(bool ok, const std::string& what) {
  if (ok) return;
  ++failures;
  std::printf("MISMATCH: %s\n", what.c_str());
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(typename V::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

template <class Scalar, class Learner>
void check(const char* name, Learner params, double lambda) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const test_horde whole = make_horde(lambda);
  const auto make = [&](test_horde questions) {
    return nexting::make_pipeline<Scalar>(cb::make_tile_coder(1), std::move(questions), params);
  };
  nd::sharded_pipeline<decltype(make(whole))> sharded(MPI_COMM_WORLD, whole, make);
  std::optional<decltype(make(whole))> single;
  if (rank == 0) single.emplace(make(whole));

  cb::pen_simulator sim(7);
  sharded.start(sim.sensors());
  if (single) single->start(sim.sensors());
  typename decltype(sharded)::vector gathered;
  for (int t = 1; t <= 2000; ++t) {
    std::array<double, cb::pen_simulator::action_count> mu{};  // μ(·|s_t), before the step
    for (std::size_t k = 0; k < mu.size(); ++k) mu[k] = sim.behaviour_probability(static_cast<cb::pen_action>(k));
    sim.step();
    const auto taken_kind = static_cast<std::size_t>(sim.action_kind());
    const nexting::behaviour_action taken{taken_kind, mu[taken_kind]};
    sharded.step(sim.sensors(), taken);
    if (single) single->step(sim.sensors(), taken);
    if (t % 100 == 0) {
      sharded.gather_predictions(gathered);
      if (single) expect(same_bits(gathered, single->predictions()), std::string(name) + ": predictions at step " + std::to_string(t));
      sharded.gather_td_errors(gathered);
      if (single) expect(same_bits(gathered, single->learner().td_errors()), std::string(name) + ": TD errors at step " + std::to_string(t));
    }
  }
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
  for (std::size_t first = 0; first < whole.size(); first += 50) {  // in blocks, as a large Horde would be
    const std::size_t last = std::min(whole.size(), first + 50);
    sharded.gather_weights(first, last, rows);
    if (single)
      for (std::size_t i = first; i < last; ++i) {
        const auto theta = single->learner().weights(i);
        const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> row = rows.row(static_cast<Eigen::Index>(i - first)).transpose();
        expect(same_bits(row, theta), std::string(name) + ": weights of GVF " + std::to_string(i));
      }
  }

  // A bad observation: refused on every rank, with every shard unchanged.
  Eigen::VectorXd bad = sim.sensors();
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  bool refused = false;
  try {
    sharded.step(bad, {0, 0.5});
  } catch (const nexting::invalid_input&) {
    refused = true;
  }
  expect(refused, std::string(name) + ": a NaN reading is refused");
  sharded.gather_predictions(gathered);
  if (single) expect(same_bits(gathered, single->predictions()), std::string(name) + ": unchanged after the refusal");
  if (rank == 0)
    std::printf("%s on %d rank(s): GVFs %zu, this rank %zu-%zu, %llu broadcasts of %llu bytes in all\n", name,
                sharded.ranks(), sharded.size(), sharded.range().first, sharded.range().last,
                static_cast<unsigned long long>(sharded.counts().broadcasts),
                static_cast<unsigned long long>(sharded.counts().broadcast_bytes));
}

template <class L>
L with_steps(L params) {
  params.alpha = 0.1 / static_cast<double>(cb::paper_active_count);
  return params;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  try {
    check<float>("TD(lambda), float", with_steps(nexting::td_lambda{}), 0.9);
    check<double>("TD(lambda), double", with_steps(nexting::td_lambda{}), 0.9);
    check<float>("replacing TD(lambda)", with_steps(nexting::replacing_td_lambda{}), 0.9);
    check<float>("true-online TD(lambda)", with_steps(nexting::true_online_td_lambda{}), 0.9);
    nexting::gtd_lambda gtd = with_steps(nexting::gtd_lambda{});
    gtd.beta = 0.001;
    check<float>("GTD(lambda)", gtd, 0.9);
    nexting::tdc tdc = with_steps(nexting::tdc{});
    tdc.beta = 0.001;
    check<float>("TDC", tdc, 0.0);
  } catch (const std::exception& e) {
    std::printf("rank %d: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  int all = 0;
  MPI_Allreduce(&failures, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0) std::printf(all == 0 ? "sharded = one process, bit for bit\n" : "%d mismatches\n", all);
  MPI_Finalize();
  return all == 0 ? 0 : 1;
}
