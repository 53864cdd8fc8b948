"""Offline evaluation: returns G_t (equation 1 and section 6), the least-squares optimum, learning curves."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import _nexting
from ._nexting.eval import Discount, LearningCurve, OfflineOptimum, OfflineSolution, discounts_for

__all__ = ["Discount", "LearningCurve", "OfflineOptimum", "OfflineSolution", "ReturnTable", "discounts_for",
           "returns"]


@dataclass(frozen=True)
class ReturnTable:
    """Returns of P GVFs over a T-step run, and where they are accurate.

    ``values[t, i]`` is G^i_t. The run ends at T, so the last returns miss a tail; ``defined_until[i]``
    is the first step whose return of GVF i misses more than ``tolerance[i]`` (the tail rule of
    include/nexting/eval/returns.hpp), and ``defined_steps`` is the prefix where every return is defined.
    """

    values: np.ndarray
    defined_until: np.ndarray
    bound: np.ndarray
    tolerance: np.ndarray
    defined_steps: int


def returns(cumulants: ArrayLike, gammas: ArrayLike, group_of: ArrayLike | None = None, *,
            relative_tolerance: float = 1e-3) -> ReturnTable:
    """G_t = r_{t+1} + gamma_{t+1} G_{t+1} for every GVF, by the backward recursion in C++.

    ``cumulants``: T x P, row t holds r_{t+1}. ``gammas``: P constants, or a T x G table of gamma_{t+1}
    with ``group_of`` naming each GVF's column (a Horde's ``group_of`` and the gammas of
    ``Horde.cumulants`` fit directly), or a T x P table (one sequence per GVF) without ``group_of``.
    """
    d = _nexting.eval._returns(cumulants, gammas, group_of, float(relative_tolerance))
    return ReturnTable(d["values"], d["defined_until"], d["bound"], d["tolerance"], int(d["defined_steps"]))

