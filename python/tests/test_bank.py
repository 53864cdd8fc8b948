import pathlib
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx
from reference import NumpyTDLambda
from streams import GROUPS, problem

TOLERANCE: dict[type[np.floating[Any]], float] = {np.float32: 1e-4, np.float64: 1e-9}


def relative(a: NDArray[Any], b: NDArray[Any]) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_bank_equals_numpy_td_lambda_on_a_random_stream(dtype: type[np.floating[Any]]) -> None:
    phis, cumulants, gammas, group_of, n = problem(1500, seed=1)
    alpha = 0.1 / phis.shape[1]
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=alpha, dtype=dtype)
    assert bank.dtype == np.dtype(dtype)
    reference = NumpyTDLambda(n, [GROUPS[g].lambda_ for g in group_of], alpha)
    worst_v = worst_delta = 0.0
    v_ref = np.empty((len(cumulants), len(group_of)))
    d_ref = np.empty_like(v_ref)
    for t in range(len(cumulants)):
        bank.step(phis[t], phis[t + 1], cumulants[t].astype(dtype), gammas[t].astype(dtype))
        gamma_per_gvf = gammas[t].astype(dtype).astype(np.float64)[group_of]
        v_ref[t], d_ref[t] = reference.step(phis[t], phis[t + 1], cumulants[t].astype(dtype), gamma_per_gvf)
        worst_v = max(worst_v, np.max(np.abs(bank.predictions - v_ref[t])))
        worst_delta = max(worst_delta, np.max(np.abs(bank.td_errors - d_ref[t])))
    assert worst_v / np.max(np.abs(v_ref)) <= TOLERANCE[dtype]
    assert worst_delta / np.max(np.abs(d_ref)) <= TOLERANCE[dtype]
    assert relative(bank.weights(), reference.theta) <= TOLERANCE[dtype]
    assert bank.steps == len(cumulants)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_run_equals_the_step_loop_exactly(dtype: type[np.floating[Any]]) -> None:
    phis, cumulants, gammas, group_of, n = problem(800, seed=2)
    one = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    batch = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    stepped = np.empty((len(cumulants), len(group_of)), dtype=dtype)
    errors = np.empty_like(stepped)
    for t in range(len(cumulants)):
        one.step(phis[t], phis[t + 1], cumulants[t], gammas[t])
        stepped[t], errors[t] = one.predictions, one.td_errors
    # Two batches, the second continuing the first.
    v1, d1 = batch.run_with_td_errors(phis[:401], cumulants[:400], gammas[:400])
    v2 = batch.run(phis[400:], cumulants[400:], gammas[400:])
    assert v1.dtype == np.dtype(dtype)
    np.testing.assert_array_equal(np.vstack([v1, v2]), stepped)
    np.testing.assert_array_equal(d1, errors[:400])
    np.testing.assert_array_equal(batch.weights(), one.weights())
    record = [5, 0, 17]
    again = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    np.testing.assert_array_equal(again.run(phis, cumulants, gammas, record=record), stepped[:, record])


def test_bank_on_the_critterbot_log_equals_numpy(critterbot_log: pathlib.Path) -> None:
    """The shared log through the whole Python pipeline (reader, normaliser, tile coder, horde with the
    power signal and light gamma), against numpy cumulants and the numpy TD(lambda)."""
    cb = nx.critterbot
    raw = cb.load_log(critterbot_log)  # 499 samples at 10 Hz
    unit = cb.normalise(raw)
    coder = cb.tile_coder(seed=5)
    phis = coder.encode_batch(raw)
    targets = cb.choose_feature_targets(coder.dimension, 5)[:6]
    horde = cb.paper_horde(targets)
    power_gvf = len(horde) - 1  # after 4 x (53 + 6) questions (cb.power_gvf with all 487 targets)
    assert power_gvf == 4 * (53 + 6)
    questions = [cb.sensor_gvf(s, k) for s in (0, 10, 13, 40, 45) for k in range(4)]
    questions += [cb.feature_gvf(f, k) for f in range(6) for k in range(4)] + [power_gvf]
    bank = horde.make_bank(alpha=cb.paper_alpha, dtype=np.float64)
    predictions = horde.run(bank, unit, phis)[:, questions]

    # Cumulants and gammas in numpy, from the paper's definitions.
    nxt = unit[1:]
    steps = len(nxt)
    member = np.zeros((steps, coder.dimension), dtype=bool)
    member[np.repeat(np.arange(steps), phis.shape[1]), phis[1:].ravel()] = True
    power = sum(np.abs(2 * nxt[:, 40 + m] - 1) * nxt[:, 43 + m] for m in range(3))
    light = np.where((nxt[:, 10:14] >= 0.99).any(axis=1), 0.1, 0.95)
    r = np.empty((steps, len(questions)))
    g = np.empty_like(r)
    for column, i in enumerate(questions):
        if i == power_gvf:
            r[:, column], g[:, column] = power, light
        elif i < 4 * 53:
            r[:, column], g[:, column] = nxt[:, i // 4], cb.paper_gammas[i % 4]
        else:
            f, k = divmod(i - 4 * 53, 4)
            r[:, column], g[:, column] = member[:, targets[f]], cb.paper_gammas[k]
    # (The log's light stays below saturation, so gamma is 0.95 throughout; the random stream above
    # covers gammas that switch, and 0.)
    reference = NumpyTDLambda(coder.dimension, [0.9] * len(questions), cb.paper_alpha)
    expected = np.array([reference.step(phis[t], phis[t + 1], r[t], g[t])[0] for t in range(steps)])
    assert relative(predictions, expected) <= 1e-9
    np.testing.assert_allclose(bank.weights(power_gvf), reference.theta[-1], rtol=0, atol=1e-9)


def test_synchronise_makes_the_stored_views_exact() -> None:
    phis, cumulants, gammas, group_of, n = problem(300, seed=4)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=np.float64)
    reference = NumpyTDLambda(n, [GROUPS[g].lambda_ for g in group_of], 0.02)
    for t in range(300):
        bank.step(phis[t], phis[t + 1], cumulants[t], gammas[t])
        reference.step(phis[t], phis[t + 1], cumulants[t], gammas[t][group_of])
    before = bank.predictions.copy()
    bank.synchronise()
    stored = bank.stored_weights
    np.testing.assert_array_equal(stored[bank.storage_slots], bank.weights())
    assert relative(stored[bank.storage_slots], reference.theta) <= 1e-9
    for i, g in enumerate(group_of):
        assert relative(bank.trace(g), reference.trace[i]) <= 1e-9
        assert bank.trace_scale(g) == 1.0
    np.testing.assert_array_equal(bank.predictions, before)  # synchronising changes no prediction


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_save_and_restore_state_continue_bit_for_bit(dtype: type[np.floating[Any]]) -> None:
    phis, cumulants, gammas, group_of, n = problem(600, seed=12)
    whole = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    expected = whole.run(phis, cumulants, gammas)
    first = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    first.run(phis[:301], cumulants[:300], gammas[:300])
    state = first.save_state()
    second = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=dtype)
    second.restore_state(state)
    assert second.steps == 300
    np.testing.assert_array_equal(second.run(phis[300:], cumulants[300:], gammas[300:]), expected[300:])
    with pytest.raises(ValueError, match="truncated"):
        second.restore_state(state[:-5])
    other = nx.LearnerBank(n, GROUPS, group_of, alpha=0.03, dtype=dtype)
    with pytest.raises(ValueError, match="other features, GVFs"):
        other.restore_state(state)
