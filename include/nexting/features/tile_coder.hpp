#pragma once
// A tile coder composed at compile time from tiling specifications, e.g.
//
//   using coder = nexting::tile_coder<nexting::strip<8, 8>, nexting::joint<4, 4>>;
//   coder c({{0, 255}, {0, 255}, {0, 255}}, {/*seed*/ 1},
//           nexting::strip<8, 8>{{0, 1, 2}}, nexting::joint<4, 4>{{{0, 1}, {1, 2}}});
//
// Resolutions and tiling counts are constants, so the encode loops unroll; the inputs each spec
// tiles are given at construction. It gives the same φ as a runtime_tile_coder built from layout().

#include <Eigen/Core>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/features/tile_coder_core.hpp"
#include "nexting/features/tiling.hpp"

namespace nexting {

namespace detail {
template <class Spec>
struct is_tiling_spec : std::false_type {};
template <std::size_t R, std::size_t T>
struct is_tiling_spec<strip<R, T>> : std::true_type {};
template <std::size_t R, std::size_t T>
struct is_tiling_spec<joint<R, T>> : std::true_type {};
}  // namespace detail

template <class... Specs>
class tile_coder : public detail::tile_coder_core {
  static_assert(sizeof...(Specs) > 0, "tile_coder needs at least one tiling specification");
  static_assert((detail::is_tiling_spec<Specs>::value && ...),
                "every parameter of tile_coder must be nexting::strip<R, T> or nexting::joint<R, T>");

 public:
  tile_coder(std::vector<input_range> ranges, tile_coder_options options, Specs... specs)
      : detail::tile_coder_core(std::move(ranges), {specs.spec()...}, options) {}

  /// The coder of a runtime layout whose kinds, resolutions and tiling counts are Specs..., in order
  /// (e.g. a layout known when the program is written). Throws invalid_input, naming the first spec
  /// that differs, if the layout does not match.
  static tile_coder from_layout(std::vector<input_range> ranges, const std::vector<tiling_spec>& layout,
                                tile_coder_options options = {}) {
    detail::require(layout.size() == sizeof...(Specs), "tile_coder: the layout has ", layout.size(),
                    " specifications, the type ", sizeof...(Specs));
    return from_layout(std::move(ranges), layout, options, std::index_sequence_for<Specs...>{});
  }

  /// Writes φ(x) into out, which is resized to n if needed and otherwise reused. Throws, leaving
  /// the coder and out unchanged, if x has the wrong size or a non-finite value.
  void encode(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) { encode_checked(*this, x, out); }

  /// encode for an x already checked by check_input; the clamps are counted by count_last_clamps().
  void encode_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& out) {
    begin(x, out);
    encode_all(out, std::index_sequence_for<Specs...>{});
    finish(out);
  }

  /// φ(x) as a new vector (allocates; use the two-argument form in a step loop).
  sparse_features encode(const Eigen::Ref<const Eigen::VectorXd>& x) {
    sparse_features out(dimension());
    encode(x, out);
    return out;
  }

 private:
  template <std::size_t... S>
  static tile_coder from_layout(std::vector<input_range> ranges, const std::vector<tiling_spec>& layout,
                                tile_coder_options options, std::index_sequence<S...>) {
    (check_spec<Specs>(layout[S], S), ...);  // in order, so that the first mismatch is the one named
    return tile_coder(std::move(ranges), options, spec_from<Specs>(layout[S])...);
  }

  template <class Spec>
  static void check_spec(const tiling_spec& runtime, std::size_t s) {
    constexpr bool is_strip = std::is_same_v<Spec, strip<Spec::resolution, Spec::tilings>>;
    detail::require((runtime.type == tiling_spec::kind::strip) == is_strip && runtime.resolution == Spec::resolution &&
                        runtime.tilings == Spec::tilings,
                    "tile_coder: spec ", s, " of the layout is not the type's ", is_strip ? "strip<" : "joint<",
                    Spec::resolution, ", ", Spec::tilings, ">");
    detail::require(is_strip || runtime.inputs.size() % 2 == 0, "tile_coder: spec ", s, " (joint) needs pairs of inputs");
  }

  template <class Spec>
  static Spec spec_from(const tiling_spec& runtime) {
    Spec spec;
    if constexpr (std::is_same_v<Spec, strip<Spec::resolution, Spec::tilings>>) {
      spec.inputs = runtime.inputs;
    } else {
      for (std::size_t k = 0; k < runtime.inputs.size(); k += 2) spec.pairs.push_back({runtime.inputs[k], runtime.inputs[k + 1]});
    }
    return spec;
  }

  template <std::size_t... S>
  void encode_all(sparse_features& out, std::index_sequence<S...>) {
    (encode_one<S>(out), ...);
  }

  template <std::size_t S>
  void encode_one(sparse_features& out) {
    using spec_type = std::tuple_element_t<S, std::tuple<Specs...>>;
    const auto emit = [&](std::size_t index) { this->emit(index, out); };
    const std::integral_constant<std::size_t, spec_type::resolution> resolution;
    const std::integral_constant<std::size_t, spec_type::tilings> tilings;
    const double* offsets = plan().offsets.data() + plan().offset_begin[S];
    const std::vector<std::size_t>& inputs = layout()[S].inputs;
    if constexpr (std::is_same_v<spec_type, strip<spec_type::resolution, spec_type::tilings>>)
      detail::encode_strip(inputs, resolution, tilings, plan().spec_base[S], offsets, unit(), emit);
    else
      detail::encode_joint(inputs, resolution, tilings, plan().spec_base[S], offsets, unit(), emit);
  }
};

}  // namespace nexting
