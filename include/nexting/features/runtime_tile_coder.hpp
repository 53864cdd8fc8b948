#pragma once
// A tile coder built from a runtime layout: a list of tiling_spec, as read from a configuration file,
// built by the Critterbot adapter or passed from Python. For the same layout, ranges and options it
// gives exactly the features of the compile-time tile_coder.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"
#include "nexting/features/tile_coder_core.hpp"
#include "nexting/features/tiling.hpp"

namespace nexting {

class runtime_tile_coder : public detail::tile_coder_core {
 public:
  runtime_tile_coder(std::vector<input_range> ranges, std::vector<tiling_spec> layout,
                     tile_coder_options options = {})
      : detail::tile_coder_core(std::move(ranges), layout, options) {}

  /// Writes φ(x) into out, which is resized to n if needed and otherwise reused. Throws, leaving
  /// the coder and out unchanged, if x has the wrong size or a non-finite value.
  void encode(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) { encode_checked(*this, x, out); }

  /// encode for an x already checked by check_input; the clamps are counted by count_last_clamps().
  void encode_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) {
    begin(x, out);
    const auto emit = [&](std::size_t index) { this->emit(index, out); };
    for (std::size_t s = 0; s < layout().size(); ++s) {
      const tiling_spec& spec = layout()[s];
      const double* offsets = plan().offsets.data() + plan().offset_begin[s];
      if (spec.type == tiling_spec::kind::strip)
        detail::encode_strip(spec.inputs, spec.resolution, spec.tilings, plan().spec_base[s], offsets, unit(), emit);
      else
        detail::encode_joint(spec.inputs, spec.resolution, spec.tilings, plan().spec_base[s], offsets, unit(), emit);
    }
    finish(out);
  }

  /// φ(x) as a new vector (allocates; use the two-argument form in a step loop).
  sparse_features encode(const Eigen::Ref<const Eigen::VectorXd>& x) {
    sparse_features out(dimension());
    encode(x, out);
    return out;
  }
};

}  // namespace nexting
