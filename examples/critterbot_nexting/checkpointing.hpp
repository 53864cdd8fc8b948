#pragma once
// The main job's checkpoints (--checkpoint-every N, --resume DIR): everything the step loop needs to go
// on bit for bit, in one nexting::io::checkpoint file in the run folder.
//
// Sections: "options" (the run's seed, source and precision, which a resumed run takes over), "bank" (the
// learner bank), "source" (the simulator's state, or the next row of a log), and "run" (the steps done,
// φ of the current observation, the clamp counts, the step times and the light tracker's series). The
// run folder's .npy files are flushed before each checkpoint; on resume they are cut back to the rows the
// checkpoint names, so rows written after it (before a crash) are dropped and written again.

#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "nexting/critterbot/adapter.hpp"
#include "nexting/features/runtime_tile_coder.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/io/checkpoint.hpp"
#include "nexting/learn/learner_bank.hpp"

namespace critterbot_nexting {

inline const char* checkpoint_file_name = "checkpoint.ckpt";

/// The experiment a checkpoint belongs to, as text: its hash is the checkpoint's layout hash.
inline std::string experiment_identity(const options& opt, const nexting::runtime_tile_coder& coder,
                                       const std::vector<std::size_t>& targets, std::size_t gvfs) {
  std::ostringstream text;
  text << "critterbot_nexting seed " << opt.seed << " scalar " << (opt.use_double ? "float64" : "float32")
       << " source " << (opt.log.empty() ? std::string("simulator") : "log " + opt.log)
       << (opt.hold_long_gaps ? " long gaps held" : "") << " gvfs " << gvfs
       << " n " << coder.dimension() << " layout";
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
  std::vector<nexting::feature_index> phi;  // φ_t of the current observation
  std::vector<std::uint64_t> clamped;       // the normaliser's counts
  std::uint64_t overruns = 0;
  std::vector<float> step_us;
  std::vector<double> light;                // the light tracker's series
  std::vector<float> light_predictions[4];
  std::vector<double> last_reading;         // the missing-value policy's held readings
  std::vector<std::uint64_t> held;

  std::string encode() const {
    nexting::io::byte_writer out;
    out.put(steps_done);
    out.put_vector(phi);
    out.put_vector(clamped);
    out.put(overruns);
    out.put_vector(step_us);
    out.put_vector(light);
    for (const auto& p : light_predictions) out.put_vector(p);
    out.put_vector(last_reading);
    out.put_vector(held);
    return std::move(out.bytes());
  }
  static run_state decode(const std::string& bytes) {
    nexting::io::byte_reader in(bytes, "checkpoint section 'run'");
    constexpr std::size_t most = 2'000'000'000;
    run_state s;
    s.steps_done = in.get<std::uint64_t>("the steps done");
    s.phi = in.get_vector<nexting::feature_index>(nexting::critterbot::paper_feature_count, "phi");
    s.clamped = in.get_vector<std::uint64_t>(nexting::critterbot::sensor_count, "the clamp counts");
    s.overruns = in.get<std::uint64_t>("the overruns");
    s.step_us = in.get_vector<float>(most, "the step times");
    s.light = in.get_vector<double>(most, "the light series");
    for (auto& p : s.light_predictions) p = in.get_vector<float>(most, "the light predictions");
    s.last_reading = in.get_vector<double>(nexting::critterbot::sensor_count, "the last readings");
    s.held = in.get_vector<std::uint64_t>(nexting::critterbot::sensor_count, "the held counts");
    in.finish();
    nexting::detail::require(s.step_us.size() == s.steps_done && s.light.size() == s.steps_done + 1,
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
  return std::move(out.bytes());
}

/// opt with the checkpointed run's seed, source, precision and (unless given) step count.
inline options resumed_options(const options& given, const nexting::io::checkpoint& c) {
  nexting::io::byte_reader in(c.section("options"), "checkpoint section 'options'");
  options o = given;
  o.seed = in.get<std::uint64_t>("the seed");
  o.use_double = in.get<std::uint8_t>("the precision") != 0;
  o.log = in.get_string(4096, "the log path");
  o.skip_malformed = in.get<std::uint8_t>("skip_malformed") != 0;
  const auto steps = in.get<std::int64_t>("the steps");
  const bool realtime = in.get<std::uint8_t>("realtime") != 0;
  o.hold_missing = in.get<std::uint8_t>("the missing-value policy") != 0;
  o.hold_long_gaps = in.get<std::uint8_t>("the long-gap policy") != 0;
  in.finish();
  if (!given.steps_given) o.steps = static_cast<long>(steps);
  o.realtime = given.realtime || realtime;
  return o;
}

/// Reads a run folder's checkpoint, to learn its options before anything is built.
inline nexting::io::checkpoint read_run_checkpoint(const std::string& folder) {
  const std::filesystem::path path = std::filesystem::path(folder) / checkpoint_file_name;
  nexting::detail::require(std::filesystem::exists(path), "--resume: ", path.string(),
                           " does not exist (run with --checkpoint-every N to make one)");
  // A device or a FIFO (/dev/zero) would be read without end.
  nexting::detail::require(std::filesystem::is_regular_file(path), "--resume: ", path.string(),
                           " is not a regular file");
  return nexting::io::checkpoint::load(path.string());
}

}  // namespace critterbot_nexting
