"""Test streams: a smooth random walk in [0, 1]^3, tile-coded, with mixed trace groups."""

from typing import Any

import numpy as np
from numpy.typing import NDArray

import nexting as nx

# Five traces: gamma = 0; gamma near 1; lambda = 0; and two state-dependent gammas, one sometimes exactly 0.
GROUPS = [nx.TraceGroup(0.0, 0.9), nx.TraceGroup(0.95, 0.9), nx.TraceGroup(0.5, 0.0), nx.TraceGroup(0.99, 0.9),
          nx.TraceGroup(None, 0.9), nx.TraceGroup(None, 0.5)]


def walk(steps: int, seed: int, d: int = 3) -> NDArray[np.float64]:
    rng = np.random.default_rng(seed)
    x = np.empty((steps + 1, d))
    x[0] = rng.uniform(size=d)
    for t in range(steps):
        x[t + 1] = np.clip(x[t] + rng.normal(scale=0.05, size=d), 0.0, 1.0)
    return x


def coder(seed: int = 3) -> nx.TileCoder:
    return nx.TileCoder([(0.0, 1.0)] * 3, [nx.strip(6, 4, [0, 1, 2]), nx.joint(4, 2, [(0, 1), (1, 2)])],
                        seed=seed)


def group_gammas(x_next: NDArray[np.float64]) -> NDArray[np.float64]:
    """gamma_{t+1} of every group for rows of next observations: T x len(GROUPS)."""
    t = x_next.shape[0]
    g = np.empty((t, len(GROUPS)))
    for k, group in enumerate(GROUPS):
        if group.gamma is not None:
            g[:, k] = group.gamma
    g[:, 4] = np.where(x_next[:, 0] > 0.8, 0.1, 0.95)
    g[:, 5] = np.where(x_next[:, 1] < 0.25, 0.0, 0.9)
    return g


Problem = tuple[NDArray[Any], NDArray[np.float64], NDArray[np.float64], list[int], int]


def problem(steps: int, seed: int, copies: int = 2) -> Problem:
    """(phis, cumulants, gammas, group_of, n): 3 cumulants per group and copy, interleaved over groups."""
    x = walk(steps, seed)
    c = coder()
    phis = c.encode_batch(x)
    groups = len(GROUPS)
    p = 3 * groups * copies
    group_of = [i % groups for i in range(p)]
    member = np.zeros((steps, c.dimension), dtype=bool)
    member[np.repeat(np.arange(steps), phis.shape[1]), phis[1:].ravel()] = True
    cumulants = np.empty((steps, p))
    for i in range(p):
        kind = (i // groups) % 3
        scale = 1.0 + 0.25 * (i // (3 * groups))
        if kind == 0:
            cumulants[:, i] = x[1:, 2]
        elif kind == 1:
            cumulants[:, i] = member[:, c.dimension // 3]
        else:
            cumulants[:, i] = 4.0 * x[1:, 0] * x[1:, 1]
        cumulants[:, i] *= scale
    return phis, cumulants, group_gammas(x[1:]), group_of, c.dimension
