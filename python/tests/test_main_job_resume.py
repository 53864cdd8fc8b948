"""The C++ main job's checkpoints: a run killed with SIGKILL and resumed gives the files of a run never
interrupted, bit for bit; a damaged checkpoint is refused."""

import os
import signal
import subprocess
import time

import numpy as np
import pytest

FILES = ["sensors.npy", "actions.npy", "predictions.npy", "power.npy", "weights.npy"]


@pytest.fixture
def program(build_dir):
    path = build_dir / "examples" / "critterbot_nexting" / "critterbot_nexting"
    if not path.exists():
        pytest.skip(f"the C++ main job is not built at {path}")
    return str(path)


def main_job(program, tmp_path, *args):
    return subprocess.run([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), *args],
                          capture_output=True, text=True)


def test_a_killed_run_resumes_bit_for_bit(program, tmp_path):
    steps = 2500
    assert main_job(program, tmp_path, "--name", "full", "--steps", str(steps), "--seed", "4").returncode == 0
    killed = tmp_path / "killed"
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "killed",
                              "--steps", "1000000", "--seed", "4", "--checkpoint-every", "50"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not (killed / "checkpoint.ckpt").exists() and time.time() < deadline and child.poll() is None:
        time.sleep(0.01)
    time.sleep(0.3)  # a few hundred steps and checkpoints later
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert child.returncode == -signal.SIGKILL
    resumed = main_job(program, tmp_path, "--resume", str(killed), "--steps", str(steps))
    assert resumed.returncode == 0, resumed.stderr
    done = int(resumed.stdout.split("resumed from")[1].split("after")[1].split()[0])
    assert 0 < done < steps
    for name in FILES:
        np.testing.assert_array_equal(np.load(killed / name), np.load(tmp_path / "full" / name), err_msg=name)


def test_resume_refuses_a_damaged_or_missing_checkpoint(program, tmp_path):
    assert main_job(program, tmp_path, "--name", "run", "--steps", "120", "--checkpoint-every", "100").returncode == 0
    path = tmp_path / "run" / "checkpoint.ckpt"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    result = main_job(program, tmp_path, "--resume", str(tmp_path / "run"), "--steps", "200")
    assert result.returncode == 1 and "checksum mismatch" in result.stderr
    os.remove(path)
    result = main_job(program, tmp_path, "--resume", str(tmp_path / "run"), "--steps", "200")
    assert result.returncode == 1 and "does not exist" in result.stderr
    result = main_job(program, tmp_path, "--name", "x", "--checkpoint-every", "0")
    assert result.returncode == 2 and "--checkpoint-every needs a whole number" in result.stderr
