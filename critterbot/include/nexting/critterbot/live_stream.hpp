#pragma once
// A live robot's observations at 10 Hz: robot_link's 100 Hz state drops, binned into 100 ms steps by one
// of two clocks and resampled by the log reader's rule (live_resampler). Each sample is the last drop of
// its step: the paper's 53 readings (the last action from the drop's motor commands, disco::to_sensors)
// and all 91 labelled fields. A new connection starts a new grid, so the step in progress then is dropped.
// A -1 in a sensor that cannot be negative is a missing reading, as the log reader (crtrlog.hpp) takes it:
// the bin's last non-missing reading is taken, and samples before every sensor has had one are skipped.
// The log reader's other rule, a column's leading -1s, is not needed here: those are RLPark's logger
// writing -1 before the first drop arrives, and every drop holds the robot's own readings.
// Used by critterbot_nexting --connect and by Python's nexting.critterbot.connect.

#include <Eigen/Core>
#include <chrono>
#include <limits>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "nexting/critterbot/disco.hpp"
#include "nexting/critterbot/live_resampler.hpp"
#include "nexting/critterbot/robot_link.hpp"

namespace nexting::critterbot {

/// Which clock bins a live robot's drops into 10 Hz samples.
enum class robot_clock {
  arrival,  ///< this computer's clock when each drop arrives (what RLPark does)
  drop,     ///< the drop's own Time slot (pen_server's simulated time: the same samples whatever the timing)
};

class live_stream {
 public:
  struct sample {
    Eigen::VectorXd sensors;           // the 53 readings, sensors() order
    std::vector<std::int32_t> fields;  // the 91 fields, disco::state_labels() order
  };

  live_stream(link_options options, robot_clock clock) : link_(std::move(options)), clock_(clock) {}

  /// The next 10 Hz sample; false once the link gives up (or is asked to stop).
  bool next(sample& out) {
    disco::critter_state state;
    robot_link::clock::time_point at;
    while (true) {
      while (!ready_.empty() && !ready_.front().head(static_cast<Eigen::Index>(sensor_count)).allFinite()) {
        ready_.pop_front();
        ++incomplete_samples_;
      }
      if (!ready_.empty()) break;
      if (!link_.next_state(state, at)) return false;
      if (link_.reconnected()) resampler_.restart();
      if (!origin_) origin_ = at;
      const double ms = clock_ == robot_clock::drop
                            ? 1000.0 * state.time_seconds + state.time_microseconds / 1000.0
                            : std::chrono::duration<double, std::milli>(at - *origin_).count();
      // The readings and the fields are resampled together, so that a sample's fields are its drop's.
      Eigen::VectorXd x = disco::to_sensors(state);
      mark_missing(x);
      const std::vector<std::int32_t> fields = disco::labelled_values(state);
      Eigen::VectorXd both(x.size() + static_cast<Eigen::Index>(fields.size()));
      both.head(x.size()) = x;
      for (std::size_t k = 0; k < fields.size(); ++k) both[x.size() + static_cast<Eigen::Index>(k)] = fields[k];
      resampler_.add(ms, both, completed_);
      for (auto& s : completed_) ready_.push_back(std::move(s));
      completed_.clear();
    }
    const Eigen::VectorXd& both = ready_.front();
    const auto n = static_cast<Eigen::Index>(sensor_count);
    out.sensors = both.head(n);
    out.fields.resize(static_cast<std::size_t>(both.size() - n));
    for (std::size_t k = 0; k < out.fields.size(); ++k)
      out.fields[k] = static_cast<std::int32_t>(both[n + static_cast<Eigen::Index>(k)]);
    ready_.pop_front();
    return true;
  }

  robot_link& link() { return link_; }
  const robot_link& link() const { return link_; }
  const live_resampler& resampler() const { return resampler_; }
  robot_clock clock() const { return clock_; }
  /// How many -1 readings were taken as missing, and how many samples were skipped because some sensor had
  /// had no reading yet (since the connection began).
  std::uint64_t missing_readings() const { return missing_readings_; }
  std::uint64_t incomplete_samples() const { return incomplete_samples_; }

 private:
  robot_link link_;
  robot_clock clock_;
  live_resampler resampler_;
  std::vector<Eigen::VectorXd> completed_;
  std::deque<Eigen::VectorXd> ready_;
  std::optional<robot_link::clock::time_point> origin_;
  std::uint64_t missing_readings_ = 0, incomplete_samples_ = 0;

  /// A -1 where a sensor cannot be negative, as NaN (crtrlog.hpp's to_sensors does the same).
  void mark_missing(Eigen::VectorXd& x) {
    for (std::size_t k = 0; k < sensor_count; ++k) {
      double& v = x[static_cast<Eigen::Index>(k)];
      if (v == -1.0 && sensors()[k].lo >= 0.0) {
        v = std::numeric_limits<double>::quiet_NaN();
        ++missing_readings_;
      }
    }
  }
};

}  // namespace nexting::critterbot
