"""make bench runs every part, whatever an earlier part reported, and fails at the end naming each part
that failed: here with stand-ins for the benchmark programs and the Python that runs the reports."""

import os
import pathlib
import shutil
import subprocess

import pytest


def stand_in(path: pathlib.Path, log: pathlib.Path, fail_when: str) -> None:
    """An executable that appends its arguments to `log` and exits 1 when they contain fail_when."""
    path.write_text(f'#!/bin/sh\necho "$(basename "$0") $*" >> "{log}"\n'
                    f'case "$*" in *{fail_when}*) exit 1;; esac\nexit 0\n')
    path.chmod(0o755)


def test_make_bench_runs_every_part_and_names_each_miss(repo: pathlib.Path, tmp_path: pathlib.Path) -> None:
    if shutil.which("make") is None:
        pytest.skip("no make")
    build = tmp_path / "build"
    (build / "bench").mkdir(parents=True)
    log = tmp_path / "calls.txt"
    stand_in(build / "bench" / "bench_memory", log, "never")
    stand_in(build / "bench" / "bench_bank", log, "bench_bank.json")  # a benchmark that fails
    stand_in(tmp_path / "python", log, "report.py")  # and a missed target
    # -o: take the bootstrap, the build and the Python package as made (nothing is built here).
    result = subprocess.run(["make", "-C", str(repo), "-o", "bootstrap", "-o", "build", "-o", "python", "bench",
                             f"BUILD_DIR={build}", f"PYTHON={tmp_path / 'python'}", f"PY_SITE={tmp_path}"],
                            capture_output=True, text=True, timeout=60, env={**os.environ, "MAKEFLAGS": ""})
    calls = log.read_text()
    assert result.returncode != 0
    for part in ("bench_memory", "bench_bank", "report.py", "python_bench.py"):
        assert part in calls, (part, calls)
    assert "failed or missed: bench_bank report.py(missed-targets)" in result.stderr, result.stderr
