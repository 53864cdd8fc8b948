#include "nexting/features/tile_coder.hpp"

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
using nexting::joint;
using nexting::runtime_tile_coder;
using nexting::sparse_features;
using nexting::strip;
using nexting::tile_coder_options;
using nexting::tiling_spec;

namespace {

using counts = std::vector<std::uint64_t>;

// A mixed layout on five inputs: 20 + 6 + 2 + 4 + 8 = 40 active tiles;
// 160 + 96 + 2 + 144 + 128 = 530 exact tiles.
using mixed_coder = nexting::tile_coder<strip<8, 4>, joint<4, 3>, strip<1, 2>, joint<6, 2>, strip<16, 8>>;
constexpr std::size_t mixed_active = 40, mixed_tiles = 530;

const std::vector<input_range> mixed_ranges{
    {0.0, 1.0}, {-5.0, 5.0}, {0.0, 255.0}, {-1.0, 0.0}, {100.0, 1000.0}};

const strip<8, 4> spec0{{0, 1, 2, 3, 4}};
const joint<4, 3> spec1{{{0, 1}, {2, 3}}};
const strip<1, 2> spec2{{4}};
const joint<6, 2> spec3{{{4, 0}, {1, 3}}};
const strip<16, 8> spec4{{2}};

std::vector<tiling_spec> mixed_layout() {
  return {spec0.spec(), spec1.spec(), spec2.spec(), spec3.spec(), spec4.spec()};
}

mixed_coder make_compile_time(const tile_coder_options& options) {
  return mixed_coder(mixed_ranges, options, spec0, spec1, spec2, spec3, spec4);
}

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

// The two coder kinds, built the same way, for the properties both must have.
struct compile_time_kind {
  using coder = mixed_coder;
  static coder make(const tile_coder_options& options) { return make_compile_time(options); }
};
struct runtime_kind {
  using coder = runtime_tile_coder;
  static coder make(const tile_coder_options& options) {
    return coder(mixed_ranges, mixed_layout(), options);
  }
};

}  // namespace

TEST_CASE("tile_coder: layout() is the specs it was built from", "[tile_coder]") {
  const mixed_coder coder = make_compile_time(make_options(0));
  CHECK(coder.layout() == mixed_layout());
  CHECK(coder.layout()[1] == tiling_spec::joint(4, 3, {{0, 1}, {2, 3}}));
  CHECK(coder.layout()[2] == tiling_spec::strip(1, 2, {4}));
  CHECK(coder.dimension() == mixed_tiles + 1);
  CHECK(coder.active_count() == mixed_active + 1);
  CHECK(coder.input_count() == 5);

  using single = nexting::tile_coder<joint<3, 2>>;
  const single one({{0.0, 1.0}, {0.0, 1.0}}, make_options(0, false), joint<3, 2>{{{1, 0}}});
  CHECK(one.layout() == std::vector<tiling_spec>{tiling_spec::joint(3, 2, {{1, 0}})});
  CHECK(one.dimension() == 18);
}

TEST_CASE("tile_coder: the same φ as a runtime_tile_coder built from its layout()", "[tile_coder]") {
  struct mode {
    const char* name;
    bool bias;
    std::size_t hash_memory;
  };
  for (const mode& m : {mode{"exact", true, 0}, mode{"exact, no bias", false, 0},
                        mode{"hashed into the active-tile count", true, mixed_active},
                        mode{"hashed, small", true, 97}, mode{"hashed, no bias", false, 4096}}) {
    INFO(m.name);
    const tile_coder_options options = make_options(2024, m.bias, m.hash_memory);
    mixed_coder fixed = make_compile_time(options);
    runtime_tile_coder runtime(mixed_ranges, fixed.layout(), options);
    REQUIRE(runtime.dimension() == fixed.dimension());
    REQUIRE(runtime.active_count() == fixed.active_count());

    std::mt19937_64 rng(77);
    sparse_features a, b;
    int equal_sets = 0, equal_orders = 0;
    const int trials = 1200;
    for (int k = 0; k < trials; ++k) {
      const Eigen::VectorXd x = random_input(rng);
      fixed.encode(x, a);
      runtime.encode(x, b);
      equal_sets += a == b ? 1 : 0;
      equal_orders += a.active() == b.active() ? 1 : 0;
    }
    CHECK(equal_sets == trials);
    CHECK(equal_orders == trials);
    CHECK(a.active_count() == mixed_active + (m.bias ? 1 : 0));
    // Both clamped the same inputs, and some were clamped.
    CHECK(fixed.clamp_counts() == runtime.clamp_counts());
    CHECK(fixed.clamp_counts()[0] > 0);
  }
}

TEST_CASE("tile_coder: the seed decides the features", "[tile_coder]") {
  std::mt19937_64 rng(1);
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{300}}) {
    INFO("hash_memory " << hash_memory);
    mixed_coder a = make_compile_time(make_options(1, true, hash_memory));
    mixed_coder b = make_compile_time(make_options(2, true, hash_memory));
    runtime_tile_coder runtime_b(mixed_ranges, mixed_layout(), make_options(2, true, hash_memory));
    int differ = 0, runtime_differ = 0;
    for (int k = 0; k < 50; ++k) {
      const Eigen::VectorXd x = random_input(rng);
      differ += a.encode(x) != b.encode(x) ? 1 : 0;
      runtime_differ += a.encode(x) != runtime_b.encode(x) ? 1 : 0;
    }
    CHECK(differ > 40);
    CHECK(runtime_differ == differ);
  }
}

TEMPLATE_TEST_CASE("tile coders: deterministic for a seed", "[tile_coder]", compile_time_kind, runtime_kind) {
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{64}}) {
    INFO("hash_memory " << hash_memory);
    auto first = TestType::make(make_options(5, true, hash_memory));
    auto second = TestType::make(make_options(5, true, hash_memory));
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

TEMPLATE_TEST_CASE("tile coders: encode(x) equals encode(x, out)", "[tile_coder]", compile_time_kind,
                   runtime_kind) {
  auto coder = TestType::make(make_options(8));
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

TEMPLATE_TEST_CASE("tile coders: a reused output is not reallocated", "[tile_coder]", compile_time_kind,
                   runtime_kind) {
  for (std::size_t hash_memory : {std::size_t{0}, std::size_t{mixed_active}}) {
    INFO("hash_memory " << hash_memory);
    auto coder = TestType::make(make_options(8, true, hash_memory));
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

TEMPLATE_TEST_CASE("tile coders: clamps are counted and rejected observations change nothing", "[tile_coder]",
                   compile_time_kind, runtime_kind) {
  auto coder = TestType::make(make_options(9));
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

TEST_CASE("tile_coder::from_layout takes a runtime layout that matches its type, and refuses one that does not",
          "[tile_coder][errors]") {
  using coder = nexting::tile_coder<strip<4, 2>, joint<3, 2>>;
  const std::vector<nexting::tiling_spec> layout = {nexting::tiling_spec::strip(4, 2, {0, 2}),
                                                    nexting::tiling_spec::joint(3, 2, {{0, 1}, {1, 2}})};
  const std::vector<nexting::input_range> ranges(3, {0.0, 1.0});
  coder fixed = coder::from_layout(ranges, layout, {5, true, 0});
  nexting::runtime_tile_coder runtime(ranges, layout, {5, true, 0});
  CHECK(fixed.layout() == runtime.layout());
  const Eigen::Vector3d x(0.2, 0.9, 0.4);
  CHECK(fixed.encode(x) == runtime.encode(x));
  CHECK_THROWS_WITH(coder::from_layout(ranges, {layout[0]}), Catch::Contains("has 1 specifications, the type 2"));
  CHECK_THROWS_WITH(coder::from_layout(ranges, {layout[1], layout[0]}), Catch::Contains("spec 0 of the layout is not the type's strip<4, 2>"));
  CHECK_THROWS_WITH(coder::from_layout(ranges, {nexting::tiling_spec::strip(4, 3, {0}), layout[1]}),
                    Catch::Contains("strip<4, 2>"));
}
