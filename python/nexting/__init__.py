"""nexting: Horde-style parallel predictions, learned online by TD(lambda).

Thousands of general value functions (GVFs) over one tile-coded binary feature vector, learned in C++
with numpy in and out. The pieces, in the order a program uses them:

- ``TileCoder`` (with ``strip`` and ``joint`` tiling specifications) maps observations to the active
  indices of a feature vector phi; ``encode_batch`` does a whole T x d array at once.
- ``Horde`` holds the questions: what to predict (a sensor, a feature or a named signal), over what
  timescale (a constant gamma, or a named state-dependent gamma), with which lambda.
- ``LearnerBank`` (float32 or float64) learns every question by TD(lambda), or by another learner:
  replacing or dutch (true-online) traces, or off-policy GTD(lambda) and TDC with rho per step;
  ``Horde.run`` and ``LearnerBank.run`` loop over a batch of steps in C++, without the GIL.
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
    GTDBankFloat32,
    GTDBankFloat64,
    LearnerBankFloat32,
    LearnerBankFloat64,
    ReplacingTDBankFloat32,
    ReplacingTDBankFloat64,
    TDCBankFloat32,
    TDCBankFloat64,
    TrueOnlineTDBankFloat32,
    TrueOnlineTDBankFloat64,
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
    "LEARNERS",
    "LearnerBank",
    "LearnerBankFloat32",
    "LearnerBankFloat64",
    "ReplacingTDBankFloat32",
    "ReplacingTDBankFloat64",
    "TrueOnlineTDBankFloat32",
    "TrueOnlineTDBankFloat64",
    "GTDBankFloat32",
    "GTDBankFloat64",
    "TDCBankFloat32",
    "TDCBankFloat64",
    "TileCoder",
    "TilingSpec",
    "TraceGroup",
    "joint",
    "strip",
    "critterbot",
    "eval",
]


#: The learners a LearnerBank can use, by name: (float32 class, float64 class).
LEARNERS = {
    "td": (LearnerBankFloat32, LearnerBankFloat64),
    "replacing_td": (ReplacingTDBankFloat32, ReplacingTDBankFloat64),
    "true_online_td": (TrueOnlineTDBankFloat32, TrueOnlineTDBankFloat64),
    "gtd": (GTDBankFloat32, GTDBankFloat64),
    "tdc": (TDCBankFloat32, TDCBankFloat64),
}


def LearnerBank(
    feature_dimension: int,
    groups,
    group_of,
    *,
    alpha: float,
    learner: str = "td",
    beta: float | None = None,
    alpha_bound: bool = False,
    dtype=np.float32,
    renormalise_below: float = 0.0,
    trace_floor: float = 1e-20,
    follow_changes: bool = True,
    rebase_every: int = 1000,
    fold_epochs: int = 8,
):
    """A learner bank of P = len(group_of) GVFs over ``feature_dimension`` features.

    ``groups`` is a list of :class:`TraceGroup` (one eligibility trace each); GVF i uses
    ``groups[group_of[i]]``. ``alpha`` is the step size (the paper uses 0.1 / active features).
    ``learner`` is one of :data:`LEARNERS`: ``"td"`` (TD(lambda), the paper's), ``"replacing_td"``,
    ``"true_online_td"``, ``"gtd"`` (GTD(lambda)) or ``"tdc"`` (every group with lambda = 0); the
    gradient-TD learners also need ``beta``, the step size of their second weight vector.
    ``alpha_bound`` adapts each trace group's step size (Dabney & Barto 2012; "td" and "replacing_td").
    Off-policy, ``step`` and ``run`` take ``rhos``: rho_t of every trace group's target policy.
    ``dtype`` is ``np.float32`` (the default, as fast as the paper needs) or ``np.float64``.
    ``follow_changes`` (every learner) makes a step touch only the weight columns of the features that
    change between phi_t and phi_{t+1}, with the same learning; ``rebase_every`` is the number of steps
    between its rebases, which bound its rounding; ``fold_epochs`` (1 to 64) is how many ended trace
    epochs a feature that left phi may wait before its weights are brought up to date (more: fewer
    background folds; the learning is the same).
    """
    if not isinstance(learner, str):
        raise TypeError(f"LearnerBank: learner must be a name (str), got {type(learner).__name__}")
    if learner not in LEARNERS:
        raise ValueError(f"LearnerBank: learner must be one of {', '.join(LEARNERS)}, got {learner!r}")
    dt = np.dtype(dtype)
    if dt == np.float32:
        cls = LEARNERS[learner][0]
    elif dt == np.float64:
        cls = LEARNERS[learner][1]
    else:
        raise TypeError(f"LearnerBank: dtype must be float32 or float64, got {dt}")
    # group_of goes to C++ as given: it checks each index there (never truncating a float).
    return cls(
        feature_dimension,
        list(groups),
        group_of,
        alpha=alpha,
        beta=beta,
        alpha_bound=alpha_bound,
        renormalise_below=renormalise_below,
        trace_floor=trace_floor,
        follow_changes=follow_changes,
        rebase_every=rebase_every,
        fold_epochs=fold_epochs,
    )


from . import critterbot, eval  # noqa: E402  (they use the names above)
