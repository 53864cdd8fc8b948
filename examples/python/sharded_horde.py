"""A Horde sharded over MPI ranks (nexting.mpi, through mpi4py), checked against one process.

    mpirun -np 2 python examples/python/sharded_horde.py [--steps 3000] [--learner td]

Every sensor and 300 features at five timescales (1765 GVFs, five traces; λ = 0.9, or 0 for TDC) learn on the pen simulator.
Each rank learns its own range of them; rank 0 gathers the predictions and the weights, learns the same
Horde in one process beside its shard, and says whether the two are the same, bit for bit.
"""

import argparse
import sys
from typing import Any

import numpy as np
from mpi4py import MPI

import nexting as nx
import nexting.mpi

cb = nx.critterbot


RECORD = [1764, 0, 1000, 0]  # the GVFs whose predictions are recorded: any, in any order, repeats too


def make_horde(dimension: int, lambda_: float) -> nx.Horde:
    horde = nx.Horde(cb.sensor_count, dimension)
    for gamma in (0.0, 0.5, 0.8, 0.95, 0.9875):  # one timescale after another: each trace one block
        for sensor in range(cb.sensor_count):
            horde.add_sensor(sensor, gamma=gamma, lambda_=lambda_, scaled=True)
        for feature in range(0, 6000, 20):
            horde.add_feature(feature, gamma=gamma, lambda_=lambda_)
    return horde


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="steps of 100 ms (default 3000: 5 minutes)")
    parser.add_argument("--learner", default="td", choices=sorted(nx.LEARNERS))
    args = parser.parse_args()
    comm = MPI.COMM_WORLD

    coder = cb.tile_coder(1)
    horde = make_horde(coder.dimension, 0.0 if args.learner == "tdc" else 0.9)  # TDC has no trace
    alpha = 0.1 / coder.active_count
    options: dict[str, Any] = {"alpha": alpha, "learner": args.learner}
    if args.learner in ("gtd", "tdc"):
        options["beta"] = 0.01 * alpha
    rows = None  # the observations: rank 0's alone count
    if comm.rank == 0:
        sim = cb.PenSimulator(1)
        rows = np.vstack([sim.sensors, sim.run(args.steps)[0]])

    sharded = nexting.mpi.ShardedPipeline(comm, coder, horde, **options)
    sharded.start(rows[0] if rows is not None else None)
    predictions = sharded.run(rows[1:] if rows is not None else None, record=RECORD)
    last = sharded.gather_predictions()
    weights = sharded.gather_weights(0, len(horde))
    print(f"rank {comm.rank}: GVFs {sharded.range[0]}-{sharded.range[1]} of {sharded.size}", flush=True)
    if comm.rank != 0:
        return 0
    assert rows is not None and predictions is not None and last is not None and weights is not None  # rank 0's

    single = nx.Pipeline(coder, horde, **options)
    single.start(rows[0])
    expected = single.run(rows[1:], record=RECORD)
    same = (np.array_equal(predictions, expected) and np.array_equal(last, single.predictions)
            and all(np.array_equal(weights[i], single.weights(i)) for i in range(len(horde))))
    print(f"{args.learner} on {comm.size} rank(s), {args.steps} steps: the sharded Horde "
          f"{'equals' if same else 'DIFFERS FROM'} one process, bit for bit")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
