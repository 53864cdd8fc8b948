#include "nexting/learn/td_lambda.hpp"

#include <catch2/catch.hpp>
#include <limits>

using namespace nexting;

TEST_CASE("td_lambda validates its hyperparameters", "[td_lambda][errors]") {
  CHECK_NOTHROW(td_lambda{}.validate());
  CHECK_NOTHROW(td_lambda{0.1 / 457}.validate());
  CHECK_THROWS_WITH(td_lambda{0.0}.validate(), Catch::Contains("alpha must be finite and > 0, got 0"));
  CHECK_THROWS_WITH(td_lambda{-1.0}.validate(), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(td_lambda{std::numeric_limits<double>::quiet_NaN()}.validate(), Catch::Contains("alpha"));
}

TEST_CASE("bank_options validates the bank's own settings, naming the caller", "[td_lambda][errors]") {
  const auto with = [](auto set) {
    bank_options options;
    set(options);
    return options;
  };
  CHECK_NOTHROW(bank_options{}.validate("bank"));
  CHECK_THROWS_WITH(with([](bank_options& o) { o.renormalise_below = 1.0; }).validate("bank"),
                    Catch::Contains("bank: renormalise_below must be in (0, 1)"));
  CHECK_THROWS_WITH(with([](bank_options& o) { o.renormalise_below = -0.5; }).validate("bank"),
                    Catch::Contains("renormalise_below"));
  CHECK_THROWS_WITH(with([](bank_options& o) { o.trace_floor = -1.0; }).validate("bank"),
                    Catch::Contains("trace_floor must be in [0, 1)"));
  CHECK_THROWS_WITH(with([](bank_options& o) { o.fold_epochs = 0; }).validate("bank"),
                    Catch::Contains("fold_epochs must be in [1, 64]"));
  CHECK_THROWS_WITH(with([](bank_options& o) { o.rebase_every = 0; }).validate("bank"),
                    Catch::Contains("rebase_every must be at least 1"));
}

TEST_CASE("the default renormalisation threshold depends on the precision", "[td_lambda]") {
  STATIC_REQUIRE(default_renormalise_below<float>() > default_renormalise_below<double>());
  STATIC_REQUIRE(default_renormalise_below<double>() > 0.0);
  STATIC_REQUIRE(default_renormalise_below<float>() < 1.0);
}

TEST_CASE("trace groups are constant or state-dependent", "[td_lambda]") {
  const trace_group constant = trace_group::constant(0.95, 0.9);
  CHECK(constant.constant_gamma == 0.95);
  CHECK(constant.lambda == 0.9);
  CHECK_FALSE(trace_group::state_dependent(0.9).constant_gamma.has_value());
  CHECK(constant == trace_group::constant(0.95, 0.9));
  CHECK_FALSE(constant == trace_group::constant(0.95, 0.8));
  CHECK_THROWS_WITH(trace_group::constant(2.0, 0.9).validate(), Catch::Contains("trace_group: gamma"));
  CHECK_THROWS_WITH(trace_group::state_dependent(-0.1).validate(), Catch::Contains("trace_group: lambda"));
}
