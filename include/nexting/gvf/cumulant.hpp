#pragma once
// Cumulants: the signal r_{t+1} a GVF predicts the discounted sum of (the paper's target signal).
// Any callable `double(const observation&)` is a cumulant; the two kinds the paper uses are named
// here. A cumulant may also provide `validate(sensor_count, feature_dimension)`, which the horde calls
// when the question is added, so that a bad index is reported then and not in the step loop.

#include <cstddef>
#include <type_traits>
#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/gvf/observation.hpp"

namespace nexting {

/// r_{t+1} = the reading of one sensor at t+1.
struct sensor_cumulant {
  std::size_t sensor = 0;

  double operator()(const observation& next) const { return next.sensor(sensor); }
  void validate(std::size_t sensor_count, std::size_t /*feature_dimension*/) const {
    detail::require(sensor < sensor_count, "sensor_cumulant: sensor ", sensor, " is out of range for ", sensor_count,
                    " sensors");
  }
};

/// r_{t+1} = sensor i at t+1 as the tile coder scaled it to [0, 1] (the paper predicts these).
struct scaled_sensor_cumulant {
  std::size_t sensor = 0;

  double operator()(const observation& next) const { return next.scaled(sensor); }
  void validate(std::size_t sensor_count, std::size_t /*feature_dimension*/) const {
    detail::require(sensor < sensor_count, "scaled_sensor_cumulant: sensor ", sensor, " is out of range for ",
                    sensor_count, " sensors");
  }
};

/// r_{t+1} = φ_{t+1}(j), one component of the next feature vector.
struct feature_cumulant {
  std::size_t feature = 0;

  double operator()(const observation& next) const { return next.feature(feature); }
  void validate(std::size_t /*sensor_count*/, std::size_t feature_dimension) const {
    detail::require(feature < feature_dimension, "feature_cumulant: feature ", feature, " is out of range for ",
                    feature_dimension, " features");
  }
};

/// Any callable of the next observation, e.g. the paper's power Σ_i MotorVoltage_i × MotorCurrent_i.
template <class Function>
struct function_cumulant {
  Function function;

  double operator()(const observation& next) const { return static_cast<double>(function(next)); }
};

template <class Function>
function_cumulant<std::decay_t<Function>> make_cumulant(Function&& function) {
  return {std::forward<Function>(function)};
}

/// True when C can be called on an observation and returns something convertible to double.
template <class C>
inline constexpr bool is_cumulant_v = std::is_invocable_r_v<double, const C&, const observation&>;

namespace detail {
template <class T, class = void>
struct has_validate : std::false_type {};
template <class T>
struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate(std::size_t{}, std::size_t{}))>>
    : std::true_type {};

/// Calls t.validate(sensor_count, feature_dimension) when T has it; costs nothing otherwise.
template <class T>
void validate_if_possible(const T& t, std::size_t sensor_count, std::size_t feature_dimension) {
  if constexpr (has_validate<T>::value) t.validate(sensor_count, feature_dimension);
}
}  // namespace detail

}  // namespace nexting
