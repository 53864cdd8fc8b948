#pragma once
// How a Horde is split across K processes: each owns a contiguous range of the GVFs. The ranges are as
// even as they can be, and a cut moves to the nearest trace-group boundary (where group_of changes) when
// one is close, so that fewer processes keep the same trace. Pure arithmetic: no MPI here.
#include <cstddef>
#include <algorithm>
#include <vector>

#include "nexting/core/check.hpp"

namespace nexting::distributed {

/// GVFs [first, last) of one process.
struct gvf_range {
  std::size_t first = 0, last = 0;
  std::size_t size() const noexcept { return last - first; }
  bool operator==(const gvf_range& o) const noexcept { return first == o.first && last == o.last; }
};

/// The K ranges of a Horde whose GVF i has trace group group_of[i]. A cut moves by at most a quarter of
/// an even share (P / 4K) to reach a group boundary; every range holds at least one GVF. Throws
/// invalid_input if K is 0 or larger than P.
inline std::vector<gvf_range> shard_ranges(const std::vector<std::size_t>& group_of, std::size_t k) {
  const std::size_t p = group_of.size();
  detail::require(k > 0, "shard_ranges: the number of shards must be > 0");
  detail::require(k <= p, "shard_ranges: ", k, " shards for ", p, " GVFs; each shard needs one at least");
  const std::size_t slack = p / (4 * k);
  std::vector<std::size_t> cuts{0};
  for (std::size_t r = 1; r < k; ++r) {
    const std::size_t even = r * p / k;
    std::size_t cut = even;
    for (std::size_t d = 0; d <= slack; ++d) {  // the nearest boundary, the lower one first
      if (even >= d && even - d > 0 && group_of[even - d] != group_of[even - d - 1]) { cut = even - d; break; }
      if (even + d < p && group_of[even + d] != group_of[even + d - 1]) { cut = even + d; break; }
    }
    cut = std::max(cut, cuts.back() + 1);  // never an empty range...
    cut = std::min(cut, p - (k - r));      // ...nor too few GVFs left for the ranges after
    cuts.push_back(cut);
  }
  cuts.push_back(p);
  std::vector<gvf_range> out;
  for (std::size_t r = 0; r < k; ++r) out.push_back({cuts[r], cuts[r + 1]});
  return out;
}

}  // namespace nexting::distributed
