"""Every Python example runs."""

import os
import pathlib
import subprocess
import sys

import pytest

import nexting

EXAMPLES = ["nexting_quickstart.py", "off_policy_horde.py"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs_and_saves_its_plot(repo, tmp_path, name):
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


def test_every_example_is_listed(repo):
    assert sorted(p.name for p in (repo / "examples" / "python").glob("*.py")) == sorted(EXAMPLES)
