// An outside program built against an installed nexting through find_package(nexting): it tile-codes,
// learns one GVF and checks the first TD(λ) step by hand (θ = α r φ, so v(φ) = α r × active count).
#include <cmath>
#include <cstdio>
#include <nexting/nexting.hpp>

int main() {
  using namespace nexting;
  tile_coder coder({{0.0, 1.0}}, {tiling_spec::strip(4, 2, {0})});
  learner_bank<double> bank(coder.dimension(), 1, trace_group::constant(0.5, 0.9), td_lambda{0.1});
  Eigen::VectorXd x(1);
  x << 0.3;
  const sparse_features phi = coder.encode(x);
  bank.step(phi, phi, Eigen::VectorXd::Constant(1, 2.0));
  const double expected = 0.1 * 2.0 * static_cast<double>(coder.active_count());
  std::printf("nexting %s: v = %g (expected %g)\n", NEXTING_VERSION_STRING, bank.predictions()[0], expected);
  return std::abs(bank.predictions()[0] - expected) < 1e-12 ? 0 : 1;
}
