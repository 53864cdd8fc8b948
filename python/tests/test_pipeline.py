"""nexting.Pipeline: the C++ pipeline template with the runtime coder and questions, from Python."""

import json
import pathlib
import subprocess
import threading

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx

cb = nx.critterbot


def small_setup(seed: int = 3) -> tuple[nx.TileCoder, nx.Horde, NDArray[np.float64], NDArray[np.float64]]:
    """Three sensors in [-2, 2] and one gamma signal: a coder on the sensors, questions on all of it."""
    coder = nx.TileCoder([(-2.0, 2.0)] * 3, [nx.strip(5, 3, [0, 1, 2]), nx.joint(3, 2, [(0, 1), (1, 2)])], seed=seed)
    horde = nx.Horde(3, coder.dimension, gamma_functions=["g"])
    for gamma in (0.0, 0.9):
        horde.add_sensor(0, gamma=gamma, lambda_=0.8)
        horde.add_sensor(2, gamma=gamma, lambda_=0.8, scaled=True)
    horde.add_feature(5, gamma="g", lambda_=0.5)
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(0, 0.3, size=(301, 3)), axis=0) * 0.3
    g = np.where(np.arange(301) % 9 == 0, 0.0, 0.7)
    return coder, horde, x, g


def test_the_pipeline_equals_the_coder_then_horde_run_bit_for_bit() -> None:
    coder, horde, x, g = small_setup()
    p = nx.Pipeline(coder, horde, alpha=0.05, dtype=np.float64)
    p.start(x[0], gammas={"g": g[0]})
    predictions = p.run(x[1:], gammas={"g": g[1:]})

    # By hand: phis from the coder, and the scaled question's rows scaled as the coder scales them.
    phis = coder.encode_batch(x)
    scaled = x.copy()
    scaled[:, 2] = coder.scale(x)[:, 2]
    reference = nx.Horde(3, coder.dimension, gamma_functions=["g"])
    for gamma in (0.0, 0.9):
        reference.add_sensor(0, gamma=gamma, lambda_=0.8)
        reference.add_sensor(2, gamma=gamma, lambda_=0.8)
    reference.add_feature(5, gamma="g", lambda_=0.5)
    bank = reference.make_bank(np.float64, alpha=0.05)
    expected = reference.run(bank, scaled, phis, gammas={"g": g})
    np.testing.assert_array_equal(predictions, expected)
    np.testing.assert_array_equal(p.predictions, bank.predictions)
    np.testing.assert_array_equal(np.sort(p.features), np.sort(phis[-1]))
    assert p.steps == 300 and len(p) == 5 and p.dimension == coder.dimension
    assert (p.clamp_counts > 0).any()  # the walk leaves [-2, 2] now and then
    np.testing.assert_array_equal(p.weights(4), bank.weights(4))


def test_the_paper_pipeline_gives_the_cpp_main_jobs_predictions_bit_for_bit(build_dir: pathlib.Path,
                                                                          tmp_path: pathlib.Path) -> None:
    program = build_dir / "apps" / "critterbot_nexting" / "critterbot_nexting"
    if not program.exists():
        pytest.skip(f"the C++ main job is not built at {program}")
    steps, seed = 250, 4
    subprocess.run([str(program), "--no-analyze", "--no-progress", "--out", str(tmp_path), "--name", "run",
                    "--steps", str(steps), "--seed", str(seed)], check=True, capture_output=True)
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    raw = np.load(tmp_path / "run" / "sensors.npy")
    p = cb.paper_pipeline(seed)
    p.start(raw[0])
    predictions = p.run(raw[1:], record=manifest["prediction_gvfs"])
    np.testing.assert_array_equal(predictions, np.load(tmp_path / "run" / "predictions.npy")[1:])
    weights = np.load(tmp_path / "run" / "weights.npy", mmap_mode="r")
    for i in (0, cb.sensor_gvf(10, 3), cb.feature_gvf(100, 2), cb.power_gvf):
        np.testing.assert_array_equal(p.weights(i), weights[i])
    assert manifest["sensors"][0]["clamped"] == int(p.clamp_counts[0])


def test_bad_input_is_refused_and_changes_nothing() -> None:
    coder, horde, x, g = small_setup()
    p = nx.Pipeline(coder, horde, alpha=0.05)
    with pytest.raises(ValueError, match="call start"):
        p.run(x[1:3], gammas={"g": g[1:3]})
    p.start(x[0], gammas={"g": g[0]})
    p.run(x[1:50], gammas={"g": g[1:50]})
    before = p.save_state()
    bad = x[50:60].copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        p.run(bad, gammas={"g": g[50:60]})
    with pytest.raises(ValueError, match=r"gamma function 'g' is 1.5 at row 3"):
        p.run(x[50:60], gammas={"g": np.where(np.arange(10) == 3, 1.5, 0.5)})
    with pytest.raises(ValueError, match="too large for float32"):
        p.run(np.full((2, 3), 1e39), gammas={"g": [0.5, 0.5]})
    with pytest.raises(ValueError):
        p.step(x[50, :2], gammas={"g": 0.5})
    with pytest.raises(ValueError, match="record"):
        p.run(x[50:60], gammas={"g": g[50:60]}, record=[99])
    with pytest.raises(TypeError):
        p.run("rows", gammas={"g": g[50:60]})
    with pytest.raises(TypeError):
        p.restore_state("not bytes")  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        p.restore_state(before[:-5])
    assert p.save_state() == before
    with pytest.raises(TypeError, match="coder must be a TileCoder"):
        nx.Pipeline("coder", horde, alpha=0.1)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="float32 or float64"):
        nx.Pipeline(coder, horde, alpha=0.1, dtype=np.int32)
    with pytest.raises(ValueError, match="alpha"):
        nx.Pipeline(coder, horde, alpha=-1.0)
    with pytest.raises(ValueError, match="questions are over"):
        nx.Pipeline(coder, nx.Horde(3, coder.dimension + 1), alpha=0.1)
    with pytest.raises(ValueError, match="questions are empty"):
        nx.Pipeline(coder, nx.Horde(3, coder.dimension), alpha=0.1)
    with pytest.raises(TypeError, match="scaled must be True or False"):
        horde.add_sensor(0, gamma=0.5, lambda_=0.5, scaled="yes")  # type: ignore[arg-type]


def test_state_round_trips_and_later_changes_to_the_coder_or_horde_do_not_reach_it() -> None:
    coder, horde, x, g = small_setup()
    a = nx.Pipeline(coder, horde, alpha=0.05)
    a.start(x[0], gammas={"g": g[0]})
    a.run(x[1:100], gammas={"g": g[1:100]})
    state = a.save_state()
    horde.add_sensor(1, gamma=0.5, lambda_=0.5)  # a new question: not the pipeline's
    coder.encode_batch(x)                       # the coder's own counts move on
    b = nx.Pipeline(coder, small_setup()[1], alpha=0.05)
    b.restore_state(state)
    rest_a = a.run(x[100:], gammas={"g": g[100:]})
    rest_b = b.run(x[100:], gammas={"g": g[100:]})
    np.testing.assert_array_equal(rest_a, rest_b)
    assert len(a) == 5
    a.reset()
    assert not a.started and a.steps == 0


def test_two_threads_share_one_pipeline_without_tearing_it() -> None:
    coder, horde, x, g = small_setup()
    p = nx.Pipeline(coder, horde, alpha=0.05)
    p.start(x[0], gammas={"g": g[0]})
    errors: list[Exception] = []

    def runner() -> None:
        try:
            for _ in range(5):
                p.run(x[1:], gammas={"g": g[1:]})
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=runner) for _ in range(2)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        assert p.predictions.shape == (5,) and p.features.shape == (coder.active_count,)
    for t in threads:
        t.join()
    assert not errors and p.steps == 3000


def test_horde_run_refuses_values_too_large_for_a_float32_bank_before_any_step() -> None:
    coder, horde, x, g = small_setup()
    bank = horde.make_bank(alpha=0.05)  # float32
    phis = coder.encode_batch(x[:5])
    rows = x[:5].copy()
    rows[3, 0] = 1e39  # finite in float64, not in float32
    before = bank.predictions.copy(), bank.steps
    with pytest.raises(ValueError, match="too large for a float32 bank"):
        horde.run(bank, rows, phis, gammas={"g": g[:5]})
    np.testing.assert_array_equal(bank.predictions, before[0])
    assert bank.steps == before[1] == 0
    horde.run(horde.make_bank(np.float64, alpha=0.05), rows, phis, gammas={"g": g[:5]})  # float64 takes it
