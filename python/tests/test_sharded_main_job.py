"""critterbot_nexting --gvfs N: the wide Horde's main job, sharded over mpirun's ranks. Its run folder on
1, 2 and 3 ranks (3 oversubscribe a 2-core machine) equals one Python bank's, bit for bit; its checkpoints
resume with the same ranks only; a killed rank stops the whole job; a signal stops it at a step boundary.
Skipped, saying why, only where mpirun is missing (make test installs it) or the program was built without
MPI, and under the sanitizers."""

import json
import os
import pathlib
import shutil
import signal
import subprocess
import time
from typing import Any

import numpy as np
import pytest

import nexting as nx
from conftest import UNDER_ASAN

cb = nx.critterbot

pytestmark = pytest.mark.skipif(UNDER_ASAN, reason="mpirun is not run under the sanitizers")

GVFS = 13000  # three timescales of 53 + 6065 questions, the last cut; two ranks cut at a trace boundary
STEPS = 300
RECORD_EVERY = 7
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")


def launch(program: str, ranks: int, *args: str) -> list[str]:
    """The command: the program alone for ranks == 0, else under mpirun -np ranks."""
    if ranks == 0:
        return [program, *args]
    launcher = shutil.which("mpirun")
    if launcher is None:
        pytest.skip("mpirun is not installed (make test installs Open MPI through scripts/bootstrap.sh)")
    return [launcher, "-np", str(ranks), "--oversubscribe", program, *args]


def run(program: str, ranks: int, *args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(launch(program, ranks, *args, "--no-progress"), capture_output=True, text=True,
                          timeout=timeout, env=ENV)


@pytest.fixture
def wide(program: str) -> str:
    """The program, where it was built with MPI."""
    probe = subprocess.run([program, "--help"], capture_output=True, text=True, env=ENV)
    if "--gvfs" not in probe.stdout:
        pytest.fail("critterbot_nexting has no --gvfs option")
    result = run(program, 0, "--gvfs", "100", "--steps", "1", "--out", "/proc/nexting-probe", "--no-weights")
    if "built with MPI" in result.stderr:
        pytest.skip("critterbot_nexting was built without MPI")
    return program


def reference(gammas: list[float], steps: int) -> dict[str, Any]:
    """One Python bank of the wide Horde (every sensor, then every feature, at each gamma, cut to GVFS)
    on the pen simulator: the sensors, the recorded predictions every RECORD_EVERY steps, the weights."""
    coder = cb.tile_coder(1)
    horde = nx.Horde(cb.sensor_count, coder.dimension)
    for gamma in gammas:
        for s in range(cb.sensor_count):
            if len(horde) < GVFS:
                horde.add_sensor(s, gamma=gamma, lambda_=0.9, scaled=True)
        for f in range(coder.dimension):
            if len(horde) < GVFS:
                horde.add_feature(f, gamma=gamma, lambda_=0.9)
    per = cb.sensor_count + coder.dimension
    recorded = [k * per + s for k in range(len(gammas)) for s in range(cb.sensor_count) if k * per + s < GVFS]
    sim = cb.PenSimulator(1)
    rows = np.vstack([sim.sensors, sim.run(steps)[0]])
    p = nx.Pipeline(coder, horde, alpha=0.1 / coder.active_count)
    p.start(rows[0])
    predictions = np.vstack([np.zeros((1, len(recorded)), np.float32), p.run(rows[1:], record=recorded)])
    return {"sensors": rows, "predictions": predictions[::RECORD_EVERY], "recorded": recorded,
            "weights": np.vstack([p.weights(i) for i in range(len(horde))]).astype(np.float32)}


_references: dict[int, dict[str, Any]] = {}


def assert_equals_one_bank(folder: pathlib.Path, steps: int) -> None:
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["steps"] == steps and manifest["gvf_count"] == GVFS
    if steps not in _references:
        _references[steps] = reference(manifest["parameters"]["gammas"], steps)
    expected = _references[steps]
    assert manifest["prediction_gvfs"] == expected["recorded"]
    assert np.array_equal(np.load(folder / "sensors.npy"), expected["sensors"])
    assert np.array_equal(np.load(folder / "predictions.npy"), expected["predictions"])
    weights = np.load(folder / "weights.npy")
    assert weights.shape == expected["weights"].shape and np.array_equal(weights, expected["weights"])


@pytest.mark.parametrize("ranks", [0, 1, 2, 3])
def test_the_run_folder_equals_one_python_bank_bit_for_bit(wide: str, tmp_path: pathlib.Path, ranks: int) -> None:
    result = run(wide, ranks, "--gvfs", str(GVFS), "--steps", str(STEPS), "--record-every", str(RECORD_EVERY),
                 "--out", str(tmp_path), "--name", "run")
    assert result.returncode == 0, result.stdout + result.stderr
    shown = max(ranks, 1)
    assert f"sharded over {shown} rank" in result.stdout and f"{GVFS} GVFs over {shown} rank" in result.stdout
    assert result.stdout.count("Summary") == 1  # rank 0 alone speaks
    assert_equals_one_bank(tmp_path / "run", STEPS)
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert len(manifest["shard_ranges"]) == shown and manifest["shard_ranges"][-1][1] == GVFS
    if ranks == 2:
        assert manifest["shard_ranges"] == [[0, 6118], [6118, GVFS]]  # cut at the second timescale's trace
    first = manifest["communication"][0]
    assert first["broadcasts"] == STEPS + 1 and first["broadcast_bytes"] == (STEPS + 1) * 8 * (3 + 53)


def test_a_checkpoint_resumes_with_the_same_ranks_only(wide: str, tmp_path: pathlib.Path) -> None:
    folder = tmp_path / "run"
    first = run(wide, 2, "--gvfs", str(GVFS), "--steps", "200", "--checkpoint-every", "80", "--record-every",
                str(RECORD_EVERY), "--out", str(tmp_path), "--name", "run")
    assert first.returncode == 0, first.stdout + first.stderr
    assert sorted(p.name for p in folder.glob("checkpoint*")) == [
        "checkpoint-rank0-step200.ckpt", "checkpoint-rank1-step200.ckpt", "checkpoint.ckpt"]
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    for ranks, says in [(3, "this job has 3"), (0, "this job has 1")]:
        refused = run(wide, ranks, "--resume", str(folder))
        assert refused.returncode != 0
        assert "was saved by 2 ranks" in refused.stderr and "mpirun -np 2" in refused.stderr and says in refused.stderr
        assert refused.stderr.count("error: --resume") == 1  # rank 0 alone says it
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before  # nothing changed
    resumed = run(wide, 2, "--resume", str(folder), "--steps", str(STEPS))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert "resumed from" in resumed.stdout and "after 200 steps" in resumed.stdout
    assert_equals_one_bank(folder, STEPS)


def ranks_of(launcher: subprocess.Popen[str]) -> dict[int, int]:
    """The pids of mpirun's ranks, by rank."""
    found: dict[int, int] = {}
    for child in pathlib.Path("/proc").iterdir():
        try:
            if not child.name.isdigit():
                continue
            parent = int((child / "stat").read_text().rsplit(")", 1)[1].split()[1])  # after "pid (comm) state"
            if parent != launcher.pid:
                continue
            environment = (child / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        for entry in environment:
            if entry.startswith(b"OMPI_COMM_WORLD_RANK="):
                found[int(entry.split(b"=")[1])] = int(child.name)
    return found


def start_long_run(wide: str, tmp_path: pathlib.Path) -> subprocess.Popen[str]:
    """A 100,000-step run on 2 ranks, once its first checkpoint is in."""
    job = subprocess.Popen(launch(wide, 2, "--gvfs", str(GVFS), "--steps", "100000", "--checkpoint-every", "100",
                                  "--record-every", str(RECORD_EVERY), "--out", str(tmp_path), "--name", "run",
                                  "--no-progress"),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    deadline = time.monotonic() + 120
    while not (tmp_path / "run" / "checkpoint.ckpt").exists() or len(ranks_of(job)) < 2:
        assert job.poll() is None and time.monotonic() < deadline, "the run ended before its first checkpoint"
        time.sleep(0.05)
    return job


def test_a_killed_rank_stops_the_whole_job_and_resume_goes_on(wide: str, tmp_path: pathlib.Path) -> None:
    job = start_long_run(wide, tmp_path)
    os.kill(ranks_of(job)[1], signal.SIGKILL)
    try:
        _, stderr = job.communicate(timeout=60)  # not left waiting in a collective
    finally:
        job.kill()
    assert job.returncode != 0
    assert "rank 1" in stderr and "signal 9" in stderr, stderr
    resumed = run(wide, 2, "--resume", str(tmp_path / "run"), "--steps", str(STEPS))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert_equals_one_bank(tmp_path / "run", STEPS)


def test_sigterm_to_the_ranks_stops_them_at_a_step_with_a_checkpoint(wide: str, tmp_path: pathlib.Path) -> None:
    job = start_long_run(wide, tmp_path)
    for pid in ranks_of(job).values():
        os.kill(pid, signal.SIGTERM)
    try:
        stdout, stderr = job.communicate(timeout=120)
    finally:
        job.kill()
    assert job.returncode == 128 + signal.SIGTERM, stdout + stderr
    assert "stopped by SIGTERM" in stderr and "mpirun -np 2 critterbot_nexting --resume" in stderr
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["status"] == "interrupted" and manifest["interrupted_by"] == "SIGTERM"
    stopped_at = manifest["steps"]
    assert sorted(p.name for p in (tmp_path / "run").glob("checkpoint*")) == [
        f"checkpoint-rank0-step{stopped_at}.ckpt", f"checkpoint-rank1-step{stopped_at}.ckpt", "checkpoint.ckpt"]
    resumed = run(wide, 2, "--resume", str(tmp_path / "run"), "--steps", str(stopped_at + 50))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert_equals_one_bank(tmp_path / "run", stopped_at + 50)


def test_wrong_options_are_named(wide: str, tmp_path: pathlib.Path) -> None:
    for args, says in [(["--gvfs", "100", "--off-policy"], "does not go with --off-policy"),
                       (["--gvfs", "100", "--serve", "127.0.0.1:9"], "does not go with --serve"),
                       (["--record-every", "5"], "--record-every goes with --gvfs"),
                       (["--no-weights"], "--no-weights goes with --gvfs"),
                       (["--gvfs", "0"], "--gvfs")]:
        result = run(wide, 0, *args, "--out", str(tmp_path))
        assert result.returncode == 2 and says in result.stderr, (args, result.stderr)
    under_mpirun = run(wide, 2, "--steps", "10", "--out", str(tmp_path))
    assert under_mpirun.returncode != 0 and "give --gvfs N" in under_mpirun.stderr
    assert under_mpirun.stderr.count("give --gvfs N") == 1
    usage = run(wide, 2, "--gvfs", "100", "--off-policy")
    assert usage.returncode != 0 and usage.stderr.count("does not go with --off-policy") == 1  # rank 0 alone
    few = run(wide, 3, "--gvfs", "2", "--steps", "10", "--out", str(tmp_path))
    assert few.returncode != 0 and "fewer GVFs than the 3 ranks" in few.stderr
    huge = run(wide, 2, "--gvfs", "100000000", "--steps", "10", "--out", str(tmp_path))
    assert huge.returncode != 0 and "GB of weights a rank" in huge.stderr and "for the 2 on this machine" in huge.stderr
    assert not list(tmp_path.iterdir())  # no run folder was left behind
