"""Two rough edges left from earlier attacks, mended on 2026-12-24.

- A finite float64 value too large for float32, given to a float32 bank, was cast to inf by numpy first
  (with a RuntimeWarning), so the error said "not finite (inf)" about a number the caller never wrote.
  It now names the value and where it is, and the bank is unchanged.
- restore_state took only bytes: a state read into a bytearray, a memoryview of a file's mapping or a
  uint8 array (from an .npz, say) was a TypeError. Any bytes-like object now works, copied at the call.
"""

import warnings
from typing import Any, Callable

import numpy as np
import pytest

import nexting as nx

N, GROUPS, GROUP_OF = 40, [nx.TraceGroup(0.0, 0.9), nx.TraceGroup(0.9, 0.9)], [0, 1, 1]
P = len(GROUP_OF)
PHIS = np.array([[(3 * t + k) % N for k in range(4)] for t in range(30)])
CUMULANTS = np.random.default_rng(5).normal(size=(len(PHIS) - 1, P))


def float32_bank(learner: str = "td") -> Any:
    beta = 0.005 if learner == "gtd" else None
    bank = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, beta=beta, dtype=np.float32, learner=learner)
    bank.run(PHIS[:11], CUMULANTS[:10])
    return bank


def snapshot(bank: Any) -> tuple[bytes, np.ndarray, int]:
    return bank.save_state(), bank.predictions.copy(), bank.steps


def too_large(where: int | tuple[int, int]) -> np.ndarray:
    """The cumulants of one step (or of a batch, where is (row, column)) with 1e39 at one place."""
    if isinstance(where, tuple):
        r = CUMULANTS[10:15].copy()
    else:
        r = CUMULANTS[10].copy()
    r[where] = 1e39
    return r


CALLS: list[tuple[str, Callable[[Any], object], str]] = [
    ("step cumulants", lambda b: b.step(PHIS[10], PHIS[11], too_large(2)), r"cumulants: 1e\+39 at index 2 "),
    ("step cumulants as a list", lambda b: b.step(PHIS[10], PHIS[11], too_large(1).tolist()),
     r"cumulants: 1e\+39 at index 1 "),
    ("run cumulants", lambda b: b.run(PHIS[10:16], too_large((3, 0))), r"cumulants: 1e\+39 at index \(3, 0\) "),
    ("step gammas", lambda b: b.step(PHIS[10], PHIS[11], CUMULANTS[10], [0.0, 1e39]),
     r"gammas: 1e\+39 at index 1 "),
    ("set_weights", lambda b: b.set_weights(np.where(np.arange(P * N).reshape(P, N) == 7, -1e39, 0.0)),
     r"weights: -1e\+39 at index \(0, 7\) "),
]


@pytest.mark.parametrize("learner", ["td", "gtd"])
@pytest.mark.parametrize("name,call,message", CALLS, ids=[c[0] for c in CALLS])
def test_a_value_too_large_for_float32_is_named_and_changes_nothing(learner: str, name: str,
                                                                    call: Callable[[Any], object],
                                                                    message: str) -> None:
    bank = float32_bank(learner)
    before = snapshot(bank)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow warning would mean the cast happened first
        with pytest.raises(ValueError, match=message + "is too large for float32"):
            call(bank)
    after = snapshot(bank)
    assert after[0] == before[0] and after[2] == before[2]
    np.testing.assert_array_equal(after[1], before[1])


def test_the_largest_float32_and_a_float64_bank_still_take_their_values() -> None:
    bank = float32_bank()
    r = CUMULANTS[10].copy()
    r[0] = float(np.finfo(np.float32).max)  # exactly a float32: not too large
    bank.step(PHIS[10], PHIS[11], r)
    assert bank.steps == 11
    wide = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, dtype=np.float64)
    wide.step(PHIS[10], PHIS[11], too_large(2))  # finite in float64
    assert wide.steps == 1


def pipeline() -> nx.Pipeline:
    coder = nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 2, [0, 1])], seed=1)
    horde = nx.Horde(2, coder.dimension)
    for gamma in (0.0, 0.9):
        horde.add_sensor(0, gamma=gamma, lambda_=0.5)
    p = nx.Pipeline(coder, horde, alpha=0.1, dtype=np.float32)
    p.start([0.2, 0.3])
    return p


ROWS = np.random.default_rng(2).uniform(size=(40, 2))

# Each kind of object: how to make a fresh one, advance it, and what its continuation gives.
OBJECTS: dict[str, tuple[Callable[[], Any], Callable[[Any], object]]] = {
    "LearnerBank": (lambda: float32_bank(), lambda b: b.run(PHIS[10:], CUMULANTS[10:])),
    "GTD LearnerBank": (lambda: float32_bank("gtd"), lambda b: b.run(PHIS[10:], CUMULANTS[10:])),
    "Pipeline": (pipeline, lambda p: p.run(ROWS)),
    "PenSimulator": (lambda: nx.critterbot.PenSimulator(3), lambda s: [s.step().copy() for _ in range(20)]),
}

BYTES_LIKE: list[tuple[str, Callable[[bytes], object]]] = [
    ("bytes", lambda s: s),
    ("bytearray", bytearray),
    ("memoryview", memoryview),
    ("memoryview of a bytearray", lambda s: memoryview(bytearray(s))),
    ("uint8 array", lambda s: np.frombuffer(s, np.uint8).copy()),
]


@pytest.mark.parametrize("kind", list(OBJECTS))
@pytest.mark.parametrize("form,make", BYTES_LIKE, ids=[b[0] for b in BYTES_LIKE])
def test_restore_state_takes_any_bytes_like_state_and_continues_bit_for_bit(kind: str, form: str,
                                                                          make: Callable[[bytes], Any]) -> None:
    fresh, advance = OBJECTS[kind]
    source = fresh()
    state = source.save_state()
    expected = advance(source)
    target = fresh()
    advance(target)  # elsewhere, so that restoring has something to undo
    given = make(state)
    target.restore_state(given)
    # copied at the call: what the buffer does afterwards cannot matter
    if isinstance(given, bytearray):
        given[:] = bytes(len(given))
    elif isinstance(given, np.ndarray):
        given[:] = 0
    np.testing.assert_array_equal(np.asarray(advance(target)), np.asarray(expected))


@pytest.mark.parametrize("kind", list(OBJECTS))
@pytest.mark.parametrize("value", ["a string", 7, [1, 2, 3], None, 2.5, object()])
def test_restore_state_refuses_what_is_not_bytes_like_and_changes_nothing(kind: str, value: object) -> None:
    fresh, advance = OBJECTS[kind]
    target = fresh()
    before = target.save_state()
    with pytest.raises(TypeError, match="bytes-like"):
        target.restore_state(value)
    assert target.save_state() == before


@pytest.mark.parametrize("kind", list(OBJECTS))
def test_a_bytes_like_state_of_garbage_is_a_value_error(kind: str) -> None:
    fresh, _ = OBJECTS[kind]
    target = fresh()
    before = target.save_state()
    state = bytearray(before)
    state[len(state) // 2:] = b"\xff" * (len(state) - len(state) // 2)
    for given in (bytearray(b"\x00" * 8), memoryview(bytes(state)), np.zeros(3, np.uint8)):
        with pytest.raises(ValueError):
            target.restore_state(given)
        assert target.save_state() == before


@pytest.mark.parametrize("kind", list(OBJECTS))
def test_a_released_memoryview_is_a_type_error_not_a_crash(kind: str) -> None:
    # PyBytes_FromObject fails on it; the first version of bytes_of read the null it returned (SIGSEGV).
    fresh, _ = OBJECTS[kind]
    target = fresh()
    before = target.save_state()
    view = memoryview(before)
    view.release()
    with pytest.raises(TypeError, match="released memoryview"):
        target.restore_state(view)
    assert target.save_state() == before
