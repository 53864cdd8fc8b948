#include "nexting/features/sparse_features.hpp"

#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

using nexting::feature_index;
using nexting::invalid_input;
using nexting::sparse_features;

namespace {

using index_list = std::vector<feature_index>;

// Everything observable about φ: dimension, active indices in order, and the bitmap agreeing with them.
void check_state(const sparse_features& phi, std::size_t dimension, const index_list& active) {
  CHECK(phi.dimension() == dimension);
  CHECK(phi.active() == active);
  CHECK(phi.active_count() == active.size());
  std::size_t members = 0;
  for (std::size_t j = 0; j < dimension; ++j) members += phi.contains(j) ? 1 : 0;
  CHECK(members == active.size());
  for (feature_index j : active) CHECK(phi.contains(j));
}

}  // namespace

TEST_CASE("sparse_features: a default-constructed vector has dimension 0 and accepts no index",
          "[sparse_features]") {
  sparse_features phi;
  CHECK(phi.dimension() == 0);
  CHECK(phi.active_count() == 0);
  CHECK_FALSE(phi.contains(0));
  CHECK_THROWS_WITH(phi.push_back(0), Catch::Contains("feature index 0 is out of range for dimension 0"));
  CHECK(phi.active_count() == 0);
  CHECK(phi == sparse_features{});
}

TEST_CASE("sparse_features: construction validates the dimension and every index", "[sparse_features]") {
  SECTION("dimension 0 and dimensions above max_dimension are rejected") {
    CHECK_THROWS_AS(sparse_features(0), invalid_input);
    CHECK_THROWS_WITH(sparse_features(0), Catch::Contains("dimension must be in [1, 2147483648], got 0"));
    CHECK_THROWS_WITH(sparse_features(sparse_features::max_dimension + 1), Catch::Contains("got 2147483649"));
    CHECK_THROWS_WITH(sparse_features(0, {}), Catch::Contains("got 0"));
  }

  SECTION("indices must fit the 32-bit feature_index") {
    STATIC_REQUIRE(sparse_features::max_dimension - 1 <= std::numeric_limits<feature_index>::max());
  }

  SECTION("an index >= n is rejected, naming the index and its position") {
    CHECK_THROWS_AS(sparse_features(5, {1, 3, 7}), invalid_input);
    CHECK_THROWS_WITH(sparse_features(5, {1, 3, 7}), Catch::Contains("feature index 7 at position 2") &&
                                                         Catch::Contains("out of range for dimension 5"));
    CHECK_THROWS_WITH(sparse_features(5, {5}), Catch::Contains("feature index 5 at position 0"));
  }

  SECTION("a duplicate index is rejected, naming it and the position of the repeat") {
    CHECK_THROWS_AS(sparse_features(5, {1, 3, 1}), invalid_input);
    CHECK_THROWS_WITH(sparse_features(5, {1, 3, 1}),
                      Catch::Contains("feature index 1 at position 2 appears more than once"));
    CHECK_THROWS_WITH(sparse_features(5, {4, 4}), Catch::Contains("feature index 4 at position 1"));
  }

  SECTION("valid construction keeps the given order") {
    const sparse_features phi(6, {5, 0, 3});
    check_state(phi, 6, {5, 0, 3});
    CHECK_FALSE(phi.contains(1));
    CHECK_FALSE(phi.contains(6));  // out of range reads as 0, not as an error
    CHECK_FALSE(phi.contains(std::numeric_limits<std::size_t>::max()));
    CHECK(index_list(phi.begin(), phi.end()) == index_list{5, 0, 3});

    const std::vector<int> from{2, 1};
    check_state(sparse_features(3, from.begin(), from.end()), 3, {2, 1});
    check_state(sparse_features(4), 4, {});
  }
}

TEST_CASE("sparse_features: push_back, contains and active_count", "[sparse_features]") {
  sparse_features phi(5);
  phi.push_back(4);
  phi.push_back(0);
  phi.push_back(2);
  check_state(phi, 5, {4, 0, 2});
  CHECK_FALSE(phi.contains(1));
  CHECK_FALSE(phi.contains(3));

  SECTION("an index >= n is rejected and leaves φ unchanged") {
    CHECK_THROWS_WITH(phi.push_back(5), Catch::Contains("feature index 5 is out of range for dimension 5"));
    CHECK_THROWS_AS(phi.push_back(1000), invalid_input);
    check_state(phi, 5, {4, 0, 2});
  }

  SECTION("an active index is rejected and leaves φ unchanged") {
    CHECK_THROWS_WITH(phi.push_back(0), Catch::Contains("feature index 0 appears more than once"));
    check_state(phi, 5, {4, 0, 2});
    phi.push_back(3);  // still usable
    check_state(phi, 5, {4, 0, 2, 3});
  }
}

TEST_CASE("sparse_features: assign replaces the active set", "[sparse_features]") {
  sparse_features phi(8, {0, 1, 2});
  const index_list next{7, 3};
  phi.assign(next.begin(), next.end());
  check_state(phi, 8, {7, 3});
  CHECK_FALSE(phi.contains(0));

  const index_list none;
  phi.assign(none.begin(), none.end());
  check_state(phi, 8, {});
}

TEST_CASE("sparse_features: a rejected assign leaves φ unchanged", "[sparse_features]") {
  sparse_features phi(8, {6, 1, 4});
  const auto capacity = phi.active().capacity();

  SECTION("an out-of-range index late in the list") {
    const index_list bad{0, 2, 3, 8};
    CHECK_THROWS_WITH(phi.assign(bad.begin(), bad.end()), Catch::Contains("feature index 8 at position 3"));
  }
  SECTION("a duplicate late in the list, after other new indices were taken") {
    const index_list bad{0, 2, 3, 2};
    CHECK_THROWS_WITH(phi.assign(bad.begin(), bad.end()),
                      Catch::Contains("feature index 2 at position 3 appears more than once"));
  }
  SECTION("a duplicate of an index that was active before") {
    const index_list bad{4, 5, 4};
    CHECK_THROWS_WITH(phi.assign(bad.begin(), bad.end()), Catch::Contains("feature index 4 at position 2"));
  }

  check_state(phi, 8, {6, 1, 4});
  CHECK_FALSE(phi.contains(0));
  CHECK_FALSE(phi.contains(2));
  CHECK_FALSE(phi.contains(3));
  CHECK(phi.active().capacity() == capacity);
  // The bitmap is consistent with the restored list: new indices go in, old ones are still duplicates.
  phi.push_back(2);
  CHECK_THROWS_AS(phi.push_back(6), invalid_input);
  check_state(phi, 8, {6, 1, 4, 2});
}

TEMPLATE_TEST_CASE("sparse_features: assign takes any integer index type", "[sparse_features]", int,
                   long long, unsigned, std::uint16_t, std::size_t) {
  sparse_features phi(10, {9});
  const std::vector<TestType> indices{static_cast<TestType>(3), static_cast<TestType>(0),
                                      static_cast<TestType>(8)};
  phi.assign(indices.begin(), indices.end());
  check_state(phi, 10, {3, 0, 8});

  const std::vector<TestType> too_large{static_cast<TestType>(1), static_cast<TestType>(10)};
  CHECK_THROWS_WITH(phi.assign(too_large.begin(), too_large.end()),
                    Catch::Contains("feature index 10 at position 1"));
  check_state(phi, 10, {3, 0, 8});

  if constexpr (std::is_signed_v<TestType>) {
    // A negative index must not wrap around to a valid one.
    const std::vector<TestType> negative{static_cast<TestType>(1), static_cast<TestType>(-1)};
    CHECK_THROWS_WITH(phi.assign(negative.begin(), negative.end()),
                      Catch::Contains("feature index -1 at position 1 is out of range"));
    check_state(phi, 10, {3, 0, 8});
  }
}

TEST_CASE("sparse_features: clear keeps the dimension and the buffer", "[sparse_features]") {
  sparse_features phi(6, {5, 2, 0});
  const auto* data = phi.active().data();
  const auto capacity = phi.active().capacity();
  phi.clear();
  check_state(phi, 6, {});
  CHECK(phi.active().capacity() == capacity);
  CHECK(phi.active().data() == data);
  phi.push_back(5);  // no longer a duplicate
  check_state(phi, 6, {5});
}

TEST_CASE("sparse_features: operator== compares the sets and ignores order", "[sparse_features]") {
  const sparse_features a(6, {1, 2, 3});
  CHECK(a == sparse_features(6, {3, 1, 2}));
  CHECK_FALSE(a != sparse_features(6, {2, 3, 1}));
  CHECK(a == a);

  CHECK(a != sparse_features(7, {1, 2, 3}));  // other dimension
  CHECK(a != sparse_features(6, {1, 2}));     // subset
  CHECK(sparse_features(6, {1, 2}) != a);     // superset
  CHECK(a != sparse_features(6, {1, 2, 4}));  // same size, other set
  CHECK(sparse_features(6, {1, 2, 4}) != a);
  CHECK(sparse_features(6) == sparse_features(6));
  CHECK(sparse_features(6) != sparse_features(5));
}

TEST_CASE("sparse_features: copy-assignment into the same dimension reuses the buffer", "[sparse_features]") {
  const std::size_t n = 1000;
  sparse_features a(n), b(n), target(n);
  for (std::size_t j = 0; j < 100; ++j) {
    a.push_back(3 * j + 1);
    b.push_back(n - 1 - 2 * j);
    target.push_back(5 * j);  // the target already holds as many indices as a and b
  }
  const auto* data = target.active().data();
  const auto capacity = target.active().capacity();

  for (int round = 0; round < 3; ++round) {
    target = a;
    CHECK(target == a);
    CHECK(target.active() == a.active());  // the order is copied too
    CHECK_FALSE(target.contains(0));       // the bitmap no longer holds the target's old indices
    CHECK(target.active().data() == data);
    CHECK(target.active().capacity() == capacity);

    target = b;
    CHECK(target == b);
    CHECK(target.active() == b.active());
    CHECK_FALSE(target.contains(1));  // held by a, not by b
    CHECK(target.active().data() == data);
    CHECK(target.active().capacity() == capacity);
  }

  // The copy is independent of its source.
  target.push_back(2);
  CHECK(target != b);
  CHECK_FALSE(b.contains(2));
}

TEST_CASE("sparse_features: reset sets the dimension and clears", "[sparse_features]") {
  sparse_features phi(5, {1, 4});

  SECTION("to another dimension") {
    phi.reset(10);
    check_state(phi, 10, {});
    phi.push_back(9);
    phi.push_back(4);
    check_state(phi, 10, {9, 4});

    phi.reset(3);
    check_state(phi, 3, {});
    CHECK_THROWS_AS(phi.push_back(4), invalid_input);
    CHECK(phi == sparse_features(3));
  }

  SECTION("to the same dimension keeps the buffer") {
    const auto* data = phi.active().data();
    phi.reset(5);
    check_state(phi, 5, {});
    CHECK(phi.active().data() == data);
    phi.push_back(4);
    check_state(phi, 5, {4});
  }

  SECTION("an invalid dimension is rejected and leaves φ unchanged") {
    CHECK_THROWS_WITH(phi.reset(0), Catch::Contains("got 0"));
    CHECK_THROWS_AS(phi.reset(sparse_features::max_dimension + 1), invalid_input);
    check_state(phi, 5, {1, 4});
  }
}
