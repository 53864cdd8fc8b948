"""The main job's run folders, byte for byte: fixed seeds on the pen simulator, a log, the off-policy Horde
and the sharded wide Horde give files whose SHA-256 is recorded in run_folder_identity.json. A change to the
run's life cycle (its folder, checkpoints, step loop, observers) must leave them as they are.

Only the files that hold no time, PID or path are compared (step_times_us.npy, manifest.json, run.json,
summary.txt and the checkpoints hold them). The hashes are of an x86-64 build without -march=native (the
default); elsewhere the floating point may round otherwise, and the test is skipped.

NEXTING_RECORD_IDENTITY=PATH writes the hashes found to PATH instead of comparing them."""

import hashlib
import json
import os
import pathlib
import platform
import shutil
import subprocess

import pytest

from conftest import UNDER_ASAN

RECORDED = pathlib.Path(__file__).with_name("run_folder_identity.json")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")

#: Each run: its options (LOG: the shared log), whether it runs under mpirun -np 2, and its files.
ROW_FILES = ["sensors.npy", "actions.npy", "predictions.npy", "power.npy", "weights.npy"]
RUNS = {
    "simulator": (["--steps", "2500", "--seed", "4"], False, ROW_FILES),
    "simulator_double": (["--steps", "600", "--seed", "3", "--double"], False, ROW_FILES),
    # 400 steps with a checkpoint every 300, then resumed up to 700 (from the checkpoint of its end).
    "resumed": (["--steps", "400", "--seed", "5", "--checkpoint-every", "300"], False, ROW_FILES),
    "log": (["--log", "LOG", "--seed", "2"], False, ROW_FILES),
    "off_policy": (["--steps", "3000", "--seed", "6", "--off-policy"], False,
                   ROW_FILES + [f"off_policy/{name}.npy" for name in ("times", "truth", "truth_se", "gtd", "tdc", "td")]),
    "sharded": (["--gvfs", "13000", "--steps", "300", "--record-every", "7", "--seed", "1"], True,
                ["sensors.npy", "actions.npy", "predictions.npy", "weights.npy"]),
}

pytestmark = [
    pytest.mark.skipif(platform.machine() != "x86_64", reason="the hashes are of an x86-64 build"),
    pytest.mark.skipif(UNDER_ASAN, reason="mpirun is not run under the sanitizers"),
]


def sha256(path: pathlib.Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_once(program: str, tmp_path: pathlib.Path, name: str, log: pathlib.Path) -> dict[str, str]:
    args, sharded, files = RUNS[name]
    args = [str(log) if a == "LOG" else a for a in args]
    command = [program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", name, *args]
    if sharded:
        launcher = shutil.which("mpirun")
        if launcher is None:
            pytest.skip("mpirun is not installed")
        command = [launcher, "-np", "2", "--oversubscribe", *command]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600, env=ENV)
    assert result.returncode == 0, result.stderr
    if name == "resumed":
        result = subprocess.run([program, "--no-analyze", "--no-progress", "--resume", str(tmp_path / name),
                                 "--steps", "700"], capture_output=True, text=True, timeout=600, env=ENV)
        assert result.returncode == 0, result.stderr
    return {file: sha256(tmp_path / name / file) for file in files}


@pytest.mark.parametrize("name", list(RUNS))
def test_run_folder_is_byte_identical(program: str, tmp_path: pathlib.Path, critterbot_log: pathlib.Path,
                                      name: str) -> None:
    found = run_once(program, tmp_path, name, critterbot_log)
    record = os.environ.get("NEXTING_RECORD_IDENTITY")
    if record:
        path = pathlib.Path(record)
        hashes = json.loads(path.read_text()) if path.exists() else {}
        hashes[name] = found
        path.write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
        return
    expected = json.loads(RECORDED.read_text())[name]
    assert found == expected
