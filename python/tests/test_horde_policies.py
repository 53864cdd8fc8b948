"""nx.Horde with target policies: questions grouped by (gamma, lambda, policy), rho_t = pi/mu from per-row
arrays or functions, learned by every learner through Horde.run, against the numpy textbook GTD(lambda) and
against the bank's own run with the horde's rhos; and the errors of bad policies."""

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx
from reference import NumpyGTD

MU = np.array([0.4, 0.3, 0.2, 0.1])  # the behaviour over four actions
TARGETS = {"cautious": np.array([0.5, 0.3, 0.1, 0.1]), "never_3": np.array([0.45, 0.35, 0.2, 0.0])}


Stream = tuple[NDArray[np.float64], NDArray[np.int64], dict[str, NDArray[np.float64]], NDArray[np.float64], int]


def stream(steps: int, seed: int) -> Stream:
    """Sensors (T+1) x 3 of a slow random walk, their phi (5 tilings of the first two sensors) and the
    behaviour's actions, with pi and mu of each action taken."""
    rng = np.random.default_rng(seed)
    sensors = np.cumsum(rng.normal(0, 0.05, size=(steps + 1, 3)), axis=0) % 1.0
    tiles = 8
    phis = np.empty((steps + 1, 5), dtype=np.int64)
    for k in range(5):
        a = np.floor((sensors[:, 0] + k / (5 * tiles)) * tiles).astype(np.int64) % tiles
        b = np.floor((sensors[:, 1] + k / (5 * tiles)) * tiles).astype(np.int64) % tiles
        phis[:, k] = k * tiles * tiles + a * tiles + b
    actions = rng.choice(4, size=steps, p=MU)
    pi = {name: target[actions] for name, target in TARGETS.items()}
    return sensors, phis, pi, MU[actions], 5 * tiles * tiles


def horde(n: int) -> nx.Horde:
    h = nx.Horde(3, n, policies=["cautious", "never_3"])
    h.add_sensor(2, gamma=0.9, lambda_=0.7)  # on-policy
    h.add_sensor(2, gamma=0.9, lambda_=0.7, policy="cautious")
    h.add_sensor(0, gamma=0.9, lambda_=0.7, policy="cautious")  # shares the trace above
    h.add_sensor(1, gamma=0.5, lambda_=0.7, policy="never_3")
    h.add_feature(3, gamma=0.9, lambda_=0.7, policy="never_3")
    return h


def test_questions_share_a_trace_only_under_the_same_policy() -> None:
    sensors, phis, pi, mu, n = stream(10, seed=1)
    h = horde(n)
    assert h.policies == ["cautious", "never_3"]
    assert list(h.group_of) == [0, 1, 1, 2, 3]
    assert [q["policy"] for q in h.questions] == [None, "cautious", "cautious", "never_3", "never_3"]
    rho = h.rhos(sensors, phis, policies=pi, behaviour=mu)
    assert rho.shape == (10, 4)
    np.testing.assert_array_equal(rho[:, 0], 1.0)
    np.testing.assert_allclose(rho[:, 1], pi["cautious"] / mu)
    np.testing.assert_allclose(rho[:, 2], pi["never_3"] / mu)
    np.testing.assert_allclose(rho[:, 3], pi["never_3"] / mu)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_an_off_policy_horde_learns_by_gtd_as_the_numpy_textbook(dtype: type[np.floating[Any]]) -> None:
    steps = 1500
    sensors, phis, pi, mu, n = stream(steps, seed=2)
    h = horde(n)
    alpha, beta = 0.1 / 5, 0.01 / 5
    bank = h.make_bank(dtype, alpha=alpha, learner="gtd", beta=beta)
    predictions = h.run(bank, sensors, phis, policies=pi, behaviour=mu)
    assert predictions.shape == (steps, 5)

    cumulants, gammas = h.cumulants(sensors, phis)
    rho = h.rhos(sensors, phis, policies=pi, behaviour=mu)
    assert np.mean(rho[:, 2] == 0) > 0.05  # "never_3" cuts its traces
    group_of = np.asarray(h.group_of)
    reference = NumpyGTD(n, [0.7] * 5, alpha, beta)
    expected = np.empty((steps, 5))
    for t in range(steps):
        expected[t], _ = reference.step(phis[t], phis[t + 1], cumulants[t], gammas[t][group_of], rho[t][group_of])
    tolerance = 1e-4 if dtype == np.float32 else 1e-9
    assert np.max(np.abs(predictions - expected)) / np.max(np.abs(expected)) <= tolerance
    assert np.max(np.abs(bank.secondary_weights() - reference.w)) / np.max(np.abs(reference.w)) <= tolerance


@pytest.mark.parametrize("learner", ["td", "replacing_td", "true_online_td", "gtd"])
def test_horde_run_equals_the_banks_own_run_with_the_hordes_rhos(learner: str) -> None:
    sensors, phis, pi, mu, n = stream(400, seed=3)
    h = horde(n)
    extra = {"beta": 0.001} if learner == "gtd" else {}
    mine, theirs = (h.make_bank(alpha=0.02, learner=learner, **extra) for _ in range(2))
    predictions = h.run(mine, sensors, phis, policies=pi, behaviour=mu)
    cumulants, gammas = h.cumulants(sensors, phis)
    rho = h.rhos(sensors, phis, policies=pi, behaviour=mu)
    expected = theirs.run(phis, cumulants.astype(np.float32), gammas.astype(np.float32), rho.astype(np.float32))
    np.testing.assert_array_equal(predictions, expected)
    np.testing.assert_array_equal(mine.weights(), theirs.weights())


def test_policies_as_functions_of_the_rows_and_one_value_per_step() -> None:
    sensors, phis, pi, mu, n = stream(50, seed=4)
    h = nx.Horde(3, n, policies={"near": lambda rows: np.where(rows[:, 0] < 0.5, 0.9, 0.1)})
    h.add_sensor(2, gamma=0.8, lambda_=0.5, policy="near")
    rho = h.rhos(sensors, phis, behaviour=np.full(51, 0.5))  # one per row
    np.testing.assert_allclose(rho[:, 0], np.where(sensors[:50, 0] < 0.5, 1.8, 0.2))
    np.testing.assert_array_equal(h.rhos(sensors, phis, behaviour=np.full(50, 0.5)), rho)  # one per step


def test_bad_policies_are_refused_naming_them_and_the_bank_is_unchanged() -> None:
    sensors, phis, pi, mu, n = stream(30, seed=5)
    h = horde(n)
    bank = h.make_bank(alpha=0.02, learner="gtd", beta=0.002)
    before = bank.weights().copy()
    with pytest.raises(ValueError, match="behaviour has no values"):
        h.run(bank, sensors, phis, policies=pi)
    with pytest.raises(ValueError, match="target policy 'never_3' has no values"):
        h.run(bank, sensors, phis, policies={"cautious": pi["cautious"]}, behaviour=mu)
    with pytest.raises(ValueError, match="no target policy named"):
        h.run(bank, sensors, phis, policies={**pi, "bold": pi["cautious"]}, behaviour=mu)
    bad = pi["cautious"].copy()
    bad[7] = 1.5
    with pytest.raises(ValueError, match="target policy 'cautious' is 1.5 at row 7"):
        h.run(bank, sensors, phis, policies={**pi, "cautious": bad}, behaviour=mu)
    zero = mu.copy()
    zero[4] = 0.0
    with pytest.raises(ValueError, match="behaviour's probability is 0 at row 4"):
        h.run(bank, sensors, phis, policies=pi, behaviour=zero)
    with pytest.raises(ValueError, match="behaviour has 12 values"):
        h.run(bank, sensors, phis, policies=pi, behaviour=mu[:12])
    np.testing.assert_array_equal(bank.weights(), before)
    with pytest.raises(ValueError, match="no target policy named 'bold'"):
        h.add_sensor(0, gamma=0.9, lambda_=0.7, policy="bold")
    with pytest.raises(TypeError, match="policy must be"):
        h.add_sensor(0, gamma=0.9, lambda_=0.7, policy=3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="appears twice"):
        nx.Horde(3, n, policies=["a", "a"])
