#pragma once
// The tile coder: φ(x) for a layout of tiling specifications (tiling.hpp) over inputs with declared
// ranges, as read from a configuration file, built by the Critterbot adapter or passed from Python.
//
// Each input is mapped from its range (a sensor's limits, say) to [0, 1] and clamped there, the clamps
// counted per input; this is the library's only normalisation of the inputs, and scaled() shows it, for
// questions and plots that want readings in [0, 1]. Each active tile is then placed in the exact layout
// (every tile its own index) or hashed into a fixed memory, and the bias feature added.
//
// The resolutions and tiling counts are runtime values. A compile-time variant with them as template
// arguments was measured on the paper's layout and bought nothing (docs/performance.md), so there is one.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/features/tiling.hpp"
#include "nexting/io/binary.hpp"

namespace nexting {

class tile_coder {
 public:
  tile_coder(std::vector<input_range> ranges, std::vector<tiling_spec> layout, tile_coder_options options = {})
      : ranges_(std::move(ranges)), layout_(std::move(layout)), options_(options) {
    using detail::require;
    require(!ranges_.empty(), "tile coder: at least one input range is needed");
    for (std::size_t i = 0; i < ranges_.size(); ++i)
      require(std::isfinite(ranges_[i].lo) && std::isfinite(ranges_[i].hi) && ranges_[i].lo < ranges_[i].hi &&
                  std::isfinite(ranges_[i].hi - ranges_[i].lo),
              "tile coder: input ", i, " has range [", ranges_[i].lo, ", ", ranges_[i].hi,
              "]; it must be finite with lo < hi (and hi - lo finite)");
    plan_ = detail::make_plan(layout_, ranges_.size(), options_.seed);
    if (options_.hash_memory > 0) {
      require(options_.hash_memory >= plan_.active_tiles, "tile coder: hash_memory ", options_.hash_memory,
              " is smaller than the ", plan_.active_tiles, " active tiles of one observation");
      require(options_.hash_memory < sparse_features::max_dimension, "tile coder: hash_memory ",
              options_.hash_memory, " is too large");
      hash_salt_ = detail::mix64(options_.seed ^ 0x6e657874696e67ULL);
    }
    dimension_ = (options_.hash_memory > 0 ? options_.hash_memory : plan_.tile_count) + (options_.bias ? 1 : 0);
    clamped_.assign(ranges_.size(), 0);
    clamped_last_.assign(ranges_.size(), 0);
    unit_.setZero(static_cast<Eigen::Index>(ranges_.size()));
  }

  /// n, the dimension of φ.
  std::size_t dimension() const noexcept { return dimension_; }
  /// The number of ones in every φ: one per tiling, plus the bias.
  std::size_t active_count() const noexcept { return plan_.active_tiles + (options_.bias ? 1 : 0); }
  /// The number of inputs an observation must have.
  std::size_t input_count() const noexcept { return ranges_.size(); }
  const std::vector<input_range>& ranges() const noexcept { return ranges_; }
  /// The tiling specifications.
  const std::vector<tiling_spec>& layout() const noexcept { return layout_; }
  const tile_coder_options& options() const noexcept { return options_; }
  bool hashed() const noexcept { return options_.hash_memory > 0; }
  /// Everything that decides which φ an observation gets (ranges, layout, seed, hash and bias), for a
  /// saved state to be compared with: the same bytes make the same features.
  void write_configuration(io::byte_writer& out) const {
    out.put<std::uint64_t>(ranges_.size());
    for (const input_range& range : ranges_) {
      out.put(range.lo);
      out.put(range.hi);
    }
    out.put<std::uint64_t>(layout_.size());
    for (const tiling_spec& spec : layout_) {
      out.put<std::uint8_t>(spec.type == tiling_spec::kind::strip ? 0 : 1);
      out.put<std::uint64_t>(spec.resolution);
      out.put<std::uint64_t>(spec.tilings);
      std::vector<std::uint64_t> inputs(spec.inputs.begin(), spec.inputs.end());
      out.put_vector(inputs);
    }
    out.put(options_.seed);
    out.put<std::uint8_t>(options_.bias);
    out.put<std::uint64_t>(options_.hash_memory);
  }

  /// How often each input was outside its declared range and clamped, since construction or reset.
  const std::vector<std::uint64_t>& clamp_counts() const noexcept { return clamped_; }
  void reset_clamp_counts() noexcept { std::fill(clamped_.begin(), clamped_.end(), 0); }
  /// Sets the counts, as a run restored from a checkpoint continues them.
  void restore_clamp_counts(const std::vector<std::uint64_t>& counts) {
    detail::require(counts.size() == ranges_.size(), "tile coder: got ", counts.size(), " clamp counts, expected one per input (",
            ranges_.size(), ")");
    clamped_ = counts;
  }

  /// The inputs of the last encode, each mapped from its range to [0, 1] and clamped there.
  const Eigen::VectorXd& scaled() const noexcept { return unit_; }

  /// Writes φ(x) into out, which is resized to n if needed and otherwise reused. Throws, leaving
  /// the coder and out unchanged, if x has the wrong size or a non-finite value.
  void encode(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) {
    check_input(x);
    encode_unchecked(x, out);
    count_last_clamps();
  }

  /// φ(x) as a new vector (allocates; use the two-argument form in a step loop).
  sparse_features encode(const Eigen::Ref<const Eigen::VectorXd>& x) {
    sparse_features out(dimension());
    encode(x, out);
    return out;
  }

  /// encode for an x already checked by check_input; the clamps are counted by count_last_clamps().
  void encode_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) {
    for (std::size_t i = 0; i < ranges_.size(); ++i) {
      clamped_last_[i] = 0;
      unit_[static_cast<Eigen::Index>(i)] =
          to_unit_interval(x[static_cast<Eigen::Index>(i)], ranges_[i], clamped_last_[i]);
    }
    out.reset(dimension_);
    const auto emit = [&](std::size_t index) { this->emit(index, out); };
    for (std::size_t s = 0; s < layout_.size(); ++s) {
      const tiling_spec& spec = layout_[s];
      const double* offsets = plan_.offsets.data() + plan_.offset_begin[s];
      if (spec.type == tiling_spec::kind::strip)
        detail::encode_strip(spec.inputs, spec.resolution, spec.tilings, plan_.spec_base[s], offsets, unit_.data(), emit);
      else
        detail::encode_joint(spec.inputs, spec.resolution, spec.tilings, plan_.spec_base[s], offsets, unit_.data(), emit);
    }
    if (options_.bias) out.push_back(dimension_ - 1);
  }

  /// Throws invalid_input, naming the input, unless x has input_count() values, all finite. encode()
  /// calls it; a caller that checks x itself (the pipeline) then uses encode_unchecked.
  void check_input(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    using detail::require;
    require(static_cast<std::size_t>(x.size()) == ranges_.size(), "tile coder: the observation has ", x.size(),
            " inputs, expected ", ranges_.size());
    for (std::size_t i = 0; i < ranges_.size(); ++i)
      require(std::isfinite(x[static_cast<Eigen::Index>(i)]), "tile coder: input ", i, " is not finite (",
              x[static_cast<Eigen::Index>(i)], ")");
  }

  /// Adds the clamps of the last encode_unchecked to clamp_counts() (encode does this itself). Kept
  /// apart so that a caller whose step fails after encoding leaves the counts as they were.
  void count_last_clamps() noexcept {
    for (std::size_t i = 0; i < clamped_.size(); ++i) clamped_[i] += clamped_last_[i];
  }

 protected:
  /// The random offsets and block bases (for tests that recompute the indices independently).
  const detail::tiling_plan& plan() const noexcept { return plan_; }

 private:
  /// Adds the tile with this exact index to φ. In the hashed layout a tile that lands on an index
  /// already active in this φ moves to the next free one, so the active count stays exact.
  void emit(std::size_t exact_index, sparse_features& out) const {
    if (!hashed()) {
      out.push_back(exact_index);
      return;
    }
    std::size_t j = detail::mix64(exact_index ^ hash_salt_) % options_.hash_memory;
    while (out.contains(j)) j = j + 1 == options_.hash_memory ? 0 : j + 1;
    out.push_back(j);
  }

  std::vector<input_range> ranges_;
  std::vector<tiling_spec> layout_;
  tile_coder_options options_;
  detail::tiling_plan plan_;
  std::uint64_t hash_salt_ = 0;
  std::size_t dimension_ = 0;
  std::vector<std::uint64_t> clamped_;
  std::vector<std::uint64_t> clamped_last_;  // 0 or 1 per input, from the last encode
  Eigen::VectorXd unit_;
};

}  // namespace nexting
