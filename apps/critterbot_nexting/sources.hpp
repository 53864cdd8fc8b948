#pragma once
// Where the main job's raw sensor readings come from: the pen simulator, or a .crtrlog log resampled to
// 10 Hz. Each can say where it is, for a checkpoint, and go back there.

#include <Eigen/Core>
#include <array>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/crtrlog.hpp>
#include <nexting/critterbot/live_stream.hpp>
#include <nexting/critterbot/pen_policies.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/core/check.hpp>
#include <nexting/gvf/policy.hpp>
#include <nexting/io/binary.hpp>
#include <nexting/io/files.hpp>
#include <random>
#include <sstream>
#include <string>

namespace critterbot_nexting {

namespace cb = nexting::critterbot;

/// Where the raw sensor readings come from.
class source {
 public:
  virtual ~source() = default;
  /// The next 53 raw readings and the action taken to reach them; false when there are no more.
  virtual bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) = 0;
  /// How many more observations there are (after the first), or -1 for no limit.
  virtual long remaining() const = 0;
  virtual std::string describe() const = 0;
  /// What the source met during the run, for the summary (empty: nothing to say).
  virtual std::string report() const { return ""; }
  /// Whether save_state can say where the source is (a live robot cannot).
  virtual bool resumable() const { return true; }
  /// Whether the source ended because it was lost (a live robot that stayed out of reach), not because
  /// it had no more data or the run was stopped.
  virtual bool lost() const { return false; }
  /// Where the source is, for a checkpoint, and going back there.
  virtual std::string save_state() const = 0;
  virtual void restore_state(const std::string& state) = 0;
};

class simulator_source : public source {
 public:
  explicit simulator_source(std::uint64_t seed) : sim_(seed) {}
  bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) override {
    if (started_) {
      for (std::size_t a = 0; a < cb::pen_simulator::action_count; ++a)  // μ(·|s_t), before the step
        mu_[a] = sim_.behaviour_probability(static_cast<cb::pen_action>(a));
      sim_.step();
    }
    started_ = true;
    raw = sim_.sensors();
    for (int m = 0; m < 3; ++m) action[m] = sim_.action()[m];
    return true;
  }
  long remaining() const override { return -1; }
  std::string describe() const override { return "pen simulator"; }
  /// The simulator, at the state of the last observation (for the off-policy Horde's truth).
  const cb::pen_simulator& simulator() const { return sim_; }
  /// The action the behaviour took to reach the last observation, with its probability μ(a_t|s_t).
  nexting::behaviour_action last_action() const {
    const auto a = static_cast<std::size_t>(sim_.action_kind());
    return {a, mu_[a]};
  }
  std::string save_state() const override { return sim_.save_state(); }
  void restore_state(const std::string& state) override {
    sim_.restore_state(state);
    started_ = true;
  }

 private:
  cb::pen_simulator sim_;
  bool started_ = false;
  std::array<double, cb::pen_simulator::action_count> mu_{};
};

/// A .crtrlog log resampled to 10 Hz. Samples before every sensor has had a first reading are skipped;
/// later gaps hold the last reading (the resampler counts them). A gap over 1 s is an error, or with
/// hold_long_gaps is held cut to 1 s.
class log_source : public source {
 public:
  /// The log is read once, from one open (a pipe or FIFO too), and hashed as read; stop_requested ends a
  /// read that a signal interrupts (a FIFO that waits for its writer).
  log_source(const std::string& path, bool skip_malformed, bool hold_long_gaps,
             const std::function<bool()>& stop_requested = [] { return false; })
      : path_(path) {
    cb::crtrlog_options options;
    options.skip_malformed = skip_malformed;
    std::error_code error;
    regular_file_ = std::filesystem::is_regular_file(path, error);
    nexting::io::read_once_buffer bytes(path, stop_requested, "crtrlog file");
    std::istream text(&bytes);
    const cb::crtrlog log = cb::parse_crtrlog(text, path, options);  // read to its end: the hash is the file's
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(bytes.fnv1a()));
    content_fnv1a_ = hash;
    skipped_lines_ = log.skipped_lines;
    for (const std::string& reason : log.skip_reasons) std::fprintf(stderr, "skipped: %s\n", reason.c_str());
    cb::resample_options resampling;
    if (hold_long_gaps) resampling.long_gaps = cb::long_gap_policy::hold;
    resampled_ = cb::resample_10hz(cb::to_sensors(log), resampling);
    const Eigen::Index rows = resampled_.values.rows();
    while (next_ < rows && !resampled_.values.row(next_).allFinite()) ++next_;
    skipped_ = next_;
    nexting::require(next_ < rows, path, ": no 100 ms sample has a reading of every sensor");
  }
  bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) override {
    if (next_ >= resampled_.values.rows()) return false;
    raw = resampled_.values.row(next_++).transpose();
    action = raw.segment<3>(cb::index::last_action);  // a log records the last action among its sensors
    return true;
  }
  long remaining() const override { return static_cast<long>(resampled_.values.rows() - next_) - 1; }
  std::string describe() const override {
    std::ostringstream s;
    s << "log " << path_ << " (" << resampled_.values.rows() << " samples at 10 Hz, " << skipped_
      << " leading samples skipped before every sensor had a reading, " << resampled_.empty_bins << " empty bins, "
      << skipped_lines_ << " malformed lines skipped";
    if (resampled_.long_gaps > 0)
      s << ", " << resampled_.long_gaps << " long gap" << (resampled_.long_gaps == 1 ? "" : "s") << " cut to 1000 ms ("
        << static_cast<long long>(resampled_.cut_ms) << " ms left out)";
    s << ")";
    if (!regular_file_) s << ", not a regular file: read once, so the run cannot be resumed";
    return s.str();
  }
  /// A pipe or FIFO cannot be read again from where a checkpoint was: only a regular file can be resumed.
  bool resumable() const override { return regular_file_; }
  /// FNV-1a of the log's bytes as they were read, 16 hex digits (the run's identity keeps it).
  const std::string& content_fnv1a() const { return content_fnv1a_; }
  std::string save_state() const override { return std::to_string(next_); }
  void restore_state(const std::string& state) override {
    const long long next = std::stoll(state);
    nexting::require(next > skipped_ && next <= resampled_.values.rows(), path_,
                             ": the checkpoint's log position ", next, " is outside the log");
    next_ = static_cast<Eigen::Index>(next);
  }
  const cb::resampled_log& log() const { return resampled_; }
  Eigen::Index skipped() const { return skipped_; }

 private:
  std::string path_, content_fnv1a_;
  bool regular_file_ = true;
  cb::resampled_log resampled_;
  Eigen::Index next_ = 0, skipped_ = 0;
  std::size_t skipped_lines_ = 0;
};

/// A live robot, or pen_server, over the Disco protocol: its observations at 10 Hz (cb::live_stream). A
/// new connection, or a gap of over 1 s, starts a new 100 ms grid: the step in progress is dropped and
/// learning goes on from the next one. It ends when the robot stays out of reach for the
/// link's give_up_after, or a signal asks the run to stop. A live robot cannot go back, so it is not
/// checkpointed.
class live_source : public source {
 public:
  /// drive: send, at each step, the pen's behaviour's action (the wall-following rule with exploration p,
  /// random draws from `seed`; stop while the overheating flag is on) as a CritterControlDrop.
  live_source(cb::link_options options, cb::robot_clock clock, bool drive = false, std::uint64_t seed = 1)
      : stream_(std::move(options), clock), drive_(drive), rng_(seed) {}

  /// The action is the one taken to reach the observation: under drive, the command sent after the one
  /// before (the robot reports its motors' commands in the readings, which may differ); otherwise, or
  /// where none could be sent, the robot's own, from the drop's motor commands.
  bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) override {
    if (!stream_.next(sample_)) return false;
    raw = sample_.sensors;
    action = raw.segment<3>(cb::index::last_action);
    if (sent_) {
      action = *sent_;
    } else if (drive_ && started_) {
      ++not_sent_;
    }
    started_ = true;
    if (drive_) sent_ = send_behaviour_action(raw);
    return true;
  }
  long remaining() const override { return -1; }
  std::string describe() const override {
    const cb::link_options& o = stream_.link().options();
    return "live robot at " + o.host + ":" + std::to_string(o.port) + " (Disco protocol, " +
           (stream_.clock() == cb::robot_clock::drop ? "binned on the drops' clock" : "binned on their arrival") + ")";
  }
  std::string report() const override {
    const cb::link_counters& c = stream_.link().counters();
    const cb::live_resampler& resampler = stream_.resampler();
    std::ostringstream s;
    s << "  Live link: " << c.states << " state drops, " << c.controls_sent << " control drops sent, " << c.connections << " connection(s), " << c.failed_connects
      << " failed connection attempts, " << c.closed_by_robot << " closed by the robot, " << c.timeouts
      << " timed out, " << c.framing_errors << " lost their framing; " << c.bad_size_drops
      << " drops of the wrong size and " << c.other_drops << " of another name skipped; "
      << static_cast<long long>(c.seconds_without_data * 1000) << " ms without data; " << resampler.empty_bins()
      << " empty 100 ms bins held, " << resampler.restarts() << " new grids, " << stream_.missing_readings()
      << " -1 readings taken as missing, " << stream_.incomplete_samples()
      << " samples skipped before every sensor had a reading";
    if (drive_)
      s << "; " << not_sent_ << " steps whose command could not be sent (their actions are the robot's own)";
    if (c.stalls > 0) {
      s << "; this process stalled " << c.stalls << " time(s) (stopped or busy, not reading), "
        << static_cast<long long>(c.seconds_stalled * 1000) << " ms in all";
      if (stream_.clock() == cb::robot_clock::arrival)  // the drops that queued meanwhile came at once
        s << ": binned on their arrival, about " << static_cast<long long>(c.seconds_stalled * 10)
          << " steps of the robot's data were lost";
    }
    if (stream_.link().gave_up()) s << "; gave up: nothing from the robot for " << stream_.link().options().give_up_after.count() << " ms";
    if (!c.last_fault.empty()) s << "; last fault: " << c.last_fault;
    s << "\n";
    return s.str();
  }
  bool resumable() const override { return false; }
  /// The stream ended because the link gave up on the robot, not on a stop signal.
  bool lost() const override { return stream_.link().gave_up(); }
  std::string save_state() const override {
    throw nexting::invalid_input("a live robot cannot be checkpointed: it cannot go back to where the checkpoint was");
  }
  void restore_state(const std::string&) override { save_state(); }

 private:
  /// The command sent, or nothing where it could not be.
  std::optional<Eigen::Vector3d> send_behaviour_action(const Eigen::VectorXd& raw) {
    const cb::pen_options pen;
    const cb::exploring_rule behaviour{pen.random_action_probability, pen};
    const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
    const cb::pen_action a = raw[cb::index::overheating_flag] != 0.0 ? cb::pen_action::stop : behaviour.sample(raw, u);
    cb::disco::critter_control control;
    const auto commands = cb::pen_simulator::action_commands(a, pen);
    for (std::size_t m = 0; m < 3; ++m) control.command[m] = static_cast<std::int32_t>(commands[m]);
    // Not connected: the robot follows its own behaviour meanwhile.
    if (!stream_.link().send(control)) return std::nullopt;
    return Eigen::Vector3d(control.command[0], control.command[1], control.command[2]);
  }

  cb::live_stream stream_;
  cb::live_stream::sample sample_;
  bool drive_, started_ = false;
  std::optional<Eigen::Vector3d> sent_;  // the command sent after the last observation
  std::uint64_t not_sent_ = 0;
  std::mt19937_64 rng_;
};

/// The tile coder's input ranges measured from a .crtrlog log (--ranges-from), over its samples at 10 Hz;
/// a long gap in it only holds the readings, as the ranges need nothing else.
inline cb::measured_ranges ranges_from_log(const std::string& path, bool skip_malformed) {
  cb::crtrlog_options options;
  options.skip_malformed = skip_malformed;
  cb::resample_options resampling;
  resampling.long_gaps = cb::long_gap_policy::hold;
  nexting::io::read_once_buffer bytes(path, {}, "crtrlog file");  // a FIFO too
  std::istream text(&bytes);
  const cb::resampled_log log = cb::resample_10hz(cb::to_sensors(cb::parse_crtrlog(text, path, options)), resampling);
  nexting::require(log.values.rows() > 0, path, ": no sample to measure the ranges from");
  return cb::measure_ranges(log.values);
}

}  // namespace critterbot_nexting
