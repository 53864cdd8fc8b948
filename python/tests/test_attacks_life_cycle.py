"""The Python items (15 to 18) of issue 33's attacks: the life of a process that uses the package.

- 15: fork() after a bank had run on OpenMP threads hung the child (GNU libgomp's workers do not survive
  fork, and the child's first parallel region waited for them). A forked child now runs on one thread.
- 16: a thread count that could not be had (256 under `ulimit -v`) made libgomp print "Thread creation
  failed" and end the interpreter. It is now a ValueError, and the bank keeps its count.
- 17: Ctrl-C in a long LearnerBank.run (or Horde.run, Pipeline.run) waited for the whole batch. The batch
  now stops at a step boundary within about 100 ms; the KeyboardInterrupt carries steps_applied and the
  partial_result of those steps.
- 18: a forged pickle allocated what its configuration said before its state was checked; a long double
  1e400 passed the float32 range check; alpha = 1e39 was accepted by a float32 bank.

Every test that forks, limits memory or sends a signal runs in a subprocess of its own session, killed
with all its children at a timeout, so that the hang it tests for can never hang the suite.
"""

import json
import os
import pickle
import signal
import subprocess
import sys
import textwrap
from typing import Any

import numpy as np
import pytest

import nexting as nx
from conftest import UNDER_ASAN

N, GROUPS, GROUP_OF = 40, [nx.TraceGroup(0.0, 0.9), nx.TraceGroup(0.9, 0.9)], [0, 1, 1]
PHIS = np.array([[(3 * t + k) % N for k in range(4)] for t in range(30)])
CUMULANTS = np.random.default_rng(33).normal(size=(len(PHIS) - 1, len(GROUP_OF)))

threaded = pytest.mark.skipif(nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.1).max_threads() < 2,
                              reason="this build has no OpenMP")

#: A bank of 512 GVFs stepped over a stream, shared by the subprocess scripts.
PROBLEM = """
import os, sys, time
import numpy as np
import nexting as nx

def problem(steps, n=2000, k=200, gvfs=512):
    phis = (np.arange(k)[None, :] * (n // k) + np.arange(steps + 1)[:, None]) % n
    cumulants = np.random.default_rng(1).normal(size=(steps, gvfs)).astype(np.float32)
    return n, phis, cumulants

def bank(n, threads, gvfs=512):
    b = nx.LearnerBank(n, [nx.TraceGroup(0.9, 0.8), nx.TraceGroup(0.5, 0.0)], [g % 2 for g in range(gvfs)],
                       alpha=0.1 / 200, dtype=np.float32)
    b.threads = threads
    return b
"""


def run_bounded(script: str, timeout: float = 120, args: tuple[str, ...] = ()) -> subprocess.CompletedProcess[str]:
    """Runs a Python script (PROBLEM, then `script`; or the file `script` names, with args) in a session of
    its own; at the timeout every process of the session (forked children, pool workers) is killed, and
    the test fails."""
    command = [sys.executable, *((script,) if args else ("-c", PROBLEM + textwrap.dedent(script))), *args]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, err = process.communicate()
        pytest.fail(f"the script hung: killed after {timeout} s\nstdout: {out}\nstderr: {err}")
    return subprocess.CompletedProcess(process.args, process.returncode, out, err)


# 15. fork() after threads.

FORK_AFTER_THREADS = """
import multiprocessing

def work(threads):
    n, phis, cumulants = problem(50)
    return bank(n, threads).run(phis, cumulants, record=[0, 1]).tolist()

if __name__ == "__main__":
    alone = work(1)
    assert work(2) == alone  # the parent runs threads: libgomp's workers exist now
    with multiprocessing.get_context(sys.argv[1]).Pool(2) as pool:
        results = pool.map(work, [2, 2, 1])
    assert all(r == alone for r in results), "a worker's results differ"
    print("ok")
"""


@threaded
@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_a_multiprocessing_pool_after_threads_works(method: str, tmp_path: Any) -> None:
    script = tmp_path / "pool.py"  # spawn imports the main module again: a file, not -c
    script.write_text(PROBLEM + FORK_AFTER_THREADS)
    done = run_bounded(str(script), timeout=60, args=(method,))
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout + done.stderr


@threaded
def test_a_bare_fork_after_threads_runs_the_child_on_one_thread() -> None:
    done = run_bounded("""
        n, phis, cumulants = problem(50)
        alone = bank(n, 1).run(phis, cumulants)
        b = bank(n, 2)
        b.run(phis, cumulants)  # libgomp's workers exist now
        pid = os.fork()
        if pid == 0:
            # A child may still ask for threads (it keeps the count, and runs on one thread).
            two, three = bank(n, 2), bank(n, 3)
            ok = all(np.array_equal(c.run(phis, cumulants), alone) for c in (two, three)) and two.threads == 2
            os._exit(0 if ok else 3)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            finished, status = os.waitpid(pid, os.WNOHANG)
            if finished:
                break
            time.sleep(0.05)
        else:
            os.kill(pid, 9)
            print("the child hung"); sys.exit(1)
        assert os.waitstatus_to_exitcode(status) == 0, status
        b.run(phis, cumulants)  # the parent keeps its threads
        print("ok")
    """)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout + done.stderr


# 16. A thread count that cannot be had.

@threaded
@pytest.mark.skipif(UNDER_ASAN, reason="AddressSanitizer needs more address space than the limit leaves")
def test_a_thread_count_that_cannot_be_had_is_a_value_error() -> None:
    done = run_bounded("""
        import resource
        n, phis, cumulants = problem(20)
        b = bank(n, 2)
        b.run(phis, cumulants)
        before = b.save_state()
        # What this process has, and 256 MB more: not enough for 255 more threads' stacks.
        size = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmSize:"))
        limit = (size << 10) + (256 << 20)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        try:
            b.threads = 256
        except ValueError as e:
            print("refused:", e)
        assert b.threads == 2 and b.save_state() == before
        b.run(phis, cumulants)  # the bank still works, on its two threads
        print("ok")
    """)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.splitlines()[-1] == "ok"
    assert "256 threads cannot be started" in done.stdout, done.stdout


# 17. Ctrl-C during a long batch.

INTERRUPTED = """
import json, signal, threading

def interrupt_after(seconds):
    sent = {}
    def send():
        sent["at"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(seconds, send).start()
    return sent

def interrupted(call, steps):
    sent = interrupt_after(0.5)
    try:
        call()
    except KeyboardInterrupt as e:
        latency = time.perf_counter() - sent["at"]
        return {"latency": latency, "applied": e.steps_applied, "rows": len(np.asarray(e.partial_result)),
                "steps": steps}
    raise AssertionError("the batch ended without KeyboardInterrupt")

n, phis, cumulants = problem(200)
b = bank(n, 1)
start = time.perf_counter()
b.run(phis, cumulants)
per_step = (time.perf_counter() - start) / 200
steps = min(200_000, int(4.0 / per_step))  # a batch of about 4 s
n, phis, cumulants = problem(steps)
report = {}

b = bank(n, 1)
b.run(phis[:3], cumulants[:2])
report["bank"] = interrupted(lambda: b.run(phis, cumulants), steps)
report["bank"]["bank_steps"] = b.steps - 2
# The bank stopped at a step boundary: the same state as a bank that ran those steps.
applied = report["bank"]["applied"]
same = bank(n, 1)
same.run(phis[:3], cumulants[:2])
same.run(phis[:applied + 1], cumulants[:applied])
report["bank"]["same_state"] = same.save_state() == b.save_state()
print(json.dumps(report))
"""


def test_ctrl_c_stops_a_long_bank_run_at_a_step_boundary_within_100_ms() -> None:
    done = run_bounded(INTERRUPTED, timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    r = json.loads(done.stdout.splitlines()[-1])["bank"]
    assert r["latency"] < 0.3, r  # 50 ms between checks and a step; slack for a loaded machine
    assert 0 < r["applied"] < r["steps"], r
    assert r["rows"] == r["applied"] == r["bank_steps"], r
    assert r["same_state"], r


def test_ctrl_c_stops_a_long_pipeline_run_and_horde_run() -> None:
    done = run_bounded("""
        import signal, threading
        coder = nx.TileCoder([(-2.0, 2.0)] * 2, [nx.strip(40, 8, [0, 1]), nx.joint(20, 8, [(0, 1)])], seed=1)
        horde = nx.Horde(2, coder.dimension)
        for gvf in range(600):  # a batch of about 8 s here
            horde.add_sensor(gvf % 2, gamma=0.9, lambda_=0.8)
        x = np.sin(np.arange(400_001)[:, None] * np.array([[0.01, 0.013]])) * 2
        out = {}
        phis = coder.encode_batch(x)
        for name in ("pipeline", "horde"):
            # A signal that lands before the batch is in C++ (the Python around it is slow under ASan) is a
            # plain KeyboardInterrupt: then the same batch again, with the signal later.
            for delay in (0.5, 2.0, 6.0):
                if name == "pipeline":
                    p = nx.Pipeline(coder, horde, alpha=0.01)
                    p.start(x[0])
                    call, steps = (lambda: p.run(x[1:], record=[0])), (lambda: p.steps)
                else:
                    b = horde.make_bank(np.float32, alpha=0.01)
                    call, steps = (lambda: horde.run(b, x, phis, record=[0])), (lambda: b.steps)
                sent = {}
                def send():
                    sent["at"] = time.perf_counter()
                    os.kill(os.getpid(), signal.SIGINT)
                threading.Timer(delay, send).start()
                try:
                    call()
                    out[name] = "the batch ran to its end"
                except KeyboardInterrupt as e:
                    if not hasattr(e, "steps_applied"):
                        continue
                    out[name] = [time.perf_counter() - sent["at"], e.steps_applied, steps(), len(e.partial_result)]
                break
        print(out)
    """, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    out = eval(done.stdout.splitlines()[-1])
    for name in ("pipeline", "horde"):
        latency, applied, steps, rows = out[name]
        assert latency < 0.3 and 0 < applied < 400_000 and rows == applied, (name, out[name])
        assert steps == applied, (name, out[name])


def test_ctrl_c_stops_a_long_pen_simulator_run() -> None:
    done = run_bounded("""
        import signal, threading
        sim = nx.critterbot.PenSimulator(4)
        sent = {}
        def send():
            sent["at"] = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)
        threading.Timer(0.3, send).start()
        try:
            sim.run(1_000_000, behaviour=True)  # 2.5 s here
            out = "the batch ran to its end"
        except KeyboardInterrupt as e:
            out = [time.perf_counter() - sent["at"], e.steps_applied, sim.steps, [len(a) for a in e.partial_result]]
        # The simulator stopped at a step boundary: a fresh one that runs those steps is in the same state.
        same = nx.critterbot.PenSimulator(4)
        same.run(out[1])
        print([out, same.save_state() == sim.save_state()])
    """, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    (latency, applied, steps, rows), same_state = eval(done.stdout.splitlines()[-1])
    assert latency < 0.3 and 0 < applied < 1_000_000 and steps == applied and rows == [applied] * 4, done.stdout
    assert same_state


def test_run_without_a_signal_returns_its_whole_result() -> None:
    bank = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05)
    result = bank.run_with_td_errors(PHIS, CUMULANTS)
    assert result.predictions.shape == result.td_errors.shape == (len(CUMULANTS), len(GROUP_OF))
    assert bank.steps == len(CUMULANTS)


# 18. Size and range holes.

def pickled_state(bank: Any) -> list[Any]:
    return list(bank.__getstate__())


def unpickle(bank_class: Any, state: list[Any]) -> Any:
    made = bank_class.__new__(bank_class)
    made.__setstate__(tuple(state))
    return made


def test_a_forged_pickle_is_refused_before_it_allocates() -> None:
    """The configuration says n = 2^27 (4.5 GB of weights and traces) with a state of 2 KB: refused before
    any allocation, under a 2 GB address-space limit where the allocation would fail."""
    done = run_bounded("""
        import sys
        sys.path.insert(0, %r)
        from conftest import limit_memory
        limit_memory(2)
        b = nx.LearnerBank(40, [nx.TraceGroup(0.9, 0.8)], [0, 0, 0, 0], alpha=0.1)
        t = list(b.__getstate__())
        forged = list(t)
        forged[2] = 1 << 27
        state = bytearray(t[14])
        state[16:24] = (1 << 27).to_bytes(8, "little")  # the state's own configuration agrees
        forged[14] = bytes(state)
        for label, attempt in (("config", forged[:14] + [t[14]]), ("size", forged)):
            made = type(b).__new__(type(b))
            try:
                made.__setstate__(tuple(attempt))
                print(label, "accepted")
            except ValueError as e:
                print(label, "ValueError", e)
            except MemoryError as e:
                print(label, "MemoryError", e)
    """ % os.path.dirname(__file__), timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("config ValueError") and "other features" in lines[0], lines
    assert lines[1].startswith("size ValueError") and "cannot hold the weights and traces of 4 GVFs over 134217728 " \
        "features" in lines[1], lines


def test_a_pickle_still_round_trips() -> None:
    bank = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, learner="gtd", beta=0.01)
    bank.run(PHIS, CUMULANTS)
    copy = pickle.loads(pickle.dumps(bank))
    assert copy.save_state() == bank.save_state()
    truncated = pickled_state(bank)
    truncated[14] = truncated[14][:200]
    with pytest.raises(ValueError, match="cannot hold the weights"):
        unpickle(type(bank), truncated)


longdouble_is_wider = pytest.mark.skipif(bool(np.finfo(np.longdouble).max <= np.finfo(np.float64).max),
                                         reason="long double is double on this platform")


@longdouble_is_wider
@pytest.mark.parametrize("dtype, name", [(np.float32, "float32"), (np.float64, "float64")])
def test_a_long_double_too_large_for_the_bank_is_named(dtype: type, name: str) -> None:
    bank = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, dtype=dtype)
    bank.run(PHIS[:5], CUMULANTS[:4])
    before = bank.save_state()
    huge = np.array([0.5, np.longdouble("1e400"), 0.5], dtype=np.longdouble)
    with pytest.raises(ValueError, match=rf"cumulants: 1e\+400 at index 1 is too large for {name}"):
        bank.step(PHIS[5], PHIS[6], huge)
    batch = CUMULANTS[5:8].astype(np.longdouble)
    batch[2, 0] = np.longdouble("-1e400")
    with pytest.raises(ValueError, match=rf"cumulants: -1e\+400 at index \(2, 0\) is too large for {name}"):
        bank.run(PHIS[5:9], batch)
    for bad in (np.inf, np.nan):
        with pytest.raises(ValueError, match="not finite"):
            bank.step(PHIS[5], PHIS[6], np.array([0.5, bad, 0.5], dtype=np.longdouble))
    assert bank.save_state() == before
    bank.step(PHIS[5], PHIS[6], CUMULANTS[5].astype(np.longdouble))  # in range: taken
    assert bank.steps == 5


@pytest.mark.parametrize("learner", ["td", "gtd"])
def test_a_step_size_too_large_for_float32_is_refused(learner: str) -> None:
    beta = 0.01 if learner == "gtd" else None
    with pytest.raises(ValueError, match=r"alpha 1e\+39 is too large for a float32 bank"):
        nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=1e39, beta=beta, learner=learner, dtype=np.float32)
    if learner == "gtd":
        with pytest.raises(ValueError, match=r"beta 1e\+39 is too large for a float32 bank"):
            nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.1, beta=1e39, learner=learner, dtype=np.float32)
    for alpha in (np.inf, np.nan):
        with pytest.raises(ValueError, match="alpha must be finite"):
            nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=alpha, beta=beta, learner=learner, dtype=np.float32)
    # float64 holds 1e39, and float32 its own largest value
    nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=1e39, beta=beta, learner=learner, dtype=np.float64)
    nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=float(np.finfo(np.float32).max), beta=beta, learner=learner,
                   dtype=np.float32)


def test_a_pipeline_refuses_a_step_size_too_large_for_float32() -> None:
    coder = nx.TileCoder([(0.0, 1.0)], [nx.strip(4, 2, [0])], seed=1)
    horde = nx.Horde(1, coder.dimension)
    horde.add_sensor(0, gamma=0.9, lambda_=0.8)
    with pytest.raises(ValueError, match=r"alpha 1e\+39 is too large for a float32 bank"):
        nx.Pipeline(coder, horde, alpha=1e39, dtype=np.float32)
