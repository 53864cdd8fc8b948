"""A/B of every learner's step between two builds of bench_bank, run in turns on the same machine.

    python3 bench/learner_ab.py --a OLD/bench/bench_bank --b NEW/bench/bench_bank [--rounds 3]

Each round runs A then B over the benchmarks that step each learner at the paper's size beside TD(lambda)
(learner_vs_td/, learner_vs_td_full_pass/) and against its own full pass (learner_following_vs_full/),
so that the machine's drift falls on both. It prints, per learner and scheme, the median over the rounds
of each build's per-step median and their ratio B/A; a ratio above --limit is a miss, and the exit status
is 1 if there is one. Learners that only one build has are listed and skipped.
"""

import argparse
import json
import statistics
import subprocess
import sys

# The names of older builds' benchmarks (the learner's C++ type) as the list's names.
OLD_NAMES = {"td_lambda": "td", "replacing_td_lambda": "replacing_td", "true_online_td_lambda": "true_online_td",
             "gtd_lambda": "gtd"}
FILTER = "^(learner_vs_td|learner_vs_td_full_pass|learner_following_vs_full)/"


def run(binary: str) -> dict[tuple[str, str], float]:
    out = subprocess.run([binary, f"--benchmark_filter={FILTER}", "--benchmark_format=json"], check=True,
                         capture_output=True, text=True).stdout
    steps: dict[tuple[str, str], float] = {}
    for b in json.loads(out)["benchmarks"]:
        family, learner = b["run_name"].split("/")[:2]
        learner = OLD_NAMES.get(learner, learner)
        if family == "learner_following_vs_full":
            steps[(learner, "following")] = b["following_p50_us"]
            steps[(learner, "full pass")] = b["full_p50_us"]
        else:
            scheme = "following" if family == "learner_vs_td" else "full pass"
            steps[(learner, scheme + " beside td")] = b["learner_p50_us"]
            steps[("td", scheme + " beside " + learner)] = b["td_p50_us"]
    return steps


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--a", required=True, help="the baseline's bench_bank")
    parser.add_argument("--b", required=True, help="the build under test's bench_bank")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--limit", type=float, default=1.02, help="the largest B/A ratio that is not a miss")
    args = parser.parse_args()
    a_runs, b_runs = [], []
    for k in range(args.rounds):
        a_runs.append(run(args.a))
        b_runs.append(run(args.b))
        print(f"round {k + 1} of {args.rounds} done", file=sys.stderr)
    keys = sorted(set(a_runs[0]) & set(b_runs[0]))
    for only in sorted(set(a_runs[0]) ^ set(b_runs[0])):
        print(f"  only in one build: {only[0]} ({only[1]})")
    misses = []
    print(f"{'learner':16s} {'step':28s} {'A p50 us':>9s} {'B p50 us':>9s} {'B/A':>6s}")
    for key in keys:
        a = statistics.median(r[key] for r in a_runs)
        b = statistics.median(r[key] for r in b_runs)
        ok = b / a <= args.limit
        print(f"{key[0]:16s} {key[1]:28s} {a:9.1f} {b:9.1f} {b / a:6.3f}{'' if ok else '  MISSED'}")
        if not ok:
            misses.append(f"{key[0]} ({key[1]}): {b / a:.3f}")
    if misses:
        print("missed the limit of", args.limit, ":", "; ".join(misses))
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
