"""The live view (--serve) in a real browser: Debian's chromium, headless, opens the page against a short
run and the charts hold the predictions that the run writes to predictions.npy for the same steps; a
screenshot is taken. Skipped, saying why, only where the browser cannot start."""

import json
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import time
import urllib.error
import urllib.parse
import urllib.request

import numpy as np
import pytest

from conftest import UNDER_ASAN, free_port


def wait_for(url: str, seconds: float) -> bytes:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                body: bytes = r.read()
                return body
        except (urllib.error.URLError, ConnectionError):
            time.sleep(0.1)
    raise AssertionError(f"nothing served at {url} within {seconds} s")


def browser() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("chromium is not installed (make test installs it through scripts/bootstrap.sh)")
    return path


def headless(path: str, *args: str, timeout: float = 90) -> subprocess.CompletedProcess[str]:
    return subprocess.run([path, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                           "--virtual-time-budget=4000", *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.skipif(UNDER_ASAN, reason="the browser is not run under the sanitizers")
def test_the_live_view_shows_the_predictions_of_the_run_in_a_real_browser(program: str, tmp_path: pathlib.Path) -> None:
    chromium = browser()
    port = free_port()
    run = subprocess.Popen([program, "--no-analyze", "--no-progress", "--realtime", "--steps", "3000", "--out",
                            str(tmp_path), "--name", "run", "--serve", f"127.0.0.1:{port}"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        meta = json.loads(wait_for(f"http://127.0.0.1:{port}/meta.json", 30))
        assert "Light0 gamma=0.9875" in meta["gvfs"] and meta["budget_ms"] == 100
        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(f"http://127.0.0.1:{port}/data.json?since=x", timeout=5)
        # Any GVF of the Horde by name, beyond the recorded ones: the run records it once asked.
        assert len(meta["all_gvfs"]) == 2161 and meta["all_gvfs"][-1] == meta["gvfs"][-1]
        feature = next(name for name in meta["all_gvfs"] if name.startswith("feature ") and name.endswith("=0.95"))
        index = int(wait_for(f"http://127.0.0.1:{port}/select?gvf={urllib.parse.quote(feature)}", 5))
        assert index == meta["all_gvfs"].index(feature)
        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(f"http://127.0.0.1:{port}/select?gvf=nothing", timeout=5)
        time.sleep(1)
        recent = json.loads(wait_for(f"http://127.0.0.1:{port}/data.json", 5))
        chosen = [r["chosen"] for r in recent if r["chosen_gvf"] == index]
        assert len(chosen) >= 5 and np.isfinite(chosen).all()
        time.sleep(4)  # some steps to show
        url = f"http://127.0.0.1:{port}/?gvf=IRDistance3%20gamma%3D0.95&sensor=Light1&events=5"
        page = headless(chromium, "--dump-dom", url)
        if "<pre" not in page.stdout:
            pytest.skip(f"chromium could not start here: {page.stderr[-500:]}")
        shot = headless(chromium, "--window-size=1280,900", f"--screenshot={tmp_path / 'live.png'}", url)
        run.send_signal(signal.SIGTERM)  # the run stops with its files written (SIGINT may be ignored in CI)
        out, err = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 128 + signal.SIGTERM, err
    assert f"live view: http://127.0.0.1:{port}/" in out
    chart = re.search(r'<pre id="chart-data">(.*?)</pre>', page.stdout, re.S)
    assert chart, page.stdout
    data = json.loads(chart.group(1))
    assert data["gvf"] == "IRDistance3 gamma=0.95" and data["sensor"] == "Light1"
    steps = np.array(data["steps"])
    assert len(steps) >= 10 and (np.diff(steps) == 1).all()  # consecutive steps at 10 Hz
    predictions = np.load(tmp_path / "run" / "predictions.npy")  # row t: the recorded predictions after step t
    columns = meta["gvfs"]
    chosen = predictions[steps, columns.index("IRDistance3 gamma=0.95")]
    np.testing.assert_array_equal(np.array(data["chosen"], dtype=np.float32), chosen)
    for k, gamma in enumerate(meta["gammas"]):
        expected = predictions[steps, columns.index(f"Light1 gamma={gamma:g}")] * (1 - gamma)
        np.testing.assert_allclose(data["predictions"][k], expected, rtol=1e-6, atol=1e-9)
    assert shot.returncode == 0 and (tmp_path / "live.png").stat().st_size > 20000


def test_serve_refuses_a_bad_address_and_a_taken_port(program: str, tmp_path: pathlib.Path) -> None:
    result = subprocess.run([program, "--no-analyze", "--no-progress", "--steps", "5", "--out", str(tmp_path),
                             "--serve", "8080"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "--serve needs HOST:PORT" in result.stderr
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run([program, "--no-analyze", "--no-progress", "--steps", "5", "--out", str(tmp_path),
                                 "--name", "taken", "--serve", f"127.0.0.1:{port}"], capture_output=True, text=True,
                                timeout=60)
    assert result.returncode != 0 and f"cannot listen on 127.0.0.1:{port}" in result.stderr
    assert not (tmp_path / "taken").exists()  # nothing was made
