"""Plots the CSV files of bench/drift (one per learner) as one figure: the worst error per block of the
change-following bank and of the full pass, against the double bank.

    python3 bench/plot_drift.py OUT.png build/bench/drift_td.csv build/bench/drift_gtd.csv ...

Each file's learner is taken from its name (drift_<learner>.csv).
"""

import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_drift: {path} has no rows")
    return {key: [float(row[key]) for row in rows] for key in rows[0]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the PNG to write")
    parser.add_argument("csv", nargs="+", help="drift CSV files, drift_<learner>.csv")
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for path in args.csv:
        learner = pathlib.Path(path).stem.removeprefix("drift_")
        data = read(path)
        (line,) = ax.semilogy(data["step"], data["following_max"], label=f"{learner}, change-following")
        ax.semilogy(data["step"], data["full_max"], linestyle=":", color=line.get_color(), label=f"{learner}, full pass")
    ax.set_xlabel("step")
    ax.set_ylabel("worst |v - v_double| (1 - gamma) per block")
    ax.set_title("float banks against a double bank (pen simulator, 216 GVFs)")
    ax.legend(fontsize=6, ncol=2)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out)


if __name__ == "__main__":
    main()
