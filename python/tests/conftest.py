import os
import pathlib
import socket
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED_LOGS = REPO.parent / "shared" / "data" / "critterbot"


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def critterbot_log() -> pathlib.Path:
    path = SHARED_LOGS / "wandering-first-50s.crtrlog"
    if not path.exists():
        pytest.skip(f"the shared Critterbot log is not at {path}")
    return path


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    """The CMake build folder (make test sets NEXTING_BUILD_DIR), for the C++ programs."""
    path = pathlib.Path(os.environ.get("NEXTING_BUILD_DIR", REPO / "build"))
    return path


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


#: Under AddressSanitizer (make sanitize preloads it) a process reserves terabytes of address space for
#: its shadow memory, so an address-space limit would stop it before it starts.
UNDER_ASAN = "libasan" in os.environ.get("LD_PRELOAD", "")


def limit_memory(gib: int = 2) -> None:
    """Caps the address space of this process (call it in a child: preexec_fn), so that a test of a
    memory bound cannot eat the machine when the bound fails. A no-op under AddressSanitizer."""
    if not UNDER_ASAN:
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (gib << 30, gib << 30))


@pytest.fixture
def program(build_dir: pathlib.Path) -> str:
    """The C++ main job, critterbot_nexting."""
    path = build_dir / "apps" / "critterbot_nexting" / "critterbot_nexting"
    if not path.exists():
        pytest.skip(f"the C++ main job is not built at {path}")
    return str(path)


@pytest.fixture
def gap_log(critterbot_log: pathlib.Path, tmp_path: pathlib.Path) -> pathlib.Path:
    """The shared log with every row from line 2501 on 999,000,000 ms later: one gap of 11.6 days."""
    lines = critterbot_log.read_text().splitlines()
    for i in range(2500, len(lines)):
        fields = lines[i].split(" ")
        fields[0] = str(int(fields[0]) + 999_000_000)
        lines[i] = " ".join(fields)
    log = tmp_path / "gap.crtrlog"
    log.write_text("\n".join(lines) + "\n")
    return log


# --- The live link's tests (test_live*.py, test_run_life_cycle.py): pen_server on a free port of 127.0.0.1 ---


@pytest.fixture
def server_program(build_dir: pathlib.Path) -> str:
    path = build_dir / "apps" / "pen_server" / "pen_server"
    if not path.exists():
        pytest.skip(f"pen_server is not built at {path}")
    return str(path)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def start_server(server_program: str, port: int, *args: str) -> subprocess.Popen[str]:
    p = subprocess.Popen([server_program, "--port", str(port), "--quiet", *args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout is not None and p.stderr is not None  # both are pipes
    line = p.stdout.readline()  # "listening on ..." once the socket is bound
    assert "listening on 127.0.0.1:" in line, (line, p.stderr.read() if p.poll() is not None else "")
    return p
