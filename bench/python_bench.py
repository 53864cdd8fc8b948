"""The cost of using nexting from Python, on the paper's workload (2161 GVFs, n = 6065, 457 active, float32,
one thread), against the C++ bank measured in the same run.

    PYTHONPATH=build/python-site python3 bench/python_bench.py [--steps 3000] [--repeats 5] [--cpp build/bench/bench_bank]

Prints the median time per step of each way to drive the bank, and its ratio to the C++ bank.
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import nexting as nx

cb = nx.critterbot


def median_us_per_step(f, steps, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append((time.perf_counter() - start) / steps * 1e6)
    return statistics.median(times)


def cpp_bank_us(program):
    if not pathlib.Path(program).exists():
        return None
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([program, "--benchmark_filter=^bank/float/2160/1/", "--benchmark_repetitions=5",
                        "--benchmark_report_aggregates_only=true", "--benchmark_out_format=json",
                        f"--benchmark_out={out.name}"], check=True, capture_output=True)
        data = json.loads(pathlib.Path(out.name).read_text())
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
            return b["real_time"] * scale
    return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cpp", default=str(pathlib.Path(__file__).resolve().parents[1] / "build/bench/bench_bank"))
    args = parser.parse_args()
    steps = args.steps

    sim = cb.PenSimulator(1)
    raw = np.vstack([sim.sensors, sim.run(steps)[0]])
    unit = cb.normalise(raw)
    coder = cb.tile_coder(1)
    horde = cb.paper_horde(cb.choose_feature_targets(coder.dimension, 1))
    phis = coder.encode_batch(raw)
    cumulants, gammas = horde.cumulants(unit, phis)
    cumulants, gammas = cumulants.astype(np.float32), gammas.astype(np.float32)

    def fresh():  # a new bank per repeat (about 3 us/step of the figures below: zeroing 52 MB)
        return horde.make_bank(alpha=cb.paper_alpha)

    def horde_run():
        horde.run(fresh(), unit, phis, record=[cb.sensor_gvf(10, 3)])

    def bank_run():
        fresh().run(phis, cumulants, gammas, record=[cb.sensor_gvf(10, 3)])

    def python_loop():
        bank = fresh()
        for t in range(steps):
            bank.step(phis[t], phis[t + 1], cumulants[t], gammas[t])

    # Learning curves of the 2161 GVFs, batched and one step per call (the paper's 3000-step window).
    predictions = horde.run(fresh(), unit, phis).astype(np.float64)
    curve_cumulants, curve_gammas = horde.cumulants(unit, phis)
    discounts = nx.eval.discounts_for(horde.trace_groups, 0.9875)
    low, high = curve_cumulants.min(axis=0), curve_cumulants.max(axis=0)
    ranges = np.stack([low, np.where(high > low, high, low + 1.0)], axis=1)

    def new_curve():
        return nx.eval.LearningCurve(discounts, horde.group_of, ranges=ranges)

    def curve_batched():
        new_curve().run(predictions, curve_cumulants, curve_gammas)

    def curve_stepped():
        c = new_curve()
        for t in range(steps):
            c.run(predictions[t], curve_cumulants[t], curve_gammas[t])

    rows = [
        ("Horde.run (cumulants, gammas and TD(lambda) in C++)", median_us_per_step(horde_run, steps, args.repeats)),
        ("LearnerBank.run (precomputed T x P cumulants)", median_us_per_step(bank_run, steps, args.repeats)),
        ("Python loop of LearnerBank.step", median_us_per_step(python_loop, steps, args.repeats)),
        ("TileCoder.encode_batch", median_us_per_step(lambda: coder.encode_batch(raw[1:]), steps, args.repeats)),
        ("PenSimulator.run", median_us_per_step(lambda: cb.PenSimulator(2).run(steps), steps, args.repeats)),
        ("LearningCurve.run, T steps in one call", median_us_per_step(curve_batched, steps, args.repeats)),
        ("LearningCurve.run, one step per call", median_us_per_step(curve_stepped, steps, args.repeats)),
    ]
    cpp = cpp_bank_us(args.cpp)
    print(f"{horde!r}, {steps} steps, median of {args.repeats}")
    for name, us in rows:
        drives_the_bank = "Bank" in name or "Horde" in name
        ratio = f"  {us / cpp:5.2f} x the C++ bank" if cpp and drives_the_bank else ""
        print(f"  {name:<55} {us:9.1f} us/step{ratio}")
    if cpp:
        print(f"  {'C++ bench_bank bank/float/2160/1 (median)':<55} {cpp:9.1f} us/step")


if __name__ == "__main__":
    main()
