// Every learner's predictions and TD errors, to the bit, against hashes recorded from the code before the
// learner engine was restructured: a change of the engine that keeps the learning keeps these hashes. Each
// learner runs 5000 steps in float and double, with the change-following step and the full pass, off-policy
// (ρ = 0 cuts and ρ > 1) with constant and state-dependent γ (sometimes exactly 0).
//
// A change that is meant to change the rounding (a new order of sums) changes a hash: the reference tests
// (test_learners.cpp) then say whether the learning is still right, and the hashes are recorded again with
// NEXTING_PRINT_HASHES=1 ./nexting_tests "[identity]".

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "nexting/io/binary.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "nexting/learn/learners.hpp"
#include "off_policy_problem.hpp"
#include "smooth_stream.hpp"

using namespace nexting;

namespace {

template <class Learner>
Learner parameters() {
  constexpr double alpha = 0.1 / 17.0;
  Learner params;
  params.alpha = alpha;
  if constexpr (Learner::two_weight_vectors) params.beta = alpha / 10;
  if constexpr (std::is_same_v<Learner, emphatic_td_lambda>) params.alpha /= 200;  // M_t reaches about 500 here
  return params;
}

struct hashes {
  std::uint64_t predictions = io::fnv1a(nullptr, 0), td_errors = io::fnv1a(nullptr, 0);
};

template <class Scalar, class Learner>
hashes run(bool follow, std::size_t steps) {
  const std::vector<trace_group>& groups = std::is_same_v<Learner, tdc> ? testing::tdc_groups : testing::mixed_groups;
  testing::smooth_stream stream(11);
  std::mt19937_64 rng(111);
  std::discrete_distribution<int> act(std::begin(testing::behaviour), std::end(testing::behaviour));
  const std::size_t group_count = groups.size(), p = 6 * group_count;
  std::vector<std::size_t> group_of(p);
  for (std::size_t i = 0; i < p; ++i) group_of[i] = i % group_count;
  bank_options options;
  options.follow_changes = follow;
  learner_bank<Scalar, Learner> bank(stream.dimension(), groups, group_of, parameters<Learner>(), options);
  using vector = typename learner_bank<Scalar, Learner>::vector;
  vector r(p), gammas(group_count), rhos(group_count);
  sparse_features phi(stream.dimension());
  hashes out;
  for (std::size_t t = 0; t < steps; ++t) {
    if (t % 97 == 50) stream.advance();  // now and then a φ_t that is not the last φ_{t+1}
    phi = stream.features();
    const int action = act(rng);
    stream.advance();
    const auto& next = stream.sensors();
    for (std::size_t g = 0; g < group_count; ++g) {
      gammas[g] = static_cast<Scalar>(testing::next_gamma(groups[g], g, next));
      rhos[g] = static_cast<Scalar>(testing::rho(g, action));
    }
    for (std::size_t i = 0; i < p; ++i) {
      const std::size_t kind = i / group_count % 3;
      const double value = kind == 0 ? next[2] : kind == 1 ? (stream.features().contains(7) ? 1.0 : 0.0)
                                                           : 4.0 * next[0] * next[3];
      r[static_cast<Eigen::Index>(i)] = static_cast<Scalar>((1.0 + 0.25 * static_cast<double>(i / group_count / 3)) * value);
    }
    bank.step(phi, stream.features(), r, gammas, rhos);
    const auto bytes = [](const vector& x) { return reinterpret_cast<const char*>(x.data()); };
    out.predictions = io::fnv1a(bytes(bank.predictions()), p * sizeof(Scalar), out.predictions);
    out.td_errors = io::fnv1a(bytes(bank.td_errors()), p * sizeof(Scalar), out.td_errors);
  }
  return out;
}

// "<learner> <float|double> <following|full>" → the hashes of the 5000 steps' predictions and TD errors.
const std::map<std::string, hashes> recorded = {
    {"td float following", {0xaae2d1ce56d8b8f2u, 0x87b45370c5915eaeu}},
    {"td double following", {0x1944579384d32ed6u, 0x63937566e3745c49u}},
    {"td float full", {0x66c17c493608a3dfu, 0x7025dc3d3458c580u}},
    {"td double full", {0x2f561581d6adcda1u, 0x3240e4e1c64ef664u}},
    {"replacing_td float following", {0x8827dff43a2cbdd3u, 0xc6707df10cead670u}},
    {"replacing_td double following", {0x4ec91f8b5ff868dcu, 0xf8d129c3021e36bbu}},
    {"replacing_td float full", {0xe4338b796e49ca45u, 0xfd8deeb596ea3601u}},
    {"replacing_td double full", {0xd4b8b2071515dc4fu, 0x4b4f8bcc0fed18c1u}},
    {"true_online_td float following", {0x72ad728c157c1da2u, 0x8c509578bdb4b307u}},
    {"true_online_td double following", {0x6ef59cdaeebc9fc8u, 0x8c84ed74d3023664u}},
    {"true_online_td float full", {0xea2f3043dc6088f2u, 0xf2a2e4ea7db47920u}},
    {"true_online_td double full", {0x1b34ebac99e2d3d3u, 0x6ebf5377a0682fd2u}},
    {"gtd float following", {0xd6a4cb04dbd5b119u, 0x34bbeeb12b67aaaau}},
    {"gtd double following", {0x7dae9ac389e6f17du, 0x463cf779e340e87cu}},
    {"gtd float full", {0xd706d7be8142c671u, 0xae3a8c06d257ac81u}},
    {"gtd double full", {0x85bca29e0c9a3597u, 0xdedf9c4d3fca615fu}},
    {"tdc float following", {0xae84b8ce6ee17390u, 0x38d6666ba28ec743u}},
    {"tdc double following", {0xd46aaa0b4b870704u, 0x2c60bd23b6a6c40bu}},
    {"tdc float full", {0x8482ceff12347124u, 0x2e05c325d7ba072bu}},
    {"tdc double full", {0x214c7cadeb7212edu, 0x80c9c3075a2a6b83u}},
    {"etd float following", {0x88f1173b7dc23e83u, 0xbafe5a248027bd6eu}},
    {"etd double following", {0x9d846fed8e063e6bu, 0x4ea57be9494fded0u}},
    {"etd float full", {0xe84ecaf8bc64f7a8u, 0x738d0b53cb82fbc1u}},
    {"etd double full", {0xe9193ae20ea33818u, 0xb2ac6f0803845786u}},
};

std::string hex(std::uint64_t x) {
  std::ostringstream out;
  out << "0x" << std::hex << std::setw(16) << std::setfill('0') << x;
  return out.str();
}

}  // namespace

TEST_CASE("every learner's predictions and TD errors are those recorded, to the bit", "[learners][identity]") {
#if defined(__AVX__) || defined(__FMA__) || !(defined(__x86_64__) || defined(_M_X64))
  // Wider packets (-march=native) or another instruction set sum in another order: other hashes.
  WARN("the recorded hashes are those of the default x86-64 build (SSE2); this build is another");
  return;
#endif
  const bool print = std::getenv("NEXTING_PRINT_HASHES") != nullptr;
  for_each_learner([&](const auto& entry) {
    using learner = typename std::decay_t<decltype(entry)>::type;
    for (bool follow : {true, false}) {
      const auto check = [&](auto scalar, const char* precision) {
        using Scalar = decltype(scalar);
        const std::string key = std::string(entry.name) + " " + precision + " " + (follow ? "following" : "full");
        const hashes got = run<Scalar, learner>(follow, 5000);
        if (print) std::cout << "    {\"" << key << "\", {" << hex(got.predictions) << "u, " << hex(got.td_errors) << "u}},\n";
        if (print) return;
        const auto it = recorded.find(key);
        INFO(key << ": predictions " << hex(got.predictions) << ", TD errors " << hex(got.td_errors));
        REQUIRE(it != recorded.end());
        CHECK(got.predictions == it->second.predictions);
        CHECK(got.td_errors == it->second.td_errors);
      };
      check(float{}, "float");
      check(double{}, "double");
    }
  });
}
