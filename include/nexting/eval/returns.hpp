#pragma once
// Returns G_t of many GVFs over a recorded run, for offline evaluation (equation 1 and section 6).
//
// Indexing. A run has T steps t = 0, ..., T−1. Row t of the cumulant matrix holds r_{t+1}, the cumulant
// received on the step from t to t+1, and row t of a γ sequence holds γ_{t+1}, the discount of that
// same transition (what learner_bank::step takes with φ_t, φ_{t+1}). The return is
//   G_t = r_{t+1} + γ_{t+1} G_{t+1} = Σ_{k≥0} (Π_{j=1}^{k} γ_{t+j}) r_{t+k+1},
// the fixed point that TD(λ) (equation 3 with γ_{t+1}) approximates; with a constant γ it is equation 1.
// (Section 6 writes the product as Π_{j=0}^{k} γ_{t+j}; read literally that would discount r_{t+1} by
// γ_t, which its own equation 3 does not, so the product here starts at j = 1.)
//
// Truncation. The run ends at T, so the backward recursion starts from G_T = 0 and every computed
// return misses the tail D_t G_T, with D_t = Π_{s=t}^{T−1} γ_{s+1} (the product of the γ rows t..T−1).
// The tail rule, per GVF i with discount group g:
//   M_i   = max_t |r^i_{t+1}|                         (the largest cumulant magnitude of the run)
//   B_i   = M_i / (1 − γmax_g)  (+∞ if γmax_g = 1 and M_i > 0, 0 if M_i = 0)
//           where γmax_g is the largest γ_{t+1} of the run; B_i bounds |G_T| as long as the cumulants
//           stay within the run's range and γ ≤ γmax after the run (for a cumulant in [0, c] whose
//           minimum is 0 this is the signal-range bound (max r − min r)/(1 − γmax));
//   S_i   = max r^i − min r^i, the signal range, or M_i when the signal is constant (S_i = 0);
//   the return G^i_t is *defined* iff D_t × B_i ≤ ε S_i, with ε = relative_tolerance (default 1e-3),
// i.e. iff the neglected tail is at most 0.1% of the signal range. (A GVF whose cumulant is always 0
// has B_i = 0, so all its returns are defined.) D_t never decreases as t grows, so the defined steps of
// a GVF are a prefix [0, defined_until[i]); defined_steps() gives the prefix where every GVF is defined.
// For a constant γ and a cumulant with min 0 and max c > 0, D_t = γ^{T−t}, so the last m − 1 steps are
// undefined, m the smallest integer with γ^m/(1 − γ) ≤ ε: 897 steps for γ = 0.9875 and ε = 1e-3 (about
// 90 s at 10 Hz), 193 for 0.95, 38 for 0.8 and none for γ = 0.
//
// The recursion runs in double whatever the output type, so a float table loses nothing to the sum.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"

namespace nexting::eval {

/// A T×P table: row t holds one value for each of the P GVFs.
template <class Scalar>
using row_matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct return_options {
  /// ε of the tail rule: a return is defined when its neglected tail is at most ε × the signal range.
  double relative_tolerance = 1e-3;

  void validate() const {
    detail::require(std::isfinite(relative_tolerance) && relative_tolerance > 0.0,
                    "returns: relative_tolerance must be a finite number > 0, got ", relative_tolerance);
  }
};

/// Where the returns of a run are accurate (see the tail rule in the header comment).
struct return_tails {
  /// T, the number of steps.
  std::size_t steps = 0;
  /// Per GVF: its returns at t < defined_until[i] are defined, those at t ≥ defined_until[i] are not.
  std::vector<std::size_t> defined_until;
  /// Per GVF: B_i, the bound on |G| used for the neglected tail (may be +∞).
  std::vector<double> bound;
  /// Per GVF: ε S_i, the largest tail error allowed.
  std::vector<double> tolerance;
};

/// The number of leading steps at which every GVF's return is defined: min_i defined_until[i] (T if
/// there are no GVFs). Feed an offline regression the steps t < defined_steps(tails).
inline std::size_t defined_steps(const return_tails& tails) {
  std::size_t steps = tails.steps;
  for (std::size_t until : tails.defined_until) steps = std::min(steps, until);
  return steps;
}

/// The same for a subset of the GVFs.
inline std::size_t defined_steps(const return_tails& tails, const std::vector<std::size_t>& gvfs) {
  std::size_t steps = tails.steps;
  for (std::size_t i : gvfs) {
    detail::require(i < tails.defined_until.size(), "returns: GVF index ", i, " is out of range for ",
                    tails.defined_until.size(), " GVFs");
    steps = std::min(steps, tails.defined_until[i]);
  }
  return steps;
}

/// The returns of a run and where they are defined.
template <class Scalar>
struct return_table {
  /// T×P: values(t, i) = G^i_t, truncated at the end of the run.
  row_matrix<Scalar> values;
  return_tails tails;

  /// The number of leading steps at which every return is defined.
  std::size_t defined_steps() const { return eval::defined_steps(tails); }
};

namespace returns_detail {

template <class Derived>
void check_cumulants(const Eigen::MatrixBase<Derived>& cumulants) {
  detail::require(cumulants.rows() > 0, "returns: the cumulants have no steps (0 rows)");
  detail::require(cumulants.cols() > 0, "returns: the cumulants have no GVFs (0 columns)");
  for (Eigen::Index t = 0; t < cumulants.rows(); ++t)
    for (Eigen::Index i = 0; i < cumulants.cols(); ++i)
      detail::require(std::isfinite(static_cast<double>(cumulants(t, i))), "returns: the cumulant of GVF ", i,
                      " at step ", t, " is not finite (", cumulants(t, i), ")");
}

inline void check_gamma(double gamma, const char* what, std::size_t index, Eigen::Index step) {
  if (std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0) return;
  if (step < 0)
    detail::fail("returns: gamma of ", what, " ", index, " must be a finite number in [0, 1], got ", gamma);
  detail::fail("returns: gamma of ", what, " ", index, " at step ", step,
               " must be a finite number in [0, 1], got ", gamma);
}

/// The tail rule's B_i and ε S_i from each GVF's smallest and largest cumulant and γmax.
inline void tail_bounds_from(const std::vector<double>& lo, const std::vector<double>& hi,
                             const std::vector<double>& gamma_max, const return_options& options, return_tails& tails) {
  const std::size_t p = lo.size();
  tails.bound.resize(p);
  tails.tolerance.resize(p);
  for (std::size_t i = 0; i < p; ++i) {
    const double magnitude = std::max(std::abs(lo[i]), std::abs(hi[i]));
    const double range = hi[i] - lo[i] > 0.0 ? hi[i] - lo[i] : magnitude;
    if (magnitude == 0.0)
      tails.bound[i] = 0.0;
    else if (gamma_max[i] >= 1.0)
      tails.bound[i] = std::numeric_limits<double>::infinity();
    else
      tails.bound[i] = magnitude / (1.0 - gamma_max[i]);
    tails.tolerance[i] = options.relative_tolerance * range;
  }
}

/// The same from the run's cumulants (column-wise extremes).
template <class Derived>
void tail_bounds(const Eigen::MatrixBase<Derived>& cumulants, const std::vector<double>& gamma_max,
                 const return_options& options, return_tails& tails) {
  const auto p = static_cast<std::size_t>(cumulants.cols());
  std::vector<double> lo(p, std::numeric_limits<double>::infinity()),
      hi(p, -std::numeric_limits<double>::infinity());
  for (Eigen::Index t = 0; t < cumulants.rows(); ++t)
    for (std::size_t i = 0; i < p; ++i) {
      const double r = static_cast<double>(cumulants(t, static_cast<Eigen::Index>(i)));
      lo[i] = std::min(lo[i], r);
      hi[i] = std::max(hi[i], r);
    }
  tail_bounds_from(lo, hi, gamma_max, options, tails);
}

/// The backward recursion one step at a time, from t = T−1 down: G_t = r_{t+1} + γ_{t+1} G_{t+1} in
/// double, and where each GVF's returns become defined (tails.defined_until, from tails' bounds).
class recursion {
 public:
  recursion(std::size_t steps, std::size_t group_count, const std::vector<std::size_t>& group_of, return_tails& tails)
      : group_of_(group_of), tails_(tails), threshold_(group_of.size()), found_(group_of.size(), false),
        tail_(group_count, 1.0), value_(group_of.size(), 0.0) {
    // Defined iff D_t ≤ tolerance / bound: the threshold on the group's tail product.
    for (std::size_t i = 0; i < threshold_.size(); ++i)
      threshold_[i] =
          tails.bound[i] == 0.0 ? std::numeric_limits<double>::infinity() : tails.tolerance[i] / tails.bound[i];
    tails.steps = steps;
    tails.defined_until.assign(group_of.size(), 0);
  }
  /// Step t: cumulant(i) is r^i_{t+1}, gamma[g] is γ_{t+1} of group g; write(i, G^i_t) for each GVF.
  template <class Cumulant, class Write>
  void step(std::size_t t, Cumulant&& cumulant, const std::vector<double>& gamma, Write&& write) {
    for (std::size_t g = 0; g < tail_.size(); ++g) tail_[g] *= gamma[g];  // D_t
    for (std::size_t i = 0; i < value_.size(); ++i) {
      const std::size_t g = group_of_[i];
      value_[i] = static_cast<double>(cumulant(i)) + gamma[g] * value_[i];
      write(i, value_[i]);
      if (!found_[i] && tail_[g] <= threshold_[i]) {
        found_[i] = true;
        ++defined_;
        tails_.defined_until[i] = t + 1;
      }
    }
  }
  /// Whether every GVF's return is defined at the last step taken (and so at every earlier one).
  bool all_defined() const { return defined_ == value_.size(); }

 private:
  const std::vector<std::size_t>& group_of_;
  return_tails& tails_;
  std::vector<double> threshold_;
  std::vector<bool> found_;
  std::vector<double> tail_, value_;
  std::size_t defined_ = 0;
};

/// The backward recursion over a T×P cumulant matrix. gamma_row(t, out) writes γ_{t+1} of each discount
/// group into out (size G); group_of maps GVF → group. Writes G_t through write(t, i, value) and fills
/// tails.defined_until.
template <class Derived, class GammaRow, class Write>
void backward(const Eigen::MatrixBase<Derived>& cumulants, std::size_t group_count,
              const std::vector<std::size_t>& group_of, GammaRow&& gamma_row, Write&& write,
              return_tails& tails) {
  const auto steps = static_cast<std::size_t>(cumulants.rows());
  recursion r(steps, group_count, group_of, tails);
  std::vector<double> gamma(group_count);
  for (std::size_t t = steps; t-- > 0;) {
    gamma_row(t, gamma);
    const auto row = static_cast<Eigen::Index>(t);
    r.step(
        t, [&](std::size_t i) { return cumulants(row, static_cast<Eigen::Index>(i)); }, gamma,
        [&](std::size_t i, double g) { write(t, i, g); });
  }
}

/// Fails, before any return is written, if a return would be beyond `largest` (the largest finite value of
/// the output type): |G^i_t| ≤ min(Σ_t |r^i_t|, bound_i), so only when that exceeds `largest` is the
/// recursion run once more, dry, to find the first return that overflows.
template <class Derived, class GammaRow>
void check_no_overflow(const Eigen::MatrixBase<Derived>& cumulants, std::size_t group_count,
                       const std::vector<std::size_t>& group_of, GammaRow&& gamma_row, const return_tails& tails,
                       double largest, const char* type) {
  const std::size_t p = group_of.size();
  std::vector<double> sums(p, 0.0);
  for (Eigen::Index t = 0; t < cumulants.rows(); ++t)
    for (std::size_t i = 0; i < p; ++i) sums[i] += std::abs(static_cast<double>(cumulants(t, static_cast<Eigen::Index>(i))));
  bool possible = false;
  for (std::size_t i = 0; i < p; ++i) possible = possible || std::min(sums[i], tails.bound[i]) > largest;
  if (!possible) return;
  return_tails scratch = tails;
  backward(cumulants, group_count, group_of, gamma_row,
           [&](std::size_t t, std::size_t i, double g) {
             detail::require(std::abs(g) <= largest, "returns: the return of GVF ", i, " at step ", t, " is ", g,
                             ", beyond the largest ", type, "; scale its cumulants down");
           },
           scratch);
}

template <class Derived>
void check_groups(const Eigen::MatrixBase<Derived>& gammas, const std::vector<std::size_t>& group_of,
                  Eigen::Index steps, Eigen::Index gvfs) {
  detail::require(static_cast<Eigen::Index>(group_of.size()) == gvfs, "returns: group_of has ",
                  group_of.size(), " entries, expected one per GVF (", gvfs, ")");
  detail::require(gammas.rows() == steps, "returns: the gamma sequences have ", gammas.rows(),
                  " rows, expected one per step (", steps, ")");
  detail::require(gammas.cols() > 0, "returns: there must be at least one gamma sequence");
  for (std::size_t i = 0; i < group_of.size(); ++i)
    detail::require(group_of[i] < static_cast<std::size_t>(gammas.cols()), "returns: GVF ", i,
                    " names gamma sequence ", group_of[i], " but there are only ", gammas.cols());
  for (Eigen::Index t = 0; t < gammas.rows(); ++t)
    for (Eigen::Index g = 0; g < gammas.cols(); ++g)
      check_gamma(static_cast<double>(gammas(t, g)), "sequence", static_cast<std::size_t>(g), t);
}

template <class Derived>
std::vector<double> group_gamma_max(const Eigen::MatrixBase<Derived>& gammas,
                                    const std::vector<std::size_t>& group_of) {
  std::vector<double> per_group(static_cast<std::size_t>(gammas.cols()), 0.0);
  for (Eigen::Index t = 0; t < gammas.rows(); ++t)
    for (Eigen::Index g = 0; g < gammas.cols(); ++g)
      per_group[static_cast<std::size_t>(g)] =
          std::max(per_group[static_cast<std::size_t>(g)], static_cast<double>(gammas(t, g)));
  std::vector<double> per_gvf(group_of.size());
  for (std::size_t i = 0; i < group_of.size(); ++i) per_gvf[i] = per_group[group_of[i]];
  return per_gvf;
}

inline std::vector<std::size_t> identity(std::size_t p) {
  std::vector<std::size_t> group_of(p);
  for (std::size_t i = 0; i < p; ++i) group_of[i] = i;
  return group_of;
}

/// Output as Scalar: a return beyond its largest value is an error, not an inf.
template <class Scalar>
constexpr double largest_of = static_cast<double>(std::numeric_limits<Scalar>::max());
template <class Scalar>
constexpr const char* type_name = sizeof(Scalar) == 4 ? "float" : "double";

template <class Scalar, class Derived, class Write>
return_tails run_constant(const Eigen::MatrixBase<Derived>& cumulants, const std::vector<double>& gammas,
                          const return_options& options, Write&& write) {
  constexpr double largest = largest_of<Scalar>;
  constexpr const char* type = type_name<Scalar>;
  options.validate();
  check_cumulants(cumulants);
  detail::require(static_cast<Eigen::Index>(gammas.size()) == cumulants.cols(), "returns: got ",
                  gammas.size(), " constant gammas, expected one per GVF (", cumulants.cols(), ")");
  for (std::size_t i = 0; i < gammas.size(); ++i) check_gamma(gammas[i], "GVF", i, -1);
  return_tails tails;
  tail_bounds(cumulants, gammas, options, tails);
  const auto gamma_row = [&](std::size_t, std::vector<double>& out) { std::copy(gammas.begin(), gammas.end(), out.begin()); };
  check_no_overflow(cumulants, gammas.size(), identity(gammas.size()), gamma_row, tails, largest, type);
  backward(cumulants, gammas.size(), identity(gammas.size()), gamma_row, write, tails);
  return tails;
}

template <class Scalar, class Derived, class GammaDerived, class Write>
return_tails run_sequences(const Eigen::MatrixBase<Derived>& cumulants,
                           const Eigen::MatrixBase<GammaDerived>& gammas,
                           const std::vector<std::size_t>& group_of, const return_options& options,
                           Write&& write) {
  constexpr double largest = largest_of<Scalar>;
  constexpr const char* type = type_name<Scalar>;
  options.validate();
  check_cumulants(cumulants);
  check_groups(gammas, group_of, cumulants.rows(), cumulants.cols());
  return_tails tails;
  tail_bounds(cumulants, group_gamma_max(gammas, group_of), options, tails);
  const auto gamma_row = [&](std::size_t t, std::vector<double>& out) {
    for (std::size_t g = 0; g < out.size(); ++g)
      out[g] = static_cast<double>(gammas(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(g)));
  };
  const auto groups = static_cast<std::size_t>(gammas.cols());
  check_no_overflow(cumulants, groups, group_of, gamma_row, tails, largest, type);
  backward(cumulants, groups, group_of, gamma_row, write, tails);
  return tails;
}

}  // namespace returns_detail

/// Returns with a constant γ per GVF. cumulants: T×P (row t = r_{t+1}, any storage order, float or
/// double); gammas: P values in [0, 1]. Throws nexting::invalid_input on empty input, a size mismatch,
/// a non-finite cumulant or a γ outside [0, 1].
template <class Scalar = double, class Derived>
return_table<Scalar> compute_returns(const Eigen::MatrixBase<Derived>& cumulants,
                                     const std::vector<double>& gammas, const return_options& options = {}) {
  static_assert(std::is_floating_point_v<Scalar>, "compute_returns: Scalar must be float or double");
  return_table<Scalar> table;
  table.values.resize(cumulants.rows(), cumulants.cols());
  table.tails =
      returns_detail::run_constant<Scalar>(cumulants, gammas, options, [&](std::size_t t, std::size_t i, double g) {
        table.values(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) = static_cast<Scalar>(g);
      });
  return table;
}

/// Returns with state-dependent γ (section 6), shared by groups of GVFs as trace groups are: gammas is
/// T×G (row t holds γ_{t+1} of each of the G sequences) and GVF i uses column group_of[i] (size P; a
/// horde's group_of() and the next_gammas of horde::evaluate fit directly). A constant-γ group is a
/// constant column. Throws nexting::invalid_input on a size mismatch, a group index ≥ G, a non-finite
/// cumulant or a γ outside [0, 1].
template <class Scalar = double, class Derived, class GammaDerived>
return_table<Scalar> compute_returns(const Eigen::MatrixBase<Derived>& cumulants,
                                     const Eigen::MatrixBase<GammaDerived>& gammas,
                                     const std::vector<std::size_t>& group_of,
                                     const return_options& options = {}) {
  static_assert(std::is_floating_point_v<Scalar>, "compute_returns: Scalar must be float or double");
  return_table<Scalar> table;
  table.values.resize(cumulants.rows(), cumulants.cols());
  table.tails = returns_detail::run_sequences<Scalar>(
      cumulants, gammas, group_of, options, [&](std::size_t t, std::size_t i, double g) {
        table.values(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) = static_cast<Scalar>(g);
      });
  return table;
}

/// One γ sequence per GVF: gammas is T×P.
template <class Scalar = double, class Derived, class GammaDerived>
return_table<Scalar> compute_returns_per_gvf(const Eigen::MatrixBase<Derived>& cumulants,
                                             const Eigen::MatrixBase<GammaDerived>& gammas,
                                             const return_options& options = {}) {
  detail::require(gammas.cols() == cumulants.cols(), "returns: got ", gammas.cols(),
                  " gamma sequences, expected one per GVF (", cumulants.cols(), ")");
  return compute_returns<Scalar>(
      cumulants, gammas, returns_detail::identity(static_cast<std::size_t>(cumulants.cols())), options);
}

/// In place, for runs too large to hold twice (120,000 × 2160 floats is 1 GB): data holds the
/// cumulants on entry and the returns on exit. Validates everything before writing anything.
template <class Scalar>
return_tails compute_returns_in_place(row_matrix<Scalar>& data, const std::vector<double>& gammas,
                                      const return_options& options = {}) {
  // Row t is read before it is written and never read again, so the recursion may overwrite it.
  return returns_detail::run_constant<Scalar>(data, gammas, options, [&](std::size_t t, std::size_t i, double g) {
    data(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) = static_cast<Scalar>(g);
  });
}

template <class Scalar, class GammaDerived>
return_tails compute_returns_in_place(row_matrix<Scalar>& data, const Eigen::MatrixBase<GammaDerived>& gammas,
                                      const std::vector<std::size_t>& group_of,
                                      const return_options& options = {}) {
  return returns_detail::run_sequences<Scalar>(
      data, gammas, group_of, options, [&](std::size_t t, std::size_t i, double g) {
        data(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) = static_cast<Scalar>(g);
      });
}

/// The returns of a run too long to hold as a T×P table (120,000 × 2161 floats is 1 GB), with O(P)
/// memory: the caller gives each row of cumulants r_{t+1} and discounts γ_{t+1} twice, first forward
/// (t = 0, ..., T−1, for the tail rule's extremes and γmax) and then backward (t = T−1, ..., 0, the same
/// rows), and gets G_t in the backward pass. The returns and tails are those of compute_returns, bit for
/// bit. A return beyond Scalar's largest value is an error there too, but at its step of the backward
/// pass rather than before the first.
template <class Scalar = double>
class streamed_returns {
 public:
  /// group_of maps each GVF to one of group_count γ sequences (horde::group_of()).
  streamed_returns(std::vector<std::size_t> group_of, std::size_t group_count, const return_options& options = {})
      : group_of_(std::move(group_of)), group_count_(group_count), options_(options),
        lo_(group_of_.size(), std::numeric_limits<double>::infinity()),
        hi_(group_of_.size(), -std::numeric_limits<double>::infinity()), gamma_max_(group_count, 0.0),
        gamma_(group_count) {
    options.validate();  // (the recursion holds references to the members: neither copied nor moved)
    detail::require(!group_of_.empty(), "returns: there must be at least one GVF");
    detail::require(group_count > 0, "returns: there must be at least one gamma sequence");
    for (std::size_t i = 0; i < group_of_.size(); ++i)
      detail::require(group_of_[i] < group_count, "returns: GVF ", i, " names gamma sequence ", group_of_[i],
                      " but there are only ", group_count);
  }

  streamed_returns(const streamed_returns&) = delete;
  streamed_returns& operator=(const streamed_returns&) = delete;

  /// The forward pass, row t = steps so far. Throws invalid_input, taking nothing, on a wrong size, a
  /// non-finite cumulant or a γ outside [0, 1].
  template <class Cumulants, class Gammas>
  void forward(const Eigen::MatrixBase<Cumulants>& r, const Eigen::MatrixBase<Gammas>& gamma) {
    detail::require(!recursion_, "returns: forward() after the backward pass began");
    check_row(r, gamma, static_cast<Eigen::Index>(steps_));
    for (std::size_t i = 0; i < group_of_.size(); ++i) {
      const double v = static_cast<double>(r[static_cast<Eigen::Index>(i)]);
      lo_[i] = std::min(lo_[i], v);
      hi_[i] = std::max(hi_[i], v);
    }
    for (std::size_t g = 0; g < group_count_; ++g)
      gamma_max_[g] = std::max(gamma_max_[g], static_cast<double>(gamma[static_cast<Eigen::Index>(g)]));
    ++steps_;
  }

  /// The backward pass, row t = T−1 first: writes G_t into out (P values) and says whether every GVF's
  /// return is defined at t (then at every earlier step too).
  template <class Cumulants, class Gammas>
  bool backward(const Eigen::MatrixBase<Cumulants>& r, const Eigen::MatrixBase<Gammas>& gamma,
                Eigen::VectorXd& out) {
    if (!recursion_) begin_backward();
    detail::require(left_ > 0, "returns: backward() was given more rows than forward() (", steps_, ")");
    const std::size_t t = left_ - 1;
    check_row(r, gamma, static_cast<Eigen::Index>(t));
    for (std::size_t g = 0; g < group_count_; ++g) gamma_[g] = static_cast<double>(gamma[static_cast<Eigen::Index>(g)]);
    out.resize(static_cast<Eigen::Index>(group_of_.size()));
    recursion_->step(
        t, [&](std::size_t i) { return r[static_cast<Eigen::Index>(i)]; }, gamma_,
        [&](std::size_t i, double g) {
          detail::require(std::abs(g) <= returns_detail::largest_of<Scalar>, "returns: the return of GVF ", i,
                          " at step ", t, " is ", g, ", beyond the largest ", returns_detail::type_name<Scalar>,
                          "; scale its cumulants down");
          out[static_cast<Eigen::Index>(i)] = g;
        });
    --left_;
    return recursion_->all_defined();
  }

  /// Where the returns are defined: complete once the backward pass has reached t = 0.
  const return_tails& tails() const { return tails_; }
  std::size_t steps() const { return steps_; }

 private:
  void begin_backward() {
    detail::require(steps_ > 0, "returns: the cumulants have no steps (0 rows)");
    std::vector<double> per_gvf(group_of_.size());
    for (std::size_t i = 0; i < group_of_.size(); ++i) per_gvf[i] = gamma_max_[group_of_[i]];
    returns_detail::tail_bounds_from(lo_, hi_, per_gvf, options_, tails_);
    recursion_.emplace(steps_, group_count_, group_of_, tails_);
    left_ = steps_;
  }
  template <class Cumulants, class Gammas>
  void check_row(const Eigen::MatrixBase<Cumulants>& r, const Eigen::MatrixBase<Gammas>& gamma, Eigen::Index t) const {
    detail::require(r.size() == static_cast<Eigen::Index>(group_of_.size()), "returns: step ", t, " has ", r.size(),
                    " cumulants, expected one per GVF (", group_of_.size(), ")");
    detail::require(gamma.size() == static_cast<Eigen::Index>(group_count_), "returns: step ", t, " has ",
                    gamma.size(), " gammas, expected one per sequence (", group_count_, ")");
    for (Eigen::Index i = 0; i < r.size(); ++i)
      detail::require(std::isfinite(static_cast<double>(r[i])), "returns: the cumulant of GVF ", i, " at step ", t,
                      " is not finite (", r[i], ")");
    for (Eigen::Index g = 0; g < gamma.size(); ++g)
      returns_detail::check_gamma(static_cast<double>(gamma[g]), "sequence", static_cast<std::size_t>(g), t);
  }

  std::vector<std::size_t> group_of_;
  std::size_t group_count_;
  return_options options_;
  std::vector<double> lo_, hi_, gamma_max_, gamma_;
  std::size_t steps_ = 0, left_ = 0;
  return_tails tails_;
  std::optional<returns_detail::recursion> recursion_;
};

}  // namespace nexting::eval
