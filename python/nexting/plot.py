"""The paper's figures 2-5, from a critterbot_nexting run folder or from arrays.

    python -m nexting.plot RUN_FOLDER [--off-policy]
    python3 python/nexting/plot.py RUN_FOLDER [--off-policy]     (what critterbot_nexting runs)

Each ``fig*`` function returns a matplotlib ``Figure`` (not drawn through pyplot, so it neither needs a
display nor changes the caller's backend); ``run_figures(folder)`` writes the four PNG files of a run
folder from its ``analysis/*.npy``, and ``off_policy_figures(folder)`` those of ``--off-policy``. Times
are in seconds of robot time (one step is 100 ms). This module needs numpy and matplotlib only (the
``plot`` extra: ``pip install 'nexting[plot]'``), so the main job can run it by its path.
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    from matplotlib.figure import Figure
except ImportError as error:  # pragma: no cover - depends on the environment
    raise ImportError("nexting.plot needs matplotlib: pip install 'nexting[plot]' (or pip install matplotlib)") from error

__all__ = ["STEP", "loop_onsets", "aligned_loops", "fig2", "fig3", "fig4", "fig5", "run_figures", "off_policy_figures"]

#: Seconds per step.
STEP = 0.1
_GAMMA_2S, _GAMMA_8S = 0.95, 0.9875


def loop_onsets(light: ArrayLike, saturated: float = 0.99, min_gap: int = 200) -> NDArray[np.int64]:
    """Steps where Light0 (normalised) rises into saturation, at least ``min_gap`` steps after the last."""
    above = np.asarray(light) >= saturated
    rises = np.flatnonzero(above[1:] & ~above[:-1]) + 1
    onsets: list[int] = []
    last = -min_gap
    for r in rises:
        if r - last >= min_gap:
            onsets.append(int(r))
            last = int(r)
    return np.array(onsets, dtype=np.int64)


def _legend_below(ax: Any, ncol: int) -> None:
    """The legend under the axes, where it hides no data."""
    ax.legend(fontsize=8, ncol=ncol, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)


def fig2(light: ArrayLike, returns: ArrayLike, predictions: ArrayLike, onsets: ArrayLike | None = None) -> Figure:
    """Fig. 2: Light0 with its 2-s and 8-s returns over three trips round the pen, then the TD(λ) and the
    offline-optimal 8-s predictions against the return. ``returns``: T x 2 (2 s, 8 s; NaN where not
    defined); ``predictions``: T x 2 (TD(λ), optimal)."""
    light, returns, predictions = np.asarray(light), np.asarray(returns), np.asarray(predictions)
    onsets = loop_onsets(light) if onsets is None else np.asarray(onsets)
    defined = np.flatnonzero(np.isfinite(returns[:, 1]))
    usable = onsets[(onsets > 50) & (onsets + 1300 < defined[-1])] if len(defined) else onsets[:0]
    start = max(0, (usable[-4] if len(usable) >= 4 else usable[0] if len(usable) else 0) - 50)
    stop = start + 1250
    t = np.arange(start, min(stop, len(light))) * STEP
    span = slice(start, start + len(t))
    fig = Figure(figsize=(11, 4.2), dpi=120)
    axes = fig.subplots(1, 2, sharey=True)
    ax = axes[0]
    ax.plot(t, light[span], color="black", lw=1, label="Light0 (normalised)")
    ax.plot(t, returns[span, 0] * (1 - _GAMMA_2S), label="2-s return × (1−γ)")
    ax.plot(t, returns[span, 1] * (1 - _GAMMA_8S), label="8-s return × (1−γ)")
    ax.set_title("Light sensor and its returns")
    ax = axes[1]
    ax.plot(t, returns[span, 1] * (1 - _GAMMA_8S), color="tab:green", label="8-s return")
    ax.plot(t, predictions[span, 0] * (1 - _GAMMA_8S), color="tab:blue", label="TD(λ) prediction")
    ax.plot(t, predictions[span, 1] * (1 - _GAMMA_8S), color="tab:red", ls="--", label="offline-optimal prediction")
    ax.set_title("8-s predictions against the return (× (1−γ))")
    for ax in axes:
        ax.set_xlabel("time (s)")
        _legend_below(ax, 3)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("light, normalised (× (1−γ) for returns)")
    fig.tight_layout()
    return fig


def aligned_loops(light: ArrayLike, returns: ArrayLike, onsets: ArrayLike | None = None, before: int = 150,
                  after: int = 150) -> list[int]:
    """The saturation onsets that fig3 averages: those with ``before`` and ``after`` steps of defined
    8-s returns around them."""
    light, returns = np.asarray(light), np.asarray(returns)
    onsets = loop_onsets(light) if onsets is None else np.asarray(onsets)
    defined = np.isfinite(returns[:, 1])
    return [int(o) for o in onsets
            if o - before >= 0 and o + after < len(light) and defined[o - before:o + after].all()]


def fig3(light: ArrayLike, returns: ArrayLike, predictions: ArrayLike, onsets: ArrayLike | None = None,
         before: int = 150, after: int = 150) -> Figure:
    """Fig. 3: the average over the loops round the pen (``aligned_loops``), aligned on the onset of light
    saturation; the number of loops is in the title."""
    light, returns, predictions = np.asarray(light), np.asarray(returns), np.asarray(predictions)
    keep = aligned_loops(light, returns, onsets, before, after)
    offsets = np.arange(-before, after)
    fig = Figure(figsize=(6.5, 4.6), dpi=120)
    ax = fig.subplots()
    if keep:
        idx = np.array(keep)[:, None] + offsets[None, :]
        scale = 1 - _GAMMA_8S
        ax.plot(offsets * STEP, light[idx].mean(0), color="black", lw=1, label="Light0")
        ax.plot(offsets * STEP, returns[idx, 1].mean(0) * scale, color="tab:green", label="8-s return")
        ax.plot(offsets * STEP, predictions[idx, 0].mean(0) * scale, color="tab:blue", label="TD(λ) prediction")
        ax.plot(offsets * STEP, predictions[idx, 1].mean(0) * scale, color="tab:red", ls="--",
                label="offline-optimal prediction")
    ax.axvline(0, color="gray", lw=0.8)
    ax.set_title(f"Average over {len(keep)} loops, aligned on light saturation")
    ax.set_xlabel("time from the onset of saturation (s)")
    ax.set_ylabel("normalised light (returns × (1−γ))")
    if keep:
        _legend_below(ax, 2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def fig4(curve_steps: ArrayLike, light_curves: ArrayLike, all_curves: ArrayLike, names: Sequence[str],
         sample: int = 60, seed: int = 0) -> Figure:
    """Fig. 4: left, the learning curves of the 8-s Light0 prediction (one column of ``light_curves`` per
    name: TD(λ), the optimum, TD(0), TD(1), bias-only); right, ``sample`` of the TD(λ) curves
    (``all_curves``, windows x P). Each point is a 5-minute window's normalised RMSE."""
    minutes = np.asarray(curve_steps) * STEP / 60
    light_curves, all_curves = np.asarray(light_curves), np.asarray(all_curves)
    fig = Figure(figsize=(11, 4.4), dpi=120)
    axes = fig.subplots(1, 2)
    ax = axes[0]
    for k, name in enumerate(names):
        ax.plot(minutes, light_curves[:, k], marker="o", ms=3, label=name)
    ax.set_title("8-s Light0 prediction")
    _legend_below(ax, 3)
    ax = axes[1]
    rng = np.random.default_rng(seed)
    finite = np.flatnonzero(np.isfinite(all_curves).all(0))
    chosen = rng.choice(finite, size=min(sample, len(finite)), replace=False) if len(finite) else []
    for i in chosen:
        ax.plot(minutes, all_curves[:, i], lw=0.7, alpha=0.6)
    ax.set_title(f"A sample of {len(chosen)} of the {all_curves.shape[1]} TD(λ) predictions")
    for ax in axes:
        ax.set_xlabel("robot time (minutes)")
        ax.set_ylabel("normalised RMSE, RMSE × (1−γ)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def fig5(power: ArrayLike, onsets: ArrayLike | None = None, light: ArrayLike | None = None) -> Figure:
    """Fig. 5: the power prediction with a state-dependent γ (section 6) against its return. ``power``:
    T x 5 columns (the cumulant, γ_{t+1}, the return, the TD(λ) and the optimal prediction)."""
    power = np.asarray(power)
    r, gamma, ret, td, opt = power.T
    if onsets is None:
        onsets = loop_onsets(light) if light is not None else np.flatnonzero((gamma[1:] < 0.5) & (gamma[:-1] >= 0.5)) + 1
    onsets = np.asarray(onsets)
    defined = np.flatnonzero(np.isfinite(ret))
    usable = onsets[onsets + 900 < (defined[-1] if len(defined) else 0)]
    start = max(0, (usable[-3] if len(usable) >= 3 else 0) - 100)
    stop = min(start + 900, len(r))
    t = np.arange(start, stop) * STEP
    fig = Figure(figsize=(9, 4.6), dpi=120)
    ax = fig.subplots()
    ax.plot(t, r[start:stop], color="gray", lw=0.8, label="power, the cumulant")
    ax.plot(t, ret[start:stop], color="tab:green", label="its return (γ = 0.1 at saturated light, else 0.95)")
    ax.plot(t, td[start:stop], color="tab:blue", label="TD(λ) prediction")
    if np.isfinite(opt).any():
        ax.plot(t, opt[start:stop], color="tab:red", ls="--", label="offline-optimal prediction")
    saturated = gamma[start:stop] < 0.5
    ax.fill_between(t, 0, 1, where=saturated, transform=ax.get_xaxis_transform(), color="gold", alpha=0.3,
                    label="light saturated")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("discounted sum of motor power\n(grey: the power itself)")
    ax.set_title("Power until the light saturates or about 2 s pass")
    _legend_below(ax, 3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _load(folder: str, name: str) -> NDArray[Any]:
    return np.load(os.path.join(folder, "analysis", name))


def run_figures(folder: str) -> str:
    """Writes fig2_light_returns.png, fig3_light_onsets.png, fig4_learning_curves.png and fig5_power.png
    into a run folder from its analysis/*.npy; returns a one-line summary."""
    light = _load(folder, "light0.npy")
    returns = _load(folder, "light0_returns.npy")
    predictions = _load(folder, "light0_8s_predictions.npy")
    onsets = loop_onsets(light)
    fig2(light, returns, predictions, onsets).savefig(os.path.join(folder, "fig2_light_returns.png"))
    fig3(light, returns, predictions, onsets).savefig(os.path.join(folder, "fig3_light_onsets.png"))
    with open(os.path.join(folder, "analysis", "light0_8s_curve_names.json")) as f:
        names = json.load(f)
    fig4(_load(folder, "curve_steps.npy"), _load(folder, "light0_8s_curves.npy"), _load(folder, "curves_tdlambda.npy"),
         names).savefig(os.path.join(folder, "fig4_learning_curves.png"))
    fig5(_load(folder, "power_series.npy"), onsets).savefig(os.path.join(folder, "fig5_power.png"))
    loops = len(aligned_loops(light, returns, onsets))
    return f"figures written to {folder} ({len(onsets)} saturation onsets, {loops} loops averaged in fig. 3)"


# The off-policy Horde's layout (apps/critterbot_nexting/off_policy.hpp): GVF i is policy i // 28,
# gamma (i // 14) % 2, sensor i % 14 (Light0-3, then IRDistance0-9).
_OFF_GAMMAS = [0.8, 0.95]
_OFF_LEARNERS = [("gtd", "GTD(λ)"), ("tdc", "TDC"), ("td", "off-policy TD(λ)"), ("etd", "ETD(λ)")]


def off_policy_figures(folder: str) -> str:
    """Writes off_policy/off_policy_learning_curves.png (the learners against the Monte Carlo truth) and
    off_policy/off_policy_light.png (one question's predictions beside its truth) into a run folder of
    ``critterbot_nexting --off-policy``; returns a one-line summary."""
    data = os.path.join(folder, "off_policy")
    times = np.load(os.path.join(data, "times.npy")) * STEP / 60.0  # minutes
    truth, se = np.load(os.path.join(data, "truth.npy")), np.load(os.path.join(data, "truth_se.npy"))
    p = truth.shape[1]
    scale = np.array([1.0 - _OFF_GAMMAS[(i // 14) % 2] for i in range(p)])
    window = max(1, len(times) // 20)
    kernel = np.ones(window) / window

    def smooth(x: NDArray[Any]) -> NDArray[Any]:  # a moving mean over `window` samples, no padding at the ends
        return np.convolve(x, kernel, mode="valid")

    predictions = {name: np.load(os.path.join(data, f"{name}.npy")) for name, _ in _OFF_LEARNERS}
    smooth_times = smooth(times)
    fig = Figure(figsize=(8, 4.5), dpi=110)
    ax = fig.subplots()
    for name, label in _OFF_LEARNERS:
        per_sample = np.sqrt(np.nanmean(((predictions[name] - truth) * scale) ** 2, axis=1))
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

    i = 2 * 28 + 14 + 0  # Light0 at gamma 0.95 under "explore 15%"
    last = slice(max(0, len(times) - 120), len(times))
    fig = Figure(figsize=(9, 4), dpi=110)
    ax = fig.subplots()
    ax.errorbar(times[last], truth[last, i], yerr=2 * se[last, i], fmt="k.", ms=4, lw=0.8,
                label="Monte Carlo truth (± 2 standard errors)")
    for (name, label), marker in zip(_OFF_LEARNERS, ["o", "s", "^", "v"]):  # samples, not a series: no lines
        ax.plot(times[last], predictions[name][last, i], marker, ms=4, mfc="none", label=label)
    ax.set_xlabel("time (minutes)")
    ax.set_ylabel("value of Light0, gamma 0.95")
    ax.set_title("Light0 at gamma 0.95 if the robot explored 15%: predictions beside the truth")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(data, "off_policy_light.png"))
    return f"off-policy figures written to {data}"


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) == 2 and args[1] == "--off-policy":
        print(off_policy_figures(args[0]))
        return 0
    if len(args) != 1 or args[0].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    print(run_figures(args[0]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
