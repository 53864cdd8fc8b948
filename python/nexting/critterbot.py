"""The Critterbot robot of the paper: sensors, tile coding, its 2160 questions, logs and the pen simulator.

The names mirror the C++ adapter (critterbot/include/nexting/critterbot/): ``paper_layout`` and ``tile_coder`` give
the paper's feature vector (n = 6065, 457 active), ``paper_horde`` its 2160 questions plus section 6's
power question, with the same GVF indices as the C++ main job (``sensor_gvf``, ``feature_gvf``,
``power_gvf``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from . import _nexting
from ._nexting import TileCoder
from ._nexting.critterbot import (
    MissingValues,
    PenSimulator,
    choose_feature_targets,
    feature_gvf,
    light_saturation_gamma,
    log_columns,
    measure_ranges,
    motor_power,
    normalise,
    paper_active_count,
    paper_alpha,
    paper_feature_count,
    paper_feature_targets,
    paper_gammas,
    paper_gvf_count,
    paper_lambda,
    paper_layout,
    power_gvf,
    sensor_count,
    sensor_gvf,
    sensor_groups,
    sensor_index,
    sensor_limits,
    sensor_names,
    state_labels,
)
from ._horde import Horde
from ._pipeline import Pipeline

__all__ = [
    "CrtrLog", "LiveObservation", "LiveStream", "MissingValues", "PenSimulator", "ResampledLog", "SensorLog", "choose_feature_targets",
    "feature_gvf", "light_saturation_gamma", "load_log", "log_columns", "measure_ranges", "motor_power", "normalise",
    "paper_active_count", "paper_pipeline", "paper_alpha", "paper_feature_count", "paper_feature_targets", "paper_gammas", "paper_gvf_count",
    "paper_horde", "paper_lambda", "paper_layout", "power_gvf", "read_crtrlog", "resample_10hz",
    "sensor_count", "sensor_groups", "sensor_gvf", "sensor_index", "sensor_limits", "sensor_names",
    "tile_coder", "to_sensors", "connect", "state_labels",
]

#: The names of section 6's signal and gamma function in ``paper_horde``.
POWER_SIGNAL = "power"
LIGHT_GAMMA = "light-saturated"


def tile_coder(seed: int = 0, ranges=None) -> TileCoder:
    """The paper's tile coder: ``paper_layout()`` over the 53 raw readings, each scaled to [0, 1] from its
    range (``sensor_limits`` unless ``ranges``, a 53 x 2 array of (lo, hi), is given), with a bias. Its
    ``clamp_counts`` count the readings outside their ranges."""
    return TileCoder(sensor_limits if ranges is None else ranges, paper_layout(), seed=seed, bias=True)


def paper_horde(feature_targets: Union[Sequence[int], NDArray[Any]], *, with_power: bool = True,
                feature_dimension: int = paper_feature_count) -> Horde:
    """The paper's questions over the sensors scaled to [0, 1] (rows of ``normalise(raw)``): 53 sensors and
    the given features (normally ``choose_feature_targets(n, seed)``, 487 of them), each at the four ``paper_gammas`` with lambda 0.9, in
    the order of ``sensor_gvf`` and ``feature_gvf``; then section 6's power question (``power_gvf``), whose
    signal and gamma are computed from the sensor rows by ``motor_power`` and ``light_saturation_gamma``."""
    horde = Horde(
        sensor_count,
        feature_dimension,
        signals={POWER_SIGNAL: motor_power} if with_power else None,
        gamma_functions={LIGHT_GAMMA: light_saturation_gamma} if with_power else None,
    )
    _add_paper_questions(horde, feature_targets, with_power, scaled=False)
    return horde


def paper_pipeline(seed: int = 0, *, dtype=np.float32, ranges=None, with_power: bool = True) -> Pipeline:
    """The paper's experiment as one :class:`~nexting.Pipeline`, fed the raw readings: ``tile_coder(seed,
    ranges)``, the 2160 questions of ``paper_horde`` on the sensors as that coder scales them (and section
    6's power question, whose signal and gamma come from the scaled rows), and the paper's TD(lambda).
    For the same seed it gives the C++ main job's predictions bit for bit::

        p = cb.paper_pipeline(seed=1)
        p.start(raw[0])
        predictions = p.run(raw[1:], record=[cb.sensor_gvf(10, 3)])
    """
    coder = tile_coder(seed, ranges)
    horde = Horde(
        sensor_count,
        coder.dimension,
        signals={POWER_SIGNAL: lambda raw: np.atleast_1d(motor_power(coder.scale(raw)))} if with_power else None,
        gamma_functions={LIGHT_GAMMA: lambda raw: np.atleast_1d(light_saturation_gamma(coder.scale(raw)))}
        if with_power else None,
    )
    _add_paper_questions(horde, choose_feature_targets(coder.dimension, seed), with_power, scaled=True)
    return Pipeline(coder, horde, alpha=paper_alpha, dtype=dtype)


def _add_paper_questions(horde: Horde, feature_targets, with_power: bool, scaled: bool) -> None:
    horde.sensor_names = list(sensor_names)  # labels for Horde.names, to_pandas and to_xarray
    for s in range(sensor_count):
        for gamma in paper_gammas:
            horde.add_sensor(s, gamma=gamma, lambda_=paper_lambda, scaled=scaled)
    for feature in feature_targets:
        for gamma in paper_gammas:
            horde.add_feature(int(feature), gamma=gamma, lambda_=paper_lambda)
    if with_power:
        horde.add_signal(POWER_SIGNAL, gamma=LIGHT_GAMMA, lambda_=paper_lambda)


@dataclass(frozen=True)
class CrtrLog:
    """A parsed ``.crtrlog``: column names (column 0 is the time in ms) and the rows x columns values."""

    source: str
    columns: List[str]
    values: np.ndarray
    line_numbers: np.ndarray
    skipped_lines: int
    skip_reasons: List[str]

    @property
    def rows(self) -> int:
        """The number of rows kept."""
        return int(self.values.shape[0])

    def column(self, name: str) -> np.ndarray:
        """The values of one column (a view)."""
        try:
            return self.values[:, self.columns.index(name)]
        except ValueError:
            raise ValueError(f"{self.source}: no column {name!r}") from None


@dataclass(frozen=True)
class SensorLog:
    """A log's 53 sensors in raw units, one row per log row; NaN where a reading is missing."""

    source: str
    times: np.ndarray
    values: np.ndarray
    missing: np.ndarray
    #: The file line of each row, for messages (empty: rows are named by index).
    line_numbers: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


@dataclass(frozen=True)
class ResampledLog:
    """Sensors on a uniform 100 ms grid (the last reading in each bin, else the previous sample's). ``times``
    jumps at each gap over ``max_gap_ms`` held with ``long_gaps="hold"``: ``long_gaps`` counts those gaps and
    ``cut_ms`` is the time cut out of them."""

    source: str
    times: np.ndarray
    values: np.ndarray
    held: np.ndarray
    empty_bins: int
    long_gaps: int = 0
    cut_ms: float = 0.0

    def complete_rows(self) -> np.ndarray:
        """The samples from the first one at which every sensor has a reading (as the C++ main job)."""
        finite = np.isfinite(self.values).all(axis=1)
        if not finite.any():
            raise ValueError(f"{self.source}: no 100 ms sample has a reading of every sensor")
        return self.values[int(np.argmax(finite)):]


def read_crtrlog(path, *, skip_malformed: bool = False, max_skip_reasons: int = 20) -> CrtrLog:
    """Reads an RLPark ``.crtrlog`` file. Raises ValueError naming the file and line of the first malformed
    line, unless ``skip_malformed`` (then such lines are skipped and counted)."""
    d = _nexting.critterbot._read_crtrlog(str(path), bool(skip_malformed), max_skip_reasons)
    return CrtrLog(d["source"], list(d["columns"]), d["values"], d["line_numbers"], int(d["skipped_lines"]),
                   list(d["skip_reasons"]))


def to_sensors(log: CrtrLog) -> SensorLog:
    """The 53 sensors of a log, in ``sensor_names`` order (raw units, NaN where missing)."""
    d = _nexting.critterbot._to_sensors(log.source, log.columns, log.values, log.line_numbers)
    return SensorLog(log.source, d["times"], d["values"], d["missing"], d["line_numbers"])


def resample_10hz(log, *, long_gaps: str = "error", max_gap_ms: float = 1000.0) -> ResampledLog:
    """A SensorLog (or a CrtrLog) resampled to the paper's 10 Hz. A gap between two rows longer than
    ``max_gap_ms`` raises ValueError naming the line after it, or with ``long_gaps="hold"`` the readings are
    held across it cut to ``max_gap_ms`` (so a gap of days costs ten samples, not millions)."""
    if isinstance(log, CrtrLog):
        log = to_sensors(log)
    d = _nexting.critterbot._resample_10hz(log.source, log.times, log.values, log.line_numbers, str(long_gaps),
                                           float(max_gap_ms))
    return ResampledLog(log.source, d["times"], d["values"], d["held"], int(d["empty_bins"]), int(d["long_gaps"]),
                        float(d["cut_ms"]))


def load_log(path, *, skip_malformed: bool = False, long_gaps: str = "error") -> np.ndarray:
    """A log's complete 10 Hz samples, T x 53 raw readings: read, map, resample, drop the leading
    samples before every sensor has a reading. What the C++ main job replays with --log (and
    ``long_gaps="hold"`` with --long-gaps hold)."""
    return resample_10hz(read_crtrlog(path, skip_malformed=skip_malformed), long_gaps=long_gaps).complete_rows()



@dataclass
class LiveObservation:
    """One 10 Hz observation of a live robot: the last state drop of its 100 ms step."""

    step: int  #: 0, 1, 2, ... since the stream began
    sensors: np.ndarray  #: the paper's 53 readings (float64, in sensor_names order), as a log row maps them
    fields: dict  #: all 91 fields of the drop by their RLPark label (state_labels), bumps and batteries included


class LiveStream:
    """Observations of a live Critterbot, or pen_server, at 10 Hz: iterate over it (see :func:`connect`)."""

    def __init__(self, stream: "_nexting.critterbot._LiveStream", steps):
        self._stream, self._steps, self._step = stream, steps, 0

    def __iter__(self):
        return self

    def __next__(self) -> LiveObservation:
        if self._steps is not None and self._step >= self._steps:
            raise StopIteration
        sample = self._stream.next()
        if sample is None:  # the robot stayed out of reach for give_up_after
            raise StopIteration
        sensors, fields = sample
        observation = LiveObservation(self._step, sensors, dict(zip(state_labels, fields.tolist())))
        self._step += 1
        return observation

    def send(self, command, mode: str = "wheel_space") -> bool:
        """Sends three commands to the robot (wheel velocities in "wheel_space"): a CritterControlDrop."""
        return self._stream.send(command, mode)

    counters = property(lambda self: self._stream.counters,
                        doc="What the link met: drops, connections, faults, empty 100 ms steps (a new dict).")
    empty_bins = property(lambda self: self._stream.counters["empty_bins"], doc="100 ms steps without a drop, held.")


def connect(host: str = "127.0.0.1", port: int = 2330, *, clock: str = "arrival", steps=None,
            give_up_after: float = 30.0, receive_timeout: float = 1.0, connect_timeout: float = 1.0) -> LiveStream:
    """Connects to a Critterbot, or to pen_server, over the robot's Disco protocol, and yields its
    observations at 10 Hz (:class:`LiveObservation`), resampled from its 100 Hz drops as the log reader
    does. ``clock`` bins the drops by their arrival ("arrival", as RLPark does) or by their own Time slot
    ("drop": pen_server's simulated time, the same steps whatever the timing). The stream ends after
    ``steps`` observations, or when the robot stays out of reach for ``give_up_after`` seconds; faults in
    between are reconnected, skipped and counted (``counters``)::

        for obs in nexting.critterbot.connect("127.0.0.1", 2330, steps=100):
            pipeline.step(obs.sensors)
    """
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0):
        raise ValueError(f"connect: steps must be None or an integer >= 0, got {steps!r}")
    stream = _nexting.critterbot._LiveStream(host, port, clock=clock, connect_timeout=connect_timeout,
                                             receive_timeout=receive_timeout, give_up_after=give_up_after)
    return LiveStream(stream, steps)
