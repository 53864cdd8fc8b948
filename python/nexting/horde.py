"""GVF questions, answered together: nexting.Horde."""

from __future__ import annotations

from typing import Callable, Mapping, Optional, Sequence, Union

import numpy as np

from ._nexting import _Horde

#: A signal or gamma source: values per observation row, or a vectorised function of the sensor rows.
Source = Union[np.ndarray, Sequence[float], Callable[[np.ndarray], np.ndarray]]


class Horde(_Horde):
    """A set of GVF questions over one observation stream and one feature vector.

    Each question names a cumulant, a discount and a lambda:

    - the cumulant r_{t+1}: a sensor of the next observation (``add_sensor``), a component of the next
      feature vector phi_{t+1} (``add_feature``), or a named extra signal (``add_signal``);
    - gamma: a constant in [0, 1], or the name of a state-dependent gamma function (section 6 of the
      paper), whose value gamma_{t+1} is given per observation.

    Signals and gamma functions are declared by name when the horde is made. Their values come as arrays
    with one value per observation row, or from vectorised functions of the T x d sensor array; either
    way they are computed once per batch, never per GVF or per step in Python::

        h = Horde(53, coder.dimension, signals={"power": power_fn}, gamma_functions={"light": gamma_fn})
        h.add_sensor(10, gamma=0.9875, lambda_=0.9)
        h.add_signal("power", gamma="light", lambda_=0.9)
        bank = h.make_bank(alpha=0.1 / coder.active_count)
        predictions = h.run(bank, sensors, phis)

    Questions that share gamma (or gamma function) and lambda share one trace in the bank.
    """

    def __init__(
        self,
        sensor_count: int,
        feature_dimension: int,
        *,
        signals: Union[Sequence[str], Mapping[str, Optional[Callable]], None] = None,
        gamma_functions: Union[Sequence[str], Mapping[str, Optional[Callable]], None] = None,
    ):
        self._signal_sources = _sources(signals)
        self._gamma_sources = _sources(gamma_functions)
        super().__init__(
            _count(sensor_count, "sensor_count"), _count(feature_dimension, "feature_dimension"),
            list(self._signal_sources), list(self._gamma_sources)
        )

    # --- questions -----------------------------------------------------------------------------------
    def add_sensor(self, sensor: int, *, gamma: Union[float, str], lambda_: float, scaled: bool = False) -> int:
        """Predict sensor ``sensor`` of the observation; with ``scaled=True``, the reading as a Pipeline's
        tile coder scales it to [0, 1] (outside a pipeline, the row's value itself). Returns the GVF index."""
        if not isinstance(scaled, (bool, np.bool_)):
            raise TypeError(f"Horde.add_sensor: scaled must be True or False, got {scaled!r}")
        return self._add("scaled_sensor" if scaled else "sensor", _index(sensor, "sensor"), "", gamma, float(lambda_))

    def add_feature(self, feature: int, *, gamma: Union[float, str], lambda_: float) -> int:
        """Predict phi(feature), one component of the feature vector. Returns the GVF index."""
        return self._add("feature", _index(feature, "feature"), "", gamma, float(lambda_))

    def add_signal(self, signal: str, *, gamma: Union[float, str], lambda_: float) -> int:
        """Predict a declared signal (for example the paper's motor power). Returns the GVF index."""
        return self._add("signal", 0, str(signal), gamma, float(lambda_))

    # --- learning ------------------------------------------------------------------------------------
    def observation_rows(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
                         gammas: Optional[Mapping[str, Source]] = None) -> np.ndarray:
        """The rows the C++ horde reads: [sensors | signals | gamma values], T x (d + s + g) float64.

        ``sensors`` is used in place when it is already a C-contiguous float64 array and the horde has no
        signals or gamma functions; otherwise it is copied once.
        """
        x = _numbers(sensors, "sensors")
        if x.ndim == 1:
            x = x[np.newaxis, :]
        if x.ndim != 2 or x.shape[1] != self.sensor_count:
            raise ValueError(
                f"sensors must be a T x {self.sensor_count} array (one row per observation), got shape {x.shape}"
            )
        if not self._signal_sources and not self._gamma_sources:
            return np.ascontiguousarray(x, dtype=np.float64)
        columns = [np.asarray(x, dtype=np.float64)]
        for kind, sources, given in (("signal", self._signal_sources, signals),
                                     ("gamma function", self._gamma_sources, gammas)):
            given = dict(given or {})
            unknown = set(given) - set(sources)
            if unknown:
                raise ValueError(f"no {kind} named {sorted(unknown)!r} (declared: {sorted(sources)!r})")
            for name, default in sources.items():
                source = given.get(name, default)
                if source is None:
                    raise ValueError(f"{kind} {name!r} has no values: pass it in signals=/gammas= "
                                     "(an array, one value per row, or a function of the sensor rows)")
                values = source(x) if callable(source) else source
                values = _numbers(values, f"{kind} {name!r}").astype(np.float64).reshape(-1)
                if values.shape[0] != x.shape[0]:
                    raise ValueError(f"{kind} {name!r} has {values.shape[0]} values, expected one per "
                                     f"observation row ({x.shape[0]})")
                columns.append(values[:, np.newaxis])
        return np.ascontiguousarray(np.concatenate(columns, axis=1))

    def run(self, bank, sensors, phis, *, signals: Optional[Mapping[str, Source]] = None,
            gammas: Optional[Mapping[str, Source]] = None, record=None, td_errors: bool = False):
        """T learning steps of every question, looped in C++ without the GIL.

        ``sensors``: (T+1) x d observations and ``phis``: (T+1) x k their active feature indices (rows
        0 ... T). Step t learns from phi_t to phi_{t+1} with the cumulants and gammas of row t+1. Returns
        the predictions after each step, T x len(record) (row t is v_{t+1}, as ``bank.predictions``
        after step t); with ``td_errors=True`` also the TD errors, as a tuple. ``record`` chooses the
        GVFs (default all). All input is checked first: on error the bank is unchanged.
        """
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas)
        return self._run(bank, rows, phis, record, bool(td_errors))

    def cumulants(self, sensors, phis, *, signals: Optional[Mapping[str, Source]] = None,
                  gammas: Optional[Mapping[str, Source]] = None):
        """(cumulants, next_gammas) for rows 1 ... T: T x P values r_{t+1} and T x group_count values
        gamma_{t+1}, exactly as ``run`` feeds the bank (for returns and offline evaluation)."""
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas)
        return self._evaluate_batch(rows, phis)

    def evaluate(self, sensors, phi_next, *, signals: Optional[Mapping[str, float]] = None,
                 gammas: Optional[Mapping[str, float]] = None):
        """(cumulants, next_gammas) for one next observation (d sensors) and its phi, for a hand-written
        step loop: ``bank.step(phi, phi_next, *horde.evaluate(x_next, phi_next))``."""
        wrap = lambda d: None if d is None else {k: np.atleast_1d(v) for k, v in d.items()}  # noqa: E731
        rows = self.observation_rows(np.asarray(sensors, dtype=np.float64).reshape(1, -1),
                                     signals=wrap(signals), gammas=wrap(gammas))
        return self._evaluate(rows[0], phi_next)

    def __repr__(self) -> str:
        return (f"Horde(questions={len(self)}, sensors={self.sensor_count}, features={self.feature_dimension}, "
                f"trace_groups={len(self.trace_groups)}, signals={list(self.signals)}, "
                f"gamma_functions={list(self.gamma_functions)})")


def _sources(declared) -> dict:
    if declared is None:
        return {}
    if isinstance(declared, str):
        raise TypeError("declare signals and gamma functions as a list of names or a dict name -> function")
    if isinstance(declared, Mapping):
        out = {}
        for name, source in declared.items():
            if source is not None and not callable(source):
                raise TypeError(f"{name!r}: a declared source must be a function of the sensor rows (or None)")
            out[str(name)] = source
        return out
    return {str(name): None for name in declared}


def _numbers(values, what: str) -> np.ndarray:
    """values as an array of real numbers: a complex, text or object array is a TypeError (a complex
    number is never cut to its real part)."""
    a = np.asarray(values)
    if a.dtype.kind not in "iufb":
        raise TypeError(f"{what} must be real numbers, got dtype {a.dtype}")
    return a


def _integer(value, what: str) -> int:
    # A float is never truncated to an integer, and a bool is not a count or an index.
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"Horde: {what} must be an integer, got {type(value).__name__} {value!r}")
    return int(value)


def _index(value, what: str) -> int:
    value = _integer(value, f"{what} index")
    if value < 0:
        raise ValueError(f"Horde: {what} index must be >= 0, got {value}")
    return value


def _count(value, what: str) -> int:
    value = _integer(value, what)
    if value < 0:
        raise ValueError(f"Horde: {what} must be >= 0, got {value}")
    return value
