"""
C++ core of nexting: tile coders, GVF questions, the TD(lambda) learner bank, the Critterbot adapter and the evaluation tools. Import `nexting`, not this module.
"""
from __future__ import annotations
import collections.abc
import nexting._run_result
import numpy
import numpy.typing
import typing
from . import critterbot
from . import eval
__all__: list[str] = ['GTDBankFloat32', 'GTDBankFloat64', 'LearnerBankFloat32', 'LearnerBankFloat64', 'ReplacingTDBankFloat32', 'ReplacingTDBankFloat64', 'TDCBankFloat32', 'TDCBankFloat64', 'TileCoder', 'TilingSpec', 'TraceGroup', 'TrueOnlineTDBankFloat32', 'TrueOnlineTDBankFloat64', 'critterbot', 'eval', 'joint', 'strip']
class TilingSpec:
    """
    One tiling specification: R intervals per dimension and T tilings for each listed input (strip) or pair of inputs (joint). Make one with nexting.strip or nexting.joint.
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: TilingSpec) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def active_count(self) -> int:
        """
        Active features this spec adds to every phi.
        """
    @property
    def inputs(self) -> list:
        """
        The tiled inputs (strip) or pairs of inputs (joint).
        """
    @property
    def kind(self) -> str:
        """
        'strip' or 'joint'.
        """
    @property
    def resolution(self) -> int:
        """
        R, intervals per dimension.
        """
    @property
    def tile_count(self) -> int:
        """
        Features this spec owns in the exact layout.
        """
    @property
    def tilings(self) -> int:
        """
        T, tilings per input or pair.
        """
class TileCoder:
    """
    A tile coder built from a runtime layout (a list of TilingSpec). Maps an observation x (d values, each linearly mapped from its range to [0, 1] and clamped there) to the active indices of a binary feature vector phi of dimension n.
    """
    def __init__(self, ranges: numpy.typing.ArrayLike, layout: collections.abc.Sequence[TilingSpec], *, seed: typing.SupportsIndex = 0, bias: bool = True, hash_memory: typing.SupportsIndex = 0) -> None:
        """
        ranges: d (lo, hi) pairs, one per input. layout: TilingSpec list. seed: the random tiling offsets (the same seed gives the same features). bias: add one always-active feature, the last index. hash_memory: 0 for the exact layout, else hash the tiles into this many features.
        """
    def __repr__(self) -> str:
        ...
    def encode(self, x: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.uint32]:
        """
        phi(x): the active feature indices (uint32, active_count of them). Raises ValueError, changing nothing, if x has the wrong size or a non-finite value.
        """
    def encode_batch(self, observations: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.uint32]:
        """
        phi of every row of a T x d array, as a T x active_count uint32 array. Runs in C++ without the GIL.
        """
    def reset_clamp_counts(self) -> None:
        """
        Sets every clamp count to 0.
        """
    def scale(self, x: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        x (d values, or T x d) scaled to [0, 1] from the input ranges and clamped, as encode scales it: a view of the coder's mapping (for plots, or the rows of questions), which counts no clamps. A new array.
        """
    @property
    def active_count(self) -> int:
        """
        The number of active features in every phi (one per tiling, plus the bias).
        """
    @property
    def bias(self) -> bool:
        """
        Whether the last feature, n - 1, is an always-active bias.
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each input was outside its range and clamped, since construction or reset_clamp_counts() (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the dimension of phi.
        """
    @property
    def hash_memory(self) -> int:
        """
        0 for the exact layout, else the number of hashed features.
        """
    @property
    def input_count(self) -> int:
        """
        d, the number of inputs of an observation.
        """
    @property
    def layout(self) -> list[TilingSpec]:
        """
        The TilingSpec list.
        """
    @property
    def ranges(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The declared (lo, hi) range of each input, as a d x 2 array (a copy).
        """
    @property
    def seed(self) -> int:
        """
        The seed of the random tiling offsets.
        """
class TraceGroup:
    """
    One eligibility trace, shared by the GVFs with the same gamma and the same lambda: TraceGroup(gamma, lambda_), in the order of C++'s trace_group::constant(gamma, lambda). gamma is a constant, or None for a state-dependent gamma whose values gamma_{t+1} are passed to every step.
    """
    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: TraceGroup) -> bool:
        ...
    def __getstate__(self) -> tuple[float | None, float]:
        ...
    def __init__(self, gamma: typing.SupportsFloat | typing.SupportsIndex | None, lambda_: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def gamma(self) -> float | None:
        """
        The constant gamma, or None if state-dependent.
        """
    @property
    def lambda_(self) -> float:
        """
        lambda, the trace decay.
        """
class LearnerBankFloat32:
    """
    P GVFs learned in parallel by linear TD(lambda) with accumulating traces over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class LearnerBankFloat64:
    """
    P GVFs learned in parallel by linear TD(lambda) with accumulating traces over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class ReplacingTDBankFloat32:
    """
    P GVFs learned in parallel by TD(lambda) with replacing traces over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='replacing_td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class ReplacingTDBankFloat64:
    """
    P GVFs learned in parallel by TD(lambda) with replacing traces over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='replacing_td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class TrueOnlineTDBankFloat32:
    """
    P GVFs learned in parallel by true-online TD(lambda) with dutch traces over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='true_online_td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class TrueOnlineTDBankFloat64:
    """
    P GVFs learned in parallel by true-online TD(lambda) with dutch traces over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='true_online_td'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class GTDBankFloat32:
    """
    P GVFs learned in parallel by GTD(lambda) over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='gtd'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def secondary_weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        w^i, the second weight vector of GVF i (a new array); without an index, every GVF's as P x n.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def beta(self) -> float:
        """
        beta, the step size of the second weight vector w.
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class GTDBankFloat64:
    """
    P GVFs learned in parallel by GTD(lambda) over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='gtd'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def secondary_weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        w^i, the second weight vector of GVF i (a new array); without an index, every GVF's as P x n.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def beta(self) -> float:
        """
        beta, the step size of the second weight vector w.
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class TDCBankFloat32:
    """
    P GVFs learned in parallel by TDC (GTD(lambda) with lambda = 0) over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='tdc'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def secondary_weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        w^i, the second weight vector of GVF i (a new array); without an index, every GVF's as P x n.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def beta(self) -> float:
        """
        beta, the step size of the second weight vector w.
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class TDCBankFloat64:
    """
    P GVFs learned in parallel by TDC (GTD(lambda) with lambda = 0) over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='tdc'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def secondary_weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        w^i, the second weight vector of GVF i (a new array); without an index, every GVF's as P x n.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def beta(self) -> float:
        """
        beta, the step size of the second weight vector w.
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class EmphaticTDBankFloat32:
    """
    P GVFs learned in parallel by emphatic TD(lambda) over n binary features, in float32. Make one with nexting.LearnerBank(..., learner='etd'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class EmphaticTDBankFloat64:
    """
    P GVFs learned in parallel by emphatic TD(lambda) over n binary features, in float64. Make one with nexting.LearnerBank(..., learner='etd'). A step costs O(active features x P).
    """
    @staticmethod
    def max_threads() -> int:
        """
        The most threads a bank accepts: 256 in a build with OpenMP, else 1.
        """
    def __getstate__(self) -> tuple[str, str, int, list[TraceGroup], list[int], float, float | None, bool, float, float, bool, int, int, int, bytes]:
        ...
    def __init__(self, feature_dimension: typing.SupportsIndex, groups: collections.abc.Sequence[TraceGroup], group_of: numpy.typing.ArrayLike, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None = None, alpha_bound: bool = False, renormalise_below: typing.SupportsFloat | typing.SupportsIndex = 0.0, trace_floor: typing.SupportsFloat | typing.SupportsIndex = 1e-20, follow_changes: bool = True, rebase_every: typing.SupportsIndex = 1000, fold_epochs: typing.SupportsIndex = 8) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def predict(self, phi: numpy.typing.ArrayLike) -> typing.Any:
        """
        phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a T x k batch of them a new T x P array.
        """
    def reset(self) -> None:
        """
        Zero weights and traces, as at construction.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of another configuration, and TypeError for an object that is not bytes-like.
        """
    def run(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), off-policy. Returns the predictions after each step, T x len(record) (row t is v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return (default all). All input is checked before the first step: on error nothing has changed.
        """
    def run_with_td_errors(self, phis: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None, *, record: numpy.typing.ArrayLike | None = None) -> nexting._run_result.RunResult:
        """
        run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.
        """
    def save_state(self) -> bytes:
        """
        Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the configuration): restore_state on a bank of the same configuration continues bit for bit.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are kept; predictions follow at the next step.
        """
    def step(self, phi: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None, rhos: typing.Any = None) -> None:
        """
        One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.
        """
    def synchronise(self) -> None:
        """
        Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.
        """
    def trace(self, group: typing.SupportsIndex) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only float64 view of trace group g's stored trace z: the eligibility trace is trace_scale(g) * z, and z is e itself right after synchronise().
        """
    def trace_scale(self, group: typing.SupportsIndex) -> float:
        """
        B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).
        """
    def weights(self, gvf: typing.SupportsIndex | None = None) -> numpy.typing.NDArray[typing.Any]:
        """
        theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.
        """
    @property
    def alpha(self) -> float:
        """
        The step size (the first, where the alpha-bound lowers it: see step_sizes).
        """
    @property
    def alpha_bound(self) -> bool:
        """
        Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).
        """
    @property
    def dtype(self) -> numpy.dtype[typing.Any]:
        """
        The numpy dtype of the weights, predictions and TD errors.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def fold_epochs(self) -> int:
        """
        How many ended trace epochs a feature's fold may wait for (the change-following step).
        """
    @property
    def follow_changes(self) -> bool:
        """
        Whether a step touches only the weight columns of the features that change.
        """
    @property
    def group_count(self) -> int:
        """
        The number of trace groups (distinct traces).
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each GVF.
        """
    @property
    def groups(self) -> list[TraceGroup]:
        """
        The trace groups (TraceGroup list).
        """
    @property
    def learner(self) -> str:
        """
        The learner, as nexting.LearnerBank names it.
        """
    @property
    def parked_features(self) -> int:
        """
        Features whose weight columns the change-following step left untouched and will not touch unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[typing.Any]:
        """
        v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's memory, updated in place by every step (copy it to keep a value).
        """
    @property
    def rebase_every(self) -> int:
        """
        Steps between the change-following step's rebases.
        """
    @property
    def renormalise_below(self) -> float:
        """
        The trace scale below which a trace is folded back into the weights (see the C++ td_lambda).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def step_sizes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The step size of each trace group now (a new array): alpha, or less under the alpha-bound.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def storage_slots(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).
        """
    @property
    def stored_weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later steps keep part of theta in the traces and in the change-following step's offset. To change weights, use set_weights.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[typing.Any]:
        """
        delta_t of every GVF in the last step: a read-only view, updated in place by every step.
        """
    @property
    def threads(self) -> int:
        """
        Threads for the P-wide work of each step (1 to max_threads).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
    @property
    def trace_floor(self) -> float:
        """
        Trace entries below this magnitude are dropped when a trace is renormalised.
        """
class _Horde:
    """
    The C++ part of nexting.Horde; use that class.
    """
    def __init__(self, sensor_count: typing.SupportsIndex, feature_dimension: typing.SupportsIndex, signals: collections.abc.Sequence[str], gamma_functions: collections.abc.Sequence[str], policies: collections.abc.Sequence[str] = []) -> None:
        ...
    def __len__(self) -> int:
        ...
    def _add(self, kind: str, target: typing.SupportsInt | typing.SupportsIndex, signal: str, gamma: typing.Any, lambda_: typing.SupportsFloat | typing.SupportsIndex, policy: str = '') -> int:
        ...
    def _evaluate(self, row: numpy.typing.ArrayLike, phi_next: numpy.typing.ArrayLike) -> tuple:
        ...
    def _evaluate_batch(self, rows: numpy.typing.ArrayLike, phis: numpy.typing.ArrayLike) -> tuple:
        ...
    def _rhos_batch(self, rows: numpy.typing.ArrayLike, phis: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def _run(self, bank: typing.Any, rows: numpy.typing.ArrayLike, phis: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    @property
    def feature_dimension(self) -> int:
        """
        n, the dimension of phi.
        """
    @property
    def gamma_functions(self) -> list[str]:
        """
        The names of the state-dependent gammas.
        """
    @property
    def group_of(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        The trace group of each question.
        """
    @property
    def policies(self) -> list[str]:
        """
        The names of the target policies.
        """
    @property
    def questions(self) -> list:
        """
        Every question as a dict: kind ('sensor', 'scaled_sensor', 'feature' or 'signal'), target, gamma (a number or a gamma function's name), lambda_ and policy (a target policy's name, or None on-policy).
        """
    @property
    def sensor_count(self) -> int:
        """
        d, the sensors of an observation.
        """
    @property
    def signals(self) -> list[str]:
        """
        The names of the extra cumulant signals.
        """
    @property
    def size(self) -> int:
        """
        P, the number of questions.
        """
    @property
    def trace_groups(self) -> list[TraceGroup]:
        """
        The distinct traces the questions need (TraceGroup list).
        """
class _PipelineTDFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineTDFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineReplacingTDFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineReplacingTDFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineTrueOnlineTDFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineTrueOnlineTDFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineGTDFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def secondary_weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        w of one GVF, the second weight vector of GTD(lambda) and TDC, n values (a copy).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineGTDFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def secondary_weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        w of one GVF, the second weight vector of GTD(lambda) and TDC, n values (a copy).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineEmphaticTDFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineEmphaticTDFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineTDCFloat32:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def secondary_weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        w of one GVF, the second weight vector of GTD(lambda) and TDC, n values (a copy).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
class _PipelineTDCFloat64:
    """
    The C++ part of nexting.Pipeline; use that class.
    """
    def _run(self, rows: numpy.typing.ArrayLike, record: numpy.typing.ArrayLike, td_errors: bool) -> typing.Any:
        ...
    def _start(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def _step(self, row: numpy.typing.ArrayLike) -> None:
        ...
    def reset(self) -> None:
        """
        Zero weights and traces and no current observation: start() comes next.
        """
    def restore_state(self, state: bytes | bytearray | memoryview) -> None:
        """
        Restores a save_state() of a pipeline with the same coder, questions and parameters; on error (ValueError) nothing changes.
        """
    def save_state(self) -> bytes:
        """
        Everything the next step depends on, as bytes (for restore_state).
        """
    def secondary_weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        w of one GVF, the second weight vector of GTD(lambda) and TDC, n values (a copy).
        """
    def weights(self, gvf: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta of one GVF, n values (a copy).
        """
    @property
    def clamp_counts(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        How often each tiled input was outside its range and clamped (a copy).
        """
    @property
    def cumulants(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        r_{t+1} of every GVF at the last step (a copy).
        """
    @property
    def dimension(self) -> int:
        """
        n, the features of phi.
        """
    @property
    def features(self) -> numpy.typing.NDArray[numpy.uint32]:
        """
        The active features of the current observation's phi (a copy).
        """
    @property
    def predictions(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        v_{t+1} of every GVF after the last step (a copy).
        """
    @property
    def rhos(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        rho_t of every trace group at the last step (1 on-policy; a copy).
        """
    @property
    def scaled(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def started(self) -> bool:
        ...
    @property
    def steps(self) -> int:
        """
        Steps learned since construction or reset.
        """
    @property
    def td_errors(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_t of every GVF at the last step (a copy).
        """
    @property
    def width(self) -> int:
        """
        The values of one observation row.
        """
def _learners() -> list[tuple[str, str, str, str, bool]]:
    """
    The learners, from C++'s one list (nexting/learn/learners.hpp): (name, bank class stem, pipeline class stem, description, whether it takes beta) each.
    """
def _main_job(args: collections.abc.Sequence[str], draw_figures: typing.Any, progress: typing.Any = None, web_dir: str | None = None) -> int:
    """
    The critterbot_nexting main job with these arguments (args[0] is the program's name); returns its exit status. draw_figures(folder, off_policy) -> bool draws a run folder's figures (or None); progress(done, total), where given, is called instead of the job's own progress bar (at most every 100 ms, never with --no-progress). web_dir: where --serve reads index.html and chart.min.js (default: where they were at build time).
    """
def _make_pipeline_etd(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _make_pipeline_gtd(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _make_pipeline_replacing_td(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _make_pipeline_td(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _make_pipeline_tdc(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _make_pipeline_true_online_td(coder: TileCoder, horde: _Horde, dtype: typing.Any, *, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex | None, alpha_bound: bool, renormalise_below: typing.SupportsFloat | typing.SupportsIndex, trace_floor: typing.SupportsFloat | typing.SupportsIndex, follow_changes: bool, rebase_every: typing.SupportsIndex, fold_epochs: typing.SupportsIndex) -> typing.Any:
    ...
def _shard_ranges(group_of: numpy.typing.ArrayLike, shards: typing.SupportsIndex) -> list[tuple[int, int]]:
    """
    The GVFs [first, last) of each of `shards` processes for a Horde whose GVF i has trace group group_of[i]: contiguous, as even as can be, cut at a trace-group boundary when one is within P / 4K (C++ nexting::distributed::shard_ranges; use nexting.mpi.shard_ranges).
    """
def joint(resolution: typing.SupportsIndex, tilings: typing.SupportsIndex, pairs: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsIndex] | numpy.typing.NDArray[numpy.integer[typing.Any]]] | numpy.typing.NDArray[numpy.integer[typing.Any]]) -> TilingSpec:
    """
    Joint tilings: each listed pair of inputs gets `tilings` tilings of a resolution x resolution grid.
    """
def strip(resolution: typing.SupportsIndex, tilings: typing.SupportsIndex, inputs: collections.abc.Sequence[typing.SupportsIndex] | numpy.typing.NDArray[numpy.integer[typing.Any]]) -> TilingSpec:
    """
    Strip tilings: each listed input gets `tilings` tilings of `resolution` intervals over its range.
    """
__version__: str = '0.1.0'
