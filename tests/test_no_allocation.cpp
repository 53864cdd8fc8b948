// The step loop allocates nothing: the tile coder, the horde, the learner bank and the simulator reuse
// their buffers. This file replaces the global operator new with one that counts, so each test can
// assert that a warmed-up loop made no allocation at all.

#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

// gcc says __SANITIZE_ADDRESS__ / __SANITIZE_THREAD__; clang says __has_feature(...).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NEXTING_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define NEXTING_UNDER_SANITIZER 1
#endif
#endif
#ifdef NEXTING_UNDER_SANITIZER
// The sanitizers replace operator new themselves; a second replacement would mismatch their free().
TEST_CASE("the allocation tests do not run under a sanitizer", "[allocation]") {
  WARN("built with a sanitizer: the counting operator new is left out");
}
#else

#include "nexting/critterbot/adapter.hpp"
#include "nexting/features/tile_coder.hpp"
#include "nexting/critterbot/pen_simulator.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "smooth_stream.hpp"

namespace {
thread_local long allocations = 0;
thread_local std::size_t allocated_bytes = 0;
}

// GCC cannot see that both replacements below use malloc/free and warns of a mismatch.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  ++allocations;
  allocated_bytes += size;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace nexting;
namespace cb = nexting::critterbot;

TEST_CASE("the allocation counter counts", "[allocation]") {
  const long before = allocations;
  std::vector<int> v(10);
  CHECK(allocations == before + 1);
}

TEMPLATE_TEST_CASE("a learner bank step allocates nothing", "[learner_bank][allocation]", float, double) {
  testing::smooth_stream stream(3);
  learner_bank<TestType> bank(stream.dimension(),
                              {trace_group::constant(0.0, 0.9), trace_group::constant(0.99, 0.9),
                               trace_group::state_dependent(0.9)},
                              {0, 1, 2, 1, 0, 2}, td_lambda{0.01});
  using vector = typename learner_bank<TestType>::vector;
  const vector r = vector::Constant(6, 0.5);
  vector gammas(3);
  gammas << 0.0, 0.99, 0.5;
  sparse_features phi(stream.dimension());
  for (int warm = 0; warm < 200; ++warm) {  // the trace supports reach their full capacity
    phi = stream.features();
    stream.advance();
    bank.step(phi, stream.features(), r, gammas);
  }
  std::vector<sparse_features> stream_copy;
  for (int t = 0; t < 500; ++t) {
    stream_copy.push_back(stream.features());
    stream.advance();
  }
  const long before = allocations;
  for (std::size_t t = 0; t + 1 < stream_copy.size(); ++t) {
    gammas[2] = t % 7 == 0 ? 0.0 : 0.5;  // γ = 0 now and then: the trace restarts
    bank.step(stream_copy[t], stream_copy[t + 1], r, gammas);
  }
  CHECK(allocations == before);
}

TEST_CASE("the paper's pipeline step allocates nothing", "[adapter][pipeline][allocation]") {
  cb::pen_simulator sim(2);
  cb::nexting_pipeline<float> pipeline = cb::make_paper_pipeline<float>(2);
  pipeline.start(sim.sensors());
  const auto step = [&] { pipeline.step(sim.step()); };
  for (int warm = 0; warm < 300; ++warm) step();
  const long before = allocations;
  for (int t = 0; t < 300; ++t) step();
  CHECK(allocations == before);
}
TEST_CASE("an oversized tile layout fails before it allocates its random offsets", "[tiling][allocation]") {
  // 2000 inputs x 65536 tilings: 131M offsets (1 GB) were drawn before the size check (issue 11, defect 17).
  const std::size_t before = allocated_bytes;
  CHECK_THROWS_AS(tile_coder({input_range{0.0, 1.0}},
                                     {tiling_spec::strip(65536, 65536, std::vector<std::size_t>(2000, 0))}),
                  invalid_input);
  CHECK(allocated_bytes - before < (std::size_t{1} << 20));
}

#endif
