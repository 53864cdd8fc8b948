"""Every bad input raises ValueError or TypeError with a clear message, and changes nothing."""

import pathlib
from collections.abc import Callable, Mapping
from typing import Any, TypedDict

import numpy as np
import pytest
from numpy.typing import ArrayLike, NDArray

import nexting as nx
from streams import GROUPS, coder, problem

Snapshot = tuple[NDArray[Any], NDArray[Any], NDArray[Any], int]
Trained = tuple[nx.LearnerBank, NDArray[Any], NDArray[np.float64], NDArray[np.float64]]


class BankOptions(TypedDict, total=False):
    alpha: float
    renormalise_below: float
    trace_floor: float


class HordeRunOptions(TypedDict, total=False):
    gammas: Mapping[str, NDArray[Any]]


def snapshot(bank: nx.LearnerBank) -> Snapshot:
    return bank.weights().copy(), bank.predictions.copy(), bank.td_errors.copy(), bank.steps


def assert_unchanged(bank: nx.LearnerBank, before: Snapshot) -> None:
    weights, predictions, errors, steps = before
    np.testing.assert_array_equal(bank.weights(), weights)
    np.testing.assert_array_equal(bank.predictions, predictions)
    np.testing.assert_array_equal(bank.td_errors, errors)
    assert bank.steps == steps


@pytest.fixture
def trained() -> Trained:
    phis, cumulants, gammas, group_of, n = problem(60, seed=9)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02)
    bank.run(phis[:51], cumulants[:50], gammas[:50])
    return bank, phis[50:], cumulants[50:], gammas[50:]


def bad_steps(phis: NDArray[Any], cumulants: NDArray[np.float64], gammas: NDArray[np.float64],
              n: int) -> list[tuple[tuple[ArrayLike, ArrayLike, ArrayLike, ArrayLike | None], type[Exception], str]]:
    p, g = cumulants.shape[1], gammas.shape[1]
    duplicate = phis[0].copy()
    duplicate[1] = duplicate[0]
    nan_r = cumulants[0].copy()
    nan_r[3] = np.nan
    big_gamma = gammas[0].copy()
    big_gamma[4] = 1.5
    wrong_constant = gammas[0].copy()
    wrong_constant[1] = 0.5
    return [
        ((phis[0].astype(float), phis[1], cumulants[0], gammas[0]), TypeError, "integer feature indices"),
        ((np.append(phis[0][:-1], n), phis[1], cumulants[0], gammas[0]), ValueError, f"{n} at position"),
        ((np.append(phis[0][:-1], -1).astype(np.int64), phis[1], cumulants[0], gammas[0]), ValueError, "-1"),
        ((duplicate, phis[1], cumulants[0], gammas[0]), ValueError, "more than once"),
        ((phis[:2], phis[1], cumulants[0], gammas[0]), ValueError, "dimension"),
        ((phis[0], phis[1], cumulants[0][:-1], gammas[0]), ValueError, f"expected {p}"),
        ((phis[0], phis[1], nan_r, gammas[0]), ValueError, "GVF 3 is not finite"),
        ((phis[0], phis[1], cumulants[0], gammas[0][:-1]), ValueError, f"expected {g}"),
        ((phis[0], phis[1], cumulants[0], big_gamma), ValueError, "trace group 4"),
        ((phis[0], phis[1], cumulants[0], wrong_constant), ValueError, "constant gamma 0.95"),
        ((phis[0], phis[1], cumulants[0], None), ValueError, "state-dependent gamma"),
        ((phis[0], phis[1], ["a"] * p, gammas[0]), TypeError, "numeric"),
    ]


def test_bad_steps_raise_and_change_nothing(trained: Trained) -> None:
    bank, phis, cumulants, gammas = trained
    before = snapshot(bank)
    for args, error, message in bad_steps(phis, cumulants, gammas, bank.feature_dimension):
        with pytest.raises(error, match=message):
            bank.step(*args)
        assert_unchanged(bank, before)
    bank.step(phis[0], phis[1], cumulants[0], gammas[0])  # and it still works
    assert bank.steps == before[3] + 1


def test_a_bad_last_row_stops_the_whole_batch(trained: Trained) -> None:
    bank, phis, cumulants, gammas = trained
    before = snapshot(bank)
    bad_phis = phis.copy()
    bad_phis[-1, 0] = bank.feature_dimension + 7
    bad_r = cumulants.copy()
    bad_r[-1, 0] = np.inf
    bad_g = gammas.copy()
    bad_g[-1, 5] = -0.1
    for args, message in [((bad_phis, cumulants, gammas), "out of range"),
                          ((phis, bad_r, gammas), "step 9 is not finite"),
                          ((phis, cumulants, bad_g), "step 9"),
                          ((phis, cumulants[:-1], gammas), "size 9 in dimension 0, expected 10"),
                          ((phis, cumulants, None), "state-dependent")]:
        with pytest.raises(ValueError, match=message):
            bank.run(*args)
        assert_unchanged(bank, before)
    with pytest.raises(ValueError, match="record: index 99 at position 1 is out of range for 36 GVFs"):
        bank.run(phis, cumulants, gammas, record=[0, 99])
    assert_unchanged(bank, before)


def test_bad_bank_parameters(trained: Trained) -> None:
    bank = trained[0]
    n = bank.feature_dimension
    cases: list[tuple[BankOptions, str]] = [(dict(alpha=0.0), "alpha"), (dict(alpha=np.nan), "alpha"),
                                            (dict(alpha=0.1, renormalise_below=1.0), "renormalise_below"),
                                            (dict(alpha=0.1, trace_floor=-1.0), "trace_floor")]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            nx.LearnerBank(n, GROUPS, [0, 1], **kwargs)
    with pytest.raises(ValueError, match="group_of: index 7 at position 1 is out of range for 6 trace groups"):
        nx.LearnerBank(n, GROUPS, [0, 7], alpha=0.1)
    with pytest.raises(ValueError, match="dimension must be"):
        nx.LearnerBank(0, GROUPS, [0], alpha=0.1)
    with pytest.raises(TypeError, match="float32 or float64"):
        nx.LearnerBank(n, GROUPS, [0], alpha=0.1, dtype=np.int32)
    with pytest.raises(ValueError, match="lambda"):
        nx.TraceGroup(None, 1.5)
    with pytest.raises(ValueError, match="gamma"):
        nx.TraceGroup(-0.2, 0.9)
    with pytest.raises(ValueError, match="out of range"):
        bank.weights(len(bank))
    with pytest.raises(ValueError, match="group 99"):
        bank.trace(99)
    with pytest.raises(ValueError, match="threads"):
        bank.threads = 0
    assert bank.threads == 1


def test_tile_coder_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="lo < hi"):
        nx.TileCoder([(1.0, 0.0)], [nx.strip(4, 1, [0])])
    with pytest.raises(ValueError, match="names input 3"):
        nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 1, [3])])
    with pytest.raises(ValueError, match="with itself"):
        nx.TileCoder([(0.0, 1.0)] * 2, [nx.joint(4, 1, [(1, 1)])])
    with pytest.raises(ValueError, match="smaller than"):
        nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 8, [0, 1])], hash_memory=3)
    c = coder()
    c.encode_batch(np.array([[2.0, 0.5, 0.5]]))
    counts = c.clamp_counts.copy()
    assert counts[0] == 1
    with pytest.raises(ValueError, match="x has size 2 in dimension 0, expected 3"):
        c.encode([0.5, 0.5])
    with pytest.raises(ValueError, match="input 1 is not finite"):
        c.encode([0.5, np.nan, 0.5])
    with pytest.raises(ValueError, match="row 1, column 2"):
        c.encode_batch(np.array([[5.0, 0.5, 0.5], [0.5, 0.5, np.inf]]))
    with pytest.raises(TypeError, match="numeric"):
        c.encode(np.array(["a", "b", "c"]))
    np.testing.assert_array_equal(c.clamp_counts, counts)  # nothing was counted by the failed calls


def test_horde_rejects_bad_questions_and_batches() -> None:
    c = coder()
    h = nx.Horde(3, c.dimension, gamma_functions=["g"])
    with pytest.raises(ValueError, match="sensor 3 is out of range"):
        h.add_sensor(3, gamma=0.9, lambda_=0.9)
    with pytest.raises(ValueError, match="no gamma function named 'h'"):
        h.add_sensor(0, gamma="h", lambda_=0.9)
    with pytest.raises(ValueError, match="constant_gamma"):
        h.add_sensor(0, gamma=2.0, lambda_=0.9)
    with pytest.raises(ValueError, match="lambda"):
        h.add_feature(1, gamma=0.5, lambda_=-1.0)
    with pytest.raises(ValueError, match="feature 99999 is out of range"):
        h.add_feature(99999, gamma=0.5, lambda_=0.5)
    with pytest.raises(TypeError, match="integer"):
        h.add_sensor(1.5, gamma=0.5, lambda_=0.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="no signal named 'power'"):
        h.add_signal("power", gamma=0.5, lambda_=0.5)
    assert len(h) == 0
    with pytest.raises(ValueError, match="add questions"):
        h.make_bank(alpha=0.1)
    h.add_sensor(0, gamma="g", lambda_=0.9)
    h.add_feature(4, gamma=0.8, lambda_=0.9)
    bank = h.make_bank(alpha=0.05)
    x = np.random.default_rng(0).uniform(size=(21, 3))
    phis = c.encode_batch(x)
    g = np.full(21, 0.9)
    h.run(bank, x[:11], phis[:11], gammas={"g": g[:11]})
    before = snapshot(bank)
    bad_g = g.copy()
    bad_g[-1] = 1.2
    bad_x = x.copy()
    bad_x[-1, 2] = np.nan
    cases: list[tuple[HordeRunOptions, type[Exception], str]] = [
        (dict(gammas={"g": bad_g}), ValueError, "'g' is 1.2 at row 20"),
        (dict(gammas={"g": g[:-1]}), ValueError, "20 values"),
        (dict(), ValueError, "'g' has no values"),
        (dict(gammas={"g": g, "z": g}), ValueError, "no gamma function named")]
    for kwargs, error, message in cases:
        with pytest.raises(error, match=message):
            h.run(bank, x, phis, **kwargs)
        assert_unchanged(bank, before)
    with pytest.raises(ValueError, match="sensor 2 is not finite at row 20"):
        h.run(bank, bad_x, phis, gammas={"g": g})
    with pytest.raises(ValueError, match="phis has 20 rows"):
        h.run(bank, x, phis[:-1], gammas={"g": g})
    other = nx.LearnerBank(c.dimension, [nx.TraceGroup(0.5, 0.9)], [0, 0], alpha=0.1)
    with pytest.raises(ValueError, match="Horde.run: the bank does not fit this horde: it has 1 trace groups, the questions 2"):
        h.run(other, x, phis, gammas={"g": g})
    with pytest.raises(TypeError, match="bank must be a LearnerBank .*got str"):
        h.run("bank", x, phis, gammas={"g": g})
    assert_unchanged(bank, before)


def test_critterbot_inputs(tmp_path: pathlib.Path, critterbot_log: pathlib.Path) -> None:
    cb = nx.critterbot
    raw = np.full((2, 53), 10.0)
    raw[1, 10] = np.nan
    with pytest.raises(ValueError, match="sensor Light0 is not finite"):
        cb.normalise(raw)
    with pytest.raises(ValueError, match="size 52"):
        cb.normalise(np.zeros(52))

    text = critterbot_log.read_text().splitlines(keepends=True)
    broken = tmp_path / "broken.crtrlog"
    broken.write_text("".join(text[:40] + ["12 not-a-number\n"] + text[40:60]))
    with pytest.raises(ValueError, match=r"broken\.crtrlog:41"):
        cb.read_crtrlog(broken)
    log = cb.read_crtrlog(broken, skip_malformed=True)
    assert log.skipped_lines == 1 and "broken.crtrlog:41" in log.skip_reasons[0]
    with pytest.raises(ValueError, match="cannot open|no such|No such"):
        cb.read_crtrlog(tmp_path / "missing.crtrlog")
    (tmp_path / "empty.crtrlog").write_text("")
    with pytest.raises(ValueError, match="empty"):
        cb.read_crtrlog(tmp_path / "empty.crtrlog")

    with pytest.raises(ValueError, match="no option named 'pen_sise'"):
        cb.PenSimulator(1, {"pen_sise": 3.0})
    with pytest.raises(ValueError, match="pen_size"):
        cb.PenSimulator(1, {"pen_size": -1.0})
    with pytest.raises(TypeError, match="must be a number"):
        cb.PenSimulator(1, {"pen_size": "big"})
    sim = cb.PenSimulator(1)
    sim.run(10)
    state = sim.save_state()
    with pytest.raises(ValueError, match="not a pen_simulator state"):
        sim.restore_state(b"garbage")
    with pytest.raises(ValueError, match="malformed"):
        sim.restore_state(state[: len(state) // 2])
    assert sim.save_state() == state


def test_eval_inputs() -> None:
    ev = nx.eval
    r = np.ones((10, 2))
    with pytest.raises(ValueError, match="not finite"):
        ev.returns(np.array([[1.0, np.nan]]), [0.5, 0.5])
    with pytest.raises(ValueError, match="gamma"):
        ev.returns(r, [0.5, 1.5])
    with pytest.raises(ValueError, match="expected one per GVF"):
        ev.returns(r, [0.5])
    opt = ev.OfflineOptimum(20, 2)
    with pytest.raises(ValueError, match="not finite"):
        opt.add(np.array([[1, 2], [3, 4]]), np.array([[1.0, 2.0], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match="out of range"):
        opt.add(np.array([[1, 2], [3, 40]]), np.ones((2, 2)))
    assert opt.steps == 0
    with pytest.raises(ValueError, match="before any step|no steps|at least one"):
        opt.solve()
    with pytest.raises(ValueError, match="method"):
        opt.solve(method="magic")
    curve = ev.LearningCurve([ev.Discount.constant(0.5)], [0, 0], window=5)
    curve.run(np.zeros((3, 2)), np.full((3, 2), 0.5))
    bad = np.full((4, 2), 0.5)
    bad[-1, 1] = 3.0
    with pytest.raises(ValueError, match="outside its declared range"):
        curve.run(np.zeros((4, 2)), bad)
    assert curve.steps == 3
    with pytest.raises(ValueError, match="constant gamma must be"):
        ev.Discount.constant(1.0)


GARBAGE = [None, "abc", 3.5, [], [[1, 2], [3]], np.zeros((2, 2, 2)), np.array([1 + 2j]), np.array([object()]),
           np.zeros(0), np.array([True, False])]


def test_garbage_never_crashes() -> None:
    """Arbitrary objects in every array argument raise ValueError or TypeError (or are valid), never crash."""
    phis, cumulants, gammas, group_of, n = problem(5, seed=1)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02)
    c = coder()
    h = nx.Horde(3, n)
    h.add_sensor(0, gamma=0.5, lambda_=0.5)
    hbank = h.make_bank(alpha=0.1)
    opt = nx.eval.OfflineOptimum(n, 2)
    calls: list[Callable[[Any], object]] = [
        lambda g: bank.step(g, phis[1], cumulants[0], gammas[0]),
        lambda g: bank.step(phis[0], phis[1], g, gammas[0]),
        lambda g: bank.step(phis[0], phis[1], cumulants[0], g),
        lambda g: bank.run(g, cumulants, gammas),
        lambda g: bank.run(phis, g, gammas),
        lambda g: bank.run(phis, cumulants, g),
        lambda g: bank.run(phis, cumulants, gammas, record=g),
        lambda g: bank.predict(g),
        lambda g: bank.weights(g),
        lambda g: c.encode(g),
        lambda g: c.encode_batch(g),
        lambda g: nx.TileCoder(g, [nx.strip(2, 1, [0])]),
        lambda g: h.run(hbank, g, phis[:2]),
        lambda g: h.run(hbank, np.zeros((2, 3)), g),
        lambda g: nx.critterbot.normalise(g),
        lambda g: nx.critterbot.motor_power(g),
        lambda g: nx.eval.returns(g, [0.5]),
        lambda g: nx.eval.returns(np.ones((3, 1)), g),
        lambda g: opt.add(g, np.ones(2)),
        lambda g: opt.add(phis[0], g),
    ]
    for k, call in enumerate(calls):
        for g in GARBAGE:
            try:
                call(g)
            except (ValueError, TypeError):
                pass
            except Exception as e:  # noqa: BLE001
                pytest.fail(f"call {k} with {g!r} raised {type(e).__name__}: {e}")
    assert bank.steps <= 10  # record=None and record=[] are valid; and the interpreter is still here


def test_negative_and_mistyped_indices_have_clear_messages() -> None:
    with pytest.raises(ValueError, match="group_of: index -1 at position 1 is out of range for 6 trace groups"):
        nx.LearnerBank(10, GROUPS, [0, -1], alpha=0.1)
    with pytest.raises(ValueError, match="group_of: index -2 at position 1 is out of range"):
        nx.eval.returns(np.ones((3, 2)), np.ones((3, 1)) * 0.5, [0, -2])
    bank = nx.LearnerBank(10, GROUPS, [0, 1], alpha=0.1)
    with pytest.raises(TypeError, match="GVF index must be an integer, got str"):
        bank.weights("first")  # type: ignore[arg-type]


def test_divergence_is_reported_with_the_gvf_index() -> None:
    """alpha |phi|^2 far above 2: GVF 1 (cumulant 1) blows up; GVF 0 (cumulant 0) stays at 0."""
    n, k = 40, 10
    bank = nx.LearnerBank(n, [nx.TraceGroup(0.9, 0.0)], [0, 0], alpha=1.5, dtype=np.float32)
    phis = np.array([[(t + j) % n for j in range(k)] for t in range(2001)])
    cumulants = np.tile([0.0, 1.0], (2000, 1))
    with pytest.raises(FloatingPointError, match=r"GVF 1 diverged at step \d+"):
        bank.run(phis, cumulants)
    assert 0 < bank.steps < 2000 and bank.predictions[0] == 0.0


def test_missing_readings_policy() -> None:
    raw = np.full((4, 53), 5.0)
    raw[2, 12] = np.nan
    strict = nx.critterbot.MissingValues()
    with pytest.raises(ValueError, match="sensor Light2 is not finite \\(nan\\) at step 12"):
        strict.apply(raw, first_step=10)
    hold = nx.critterbot.MissingValues("hold")
    raw[1, 12] = 7.0
    fixed = hold.apply(raw)
    assert fixed[2, 12] == 7.0 and np.isnan(raw[2, 12]) and hold.held_counts[12] == 1
    first = np.full((1, 53), np.inf)
    with pytest.raises(ValueError, match="no earlier reading"):
        nx.critterbot.MissingValues("hold").apply(first)
    with pytest.raises(ValueError, match="'error' or 'hold'"):
        nx.critterbot.MissingValues("sometimes")
