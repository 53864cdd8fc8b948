"""The life of a main-job run (issue 33's reproductions): a resume never shortens or splices a run, one
process at a time owns a run folder, every option follows one rule on resume, a run does not depend on
the directory it was started in, a log from a pipe or FIFO is read once, and a live run that loses its
robot says so. Every process is bounded by a timeout."""

import json
import os
import pathlib
import shutil
import signal
import subprocess
import time
from typing import IO

import numpy as np
import pytest

from conftest import UNDER_ASAN, free_port, start_server

SLOW = 4 if UNDER_ASAN else 1
ROWS = ["sensors.npy", "actions.npy", "predictions.npy", "power.npy"]


def main_job(program: str, *args: str, cwd: pathlib.Path | None = None, timeout: float = 120,
             stdin: IO[bytes] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([program, "--no-analyze", "--no-progress", *args], capture_output=True, text=True,
                          timeout=timeout * SLOW, cwd=cwd, stdin=stdin)


def folder_bytes(folder: pathlib.Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != "run.lock"}


def manifest(folder: pathlib.Path) -> dict[str, object]:
    result: dict[str, object] = json.loads((folder / "manifest.json").read_text())
    return result


def test_a_plain_resume_never_cuts_a_finished_run_back(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "L"
    first = main_job(program, "--steps", "1000", "--checkpoint-every", "500", "--out", str(tmp_path), "--name", "L")
    assert first.returncode == 0, first.stderr
    longer = main_job(program, "--resume", str(run), "--steps", "3000")  # no --checkpoint-every, as the README's
    assert longer.returncode == 0, longer.stderr
    assert manifest(run)["steps"] == 3000 and np.load(run / "sensors.npy").shape[0] == 3001
    before = folder_bytes(run)
    again = main_job(program, "--resume", str(run))
    assert again.returncode == 0, again.stderr
    assert "complete at 3000 steps; nothing to do" in again.stdout
    assert folder_bytes(run) == before  # resuming a finished run changes nothing
    shorter = main_job(program, "--resume", str(run), "--steps", "2000")
    assert shorter.returncode == 1 and "never shortens a run" in shorter.stderr, shorter.stderr
    assert folder_bytes(run) == before


def test_a_checkpoint_older_than_the_manifest_is_refused(program: str, tmp_path: pathlib.Path) -> None:
    """A folder left as the runs before this fix left it: a checkpoint of step 1000 beside a manifest of 3000."""
    run = tmp_path / "L"
    assert main_job(program, "--steps", "1000", "--checkpoint-every", "500", "--out", str(tmp_path),
                    "--name", "L").returncode == 0
    old = (run / "checkpoint.ckpt").read_bytes()
    assert main_job(program, "--resume", str(run), "--steps", "3000").returncode == 0
    (run / "checkpoint.ckpt").write_bytes(old)
    before = folder_bytes(run)
    result = main_job(program, "--resume", str(run), "--steps", "4000")
    assert result.returncode == 1, result.stderr
    assert "says the run did 3000 steps" in result.stderr and "lose steps 1001-3000" in result.stderr, result.stderr
    assert folder_bytes(run) == before


def test_an_interrupted_resume_of_a_run_checkpoints_its_end(program: str, tmp_path: pathlib.Path) -> None:
    """A resume without --checkpoint-every that is stopped by SIGINT leaves a checkpoint of its stop, and the
    next resume goes on from there, not from the checkpoint before."""
    run = tmp_path / "L"
    assert main_job(program, "--steps", "100", "--checkpoint-every", "100", "--out", str(tmp_path),
                    "--name", "L").returncode == 0
    sensors = run / "sensors.npy"
    size = sensors.stat().st_size
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--resume", str(run), "--steps", "100000000"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60 * SLOW
    while sensors.stat().st_size <= size + (1 << 16) and time.time() < deadline:  # a write buffer of rows later
        time.sleep(0.01)
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60 * SLOW)
    assert child.returncode == 128 + signal.SIGINT, err
    done = int(manifest(run)["steps"])  # type: ignore[call-overload]
    assert done > 100 and "To go on: critterbot_nexting --resume" in err
    result = main_job(program, "--resume", str(run), "--steps", str(done + 50))
    assert result.returncode == 0, result.stderr
    assert f"after {done} steps" in result.stdout and manifest(run)["steps"] == done + 50


def test_two_runs_with_one_name_never_share_the_folder(program: str, tmp_path: pathlib.Path) -> None:
    for trial in range(4):
        name = f"race{trial}"
        runs = [subprocess.Popen([program, "--no-analyze", "--no-progress", "--steps", "400", "--seed", str(seed),
                                  "--out", str(tmp_path), "--name", name], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for seed in (1, 2)]
        results = [(p.communicate(timeout=120 * SLOW), p.returncode) for p in runs]
        codes = sorted(code for _, code in results)
        assert codes == [0, 1], results
        (_, loser_err), _ = next(r for r in results if r[1] == 1)
        assert "in use by another run (process" in loser_err or "already holds a run" in loser_err, loser_err
        folder = tmp_path / name
        identity = json.loads((folder / "run.json").read_text())
        assert manifest(folder)["seed"] == identity["seed"] and manifest(folder)["run_id"] == identity["run_id"]


def test_a_resume_is_refused_while_another_process_holds_the_folder(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "L"
    assert main_job(program, "--steps", "100", "--checkpoint-every", "100", "--out", str(tmp_path),
                    "--name", "L").returncode == 0
    holder = subprocess.Popen([program, "--no-analyze", "--no-progress", "--resume", str(run), "--steps", "100000000",
                               "--realtime", "--checkpoint-every", "5"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 30 * SLOW
        while (run / "manifest.json").exists() and time.time() < deadline:  # the holder removes it at its start
            time.sleep(0.05)
        time.sleep(0.5)
        second = main_job(program, "--resume", str(run), "--steps", "100000000")
        assert second.returncode == 1, second.stderr
        assert f"is in use by another run (process {holder.pid}" in second.stderr, second.stderr
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.communicate(timeout=30)
    after = main_job(program, "--resume", str(run), "--steps", "300")  # a killed holder's lock is released
    assert after.returncode == 0, after.stderr
    assert manifest(run)["steps"] == 300


@pytest.mark.parametrize("option", [["--double"], ["--seed", "7"], ["--missing", "hold"], ["--skip-malformed"],
                                    ["--long-gaps", "hold"], ["--out", "elsewhere"], ["--name", "other"],
                                    ["--out", "OUT", "--name", "other"],
                                    ["--give-up-after", "5"], ["--robot-clock", "drop"], ["--log", "LOG"]])
def test_resume_refuses_an_option_that_contradicts_the_run(program: str, tmp_path: pathlib.Path,
                                                           critterbot_log: pathlib.Path, option: list[str]) -> None:
    run = tmp_path / "L"
    assert main_job(program, "--steps", "100", "--checkpoint-every", "50", "--out", str(tmp_path),
                    "--name", "L").returncode == 0
    before = folder_bytes(run)
    args = [str(critterbot_log) if a == "LOG" else str(tmp_path) if a == "OUT" else a for a in option]
    result = main_job(program, "--resume", str(run), "--steps", "200", *args)
    assert result.returncode == 1, result.stderr
    refused = option[2] if len(option) == 4 else option[0]  # --out names the right folder, --name another
    assert f"--resume: {refused} contradicts the run" in result.stderr, result.stderr
    assert folder_bytes(run) == before


def test_resume_takes_the_options_that_may_change_and_those_that_agree(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "L"
    assert main_job(program, "--steps", "100", "--checkpoint-every", "50", "--seed", "3", "--out", str(tmp_path),
                    "--name", "L").returncode == 0
    result = main_job(program, "--resume", str(run) + "/", "--steps", "200", "--seed", "3", "--missing", "error",
                      "--checkpoint-every", "70", "--out", str(tmp_path), "--name", "L")
    assert result.returncode == 0, result.stderr
    assert manifest(run)["steps"] == 200 and manifest(run)["seed"] == 3


def test_a_relative_log_resumes_from_another_directory(program: str, tmp_path: pathlib.Path,
                                                       critterbot_log: pathlib.Path) -> None:
    start = tmp_path / "start"
    start.mkdir()
    shutil.copy(critterbot_log, start / "w.crtrlog")
    first = main_job(program, "--log", "w.crtrlog", "--steps", "200", "--checkpoint-every", "100", "--out", "runs",
                     "--name", "L", cwd=start)
    assert first.returncode == 0, first.stderr
    run = start / "runs" / "L"
    assert json.loads((run / "run.json").read_text())["log"] == str(start / "w.crtrlog")
    resumed = main_job(program, "--resume", str(run), "--steps", "300", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    (start / "w.crtrlog").rename(start / "moved.crtrlog")
    moved = main_job(program, "--resume", str(run), "--steps", "400", cwd=tmp_path)
    assert moved.returncode == 1 and f"the run's log {start / 'w.crtrlog'}" in moved.stderr, moved.stderr
    assert "is missing" in moved.stderr


def test_a_fifo_log_is_read_once(program: str, tmp_path: pathlib.Path, critterbot_log: pathlib.Path) -> None:
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"cat '{critterbot_log}' > '{fifo}'"])
    try:
        fifo_run = main_job(program, "--log", str(fifo), "--out", str(tmp_path), "--name", "fifo", timeout=60)
    finally:
        writer.kill()
        writer.wait()
    assert fifo_run.returncode == 0, fifo_run.stderr
    assert "read once, so the run cannot be resumed" in fifo_run.stdout
    file_run = main_job(program, "--log", str(critterbot_log), "--out", str(tmp_path), "--name", "file",
                        "--checkpoint-every", "1000")  # a checkpoint of its end: resumable
    assert file_run.returncode == 0, file_run.stderr
    for name in ROWS:
        assert (tmp_path / "fifo" / name).read_bytes() == (tmp_path / "file" / name).read_bytes(), name
    fifo_identity = json.loads((tmp_path / "fifo" / "run.json").read_text())
    assert fifo_identity["log_fnv1a"] == json.loads((tmp_path / "file" / "run.json").read_text())["log_fnv1a"]
    assert manifest(tmp_path / "fifo")["resumable"] is False and manifest(tmp_path / "file")["resumable"] is True


def test_a_fifo_without_a_writer_ends_at_the_first_sigterm(program: str, tmp_path: pathlib.Path) -> None:
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--log", str(fifo), "--out", str(tmp_path),
                              "--name", "L"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=10 * SLOW)
    assert child.returncode == 128 + signal.SIGTERM, err
    assert "stopped by a signal while it waited" in err, err
    assert not (tmp_path / "L").exists()


def test_a_piped_log_with_checkpoints_is_refused_at_the_start(program: str, tmp_path: pathlib.Path,
                                                              critterbot_log: pathlib.Path) -> None:
    with open(critterbot_log, "rb") as log:
        cat = subprocess.Popen(["cat"], stdin=log, stdout=subprocess.PIPE)
        result = main_job(program, "--log", "/dev/stdin", "--checkpoint-every", "100", "--out", str(tmp_path),
                          "--name", "L", stdin=cat.stdout)
        cat.kill()  # the pipe was not read: the refusal comes before the log is read
        cat.wait(timeout=30)
        assert cat.stdout is not None
        cat.stdout.close()
    assert "nothing was read" in result.stderr, result.stderr
    assert result.returncode == 1, result.stderr
    assert "--checkpoint-every" in result.stderr and "cannot be resumed" in result.stderr, result.stderr
    assert not (tmp_path / "L").exists()


def test_a_nan_option_is_refused(program: str, tmp_path: pathlib.Path) -> None:
    for value in ("nan", "NaN", "inf", "-nan"):
        result = main_job(program, "--connect", "127.0.0.1:9", "--give-up-after", value, "--out", str(tmp_path))
        assert result.returncode == 2 and "--give-up-after" in result.stderr and "finite" in result.stderr, result.stderr


# --- The end of a live run ----------------------------------------------------------------------------


def test_a_failed_live_start_leaves_no_folder(program: str, tmp_path: pathlib.Path) -> None:
    result = main_job(program, "--connect", f"127.0.0.1:{free_port()}", "--give-up-after", "1", "--out",
                      str(tmp_path), "--name", "L", timeout=60)
    assert result.returncode == 1 and "no first observation" in result.stderr, result.stderr
    assert "no run folder was made" in result.stderr
    assert not (tmp_path / "L").exists()


def test_a_live_run_that_loses_its_robot_says_so(program: str, server_program: str, tmp_path: pathlib.Path) -> None:
    port = free_port()
    server = start_server(server_program, port)
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--connect", f"127.0.0.1:{port}", "--steps",
                              "100000", "--give-up-after", "2", "--out", str(tmp_path), "--name", "L"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.0)
        server.kill()
        server.wait()
        out, err = child.communicate(timeout=60 * SLOW)
    finally:
        server.kill()
        child.kill()
    assert child.returncode == 3, err
    assert "the robot was lost" in err
    m = manifest(tmp_path / "L")
    assert m["status"] == "robot_lost" and m["resumable"] is False
    without_data = [line for line in out.splitlines() if "ms without data" in line]
    assert without_data and " 0 ms without data" not in without_data[0], out


def test_ctrl_c_on_a_live_run_does_not_advise_a_resume(program: str, server_program: str,
                                                       tmp_path: pathlib.Path) -> None:
    port = free_port()
    server = start_server(server_program, port)
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--connect", f"127.0.0.1:{port}", "--steps",
                              "100000", "--out", str(tmp_path), "--name", "L"], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.0)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60 * SLOW)
    finally:
        child.kill()
        server.kill()
        server.wait()
    assert child.returncode == 128 + signal.SIGINT, err
    assert "--resume" not in err and "It cannot be resumed" in err, err
    assert "resume with --resume" not in out
    assert manifest(tmp_path / "L")["status"] == "interrupted" and not (tmp_path / "L" / "checkpoint.ckpt").exists()


def test_a_plain_resume_never_cuts_a_finished_wide_run_back(program: str, tmp_path: pathlib.Path) -> None:
    """The --gvfs job (in one process) under the same rule."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    wide = ["--gvfs", "300", "--record-every", "10"]

    def job(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([program, "--no-progress", *args], capture_output=True, text=True,
                              timeout=120 * SLOW, env=env)

    first = job(*wide, "--steps", "100", "--checkpoint-every", "50", "--out", str(tmp_path), "--name", "W")
    if first.returncode != 0 and "lacks" in first.stderr:
        pytest.skip("this build of the main job has no MPI (the wide Horde's job)")
    assert first.returncode == 0, first.stderr
    run = tmp_path / "W"
    longer = job("--resume", str(run), "--steps", "300")
    assert longer.returncode == 0, longer.stderr
    assert manifest(run)["steps"] == 300 and np.load(run / "sensors.npy").shape[0] == 301
    before = folder_bytes(run)
    again = job("--resume", str(run))
    assert again.returncode == 0 and "complete at 300 steps; nothing to do" in again.stdout, again.stderr
    assert folder_bytes(run) == before
    shorter = job("--resume", str(run), "--steps", "200")
    assert shorter.returncode == 1 and "more than --steps 200" in shorter.stderr, shorter.stderr
    assert folder_bytes(run) == before


def test_pen_server_refuses_a_nan_speed(server_program: str) -> None:
    for value in ("nan", "inf"):
        result = subprocess.run([server_program, "--port", "0", "--speed", value], capture_output=True, text=True,
                                timeout=20)
        assert result.returncode != 0 and "--speed" in result.stderr and "finite" in result.stderr, result.stderr


# --- The outside attack on the above (issue 33's second round, from a helper): each a reproduction ---------


def start_holder(program: str, run: pathlib.Path, *args: str) -> subprocess.Popen[str]:
    """A --resume of run that goes on for a long time, once it has taken the folder (its manifest is gone)."""
    holder = subprocess.Popen([program, "--no-analyze", "--no-progress", "--resume", str(run), "--steps", "100000000",
                               "--realtime", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30 * SLOW
    while (run / "manifest.json").exists() and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(0.3)
    return holder


def short_run(program: str, tmp_path: pathlib.Path, name: str, *args: str) -> pathlib.Path:
    result = main_job(program, "--steps", "100", "--checkpoint-every", "50", "--out", str(tmp_path), "--name", name,
                      *args)
    assert result.returncode == 0, result.stderr
    return tmp_path / name


def test_the_lock_holds_when_run_lock_is_deleted_or_a_symlink(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    holder = start_holder(program, run)
    try:
        (run / "run.lock").unlink()  # the lock is on the folder itself, not on this file
        second = main_job(program, "--resume", str(run), "--steps", "3000")
        assert second.returncode == 1 and "is in use by another run" in second.stderr, second.stderr
        fresh = main_job(program, "--steps", "100", "--out", str(tmp_path), "--name", "L")
        assert fresh.returncode == 1 and "is in use by another run" in fresh.stderr, fresh.stderr
    finally:
        holder.kill()
        holder.communicate(timeout=30)
    other = short_run(program, tmp_path, "S")
    sensors = np.load(other / "sensors.npy")
    (other / "run.lock").unlink()
    (other / "run.lock").symlink_to("sensors.npy")  # a symlink put there is replaced, never written through
    result = main_job(program, "--resume", str(other), "--steps", "150")
    assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(np.load(other / "sensors.npy")[:101], sensors)
    assert not (other / "run.lock").is_symlink() and np.load(other / "sensors.npy").shape[0] == 151


def test_a_resume_of_a_folder_that_holds_no_run_writes_nothing(program: str, tmp_path: pathlib.Path) -> None:
    folder = tmp_path / "notarun"
    folder.mkdir()
    (folder / "run.lock").write_text("mine\n")
    result = main_job(program, "--resume", str(folder))
    assert result.returncode == 1 and "does not exist" in result.stderr, result.stderr
    assert (folder / "run.lock").read_text() == "mine\n" and sorted(p.name for p in folder.iterdir()) == ["run.lock"]


def test_a_signal_after_the_last_step_leaves_a_whole_run(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "L"
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--steps", "3000", "--out", str(tmp_path),
                              "--name", "L"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60 * SLOW
    while not (run / "weights.npy").exists() and time.time() < deadline and child.poll() is None:
        time.sleep(0.001)
    child.send_signal(signal.SIGINT)  # while the files after the loop are written
    _, err = child.communicate(timeout=60 * SLOW)
    assert child.returncode in (0, 128 + signal.SIGINT, -signal.SIGINT), err
    assert manifest(run)["status"] == "complete" and manifest(run)["steps"] == 3000
    assert np.load(run / "weights.npy").shape[0] == 2161


def test_ctrl_c_twice_keeps_the_checkpoint_and_the_manifest(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "L"
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--steps", "100000000", "--out",
                              str(tmp_path), "--name", "L"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60 * SLOW
    while not (run / "sensors.npy").exists() and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(0.5)
    child.send_signal(signal.SIGINT)
    time.sleep(0.1)  # while the stop's checkpoint is saved
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60 * SLOW)
    assert "stopping at the next step boundary" in err
    done = int(manifest(run)["steps"])  # type: ignore[call-overload]
    assert manifest(run)["status"] == "interrupted" and (run / "checkpoint.ckpt").exists()
    result = main_job(program, "--resume", str(run), "--steps", str(done + 10))
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("content", ['{"steps": -5}', '{"steps": 1e20}', '{"steps": 18446744073709551615}',
                                     "FIFO", "UNREADABLE"])
def test_a_manifest_that_cannot_be_checked_refuses_the_resume(program: str, tmp_path: pathlib.Path,
                                                              content: str) -> None:
    run = short_run(program, tmp_path, "L")
    path = run / "manifest.json"
    path.unlink()
    if content == "FIFO":
        os.mkfifo(path)
    elif content == "UNREADABLE":
        if os.geteuid() == 0:
            path.write_text('{"steps": 100}')  # root reads it anyway: a directory cannot be read as a file
            path.unlink()
            path.mkdir()
        else:
            path.write_text('{"steps": 100}')
            path.chmod(0)
    else:
        path.write_text(content)
    result = main_job(program, "--resume", str(run), "--steps", "200", timeout=30)
    assert result.returncode == 1 and "manifest.json" in result.stderr, result.stderr
    assert "nothing was changed" in result.stderr


def test_a_complete_run_missing_its_end_files_is_finished_again(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    weights = (run / "weights.npy").read_bytes()
    (run / "weights.npy").unlink()
    (run / "summary.txt").unlink()
    result = main_job(program, "--resume", str(run))
    assert result.returncode == 0 and "nothing to do" not in result.stdout, result.stdout
    assert (run / "weights.npy").read_bytes() == weights and (run / "summary.txt").exists()


def test_a_resume_keeps_the_runs_checkpoint_interval(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    sensors = run / "sensors.npy"
    size = sensors.stat().st_size
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--resume", str(run), "--steps", "100000000"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60 * SLOW
    while sensors.stat().st_size <= size + 4 * (1 << 16) and time.time() < deadline:
        time.sleep(0.01)
    child.kill()
    child.wait()
    result = main_job(program, "--resume", str(run), "--steps", "1")  # refused, saying the steps done
    assert result.returncode == 1, result.stderr
    done = int(result.stderr.split("the run has done ")[1].split()[0])
    assert done > 100 and done % 50 == 0, result.stderr  # a checkpoint of the killed resume, every 50 steps


def test_a_wide_resume_with_a_missing_shard_changes_nothing(program: str, tmp_path: pathlib.Path) -> None:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    first = subprocess.run([program, "--no-progress", "--gvfs", "300", "--steps", "100", "--checkpoint-every", "50",
                            "--out", str(tmp_path), "--name", "W"], capture_output=True, text=True, timeout=120, env=env)
    if first.returncode != 0 and "lacks" in first.stderr:
        pytest.skip("this build of the main job has no MPI (the wide Horde's job)")
    assert first.returncode == 0, first.stderr
    run = tmp_path / "W"
    (run / "checkpoint-rank0-step100.ckpt").unlink()
    before = folder_bytes(run)
    result = subprocess.run([program, "--no-progress", "--resume", str(run), "--steps", "200"], capture_output=True,
                            text=True, timeout=120, env=env)
    assert result.returncode == 1 and "is missing" in result.stderr, result.stderr
    assert folder_bytes(run) == before


def test_a_wide_run_waiting_on_a_fifo_ends_at_the_first_sigterm(program: str, tmp_path: pathlib.Path) -> None:
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    child = subprocess.Popen([program, "--no-progress", "--gvfs", "300", "--log", str(fifo), "--out", str(tmp_path),
                              "--name", "W"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=dict(os.environ, OMP_NUM_THREADS="1"))
    time.sleep(1.0)
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=20 * SLOW)
    if "lacks" in err:
        pytest.skip("this build of the main job has no MPI (the wide Horde's job)")
    assert child.returncode == 128 + signal.SIGTERM, err
    assert not (tmp_path / "W").exists()


# --- The second outside attack (issue 33, from a helper): each a reproduction ------------------------------


def test_a_resumed_log_run_keeps_its_own_step_count(program: str, tmp_path: pathlib.Path,
                                                     critterbot_log: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L", "--log", str(critterbot_log))
    result = main_job(program, "--resume", str(run))  # not to the log's end (498 steps)
    assert result.returncode == 0 and "complete at 100 steps; nothing to do" in result.stdout, result.stdout
    assert "(give --steps N to go on)" in result.stdout and manifest(run)["steps"] == 100


def test_resumable_says_whether_a_checkpoint_of_the_end_is_there(program: str, tmp_path: pathlib.Path) -> None:
    plain = main_job(program, "--steps", "50", "--out", str(tmp_path), "--name", "plain")
    assert plain.returncode == 0, plain.stderr
    assert manifest(tmp_path / "plain")["resumable"] is False
    assert manifest(short_run(program, tmp_path, "L"))["resumable"] is True
    refused = main_job(program, "--resume", str(tmp_path / "plain"), "--steps", "60")
    assert refused.returncode == 1 and '"resumable": false' in refused.stderr, refused.stderr


def test_an_interrupted_off_policy_run_says_it_cannot_be_resumed(program: str, tmp_path: pathlib.Path) -> None:
    child = subprocess.Popen([program, "--no-analyze", "--no-progress", "--off-policy", "--steps", "100000", "--out",
                              str(tmp_path), "--name", "L"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60 * SLOW
    while not (tmp_path / "L" / "sensors.npy").exists() and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(0.5)
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=120 * SLOW)
    assert child.returncode == 128 + signal.SIGTERM, err
    assert "It cannot be resumed: the off-policy Horde is not checkpointed" in err and "--resume" not in err, err
    assert manifest(tmp_path / "L")["resumable"] is False and not (tmp_path / "L" / "checkpoint.ckpt").exists()


def test_a_complete_run_with_damaged_rows_is_not_called_complete(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    with open(run / "sensors.npy", "r+b") as f:
        f.truncate(30000)
    result = main_job(program, "--resume", str(run))
    assert result.returncode == 1 and "nothing to do" not in result.stdout, result.stdout
    assert "sensors.npy" in result.stderr, result.stderr


def test_a_run_whose_folder_is_moved_stops_instead_of_splicing(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    holder = start_holder(program, run, "--checkpoint-every", "5")
    run.rename(tmp_path / "moved")
    other = main_job(program, "--steps", "30", "--out", str(tmp_path), "--name", "L")  # a new run takes the name
    assert other.returncode == 0, other.stderr
    _, err = holder.communicate(timeout=60 * SLOW)
    assert holder.returncode == 1 and "was moved or replaced while this run held it" in err, err
    assert manifest(run)["steps"] == 30 and np.load(run / "sensors.npy").shape[0] == 31  # the new run, whole
    assert json.loads((run / "run.json").read_text())["run_id"] == manifest(run)["run_id"]


def test_a_resume_that_cannot_open_a_row_file_keeps_the_manifest(program: str, tmp_path: pathlib.Path) -> None:
    run = short_run(program, tmp_path, "L")
    if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(run / "power.npy")],
                                                       capture_output=True).returncode != 0:
        pytest.skip("chattr +i is not available here")
    try:
        before = folder_bytes(run)
        result = main_job(program, "--resume", str(run), "--steps", "200")
        assert result.returncode == 1 and "power.npy" in result.stderr, result.stderr
        assert folder_bytes(run) == before  # the manifest included
    finally:
        subprocess.run(["chattr", "-i", str(run / "power.npy")], capture_output=True)
