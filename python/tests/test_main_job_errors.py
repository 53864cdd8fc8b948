"""The C++ main job on bad arguments and bad input: a clear error naming what was wrong, and nothing
written where it should not be."""

import subprocess

import pytest


@pytest.fixture
def program(build_dir):
    path = build_dir / "examples" / "critterbot_nexting" / "critterbot_nexting"
    if not path.exists():
        pytest.skip(f"the C++ main job is not built at {path}")
    return str(path)


def main_job(program, *args, timeout=60, **kwargs):
    return subprocess.run([program, "--no-analyze", "--no-progress", *args], capture_output=True, text=True,
                          timeout=timeout, **kwargs)


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "/abs", "../escape"])
def test_name_must_be_one_plain_folder_name(program, tmp_path, name):
    out = tmp_path / "runs"
    out.mkdir()
    result = main_job(program, "--out", str(out), "--name", name, "--steps", "3")
    assert result.returncode == 2, result.stdout
    assert "--name" in result.stderr and repr(name)[1:-1] in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"] and not any(out.iterdir())
