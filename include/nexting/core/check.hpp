#pragma once
// Argument checks that throw std::invalid_argument with a message naming what was wrong.
// Every public entry point validates all of its input before it changes any state, so a
// rejected call leaves the object exactly as it was.

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace nexting {

/// Thrown for every rejected input: wrong sizes, out-of-range indices or parameters, non-finite values.
/// It derives from std::invalid_argument so generic handlers (and pybind11's ValueError mapping) catch it.
class invalid_input : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

namespace detail {

/// Writes one part of a message; a number in the shortest form that reads back exactly (0.95, not
/// 0.94999999999999996), so two different values never print the same.
template <class Part>
void put(std::ostringstream& out, const Part& part) {
  if constexpr (std::is_floating_point_v<Part>) {
    char text[64];
    const auto result = std::to_chars(text, text + sizeof text, static_cast<double>(part));
    out.write(text, result.ptr - text);
  } else {
    out << part;
  }
}

template <class... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  std::ostringstream message;
  (put(message, parts), ...);
  throw invalid_input(message.str());
}

template <class... Parts>
void require(bool condition, const Parts&... parts) {
  if (!condition) fail(parts...);
}

/// A probability-like parameter (γ, λ) must be finite and lie in [0, 1].
inline void require_unit_interval(double value, const char* what) {
  require(std::isfinite(value) && value >= 0.0 && value <= 1.0, what, " must be a finite number in [0, 1], got ",
          value);
}

}  // namespace detail
}  // namespace nexting
