"""Every Python example runs."""

import os
import pathlib
import subprocess
import sys

import pytest

import nexting

EXAMPLES = ["nexting_quickstart.py", "off_policy_horde.py"]
MPI_EXAMPLES = ["sharded_horde.py"]  # run under mpirun by test_mpi.py


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs_and_saves_its_plot(repo: pathlib.Path, tmp_path: pathlib.Path, name: str) -> None:
    pytest.importorskip("matplotlib")
    script = repo / "examples" / "python" / name
    out = tmp_path / "plot.png"
    env = dict(os.environ)  # the nexting these tests import, wherever it is installed
    env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
    result = subprocess.run([sys.executable, str(script), "--steps", "2500", "--out", str(out)],
                            capture_output=True, text=True, cwd=tmp_path, env=env)
    assert result.returncode == 0, result.stderr
    assert "saved" in result.stdout and "normalised RMSE" in result.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_without_matplotlib_prints_its_figures_and_says_how_to_get_the_plot(
        repo: pathlib.Path, tmp_path: pathlib.Path, name: str) -> None:
    blocked = tmp_path / "blocked"  # a matplotlib that cannot be imported, first on the path
    (blocked / "matplotlib").mkdir(parents=True)
    (blocked / "matplotlib" / "__init__.py").write_text("raise ImportError('matplotlib is blocked by the test')\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(blocked), str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
    script = repo / "examples" / "python" / name
    result = subprocess.run([sys.executable, str(script), "--steps", "2500", "--out", str(tmp_path / "plot.png")],
                            capture_output=True, text=True, cwd=tmp_path, env=env)
    assert result.returncode == 0, result.stderr
    assert "normalised RMSE" in result.stdout
    assert "no plot: matplotlib is not installed (pip install 'nexting[plot]'" in result.stdout
    assert not (tmp_path / "plot.png").exists()


def test_every_example_is_listed(repo: pathlib.Path) -> None:
    assert sorted(p.name for p in (repo / "examples" / "python").glob("*.py")) == sorted(EXAMPLES + MPI_EXAMPLES)
