#pragma once
// GVF questions made at runtime, for Python: a C++ horde whose cumulants, state-dependent γ and target
// policies read columns of one observation row. The row is [sensors (d) | named signals | named gamma
// values | named target policies' π(a_t|s_t) | the behaviour's μ(a_t|s_t)], the last two only when target
// policies are declared; the
// Python Horde class (nexting/_horde.py) builds it from arrays or vectorised functions, once per batch,
// so no Python code runs per GVF or per step. A sensor question predicts the reading as given, or
// (scaled) as a pipeline's tile coder scaled it to [0, 1].
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bank.hpp"
#include "nexting/gvf/horde.hpp"
#include "nexting/pipeline/pipeline.hpp"

namespace nexting::python {


/// γ_{t+1} read from a column of the observation row.
struct column_gamma {
  std::size_t column = 0;
  double operator()(const observation& next) const { return next.sensor(column); }
};

/// π(a_t|s_t) read from a column of row t: the probability that the target policy had of taking the
/// action that the behaviour took there.
struct column_policy {
  std::size_t column = 0;
  double operator()(const observation& now, std::size_t /*action*/) const { return now.sensor(column); }
};
using named_policy = target_policy<column_policy>;

using constant_sensor = gvf<sensor_cumulant>;
using constant_scaled = gvf<scaled_sensor_cumulant>;
using constant_feature = gvf<feature_cumulant>;
using state_sensor = gvf<sensor_cumulant, state_gamma<column_gamma>>;
using state_scaled = gvf<scaled_sensor_cumulant, state_gamma<column_gamma>>;
using state_feature = gvf<feature_cumulant, state_gamma<column_gamma>>;
using off_constant_sensor = gvf<sensor_cumulant, constant_gamma, named_policy>;
using off_constant_scaled = gvf<scaled_sensor_cumulant, constant_gamma, named_policy>;
using off_constant_feature = gvf<feature_cumulant, constant_gamma, named_policy>;
using off_state_sensor = gvf<sensor_cumulant, state_gamma<column_gamma>, named_policy>;
using off_state_scaled = gvf<scaled_sensor_cumulant, state_gamma<column_gamma>, named_policy>;
using off_state_feature = gvf<feature_cumulant, state_gamma<column_gamma>, named_policy>;
using runtime_horde = horde<constant_sensor, constant_scaled, constant_feature, state_sensor, state_scaled, state_feature,
                            off_constant_sensor, off_constant_scaled, off_constant_feature, off_state_sensor,
                            off_state_scaled, off_state_feature>;

struct question_info {
  std::string kind;  // "sensor", "feature" or "signal"
  std::size_t target = 0;
  std::string signal;             // for "signal"
  std::optional<double> gamma;    // constant γ, or
  std::string gamma_function;     // the name of a state-dependent γ
  double lambda = 0.0;
  std::string policy;             // the target policy's name; empty: on-policy
};

/// Throws ValueError unless every ρ = π/μ of `count` rows of `width` values is finite in Scalar: a μ in (0, 1]
/// can still be small enough for π/μ to overflow, and a batch must not find that out halfway. A row holds
/// the target policies' π from column first_policy on, then μ. `row` names a row in the message.
template <class Scalar>
void require_rhos_fit(const double* rows, std::size_t count, std::size_t width, std::size_t first_policy,
                      const std::vector<std::string>& policies, const char* row) {
  if (policies.empty()) return;
  for (std::size_t t = 0; t < count; ++t) {
    const double mu = rows[t * width + first_policy + policies.size()];
    for (std::size_t k = 0; k < policies.size(); ++k) {
      const double pi = rows[t * width + first_policy + k];
      detail::require(std::isfinite(static_cast<Scalar>(pi / mu)), "rho = pi / mu of target policy '", policies[k],
                      "' is ", pi, " / ", mu, " at ", row, " ", t, ", too large for ",
                      sizeof(Scalar) < sizeof(double) ? "float32" : "float64",
                      " (the behaviour's probability is too small)");
    }
  }
}

class py_horde {
 public:
  py_horde(std::size_t sensor_count, std::size_t feature_dimension, std::vector<std::string> signals,
           std::vector<std::string> gamma_functions, std::vector<std::string> policies = {})
      : sensors_(sensor_count),
        signals_(std::move(signals)),
        gamma_functions_(std::move(gamma_functions)),
        policies_(std::move(policies)),
        horde_(sensor_count + signals_.size() + gamma_functions_.size() + policies_.size() + (policies_.empty() ? 0 : 1),
               feature_dimension) {
    detail::require(sensor_count > 0, "Horde: sensor_count must be > 0");
    check_names(signals_, "signal");
    check_names(gamma_functions_, "gamma function");
    check_names(policies_, "target policy");
  }

  std::size_t add(const std::string& kind, std::size_t target, const std::string& signal, const py::object& gamma,
                  double lambda, const std::string& policy = {}) {
    // Python values are read with the GIL; the lock is then taken without it, so that a batch running
    // in another thread never stalls the interpreter.
    const bool named_gamma = py::isinstance<py::str>(gamma);
    if (!named_gamma && (PyBool_Check(gamma.ptr()) || (!py::isinstance<py::float_>(gamma) && !py::isinstance<py::int_>(gamma))))
      throw py::type_error("Horde: gamma must be a number in [0, 1] or the name of a gamma function");
    const std::string gamma_name = named_gamma ? gamma.cast<std::string>() : std::string();
    const double gamma_value = named_gamma ? 0.0 : gamma.cast<double>();
    return without_gil(busy_, [&] {
      return add_locked(kind, target, signal, named_gamma, gamma_name, gamma_value, lambda, policy);
    });
  }

  std::size_t add_locked(const std::string& kind, std::size_t target, const std::string& signal, bool named_gamma,
                         const std::string& gamma_name, double gamma_value, double lambda,
                         const std::string& policy) {
    question_info info{kind, target, signal, std::nullopt, {}, lambda, policy};
    std::size_t column = target, index = 0;
    detail::require(kind == "sensor" || kind == "scaled_sensor" || kind == "feature" || kind == "signal",
                    "Horde: no question kind '", kind, "'");
    const bool scaled = kind == "scaled_sensor";
    if (kind == "signal") column = sensors_ + find(signals_, signal, "signal");
    if (kind == "sensor" || scaled)
      detail::require(target < sensors_, "Horde: sensor ", target, " is out of range for ", sensors_, " sensors");
    std::optional<named_policy> target_policy;
    if (!policy.empty())
      target_policy = named_policy{policy, {policy_column() + find(policies_, policy, "target policy")}};
    // The question with this cumulant and γ, on-policy or under its target policy.
    const auto add = [&](auto cumulant, auto gamma) {
      if (target_policy) return horde_.add(gvf<decltype(cumulant), decltype(gamma), named_policy>{cumulant, gamma, lambda, *target_policy});
      return horde_.add(gvf<decltype(cumulant), decltype(gamma)>{cumulant, gamma, lambda});
    };
    const auto add_cumulant = [&](auto gamma) {
      if (kind == "feature") return add(feature_cumulant{target}, gamma);
      if (scaled) return add(scaled_sensor_cumulant{column}, gamma);
      return add(sensor_cumulant{column}, gamma);
    };
    if (named_gamma) {
      info.gamma_function = gamma_name;
      const std::size_t gamma_column =
          sensors_ + signals_.size() + find(gamma_functions_, info.gamma_function, "gamma function");
      index = add_cumulant(state_gamma<column_gamma>{info.gamma_function, {gamma_column}});
    } else {
      info.gamma = gamma_value;
      index = add_cumulant(constant_gamma{gamma_value});
    }
    questions_.push_back(info);
    return index;
  }

  /// The cumulants r_{t+1} and γ_{t+1} of every trace group for one observation row and φ_{t+1}.
  py::tuple evaluate(const py::handle& row, const py::handle& phi_next) const {
    auto x = as_array<double>(row, "observation", {static_cast<long>(width())});
    index_array next(phi_next, "phi_next");
    next.require_ndim(1);
    sparse_features phi(horde_.feature_dimension());
    next.row(0, phi);
    check_rows(x.data(), 1, 0);
    Eigen::VectorXd r, gammas;
    without_gil(busy_, [&] {
      horde_.evaluate(observation{Eigen::Map<const Eigen::VectorXd>(x.data(), x.shape(0)), phi}, r, gammas);
    });
    return py::make_tuple(array_of(r), array_of(gammas));
  }

  /// evaluate for rows 1..T of a batch: T x P cumulants and T x G gammas.
  py::tuple evaluate_batch(const py::handle& rows, const py::handle& phis) const {
    const batch b = check_batch(rows, phis);
    const auto [p, groups] = without_gil(busy_, [&] { return std::pair{horde_.size(), horde_.trace_groups().size()}; });
    py::array_t<double> cumulants({static_cast<py::ssize_t>(b.steps), static_cast<py::ssize_t>(p)});
    py::array_t<double> gammas({static_cast<py::ssize_t>(b.steps), static_cast<py::ssize_t>(groups)});
    double* c = cumulants.mutable_data();
    double* g = gammas.mutable_data();
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(busy_);
      require_unchanged(p, groups);
      sparse_features phi(horde_.feature_dimension());
      Eigen::VectorXd r, next_gammas;
      for (std::size_t t = 0; t < b.steps; ++t) {
        b.phis.row(t + 1, phi);
        horde_.evaluate(observation{b.row(t + 1), phi}, r, next_gammas);
        std::copy(r.data(), r.data() + r.size(), c + t * p);
        std::copy(next_gammas.data(), next_gammas.data() + next_gammas.size(), g + t * groups);
      }
    }
    return py::make_tuple(cumulants, gammas);
  }

  /// ρ_t = π(a_t|s_t)/μ(a_t|s_t) of every trace group for rows 0..T-1 of a batch (1 on-policy): T x G.
  py::array_t<double> rhos_batch(const py::handle& rows, const py::handle& phis) const {
    const batch b = check_batch(rows, phis);
    require_rhos_fit<double>(b.rows.data(), b.steps, b.width, policy_column(), policies_, "row");
    const std::size_t groups = without_gil(busy_, [&] { return horde_.trace_groups().size(); });
    py::array_t<double> out({static_cast<py::ssize_t>(b.steps), static_cast<py::ssize_t>(groups)});
    double* o = out.mutable_data();
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(busy_);
      require_unchanged(horde_.size(), groups);
      sparse_features phi(horde_.feature_dimension());
      Eigen::VectorXd rhos = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(groups));
      const bool off_policy = horde_.off_policy();
      for (std::size_t t = 0; t < b.steps; ++t) {
        b.phis.row(t, phi);
        if (off_policy) horde_.evaluate_rhos(observation{b.row(t), phi}, taken_at(b, t), rhos);
        std::copy(rhos.data(), rhos.data() + rhos.size(), o + t * groups);
      }
    }
    return out;
  }

  /// T steps of the bank over rows and their φ: the rows and φ are checked first, then the bank is lent to
  /// a pipeline over these questions (which checks that the bank fits them) for the batch, and given back.
  template <class Scalar, class Learner>
  py::object run(py_bank<Scalar, Learner>& bank, const py::handle& rows, const py::handle& phis,
                 const py::object& record, bool td_errors) const {
    const std::size_t p = size();
    const batch b = check_batch(rows, phis);
    if constexpr (sizeof(Scalar) < sizeof(double))  // a value finite in double may not be in float
      for (std::size_t k = 0; k < (b.steps + 1) * b.width; ++k)
        detail::require(std::isfinite(static_cast<Scalar>(b.rows.data()[k])), column_name(k % b.width), " is ",
                        b.rows.data()[k], " at row ", k / b.width, ", too large for a float32 bank");
    require_rhos_fit<Scalar>(b.rows.data(), b.steps, b.width, policy_column(), policies_, "row");
    run_record<Scalar> result(record, p, b.steps, td_errors);
    signal_check signals;
    const std::size_t applied = without_gil(bank.busy, [&] {
      std::lock_guard<std::mutex> lock(busy_);
      require_unchanged(p, horde_.trace_groups().size());
      // The pipeline borrows the bank (a reference learner): moving it out for the batch would leave the
      // Python object's accessors that read it without the lock (its size, its views) a moved-from bank.
      using lent_pipeline = pipeline<features_given, runtime_horde, learner_bank<Scalar, Learner>&>;
      std::optional<lent_pipeline> lent;
      try {
        lent.emplace(features_given(horde_.feature_dimension()), horde_, bank.bank);
      } catch (const invalid_input& e) {
        const std::string what = e.what(), library = "pipeline: the learner does not fit the questions: ";
        detail::fail("Horde.run: the bank does not fit this horde: ",
                     what.rfind(library, 0) == 0 ? what.substr(library.size()) : what,
                     "; make the bank with this horde's make_bank");
      }
      b.phis.row(0, bank.phi);
      lent->start(b.row(0), bank.phi);
      const bool off_policy = horde_.off_policy();
      for (std::size_t t = 0; t < b.steps; ++t) {
        if (signals.stop()) return t;
        b.phis.row(t + 1, bank.phi);
        if (off_policy)
          lent->step(b.row(t + 1), bank.phi, taken_at(b, t));
        else
          lent->step(b.row(t + 1), bank.phi);
        result.store(t, lent->learner());
      }
      return b.steps;
    });
    result.raise_if_stopped(signals, applied);
    return result.result();
  }

  /// A copy of the questions as they are now, for a pipeline (later add() calls do not reach it).
  runtime_horde questions_copy() const { return without_gil(busy_, [&] { return horde_; }); }

  // What add() changes is read under the lock, as copies: add runs without the GIL.
  std::size_t size() const { return without_gil(busy_, [&] { return horde_.size(); }); }
  std::vector<trace_group> trace_groups() const { return without_gil(busy_, [&] { return horde_.trace_groups(); }); }
  std::vector<std::size_t> group_of() const { return without_gil(busy_, [&] { return horde_.group_of(); }); }
  std::vector<question_info> questions() const { return without_gil(busy_, [&] { return questions_; }); }
  // Fixed at construction.
  std::size_t sensor_count() const { return sensors_; }
  std::size_t feature_dimension() const { return horde_.feature_dimension(); }
  std::size_t width() const { return horde_.sensor_count(); }
  const std::vector<std::string>& signals() const { return signals_; }
  const std::vector<std::string>& gamma_functions() const { return gamma_functions_; }
  const std::vector<std::string>& policies() const { return policies_; }
  /// Where the gamma values' columns start, the target policies', and the behaviour's μ column (when there
  /// are policies).
  std::size_t gamma_column() const { return sensors_ + signals_.size(); }
  std::size_t policy_column() const { return gamma_column() + gamma_functions_.size(); }
  std::size_t behaviour_column() const { return policy_column() + policies_.size(); }

 private:
  /// Under the lock, before the first step: a question added by another thread since the call began
  /// (and sized its output) stops the call here, with nothing changed.
  void require_unchanged(std::size_t questions, std::size_t groups) const {
    detail::require(horde_.size() == questions && horde_.trace_groups().size() == groups,
                    "Horde: questions were added by another thread during this call; nothing was changed");
  }

  /// A checked batch: rows (T+1) x width, all finite, gamma columns in [0, 1], and valid φ rows.
  struct batch {
    py::array_t<double, py::array::c_style> rows;
    index_array phis;
    std::size_t steps, width;
    Eigen::Map<const Eigen::VectorXd> row(std::size_t t) const {
      return Eigen::Map<const Eigen::VectorXd>(rows.data() + t * width, static_cast<Eigen::Index>(width));
    }
  };

  /// Private copies of the batch (checked here, read again without the GIL) and every value checked.
  batch check_batch(const py::handle& rows, const py::handle& phis) const {
    batch b{as_private_array<double>(rows, "observations", {-1, static_cast<long>(width())}),
            index_array(phis, "phis", true), 0, width()};
    b.phis.require_ndim(2);
    detail::require(b.rows.shape(0) >= 1, "observations must have at least one row");
    detail::require(b.phis.rows() == static_cast<std::size_t>(b.rows.shape(0)), "phis has ", b.phis.rows(),
                    " rows but observations has ", b.rows.shape(0), "; they must agree (one phi per observation)");
    b.steps = b.phis.rows() - 1;
    check_rows(b.rows.data(), b.steps + 1, 1);
    sparse_features phi(horde_.feature_dimension());
    for (std::size_t t = 0; t <= b.steps; ++t) b.phis.row(t, phi);
    return b;
  }

  /// The name of column c of an observation row, for messages.
  std::string column_name(std::size_t c) const {
    if (c < sensors_) return "sensor " + std::to_string(c);
    if (c < sensors_ + signals_.size()) return "signal '" + signals_[c - sensors_] + "'";
    if (c < policy_column()) return "gamma function '" + gamma_functions_[c - sensors_ - signals_.size()] + "'";
    if (c < behaviour_column()) return "target policy '" + policies_[c - policy_column()] + "'";
    return "the behaviour's probability";
  }
  /// The behaviour's step at row t: μ(a_t|s_t) from its column (the action itself is not needed: each
  /// target policy's column already holds π of the action taken).
  behaviour_action taken_at(const batch& b, std::size_t t) const {
    return behaviour_action{0, b.rows.data()[t * b.width + behaviour_column()]};
  }

  /// Every value finite, every gamma value in [0, 1] (only from row first_gamma_row on: row 0's γ is never
  /// used), every target policy's probability in [0, 1] and the behaviour's in (0, 1], else ValueError
  /// naming the row and the column.
  void check_rows(const double* rows, std::size_t count, std::size_t first_gamma_row) const {
    const std::size_t first_gamma = gamma_column();
    for (std::size_t t = 0; t < count; ++t)
      for (std::size_t c = 0; c < width(); ++c) {
        const double x = rows[t * width() + c];
        detail::require(std::isfinite(x), column_name(c), " is not finite at row ", t, " (", x, ")");
        if (c >= first_gamma && c < policy_column() && t >= first_gamma_row)
          detail::require(x >= 0.0 && x <= 1.0, column_name(c), " is ", x, " at row ", t, "; it must be in [0, 1]");
        if (c >= policy_column() && c < behaviour_column())
          detail::require(x >= 0.0 && x <= 1.0, column_name(c), " is ", x, " at row ", t,
                          "; a probability must be in [0, 1]");
        if (!policies_.empty() && c == behaviour_column())
          detail::require(x > 0.0 && x <= 1.0, column_name(c), " is ", x, " at row ", t,
                          "; it must be in (0, 1] (the behaviour took that action)");
      }
  }

  static void check_names(const std::vector<std::string>& names, const char* what) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      detail::require(!names[k].empty(), "Horde: a ", what, " needs a name");
      for (std::size_t j = 0; j < k; ++j)
        detail::require(names[j] != names[k], "Horde: the ", what, " name '", names[k], "' appears twice");
    }
  }

  static std::size_t find(const std::vector<std::string>& names, const std::string& name, const char* what) {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k;
    std::ostringstream known;
    for (std::size_t k = 0; k < names.size(); ++k) known << (k ? ", " : "") << "'" << names[k] << "'";
    detail::fail("Horde: there is no ", what, " named '", name, "' (declared: ", names.empty() ? "none" : known.str(),
                 ")");
  }

  std::size_t sensors_;
  std::vector<std::string> signals_, gamma_functions_, policies_;
  runtime_horde horde_;
  std::vector<question_info> questions_;
  mutable std::mutex busy_;
};

}  // namespace nexting::python
