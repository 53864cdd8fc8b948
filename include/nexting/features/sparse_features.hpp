#pragma once
// A binary feature vector φ ∈ {0,1}^n held as the list of its active indices.
//
// Tile-coded features have a constant, small number of ones (457 of 6065 in the paper), so a step of
// the learner only ever touches the active indices. A membership bitmap makes the uniqueness check of
// push_back O(1) and answers φ(j) in O(1) (feature cumulants need that). Copy-assignment into an
// existing object of the same dimension reuses both buffers, so a step loop that keeps φ_t and φ_{t+1}
// as members allocates nothing.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"

namespace nexting {
namespace detail {
template <class T>
constexpr bool is_negative(const T& value) noexcept {
  if constexpr (std::is_signed_v<T>) return value < 0;
  else return false;
}
}  // namespace detail

using feature_index = std::uint32_t;

class sparse_features {
 public:
  sparse_features() = default;

  /// An all-zero vector of dimension n.
  explicit sparse_features(std::size_t dimension) { reset(dimension); }

  /// φ of dimension n with the given active indices; each must be < n and appear once.
  sparse_features(std::size_t dimension, std::initializer_list<feature_index> active)
      : sparse_features(dimension, active.begin(), active.end()) {}

  template <class Iterator>
  sparse_features(std::size_t dimension, Iterator first, Iterator last) {
    reset(dimension);
    assign(first, last);
  }

  /// Sets the dimension and clears φ. Allocates only when the dimension changes.
  void reset(std::size_t dimension) {
    detail::require(dimension > 0 && dimension <= max_dimension, "sparse_features: dimension must be in [1, ",
                    max_dimension, "], got ", dimension);
    if (dimension != dimension_) {
      dimension_ = dimension;
      is_active_.assign(dimension, false);
      active_.clear();
      active_.reserve(64);
    } else {
      clear();
    }
  }

  /// Makes φ all zero, keeping the dimension and the buffers.
  void clear() noexcept {
    for (feature_index j : active_) is_active_[j] = false;
    active_.clear();
  }

  /// Sets φ(j) = 1. Throws, naming j, if j ≥ n or j is already active; φ is then unchanged.
  void push_back(std::size_t j) {
    detail::require(j < dimension_, "sparse_features: feature index ", j, " is out of range for dimension ",
                    dimension_);
    detail::require(!is_active_[j], "sparse_features: feature index ", j, " appears more than once");
    is_active_[j] = true;
    active_.push_back(static_cast<feature_index>(j));
  }

  /// Replaces the active indices. All indices are checked first: on error φ is unchanged.
  template <class Iterator>
  void assign(Iterator first, Iterator last) {
    std::size_t position = 0;
    for (Iterator it = first; it != last; ++it, ++position) {
      const auto j = static_cast<std::size_t>(*it);
      detail::require(!detail::is_negative(*it) && j < dimension_, "sparse_features: feature index ", *it, " at position ",
                      position, " is out of range for dimension ", dimension_);
    }
    previous_ = active_;  // restored if a duplicate is found; reuses its capacity
    clear();
    position = 0;
    for (Iterator it = first; it != last; ++it, ++position) {
      const auto j = static_cast<std::size_t>(*it);
      if (is_active_[j]) {
        clear();
        for (feature_index k : previous_) push_back(k);
        detail::fail("sparse_features: feature index ", j, " at position ", position, " appears more than once");
      }
      is_active_[j] = true;
      active_.push_back(static_cast<feature_index>(j));
    }
  }

  /// n, the length of φ.
  std::size_t dimension() const noexcept { return dimension_; }
  /// The number of ones in φ.
  std::size_t active_count() const noexcept { return active_.size(); }
  /// The active indices, in the order they were added.
  const std::vector<feature_index>& active() const noexcept { return active_; }
  /// φ(j) for j < n.
  bool contains(std::size_t j) const noexcept { return j < dimension_ && is_active_[j]; }

  auto begin() const noexcept { return active_.begin(); }
  auto end() const noexcept { return active_.end(); }

  /// Equal as vectors: same dimension and the same set of active indices (order ignored).
  friend bool operator==(const sparse_features& a, const sparse_features& b) noexcept {
    if (a.dimension_ != b.dimension_ || a.active_.size() != b.active_.size()) return false;
    for (feature_index j : a.active_)
      if (!b.is_active_[j]) return false;
    return true;
  }
  friend bool operator!=(const sparse_features& a, const sparse_features& b) noexcept { return !(a == b); }

  /// Indices are stored as 32-bit integers.
  static constexpr std::size_t max_dimension = std::size_t{1} << 31;

 private:
  std::size_t dimension_ = 0;
  std::vector<feature_index> active_;
  std::vector<bool> is_active_;
  std::vector<feature_index> previous_;
};

}  // namespace nexting
