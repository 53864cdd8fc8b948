"""The Critterbot adapter from Python, down to bit-identity with the C++ main job."""

import json
import pathlib
import subprocess
import sys
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx

cb = nx.critterbot


def test_the_paper_layout_and_questions() -> None:
    coder = cb.tile_coder(seed=1)
    assert (coder.dimension, coder.active_count) == (cb.paper_feature_count, cb.paper_active_count) == (6065, 457)
    assert len(cb.paper_layout()) == 21 and sum(s.active_count for s in cb.paper_layout()) == 456
    targets = cb.choose_feature_targets(coder.dimension, 1)
    assert len(targets) == 487 == len(set(targets.tolist())) and targets.max() < coder.dimension - 1
    horde = cb.paper_horde(targets)
    assert len(horde) == cb.paper_gvf_count + 1 == 2161
    assert len(horde.trace_groups) == 5  # four constant gammas and the light-saturated one
    q = horde.questions
    assert q[cb.sensor_gvf(10, 3)] == {"kind": "sensor", "target": 10, "gamma": 0.9875, "lambda_": 0.9, "policy": None}
    assert q[cb.feature_gvf(2, 1)] == {"kind": "feature", "target": int(targets[2]), "gamma": 0.8, "lambda_": 0.9, "policy": None}
    assert q[cb.power_gvf] == {"kind": "signal", "target": "power", "gamma": "light-saturated", "lambda_": 0.9, "policy": None}
    assert cb.sensor_names[cb.sensor_index("Light0")] == "Light0" and cb.sensor_groups["Light"] == (10, 4)
    assert cb.sensor_limits.shape == (53, 2) and not cb.sensor_limits.flags.writeable


def test_section_6_power_and_gamma_match_their_definitions() -> None:
    rng = np.random.default_rng(2)
    unit = rng.uniform(size=(200, 53))
    unit[::7, 12] = 0.995  # some saturated light readings
    power = sum(np.abs(2 * unit[:, 40 + m] - 1) * unit[:, 43 + m] for m in range(3))
    np.testing.assert_allclose(cb.motor_power(unit), power, rtol=1e-15)
    gamma = np.where((unit[:, 10:14] >= 0.99).any(axis=1), 0.1, 0.95)
    np.testing.assert_array_equal(cb.light_saturation_gamma(unit), gamma)
    assert isinstance(cb.motor_power(unit[0]), float)


def test_the_coder_scales_sensor_limits_to_the_unit_interval_and_counts_clamps() -> None:
    lo, hi = cb.sensor_limits[:, 0], cb.sensor_limits[:, 1]
    raw = np.vstack([lo, hi, (lo + hi) / 2, hi + 1])
    unit = cb.normalise(raw)
    np.testing.assert_array_equal(unit[0], 0.0)
    np.testing.assert_array_equal(unit[1], 1.0)
    np.testing.assert_allclose(unit[2], 0.5)
    np.testing.assert_array_equal(unit[3], 1.0)
    coder = cb.tile_coder(seed=2)
    phis = coder.encode_batch(raw)
    np.testing.assert_array_equal(coder.clamp_counts, 1)  # the coder counts; normalise is a view
    unit_coder = nx.TileCoder([(0.0, 1.0)] * 53, cb.paper_layout(), seed=2, bias=True)
    np.testing.assert_array_equal(unit_coder.encode_batch(unit), phis)  # one mapping, the same features


def test_the_simulator_is_deterministic_and_resumes_bit_identically() -> None:
    a, b = cb.PenSimulator(4), cb.PenSimulator(4)
    xa, ua = a.run(500)
    state = a.save_state()
    rest_a, _ = a.run(300)
    xb, ub = b.run(500)
    np.testing.assert_array_equal(xa, xb)
    np.testing.assert_array_equal(ua, ub)
    c = cb.PenSimulator(4)
    c.restore_state(state)
    np.testing.assert_array_equal(c.run(300)[0], rest_a)
    assert a.steps == 800 and xa.shape == (500, 53)
    assert ((xa >= cb.sensor_limits[:, 0]) & (xa <= cb.sensor_limits[:, 1])).all()
    other = cb.PenSimulator(4, {"pen_size": 3.0})
    assert other.options["pen_size"] == 3.0 and cb.PenSimulator.default_options()["pen_size"] == 2.0
    with pytest.raises(ValueError, match="different options"):
        other.restore_state(state)


def test_reading_the_shared_log(critterbot_log: pathlib.Path) -> None:
    log = cb.read_crtrlog(critterbot_log)
    assert "time" in log.columns[0].lower()  # the time column (LocalTime in RLPark logs)
    assert log.values.shape == (log.rows, len(log.columns)) and log.skipped_lines == 0
    assert "Light0" in log.columns and np.all(np.diff(log.values[:, 0]) > 0)
    sensors = cb.to_sensors(log)
    assert sensors.values.shape == (log.rows, 53) and sensors.missing.shape == (53,)
    light = sensors.values[:, cb.sensor_index("Light0")]
    np.testing.assert_array_equal(np.nan_to_num(light, nan=-1.0), log.column("Light0"))  # -1: missing
    assert np.isnan(light).sum() == sensors.missing[cb.sensor_index("Light0")] > 0
    resampled = cb.resample_10hz(sensors)
    assert np.all(np.diff(resampled.times) == 100.0)
    complete = cb.load_log(critterbot_log)
    assert complete.shape[1] == 53 and np.isfinite(complete).all() and len(complete) > 400


def run_main_job(build_dir: pathlib.Path, tmp_path: pathlib.Path,
                 *args: str) -> tuple[pathlib.Path, dict[str, Any]]:
    program = build_dir / "apps" / "critterbot_nexting" / "critterbot_nexting"
    if not program.exists():
        pytest.skip(f"the C++ main job is not built at {program}")
    subprocess.run([str(program), "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "run", *args],
                   check=True, capture_output=True)
    folder = tmp_path / "run"
    return folder, json.loads((folder / "manifest.json").read_text())


def python_run(raw: NDArray[np.float64], seed: int) -> tuple[nx.Horde, nx.LearnerBank, NDArray[Any]]:
    unit = cb.normalise(raw)
    coder = cb.tile_coder(seed)
    horde = cb.paper_horde(cb.choose_feature_targets(coder.dimension, seed))
    bank = horde.make_bank(alpha=cb.paper_alpha)  # float32, as the main job's default
    return horde, bank, horde.run(bank, unit, coder.encode_batch(raw))


def test_python_gives_the_cpp_main_jobs_predictions_bit_for_bit(build_dir: pathlib.Path,
                                                                tmp_path: pathlib.Path) -> None:
    steps, seed = 250, 3
    folder, manifest = run_main_job(build_dir, tmp_path, "--steps", str(steps), "--seed", str(seed))
    sim = cb.PenSimulator(seed)
    first = sim.sensors
    raw = np.vstack([first, sim.run(steps)[0]])
    np.testing.assert_array_equal(raw, np.load(folder / "sensors.npy"))
    horde, bank, predictions = python_run(raw, seed)
    assert manifest["gvf_count"] == len(horde)
    recorded = manifest["prediction_gvfs"]
    expected = np.load(folder / "predictions.npy")  # row 0 is v_0 = 0, row t + 1 is v_{t+1}
    np.testing.assert_array_equal(predictions[:, recorded], expected[1:])
    weights = np.load(folder / "weights.npy", mmap_mode="r")
    for i in (0, cb.sensor_gvf(10, 3), cb.feature_gvf(100, 2), cb.power_gvf):
        np.testing.assert_array_equal(bank.weights(i), weights[i])


def test_python_replays_a_log_as_the_main_job_does(build_dir: pathlib.Path, tmp_path: pathlib.Path,
                                                   critterbot_log: pathlib.Path) -> None:
    folder, manifest = run_main_job(build_dir, tmp_path, "--log", str(critterbot_log), "--seed", "2")
    raw = cb.load_log(critterbot_log)
    np.testing.assert_array_equal(raw, np.load(folder / "sensors.npy"))
    _, _, predictions = python_run(raw, 2)
    np.testing.assert_array_equal(predictions[:, manifest["prediction_gvfs"]], np.load(folder / "predictions.npy")[1:])


def test_a_long_gap_in_a_log_is_an_error_or_held_in_little_memory(gap_log: pathlib.Path) -> None:
    log = gap_log
    # In a child limited to 2 GiB, so that resampling into millions of frozen samples cannot eat the machine.
    script = f"""
import sys
sys.path.insert(0, {str(pathlib.Path(__file__).parent)!r})
from conftest import limit_memory
limit_memory()
import nexting as nx
cb = nx.critterbot
try:
    cb.load_log({str(log)!r})
    sys.exit("no error for the gap")
except ValueError as e:
    assert "gap.crtrlog:2501: a gap of 999000010 ms after line 2500" in str(e), e
held = cb.load_log({str(log)!r}, long_gaps="hold")
assert held.shape[1] == 53 and 490 < len(held) < 520, held.shape
r = cb.resample_10hz(cb.read_crtrlog({str(log)!r}), long_gaps="hold", max_gap_ms=500)
assert r.long_gaps == 1 and r.cut_ms > 998e6 and r.times[-1] > 1e12 and (np.diff(r.times) > 0).all()
"""
    result = subprocess.run([sys.executable, "-c", "import numpy as np\n" + script], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr + result.stdout


def test_ranges_measured_on_one_half_of_the_log_use_the_features_of_the_other(
        critterbot_log: pathlib.Path) -> None:
    """The sensor limits waste features on the real log: with them, over 100 of the 457 active slots never
    change in its second half. Ranges measured on the first half (RLPark's extractRanges) leave a handful,
    at the cost of clamping the readings that leave them."""
    raw = cb.load_log(critterbot_log)
    first, second = raw[: len(raw) // 2], raw[len(raw) // 2:]

    def frozen_slots(coder: nx.TileCoder) -> int:
        phis = coder.encode_batch(second)
        return int((phis == phis[0]).all(axis=0).sum())

    ranges, measured = cb.measure_ranges(first)
    assert ranges.shape == (53, 2) and measured.dtype == bool
    assert not measured[cb.sensor_index("OverheatingFlag")]  # never changes: keeps its limits
    np.testing.assert_array_equal(ranges[~measured], cb.sensor_limits[~measured])
    np.testing.assert_array_equal(ranges[measured, 0], first.min(axis=0)[measured])
    over_limits, over_measured = frozen_slots(cb.tile_coder(1)), frozen_slots(measured_coder := cb.tile_coder(1, ranges))
    assert over_limits > 100 and over_measured < 20
    assert measured_coder.clamp_counts.sum() > 0
    with pytest.raises(ValueError, match="no rows"):
        cb.measure_ranges(np.zeros((0, 53)))
    with pytest.raises(ValueError):
        cb.measure_ranges(np.zeros((5, 52)))
