#include "nexting/features/tiling.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

using nexting::invalid_input;
using nexting::tiling_spec;
using nexting::detail::make_plan;
using nexting::detail::tile_of;
using nexting::detail::tiling_plan;

namespace {

using kind = tiling_spec::kind;
using index_list = std::vector<std::size_t>;

const double almost_one = 0.999999999999;
const double below_one = std::nextafter(1.0, 0.0);

bool offsets_in_unit_interval(const tiling_plan& plan) {
  for (double o : plan.offsets)
    if (!(o >= 0.0 && o < 1.0)) return false;
  return true;
}

}  // namespace

TEST_CASE("tiling_spec: counts of strip and joint specifications", "[tiling]") {
  SECTION("strip") {
    const tiling_spec s = tiling_spec::strip(8, 4, {0, 2, 5});
    CHECK(s.type == kind::strip);
    CHECK(s.resolution == 8);
    CHECK(s.tilings == 4);
    CHECK(s.inputs == index_list{0, 2, 5});
    CHECK(s.dimensions() == 1);
    CHECK(s.units() == 3);
    CHECK(s.tiles_per_tiling() == 8);
    CHECK(s.active_count() == 12);
    CHECK(s.tile_count() == 96);
  }
  SECTION("joint") {
    const tiling_spec j = tiling_spec::joint(5, 3, {{0, 1}, {1, 2}});
    CHECK(j.type == kind::joint);
    CHECK(j.inputs == index_list{0, 1, 1, 2});  // pairs flattened
    CHECK(j.dimensions() == 2);
    CHECK(j.units() == 2);
    CHECK(j.tiles_per_tiling() == 25);
    CHECK(j.active_count() == 6);
    CHECK(j.tile_count() == 150);
  }
  SECTION("resolution 1") {
    const tiling_spec s = tiling_spec::strip(1, 7, {3});
    CHECK(s.tiles_per_tiling() == 1);
    CHECK(s.active_count() == 7);
    CHECK(s.tile_count() == 7);
    CHECK(tiling_spec::joint(1, 2, {{0, 1}}).tile_count() == 2);
  }
}

TEST_CASE("tiling_spec: equal when kind, resolution, tilings and inputs are", "[tiling]") {
  const tiling_spec base = tiling_spec::strip(8, 4, {0, 1});
  CHECK_FALSE(base == tiling_spec::strip(9, 4, {0, 1}));
  CHECK_FALSE(base == tiling_spec::strip(8, 5, {0, 1}));
  CHECK_FALSE(base == tiling_spec::strip(8, 4, {1, 0}));
  CHECK_FALSE(base == tiling_spec::joint(8, 4, {{0, 1}}));  // same numbers, other kind
}

TEST_CASE("tile_of: always a tile from 0 to R − 1", "[tiling]") {
  const std::vector<double> units{0.0, 1e-300, 0.25, 0.5, 0.75, 1.0 - 1e-9, 1.0 - 1e-12, below_one, 1.0};
  const std::vector<double> offsets{0.0, 1e-300, 0.5, almost_one, below_one};
  for (std::size_t r : {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{7}, std::size_t{64},
                        std::size_t{1000}, std::size_t{65536}}) {
    for (double u : units)
      for (double o : offsets) {
        INFO("R " << r << ", u " << u << ", offset " << o);
        const std::size_t tile = tile_of(u, r, o);
        CHECK(tile < r);
        if (r == 1) CHECK(tile == 0);
        // The compile-time resolution gives the same tile.
        if (r == 7) CHECK(tile_of(u, std::integral_constant<std::size_t, 7>{}, o) == tile);
      }
    INFO("R " << r);
    for (double o : offsets) {
      CHECK(tile_of(0.0, r, o) == 0);  // u = 0 is always in the first tile
      CHECK(tile_of(1.0, r, o) ==
            r - 1);  // u = 1 is always in the last tile, even when (R−1) + o rounds to R
    }
  }
}

TEST_CASE("tile_of: exact values and monotonicity", "[tiling]") {
  CHECK(tile_of(0.5, std::size_t{3}, 0.0) == 1);
  CHECK(tile_of(0.5, std::size_t{3}, 0.5) == 1);
  CHECK(tile_of(0.75, std::size_t{3}, 0.5) == 2);
  CHECK(tile_of(0.49, std::size_t{5}, 0.0) == 1);
  CHECK(tile_of(0.49, std::size_t{5}, 0.05) == 2);

  // Sweeping u, the tile never decreases and steps by at most one (intervals are 1/(R−1) wide).
  const std::size_t r = 9;
  for (double o : {0.0, 0.3, almost_one}) {
    std::size_t previous = 0;
    bool monotone = true;
    for (int k = 0; k <= 4000; ++k) {
      const std::size_t tile = tile_of(k / 4000.0, r, o);
      monotone = monotone && tile >= previous && tile <= previous + 1;
      previous = tile;
    }
    INFO("offset " << o);
    CHECK(monotone);
    CHECK(previous == r - 1);
  }
}

TEST_CASE("unit_uniform: 53-bit doubles, at least 0 and below 1", "[tiling]") {
  std::mt19937_64 rng(7);
  double sum = 0.0, lo = 1.0, hi = 0.0;
  const int draws = 20000;
  for (int k = 0; k < draws; ++k) {
    const double u = nexting::detail::unit_uniform(rng);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  CHECK(lo >= 0.0);
  CHECK(hi < 1.0);
  CHECK(sum / draws == Approx(0.5).margin(0.01));

  // The mapping is fixed, not left to the standard library: mt19937_64's first value for its default seed
  // (5489) is 14514284786278117030, and the result is its top 53 bits scaled by 2^-53.
  std::mt19937_64 standard;
  CHECK(nexting::detail::unit_uniform(standard) ==
        static_cast<double>(14514284786278117030ULL >> 11) * 0x1.0p-53);
}

TEST_CASE("make_plan: invalid layouts are rejected, naming the spec", "[tiling]") {
  const auto message = [](const std::vector<tiling_spec>& layout, std::size_t inputs) {
    try {
      make_plan(layout, inputs, 0);
    } catch (const invalid_input& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const tiling_spec good = tiling_spec::strip(4, 2, {0, 1});

  CHECK_THROWS_AS(make_plan({}, 3, 0), invalid_input);
  CHECK_THROWS_WITH(make_plan({}, 3, 0), Catch::Contains("the layout has no tiling specification"));

  CHECK_THAT(message({tiling_spec::strip(0, 2, {0})}, 3), Catch::Contains("spec 0 (strip) has resolution 0"));
  CHECK_THAT(message({good, tiling_spec::joint(0, 2, {{0, 1}})}, 3),
             Catch::Contains("spec 1 (joint) has resolution 0"));
  CHECK_THAT(message({tiling_spec::strip(65537, 1, {0})}, 3), Catch::Contains("has resolution 65537"));

  CHECK_THAT(message({good, tiling_spec::joint(4, 0, {{0, 1}})}, 3),
             Catch::Contains("spec 1 (joint) has 0 tilings"));
  CHECK_THAT(message({tiling_spec::strip(4, 65537, {0})}, 3),
             Catch::Contains("spec 0 (strip) has 65537 tilings"));

  CHECK_THAT(message({good, tiling_spec::strip(4, 2, {})}, 3),
             Catch::Contains("spec 1 (strip) lists no inputs"));
  CHECK_THAT(message({tiling_spec::joint(4, 2, {})}, 3), Catch::Contains("spec 0 (joint) lists no inputs"));

  CHECK_THAT(message({good, tiling_spec::strip(4, 2, {0, 3})}, 3),
             Catch::Contains("spec 1 (strip) names input 3 but there are only 3 inputs"));
  CHECK_THAT(message({tiling_spec::joint(4, 2, {{0, 1}, {7, 2}})}, 3),
             Catch::Contains("spec 0 (joint) names input 7 but there are only 3 inputs"));

  CHECK_THAT(message({good, tiling_spec::joint(4, 2, {{0, 1}, {2, 2}})}, 3),
             Catch::Contains("spec 1 pairs input 2 with itself"));

  CHECK_THAT(message({tiling_spec{kind::joint, 4, 2, {0, 1, 2}}}, 3),
             Catch::Contains("spec 0 (joint) needs pairs of inputs, got 3 indices"));

  // 65536² tiles per tiling do not fit the 31-bit feature space.
  CHECK_THAT(message({tiling_spec::joint(65536, 1, {{0, 1}})}, 3),
             Catch::Contains("more than 2147483648 features"));

  // The bounds themselves are accepted.
  CHECK_NOTHROW(make_plan({tiling_spec::strip(65536, 1, {0}), tiling_spec::strip(1, 65536, {2})}, 3, 0));
}

TEST_CASE("make_plan: blocks, offsets and totals follow the layout", "[tiling]") {
  const std::vector<tiling_spec> layout{tiling_spec::strip(6, 4, {0, 1, 2}),
                                        tiling_spec::joint(4, 3, {{0, 1}, {1, 2}}),
                                        tiling_spec::strip(1, 2, {2}), tiling_spec::joint(5, 1, {{2, 0}})};
  const tiling_plan plan = make_plan(layout, 3, 42);

  CHECK(plan.spec_base == index_list{0, 72, 72 + 96, 72 + 96 + 2});
  CHECK(plan.offset_begin == index_list{0, 12, 12 + 12, 12 + 12 + 2});
  CHECK(plan.offsets.size() == 12 + 12 + 2 + 2);
  CHECK(plan.tile_count == 72 + 96 + 2 + 25);
  CHECK(plan.active_tiles == 12 + 6 + 2 + 1);
  CHECK(offsets_in_unit_interval(plan));
}

TEST_CASE("make_plan: the offsets are a function of the seed", "[tiling]") {
  const std::vector<tiling_spec> layout{tiling_spec::strip(8, 8, {0, 1, 2}),
                                        tiling_spec::joint(4, 4, {{0, 1}})};

  CHECK(make_plan(layout, 3, 1).offsets == make_plan(layout, 3, 1).offsets);
  CHECK(make_plan(layout, 3, 0).offsets == make_plan(layout, 3, 0).offsets);
  // The number of inputs does not change them.
  CHECK(make_plan(layout, 3, 9).offsets == make_plan(layout, 10, 9).offsets);

  std::set<std::vector<double>> distinct;
  bool all_in_range = true;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const tiling_plan plan = make_plan(layout, 3, seed);
    distinct.insert(plan.offsets);
    all_in_range = all_in_range && offsets_in_unit_interval(plan);
  }
  CHECK(distinct.size() == 50);
  CHECK(all_in_range);
  CHECK(make_plan(layout, 3, 0).offsets != make_plan(layout, 3, ~std::uint64_t{0}).offsets);

  // The offsets within one plan are not all the same value either.
  const tiling_plan plan = make_plan(layout, 3, 5);
  CHECK(std::set<double>(plan.offsets.begin(), plan.offsets.end()).size() == plan.offsets.size());
}

TEST_CASE("encode_strip and encode_joint: one index per tiling inside its own block", "[tiling]") {
  std::vector<std::size_t> emitted;
  const auto collect = [&](std::size_t j) { emitted.push_back(j); };

  SECTION("strip, hand-computed") {
    const std::vector<double> offsets{0.0, 0.5, 0.25, 0.75};
    const std::vector<double> unit{0.5, 1.0};
    nexting::detail::encode_strip({1, 0}, std::size_t{4}, std::size_t{2}, 10, offsets.data(), unit.data(),
                                  collect);
    // input 1 (u = 1): tiles 3, 3; input 0 (u = 0.5): ⌊1.5 + 0.25⌋ = 1, ⌊1.5 + 0.75⌋ = 2; blocks of 4
    // from 10.
    CHECK(emitted == index_list{13, 17, 19, 24});
  }

  SECTION("joint, hand-computed: tile (a, b) is a·R + b") {
    const std::vector<double> offsets{0.0, 0.5, 0.9, 0.2};
    const std::vector<double> unit{0.5, 0.25};
    nexting::detail::encode_joint({0, 1}, std::integral_constant<std::size_t, 3>{},
                                  std::integral_constant<std::size_t, 2>{}, 5, offsets.data(), unit.data(),
                                  collect);
    // tiling 0: a = ⌊1 + 0⌋ = 1, b = ⌊0.5 + 0.5⌋ = 1 → 5 + 4; tiling 1: a = ⌊1 + 0.9⌋ = 1, b = ⌊0.5 + 0.2⌋ =
    // 0 → 14 + 3.
    CHECK(emitted == index_list{9, 17});
  }

  SECTION("random units and offsets") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const std::size_t r = 7, t = 5, base = 100;
    const index_list inputs{2, 0, 1};
    bool strip_in_blocks = true, joint_in_blocks = true;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> offsets(inputs.size() * t * 2), unit(3);
      for (double& o : offsets) o = uniform(rng) * almost_one;
      for (double& u : unit) u = uniform(rng);
      unit[trial % 3] = trial % 2 ? 1.0 : 0.0;

      emitted.clear();
      nexting::detail::encode_strip(inputs, r, t, base, offsets.data(), unit.data(), collect);
      strip_in_blocks = strip_in_blocks && emitted.size() == inputs.size() * t;
      for (std::size_t k = 0; k < emitted.size(); ++k)
        strip_in_blocks = strip_in_blocks && emitted[k] >= base + k * r && emitted[k] < base + (k + 1) * r;

      emitted.clear();
      const index_list pairs{2, 0, 0, 1};
      nexting::detail::encode_joint(pairs, r, t, base, offsets.data(), unit.data(), collect);
      joint_in_blocks = joint_in_blocks && emitted.size() == 2 * t;
      for (std::size_t k = 0; k < emitted.size(); ++k) {
        const std::size_t pair = k / t;
        const std::size_t a = tile_of(unit[pairs[2 * pair]], r, offsets[2 * k]);
        const std::size_t b = tile_of(unit[pairs[2 * pair + 1]], r, offsets[2 * k + 1]);
        joint_in_blocks = joint_in_blocks && emitted[k] == base + k * r * r + a * r + b;
      }
    }
    CHECK(strip_in_blocks);
    CHECK(joint_in_blocks);
  }
}

TEST_CASE("mix64: splitmix64's finaliser", "[tiling]") {
  // splitmix64 seeded with 0 first returns 0xe220a8397b1dcdaf; mix64(x) is that step from state x.
  CHECK(nexting::detail::mix64(0) == 0xe220a8397b1dcdafULL);
  CHECK(nexting::detail::mix64(0) != nexting::detail::mix64(1));
  // Avalanche: flipping the lowest input bit flips about half of the output bits.
  double flipped = 0.0;
  for (std::uint64_t x = 0; x < 1000; ++x) {
    std::uint64_t diff = nexting::detail::mix64(x) ^ nexting::detail::mix64(x ^ 1);
    for (; diff != 0; diff &= diff - 1) flipped += 1.0;
  }
  CHECK(flipped / 1000.0 == Approx(32.0).margin(2.0));
}
