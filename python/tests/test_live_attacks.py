"""The live link under the outside attacks of issue 33: a robot that goes away for good, a client stopped
with SIGSTOP (for less and for more than --give-up-after), a client that stops reading, two runs on one
--serve port, and --drive against a robot whose drops report other motor commands than those sent. Every
process is bounded by a timeout, only 127.0.0.1 and free ports are used, and what a test starts it stops."""

import pathlib
import re
import select
import signal
import socket
import struct
import subprocess
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

from conftest import UNDER_ASAN, free_port, start_server
from test_live import main_job, stop

SLOW = 4 if UNDER_ASAN else 1


def client(program: str, out: pathlib.Path, name: str, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([program, "--no-analyze", "--no-progress", "--out", str(out), "--name", name, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_first_observation(run: subprocess.Popen[str], folder: pathlib.Path) -> None:
    """Until the run has its first observation: the job makes its folder only then."""
    deadline = time.monotonic() + 30 * SLOW
    while not (folder / "sensors.npy").exists():
        assert run.poll() is None and time.monotonic() < deadline, "the run had no first observation"
        time.sleep(0.05)


def finish(p: subprocess.Popen[str], timeout: float) -> tuple[str, str]:
    try:
        return p.communicate(timeout=timeout * SLOW)
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGCONT)
            p.kill()
            p.communicate()


def test_a_lost_robot_counts_its_time_without_data_and_says_the_link_gave_up(program: str, server_program: str,
                                                                             tmp_path: pathlib.Path) -> None:
    port = free_port()
    server = start_server(server_program, port, "--speed", "10")
    run = client(program, tmp_path, "lost", "--connect", f"127.0.0.1:{port}", "--robot-clock", "drop",
                 "--steps", "100000", "--give-up-after", "1.5")
    try:
        wait_for_first_observation(run, tmp_path / "lost")
        time.sleep(0.5)
        server.kill()  # and it never comes back
        server.communicate(timeout=10)
        out, err = finish(run, 60)
    finally:
        stop(server)
    text = out + err
    without = re.search(r"(\d+) ms without data", text)
    assert without and int(without.group(1)) >= 1400, text  # the 1.5 s it gave up after, at least
    assert "gave up: nothing from the robot for 1500 ms" in text, text


def test_a_client_stopped_for_longer_than_give_up_after_reads_its_backlog_and_reports_the_stall(
        program: str, server_program: str, tmp_path: pathlib.Path) -> None:
    # At the robot's speed, binned on arrival (the default clock); stopped 3 s with --give-up-after 1.5.
    port = free_port()
    server = start_server(server_program, port)
    run = client(program, tmp_path, "stalled", "--connect", f"127.0.0.1:{port}", "--steps", "50",
                 "--give-up-after", "1.5")
    try:
        wait_for_first_observation(run, tmp_path / "stalled")
        time.sleep(0.5)
        run.send_signal(signal.SIGSTOP)
        time.sleep(3.0)
        run.send_signal(signal.SIGCONT)
        out, err = finish(run, 60)
    finally:
        stop(server)
    assert run.returncode == 0, out + err
    sensors = np.load(tmp_path / "stalled" / "sensors.npy")
    assert sensors.shape == (51, 53), out  # all its steps: it did not give up on waking
    stall = re.search(r"this process stalled (\d+) time\(s\) \(stopped or busy, not reading\), (\d+) ms in all: "
                      r"binned on their arrival, about (\d+) steps of the robot's data were lost", out)
    assert stall, out
    stalls, ms, lost = map(int, stall.groups())
    assert stalls >= 1 and 2800 <= ms and lost >= 28, out
    assert "gave up" not in out


def test_pen_server_disconnects_a_client_that_stops_reading(server_program: str) -> None:
    port = free_port()
    server = start_server(server_program, port, "--speed", "5")
    with socket.socket() as reader:
        reader.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # full at once: the server sees it soon
        reader.connect(("127.0.0.1", port))
        time.sleep(3.0 * SLOW)  # and reads nothing
        out, _ = stop(server)
    assert "1 clients (1 dropped)" in out, out


def test_serve_refuses_a_port_that_another_run_serves(program: str, tmp_path: pathlib.Path) -> None:
    port = free_port()
    first = client(program, tmp_path, "first", "--realtime", "--steps", "3000", "--serve", f"127.0.0.1:{port}")
    try:
        deadline = time.monotonic() + 30 * SLOW
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/meta.json", timeout=2):
                    break
            except (urllib.error.URLError, ConnectionError):
                assert time.monotonic() < deadline and first.poll() is None, "the first run served nothing"
                time.sleep(0.1)
        second = main_job(program, tmp_path, "second", "--steps", "5", "--serve", f"127.0.0.1:{port}", timeout=60)
    finally:
        first.send_signal(signal.SIGTERM)
        finish(first, 60)
    assert second.returncode != 0 and f"cannot listen on 127.0.0.1:{port}" in second.stderr, second.stdout
    assert not (tmp_path / "second").exists()


def state_drop(k: int) -> bytes:
    """Drop k of a robot at time 10k ms whose readings are all 0, except its motors' commands (0, 0, 1)."""
    fields = [0] * 93  # DataSource, the Time slot's two int32, then the 90 fields after it
    fields[0] = 1
    fields[1], fields[2] = (10 * k) // 1000, (10 * k) % 1000 * 1000
    fields[9], fields[13], fields[17] = 0, 0, 1  # MotorCommand0..2, at offsets 36, 52, 68
    return struct.pack("<i", 16) + b"CritterStateDrop" + struct.pack("<i", 372) + struct.pack("<93i", *fields)


class ReportingRobot(threading.Thread):
    """One connection: streams state_drop(0), state_drop(1), ... (every 2 ms, 5 times the robot's rate),
    and keeps the wheel commands of the control drops it receives, in order, until the client closes."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port: int = self.listener.getsockname()[1]
        self.commands: list[tuple[int, int, int]] = []
        self.done = threading.Event()
        self.error = ""

    def run(self) -> None:
        try:
            self.listener.settimeout(30 * SLOW)
            conn, _ = self.listener.accept()
            with conn:
                conn.settimeout(5)
                received = b""
                k = 0
                deadline = time.monotonic() + 60 * SLOW
                while time.monotonic() < deadline:  # until the client closes
                    if self.done.is_set():  # the client has ended: what it sent is read within 2 s
                        deadline = min(deadline, time.monotonic() + 2)
                    conn.sendall(state_drop(k))
                    k += 1
                    if not select.select([conn], [], [], 0.002)[0]:
                        continue
                    data = conn.recv(65536)
                    if not data:
                        return  # the client has finished
                    received += data
                    while len(received) >= 4:
                        (name_length,) = struct.unpack_from("<i", received)
                        if len(received) < 8 + name_length:
                            break
                        (size,) = struct.unpack_from("<i", received, 4 + name_length)
                        if len(received) < 8 + name_length + size:
                            break
                        name = received[4:4 + name_length]
                        payload = received[8 + name_length:8 + name_length + size]
                        received = received[8 + name_length + size:]
                        if name == b"CritterControlDrop":
                            self.commands.append(struct.unpack_from("<3i", payload, 4))
        except (ConnectionResetError, BrokenPipeError):
            pass  # the client has finished and closed
        except (OSError, struct.error) as e:
            self.error = repr(e)
        finally:
            self.listener.close()


def test_drive_records_the_commands_sent_not_the_motor_commands_the_drops_report(program: str,
                                                                                 tmp_path: pathlib.Path) -> None:
    robot = ReportingRobot()
    robot.start()
    try:
        run = main_job(program, tmp_path, "drive", "--connect", f"127.0.0.1:{robot.port}", "--robot-clock", "drop",
                       "--drive", "--steps", "100", timeout=60)
    finally:
        robot.done.set()
        robot.join(timeout=30)
    assert run.returncode == 0, run.stderr
    assert robot.error == "", robot.error
    actions = np.load(tmp_path / "drive" / "actions.npy")  # row t: the action taken from observation t to t+1
    sensors = np.load(tmp_path / "drive" / "sensors.npy")
    assert actions.shape == (100, 3) and len(robot.commands) >= 100
    np.testing.assert_array_equal(actions, np.array(robot.commands[:100], dtype=np.float64))
    assert (actions != [0, 0, 1]).any(axis=1).all()  # none is the command the drops reported
    assert (sensors[:, -3:] == [0, 0, 1]).all()  # which sensors.npy keeps, as the robot's last action
    assert "0 steps whose command could not be sent" in run.stdout, run.stdout

