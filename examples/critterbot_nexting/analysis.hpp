#pragma once
// The evaluation that runs during learning (the paper's Results): online learning curves of every
// GVF, as Horde's verifier computes them, and on the same data the comparison learners of figure 4
// for the 8-second Light0 prediction: TD(0), TD(1) and a bias-only learner.

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/eval/learning_curve.hpp>
#include <nexting/io/npy.hpp>
#include <nexting/nexting.hpp>
#include <string>
#include <vector>

namespace critterbot_nexting {

namespace cb = nexting::critterbot;

/// Five minutes of robot time per window of the learning curves.
inline constexpr std::size_t curve_window = 3000;
/// The 8-second Light0 GVF, the paper's running example.
inline constexpr std::size_t light_8s = cb::sensor_gvf(cb::index::light, 3);

/// The range of each GVF's cumulant, for the learning curves' accuracy rule: normalised sensors and
/// feature components lie in [0, 1]; the power in [0, 3] (three motors, each at most 1).
inline std::vector<nexting::eval::signal_range> cumulant_ranges(std::size_t gvf_count) {
  std::vector<nexting::eval::signal_range> ranges(gvf_count, nexting::eval::signal_range{0.0, 1.0});
  if (gvf_count > cb::power_gvf) ranges[cb::power_gvf] = nexting::eval::signal_range{0.0, 3.0};
  return ranges;
}

template <class Scalar>
class online_analysis {
 public:
  using vector = typename nexting::learner_bank<Scalar>::vector;

  online_analysis(const nexting::learner_bank<Scalar>& bank, std::size_t feature_dimension)
      : curves_(nexting::eval::discounts_for(groups_of(bank), 0.95), group_ids(bank), cumulant_ranges(bank.size()),
                nexting::eval::learning_curve_options{curve_window, 1e-3}),
        td0_(feature_dimension, 1, nexting::trace_group::constant(0.9875, 0.0), cb::paper_td_lambda()),
        td1_(feature_dimension, 1, nexting::trace_group::constant(0.9875, 1.0), cb::paper_td_lambda()),
        bias_(1, 1, nexting::trace_group::constant(0.9875, cb::paper_lambda), nexting::td_lambda{0.1}),
        comparison_curves_({nexting::eval::discount::constant(0.9875)}, {0, 0, 0}, {},
                           nexting::eval::learning_curve_options{curve_window, 1e-3}),
        bias_phi_(1, {0}) {}

  /// Called before bank.step(φ_t, φ_{t+1}, r, γ): the bank's predictions are still v_t.
  void before_step(const nexting::learner_bank<Scalar>& bank, const nexting::sparse_features& phi,
                   const nexting::sparse_features& phi_next, const vector& r, const vector& gammas) {
    curves_.step(bank.predictions(), r, gammas);
    const Eigen::Matrix<Scalar, 1, 1> light(r[light_8s]);
    Eigen::Matrix<Scalar, 3, 1> v;
    v << td0_.predictions()[0], td1_.predictions()[0], bias_.predictions()[0];
    comparison_curves_.step(v, Eigen::Matrix<Scalar, 3, 1>::Constant(r[light_8s]));
    td0_.step(phi, phi_next, light);
    td1_.step(phi, phi_next, light);
    bias_.step(bias_phi_, bias_phi_, light);
  }

  const nexting::eval::learning_curve<Scalar>& curves() const { return curves_; }
  const nexting::eval::learning_curve<Scalar>& comparison_curves() const { return comparison_curves_; }

  /// Writes the curves to folder/analysis: curves_tdlambda.npy (windows × 2160 normalised RMSE),
  /// curve_steps.npy (each window's end step) and comparison_curves.npy (windows × 3: TD(0), TD(1), bias).
  void write(const std::filesystem::path& analysis) const {
    const std::size_t windows = curves_.window_count();
    std::vector<double> all(windows * cb::paper_gvf_count), comparison(windows * 3), steps(windows);
    const auto rmse = curves_.normalised_rmse();
    const auto other = comparison_curves_.normalised_rmse();
    for (std::size_t w = 0; w < windows; ++w) {
      steps[w] = static_cast<double>(curves_.window_ends()[w]);
      for (std::size_t i = 0; i < cb::paper_gvf_count; ++i)
        all[w * cb::paper_gvf_count + i] = rmse(static_cast<Eigen::Index>(w), static_cast<Eigen::Index>(i));
      for (std::size_t k = 0; k < 3; ++k)
        comparison[w * 3 + k] = other(static_cast<Eigen::Index>(w), static_cast<Eigen::Index>(k));
    }
    nexting::io::write_npy((analysis / "curves_tdlambda.npy").string(), all, {windows, cb::paper_gvf_count});
    nexting::io::write_npy((analysis / "comparison_curves.npy").string(), comparison, {windows, 3});
    nexting::io::write_npy((analysis / "curve_steps.npy").string(), steps, {windows});
  }

 private:
  static std::vector<nexting::trace_group> groups_of(const nexting::learner_bank<Scalar>& bank) {
    std::vector<nexting::trace_group> groups;
    for (std::size_t g = 0; g < bank.group_count(); ++g) groups.push_back(bank.group(g));
    return groups;
  }
  static std::vector<std::size_t> group_ids(const nexting::learner_bank<Scalar>& bank) {
    std::vector<std::size_t> ids(bank.size());
    for (std::size_t i = 0; i < bank.size(); ++i) ids[i] = bank.group_of(i);
    return ids;
  }

  nexting::eval::learning_curve<Scalar> curves_;
  nexting::learner_bank<Scalar> td0_, td1_, bias_;
  nexting::eval::learning_curve<Scalar> comparison_curves_;
  nexting::sparse_features bias_phi_;
};

}  // namespace critterbot_nexting
