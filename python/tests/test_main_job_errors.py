"""The C++ main job on bad arguments and bad input: a clear error naming what was wrong, and nothing
written where it should not be."""

import json
import pathlib
import subprocess
from typing import Any

import pytest

from conftest import UNDER_ASAN, limit_memory


def main_job(program: str, *args: str, timeout: float = 60, **kwargs: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([program, "--no-analyze", "--no-progress", *args], capture_output=True, text=True,
                          timeout=timeout, **kwargs)


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "/abs", "../escape"])
def test_name_must_be_one_plain_folder_name(program: str, tmp_path: pathlib.Path, name: str) -> None:
    out = tmp_path / "runs"
    out.mkdir()
    result = main_job(program, "--out", str(out), "--name", name, "--steps", "3")
    assert result.returncode == 2, result.stdout
    assert "--name" in result.stderr and repr(name)[1:-1] in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"] and not any(out.iterdir())


def test_the_command_line_takes_both_forms_and_names_a_bad_option(program: str, tmp_path: pathlib.Path) -> None:
    # CLI11: --steps=N and --steps N alike (the hand-written parser refused the first)
    for name, form in (("equals", ["--steps=7"]), ("space", ["--steps", "7"])):
        result = main_job(program, "--out", str(tmp_path), "--name", name, *form)
        assert result.returncode == 0, result.stderr
        manifest = json.loads((tmp_path / name / "manifest.json").read_text())
        assert manifest["steps"] == 7 and manifest["status"] == "complete"
    for args, message in [(["--steps", "0"], "--steps: Value 0 not in range"), (["--steps=x"], "--steps"),
                          (["--bogus"], "--bogus"), (["--missing", "sometimes"], "--missing: sometimes not in"),
                          (["--long-gaps=never"], "--long-gaps: never not in")]:
        result = main_job(program, "--out", str(tmp_path), *args)
        assert result.returncode == 2 and message in result.stderr, (args, result.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["equals", "space"]  # a usage error writes nothing
    help_text = subprocess.run([program, "--help"], capture_output=True, text=True, timeout=30)
    assert help_text.returncode == 0 and "--checkpoint-every" in help_text.stdout


def test_runs_started_in_the_same_second_get_folders_of_their_own(program: str, tmp_path: pathlib.Path) -> None:
    runs = [subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--steps", "20"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in range(3)]
    for run in runs:
        assert run.stderr is not None  # stderr=PIPE
        assert run.wait(timeout=60) == 0, run.stderr.read()
    folders = sorted(p.name for p in tmp_path.iterdir())
    assert len(folders) == 3 and all((tmp_path / f / "manifest.json").exists() for f in folders)


def test_a_log_without_newlines_fails_at_the_line_bound(program: str, tmp_path: pathlib.Path) -> None:
    for skip in ([], ["--skip-malformed"]):
        result = main_job(program, "--out", str(tmp_path), "--name", "zero", "--log", "/dev/zero", *skip, timeout=20)
        assert result.returncode == 1
        assert "/dev/zero:1: header line longer than 1048576 bytes" in result.stderr
    assert not (tmp_path / "zero").exists()


def test_resume_refuses_a_checkpoint_that_is_not_a_file(program: str, tmp_path: pathlib.Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "checkpoint.ckpt").symlink_to("/dev/zero")
    result = main_job(program, "--resume", str(run), timeout=20, preexec_fn=limit_memory)
    assert result.returncode == 1
    assert "checkpoint.ckpt is not a regular file" in result.stderr


def test_one_time_stamp_outlier_is_one_bad_line(program: str, tmp_path: pathlib.Path,
                                                 critterbot_log: pathlib.Path) -> None:
    lines = critterbot_log.read_text().splitlines()
    fields = lines[100].split(" ")
    fields[0] = str(int(fields[0]) + 1_000_000)  # line 101 jumps 1000 s ahead; line 102 goes on as before
    lines[100] = " ".join(fields)
    log = tmp_path / "outlier.crtrlog"
    log.write_text("\n".join(lines) + "\n")
    strict = main_job(program, "--out", str(tmp_path), "--name", "strict", "--log", str(log))
    assert strict.returncode == 1 and "outlier.crtrlog:101: time" in strict.stderr, strict.stderr
    skipped = main_job(program, "--out", str(tmp_path), "--name", "skip", "--log", str(log), "--skip-malformed")
    assert skipped.returncode == 0, skipped.stderr
    assert skipped.stderr.count("skipped: ") == 1 and "outlier.crtrlog:101:" in skipped.stderr
    assert "498 steps" in skipped.stdout and "0 empty bins, 1 malformed lines skipped" in skipped.stdout


def test_a_long_gap_is_an_error_or_held_in_little_memory(program: str, tmp_path: pathlib.Path,
                                                         gap_log: pathlib.Path) -> None:
    log = gap_log
    result = main_job(program, "--out", str(tmp_path), "--name", "gap", "--log", str(log), preexec_fn=limit_memory)
    assert result.returncode == 1, result.stdout
    assert "gap.crtrlog:2501: a gap of 999000010 ms after line 2500" in result.stderr
    assert "--long-gaps hold" in result.stderr and not (tmp_path / "gap").exists()
    held = main_job(program, "--out", str(tmp_path), "--name", "gap", "--log", str(log), "--long-gaps", "hold",
                    preexec_fn=limit_memory)
    assert held.returncode == 0, held.stderr
    assert "1 long gap cut to 1000 ms" in held.stdout
    manifest = json.loads((tmp_path / "gap" / "manifest.json").read_text())
    # Before the fix the run peaked at 4.27 GB; AddressSanitizer's shadow and quarantine add a few hundred MB.
    assert manifest["steps"] < 520 and manifest["peak_rss_mb"] < (1000 if UNDER_ASAN else 300)


@pytest.mark.parametrize("target", ["sensors.npy", "weights.npy", "step_times_us.npy", "summary.txt.tmp",
                                    "manifest.json.tmp"])
def test_a_failed_write_stops_the_run_naming_the_file_and_the_reason(program: str, tmp_path: pathlib.Path,
                                                                     target: str) -> None:
    run = tmp_path / "full"
    run.mkdir()
    (run / target).symlink_to("/dev/full")  # every write to it fails with ENOSPC
    result = main_job(program, "--out", str(tmp_path), "--name", "full", "--steps", "20")
    assert result.returncode == 1, result.stderr
    assert target.replace(".tmp", "") in result.stderr and "No space left on device" in result.stderr, result.stderr
    assert not (run / "manifest.json").exists()  # the file that says the run is complete comes last
    assert not (run / "summary.txt.tmp").exists() or target == "summary.txt.tmp"


def limit_file_size() -> None:
    import resource
    import signal
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead
    resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, 1 << 20))


def test_a_write_that_fails_mid_run_stops_it_at_that_step(program: str, tmp_path: pathlib.Path) -> None:
    result = main_job(program, "--out", str(tmp_path), "--name", "big", "--steps", "3000", preexec_fn=limit_file_size)
    assert result.returncode == 1
    # predictions.npy (852 bytes a row) is the first file to reach 1 MiB, about step 1230.
    assert "predictions.npy" in result.stderr and "File too large" in result.stderr, result.stderr
    row = int(result.stderr.split("at row ")[1].split()[0])
    assert 1000 < row < 1300
    assert not (tmp_path / "big" / "manifest.json").exists()


def test_a_full_disk_stops_the_run_naming_the_file_and_the_reason(program: str, tmp_path: pathlib.Path) -> None:
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root)")
    try:
        result = main_job(program, "--out", str(disk), "--name", "run", "--steps", "300")
        assert result.returncode == 1
        # The row files fit; weights.npy (2161 x 6065 float32, 52 MB) does not.
        assert "weights.npy" in result.stderr and "No space left on device" in result.stderr, result.stderr
        assert not (disk / "run" / "manifest.json").exists()
    finally:
        subprocess.run(["umount", str(disk)], check=True)
