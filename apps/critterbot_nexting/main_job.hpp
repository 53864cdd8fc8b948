// critterbot_nexting: the nexting experiment of Modayil, White & Sutton (2012).
//
// Each 100 ms step: read the 53 Critterbot sensors (from the pen simulator or a replayed log) and take
// one step of the paper's pipeline: tile-code them into φ (n = 6065, 457 active), compute the cumulants
// and γ of the 2160 GVFs plus section 6's power GVF, and learn all of them by TD(λ). The run folder it
// writes holds everything the offline analysis needs (see docs/experiment.md).
//
// run() reads as the job does: open (a fresh run, or resume one from its checkpoint), learn (the step
// loop), finish (the files after the loop), evaluate (the report), then the manifest. main_job() is the
// whole program from its arguments; the critterbot_nexting executable (main.cpp) and Python's
// python -m nexting (python/src/main_job.cpp) both call it, each with its own way to draw the figures.
#pragma once

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <optional>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/io/npy.hpp>
#include <nexting/nexting.hpp>
#include <string>
#include <thread>
#include <vector>

#include "analysis.hpp"
#include "checkpointing.hpp"
#include "cli.hpp"
#include "live_view.hpp"
#include "main_hooks.hpp"
#include "off_policy.hpp"
#include "run_control.hpp"
#include "run_folder_lock.hpp"
#include "run_report.hpp"
#include "sources.hpp"

namespace critterbot_nexting {

/// The four row files a checkpoint covers, in the order of its section "files".
inline const char* const row_file_names[4] = {"sensors.npy", "actions.npy", "predictions.npy", "power.npy"};

/// Everything one run holds while it goes: where it reads, what it learns, and what it writes.
template <class Scalar>
struct job {
  job(options o, run_identity id, std::unique_ptr<source> in, long n, std::vector<std::size_t> chosen,
      std::vector<std::size_t> kept, cb::nexting_pipeline<Scalar> p, nexting::io::checkpoint_header l)
      : opt(std::move(o)), identity(std::move(id)), input(std::move(in)), steps(n), targets(std::move(chosen)),
        recorded(std::move(kept)), pipeline(std::move(p)), layout(l),
        missing(opt.hold_missing ? cb::missing_policy::hold : cb::missing_policy::error), light(steps),
        row(recorded.size(), 0.0f) {}

  // Made by make_job:
  options opt;
  run_identity identity;
  std::unique_ptr<source> input;
  long steps = 0;
  std::vector<std::size_t> targets, recorded;
  cb::nexting_pipeline<Scalar> pipeline;
  nexting::io::checkpoint_header layout;
  cb::missing_values missing;
  light_tracker light;
  std::vector<float> row;  // the recorded predictions of one step
  // Filled in as the run opens and goes:
  std::filesystem::path folder;
  std::optional<run_folder_lock> lock;  // a fresh run's hold on its folder (a resumed run's: main_job's)
  long checkpointed_at = -1;            // the steps done at the last checkpoint saved, -1 before one
  folder_identity folder_id;            // the folder's device and inode, checked before each save by path
  nexting::io::npy_row_writer<double> sensor_file, action_file, power_file;
  nexting::io::npy_row_writer<float> prediction_file;
  Eigen::VectorXd raw = Eigen::VectorXd(cb::sensor_count);
  Eigen::Vector3d action = Eigen::Vector3d::Zero();
  std::vector<float> step_us;
  std::vector<double> seen_lo = std::vector<double>(cb::sensor_count, INFINITY),
                      seen_hi = std::vector<double>(cb::sensor_count, -INFINITY);
  long overruns = 0;
  std::unique_ptr<online_analysis<Scalar>> analysis;
  std::unique_ptr<off_policy_experiment<Scalar>> off_policy;  // with --off-policy (on the simulator)
  std::unique_ptr<live_view> view;                           // with --serve
};

/// The exit status of a live run whose robot stayed out of reach for --give-up-after.
inline constexpr int robot_lost_exit_code = 3;

/// How many sampled times the off-policy Horde's truth is computed at, before the last 30 minutes and again
/// within them.
inline constexpr std::size_t off_policy_samples = 400;

/// Checkpoints need a log that can be read again: throws, before the log is read, for a pipe or a FIFO.
inline void require_rereadable_log(const options& opt) {
  std::error_code error;
  nexting::require(opt.checkpoint_every == 0 || opt.log.empty() || !std::filesystem::exists(opt.log, error) ||
                       std::filesystem::is_regular_file(opt.log, error),
                   "--checkpoint-every: the log ", opt.log, " is not a regular file (a pipe or FIFO is read once), so "
                   "the run cannot be resumed and has no use for checkpoints; nothing was read");
}

/// The source, its step count, and the pipeline with its checkpoint layout: what open_run starts from.
template <class Scalar>
std::unique_ptr<job<Scalar>> make_job(const options& opt, bool resume, run_identity identity) {
  std::unique_ptr<source> input;
  if (!opt.connect.empty()) {
    cb::link_options link;
    link.host = opt.connect_host;
    link.port = opt.connect_port;
    link.stop_requested = [] { return stop_signal != 0; };
    link.give_up_after = std::chrono::milliseconds(static_cast<long long>(opt.give_up_after * 1000));
    input = std::make_unique<live_source>(link, opt.robot_clock_drop ? cb::robot_clock::drop : cb::robot_clock::arrival,
                                          opt.drive, opt.seed);
  } else if (opt.log.empty()) {
    input = std::make_unique<simulator_source>(opt.seed);
  } else {
    require_rereadable_log(opt);  // before a pipe is read, and so used up
    input = std::make_unique<log_source>(opt.log, opt.skip_malformed, opt.hold_long_gaps, [] { return stop_signal != 0; });
  }
  const std::string log_fnv1a = opt.log.empty() ? "" : static_cast<const log_source&>(*input).content_fnv1a();
  if (!resume) identity = new_run_identity(opt, log_fnv1a);  // after the log is read: its errors name it first
  nexting::require(!resume || log_fnv1a == identity.log_fnv1a, "--resume: the log ", opt.log,
                   " changed while it was read (FNV-1a ", identity.log_fnv1a, " when the run started, ", log_fnv1a,
                   " now); nothing was changed");
  nexting::require(opt.checkpoint_every == 0 || input->resumable(), "--checkpoint-every: ", input->describe(),
                   ": a run that cannot be resumed has no use for checkpoints");
  long steps = opt.steps;
  if (input->remaining() >= 0) {
    if (!opt.steps_given || input->remaining() < steps) steps = input->remaining();
    nexting::require(steps > 0, opt.log, ": the log has no step to learn from");
  }
  cb::nexting_pipeline<Scalar> pipeline =
      cb::make_paper_pipeline<Scalar>(opt.seed, opt.ranges.empty() ? cb::sensor_ranges() : opt.ranges);
  std::vector<std::size_t> targets = cb::choose_feature_targets(pipeline.coder().dimension(), opt.seed);
  const std::vector<std::size_t> recorded = recorded_gvfs();  // all sensor GVFs and the power GVF
  const nexting::io::checkpoint_header layout{
      nexting::io::checkpoint_format_version, sizeof(Scalar), pipeline.learner().size(), pipeline.coder().dimension(),
      nexting::io::fnv1a(experiment_identity(opt, pipeline.coder(), targets, pipeline.learner().size()))};
  return std::make_unique<job<Scalar>>(opt, std::move(identity), std::move(input), steps, std::move(targets), recorded,
                                       std::move(pipeline), layout);
}

/// Widens each sensor's seen range by the readings of one observation (for the manifest's share used).
inline void widen_seen(std::vector<double>& lo, std::vector<double>& hi, const Eigen::VectorXd& raw) {
  for (std::size_t s = 0; s < cb::sensor_count; ++s) {
    lo[s] = std::min(lo[s], raw[static_cast<Eigen::Index>(s)]);
    hi[s] = std::max(hi[s], raw[static_cast<Eigen::Index>(s)]);
  }
}

/// A row file that a checkpoint covers: its name, its row width, the rows the checkpoint was saved with,
/// and whether its rows are float32 (else float64).
struct covered_file {
  const char* name;
  std::size_t width, rows;
  bool float32;
};

/// Before a resumed run cuts its row files back: each must start with the rows its checkpoint was saved
/// with, as the checkpoint's section "files" lists them, in this order.
inline void check_row_files(const std::filesystem::path& folder, const nexting::io::checkpoint& resume,
                            const std::vector<covered_file>& files) {
  nexting::io::byte_reader in(resume.section("files"), "checkpoint section 'files'");
  for (const covered_file& f : files) {
    const std::string name = in.get_string(64, "a file name");
    const auto rows = in.get<std::uint64_t>("the rows"), hash = in.get<std::uint64_t>("the rows' hash");
    const std::string path = (folder / f.name).string();
    nexting::require(name == f.name && rows == f.rows, "checkpoint section 'files' is inconsistent at ", f.name);
    const std::uint64_t found = f.float32 ? nexting::io::npy_row_writer<float>::prefix_hash(path, f.width, rows)
                                          : nexting::io::npy_row_writer<double>::prefix_hash(path, f.width, rows);
    nexting::require(found == hash, "--resume: ", path, ": its first ", rows,
                     " rows are not the rows this checkpoint was saved with (a file of another run, or edited); "
                     "nothing was changed");
  }
  in.finish();
}

/// The steps a run folder's manifest says its run did, or -1 when it has no manifest. Throws when the
/// manifest cannot be read (it is written atomically, so it is whole or absent).
inline long manifest_steps(const std::filesystem::path& folder) {
  const std::filesystem::path path = folder / "manifest.json";
  std::error_code error;
  const auto status = std::filesystem::symlink_status(path, error);
  if (status.type() == std::filesystem::file_type::not_found) return -1;
  const auto refuse = [&](const std::string& why) {
    nexting::fail("--resume: ", path.string(), " ", why, ": the run's end cannot be checked against its checkpoint; "
                  "nothing was changed");
  };
  if (!std::filesystem::is_regular_file(status)) refuse("is not a regular file");  // a FIFO would block
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(std::string("cannot be opened (") + std::strerror(errno) + ")");
  try {
    const nlohmann::json steps = nlohmann::json::parse(in).at("steps");
    if (!steps.is_number_unsigned() || steps.get<std::uint64_t>() > 1'000'000'000'000ULL)
      refuse("has no valid step count (" + steps.dump() + ")");
    return static_cast<long>(steps.get<std::uint64_t>());
  } catch (const nlohmann::json::exception& e) {
    refuse(std::string("cannot be read (") + e.what() + ")");
  }
  return -1;
}

/// Whether a resumed run is finished already, and says so: all its steps done, the manifest written for
/// them, and the files that follow the loop there (else the resume writes them again from the checkpoint).
/// can_go_on: whether more --steps could be given (not when the log has ended).
inline bool finished_already(const std::filesystem::path& folder, long steps_done, long steps,
                             std::initializer_list<const char*> files_after_the_loop, bool can_go_on) {
  if (steps_done != steps || manifest_steps(folder) != steps) return false;
  for (const char* name : files_after_the_loop)
    if (!std::filesystem::exists(folder / name)) return false;
  std::printf("critterbot_nexting: %s is complete at %ld steps; nothing to do, nothing was changed%s\n",
              folder.string().c_str(), steps, can_go_on ? " (give --steps N to go on)" : " (its log has no more steps)");
  return true;
}

/// A resume never cuts a run back: throws when the folder's manifest says that its run went on past the
/// checkpoint (a checkpoint older than the run's end, as a run without one at its end left).
inline void require_latest_checkpoint(const std::filesystem::path& folder, std::uint64_t steps_done) {
  const long done = manifest_steps(folder);
  nexting::require(done <= static_cast<long>(steps_done), "--resume: ", (folder / "manifest.json").string(),
                   " says the run did ", done, " steps, but ", (folder / checkpoint_file_name).string(), " holds step ",
                   steps_done, ": resuming from it would cut the run back and lose steps ", steps_done + 1, "-", done,
                   "; nothing was changed");
}

/// A resumed run, its row files open: it is not complete again until it ends (an old manifest would not
/// match the files meanwhile), so its manifest goes, and its PID goes into run.lock. After every check and
/// every open that can fail, so that a resume that fails leaves the run as it was.
inline void take_over_resumed_folder(const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::remove(folder / "manifest.json", error);
  nexting::require(!error, "cannot remove ", (folder / "manifest.json").string(), " (", error.message(), ")");
  run_folder_lock::record_holder(folder);
}

/// Throws unless the folder (which may not exist yet) holds no run: a fresh run never mixes its files with
/// an earlier run's.
inline void require_fresh_folder(const std::filesystem::path& folder) {
  const bool resumable = std::filesystem::exists(folder / checkpoint_file_name);
  for (const char* held : {identity_file_name, "manifest.json", checkpoint_file_name})
    nexting::require(!std::filesystem::exists(folder / held), folder.string(), " already holds a run (", held, "): ",
                     resumable ? "continue it with --resume " + folder.string() + ", or " : std::string(),
                     "choose another --name");
}

/// A run's folder, ready for its row files: a fresh one below --out (never one that holds a run), locked
/// into `lock` and with its identity written; or, resumed, --resume's (locked by the caller), its row files
/// checked against the checkpoint's `files`, and the temporaries and the manifest of its last run removed.
inline std::filesystem::path prepare_run_folder(const options& opt, const run_identity& identity,
                                                const nexting::io::checkpoint* resume,
                                                const std::vector<covered_file>& files,
                                                std::optional<run_folder_lock>& lock) {
  const std::filesystem::path folder =
      resume ? std::filesystem::path(opt.resume)
             : opt.name.empty() ? new_timestamped_folder(opt.out) : std::filesystem::path(opt.out) / opt.name;
  if (resume) {
    require_latest_checkpoint(folder, run_state::decode(resume->section("run")).steps_done);
    check_row_files(folder, *resume, files);
    remove_temporaries(folder);  // left by a kill during a save
    return folder;  // its manifest is removed once the row files are open (remove_manifest)
  }
  // A fresh run never mixes its files with an earlier run's; under the lock, so that two runs started
  // together with one --name cannot both find the folder free.
  std::filesystem::create_directories(folder);
  lock.emplace(folder);
  require_fresh_folder(folder);
  run_folder_lock::record_holder(folder);
  write_file_atomically(folder / identity_file_name, identity.json());
  return folder;
}

/// The row files a checkpoint after steps_done steps covers, with their rows then.
template <class Scalar>
std::vector<covered_file> covered_files(const job<Scalar>& j, std::uint64_t steps_done) {
  return {{row_file_names[0], cb::sensor_count, steps_done + 1, false},
          {row_file_names[1], 3, steps_done, false},
          {row_file_names[2], j.recorded.size(), steps_done + 1, true},
          {row_file_names[3], 2, steps_done, false}};
}

/// The run folder, made or checked, with its row files open: fresh, or a resumed run's cut back to the
/// rows of its checkpoint.
template <class Scalar>
void open_folder(job<Scalar>& j, const nexting::io::checkpoint* resume, std::uint64_t steps_done) {
  const options& opt = j.opt;
  j.folder = prepare_run_folder(opt, j.identity, resume, covered_files(j, steps_done), j.lock);
  const auto open = [&](auto element, const char* name, std::size_t width, std::size_t rows_done) {
    using writer = nexting::io::npy_row_writer<decltype(element)>;
    const std::string path = (j.folder / name).string();
    return resume ? writer(path, width, rows_done) : writer(path, width);
  };
  j.sensor_file = open(double{}, "sensors.npy", cb::sensor_count, steps_done + 1);
  j.action_file = open(double{}, "actions.npy", 3, steps_done);
  j.prediction_file = open(float{}, "predictions.npy", j.recorded.size(), steps_done + 1);
  j.power_file = open(double{}, "power.npy", 2, steps_done);
  if (resume) take_over_resumed_folder(j.folder);
  j.folder_id = folder_identity::of(j.folder);
}

/// A fresh run, or one resumed from its checkpoint, ready for its next step; nothing (and nothing changed)
/// when a resumed run had finished all its steps and written its manifest.
template <class Scalar>
std::unique_ptr<job<Scalar>> open_run(const options& opt, const nexting::io::checkpoint* resume, run_identity identity) {
  if (!resume && !opt.name.empty()) {  // before the source: a robot is not reached for a folder that is taken
    const std::filesystem::path folder = std::filesystem::path(opt.out) / opt.name;
    if (std::filesystem::is_directory(folder)) const run_folder_lock probe(folder);  // in use: says by whom
    require_fresh_folder(folder);
  }
  std::unique_ptr<job<Scalar>> j = make_job<Scalar>(opt, resume != nullptr, std::move(identity));
  run_state state;
  if (resume) {
    resume->require_header(j->layout);
    state = run_state::decode(resume->section("run"));
    j->pipeline.restore_state(resume->section("pipeline"));  // before the folder is touched: a bad state changes nothing
    j->input->restore_state(resume->section("source"));
    // steps_done == steps: killed after its last checkpoint; the loop is skipped and the files are finished.
    nexting::require(static_cast<long>(state.steps_done) <= j->steps, "--resume: the run has done ", state.steps_done,
                     " steps already, more than --steps ", j->steps, ": a resume never shortens a run; nothing was changed");
    if (static_cast<long>(state.steps_done) == j->steps)  // a run found complete must be whole too
      check_row_files(opt.resume, *resume, covered_files(*j, state.steps_done));
    if (finished_already(opt.resume, static_cast<long>(state.steps_done), j->steps,
                         {"weights.npy", "step_times_us.npy", "summary.txt"}, j->input->remaining() != 0))
      return nullptr;
  } else {
    // The first observation before the folder is made: a robot that is not reached leaves no folder.
    const bool first = j->input->next(j->raw, j->action);  // before report(), which says what it met
    nexting::require(first, j->input->describe(), ": no first observation (the robot was not reached, or the run was "
                     "stopped); no run folder was made\n", j->input->report());
  }
  open_folder(*j, resume, state.steps_done);
  j->checkpointed_at = resume ? static_cast<long>(state.steps_done) : -1;
  const auto& coder = j->pipeline.coder();
  std::printf("critterbot_nexting %s: %s, %ld steps (%s of robot time)%s\n", NEXTING_VERSION_STRING,
              j->input->describe().c_str(), j->steps, format_duration(j->steps * 0.1).c_str(),
              opt.realtime ? ", paced at 10 Hz" : "");
  std::printf("  n = %zu features, %zu active, %zu GVFs in %zu traces, %s; run folder %s\n", coder.dimension(),
              coder.active_count(), j->pipeline.learner().size(), j->pipeline.learner().group_count(),
              opt.use_double ? "double" : "float", j->folder.string().c_str());
  j->step_us.reserve(static_cast<std::size_t>(std::min(j->steps, max_reserved_steps)));

  if (resume) {
    j->missing.restore(Eigen::Map<const Eigen::VectorXd>(state.last_reading.data(),
                                                         static_cast<Eigen::Index>(state.last_reading.size())),
                       state.held);
    j->step_us = state.step_us;
    j->overruns = static_cast<long>(state.overruns);
    j->seen_lo = state.seen_lo;
    j->seen_hi = state.seen_hi;
    j->light.restore(std::move(state.light), state.light_predictions);
    std::printf("  resumed from %s after %llu steps\n", (j->folder / checkpoint_file_name).string().c_str(),
                static_cast<unsigned long long>(state.steps_done));
    if (static_cast<long>(state.steps_done) == j->steps)
      std::printf("  the run had done all its steps: writing the files that follow them and the manifest\n");
    if (opt.analyze)
      std::printf("  (no evaluation: it needs the whole run in one process; a resumed run is not evaluated)\n");
    return j;
  }
  j->missing.apply(j->raw, 0);
  j->pipeline.start(j->raw);
  widen_seen(j->seen_lo, j->seen_hi, j->raw);
  j->sensor_file.append(j->raw.data());
  j->prediction_file.append(j->row.data());  // v_0 = 0: θ starts at zero
  j->light.observe(j->pipeline.scaled(), j->row);
  if (opt.analyze && j->steps < minimum_evaluation_steps)
    std::printf("  (no evaluation: it needs at least %ld steps, two 5-minute windows and the 8-s return's horizon)\n",
                minimum_evaluation_steps);
  if (opt.analyze && j->steps >= minimum_evaluation_steps) {
    j->analysis = std::make_unique<online_analysis<Scalar>>(j->pipeline.questions(), coder.dimension(),
                                                            static_cast<std::size_t>(j->steps));
    j->analysis->first_observation(j->raw);
  }
  if (opt.off_policy) {
    j->off_policy = std::make_unique<off_policy_experiment<Scalar>>(opt.seed, j->steps, off_policy_samples);
    j->off_policy->start(j->raw);
  }
  return j;
}

/// Everything the loop needs to go on from after `steps_done` steps, in the run folder's checkpoint.
template <class Scalar>
void save_checkpoint(job<Scalar>& j, long steps_done) {
  j.folder_id.require_at(j.folder);
  for (auto* file : {&j.sensor_file, &j.action_file, &j.power_file}) file->flush();
  j.prediction_file.flush();  // the files hold every row the checkpoint names before it is renamed in
  run_state state;
  state.steps_done = static_cast<std::uint64_t>(steps_done);
  state.last_reading.assign(j.missing.last().data(), j.missing.last().data() + j.missing.last().size());
  state.held = j.missing.held_counts();
  state.seen_lo = j.seen_lo;
  state.seen_hi = j.seen_hi;
  state.overruns = static_cast<std::uint64_t>(j.overruns);
  state.step_us = j.step_us;
  state.light = j.light.light();
  for (std::size_t k = 0; k < 4; ++k) state.light_predictions[k] = j.light.predictions(k);
  nexting::io::byte_writer files;
  const auto record = [&](const char* name, const auto& file) {
    files.put_string(name);
    files.put<std::uint64_t>(file.rows());
    files.put<std::uint64_t>(file.content_hash());
  };
  record(row_file_names[0], j.sensor_file);
  record(row_file_names[1], j.action_file);
  record(row_file_names[2], j.prediction_file);
  record(row_file_names[3], j.power_file);
  nexting::io::checkpoint c(j.layout);
  c.set("identity", j.identity.encode());
  c.set("files", std::move(files.bytes()));
  c.set("options", encode_options(j.opt));
  c.set("pipeline", j.pipeline.save_state());
  c.set("source", j.input->save_state());
  c.set("run", state.encode());
  c.set(checkpoint_every_section, encode_checkpoint_every(j.opt));
  c.save((j.folder / checkpoint_file_name).string());
  j.checkpointed_at = steps_done;
}

/// Step t's record for the live view: the recorded predictions, the scaled readings, the step time and the
/// RMS TD error of the sensor GVFs at each timescale (a few hundred values; publish never waits).
template <class Scalar>
void publish_view(job<Scalar>& j, long t) {
  const auto& p = j.pipeline;
  view_record r;
  r.step = t;
  r.step_us = j.step_us.back();
  r.predictions = j.row;
  r.scaled.resize(cb::sensor_count);
  for (std::size_t s = 0; s < cb::sensor_count; ++s) r.scaled[s] = static_cast<float>(p.scaled()[static_cast<Eigen::Index>(s)]);
  for (std::size_t k = 0; k < cb::paper_gammas.size(); ++k) {
    double squares = 0;
    for (std::size_t s = 0; s < cb::sensor_count; ++s) {
      const double e = static_cast<double>(p.learner().td_errors()[static_cast<Eigen::Index>(cb::sensor_gvf(s, k))]);
      squares += e * e;
    }
    r.td_rms[k] = static_cast<float>(std::sqrt(squares / cb::sensor_count));
  }
  r.chosen_gvf = j.view->selected();
  if (r.chosen_gvf >= 0) r.chosen = static_cast<float>(p.predictions()[static_cast<Eigen::Index>(r.chosen_gvf)]);
  j.view->publish(std::move(r));
}

/// The step loop, until the steps are done, the log ends or a signal asks it to stop. Returns the wall time.
template <class Scalar>
double learn(job<Scalar>& j, const main_hooks& hooks) {
  const options& opt = j.opt;
  progress_bar bar(j.steps, opt.progress, hooks.progress);
  const auto start = clock_type::now();
  auto& p = j.pipeline;
  for (long t = static_cast<long>(j.step_us.size()); t < j.steps; ++t) {
    auto* simulator = j.off_policy ? static_cast<simulator_source*>(j.input.get()) : nullptr;
    if (simulator) j.off_policy->before_step(t, simulator->simulator());  // the truth at s_t, before the step
    if (stop_signal != 0 || !j.input->next(j.raw, j.action)) break;
    const auto before = clock_type::now();
    j.missing.apply(j.raw, static_cast<std::uint64_t>(t + 1));
    p.step(j.raw);
    const auto after = clock_type::now();
    j.step_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(after - before).count()));
    if (j.analysis) j.analysis->after_step(p, j.raw);  // not part of the step's time
    if (simulator) j.off_policy->step(t, j.raw, simulator->last_action());
    widen_seen(j.seen_lo, j.seen_hi, j.raw);

    for (std::size_t k = 0; k < j.recorded.size(); ++k) j.row[k] = static_cast<float>(p.predictions()[j.recorded[k]]);
    j.sensor_file.append(j.raw.data());
    j.action_file.append(j.action.data());
    j.prediction_file.append(j.row.data());
    const double power[2] = {static_cast<double>(p.cumulants()[cb::power_gvf]),
                             static_cast<double>(p.next_gammas()[p.learner().group_of(cb::power_gvf)])};
    j.power_file.append(power);
    j.light.observe(p.scaled(), j.row);
    if (j.view) publish_view(j, t + 1);
    bar.update(t + 1);
    if (opt.checkpoint_every > 0 && ((t + 1) % opt.checkpoint_every == 0 || t + 1 == j.steps)) save_checkpoint(j, t + 1);
    if (opt.realtime) {
      const auto deadline = start + std::chrono::milliseconds(100) * (t + 1);
      if (clock_type::now() > deadline) ++j.overruns;
      std::this_thread::sleep_until(deadline);
    }
  }
  return std::chrono::duration<double>(clock_type::now() - start).count();
}

/// After the loop: the row files closed, the final weights (P × n float32, one GVF at a time so that the
/// bank is not copied whole) and the step times.
template <class Scalar>
void finish_files(job<Scalar>& j) {
  for (auto* file : {&j.sensor_file, &j.action_file, &j.power_file}) file->finish();
  j.prediction_file.finish();
  const auto& bank = j.pipeline.learner();
  nexting::io::npy_row_writer<float> weight_file((j.folder / "weights.npy").string(), bank.feature_dimension());
  std::vector<float> weight_row(bank.feature_dimension());
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto theta = bank.weights(i);
    for (std::size_t k = 0; k < bank.feature_dimension(); ++k)
      weight_row[k] = static_cast<float>(theta[static_cast<Eigen::Index>(k)]);
    weight_file.append(weight_row.data());
  }
  weight_file.finish();
  nexting::io::write_npy((j.folder / "step_times_us.npy").string(), j.step_us, {j.step_us.size()});
}

/// The offline evaluation (returns, equation 5's optimum, learning curves), its figures and report.md;
/// returns the report's text for the summary.
template <class Scalar>
std::string evaluate(const job<Scalar>& j, const std::string& summary_text, const main_hooks& hooks) {
  std::filesystem::create_directories(j.folder / "analysis");
  j.analysis->write(j.folder / "analysis");
  if (j.opt.progress)
    std::fprintf(stderr, "evaluating: returns, the offline optimum (equation 5), learning curves... (the run folder is "
                 "whole: Ctrl-C now ends the evaluation and leaves the run complete, not evaluated)\n");
  const evaluation results = evaluate_run(j.folder / "analysis", *j.analysis, j.pipeline.coder(),
                                          j.pipeline.questions(), j.pipeline.learner());
  write_evaluation_json(j.folder / "analysis" / "summary.json", results);
  const std::string text = summary_text + "  Evaluation (report.md):\n" + format_evaluation(results, false);
  const bool figures = hooks.draw_figures && hooks.draw_figures(j.folder.string(), false);
  if (hooks.draw_figures && !figures)
    std::fprintf(stderr, "critterbot_nexting: the figures of '%s' were not made\n", j.folder.string().c_str());
  write_report(j.folder, results, text, figures);
  return text;
}

template <class Scalar>
int run(const options& opt, const nexting::io::checkpoint* resume, run_identity identity, const main_hooks& hooks) {
  stop_signals signals;
  // The view listens before the run folder is made, so that a taken port leaves nothing behind.
  std::unique_ptr<live_view> view;
  if (!opt.serve.empty()) {
    view = std::make_unique<live_view>(opt.serve_host, opt.serve_port, opt.name.empty() ? opt.out : opt.name,
                                       cb::choose_feature_targets(cb::paper_feature_count, opt.seed), hooks.web);
    view->start();
  }
  std::unique_ptr<job<Scalar>> j = open_run<Scalar>(opt, resume, std::move(identity));
  if (!j) return 0;  // a finished run, resumed: nothing to do
  if (view) {
    j->view = std::move(view);
    std::printf("  live view: http://%s:%d/\n", opt.serve_host.c_str(), opt.serve_port);
    std::fflush(stdout);
  }
  const double wall = learn(*j, hooks);
  if (j->view) j->view->stop();
  const long reached = static_cast<long>(j->step_us.size());
  const int stopped_by = reached < j->steps ? stop_signal : 0;  // a signal that stopped the loop before its last step
  run_summary summary;
  std::string text;
  {
    // Until the run folder is whole, a signal waits: one that comes now ends the program after it (a run
    // stopped by Ctrl-C, then Ctrl-C again, keeps its checkpoint and its manifest).
    const deferred_signals saving;
    // A run that ends leaves a checkpoint of its end wherever --resume can go on from it: when a signal
    // stopped it, and whenever the folder has a checkpoint already (one of an earlier step would cut the
    // run back to it on resume).
    const bool checkpointed = resume != nullptr || opt.checkpoint_every > 0;
    const bool can_resume = j->input->resumable() && !j->off_policy;  // the off-policy Horde is not checkpointed
    if (can_resume && (stopped_by != 0 || checkpointed) && j->checkpointed_at != reached) save_checkpoint(*j, reached);
    finish_files(*j);
    summary.steps = reached;
    summary.wall_seconds = wall;
    summary.step_us = j->step_us;
    summary.peak_rss_mb = peak_rss_mb();
    summary.realtime = j->opt.realtime;
    summary.overruns = j->overruns;
    summary.clamped = j->pipeline.coder().clamp_counts();
    summary.ranges = j->pipeline.coder().ranges();
    summary.measured_range = j->opt.measured_range.empty() ? std::vector<bool>(cb::sensor_count, false) : j->opt.measured_range;
    summary.seen_lo = j->seen_lo;
    summary.seen_hi = j->seen_hi;
    summary.held = j->missing.held_counts();
    summary.light = j->light.evaluate();
    if (stopped_by != 0) summary.interrupted_by = stopped_by == SIGINT ? "SIGINT" : "SIGTERM";
    summary.robot_lost = stopped_by == 0 && j->input->lost();
    summary.resumable = can_resume && j->checkpointed_at == reached;  // a checkpoint of the run's end is there
    text = format_summary(summary, j->folder) + j->input->report();
    // The manifest says that the run's own files are whole; the evaluation only adds files made from them.
    j->folder_id.require_at(j->folder);
    write_file_atomically(j->folder / "summary.txt", text);
    write_manifest(j->folder, j->opt, j->identity, j->input->describe(), j->pipeline.coder(), j->pipeline.learner(),
                   j->targets, j->recorded, summary);
  }
  const int late = stopped_by == 0 && !summary.robot_lost ? stop_signal : 0;  // after the last step: no evaluation
  signals.restore();  // the evaluation may be long: from here on a signal ends the program at once
  if (stopped_by == 0 && late == 0 && (j->off_policy || j->analysis)) {
    std::string off_policy_section;
    if (j->off_policy) {  // before the evaluation, whose figures script draws it too
      if (j->opt.progress) std::fprintf(stderr, "the off-policy Horde against its Monte Carlo truth...\n");
      off_policy_section = j->off_policy->write(j->folder / "off_policy");
      std::string own = off_policy_section;  // the same section, its figures named from off_policy/
      for (std::size_t at; (at = own.find("](off_policy/")) != std::string::npos;) own.erase(at + 2, 11);
      write_file_atomically(j->folder / "off_policy" / "report.md", own);
      if (hooks.draw_figures && !hooks.draw_figures(j->folder.string(), true))
        std::fprintf(stderr, "critterbot_nexting: the off-policy figures were not made\n");
    }
    if (j->analysis) text = evaluate(*j, text, hooks);  // the evaluation needs the whole run (a signal ends it)
    if (!off_policy_section.empty() && std::filesystem::exists(j->folder / "report.md")) {
      std::ofstream report((j->folder / "report.md").string(), std::ios::app);
      report << "\n" << off_policy_section;
    }
    write_file_atomically(j->folder / "summary.txt", text);
  }
  std::fputs(text.c_str(), stdout);
  if (summary.robot_lost) {
    std::fprintf(stderr, "\ncritterbot_nexting: the robot was lost after %ld of %ld steps (no data for "
                 "--give-up-after); the run folder is whole and its manifest says 'robot_lost'\n", reached, j->steps);
    return robot_lost_exit_code;
  }
  if (late != 0) {
    std::fprintf(stderr, "\ncritterbot_nexting: stopped by %s after the last step: the run is complete and its folder "
                 "whole%s\n", late == SIGINT ? "SIGINT" : "SIGTERM",
                 j->analysis || j->off_policy ? ", but it was not evaluated" : "");
    return 128 + late;
  }
  if (stopped_by == 0) return 0;
  std::fprintf(stderr, "\ncritterbot_nexting: stopped by %s after %ld of %ld steps; the run folder is whole and its "
               "manifest says 'interrupted'.\n%s%s\n", summary.interrupted_by.c_str(), reached, j->steps,
               summary.resumable ? "To go on: critterbot_nexting --resume " : "It cannot be resumed: ",
               summary.resumable ? j->folder.string().c_str() : j->off_policy ? "the off-policy Horde is not checkpointed"
               : "its source cannot go back to where it stopped (a live robot, or a log read from a pipe)");
  return 128 + stopped_by;  // as a shell reports a program ended by the signal
}

/// With --ranges-from LOG, the tile coder's input ranges measured from the log (a fresh run's).
inline void measure_ranges_from(options& opt) {
  if (opt.ranges_from.empty()) return;
  const cb::measured_ranges measured = ranges_from_log(opt.ranges_from, opt.skip_malformed);
  opt.ranges = measured.ranges;
  opt.measured_range = measured.measured_from;
}

}  // namespace critterbot_nexting
