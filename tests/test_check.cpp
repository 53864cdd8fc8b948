#include "nexting/core/check.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

using nexting::invalid_input;
using nexting::detail::fail;
using nexting::detail::require;
using nexting::detail::require_unit_interval;

TEST_CASE("invalid_input is a std::invalid_argument", "[check]") {
  STATIC_REQUIRE(std::is_base_of_v<std::invalid_argument, invalid_input>);
  STATIC_REQUIRE(std::is_base_of_v<std::logic_error, invalid_input>);

  // A generic handler for std::invalid_argument catches what the checks throw, message intact.
  std::string caught;
  try {
    fail("gamma", " is ", 2);
  } catch (const std::invalid_argument& e) {
    caught = e.what();
  }
  CHECK(caught == "gamma is 2");
  CHECK_THROWS_AS(require(false, "x"), invalid_input);
}

TEST_CASE("require throws only when the condition is false, with the parts concatenated", "[check]") {
  CHECK_NOTHROW(require(true, "never shown"));
  CHECK_THROWS_WITH(require(false, "spec ", 3, " has ", 0, " tilings"), "spec 3 has 0 tilings");
  // Numbers in the shortest form that reads back exactly: distinct values never print the same.
  CHECK_THROWS_WITH(fail("got ", 0.1), "got 0.1");
  CHECK_THROWS_WITH(fail("got ", 1e-12), "got 1e-12");
  CHECK_THROWS_WITH(fail("got ", 0.95f), "got 0.949999988079071");
  CHECK_THROWS_WITH(fail("got ", 0.1 + 0.2), "got 0.30000000000000004");
}

TEST_CASE("require_unit_interval accepts exactly the finite values from 0 to 1", "[check]") {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  SECTION("accepted") {
    for (double v :
         {0.0, -0.0, 1.0, 0.5, std::numeric_limits<double>::denorm_min(), std::nextafter(1.0, 0.0)}) {
      INFO("value " << v);
      CHECK_NOTHROW(require_unit_interval(v, "gamma"));
    }
  }

  SECTION("rejected, naming the parameter") {
    for (double v : {nan, inf, -inf, -1e-12, 1.0 + 1e-12, -std::numeric_limits<double>::denorm_min(),
                     std::nextafter(1.0, 2.0), -1.0, 2.0}) {
      INFO("value " << v);
      CHECK_THROWS_AS(require_unit_interval(v, "lambda"), invalid_input);
      CHECK_THROWS_WITH(require_unit_interval(v, "lambda"),
                        Catch::StartsWith("lambda") && Catch::Contains("must be a finite number in [0, 1]"));
    }
  }

  SECTION("the message shows the rejected value") {
    CHECK_THROWS_WITH(require_unit_interval(-1e-12, "gamma"), Catch::EndsWith("got -1e-12"));
    CHECK_THROWS_WITH(require_unit_interval(1.0 + 1e-12, "gamma"), Catch::EndsWith("got 1.000000000001"));
    CHECK_THROWS_WITH(require_unit_interval(inf, "gamma"), Catch::Contains("got inf"));
    CHECK_THROWS_WITH(require_unit_interval(-inf, "gamma"), Catch::Contains("got -inf"));
    CHECK_THROWS_WITH(require_unit_interval(nan, "gamma"), Catch::Contains("nan"));
  }
}

TEST_CASE("messages print int8_t and uint8_t as numbers, not characters", "[check]") {
  CHECK_THROWS_WITH(fail("index ", std::uint8_t{200}, " and ", std::int8_t{-3}), "index 200 and -3");
  CHECK_THROWS_WITH(fail("a char stays a char: ", 'x'), "a char stays a char: x");
}

TEST_CASE("checked_bytes refuses a size product that does not fit, naming it", "[check]") {
  using nexting::detail::checked_bytes;
  CHECK(checked_bytes("w", 8, {3, 5}) == 120);
  CHECK(checked_bytes("w", 8, {0, std::size_t{1} << 62}) == 0);  // empty: nothing to overflow
  // 8 x 2^61 wraps to 0 in size_t arithmetic: it must be an error, not an empty array.
  CHECK_THROWS_WITH(checked_bytes("the weights", 8, {1, std::size_t{1} << 61}),
                    "the weights: 1 x 2305843009213693952 values of 8 bytes are more than one array can hold "
                    "(9223372036854775807 bytes)");
  CHECK_THROWS_AS(checked_bytes("w", 1, {std::size_t{1} << 32, std::size_t{1} << 32}), invalid_input);
  CHECK_THROWS_AS(checked_bytes("w", 8, {std::size_t{1} << 60}), invalid_input);
}
