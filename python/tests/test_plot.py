"""nexting.plot: the paper's figures 2-5 from arrays or a run folder, as the main job draws them."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from numpy.typing import NDArray

pytest.importorskip("matplotlib")
import nexting  # noqa: E402
import nexting.plot as nplot  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402

F64 = NDArray[np.float64]


def synthetic_run(steps: int = 9000, seed: int = 0
                  ) -> tuple[F64, F64, F64, F64, NDArray[np.int64], F64, F64]:
    """Series shaped like the analysis files: a light that saturates once a loop (every 400 steps)."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps + 1)
    light = np.clip(0.6 + 0.5 * np.sin(2 * np.pi * t / 400), 0, 1)
    returns = np.stack([light / (1 - 0.95), light / (1 - 0.9875)], axis=1)
    returns[-900:] = np.nan  # the undefined tail
    predictions = returns[:, [1, 1]] + rng.normal(0, 1, (steps + 1, 2))
    predictions[np.isnan(predictions)] = 0.0
    gamma = np.where(light >= 0.99, 0.1, 0.95)
    power = np.stack([rng.uniform(0, 1, steps + 1), gamma, 8 * light, 8 * light + 0.3, 8 * light - 0.2], axis=1)
    power[-900:, 2] = np.nan
    windows = np.arange(1, steps // 3000 + 1) * 3000
    light_curves = np.abs(rng.normal(0.05, 0.01, (len(windows), 5)))
    light_curves[:, 4] = 0.16  # the bias-only curve, the highest, which the legend used to cover
    all_curves = np.abs(rng.normal(0.03, 0.01, (len(windows), 50)))
    return light, returns, predictions, power, windows, light_curves, all_curves


NAMES = ["TD(lambda)", "offline optimum", "TD(0)", "TD(1)", "bias-only"]


def overlaps(fig: Figure, ax: Axes, legend: Legend) -> bool:
    fig.draw_without_rendering()
    a, b = ax.get_window_extent(), legend.get_window_extent()
    return bool(a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1)  # Bbox.x0... are Any in the stubs


def test_each_figure_is_a_figure_whose_legends_hide_no_data() -> None:
    light, returns, predictions, power, windows, light_curves, all_curves = synthetic_run()
    figures = {
        "fig2": nplot.fig2(light, returns, predictions),
        "fig3": nplot.fig3(light, returns, predictions),
        "fig4": nplot.fig4(windows, light_curves, all_curves, NAMES),
        "fig5": nplot.fig5(power, light=light),
    }
    for name, fig in figures.items():
        assert fig.axes, name
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is not None:
                assert not overlaps(fig, ax, legend), f"{name}: the legend covers the plot"
    left, right = figures["fig4"].axes
    assert len(left.get_lines()) == 5 and left.get_legend() is not None
    assert left.get_ylabel() and right.get_ylabel(), "fig. 4: both panels say what they plot"
    assert "discounted sum" in figures["fig5"].axes[0].get_ylabel()
    assert "loops" in figures["fig3"].axes[0].get_title()
    assert len(nplot.aligned_loops(light, returns)) > 5


def test_run_figures_writes_the_four_pngs_of_a_run_folder(tmp_path: pathlib.Path) -> None:
    light, returns, predictions, power, windows, light_curves, all_curves = synthetic_run()
    analysis = tmp_path / "analysis"
    analysis.mkdir()
    for name, value in [("light0", light), ("light0_returns", returns), ("light0_8s_predictions", predictions),
                        ("power_series", power), ("curve_steps", windows), ("light0_8s_curves", light_curves),
                        ("curves_tdlambda", all_curves)]:
        np.save(analysis / f"{name}.npy", value)
    (analysis / "light0_8s_curve_names.json").write_text(json.dumps(NAMES))
    summary = nplot.run_figures(str(tmp_path))
    assert "saturation onsets" in summary
    for png in ["fig2_light_returns.png", "fig3_light_onsets.png", "fig4_learning_curves.png", "fig5_power.png"]:
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    # The same by the command line, as critterbot_nexting runs it (by its path) and as python -m does.
    for command in ([sys.executable, nplot.__file__, str(tmp_path)], [sys.executable, "-m", "nexting.plot", str(tmp_path)]):
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(nexting.__file__).parents[1]), env.get("PYTHONPATH", "")])
        result = subprocess.run(command, capture_output=True, text=True, env=env)
        assert result.returncode == 0 and "figures written" in result.stdout, result.stderr
    usage = subprocess.run([sys.executable, nplot.__file__], capture_output=True, text=True)
    assert usage.returncode == 2 and "RUN_FOLDER" in usage.stderr


def test_without_matplotlib_nexting_plot_says_what_to_install(tmp_path: pathlib.Path) -> None:
    blocked = tmp_path / "blocked"
    (blocked / "matplotlib").mkdir(parents=True)
    (blocked / "matplotlib" / "__init__.py").write_text("raise ImportError('blocked by the test')\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(blocked), str(pathlib.Path(nexting.__file__).parents[1]),
                                         env.get("PYTHONPATH", "")])
    result = subprocess.run([sys.executable, "-c", "import nexting; import nexting.plot"], capture_output=True,
                            text=True, env=env)
    assert result.returncode != 0 and "pip install 'nexting[plot]'" in result.stderr
    ok = subprocess.run([sys.executable, "-c", "import nexting; print(nexting.Horde)"], capture_output=True, text=True,
                        env=env)
    assert ok.returncode == 0, ok.stderr  # the rest of the package does not need it
