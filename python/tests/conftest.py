import os
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED_LOGS = REPO.parent / "shared" / "data" / "critterbot"


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def critterbot_log():
    path = SHARED_LOGS / "wandering-first-50s.crtrlog"
    if not path.exists():
        pytest.skip(f"the shared Critterbot log is not at {path}")
    return path


@pytest.fixture(scope="session")
def build_dir():
    """The CMake build folder (make test sets NEXTING_BUILD_DIR), for the C++ programs."""
    path = pathlib.Path(os.environ.get("NEXTING_BUILD_DIR", REPO / "build"))
    return path


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
