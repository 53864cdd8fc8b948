"""Run by test_mpi.py under mpirun -np 2: how a sharded step that is refused ends, on every rank: refused
everywhere (each rank checks the same inputs) with nothing changed, or refused by one rank only (a GVF
that diverges), which every rank hears of as ShardError."""

import math
import sys

import numpy as np
from mpi4py import MPI

import nexting as nx
import nexting.mpi

cb = nx.critterbot
comm = MPI.COMM_WORLD
coder = cb.tile_coder(1)
horde = nx.Horde(cb.sensor_count, coder.dimension, signals=["power"], policies=["forward"])
for sensor in range(cb.sensor_count):
    horde.add_sensor(sensor, gamma=0.9, lambda_=0.9, scaled=True)
horde.add_signal("power", gamma=0.5, lambda_=0.9)  # a trace of its own, on the last rank only
horde.add_sensor(0, gamma=0.9, lambda_=0.9, policy="forward")  # and an off-policy one
sharded = nexting.mpi.ShardedPipeline(comm, coder, horde, alpha=0.1 / coder.active_count)
sim = cb.PenSimulator(1)
rows = np.vstack([sim.sensors, sim.run(20)[0]])
sharded.start(rows[0], signals={"power": 0.0})
sharded.step(rows[1], signals={"power": 1.0}, policies={"forward": 0.5}, behaviour=0.5)
before = sharded.gather_predictions()

# A NaN reading: every rank checks the same values, so every rank refuses it, with nothing changed.
bad = rows[2].copy()
bad[3] = math.nan
try:
    sharded.step(bad, signals={"power": 1.0}, policies={"forward": 0.5}, behaviour=0.5)
    print(f"rank {comm.rank}: the NaN reading was taken", flush=True)
    sys.exit(1)
except ValueError as e:
    assert "not finite" in str(e), e
after = sharded.gather_predictions()
if comm.rank == 0:
    assert before is not None and after is not None  # rank 0 gathers
    assert np.array_equal(before, after), "a refused step changed the predictions"

# A NaN signal is part of the observation's row: refused everywhere too.
try:
    sharded.step(rows[2], signals={"power": math.nan}, policies={"forward": 0.5}, behaviour=0.5)
    sys.exit(1)
except ValueError as e:
    assert "not finite" in str(e), e

# So is a target policy's probability above 1: each rank checks every declared input.
try:
    sharded.step(rows[2], signals={"power": 1.0}, policies={"forward": 1.5}, behaviour=0.5)
    sys.exit(1)
except ValueError as e:
    assert "a probability must be in [0, 1]" in str(e), e

# A prediction that overflows float32 is one rank's own: the power GVF, on the last rank, diverges on a
# huge signal while the other ranks take the step. Every rank then hears of it.
try:
    for t in range(3, 20):
        sharded.step(rows[t], signals={"power": 3e38}, policies={"forward": 0.5}, behaviour=0.5)
    print(f"rank {comm.rank}: nothing diverged", flush=True)
    sys.exit(1)
except nexting.mpi.ShardError as e:
    assert f"rank {comm.size - 1} refused the step" in str(e) and "out of step" in str(e), e
print(f"rank {comm.rank}: refusals as expected", flush=True)
