"""The composed Horde: nexting.Pipeline."""

from __future__ import annotations

from typing import Mapping, Optional

import numpy as np

from . import _nexting
from ._horde import Horde, Source
from ._run_result import RunResult


class Pipeline:
    """A tile coder, a horde of questions and the learner bank made for them, stepped together: the C++
    ``nexting::pipeline`` class template, instantiated with the runtime coder and questions.

    Each step tile-codes an observation, computes every question's cumulant and gamma, and takes one
    step of all of them by the chosen learner, in C++. The coder tiles the first ``coder.input_count``
    sensors of the horde's rows; questions added with ``add_sensor(..., scaled=True)`` predict a sensor
    as the coder scales it to [0, 1]. The pipeline copies the coder and the questions when it is made::

        p = Pipeline(coder, horde, alpha=0.1 / coder.active_count)
        p.start(sensors[0])
        predictions = p.run(sensors[1:])     # one step per row, looped in C++ without the GIL

    ``learner`` and its options are those of :func:`nexting.LearnerBank` (``"td"``, ``"replacing_td"``,
    ``"true_online_td"``, ``"gtd"`` with ``beta``, ``"tdc"`` with ``beta``).

    **Off-policy.** When the horde declares target policies, every step also takes the probabilities of
    the action that the behaviour took at the current observation: ``policies={name: pi(a_t|s_t)}`` for
    each declared policy and ``behaviour=mu(a_t|s_t)``. ``step`` takes one number each, ``run`` one per
    row (value k belongs to the step that leads to row k). They are values, not functions: a policy
    function declared on the horde is for ``Horde.run``, which has s_t's row at hand::

        p = Pipeline(coder, horde, alpha=0.05 / coder.active_count, learner="gtd", beta=0.005 / coder.active_count)
        p.start(x0)
        p.step(x1, policies={"forward": 1.0}, behaviour=0.8)   # the behaviour went forward at x0
        p.rhos                                                  # rho_t of every trace group

    Bad input raises ValueError or TypeError and leaves the pipeline unchanged.
    """

    def __init__(self, coder: _nexting.TileCoder, horde: Horde, *, alpha: float, learner: str = "td",
                 beta: Optional[float] = None, alpha_bound: bool = False, dtype=np.float32,
                 renormalise_below: float = 0.0, trace_floor: float = 1e-20, follow_changes: bool = True,
                 rebase_every: int = 1000, fold_epochs: int = 8):
        if not isinstance(coder, _nexting.TileCoder):
            raise TypeError(f"Pipeline: coder must be a TileCoder, got {type(coder).__name__}")
        if not isinstance(horde, Horde):
            raise TypeError(f"Pipeline: horde must be a nexting.Horde, got {type(horde).__name__}")
        if not isinstance(learner, str):
            raise TypeError(f"Pipeline: learner must be a name (str), got {type(learner).__name__}")
        from . import LEARNERS  # the package imports this module first

        if learner not in LEARNERS:
            raise ValueError(f"Pipeline: learner must be one of {', '.join(LEARNERS)}, got {learner!r}")
        make = getattr(_nexting, f"_make_pipeline_{learner}")
        self._horde = horde
        self._learner = learner
        self._p = make(coder, horde, dtype, alpha=alpha, beta=beta, alpha_bound=alpha_bound,
                       renormalise_below=renormalise_below, trace_floor=trace_floor, follow_changes=follow_changes,
                       rebase_every=rebase_every, fold_epochs=fold_epochs)

    def _rows(self, sensors, signals, gammas, policies=None, behaviour=None, *, step: bool):
        if not step or not self._horde.policies:
            if policies is not None or behaviour is not None:
                raise ValueError("Pipeline: policies= and behaviour= belong to the steps of a horde with target "
                                 "policies; this horde declares none")
            return self._horde.observation_rows(sensors, signals=signals, gammas=gammas, need_policies=False)
        if policies is not None and not isinstance(policies, Mapping):
            raise TypeError(f"Pipeline: policies must be a dict of target policy name -> pi(a_t|s_t), got "
                            f"{type(policies).__name__}")
        rows = np.shape(sensors)[0] if np.ndim(sensors) == 2 else 1
        given = dict(policies or {})
        for name, value in list(given.items()) + [("behaviour", behaviour)]:
            if callable(value):
                raise TypeError(f"Pipeline: {name!r} must be the probabilities of the actions taken (numbers), not "
                                "a function: a Pipeline step knows pi(a_t|s_t) as a value")
            if value is not None and np.size(value) != rows:
                raise ValueError(f"Pipeline: {name!r} has {np.size(value)} values, expected one per step ({rows})")
        missing = [name for name in self._horde.policies if name not in given]
        if missing or behaviour is None:
            what = f"target policies {missing!r}" if missing else "behaviour="
            raise ValueError(f"Pipeline: this horde has target policies; every step needs {what} (pi and mu of the "
                             "action that the behaviour took at the current observation)")
        return self._horde.observation_rows(sensors, signals=signals, gammas=gammas,
                                            policies={k: np.reshape(v, -1) for k, v in given.items()},
                                            behaviour=np.reshape(behaviour, -1))

    def start(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
              gammas: Optional[Mapping[str, Source]] = None) -> None:
        """The first observation x_0 (d sensors): phi_0 for the first step. Starts again if called again."""
        self._p._start(self._rows(_one(sensors), _one_each(signals), _one_each(gammas), step=False)[0])

    def step(self, sensors, *, signals: Optional[Mapping[str, float]] = None,
             gammas: Optional[Mapping[str, float]] = None, policies: Optional[Mapping[str, float]] = None,
             behaviour: Optional[float] = None) -> None:
        """One step of every question to the next observation (d sensors); off-policy, with pi(a_t|s_t) of
        each target policy and mu(a_t|s_t) of the action taken at the current observation."""
        self._p._step(self._rows(_one(sensors), _one_each(signals), _one_each(gammas), _one_each(policies),
                                 None if behaviour is None else np.atleast_1d(behaviour), step=True)[0])

    def run(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
            gammas: Optional[Mapping[str, Source]] = None, policies: Optional[Mapping[str, Source]] = None,
            behaviour: Optional[Source] = None, record=None) -> np.ndarray:
        """One step per row of ``sensors`` (T x d), after ``start``. Returns the predictions after each
        step, T x len(record) (row t is v_{t+1}, as ``predictions`` after step t); ``run_with_td_errors``
        also gives the TD errors. ``record`` chooses the GVFs (default all). Off-policy, ``policies`` and
        ``behaviour`` give T values each, one per step. Every row is checked first: on error nothing
        changes."""
        rows = self._rows(sensors, signals, gammas, policies, behaviour, step=True)
        return self._p._run(rows, record, False)

    def run_with_td_errors(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
                           gammas: Optional[Mapping[str, Source]] = None,
                           policies: Optional[Mapping[str, Source]] = None, behaviour: Optional[Source] = None,
                           record=None) -> RunResult:
        """``run``, returning ``RunResult(predictions, td_errors)``, both T x len(record)."""
        rows = self._rows(sensors, signals, gammas, policies, behaviour, step=True)
        return self._p._run(rows, record, True)

    def reset(self) -> None:
        """Zero weights and traces, and no current observation: ``start`` comes next."""
        self._p.reset()

    def weights(self, gvf: int) -> np.ndarray:
        """theta of one GVF (n values, a copy)."""
        return self._p.weights(gvf)

    def secondary_weights(self, gvf: int) -> np.ndarray:
        """w of one GVF, the second weight vector of "gtd" and "tdc" (n values, a copy)."""
        if not hasattr(self._p, "secondary_weights"):
            raise TypeError(f"Pipeline: learner {self._learner!r} has no second weight vector (only 'gtd' and 'tdc')")
        return self._p.secondary_weights(gvf)

    def save_state(self) -> bytes:
        """Everything the next step depends on, as bytes."""
        return self._p.save_state()

    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """Restores a ``save_state`` of a pipeline with the same coder, questions and parameters (any
        bytes-like object holding its bytes)."""
        self._p.restore_state(state)

    predictions = property(lambda self: self._p.predictions, doc="v_{t+1} of every GVF after the last step.")
    td_errors = property(lambda self: self._p.td_errors, doc="delta_t of every GVF at the last step.")
    cumulants = property(lambda self: self._p.cumulants, doc="r_{t+1} of every GVF at the last step.")
    rhos = property(lambda self: self._p.rhos, doc="rho_t of every trace group at the last step (1 on-policy).")
    learner = property(lambda self: self._learner, doc="The learner's name, as nexting.LearnerBank takes it.")
    horde = property(lambda self: self._horde, doc="The questions (the Horde this pipeline was made with).")
    features = property(lambda self: self._p.features, doc="The active features of the current phi.")
    scaled = property(lambda self: self._p.scaled, doc="The current observation as the coder scaled it.")
    clamp_counts = property(lambda self: self._p.clamp_counts, doc="Per tiled input, the readings clamped.")
    steps = property(lambda self: self._p.steps, doc="Steps learned since construction or reset.")
    started = property(lambda self: self._p.started, doc="True after start().")
    size = property(lambda self: self._p.size, doc="P, the number of GVFs.")
    dimension = property(lambda self: self._p.dimension, doc="n, the features of phi.")

    def __len__(self) -> int:
        return self.size

    def __repr__(self) -> str:
        return f"Pipeline(learner={self._learner}, gvfs={self.size}, features={self.dimension}, steps={self.steps})"


def _one(sensors):
    return np.asarray(sensors).reshape(1, -1) if np.ndim(sensors) <= 1 else sensors


def _one_each(values):
    if not isinstance(values, Mapping):
        return values  # None, or what the row builder refuses by name
    return {k: v if callable(v) else np.atleast_1d(v) for k, v in values.items()}
