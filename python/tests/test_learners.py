"""Every learner of nx.LearnerBank against its own numpy textbook (reference.py), off-policy with rho per
trace group (sometimes 0, sometimes above 1), through step and run; and their errors."""

import pathlib
from typing import Any, Callable

import numpy as np
import pytest
from numpy.typing import ArrayLike, DTypeLike, NDArray

import nexting as nx
from reference import NumpyEmphaticTD, NumpyGTD, NumpyOffPolicyTD, NumpyReplacingTD, NumpyTDC, NumpyTrueOnlineTD
from streams import GROUPS, problem

TOLERANCE: dict[type[np.floating[Any]], float] = {np.float32: 1e-4, np.float64: 1e-9}
TDC_GROUPS = [nx.TraceGroup(0.0, 0.0), nx.TraceGroup(0.95, 0.0), nx.TraceGroup(0.5, 0.0), nx.TraceGroup(0.99, 0.0),
              nx.TraceGroup(None, 0.0), nx.TraceGroup(None, 0.0)]


def rhos_for(steps: int, groups: int, seed: int) -> NDArray[np.float64]:
    """rho_t of each group: the behaviour picks one of four actions with mu = (0.4, 0.3, 0.2, 0.1); group 0 is
    on-policy, the others follow one of three target policies, one of which never takes action 3."""
    rng = np.random.default_rng(seed)
    mu = np.array([0.4, 0.3, 0.2, 0.1])
    targets = np.array([[0.5, 0.3, 0.1, 0.1], [0.45, 0.35, 0.2, 0.0], [0.25, 0.25, 0.25, 0.25]])
    actions = rng.choice(4, size=steps, p=mu)
    rho = np.ones((steps, groups))
    for g in range(1, groups):
        rho[:, g] = targets[g % 3][actions] / mu[actions]
    return rho


Reference = Callable[[int, ArrayLike, float], NumpyOffPolicyTD]
LEARNERS: dict[str, tuple[list[nx.TraceGroup], Reference, dict[str, bool]]] = {
    "td": (GROUPS, lambda n, lambdas, alpha: NumpyOffPolicyTD(n, lambdas, alpha), {}),
    "replacing_td": (GROUPS, lambda n, lambdas, alpha: NumpyReplacingTD(n, lambdas, alpha), {}),
    "true_online_td": (GROUPS, lambda n, lambdas, alpha: NumpyTrueOnlineTD(n, lambdas, alpha), {}),
    "gtd": (GROUPS, lambda n, lambdas, alpha: NumpyGTD(n, lambdas, alpha, alpha / 10), {"beta": True}),
    "tdc": (TDC_GROUPS, lambda n, lambdas, alpha: NumpyTDC(n, lambdas, alpha, alpha / 10), {"beta": True}),
    "etd": (GROUPS, lambda n, lambdas, alpha: NumpyEmphaticTD(n, lambdas, alpha), {}),
}


def test_every_learner_of_the_list_has_its_numpy_textbook() -> None:
    assert list(LEARNERS) == list(nx.LEARNERS)


def test_the_docs_learner_table_names_every_learner_of_the_list(repo: pathlib.Path) -> None:
    rows = [line for line in (repo / "docs" / "learners.md").read_text().splitlines() if line.startswith("| ")]
    for name, *_ in nx._nexting._learners():
        assert any(f'`"{name}"`' in row for row in rows), f"docs/learners.md's table has no row for {name!r}"


def make(learner: str, n: int, group_of: list[int], alpha: float, dtype: DTypeLike,
         groups: list[nx.TraceGroup] | None = None, follow_changes: bool = True) -> nx.LearnerBank:
    default_groups, _, extra = LEARNERS[learner]
    beta = alpha / 10 if extra.get("beta") else None
    return nx.LearnerBank(n, groups or default_groups, group_of, alpha=alpha, learner=learner, beta=beta, dtype=dtype,
                          follow_changes=follow_changes)


@pytest.mark.parametrize("follow_changes", [True, False], ids=["following", "full_pass"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("learner", list(LEARNERS))
def test_every_learner_equals_its_numpy_textbook_off_policy(learner: str, dtype: type[np.floating[Any]],
                                                            follow_changes: bool) -> None:
    groups, make_reference, _ = LEARNERS[learner]
    phis, cumulants, gammas, group_of, n = problem(1200, seed=5)
    rho = rhos_for(len(cumulants), len(groups), seed=6)
    assert np.mean(rho == 0) > 0.01
    alpha = 0.1 / phis.shape[1]
    bank = make(learner, n, group_of, alpha, dtype, follow_changes=follow_changes)
    assert bank.learner == learner
    assert bank.follow_changes == follow_changes
    reference = make_reference(n, [groups[g].lambda_ for g in group_of], alpha)
    v_ref = np.empty((len(cumulants), len(group_of)))
    v = np.empty_like(v_ref)
    most_parked = 0
    for t in range(len(cumulants)):
        r, g, p = cumulants[t].astype(dtype), gammas[t].astype(dtype), rho[t].astype(dtype)
        bank.step(phis[t], phis[t + 1], r, g, p)
        v[t] = bank.predictions
        most_parked = max(most_parked, bank.parked_features)
        v_ref[t], _ = reference.step(phis[t], phis[t + 1], r.astype(float), g.astype(float)[group_of],
                                     p.astype(float)[group_of])
    # the change-following step parks the features that stay (most of phi's); the full pass none
    assert (most_parked > phis.shape[1] // 2) if follow_changes else (most_parked == 0)
    scale = np.max(np.abs(v_ref))
    assert np.max(np.abs(v - v_ref)) / scale <= TOLERANCE[dtype]
    assert np.max(np.abs(bank.weights() - reference.theta)) / np.max(np.abs(reference.theta)) <= TOLERANCE[dtype]
    if learner in ("gtd", "tdc"):
        assert isinstance(bank, (nx.GTDBankFloat32, nx.GTDBankFloat64, nx.TDCBankFloat32, nx.TDCBankFloat64))
        assert isinstance(reference, NumpyGTD)  # NumpyTDC is one too
        w = bank.secondary_weights()
        assert np.max(np.abs(w - reference.w)) / np.max(np.abs(reference.w)) <= TOLERANCE[dtype]
        np.testing.assert_array_equal(bank.secondary_weights(3), w[3])


@pytest.mark.parametrize("learner", list(LEARNERS))
def test_run_with_rhos_equals_the_step_loop_and_resumes_bit_for_bit(learner: str) -> None:
    groups = LEARNERS[learner][0]
    phis, cumulants, gammas, group_of, n = problem(500, seed=8)
    rho = rhos_for(len(cumulants), len(groups), seed=9).astype(np.float32)
    one = make(learner, n, group_of, 0.02, np.float32)
    looped = np.empty((len(cumulants), len(group_of)), dtype=np.float32)
    for t in range(len(cumulants)):
        one.step(phis[t], phis[t + 1], cumulants[t], gammas[t], rho[t])
        looped[t] = one.predictions
    other = make(learner, n, group_of, 0.02, np.float32)
    other.run(phis[:251], cumulants[:250], gammas[:250], rho[:250])
    resumed = make(learner, n, group_of, 0.02, np.float32)
    resumed.restore_state(other.save_state())
    batch = resumed.run(phis[250:], cumulants[250:], gammas[250:], rho[250:])
    np.testing.assert_array_equal(batch, looped[250:])


def test_the_alpha_bound_lowers_the_step_sizes() -> None:
    phis, cumulants, gammas, group_of, n = problem(300, seed=3)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=1.0, alpha_bound=True)
    assert bank.alpha_bound and list(bank.step_sizes) == [1.0] * len(GROUPS)
    bank.run(phis, cumulants, gammas)
    assert np.all(bank.step_sizes < 1.0) and np.all(bank.step_sizes > 0.0)
    assert np.all(np.isfinite(bank.predictions))


def test_learner_errors_name_what_is_wrong_and_change_nothing() -> None:
    phis, cumulants, gammas, group_of, n = problem(20, seed=4)
    with pytest.raises(ValueError, match="learner must be one of td, replacing_td, true_online_td, gtd, tdc"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, learner="gtd2")
    with pytest.raises(ValueError, match="pass beta"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, learner="gtd")
    with pytest.raises(ValueError, match="beta is the second step size"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, beta=0.01)
    with pytest.raises(ValueError, match="tdc: trace group 0 has lambda 0.9"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, beta=0.01, learner="tdc")
    with pytest.raises(ValueError, match="alpha-bound"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, beta=0.01, learner="gtd", alpha_bound=True)
    with pytest.raises(ValueError, match="beta must be finite and > 0"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, beta=float("nan"), learner="gtd")
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, beta=0.002, learner="gtd")
    bank.run(phis[:11], cumulants[:10], gammas[:10])
    before = bank.save_state()
    good = np.ones(len(GROUPS), dtype=np.float32)
    bad_rhos: list[tuple[ArrayLike, str]] = [(-good, "rho_t of trace group 0 must be a finite number >= 0"),
                                             (np.full(len(GROUPS), np.nan, dtype=np.float32),
                                              "rho_t of trace group 0"),
                                             (good[:2], "rhos"), ("x", "rhos")]
    for bad, message in bad_rhos:
        with pytest.raises((ValueError, TypeError), match=message):
            bank.step(phis[10], phis[11], cumulants[10], gammas[10], bad)
    table = np.ones((9, len(GROUPS)), dtype=np.float32)
    table[5, 2] = -1
    with pytest.raises(ValueError, match="rhos at step 5: .*rho_t of trace group 2"):
        bank.run(phis[10:20], cumulants[10:19], gammas[10:19], table)
    assert bank.save_state() == before
    # rhos without gammas, where every group's gamma is constant
    constant = nx.LearnerBank(n, GROUPS[:4], [i % 4 for i in range(8)], alpha=0.02, learner="true_online_td")
    constant.step(phis[0], phis[1], cumulants[0][:8], rhos=np.ones(4, dtype=np.float32))
    with pytest.raises(ValueError, match="state-dependent gamma; pass"):
        bank.step(phis[10], phis[11], cumulants[10], rhos=good)
    # another learner's state is refused
    td = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02)
    with pytest.raises(ValueError, match="learner or parameters"):
        td.restore_state(before)
    # a Horde runs a bank of any learner; what is not a bank is refused by type, naming it
    horde = nx.Horde(3, n)
    horde.add_sensor(0, gamma=0.9, lambda_=0.9)
    gtd = nx.LearnerBank(n, [nx.TraceGroup(0.9, 0.9)], [0], alpha=0.02, beta=0.002, learner="gtd")
    with pytest.raises(TypeError, match="bank must be a LearnerBank .*got list"):
        horde.run([gtd], np.zeros((3, 3)), phis[:3])
    assert horde.run(gtd, np.zeros((3, 3)), phis[:3]).shape == (2, 1)
    assert gtd.steps == 2
    with pytest.raises(TypeError, match="learner must be a name"):
        nx.LearnerBank(n, GROUPS, group_of, alpha=0.1, learner=3)  # type: ignore[arg-type]
