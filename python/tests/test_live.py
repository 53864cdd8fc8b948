"""The live link end to end: pen_server and critterbot_nexting --connect on 127.0.0.1, as two terminals
would run them. Over the real protocol the main job learns what it learns from the in-process simulator,
bit for bit; it survives the server being killed and restarted mid-run; it ends with a clear error when
no robot is there. Every process is bounded by a timeout and stopped by the test."""

import re
import signal
import socket
import subprocess
import time

import numpy as np
import pytest

from conftest import UNDER_ASAN

SLOW = 4 if UNDER_ASAN else 1


@pytest.fixture
def server_program(build_dir):
    path = build_dir / "apps" / "pen_server" / "pen_server"
    if not path.exists():
        pytest.skip(f"pen_server is not built at {path}")
    return str(path)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(server_program, port, *args):
    p = subprocess.Popen([server_program, "--port", str(port), "--quiet", *args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline()  # "listening on ..." once the socket is bound
    assert "listening on 127.0.0.1:" in line, (line, p.stderr.read() if p.poll() is not None else "")
    return p


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            return p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
    return p.communicate()


def main_job(program, out, name, *args, timeout=120):
    return subprocess.run([program, "--no-analyze", "--no-progress", "--out", str(out), "--name", name, *args],
                          capture_output=True, text=True, timeout=timeout * SLOW)


def test_a_live_run_over_the_protocol_learns_as_the_in_process_simulator(program, server_program, tmp_path):
    port = free_port()
    server = start_server(server_program, port, "--wait-for-client", "--speed", "20", "--seed", "3")
    try:
        live = main_job(program, tmp_path, "live", "--connect", f"127.0.0.1:{port}", "--robot-clock", "drop",
                        "--seed", "3", "--steps", "300")
    finally:
        out, _ = stop(server)
    assert live.returncode == 0, live.stderr
    assert "Live link:" in live.stdout and "1 connection(s)" in live.stdout, live.stdout
    local = main_job(program, tmp_path, "local", "--seed", "3", "--steps", "300")
    assert local.returncode == 0, local.stderr
    for name in ("predictions.npy", "sensors.npy", "actions.npy", "weights.npy"):
        assert (tmp_path / "live" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name
    assert "state drops sent" in out


def test_a_live_run_survives_the_server_killed_and_restarted(program, server_program, tmp_path):
    port = free_port()
    server = start_server(server_program, port, "--speed", "10")
    client = subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "run",
                               "--connect", f"127.0.0.1:{port}", "--robot-clock", "drop", "--steps", "400",
                               "--give-up-after", "20"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(1.0)
        server.kill()  # the robot goes away without a word
        server.communicate(timeout=10)
        time.sleep(0.5)
        server = start_server(server_program, port, "--speed", "10")
        out, err = client.communicate(timeout=120 * SLOW)
    finally:
        if client.poll() is None:
            client.kill()
        stop(server)
    assert client.returncode == 0, err
    link = re.search(r"(\d+) connection\(s\), (\d+) failed connection attempts, (\d+) closed by the robot, "
                     r"(\d+) timed out.*?; (\d+) ms without data", out)
    assert link, out
    connections, failed, closed, timed_out, without_data = map(int, link.groups())
    assert connections >= 2 and closed + timed_out >= 1 and without_data >= 400, out
    sensors = np.load(tmp_path / "run" / "sensors.npy")
    assert sensors.shape == (401, 53) and np.isfinite(sensors).all()


def test_a_live_run_without_a_robot_ends_with_a_clear_error(program, tmp_path):
    port = free_port()  # nothing listens there
    started = time.monotonic()
    result = main_job(program, tmp_path, "none", "--connect", f"127.0.0.1:{port}", "--give-up-after", "1",
                      "--steps", "5", timeout=30)
    assert result.returncode != 0
    assert f"live robot at 127.0.0.1:{port}" in result.stderr and "no first observation" in result.stderr
    assert "failed connection attempts" in result.stderr and "Connection refused" in result.stderr
    assert time.monotonic() - started < 15 * SLOW


@pytest.mark.parametrize("args, message", [
    (["--connect", "127.0.0.1"], "--connect needs HOST:PORT"),
    (["--connect", "127.0.0.1:0"], "--connect needs HOST:PORT"),
    (["--connect", "127.0.0.1:70000"], "--connect needs HOST:PORT"),
    (["--connect", "127.0.0.1:23x"], "--connect needs HOST:PORT"),
    (["--connect", "127.0.0.1:2330", "--checkpoint-every", "10"], "does not go with --checkpoint-every"),
    (["--connect", "127.0.0.1:2330", "--off-policy"], "does not go with --off-policy"),
    (["--connect", "127.0.0.1:2330", "--robot-clock", "sundial"], "--robot-clock: sundial not in"),
])
def test_bad_connect_options_are_usage_errors(program, tmp_path, args, message):
    result = main_job(program, tmp_path, "bad", *args, timeout=30)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not (tmp_path / "bad").exists()


def test_pen_server_refuses_a_taken_port_and_stops_on_a_signal(server_program):
    port = free_port()
    server = start_server(server_program, port)
    try:
        second = subprocess.run([server_program, "--port", str(port)], capture_output=True, text=True, timeout=30)
        assert second.returncode == 1 and f"cannot listen on 127.0.0.1:{port}" in second.stderr
    finally:
        out, _ = stop(server)
    assert server.returncode == 0 and "(stopped by a signal)" in out
