#pragma once
// The paper's Critterbot experiment on top of the library: its tile coder over the 53 sensors' ranges
// (n = 6065 features, 457 active), its 2160 + 1 questions, and the pipeline that composes them.
//
// Tile coding. The paper's table is commented out and, read literally, does not give its counts:
// adjacent-pair (skip) tilings over a chain of sensors give 449 active features, not 457. Two choices
// make it exact, and both are the smallest that do:
//   1. the skip(0) and skip(1) pairs wrap around each sensor group (IRDistance9 pairs with IRDistance0,
//      and so on): the IR, light and motor sensors sit in rings around the robot, so their neighbours
//      wrap too. That gives 473 active;
//   2. the thermal strip tilings are (8, 2) instead of (8, 4), which removes 16.
// With R tiles per dimension (see tiling.hpp) this gives exactly n = 6064 tiles + 1 bias = 6065 and
// 457 active features, with no hashing and no collisions.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/sensors.hpp"
#include "nexting/features/tile_coder.hpp"
#include "nexting/features/tiling.hpp"
#include "nexting/gvf/cumulant.hpp"
#include "nexting/gvf/gamma.hpp"
#include "nexting/gvf/horde.hpp"
#include "nexting/gvf/question.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "nexting/learn/td_lambda.hpp"
#include "nexting/pipeline/pipeline.hpp"

namespace nexting::critterbot {

inline constexpr std::size_t paper_feature_count = 6065;
inline constexpr std::size_t paper_active_count = 457;
/// γ for the timescales 0.1 s, 0.5 s, 2 s and 8 s at 10 Hz.
inline constexpr std::array<double, 4> paper_gammas = {0.0, 0.8, 0.95, 0.9875};
inline constexpr double paper_lambda = 0.9;
inline constexpr std::size_t paper_feature_targets = 487;
/// 53 sensors × 4 γ + 487 features × 4 γ.
inline constexpr std::size_t paper_gvf_count = (sensor_count + paper_feature_targets) * paper_gammas.size();

/// α = 0.1 / (number of active features), the same for every GVF.
inline td_lambda paper_td_lambda() { return td_lambda{0.1 / static_cast<double>(paper_active_count)}; }

namespace adapter_detail {
/// Pairs of sensors in a group of `size` starting at `first`, `skip` sensors apart, wrapping around.
inline std::vector<std::array<std::size_t, 2>> ring_pairs(std::size_t first, std::size_t size, std::size_t skip) {
  std::vector<std::array<std::size_t, 2>> pairs;
  for (std::size_t k = 0; k < size; ++k) pairs.push_back({first + k, first + (k + 1 + skip) % size});
  return pairs;
}
inline std::vector<std::size_t> group(std::size_t first, std::size_t size) {
  std::vector<std::size_t> inputs(size);
  for (std::size_t k = 0; k < size; ++k) inputs[k] = first + k;
  return inputs;
}
}  // namespace adapter_detail

/// The paper's table as runtime tiling specifications over the 53 normalised sensors.
inline std::vector<tiling_spec> paper_layout() {
  using adapter_detail::group;
  using adapter_detail::ring_pairs;
  using s = tiling_spec;
  return {
      s::strip(8, 8, group(index::ir_distance, 10)),       s::strip(2, 4, group(index::ir_distance, 10)),
      s::joint(4, 4, ring_pairs(index::ir_distance, 10, 0)), s::joint(4, 4, ring_pairs(index::ir_distance, 10, 1)),
      s::strip(4, 8, group(index::light, 4)),              s::joint(4, 1, ring_pairs(index::light, 4, 0)),
      s::strip(8, 6, group(index::ir_light, 8)),           s::strip(4, 1, group(index::ir_light, 8)),
      s::joint(8, 1, ring_pairs(index::ir_light, 8, 0)),   s::joint(8, 1, ring_pairs(index::ir_light, 8, 1)),
      s::strip(8, 2, group(index::thermal, 8)),  // the table says (8, 4); see the header comment
      s::strip(8, 8, group(index::rotational_velocity, 1)), s::strip(8, 8, group(index::mag, 3)),
      s::strip(8, 8, group(index::accel, 3)),              s::strip(8, 4, group(index::motor_speed, 3)),
      s::joint(8, 8, ring_pairs(index::motor_speed, 3, 0)), s::strip(8, 2, group(index::motor_voltage, 3)),
      s::strip(8, 2, group(index::motor_current, 3)),      s::strip(4, 4, group(index::motor_temperature, 3)),
      s::strip(2, 4, group(index::overheating_flag, 1)),   s::strip(6, 4, group(index::last_action, 3)),
  };
}

/// Each sensor's raw limits (sensors.hpp) as the tile coder's input ranges: the paper's normalisation.
inline std::vector<input_range> sensor_ranges() {
  std::vector<input_range> ranges;
  for (const sensor_info& s : sensors()) ranges.push_back({s.lo, s.hi});
  return ranges;
}

/// Input ranges measured from rows of raw readings (T × 53: a log, a calibration run), as RLPark's
/// LogFiles.extractRanges does: each sensor's [min, max] over its finite readings. A sensor that never
/// changes there (or has no finite reading) keeps its limits, since a range of zero width tiles nothing;
/// measured_from says which sensors were measured.
struct measured_ranges {
  std::vector<input_range> ranges;
  std::vector<bool> measured_from;  // per sensor: true when its range came from the rows
};

inline measured_ranges measure_ranges(const Eigen::Ref<const Eigen::MatrixXd>& rows) {
  nexting::detail::require(rows.cols() == static_cast<Eigen::Index>(sensor_count), "critterbot: readings have ",
                           rows.cols(), " columns, expected one per sensor (", sensor_count, ")");
  measured_ranges out{sensor_ranges(), std::vector<bool>(sensor_count, false)};
  for (std::size_t s = 0; s < sensor_count; ++s) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index t = 0; t < rows.rows(); ++t) {
      const double x = rows(t, static_cast<Eigen::Index>(s));
      if (!std::isfinite(x)) continue;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (lo < hi && std::isfinite(hi - lo)) {
      out.ranges[s] = {lo, hi};
      out.measured_from[s] = true;
    }
  }
  return out;
}

/// The tile coder of the paper: the layout above over the 53 raw readings, each mapped to [0, 1] from its
/// range (the sensor limits unless given, e.g. ranges measured from a log), with a bias feature.
inline tile_coder make_tile_coder(std::uint64_t seed, std::vector<input_range> ranges = sensor_ranges()) {
  nexting::detail::require(ranges.size() == sensor_count, "critterbot: got ", ranges.size(), " input ranges, expected ",
                           sensor_count, " (one per sensor)");
  tile_coder_options options;
  options.seed = seed;
  options.bias = true;
  return tile_coder(std::move(ranges), paper_layout(), options);
}

/// What to do with a reading that is NaN or infinite (a sensor glitch, a dropped value).
enum class missing_policy {
  error,  ///< stop with an error naming the sensor and the step (the default)
  hold,   ///< keep the sensor's last finite reading, and count it
};

/// Applies a missing_policy to each raw observation before it is normalised.
class missing_values {
 public:
  explicit missing_values(missing_policy policy = missing_policy::error)
      : policy_(policy),
        last_(Eigen::VectorXd::Constant(sensor_count, std::numeric_limits<double>::quiet_NaN())),
        held_(sensor_count, 0) {}

  /// Checks the 53 readings of step `step`. With `error`, throws invalid_input naming the first non-finite
  /// sensor and the step; with `hold`, replaces each by the sensor's last finite reading (an error if the
  /// sensor has had none yet). On error nothing changes.
  void apply(Eigen::Ref<Eigen::VectorXd> raw, std::uint64_t step) {
    nexting::detail::require(static_cast<std::size_t>(raw.size()) == sensor_count, "critterbot: an observation has ",
                             raw.size(), " sensors, expected ", sensor_count);
    for (std::size_t i = 0; i < sensor_count; ++i) {
      const double v = raw[static_cast<Eigen::Index>(i)];
      if (std::isfinite(v)) continue;
      nexting::detail::require(policy_ == missing_policy::hold, "critterbot: sensor ", sensors()[i].name,
                               " is not finite (", v, ") at step ", step,
                               " (--missing hold keeps the last reading instead)");
      nexting::detail::require(std::isfinite(last_[static_cast<Eigen::Index>(i)]), "critterbot: sensor ", sensors()[i].name, " is not finite (", v,
                               ") at step ", step, " and has no earlier reading to hold");
    }
    for (std::size_t i = 0; i < sensor_count; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      if (std::isfinite(raw[k])) {
        last_[k] = raw[k];
      } else {
        raw[k] = last_[k];
        ++held_[i];
      }
    }
  }
  missing_policy policy() const noexcept { return policy_; }
  /// Per sensor, how many readings were held.
  const std::vector<std::uint64_t>& held_counts() const noexcept { return held_; }
  /// The last finite readings, NaN before a sensor's first (for checkpoints), and restoring them.
  const Eigen::VectorXd& last() const noexcept { return last_; }
  void restore(const Eigen::VectorXd& last, const std::vector<std::uint64_t>& held) {
    nexting::detail::require(static_cast<std::size_t>(last.size()) == sensor_count && held.size() == sensor_count,
                             "critterbot: missing_values::restore needs one value and count per sensor");
    last_ = last;
    held_ = held;
  }

 private:
  missing_policy policy_;
  Eigen::VectorXd last_;
  std::vector<std::uint64_t> held_;
};

/// Section 6's cumulant: the power drawn by the three wheels, Σ_i |MotorVoltage_i| × MotorCurrent_i, in
/// units of one motor's maximum (|command| 25 × current 255), from the scaled readings. The log
/// gives the current's magnitude, so the voltage's magnitude is used too.
struct motor_power {
  double operator()(const observation& next) const {
    double power = 0.0;
    for (std::size_t m = 0; m < 3; ++m)
      power += std::abs(2.0 * next.scaled(index::motor_voltage + m) - 1.0) * next.scaled(index::motor_current + m);
    return power;
  }
};

/// Section 6's γ: 0.1 when a light sensor is saturated, 0.95 otherwise (about a 2-second horizon).
struct light_saturation_gamma {
  /// Scaled light at or above which a sensor counts as saturated (1023 raw is 1.0).
  static constexpr double saturated = 0.99;
  double operator()(const observation& next) const {
    for (std::size_t k = 0; k < 4; ++k)
      if (next.scaled(index::light + k) >= saturated) return 0.1;
    return 0.95;
  }
};

/// The paper predicts each sensor as scaled to [0, 1], so that one step size suits all of them.
using sensor_question = gvf<scaled_sensor_cumulant>;
using feature_question = gvf<feature_cumulant>;
using power_question = gvf<function_cumulant<motor_power>, state_gamma<light_saturation_gamma>>;
using nexting_horde = horde<sensor_question, feature_question, power_question>;

/// The index of the GVF that predicts sensor s at timescale k (paper_gammas[k]).
constexpr std::size_t sensor_gvf(std::size_t sensor, std::size_t k) { return sensor * paper_gammas.size() + k; }
/// The index of the GVF that predicts the f-th chosen feature at timescale k.
constexpr std::size_t feature_gvf(std::size_t f, std::size_t k) {
  return sensor_count * paper_gammas.size() + f * paper_gammas.size() + k;
}
/// The index of the power GVF, after the paper's 2160.
inline constexpr std::size_t power_gvf = paper_gvf_count;

/// The 487 feature components the paper predicts, drawn without replacement from the n − 1 non-bias
/// features with this seed.
inline std::vector<std::size_t> choose_feature_targets(std::size_t feature_dimension, std::uint64_t seed) {
  nexting::detail::require(feature_dimension > paper_feature_targets, "critterbot: need more than ",
                           paper_feature_targets, " features to choose from, got ", feature_dimension);
  std::vector<std::size_t> all(feature_dimension - 1);
  for (std::size_t j = 0; j < all.size(); ++j) all[j] = j;
  std::mt19937_64 rng(seed ^ 0x66656174757265ULL);
  for (std::size_t k = 0; k < paper_feature_targets; ++k) {  // a partial Fisher-Yates shuffle
    const std::size_t pick = k + static_cast<std::size_t>(rng() % (all.size() - k));
    std::swap(all[k], all[pick]);
  }
  all.resize(paper_feature_targets);
  return all;
}

/// The paper's 2160 questions (53 sensors and 487 features, each at the four γ, λ = 0.9), in the order of
/// sensor_gvf and feature_gvf, followed by section 6's power question when with_power is set.
inline nexting_horde make_paper_horde(const std::vector<std::size_t>& feature_targets, bool with_power = true,
                                      std::size_t feature_dimension = paper_feature_count) {
  nexting_horde questions(sensor_count, feature_dimension);
  for (std::size_t s = 0; s < sensor_count; ++s)
    for (double gamma : paper_gammas) questions.add(sensor_question{{s}, {gamma}, paper_lambda});
  for (std::size_t feature : feature_targets)
    for (double gamma : paper_gammas) questions.add(feature_question{{feature}, {gamma}, paper_lambda});
  if (with_power) questions.add(power_question{{}, {"light-saturated", {}}, paper_lambda});
  return questions;
}

/// The paper's experiment composed: its tile coder, questions and TD(λ) learner bank.
template <class Scalar>
using nexting_pipeline = pipeline<tile_coder, nexting_horde, learner_bank<Scalar>>;

/// The paper's pipeline with this seed (tilings and the 487 feature targets): n = 6065, 2160 GVFs and,
/// with with_power, section 6's power GVF. ranges default to the sensor limits.
template <class Scalar>
nexting_pipeline<Scalar> make_paper_pipeline(std::uint64_t seed, std::vector<input_range> ranges = sensor_ranges(),
                                             bool with_power = true) {
  tile_coder coder = make_tile_coder(seed, std::move(ranges));
  nexting_horde questions = make_paper_horde(choose_feature_targets(coder.dimension(), seed), with_power, coder.dimension());
  return nexting_pipeline<Scalar>(std::move(coder), std::move(questions), paper_td_lambda());
}

}  // namespace nexting::critterbot
