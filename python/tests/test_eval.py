"""Returns, the offline optimum and learning curves against numpy."""

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx

ev = nx.eval


def numpy_returns(r: NDArray[np.float64], g: NDArray[np.float64]) -> NDArray[np.float64]:
    """G_t = r_{t+1} + gamma_{t+1} G_{t+1}, G_T = 0; r and g are T x P."""
    out = np.zeros_like(r)
    following = np.zeros(r.shape[1])
    for t in range(len(r) - 1, -1, -1):
        following = r[t] + g[t] * following
        out[t] = following
    return out


def test_returns_with_constant_and_state_dependent_gammas(rng: np.random.Generator) -> None:
    steps = 3000
    r = rng.uniform(size=(steps, 3))
    table = ev.returns(r, [0.0, 0.9, 0.9875])
    expected = numpy_returns(r, np.tile([0.0, 0.9, 0.9875], (steps, 1)))
    np.testing.assert_allclose(table.values, expected, rtol=1e-12)
    # The tail rule: G_t is defined while gamma^(T - t) M / (1 - gamma) <= 1e-3 S (here M ~ S, the range).
    for i, gamma in enumerate([0.0, 0.9, 0.9875]):
        m, s = np.abs(r[:, i]).max(), np.ptp(r[:, i])
        bound = m / (1 - gamma)
        tail = gamma ** (steps - np.arange(steps)) * bound
        undefined = tail > 1e-3 * s
        assert undefined.any() == (gamma > 0)
        expected_until = int(np.argmax(undefined)) if undefined.any() else steps
        assert table.defined_until[i] == expected_until
    assert table.defined_steps == table.defined_until.min()
    gammas = np.where(rng.uniform(size=(steps, 2)) < 0.1, 0.1, 0.95)
    table = ev.returns(r, gammas, [1, 0, 1])
    np.testing.assert_allclose(table.values, numpy_returns(r, gammas[:, [1, 0, 1]]), rtol=1e-12)


def test_returns_of_a_horde_fit_directly(rng: np.random.Generator) -> None:
    c = nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 2, [0, 1])])
    x = rng.uniform(size=(101, 2))
    h = nx.Horde(2, c.dimension, gamma_functions={"g": lambda rows: np.where(rows[:, 0] > 0.5, 0.2, 0.8)})
    h.add_sensor(0, gamma=0.5, lambda_=0.9)
    h.add_sensor(1, gamma="g", lambda_=0.9)
    r, g = h.cumulants(x, c.encode_batch(x))
    np.testing.assert_array_equal(r, x[1:])
    np.testing.assert_array_equal(g[:, 1], np.where(x[1:, 0] > 0.5, 0.2, 0.8))
    table = ev.returns(r, g, h.group_of)
    np.testing.assert_allclose(table.values, numpy_returns(r, g[:, h.group_of]), rtol=1e-12)


def test_offline_optimum_against_numpy_least_squares(rng: np.random.Generator) -> None:
    p, steps = 3, 600
    c = nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(5, 2, [0, 1])], seed=2)
    assert c.dimension == 21
    x = rng.uniform(size=(steps, 2))
    phis = c.encode_batch(x)
    dense = np.zeros((steps, c.dimension))
    dense[np.repeat(np.arange(steps), phis.shape[1]), phis.ravel()] = 1
    g = np.column_stack([x[:, 0], x[:, 0] * x[:, 1], np.sin(3 * x[:, 1])])
    opt = ev.OfflineOptimum(c.dimension, p)
    opt.add(phis[:100], g[:100])
    for t in range(100, steps):
        opt.add(phis[t], g[t])
    assert opt.steps == steps
    exact = opt.solve(method="min_norm")
    theta = np.linalg.lstsq(dense, g, rcond=None)[0]
    np.testing.assert_allclose(exact.weights, theta, atol=1e-9)
    np.testing.assert_allclose(exact.predict(phis), dense @ theta, atol=1e-9)
    ridge = opt.solve(relative_ridge=1e-3)
    gram = dense.T @ dense
    eps = 1e-3 * np.trace(gram) / c.dimension
    assert ridge.ridge == pytest.approx(eps)
    np.testing.assert_allclose(ridge.weights, np.linalg.solve(gram + eps * np.eye(c.dimension), dense.T @ g), rtol=1e-9)
    rmse = np.sqrt(np.mean((dense @ exact.weights - g) ** 2, axis=0))
    np.testing.assert_allclose(opt.training_rmse(exact), rmse, rtol=1e-6)
    assert not exact.weights.flags.writeable


def horizon(gamma: float, width: float = 1.0, magnitude: float = 1.0, tolerance: float = 1e-3) -> int:
    h = 1
    while gamma ** h * magnitude / (1 - gamma) > tolerance * width:
        h += 1
    return h


def test_learning_curve_against_numpy(rng: np.random.Generator) -> None:
    window, steps = 50, 600
    gammas = [0.0, 0.5, 0.8]
    curve = ev.LearningCurve([ev.Discount.constant(g) for g in gammas], [0, 1, 2, 1], window=window)
    v = rng.uniform(size=(steps, 4))
    r = rng.uniform(size=(steps, 4))
    curve.run(v[:100], r[:100])
    for t in range(100, steps):
        curve.run(v[t], r[t])
    per_gvf = [gammas[d] for d in [0, 1, 2, 1]]
    h = [horizon(g) for g in per_gvf]
    np.testing.assert_array_equal(curve.horizons, h)
    # Window k holds the predictions made at t in [kW, (k+1)W); it is finished once the longest horizon
    # has seen all of them.
    windows = (steps - max(h) + 1) // window
    assert curve.window_count == windows
    expected = np.empty((windows, 4))
    for i, (g, hi) in enumerate(zip(per_gvf, h)):
        for k in range(windows):
            in_window = np.arange(k * window, (k + 1) * window)
            truncated = sum(g ** j * r[in_window + j, i] for j in range(hi))
            expected[k, i] = np.sqrt(np.mean((v[in_window, i] - truncated) ** 2))
    np.testing.assert_allclose(curve.rmse, expected, rtol=1e-10)
    np.testing.assert_allclose(curve.normalised_rmse, expected * (1 - np.array(per_gvf)), rtol=1e-10)
    span = 2 * window
    np.testing.assert_allclose(curve.final_rmse(span), np.sqrt(np.mean(expected[-2:] ** 2, axis=0)), rtol=1e-10)


def test_discounts_for_a_horde() -> None:
    groups = [nx.TraceGroup(0.5, 0.9), nx.TraceGroup(None, 0.9)]
    d = ev.discounts_for(groups, 0.95)
    assert d[0] == ev.Discount.constant(0.5) and d[1] == ev.Discount.state_dependent(0.95)
