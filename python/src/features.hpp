#pragma once
// The tile coder as Python sees it: the C++ coder, its φ buffer and a lock. Shared by features.cpp,
// which binds it, and pipeline.cpp, which copies it into a pipeline.
#include "common.hpp"
#include "nexting/features/tile_coder.hpp"

namespace nexting::python {

/// The coder and a lock: encode() keeps per-input clamp counts, and batches run without the GIL.
struct py_tile_coder {
  tile_coder coder;
  sparse_features phi;
  std::mutex busy;

  py_tile_coder(std::vector<input_range> ranges, std::vector<tiling_spec> layout, tile_coder_options options)
      : coder(std::move(ranges), std::move(layout), options), phi(coder.dimension()) {}
};

}  // namespace nexting::python
