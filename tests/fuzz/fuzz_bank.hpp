#pragma once
// The small learner bank the checkpoint fuzzer restores into, shared with the seed generator.
#include <cstdint>

#include "nexting/io/checkpoint.hpp"
#include "nexting/learn/learner_bank.hpp"

namespace nexting::fuzz {

inline learner_bank<float> make_bank() {
  return learner_bank<float>(24, {trace_group::constant(0.9, 0.9), trace_group::state_dependent(0.5)}, {0, 1, 0},
                             td_lambda{0.05});
}

inline io::checkpoint_header bank_header() { return {io::checkpoint_format_version, 4, 3, 24, 7}; }

/// A few steps over every feature.
inline void exercise(learner_bank<float>& bank) {
  sparse_features phi(24), phi_next(24);
  learner_bank<float>::vector r(3), gammas(2);
  r << 1.0f, 0.5f, 0.0f;
  for (std::uint32_t t = 0; t < 12; ++t) {
    phi.clear();
    phi_next.clear();
    for (std::uint32_t j = 0; j < 4; ++j) {
      phi.push_back((2 * t + j) % 24);
      phi_next.push_back((2 * t + 2 + j) % 24);
    }
    gammas << 0.9f, t % 3 == 0 ? 0.0f : 0.7f;
    bank.step(phi, phi_next, r, gammas);
  }
}

}  // namespace nexting::fuzz
