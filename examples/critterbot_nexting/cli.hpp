#pragma once
// Command-line options of critterbot_nexting.

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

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
};

inline const char* usage_text() {
  return "usage: critterbot_nexting [options]\n"
         "  Learns the paper's 2160 GVFs plus the power GVF of section 6 on the pen simulator (default)\n"
         "  or on a Critterbot .crtrlog log, and writes a run folder.\n"
         "\n"
         "  --steps N       steps of 100 ms to run (default 120000, the paper's 3 h 20 min)\n"
         "  --log FILE      replay a .crtrlog log (resampled to 10 Hz) instead of the simulator\n"
         "  --skip-malformed  skip and count malformed log lines instead of stopping at the first\n"
         "  --long-gaps error|hold  a gap of over 1 s between two log rows stops the run naming the line\n"
         "                  (error, the default), or the readings are held across it, cut to 1 s (hold)\n"
         "  --realtime      pace the loop at 10 Hz, as on the robot, and report the cycle-time budget\n"
         "  --seed S        seed of the simulator, the tile offsets and the chosen features (default 1)\n"
         "  --out DIR       where run folders are made (default runs)\n"
         "  --name NAME     the run folder's name (default: the date and time)\n"
         "  --double        learn in double precision (default float)\n"
         "  --no-progress   no progress bar\n"
         "  --no-analyze    skip the evaluation (learning curves, offline optimum, figures, report)\n"
         "  --missing error|hold  a NaN or infinite reading stops the run naming the sensor and step\n"
         "                  (error, the default), or the sensor's last reading is kept and counted (hold)\n"
         "  --checkpoint-every N  save RUN/checkpoint.ckpt every N steps and at the end (atomically)\n"
         "  --resume RUN    continue the run folder RUN from its checkpoint, with its seed, source and\n"
         "                  precision, up to --steps in all (default: the run's own); not evaluated\n"
         "  --help          this text\n";
}

struct usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline long parse_count(const std::string& text, const std::string& flag) {
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value <= 0 || value > 1000000000LL)
    throw usage_error(flag + " needs a whole number from 1 to 1000000000, got '" + text + "'");
  return static_cast<long>(value);
}

inline options parse(int argc, char** argv) {
  options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw usage_error(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--steps") {
      o.steps = parse_count(value(), arg);
      o.steps_given = true;
    } else if (arg == "--log") {
      o.log = value();
    } else if (arg == "--skip-malformed") {
      o.skip_malformed = true;
    } else if (arg == "--realtime") {
      o.realtime = true;
    } else if (arg == "--seed") {
      o.seed = static_cast<std::uint64_t>(parse_count(value(), arg));
    } else if (arg == "--out") {
      o.out = value();
    } else if (arg == "--name") {
      o.name = value();
      // One plain folder name, so the run stays inside --out.
      if (o.name.empty() || o.name == "." || o.name == ".." || o.name.find('/') != std::string::npos)
        throw usage_error("--name needs one folder name (not empty, '.' or '..', and without '/'), got '" +
                          o.name + "'");
    } else if (arg == "--double") {
      o.use_double = true;
    } else if (arg == "--no-analyze") {
      o.analyze = false;
    } else if (arg == "--no-progress") {
      o.progress = false;
    } else if (arg == "--missing") {
      const std::string policy = value();
      if (policy != "error" && policy != "hold") throw usage_error("--missing needs 'error' or 'hold', got '" + policy + "'");
      o.hold_missing = policy == "hold";
    } else if (arg == "--long-gaps") {
      const std::string policy = value();
      if (policy != "error" && policy != "hold")
        throw usage_error("--long-gaps needs 'error' or 'hold', got '" + policy + "'");
      o.hold_long_gaps = policy == "hold";
    } else if (arg == "--checkpoint-every") {
      o.checkpoint_every = parse_count(value(), arg);
    } else if (arg == "--resume") {
      o.resume = value();
    } else if (arg == "--help" || arg == "-h") {
      throw usage_error("");
    } else {
      throw usage_error("unknown argument '" + arg + "'");
    }
  }
  return o;
}

}  // namespace critterbot_nexting
