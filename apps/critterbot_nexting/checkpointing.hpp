#pragma once
// The main job's checkpoints (--checkpoint-every N, --resume DIR): everything the step loop needs to go
// on bit for bit, in one nexting::io::checkpoint file in the run folder.
//
// Sections: "options" (the run's seed, source and precision, which a resumed run takes over), "pipeline"
// (the learner bank, φ of the current observation and the coder's clamp counts), "source" (the simulator's
// state, or the next row of a log), and "run" (the steps done, the step times, the light tracker's series
// and the missing-value policy's state). The
// run folder's .npy files are flushed before each checkpoint; on resume they are cut back to the rows the
// checkpoint names, so rows written after it (before a crash) are dropped and written again.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "files.hpp"
#include "run_folder_lock.hpp"
#include "nexting/critterbot/adapter.hpp"
#include "nexting/features/tile_coder.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/io/checkpoint.hpp"
#include "nexting/learn/learner_bank.hpp"

namespace critterbot_nexting {

inline const char* checkpoint_file_name = "checkpoint.ckpt";
/// The section that marks the checkpoint of a sharded run (--gvfs): its ranks, its shards and its options.
inline const char* shards_section = "shards";

/// The experiment a checkpoint belongs to, as text: its hash is the checkpoint's layout hash.
inline std::string experiment_identity(const options& opt, const nexting::tile_coder& coder,
                                       const std::vector<std::size_t>& targets, std::size_t gvfs) {
  std::ostringstream text;
  text << "critterbot_nexting seed " << opt.seed << " scalar " << (opt.use_double ? "float64" : "float32")
       << " source " << (opt.log.empty() ? std::string("simulator") : "log " + opt.log)
       << (opt.hold_long_gaps ? " long gaps held" : "") << " gvfs " << gvfs
       << " n " << coder.dimension();
  if (!opt.ranges.empty()) {  // the default (the sensor limits) leaves the identity as it was
    text << " ranges";
    for (const auto& r : coder.ranges()) text << " " << r.lo << ":" << r.hi;
  }
  text << " layout";
  for (const auto& spec : coder.layout()) {
    text << " " << (spec.type == nexting::tiling_spec::kind::strip ? 's' : 'j') << spec.resolution << "x"
         << spec.tilings << ":";
    for (std::size_t input : spec.inputs) text << input << ",";
  }
  text << " targets";
  for (std::size_t t : targets) text << " " << t;
  return text.str();
}

/// The step loop's state between steps.
struct run_state {
  std::uint64_t steps_done = 0;
  std::uint64_t overruns = 0;
  std::vector<float> step_us;
  std::vector<double> light;                // the light tracker's series
  std::vector<float> light_predictions[4];
  std::vector<double> last_reading;         // the missing-value policy's held readings
  std::vector<std::uint64_t> held;
  std::vector<double> seen_lo, seen_hi;     // each sensor's least and largest reading so far

  std::string encode() const {
    nexting::io::byte_writer out;
    out.put(steps_done);
    out.put(overruns);
    out.put_vector(step_us);
    out.put_vector(light);
    for (const auto& p : light_predictions) out.put_vector(p);
    out.put_vector(last_reading);
    out.put_vector(held);
    out.put_vector(seen_lo);
    out.put_vector(seen_hi);
    return std::move(out.bytes());
  }
  static run_state decode(const std::string& bytes) {
    nexting::io::byte_reader in(bytes, "checkpoint section 'run'");
    constexpr std::size_t most = 2'000'000'000;
    run_state s;
    s.steps_done = in.get<std::uint64_t>("the steps done");
    s.overruns = in.get<std::uint64_t>("the overruns");
    s.step_us = in.get_vector<float>(most, "the step times");
    s.light = in.get_vector<double>(most, "the light series");
    for (auto& p : s.light_predictions) p = in.get_vector<float>(most, "the light predictions");
    s.last_reading = in.get_vector<double>(nexting::critterbot::sensor_count, "the last readings");
    s.held = in.get_vector<std::uint64_t>(nexting::critterbot::sensor_count, "the held counts");
    s.seen_lo = in.get_vector<double>(nexting::critterbot::sensor_count, "the least readings");
    s.seen_hi = in.get_vector<double>(nexting::critterbot::sensor_count, "the largest readings");
    in.finish();
    nexting::require(s.step_us.size() == s.steps_done && s.light.size() == s.steps_done + 1,
                             "checkpoint section 'run' is inconsistent: ", s.steps_done, " steps but ",
                             s.step_us.size(), " step times and ", s.light.size(), " light readings");
    return s;
  }
};

/// The options a resumed run takes over from its checkpoint.
inline std::string encode_options(const options& opt) {
  nexting::io::byte_writer out;
  out.put<std::uint64_t>(opt.seed);
  out.put<std::uint8_t>(opt.use_double);
  out.put_string(opt.log);
  out.put<std::uint8_t>(opt.skip_malformed);
  out.put<std::int64_t>(opt.steps);
  out.put<std::uint8_t>(opt.realtime);
  out.put<std::uint8_t>(opt.hold_missing);
  out.put<std::uint8_t>(opt.hold_long_gaps);
  out.put_string(opt.ranges_from);
  out.put<std::uint64_t>(opt.ranges.size());
  for (std::size_t s = 0; s < opt.ranges.size(); ++s) {
    out.put(opt.ranges[s].lo);
    out.put(opt.ranges[s].hi);
    out.put<std::uint8_t>(opt.measured_range[s]);
  }
  return std::move(out.bytes());
}

/// An absolute, normal form of a path given on the command line, so that a run does not depend on the
/// directory it was started in (a resume from elsewhere finds the same log).
inline std::string absolute_path(const std::string& path) {
  if (path.empty()) return path;
  std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
  if (!p.has_filename() && p != p.root_path()) p = p.parent_path();  // "DIR/" is DIR
  return p.string();
}

/// Refuses an option given with --resume that contradicts the run: a resumed run keeps what it learns
/// from and how (docs/experiment.md lists which options may change on resume).
inline void require_kept(const options& given, const char* name, bool differs, const std::string& run_has) {
  nexting::require(!given.was_given(name) || !differs, "--resume: ", name, " contradicts the run in ", given.resume,
                   ", which has ", run_has, ": a resumed run keeps it (leave ", name,
                   " out, or start a new run); nothing was changed");
}

/// The checkpoint's section that keeps the run's --checkpoint-every, which a resume without one goes on
/// with (a section of its own: checkpoints made before it have none, and resume as they did).
inline const char* checkpoint_every_section = "checkpoint every";
inline std::string encode_checkpoint_every(const options& opt) {
  nexting::io::byte_writer out;
  out.put<std::int64_t>(opt.checkpoint_every);
  return std::move(out.bytes());
}

/// opt with the checkpointed run's seed, source, precision, input handling, --checkpoint-every and
/// (unless given) step count; throws naming an option given that contradicts them. The options that may change on resume
/// (--steps, --checkpoint-every, --serve, --realtime, --no-progress, --no-analyze, and --threads of a wide
/// run) are taken as given.
inline options resumed_options(const options& given, const nexting::io::checkpoint& c) {
  nexting::io::byte_reader in(c.section("options"), "checkpoint section 'options'");
  options o = given;
  o.seed = in.get<std::uint64_t>("the seed");
  o.use_double = in.get<std::uint8_t>("the precision") != 0;
  o.log = in.get_string(4096, "the log path");
  o.skip_malformed = in.get<std::uint8_t>("skip_malformed") != 0;
  const auto steps = in.get<std::int64_t>("the steps");
  in.get<std::uint8_t>("realtime");  // pacing changes nothing that is learned: --realtime may change
  o.hold_missing = in.get<std::uint8_t>("the missing-value policy") != 0;
  o.hold_long_gaps = in.get<std::uint8_t>("the long-gap policy") != 0;
  o.ranges_from = in.get_string(4096, "the ranges' log");
  const auto count = in.get<std::uint64_t>("the range count");
  nexting::require(count == 0 || count == nexting::critterbot::sensor_count,
                   "checkpoint section 'options' has ", count, " input ranges");
  o.ranges.clear();
  o.measured_range.clear();
  for (std::uint64_t s = 0; s < count; ++s) {
    const double lo = in.get<double>("a range"), hi = in.get<double>("a range");
    o.ranges.push_back({lo, hi});
    o.measured_range.push_back(in.get<std::uint8_t>("a range's origin") != 0);
  }
  in.finish();

  const auto named = [](const std::string& path, const char* none) { return path.empty() ? std::string(none) : path; };
  require_kept(given, "--seed", given.seed != o.seed, "seed " + std::to_string(o.seed));
  require_kept(given, "--double", !o.use_double, "float32 weights");
  require_kept(given, "--log", absolute_path(given.log) != o.log, "source " + named(o.log, "the pen simulator"));
  require_kept(given, "--skip-malformed", !o.skip_malformed, "--skip-malformed off");
  require_kept(given, "--missing", given.hold_missing != o.hold_missing,
               std::string("--missing ") + (o.hold_missing ? "hold" : "error"));
  require_kept(given, "--long-gaps", given.hold_long_gaps != o.hold_long_gaps,
               std::string("--long-gaps ") + (o.hold_long_gaps ? "hold" : "error"));
  require_kept(given, "--ranges-from", absolute_path(given.ranges_from) != o.ranges_from,
               "its ranges from " + named(o.ranges_from, "the sensor limits"));
  // --out and --name may only name the folder that --resume names.
  const std::filesystem::path folder = absolute_path(given.resume);
  require_kept(given, "--out", absolute_path(given.out) != folder.parent_path().string(),
               "its folder " + folder.string() + " (named by --resume)");
  require_kept(given, "--name", given.name != folder.filename().string(),
               "its folder " + folder.string() + " (named by --resume)");
  for (const char* live : {"--robot-clock", "--give-up-after"})
    require_kept(given, live, true, "no --connect (a live run cannot be resumed)");
  if (!given.steps_given) {
    o.steps = static_cast<long>(steps);
    o.steps_given = true;  // the run's own count, which a log's end does not replace (its remaining rows only cut it)
  }
  o.realtime = given.realtime;
  if (!given.was_given("--checkpoint-every") && c.has(checkpoint_every_section)) {
    nexting::io::byte_reader every(c.section(checkpoint_every_section), "checkpoint section 'checkpoint every'");
    const auto n = every.get<std::int64_t>("the steps between checkpoints");
    every.finish();
    nexting::require(n >= 0 && n <= 1000000000, "checkpoint section 'checkpoint every' holds ", n);
    o.checkpoint_every = static_cast<long>(n);
  }
  return o;
}

// --- What ties a run folder, its checkpoint and its manifest together ---------------------------------

inline const char* identity_file_name = "run.json";

/// A run's identity: a random id made when it starts, and what it learns from. Written to RUN/run.json
/// before any other file, into each checkpoint, and into the manifest; --resume refuses a checkpoint whose
/// identity is not the folder's, and a log whose bytes changed.
struct run_identity {
  std::string run_id;       // 32 hex digits
  std::uint64_t seed = 0;
  bool use_double = false;
  std::string log;          // empty: the pen simulator
  std::string log_fnv1a;    // FNV-1a of the log's bytes, 16 hex digits; empty for the simulator

  std::string source() const { return log.empty() ? std::string("simulator") : "log " + log; }
  std::string precision() const { return use_double ? "float64" : "float32"; }

  std::string encode() const {
    nexting::io::byte_writer out;
    out.put_string(run_id);
    out.put(seed);
    out.put<std::uint8_t>(use_double);
    out.put_string(log);
    out.put_string(log_fnv1a);
    return std::move(out.bytes());
  }
  static run_identity decode(const std::string& bytes) {
    nexting::io::byte_reader in(bytes, "checkpoint section 'identity'");
    run_identity id;
    id.run_id = in.get_string(64, "the run id");
    id.seed = in.get<std::uint64_t>("the seed");
    id.use_double = in.get<std::uint8_t>("the precision") != 0;
    id.log = in.get_string(4096, "the log path");
    id.log_fnv1a = in.get_string(64, "the log hash");
    in.finish();
    return id;
  }
  std::string json() const {
    const nlohmann::ordered_json j = {{"run_id", run_id},
                                      {"seed", seed},
                                      {"scalar", precision()},
                                      {"log", log.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(log)},
                                      {"log_fnv1a", log.empty() ? nlohmann::ordered_json(nullptr)
                                                                : nlohmann::ordered_json(log_fnv1a)}};
    return j.dump(2) + "\n";
  }};

/// FNV-1a of a file's bytes, as 16 hex digits.
inline std::string file_fnv1a(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  nexting::require(static_cast<bool>(in), "cannot open '", path, "' to hash it");
  std::uint64_t hash = nexting::io::fnv1a(nullptr, 0);
  std::string chunk(1 << 16, '\0');
  while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0)
    hash = nexting::io::fnv1a(chunk.data(), static_cast<std::size_t>(in.gcount()), hash);
  nexting::require(!in.bad(), path, ": read error");
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

/// A new run's identity, with a random id; log_fnv1a is the hash of the log's bytes as the run read them.
inline run_identity new_run_identity(const options& opt, const std::string& log_fnv1a) {
  run_identity id;
  std::random_device random;  // /dev/urandom on Linux
  char text[9];
  for (int k = 0; k < 4; ++k) {
    std::snprintf(text, sizeof text, "%08x", static_cast<unsigned>(random()));
    id.run_id += text;
  }
  id.seed = opt.seed;
  id.use_double = opt.use_double;
  id.log = opt.log;
  id.log_fnv1a = log_fnv1a;
  return id;
}

/// Reads RUN/run.json (run_identity::json()), naming the file and what is wrong with it.
inline run_identity read_run_identity(const std::filesystem::path& folder) {
  const std::filesystem::path path = folder / identity_file_name;
  std::ifstream in(path, std::ios::binary);
  nexting::require(static_cast<bool>(in), "--resume: ", path.string(),
                           " is missing: the folder holds no run of this program (or one made before run ids)");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    run_identity id;
    id.run_id = j.at("run_id").get<std::string>();
    id.seed = j.at("seed").get<std::uint64_t>();
    id.use_double = j.at("scalar").get<std::string>() == "float64";
    id.log = j.at("log").is_null() ? std::string() : j.at("log").get<std::string>();
    id.log_fnv1a = j.at("log_fnv1a").is_null() ? std::string() : j.at("log_fnv1a").get<std::string>();
    nexting::require(id.run_id.size() == 32, path.string(), ": not a run identity (run_id '", id.run_id, "')");
    return id;
  } catch (const nlohmann::json::exception& e) {
    nexting::fail(path.string(), ": not a run identity (", e.what(), ")");
  }
}

/// Throws, naming every difference, unless the checkpoint's identity is the folder's, and unless the log
/// still has the bytes it had when the run started.
inline void require_same_run(const run_identity& folder, const run_identity& checkpoint,
                             const std::filesystem::path& run) {
  std::string differs;
  const auto compare = [&](const char* what, const std::string& theirs, const std::string& ours) {
    if (theirs != ours) differs += std::string(differs.empty() ? "" : "; ") + what + ": " + theirs +
                                   " in the checkpoint, " + ours + " in the run folder";
  };
  compare("seed", std::to_string(checkpoint.seed), std::to_string(folder.seed));
  compare("precision", checkpoint.precision(), folder.precision());
  compare("source", checkpoint.source(), folder.source());
  if (checkpoint.log == folder.log) compare("log content (FNV-1a)", checkpoint.log_fnv1a, folder.log_fnv1a);
  compare("run id", checkpoint.run_id, folder.run_id);
  nexting::require(differs.empty(), "--resume: ", (run / checkpoint_file_name).string(),
                           " does not belong to the run in ", run.string(), " (", identity_file_name, "): ", differs);
  if (!folder.log.empty()) {
    std::error_code error;
    nexting::require(std::filesystem::is_regular_file(folder.log, error), "--resume: the run's log ", folder.log,
                     " (", identity_file_name, ") ", std::filesystem::exists(folder.log, error) ?
                     "is not a regular file: a pipe or device cannot be read again from where the run stopped" :
                     "is missing: it was moved or deleted since the run started", "; nothing was changed");
    const std::string now = file_fnv1a(folder.log);
    nexting::require(now == folder.log_fnv1a, "--resume: the log ", folder.log,
                             " has changed since the run started (FNV-1a ", folder.log_fnv1a, " then, ", now,
                             " now); resuming would splice two different logs");
  }
}

/// The lock of a run folder to resume, taken before its checkpoint is read (run_folder_lock.hpp).
inline std::optional<run_folder_lock> lock_run_folder(const std::string& folder) {
  nexting::require(std::filesystem::is_directory(folder), "--resume: ", folder, " is not a run folder (no such folder)");
  std::optional<run_folder_lock> lock;
  lock.emplace(folder);
  return lock;
}

/// Reads a run folder's checkpoint, to learn its options before anything is built.
inline nexting::io::checkpoint read_run_checkpoint(const std::string& folder) {
  const std::filesystem::path path = std::filesystem::path(folder) / checkpoint_file_name;
  if (!std::filesystem::exists(path)) {
    std::ifstream manifest(std::filesystem::path(folder) / "manifest.json");
    bool resumable = true;
    try {
      if (manifest) resumable = nlohmann::json::parse(manifest).value("resumable", true);
    } catch (const nlohmann::json::exception&) {
    }
    nexting::require(resumable, "--resume: the run in ", folder, " cannot be resumed: manifest.json says "
                     "\"resumable\": false (a live robot or a log read from a pipe cannot go back, an off-policy run "
                     "is not checkpointed, and a run without --checkpoint-every that ran to its end has no checkpoint)");
    nexting::fail("--resume: ", path.string(), " does not exist (run with --checkpoint-every N to make one)");
  }
  // A device or a FIFO (/dev/zero) would be read without end.
  nexting::require(std::filesystem::is_regular_file(path), "--resume: ", path.string(),
                           " is not a regular file");
  return nexting::io::checkpoint::load(path.string());
}

}  // namespace critterbot_nexting
