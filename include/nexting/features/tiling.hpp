#pragma once
// Tiling specifications and the layout arithmetic of the tile coder.
//
// A tiling covers the unit interval u ∈ [0, 1] of one input (strip) or the unit square of two inputs
// (joint) with R intervals per dimension. Each interval is 1/(R−1) of the range wide and the grid is
// shifted by a random fraction o ∈ [0, 1) of one interval, so tile = ⌊u·(R−1) + o⌋ ∈ {0, …, R−1}: every
// tiling has exactly R (or R×R) tiles and always covers the whole range. With this count the paper's
// table gives its n = 6065 exactly (see docs/architecture.md).
//
// In the exact layout each (spec, tiled unit, tiling) owns a contiguous block of R or R² indices, so
// no two tiles collide.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"

namespace nexting {

/// The declared range of one input. Values are mapped linearly to [0, 1] and clamped outside it.
struct input_range {
  double lo = 0.0;
  double hi = 1.0;
};

/// x mapped linearly from range to [0, 1], clamped there; a clamp is counted in `clamped`. The tile
/// coder's normalisation, for a caller that scales readings as the coder does (a cumulant's truth).
inline double to_unit_interval(double x, const input_range& range, std::uint64_t& clamped) noexcept {
  const double u = (x - range.lo) / (range.hi - range.lo);
  if (u >= 0.0 && u <= 1.0) return u;
  ++clamped;
  return u < 0.0 ? 0.0 : 1.0;
}

/// Options of the tile coder.
struct tile_coder_options {
  /// Seeds the random offsets of every tiling (and the hash). The same seed gives the same features.
  std::uint64_t seed = 0;
  /// Adds one feature that is always active, as the paper does. It is the last index, n − 1.
  bool bias = true;
  /// 0: exact layout, n = number of tiles (+1). Otherwise tiles are hashed into this many features,
  /// n = hash_memory (+1 for the bias); it must be at least the number of active tiles.
  std::size_t hash_memory = 0;
};

/// One tiling specification (from C++, Python, a configuration file or the Critterbot adapter).
struct tiling_spec {
  enum class kind { strip, joint };

  kind type = kind::strip;
  std::size_t resolution = 1;  ///< R: intervals per dimension
  std::size_t tilings = 1;     ///< T: tilings for each tiled input or pair
  /// strip: the inputs, each tiled on its own; joint: the pairs, flattened (a0, b0, a1, b1, …).
  std::vector<std::size_t> inputs;

  /// Every input in `inputs` gets T strip tilings of R intervals.
  static tiling_spec strip(std::size_t resolution, std::size_t tilings, std::vector<std::size_t> inputs) {
    return {kind::strip, resolution, tilings, std::move(inputs)};
  }
  /// Every pair gets T joint tilings of an R×R grid.
  static tiling_spec joint(std::size_t resolution, std::size_t tilings,
                           const std::vector<std::array<std::size_t, 2>>& pairs) {
    tiling_spec spec{kind::joint, resolution, tilings, {}};
    for (const auto& pair : pairs) spec.inputs.insert(spec.inputs.end(), pair.begin(), pair.end());
    return spec;
  }

  /// 1 for strip, 2 for joint.
  std::size_t dimensions() const noexcept { return type == kind::strip ? 1 : 2; }
  /// The number of tiled inputs (strip) or pairs (joint).
  std::size_t units() const noexcept { return inputs.size() / dimensions(); }
  /// R or R².
  std::size_t tiles_per_tiling() const noexcept { return type == kind::strip ? resolution : resolution * resolution; }
  /// Active features this spec contributes to every φ.
  std::size_t active_count() const noexcept { return units() * tilings; }
  /// Features this spec owns in the exact layout.
  std::size_t tile_count() const noexcept { return active_count() * tiles_per_tiling(); }

  friend bool operator==(const tiling_spec& a, const tiling_spec& b) {
    return a.type == b.type && a.resolution == b.resolution && a.tilings == b.tilings && a.inputs == b.inputs;
  }
};

namespace detail {

/// The random offsets of every tiling, and where each spec's block of exact indices starts.
struct tiling_plan {
  std::vector<std::size_t> spec_base;     ///< first exact index of each spec
  std::vector<std::size_t> offset_begin;  ///< first offset of each spec in `offsets`
  std::vector<double> offsets;            ///< per spec, unit, tiling and dimension, in that order
  std::size_t tile_count = 0;             ///< exact tiles, bias excluded
  std::size_t active_tiles = 0;           ///< active tiles per φ, bias excluded
};

/// A uniform double in [0, 1) from 53 random bits. std::uniform_real_distribution is not specified
/// bit-exactly across standard libraries, and features must not depend on the platform.
inline double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

inline tiling_plan make_plan(const std::vector<tiling_spec>& layout, std::size_t input_count, std::uint64_t seed) {
  require(!layout.empty(), "tile coder: the layout has no tiling specification");
  tiling_plan plan;
  std::mt19937_64 rng(seed);
  for (std::size_t s = 0; s < layout.size(); ++s) {
    const tiling_spec& spec = layout[s];
    const char* name = spec.type == tiling_spec::kind::strip ? "strip" : "joint";
    require(spec.resolution >= 1 && spec.resolution <= 65536, "tile coder: spec ", s, " (", name,
            ") has resolution ", spec.resolution, "; it must be in [1, 65536]");
    require(spec.tilings >= 1 && spec.tilings <= 65536, "tile coder: spec ", s, " (", name, ") has ",
            spec.tilings, " tilings; it must be in [1, 65536]");
    require(!spec.inputs.empty(), "tile coder: spec ", s, " (", name, ") lists no inputs");
    require(spec.inputs.size() % spec.dimensions() == 0, "tile coder: spec ", s,
            " (joint) needs pairs of inputs, got ", spec.inputs.size(), " indices");
    for (std::size_t k = 0; k < spec.inputs.size(); ++k)
      require(spec.inputs[k] < input_count, "tile coder: spec ", s, " (", name, ") names input ",
              spec.inputs[k], " but there are only ", input_count, " inputs");
    if (spec.type == tiling_spec::kind::joint)
      for (std::size_t k = 0; k < spec.inputs.size(); k += 2)
        require(spec.inputs[k] != spec.inputs[k + 1], "tile coder: spec ", s, " pairs input ", spec.inputs[k],
                " with itself");

    // The sizes are checked before any offset is drawn, so an absurd layout fails at once and allocates
    // nothing. Each term is bounded by max_dimension before it is added, so no sum or product wraps.
    const std::size_t limit = sparse_features::max_dimension;
    require(spec.inputs.size() / spec.dimensions() <= limit / spec.tilings &&
                spec.active_count() <= limit / spec.tiles_per_tiling(),
            "tile coder: spec ", s, " (", name, ") has ", spec.inputs.size() / spec.dimensions(), " x ", spec.tilings,
            " tilings of ", spec.tiles_per_tiling(), " tiles: more than ", limit, " features");
    plan.spec_base.push_back(plan.tile_count);
    plan.tile_count += spec.tile_count();
    plan.active_tiles += spec.active_count();
    require(plan.tile_count < limit, "tile coder: the layout has ", plan.tile_count, " tiles up to spec ", s,
            ", more than ", limit - 1);
  }
  for (const tiling_spec& spec : layout) {
    plan.offset_begin.push_back(plan.offsets.size());
    const std::size_t draws = spec.active_count() * spec.dimensions();
    for (std::size_t k = 0; k < draws; ++k) plan.offsets.push_back(unit_uniform(rng));
  }
  return plan;
}

/// The interval of u ∈ [0, 1] in a tiling of R intervals shifted by offset ∈ [0, 1).
inline std::size_t tile_of(double u, std::size_t r, double offset) noexcept {
  const auto tile = static_cast<std::size_t>(u * static_cast<double>(r - 1) + offset);
  return tile < r ? tile : r - 1;  // (R−1) + o can round up to R
}

/// Emits the active exact indices of a strip spec. `unit` holds every input mapped to [0, 1].
template <class Emit>
inline void encode_strip(const std::vector<std::size_t>& inputs, std::size_t r, std::size_t t_count, std::size_t base,
                         const double* offset, const double* unit, Emit&& emit) {
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const double u = unit[inputs[k]];
    for (std::size_t t = 0; t < t_count; ++t, ++offset, base += r) emit(base + tile_of(u, r, *offset));
  }
}

/// Emits the active exact indices of a joint spec: tile (a, b) of the R×R grid is a·R + b.
template <class Emit>
inline void encode_joint(const std::vector<std::size_t>& inputs, std::size_t r, std::size_t t_count, std::size_t base,
                         const double* offset, const double* unit, Emit&& emit) {
  for (std::size_t k = 0; k < inputs.size(); k += 2) {
    const double u = unit[inputs[k]], w = unit[inputs[k + 1]];
    for (std::size_t t = 0; t < t_count; ++t, offset += 2, base += r * r)
      emit(base + tile_of(u, r, offset[0]) * r + tile_of(w, r, offset[1]));
  }
}

/// splitmix64's finaliser: a fast, well-mixed 64-bit hash for the hashed layout.
inline std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace detail
}  // namespace nexting
