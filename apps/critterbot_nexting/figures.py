#!/usr/bin/env python3
"""The paper's figures 2-5 from a critterbot_nexting run folder, as PNG files in that folder.

    python3 apps/critterbot_nexting/figures.py RUN_FOLDER
    python3 apps/critterbot_nexting/figures.py RUN_FOLDER --off-policy

It reads RUN_FOLDER/analysis/*.npy, written by critterbot_nexting's analysis (see docs/experiment.md),
and writes fig2_light_returns.png, fig3_light_onsets.png, fig4_learning_curves.png and
fig5_power.png. With --off-policy it reads RUN_FOLDER/off_policy/*.npy (critterbot_nexting --off-policy)
and writes off_policy/off_policy_learning_curves.png and off_policy/off_policy_light.png. Times are in
seconds of robot time (one step is 100 ms)."""
import json
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STEP = 0.1  # seconds per step


def load(folder, name):
    return np.load(os.path.join(folder, "analysis", name))


def loop_onsets(light, saturated=0.99, min_gap=200):
    """Steps where Light0 rises into saturation, at least min_gap steps after the previous onset."""
    above = light >= saturated
    rises = np.flatnonzero(above[1:] & ~above[:-1]) + 1
    onsets, last = [], -min_gap
    for r in rises:
        if r - last >= min_gap:
            onsets.append(r)
            last = r
    return np.array(onsets, dtype=int)


def figure2(folder, light, returns, predictions, onsets):
    """Returns at 2 s and 8 s over three trips round the pen; then TD(λ) and optimal 8-s predictions."""
    defined = np.flatnonzero(np.isfinite(returns[:, 1]))
    usable = onsets[(onsets > 50) & (onsets + 1300 < defined[-1])] if len(defined) else onsets[:0]
    start = (usable[-4] if len(usable) >= 4 else usable[0] if len(usable) else 0) - 50
    stop = start + 1250
    t = np.arange(start, stop) * STEP
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), dpi=120, sharey=True)
    ax = axes[0]
    ax.plot(t, light[start:stop], color="black", lw=1, label="Light0 (normalised)")
    ax.plot(t, returns[start:stop, 0] * (1 - 0.95), label="2-s return × (1−γ)")
    ax.plot(t, returns[start:stop, 1] * (1 - 0.9875), label="8-s return × (1−γ)")
    ax.set_title("Light sensor and its returns")
    ax = axes[1]
    ax.plot(t, returns[start:stop, 1] * (1 - 0.9875), color="tab:green", label="8-s return")
    ax.plot(t, predictions[start:stop, 0] * (1 - 0.9875), color="tab:blue", label="TD(λ) prediction")
    ax.plot(t, predictions[start:stop, 1] * (1 - 0.9875), color="tab:red", ls="--", label="offline-optimal prediction")
    ax.set_title("8-s predictions against the return")
    for ax in axes:
        ax.set_xlabel("time (s)")
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("light, normalised (× (1−γ) for returns)")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig2_light_returns.png"))
    plt.close(fig)


def figure3(folder, light, returns, predictions, onsets, before=150, after=150):
    """The average over loops, aligned on the onset of light saturation."""
    defined = np.isfinite(returns[:, 1])
    keep = [o for o in onsets if o - before >= 0 and o + after < len(light) and defined[o - before:o + after].all()]
    offsets = np.arange(-before, after)
    fig, ax = plt.subplots(figsize=(6.5, 4), dpi=120)
    if keep:
        idx = np.array(keep)[:, None] + offsets[None, :]
        scale = 1 - 0.9875
        ax.plot(offsets * STEP, light[idx].mean(0), color="black", lw=1, label="Light0")
        ax.plot(offsets * STEP, returns[idx, 1].mean(0) * scale, color="tab:green", label="8-s return")
        ax.plot(offsets * STEP, predictions[idx, 0].mean(0) * scale, color="tab:blue", label="TD(λ) prediction")
        ax.plot(offsets * STEP, predictions[idx, 1].mean(0) * scale, color="tab:red", ls="--",
                label="offline-optimal prediction")
    ax.axvline(0, color="gray", lw=0.8)
    ax.set_title(f"Average over {len(keep)} loops, aligned on light saturation")
    ax.set_xlabel("time from the onset of saturation (s)")
    ax.set_ylabel("normalised light (returns × (1−γ))")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig3_light_onsets.png"))
    plt.close(fig)
    return len(keep)


def figure4(folder, curve_steps, light_curves, all_curves, names):
    """Left: learning curves of the 8-s light prediction; right: a sample of the TD(λ) curves."""
    minutes = curve_steps * STEP / 60
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), dpi=120)
    ax = axes[0]
    for k, name in enumerate(names):
        ax.plot(minutes, light_curves[:, k], marker="o", ms=3, label=name)
    ax.set_title("8-s Light0 prediction")
    ax.set_ylabel("RMSE × (1−γ)")
    ax = axes[1]
    rng = np.random.default_rng(0)
    finite = np.flatnonzero(np.isfinite(all_curves).all(0))
    sample = rng.choice(finite, size=min(60, len(finite)), replace=False) if len(finite) else []
    for i in sample:
        ax.plot(minutes, all_curves[:, i], lw=0.7, alpha=0.6)
    ax.set_title(f"A sample of {len(sample)} of the {all_curves.shape[1]} TD(λ) predictions")
    for ax in axes:
        ax.set_xlabel("robot time (minutes)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig4_learning_curves.png"))
    plt.close(fig)


def figure5(folder, power, onsets):
    """The state-dependent-γ power prediction against its return."""
    r, gamma, ret, td, opt = power.T
    defined = np.flatnonzero(np.isfinite(ret))
    usable = onsets[onsets + 900 < (defined[-1] if len(defined) else 0)]
    start = (usable[-3] if len(usable) >= 3 else 0) - 100
    stop = start + 900
    t = np.arange(start, stop) * STEP
    fig, ax = plt.subplots(figsize=(9, 3.6), dpi=120)
    ax.plot(t, r[start:stop], color="gray", lw=0.8, label="power (cumulant)")
    ax.plot(t, ret[start:stop], color="tab:green", label="return (γ = 0.1 at saturated light, else 0.95)")
    ax.plot(t, td[start:stop], color="tab:blue", label="TD(λ) prediction")
    if np.isfinite(opt).any():
        ax.plot(t, opt[start:stop], color="tab:red", ls="--", label="offline-optimal prediction")
    saturated = gamma[start:stop] < 0.5
    ax.fill_between(t, 0, 1, where=saturated, transform=ax.get_xaxis_transform(), color="gold", alpha=0.3,
                    label="light saturated")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("motor power (units of one motor's maximum)")
    ax.set_title("Power until the light saturates or about 2 s pass")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig5_power.png"))
    plt.close(fig)


# The off-policy Horde's layout (apps/critterbot_nexting/off_policy.hpp): GVF i is policy i // 28,
# gamma (i // 14) % 2, sensor i % 14 (Light0-3, then IRDistance0-9).
OFF_POLICIES = ["no exploration", "explore 10%", "explore 15%"]
OFF_GAMMAS = [0.8, 0.95]
OFF_LEARNERS = [("gtd", "GTD(λ)"), ("tdc", "TDC"), ("td", "off-policy TD(λ)")]


def off_policy_figures(folder):
    """Learning curves of the three learners against the Monte Carlo truth, and one question's predictions
    beside its truth."""
    data = os.path.join(folder, "off_policy")
    times = np.load(os.path.join(data, "times.npy")) * STEP / 60.0  # minutes
    truth, se = np.load(os.path.join(data, "truth.npy")), np.load(os.path.join(data, "truth_se.npy"))
    p = truth.shape[1]
    scale = np.array([1.0 - OFF_GAMMAS[(i // 14) % 2] for i in range(p)])
    window = max(1, len(times) // 20)
    kernel = np.ones(window) / window

    def smooth(x):  # a moving mean over `window` samples, with no padding at the ends
        return np.convolve(x, kernel, mode="valid")

    smooth_times = smooth(times)

    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    for name, label in OFF_LEARNERS:
        v = np.load(os.path.join(data, f"{name}.npy"))
        per_sample = np.sqrt(np.nanmean(((v - truth) * scale) ** 2, axis=1))
        ax.plot(smooth_times, smooth(per_sample), label=label)
    constant = np.sqrt(np.mean(((truth - truth.mean(axis=0)) * scale) ** 2, axis=1))
    ax.plot(smooth_times, smooth(constant), "k--", label="best constant (mean of the truth)")
    ax.set_xlabel("time (minutes)")
    ax.set_ylabel("normalised RMSE against the truth")
    ax.set_title("Off-policy Horde: 84 light and IR-distance questions under 3 target policies")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(data, "off_policy_learning_curves.png"))
    plt.close(fig)

    i = 2 * 28 + 14 + 0  # Light0 at gamma 0.95 under "explore 15%"
    last = slice(max(0, len(times) - 120), len(times))
    fig, ax = plt.subplots(figsize=(9, 4), dpi=110)
    ax.errorbar(times[last], truth[last, i], yerr=2 * se[last, i], fmt="k.", ms=4, lw=0.8,
                label="Monte Carlo truth (± 2 standard errors)")
    for (name, label), marker in zip(OFF_LEARNERS, ["o", "s", "^"]):  # samples, not a series: no lines
        v = np.load(os.path.join(data, f"{name}.npy"))
        ax.plot(times[last], v[last, i], marker, ms=4, mfc="none", label=label)
    ax.set_xlabel("time (minutes)")
    ax.set_ylabel("value of Light0, gamma 0.95")
    ax.set_title("Light0 at gamma 0.95 if the robot explored 15%: predictions beside the truth")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(data, "off_policy_light.png"))
    plt.close(fig)
    print(f"off-policy figures written to {data}")


def main():
    if len(sys.argv) == 3 and sys.argv[2] == "--off-policy":
        off_policy_figures(sys.argv[1])
        return
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    light = load(folder, "light0.npy")
    returns = load(folder, "light0_returns.npy")
    predictions = load(folder, "light0_8s_predictions.npy")
    onsets = loop_onsets(light)
    figure2(folder, light, returns, predictions, onsets)
    loops = figure3(folder, light, returns, predictions, onsets)
    with open(os.path.join(folder, "analysis", "light0_8s_curve_names.json")) as f:
        names = json.load(f)
    figure4(folder, load(folder, "curve_steps.npy"), load(folder, "light0_8s_curves.npy"),
            load(folder, "curves_tdlambda.npy"), names)
    figure5(folder, load(folder, "power_series.npy"), onsets)
    print(f"figures written to {folder} ({len(onsets)} saturation onsets, {loops} loops averaged in fig. 3)")


if __name__ == "__main__":
    main()
