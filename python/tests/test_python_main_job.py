"""python -m nexting: the C++ main job through the bindings, with the same run folder as the program."""

import os
import pathlib
import subprocess
import sys

import pytest

import nexting
import nexting.__main__ as entry

pytest.importorskip("matplotlib")


def python_job(*args, timeout=300):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, "-m", "nexting", *args], capture_output=True, text=True, timeout=timeout,
                          env=env)


def test_python_m_nexting_writes_the_programs_run_folder_with_figures(program, tmp_path):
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


def test_python_m_nexting_takes_the_programs_options_and_errors(tmp_path):
    result = python_job("--help")
    assert result.returncode == 0 and "--steps" in result.stdout and "--off-policy" in result.stdout
    bad = python_job("--steps", "many", "--out", str(tmp_path))
    assert bad.returncode == 2 and "--steps" in bad.stderr
    assert not any(tmp_path.iterdir())
    missing = python_job("--log", str(tmp_path / "nothing.crtrlog"), "--out", str(tmp_path), "--no-progress")
    assert missing.returncode == 1 and "nothing.crtrlog" in missing.stderr


def test_main_returns_the_exit_status_in_process(capfd):
    assert entry.main(["--help"]) == 0
    assert "--steps" in capfd.readouterr().out
    assert entry.main(["--steps", "0"]) == 2  # out of range: a usage error, nothing run
