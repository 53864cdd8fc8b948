"""The live link end to end: pen_server and critterbot_nexting --connect on 127.0.0.1, as two terminals
would run them. Over the real protocol the main job learns what it learns from the in-process simulator,
bit for bit; it survives the server being killed and restarted mid-run; it ends with a clear error when
no robot is there. Every process is bounded by a timeout and stopped by the test."""

import pathlib
import re
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import UNDER_ASAN, free_port, start_server

SLOW = 4 if UNDER_ASAN else 1


def stop(p: subprocess.Popen[str]) -> tuple[str, str]:
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            return p.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
    return p.communicate()


def main_job(program: str, out: pathlib.Path, name: str, *args: str, timeout: float = 120
             ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([program, "--no-analyze", "--no-progress", "--out", str(out), "--name", name, *args],
                          capture_output=True, text=True, timeout=timeout * SLOW)


def test_a_live_run_over_the_protocol_learns_as_the_in_process_simulator(program: str, server_program: str,
                                                                         tmp_path: pathlib.Path) -> None:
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


def test_a_live_run_survives_the_server_killed_and_restarted(program: str, server_program: str,
                                                             tmp_path: pathlib.Path) -> None:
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


def test_a_live_run_without_a_robot_ends_with_a_clear_error(program: str, tmp_path: pathlib.Path) -> None:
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
def test_bad_connect_options_are_usage_errors(program: str, tmp_path: pathlib.Path, args: list[str], message: str
                                              ) -> None:
    result = main_job(program, tmp_path, "bad", *args, timeout=30)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not (tmp_path / "bad").exists()


def test_pen_server_refuses_a_taken_port_and_stops_on_a_signal(server_program: str) -> None:
    port = free_port()
    server = start_server(server_program, port)
    try:
        second = subprocess.run([server_program, "--port", str(port)], capture_output=True, text=True, timeout=30)
        assert second.returncode == 1 and f"cannot listen on 127.0.0.1:{port}" in second.stderr
    finally:
        out, _ = stop(server)
    assert server.returncode == 0 and "(stopped by a signal)" in out


def test_python_connect_yields_the_simulators_observations_with_every_field(server_program: str) -> None:
    import nexting as nx

    port = free_port()
    server = start_server(server_program, port, "--wait-for-client", "--speed", "20", "--seed", "5")
    try:
        stream = nx.critterbot.connect("127.0.0.1", port, clock="drop", steps=150, give_up_after=10)
        observations = list(stream)
        assert stream.send([5, -5, 0])  # the robot takes a command while connected
        counters = stream.counters
    finally:
        stop(server)
    sim = nx.critterbot.PenSimulator(5)
    expected = [sim.sensors.copy()] + [sim.step().copy() for _ in range(149)]
    assert [o.step for o in observations] == list(range(150))
    np.testing.assert_array_equal(np.array([o.sensors for o in observations]), np.array(expected))
    fields = observations[-1].fields
    assert len(fields) == 91 and set(fields) == set(nx.critterbot.state_labels)
    assert fields["DataSource"] == 1 and fields["Bat0"] == 140 and fields["Bump31"] == 0
    assert fields["IRDistance3"] == expected[-1][nx.critterbot.sensor_index("IRDistance3")]
    assert counters["connections"] == 1 and counters["states"] >= 1500 and counters["controls_sent"] == 1
    assert counters["missing_readings"] == 0 and counters["incomplete_samples"] == 0  # pen_server sends no -1


def test_python_connect_refuses_bad_arguments_and_ends_without_a_robot() -> None:
    import nexting as nx

    with pytest.raises(ValueError, match="clock must be"):
        nx.critterbot.connect(clock="sundial")
    with pytest.raises(ValueError, match="steps must be"):
        nx.critterbot.connect(steps=-1)
    with pytest.raises(ValueError, match="not an IPv4 address"):
        nx.critterbot.connect("robot.local")
    with pytest.raises(ValueError, match="port 0"):
        nx.critterbot.connect(port=0)
    with pytest.raises(ValueError, match="give_up_after must be"):
        nx.critterbot.connect(give_up_after=float("nan"))
    with pytest.raises(TypeError):
        nx.critterbot.connect(port="2330")  # type: ignore[arg-type]
    stream = nx.critterbot.connect("127.0.0.1", free_port(), give_up_after=0.5)
    started = time.monotonic()
    assert list(stream) == []
    assert time.monotonic() - started < 10
    assert stream.counters["failed_connects"] >= 1 and "refused" in stream.counters["last_fault"]
    with pytest.raises(ValueError, match="mode must be"):
        stream.send([0, 0, 0], mode="fly")
    with pytest.raises(ValueError, match="not finite|finite number"):
        stream.send([np.nan, 0, 0])
    assert stream.send([1, 2, 3]) is False  # not connected


def test_a_driving_client_sends_the_behaviours_actions_which_the_server_applies(program: str, server_program: str,
                                                                                tmp_path: pathlib.Path) -> None:
    port = free_port()
    server = start_server(server_program, port, "--wait-for-client", "--speed", "10")
    try:
        run = main_job(program, tmp_path, "drive", "--connect", f"127.0.0.1:{port}", "--robot-clock", "drop",
                       "--drive", "--steps", "200")
    finally:
        out, _ = stop(server)
    assert run.returncode == 0, run.stderr
    sent_match = re.search(r"(\d+) control drops sent", run.stdout)
    applied_match = re.search(r"(\d+) control\s+drops applied", out)
    assert sent_match and applied_match, (run.stdout, out)
    sent = int(sent_match.group(1))
    applied = int(applied_match.group(1))
    assert sent >= 199 and applied >= 150, (run.stdout, out)
    # The robot's motor commands are the behaviour's actions: whole wheel commands, several of them.
    commands = np.load(tmp_path / "drive" / "actions.npy")
    assert commands.shape == (200, 3) and (np.abs(commands) <= 25).all() and (commands == np.round(commands)).all()
    assert len({tuple(c) for c in commands}) >= 3  # it follows the wall: several actions


def test_drive_needs_connect(program: str, tmp_path: pathlib.Path) -> None:
    result = main_job(program, tmp_path, "x", "--drive", "--steps", "3", timeout=30)
    assert result.returncode == 2 and "--drive sends actions to a live robot: it needs --connect" in result.stderr
