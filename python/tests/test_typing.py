"""mypy --strict passes on the examples, on the README's Python and on these tests, against the package's
types (the configuration is pyproject.toml's [tool.mypy])."""

import pathlib
import re
import subprocess
import sys

import pytest

import nexting


def test_the_examples_and_the_readme_pass_mypy_strict(repo: pathlib.Path, tmp_path: pathlib.Path) -> None:
    pytest.importorskip("mypy")
    readme = (repo / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert blocks, "the README has a Python example"
    snippet = tmp_path / "readme_snippet.py"
    snippet.write_text("\n\n".join(blocks))
    files = sorted(str(p) for p in (repo / "examples" / "python").glob("*.py")) + [str(snippet)]
    site = pathlib.Path(nexting.__file__).parents[1]  # the nexting these tests import
    result = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(repo / "pyproject.toml"),
                             "--no-incremental", "--cache-dir", str(tmp_path / "cache"), *files],
                            capture_output=True, text=True, env={"MYPYPATH": str(site), "PATH": "/usr/bin:/bin"},
                            cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_tests_pass_mypy_strict(repo: pathlib.Path, tmp_path: pathlib.Path) -> None:
    pytest.importorskip("mypy")
    tests = pathlib.Path(__file__).resolve().parent
    site = pathlib.Path(nexting.__file__).parents[1]
    result = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(repo / "pyproject.toml"),
                             "--no-incremental", "--cache-dir", str(tmp_path / "cache"),
                             *sorted(str(p) for p in tests.glob("*.py"))],
                            capture_output=True, text=True, cwd=tmp_path, env={
                                "MYPYPATH": f"{site}:{tests}", "PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"in {len(list(tests.glob('*.py')))} source files" in result.stdout  # all of them


def test_mypy_finds_a_type_error_in_a_use_of_the_package(repo: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """The check above can fail: a wrong use of the package's types is an error."""
    pytest.importorskip("mypy")
    wrong = tmp_path / "wrong.py"
    wrong.write_text("import nexting as nx\n\ngroup: nx.TraceGroup = nx.TraceGroup('a lot', 0.9)\n"
                     "bank: nx.LearnerBank = nx.LearnerBank(10, [group], [0], alpha='fast')\n")
    site = pathlib.Path(nexting.__file__).parents[1]
    result = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(repo / "pyproject.toml"),
                             "--no-incremental", "--cache-dir", str(tmp_path / "cache"), str(wrong)],
                            capture_output=True, text=True, env={"MYPYPATH": str(site), "PATH": "/usr/bin:/bin"},
                            cwd=tmp_path)
    assert result.returncode == 1 and "wrong.py:3" in result.stdout and "wrong.py:4" in result.stdout, result.stdout
    assert "abstract" not in result.stdout, result.stdout  # LearnerBank(...) itself is a valid call
