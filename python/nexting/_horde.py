"""GVF questions, answered together: nexting.Horde."""

from __future__ import annotations

from typing import Callable, Mapping, Optional, Sequence, Union

import numpy as np

from ._run_result import RunResult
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

    **Off-policy.** A question may ask about a target policy other than the behaviour: declare the policies
    by name (``policies=``) and give a question ``policy="name"``. A policy's values are pi(a_t|s_t), the
    probability it had of taking the action that the behaviour took at row t; the behaviour's own
    probability of it, mu(a_t|s_t), comes as ``behaviour=``. Both come per observation row, as arrays or
    vectorised functions of the sensor rows, like signals; the last row's values are never used and may be
    left out (T values for T + 1 rows). Each trace group then learns with rho_t = pi/mu of its policy
    (questions share a trace only if they share the policy too), by any learner of ``make_bank``::

        h = Horde(53, coder.dimension, policies=["forward"])
        h.add_sensor(10, gamma=0.9, lambda_=0.7, policy="forward")
        bank = h.make_bank(alpha=0.05 / coder.active_count, learner="gtd", beta=0.005 / coder.active_count)
        predictions = h.run(bank, sensors, phis, policies={"forward": pi}, behaviour=mu)
    """

    def __init__(
        self,
        sensor_count: int,
        feature_dimension: int,
        *,
        signals: Union[Sequence[str], Mapping[str, Optional[Callable]], None] = None,
        gamma_functions: Union[Sequence[str], Mapping[str, Optional[Callable]], None] = None,
        policies: Union[Sequence[str], Mapping[str, Optional[Callable]], None] = None,
    ):
        self._signal_sources = _sources(signals)
        self._gamma_sources = _sources(gamma_functions)
        self._policy_sources = _sources(policies)
        super().__init__(
            _count(sensor_count, "sensor_count"), _count(feature_dimension, "feature_dimension"),
            list(self._signal_sources), list(self._gamma_sources), list(self._policy_sources)
        )

    # --- questions -----------------------------------------------------------------------------------
    def add_sensor(self, sensor: int, *, gamma: Union[float, str], lambda_: float, scaled: bool = False,
                   policy: Optional[str] = None) -> int:
        """Predict sensor ``sensor`` of the observation; with ``scaled=True``, the reading as a Pipeline's
        tile coder scales it to [0, 1] (outside a pipeline, the row's value itself); under the declared
        target policy ``policy`` (None: the behaviour's). Returns the GVF index."""
        if not isinstance(scaled, (bool, np.bool_)):
            raise TypeError(f"Horde.add_sensor: scaled must be True or False, got {scaled!r}")
        return self._add("scaled_sensor" if scaled else "sensor", _index(sensor, "sensor"), "", gamma, float(lambda_),
                         _policy(policy))

    def add_feature(self, feature: int, *, gamma: Union[float, str], lambda_: float,
                    policy: Optional[str] = None) -> int:
        """Predict phi(feature), one component of the feature vector. Returns the GVF index."""
        return self._add("feature", _index(feature, "feature"), "", gamma, float(lambda_), _policy(policy))

    def add_signal(self, signal: str, *, gamma: Union[float, str], lambda_: float,
                   policy: Optional[str] = None) -> int:
        """Predict a declared signal (for example the paper's motor power). Returns the GVF index."""
        return self._add("signal", 0, str(signal), gamma, float(lambda_), _policy(policy))

    def subset(self, first: int, last: int) -> "Horde":
        """Questions [first, last) as a horde of their own, with the same declared signals, gamma functions,
        policies and sensor names: GVF first + k is its GVF k, and learns as it does in the whole (a shard
        of a Horde split across processes, nexting.mpi)."""
        first, last = _integer(first, "Horde.subset: first"), _integer(last, "Horde.subset: last")
        if not 0 <= first <= last <= len(self):
            raise ValueError(f"Horde.subset: [{first}, {last}) is out of range for {len(self)} questions")
        out = Horde(self.sensor_count, self.feature_dimension, signals=self._signal_sources,
                    gamma_functions=self._gamma_sources, policies=self._policy_sources)
        out.sensor_names = self.sensor_names
        for q in self.questions[first:last]:
            out._add(q["kind"], q["target"] if q["kind"] != "signal" else 0,
                     q["target"] if q["kind"] == "signal" else "", q["gamma"], q["lambda_"], _policy(q["policy"]))
        return out

    def make_bank(self, dtype=np.float32, *, alpha: float, learner: str = "td", **options):
        """A learner bank for these questions (float32 or float64): their trace groups and group_of, with
        step size ``alpha``, by ``learner`` (see :func:`nexting.LearnerBank` for it and ``options``)."""
        from . import LearnerBank  # the package imports this module first

        if len(self) == 0:
            raise ValueError("horde: add questions before making a bank")
        return LearnerBank(self.feature_dimension, self.trace_groups, self.group_of, alpha=alpha, learner=learner,
                           dtype=dtype, **options)

    # --- learning ------------------------------------------------------------------------------------
    def observation_rows(self, sensors, *, signals: Optional[Mapping[str, Source]] = None,
                         gammas: Optional[Mapping[str, Source]] = None,
                         policies: Optional[Mapping[str, Source]] = None,
                         behaviour: Optional[Source] = None, need_policies: bool = True) -> np.ndarray:
        """The rows the C++ horde reads: [sensors | signals | gamma values | policies | behaviour],
        T x (d + s + g + p + (1 if p)) float64.

        ``sensors`` is used in place when it is already a C-contiguous float64 array and the horde has no
        signals, gamma functions or policies; otherwise it is copied once. With ``need_policies=False``
        (for cumulants, which do not read them) missing policy and behaviour values are filled with 1.
        """
        x = _numbers(sensors, "sensors")
        if x.ndim == 1:
            x = x[np.newaxis, :]
        if x.ndim != 2 or x.shape[1] != self.sensor_count:
            raise ValueError(
                f"sensors must be a T x {self.sensor_count} array (one row per observation), got shape {x.shape}"
            )
        if not self._signal_sources and not self._gamma_sources and not self._policy_sources:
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
        if self._policy_sources:
            given = dict(policies or {})
            unknown = set(given) - set(self._policy_sources)
            if unknown:
                raise ValueError(f"no target policy named {sorted(unknown)!r} (declared: {sorted(self._policy_sources)!r})")
            named = [(f"target policy {name!r}", given.get(name, default), "policies=")
                     for name, default in self._policy_sources.items()]
            for what, source, argument in named + [("behaviour", behaviour, "behaviour=")]:
                if source is None and need_policies:
                    raise ValueError(f"{what} has no values: pass it in {argument} (pi or mu of the action taken, "
                                     "one value per row, or a function of the rows)")
                columns.append(_per_row(source, x, what)[:, np.newaxis])
        return np.ascontiguousarray(np.concatenate(columns, axis=1))

    def run(self, bank, sensors, phis, *, signals: Optional[Mapping[str, Source]] = None,
            gammas: Optional[Mapping[str, Source]] = None, policies: Optional[Mapping[str, Source]] = None,
            behaviour: Optional[Source] = None, record=None) -> np.ndarray:
        """T learning steps of every question, looped in C++ without the GIL.

        ``sensors``: (T+1) x d observations and ``phis``: (T+1) x k their active feature indices (rows
        0 ... T). Step t learns from phi_t to phi_{t+1} with the cumulants and gammas of row t+1. Returns
        the predictions after each step, T x len(record) (row t is v_{t+1}, as ``bank.predictions``
        after step t); ``run_with_td_errors`` also gives the TD errors. ``record`` chooses the GVFs
        (default all). Off-policy, ``policies`` and ``behaviour`` give pi(a_t|s_t) and mu(a_t|s_t) per
        row (see the class). ``bank`` is any learner bank made for this horde (``make_bank``). All input is
        checked first: on error the bank is unchanged.
        """
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas, policies=policies, behaviour=behaviour)
        return self._run(bank, rows, phis, record, False)

    def run_with_td_errors(self, bank, sensors, phis, *, signals: Optional[Mapping[str, Source]] = None,
                           gammas: Optional[Mapping[str, Source]] = None,
                           policies: Optional[Mapping[str, Source]] = None, behaviour: Optional[Source] = None,
                           record=None) -> RunResult:
        """``run``, returning ``RunResult(predictions, td_errors)``, both T x len(record)."""
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas, policies=policies, behaviour=behaviour)
        return self._run(bank, rows, phis, record, True)

    def rhos(self, sensors, phis, *, policies: Optional[Mapping[str, Source]] = None,
             behaviour: Optional[Source] = None, signals: Optional[Mapping[str, Source]] = None,
             gammas: Optional[Mapping[str, Source]] = None) -> np.ndarray:
        """rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group for steps 0 ... T-1 (1 for the on-policy
        groups): T x group_count, exactly as ``run`` feeds the bank (for ``bank.run(..., rhos=)``)."""
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas, policies=policies, behaviour=behaviour)
        return self._rhos_batch(rows, phis)

    def cumulants(self, sensors, phis, *, signals: Optional[Mapping[str, Source]] = None,
                  gammas: Optional[Mapping[str, Source]] = None):
        """(cumulants, next_gammas) for rows 1 ... T: T x P values r_{t+1} and T x group_count values
        gamma_{t+1}, exactly as ``run`` feeds the bank (for returns and offline evaluation)."""
        rows = self.observation_rows(sensors, signals=signals, gammas=gammas, need_policies=False)
        return self._evaluate_batch(rows, phis)

    def evaluate(self, sensors, phi_next, *, signals: Optional[Mapping[str, float]] = None,
                 gammas: Optional[Mapping[str, float]] = None):
        """(cumulants, next_gammas) for one next observation (d sensors) and its phi, for a hand-written
        step loop: ``bank.step(phi, phi_next, *horde.evaluate(x_next, phi_next))``."""
        wrap = lambda d: None if d is None else {k: np.atleast_1d(v) for k, v in d.items()}  # noqa: E731
        rows = self.observation_rows(np.asarray(sensors, dtype=np.float64).reshape(1, -1),
                                     signals=wrap(signals), gammas=wrap(gammas), need_policies=False)
        return self._evaluate(rows[0], phi_next)

    # --- labelled results ----------------------------------------------------------------------------
    _sensor_names: Optional[list] = None

    @property
    def sensor_names(self) -> Optional[list]:
        """Names of the sensors, for ``names``, ``to_pandas`` and ``to_xarray`` (None: "sensor i")."""
        return self._sensor_names

    @sensor_names.setter
    def sensor_names(self, names: Optional[Sequence[str]]) -> None:
        if names is not None:
            names = [str(n) for n in names]
            if len(names) != self.sensor_count:
                raise ValueError(f"Horde.sensor_names: got {len(names)} names for {self.sensor_count} sensors")
        self._sensor_names = names

    def names(self, sensor_names: Optional[Sequence[str]] = None) -> list:
        """A name for each question, in GVF order: what it predicts, its gamma and lambda, and its target
        policy if it has one, e.g. ``"Light0 gamma=0.9875 lambda=0.9"``. Sensors are named by
        ``sensor_names`` (default the horde's ``sensor_names``, else ``"sensor i"``)."""
        sensor_names = self.sensor_names if sensor_names is None else sensor_names
        if sensor_names is not None and len(sensor_names) != self.sensor_count:
            raise ValueError(f"Horde.names: got {len(sensor_names)} sensor names for {self.sensor_count} sensors")

        def target(q) -> str:
            if q["kind"] in ("sensor", "scaled_sensor"):
                name = f"sensor {q['target']}" if sensor_names is None else str(sensor_names[q["target"]])
                return name + (" (scaled)" if q["kind"] == "scaled_sensor" else "")
            if q["kind"] == "feature":
                return f"phi[{q['target']}]"
            return str(q["target"])

        out = []
        for q in self.questions:
            gamma = q["gamma"] if isinstance(q["gamma"], str) else f"{q['gamma']:g}"
            name = f"{target(q)} gamma={gamma} lambda={q['lambda_']:g}"
            out.append(name if q["policy"] is None else f"{name} policy={q['policy']}")
        return out

    def _labels(self, values, record, first_step: int, step_seconds: float, sensor_names):
        values = np.asarray(values)
        if values.ndim != 2:
            raise ValueError(f"Horde: expected a T x GVFs array (as run returns), got {values.ndim} dimensions")
        names = self.names(sensor_names)
        gvfs = list(range(len(self))) if record is None else [int(i) for i in np.asarray(record).reshape(-1)]
        if len(gvfs) != values.shape[1]:
            raise ValueError(f"Horde: the array has {values.shape[1]} columns, but record names {len(gvfs)} GVFs")
        for i in gvfs:
            if not 0 <= i < len(self):
                raise ValueError(f"Horde: record names GVF {i}, but the horde has {len(self)}")
        if not (np.isfinite(step_seconds) and step_seconds > 0):
            raise ValueError(f"Horde: step_seconds must be a finite number > 0, got {step_seconds}")
        steps = np.arange(first_step, first_step + values.shape[0])
        return values, [names[i] for i in gvfs], gvfs, steps, steps * step_seconds

    def to_pandas(self, values, *, record=None, first_step: int = 1, step_seconds: float = 0.1,
                  sensor_names: Optional[Sequence[str]] = None):
        """A ``pandas.DataFrame`` of a T x GVFs array (``run``'s predictions or TD errors): one column per
        GVF, named by ``names``, and an index of the time in seconds of each row (row t is step
        ``first_step + t``: 1 for ``run``'s v_{t+1}). ``record``: the GVFs of the columns, as given to
        ``run``. Needs pandas (an optional dependency)."""
        try:
            import pandas as pd
        except ImportError as error:
            raise ImportError("Horde.to_pandas needs pandas: pip install pandas") from error
        values, columns, _, _, seconds = self._labels(values, record, first_step, step_seconds, sensor_names)
        return pd.DataFrame(values, columns=columns, index=pd.Index(seconds, name="time (s)"))

    def to_xarray(self, values, *, record=None, first_step: int = 1, step_seconds: float = 0.1,
                  sensor_names: Optional[Sequence[str]] = None):
        """The same as an ``xarray.DataArray`` with dimensions (time, gvf): coordinates time (s), step,
        and per GVF its name, index, gamma, lambda and policy. Needs xarray (an optional dependency)."""
        try:
            import xarray as xr
        except ImportError as error:
            raise ImportError("Horde.to_xarray needs xarray: pip install xarray") from error
        values, names, gvfs, steps, seconds = self._labels(values, record, first_step, step_seconds, sensor_names)
        questions = self.questions
        return xr.DataArray(values, dims=("time", "gvf"), coords={
            "time": seconds, "step": ("time", steps), "gvf": names, "index": ("gvf", gvfs),
            "gamma": ("gvf", [str(questions[i]["gamma"]) for i in gvfs]),
            "lambda_": ("gvf", [questions[i]["lambda_"] for i in gvfs]),
            "policy": ("gvf", ["" if questions[i]["policy"] is None else questions[i]["policy"] for i in gvfs]),
        })

    def __repr__(self) -> str:
        return (f"Horde(questions={len(self)}, sensors={self.sensor_count}, features={self.feature_dimension}, "
                f"trace_groups={len(self.trace_groups)}, signals={list(self.signals)}, "
                f"gamma_functions={list(self.gamma_functions)}, policies={list(self.policies)})")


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
    names = [str(name) for name in declared]
    for name in names:
        if names.count(name) > 1:
            raise ValueError(f"Horde: the name {name!r} appears twice")
    return {name: None for name in names}


def _policy(policy) -> str:
    if policy is None:
        return ""
    if not isinstance(policy, str):
        raise TypeError(f"Horde: policy must be a declared target policy's name or None, got {type(policy).__name__}")
    if not policy:
        raise ValueError("Horde: a target policy's name must not be empty (None: the behaviour's own)")
    return policy


def _per_row(source, x: np.ndarray, what: str) -> np.ndarray:
    """A policy's or the behaviour's probabilities, one per row of x; T values for T + 1 rows get a last
    row of 1 (never used: no step leaves the last row). None (not needed) is all 1."""
    if source is None:
        return np.ones(x.shape[0])
    values = source(x) if callable(source) else source
    values = _numbers(values, what).astype(np.float64).reshape(-1)
    if values.shape[0] == x.shape[0] - 1:
        values = np.append(values, 1.0)
    if values.shape[0] != x.shape[0]:
        raise ValueError(f"{what} has {values.shape[0]} values, expected one per observation row ({x.shape[0]}) "
                         f"or one per step ({x.shape[0] - 1})")
    return values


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
