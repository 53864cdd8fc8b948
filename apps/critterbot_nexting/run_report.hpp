#pragma once
// What critterbot_nexting reports: the manifest of a run folder, the step-time figures and a first
// look at the light predictions against their returns.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/nexting.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "checkpointing.hpp"
#include "cli.hpp"
#include "files.hpp"

namespace critterbot_nexting {

namespace cb = nexting::critterbot;

inline std::string format_duration(double seconds) {
  char text[32];
  const long s = static_cast<long>(std::lround(std::max(0.0, seconds)));
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", s / 3600, s / 60 % 60, s % 60);
  else if (s >= 60)
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%lds", s);
  return text;
}

/// The GVFs whose predictions the run folder keeps: every sensor at every γ, then the power GVF.
inline std::vector<std::size_t> recorded_gvfs() {
  std::vector<std::size_t> gvfs;
  for (std::size_t s = 0; s < cb::sensor_count; ++s)
    for (std::size_t k = 0; k < cb::paper_gammas.size(); ++k) gvfs.push_back(cb::sensor_gvf(s, k));
  gvfs.push_back(cb::power_gvf);
  return gvfs;
}

/// The name of a recorded prediction column, e.g. "Light0 gamma=0.9875" or "power (state-dependent gamma)".
inline std::string gvf_name(std::size_t gvf) {
  if (gvf == cb::power_gvf) return "power (state-dependent gamma)";
  std::ostringstream name;
  name << cb::sensors()[gvf / cb::paper_gammas.size()].name << " gamma=" << cb::paper_gammas[gvf % cb::paper_gammas.size()];
  return name.str();
}

/// How well one prediction tracked its return.
struct prediction_error {
  std::string name;
  double gamma = 0.0;
  double normalised_rmse = 0.0;  ///< RMSE × (1 − γ)
  long from = 0, to = 0;         ///< the steps compared
};

/// Keeps Light0 and its four predictions (a few MB at most) to compare them with the returns at the end.
/// The series a run keeps in memory are reserved for at most this many steps when it starts (a day at
/// 10 Hz), so that a large --steps does not claim its whole memory before the first step.
inline constexpr long max_reserved_steps = 864000;

class light_tracker {
 public:
  explicit light_tracker(long steps) {
    const auto up_front = static_cast<std::size_t>(std::min(steps, max_reserved_steps)) + 1;  // then they grow
    light_.reserve(up_front);
    for (auto& p : predictions_) p.reserve(up_front);
  }
  /// unit: the normalised sensors at t; row: the recorded predictions v_t (recorded_gvfs() order).
  void observe(const Eigen::VectorXd& unit, const std::vector<float>& row) {
    light_.push_back(unit[cb::index::light]);
    for (std::size_t k = 0; k < 4; ++k) predictions_[k].push_back(row[cb::sensor_gvf(cb::index::light, k)]);
  }

  /// The series so far (for checkpoints), and restoring them.
  const std::vector<double>& light() const noexcept { return light_; }
  const std::vector<float>& predictions(std::size_t k) const { return predictions_[k]; }
  void restore(std::vector<double> light, const std::vector<float> (&predictions)[4]) {
    light_ = std::move(light);
    for (std::size_t k = 0; k < 4; ++k) predictions_[k] = predictions[k];
  }

  /// Normalised RMSE of v_t against G_t = Σ_k γ^k r_{t+k+1} over the last 30 minutes (or the last fifth of a
  /// shorter run), leaving out the final steps whose truncated return is not yet within 1e-3 of the range.
  std::vector<prediction_error> evaluate() const {
    std::vector<prediction_error> errors;
    const long length = static_cast<long>(light_.size());
    for (std::size_t k = 0; k < 4; ++k) {
      const double gamma = cb::paper_gammas[k];
      const long tail = gamma == 0.0 ? 1 : static_cast<long>(std::ceil(std::log(1e-3 * (1 - gamma)) / std::log(gamma)));
      const long to = length - 1 - tail, from = std::max(0L, to - std::min(18000L, length / 5));
      if (to - from < 10) continue;
      std::vector<double> ret(static_cast<std::size_t>(length), 0.0);
      for (long t = length - 2; t >= 0; --t) ret[t] = light_[t + 1] + gamma * ret[t + 1];  // G_t = r_{t+1} + γ G_{t+1}
      double se = 0.0;
      for (long t = from; t < to; ++t) se += std::pow(predictions_[k][t] - ret[t], 2);
      errors.push_back({gvf_name(cb::sensor_gvf(cb::index::light, k)), gamma,
                        std::sqrt(se / static_cast<double>(to - from)) * (1 - gamma), from, to});
    }
    return errors;
  }

 private:
  std::vector<double> light_;
  std::vector<float> predictions_[4];
};

struct run_summary {
  long steps = 0;
  double wall_seconds = 0.0;
  std::vector<float> step_us;
  double peak_rss_mb = 0.0;
  bool realtime = false;
  long overruns = 0;
  std::vector<std::uint64_t> clamped;
  std::vector<nexting::input_range> ranges;  // the tile coder's, per sensor
  std::vector<bool> measured_range;          // per sensor: measured (--ranges-from) rather than its limits
  std::vector<double> seen_lo, seen_hi;      // the least and largest reading of each sensor in the run
  std::vector<std::uint64_t> held;  // readings that were NaN or infinite and held (--missing hold)
  std::vector<prediction_error> light;
  std::string interrupted_by;  // "SIGINT" or "SIGTERM" when a signal stopped the run before its last step
  bool robot_lost = false;     // a live run whose robot stayed out of reach for --give-up-after
  bool resumable = true;       // whether --resume can go on from where the run ended (a live robot cannot)

  /// The manifest's "status": what ended the run.
  std::string status() const { return robot_lost ? "robot_lost" : interrupted_by.empty() ? "complete" : "interrupted"; }

  /// The q-quantile of the step times (nearest rank).
  double step_quantile(double q) const {
    if (step_us.empty()) return 0.0;
    std::vector<float> sorted = step_us;
    const auto k = static_cast<std::size_t>(std::min<double>(sorted.size() - 1, std::floor(q * sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
    return sorted[k];
  }
  double step_mean() const {
    double sum = 0.0;
    for (float us : step_us) sum += us;
    return step_us.empty() ? 0.0 : sum / static_cast<double>(step_us.size());
  }
};

/// The fields of manifest.json that every run has, the paper's and the wide one (sharded_job.hpp): the
/// build, the run and its source, its status, its steps and the features.
inline void put_run_fields(nlohmann::ordered_json& j, const options& opt, const run_identity& identity,
                           const std::string& source, const run_summary& summary, std::size_t scalar_bytes,
                           const nexting::tile_coder& coder) {
  j["compiler"] = __VERSION__;
  j["run_id"] = identity.run_id;
  j["source"] = source;
  if (!identity.log.empty()) j["log_fnv1a"] = identity.log_fnv1a;
  j["status"] = summary.status();
  j["resumable"] = summary.resumable;
  if (!summary.interrupted_by.empty()) j["interrupted_by"] = summary.interrupted_by;
  j["seed"] = opt.seed;
  j["steps"] = summary.steps;
  j["step_seconds"] = 0.1;
  j["realtime"] = opt.realtime;
  j["scalar"] = scalar_bytes == 4 ? "float32" : "float64";
  j["n"] = coder.dimension();
  j["active_features"] = coder.active_count();
}

/// Writes manifest.json atomically: it says the run is complete, so the job writes it last.
template <class Scalar>
void write_manifest(const std::filesystem::path& folder, const options& opt, const run_identity& identity,
                    const std::string& source,
                    const nexting::tile_coder& coder, const nexting::learner_bank<Scalar>& bank,
                    const std::vector<std::size_t>& targets, const std::vector<std::size_t>& recorded,
                    const run_summary& summary) {
  using json = nlohmann::ordered_json;
  json j;
  j["program"] = "critterbot_nexting";
  j["nexting_version"] = NEXTING_VERSION_STRING;
  j["eigen_version"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                       std::to_string(EIGEN_MINOR_VERSION);
  put_run_fields(j, opt, identity, source, summary, sizeof(Scalar), coder);
  j["gvf_count"] = bank.size();
  j["paper_gvf_count"] = cb::paper_gvf_count;
  j["power_gvf"] = cb::power_gvf;
  j["parameters"] = {{"alpha", bank.params().alpha},
                     {"lambda", cb::paper_lambda},
                     {"gammas", cb::paper_gammas},
                     {"renormalise_below", bank.options().renormalise_below},
                     {"theta0", 0},
                     {"power_gamma", "0.1 when a light sensor is saturated (normalised >= " +
                                         nlohmann::json(cb::light_saturation_gamma::saturated).dump() + "), else 0.95"}};
  json groups = json::array();
  for (std::size_t g = 0; g < bank.group_count(); ++g) {
    const auto& group = bank.group(g);
    groups.push_back({{"lambda", group.lambda},
                      {"gamma", group.constant_gamma ? json(*group.constant_gamma) : json("state-dependent")}});
  }
  j["trace_groups"] = groups;
  json sensors = json::array();
  for (std::size_t s = 0; s < cb::sensor_count; ++s) {
    const auto& info = cb::sensors()[s];
    const nexting::input_range& range = summary.ranges[s];
    const bool seen = summary.seen_lo[s] <= summary.seen_hi[s];
    sensors.push_back({{"name", info.name},
                       {"lo", range.lo},
                       {"hi", range.hi},
                       {"range_from", summary.measured_range[s] ? "measured" : "sensor limits"},
                       {"limits", {info.lo, info.hi}},
                       {"seen", seen ? json{summary.seen_lo[s], summary.seen_hi[s]} : json(nullptr)},
                       {"share_used", seen ? json((summary.seen_hi[s] - summary.seen_lo[s]) / (range.hi - range.lo)) : json(nullptr)},
                       {"clamped", summary.clamped[s]}});
  }
  j["sensors"] = sensors;
  j["ranges_from"] = opt.ranges_from.empty() ? json("sensor limits") : json(opt.ranges_from);
  json layout = json::array();
  for (const auto& spec : coder.layout())
    layout.push_back({{"type", spec.type == nexting::tiling_spec::kind::strip ? "strip" : "joint"},
                      {"resolution", spec.resolution},
                      {"tilings", spec.tilings},
                      {"inputs", spec.inputs}});
  j["tile_layout"] = layout;
  j["tile_bias"] = true;
  j["feature_targets"] = targets;
  j["gvf_order"] = "GVF 4*s+k predicts sensor s at gammas[k]; GVF 212+4*f+k predicts feature feature_targets[f] at "
                   "gammas[k]; GVF 2160 is the power GVF";
  json columns = json::array();
  for (std::size_t gvf : recorded) columns.push_back(gvf_name(gvf));
  j["prediction_columns"] = columns;
  j["prediction_gvfs"] = recorded;
  j["files"] = {
      {"sensors.npy", "(steps+1) x 53 float64: raw readings of the observation at each time t, sensors order"},
      {"actions.npy", "steps x 3 float64: the wheel commands taken from t to t+1"},
      {"predictions.npy", "(steps+1) x 213 float32: v_t = phi_t' theta_t of prediction_gvfs at each t"},
      {"power.npy", "steps x 2 float64: the power cumulant r_{t+1} and its gamma_{t+1}"},
      {"weights.npy", "gvf_count x n float32: final weights theta"},
      {"step_times_us.npy", "steps float32: compute time of each step (normalise, tile-code, cumulants, TD)"}};
  j["step_time_us"] = {{"mean", summary.step_mean()},
                       {"p50", summary.step_quantile(0.5)},
                       {"p99", summary.step_quantile(0.99)},
                       {"max", summary.step_quantile(1.0)}};
  j["wall_seconds"] = summary.wall_seconds;
  j["realtime_overruns"] = summary.overruns;
  j["peak_rss_mb"] = summary.peak_rss_mb;
  json light = json::object();
  for (const auto& l : summary.light) light[l.name] = l.normalised_rmse;
  j["light0_normalised_rmse"] = light;
  write_file_atomically(folder / "manifest.json", j.dump(2) + "\n");
}

inline std::string format_summary(const run_summary& s, const std::filesystem::path& folder) {
  std::ostringstream out;
  char line[256];
  out << "\nSummary\n";
  std::snprintf(line, sizeof line, "  steps          %ld (%s of robot time) in %s of wall time\n", s.steps,
                format_duration(s.steps * 0.1).c_str(), format_duration(s.wall_seconds).c_str());
  out << line;
  std::snprintf(line, sizeof line, "  step time      mean %.0f us, p50 %.0f us, p99 %.0f us, max %.0f us\n", s.step_mean(),
                s.step_quantile(0.5), s.step_quantile(0.99), s.step_quantile(1.0));
  out << line;
  if (s.realtime) {
    std::snprintf(line, sizeof line, "  10 Hz budget   p50 uses %.1f%% of the 100 ms cycle, p99 %.1f%%; %ld overruns\n",
                  s.step_quantile(0.5) / 1000.0, s.step_quantile(0.99) / 1000.0, s.overruns);
    out << line;
  }
  std::snprintf(line, sizeof line, "  peak memory    %.0f MB (resident)\n", s.peak_rss_mb);
  out << line;
  // Per-sensor counts, on one line, when any is nonzero.
  const auto counts = [&](const char* label, const std::vector<std::uint64_t>& per_sensor) {
    if (std::none_of(per_sensor.begin(), per_sensor.end(), [](std::uint64_t c) { return c != 0; })) return;
    out << label;
    for (std::size_t i = 0; i < per_sensor.size(); ++i)
      if (per_sensor[i]) out << cb::sensors()[i].name << " " << per_sensor[i] << "  ";
    out << "\n";
  };
  counts("  clamped        ", s.clamped);
  counts("  missing, held  ", s.held);
  if (!s.light.empty()) {
    out << "  Light0 predictions against their returns (RMSE x (1-gamma), lower is better):\n";
    for (const auto& e : s.light) {
      std::snprintf(line, sizeof line, "    %-22s %.4f   (steps %ld-%ld)\n", e.name.c_str(), e.normalised_rmse, e.from,
                    e.to);
      out << line;
    }
  }
  if (!s.interrupted_by.empty())
    out << "  interrupted    by " << s.interrupted_by
        << (s.resumable ? ": resume with --resume\n" : " (its source cannot go back: it cannot be resumed)\n");
  if (s.robot_lost) out << "  robot lost     out of reach for --give-up-after: the run ended early\n";
  out << "  run folder     " << folder.string() << "\n";
  return out.str();
}

}  // namespace critterbot_nexting
