// libFuzzer target: the tile coder's input mapping, with arbitrary doubles (NaN, infinities, huge and
// subnormal values) as ranges and as observations. A coder that constructs must give exactly
// active_count distinct indices below its dimension for every finite observation, and refuse a
// non-finite one with nexting::invalid_input.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>
#include <vector>

#include "nexting/features/tile_coder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace nexting;
  if (size < 1 + 4 * sizeof(double)) return 0;
  const std::uint8_t mode = data[0];
  std::vector<double> values((size - 1) / sizeof(double));
  std::memcpy(values.data(), data + 1, values.size() * sizeof(double));
  // Two inputs: their ranges from the first four doubles, observations from the rest.
  std::vector<input_range> ranges = {{values[0], values[1]}, {values[2], values[3]}};
  tile_coder_options options;
  options.seed = mode;
  options.bias = mode & 1;
  options.hash_memory = (mode & 2) ? 16 + (mode >> 4) : 0;
  try {
    tile_coder coder(ranges, {tiling_spec::strip(1 + (mode >> 5), 3, {0, 1}), tiling_spec::joint(5, 2, {{0, 1}})},
                             options);
    sparse_features phi;
    for (std::size_t k = 4; k + 1 < values.size(); k += 2) {
      Eigen::Vector2d x(values[k], values[k + 1]);
      const bool finite = std::isfinite(x[0]) && std::isfinite(x[1]);
      try {
        coder.encode(x, phi);
        if (!finite) std::abort();  // a non-finite input must be refused
      } catch (const invalid_input&) {
        if (finite) std::abort();
        continue;
      }
      if (phi.active_count() != coder.active_count()) std::abort();
      std::set<feature_index> seen;
      for (feature_index j : phi)
        if (j >= coder.dimension() || !seen.insert(j).second) std::abort();
    }
  } catch (const invalid_input&) {  // a bad range
  }
  return 0;
}
