// The shared core of both tile coders (input checks, clamping, the exact and hashed layouts, the bias),
// exercised through runtime_tile_coder.
#include "nexting/features/tile_coder_core.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "nexting/features/runtime_tile_coder.hpp"

#include "tile_test_helpers.hpp"

using nexting::testing::make_options;
using nexting::testing::vec;

using nexting::input_range;
using nexting::invalid_input;
using nexting::runtime_tile_coder;
using nexting::sparse_features;
using nexting::tile_coder_options;
using nexting::tiling_spec;

namespace {

using counts = std::vector<std::uint64_t>;

const std::vector<input_range> three_ranges{{0.0, 1.0}, {-2.0, 2.0}, {10.0, 20.0}};
// 3·4·6 = 72 strip tiles and 2·3·16 = 96 joint tiles; 12 + 6 = 18 active tiles.
const std::vector<tiling_spec> three_layout{tiling_spec::strip(6, 4, {0, 1, 2}),
                                            tiling_spec::joint(4, 3, {{0, 1}, {1, 2}})};
constexpr std::size_t three_tiles = 168, three_active = 18;

// An observation with each input drawn from [lo − w/4, hi + w/4]: some are outside their range.
Eigen::VectorXd random_input(std::mt19937_64& rng, const std::vector<input_range>& ranges) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(ranges.size()));
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double w = ranges[i].hi - ranges[i].lo;
    x[static_cast<Eigen::Index>(i)] =
        std::uniform_real_distribution<double>(ranges[i].lo - w / 4, ranges[i].hi + w / 4)(rng);
  }
  return x;
}

// φ is a valid feature vector of this coder: the right dimension and count, every index in range, the bias
// last.
bool well_formed(const runtime_tile_coder& coder, const sparse_features& phi) {
  if (phi.dimension() != coder.dimension() || phi.active_count() != coder.active_count()) return false;
  for (std::size_t j : phi)
    if (j >= coder.dimension()) return false;
  if (coder.options().bias && phi.active().back() != coder.dimension() - 1) return false;
  return true;
}

}  // namespace

TEST_CASE("tile coder core: input ranges must be finite with lo < hi", "[tile_coder_core]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<tiling_spec> layout{tiling_spec::strip(4, 2, {0, 1})};
  for (const input_range bad :
       {input_range{1.0, 1.0}, input_range{2.0, 1.0}, input_range{nan, 1.0}, input_range{0.0, nan},
        input_range{-inf, 1.0}, input_range{0.0, inf}, input_range{-1e308, 1e308}}) {
    INFO("range [" << bad.lo << ", " << bad.hi << "]");
    CHECK_THROWS_AS(runtime_tile_coder({{0.0, 1.0}, bad}, layout), invalid_input);
    CHECK_THROWS_WITH(runtime_tile_coder({{0.0, 1.0}, bad}, layout),
                      Catch::Contains("tile coder: input 1 has range [") && Catch::Contains("lo < hi"));
  }
  CHECK_THROWS_WITH(runtime_tile_coder({}, layout), Catch::Contains("at least one input range is needed"));
  // A tiny but positive width, and a wide range whose width is still finite, are fine.
  CHECK_NOTHROW(runtime_tile_coder({{0.0, 1.0}, {1.0, std::nextafter(1.0, 2.0)}}, layout));
  runtime_tile_coder wide({{-1e307, 1e307}}, {tiling_spec::strip(5, 1, {0})}, make_options(0, false));
  CHECK(wide.encode(vec({-1e307})).active().front() == 0);
  CHECK(wide.encode(vec({1e307})).active().front() == 4);
  CHECK(wide.clamp_counts() == counts{0});
  // x − lo overflows to +inf here; it is clamped to hi like any value above the range.
  CHECK(wide.encode(vec({1.7e308})).active().front() == 4);
  CHECK(wide.encode(vec({-1.7e308})).active().front() == 0);
  CHECK(wide.clamp_counts() == counts{2});
  // The layout is checked against the number of ranges.
  CHECK_THROWS_WITH(runtime_tile_coder({{0.0, 1.0}}, layout),
                    Catch::Contains("names input 1 but there are only 1 inputs"));
}

TEST_CASE("tile coder core: exact layout dimension and active count", "[tile_coder_core]") {
  std::mt19937_64 rng(11);
  sparse_features phi;

  SECTION("with bias: n = Σ tile_count + 1, the bias n − 1 always active") {
    runtime_tile_coder coder(three_ranges, three_layout, make_options(4));
    CHECK(coder.dimension() == three_tiles + 1);
    CHECK(coder.active_count() == three_active + 1);
    CHECK(coder.input_count() == 3);
    CHECK_FALSE(coder.hashed());
    CHECK(coder.layout() == three_layout);
    CHECK(coder.ranges().size() == 3);
    CHECK(coder.ranges()[2].hi == 20.0);
    CHECK(coder.options().seed == 4);

    bool all_well_formed = true, tiles_below_bias = true;
    for (int k = 0; k < 300; ++k) {
      coder.encode(random_input(rng, three_ranges), phi);
      all_well_formed = all_well_formed && well_formed(coder, phi) && phi.contains(three_tiles);
      for (std::size_t i = 0; i + 1 < phi.active_count(); ++i)
        tiles_below_bias = tiles_below_bias && phi.active()[i] < three_tiles;
    }
    CHECK(all_well_formed);
    CHECK(tiles_below_bias);
  }

  SECTION("without bias: n = Σ tile_count") {
    runtime_tile_coder coder(three_ranges, three_layout, make_options(4, false));
    CHECK(coder.dimension() == three_tiles);
    CHECK(coder.active_count() == three_active);
    bool all_well_formed = true;
    for (int k = 0; k < 300; ++k) {
      coder.encode(random_input(rng, three_ranges), phi);
      all_well_formed = all_well_formed && well_formed(coder, phi);
    }
    CHECK(all_well_formed);
    // The last tile is a tile, not a bias: only observations at the top of the last joint tiling reach it.
    coder.encode(vec({1.0, 2.0, 20.0}), phi);
    CHECK(phi.contains(three_tiles - 1));
    coder.encode(vec({0.0, -2.0, 10.0}), phi);
    CHECK_FALSE(phi.contains(three_tiles - 1));
  }

  SECTION("the bias is the only feature of a layout that is all resolution 1") {
    runtime_tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(1, 3, {0})}, make_options(0));
    CHECK(coder.dimension() == 4);
    const sparse_features expected(4, {0, 1, 2, 3});
    coder.encode(vec({0.3}), phi);
    CHECK(phi.active() == expected.active());
    coder.encode(vec({1.7}), phi);
    CHECK(phi.active() == expected.active());
  }
}

TEST_CASE("tile coder core: values outside the range are clamped and counted per input",
          "[tile_coder_core]") {
  runtime_tile_coder coder(three_ranges, three_layout, make_options(2));
  sparse_features phi, boundary;
  CHECK(coder.clamp_counts() == counts{0, 0, 0});

  // Exactly at lo or hi is inside the range.
  coder.encode(vec({0.0, -2.0, 10.0}), boundary);
  coder.encode(vec({1.0, 2.0, 20.0}), phi);
  CHECK(coder.clamp_counts() == counts{0, 0, 0});

  // Above hi: clamped to hi, giving the features of hi.
  coder.encode(vec({1.0, 2.5, 20.0}), phi);
  CHECK(coder.clamp_counts() == counts{0, 1, 0});
  CHECK(phi == coder.encode(vec({1.0, 2.0, 20.0})));

  // Below lo: clamped to lo.
  coder.encode(vec({-0.25, -2.0, 1e300}), phi);
  CHECK(coder.clamp_counts() == counts{1, 1, 1});
  coder.encode(vec({-1e300, -2.0 - 1e-9, 9.0}), phi);
  CHECK(coder.clamp_counts() == counts{2, 2, 2});
  CHECK(phi == boundary);
  CHECK(phi.active() == boundary.active());

  // Inside: nothing counted.
  coder.encode(vec({0.5, 0.0, 15.0}), phi);
  CHECK(coder.clamp_counts() == counts{2, 2, 2});

  coder.reset_clamp_counts();
  CHECK(coder.clamp_counts() == counts{0, 0, 0});
  coder.encode(vec({2.0, 0.0, 15.0}), phi);
  CHECK(coder.clamp_counts() == counts{1, 0, 0});
}

TEST_CASE("tile coder core: a rejected observation changes neither the counts nor φ", "[tile_coder_core]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  runtime_tile_coder coder(three_ranges, three_layout, make_options(2));
  sparse_features phi;
  coder.encode(vec({5.0, 0.5, 15.0}), phi);  // one clamp, so the counts are not all zero
  const sparse_features before = phi;
  const counts counts_before = coder.clamp_counts();
  REQUIRE(counts_before == counts{1, 0, 0});

  SECTION("wrong size") {
    CHECK_THROWS_WITH(coder.encode(vec({0.5, 0.5}), phi),
                      Catch::Contains("the observation has 2 inputs, expected 3"));
    CHECK_THROWS_WITH(coder.encode(vec({0.5, 0.5, 15.0, 1.0}), phi),
                      Catch::Contains("the observation has 4 inputs, expected 3"));
    CHECK_THROWS_AS(coder.encode(Eigen::VectorXd(0), phi), invalid_input);
  }
  SECTION("non-finite values, named by index, even after an out-of-range input") {
    CHECK_THROWS_WITH(coder.encode(vec({-9.0, nan, 15.0}), phi),
                      Catch::Contains("tile coder: input 1 is not finite"));
    CHECK_THROWS_WITH(coder.encode(vec({9.0, 9.0, inf}), phi),
                      Catch::Contains("input 2 is not finite (inf)"));
    CHECK_THROWS_WITH(coder.encode(vec({-inf, 0.0, 15.0}), phi),
                      Catch::Contains("input 0 is not finite (-inf)"));
  }
  SECTION("an output of another dimension is left as it was too") {
    sparse_features other(7, {6, 2});
    const sparse_features other_before = other;
    CHECK_THROWS_AS(coder.encode(vec({0.0, nan, 0.0}), other), invalid_input);
    CHECK(other.dimension() == 7);
    CHECK(other.active() == other_before.active());
  }
  SECTION("the allocating form throws the same way") {
    CHECK_THROWS_WITH(coder.encode(vec({100.0, 0.0, nan})), Catch::Contains("input 2 is not finite"));
  }

  CHECK(coder.clamp_counts() == counts_before);
  CHECK(phi == before);
  CHECK(phi.active() == before.active());
  // The coder still works and counts from where it was.
  coder.encode(vec({5.0, 0.5, 15.0}), phi);
  CHECK(phi == before);
  CHECK(coder.clamp_counts() == counts{2, 0, 0});
}

TEST_CASE("tile coder core: hashed layout", "[tile_coder_core]") {
  std::mt19937_64 rng(5);
  sparse_features phi;

  SECTION("n = m + 1 and the active count stays exact, even when m equals the active tiles") {
    for (std::size_t m : {three_active, three_active + 1, std::size_t{40}, std::size_t{997}}) {
      INFO("hash_memory " << m);
      runtime_tile_coder coder(three_ranges, three_layout, make_options(8, true, m));
      CHECK(coder.hashed());
      CHECK(coder.dimension() == m + 1);
      CHECK(coder.active_count() == three_active + 1);
      bool exact = true, tiles_below_m = true, bias_last = true;
      for (int k = 0; k < 300; ++k) {
        coder.encode(random_input(rng, three_ranges), phi);
        exact = exact && well_formed(coder, phi);
        bias_last = bias_last && phi.active().back() == m;
        for (std::size_t i = 0; i + 1 < phi.active_count(); ++i)
          tiles_below_m = tiles_below_m && phi.active()[i] < m;
      }
      CHECK(exact);
      CHECK(tiles_below_m);
      CHECK(bias_last);
      // With m equal to the active tiles every hashed index is taken, whatever the observation.
      if (m == three_active)
        CHECK(phi ==
              sparse_features(m + 1, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18}));
    }
  }

  SECTION("without bias n = m") {
    runtime_tile_coder coder(three_ranges, three_layout, make_options(8, false, 50));
    CHECK(coder.dimension() == 50);
    CHECK(coder.active_count() == three_active);
    bool exact = true;
    for (int k = 0; k < 200; ++k) {
      coder.encode(random_input(rng, three_ranges), phi);
      exact = exact && well_formed(coder, phi);
    }
    CHECK(exact);
  }

  SECTION("collisions between the tiles of one observation are resolved, not dropped") {
    // 64 tilings of one input hashed into 64 slots: nearly every tile collides with another.
    runtime_tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(100, 64, {0})}, make_options(1, false, 64));
    bool full = true;
    for (int k = 0; k <= 100; ++k) {
      coder.encode(vec({k / 100.0}), phi);
      full = full && phi.active_count() == 64;
    }
    CHECK(full);
  }

  SECTION("hash_memory smaller than the active tiles, or too large, is rejected") {
    CHECK_THROWS_AS(runtime_tile_coder(three_ranges, three_layout, make_options(0, true, three_active - 1)),
                    invalid_input);
    CHECK_THROWS_WITH(runtime_tile_coder(three_ranges, three_layout, make_options(0, true, three_active - 1)),
                      Catch::Contains("hash_memory 17 is smaller than the 18 active tiles"));
    CHECK_THROWS_WITH(runtime_tile_coder(three_ranges, three_layout, make_options(0, true, 1)),
                      Catch::Contains("hash_memory 1 is smaller"));
    CHECK_THROWS_WITH(
        runtime_tile_coder(three_ranges, three_layout, make_options(0, true, sparse_features::max_dimension)),
        Catch::Contains("is too large"));
  }

  SECTION("the hash depends on the seed") {
    runtime_tile_coder a(three_ranges, three_layout, make_options(1, true, 4096));
    runtime_tile_coder b(three_ranges, three_layout, make_options(2, true, 4096));
    runtime_tile_coder a2(three_ranges, three_layout, make_options(1, true, 4096));
    std::size_t differ = 0;
    bool same_seed_same = true;
    for (int k = 0; k < 20; ++k) {
      const Eigen::VectorXd x = random_input(rng, three_ranges);
      differ += a.encode(x) != b.encode(x) ? 1 : 0;
      same_seed_same = same_seed_same && a.encode(x).active() == a2.encode(x).active();
    }
    CHECK(differ == 20);
    CHECK(same_seed_same);
  }
}

TEST_CASE("tile coder core: encoding into a reused vector does not allocate after the first call",
          "[tile_coder_core]") {
  std::mt19937_64 rng(9);
  // 2·40 + 1 = 81 active features: more than the initial reservation of a sparse_features.
  const std::vector<input_range> ranges{{0.0, 1.0}, {0.0, 1.0}};
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{200}}) {
    INFO("hash_memory " << hash_memory);
    runtime_tile_coder coder(ranges, {tiling_spec::strip(8, 40, {0, 1})}, make_options(3, true, hash_memory));
    sparse_features phi;
    coder.encode(random_input(rng, ranges), phi);
    const auto* data = phi.active().data();
    const auto capacity = phi.active().capacity();
    bool stable = true;
    for (int k = 0; k < 500; ++k) {
      coder.encode(random_input(rng, ranges), phi);
      stable = stable && phi.active().data() == data && phi.active().capacity() == capacity &&
               phi.active_count() == 81;
    }
    CHECK(stable);
  }
}
