"""The attacks of issue 11 on the Python package, one test per defect (numbered as in the issue).

Each reproduction failed (or crashed the interpreter) before its fix. The classes they stand for are
held more widely by test_boundary.py (every dtype and shape into every method) and test_threads.py
(readers of every accessor while another thread runs a batch).
"""

import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx
from streams import GROUPS, problem

T = TypeVar("T")


def small_bank(n: int = 100, p: int = 8) -> nx.LearnerBank:
    return nx.LearnerBank(n, [nx.TraceGroup(0.9, 0.9)], [0] * p, alpha=0.01)


# 1. A view must not outlive its buffer: restore_state keeps every buffer where it was.
def test_views_stay_valid_and_current_after_restore_state() -> None:
    phis, cumulants, gammas, group_of, n = problem(40, seed=3)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.02, dtype=np.float64)
    bank.run(phis[:21], cumulants[:20], gammas[:20])
    state = bank.save_state()
    views = {"stored_weights": bank.stored_weights, "predictions": bank.predictions,
             "td_errors": bank.td_errors, "trace": bank.trace(2)}
    saved = {name: view.copy() for name, view in views.items()}
    bank.run(phis[20:], cumulants[20:], gammas[20:])  # the views now hold other values
    bank.restore_state(state)
    fresh = {"stored_weights": bank.stored_weights, "predictions": bank.predictions,
             "td_errors": bank.td_errors, "trace": bank.trace(2)}
    for name, view in views.items():
        assert np.shares_memory(view, fresh[name]), f"{name}: restore_state moved the buffer"
        np.testing.assert_array_equal(view, saved[name], err_msg=name)
    bank.reset()
    assert np.shares_memory(views["stored_weights"], bank.stored_weights) and not views["stored_weights"].any()


def test_the_issues_reproduction_reads_the_restored_weights() -> None:
    bank = nx.LearnerBank(2_000_000, [nx.TraceGroup(0.9, 0.9)], [0] * 8, alpha=0.01)
    w = bank.stored_weights
    theta = np.zeros((8, 2_000_000), np.float32)
    theta[3, 5] = 2.5
    bank.set_weights(theta)
    bank.restore_state(bank.save_state())
    assert w.sum() == 2.5 and bank.stored_weights[3, 5] == 2.5


# 7. Error messages print numbers as numbers, whatever the integer type.
@pytest.mark.parametrize("dtype", [np.uint8, np.int8, np.uint16, np.int16, np.uint32, np.int32, np.uint64, np.int64])
def test_small_integer_indices_are_reported_as_numbers(dtype: type[np.integer[Any]]) -> None:
    bank = small_bank()
    bad = 120 if np.iinfo(dtype).max < 200 else 200
    with pytest.raises(ValueError, match=f"feature index {bad} at position 1 is out of range for dimension 100"):
        bank.step(np.array([0, bad, 7], dtype), np.array([0, 1, 2]), np.zeros(8))
    if np.iinfo(dtype).min < 0:
        with pytest.raises(ValueError, match="feature index -3 at position 1"):
            bank.step(np.array([0, -3, 7], dtype), np.array([0, 1, 2]), np.zeros(8))
    assert bank.steps == 0


@pytest.mark.parametrize("index", [2**63, 2**64, 2**70, -1])
def test_huge_and_negative_gvf_indices_are_named(index: int) -> None:
    bank = small_bank()
    with pytest.raises(ValueError, match=f"weights: GVF index {index} is out of range for 8 GVFs"):
        bank.weights(index)
    with pytest.raises(ValueError, match=f"trace: group {index} is out of range for 1 trace groups"):
        bank.trace(index)


# 11. 0-d and 3-d feature arrays are refused, never read as a shape they do not have.
@pytest.mark.parametrize("phis", [np.int64(5), np.array(5), np.zeros((2, 3, 4), np.int64) + np.arange(4)])
def test_feature_arrays_of_the_wrong_dimension_are_refused(phis: np.int64 | NDArray[np.int64]) -> None:
    optimum = nx.eval.OfflineOptimum(50, 2)
    with pytest.raises(ValueError, match="must have 1 dimension .* or 2"):
        optimum.add(phis, np.ones(2))
    assert optimum.steps == 0
    optimum.add(np.array([1, 2]), np.ones(2))
    solution = optimum.solve()
    with pytest.raises(ValueError, match="must have 1 dimension .* or 2"):
        solution.predict(phis)
    bank = small_bank(50)
    with pytest.raises(ValueError, match="dimension"):
        bank.predict(phis)
    with pytest.raises(ValueError, match="dimension"):
        bank.step(phis, np.array([1]), np.zeros(8))


# 13. Every size product is checked before anything is allocated.
@pytest.mark.parametrize("gvfs", [2**61, 2**60, 2**62 + 3])
def test_absurd_offline_sizes_are_clear_errors(gvfs: int) -> None:
    with pytest.raises(ValueError, match="offline optimum: Phi'G .* more than one array can hold"):
        nx.eval.OfflineOptimum(1, gvfs)
    with pytest.raises(ValueError, match="more than one array can hold"):
        nx.eval.OfflineOptimum(2**20, 2**43)


# 14. Waiting for an object's lock never holds the GIL: the interpreter keeps running meanwhile.
def _ticks_while(blocked_call: Callable[[], object], busy_call: Callable[[], object]) -> tuple[int, float, float]:
    """(Ticks of a third thread in the middle half of the wait, the time waited) while blocked_call waits
    for the lock that busy_call holds. A call that waits holding the GIL freezes the ticker for all its
    wait, so none falls in the middle; a busy machine delays ticks, but not for the whole middle half."""
    begin = time.perf_counter()
    busy_call()  # once alone: how long it holds the lock
    length = time.perf_counter() - begin
    started, failure = threading.Event(), list[Exception]()

    def busy() -> None:
        started.set()
        try:
            busy_call()
        except Exception as e:  # noqa: BLE001  (reported below, in the test's thread)
            failure.append(e)

    worker = threading.Thread(target=busy)
    ticks, stop = list[float](), threading.Event()

    def tick() -> None:
        for _ in iter(stop.is_set, True):
            ticks.append(time.perf_counter())

    ticker = threading.Thread(target=tick)
    worker.start()
    started.wait()
    time.sleep(length / 3)  # the batch has taken the lock (its input was copied, with the GIL, first)
    ticker.start()
    begin = time.perf_counter()
    blocked_call()
    end = time.perf_counter()
    stop.set()
    ticker.join()
    worker.join()
    assert not failure, failure
    quarter = (end - begin) / 4
    return sum(begin + quarter < t < end - quarter for t in ticks), end - begin, length


def test_waiting_for_a_busy_object_does_not_freeze_python() -> None:
    phis, cumulants, gammas, group_of, n = problem(6000, seed=8, copies=60)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01, dtype=np.float64)
    h = nx.Horde(3, n)
    h.add_sensor(0, gamma=0.5, lambda_=0.5)
    coder = nx.TileCoder([(0, 1)] * 4, [nx.strip(8, 8, [0, 1, 2, 3])])
    curve = nx.eval.LearningCurve([nx.eval.Discount.constant(0.5)], [0] * 4000, window=10)
    optimum = nx.eval.OfflineOptimum(2000, 400)
    rows = np.arange(60) * 33 + np.random.default_rng(0).integers(0, 33, (3000, 1))  # distinct in each row
    returns = np.ones((3000, 400))
    observations = np.random.default_rng(1).random((400_000, 4))
    values = np.zeros((3000, 4000))
    cases: list[tuple[str, Callable[[], object], Callable[[], object]]] = [
        ("bank.weights", lambda: bank.weights(0), lambda: bank.run(phis, cumulants, gammas)),
        ("bank.threads", lambda: setattr(bank, "threads", 1), lambda: bank.run(phis, cumulants, gammas)),
        ("bank.reset", bank.reset, lambda: bank.run(phis, cumulants, gammas)),
        ("TileCoder.encode", lambda: coder.encode(np.full(4, 0.5)),
         lambda: coder.encode_batch(observations)),
        ("LearningCurve.reset", curve.reset,
         lambda: curve.run(values, values)),
        ("OfflineOptimum.reset", optimum.reset, lambda: optimum.add(rows, returns)),
    ]
    waits = 0
    for name, blocked, busy in cases:
        ticks, waited, length = _ticks_while(blocked, busy)
        if waited > length / 4:  # it did wait for the batch: the ticker must have run meanwhile
            waits += 1
            # (a wait of a few ms can pass before a loaded machine schedules the ticker at all)
            assert ticks > 0 or waited < 0.02, f"{name}: Python stood still through the middle of a {waited:.3f} s wait"
    assert waits >= len(cases) // 2, "too few calls had to wait for a batch: the test proved nothing"
    # Horde.add waits for the horde's lock, which Horde.run holds
    hbank = h.make_bank(alpha=0.1)
    x = np.random.default_rng(2).random((200_001, 3))
    hphis = np.tile(np.arange(3), (200_001, 1))
    ticks, waited, length = _ticks_while(lambda: h.add_sensor(1, gamma=0.5, lambda_=0.5),
                                         lambda: h.run(hbank, x, hphis))
    if waited > length / 4:
        assert ticks > 0, f"Horde.add: Python stood still through the middle of a {waited:.3f} s wait"


# 15. Inputs written by another thread during a batch: the batch works on what it was given.
def _race(call: Callable[[], T], mutate: Callable[[], object], restore: Callable[[], object],
          reference: Callable[[T], object], check_unchanged: Callable[[], object], rounds: int = 6) -> None:
    for _ in range(rounds):
        stop = threading.Event()

        def writer() -> None:
            while not stop.is_set():
                mutate()
                restore()

        w = threading.Thread(target=writer)
        w.start()
        result: T | None
        try:
            result = call()
        except ValueError:
            result = None
        finally:
            stop.set()
            w.join()
        restore()
        if result is None:
            check_unchanged()
        else:
            reference(result)


def test_a_batch_is_not_changed_by_writes_during_it() -> None:
    phis, cumulants, gammas, group_of, n = problem(3000, seed=4, copies=10)
    ref = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01).run(phis, cumulants, gammas)
    banks: list[nx.LearnerBank] = []

    def run_bank() -> NDArray[Any]:
        banks.append(nx.LearnerBank(n, GROUPS, group_of, alpha=0.01))
        return banks[-1].run(phis, cumulants, gammas)

    last = cumulants[-1, 0]
    _race(run_bank, lambda: cumulants.__setitem__((-1, 0), np.nan), lambda: cumulants.__setitem__((-1, 0), last),
          lambda r: np.testing.assert_array_equal(r, ref), lambda: banks[-1].steps == 0 or pytest.fail("applied in part"))
    last_phi = phis[-1, 0]
    _race(run_bank, lambda: phis.__setitem__((-1, 0), n + 5), lambda: phis.__setitem__((-1, 0), last_phi),
          lambda r: np.testing.assert_array_equal(r, ref), lambda: banks[-1].steps == 0 or pytest.fail("applied in part"))

    rows = np.random.default_rng(5).integers(0, 300, (20000, 8)).astype(np.int64)
    rows[:, 1:] += 300 * np.arange(1, 8)  # distinct indices per row
    returns = np.ones((20000, 3))
    optimum_ref = nx.eval.OfflineOptimum(2400, 3)
    optimum_ref.add(rows, returns)
    optima: list[nx.eval.OfflineOptimum] = []

    def add() -> nx.eval.OfflineOptimum:
        optima.append(nx.eval.OfflineOptimum(2400, 3))
        optima[-1].add(rows, returns)
        return optima[-1]

    _race(add, lambda: returns.__setitem__((-1, 0), np.inf), lambda: returns.__setitem__((-1, 0), 1.0),
          lambda o: np.testing.assert_array_equal(o.solve().weights, optimum_ref.solve().weights),
          lambda: optima[-1].steps == 0 or pytest.fail("applied in part"))

    coder = nx.TileCoder([(0, 1)] * 4, [nx.strip(8, 8, [0, 1, 2, 3])])
    x = np.random.default_rng(6).random((100_000, 4))
    encoded = coder.encode_batch(x)
    _race(lambda: coder.encode_batch(x), lambda: x.__setitem__((-1, 0), np.nan), lambda: x.__setitem__((-1, 0), 0.5),
          lambda e: np.testing.assert_array_equal(e[:-1], encoded[:-1]), lambda: None)


# 16. LearningCurve.run steps the curve in place: one step at a time gives the batched result.
def test_learning_curve_step_by_step_equals_batched() -> None:
    rng = np.random.default_rng(7)
    v, r = rng.random((300, 20)), rng.random((300, 20))
    discounts = [nx.eval.Discount.constant(0.5), nx.eval.Discount.constant(0.8)]
    batched = nx.eval.LearningCurve(discounts, [0, 1] * 10, window=25)
    batched.run(v, r)
    stepped = nx.eval.LearningCurve(discounts, [0, 1] * 10, window=25)
    for t in range(300):
        stepped.run(v[t], r[t])
    np.testing.assert_array_equal(stepped.rmse, batched.rmse)
    bad = r.copy()
    bad[250, 3] = 7.0  # outside the declared [0, 1]
    before = stepped.rmse.copy(), stepped.steps
    with pytest.raises(ValueError, match="step 250: .*GVF 3 is 7"):
        stepped.run(v, bad)
    assert stepped.steps == before[1]
    np.testing.assert_array_equal(stepped.rmse, before[0])


# 17. An absurd tile layout fails at once, before drawing its random offsets.
def test_an_absurd_tile_layout_fails_at_once() -> None:
    begin = time.perf_counter()
    with pytest.raises(ValueError, match="spec 0 \\(strip\\) has 2000 x 65536 tilings of 65536 tiles"):
        nx.TileCoder([(0, 1)], [nx.strip(65536, 65536, [0] * 2000)])
    with pytest.raises(ValueError, match="more than 2147483648 features"):
        nx.TileCoder([(0, 1)], [nx.strip(2, 65536, [0] * 40000)])
    assert time.perf_counter() - begin < 1.0  # it drew 1 GB of offsets first (1.8 s) before the fix


# 18. Overflow in the evaluation is an error, never a silent 0 or inf.
def test_overflowing_returns_and_training_rmse_are_errors() -> None:
    with pytest.raises(ValueError, match="return of GVF 0 at step 1 is inf, beyond the largest double"):
        nx.eval.returns(np.full((3, 2), 1e308), [0.9, 0.9])
    with pytest.raises(ValueError, match="return of GVF 1"):
        nx.eval.returns(np.array([[0.0, 1e308], [0.0, 1e308]]), np.ones((2, 1)), group_of=[0, 0])
    table = nx.eval.returns(np.full((3, 2), 1e300), [0.9, 0.9])  # large but finite: no error
    assert np.isfinite(table.values).all()
    optimum = nx.eval.OfflineOptimum(4, 1)
    optimum.add(np.array([[0, 1], [1, 2], [2, 3]]), np.full((3, 1), 1e160))
    with pytest.raises(ValueError, match="training error of GVF 0 overflowed"):
        optimum.training_rmse(optimum.solve())


# 19. Messages and types.
def test_index_lists_name_the_bad_entry() -> None:
    with pytest.raises(ValueError, match="returns: group_of: index 18446744073709551616 at position 0"):
        nx.eval.returns(np.ones((3, 2)), np.full((3, 1), 0.5), group_of=[2**64, 0])
    with pytest.raises(TypeError, match="group_of must hold integer indices, got float 0.7 at position 0"):
        nx.eval.returns(np.ones((3, 2)), np.full((3, 1), 0.5), group_of=[0.7, 0])
    with pytest.raises(TypeError, match="group_of must hold integer indices, got dtype float64"):
        nx.LearnerBank(10, GROUPS, np.array([0.7, 0.0]), alpha=0.1)
    with pytest.raises(TypeError, match="got float 0.7 at position 1"):
        nx.LearnerBank(10, GROUPS, [0, 0.7], alpha=0.1)
    with pytest.raises(TypeError, match="discount_of must hold integer indices"):
        nx.eval.LearningCurve([nx.eval.Discount.constant(0.5)], [0.7])
    bank = small_bank()
    phis = np.tile(np.arange(3), (3, 1))
    with pytest.raises(ValueError, match="record: index 9223372036854775808 at position 0 is out of range for 8"):
        bank.run(phis, np.zeros((2, 8)), record=np.array([2**63], np.uint64))
    with pytest.raises(TypeError, match="got a bool"):
        bank.weights(True)
    assert bank.steps == 0


@pytest.mark.parametrize("call", [
    lambda: nx.strip(np.float32(4.7), 2, [0]),  # type: ignore[arg-type]
    lambda: nx.strip(4, 2, np.array([0.7], np.float32)),
    lambda: nx.joint(4, 2, [(0.0, 1.0)]),  # type: ignore[list-item]
    lambda: nx.eval.OfflineOptimum(np.float32(3.5), 2),  # type: ignore[arg-type]
    lambda: nx.eval.LearningCurve([nx.eval.Discount.constant(0.5)], [0], window=2.5),  # type: ignore[arg-type]
    lambda: nx.Horde(3.5, 10),  # type: ignore[arg-type]
    lambda: nx.TileCoder([(0, 1)], [nx.strip(2, 1, [0])], seed=1.5),  # type: ignore[arg-type]
    lambda: nx.LearnerBank(10.0, GROUPS, [0], alpha=0.1),  # type: ignore[arg-type]
])
def test_a_float_is_never_truncated_to_an_integer(call: Callable[[], object]) -> None:
    with pytest.raises(TypeError):
        call()


def test_numpy_integers_are_accepted_where_python_ints_are() -> None:
    spec = nx.strip(np.int64(4), np.uint8(2), np.array([0, 1]))
    assert spec == nx.strip(4, 2, [0, 1])
    assert nx.joint(np.int32(4), 2, np.array([[0, 1]])) == nx.joint(4, 2, [(0, 1)])
    bank = small_bank()
    bank.threads = np.int64(1)
    assert bank.weights(np.uint8(3)).shape == (100,)


def test_gamma_and_signal_errors_name_them() -> None:
    h = nx.Horde(2, 10, signals=["power"], gamma_functions=["light"])
    h.add_signal("power", gamma="light", lambda_=0.5)
    bank = h.make_bank(alpha=0.1)
    x = np.zeros((3, 2))
    phis = np.tile(np.arange(2), (3, 1))
    with pytest.raises(ValueError, match="signal 'power' is not finite at row 1"):
        h.run(bank, x, phis, signals={"power": [0.0, np.nan, 0.0]}, gammas={"light": [0.5] * 3})
    with pytest.raises(ValueError, match="gamma function 'light' is not finite at row 2"):
        h.run(bank, x, phis, signals={"power": [0.0] * 3}, gammas={"light": [0.5, 0.5, np.nan]})
    with pytest.raises(ValueError, match="gamma function 'light' is 1.5 at row 1"):
        h.run(bank, x, phis, signals={"power": [0.0] * 3}, gammas={"light": [0.5, 1.5, 0.5]})
    assert bank.steps == 0


def test_a_bank_that_does_not_fit_its_horde_is_told_what_differs() -> None:
    h = nx.Horde(2, 10)
    h.add_sensor(0, gamma=0.5, lambda_=0.5)
    h.add_sensor(1, gamma=0.9, lambda_=0.5)
    x, phis = np.zeros((3, 2)), np.tile(np.arange(2), (3, 1))
    for bank, message in [
        (nx.LearnerBank(11, h.trace_groups, h.group_of, alpha=0.1), "the bank does not fit this horde: it has 11 features, the questions 10"),
        (nx.LearnerBank(10, h.trace_groups, [0, 1, 1], alpha=0.1), "it has 3 GVFs, the questions 2"),
        (nx.LearnerBank(10, [nx.TraceGroup(0.5, 0.5), nx.TraceGroup(0.8, 0.5)], [0, 1], alpha=0.1),
         "its trace group 1 has lambda 0.5 and gamma 0.8, the questions' lambda 0.5 and gamma 0.9"),
        (nx.LearnerBank(10, h.trace_groups, [1, 0], alpha=0.1), "its GVF 0 uses trace group 1, the questions' 0"),
    ]:
        with pytest.raises(ValueError, match=message):
            h.run(bank, x, phis)


def test_value_types_compare_unequal_to_other_types() -> None:
    for value in [nx.TraceGroup(0.9, 0.9), nx.eval.Discount.constant(0.5), nx.strip(4, 2, [0])]:
        assert value not in [None, 3, "x"]
        assert value != object() and not (value == None)  # noqa: E711
        assert value == value
