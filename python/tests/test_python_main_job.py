"""python -m nexting: the C++ main job through the bindings, with the same run folder as the program."""

import os
import pathlib
import subprocess
import sys

import pytest

import nexting
import nexting.__main__ as entry

pytest.importorskip("matplotlib")


def python_job(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, "-m", "nexting", *args], capture_output=True, text=True, timeout=timeout,
                          env=env)


def test_python_m_nexting_writes_the_programs_run_folder_with_figures(program: str, tmp_path: pathlib.Path) -> None:
    result = python_job("--steps", "7000", "--out", str(tmp_path), "--name", "py", "--no-progress")
    assert result.returncode == 0, result.stderr
    run = tmp_path / "py"
    assert "figures written to" in result.stdout and "Evaluation (report.md)" in result.stdout
    for png in ["fig2_light_returns.png", "fig3_light_onsets.png", "fig4_learning_curves.png", "fig5_power.png"]:
        assert (run / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    assert "![Fig. 2" in (run / "report.md").read_text()
    # The same code as the critterbot_nexting program: the same learning, bit for bit.
    cpp = subprocess.run([program, "--steps", "7000", "--out", str(tmp_path), "--name", "cpp", "--no-progress",
                          "--no-analyze"], capture_output=True, text=True, timeout=300)
    assert cpp.returncode == 0, cpp.stderr
    for name in ["predictions.npy", "weights.npy", "sensors.npy", "actions.npy"]:
        assert (run / name).read_bytes() == (tmp_path / "cpp" / name).read_bytes(), name


def test_python_m_nexting_takes_the_programs_options_and_errors(tmp_path: pathlib.Path) -> None:
    result = python_job("--help")
    assert result.returncode == 0 and "--steps" in result.stdout and "--off-policy" in result.stdout
    bad = python_job("--steps", "many", "--out", str(tmp_path))
    assert bad.returncode == 2 and "--steps" in bad.stderr
    assert not any(tmp_path.iterdir())
    missing = python_job("--log", str(tmp_path / "nothing.crtrlog"), "--out", str(tmp_path), "--no-progress")
    assert missing.returncode == 1 and "nothing.crtrlog" in missing.stderr
    wide = python_job("--gvfs", "1000", "--steps", "10", "--out", str(tmp_path), "--no-progress")
    assert wide.returncode == 1 and "--gvfs runs the wide Horde sharded over MPI ranks" in wide.stderr
    assert "nexting.mpi" in wide.stderr and not any(tmp_path.iterdir())


def test_main_returns_the_exit_status_in_process(capfd: pytest.CaptureFixture[str]) -> None:
    assert entry.main(["--help"]) == 0
    assert "--steps" in capfd.readouterr().out
    assert entry.main(["--steps", "0"]) == 2  # out of range: a usage error, nothing run


def test_the_progress_bar_is_tqdms_where_tqdm_is_installed(tmp_path: pathlib.Path) -> None:
    pytest.importorskip("tqdm")
    result = python_job("--steps", "3000", "--out", str(tmp_path), "--name", "bar", "--no-analyze")
    assert result.returncode == 0, result.stderr
    assert "learning: 100%" in result.stderr and "3000/3000" in result.stderr, result.stderr
    assert "steps/s  ETA" not in result.stderr  # not the program's own bar as well
    quiet = python_job("--steps", "3000", "--out", str(tmp_path), "--name", "quiet", "--no-analyze",
                       "--no-progress")
    assert quiet.returncode == 0 and "learning:" not in quiet.stderr and "3000/3000" not in quiet.stderr


class RecordingBar:
    """Stands in for tqdm: records what the main job reports."""

    def __init__(self, total: int, initial: int, **options: object) -> None:
        self.total, self.n = total, initial
        self.updates: list[int] = []
        self.closed = False

    def update(self, k: int) -> None:
        self.updates.append(k)
        self.n += k

    def close(self) -> None:
        self.closed = True


def test_the_job_reports_its_steps_to_the_bar_up_to_the_total(tmp_path: pathlib.Path,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    bars: list[RecordingBar] = []

    def progress() -> entry._TqdmProgress:
        def make(total: int, initial: int, **options: object) -> RecordingBar:
            bars.append(RecordingBar(total, initial))
            return bars[-1]
        return entry._TqdmProgress(make)

    monkeypatch.setattr(entry, "_tqdm_progress", progress)
    assert entry.main(["--steps", "2500", "--out", str(tmp_path), "--no-analyze"]) == 0
    assert len(bars) == 1 and bars[0].closed and bars[0].total == 2500
    assert bars[0].n == 2500 and bars[0].updates and all(k >= 0 for k in bars[0].updates)

    # A broken bar is reported and never stops the run.
    def broken() -> entry._TqdmProgress:
        def make(**kwargs: object) -> RecordingBar:
            raise RuntimeError("no terminal")
        return entry._TqdmProgress(make)

    reported: list[str] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: reported.append(f"{u.object}: {u.exc_value}"))
    monkeypatch.setattr(entry, "_tqdm_progress", broken)
    assert entry.main(["--steps", "500", "--out", str(tmp_path), "--no-analyze"]) == 0
    assert len(reported) == 1 and "progress bar" in reported[0] and "no terminal" in reported[0], reported
