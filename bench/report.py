#!/usr/bin/env python3
"""Prints the benchmark figures and their ratios from Google Benchmark JSON, and plots time per step
against the number of GVFs.

    python3 bench/report.py build/bench/bench_bank.json build/bench/bench_memory.json [--plot FILE]

Every figure is the median over the repetitions of one run of the benchmarks (make bench)."""
import argparse
import json
import sys


def load(paths):
    rows, context = {}, None
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        context = context or data["context"]
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            rows[b["run_name"]] = b
    return rows, context


def us(b):
    """Real time per iteration in microseconds."""
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    return b["real_time"] * scale


def arg(b, k):
    """The k-th part of a benchmark's name, as an integer argument (bank_active/float/57/5 -> 57 for k = 2)."""
    return int(b["run_name"].split("/")[k])


def find(rows, prefix):
    return [b for name, b in rows.items() if name.startswith(prefix)]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("json", nargs="+")
    parser.add_argument("--plot", help="write a PNG of time per step against P")
    args = parser.parse_args()
    rows, context = load(args.json)

    print(f"machine: {context.get('num_cpus')} CPUs at {context.get('mhz_per_cpu')} MHz, "
          f"caches {[c['size'] // 1024 for c in context.get('caches', [])]} KiB; {context.get('date')}")
    print("\nOne step at the paper's size (2160 GVFs, n = 6065, 457 active), median of the repetitions:")
    print(f"  {'kernel':34s} {'time/step':>11s} {'p50':>9s} {'p99':>9s}")
    for name in sorted(rows):
        if name.split("/")[0] in ("bank", "bound", "bound_gradient", "textbook"):
            b = rows[name]
            print(f"  {name:34s} {us(b):9.0f}us {b.get('p50_us', 0):7.0f}us {b.get('p99_us', 0):7.0f}us")

    def get(name):
        matches = [b for n, b in rows.items() if n.startswith(name)]
        return us(matches[0]) if matches else None

    bank, bound, textbook = get("bank/float/2160/1/"), get("bound/float"), get("textbook/float")
    failed = []
    if bank and bound and textbook:
        print("\nTargets (float, one thread):")
        checks = [(f"bank / lower bound = {bank / bound:.2f} (target <= 1.5)", bank / bound <= 1.5),
                  (f"textbook / bank = {textbook / bank:.1f}x faster (target >= 25)", textbook / bank >= 25),
                  (f"step time = {bank:.0f} us (target well under 1000 us)", bank < 1000)]
        bank_double, textbook_double = get("bank/double/2160/1/"), get("textbook/double")
        if bank_double and textbook_double:
            print(f"  (double: {bank_double:.0f} us per step, {textbook_double / bank_double:.1f}x faster than "
                  f"its textbook)")
        memory = find(rows, "paper_process")
        if memory:
            rss = memory[0]["peak_rss_mb"]
            checks.append((f"peak RSS of the paper-size process = {rss:.1f} MB (target <= 64)", rss <= 64))
        for text, ok in checks:
            print(f"  [{'ok' if ok else 'MISSED'}] {text}")
            if not ok:
                failed.append(text)

    scale = sorted(find(rows, "bank_scale/"), key=lambda b: b["gvfs"])
    if scale:
        print("\nScale sweep (float, n = 6065, 457 active, two threads):")
        print(f"  {'GVFs':>8s} {'time/step':>11s} {'p50':>10s} {'p99':>10s} {'p99/p50':>8s}  10 Hz")
        for b in scale:
            p50, p99 = b["p50_us"] / 1e3, b["p99_us"] / 1e3
            print(f"  {int(b['gvfs']):8d} {us(b) / 1e3:9.2f}ms {p50:8.2f}ms {p99:8.2f}ms {p99 / p50:8.2f}  "
                  f"{'yes' if p99 <= 100 else 'no'}")
            if int(b["gvfs"]) == 100000 and int(b["threads"]) == 2:
                ok = p50 <= 100 and p99 <= 2 * p50
                print(f"  [{'ok' if ok else 'MISSED'}] {int(b['gvfs']):,} GVFs: median {p50:.1f} ms <= 100 ms, "
                      f"p99 {p99:.1f} ms <= 2x median")
                if not ok:
                    failed.append(f"{int(b['gvfs']):,} GVFs at 10 Hz")
        if len(scale) > 1:
            a, b = scale[0], scale[-1]
            print(f"  cost per GVF per step: {us(a) / a['gvfs'] * 1e3:.2f} ns at {int(a['gvfs'])}, "
                  f"{us(b) / b['gvfs'] * 1e3:.2f} ns at {int(b['gvfs'])}")

    for b in find(rows, "bank_10hz/"):
        p50, p99 = b["p50_us"] / 1e3, b["p99_us"] / 1e3
        ok = p50 <= 100 and p99 <= 2 * p50
        print(f"  [{'ok' if ok else 'MISSED'}] {int(b['gvfs']):,} GVFs, {int(b['threads'])} threads (bank_10hz, about "
              f"600 steps a repetition): median {p50:.1f} ms <= 100 ms, p99 {p99:.1f} ms <= 2x median ({p99 / p50:.2f}x)")
        if not ok:
            failed.append(f"{int(b['gvfs']):,} GVFs at 10 Hz")

    active = find(rows, "bank_active/")
    if active:
        rates = sorted({arg(b, 3) for b in active})
        print("\nActive-count sweep (float, 2160 GVFs, one thread, synthetic streams): p50 per step in us, "
              "by the change rate asked for (each row's measured rate is within a rounding of it)")
        print("  " + f"{'active':>7s}" + "".join(f"{r:>9d}%" for r in rates))
        for count in sorted({int(b["active"]) for b in active}):
            cells = {arg(b, 3): b["p50_us"] for b in active if int(b["active"]) == count}
            print("  " + f"{count:7d}" + "".join(f"{cells.get(r, float('nan')):10.0f}" for r in rates))

    following = sorted(find(rows, "following_vs_full/"), key=lambda b: b["gvfs"])
    if following:
        print("\nThe change-following step against the full pass (float, simulator stream, alternating steps, "
              "per-step medians):")
        for b in following:
            ok = b["speedup"] >= b["target"]
            print(f"  [{'ok' if ok else 'MISSED'}] {int(b['gvfs']):7d} GVFs, {int(b['threads'])} threads, "
                  f"change rate {b['change_rate']:.1%}: following p50 {b['following_p50_us']:.0f} us, full pass "
                  f"p50 {b['full_p50_us']:.0f} us, {b['speedup']:.2f}x faster (target >= {b['target']})")
            if not ok:
                failed.append(f"change-following speed-up at {int(b['gvfs'])} GVFs")
    rated = sorted(find(rows, "following_change_rate/"), key=lambda b: arg(b, 2))
    bounds = {arg(b, 2): b for b in find(rows, "change_bound_rate/")}
    if rated:
        print("\n  at set change rates (2160 GVFs, one thread), with the lower bound (read-modify-write of the "
              "changed columns only):")
        for b in rated:
            bound = bounds.get(arg(b, 2))
            line = (f"  change rate {b['change_rate']:5.1%}: following p50 {b['following_p50_us']:6.0f} us, "
                    f"full pass p50 {b['full_p50_us']:6.0f} us, {b['speedup']:.2f}x")
            if bound:
                line += f"; bound p50 {bound['p50_us']:.0f} us, following / bound {b['following_p50_us'] / bound['p50_us']:.2f}"
            if b["target"] > 0:
                ok = b["speedup"] >= b["target"]
                line = f"[{'ok' if ok else 'MISSED'}] " + line.strip() + " (where everything changes: within 1.2x)"
                if not ok:
                    failed.append("change-following where everything changes")
            print("  " + line.strip())
    for name, b in rows.items():
        if not name.startswith("following_vs_bound/"):
            continue
        gvfs = name.split("/")[2]
        ok = b["ratio"] <= 1.5
        print(f"  [{'ok' if ok else 'MISSED'}] following / its lower bound at {gvfs} GVFs, 1 thread (simulator "
              f"stream, alternating steps): {b['following_p50_us']:.0f} / {b['bound_p50_us']:.0f} us = "
              f"{b['ratio']:.2f} (target <= 1.5)")
        if not ok:
            failed.append(f"change-following within 1.5x of its lower bound at {gvfs} GVFs")
        if "background_folds" in b:
            print(f"         per step: {b['visited_columns']:.0f} columns visited, {b['visit_folds']:.0f} folds in the "
                  f"visits and {b['background_folds']:.0f} in the background (each one group's slice of a column); "
                  f"{b['back_within_10']:.0%} of the features that leave are back within 10 steps, "
                  f"{b['back_within_100']:.0%} within 100")
    alone = {name.split("/")[0]: b for name, b in rows.items() if name.startswith(("bank/float/2160/1/", "bank_full_pass/float/2160/1/"))}
    if len(alone) == 2:
        f, full = alone["bank"]["p50_us"], alone["bank_full_pass"]["p50_us"]
        print(f"  each on its own (bank/ and bank_full_pass/, not alternating): following p50 {f:.0f} us, full pass "
              f"p50 {full:.0f} us, {full / f:.2f}x")

    composed = sorted(find(rows, "pipeline_vs_hand_wired/"), key=lambda b: b["run_name"])
    if composed:
        print("\nThe whole step through the pipeline against the same step wired by hand (alternating steps):")
        for b in composed:
            ratio = b["ratio"]
            ok = ratio <= 1.05
            print(f"  [{'ok' if ok else 'MISSED'}] {b['run_name'].split('/')[1]:6s}: pipeline p50 "
                  f"{b['pipeline_p50_us']:.0f} us, hand-wired p50 {b['hand_wired_p50_us']:.0f} us, "
                  f"ratio {ratio:.3f} (target <= 1.05: unchanged or better)")
            if not ok:
                failed.append(f"pipeline / hand-wired {b['run_name']}")

    for prefix, scheme in (("learner_vs_td/", "change-following steps"), ("learner_vs_td_full_pass/", "full passes")):
        learners = sorted(find(rows, prefix), key=lambda b: b["run_name"])
        if not learners:
            continue
        print(f"\nEvery learner beside TD(lambda), both with their {scheme}, float, one thread, on-policy "
              "(alternating steps, per-step medians):")
        for b in learners:
            ratio, target = b["ratio"], b["target"]
            ok = ratio <= target
            print(f"  [{'ok' if ok else 'MISSED'}] {b['run_name'].split('/')[1]:22s}: p50 {b['learner_p50_us']:.0f} us, "
                  f"TD(lambda) p50 {b['td_p50_us']:.0f} us, ratio {ratio:.2f} (target <= {target})")
            if not ok:
                failed.append(f"learner {b['run_name']}")
    own = sorted(find(rows, "learner_following_vs_full/"), key=lambda b: b["run_name"])
    if own:
        print("\nEach learner's change-following step against its own full pass (paper's size, float, one thread, "
              "simulator stream, alternating steps):")
        for b in own:
            print(f"  {b['run_name'].split('/')[1]:22s}: following p50 {b['following_p50_us']:.0f} us, full pass p50 "
                  f"{b['full_p50_us']:.0f} us, {b['speedup']:.2f}x faster (change rate {b['change_rate']:.1%})")
    if find(rows, "learner_vs_td"):
        bound_td, bound_gradient = get("bound/float"), get("bound_gradient/float")
        if bound_td and bound_gradient:
            print(f"  lower bounds: TD-family {bound_td:.0f} us (read phi_t+1, update phi_t), gradient-TD "
                  f"{bound_gradient:.0f} us (theta at phi_t and phi_t+1, w at phi_t): {bound_gradient / bound_td:.2f}x")

    for name in ("tile_coder/critterbot", "simulator/step"):
        b = rows.get(name)
        if b:
            print(f"\n{name}: {us(b):.2f} us" + ("  (target <= 20 us)" if "tile" in name else ""))

    if args.plot and scale:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
        p = [b["gvfs"] for b in scale]
        ax.loglog(p, [b["p50_us"] / 1e3 for b in scale], "o-", label="median step")
        ax.loglog(p, [b["p99_us"] / 1e3 for b in scale], "s--", label="p99 step")
        ax.axhline(100, color="gray", linestyle=":", label="100 ms (10 Hz)")
        ax.axhline(55, color="tab:red", linestyle=":", label="paper: 55 ms for 2160 GVFs")
        ax.set_xlabel("GVFs learned in parallel (P)")
        ax.set_ylabel("time per step (ms)")
        ax.set_title("nexting: one TD(λ) step, n = 6065, 457 active, float, 2 threads")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot)
        print(f"\nplot: {args.plot}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
