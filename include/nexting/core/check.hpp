#pragma once
// Argument checks that throw std::invalid_argument with a message naming what was wrong.
// Every public entry point validates all of its input before it changes any state, so a
// rejected call leaves the object exactly as it was.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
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
/// 0.94999999999999996), so two different values never print the same. int8_t and uint8_t are numbers
/// here, not characters (an index 200 must not print as a byte of text).
template <class Part>
void put(std::ostringstream& out, const Part& part) {
  if constexpr (std::is_floating_point_v<Part>) {
    char text[64];
    // a long double keeps its own type: as a double, 1e400 would print as inf
    using shortest = std::conditional_t<std::is_same_v<Part, long double>, long double, double>;
    const auto result = std::to_chars(text, text + sizeof text, static_cast<shortest>(part));
    out.write(text, result.ptr - text);
  } else if constexpr (std::is_same_v<Part, signed char> || std::is_same_v<Part, unsigned char>) {
    out << static_cast<int>(part);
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

/// The bytes of an array of `sizes` elements of `element_size` bytes each, or invalid_input naming `what`
/// when that exceeds what one allocation can address (PTRDIFF_MAX): checked before any allocation, so
/// an absurd size is a clear error, not a wrapped product, a division by zero or a length_error.
inline std::size_t checked_bytes(const char* what, std::size_t element_size, std::initializer_list<std::size_t> sizes) {
  constexpr auto limit = static_cast<std::size_t>(PTRDIFF_MAX);
  std::size_t bytes = element_size;
  bool fits = true;
  for (std::size_t size : sizes) {
    if (size != 0 && bytes > limit / size) fits = false;
    bytes = fits ? bytes * size : 0;
  }
  if (!fits) {
    std::ostringstream shape;
    for (std::size_t size : sizes) shape << (shape.tellp() > 0 ? " x " : "") << size;
    fail(what, ": ", shape.str(), " values of ", element_size, " bytes are more than one array can hold (",
         limit, " bytes)");
  }
  return bytes;
}

}  // namespace detail

/// The same checks for applications built on the library (detail:: stays internal): unless condition
/// holds, throws invalid_input whose message is the parts, numbers in their shortest exact form.
template <class... Parts>
void require(bool condition, const Parts&... parts) {
  detail::require(condition, parts...);
}
template <class... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  detail::fail(parts...);
}

}  // namespace nexting
