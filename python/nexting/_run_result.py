"""What the run_with_td_errors methods return."""

from typing import Any, NamedTuple

from numpy.typing import NDArray


class RunResult(NamedTuple):
    """The predictions and TD errors of a batch of T steps, each T x (recorded GVFs): row t is v_{t+1}, as
    ``predictions`` after step t, and delta_t, as ``td_errors`` after it."""

    predictions: NDArray[Any]
    td_errors: NDArray[Any]
