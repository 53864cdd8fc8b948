// critterbot_nexting: the nexting experiment of Modayil, White & Sutton (2012).
//
// Each 100 ms step: read the 53 Critterbot sensors (from the pen simulator or a replayed log),
// normalise them, tile-code them into φ (n = 6065, 457 active), compute the cumulants and γ of the
// paper's 2160 GVFs plus section 6's power GVF, and take one TD(λ) step of all of them. The run folder
// it writes holds everything the offline analysis needs (see docs/experiment.md).

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/crtrlog.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/io/npy.hpp>
#include <nexting/nexting.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "analysis.hpp"
#include "checkpointing.hpp"
#include "cli.hpp"
#include "run_report.hpp"

namespace cb = nexting::critterbot;
using clock_type = std::chrono::steady_clock;

namespace critterbot_nexting {

/// Where the raw sensor readings come from.
class source {
 public:
  virtual ~source() = default;
  /// The next 53 raw readings and the action taken to reach them; false when there are no more.
  virtual bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) = 0;
  /// How many more observations there are (after the first), or -1 for no limit.
  virtual long remaining() const = 0;
  virtual std::string describe() const = 0;
  /// Where the source is, for a checkpoint, and going back there.
  virtual std::string save_state() const = 0;
  virtual void restore_state(const std::string& state) = 0;
};

class simulator_source : public source {
 public:
  explicit simulator_source(std::uint64_t seed) : sim_(seed) {}
  bool next(Eigen::VectorXd& raw, Eigen::Vector3d& action) override {
    if (started_) sim_.step();
    started_ = true;
    raw = sim_.sensors();
    for (int m = 0; m < 3; ++m) action[m] = sim_.action()[m];
    return true;
  }
  long remaining() const override { return -1; }
  std::string describe() const override { return "pen simulator"; }
  std::string save_state() const override { return sim_.save_state(); }
  void restore_state(const std::string& state) override {
    sim_.restore_state(state);
    started_ = true;
  }

 private:
  cb::pen_simulator sim_;
  bool started_ = false;
};

/// A .crtrlog log resampled to 10 Hz. Samples before every sensor has had a first reading are skipped;
/// later gaps hold the last reading (the resampler counts them). A gap over 1 s is an error, or with
/// hold_long_gaps is held cut to 1 s.
class log_source : public source {
 public:
  log_source(const std::string& path, bool skip_malformed, bool hold_long_gaps) : path_(path) {
    cb::crtrlog_options options;
    options.skip_malformed = skip_malformed;
    const cb::crtrlog log = cb::read_crtrlog(path, options);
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
    return s.str();
  }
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
  std::string path_;
  cb::resampled_log resampled_;
  Eigen::Index next_ = 0, skipped_ = 0;
  std::size_t skipped_lines_ = 0;
};

/// A progress bar on stderr with steps/s and the time left; plain lines when stderr is not a terminal.
class progress_bar {
 public:
  progress_bar(long total, bool enabled) : total_(total), enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}
  void update(long done) {
    if (!enabled_) return;
    const auto now = clock_type::now();
    if (done < total_ && now - last_ < std::chrono::milliseconds(tty_ ? 200 : 10000)) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double rate = done / std::max(seconds, 1e-9), eta = (total_ - done) / std::max(rate, 1e-9);
    const int width = 30, filled = static_cast<int>(width * done / total_);
    std::fprintf(stderr, "%s[%s%s] %3ld%% %ld/%ld steps  %.0f steps/s  ETA %s%s", tty_ ? "\r" : "",
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), 100 * done / total_, done,
                 total_, rate, format_duration(eta).c_str(), tty_ ? "" : "\n");
    if (done == total_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  long total_;
  bool enabled_, tty_;
  clock_type::time_point start_ = clock_type::now(), last_{};
};

/// A new folder below `out` named by the date and time, with -2, -3, ... when runs start in the same
/// second. The folder is made here (mkdir fails if it exists), so two runs never claim the same one.
std::filesystem::path new_timestamped_folder(const std::filesystem::path& out) {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::filesystem::create_directories(out);
  for (int k = 1;; ++k) {
    const std::filesystem::path folder = out / (k == 1 ? std::string(text) : std::string(text) + "-" + std::to_string(k));
    if (std::filesystem::create_directory(folder)) return folder;
  }
}

// --- Ctrl-C and SIGTERM: the loop stops at a step boundary and the run folder is left whole -----------

/// The signal that asked the run to stop (SIGINT or SIGTERM), 0 while none has; only the handler sets it.
volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int signal) {
  if (stop_signal != 0) {  // a second one: stop at once (signal and raise are async-signal-safe)
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  stop_signal = signal;
}

/// While the loop runs, SIGINT and SIGTERM only set stop_signal (a signal ignored at start stays ignored).
class stop_signals {
 public:
  stop_signals() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    for (int k = 0; k < 2; ++k) {
      sigaction(signals_[k], nullptr, &previous_[k]);
      if (previous_[k].sa_handler != SIG_IGN) sigaction(signals_[k], &action, nullptr);
    }
  }
  /// From here on a signal ends the program at once, as before the loop.
  void restore() {
    for (int k = 0; k < 2; ++k) sigaction(signals_[k], &previous_[k], nullptr);
  }
  ~stop_signals() { restore(); }

 private:
  int signals_[2] = {SIGINT, SIGTERM};
  struct sigaction previous_[2] {};
};

/// Runs a program with these arguments, without a shell (a folder name may hold quotes or spaces); true
/// when it exits with 0.
bool run_program(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// The four row files a checkpoint covers, in the order of its section "files".
inline const char* const row_file_names[4] = {"sensors.npy", "actions.npy", "predictions.npy", "power.npy"};

template <class Scalar>
int run(const options& opt, const nexting::io::checkpoint* resume, run_identity identity) {
  stop_signals signals;
  std::unique_ptr<source> input;
  if (opt.log.empty())
    input = std::make_unique<simulator_source>(opt.seed);
  else
    input = std::make_unique<log_source>(opt.log, opt.skip_malformed, opt.hold_long_gaps);
  if (!resume) identity = new_run_identity(opt);  // after the log is read: its errors name it first
  long steps = opt.steps;
  if (input->remaining() >= 0) {
    if (!opt.steps_given || input->remaining() < steps) steps = input->remaining();
    nexting::require(steps > 0, opt.log, ": the log has no step to learn from");
  }

  // The experiment: tile coder, the 2160 + 1 questions and their learner bank.
  nexting::runtime_tile_coder coder = cb::make_tile_coder(opt.seed);
  const std::vector<std::size_t> targets = cb::choose_feature_targets(coder.dimension(), opt.seed);
  const cb::nexting_horde questions = cb::make_paper_horde(targets);
  nexting::learner_bank<Scalar> bank = questions.template make_bank<Scalar>(cb::paper_td_lambda());
  const std::vector<std::size_t> recorded = recorded_gvfs();  // all sensor GVFs and the power GVF
  const nexting::io::checkpoint_header layout{
      nexting::io::checkpoint_format_version, sizeof(Scalar), bank.size(), bank.feature_dimension(),
      nexting::io::fnv1a(experiment_identity(opt, coder, targets, bank.size()))};
  run_state resumed;
  if (resume) {
    resume->require_header(layout);
    resumed = run_state::decode(resume->section("run"));
    // steps_done == steps: killed after its last checkpoint; the loop is skipped and the files are finished.
    nexting::require(static_cast<long>(resumed.steps_done) <= steps, "--resume: the run has done ",
                             resumed.steps_done, " steps already, more than --steps ", steps);
  }

  const std::filesystem::path folder =
      resume ? std::filesystem::path(opt.resume)
             : opt.name.empty() ? new_timestamped_folder(opt.out) : std::filesystem::path(opt.out) / opt.name;
  if (resume) {
    // The row files must hold the rows this checkpoint was saved with, checked before any is cut back.
    nexting::io::byte_reader in(resume->section("files"), "checkpoint section 'files'");
    const std::size_t widths[4] = {cb::sensor_count, 3, recorded.size(), 2}, extra_rows[4] = {1, 0, 1, 0};
    for (std::size_t k = 0; k < 4; ++k) {
      const std::string name = in.get_string(64, "a file name");
      const auto rows = in.get<std::uint64_t>("the rows"), hash = in.get<std::uint64_t>("the rows' hash");
      const std::string path = (folder / row_file_names[k]).string();
      nexting::require(name == row_file_names[k] && rows == resumed.steps_done + extra_rows[k],
                               "checkpoint section 'files' is inconsistent at ", row_file_names[k]);
      const std::uint64_t found = k == 2 ? nexting::io::npy_row_writer<float>::prefix_hash(path, widths[k], rows)
                                         : nexting::io::npy_row_writer<double>::prefix_hash(path, widths[k], rows);
      nexting::require(found == hash, "--resume: ", path, ": its first ", rows,
                               " rows are not the rows this checkpoint was saved with (a file of another run, or "
                               "edited); nothing was changed");
    }
    in.finish();
  } else {
    // A fresh run never mixes its files with an earlier run's.
    for (const char* held : {identity_file_name, "manifest.json", checkpoint_file_name})
      nexting::require(!std::filesystem::exists(folder / held), folder.string(), " already holds a run (",
                               held, "): continue it with --resume ", folder.string(),
                               ", or choose another --name");
  }
  std::filesystem::create_directories(folder);
  if (!resume) write_file_atomically(folder / identity_file_name, identity.json());
  if (resume) {
    remove_temporaries(folder);  // left by a kill during a save
    // The run is not complete again until it ends: an old manifest would not match the files meanwhile.
    std::error_code error;
    std::filesystem::remove(folder / "manifest.json", error);
    nexting::require(!error, "cannot remove ", (folder / "manifest.json").string(), " (", error.message(), ")");
  }
  std::printf("critterbot_nexting %s: %s, %ld steps (%s of robot time)%s\n", NEXTING_VERSION_STRING,
              input->describe().c_str(), steps, format_duration(steps * 0.1).c_str(),
              opt.realtime ? ", paced at 10 Hz" : "");
  std::printf("  n = %zu features, %zu active, %zu GVFs in %zu traces, %s; run folder %s\n", coder.dimension(),
              coder.active_count(), bank.size(), bank.group_count(), opt.use_double ? "double" : "float",
              folder.string().c_str());

  // Fresh files, or a resumed run's cut back to the rows of its checkpoint.
  const auto open = [&](auto element, const char* name, std::size_t width, std::size_t rows_done) {
    using writer = nexting::io::npy_row_writer<decltype(element)>;
    const std::string path = (folder / name).string();
    return resume ? writer(path, width, rows_done) : writer(path, width);
  };
  const std::size_t done = resumed.steps_done;
  auto sensor_file = open(double{}, "sensors.npy", cb::sensor_count, done + 1);
  auto action_file = open(double{}, "actions.npy", 3, done);
  auto prediction_file = open(float{}, "predictions.npy", recorded.size(), done + 1);
  auto power_file = open(double{}, "power.npy", 2, done);

  cb::normaliser normalise;
  cb::missing_values missing(opt.hold_missing ? cb::missing_policy::hold : cb::missing_policy::error);
  Eigen::VectorXd raw(cb::sensor_count), unit(cb::sensor_count);
  Eigen::Vector3d action;
  nexting::sparse_features phi, phi_next;
  typename nexting::learner_bank<Scalar>::vector r, gammas;
  std::vector<float> row(recorded.size(), 0.0f);
  std::vector<float> step_us;
  step_us.reserve(static_cast<std::size_t>(steps));
  light_tracker light(steps);

  if (resume) {
    bank.restore_state(resume->section("bank"));
    input->restore_state(resume->section("source"));
    normalise.restore_clamp_counts(resumed.clamped);
    missing.restore(Eigen::Map<const Eigen::VectorXd>(resumed.last_reading.data(),
                                                      static_cast<Eigen::Index>(resumed.last_reading.size())),
                    resumed.held);
    phi.reset(coder.dimension());
    phi.assign(resumed.phi.begin(), resumed.phi.end());
    step_us = resumed.step_us;
    light.restore(std::move(resumed.light), resumed.light_predictions);
    std::printf("  resumed from %s after %llu steps\n", (folder / checkpoint_file_name).string().c_str(),
                static_cast<unsigned long long>(done));
    if (static_cast<long>(done) == steps)
      std::printf("  the run had done all its steps: writing the files that follow them and the manifest\n");
  } else {
    input->next(raw, action);
    missing.apply(raw, 0);
    normalise.normalise(raw, unit);
    coder.encode(unit, phi);
    sensor_file.append(raw.data());
    prediction_file.append(row.data());  // v_0 = 0: θ starts at zero
    light.observe(unit, row);
  }
  const auto save_checkpoint = [&](long steps_done, long overruns_so_far) {
    for (auto* file : {&sensor_file, &action_file, &power_file}) file->flush();
    prediction_file.flush();  // the files hold every row the checkpoint names before it is renamed in
    run_state state;
    state.steps_done = static_cast<std::uint64_t>(steps_done);
    state.phi.assign(phi.begin(), phi.end());
    state.clamped = normalise.clamp_counts();
    state.last_reading.assign(missing.last().data(), missing.last().data() + missing.last().size());
    state.held = missing.held_counts();
    state.overruns = static_cast<std::uint64_t>(overruns_so_far);
    state.step_us = step_us;
    state.light = light.light();
    for (std::size_t k = 0; k < 4; ++k) state.light_predictions[k] = light.predictions(k);
    nexting::io::byte_writer files;
    const auto record = [&](const char* name, const auto& file) {
      files.put_string(name);
      files.put<std::uint64_t>(file.rows());
      files.put<std::uint64_t>(file.content_hash());
    };
    record(row_file_names[0], sensor_file);
    record(row_file_names[1], action_file);
    record(row_file_names[2], prediction_file);
    record(row_file_names[3], power_file);
    nexting::io::checkpoint c(layout);
    c.set("identity", identity.encode());
    c.set("files", std::move(files.bytes()));
    c.set("options", encode_options(opt));
    c.set("bank", bank.save_state());
    c.set("source", input->save_state());
    c.set("run", state.encode());
    c.save((folder / checkpoint_file_name).string());
  };

  std::unique_ptr<online_analysis<Scalar>> analysis;
  if (resume && opt.analyze)
    std::printf("  (no evaluation: it needs the whole run in one process; a resumed run is not evaluated)\n");
  if (opt.analyze && !resume && steps < minimum_evaluation_steps)
    std::printf("  (no evaluation: it needs at least %ld steps, two 5-minute windows and the 8-s return's horizon)\n",
                minimum_evaluation_steps);
  if (opt.analyze && !resume && steps >= minimum_evaluation_steps) {
    analysis = std::make_unique<online_analysis<Scalar>>(questions, coder.dimension());
    analysis->first_observation(unit);
  }

  progress_bar bar(steps, opt.progress);
  const auto start = clock_type::now();
  long overruns = static_cast<long>(resumed.overruns);
  for (long t = static_cast<long>(done); t < steps; ++t) {
    if (stop_signal != 0 || !input->next(raw, action)) break;
    const auto before = clock_type::now();
    missing.apply(raw, static_cast<std::uint64_t>(t + 1));
    normalise.normalise(raw, unit);
    coder.encode(unit, phi_next);
    questions.evaluate(nexting::observation{unit, phi_next}, r, gammas);
    const auto evaluated = clock_type::now();
    if (analysis) analysis->before_step(bank, phi, phi_next, r, gammas, unit);  // not part of the step's time
    const auto learning = clock_type::now();
    bank.step(phi, phi_next, r, gammas);
    const auto after = clock_type::now();
    step_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>((evaluated - before) + (after - learning)).count()));

    for (std::size_t k = 0; k < recorded.size(); ++k) row[k] = static_cast<float>(bank.predictions()[recorded[k]]);
    sensor_file.append(raw.data());
    action_file.append(action.data());
    prediction_file.append(row.data());
    const double power[2] = {static_cast<double>(r[cb::power_gvf]),
                             static_cast<double>(gammas[bank.group_of(cb::power_gvf)])};
    power_file.append(power);
    light.observe(unit, row);
    std::swap(phi, phi_next);
    bar.update(t + 1);
    if (opt.checkpoint_every > 0 && ((t + 1) % opt.checkpoint_every == 0 || t + 1 == steps))
      save_checkpoint(t + 1, overruns);
    if (opt.realtime) {
      const auto deadline = start + std::chrono::milliseconds(100) * (t + 1);
      if (clock_type::now() > deadline) ++overruns;
      std::this_thread::sleep_until(deadline);
    }
  }
  const double wall = std::chrono::duration<double>(clock_type::now() - start).count();
  signals.restore();
  const int stopped_by = stop_signal;  // a signal from here on ends the program at once
  const long reached = static_cast<long>(step_us.size());
  if (stopped_by != 0) save_checkpoint(reached, overruns);  // so that --resume can go on from here
  for (auto* file : {&sensor_file, &action_file, &power_file}) file->finish();
  prediction_file.finish();

  // Final weights, P × n, float32, one GVF at a time so the bank is not copied whole.
  {
    nexting::io::npy_row_writer<float> weight_file((folder / "weights.npy").string(), bank.feature_dimension());
    std::vector<float> weight_row(bank.feature_dimension());
    for (std::size_t i = 0; i < bank.size(); ++i) {
      const auto theta = bank.weights(i);
      for (std::size_t j = 0; j < bank.feature_dimension(); ++j)
        weight_row[j] = static_cast<float>(theta[static_cast<Eigen::Index>(j)]);
      weight_file.append(weight_row.data());
    }
    weight_file.finish();
  }
  nexting::io::write_npy((folder / "step_times_us.npy").string(), step_us, {step_us.size()});
  evaluation results;
  if (stopped_by != 0) analysis.reset();  // it needs the whole run
  if (analysis) {
    std::filesystem::create_directories(folder / "analysis");
    analysis->write(folder / "analysis");
    if (opt.progress) std::fprintf(stderr, "evaluating: returns, the offline optimum (equation 5), learning curves...\n");
    results = evaluate_run(folder / "analysis", *analysis, coder, questions, bank);
  }

  run_summary summary;
  summary.steps = static_cast<long>(step_us.size());
  summary.wall_seconds = wall;
  summary.step_us = step_us;
  summary.peak_rss_mb = peak_rss_mb();
  summary.realtime = opt.realtime;
  summary.overruns = overruns;
  summary.clamped = normalise.clamp_counts();
  summary.held = missing.held_counts();
  summary.light = light.evaluate();
  if (stopped_by != 0) summary.interrupted_by = stopped_by == SIGINT ? "SIGINT" : "SIGTERM";
  std::string text = format_summary(summary, folder);
  if (analysis) {
    write_evaluation_json(folder / "analysis" / "summary.json", results);
    text += "  Evaluation (report.md):\n" + format_evaluation(results, false);
    bool figures = false;
#ifdef NEXTING_FIGURES_SCRIPT
    figures = run_program({"python3", NEXTING_FIGURES_SCRIPT, folder.string()});
    if (!figures)
      std::fprintf(stderr, "critterbot_nexting: the figures were not made (python3 %s '%s' failed)\n",
                   NEXTING_FIGURES_SCRIPT, folder.string().c_str());
#endif
    write_report(folder, results, text, figures);
  }
  write_file_atomically(folder / "summary.txt", text);
  write_manifest(folder, opt, identity, input->describe(), coder, bank, targets, recorded, summary);  // last
  std::fputs(text.c_str(), stdout);
  if (stopped_by == 0) return 0;
  std::fprintf(stderr,
               "\ncritterbot_nexting: stopped by %s after %ld of %ld steps; the run folder is whole and its "
               "manifest says 'interrupted'.\nTo go on: critterbot_nexting --resume %s\n",
               summary.interrupted_by.c_str(), reached, steps, folder.string().c_str());
  return 128 + stopped_by;  // as a shell reports a program ended by the signal
}

}  // namespace critterbot_nexting

int main(int argc, char** argv) {
  using namespace critterbot_nexting;
  options opt;
  if (const std::optional<int> exit_code = parse(argc, argv, opt)) return *exit_code;
  try {
    if (!opt.resume.empty()) {
      const nexting::io::checkpoint resume = read_run_checkpoint(opt.resume);
      opt = resumed_options(opt, resume);
      const run_identity identity = read_run_identity(opt.resume);
      require_same_run(identity, run_identity::decode(resume.section("identity")), opt.resume);
      return opt.use_double ? run<double>(opt, &resume, identity) : run<float>(opt, &resume, identity);
    }
    return opt.use_double ? run<double>(opt, nullptr, {}) : run<float>(opt, nullptr, {});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\ncritterbot_nexting: error: %s\n", e.what());
    return 1;
  }
}
