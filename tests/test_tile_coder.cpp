#include "nexting/features/tile_coder.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "tile_test_helpers.hpp"

using nexting::testing::make_options;
using nexting::testing::vec;

using nexting::input_range;
using nexting::invalid_input;
using nexting::sparse_features;
using nexting::tile_coder;
using nexting::tile_coder_options;
using nexting::tiling_spec;
using nexting::detail::tile_of;

namespace {

using counts = std::vector<std::uint64_t>;

// A mixed layout on five inputs: 20 + 6 + 2 + 4 + 8 = 40 active tiles;
// 160 + 96 + 2 + 144 + 128 = 530 exact tiles.
constexpr std::size_t mixed_active = 40, mixed_tiles = 530;

const std::vector<input_range> mixed_ranges{
    {0.0, 1.0}, {-5.0, 5.0}, {0.0, 255.0}, {-1.0, 0.0}, {100.0, 1000.0}};

std::vector<tiling_spec> mixed_layout() {
  return {tiling_spec::strip(8, 4, {0, 1, 2, 3, 4}), tiling_spec::joint(4, 3, {{0, 1}, {2, 3}}),
          tiling_spec::strip(1, 2, {4}), tiling_spec::joint(6, 2, {{4, 0}, {1, 3}}), tiling_spec::strip(16, 8, {2})};
}

tile_coder make_mixed(const tile_coder_options& options) { return tile_coder(mixed_ranges, mixed_layout(), options); }

// Observations mostly inside the ranges, some outside, some exactly on a bound.
Eigen::VectorXd random_input(std::mt19937_64& rng) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(mixed_ranges.size()));
  std::uniform_real_distribution<double> uniform(-0.3, 1.3);
  for (std::size_t i = 0; i < mixed_ranges.size(); ++i) {
    const auto& range = mixed_ranges[i];
    const double u = rng() % 16 == 0 ? static_cast<double>(rng() % 2) : uniform(rng);
    x[static_cast<Eigen::Index>(i)] = range.lo + u * (range.hi - range.lo);
  }
  return x;
}

}  // namespace

TEST_CASE("tile_coder: layout() is the specs it was built from", "[tile_coder]") {
  const tile_coder coder = make_mixed(make_options(0));
  CHECK(coder.layout() == mixed_layout());
  CHECK(coder.layout()[1] == tiling_spec::joint(4, 3, {{0, 1}, {2, 3}}));
  CHECK(coder.layout()[2] == tiling_spec::strip(1, 2, {4}));
  CHECK(coder.dimension() == mixed_tiles + 1);
  CHECK(coder.active_count() == mixed_active + 1);
  CHECK(coder.input_count() == 5);

  const tile_coder one({{0.0, 1.0}, {0.0, 1.0}}, {tiling_spec::joint(3, 2, {{1, 0}})}, make_options(0, false));
  CHECK(one.dimension() == 18);
}

TEST_CASE("tile_coder: the seed decides the features", "[tile_coder]") {
  std::mt19937_64 rng(1);
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{300}}) {
    INFO("hash_memory " << hash_memory);
    tile_coder a = make_mixed(make_options(1, true, hash_memory));
    tile_coder b = make_mixed(make_options(2, true, hash_memory));
    int differ = 0;
    for (int k = 0; k < 50; ++k) {
      const Eigen::VectorXd x = random_input(rng);
      differ += a.encode(x) != b.encode(x) ? 1 : 0;
    }
    CHECK(differ > 40);
  }
}

TEST_CASE("tile coders: deterministic for a seed", "[tile_coder]") {
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{64}}) {
    INFO("hash_memory " << hash_memory);
    auto first = make_mixed(make_options(5, true, hash_memory));
    auto second = make_mixed(make_options(5, true, hash_memory));
    std::mt19937_64 rng(3);
    int identical = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd x = random_input(rng);
      identical += first.encode(x).active() == second.encode(x).active() ? 1 : 0;
    }
    CHECK(identical == 200);
    // Encoding the same observation again gives the same φ (no hidden state besides the clamp counts).
    const Eigen::VectorXd x = random_input(rng);
    const sparse_features once = first.encode(x);
    for (int k = 0; k < 5; ++k) first.encode(random_input(rng));
    CHECK(first.encode(x).active() == once.active());
  }
}

TEST_CASE("tile coders: encode(x) equals encode(x, out)", "[tile_coder]") {
  auto coder = make_mixed(make_options(8));
  std::mt19937_64 rng(4);
  sparse_features out(3, {1});  // another dimension: resized
  int same = 0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd x = random_input(rng);
    const sparse_features allocated = coder.encode(x);
    coder.encode(x, out);
    same +=
        allocated == out && allocated.active() == out.active() && out.dimension() == mixed_tiles + 1 ? 1 : 0;
  }
  CHECK(same == 100);
}

TEST_CASE("tile coders: a reused output is not reallocated", "[tile_coder]") {
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{mixed_active}}) {
    INFO("hash_memory " << hash_memory);
    auto coder = make_mixed(make_options(8, true, hash_memory));
    std::mt19937_64 rng(6);
    sparse_features out;
    coder.encode(random_input(rng), out);
    const auto* data = out.active().data();
    const auto capacity = out.active().capacity();
    bool stable = true;
    for (int k = 0; k < 300; ++k) {
      coder.encode(random_input(rng), out);
      stable = stable && out.active().data() == data && out.active().capacity() == capacity;
    }
    CHECK(stable);
  }
}

TEST_CASE("tile coders: clamps are counted and rejected observations change nothing", "[tile_coder]") {
  auto coder = make_mixed(make_options(9));
  Eigen::VectorXd x(5);
  x << 0.5, 0.0, 300.0, -0.5, 50.0;  // input 2 above, input 4 below its range
  sparse_features out;
  coder.encode(x, out);
  CHECK(coder.clamp_counts() == counts{0, 0, 1, 0, 1});
  const sparse_features before = out;

  Eigen::VectorXd bad = x;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(coder.encode(bad, out), Catch::Contains("input 3 is not finite"));
  CHECK_THROWS_WITH(coder.encode(Eigen::VectorXd::Zero(4), out), Catch::Contains("has 4 inputs, expected 5"));
  CHECK(coder.clamp_counts() == counts{0, 0, 1, 0, 1});
  CHECK(out.active() == before.active());

  coder.reset_clamp_counts();
  CHECK(coder.clamp_counts() == counts{0, 0, 0, 0, 0});
}


namespace {

// Exposes the plan (offsets, block bases) so the exact indices can be recomputed independently.
class inspectable_coder : public tile_coder {
 public:
  using tile_coder::plan;
  using tile_coder::tile_coder;
};

// The [begin, end) block of every active tile, in emit order: per spec, unit and tiling.
std::vector<std::pair<std::size_t, std::size_t>> blocks(const std::vector<tiling_spec>& layout) {
  std::vector<std::pair<std::size_t, std::size_t>> result;
  std::size_t base = 0;
  for (const tiling_spec& spec : layout)
    for (std::size_t k = 0; k < spec.active_count(); ++k, base += spec.tiles_per_tiling())
      result.emplace_back(base, base + spec.tiles_per_tiling());
  return result;
}

// Shared active features of two φ of the same coder.
std::size_t shared(const sparse_features& a, const sparse_features& b) {
  std::size_t count = 0;
  for (std::size_t j : a) count += b.contains(j) ? 1 : 0;
  return count;
}

}  // namespace

TEST_CASE(
    "tile coder: tiling k of a strip spec with R intervals lies in its own block, k·R to (k+1)·R − 1",
    "[tile_coder]") {
  const std::size_t r = 10, t = 7;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uniform(-1.0, 3.0);  // range [-1, 3]
  for (bool bias : {false, true}) {
    INFO("bias " << bias);
    inspectable_coder coder({{-1.0, 3.0}}, {tiling_spec::strip(r, t, {0})}, make_options(6, bias));
    REQUIRE(coder.dimension() == r * t + (bias ? 1 : 0));
    const std::vector<double>& offsets = coder.plan().offsets;
    REQUIRE(offsets.size() == t);
    bool in_block = true, formula = true;
    for (int trial = 0; trial < 500; ++trial) {
      const double x = trial == 0 ? -1.0 : trial == 1 ? 3.0 : uniform(rng);
      const sparse_features phi = coder.encode(vec({x}));
      REQUIRE(phi.active_count() == t + (bias ? 1 : 0));
      const double u = (x + 1.0) / 4.0;
      for (std::size_t k = 0; k < t; ++k) {
        const std::size_t j = phi.active()[k];
        in_block = in_block && j >= k * r && j < (k + 1) * r;
        formula = formula && j == k * r + tile_of(u, r, offsets[k]);
      }
      if (bias) CHECK(phi.active()[t] == r * t);
    }
    CHECK(in_block);
    CHECK(formula);
  }
}

TEST_CASE("tile coder: a joint tile is a·R + b within its own block", "[tile_coder]") {
  const std::size_t r = 5, t = 3;
  const std::vector<input_range> ranges{{0.0, 1.0}, {0.0, 10.0}, {-1.0, 1.0}};
  inspectable_coder coder(ranges, {tiling_spec::joint(r, t, {{0, 1}, {2, 0}})}, make_options(3, false));
  REQUIRE(coder.dimension() == 2 * t * r * r);
  const std::vector<double>& offsets = coder.plan().offsets;
  REQUIRE(offsets.size() == 2 * t * 2);

  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  bool formula = true, row_depends_on_first_only = true, column_depends_on_second_only = true;
  for (int trial = 0; trial < 300; ++trial) {
    const double u0 = uniform(rng), u1 = uniform(rng), u2 = uniform(rng);
    const sparse_features phi = coder.encode(vec({u0, 10.0 * u1, 2.0 * u2 - 1.0}));
    const double first[2] = {u0, u2}, second[2] = {u1, u0};
    for (std::size_t k = 0; k < 2 * t; ++k) {
      const std::size_t pair = k / t;
      const std::size_t a = tile_of(first[pair], r, offsets[2 * k]),
                        b = tile_of(second[pair], r, offsets[2 * k + 1]);
      formula = formula && phi.active()[k] == k * r * r + a * r + b;
    }
    // Black-box: moving only input 1 (second of pair 0) keeps the rows a of pair 0; moving only input 2
    // (first of pair 1) keeps the columns b of pair 1.
    const sparse_features moved1 = coder.encode(vec({u0, 10.0 * uniform(rng), 2.0 * u2 - 1.0}));
    const sparse_features moved2 = coder.encode(vec({u0, 10.0 * u1, 2.0 * uniform(rng) - 1.0}));
    for (std::size_t k = 0; k < t; ++k) {
      row_depends_on_first_only = row_depends_on_first_only &&
                                  (phi.active()[k] - k * r * r) / r == (moved1.active()[k] - k * r * r) / r;
      const std::size_t k1 = t + k;
      column_depends_on_second_only =
          column_depends_on_second_only &&
          (phi.active()[k1] - k1 * r * r) % r == (moved2.active()[k1] - k1 * r * r) % r;
      // Pair 1 does not involve input 1 at all.
      row_depends_on_first_only = row_depends_on_first_only && phi.active()[k1] == moved1.active()[k1];
    }
  }
  CHECK(formula);
  CHECK(row_depends_on_first_only);
  CHECK(column_depends_on_second_only);
}

TEST_CASE("tile coder: a mixed layout's blocks are disjoint, one tile per tiling",
          "[tile_coder]") {
  const std::vector<tiling_spec> layout{
      tiling_spec::strip(6, 4, {0, 1, 2}), tiling_spec::joint(4, 3, {{0, 1}, {1, 2}}),
      tiling_spec::strip(1, 2, {1}), tiling_spec::joint(7, 2, {{2, 0}}), tiling_spec::strip(3, 1, {2, 2})};
  const std::vector<input_range> ranges(3, input_range{0.0, 1.0});
  const auto expected = blocks(layout);
  tile_coder coder(ranges, layout, make_options(12));
  REQUIRE(coder.dimension() == expected.back().second + 1);

  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> uniform(-0.2, 1.2);
  bool in_block = true;
  std::set<std::size_t> seen;
  for (int trial = 0; trial < 500; ++trial) {
    const sparse_features phi = coder.encode(vec({uniform(rng), uniform(rng), uniform(rng)}));
    REQUIRE(phi.active_count() == expected.size() + 1);
    for (std::size_t k = 0; k < expected.size(); ++k) {
      in_block = in_block && phi.active()[k] >= expected[k].first && phi.active()[k] < expected[k].second;
      seen.insert(phi.active()[k]);
    }
  }
  CHECK(in_block);
  // The same input twice in a strip spec gets two blocks, so both tiles are counted.
  CHECK(expected.size() == 12 + 6 + 2 + 2 + 2);
  // Resolution-1 tilings always give their only tile.
  CHECK(seen.count(72 + 96) == 1);
  CHECK(seen.count(72 + 96 + 1) == 1);
}

TEST_CASE("tile coder: nearby inputs share most features, far-apart inputs only the bias",
          "[tile_coder]") {
  const std::size_t r = 21, t = 16;  // intervals 1/20 wide
  tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(r, t, {0})}, make_options(17));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  double near_total = 0.0, medium_total = 0.0;
  std::size_t near_min = t + 1, far_max = 0;
  const int pairs = 300;
  for (int k = 0; k < pairs; ++k) {
    const double u = uniform(rng) * 0.9;
    const sparse_features phi = coder.encode(vec({u}));
    const std::size_t near =
        shared(phi, coder.encode(vec({u + 0.005})));  // a tiling differs with probability 0.1
    near_total += static_cast<double>(near);
    near_min = std::min(near_min, near);
    medium_total += static_cast<double>(shared(phi, coder.encode(vec({u + 0.03}))));  // probability 0.6
    // At least one interval apart: no tiling can hold both.
    const double v = u + 1.01 / (r - 1) + uniform(rng) * (1.0 - u - 1.01 / (r - 1));
    far_max = std::max(far_max, shared(phi, coder.encode(vec({v}))));
    CHECK(shared(phi, phi) == t + 1);
  }
  CHECK(near_total / pairs > 0.8 * t + 1);
  CHECK(near_min > t / 2);
  CHECK(medium_total / pairs < near_total / pairs - 0.3 * t);
  CHECK(far_max == 1);  // only the bias
}

TEST_CASE("tile coder: sweeping an input visits every tile of every strip tiling",
          "[tile_coder]") {
  const std::size_t r = 12, t = 5;
  tile_coder coder({{-3.0, 3.0}}, {tiling_spec::strip(r, t, {0})}, make_options(30, false));
  std::vector<std::set<std::size_t>> visited(t);
  bool monotone = true;
  std::vector<std::size_t> previous(t, 0);
  const int steps = 2000;
  for (int s = 0; s <= steps; ++s) {
    const sparse_features phi = coder.encode(vec({-3.0 + 6.0 * s / steps}));
    for (std::size_t k = 0; k < t; ++k) {
      const std::size_t tile = phi.active()[k] - k * r;
      visited[k].insert(tile);
      monotone = monotone && tile >= previous[k] && tile <= previous[k] + 1;
      previous[k] = tile;
    }
  }
  CHECK(monotone);
  for (std::size_t k = 0; k < t; ++k) {
    INFO("tiling " << k);
    CHECK(visited[k].size() == r);
    CHECK(*visited[k].begin() == 0);
    CHECK(*visited[k].rbegin() == r - 1);
  }
}

TEST_CASE("tile coder: observations given as any Eigen vector expression", "[tile_coder]") {
  tile_coder coder({{0.0, 1.0}, {0.0, 1.0}}, {tiling_spec::joint(6, 4, {{0, 1}})}, make_options(1));
  Eigen::MatrixXd m(2, 3);
  m << 0.1, 0.2, 0.3, 0.7, 0.8, 0.9;
  const sparse_features expected = coder.encode(vec({0.2, 0.8}));
  CHECK(coder.encode(m.col(1)).active() == expected.active());
  CHECK(coder.encode(m.row(0).segment(0, 2).transpose()).active() == coder.encode(vec({0.1, 0.2})).active());
  Eigen::VectorXd longer(4);
  longer << 9.0, 0.2, 0.8, 9.0;
  CHECK(coder.encode(longer.segment(1, 2)).active() == expected.active());
}

TEST_CASE("tile coder: the layout is validated at construction", "[tile_coder]") {
  const std::vector<input_range> ranges(2, input_range{0.0, 1.0});
  CHECK_THROWS_WITH(tile_coder(ranges, {}),
                    Catch::Contains("the layout has no tiling specification"));
  CHECK_THROWS_WITH(
      tile_coder(ranges, {tiling_spec::strip(4, 1, {0}), tiling_spec::joint(4, 1, {{0, 2}})}),
      Catch::Contains("spec 1 (joint) names input 2 but there are only 2 inputs"));
  CHECK_THROWS_WITH(tile_coder(ranges, {tiling_spec::joint(4, 1, {{1, 1}})}),
                    Catch::Contains("spec 0 pairs input 1 with itself"));
  CHECK_THROWS_AS(tile_coder(ranges, {tiling_spec::strip(0, 1, {0})}), invalid_input);
}

namespace {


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
bool well_formed(const tile_coder& coder, const sparse_features& phi) {
  if (phi.dimension() != coder.dimension() || phi.active_count() != coder.active_count()) return false;
  for (std::size_t j : phi)
    if (j >= coder.dimension()) return false;
  if (coder.options().bias && phi.active().back() != coder.dimension() - 1) return false;
  return true;
}

}  // namespace

TEST_CASE("tile coder: input ranges must be finite with lo < hi", "[tile_coder]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<tiling_spec> layout{tiling_spec::strip(4, 2, {0, 1})};
  for (const input_range bad :
       {input_range{1.0, 1.0}, input_range{2.0, 1.0}, input_range{nan, 1.0}, input_range{0.0, nan},
        input_range{-inf, 1.0}, input_range{0.0, inf}, input_range{-1e308, 1e308}}) {
    INFO("range [" << bad.lo << ", " << bad.hi << "]");
    CHECK_THROWS_AS(tile_coder({{0.0, 1.0}, bad}, layout), invalid_input);
    CHECK_THROWS_WITH(tile_coder({{0.0, 1.0}, bad}, layout),
                      Catch::Contains("tile coder: input 1 has range [") && Catch::Contains("lo < hi"));
  }
  CHECK_THROWS_WITH(tile_coder({}, layout), Catch::Contains("at least one input range is needed"));
  // A tiny but positive width, and a wide range whose width is still finite, are fine.
  CHECK_NOTHROW(tile_coder({{0.0, 1.0}, {1.0, std::nextafter(1.0, 2.0)}}, layout));
  tile_coder wide({{-1e307, 1e307}}, {tiling_spec::strip(5, 1, {0})}, make_options(0, false));
  CHECK(wide.encode(vec({-1e307})).active().front() == 0);
  CHECK(wide.encode(vec({1e307})).active().front() == 4);
  CHECK(wide.clamp_counts() == counts{0});
  // x − lo overflows to +inf here; it is clamped to hi like any value above the range.
  CHECK(wide.encode(vec({1.7e308})).active().front() == 4);
  CHECK(wide.encode(vec({-1.7e308})).active().front() == 0);
  CHECK(wide.clamp_counts() == counts{2});
  // The layout is checked against the number of ranges.
  CHECK_THROWS_WITH(tile_coder({{0.0, 1.0}}, layout),
                    Catch::Contains("names input 1 but there are only 1 inputs"));
}

TEST_CASE("tile coder: exact layout dimension and active count", "[tile_coder]") {
  std::mt19937_64 rng(11);
  sparse_features phi;

  SECTION("with bias: n = Σ tile_count + 1, the bias n − 1 always active") {
    tile_coder coder(three_ranges, three_layout, make_options(4));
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
    tile_coder coder(three_ranges, three_layout, make_options(4, false));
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
    tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(1, 3, {0})}, make_options(0));
    CHECK(coder.dimension() == 4);
    const sparse_features expected(4, {0, 1, 2, 3});
    coder.encode(vec({0.3}), phi);
    CHECK(phi.active() == expected.active());
    coder.encode(vec({1.7}), phi);
    CHECK(phi.active() == expected.active());
  }
}

TEST_CASE("tile coder: values outside the range are clamped and counted per input",
          "[tile_coder]") {
  tile_coder coder(three_ranges, three_layout, make_options(2));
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

TEST_CASE("tile coder: a rejected observation changes neither the counts nor φ", "[tile_coder]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  tile_coder coder(three_ranges, three_layout, make_options(2));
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

TEST_CASE("tile coder: hashed layout", "[tile_coder]") {
  std::mt19937_64 rng(5);
  sparse_features phi;

  SECTION("n = m + 1 and the active count stays exact, even when m equals the active tiles") {
    for (std::size_t m : {three_active, three_active + 1, std::size_t{40}, std::size_t{997}}) {
      INFO("hash_memory " << m);
      tile_coder coder(three_ranges, three_layout, make_options(8, true, m));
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
    tile_coder coder(three_ranges, three_layout, make_options(8, false, 50));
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
    tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(100, 64, {0})}, make_options(1, false, 64));
    bool full = true;
    for (int k = 0; k <= 100; ++k) {
      coder.encode(vec({k / 100.0}), phi);
      full = full && phi.active_count() == 64;
    }
    CHECK(full);
  }

  SECTION("hash_memory smaller than the active tiles, or too large, is rejected") {
    CHECK_THROWS_AS(tile_coder(three_ranges, three_layout, make_options(0, true, three_active - 1)),
                    invalid_input);
    CHECK_THROWS_WITH(tile_coder(three_ranges, three_layout, make_options(0, true, three_active - 1)),
                      Catch::Contains("hash_memory 17 is smaller than the 18 active tiles"));
    CHECK_THROWS_WITH(tile_coder(three_ranges, three_layout, make_options(0, true, 1)),
                      Catch::Contains("hash_memory 1 is smaller"));
    CHECK_THROWS_WITH(
        tile_coder(three_ranges, three_layout, make_options(0, true, sparse_features::max_dimension)),
        Catch::Contains("is too large"));
  }

  SECTION("the hash depends on the seed") {
    tile_coder a(three_ranges, three_layout, make_options(1, true, 4096));
    tile_coder b(three_ranges, three_layout, make_options(2, true, 4096));
    tile_coder a2(three_ranges, three_layout, make_options(1, true, 4096));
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

TEST_CASE("tile coder: encoding into a reused vector does not allocate after the first call",
          "[tile_coder]") {
  std::mt19937_64 rng(9);
  // 2·40 + 1 = 81 active features: more than the initial reservation of a sparse_features.
  const std::vector<input_range> ranges{{0.0, 1.0}, {0.0, 1.0}};
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{200}}) {
    INFO("hash_memory " << hash_memory);
    tile_coder coder(ranges, {tiling_spec::strip(8, 40, {0, 1})}, make_options(3, true, hash_memory));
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
