"""A Horde sharded over MPI ranks, through mpi4py (``pip install mpi4py``): the Python side of C++'s
``nexting::distributed::sharded_pipeline`` (docs/scale-out.md).

Each rank learns a contiguous range of the GVFs (:func:`shard_ranges`) as a :class:`nexting.Pipeline` of
its own, over ``horde.subset(first, last)``; GVFs are independent given phi, so each learns exactly as in
one process, bit for bit. Rank 0's observations go to every rank (a step's input is tiny), every rank
tile-codes them itself, and predictions and weights reach rank 0 only when gathered::

    from mpi4py import MPI
    import nexting as nx, nexting.mpi

    sharded = nexting.mpi.ShardedPipeline(MPI.COMM_WORLD, coder, horde, alpha=0.1 / coder.active_count)
    sharded.start(rows[0])                   # rank 0's rows count; the others may pass None
    predictions = sharded.run(rows[1:])      # T x P at rank 0, None elsewhere

Run it with ``mpirun -np K python script.py``. Every method is collective: each rank calls it, in order.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from . import _nexting
from ._horde import Horde
from ._pipeline import Pipeline

__all__ = ["ShardedPipeline", "ShardError", "shard_ranges"]


def shard_ranges(group_of: Any, shards: int) -> list[tuple[int, int]]:
    """The GVFs [first, last) of each of ``shards`` processes for a Horde whose GVF i has trace group
    ``group_of[i]``: contiguous, as even as can be, cut at a trace-group boundary when one is near."""
    return [(int(a), int(b)) for a, b in _nexting._shard_ranges(group_of, shards)]


class ShardError(RuntimeError):
    """Some ranks refused a step that others took: the shards are out of step (restore a saved state on
    every rank)."""


class ShardedPipeline:
    """A Pipeline of ``horde`` over the ranks of ``comm`` (an mpi4py communicator); ``options`` are
    Pipeline's (alpha, learner, beta, dtype...)."""

    def __init__(self, comm: Any, coder: _nexting.TileCoder, horde: Horde, **options: Any) -> None:
        if not isinstance(horde, Horde):
            raise TypeError(f"ShardedPipeline: horde must be a nexting.Horde, got {type(horde).__name__}")
        self.comm = comm
        self.rank: int = comm.Get_rank()
        self.ranks: int = comm.Get_size()
        self.ranges = shard_ranges(horde.group_of, self.ranks)
        first, last = self.ranges[self.rank]
        self.size = len(horde)
        self.local = Pipeline(coder, horde.subset(first, last), **options)

    @property
    def range(self) -> tuple[int, int]:
        """The GVFs [first, last) this rank learns: its local GVF k is the whole Horde's first + k."""
        return self.ranges[self.rank]

    # --- learning: rank 0's arguments go to every rank ----------------------------------------------------
    def start(self, sensors: Any, **inputs: Any) -> None:
        """The first observation (rank 0's; the others' is not read), as Pipeline.start takes it."""
        sensors, inputs = self.comm.bcast((sensors, inputs) if self.rank == 0 else None, root=0)
        self._agree(lambda: self.local.start(sensors, **inputs))

    def step(self, sensors: Any, **inputs: Any) -> None:
        """One step to rank 0's observation (and its signals, policies, behaviour...), as Pipeline.step."""
        sensors, inputs = self.comm.bcast((sensors, inputs) if self.rank == 0 else None, root=0)
        self._agree(lambda: self.local.step(sensors, **inputs))

    def run(self, sensors: Any, *, record: Optional[Sequence[int]] = None, **inputs: Any) -> Optional[NDArray[Any]]:
        """One step per row of rank 0's ``sensors`` (T x d), each rank's loop in C++. Returns, at rank 0,
        the predictions after each step of the GVFs in ``record`` (default all), T x len(record) in the
        whole Horde's numbering; None elsewhere."""
        sensors, inputs, record = self.comm.bcast((sensors, inputs, record) if self.rank == 0 else None, root=0)
        wanted = np.arange(self.size) if record is None else np.asarray(record, dtype=np.int64)
        if wanted.ndim != 1 or (wanted.size and (wanted.min() < 0 or wanted.max() >= self.size)):
            raise ValueError(f"ShardedPipeline.run: record must be GVF indices below {self.size}")
        first, last = self.range
        mine = wanted[(wanted >= first) & (wanted < last)]
        values: list[NDArray[Any]] = []
        self._agree(lambda: values.append(self.local.run(sensors, record=mine - first, **inputs)))
        parts = self.comm.gather((mine, values[0]), root=0)
        if self.rank != 0:
            return None
        column = {int(g): block[:, j] for gvfs, block in parts for j, g in enumerate(gvfs)}
        out = np.empty((values[0].shape[0], wanted.size), dtype=values[0].dtype)
        for k, g in enumerate(wanted):  # in record's order, repeats included
            out[:, k] = column[int(g)]
        return out

    # --- gathers, to rank 0 -----------------------------------------------------------------------------
    def gather_predictions(self) -> Optional[NDArray[Any]]:
        """v_{t+1} of every GVF in the whole Horde's order, at rank 0 (None elsewhere)."""
        return self._gather(self.local.predictions)

    def gather_td_errors(self) -> Optional[NDArray[Any]]:
        """delta_t of every GVF, at rank 0 (None elsewhere)."""
        return self._gather(self.local.td_errors)

    def gather_weights(self, first: int, last: int) -> Optional[NDArray[Any]]:
        """theta of GVFs [first, last) as rows, (last - first) x n, at rank 0 (None elsewhere). Gather a
        large Horde in blocks, so that rank 0 never holds it whole."""
        if not 0 <= first <= last <= self.size:
            raise ValueError(f"ShardedPipeline.gather_weights: [{first}, {last}) is out of range for {self.size} GVFs")
        lo, hi = self.range
        width = self.local.dimension
        rows = np.empty((max(0, min(last, hi) - max(first, lo)), width), dtype=self.local.predictions.dtype)
        for k, i in enumerate(range(max(first, lo), min(last, hi))):
            rows[k] = self.local.weights(i - lo)
        out = self._gather_rows(rows, first, last, width)
        return None if out is None else out.reshape(last - first, width)

    def _gather(self, mine: NDArray[Any]) -> Optional[NDArray[Any]]:
        return self._gather_rows(mine, 0, self.size, 1)

    def _gather_rows(self, mine: NDArray[Any], first: int, last: int, width: int) -> Optional[NDArray[Any]]:
        """Rows [first, last) of the whole, ``width`` values each, to rank 0 (flat); each rank sends
        ``mine``, the rows of its range among them, in order."""
        from mpi4py import MPI

        spans = [(max(first, a), max(max(first, a), min(last, b))) for a, b in self.ranges]
        counts = [(b - a) * width for a, b in spans]
        offsets = [(a - first) * width for a, _ in spans]
        out = np.empty((last - first) * width, dtype=mine.dtype) if self.rank == 0 else None
        kind = MPI.FLOAT if mine.dtype == np.float32 else MPI.DOUBLE
        self.comm.Gatherv(np.ascontiguousarray(mine), [out, counts, offsets, kind] if self.rank == 0 else None,
                          root=0)
        return out

    def _agree(self, part: Any) -> None:
        """Runs this rank's part of a step and agrees on how it went: refused everywhere (a bad
        observation, which every rank checks alike), each rank raises its own error, nothing changed;
        refused by some only, every rank raises ShardError naming the first."""
        error: Optional[BaseException] = None
        try:
            part()
        except Exception as e:  # noqa: BLE001 (any refusal must reach the other ranks, or they would wait)
            error = e
        failures = self.comm.allreduce(0 if error is None else 1)
        if failures == 0:
            return
        if failures == self.ranks and error is not None:
            raise error
        from mpi4py import MPI

        lowest = self.comm.allreduce(self.rank if error is not None else self.ranks, op=MPI.MIN)
        message = self.comm.bcast(str(error) if self.rank == lowest else None, root=lowest)
        raise ShardError(f"ShardedPipeline: rank {lowest} refused the step ({message}) and others took it: the "
                         "shards are out of step")

    def __repr__(self) -> str:
        return f"ShardedPipeline(rank {self.rank} of {self.ranks}, GVFs {self.range[0]}-{self.range[1]} of {self.size})"
