"""nexting.mpi: the Horde sharded over MPI ranks through mpi4py, run under mpirun with 1, 2 and 3 ranks
(3 oversubscribe a 2-core machine). Skipped, saying why, only where mpirun or mpi4py is missing (make
test installs both), and under the sanitizers (the C++ sharded tests run there)."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

import nexting
import nexting.mpi
from conftest import UNDER_ASAN

pytestmark = pytest.mark.skipif(UNDER_ASAN, reason="mpirun is not run under the sanitizers")


def mpirun(ranks: int, *args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    launcher = shutil.which("mpirun")
    if launcher is None:
        pytest.skip("mpirun is not installed (make test installs Open MPI through scripts/bootstrap.sh)")
    pytest.importorskip("mpi4py")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
    return subprocess.run([launcher, "-np", str(ranks), "--oversubscribe", sys.executable, *args],
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.mark.parametrize("ranks, learner", [(1, "td"), (2, "td"), (3, "td"), (2, "replacing_td"),
                                            (2, "true_online_td"), (2, "gtd"), (3, "tdc")])
def test_the_sharded_horde_equals_one_process_bit_for_bit(repo: pathlib.Path, ranks: int, learner: str) -> None:
    result = mpirun(ranks, str(repo / "examples" / "python" / "sharded_horde.py"), "--steps", "600",
                    "--learner", learner)
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"{learner} on {ranks} rank(s), 600 steps: the sharded Horde equals one process, bit for bit" \
        in result.stdout, result.stdout
    assert result.stdout.count("rank ") >= ranks


def test_a_step_refused_everywhere_changes_nothing_and_one_refused_somewhere_is_named() -> None:
    result = mpirun(2, str(pathlib.Path(__file__).with_name("mpi_refusals.py")))
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.count("refusals as expected") == 2, result.stdout


def test_shard_ranges_and_subsets_in_process() -> None:
    assert nexting.mpi.shard_ranges([0] * 10, 3) == [(0, 3), (3, 6), (6, 10)]
    assert nexting.mpi.shard_ranges([0] * 6 + [1] * 4, 2) == [(0, 6), (6, 10)]  # at the group boundary
    with pytest.raises(ValueError, match="4 shards for 3 GVFs"):
        nexting.mpi.shard_ranges([0, 0, 0], 4)
    with pytest.raises(ValueError, match="must be > 0"):
        nexting.mpi.shard_ranges([0, 0, 0], 0)
    h = nexting.Horde(4, 10, signals=["power"])
    h.add_sensor(2, gamma=0.5, lambda_=0.9, scaled=True)
    h.add_feature(7, gamma=0.9, lambda_=0.9)
    h.add_signal("power", gamma=0.9, lambda_=0.5)
    part = h.subset(1, 3)
    assert part.questions == h.questions[1:3] and len(part.trace_groups) == 2
    assert h.subset(0, 3).questions == h.questions and len(h.subset(2, 2)) == 0
    with pytest.raises(ValueError, match=r"Horde.subset: \[2, 4\) is out of range for 3 questions"):
        h.subset(2, 4)
    with pytest.raises(TypeError, match="must be an integer"):
        h.subset(0.5, 2)  # type: ignore[arg-type]
