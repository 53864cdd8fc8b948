"""
Offline evaluation: returns, the least-squares optimum, learning curves.
"""
from __future__ import annotations
import collections.abc
import nexting._nexting
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Discount', 'LearningCurve', 'OfflineOptimum', 'OfflineSolution', 'discounts_for']
class OfflineSolution:
    """
    The least-squares weights theta* of every GVF, and predictions with them.
    """
    def __repr__(self) -> str:
        ...
    def predict(self, phis: numpy.typing.ArrayLike) -> numpy.typing.NDArray[typing.Any]:
        """
        phi' theta* of every GVF: P values for one phi, T x P for a T x k batch.
        """
    @property
    def method(self) -> str:
        """
        'ridge_cholesky' or 'min_norm'.
        """
    @property
    def rank(self) -> int:
        """
        The numerical rank found by min_norm; n for ridge_cholesky.
        """
    @property
    def ridge(self) -> float:
        """
        epsilon, the ridge added to the diagonal of Phi'Phi (0 for min_norm).
        """
    @property
    def steps(self) -> int:
        """
        N, the steps fitted.
        """
    @property
    def weights(self) -> numpy.typing.NDArray[typing.Any]:
        """
        n x P read-only view: column i is theta*^i.
        """
class OfflineOptimum:
    """
    Accumulates Phi'Phi and Phi'G over a recorded run, step by step, and solves for the least-squares weights theta* = argmin sum_t (phi_t' theta - G_t)^2 of every GVF.
    """
    def __init__(self, feature_dimension: typing.SupportsIndex, gvf_count: typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def add(self, phis: numpy.typing.ArrayLike, returns: numpy.typing.ArrayLike) -> None:
        """
        Adds one step (phi: k indices, returns: P values) or a batch (T x k, T x P). Add only steps whose returns are all defined (ReturnTable.defined_steps). Checked first: on error nothing is added.
        """
    def reset(self) -> None:
        """
        Empties the statistics, as at construction.
        """
    def solve(self, method: str = 'ridge_cholesky', relative_ridge: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> OfflineSolution:
        """
        theta* from the steps added so far, without the GIL. ridge_cholesky (default): (Phi'Phi + eps I) theta = Phi'G with eps = relative_ridge x trace(Phi'Phi)/n; min_norm: the minimum-norm solution (small n).
        """
    def training_rmse(self, solution: OfflineSolution) -> numpy.typing.NDArray[numpy.float64]:
        """
        sqrt(sum_t (phi_t' theta^i - G^i_t)^2 / N) of every GVF, from the statistics.
        """
    @property
    def feature_dimension(self) -> int:
        """
        n, the number of features.
        """
    @property
    def gvf_count(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def steps(self) -> int:
        """
        N, the steps added.
        """
    @property
    def threads(self) -> int:
        """
        Threads for adding batches and solving (1 to 256 with OpenMP).
        """
    @threads.setter
    def threads(self, threads: typing.SupportsIndex) -> None:
        ...
class Discount:
    """
    The gamma of a set of GVFs for a learning curve: a constant in [0, 1), or a state-dependent gamma that never exceeds `bound` < 1.
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def constant(gamma: typing.SupportsFloat | typing.SupportsIndex) -> Discount:
        ...
    @staticmethod
    def state_dependent(bound: typing.SupportsFloat | typing.SupportsIndex) -> Discount:
        ...
    def __eq__(self, arg0: Discount) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def bound(self) -> float:
        """
        The largest value gamma takes (the constant itself if constant).
        """
    @property
    def gamma(self) -> float | None:
        """
        The constant gamma, or None.
        """
class LearningCurve:
    """
    Online learning curves, as Horde's verifier computes them: each prediction v_t waits until its return is known to within tolerance x the cumulant's range, then its squared error is summed per window of `window` steps. Nothing of size T x P is stored.
    """
    def __init__(self, discounts: collections.abc.Sequence[Discount], discount_of: numpy.typing.ArrayLike, *, ranges: numpy.typing.ArrayLike | None = None, window: typing.SupportsIndex = 3000, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> None:
        """
        discounts: Discount list; discount_of: each GVF's discount; ranges: P x 2 (low, high) cumulant ranges (default [0, 1] each).
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def final_normalised_rmse(self, span: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        final_rmse(span) x (1 - the mean gamma_{t+1} over the span), per GVF.
        """
    def final_rmse(self, span: typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        The RMSE of each GVF over the last `span` steps of finished windows (a multiple of window).
        """
    def reset(self) -> None:
        """
        Forgets every step and every finished window.
        """
    def run(self, predictions: numpy.typing.ArrayLike, cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike | None = None) -> None:
        """
        One step (P predictions v_t, P cumulants r_{t+1}, and gamma_{t+1} per discount when any is state-dependent) or T steps as T x P, T x P and T x D tables. With a bank: v_t is the bank's predictions before its step t.
        """
    @property
    def horizons(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        H_i, the cumulants each GVF's prediction waits for.
        """
    @property
    def mean_gamma(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The mean of gamma_{t+1} over each window's predictions, per GVF (windows x P, a copy).
        """
    @property
    def normalised_rmse(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        RMSE x (1 - mean gamma) per finished window and GVF (windows x P, a copy).
        """
    @property
    def rmse(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        RMSE per finished window and GVF (windows x P, a copy).
        """
    @property
    def size(self) -> int:
        """
        P, the number of GVFs.
        """
    @property
    def steps(self) -> int:
        """
        Steps since construction or reset.
        """
    @property
    def window_count(self) -> int:
        """
        Finished windows.
        """
    @property
    def window_ends(self) -> numpy.typing.NDArray[numpy.uint64]:
        """
        (k+1) x window for each finished window k.
        """
def _returns(cumulants: numpy.typing.ArrayLike, gammas: numpy.typing.ArrayLike, group_of: numpy.typing.ArrayLike, tolerance: typing.SupportsFloat | typing.SupportsIndex) -> dict:
    ...
def discounts_for(groups: collections.abc.Sequence[nexting._nexting.TraceGroup], state_dependent_bound: typing.SupportsFloat | typing.SupportsIndex) -> list[Discount]:
    """
    One Discount per trace group, in order: its constant gamma, or state_dependent(bound).
    """
