#pragma once
// Command-line options of critterbot_nexting, parsed by CLI11.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nexting/features/tiling.hpp>

namespace critterbot_nexting {

/// The paper's run: 120,000 steps of 100 ms, 3 h 20 min of robot time.
inline constexpr long paper_steps = 120000;

struct options {
  long steps = paper_steps;
  bool steps_given = false;
  std::string log;         // empty: the pen simulator
  bool realtime = false;   // pace the loop at 10 Hz
  std::uint64_t seed = 1;
  std::string out = "runs";  // the run folder goes below this
  std::string name;          // the run folder's name (default: a time stamp)
  bool use_double = false;
  bool skip_malformed = false;  // skip (and count) malformed log lines instead of stopping
  bool progress = true;
  bool analyze = true;  // learning curves, comparison learners, offline optimum, figures and report
  long checkpoint_every = 0;  // 0: no checkpoints
  bool hold_missing = false;  // --missing hold: keep a sensor's last reading when one is NaN or infinite
  bool hold_long_gaps = false;  // --long-gaps hold: hold a log's readings across a gap over 1 s, cut to 1 s
  std::string resume;         // a run folder to continue from its checkpoint
  std::string ranges_from;    // a .crtrlog log to measure the tile coder's input ranges from
  bool off_policy = false;    // also learn the off-policy Horde and check it against Monte Carlo truth
  std::string connect;        // HOST:PORT of a live robot (or pen_server); empty: not live
  std::string connect_host;
  int connect_port = 0;
  bool robot_clock_drop = false;  // --robot-clock drop: bin the drops on their own Time slot
  double give_up_after = 30.0;    // seconds without a state drop before a live run ends
  bool drive = false;             // --drive: send the pen behaviour's action each step
  std::string serve;              // HOST:PORT of the live web view; empty: none
  std::string serve_host;
  int serve_port = 0;
  // --gvfs: a wide Horde of this many GVFs (sharded_job.hpp, under mpirun or in one process); 0: the paper's.
  std::size_t gvfs = 0;
  long record_every = 10;     // with --gvfs: steps between the recorded rows of predictions.npy
  bool weights = true;        // with --gvfs, --no-weights leaves out weights.npy
  std::size_t threads = 1;    // with --gvfs: OpenMP threads of each rank's bank
  bool threads_given = false; // (a resumed wide run takes --threads too)
  // The tile coder's input ranges: empty for the sensor limits, else measured (main) or from the checkpoint.
  std::vector<nexting::input_range> ranges;
  std::vector<bool> measured_range;  // per sensor, when ranges is set: measured, or the sensor's limits kept
  std::vector<std::string> given;    // the options given on the command line, by name ("--seed")

  bool was_given(const std::string& name) const { return std::find(given.begin(), given.end(), name) != given.end(); }
};

/// The options of argv, parsed by CLI11 (--steps 50 and --steps=50 alike). Returns the exit code for
/// --help (0) or a usage error (2, after printing the error and where to find the help), or nothing
/// when the job should run.
inline std::optional<int> parse(int argc, char** argv, options& o) {
  CLI::App app{"Learns the paper's 2160 GVFs plus the power GVF of section 6 on the pen simulator (default) or on a "
               "Critterbot .crtrlog log, and writes a run folder.",
               "critterbot_nexting"};
  const auto count = CLI::Range(1L, 1000000000L);
  const auto policy = CLI::IsMember({"error", "hold"});
  // One plain folder name, so that the run stays inside --out.
  const auto folder_name = CLI::Validator(
      [](const std::string& name) -> std::string {
        if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
          return "needs one folder name (not empty, '.' or '..', and without '/'), got '" + name + "'";
        return "";
      },
      "NAME");
  std::string missing = "error", long_gaps = "error";
  // A range check passes NaN (every comparison with it is false), so each floating-point option is
  // checked for a finite value first.
  const auto finite = CLI::Validator(
      [](const std::string& text) -> std::string {
        try {
          if (std::isfinite(std::stod(text))) return "";
        } catch (const std::exception&) {
          return "needs a number, got '" + text + "'";
        }
        return "needs a finite number, got '" + text + "'";
      },
      "FINITE");

  const auto* steps = app.add_option("--steps", o.steps, "steps of 100 ms to run (default: the paper's 120000, 3 h 20 min)")
                          ->check(count);
  app.add_option("--log", o.log, "replay a .crtrlog log (resampled to 10 Hz) instead of the simulator");
  app.add_flag("--skip-malformed", o.skip_malformed, "skip and count malformed log lines instead of stopping at the first");
  app.add_option("--long-gaps", long_gaps,
                 "a gap of over 1 s between two log rows stops the run naming the line (error), or the readings are "
                 "held across it, cut to 1 s (hold)")
      ->check(policy)
      ->capture_default_str();
  app.add_flag("--realtime", o.realtime, "pace the loop at 10 Hz, as on the robot, and report the cycle-time budget");
  app.add_option("--seed", o.seed, "seed of the simulator, the tile offsets and the chosen features")
      ->check(count)
      ->capture_default_str();
  app.add_option("--out", o.out, "where run folders are made")->capture_default_str();
  app.add_option("--name", o.name, "the run folder's name (default: the date and time)")->check(folder_name);
  app.add_flag("--double", o.use_double, "learn in double precision (default float)");
  app.add_flag_callback("--no-progress", [&o] { o.progress = false; }, "no progress bar");
  app.add_flag_callback("--no-analyze", [&o] { o.analyze = false; },
                        "skip the evaluation (learning curves, offline optimum, figures, report)");
  app.add_option("--missing", missing,
                 "a NaN or infinite reading stops the run naming the sensor and step (error), or the sensor's last "
                 "reading is kept and counted (hold)")
      ->check(policy)
      ->capture_default_str();
  app.add_option("--checkpoint-every", o.checkpoint_every,
                 "save RUN/checkpoint.ckpt every N steps and at the end (atomically)")
      ->check(count);
  app.add_option("--ranges-from", o.ranges_from,
                 "scale each sensor from its [min, max] in this .crtrlog log instead of its raw limits (a sensor "
                 "that never changes there keeps its limits); the manifest records the ranges and the share used");
  app.add_flag("--off-policy", o.off_policy,
               "also learn an off-policy Horde (84 questions under 3 target policies, by GTD(lambda), TDC and off-policy "
               "TD(lambda)) and check it against the simulator's Monte Carlo truth (simulator only; a whole run, without "
               "--resume or --checkpoint-every)");
  app.add_option("--connect", o.connect,
                 "learn live from a Critterbot, or pen_server, at HOST:PORT over the robot's Disco protocol (its 100 Hz "
                 "drops resampled to 10 Hz); not with --log, --resume, --checkpoint-every or --off-policy");
  std::string robot_clock = "arrival";
  app.add_option("--robot-clock", robot_clock,
                 "with --connect, bin the drops into 100 ms steps by their arrival (arrival, as RLPark does) or by "
                 "their own Time slot (drop: pen_server's simulated time, the same steps whatever the timing)")
      ->check(CLI::IsMember({"arrival", "drop"}))
      ->capture_default_str();
  app.add_option("--serve", o.serve,
                 "while the run goes, serve a live view of it at http://HOST:PORT/ (e.g. 127.0.0.1:8080): sensors with "
                 "their predictions, the step time, the learning curve, any recorded GVF by name");
  app.add_flag("--drive", o.drive,
               "with --connect, drive the robot: send the pen's wall-following behaviour's action (exploration 0.05) "
               "as a CritterControlDrop at each step; without it the robot follows its own behaviour");
  app.add_option("--give-up-after", o.give_up_after,
                 "with --connect, end the run after this many seconds without a state drop (the link reconnects "
                 "with back-off until then)")
      ->check(finite)
      ->check(CLI::Range(0.1, 86400.0))
      ->capture_default_str();
  app.add_option("--resume", o.resume,
                 "continue the run folder RUN from its checkpoint, with its seed, source and precision, up to --steps "
                 "in all (default: the run's own); not evaluated");
  app.add_option("--gvfs", o.gvfs,
                 "learn a wide Horde of this many GVFs instead of the paper's (every sensor and every feature at as many "
                 "timescales as it takes, 1 to 1000 steps), sharded over the ranks when run by mpirun -np K; no evaluation")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000000}));
  const auto* record_every = app.add_option("--record-every", o.record_every,
                 "with --gvfs: record the sensor GVFs' predictions every N steps (gathered to rank 0 then only)")
      ->check(count)
      ->capture_default_str();
  const auto* no_weights = app.add_flag_callback("--no-weights", [&o] { o.weights = false; },
                 "with --gvfs: leave out weights.npy (P x n float32: 24 GB at a million GVFs)");
  const auto* threads = app.add_option("--threads", o.threads, "with --gvfs (or --resume of such a run): OpenMP threads of each rank's learner bank")
      ->check(CLI::Range(std::size_t{1}, std::size_t{256}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "critterbot_nexting: %s\nRun with --help for the options.\n", e.what());
    return 2;
  }
  if (o.off_policy && (!o.log.empty() || !o.resume.empty() || o.checkpoint_every > 0)) {
    std::fprintf(stderr, "critterbot_nexting: --off-policy needs the simulator (its truth comes from copies of its state) "
                         "and runs whole: it does not go with --log, --resume or --checkpoint-every\n"
                         "Run with --help for the options.\n");
    return 2;
  }
  for (const CLI::Option* option : app.get_options())
    if (option->count() > 0) o.given.push_back(option->get_name());
  o.threads_given = threads->count() > 0;
  if (o.gvfs == 0) {
    for (const CLI::Option* needs_gvfs : {record_every, no_weights, threads})
      if (needs_gvfs->count() > 0 && !(needs_gvfs == threads && !o.resume.empty())) {
        std::fprintf(stderr, "critterbot_nexting: %s goes with --gvfs (the wide Horde)\nRun with --help for the options.\n",
                     needs_gvfs->get_name().c_str());
        return 2;
      }
  } else {
    const char* clash = o.off_policy ? "--off-policy" : !o.serve.empty() ? "--serve" : !o.connect.empty() ? "--connect"
                        : !o.resume.empty() ? "--resume" : nullptr;
    if (clash) {
      std::fprintf(stderr, "critterbot_nexting: --gvfs (the wide Horde) does not go with %s%s\nRun with --help for the "
                           "options.\n", clash, !o.resume.empty() ? " (a resumed run keeps its own --gvfs)" : "");
      return 2;
    }
  }
  // HOST:PORT with a port in [1, 65535]: the host and the port, or nothing.
  const auto host_port = [](const std::string& text) -> std::optional<std::pair<std::string, int>> {
    const auto colon = text.rfind(':');
    int port = 0;
    if (colon == std::string::npos || colon == 0 || std::sscanf(text.c_str() + colon + 1, "%d", &port) != 1 ||
        std::to_string(port) != text.substr(colon + 1) || port < 1 || port > 65535)
      return std::nullopt;
    return std::pair{text.substr(0, colon), port};
  };
  if (!o.serve.empty()) {
    const auto address = host_port(o.serve);
    if (!address) {
      std::fprintf(stderr, "critterbot_nexting: --serve needs HOST:PORT with a port in [1, 65535], e.g. "
                           "127.0.0.1:8080; got '%s'\nRun with --help for the options.\n", o.serve.c_str());
      return 2;
    }
    o.serve_host = address->first;
    o.serve_port = address->second;
  }
  if (!o.connect.empty()) {
    const auto address = host_port(o.connect);
    const bool parsed = address.has_value();
    const char* clash = !o.log.empty() ? "--log" : !o.resume.empty() ? "--resume"
                        : o.checkpoint_every > 0 ? "--checkpoint-every" : o.off_policy ? "--off-policy" : nullptr;
    if (!parsed || clash) {
      if (!parsed)
        std::fprintf(stderr, "critterbot_nexting: --connect needs HOST:PORT with a port in [1, 65535], e.g. "
                             "127.0.0.1:2330; got '%s'\n", o.connect.c_str());
      else
        std::fprintf(stderr, "critterbot_nexting: --connect learns live from a robot, which cannot go back or be "
                             "replayed: it does not go with %s\n", clash);
      std::fprintf(stderr, "Run with --help for the options.\n");
      return 2;
    }
    o.connect_host = address->first;
    o.connect_port = address->second;
  }
  if (o.drive && o.connect.empty()) {
    std::fprintf(stderr, "critterbot_nexting: --drive sends actions to a live robot: it needs --connect\n"
                         "Run with --help for the options.\n");
    return 2;
  }
  o.robot_clock_drop = robot_clock == "drop";
  o.steps_given = steps->count() > 0;
  o.hold_missing = missing == "hold";
  o.hold_long_gaps = long_gaps == "hold";
  return std::nullopt;
}

}  // namespace critterbot_nexting
