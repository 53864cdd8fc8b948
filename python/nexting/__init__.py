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

import abc as _abc
from typing import Any as _Any
from typing import SupportsIndex as _SupportsIndex
from typing import cast as _cast
from typing import Iterable as _Iterable

import numpy as _np
from numpy.typing import ArrayLike as _ArrayLike
from numpy.typing import DTypeLike as _DTypeLike
from numpy.typing import NDArray as _NDArray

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
from ._horde import Horde
from ._pipeline import Pipeline
from ._run_result import RunResult

__version__: str = _nexting.__version__

__all__ = [
    "Horde",
    "Pipeline",
    "RunResult",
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


#: The learners a LearnerBank can use, by name: (float32 class, float64 class). They come from C++'s one
#: list (nexting/learn/learners.hpp), in its order, so that a learner added there is here too.
LEARNERS: dict[str, tuple[type, type]] = {
    name: (getattr(_nexting, f"{bank_class}Float32"), getattr(_nexting, f"{bank_class}Float64"))
    for name, bank_class, _pipeline_class, _description, _takes_beta in _nexting._learners()
}
# Every learner's bank classes are names of the package (those imported by name above are typed; one
# added to the list since is here too).
for _classes in LEARNERS.values():
    for _class in _classes:
        globals().setdefault(_class.__name__, _class)
        if _class.__name__ not in __all__:
            __all__.append(_class.__name__)


class LearnerBank(_abc.ABC):
    """A learner bank of P = len(group_of) GVFs over ``feature_dimension`` features.

    ``groups`` is a list of :class:`TraceGroup` (one eligibility trace each); GVF i uses
    ``groups[group_of[i]]``. ``alpha`` is the step size (the paper uses 0.1 / active features).
    ``learner`` is one of :data:`LEARNERS`: ``"td"`` (TD(lambda), the paper's), ``"replacing_td"``,
    ``"true_online_td"``, ``"gtd"`` (GTD(lambda)), ``"tdc"`` (every group with lambda = 0) or ``"etd"``
    (emphatic TD(lambda), with interest 1); docs/learners.md has the table. The
    gradient-TD learners also need ``beta``, the step size of their second weight vector.
    ``alpha_bound`` adapts each trace group's step size (Dabney & Barto 2012; "td" and "replacing_td").
    Off-policy, ``step`` and ``run`` take ``rhos``: rho_t of every trace group's target policy.
    ``dtype`` is ``np.float32`` (the default, as fast as the paper needs) or ``np.float64``.
    ``follow_changes`` (every learner) makes a step touch only the weight columns of the features that
    change between phi_t and phi_{t+1}, with the same learning; ``rebase_every`` is the number of steps
    between its rebases, which bound its rounding; ``fold_epochs`` (1 to 64) is how many ended trace
    epochs a feature that left phi may wait before its weights are brought up to date (more: fewer
    background folds; the learning is the same).

    ``LearnerBank(...)`` makes the bank of the learner and dtype asked for, one of the classes in
    :data:`LEARNERS`; each is registered as a subclass, so ``isinstance(bank, nx.LearnerBank)`` holds for
    all of them. The methods below are their common interface, for type checkers.
    """

    # It returns one of the registered C++ classes, not an instance of this one.
    def __new__(  # type: ignore[misc]
        cls,
        feature_dimension: int,
        groups: _Iterable[TraceGroup],
        group_of: _ArrayLike,
        *,
        alpha: float,
        learner: str = "td",
        beta: float | None = None,
        alpha_bound: bool = False,
        dtype: _DTypeLike = _np.float32,
        renormalise_below: float = 0.0,
        trace_floor: float = 1e-20,
        follow_changes: bool = True,
        rebase_every: int = 1000,
        fold_epochs: int = 8,
    ) -> LearnerBank:
        if not isinstance(learner, str):
            raise TypeError(f"LearnerBank: learner must be a name (str), got {type(learner).__name__}")
        if learner not in LEARNERS:
            raise ValueError(f"LearnerBank: learner must be one of {', '.join(LEARNERS)}, got {learner!r}")
        dt = _np.dtype(dtype)
        if dt == _np.float32:
            concrete = LEARNERS[learner][0]
        elif dt == _np.float64:
            concrete = LEARNERS[learner][1]
        else:
            raise TypeError(f"LearnerBank: dtype must be float32 or float64, got {dt}")
        # group_of goes to C++ as given: it checks each index there (never truncating a float).
        return _cast(LearnerBank, concrete(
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
        ))

    # The common interface of the registered classes (each defines them in C++; see their docstrings), for
    # type checkers. Not abstract: a type checker would then refuse LearnerBank(...) itself.
    @property
    def size(self) -> int:
        """P, the number of GVFs."""

    @property
    def dtype(self) -> _np.dtype[_Any]:
        """The numpy dtype of the weights, predictions and TD errors."""

    @property
    def learner(self) -> str:
        """The learner's name, a key of LEARNERS."""

    @property
    def feature_dimension(self) -> int:
        """n, the number of features."""

    @property
    def group_count(self) -> int:
        """The number of trace groups."""

    @property
    def steps(self) -> int:
        """The steps learned so far."""

    @property
    def predictions(self) -> _NDArray[_Any]:
        """v_{t+1} of every GVF after the last step (a read-only view)."""

    @property
    def td_errors(self) -> _NDArray[_Any]:
        """delta_t of every GVF at the last step (a read-only view)."""

    @property
    def groups(self) -> list[TraceGroup]:
        """The trace groups."""

    @property
    def group_of(self) -> _NDArray[_np.int64]:
        """The trace group of each GVF."""

    @property
    def alpha(self) -> float:
        """The step size (the first, where the alpha-bound lowers it: see step_sizes)."""

    @property
    def alpha_bound(self) -> bool:
        """Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012)."""

    @property
    def step_sizes(self) -> _NDArray[_np.float64]:
        """The step size of each trace group now (a new array)."""

    @property
    def renormalise_below(self) -> float:
        """The trace scale below which a trace is folded back into the weights."""

    @property
    def trace_floor(self) -> float:
        """Trace entries below this magnitude are dropped when a trace is renormalised."""

    @property
    def follow_changes(self) -> bool:
        """Whether a step touches only the weight columns of the features that change."""

    @property
    def rebase_every(self) -> int:
        """Steps between the change-following step's rebases."""

    @property
    def fold_epochs(self) -> int:
        """How many ended trace epochs a feature's fold may wait for."""

    @property
    def parked_features(self) -> int:
        """Features whose weight columns the change-following step left untouched."""

    @property
    def threads(self) -> int:
        """Threads for the P-wide work of each step (1 to max_threads())."""

    @threads.setter
    def threads(self, threads: _SupportsIndex) -> None: ...

    @staticmethod
    def max_threads() -> int:
        """The most threads a bank accepts: 256 in a build with OpenMP, else 1."""
        return int(LearnerBankFloat32.max_threads())  # the same for every class of one build

    @property
    def storage_slots(self) -> _NDArray[_np.int64]:
        """The row of stored_weights that holds each GVF."""

    @property
    def stored_weights(self) -> _NDArray[_Any]:
        """A read-only P x n view of the stored weight matrix (theta right after synchronise())."""

    def trace(self, group: _SupportsIndex) -> _NDArray[_Any]:
        """A read-only view of trace group g's stored trace z (the trace is trace_scale(g) * z)."""

    def trace_scale(self, group: _SupportsIndex) -> float:
        """B, the scale of trace group g's stored trace."""

    def synchronise(self) -> None:
        """Folds the lazy trace terms into the stored state; learning is unchanged."""

    def set_weights(self, weights: _ArrayLike) -> None:
        """Sets theta of every GVF (P x n, every value finite); the traces are kept."""

    def __len__(self) -> int:
        """P, the number of GVFs."""

    def step(self, phi: _ArrayLike, phi_next: _ArrayLike, cumulants: _ArrayLike, gammas: _ArrayLike | None = None,
             rhos: _ArrayLike | None = None) -> None:
        """One step from phi_t to phi_{t+1} with the cumulants r_{t+1}."""

    def run(self, phis: _ArrayLike, cumulants: _ArrayLike, gammas: _ArrayLike | None = None,
            rhos: _ArrayLike | None = None, *, record: _ArrayLike | None = None) -> _NDArray[_Any]:
        """T steps over T + 1 rows of phi, in C++: the predictions after each. Ctrl-C stops it at a step
        boundary within about 100 ms; the KeyboardInterrupt's steps_applied and partial_result say how far
        it got and what those steps returned."""

    def run_with_td_errors(self, phis: _ArrayLike, cumulants: _ArrayLike, gammas: _ArrayLike | None = None,
                           rhos: _ArrayLike | None = None, *, record: _ArrayLike | None = None) -> RunResult:
        """run(), returning RunResult(predictions, td_errors)."""

    def predict(self, phi: _ArrayLike) -> _NDArray[_Any]:
        """phi' theta of every GVF, for one phi (P values) or a T x k batch (T x P)."""

    def weights(self, gvf: _SupportsIndex | None = None) -> _NDArray[_Any]:
        """The true weights, of one GVF or all."""

    def save_state(self) -> bytes:
        """Everything a step depends on, as bytes."""

    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """Restores a save_state() of a bank of the same configuration (any bytes-like object)."""

    def reset(self) -> None:
        """Zero weights and traces, as at construction."""


for _classes in LEARNERS.values():
    for _class in _classes:
        LearnerBank.register(_class)
del _classes, _class


from . import critterbot, eval  # noqa: E402  (they use the names above)

del annotations  # the __future__ import's name: not part of the package
