"""The attacks of 2026-12-18 on the Python package: a tiny behaviour probability, corrupted bank
states, a pipeline state restored into a pipeline of other parts, and a bank larger than the machine.

Each test failed before its fix: the batch was learned halfway, the bank took NaN weights, the state
was accepted, or the kernel killed the process.
"""

import struct
from typing import Any

import numpy as np
import pytest

import nexting as nx


def off_policy_horde() -> tuple[nx.TileCoder, nx.Horde]:
    coder = nx.TileCoder(ranges=[(0, 1), (0, 1)], layout=[nx.strip(4, 2, inputs=[0, 1])], seed=0)
    horde = nx.Horde(2, coder.dimension, policies=["forward"])
    horde.add_sensor(0, gamma=0.9, lambda_=0.5, policy="forward")
    return coder, horde


# The smallest μ in (0, 1] of each precision that makes ρ = π/μ overflow it.
TINY_MU = [(np.float32, 1e-300), (np.float64, 5e-324)]


@pytest.mark.parametrize("dtype,mu", TINY_MU)
def test_a_pipeline_batch_whose_rho_overflows_is_refused_before_any_step(dtype: type, mu: float) -> None:
    coder, horde = off_policy_horde()
    pipeline = nx.Pipeline(coder, horde, alpha=0.05, dtype=dtype)
    x = np.random.default_rng(0).uniform(size=(5, 2))
    pipeline.start(x[0])
    before = pipeline.save_state()
    with pytest.raises(ValueError, match=r"rho = pi / mu of target policy 'forward'.*at step 2.*too small"):
        pipeline.run(x[1:], policies={"forward": [1, 1, 1, 1]}, behaviour=[0.5, 0.5, mu, 0.5])
    assert pipeline.steps == 0
    assert pipeline.save_state() == before
    with pytest.raises(ValueError, match=r"rho = pi / mu of target policy 'forward'"):
        pipeline.step(x[1], policies={"forward": 1.0}, behaviour=mu)
    assert pipeline.save_state() == before


@pytest.mark.parametrize("dtype,mu", TINY_MU)
def test_a_horde_batch_whose_rho_overflows_is_refused_before_any_step(dtype: type, mu: float) -> None:
    coder, horde = off_policy_horde()
    bank = horde.make_bank(dtype, alpha=0.05, learner="gtd", beta=0.01)
    x = np.random.default_rng(0).uniform(size=(6, 2))
    phis = coder.encode_batch(x)
    behaviour = np.array([0.5, 0.5, 0.5, mu, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"rho = pi / mu of target policy 'forward'.*at row 3.*too small"):
        horde.run(bank, x, phis, policies={"forward": np.ones(6)}, behaviour=behaviour)
    assert bank.steps == 0
    assert np.all(bank.weights() == 0)
    if dtype == np.float64:  # Horde.rhos gives float64 values
        with pytest.raises(ValueError, match=r"rho = pi / mu"):
            horde.rhos(x, phis, policies={"forward": np.ones(6)}, behaviour=behaviour)


def stepped_bank() -> nx.LearnerBank:
    bank = nx.LearnerBank(8, [nx.TraceGroup(0.5, 0.5)], [0, 0], alpha=0.1, dtype=np.float64)
    bank.step([0, 1], [2, 3], [1.0, 2.0])
    return bank


def with_value_replaced(state: bytes, old: float, new: float) -> bytes:
    """The state with the one float64 equal to `old` replaced by `new`."""
    pattern = struct.pack("<d", old)
    assert state.count(pattern) == 1
    return state.replace(pattern, struct.pack("<d", new))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_a_state_with_a_non_finite_weight_is_refused_and_changes_nothing(bad: float) -> None:
    bank = stepped_bank()
    weights = bank.weights()
    weights[1, 5] = 1234.5678  # a value the state holds once, to find it there
    bank.set_weights(weights)
    state = bank.save_state()
    bank.step([2, 3], [4, 5], [0.5, 0.5])
    before = bank.save_state()
    with pytest.raises(ValueError, match="the weights are not all finite"):
        bank.restore_state(with_value_replaced(state, 1234.5678, bad))
    assert bank.save_state() == before
    bank.restore_state(state)  # the state itself is fine
    assert bank.weights()[1, 5] == 1234.5678


def test_a_state_with_a_non_finite_prediction_is_refused() -> None:
    bank = stepped_bank()
    bank.step([2, 3], [0, 1], [0.5, 0.25])  # back to the features that learned: a prediction of its own
    state = bank.save_state()
    pattern = struct.pack("<d", float(bank.predictions[1]))
    start = 8 + struct.unpack_from("<Q", state, 0)[0]  # past the configuration
    assert state.count(pattern, start) == 1
    at = state.index(pattern, start)
    corrupted = state[:at] + struct.pack("<d", float("nan")) + state[at + 8:]
    with pytest.raises(ValueError, match="the predictions are not all finite"):
        bank.restore_state(corrupted)


def sensor_pipeline(sensor: int = 0, seed: int = 0, ranges: tuple[tuple[float, float], ...] = ((0, 1), (0, 1)),
                    gamma: float = 0.9) -> nx.Pipeline:
    coder = nx.TileCoder(ranges=list(ranges), layout=[nx.strip(4, 2, inputs=[0, 1])], seed=seed)
    horde = nx.Horde(2, coder.dimension)
    horde.add_sensor(sensor, gamma=gamma, lambda_=0.5)
    return nx.Pipeline(coder, horde, alpha=0.05)


@pytest.mark.parametrize("other,part", [
    (dict(sensor=1), "other questions"),
    (dict(seed=5), "another coder"),
    (dict(ranges=((0, 10), (-3, 3))), "another coder"),
])
def test_a_pipeline_state_of_other_parts_is_refused_and_changes_nothing(other: dict[str, Any], part: str) -> None:
    x = np.random.default_rng(0).uniform(size=(20, 2))
    saved = sensor_pipeline()
    saved.start(x[0])
    saved.run(x[1:])
    target = sensor_pipeline(**other)
    target.start(x[0])
    target.run(x[1:5])
    before = target.save_state()
    with pytest.raises(ValueError, match=f"saved by a pipeline with {part}"):
        target.restore_state(saved.save_state())
    assert target.save_state() == before
    same = sensor_pipeline()
    same.restore_state(saved.save_state())  # the same parts still restore
    assert same.steps == saved.steps
    np.testing.assert_array_equal(same.predictions, saved.predictions)


def test_a_bank_larger_than_the_machine_raises_memory_error_instead_of_being_killed() -> None:
    # 64 GVFs over 2^31 features: 550 GB of float32 weights, which the kernel would hand out (overcommit)
    # and then kill the process for filling with zeros
    with pytest.raises(MemoryError, match="more than this machine's .* GB of memory"):
        nx.LearnerBank(2**31, [nx.TraceGroup(0.5, 0.5)], [0] * 64, alpha=0.1)
    bank = nx.LearnerBank(100, [nx.TraceGroup(0.5, 0.5)], [0] * 64, alpha=0.1)  # and the process goes on
    assert len(bank) == 64
