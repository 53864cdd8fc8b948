#pragma once
// The log reader's 10 Hz rule (crtrlog.hpp's resample_10hz) for a live stream of observations: sample k
// takes, per value, the last non-missing (non-NaN) one in [t0 + 100k, t0 + 100(k + 1)) ms, and holds the
// previous sample's where the bin has none (NaN while it never had one). A sample is complete when the first observation of a later bin arrives. A stream that starts
// again (a new connection, or the robot's clock going back) starts a new grid, and a gap longer than
// max_gap_ms starts one too instead of holding the readings over it: learning pauses during a gap.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/crtrlog.hpp"

namespace nexting::critterbot {

class live_resampler {
 public:
  explicit live_resampler(double max_gap_ms = 1000.0) : max_gap_ms_(max_gap_ms) {
    detail::require(std::isfinite(max_gap_ms) && max_gap_ms >= resample_period_ms,
                    "live_resampler: max_gap_ms must be at least ", resample_period_ms, ", got ", max_gap_ms);
  }

  /// An observation at time_ms (finite), NaN where a value is missing; appends the samples it completes to
  /// `ready` (usually none or one).
  void add(double time_ms, const Eigen::VectorXd& x, std::vector<Eigen::VectorXd>& ready) {
    detail::require(std::isfinite(time_ms), "live_resampler: time ", time_ms, " is not finite");
    detail::require(!started_ || x.size() == last_.size(), "live_resampler: an observation has ", x.size(),
                    " values, expected ", last_.size());
    if (!started_ || time_ms < last_time_ || time_ms - last_time_ > max_gap_ms_) {
      if (started_) ++restarts_;
      start(time_ms, x);
      return;
    }
    last_time_ = time_ms;
    const auto bin = static_cast<std::int64_t>(std::floor((time_ms - t0_) / resample_period_ms));
    if (bin > bin_) {
      ready.push_back(last_);
      for (std::int64_t k = bin_ + 1; k < bin; ++k) {  // bins without an observation hold
        ready.push_back(last_);
        ++empty_bins_;
      }
      bin_ = bin;
    }
    take(x);
  }

  /// The next observation starts a new grid (a new connection).
  void restart() {
    if (started_) ++restarts_;
    started_ = false;
  }

  std::uint64_t empty_bins() const { return empty_bins_; }
  std::uint64_t restarts() const { return restarts_; }

 private:
  void start(double time_ms, const Eigen::VectorXd& x) {
    started_ = true;
    t0_ = last_time_ = time_ms;
    bin_ = 0;
    last_ = Eigen::VectorXd::Constant(x.size(), std::numeric_limits<double>::quiet_NaN());
    take(x);
  }
  /// The later value wins where it is not missing; a missing one holds what the sample had.
  void take(const Eigen::VectorXd& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (!std::isnan(x[i])) last_[i] = x[i];
  }

  double max_gap_ms_;
  bool started_ = false;
  double t0_ = 0.0, last_time_ = 0.0;
  std::int64_t bin_ = 0;
  Eigen::VectorXd last_;
  std::uint64_t empty_bins_ = 0, restarts_ = 0;
};

}  // namespace nexting::critterbot
