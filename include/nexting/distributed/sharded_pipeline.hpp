#pragma once
// A Horde sharded over the ranks of an MPI communicator. Each rank learns a contiguous range of the GVFs
// (shards.hpp) as a pipeline of its own, over horde::subset: GVFs are independent given φ, so each learns
// exactly as in one process, bit for bit. A step's input is tiny: rank 0's observation (and the
// behaviour's action) is broadcast, and every rank tile-codes it itself, since recomputing φ is cheaper
// than sending it. Predictions, TD errors and weights reach rank 0 only when they are gathered.
// Needs MPI (<mpi.h>); the rest of the library does not.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/distributed/agreement.hpp"
#include "nexting/distributed/shards.hpp"
#include "nexting/gvf/policy.hpp"

namespace nexting::distributed {

/// What one rank has sent and waited for: the figures of docs/scale-out.md.
struct communication_counts {
  std::uint64_t broadcasts = 0, broadcast_bytes = 0, gathers = 0, gather_bytes = 0;
  double broadcast_seconds = 0.0, agreement_seconds = 0.0, gather_seconds = 0.0;
};

/// `Pipeline` is this rank's pipeline (pipeline<Coder, Horde, learner_bank<...>>), made by
/// make(horde_subset) from its range of the whole Horde. Every call below is collective: each rank makes
/// it, in the same order.
template <class Pipeline>
class sharded_pipeline {
 public:
  using scalar_type = typename Pipeline::scalar_type;
  using vector = Eigen::Matrix<scalar_type, Eigen::Dynamic, 1>;

  template <class Horde, class Make>
  sharded_pipeline(MPI_Comm comm, const Horde& whole, Make&& make) : comm_(comm) {
    check_mpi(MPI_Comm_rank(comm, &rank_), "MPI_Comm_rank");
    check_mpi(MPI_Comm_size(comm, &ranks_), "MPI_Comm_size");
    ranges_ = shard_ranges(whole.group_of(), static_cast<std::size_t>(ranks_));
    sensor_count_ = whole.sensor_count();
    const gvf_range mine = range();
    local_.emplace(make(whole.subset(mine.first, mine.last)));
    buffer_.resize(header + sensor_count_);
  }

  int rank() const noexcept { return rank_; }
  int ranks() const noexcept { return ranks_; }
  /// P, the GVFs of the whole Horde.
  std::size_t size() const noexcept { return ranges_.back().last; }
  /// The GVFs this rank learns, and those of every rank.
  gvf_range range() const { return ranges_[static_cast<std::size_t>(rank_)]; }
  const std::vector<gvf_range>& ranges() const noexcept { return ranges_; }
  /// This rank's pipeline: its GVF k is the whole Horde's GVF range().first + k.
  const Pipeline& local() const { return *local_; }
  Pipeline& local() { return *local_; }
  const communication_counts& counts() const noexcept { return counts_; }

  /// The first observation, as given on rank 0 (the others' x0 is not read).
  void start(const Eigen::Ref<const Eigen::VectorXd>& x0) {
    const auto x = broadcast(x0, nullptr);
    agree([&] { local_->start(x); });
  }
  /// One step to rank 0's x_{t+1}, on-policy.
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next) {
    const auto x = broadcast(x_next, nullptr);
    agree([&] { local_->step(x); });
  }
  /// One step to rank 0's x_{t+1} with the action the behaviour took (rank 0's), off-policy.
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next, const behaviour_action& taken) {
    behaviour_action a = taken;
    const auto x = broadcast(x_next, &a);
    agree([&] { local_->step(x, a); });
  }

  /// Every GVF's prediction v_{t+1} in the whole Horde's order, at rank 0 (elsewhere `out` is left as it is).
  void gather_predictions(vector& out) { gather(local_->predictions(), out); }
  /// The predictions of the GVFs `gvfs` (whole-Horde indices, in any order, repeats allowed) as out[j]
  /// for gvfs[j], at rank 0: each rank sends only those it owns. What a run records every k steps.
  void gather_predictions(const std::vector<std::size_t>& gvfs, vector& out) {
    const gvf_range mine = range();
    std::vector<scalar_type> sent;
    std::vector<int> counts(ranges_.size(), 0);
    for (std::size_t gvf : gvfs) {
      detail::require(gvf < size(), "sharded_pipeline: GVF ", gvf, " is out of range for ", size(), " GVFs");
      const std::size_t owner = owner_of(gvf);
      ++counts[owner];
      if (owner == static_cast<std::size_t>(rank_)) sent.push_back(local_->predictions()[static_cast<Eigen::Index>(gvf - mine.first)]);
    }
    std::vector<int> offsets(ranges_.size(), 0);
    for (std::size_t r = 1; r < ranges_.size(); ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
    std::vector<scalar_type> received(rank_ == 0 ? gvfs.size() : 0);
    timed(counts_.gather_seconds, [&] {
      check_mpi(MPI_Gatherv(sent.data(), static_cast<int>(sent.size()), mpi_type(), received.data(), counts.data(),
                            offsets.data(), mpi_type(), 0, comm_),
                "MPI_Gatherv (predictions)");
    });
    ++counts_.gathers;
    counts_.gather_bytes += sent.size() * sizeof(scalar_type);
    if (rank_ != 0) return;
    out.resize(static_cast<Eigen::Index>(gvfs.size()));
    for (std::size_t j = 0; j < gvfs.size(); ++j)  // each rank's values came in the order of gvfs
      out[static_cast<Eigen::Index>(j)] = received[static_cast<std::size_t>(offsets[owner_of(gvfs[j])]++)];
  }
  /// Every GVF's TD error δ_t, at rank 0.
  void gather_td_errors(vector& out) { gather(local_->learner().td_errors(), out); }
  /// The true weights θ^i of GVFs [first, last) as rows of `out` (last − first × n), at rank 0: each
  /// rank sends the rows it owns. Gather a large Horde in blocks, so that rank 0 never holds it whole.
  void gather_weights(std::size_t first, std::size_t last, Eigen::Matrix<scalar_type, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& out) {
    detail::require(first <= last && last <= size(), "sharded_pipeline: weights [", first, ", ", last,
                    ") are out of range for ", size(), " GVFs");
    const std::size_t n = local_->learner().feature_dimension();
    const gvf_range mine = range();
    const std::size_t lo = std::max(first, mine.first), hi = std::max(lo, std::min(last, mine.last));
    std::vector<scalar_type> rows((hi - lo) * n);
    for (std::size_t i = lo; i < hi; ++i) {
      const auto theta = local_->learner().weights(i - mine.first);
      for (std::size_t k = 0; k < n; ++k) rows[(i - lo) * n + k] = theta[static_cast<Eigen::Index>(k)];
    }
    if (rank_ == 0) out.resize(static_cast<Eigen::Index>(last - first), static_cast<Eigen::Index>(n));
    gather_rows(rows.data(), first, last, n, out.data());
  }

 private:
  static constexpr std::size_t header = 3;  // the observation's size, the action, μ

  /// The rank whose range holds GVF i.
  std::size_t owner_of(std::size_t i) const {
    const auto after = std::upper_bound(ranges_.begin(), ranges_.end(), i,
                                        [](std::size_t gvf, const gvf_range& r) { return gvf < r.last; });
    return static_cast<std::size_t>(after - ranges_.begin());
  }
  static MPI_Datatype mpi_type() { return sizeof(scalar_type) == sizeof(float) ? MPI_FLOAT : MPI_DOUBLE; }
  static int count_of(std::size_t n) {
    detail::require(n <= static_cast<std::size_t>(std::numeric_limits<int>::max()),
                    "sharded_pipeline: ", n, " values are more than one MPI message holds; gather fewer at a time");
    return static_cast<int>(n);
  }
  template <class F>
  static void timed(double& seconds, F&& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  /// Rank 0's observation (and action) to every rank in one message. An observation of the wrong size
  /// still goes out, as its size alone, so that every rank refuses it alike.
  Eigen::Map<const Eigen::VectorXd> broadcast(const Eigen::Ref<const Eigen::VectorXd>& x, behaviour_action* taken) {
    if (rank_ == 0) {
      buffer_[0] = static_cast<double>(x.size());
      buffer_[1] = taken ? static_cast<double>(taken->action) : 0.0;
      buffer_[2] = taken ? taken->probability : 0.0;
      if (static_cast<std::size_t>(x.size()) == sensor_count_)
        for (std::size_t k = 0; k < sensor_count_; ++k) buffer_[header + k] = x[static_cast<Eigen::Index>(k)];
    }
    timed(counts_.broadcast_seconds, [&] {
      check_mpi(MPI_Bcast(buffer_.data(), count_of(buffer_.size()), MPI_DOUBLE, 0, comm_), "MPI_Bcast (observation)");
    });
    ++counts_.broadcasts;
    if (rank_ == 0) counts_.broadcast_bytes += buffer_.size() * sizeof(double);
    detail::require(buffer_[0] == static_cast<double>(sensor_count_), "sharded_pipeline: the observation has ",
                    buffer_[0], " readings, expected ", sensor_count_);
    if (taken) *taken = {static_cast<std::size_t>(buffer_[1]), buffer_[2]};
    return {buffer_.data() + header, static_cast<Eigen::Index>(sensor_count_)};
  }

  /// Runs this rank's part of a step, then agrees with the others on how it went: where every rank
  /// refused it (a bad observation: each checks the same values), each rethrows its own error, its state
  /// unchanged; where only some did, every rank throws shard_error naming the first that refused.
  template <class F>
  void agree(F&& part) {
    const outcome o = run_and_agree(comm_, part, &counts_.agreement_seconds);
    if (o) return;
    if (o.failures == ranks_) std::rethrow_exception(o.mine);
    throw shard_error("sharded_pipeline: rank " + std::to_string(o.lowest) + " refused the step (" + o.message +
                      ") and others took it: the shards are out of step; restore a checkpoint on every rank");
  }

  /// This rank's values (its range of the whole, in order) to rank 0's `out`.
  void gather(const vector& mine, vector& out) {
    if (rank_ == 0) out.resize(static_cast<Eigen::Index>(size()));
    gather_rows(mine.data(), 0, size(), 1, out.data());
  }

  /// Rows [first, last) of the whole, `width` values each, to rank 0's `out`: each rank sends `mine`, the
  /// rows of its range among them, in order.
  void gather_rows(const scalar_type* mine, std::size_t first, std::size_t last, std::size_t width, scalar_type* out) {
    std::vector<int> counts, offsets;
    for (const gvf_range& r : ranges_) {
      const std::size_t a = std::max(first, r.first), b = std::max(a, std::min(last, r.last));
      counts.push_back(count_of((b - a) * width));
      offsets.push_back(count_of((a - first) * width));
    }
    const int sent = counts[static_cast<std::size_t>(rank_)];
    timed(counts_.gather_seconds, [&] {
      check_mpi(MPI_Gatherv(mine, sent, mpi_type(), rank_ == 0 ? out : nullptr, counts.data(), offsets.data(),
                            mpi_type(), 0, comm_),
                "MPI_Gatherv");
    });
    ++counts_.gathers;
    counts_.gather_bytes += static_cast<std::size_t>(sent) * sizeof(scalar_type);
  }

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  std::vector<gvf_range> ranges_;
  std::size_t sensor_count_ = 0;
  std::optional<Pipeline> local_;
  std::vector<double> buffer_;  // the broadcast: a header, then the observation
  communication_counts counts_;
};

}  // namespace nexting::distributed
