#include "nexting/features/runtime_tile_coder.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "tile_test_helpers.hpp"

using nexting::testing::make_options;
using nexting::testing::vec;

using nexting::input_range;
using nexting::invalid_input;
using nexting::runtime_tile_coder;
using nexting::sparse_features;
using nexting::tile_coder_options;
using nexting::tiling_spec;
using nexting::detail::tile_of;

namespace {

// Exposes the plan (offsets, block bases) so the exact indices can be recomputed independently.
class inspectable_coder : public runtime_tile_coder {
 public:
  using nexting::detail::tile_coder_core::plan;
  using runtime_tile_coder::runtime_tile_coder;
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
    "runtime tile coder: tiling k of a strip spec with R intervals lies in its own block, k·R to (k+1)·R − 1",
    "[runtime_tile_coder]") {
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

TEST_CASE("runtime tile coder: a joint tile is a·R + b within its own block", "[runtime_tile_coder]") {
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

TEST_CASE("runtime tile coder: a mixed layout's blocks are disjoint, one tile per tiling",
          "[runtime_tile_coder]") {
  const std::vector<tiling_spec> layout{
      tiling_spec::strip(6, 4, {0, 1, 2}), tiling_spec::joint(4, 3, {{0, 1}, {1, 2}}),
      tiling_spec::strip(1, 2, {1}), tiling_spec::joint(7, 2, {{2, 0}}), tiling_spec::strip(3, 1, {2, 2})};
  const std::vector<input_range> ranges(3, input_range{0.0, 1.0});
  const auto expected = blocks(layout);
  runtime_tile_coder coder(ranges, layout, make_options(12));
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

TEST_CASE("runtime tile coder: nearby inputs share most features, far-apart inputs only the bias",
          "[runtime_tile_coder]") {
  const std::size_t r = 21, t = 16;  // intervals 1/20 wide
  runtime_tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(r, t, {0})}, make_options(17));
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

TEST_CASE("runtime tile coder: sweeping an input visits every tile of every strip tiling",
          "[runtime_tile_coder]") {
  const std::size_t r = 12, t = 5;
  runtime_tile_coder coder({{-3.0, 3.0}}, {tiling_spec::strip(r, t, {0})}, make_options(30, false));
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

TEST_CASE("runtime tile coder: observations given as any Eigen vector expression", "[runtime_tile_coder]") {
  runtime_tile_coder coder({{0.0, 1.0}, {0.0, 1.0}}, {tiling_spec::joint(6, 4, {{0, 1}})}, make_options(1));
  Eigen::MatrixXd m(2, 3);
  m << 0.1, 0.2, 0.3, 0.7, 0.8, 0.9;
  const sparse_features expected = coder.encode(vec({0.2, 0.8}));
  CHECK(coder.encode(m.col(1)).active() == expected.active());
  CHECK(coder.encode(m.row(0).segment(0, 2).transpose()).active() == coder.encode(vec({0.1, 0.2})).active());
  Eigen::VectorXd longer(4);
  longer << 9.0, 0.2, 0.8, 9.0;
  CHECK(coder.encode(longer.segment(1, 2)).active() == expected.active());
}

TEST_CASE("runtime tile coder: the layout is validated at construction", "[runtime_tile_coder]") {
  const std::vector<input_range> ranges(2, input_range{0.0, 1.0});
  CHECK_THROWS_WITH(runtime_tile_coder(ranges, {}),
                    Catch::Contains("the layout has no tiling specification"));
  CHECK_THROWS_WITH(
      runtime_tile_coder(ranges, {tiling_spec::strip(4, 1, {0}), tiling_spec::joint(4, 1, {{0, 2}})}),
      Catch::Contains("spec 1 (joint) names input 2 but there are only 2 inputs"));
  CHECK_THROWS_WITH(runtime_tile_coder(ranges, {tiling_spec::joint(4, 1, {{1, 1}})}),
                    Catch::Contains("spec 0 pairs input 1 with itself"));
  CHECK_THROWS_AS(runtime_tile_coder(ranges, {tiling_spec::strip(0, 1, {0})}), invalid_input);
}
