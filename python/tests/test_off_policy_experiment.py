"""The main job's off-policy Horde (--off-policy): four learners of 84 off-policy questions, checked
against the simulator's Monte Carlo truth at sampled times; and its usage errors."""

import json
import pathlib
import subprocess

import numpy as np
import pytest


def test_off_policy_run_writes_the_truth_the_predictions_and_the_report(program: str, tmp_path: pathlib.Path) -> None:
    result = subprocess.run([program, "--steps", "3000", "--off-policy", "--no-analyze", "--no-progress",
                             "--out", str(tmp_path), "--name", "off"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    folder = tmp_path / "off" / "off_policy"
    times = np.load(folder / "times.npy")
    truth, se = np.load(folder / "truth.npy"), np.load(folder / "truth_se.npy")
    assert len(times) == 300 and truth.shape == (300, 84) == se.shape
    assert np.all(np.diff(times) > 0) and times[0] > 0 and times[-1] < 3000
    assert np.all(np.isfinite(truth)) and np.all(se >= 0) and np.median(se) > 0
    # Scaled sensors at gamma 0.8 and 0.95: each value lies in [0, 1 / (1 - gamma)].
    for i in range(84):
        gamma = (0.8, 0.95)[(i // 14) % 2]
        assert truth[:, i].min() >= 0 and truth[:, i].max() <= 1 / (1 - gamma) + 1e-9
    summary = json.loads((folder / "summary.json").read_text())
    # The target's window (the last quarter of a run this short) holds a sample every 10 steps, the
    # steps before it one every 10 too: 225 before step 2250, 75 from it on.
    assert summary["window_start_step"] == 2250 and np.sum(times >= 2250) == 75
    learners = summary["learners"]
    assert set(learners) == {"GTD(lambda)", "TDC", "off-policy TD(lambda)", "ETD(lambda)"}
    assert learners["GTD(lambda)"]["diverged_at"] == -1 and learners["ETD(lambda)"]["diverged_at"] == -1
    for name, file in (("GTD(lambda)", "gtd.npy"), ("TDC", "tdc.npy"), ("off-policy TD(lambda)", "td.npy"),
                       ("ETD(lambda)", "etd.npy")):
        v = np.load(folder / file)
        assert v.shape == truth.shape
        if learners[name]["diverged_at"] == -1:
            assert np.all(np.isfinite(v))
    # Learning: after 5 minutes GTD(lambda) is already closer to the truth than the best constant.
    assert learners["GTD(lambda)"]["median_nrmse"] < learners["GTD(lambda)"]["median_constant_nrmse"]
    # The behaviour takes the target policies' actions on most steps.
    assert all(0.9 < share <= 1.0 for share in summary["rho_positive_share"].values())
    report = (folder / "report.md").read_text()
    assert "## Off-policy Horde" in report and "| GTD(lambda) | no |" in report and "| ETD(lambda) | no |" in report
    if (folder / "off_policy_learning_curves.png").exists():  # figures need matplotlib
        assert (folder / "off_policy_light.png").stat().st_size > 10_000


@pytest.mark.parametrize("other", [["--checkpoint-every", "10"], ["--resume", "x"], ["--log", "x.crtrlog"]])
def test_off_policy_refuses_what_it_cannot_do(program: str, tmp_path: pathlib.Path, other: list[str]) -> None:
    result = subprocess.run([program, "--off-policy", "--steps", "10", "--no-progress", "--out", str(tmp_path), *other],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "--off-policy needs the simulator" in result.stderr
    assert not any(tmp_path.iterdir())
