#pragma once
// A Horde larger than the paper's, for the scale-out runs (docs/scale-out.md): the paper's kinds of
// questions (each sensor, scaled, and each feature component) at many more timescales. A million GVFs then
// mean something: every feature of the tile coder predicted at 164 horizons, from one step to a thousand.
#include <cmath>
#include <cstddef>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/adapter.hpp"

namespace nexting::critterbot {

/// γ of `timescales` horizons spread geometrically from 1 step (γ = 0) to 1000 steps (γ = 0.999).
inline std::vector<double> wide_gammas(std::size_t timescales) {
  detail::require(timescales > 0, "wide_gammas: timescales must be > 0");
  std::vector<double> gammas;
  for (std::size_t k = 0; k < timescales; ++k) {
    const double horizon = timescales == 1 ? 1.0 : std::pow(1000.0, static_cast<double>(k) / static_cast<double>(timescales - 1));
    gammas.push_back(1.0 - 1.0 / horizon);
  }
  return gammas;
}

/// The fewest timescales at which every sensor and feature of an n-feature coder give gvf_count GVFs.
inline std::size_t wide_timescales_for(std::size_t gvf_count, std::size_t feature_dimension = paper_feature_count) {
  const std::size_t per_timescale = sensor_count + feature_dimension;
  detail::require(gvf_count > 0, "wide_horde: the number of GVFs must be > 0");
  return (gvf_count + per_timescale - 1) / per_timescale;
}

/// Every sensor and every feature at each γ of wide_gammas(timescales), λ = 0.9: (53 + n) × timescales
/// GVFs in `timescales` trace groups, one timescale after another (at each γ: the sensors, then the
/// features). Each trace group is then one contiguous block, so that shards cut at group boundaries and
/// each rank keeps only the traces of its own blocks. Cut to the first gvf_count questions where given.
inline nexting_horde make_wide_horde(std::size_t timescales, std::size_t gvf_count = 0,
                                     std::size_t feature_dimension = paper_feature_count) {
  const std::vector<double> gammas = wide_gammas(timescales);
  nexting_horde questions(sensor_count, feature_dimension);
  const std::size_t limit = gvf_count > 0 ? gvf_count : (sensor_count + feature_dimension) * timescales;
  for (double gamma : gammas) {
    for (std::size_t s = 0; s < sensor_count && questions.size() < limit; ++s)
      questions.add(sensor_question{{s}, {gamma}, paper_lambda});
    for (std::size_t f = 0; f < feature_dimension && questions.size() < limit; ++f)
      questions.add(feature_question{{f}, {gamma}, paper_lambda});
  }
  return questions;
}

}  // namespace nexting::critterbot
