"""The pen simulator's behaviour for off-policy learning in Python: mu(a|s) of each action, the action
taken and its probability in a batch, forced actions for a target policy's roll-outs, and reseeding."""

import numpy as np
import pytest

import nexting as nx

cb = nx.critterbot


def test_behaviour_probabilities_are_those_of_the_actions_taken() -> None:
    sim = cb.PenSimulator(3)
    names = cb.PenSimulator.action_names()
    assert len(names) == 8 and names[0] == "stop" and names[1] == "forward"
    mu = sim.behaviour_probabilities()
    assert mu.shape == (8,) and mu.sum() == pytest.approx(1.0)
    sensors, actions, taken, probability = sim.run(20000, behaviour=True)
    assert sensors.shape == (20000, 53) and taken.shape == (20000,) and probability.shape == (20000,)
    assert np.all((taken >= 0) & (taken < 8)) and np.all(probability > 0) and np.all(probability <= 1)
    p = cb.PenSimulator.default_options()["random_action_probability"]
    # The rule's action (taken with 1 - p + p/7) on most steps, a random one (p/7) on about 6p/7 of them.
    assert np.mean(np.isclose(probability, p / 7)) == pytest.approx(6 * p / 7, abs=0.006)
    # The same batch without the behaviour's record is the same stream.
    again = cb.PenSimulator(3)
    s2, a2 = again.run(20000)
    np.testing.assert_array_equal(s2, sensors)
    np.testing.assert_array_equal(a2, actions)


def test_a_forced_action_and_a_reseeded_copy() -> None:
    sim = cb.PenSimulator(5)
    sim.run(300)
    state = sim.save_state()
    sim.step(6)
    assert sim.action_index == 6 and cb.PenSimulator.action_names()[6] == "turn_left"
    a, b = cb.PenSimulator(5), cb.PenSimulator(5)
    a.restore_state(state)
    b.restore_state(state)
    a.reseed(11)
    b.reseed(11)
    np.testing.assert_array_equal(a.step(1), b.step(1))
    c = cb.PenSimulator(5)
    c.restore_state(state)
    c.reseed(12)
    assert not np.array_equal(c.step(1), a.step(1))
    for bad in (8, -1, 2.0, "forward"):
        with pytest.raises((ValueError, TypeError)):
            sim.step(bad)
    with pytest.raises((ValueError, TypeError)):
        sim.reseed(-1)
