"""numpy without copies: inputs used in place, results as views that keep the bank alive."""

import gc
import weakref
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx
from streams import GROUPS, problem


BankAndStream = tuple[nx.LearnerBank, NDArray[Any], NDArray[np.float32], NDArray[np.float32]]


@pytest.fixture
def bank_and_stream() -> BankAndStream:
    phis, cumulants, gammas, group_of, n = problem(40, seed=6)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02)
    return bank, phis, cumulants.astype(np.float32), gammas.astype(np.float32)


def test_predictions_and_td_errors_are_live_read_only_views(bank_and_stream: BankAndStream) -> None:
    bank, phis, cumulants, gammas = bank_and_stream
    predictions, errors = bank.predictions, bank.td_errors
    assert np.shares_memory(predictions, bank.predictions)
    assert np.shares_memory(errors, bank.td_errors)
    assert not predictions.flags.writeable and not errors.flags.writeable
    with pytest.raises(ValueError):
        predictions[0] = 1.0
    bank.step(phis[0], phis[1], cumulants[0], gammas[0])
    bank.step(phis[1], phis[2], cumulants[1], gammas[1])
    assert np.any(predictions != 0)  # the same view shows the new values, without being fetched again
    # (predict sums the weights afresh; the step updates v incrementally: equal up to float32 rounding)
    np.testing.assert_allclose(predictions, bank.predict(phis[2]), rtol=1e-5, atol=1e-6)


def test_views_keep_the_bank_alive() -> None:
    phis, cumulants, gammas, group_of, n = problem(40, seed=6)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02)
    bank.run(phis[:11], cumulants[:10], gammas[:10])
    expected = bank.predictions.copy()
    predictions = bank.predictions
    weights = bank.stored_weights
    trace = bank.trace(0)
    alive = weakref.ref(bank)
    del bank
    gc.collect()
    assert alive() is not None  # the views hold it
    np.testing.assert_array_equal(predictions, expected)
    assert np.isfinite(weights).all() and np.isfinite(trace).all()
    del predictions, weights, trace
    gc.collect()
    assert alive() is None  # and let it go with the last view


def test_stored_weights_are_a_read_only_view_and_set_weights_writes_theta(bank_and_stream: BankAndStream) -> None:
    bank, phis, cumulants, gammas = bank_and_stream
    bank.run(phis[:21], cumulants[:20], gammas[:20])
    bank.synchronise()
    w = bank.stored_weights
    assert w.shape == (len(bank), bank.feature_dimension) and w.dtype == np.float32
    assert w.flags.f_contiguous and not w.flags.writeable
    assert np.shares_memory(w, bank.stored_weights)
    with pytest.raises(ValueError):
        w[0, 0] = 1.0
    theta = bank.weights()
    slot = bank.storage_slots[3]
    j = int(phis[20][0])
    before = bank.predict(phis[20])
    theta[3, j] += 1.0  # adds 1 to weight j of GVF 3
    bank.set_weights(theta)
    after = bank.predict(phis[20])
    assert after[3] == pytest.approx(before[3] + 1.0, rel=1e-6)
    np.testing.assert_array_equal(np.delete(after, 3), np.delete(before, 3))
    np.testing.assert_array_equal(bank.weights(), theta)
    assert w[slot, j] == theta[3, j]
    # Learning goes on from the weights set, the same as a bank that had them by learning.
    bank.run(phis[20:31], cumulants[20:30], gammas[20:30])
    assert np.isfinite(bank.predictions).all()


def test_set_weights_refuses_bad_weights_and_changes_nothing(bank_and_stream: BankAndStream) -> None:
    bank, phis, cumulants, gammas = bank_and_stream
    bank.run(phis[:11], cumulants[:10], gammas[:10])
    theta = bank.weights()
    state = bank.save_state()
    bad = theta.copy()
    bad[2, 5] = np.nan
    with pytest.raises(ValueError, match="not finite at row 2, column 5"):
        bank.set_weights(bad)
    with pytest.raises(ValueError):
        bank.set_weights(theta[:, :-1])
    with pytest.raises(TypeError):
        bank.set_weights("weights")
    assert bank.save_state() == state


def test_trace_view_is_read_only_and_float64(bank_and_stream: BankAndStream) -> None:
    bank, phis, cumulants, gammas = bank_and_stream
    bank.run(phis[:6], cumulants[:5], gammas[:5])
    z = bank.trace(1)
    assert z.dtype == np.float64 and z.shape == (bank.feature_dimension,) and not z.flags.writeable
    assert np.shares_memory(z, bank.trace(1))


def test_inputs_of_the_right_dtype_are_not_copied(bank_and_stream: BankAndStream) -> None:
    """A float32 C-contiguous table is read in place; any other layout or dtype is converted once and
    gives the same result."""
    bank, phis, cumulants, gammas = bank_and_stream
    twin = nx.LearnerBank(bank.feature_dimension, GROUPS, [int(g) for g in bank.group_of], alpha=0.02)
    a = bank.run(phis, cumulants, gammas)
    fortran = np.asfortranarray(cumulants.astype(np.float64))
    b = twin.run(phis.astype(np.int64), fortran, gammas.astype(np.float64))
    np.testing.assert_array_equal(a, b)


def test_encode_batch_and_predict_accept_views() -> None:
    c = nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 2, [0, 1])], seed=1)
    x = np.random.default_rng(1).uniform(size=(50, 4))
    strided = x[:, ::2]  # not contiguous: converted once
    np.testing.assert_array_equal(c.encode_batch(strided), c.encode_batch(np.ascontiguousarray(strided)))
    phi = c.encode(x[0, ::2])
    assert phi.dtype == np.uint32 and len(phi) == c.active_count
