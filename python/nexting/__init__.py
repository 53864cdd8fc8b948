"""nexting: Horde-style parallel predictions, learned online by TD(lambda).

Thousands of general value functions (GVFs) over one tile-coded binary feature vector, learned in C++
with numpy in and out. The pieces, in the order a program uses them:

- ``TileCoder`` (with ``strip`` and ``joint`` tiling specifications) maps observations to the active
  indices of a feature vector phi; ``encode_batch`` does a whole T x d array at once.
- ``Horde`` holds the questions: what to predict (a sensor, a feature or a named signal), over what
  timescale (a constant gamma, or a named state-dependent gamma), with which lambda.
- ``LearnerBank`` (float32 or float64) learns every question by TD(lambda); ``Horde.run`` and
  ``LearnerBank.run`` loop over a batch of steps in C++, without the GIL.
- ``Pipeline`` composes a coder, a horde and their learner bank: each step encodes, computes the
  cumulants and learns, in C++.
- ``nexting.critterbot`` is the paper's robot: sensors, tile coding, its 2160 questions, the ``.crtrlog``
  reader and the pen simulator. ``nexting.eval`` has returns, the offline optimum and learning curves.

See docs/python.md for the guide.
"""

from __future__ import annotations

import numpy as np

from . import _nexting
from ._nexting import (
    LearnerBankFloat32,
    LearnerBankFloat64,
    TileCoder,
    TilingSpec,
    TraceGroup,
    joint,
    strip,
)
from .horde import Horde
from .pipeline import Pipeline

__version__: str = _nexting.__version__

__all__ = [
    "Horde",
    "Pipeline",
    "LearnerBank",
    "LearnerBankFloat32",
    "LearnerBankFloat64",
    "TileCoder",
    "TilingSpec",
    "TraceGroup",
    "joint",
    "strip",
    "critterbot",
    "eval",
]


def LearnerBank(
    feature_dimension: int,
    groups,
    group_of,
    *,
    alpha: float,
    dtype=np.float32,
    renormalise_below: float = 0.0,
    trace_floor: float = 1e-20,
):
    """A learner bank of P = len(group_of) GVFs over ``feature_dimension`` features.

    ``groups`` is a list of :class:`TraceGroup` (one eligibility trace each); GVF i uses
    ``groups[group_of[i]]``. ``alpha`` is the step size (the paper uses 0.1 / active features).
    ``dtype`` is ``np.float32`` (the default, as fast as the paper needs) or ``np.float64``.
    Returns a :class:`LearnerBankFloat32` or :class:`LearnerBankFloat64`.
    """
    dt = np.dtype(dtype)
    if dt == np.float32:
        cls = LearnerBankFloat32
    elif dt == np.float64:
        cls = LearnerBankFloat64
    else:
        raise TypeError(f"LearnerBank: dtype must be float32 or float64, got {dt}")
    # group_of goes to C++ as given: it checks each index there (never truncating a float).
    return cls(
        feature_dimension,
        list(groups),
        group_of,
        alpha=alpha,
        renormalise_below=renormalise_below,
        trace_floor=trace_floor,
    )


from . import critterbot, eval  # noqa: E402  (they use the names above)
