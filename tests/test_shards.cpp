#include "nexting/distributed/shards.hpp"

#include <catch2/catch.hpp>
#include <vector>

using nexting::distributed::gvf_range;
using nexting::distributed::shard_ranges;

TEST_CASE("shards are contiguous, cover every GVF once and are as even as they can be", "[shards]") {
  std::vector<std::size_t> interleaved(2161);
  for (std::size_t i = 0; i < interleaved.size(); ++i) interleaved[i] = i % 4;  // the paper's order
  for (std::size_t k : {1u, 2u, 3u, 7u, 64u}) {
    const auto ranges = shard_ranges(interleaved, k);
    REQUIRE(ranges.size() == k);
    CHECK(ranges.front().first == 0);
    CHECK(ranges.back().last == interleaved.size());
    for (std::size_t r = 0; r < k; ++r) {
      CHECK(ranges[r].size() > 0);
      if (r > 0) CHECK(ranges[r].first == ranges[r - 1].last);
      // every index is a group boundary here, so each cut is the even one
      CHECK(ranges[r].first == r * interleaved.size() / k);
    }
  }
}

TEST_CASE("a cut moves to a nearby trace-group boundary, never far", "[shards]") {
  // Groups of 300, 300, 400: an even cut in two is at 500, the nearest boundary at 600 (100 away, within
  // 1000 / 8 = 125); in four the even cuts are 250, 500, 750 and the boundaries 300 (50) and 600 (100 from
  // 500, beyond 1000 / 16 = 62, so it stays).
  std::vector<std::size_t> blocks;
  for (std::size_t g : {300u, 300u, 400u})
    for (std::size_t i = 0; i < g; ++i) blocks.push_back(blocks.empty() ? 0 : (i == 0 ? blocks.back() + 1 : blocks.back()));
  CHECK(shard_ranges(blocks, 2) == std::vector<gvf_range>{{0, 600}, {600, 1000}});
  CHECK(shard_ranges(blocks, 4) == std::vector<gvf_range>{{0, 300}, {300, 500}, {500, 750}, {750, 1000}});
  const std::vector<std::size_t> one_group(10, 0);
  CHECK(shard_ranges(one_group, 3) == std::vector<gvf_range>{{0, 3}, {3, 6}, {6, 10}});
  CHECK(shard_ranges(one_group, 10).back() == gvf_range{9, 10});
}

TEST_CASE("shard_ranges refuses no shards, and more shards than GVFs", "[shards][errors]") {
  const std::vector<std::size_t> three(3, 0);
  CHECK_THROWS_WITH(shard_ranges(three, 0), Catch::Contains("the number of shards must be > 0"));
  CHECK_THROWS_WITH(shard_ranges(three, 4), Catch::Contains("4 shards for 3 GVFs"));
}
