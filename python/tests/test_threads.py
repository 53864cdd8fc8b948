"""The GIL is released while C++ runs: another Python thread keeps running meanwhile."""

import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

import nexting as nx
from streams import GROUPS, problem


def test_python_runs_while_a_batch_runs_in_cpp() -> None:
    phis, cumulants, gammas, group_of, n = problem(8000, seed=8, copies=80)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01, dtype=np.float64)
    inside: dict[str, float] = {}

    def learn() -> None:
        inside["start"] = time.perf_counter()
        bank.run(phis, cumulants, gammas)
        inside["end"] = time.perf_counter()

    worker = threading.Thread(target=learn)
    ticks: list[float] = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = inside["start"], inside["end"]
    length = end - start
    assert length > 0.1, f"the batch took only {length:.3f} s: too short to tell"
    # Ticks of this thread in the middle half of the C++ call. Were the GIL held, this thread could run
    # only within one switch interval (5 ms) of the call's start or end, never in the middle.
    middle = sum(start + length / 4 < t < end - length / 4 for t in ticks)
    assert middle > 1000, f"only {middle} ticks in the middle of a {length:.3f} s C++ call"


def test_two_banks_learn_at_once_and_give_the_single_thread_results() -> None:
    """Two threads, two banks: both run at once (no lock is shared) and neither disturbs the other."""
    phis, cumulants, gammas, group_of, n = problem(300, seed=10, copies=20)
    banks = [nx.LearnerBank(n, GROUPS, group_of, alpha=0.01) for _ in range(2)]
    results: list[NDArray[Any] | None] = [None, None]

    def learn(k: int) -> None:
        results[k] = banks[k].run(phis, cumulants, gammas)

    threads = [threading.Thread(target=learn, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01).run(phis, cumulants, gammas)
    np.testing.assert_array_equal(results[0], alone)
    np.testing.assert_array_equal(results[1], alone)


def test_one_bank_used_from_two_threads_stays_consistent() -> None:
    """Calls on the same bank from two threads are serialised by its lock, never interleaved."""
    phis, cumulants, gammas, group_of, n = problem(200, seed=11)
    shared = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01)
    threads = [threading.Thread(target=shared.run, args=(phis, cumulants, gammas)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    serial = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01)
    serial.run(phis, cumulants, gammas)
    serial.run(phis, cumulants, gammas)
    assert shared.steps == 400
    np.testing.assert_array_equal(shared.weights(), serial.weights())


def _read_while(batch: Callable[[], object], readers: Sequence[Callable[[], object]], rounds: int = 3) -> int:
    """Calls every reader over and over while another thread runs batch() `rounds` times; any exception
    in either thread fails the test. (Under ASan, in make sanitize, a reader that touched freed or
    half-written memory is reported too.)"""
    failures: list[Exception] = []
    done = threading.Event()

    def work() -> None:
        try:
            for _ in range(rounds):
                batch()
        except Exception as e:  # noqa: BLE001  (reported in the test's thread)
            failures.append(e)
        finally:
            done.set()

    worker = threading.Thread(target=work)
    worker.start()
    reads = 0
    while not done.is_set():
        for read in readers:
            read()
            reads += 1
    worker.join()
    assert not failures, failures
    return reads


def test_every_bank_accessor_is_safe_while_a_batch_runs() -> None:
    phis, cumulants, gammas, group_of, n = problem(3000, seed=12, copies=20)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01, dtype=np.float64)
    state = bank.save_state()
    readers = [lambda: bank.steps, lambda: bank.threads, lambda: bank.weights(3), lambda: bank.predict(phis[0]),
               lambda: bank.trace_scale(1), lambda: bank.trace(1).sum(), lambda: bank.stored_weights.sum(),
               lambda: bank.predictions.sum(), lambda: bank.td_errors.sum(), lambda: repr(bank), bank.save_state]
    assert _read_while(lambda: bank.run(phis, cumulants, gammas), readers) > 0
    # restore_state and reset from another thread while the views are read: the buffers stay put
    views = [bank.stored_weights, bank.predictions, bank.trace(0)]

    def restore_and_reset() -> None:
        bank.restore_state(state)
        bank.reset()

    _read_while(restore_and_reset, [lambda: [v.sum() for v in views]], rounds=50)
    bank.run(phis, cumulants, gammas)
    np.testing.assert_array_equal(views[1], bank.predictions)


def test_every_evaluation_accessor_is_safe_while_a_batch_runs() -> None:
    rng = np.random.default_rng(13)
    # Many short batches: each one used to end by moving a whole new curve in under the readers' feet.
    curve = nx.eval.LearningCurve([nx.eval.Discount.constant(0.9)], [0] * 20000, window=2)
    v, r = rng.random((4, 20000)), rng.random((4, 20000))
    readers = [lambda: curve.rmse, lambda: curve.normalised_rmse, lambda: curve.mean_gamma, lambda: curve.steps,
               lambda: curve.window_count, lambda: curve.window_ends, lambda: repr(curve),
               lambda: curve.final_rmse(2) if curve.window_count else None]
    assert _read_while(lambda: curve.run(v, r), readers, rounds=80) > 0
    assert curve.steps == 320

    optimum = nx.eval.OfflineOptimum(600, 50)
    rows = np.arange(20) * 30 + rng.integers(0, 30, (5000, 1))
    returns = rng.random((5000, 50))
    solution: list[nx.eval.OfflineSolution | None] = [None]

    def add_and_solve() -> None:
        optimum.add(rows, returns)
        solution[0] = optimum.solve()

    readers = [lambda: optimum.steps, lambda: optimum.threads, lambda: repr(optimum),
               lambda: optimum.training_rmse(solution[0]) if solution[0] is not None else None]
    assert _read_while(add_and_solve, readers) > 0
    assert optimum.steps == 15000


def test_every_coder_and_horde_accessor_is_safe_while_a_batch_runs() -> None:
    coder = nx.TileCoder([(0, 1)] * 4, [nx.strip(8, 8, [0, 1, 2, 3])])
    x = np.random.default_rng(14).random((100_000, 4)) * 1.2  # some clamps
    readers = [lambda: coder.clamp_counts, lambda: coder.encode(np.full(4, 0.5)), lambda: repr(coder)]
    assert _read_while(lambda: coder.encode_batch(x), readers) > 0
    h = nx.Horde(4, coder.dimension)
    for sensor in range(4):
        h.add_sensor(sensor, gamma=0.9, lambda_=0.5)
    hbank = h.make_bank(alpha=0.01)
    phis = coder.encode_batch(x[:20_001])
    readers = [lambda: h.group_of, lambda: h.questions, lambda: h.trace_groups, lambda: len(h),
               lambda: h.cumulants(x[:3], phis[:3]), lambda: hbank.steps]
    assert _read_while(lambda: h.run(hbank, x[:20_001], phis), readers) > 0
    assert hbank.steps == 60_000
    # add() runs without the GIL too: the question lists are read under the horde's lock, as copies
    grow = nx.Horde(4, coder.dimension)
    readers = [lambda: grow.questions, lambda: grow.group_of, lambda: grow.trace_groups, lambda: len(grow)]
    _read_while(lambda: [grow.add_feature(j % 200, gamma=0.5 + j / 4000, lambda_=0.5) for j in range(2000)], readers,
                rounds=1)
    assert len(grow) == 2000 and len(grow.trace_groups) == 2000


def test_every_simulator_accessor_is_safe_while_it_runs() -> None:
    sim = nx.critterbot.PenSimulator(3)
    readers = [lambda: sim.sensors, lambda: sim.action, lambda: sim.pose, lambda: sim.cooling, lambda: sim.steps,
               sim.save_state, lambda: repr(sim)]
    assert _read_while(lambda: sim.run(20_000), readers) > 0
    assert sim.steps == 60_000
    state = sim.save_state()
    alone = nx.critterbot.PenSimulator(3)
    alone.run(60_000)
    assert alone.save_state() == state  # the readers changed nothing
