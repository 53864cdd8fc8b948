"""The C++ main job's checkpoints: a run killed with SIGKILL and resumed gives the files of a run never
interrupted, bit for bit; a damaged checkpoint is refused."""

import json
import os
import pathlib
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

FILES = ["sensors.npy", "actions.npy", "predictions.npy", "power.npy", "weights.npy"]


def main_job(program: str, tmp_path: pathlib.Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), *args],
                          capture_output=True, text=True)


def test_a_killed_run_resumes_bit_for_bit(program: str, tmp_path: pathlib.Path) -> None:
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


def test_resume_refuses_a_damaged_or_missing_checkpoint(program: str, tmp_path: pathlib.Path) -> None:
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
    assert result.returncode == 2 and "--checkpoint-every: Value 0 not in range 1 to 1000000000" in result.stderr


def file_bytes(folder: pathlib.Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.suffix == ".npy"}


@pytest.fixture
def seed_1_run(program: str, tmp_path: pathlib.Path) -> pathlib.Path:
    """A seed-1 run of 120 steps with its checkpoint, to be resumed up to 200."""
    assert main_job(program, tmp_path, "--name", "seed1", "--steps", "120", "--checkpoint-every", "50").returncode == 0
    return tmp_path / "seed1"


@pytest.mark.parametrize("other, differs", [
    (["--seed", "2"], "seed: 2 in the checkpoint, 1 in the run folder"),
    (["--double"], "precision: float64 in the checkpoint, float32 in the run folder"),
    (["--log", "LOG"], "source: log LOG in the checkpoint, simulator in the run folder"),
    ([], "run id"),  # the same options, another run
])
def test_resume_refuses_another_runs_checkpoint(program: str, tmp_path: pathlib.Path, seed_1_run: pathlib.Path,
                                                critterbot_log: pathlib.Path, other: list[str], differs: str) -> None:
    other = [str(critterbot_log) if a == "LOG" else a for a in other]
    differs = differs.replace("LOG", str(critterbot_log))
    assert main_job(program, tmp_path, "--name", "other", "--steps", "120", "--checkpoint-every", "50",
                    *other).returncode == 0
    shutil.copy(tmp_path / "other" / "checkpoint.ckpt", seed_1_run / "checkpoint.ckpt")
    before = file_bytes(seed_1_run)
    result = main_job(program, tmp_path, "--resume", str(seed_1_run), "--steps", "200")
    assert result.returncode == 1, result.stdout
    assert "does not belong to the run in" in result.stderr and differs in result.stderr, result.stderr
    assert file_bytes(seed_1_run) == before  # nothing changed


def test_resume_refuses_another_runs_npy_file(program: str, tmp_path: pathlib.Path, seed_1_run: pathlib.Path) -> None:
    assert main_job(program, tmp_path, "--name", "seed2", "--steps", "120", "--seed", "2").returncode == 0
    shutil.copy(tmp_path / "seed2" / "predictions.npy", seed_1_run / "predictions.npy")
    result = main_job(program, tmp_path, "--resume", str(seed_1_run), "--steps", "200")
    assert result.returncode == 1, result.stdout
    assert "predictions.npy" in result.stderr and "not the rows this checkpoint was saved with" in result.stderr


def test_resume_refuses_a_log_edited_since_the_run_started(program: str, tmp_path: pathlib.Path,
                                                           critterbot_log: pathlib.Path) -> None:
    log = tmp_path / "copy.crtrlog"
    shutil.copy(critterbot_log, log)
    assert main_job(program, tmp_path, "--name", "log", "--log", str(log), "--steps", "120",
                    "--checkpoint-every", "50").returncode == 0
    text = log.read_text().splitlines()
    text[300] = text[300].replace(" 14", " 15", 1)  # one reading changed, same path, same size
    log.write_text("\n".join(text) + "\n")
    result = main_job(program, tmp_path, "--resume", str(tmp_path / "log"), "--steps", "200")
    assert result.returncode == 1, result.stdout
    assert f"the log {log} has changed since the run started" in result.stderr, result.stderr


def test_a_fresh_run_refuses_a_folder_holding_a_run(program: str, tmp_path: pathlib.Path,
                                                    seed_1_run: pathlib.Path) -> None:
    before = file_bytes(seed_1_run)
    result = main_job(program, tmp_path, "--name", "seed1", "--steps", "50")
    assert result.returncode == 1 and "already holds a run" in result.stderr and "--resume" in result.stderr
    assert file_bytes(seed_1_run) == before


def test_a_run_killed_after_its_last_checkpoint_is_finished_by_resume(program: str, tmp_path: pathlib.Path) -> None:
    steps = 300
    assert main_job(program, tmp_path, "--name", "full", "--steps", str(steps), "--seed", "5").returncode == 0
    # A real kill just after the last checkpoint appears, while the weights are written (best effort: the
    # manifest may already be there), ...
    killed = tmp_path / "killed"
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "killed",
                              "--steps", str(steps), "--seed", "5", "--checkpoint-every", str(steps)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not (killed / "checkpoint.ckpt").exists() and child.poll() is None:
        time.sleep(0.002)
    child.send_signal(signal.SIGKILL)
    child.wait()
    # ... and, to be sure of the case, everything after the checkpoint removed, as a kill before it would.
    for name in ("manifest.json", "summary.txt", "weights.npy", "step_times_us.npy"):
        (killed / name).unlink(missing_ok=True)
    (killed / "checkpoint.ckpt.tmp").write_bytes(b"\0" * 4096)  # a save cut short by a kill
    (killed / "manifest.json.tmp").write_text("{\"trunc")
    resumed = main_job(program, tmp_path, "--resume", str(killed))
    assert resumed.returncode == 0, resumed.stderr
    assert "all its steps" in resumed.stdout
    for name in FILES + ["step_times_us.npy"]:
        assert (killed / name).exists(), name
    for name in FILES:
        np.testing.assert_array_equal(np.load(killed / name), np.load(tmp_path / "full" / name), err_msg=name)
    manifest = json.loads((killed / "manifest.json").read_text())
    assert manifest["steps"] == steps
    assert sorted(p.name for p in killed.iterdir() if p.name.endswith(".tmp")) == []
    # Resuming a finished run again is harmless, and asking for fewer steps than done is an error.
    assert main_job(program, tmp_path, "--resume", str(killed)).returncode == 0
    fewer = main_job(program, tmp_path, "--resume", str(killed), "--steps", "100")
    assert fewer.returncode == 1 and "has done 300 steps already" in fewer.stderr


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_run_cleanly_and_it_resumes_bit_for_bit(program: str, tmp_path: pathlib.Path,
                                                                    sig: signal.Signals, code: int) -> None:
    steps = 2000
    assert main_job(program, tmp_path, "--name", "full", "--steps", str(steps), "--seed", "6").returncode == 0
    stopped = tmp_path / "stopped"
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "stopped",
                              "--steps", "1000000", "--seed", "6"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             # a shell's background job starts with SIGINT ignored, which the program keeps
                             preexec_fn=lambda: signal.signal(sig, signal.SIG_DFL))
    predictions = stopped / "predictions.npy"
    deadline = time.time() + 60
    while time.time() < deadline and child.poll() is None and (
            not predictions.exists() or predictions.stat().st_size < 128 + 100 * 213 * 4):
        time.sleep(0.005)  # until some rows are written, in the middle of a buffer
    child.send_signal(sig)
    out, err = child.communicate(timeout=60)
    assert child.returncode == code, err
    manifest = json.loads((stopped / "manifest.json").read_text())
    reached = manifest["steps"]
    assert manifest["status"] == "interrupted" and manifest["interrupted_by"] == signal.Signals(sig).name
    assert 0 < reached < steps
    for name, rows in [("sensors.npy", reached + 1), ("predictions.npy", reached + 1), ("actions.npy", reached),
                       ("power.npy", reached), ("step_times_us.npy", reached)]:
        assert np.load(stopped / name).shape[0] == rows, name  # headers fixed: every row loads
    assert f"--resume {stopped}" in err
    resumed = main_job(program, tmp_path, "--resume", str(stopped), "--steps", str(steps))
    assert resumed.returncode == 0, resumed.stderr
    for name in FILES:
        np.testing.assert_array_equal(np.load(stopped / name), np.load(tmp_path / "full" / name), err_msg=name)
    assert json.loads((stopped / "manifest.json").read_text())["status"] == "complete"


def test_ranges_measured_from_a_log_are_used_recorded_and_kept_by_a_resumed_run(program: str, tmp_path: pathlib.Path,
                                                                                 critterbot_log: pathlib.Path) -> None:
    log = str(critterbot_log)
    assert main_job(program, tmp_path, "--name", "limits", "--steps", "400").returncode == 0
    assert main_job(program, tmp_path, "--name", "full", "--steps", "400", "--ranges-from", log).returncode == 0
    limits = json.loads((tmp_path / "limits" / "manifest.json").read_text())
    full = json.loads((tmp_path / "full" / "manifest.json").read_text())
    assert limits["ranges_from"] == "sensor limits" and full["ranges_from"] == log
    by_name = {s["name"]: s for s in full["sensors"]}
    thermal, flag = by_name["Thermal0"], by_name["OverheatingFlag"]
    assert thermal["range_from"] == "measured" and thermal["limits"] == [0, 65535]
    assert 14000 < thermal["lo"] < thermal["hi"] < 16000  # the log's own span, not the 16-bit range
    assert flag["range_from"] == "sensor limits" and flag["lo"] == 0 and flag["hi"] == 1  # it never changes there
    share = {s["name"]: s["share_used"] for s in limits["sensors"]}
    assert share["Thermal0"] < 0.02 < share["IRDistance0"]  # the simulator barely moves Thermal in 16 bits
    # Other ranges, other features: the predictions differ from the run over the sensor limits.
    assert not np.array_equal(np.load(tmp_path / "limits" / "predictions.npy"),
                              np.load(tmp_path / "full" / "predictions.npy"))

    # A resumed run takes its ranges from the checkpoint, not from the log (which could have changed).
    assert main_job(program, tmp_path, "--name", "part", "--steps", "200", "--ranges-from", log,
                    "--checkpoint-every", "100").returncode == 0
    other = main_job(program, tmp_path, "--resume", str(tmp_path / "part"), "--steps", "400", "--ranges-from", "x.crtrlog")
    assert other.returncode == 1 and "--resume: --ranges-from contradicts the run" in other.stderr
    resumed = main_job(program, tmp_path, "--resume", str(tmp_path / "part"), "--steps", "400")
    assert resumed.returncode == 0, resumed.stderr
    for name in FILES:
        np.testing.assert_array_equal(np.load(tmp_path / "part" / name), np.load(tmp_path / "full" / name), err_msg=name)
    assert json.loads((tmp_path / "part" / "manifest.json").read_text())["sensors"] == full["sensors"]


def test_ranges_from_a_bad_log_are_refused_before_the_run_starts(program: str, tmp_path: pathlib.Path) -> None:
    bad = tmp_path / "bad.crtrlog"
    bad.write_text("not a log\n")
    result = main_job(program, tmp_path, "--name", "r", "--steps", "50", "--ranges-from", str(bad))
    assert result.returncode == 1 and str(bad) in result.stderr
    assert not (tmp_path / "r").exists()
