#pragma once
// The learner bank as Python sees it: the C++ bank, its φ buffers, and a lock (steps run without the
// GIL). Shared by learn.cpp, which binds it, and horde.cpp, whose run() steps it.

#include "common.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "nexting/learn/td_lambda.hpp"

namespace nexting::python {

template <class Scalar, class Learner = td_lambda>
struct py_bank {
  using bank_type = learner_bank<Scalar, Learner>;
  using vector = typename bank_type::vector;

  bank_type bank;
  sparse_features phi, phi_next;
  std::mutex busy;

  explicit py_bank(bank_type b)
      : bank(std::move(b)), phi(bank.feature_dimension()), phi_next(bank.feature_dimension()) {}

  bool needs_gammas() const {
    for (std::size_t g = 0; g < bank.group_count(); ++g)
      if (!bank.group(g).constant_gamma) return true;
    return false;
  }

  /// Checks γ_{t+1} of every group over a T×G table as the bank's step() would, before any step is
  /// taken, so that a batch either runs whole or not at all.
  void check_gamma_table(const Scalar* gammas, std::size_t steps) const {
    check_rows(gammas, steps, "gammas", [&](const auto& row) { bank.check_next_gammas(row); });
  }

  /// The same for ρ_t of every group over a T×G table.
  void check_rho_table(const Scalar* rhos, std::size_t steps) const {
    check_rows(rhos, steps, "rhos", [&](const auto& row) { bank.check_rhos(row); });
  }

  /// Runs check on each row of a T×G table, naming the table and the step of the first bad row.
  template <class Check>
  void check_rows(const Scalar* table, std::size_t steps, const char* name, Check&& check) const {
    const auto groups = static_cast<Eigen::Index>(bank.group_count());
    for (std::size_t t = 0; t < steps; ++t) {
      try {
        check(Eigen::Map<const vector>(table + t * static_cast<std::size_t>(groups), groups));
      } catch (const invalid_input& e) {
        detail::fail(name, " at step ", t, ": ", e.what());
      }
    }
  }

  /// γ_{t+1} of every group when all are constant (for an off-policy step given ρ but no γ).
  vector constant_gammas() const {
    detail::require(!needs_gammas(), "gammas: the bank has a trace group with a state-dependent gamma; pass "
                                     "gamma_{t+1} of every group with rhos");
    vector out(static_cast<Eigen::Index>(bank.group_count()));
    for (std::size_t g = 0; g < bank.group_count(); ++g)
      out[static_cast<Eigen::Index>(g)] = static_cast<Scalar>(*bank.group(g).constant_gamma);
    return out;
  }
};

/// What a batched run returns: the predictions (and, if asked, the TD errors) of the recorded GVFs
/// after each step, as T x len(record) arrays made before the GIL is released.
template <class Scalar>
class run_record {
 public:
  /// record: the GVF indices to keep (None: all), checked against P.
  run_record(const py::object& record, std::size_t gvfs, std::size_t steps, bool td_errors) : td_errors_(td_errors) {
    if (record.is_none()) {
      for (std::size_t i = 0; i < gvfs; ++i) recorded_.push_back(i);
    } else {
      recorded_ = indices_from(record, "record", gvfs, "GVFs");
    }
    const auto m = static_cast<py::ssize_t>(recorded_.size());
    predictions_ = py::array_t<Scalar>({static_cast<py::ssize_t>(steps), m});
    errors_ = py::array_t<Scalar>({static_cast<py::ssize_t>(td_errors ? steps : 0), m});
    out_ = predictions_.mutable_data();
    err_ = errors_.mutable_data();
  }

  /// Keeps step t's values (runs without the GIL).
  template <class Bank>
  void store(std::size_t t, const Bank& bank) {
    const std::size_t m = recorded_.size();
    for (std::size_t k = 0; k < m; ++k) {
      const auto i = static_cast<Eigen::Index>(recorded_[k]);
      out_[t * m + k] = bank.predictions()[i];
      if (td_errors_) err_[t * m + k] = bank.td_errors()[i];
    }
  }

  /// The predictions, or nexting.RunResult(predictions, td_errors).
  py::object result() const {
    if (td_errors_) return py::module_::import("nexting._run_result").attr("RunResult")(predictions_, errors_);
    return predictions_;
  }

  /// What result() holds of the first `rows` steps (a batch that a signal stopped).
  py::object result(std::size_t rows) const {
    const py::slice first(0, static_cast<py::ssize_t>(rows), 1);
    const py::object predictions = predictions_[first];
    if (td_errors_)
      return py::module_::import("nexting._run_result").attr("RunResult")(predictions, errors_[first]);
    return predictions;
  }

  /// Raises the exception of a signal that stopped the batch after `applied` steps (see signal_check).
  void raise_if_stopped(signal_check& signals, std::size_t applied) const {
    if (signals.stopped()) signals.raise_stopped(applied, result(applied));
  }

 private:
  bool td_errors_;
  std::vector<std::size_t> recorded_;
  py::array_t<Scalar> predictions_, errors_;
  Scalar* out_ = nullptr;
  Scalar* err_ = nullptr;
};

/// The step loop of a batch: for t = 0 ... steps - 1, φ_t and φ_{t+1} from rows t and t + 1 of phis (the
/// buffers swap, so each row is read once), then step(t) takes the bank's step and `record` keeps it.
/// Call without the GIL, with the bank's lock held, after every row has been checked. Returns the steps
/// taken: fewer than `steps` when a signal stopped the batch.
template <class Scalar, class Learner, class Step>
std::size_t run_steps(py_bank<Scalar, Learner>& b, const index_array& phis, std::size_t steps,
                      run_record<Scalar>& record, signal_check& signals, Step&& step) {
  phis.row(0, b.phi_next);
  for (std::size_t t = 0; t < steps; ++t) {
    if (signals.stop()) return t;
    std::swap(b.phi, b.phi_next);
    phis.row(t + 1, b.phi_next);
    step(t);
    record.store(t, b.bank);
  }
  return steps;
}

}  // namespace nexting::python
