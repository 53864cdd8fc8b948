"""The composed Horde: nexting.Pipeline."""

from __future__ import annotations

from typing import Mapping, Optional

import numpy as np

from . import _nexting
from .horde import Horde, Source


class Pipeline:
    """A tile coder, a horde of questions and the learner bank made for them, stepped together: the C++
    ``nexting::pipeline`` class template, instantiated with the runtime coder and questions.

    Each step tile-codes an observation, computes every question's cumulant and gamma, and takes one
    TD(lambda) step of all of them, in C++. The coder tiles the first ``coder.input_count`` sensors of
    the horde's rows; questions added with ``add_sensor(..., scaled=True)`` predict a sensor as the coder
    scales it to [0, 1]. The pipeline copies the coder and the questions when it is made::

        p = Pipeline(coder, horde, alpha=0.1 / coder.active_count)
        p.start(sensors[0])
        predictions = p.run(sensors[1:])     # one step per row, looped in C++ without the GIL

    Bad input raises ValueError or TypeError and leaves the pipeline unchanged.
    """

    def __init__(self, coder: _nexting.TileCoder, horde: Horde, *, alpha: float, dtype=np.float32,
                 renormalise_below: float = 0.0, trace_floor: float = 1e-20):
        if not isinstance(coder, _nexting.TileCoder):
            raise TypeError(f"Pipeline: coder must be a TileCoder, got {type(coder).__name__}")
        if not isinstance(horde, Horde):
            raise TypeError(f"Pipeline: horde must be a nexting.Horde, got {type(horde).__name__}")
        self._horde = horde
        self._p = _nexting._make_pipeline(coder, horde, dtype, float(alpha), float(renormalise_below),
                                          float(trace_floor))

    def _rows(self, sensors, signals, gammas):
        return self._horde.observation_rows(sensors, signals=signals, gammas=gammas)

    def start(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
              gammas: Optional[Mapping[str, Source]] = None) -> None:
        """The first observation x_0 (d sensors): phi_0 for the first step. Starts again if called again."""
        self._p._start(self._rows(_one(sensors), _one_each(signals), _one_each(gammas))[0])

    def step(self, sensors, *, signals: Optional[Mapping[str, float]] = None,
             gammas: Optional[Mapping[str, float]] = None) -> None:
        """One step of every question to the next observation (d sensors)."""
        self._p._step(self._rows(_one(sensors), _one_each(signals), _one_each(gammas))[0])

    def run(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
            gammas: Optional[Mapping[str, Source]] = None, record=None, td_errors: bool = False):
        """One step per row of ``sensors`` (T x d), after ``start``. Returns the predictions after each
        step, T x len(record) (row t is v_{t+1}, as ``predictions`` after step t); with
        ``td_errors=True`` also the TD errors. ``record`` chooses the GVFs (default all). Every row is
        checked first: on error nothing changes."""
        return self._p._run(self._rows(sensors, signals, gammas), record, bool(td_errors))

    def reset(self) -> None:
        """Zero weights and traces, and no current observation: ``start`` comes next."""
        self._p.reset()

    def weights(self, gvf: int) -> np.ndarray:
        """theta of one GVF (n values, a copy)."""
        return self._p.weights(gvf)

    def save_state(self) -> bytes:
        """Everything the next step depends on, as bytes."""
        return self._p.save_state()

    def restore_state(self, state: bytes) -> None:
        """Restores a ``save_state`` of a pipeline with the same coder, questions and parameters."""
        if not isinstance(state, (bytes, bytearray)):
            raise TypeError(f"Pipeline.restore_state: state must be bytes, got {type(state).__name__}")
        self._p.restore_state(bytes(state))

    predictions = property(lambda self: self._p.predictions, doc="v_{t+1} of every GVF after the last step.")
    cumulants = property(lambda self: self._p.cumulants, doc="r_{t+1} of every GVF at the last step.")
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
        return f"Pipeline(gvfs={self.size}, features={self.dimension}, steps={self.steps})"


def _one(sensors):
    return np.asarray(sensors).reshape(1, -1) if np.ndim(sensors) <= 1 else sensors


def _one_each(values):
    return None if values is None else {k: np.atleast_1d(v) for k, v in values.items()}
