"""nx.Pipeline with every learner and with target policies: bit for bit the coder followed by Horde.run
with the same bank, streamed or batched, through save and restore; and the errors of bad policies."""

from typing import Any, TypedDict

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx


class Options(TypedDict, total=False):
    beta: float


MU = np.array([0.4, 0.3, 0.2, 0.1])  # the behaviour over four actions
TARGETS = {"cautious": np.array([0.5, 0.3, 0.1, 0.1]), "never_3": np.array([0.45, 0.35, 0.2, 0.0])}
OPTIONS: dict[str, Options] = {"td": {}, "replacing_td": {}, "true_online_td": {}, "gtd": {"beta": 0.002},
                               "tdc": {"beta": 0.002}}


# A coder, a horde, the sensors, pi of each target policy and mu.
Setup = tuple[nx.TileCoder, nx.Horde, NDArray[np.float64], dict[str, NDArray[np.float64]],
              NDArray[np.float64]]


def setup(steps: int = 400, seed: int = 4, lambda_: float = 0.7) -> Setup:
    """A coder on three sensors in [0, 1], an off-policy horde over them and a stream: sensors (T+1) x 3,
    and pi and mu of each action the behaviour took (T values)."""
    coder = nx.TileCoder([(0.0, 1.0)] * 3, [nx.strip(6, 4, [0, 1, 2]), nx.joint(4, 3, [(0, 1)])], seed=seed)
    h = nx.Horde(3, coder.dimension, policies=list(TARGETS))
    h.add_sensor(2, gamma=0.9, lambda_=lambda_)  # on-policy
    h.add_sensor(2, gamma=0.9, lambda_=lambda_, policy="cautious")
    h.add_sensor(0, gamma=0.9, lambda_=lambda_, policy="cautious")
    h.add_sensor(1, gamma=0.5, lambda_=lambda_, policy="never_3")
    h.add_feature(3, gamma=0.9, lambda_=lambda_, policy="never_3")
    rng = np.random.default_rng(seed)
    sensors = np.cumsum(rng.normal(0, 0.05, size=(steps + 1, 3)), axis=0) % 1.0
    actions = rng.choice(4, size=steps, p=MU)
    pi = {name: target[actions] for name, target in TARGETS.items()}
    return coder, h, sensors, pi, MU[actions]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("learner", list(OPTIONS))
def test_an_off_policy_pipeline_learns_as_the_coder_then_horde_run(learner: str,
                                                                   dtype: type[np.floating[Any]]) -> None:
    lambda_ = 0.0 if learner == "tdc" else 0.7
    coder, h, sensors, pi, mu = setup(lambda_=lambda_)
    alpha = 0.1 / coder.active_count
    p = nx.Pipeline(coder, h, alpha=alpha, learner=learner, dtype=dtype, **OPTIONS[learner])
    assert p.learner == learner and learner in repr(p)
    p.start(sensors[0])
    predictions, errors = p.run_with_td_errors(sensors[1:], policies=pi, behaviour=mu)

    bank = h.make_bank(dtype, alpha=alpha, learner=learner, **OPTIONS[learner])
    phis = coder.encode_batch(sensors)
    expected, expected_errors = h.run_with_td_errors(bank, sensors, phis, policies=pi, behaviour=mu)
    np.testing.assert_array_equal(predictions, expected)
    np.testing.assert_array_equal(errors, expected_errors)
    rhos = h.rhos(sensors, phis, policies=pi, behaviour=mu)
    np.testing.assert_array_equal(p.rhos, rhos[-1].astype(dtype))
    np.testing.assert_array_equal(p.td_errors, bank.td_errors)
    for i in range(len(p)):
        np.testing.assert_array_equal(p.weights(i), bank.weights(i))
        if learner in ("gtd", "tdc"):
            np.testing.assert_array_equal(p.secondary_weights(i), bank.secondary_weights(i))
    assert (rhos == 0).sum() > 10 and (rhos > 1).sum() > 10  # never_3 cuts its traces; others weigh them up


@pytest.mark.parametrize("learner", ["td", "gtd"])
def test_streamed_steps_and_a_restored_state_continue_as_one_batch(learner: str) -> None:
    coder, h, sensors, pi, mu = setup(steps=300)

    def make() -> nx.Pipeline:
        return nx.Pipeline(coder, h, alpha=0.02, learner=learner, dtype=np.float64, **OPTIONS[learner])

    batch, streamed = make(), make()
    batch.start(sensors[0])
    whole = batch.run(sensors[1:], policies=pi, behaviour=mu)
    streamed.start(sensors[0])
    for t in range(150):
        streamed.step(sensors[t + 1], policies={k: v[t] for k, v in pi.items()}, behaviour=mu[t])
        np.testing.assert_array_equal(streamed.predictions, whole[t])
    resumed = make()
    resumed.restore_state(streamed.save_state())
    rest = resumed.run(sensors[151:], policies={k: v[150:] for k, v in pi.items()}, behaviour=mu[150:])
    np.testing.assert_array_equal(rest, whole[150:])
    assert resumed.steps == 300


def test_bad_policies_and_learner_options_are_named_and_change_nothing() -> None:
    coder, h, sensors, pi, mu = setup(steps=40)
    p = nx.Pipeline(coder, h, alpha=0.02, learner="gtd", beta=0.002)
    p.start(sensors[0])
    p.run(sensors[1:11], policies={k: v[:10] for k, v in pi.items()}, behaviour=mu[:10])
    before = p.save_state()
    x, one_pi = sensors[11], {k: v[10] for k, v in pi.items()}
    with pytest.raises(ValueError, match="every step needs behaviour="):
        p.step(x, policies=one_pi)
    with pytest.raises(ValueError, match=r"target policies \['never_3'\]"):
        p.step(x, policies={"cautious": 0.5}, behaviour=0.4)
    with pytest.raises(ValueError, match="no target policy named"):
        p.step(x, policies={**one_pi, "bold": 0.5}, behaviour=0.4)
    with pytest.raises(ValueError, match="target policy 'cautious' is 1.5"):
        p.step(x, policies={**one_pi, "cautious": 1.5}, behaviour=0.4)
    with pytest.raises(ValueError, match="behaviour's probability is 0 at step 0"):
        p.step(x, policies=one_pi, behaviour=0.0)
    with pytest.raises(ValueError, match="not finite"):
        p.step(x, policies={**one_pi, "never_3": np.nan}, behaviour=0.4)
    with pytest.raises(TypeError, match="not a function"):
        p.step(x, policies={**one_pi, "cautious": lambda rows: 0.5}, behaviour=0.4)  # type: ignore[dict-item]
    with pytest.raises(TypeError, match="must be a dict"):
        p.step(x, policies=[0.5, 0.5], behaviour=0.4)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="real numbers"):
        p.step(x, policies={**one_pi, "cautious": "half"}, behaviour=0.4)  # type: ignore[dict-item]
    with pytest.raises(ValueError, match="'behaviour' has 9 values, expected one per step \\(10\\)"):
        p.run(sensors[11:21], policies={k: v[10:20] for k, v in pi.items()}, behaviour=mu[10:19])
    late = mu[10:20].copy()
    late[7] = 2.0
    with pytest.raises(ValueError, match="at step 7"):  # a batch runs whole or not at all
        p.run(sensors[11:21], policies={k: v[10:20] for k, v in pi.items()}, behaviour=late)
    assert p.save_state() == before
    with pytest.raises(TypeError, match="'td' has no second weight vector"):
        nx.Pipeline(coder, h, alpha=0.02).secondary_weights(0)
    with pytest.raises(ValueError, match="is out of range"):
        p.secondary_weights(99)

    on = nx.Horde(3, coder.dimension)
    on.add_sensor(0, gamma=0.9, lambda_=0.7)
    q = nx.Pipeline(coder, on, alpha=0.02)
    q.start(sensors[0])
    with pytest.raises(ValueError, match="declares none"):
        q.step(sensors[1], behaviour=0.4)
    with pytest.raises(ValueError, match="learner must be one of td, replacing_td"):
        nx.Pipeline(coder, on, alpha=0.02, learner="sarsa")
    with pytest.raises(TypeError, match="learner must be a name"):
        nx.Pipeline(coder, on, alpha=0.02, learner=3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="pass beta"):
        nx.Pipeline(coder, on, alpha=0.02, learner="gtd")
    with pytest.raises(ValueError, match="has none"):
        nx.Pipeline(coder, on, alpha=0.02, beta=0.1)
    with pytest.raises(ValueError, match="fold_epochs must be in"):
        nx.Pipeline(coder, on, alpha=0.02, fold_epochs=0)
    with pytest.raises(ValueError, match="TDC|lambda"):
        nx.Pipeline(coder, h, alpha=0.02, learner="tdc", beta=0.002)  # TDC is lambda = 0 only
    with pytest.raises(TypeError):
        nx.Pipeline(coder, on, alpha=0.02, fold_epochs=2.5)  # type: ignore[arg-type]


def test_fold_epochs_reaches_the_bank_and_does_not_change_learning() -> None:
    coder, h, sensors, pi, mu = setup(steps=500)
    out: list[NDArray[Any]] = []
    for epochs in (1, 8, 64):
        p = nx.Pipeline(coder, h, alpha=0.02, dtype=np.float64, fold_epochs=epochs)
        p.start(sensors[0])
        out.append(p.run(sensors[1:], policies=pi, behaviour=mu))
        bank = h.make_bank(np.float64, alpha=0.02, fold_epochs=epochs)
        assert bank.fold_epochs == epochs
    np.testing.assert_allclose(out[0], out[1], rtol=0, atol=1e-11)
    np.testing.assert_allclose(out[0], out[2], rtol=0, atol=1e-11)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("learner", ["gtd", "tdc"])
def test_a_gradient_pipeline_run_on_the_pen_equals_stepping_one_at_a_time(learner: str,
                                                                          dtype: type[np.floating[Any]]) -> None:
    # The two-weight-vector learners' Pipeline.run is compiled in its own file (pipeline_gradient.cpp): a
    # build whose object of it was made from other headers than the rest (a signal_check of another layout)
    # crashed here, in the batch over the Critterbot coder, while the same steps one at a time learned.
    cb = nx.critterbot
    coder = cb.tile_coder(1)
    lambda_ = 0.0 if learner == "tdc" else 0.9
    h = nx.Horde(cb.sensor_count, coder.dimension)
    for gamma in (0.0, 0.9):
        for sensor in range(0, cb.sensor_count, 4):
            h.add_sensor(sensor, gamma=gamma, lambda_=lambda_, scaled=True)
        h.add_feature(7, gamma=gamma, lambda_=lambda_)
    sim = cb.PenSimulator(1)
    sensors = np.vstack([sim.sensors, sim.run(300)[0]])
    alpha = 0.1 / coder.active_count
    record = [len(h) - 1, 0, 3, 0]

    def make() -> nx.Pipeline:
        p = nx.Pipeline(coder, h, alpha=alpha, learner=learner, beta=0.01 * alpha, dtype=dtype)
        p.start(sensors[0])
        return p

    batch = make()
    predictions, errors = batch.run_with_td_errors(sensors[1:], record=record)
    assert predictions.shape == errors.shape == (300, len(record)) and predictions.dtype == dtype
    again = make()
    np.testing.assert_array_equal(again.run(sensors[1:151], record=record), predictions[:150])
    np.testing.assert_array_equal(again.run(sensors[151:], record=record), predictions[150:])
    streamed = make()
    for t in range(300):
        streamed.step(sensors[t + 1])
        np.testing.assert_array_equal(streamed.predictions[record], predictions[t])
        np.testing.assert_array_equal(streamed.td_errors[record], errors[t])
    assert np.abs(predictions).max() > 0 and batch.steps == streamed.steps == again.steps == 300
    for i in range(len(h)):
        np.testing.assert_array_equal(batch.weights(i), streamed.weights(i))
        np.testing.assert_array_equal(batch.secondary_weights(i), streamed.secondary_weights(i))
