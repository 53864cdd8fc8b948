"""The attack of 2026-12-24 on the Python package (a hostile user's probes, each run in a subprocess).

Each test failed before its fix:
- Horde.run moved the bank's C++ object into a pipeline for the batch, so another thread reading the bank
  meanwhile (its size, group_of, groups, storage_slots, its views, a pickle) saw a moved-from bank: empty
  arrays, spurious errors, and free() aborts or a SIGSEGV. The pipeline now borrows the bank.
- Integer arrays in non-native byte order were read as native: '>u2' index 1 was feature 256.
- A non-contiguous integer array whose contiguous copy cannot be made (a broadcast view of 2^40 rows)
  was dereferenced as a null pointer (SIGSEGV); a float one was a TypeError. Both are MemoryError now.
- LearnerBank.predict on a batch made one φ of n bits per row (25 GB for 20,000 rows over 10^7 features).
- PenSimulator took a tiny positive time constant or wheel radius, and then gave NaN readings.
"""

import pickle
import subprocess
import sys
import textwrap
import threading
from typing import Any, Callable

import numpy as np
import pytest

import nexting as nx
from conftest import UNDER_ASAN, limit_memory


def test_a_bank_read_by_another_thread_during_horde_run_is_always_whole() -> None:
    h = nx.Horde(2, 200)
    for g in (0.5, 0.9):
        h.add_sensor(0, gamma=g, lambda_=0.5)
    bank = h.make_bank(alpha=0.01)
    p, view = len(bank), bank.predictions
    x = np.random.default_rng(0).random((400, 2))
    phis = np.tile(np.arange(8), (400, 1))
    done = threading.Event()

    def learn() -> None:
        try:
            for _ in range(400):
                h.run(bank, x, phis)
        finally:
            done.set()

    readers: list[tuple[str, Callable[[], object], object]] = [
        ("len", lambda: len(bank), p),
        ("predictions", lambda: bank.predictions.shape, (p,)),
        ("stored_weights", lambda: bank.stored_weights.shape, (p, 200)),
        ("storage_slots", lambda: bank.storage_slots.shape, (p,)),
        ("groups", lambda: len(bank.groups), 2),
        ("group_of", lambda: bank.group_of.shape, (p,)),
        ("trace", lambda: bank.trace(1).shape, (200,)),
        ("pickle", lambda: len(pickle.loads(pickle.dumps(bank))), p),
    ]
    odd: dict[str, set[str]] = {}
    worker = threading.Thread(target=learn)
    worker.start()
    while not done.is_set():
        for name, read, expected in readers:
            try:
                got: object = read()
            except Exception as e:  # noqa: BLE001
                got = f"{type(e).__name__}: {e}"
            if got != expected:
                odd.setdefault(name, set()).add(str(got)[:100])
        assert np.shares_memory(view, bank.predictions)
    worker.join()
    assert not odd, f"what other threads saw while Horde.run ran: {odd}"
    assert bank.steps == 400 * 399


def weighted_bank() -> Any:
    bank = nx.LearnerBank(1000, [nx.TraceGroup(0.9, 0.9)], [0], alpha=0.1, dtype=np.float64)
    w = np.zeros((1, 1000))
    w[0, [1, 2, 256, 512]] = 1, 10, 100, 1000
    bank.set_weights(w)
    return bank


@pytest.mark.parametrize("dtype", [">u2", ">i2", ">u4", ">i4", ">u8", ">i8", "<u2", "<i8"])
def test_feature_indices_in_either_byte_order_mean_the_same_features(dtype: str) -> None:
    bank = weighted_bank()
    np.testing.assert_array_equal(bank.predict(np.array([1, 2], dtype=dtype)), [11.0])
    np.testing.assert_array_equal(bank.predict(np.array([[1, 2], [256, 512]], dtype=dtype)), [[11.0], [1100.0]])
    other = weighted_bank()
    phis = np.array([[1, 2], [2, 3], [256, 512]])
    np.testing.assert_array_equal(bank.run(phis.astype(dtype), np.ones((2, 1))), other.run(phis, np.ones((2, 1))))


def test_group_of_and_record_in_big_endian_are_read_as_their_values() -> None:
    groups = [nx.TraceGroup(0.5, 0.9), nx.TraceGroup(0.9, 0.9)]
    bank = nx.LearnerBank(20, groups, np.array([0, 1, 1], dtype=">u2"), alpha=0.1)
    np.testing.assert_array_equal(bank.group_of, [0, 1, 1])
    phis = np.array([[1, 2], [2, 3], [3, 4]])
    all_of_them = bank.run(phis, np.ones((2, 3)))
    again = nx.LearnerBank(20, groups, [0, 1, 1], alpha=0.1)
    np.testing.assert_array_equal(again.run(phis, np.ones((2, 3)), record=np.array([2, 0], dtype=">i8")),
                                  all_of_them[:, [2, 0]])


def huge(dtype: type) -> np.ndarray:
    """A broadcast view of 2^40 rows: free to make, impossible to copy."""
    return np.broadcast_to(np.zeros(3, dtype=dtype), (2**40, 3))


def small_bank() -> Any:
    return nx.LearnerBank(10, [nx.TraceGroup(0.9, 0.9)], [0], alpha=0.1)


CANNOT_COPY: list[tuple[str, Callable[[], object]]] = [
    ("LearnerBank.predict", lambda: small_bank().predict(huge(np.int64))),
    ("LearnerBank.run phis", lambda: small_bank().run(huge(np.int64), np.zeros((1, 1)))),
    ("LearnerBank group_of", lambda: nx.LearnerBank(10, [nx.TraceGroup(0.9, 0.9)],
                                                    np.broadcast_to(np.int64(0), (2**40,)), alpha=0.1)),
    ("LearnerBank.run record", lambda: small_bank().run(np.array([[1], [2]]), np.zeros((1, 1)),
                                                        record=np.broadcast_to(np.int64(0), (2**40,)))),
    ("TileCoder.encode_batch", lambda: nx.TileCoder([(0.0, 1.0)] * 3, [nx.strip(4, 2, [0, 1, 2])]).encode_batch(
        huge(np.float64))),
    ("LearnerBank.run cumulants", lambda: small_bank().run(np.array([[1], [2]]),
                                                           np.broadcast_to(np.float64(0), (2**40, 1)))),
]


# AddressSanitizer reports an impossible allocation and stops the process instead of returning null.
@pytest.mark.skipif(UNDER_ASAN, reason="ASan aborts on an allocation of terabytes")
@pytest.mark.parametrize("name,call", CANNOT_COPY, ids=[c[0] for c in CANNOT_COPY])
def test_an_array_that_cannot_be_copied_is_a_memory_error_not_a_crash(name: str, call: Callable[[], object]) -> None:
    with pytest.raises(MemoryError):
        call()


def test_predict_on_a_batch_takes_memory_for_one_phi_not_one_per_row() -> None:
    # In a child with 3 GiB of address space (none under ASan): one φ per row would need 25 GB here.
    script = textwrap.dedent("""
        import numpy as np, nexting as nx
        bank = nx.LearnerBank(10**7, [nx.TraceGroup(0.9, 0.9)], [0], alpha=0.1)
        out = bank.predict(np.arange(20000).reshape(20000, 1))
        assert out.shape == (20000, 1) and not out.any()
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          preexec_fn=lambda: limit_memory(3))
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]


@pytest.mark.parametrize("option,value,message", [
    ("wheel_radius", 5e-324, "wheel_radius must be >"),
    ("wheel_radius", 0.0079, "half a turn a step"),
    ("cooling_time_constant", 1e-300, "cooling_time_constant must be >= time_step"),
    ("light_ambient_time_constant", 1e-300, "light_ambient_time_constant must be >= time_step"),
    ("light_ambient_time_constant", 0.05, "light_ambient_time_constant must be >= time_step"),
])
def test_simulator_options_that_would_make_nan_readings_are_refused(option: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        nx.critterbot.PenSimulator(1, {option: value})


def test_simulator_options_at_the_edge_of_those_rules_give_finite_readings() -> None:
    options = {"wheel_radius": 25 * 0.01 * 0.1 / np.pi * 1.001, "cooling_time_constant": 0.1,
               "light_ambient_time_constant": 0.1, "random_action_probability": 1.0}
    x, _ = nx.critterbot.PenSimulator(2, options).run(3000)
    assert np.isfinite(x).all()
