#pragma once
// Online learning curves for P GVFs, as Horde's verifier computes them: each prediction v_t is held back
// until its return is known closely enough, then compared with that (truncated) return, and the squared
// errors are summed per window of W steps. Nothing of size T×P is stored.
//
// Returns. With the paper's state-dependent γ (section 6) the return of the prediction made at time t is
//   G_t = Σ_{k≥0} (Π_{j=1}^{k} γ_{t+j}) r_{t+k+1},
// and for a constant γ, G_t = Σ_k γ^k r_{t+k+1}. The verifier compares v_t with the truncated return
//   G_t^(H) = Σ_{k=0}^{H−1} (Π_{j=1}^{k} γ_{t+j}) r_{t+k+1} = r_{t+1} + γ_{t+1} (r_{t+2} + γ_{t+2} (…
//   r_{t+H})),
// which needs the cumulants r_{t+1} … r_{t+H}, so v_t is evaluated in the step that delivers r_{t+H}.
//
// The horizon rule (return_horizon). Each GVF declares the range [low, high] of its cumulant (normalised
// sensors and feature cumulants: [0, 1], the default) and its γ: a constant in [0, 1), or a state-dependent
// γ with an upper bound γ̄ < 1 (every γ_{t+1} must lie in [0, γ̄]; for a constant, γ̄ = γ). The neglected
// tail is G_t − G_t^(H) = (Π_{j=1}^{H} γ_{t+j}) G_{t+H}, with Π ≤ γ̄^H and |G_{t+H}| ≤ m / (1 − γ̄), where
// m = max(|low|, |high|). H is the smallest H ≥ 1 with
//   γ̄^H · m / (1 − γ̄) ≤ ε · (high − low),          ε = learning_curve_options::tolerance (1e-3),
// so every reported return is within ε of the signal's range of the untruncated one. For γ̄ = 0, H = 1; for
// a range [0, 1] it is H = ceil(log(ε (1 − γ)) / log γ): 39, 194 and 898 steps for γ = 0.8, 0.95 and 0.9875.
// A state-dependent γ uses the fixed horizon of its bound γ̄, whatever values γ takes (its return may be
// known earlier, when γ falls, but every prediction waits the same H steps).
//
// Exact sliding discounted sums. For each GVF the window of cumulants r_{t+1..t+H} slides one step per
// step, and the sum must be recomputed without O(H) work and without the unstable update
// S ← (S − r_oldest)/γ (its rounding error grows as γ^−t). A segment of steps is summarised by the pair
// (P, S) = (Π γ, discounted sum of r from the segment's start); two segments compose as
//   (P₁, S₁) ⊕ (P₂, S₂) = (P₁ P₂, S₁ + P₁ S₂),
// an associative operation with only products of values in [0, 1], hence stable. Time is cut into blocks of
// B = max(1, ⌊H/2⌋) steps. The current block keeps its forward aggregate (one multiply-add per step); a
// completed block's suffix aggregates (the backward recursion S_x = r_x + γ_x S_{x+1}, P_x = γ_x P_{x+1})
// are computed during the following block, one element per step. Because H ≥ 2B, a window [t+1, t+H] is
// at most the suffix of block c−2 (already complete), the full block c−1 and the forward prefix of the
// current block c, so
//   G_t^(H) = S_suffix + P_suffix (S_{c−1} + P_{c−1} S_forward),
// three multiply-adds. This is the backward recursion itself, regrouped: it matches an offline computation
// to rounding (≈1e-15 relative), with no drift over any run length, also for γ = 0 and γ_{t+1} = 0.
//
// Windows. Window k holds the predictions made at times t ∈ [kW, (k+1)W) (t counts step() calls from 0),
// W = learning_curve_options::window (3000 steps = 5 minutes of robot time at 10 Hz). Its row is finished,
// for every GVF at once, in the step that evaluates t = (k+1)W − 1 for the GVF with the longest horizon
// H_max: after (k+1)W + H_max − 1 calls of step(). Per window and GVF it reports
//   rmse            = sqrt(Σ_t (v_t − G_t^(H))² / W),
//   mean_gamma      = the mean of γ_{t+1} over the window's t (γ itself for a constant γ),
//   normalised_rmse = rmse × (1 − mean_gamma)          (the paper's RMSE normalised by 1/(1 − γ)).
// final_rmse(span) and final_normalised_rmse(span) combine the last span/W finished windows (span a multiple
// of W): sqrt(mean of rmse²) × (1 − mean γ over the span), exactly what one window of that span would give.
//
// Cost. One step costs O(P + number of horizon classes): per GVF about six multiply-adds (ingest, one
// backward-recursion element, the three-term query, the squared error), on contiguous, vectorisable columns
// of the GVFs that share a γ and a horizon. Memory is per GVF H predictions and 2B ≤ H cumulants (Scalar)
// and 2B suffix sums (double), about 16·H bytes for float: the paper's 2160 GVFs (horizons 1, 39, 194, 898)
// need about 10 MB. A step allocates nothing, except when a window finishes (one row is appended to each
// result matrix; reserve_windows() avoids even that).
//
// Use with a learner bank: its predictions() before a step are v_t = φ_tᵀθ_t (zero after construction,
// as θ_0 = 0), so
//   curve.step(bank.predictions(), r, gammas);  // v_t, r_{t+1}, γ_{t+1}
//   bank.step(phi, phi_next, r, gammas);
// and discounts_for(trace groups, γ̄) makes the curve's discounts parallel to the bank's trace groups, so
// that the same γ_{t+1} vector serves both.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/learn/trace_group.hpp"

namespace nexting::eval {

/// The values a cumulant can take, [low, high] with low < high; the horizon rule needs it up front, since
/// it cannot be known online. Normalised sensors and feature cumulants lie in [0, 1], the default.
struct signal_range {
  double low = 0.0;
  double high = 1.0;

  double width() const noexcept { return high - low; }
  /// max(|low|, |high|), the largest |r|.
  double magnitude() const noexcept { return std::max(std::abs(low), std::abs(high)); }
  bool contains(double value) const noexcept { return value >= low && value <= high; }

  void validate() const {
    detail::require(std::isfinite(low) && std::isfinite(high) && low < high && std::isfinite(high - low),
                    "signal_range: need finite low < high, got [", low, ", ", high, "]");
  }
};

/// The γ of a set of GVFs: a constant γ in [0, 1), or a state-dependent γ whose values γ_{t+1} are passed
/// to every step and never exceed `bound` < 1 (the horizon rule needs the bound).
struct discount {
  std::optional<double> constant_gamma;
  /// γ̄: the constant itself, or the largest value a state-dependent γ takes.
  double bound = 0.0;

  static discount constant(double gamma) { return {gamma, gamma}; }
  static discount state_dependent(double bound) { return {std::nullopt, bound}; }

  void validate() const {
    if (constant_gamma) {
      detail::require(std::isfinite(*constant_gamma) && *constant_gamma >= 0.0 && *constant_gamma < 1.0,
                      "discount: a constant gamma must be a finite number in [0, 1) (gamma = 1 has no finite "
                      "horizon), got ",
                      *constant_gamma);
      detail::require(bound == *constant_gamma,
                      "discount: the bound of a constant gamma must be the constant (", *constant_gamma,
                      "), got ", bound);
    } else {
      detail::require(
          std::isfinite(bound) && bound >= 0.0 && bound < 1.0,
          "discount: the bound of a state-dependent gamma must be a finite number in [0, 1), got ", bound);
    }
  }

  friend bool operator==(const discount& a, const discount& b) {
    return a.constant_gamma == b.constant_gamma && a.bound == b.bound;
  }
};

/// One discount per trace group, in the same order: a group's constant γ, or for a state-dependent group a
/// state-dependent discount bounded by state_dependent_bound.
inline std::vector<discount> discounts_for(const std::vector<trace_group>& groups,
                                           double state_dependent_bound) {
  std::vector<discount> discounts;
  discounts.reserve(groups.size());
  for (const trace_group& group : groups) {
    discounts.push_back(group.constant_gamma ? discount::constant(*group.constant_gamma)
                                             : discount::state_dependent(state_dependent_bound));
    discounts.back().validate();
  }
  return discounts;
}

/// The longest horizon return_horizon accepts (its buffers are O(H) per GVF).
inline constexpr std::size_t max_return_horizon = std::size_t{1} << 24;

/// The horizon rule: the smallest H ≥ 1 with γ̄^H · m / (1 − γ̄) ≤ ε · (high − low), m = range.magnitude()
/// (see the top of this file). 1 for γ̄ = 0; ceil(log(ε(1 − γ̄)) / log γ̄) for a range [0, 1].
inline std::size_t return_horizon(double gamma_bound, const signal_range& range, double tolerance) {
  detail::require(std::isfinite(gamma_bound) && gamma_bound >= 0.0 && gamma_bound < 1.0,
                  "return_horizon: the gamma bound must be a finite number in [0, 1), got ", gamma_bound);
  range.validate();
  detail::require(std::isfinite(tolerance) && tolerance > 0.0 && tolerance <= 1.0,
                  "return_horizon: the tolerance must be in (0, 1], got ", tolerance);
  if (gamma_bound == 0.0) return 1;
  // γ̄^H ≤ c; c ≥ γ̄ means H = 1 already suffices.
  const double c = tolerance * range.width() * (1.0 - gamma_bound) / range.magnitude();
  if (c >= gamma_bound) return 1;
  const double estimate = std::ceil(std::log(c) / std::log(gamma_bound));
  detail::require(c > 0.0 && std::isfinite(estimate) && estimate <= static_cast<double>(max_return_horizon),
                  "return_horizon: gamma ", gamma_bound, " with range [", range.low, ", ", range.high,
                  "] and tolerance ", tolerance, " needs a horizon beyond ", max_return_horizon, " steps");
  auto h = static_cast<std::size_t>(std::max(1.0, estimate));
  // Correct the rounding of the logarithms, so that H is exactly the smallest that satisfies the rule.
  while (std::pow(gamma_bound, static_cast<double>(h)) > c) ++h;
  while (h > 1 && std::pow(gamma_bound, static_cast<double>(h - 1)) <= c) --h;
  detail::require(h <= max_return_horizon, "return_horizon: the horizon exceeds ", max_return_horizon,
                  " steps");
  return h;
}

struct learning_curve_options {
  /// W, the steps per window: 3000 = 5 minutes at the robot's 10 Hz.
  std::size_t window = 3000;
  /// ε: a return counts as known when its neglected tail is at most ε × the cumulant's range width.
  double tolerance = 1e-3;

  void validate() const {
    detail::require(window >= 1, "learning_curve_options: the window must be at least 1 step, got ", window);
    detail::require(std::isfinite(tolerance) && tolerance > 0.0 && tolerance <= 1.0,
                    "learning_curve_options: the tolerance must be in (0, 1], got ", tolerance);
  }
};

template <class Scalar>
class learning_curve {
  static_assert(std::is_floating_point_v<Scalar>, "learning_curve's Scalar must be float or double");

 public:
  using scalar_type = Scalar;
  using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using row_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  /// A windows × P view of a result; valid until the next step() that finishes a window, or reset().
  using matrix_view = Eigen::Map<const row_matrix>;

  /// P = discount_of.size() GVFs; GVF i has γ discounts[discount_of[i]] and cumulant range ranges[i]
  /// (ranges empty: every cumulant in [0, 1]).
  learning_curve(std::vector<discount> discounts, const std::vector<std::size_t>& discount_of,
                 std::vector<signal_range> ranges = {}, learning_curve_options options = {})
      : discounts_(std::move(discounts)),
        discount_of_(discount_of),
        ranges_(std::move(ranges)),
        options_(options) {
    options_.validate();
    detail::require(!discount_of_.empty(), "learning_curve: there must be at least one GVF");
    detail::require(!discounts_.empty(), "learning_curve: there must be at least one discount");
    for (const discount& d : discounts_) d.validate();
    const std::size_t p = discount_of_.size();
    for (std::size_t i = 0; i < p; ++i)
      detail::require(discount_of_[i] < discounts_.size(), "learning_curve: GVF ", i, " names discount ",
                      discount_of_[i], " but there are only ", discounts_.size());
    if (ranges_.empty()) ranges_.assign(p, signal_range{});
    detail::require(ranges_.size() == p, "learning_curve: got ", ranges_.size(),
                    " signal ranges, expected one per GVF (", p, ") or none");
    for (const signal_range& range : ranges_) range.validate();

    horizon_.resize(p);
    for (std::size_t i = 0; i < p; ++i)
      horizon_[i] = return_horizon(discounts_[discount_of_[i]].bound, ranges_[i], options_.tolerance);
    max_horizon_ = *std::max_element(horizon_.begin(), horizon_.end());
    // Rows of the windows still being summed: from the one H_max is evaluating to the one being ingested.
    pending_rows_ = (max_horizon_ - 1) / options_.window + 2;

    // Horizon classes: the GVFs with the same discount and horizon, in order of first appearance.
    for (std::size_t i = 0; i < p; ++i) {
      auto found = std::find_if(classes_.begin(), classes_.end(), [&](const horizon_class& c) {
        return c.discount == discount_of_[i] && c.horizon == horizon_[i];
      });
      if (found == classes_.end()) {
        horizon_class c;
        c.discount = discount_of_[i];
        c.constant_gamma = discounts_[discount_of_[i]].constant_gamma;
        c.horizon = horizon_[i];
        c.block = std::max<std::size_t>(1, c.horizon / 2);
        classes_.push_back(std::move(c));
        found = classes_.end() - 1;
      }
      found->members.push_back(i);
    }
    for (horizon_class& c : classes_) {
      detail::checked_bytes("learning_curve: the predictions awaiting their returns", sizeof(Scalar),
                            {c.members.size(), c.horizon});
      const Eigen::Index n = idx(c.members.size()), ring = idx(2 * c.block);
      c.predictions.setZero(n, idx(c.horizon));
      c.cumulants.setZero(n, ring);
      c.suffix.setZero(n, ring);
      c.gammas.assign(2 * c.block, 0.0);
      c.suffix_p.assign(2 * c.block, 0.0);
      c.forward.setZero(n);
      c.full.setZero(n);
      c.value.setZero(n);
      c.error.setZero(n);
      c.sse.setZero(n, idx(pending_rows_));
      c.gamma_sum.assign(pending_rows_, 0.0);
    }
    gammas_next_.assign(discounts_.size(), 0.0);
    returns_.resize(idx(p));
    errors_.resize(idx(p));
    reset();
  }

  /// Forgets every step and every finished window, as at construction.
  void reset() {
    for (horizon_class& c : classes_) {
      c.predictions.setZero();
      c.cumulants.setZero();
      c.suffix.setZero();
      std::fill(c.gammas.begin(), c.gammas.end(), 0.0);
      std::fill(c.suffix_p.begin(), c.suffix_p.end(), 0.0);
      c.forward.setZero();
      c.forward_p = 1.0;
      c.full.setZero();
      c.full_p = 1.0;
      c.sse.setZero();
      std::fill(c.gamma_sum.begin(), c.gamma_sum.end(), 0.0);
    }
    returns_.setConstant(std::numeric_limits<double>::quiet_NaN());
    errors_.setConstant(std::numeric_limits<double>::quiet_NaN());
    rmse_.clear();
    normalised_.clear();
    mean_gamma_.clear();
    window_ends_.clear();
    steps_ = 0;
  }

  /// One step: v_t, the P predictions made at time t (of G_t), and the cumulants r_{t+1} that followed
  /// (user order, size P). Every discount must be constant; otherwise use the three-argument form.
  void step(const Eigen::Ref<const vector>& predictions, const Eigen::Ref<const vector>& cumulants) {
    check(predictions, cumulants);
    for (std::size_t d = 0; d < discounts_.size(); ++d) gammas_next_[d] = *discounts_[d].constant_gamma;
    step_unchecked(predictions, cumulants);
  }

  /// As above, with γ_{t+1} of every discount (size discount_count(), as learner_bank's next_gammas when the
  /// discounts come from discounts_for). A constant discount's value must equal the constant (as Scalar).
  void step(const Eigen::Ref<const vector>& predictions, const Eigen::Ref<const vector>& cumulants,
            const Eigen::Ref<const vector>& next_gammas) {
    check(predictions, cumulants, next_gammas);
    for (std::size_t d = 0; d < discounts_.size(); ++d) {
      const discount& spec = discounts_[d];
      gammas_next_[d] = spec.constant_gamma ? *spec.constant_gamma : static_cast<double>(next_gammas[idx(d)]);
    }
    step_unchecked(predictions, cumulants);
  }

  /// Throws, as step() would, unless these are a valid step; changes nothing. (For callers that check a
  /// whole batch before its first step.)
  void check(const Eigen::Ref<const vector>& predictions, const Eigen::Ref<const vector>& cumulants) const {
    for (std::size_t d = 0; d < discounts_.size(); ++d)
      detail::require(discounts_[d].constant_gamma.has_value(), "learning_curve: discount ", d,
                      " is state-dependent; pass gamma_{t+1} for every discount to step()");
    check_step(predictions, cumulants);
  }
  void check(const Eigen::Ref<const vector>& predictions, const Eigen::Ref<const vector>& cumulants,
             const Eigen::Ref<const vector>& next_gammas) const {
    check_step(predictions, cumulants);
    detail::require(static_cast<std::size_t>(next_gammas.size()) == discounts_.size(), "learning_curve: got ",
                    next_gammas.size(), " values of gamma_{t+1}, expected one per discount (",
                    discounts_.size(), ")");
    for (std::size_t d = 0; d < discounts_.size(); ++d) {
      const double gamma = static_cast<double>(next_gammas[idx(d)]);
      const discount& spec = discounts_[d];
      if (spec.constant_gamma) {
        detail::require(gamma == static_cast<double>(static_cast<Scalar>(*spec.constant_gamma)),
                        "learning_curve: discount ", d, " has constant gamma ", *spec.constant_gamma,
                        " but got ", gamma);
      } else {
        detail::require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= spec.bound,
                        "learning_curve: gamma_{t+1} of ", "discount ", d, " must be a finite number in [0, ",
                        spec.bound, "] (its bound), got ", gamma);
      }
    }
  }

  /// The truncated return G_t^(H) of the prediction evaluated in the last step, per GVF (user order): the
  /// prediction made at time evaluated(i) − 1. NaN for a GVF whose first H_i steps have not yet passed.
  const Eigen::VectorXd& returns() const noexcept { return returns_; }
  /// v_t − G_t^(H) for the same predictions, NaN where none was evaluated yet.
  const Eigen::VectorXd& errors() const noexcept { return errors_; }
  /// How many predictions of GVF i have been compared with their returns: steps() − H_i + 1, or 0.
  std::uint64_t evaluated(std::size_t i) const {
    const std::size_t h = horizon(i);
    return steps_ >= h ? steps_ - h + 1 : 0;
  }

  /// Finished windows.
  std::size_t window_count() const noexcept { return window_ends_.size(); }
  /// (k+1)·W for each finished window k: it holds the predictions made at times [kW, (k+1)W).
  const std::vector<std::uint64_t>& window_ends() const noexcept { return window_ends_; }
  /// RMSE × (1 − mean γ) per finished window and GVF (windows × P).
  matrix_view normalised_rmse() const { return view(normalised_); }
  /// The RMSE itself per finished window and GVF (windows × P).
  matrix_view rmse() const { return view(rmse_); }
  /// The mean of γ_{t+1} over each window's predictions, per GVF (windows × P).
  matrix_view mean_gamma() const { return view(mean_gamma_); }

  /// The RMSE of each GVF over the last `span` steps of finished windows (a multiple of W, at most
  /// window_count() × W), e.g. 18000 for the last 30 minutes.
  Eigen::VectorXd final_rmse(std::uint64_t span) const { return final_error(span, false); }
  /// final_rmse(span) × (1 − the mean γ_{t+1} over the span).
  Eigen::VectorXd final_normalised_rmse(std::uint64_t span) const { return final_error(span, true); }

  /// Reserves room for this many finished windows, so that finishing one allocates nothing either.
  void reserve_windows(std::size_t windows) {
    for (std::vector<double>* v : {&rmse_, &normalised_, &mean_gamma_}) v->reserve(windows * size());
    window_ends_.reserve(windows);
  }

  /// H_i, the steps of cumulants GVF i's prediction waits for.
  std::size_t horizon(std::size_t i) const { return horizon_[checked_gvf(i)]; }
  /// H_max: window k is finished after (k+1)·W + H_max − 1 steps.
  std::size_t max_horizon() const noexcept { return max_horizon_; }
  /// P, the number of GVFs.
  std::size_t size() const noexcept { return discount_of_.size(); }
  std::size_t discount_count() const noexcept { return discounts_.size(); }
  const discount& discount_at(std::size_t d) const {
    detail::require(d < discount_count(), "learning_curve: discount ", d, " is out of range for ", discount_count(),
                    " discounts");
    return discounts_[d];
  }
  std::size_t discount_of(std::size_t i) const { return discount_of_[checked_gvf(i)]; }
  const signal_range& range(std::size_t i) const { return ranges_[checked_gvf(i)]; }
  const learning_curve_options& options() const noexcept { return options_; }
  /// Calls of step() since construction or reset.
  std::uint64_t steps() const noexcept { return steps_; }

 private:
  /// The GVFs that share a discount and a horizon: their buffers advance in step, as columns of n values.
  struct horizon_class {
    std::size_t discount = 0;
    std::optional<double> constant_gamma;
    std::size_t horizon = 1, block = 1;                                 // H and B = max(1, ⌊H/2⌋)
    std::vector<std::size_t> members;                                   // user GVF indices
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> predictions;  // n × H, column t mod H = v_t
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> cumulants;    // n × 2B, column x mod 2B = r_{x+1}
    Eigen::MatrixXd suffix;         // n × 2B: S of step x to the end of its block
    std::vector<double> gammas;     // 2B: γ_{x+1}
    std::vector<double> suffix_p;   // 2B: Π γ of step x to the end of its block
    Eigen::VectorXd forward, full;  // S of the current block so far, and of the previous block
    double forward_p = 1.0, full_p = 1.0;
    Eigen::VectorXd value, error;   // this step's G and v − G
    Eigen::MatrixXd sse;            // n × pending rows: Σ (v − G)² per window still open
    std::vector<double> gamma_sum;  // pending rows: Σ γ_{t+1} per window still open
  };

  static Eigen::Index idx(std::size_t i) { return static_cast<Eigen::Index>(i); }

  std::size_t checked_gvf(std::size_t i) const {
    detail::require(i < size(), "learning_curve: GVF index ", i, " is out of range for ", size(), " GVFs");
    return i;
  }

  matrix_view view(const std::vector<double>& rows) const {
    return matrix_view(rows.data(), idx(window_count()), idx(size()));
  }

  void check_step(const Eigen::Ref<const vector>& predictions,
                  const Eigen::Ref<const vector>& cumulants) const {
    detail::require(static_cast<std::size_t>(predictions.size()) == size(), "learning_curve: got ",
                    predictions.size(), " predictions, expected one per GVF (", size(), ")");
    detail::require(static_cast<std::size_t>(cumulants.size()) == size(), "learning_curve: got ",
                    cumulants.size(), " cumulants, expected one per GVF (", size(), ")");
    for (std::size_t i = 0; i < size(); ++i) {
      const double v = static_cast<double>(predictions[idx(i)]), r = static_cast<double>(cumulants[idx(i)]);
      detail::require(std::isfinite(v), "learning_curve: the prediction of GVF ", i, " is not finite (", v,
                      ")");
      detail::require(std::isfinite(r), "learning_curve: the cumulant of GVF ", i, " is not finite (", r,
                      ")");
      detail::require(ranges_[i].contains(r), "learning_curve: the cumulant of GVF ", i, " is ", r,
                      ", outside its declared range [", ranges_[i].low, ", ", ranges_[i].high, "]");
    }
  }

  void step_unchecked(const Eigen::Ref<const vector>& predictions,
                      const Eigen::Ref<const vector>& cumulants) {
    const std::uint64_t t = steps_;
    const std::size_t ingest_row = static_cast<std::size_t>((t / options_.window) % pending_rows_);
    for (horizon_class& c : classes_) {
      const double gamma = gammas_next_[c.discount];
      const std::uint64_t b = c.block, block = t / b;
      const std::size_t j = static_cast<std::size_t>(t % b), ring = 2 * c.block;
      const auto slot = static_cast<std::size_t>(t % ring);
      const std::size_t n = c.members.size();

      // A new block: the finished one's forward aggregate becomes the previous block's.
      if (j == 0 && t > 0) {
        c.full = c.forward;
        c.full_p = c.forward_p;
        c.forward.setZero();
        c.forward_p = 1.0;
      }
      // Ingest v_t and (r_{t+1}, γ_{t+1}).
      const auto prediction_slot = static_cast<std::size_t>(t % c.horizon);
      for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Index user = idx(c.members[k]);
        c.predictions(idx(k), idx(prediction_slot)) = predictions[user];
        c.cumulants(idx(k), idx(slot)) = cumulants[user];
      }
      c.gammas[slot] = gamma;
      c.forward += c.forward_p * c.cumulants.col(idx(slot)).template cast<double>();
      c.forward_p *= gamma;
      c.gamma_sum[ingest_row] += gamma;

      // One element of the previous block's backward recursion, from its end.
      if (block >= 1) {
        const std::uint64_t x = block * b - 1 - j;
        const auto xs = static_cast<std::size_t>(x % ring);
        if (j == 0) {
          c.suffix.col(idx(xs)) = c.cumulants.col(idx(xs)).template cast<double>();
          c.suffix_p[xs] = c.gammas[xs];
        } else {
          const auto next = static_cast<std::size_t>((x + 1) % ring);
          c.suffix.col(idx(xs)) =
              c.cumulants.col(idx(xs)).template cast<double>() + c.gammas[xs] * c.suffix.col(idx(next));
          c.suffix_p[xs] = c.gammas[xs] * c.suffix_p[next];
        }
      }

      // Evaluate v_{t'} for t' = t + 1 − H: its window [t', t] of steps is complete.
      if (t + 1 < c.horizon) continue;
      const std::uint64_t evaluated = t + 1 - c.horizon, first_block = evaluated / b;
      const auto es = static_cast<std::size_t>(evaluated % ring);
      if (first_block == block)  // H = 1: the window is the current block's only step
        c.value = c.forward;
      else if (first_block + 1 == block)
        c.value = c.suffix.col(idx(es)) + c.suffix_p[es] * c.forward;
      else  // first_block + 2 == block, since H ≤ 2B + 1
        c.value = c.suffix.col(idx(es)) + c.suffix_p[es] * (c.full + c.full_p * c.forward);
      c.error =
          c.predictions.col(idx(static_cast<std::size_t>(evaluated % c.horizon))).template cast<double>() -
          c.value;
      const auto row = static_cast<std::size_t>((evaluated / options_.window) % pending_rows_);
      c.sse.col(idx(row)) += c.error.cwiseAbs2();
      for (std::size_t k = 0; k < n; ++k) {
        returns_[idx(c.members[k])] = c.value[idx(k)];
        errors_[idx(c.members[k])] = c.error[idx(k)];
      }
    }
    ++steps_;

    // Window k is finished when the longest horizon has evaluated t' = (k+1)W − 1.
    if (t + 1 >= max_horizon_ && (t + 2 - max_horizon_) % options_.window == 0)
      finish_window((t + 2 - max_horizon_) / options_.window - 1);
  }

  void finish_window(std::uint64_t k) {
    const auto row = static_cast<std::size_t>(k % pending_rows_);
    const double w = static_cast<double>(options_.window);
    const std::size_t p = size(), base = rmse_.size();
    for (std::vector<double>* v : {&rmse_, &normalised_, &mean_gamma_}) v->resize(base + p);
    for (horizon_class& c : classes_) {
      const double mean_gamma = c.constant_gamma ? *c.constant_gamma : c.gamma_sum[row] / w;
      for (std::size_t m = 0; m < c.members.size(); ++m) {
        const std::size_t i = base + c.members[m];
        rmse_[i] = std::sqrt(c.sse(idx(m), idx(row)) / w);
        mean_gamma_[i] = mean_gamma;
        normalised_[i] = rmse_[i] * (1.0 - mean_gamma);
      }
      c.sse.col(idx(row)).setZero();
      c.gamma_sum[row] = 0.0;
    }
    window_ends_.push_back((k + 1) * options_.window);
  }

  Eigen::VectorXd final_error(std::uint64_t span, bool normalised) const {
    const std::uint64_t w = options_.window;
    detail::require(span > 0 && span % w == 0,
                    "learning_curve: the final span must be a positive multiple of the ", "window (", w,
                    " steps), got ", span);
    detail::require(span / w <= window_count(), "learning_curve: the final span of ", span, " steps needs ",
                    span / w, " finished windows, there are ", window_count());
    const auto windows = static_cast<std::size_t>(span / w);
    const std::size_t p = size(), first = window_count() - windows;
    Eigen::VectorXd out(idx(p));
    for (std::size_t i = 0; i < p; ++i) {
      double squares = 0.0, gammas = 0.0;
      for (std::size_t k = first; k < window_count(); ++k) {
        squares += rmse_[k * p + i] * rmse_[k * p + i];
        gammas += mean_gamma_[k * p + i];
      }
      const double rmse = std::sqrt(squares / static_cast<double>(windows));
      const std::optional<double>& constant = discounts_[discount_of_[i]].constant_gamma;
      const double mean_gamma = constant ? *constant : gammas / static_cast<double>(windows);
      out[idx(i)] = normalised ? rmse * (1.0 - mean_gamma) : rmse;
    }
    return out;
  }

  std::vector<discount> discounts_;
  std::vector<std::size_t> discount_of_;  // user GVF → discount
  std::vector<signal_range> ranges_;
  learning_curve_options options_;
  std::vector<std::size_t> horizon_;  // user GVF → H
  std::size_t max_horizon_ = 1, pending_rows_ = 2;
  std::vector<horizon_class> classes_;
  std::vector<double> gammas_next_;                     // γ_{t+1} per discount, this step
  Eigen::VectorXd returns_, errors_;                    // user order
  std::vector<double> rmse_, normalised_, mean_gamma_;  // finished windows, row-major windows × P
  std::vector<std::uint64_t> window_ends_;
  std::uint64_t steps_ = 0;
};

}  // namespace nexting::eval
