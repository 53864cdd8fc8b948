#pragma once
// The offline optimum of equation 5 for P GVFs at once:
//   θ*^i = argmin_θ Σ_{t<N} (φ_tᵀθ − G^i_t)²,   i.e.   (ΦᵀΦ) θ*^i = Φᵀ G^i,
// from the normal equations, which offline_accumulator gathers one step at a time.
//
// Which steps. The regression must only see steps whose return is defined (returns.hpp's tail rule).
// Those are a prefix of the run for every GVF, and this file takes the simplest correct choice: feed the
// steps t < defined_steps(tails), where *every* GVF's return is defined, to one accumulator shared by
// all GVFs (add_defined does exactly that). GVFs with short horizons lose the last steps of the run
// (897 at γ = 0.9875, ε = 1e-3: under 1% of the paper's 120,000), and ΦᵀΦ stays one matrix.
//
// ΦᵀΦ. φ is binary, so step t adds 1 to the entries (i, j), i ≤ j, of its active features: integer
// counts (uint32, exact), upper triangle of an n×n array. Steps are buffered in batches and the
// counts are added tile by tile (512×512 tiles, 1 MiB, so that a tile stays in cache while the batch
// runs over it); with threads, tiles are shared out among them.
//
// ΦᵀG. Adding G_t to the |φ_t| rows at every step would cost 457 × 2160 operations a step at the
// paper's size. Instead, with the running prefix sum C_t = Σ_{s<t} G_s (a P-vector in double), a
// feature active on the steps [a, b) contributes Σ_{s=a}^{b−1} G_s = C_b − C_a. So at step t a feature
// that switches on does row −= C_t, one that switches off does row += C_t, and the features still on
// at the end get += C_N when the statistics are read. On the pen simulator 50 of the 457 features
// switch on (and 50 off) per step, so this costs about a fifth of the direct sum. The batch is
// processed in column panels of the n×P sums that fit in cache; with threads, panels are shared out.
//
// Solving. ΦᵀΦ is singular: the indicators of each tiling sum to the bias, and features never seen
// are zero columns. The default adds a ridge ε I to it, with
//   ε = relative_ridge × trace(ΦᵀΦ)/n,   relative_ridge = 1e-6 by default,
// (trace/n is the average number of steps a feature is active), and factors it with Eigen's LLT (in
// place, blocked); the n×P right-hand side is solved by column blocks, one per thread. Scaling ε with
// the trace makes the solution independent of the run's length for the same data distribution, and
// bounds the condition number by about n / relative_ridge (the largest eigenvalue is at most n times
// trace/n), 6e9 at the paper's size. As ε → 0 the ridge solution tends to the minimum-norm
// least-squares solution; the ridge shrinks the directions of small eigenvalues λ by ε/λ. Measured
// effect (tests/test_offline_optimum.cpp, n = 105, T = 2000): predictions within 3e-5 of the returns'
// scale of the minimum-norm ones, training RMSE higher by 2e-10 (relative); at the paper's size
// (bench/bench_offline_optimum.cpp) dividing ε by 100 lowers every GVF's training RMSE, by at most
// 5.5e-5 of itself (4.1e-5 of the RMS of its returns). Eigen's LDLT is unblocked (3.4× slower than
// LLT at n = 3000 here), so it is not used. offline_method::min_norm is the rank-revealing path:
// Eigen's CompleteOrthogonalDecomposition of ΦᵀΦ gives (ΦᵀΦ)⁺ΦᵀG = Φ⁺G exactly, but in O(n³)
// unblocked work: use it for n up to a few thousand. training_rmse() measures a solution's fit on the
// accumulated steps, from the same statistics.
//
// Memory: the counts (8n² bytes: whole numbers in double, so that solve_and_release can factor them in
// place), the n×P sums (8nP) and one batch; solve() adds an n×n double matrix and the n×P right-hand
// side, solve_and_release() nothing (it factors the counts and solves into the sums, which it frees).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/core/threads.hpp"
#include "nexting/eval/returns.hpp"
#include "nexting/features/sparse_features.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace nexting::eval {

enum class offline_method {
  /// (ΦᵀΦ + εI) θ = ΦᵀG by Eigen's LLT; ε = relative_ridge × trace(ΦᵀΦ)/n. The default.
  ridge_cholesky,
  /// θ = (ΦᵀΦ)⁺ ΦᵀG, the minimum-norm least-squares solution, by Eigen's CompleteOrthogonalDecomposition.
  /// Exact, rank-revealing and O(n³) unblocked: for small n.
  min_norm,
};

struct offline_options {
  offline_method method = offline_method::ridge_cholesky;
  /// ε / (trace(ΦᵀΦ)/n) for ridge_cholesky; must be > 0 (ΦᵀΦ of tile-coded features is singular).
  double relative_ridge = 1e-6;

  void validate() const {
    detail::require(method == offline_method::ridge_cholesky || method == offline_method::min_norm,
                    "offline optimum: unknown method");
    if (method == offline_method::ridge_cholesky)
      detail::require(std::isfinite(relative_ridge) && relative_ridge > 0.0,
                      "offline optimum: relative_ridge must be a finite number > 0 for ridge_cholesky (use "
                      "offline_method::min_norm for no ridge), got ",
                      relative_ridge);
  }
};

/// θ* for every GVF, and predictions with it.
template <class Scalar>
struct offline_solution {
  static_assert(std::is_floating_point_v<Scalar>, "offline_solution's Scalar must be float or double");
  using matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// n×P: column i is θ*^i.
  matrix weights;
  offline_method method = offline_method::ridge_cholesky;
  /// ε, the ridge added to the diagonal of ΦᵀΦ (0 for min_norm).
  double ridge = 0.0;
  /// The numerical rank of ΦᵀΦ found by min_norm; n for ridge_cholesky (ΦᵀΦ + εI has full rank).
  std::size_t rank = 0;
  /// N, the number of steps fitted.
  std::uint64_t steps = 0;

  std::size_t feature_dimension() const noexcept { return static_cast<std::size_t>(weights.rows()); }
  std::size_t gvf_count() const noexcept { return static_cast<std::size_t>(weights.cols()); }

  /// φᵀθ*^i for every GVF i into out (size P).
  void predict(const sparse_features& phi, Eigen::Ref<vector> out) const {
    detail::require(phi.dimension() == feature_dimension(), "offline optimum: phi has dimension ",
                    phi.dimension(), ", the solution has ", feature_dimension(), " features");
    detail::require(static_cast<std::size_t>(out.size()) == gvf_count(),
                    "offline optimum: the output has size ", out.size(), ", expected ", gvf_count());
    out.setZero();
    for (feature_index j : phi) out += weights.row(static_cast<Eigen::Index>(j)).transpose();
  }
  vector predict(const sparse_features& phi) const {
    vector out(static_cast<Eigen::Index>(gvf_count()));
    predict(phi, out);
    return out;
  }
};

namespace offline_detail {
/// Storage on 64-byte cache lines, so that threads writing neighbouring panels or tiles never share one.
template <class T>
struct cache_aligned {
  using value_type = T;
  static constexpr std::align_val_t alignment{64};
  cache_aligned() = default;
  template <class U>
  cache_aligned(const cache_aligned<U>&) noexcept {}
  T* allocate(std::size_t count) { return static_cast<T*>(::operator new(count * sizeof(T), alignment)); }
  void deallocate(T* pointer, std::size_t) noexcept { ::operator delete(pointer, alignment); }
  template <class U>
  bool operator==(const cache_aligned<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const cache_aligned<U>&) const noexcept {
    return false;
  }
};
template <class T>
using aligned_vector = std::vector<T, cache_aligned<T>>;
constexpr std::size_t round_up(std::size_t value, std::size_t multiple) {
  return (value + multiple - 1) / multiple * multiple;
}
}  // namespace offline_detail

/// Optional layout parameters of offline_accumulator: the defaults suit any size; the tests shrink
/// them to exercise every boundary.
struct offline_layout {
  /// Steps per batch; 0: as many as fit 32 MiB of returns, in [64, 4096].
  std::size_t batch_steps = 0;
  /// Side of the count tiles; 0: 512.
  std::size_t count_tile = 0;
  /// GVFs per panel of ΦᵀG; 0: the largest of 64, 32, 16, 8 for which a panel (n rows) fits 1 MiB.
  std::size_t panel_width = 0;
};

/// Gathers ΦᵀΦ, ΦᵀG and Σ G² over the steps fed to it, and solves equation 5 from them.
/// Not safe to use from several threads at once (reading the statistics first adds the pending batch).
class offline_accumulator {
 public:
  using count_type = std::uint32_t;

  /// n features, P GVFs.
  offline_accumulator(std::size_t feature_dimension, std::size_t gvf_count, offline_layout layout = {})
      : n_(feature_dimension), p_(gvf_count) {
    detail::require(n_ > 0 && n_ <= max_feature_dimension,
                    "offline optimum: feature dimension must be in [1, ", max_feature_dimension, "], got ",
                    n_);
    detail::require(p_ > 0, "offline optimum: there must be at least one GVF");
    // Every size product below must fit before it is formed (2^61 GVFs once wrapped sizeof(double) x P to 0).
    detail::checked_bytes("offline optimum: Phi'G (features x GVFs)", sizeof(double), {n_, p_});
    detail::checked_bytes("offline optimum: Phi'Phi (features x features)", sizeof(double), {n_, n_});
    batch_steps_ = layout.batch_steps
                       ? layout.batch_steps
                       : std::clamp<std::size_t>((std::size_t{32} << 20) / (sizeof(double) * p_), 64, 4096);
    tile_ = layout.count_tile ? layout.count_tile : 512;
    if (layout.panel_width) {
      panel_ = layout.panel_width;
    } else {
      panel_ = 64;
      while (panel_ > 8 && n_ * panel_ * sizeof(double) > (std::size_t{1} << 20)) panel_ /= 2;
      while (panel_ > 8 && panel_ / 2 >= p_) panel_ /= 2;  // few GVFs: one narrow panel
    }
    // Rows padded to whole cache lines (and whole panels): no two threads write the same line.
    count_stride_ = offline_detail::round_up(n_, 64 / sizeof(double));
    stride_ = offline_detail::round_up(offline_detail::round_up(p_, panel_), 64 / sizeof(double));
    counts_.assign(n_ * count_stride_, 0.0);
    cross_.assign(n_ * stride_, 0.0);
    prefix_.assign(stride_, 0.0);
    sum_squares_.assign(p_, 0.0);
    batch_returns_.assign(batch_steps_ * stride_, 0.0);
    batch_offsets_.reserve(batch_steps_ + 1);
    batch_offsets_.push_back(0);
  }

  /// One step: φ_t and the P returns G_t (a row or column vector, float or double). Every return must be
  /// finite; add only steps at which every return is defined (see the header comment and add_defined).
  template <class Derived>
  void add(const sparse_features& phi, const Eigen::MatrixBase<Derived>& returns) {
    require_held();
    detail::require(phi.dimension() == n_, "offline optimum: phi has dimension ", phi.dimension(),
                    ", the accumulator has ", n_, " features");
    detail::require(
        (returns.rows() == 1 || returns.cols() == 1) && static_cast<std::size_t>(returns.size()) == p_,
        "offline optimum: got ", returns.rows(), "x", returns.cols(), " returns, expected a vector of ", p_,
        " (one per GVF)");
    const bool is_row = returns.rows() == 1;
    const auto at = [&](Eigen::Index i) {
      return static_cast<double>(returns.derived().coeff(is_row ? 0 : i, is_row ? i : 0));
    };
    for (Eigen::Index i = 0; i < returns.size(); ++i)
      detail::require(std::isfinite(at(i)), "offline optimum: the return of GVF ", i, " is not finite (",
                      at(i), ")");
    detail::require(steps_ < max_steps, "offline optimum: at most ", max_steps, " steps fit the counts");

    double* row = &batch_returns_[batch_size_ * stride_];
    for (std::size_t i = 0; i < p_; ++i) {
      const double g = at(static_cast<Eigen::Index>(i));
      row[i] = g;
      sum_squares_[i] += g * g;
    }
    const std::size_t first = batch_active_.size();
    batch_active_.insert(batch_active_.end(), phi.begin(), phi.end());
    std::sort(batch_active_.begin() + static_cast<std::ptrdiff_t>(first), batch_active_.end());
    batch_offsets_.push_back(batch_active_.size());
    ++batch_size_;
    ++steps_;
    if (batch_size_ == batch_steps_) flush();
  }

  /// N, the steps added since construction or reset.
  std::uint64_t steps() const noexcept { return steps_; }
  std::size_t feature_dimension() const noexcept { return n_; }
  std::size_t gvf_count() const noexcept { return p_; }

  /// Empties the statistics, as at construction.
  void reset() {
    counts_.assign(n_ * count_stride_, 0.0);  // (re)allocated after solve_and_release
    cross_.assign(n_ * stride_, 0.0);
    batch_returns_.assign(batch_steps_ * stride_, 0.0);
    released_ = false;
    std::fill(prefix_.begin(), prefix_.end(), 0.0);
    std::fill(sum_squares_.begin(), sum_squares_.end(), 0.0);
    current_.clear();
    clear_batch();
    steps_ = 0;
  }

  /// (ΦᵀΦ)(i, j): the number of steps at which features i and j were both active.
  count_type gram_count(std::size_t i, std::size_t j) const {
    detail::require(i < n_ && j < n_, "offline optimum: feature index (", i, ", ", j,
                    ") is out of range for ", n_, " features");
    flush();
    return static_cast<count_type>(counts_[std::min(i, j) * count_stride_ + std::max(i, j)]);
  }

  /// ΦᵀΦ as a dense symmetric n×n matrix (n² doubles: for inspection and small n).
  Eigen::MatrixXd gram() const {
    flush();
    Eigen::MatrixXd a(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_));
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = i; j < n_; ++j)
        a(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            a(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) =
                counts_[i * count_stride_ + j];
    return a;
  }

  /// ΦᵀG, n×P: row j is Σ_t φ_t(j) G_t.
  Eigen::MatrixXd cross() const {
    flush();
    Eigen::MatrixXd b = Eigen::Map<const row_matrix<double>, 0, Eigen::OuterStride<>>(
        cross_.data(), static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(p_),
        Eigen::OuterStride<>(static_cast<Eigen::Index>(stride_)));
    const Eigen::Map<const Eigen::RowVectorXd> prefix(prefix_.data(), static_cast<Eigen::Index>(p_));
    for (feature_index j : current_) b.row(static_cast<Eigen::Index>(j)) += prefix;
    return b;
  }

  /// Σ_t G_t per GVF.
  Eigen::VectorXd return_sums() const {
    flush();
    return Eigen::Map<const Eigen::VectorXd>(prefix_.data(), static_cast<Eigen::Index>(p_));
  }
  /// Σ_t G_t² per GVF.
  Eigen::VectorXd return_sum_squares() const {
    return Eigen::Map<const Eigen::VectorXd>(sum_squares_.data(), static_cast<Eigen::Index>(p_));
  }

  /// θ* for every GVF from the steps added so far. Throws nexting::invalid_input before any step, on bad
  /// options, or if the Cholesky factorisation fails (a ridge too small for the rounding errors).
  template <class Scalar = double>
  offline_solution<Scalar> solve(const offline_options& options = {}) const {
    static_assert(std::is_floating_point_v<Scalar>, "solve: Scalar must be float or double");
    options.validate();
    detail::require(steps_ > 0, "offline optimum: no steps have been added; nothing to solve");
    flush();
    const auto n = static_cast<Eigen::Index>(n_);
    offline_solution<Scalar> solution;
    solution.method = options.method;
    solution.steps = steps_;
    Eigen::MatrixXd b = cross();
    double trace = 0.0;
    for (std::size_t i = 0; i < n_; ++i) trace += static_cast<double>(counts_[i * count_stride_ + i]);
    if (trace == 0.0) {  // every φ was empty: ΦᵀΦ = 0, ΦᵀG = 0, and θ = 0 is the minimum-norm solution
      solution.weights.setZero(n, static_cast<Eigen::Index>(p_));
      solution.rank = 0;
      return solution;
    }

    // ΦᵀΦ in double: the lower triangle of a column-major matrix is the counts' upper triangle, row by row.
    Eigen::MatrixXd a(n, n);
    parallel_for(n_, [&](std::size_t i) {
      const auto k = static_cast<Eigen::Index>(i);
      a.col(k).tail(n - k) = Eigen::Map<const Eigen::VectorXd>(&counts_[i * count_stride_ + i], n - k);
    });

    if (options.method == offline_method::min_norm) {
      a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
      const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(a);
      solution.rank = static_cast<std::size_t>(cod.rank());
      solution.weights = cod.solve(b).template cast<Scalar>();
      return solution;
    }

    solution.ridge = options.relative_ridge * trace / static_cast<double>(n_);
    a.diagonal().array() += solution.ridge;
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(a);
    detail::require(llt.info() == Eigen::Success,
                    "offline optimum: the Cholesky factorisation of PhiT Phi + ", solution.ridge,
                    " I failed; use a larger relative_ridge or offline_method::min_norm");
    const std::size_t blocks = std::min(threads_, p_);
    parallel_for(blocks, [&](std::size_t k) {
      const std::size_t lo = p_ * k / blocks, hi = p_ * (k + 1) / blocks;
      llt.solveInPlace(b.middleCols(static_cast<Eigen::Index>(lo), static_cast<Eigen::Index>(hi - lo)));
    });
    solution.rank = n_;
    if constexpr (std::is_same_v<Scalar, double>)
      solution.weights = std::move(b);
    else
      solution.weights = b.cast<Scalar>();
    return solution;
  }

  /// solve() for a run too large to hold its statistics twice: ΦᵀΦ + εI is factored in place in the counts
  /// and ΦᵀG solved in place in the sums, which are freed as soon as they have served, so that the solve
  /// needs no memory beyond the statistics. The accumulator then holds nothing but its step count: any
  /// other use is an error until reset(), also after a failed factorisation, which has overwritten the
  /// counts. (min_norm needs the copies: it is solve() followed by the release.)
  template <class Scalar = double>
  offline_solution<Scalar> solve_and_release(const offline_options& options = {}) {
    static_assert(std::is_floating_point_v<Scalar>, "solve_and_release: Scalar must be float or double");
    options.validate();
    detail::require(steps_ > 0, "offline optimum: no steps have been added; nothing to solve");
    if (options.method == offline_method::min_norm) {
      offline_solution<Scalar> solution = solve<Scalar>(options);
      release();
      return solution;
    }
    flush();
    const auto n = static_cast<Eigen::Index>(n_), p = static_cast<Eigen::Index>(p_);
    offline_solution<Scalar> solution;
    solution.method = options.method;
    solution.steps = steps_;
    double trace = 0.0;
    for (std::size_t i = 0; i < n_; ++i) trace += counts_[i * count_stride_ + i];
    if (trace == 0.0) {  // as in solve(): θ = 0
      solution.weights.setZero(n, p);
      solution.rank = 0;
      release();
      return solution;
    }
    free_memory(batch_returns_);
    // ΦᵀG in place: the interval sums plus the prefix at the features still active (as cross() adds it).
    Eigen::Map<row_matrix<double>, 0, Eigen::OuterStride<>> b(cross_.data(), n, p,
                                                               Eigen::OuterStride<>(static_cast<Eigen::Index>(stride_)));
    const Eigen::Map<const Eigen::RowVectorXd> prefix(prefix_.data(), p);
    for (feature_index j : current_) b.row(static_cast<Eigen::Index>(j)) += prefix;
    // The counts' upper triangle, row by row, is the lower triangle of the same memory read column-major.
    Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> a(counts_.data(), n, n,
                                                            Eigen::OuterStride<>(static_cast<Eigen::Index>(count_stride_)));
    solution.ridge = options.relative_ridge * trace / static_cast<double>(n_);
    a.diagonal().array() += solution.ridge;
    {
      const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>, Eigen::Lower> llt(a);
      if (llt.info() != Eigen::Success) {
        release();
        detail::fail("offline optimum: the Cholesky factorisation of PhiT Phi + ", solution.ridge,
                     " I failed; use a larger relative_ridge or offline_method::min_norm");
      }
      const std::size_t blocks = std::min(threads_, p_);
      parallel_for(blocks, [&](std::size_t k) {
        const std::size_t lo = p_ * k / blocks, hi = p_ * (k + 1) / blocks;
        llt.solveInPlace(b.middleCols(static_cast<Eigen::Index>(lo), static_cast<Eigen::Index>(hi - lo)));
      });
    }
    free_memory(counts_);
    solution.rank = n_;
    solution.weights = b.template cast<Scalar>();
    release();
    return solution;
  }

  /// The training RMSE of each GVF: sqrt(Σ_t (φ_tᵀθ^i − G^i_t)² / N) over the steps added, computed as
  /// θᵀ(ΦᵀΦ)θ − 2θᵀΦᵀG + ΣG² from the statistics (no pass over the data).
  template <class Scalar>
  Eigen::VectorXd training_rmse(const offline_solution<Scalar>& solution) const {
    detail::require(steps_ > 0, "offline optimum: no steps have been added");
    detail::require(solution.feature_dimension() == n_ && solution.gvf_count() == p_,
                    "offline optimum: the solution is ", solution.feature_dimension(), "x",
                    solution.gvf_count(), ", the accumulator is ", n_, "x", p_);
    flush();
    const auto n = static_cast<Eigen::Index>(n_), p = static_cast<Eigen::Index>(p_);
    // ΦᵀΦ as a full symmetric sparse matrix (tile-coded features co-occur sparsely).
    std::vector<Eigen::Triplet<double, Eigen::Index>> upper;
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = i; j < n_; ++j)
        if (counts_[i * count_stride_ + j] != 0)
          upper.emplace_back(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j),
                             static_cast<double>(counts_[i * count_stride_ + j]));
    using sparse = Eigen::SparseMatrix<double, Eigen::RowMajor, Eigen::Index>;
    sparse u(n, n);
    u.setFromTriplets(upper.begin(), upper.end());
    upper = {};
    const sparse full = u.selfadjointView<Eigen::Upper>();
    const row_matrix<double> theta = solution.weights.template cast<double>();
    row_matrix<double> product(n, p);
    const std::size_t blocks = std::min(threads_ * 4, n_);
    parallel_for(blocks, [&](std::size_t k) {
      const auto lo = static_cast<Eigen::Index>(n_ * k / blocks),
                 hi = static_cast<Eigen::Index>(n_ * (k + 1) / blocks);
      product.middleRows(lo, hi - lo).noalias() = full.middleRows(lo, hi - lo) * theta;
    });
    const Eigen::RowVectorXd quadratic = (theta.array() * product.array()).colwise().sum();
    const Eigen::RowVectorXd linear = (theta.array() * cross().array()).colwise().sum();
    Eigen::VectorXd rmse(p);
    for (Eigen::Index i = 0; i < p; ++i) {
      const double sse = quadratic[i] - 2.0 * linear[i] + sum_squares_[static_cast<std::size_t>(i)];
      // Not max(0, NaN) = 0: an overflow (returns near 1e154 square to inf) must not read as a perfect fit.
      detail::require(std::isfinite(sse), "offline optimum: the training error of GVF ", i,
                      " overflowed (sum of squared returns ", sum_squares_[static_cast<std::size_t>(i)],
                      ", fit terms ", quadratic[i], " and ", linear[i], "); scale its returns down");
      rmse[i] = std::sqrt(std::max(0.0, sse) / static_cast<double>(steps_));
    }
    return rmse;
  }

  /// Threads for adding batches and solving. More than 1 needs a build with OpenMP (-fopenmp).
  void set_threads(std::size_t threads) {
    detail::require_threads(threads, "offline optimum");
    threads_ = threads;
  }
  std::size_t threads() const noexcept { return threads_; }
  static std::size_t max_threads() { return detail::max_threads(); }

  /// Indices are 32-bit and the count array has n² entries.
  static constexpr std::size_t max_feature_dimension = std::size_t{1} << 20;
  /// Counts are 32-bit.
  static constexpr std::uint64_t max_steps = std::numeric_limits<count_type>::max();

 private:
  template <class Work>
  void parallel_for(std::size_t count, Work&& work) const {
#ifdef _OPENMP
    if (const std::size_t usable = detail::usable_threads(threads_); usable > 1 && count > 1) {
      const auto end = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(dynamic) num_threads(static_cast <int>(usable))
      for (std::ptrdiff_t k = 0; k < end; ++k) work(static_cast<std::size_t>(k));
      return;
    }
#endif
    for (std::size_t k = 0; k < count; ++k) work(k);
  }

  template <class Vector>
  static void free_memory(Vector& v) {
    Vector().swap(v);  // clear() would keep the capacity
  }
  void require_held() const {
    detail::require(!released_, "offline optimum: solve_and_release() has freed the statistics; reset() to start again");
  }
  /// Frees the statistics (solve_and_release).
  void release() {
    free_memory(counts_);
    free_memory(cross_);
    free_memory(batch_returns_);
    free_memory(current_);
    clear_batch();
    released_ = true;
  }

  void clear_batch() const {
    batch_active_.clear();
    batch_offsets_.assign(1, 0);
    batch_size_ = 0;
  }

  /// Adds the pending batch to the counts and the interval sums.
  void flush() const {
    require_held();
    if (batch_size_ == 0) return;
    const std::size_t steps = batch_size_;
    const feature_index* active = batch_active_.data();

    // Which features switch on and off at each step, against the step before (the previous batch's last
    // step for the first): both lists are sorted, so one merge.
    switch_on_.clear();
    switch_off_.clear();
    on_offsets_.assign(1, 0);
    off_offsets_.assign(1, 0);
    for (std::size_t s = 0; s < steps; ++s) {
      const feature_index *now = active + batch_offsets_[s], *now_end = active + batch_offsets_[s + 1];
      const feature_index* before = s ? active + batch_offsets_[s - 1] : current_.data();
      const feature_index* before_end = s ? now : current_.data() + current_.size();
      while (now != now_end || before != before_end) {
        if (before == before_end || (now != now_end && *now < *before))
          switch_on_.push_back(*now++);
        else if (now == now_end || *before < *now)
          switch_off_.push_back(*before++);
        else
          ++now, ++before;
      }
      on_offsets_.push_back(switch_on_.size());
      off_offsets_.push_back(switch_off_.size());
    }

    // Where each step's sorted indices cross the count tiles' boundaries.
    const std::size_t tiles = (n_ + tile_ - 1) / tile_;
    tile_offsets_.resize(steps * (tiles + 1));
    for (std::size_t s = 0; s < steps; ++s) {
      std::size_t position = batch_offsets_[s];
      std::size_t* offsets = &tile_offsets_[s * (tiles + 1)];
      for (std::size_t b = 0; b < tiles; ++b) {
        while (position < batch_offsets_[s + 1] && active[position] < b * tile_) ++position;
        offsets[b] = position;
      }
      offsets[tiles] = batch_offsets_[s + 1];
    }

    const std::size_t tile_pairs = tiles * (tiles + 1) / 2;
    const std::size_t panels = (p_ + panel_ - 1) / panel_;  // the padding past P is all zero
    parallel_for(tile_pairs + panels, [&](std::size_t task) {
      if (task < tile_pairs)
        count_tile(task, tiles, steps);
      else
        sum_panel(task - tile_pairs, steps);
    });

    current_.assign(active + batch_offsets_[steps - 1], active + batch_offsets_[steps]);
    clear_batch();
  }

  /// The counts of tile pair `task` (row tile ≤ column tile) over the batch: ++count(i, j), i ≤ j.
  void count_tile(std::size_t task, std::size_t tiles, std::size_t steps) const {
    std::size_t row_tile = 0, column_tile = task;
    while (column_tile >= tiles - row_tile) column_tile -= tiles - row_tile++;
    column_tile += row_tile;
    const feature_index* active = batch_active_.data();
    double* counts = counts_.data();
    for (std::size_t s = 0; s < steps; ++s) {
      const std::size_t* offsets = &tile_offsets_[s * (tiles + 1)];
      const std::size_t row_end = offsets[row_tile + 1], column_end = offsets[column_tile + 1];
      for (std::size_t a = offsets[row_tile]; a < row_end; ++a) {
        double* row = counts + static_cast<std::size_t>(active[a]) * count_stride_;
        for (std::size_t b = row_tile == column_tile ? a : offsets[column_tile]; b < column_end; ++b)
          row[active[b]] += 1.0;  // exact: counts stay far below 2^53
      }
    }
  }

  /// GVFs [panel × width, (panel + 1) × width) of the interval sums over the batch, and of the prefix C.
  void sum_panel(std::size_t panel, std::size_t steps) const {
    switch (panel_) {  // the usual widths with a fixed-size kernel
      case 8:
        return sum_panel<8>(panel, steps);
      case 16:
        return sum_panel<16>(panel, steps);
      case 32:
        return sum_panel<32>(panel, steps);
      case 64:
        return sum_panel<64>(panel, steps);
      default:
        return sum_panel<Eigen::Dynamic>(panel, steps);
    }
  }

  template <int Width>
  void sum_panel(std::size_t panel, std::size_t steps) const {
    using block = Eigen::Array<double, Width, 1>;
    using map = Eigen::Map<block, Width == Eigen::Dynamic ? Eigen::Unaligned : Eigen::Aligned16>;
    using const_map = Eigen::Map<const block, Width == Eigen::Dynamic ? Eigen::Unaligned : Eigen::Aligned16>;
    const std::size_t lo = panel * panel_;
    const auto w = static_cast<Eigen::Index>(panel_);
    block c = const_map(&prefix_[lo], w);
    double* cross = cross_.data() + lo;
    for (std::size_t s = 0; s < steps; ++s) {
      for (std::size_t k = off_offsets_[s]; k < off_offsets_[s + 1]; ++k)  // was active on [a, t): + C_t
        map(cross + static_cast<std::size_t>(switch_off_[k]) * stride_, w) += c;
      for (std::size_t k = on_offsets_[s]; k < on_offsets_[s + 1]; ++k)  // active from t: − C_t
        map(cross + static_cast<std::size_t>(switch_on_[k]) * stride_, w) -= c;
      c += const_map(&batch_returns_[s * stride_ + lo], w);
    }
    map(&prefix_[lo], w) = c;
  }

  std::size_t n_, p_;
  std::size_t batch_steps_ = 0, tile_ = 0, panel_ = 0;
  std::size_t count_stride_ = 0, stride_ = 0;  // row strides of counts_ and of cross_ / batch_returns_
  std::size_t threads_ = 1;
  std::uint64_t steps_ = 0;
  // The statistics. counts_: n×n, upper triangle used; cross_: n×P row-major, the interval sums;
  // prefix_: C_N; current_: the sorted active features of the last step added to them.
  mutable offline_detail::aligned_vector<double> counts_;
  bool released_ = false;  // solve_and_release freed the statistics
  mutable offline_detail::aligned_vector<double> cross_, prefix_;
  std::vector<double> sum_squares_;
  mutable std::vector<feature_index> current_;
  // The pending batch: sorted active indices per step and the returns, row-major.
  mutable std::vector<feature_index> batch_active_;
  mutable std::vector<std::size_t> batch_offsets_;
  mutable offline_detail::aligned_vector<double> batch_returns_;
  mutable std::size_t batch_size_ = 0;
  // Scratch of flush.
  mutable std::vector<feature_index> switch_on_, switch_off_;
  mutable std::vector<std::size_t> on_offsets_, off_offsets_, tile_offsets_;
};

/// Feeds the steps t < defined_steps(tails) of a recorded run: phis[t] is φ_t and returns.row(t) is G_t.
/// Returns the number of steps added.
template <class Scalar>
std::size_t add_defined(offline_accumulator& accumulator, const std::vector<sparse_features>& phis,
                        const row_matrix<Scalar>& returns, const return_tails& tails) {
  detail::require(static_cast<Eigen::Index>(phis.size()) == returns.rows() && tails.steps == phis.size(),
                  "offline optimum: got ", phis.size(), " feature vectors, ", returns.rows(),
                  " rows of returns and tails for ", tails.steps, " steps; they must agree");
  const std::size_t steps = defined_steps(tails);
  for (std::size_t t = 0; t < steps; ++t) accumulator.add(phis[t], returns.row(static_cast<Eigen::Index>(t)));
  return steps;
}

template <class Scalar>
std::size_t add_defined(offline_accumulator& accumulator, const std::vector<sparse_features>& phis,
                        const return_table<Scalar>& table) {
  return add_defined(accumulator, phis, table.values, table.tails);
}

}  // namespace nexting::eval
