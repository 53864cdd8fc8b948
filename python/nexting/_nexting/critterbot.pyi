"""
The Critterbot robot of the paper: its sensors, tile coding, questions, .crtrlog logs and the pen simulator.
"""
from __future__ import annotations
import collections.abc
import nexting._nexting
import numpy
import numpy.typing
import typing
__all__: list[str] = ['MissingValues', 'PenSimulator', 'choose_feature_targets', 'default_port', 'feature_gvf', 'light_saturation_gamma', 'log_columns', 'measure_ranges', 'motor_power', 'normalise', 'paper_active_count', 'paper_alpha', 'paper_feature_count', 'paper_feature_targets', 'paper_gammas', 'paper_gvf_count', 'paper_lambda', 'paper_layout', 'power_gvf', 'sensor_count', 'sensor_groups', 'sensor_gvf', 'sensor_index', 'sensor_limits', 'sensor_names', 'state_labels']
class MissingValues:
    """
    What to do with NaN or infinite raw readings: policy 'error' (raise, naming the sensor and the step) or 'hold' (keep the sensor's last finite reading, and count it).
    """
    def __init__(self, policy: str = 'error') -> None:
        ...
    def apply(self, raw: numpy.typing.ArrayLike, first_step: typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float64]:
        """
        The readings (53, or T x 53, row t being step first_step + t) with the policy applied: a new array.
        """
    @property
    def held_counts(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        Per sensor, how many readings were held.
        """
    @property
    def policy(self) -> str:
        """
        'error' or 'hold'.
        """
class PenSimulator:
    """
    The synthetic pen: a Critterbot following the walls of a 2 m pen with a lamp, under the paper's wall-following policy, giving the 53 raw sensor readings every 100 ms.
    """
    @staticmethod
    def action_names() -> list[str]:
        """
        The actions, in the order of their indices.
        """
    @staticmethod
    def default_options() -> dict:
        """
        Every option and its default (lengths in m, times in s, sensor values in raw units).
        """
    def __init__(self, seed: typing.SupportsIndex = 0, options: dict = {}) -> None:
        """
        seed: the random generator. options: a dict overriding any of PenSimulator.default_options().
        """
    def __repr__(self) -> str:
        ...
    def behaviour_probabilities(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        mu(a|s) of each action at the coming step (8 values summing to 1): stop for certain while the motors cool, otherwise the wall-following rule's action with 1 - p and each moving action with p/7.
        """
    def reseed(self, seed: typing.SupportsIndex) -> None:
        """
        Restarts the random numbers from seed, keeping the state: a copy (restore_state of save_state) then continues from the same state with fresh noise.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (any bytes-like object); raises ValueError, leaving the simulator unchanged, for a malformed state or one saved with other options.
        """
    def run(self, steps: typing.SupportsIndex, *, behaviour: bool = False) -> tuple:
        """
        `steps` steps in C++ without the GIL: (sensors, actions), steps x 53 raw readings after each step and steps x 3 wheel commands that led to them. With behaviour=True also the index of each action taken and its probability mu(a_t|s_t) under the behaviour (for off-policy rho = pi / mu).
        """
    def save_state(self) -> bytes:
        """
        Everything needed to continue bit-identically (bytes).
        """
    def step(self, action: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Advances 100 ms and returns the new raw sensor vector (53 values, a new array). action: take this action (an index of PenSimulator.action_names) instead of the behaviour's choice, as a target policy's roll-out does.
        """
    @property
    def action(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The wheel commands of the latest step (3 values in [-25, 25]).
        """
    @property
    def action_index(self) -> int:
        """
        The index of the action the latest step took (see action_names).
        """
    @property
    def cooling(self) -> bool:
        """
        Whether the motors are stopped to cool.
        """
    @property
    def options(self) -> dict:
        """
        This simulator's options (a new dict).
        """
    @property
    def pose(self) -> tuple[float, float, float]:
        """
        The true pose (x m, y m, heading rad).
        """
    @property
    def sensors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The latest raw readings (53 values, a copy); before any step, the initial ones.
        """
    @property
    def steps(self) -> int:
        """
        Steps taken so far.
        """
class _LiveStream:
    """
    The C++ part of nexting.critterbot.LiveStream; use connect().
    """
    def __init__(self, host: str = '127.0.0.1', port: typing.SupportsInt | typing.SupportsIndex = 2330, *, clock: str = 'arrival', connect_timeout: typing.SupportsFloat | typing.SupportsIndex = 1.0, receive_timeout: typing.SupportsFloat | typing.SupportsIndex = 1.0, give_up_after: typing.SupportsFloat | typing.SupportsIndex = 30.0) -> None:
        ...
    def next(self) -> typing.Any:
        """
        The next 10 Hz sample as (sensors, fields): the 53 readings (float64) and the 91 fields of state_labels (int64) of the last drop of its 100 ms step; None once give_up_after passes without a drop.
        """
    def send(self, command: typing.Any, mode: str = 'wheel_space') -> bool:
        """
        Sends a CritterControlDrop with three commands (wheel velocities in wheel_space). False when not connected (the next next() reconnects).
        """
    @property
    def connected(self) -> bool:
        """
        Whether a connection is open now.
        """
    @property
    def counters(self) -> dict:
        """
        What the link met: drops, connections, faults, 100 ms steps without a drop (held), new grids, -1 readings taken as missing, samples skipped before every sensor had a reading (a new dict).
        """
def _read_crtrlog(path: str, skip_malformed: bool, max_skip_reasons: typing.SupportsIndex) -> dict:
    ...
def _resample_10hz(source: str, times: numpy.typing.ArrayLike, values: numpy.typing.ArrayLike, line_numbers: numpy.typing.ArrayLike | None = None, long_gaps: str = 'error', max_gap_ms: typing.SupportsFloat | typing.SupportsIndex = 1000.0) -> dict:
    ...
def _to_sensors(source: str, columns: collections.abc.Sequence[str], values: numpy.typing.ArrayLike, line_numbers: numpy.typing.ArrayLike) -> dict:
    ...
def choose_feature_targets(feature_dimension: typing.SupportsIndex, seed: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int64]:
    """
    The 487 feature components the paper predicts, drawn from the n - 1 non-bias features with this seed.
    """
def feature_gvf(target: typing.SupportsIndex, timescale: typing.SupportsIndex) -> int:
    """
    The index of the GVF predicting the target-th chosen feature at paper_gammas[timescale].
    """
def light_saturation_gamma(unit: numpy.typing.ArrayLike) -> typing.Any:
    """
    Section 6's gamma: 0.1 when a light sensor is saturated (normalised >= 0.99), else 0.95 (53 -> float, T x 53 -> T values).
    """
def measure_ranges(raw: numpy.typing.ArrayLike) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
    """
    Input ranges measured from raw readings (T x 53: a log, a calibration run), as RLPark's extractRanges: each sensor's [min, max] over its finite readings, or its limits when it never changes there. Returns (ranges, measured): a 53 x 2 array for tile_coder(seed, ranges) and which sensors were measured.
    """
def motor_power(unit: numpy.typing.ArrayLike) -> typing.Any:
    """
    Section 6's cumulant, the wheels' power sum_i |MotorVoltage_i| x MotorCurrent_i in units of one motor's maximum, from normalised readings (53 -> float, T x 53 -> T values).
    """
def normalise(raw: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Raw readings (53, or T x 53) scaled to [0, 1] from the sensor limits and clamped, exactly as the paper's tile coder scales them: the values its sensor questions predict. A new array of the same shape.
    """
def paper_layout() -> list[nexting._nexting.TilingSpec]:
    """
    The paper's tile-coding table as TilingSpec over the 53 normalised sensors (n = 6065, 457 active).
    """
def sensor_gvf(sensor: typing.SupportsIndex, timescale: typing.SupportsIndex) -> int:
    """
    The index of the GVF predicting sensor `sensor` at paper_gammas[timescale].
    """
def sensor_index(name: str) -> int:
    """
    The index of the sensor with this name (as in sensor_names).
    """
default_port: int = 2330
log_columns: tuple = ('IRDistance0', 'IRDistance1', 'IRDistance2', 'IRDistance3', 'IRDistance4', 'IRDistance5', 'IRDistance6', 'IRDistance7', 'IRDistance8', 'IRDistance9', 'Light0', 'Light1', 'Light2', 'Light3', 'IRLight0', 'IRLight1', 'IRLight2', 'IRLight3', 'IRLight4', 'IRLight5', 'IRLight6', 'IRLight7', 'Thermal0', 'Thermal1', 'Thermal2', 'Thermal3', 'Thermal4', 'Thermal5', 'Thermal6', 'Thermal7', 'RotationVel', 'MagX', 'MagY', 'MagZ', 'AccelX', 'AccelY', 'AccelZ', 'MotorSpeed0', 'MotorSpeed1', 'MotorSpeed2', 'MotorCommand0', 'MotorCommand1', 'MotorCommand2', 'MotorCurrent0', 'MotorCurrent1', 'MotorCurrent2', 'MotorTemperature0', 'MotorTemperature1', 'MotorTemperature2', 'MonitorState', 'a[0]', 'a[1]', 'a[2]')
paper_active_count: int = 457
paper_alpha: float = 0.0002188183807439825
paper_feature_count: int = 6065
paper_feature_targets: int = 487
paper_gammas: tuple = (0.0, 0.8, 0.95, 0.9875)
paper_gvf_count: int = 2160
paper_lambda: float = 0.9
power_gvf: int = 2160
sensor_count: int = 53
sensor_groups: dict = {'IRDistance': (0, 10), 'Light': (10, 4), 'IRLight': (14, 8), 'Thermal': (22, 8), 'RotationalVelocity': (30, 1), 'Mag': (31, 3), 'Accel': (34, 3), 'MotorSpeed': (37, 3), 'MotorVoltage': (40, 3), 'MotorCurrent': (43, 3), 'MotorTemperature': (46, 3), 'OverheatingFlag': (49, 1), 'LastAction': (50, 3)}
sensor_limits: numpy.ndarray
sensor_names: tuple = ('IRDistance0', 'IRDistance1', 'IRDistance2', 'IRDistance3', 'IRDistance4', 'IRDistance5', 'IRDistance6', 'IRDistance7', 'IRDistance8', 'IRDistance9', 'Light0', 'Light1', 'Light2', 'Light3', 'IRLight0', 'IRLight1', 'IRLight2', 'IRLight3', 'IRLight4', 'IRLight5', 'IRLight6', 'IRLight7', 'Thermal0', 'Thermal1', 'Thermal2', 'Thermal3', 'Thermal4', 'Thermal5', 'Thermal6', 'Thermal7', 'RotationalVelocity', 'MagX', 'MagY', 'MagZ', 'AccelX', 'AccelY', 'AccelZ', 'MotorSpeed0', 'MotorSpeed1', 'MotorSpeed2', 'MotorVoltage0', 'MotorVoltage1', 'MotorVoltage2', 'MotorCurrent0', 'MotorCurrent1', 'MotorCurrent2', 'MotorTemperature0', 'MotorTemperature1', 'MotorTemperature2', 'OverheatingFlag', 'LastAction0', 'LastAction1', 'LastAction2')
state_labels: list = ['DataSource', 'PowerSource', 'ChargeState', 'BusVoltage', 'Bat0', 'Bat1', 'Bat2', 'MotorCommand0', 'MotorSpeed0', 'MotorCurrent0', 'MotorTemperature0', 'MotorCommand1', 'MotorSpeed1', 'MotorCurrent1', 'MotorTemperature1', 'MotorCommand2', 'MotorSpeed2', 'MotorCurrent2', 'MotorTemperature2', 'AccelX', 'AccelY', 'AccelZ', 'MagX', 'MagY', 'MagZ', 'RotationVel', 'IRDistance0', 'IRDistance1', 'IRDistance2', 'IRDistance3', 'IRDistance4', 'IRDistance5', 'IRDistance6', 'IRDistance7', 'IRDistance8', 'IRDistance9', 'IRLight0', 'IRLight1', 'IRLight2', 'IRLight3', 'IRLight4', 'IRLight5', 'IRLight6', 'IRLight7', 'Light0', 'Light1', 'Light2', 'Light3', 'Thermal0', 'Thermal1', 'Thermal2', 'Thermal3', 'Thermal4', 'Thermal5', 'Thermal6', 'Thermal7', 'Bump0', 'Bump1', 'Bump2', 'Bump3', 'Bump4', 'Bump5', 'Bump6', 'Bump7', 'Bump8', 'Bump9', 'Bump10', 'Bump11', 'Bump12', 'Bump13', 'Bump14', 'Bump15', 'Bump16', 'Bump17', 'Bump18', 'Bump19', 'Bump20', 'Bump21', 'Bump22', 'Bump23', 'Bump24', 'Bump25', 'Bump26', 'Bump27', 'Bump28', 'Bump29', 'Bump30', 'Bump31', 'ErrorFlags', 'CycleTime', 'MonitorState']
