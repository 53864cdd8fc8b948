#!/usr/bin/env bash
# The wheel as a user gets it: installs the repaired (manylinux) wheel of WHEEL_DIR into a fresh virtual
# environment with numpy only, and runs the quickstart there with no compiler on PATH (nor matplotlib:
# it prints its figures and says how to get the plot), from a folder outside the repository, so that it
# imports the installed nexting and nothing of the source tree.
#   scripts/test_wheel.sh WHEEL_DIR
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repo=$PWD
wheel_dir=${1:?usage: scripts/test_wheel.sh WHEEL_DIR}
shopt -s nullglob
wheels=("$wheel_dir"/nexting-*-manylinux*.whl)
[[ ${#wheels[@]} -eq 1 ]] || { echo "test_wheel: expected one manylinux wheel in $wheel_dir, found ${#wheels[@]}" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --quiet --disable-pip-version-check -c python/constraints.txt numpy
"$tmp/venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-index --no-deps "${wheels[0]}"
cd "$tmp"
# PATH is the fresh environment alone: no g++, cc, c++ or cmake can be found.
run() { env -i HOME="$tmp" PATH="$tmp/venv/bin" "$tmp/venv/bin/python" "$@"; }
run -c '
import shutil, sys
found = [tool for tool in ("g++", "gcc", "cc", "c++", "clang", "cmake") if shutil.which(tool)]
assert not found, f"a compiler is on PATH: {found}"
import nexting
assert nexting.__file__.startswith(sys.prefix), f"nexting came from {nexting.__file__}, not the fresh environment"
print(f"nexting {nexting.__version__} from {nexting.__file__}")'
run "$repo/examples/python/nexting_quickstart.py" --steps 3000 --out "$tmp/quickstart.png" | tee "$tmp/out.txt"
grep -q "normalised RMSE over the last 5 minutes" "$tmp/out.txt"
grep -q "no plot: matplotlib is not installed" "$tmp/out.txt"
# python -m nexting from the wheel: the main job, and its live view with the page and Chart.js the wheel
# carries (the page's build-time path, in the sdist's build folder, is gone by now).
run - <<'PY'
import socket, subprocess, sys, time, urllib.request
with socket.socket() as s:
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
job = subprocess.Popen([sys.executable, "-m", "nexting", "--steps", "80", "--realtime", "--no-analyze",
                        "--no-progress", "--out", "runs", "--name", "served", "--serve", f"127.0.0.1:{port}"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
page = chart = b""
deadline = time.monotonic() + 30
while time.monotonic() < deadline and not chart:
    try:
        page = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2).read()
        chart = urllib.request.urlopen(f"http://127.0.0.1:{port}/chart.js", timeout=2).read()
    except OSError:
        time.sleep(0.1)
out, err = job.communicate(timeout=60)
assert job.returncode == 0, err
import pathlib, nexting
web = pathlib.Path(nexting.__file__).with_name("web")
assert page == (web / "index.html").read_bytes() and chart == (web / "chart.min.js").read_bytes(), err
assert b"<html" in page.lower() and len(chart) > 100_000 and (web / "chart.js.copyright").is_file()
import numpy as np
assert np.load("runs/served/predictions.npy").shape[0] == 81  # the first row and one per step
print(f"python -m nexting --serve from the wheel: page {len(page)} bytes, Chart.js {len(chart)} bytes")
PY
echo "test_wheel: the wheel installs and runs in a fresh environment with no compiler"
