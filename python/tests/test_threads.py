"""The GIL is released while C++ runs: another Python thread keeps running meanwhile."""

import threading
import time

import numpy as np

import nexting as nx
from streams import GROUPS, problem


def test_python_runs_while_a_batch_runs_in_cpp():
    phis, cumulants, gammas, group_of, n = problem(8000, seed=8, copies=80)
    bank = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01, dtype=np.float64)
    inside = {}

    def learn():
        inside["start"] = time.perf_counter()
        bank.run(phis, cumulants, gammas)
        inside["end"] = time.perf_counter()

    worker = threading.Thread(target=learn)
    ticks = []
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


def test_two_banks_learn_at_once_and_give_the_single_thread_results():
    """Two threads, two banks: both run at once (no lock is shared) and neither disturbs the other."""
    phis, cumulants, gammas, group_of, n = problem(300, seed=10, copies=20)
    banks = [nx.LearnerBank(n, GROUPS, group_of, alpha=0.01) for _ in range(2)]
    results = [None, None]

    def learn(k):
        results[k] = banks[k].run(phis, cumulants, gammas)

    threads = [threading.Thread(target=learn, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = nx.LearnerBank(n, GROUPS, group_of, alpha=0.01).run(phis, cumulants, gammas)
    np.testing.assert_array_equal(results[0], alone)
    np.testing.assert_array_equal(results[1], alone)


def test_one_bank_used_from_two_threads_stays_consistent():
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
