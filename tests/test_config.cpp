#include "nexting/config.hpp"

#include <catch2/catch.hpp>
#include <string>

TEST_CASE("the version string matches the version macros", "[config]") {
  const std::string expected = std::to_string(NEXTING_VERSION_MAJOR) + "." + std::to_string(NEXTING_VERSION_MINOR) +
                               "." + std::to_string(NEXTING_VERSION_PATCH);
  CHECK(expected == NEXTING_VERSION_STRING);
}
