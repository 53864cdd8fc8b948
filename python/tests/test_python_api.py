"""The API as Python users expect it (issue 16): a LearnerBank type, pickling and deep copies, batches of
phi for predict, one argument order for trace groups, and a package namespace without stray names."""

import copy
import multiprocessing
import pickle
from typing import Any, TypedDict

import numpy as np
import pytest
from numpy.typing import NDArray

import nexting as nx
from streams import GROUPS, problem

DTYPES: list[type[np.floating[Any]]] = [np.float32, np.float64]

# What learned_bank leaves to learn on: phis, cumulants, gammas and rhos (None on-policy).
Rest = tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any] | None]


class Options(TypedDict, total=False):
    beta: float


def learned_bank(learner: str, dtype: type[np.floating[Any]], steps: int = 300,
                 seed: int = 3) -> tuple[nx.LearnerBank, Rest]:
    phis, cumulants, gammas, group_of, n = problem(steps + 200, seed=seed)
    groups = GROUPS
    kwargs: Options = {}
    if learner in ("gtd", "tdc"):
        kwargs["beta"] = 0.002
    if learner == "tdc":
        groups = [nx.TraceGroup(g.gamma, 0.0) for g in GROUPS]
    # ETD(lambda)'s emphasis reaches about 10 at gamma 0.99 and lambda 0.9: its alpha is smaller by that.
    alpha = 0.002 if learner == "etd" else 0.02
    bank = nx.LearnerBank(n, groups, group_of, alpha=alpha, learner=learner, dtype=dtype, **kwargs)
    rhos = np.ones((len(cumulants), len(groups)), dtype=dtype)
    off_policy = learner in ("gtd", "tdc")
    for t in range(steps):
        bank.step(phis[t], phis[t + 1], cumulants[t].astype(dtype), gammas[t].astype(dtype),
                  rhos[t] if off_policy else None)
    rest = (phis[steps:], cumulants[steps:].astype(dtype), gammas[steps:].astype(dtype),
            rhos[steps:] if off_policy else None)
    return bank, rest


@pytest.mark.parametrize("learner", list(nx.LEARNERS))
@pytest.mark.parametrize("dtype", DTYPES)
def test_a_bank_is_a_learner_bank(learner: str, dtype: type[np.floating[Any]]) -> None:
    bank, _ = learned_bank(learner, dtype, steps=5)
    assert isinstance(bank, nx.LearnerBank)
    assert issubclass(type(bank), nx.LearnerBank)
    assert type(bank) is nx.LEARNERS[learner][DTYPES.index(dtype)]
    assert not isinstance(nx.TraceGroup(0.5, 0.9), nx.LearnerBank)


@pytest.mark.parametrize("learner", list(nx.LEARNERS))
@pytest.mark.parametrize("dtype", DTYPES)
def test_pickle_and_deepcopy_give_a_bank_that_continues_bit_for_bit(learner: str,
                                                                    dtype: type[np.floating[Any]]) -> None:
    bank, (phis, cumulants, gammas, rhos) = learned_bank(learner, dtype)
    bank.threads = min(2, type(bank).max_threads())
    for copied in (pickle.loads(pickle.dumps(bank)), copy.deepcopy(bank), copy.copy(bank)):
        assert type(copied) is type(bank) and copied is not bank
        assert copied.steps == bank.steps and copied.threads == bank.threads
        assert copied.groups == bank.groups and np.array_equal(copied.group_of, bank.group_of)
        assert (copied.alpha, copied.learner, copied.fold_epochs) == (bank.alpha, bank.learner, bank.fold_epochs)
        assert np.array_equal(copied.weights(), bank.weights())
        assert np.array_equal(copied.predictions, bank.predictions)
        # Learning on from the copy is learning on from the original: the same bits.
        a = copied.run(phis, cumulants, gammas, rhos)
        b = pickle.loads(pickle.dumps(bank)).run(phis, cumulants, gammas, rhos)
        assert np.array_equal(a, b)
    copied = copy.deepcopy(bank)
    copied.run(phis, cumulants, gammas, rhos)
    assert copied.steps > bank.steps  # the copies share no memory with the original
    assert not np.array_equal(copied.weights(), bank.weights())


def _predictions_after_pickling(bank: nx.LearnerBank) -> NDArray[Any]:
    return bank.predictions.copy()


def test_a_bank_goes_through_multiprocessing() -> None:
    bank, _ = learned_bank("td", np.float32)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        out = pool.apply(_predictions_after_pickling, (bank,))
    assert np.array_equal(out, bank.predictions)


def test_a_bad_pickled_state_is_an_error_that_names_it() -> None:
    # LearnerBank(learner="td", dtype=np.float32) makes a LearnerBankFloat32 (as the first test checks).
    bank = learned_bank("td", np.float32, steps=20)[0]
    assert isinstance(bank, nx.LearnerBankFloat32)
    state = bank.__getstate__()

    def restore(cls: type[nx.LearnerBankFloat32] | type[nx.GTDBankFloat32],
                s: tuple[object, ...]) -> nx.LearnerBankFloat32 | nx.GTDBankFloat32:
        fresh = cls.__new__(cls)
        fresh.__setstate__(s)
        return fresh

    assert np.array_equal(restore(type(bank), state).weights(), bank.weights())
    with pytest.raises(ValueError, match="not a pickled learner bank"):
        restore(type(bank), ("something else",) + tuple(state[1:]))
    with pytest.raises(ValueError, match="not a pickled learner bank"):
        restore(type(bank), state[:5])
    with pytest.raises(ValueError, match="learns 'td', not 'gtd'"):
        restore(nx.GTDBankFloat32, state)
    with pytest.raises(TypeError, match="wrong types"):
        restore(type(bank), state[:2] + ("many",) + tuple(state[3:]))
    with pytest.raises(ValueError):
        restore(type(bank), tuple(state[:14]) + (state[14][:100],))  # truncated
    other = list(state)
    other[4] = [0] * (len(state[4]) + 1)  # another number of GVFs than the learned state has
    with pytest.raises(ValueError):
        restore(type(bank), tuple(other))
    other = list(state)
    other[4] = [len(state[3])] * len(state[4])  # a trace group that is not there
    with pytest.raises(ValueError, match="names trace group"):
        restore(type(bank), tuple(other))


@pytest.mark.parametrize("dtype", DTYPES)
def test_predict_takes_one_phi_or_a_batch_of_them(dtype: type[np.floating[Any]]) -> None:
    bank, (phis, _, _, _) = learned_bank("td", dtype)
    batch = bank.predict(phis[:7])
    assert batch.shape == (7, bank.size) and batch.dtype == dtype
    for t in range(7):
        assert np.array_equal(batch[t], bank.predict(phis[t]))
    assert bank.predict(phis[:0]).shape == (0, bank.size)
    bad = phis[:3].copy()
    bad[2, 0] = bank.feature_dimension  # out of range: nothing is predicted
    with pytest.raises(ValueError, match=str(bank.feature_dimension)):
        bank.predict(bad)
    with pytest.raises(ValueError, match="dimension"):
        bank.predict(phis[:2, :, None])


def test_trace_groups_take_gamma_then_lambda_as_in_cpp_and_pickle() -> None:
    g = nx.TraceGroup(0.95, 0.9)
    assert (g.gamma, g.lambda_) == (0.95, 0.9)
    assert nx.TraceGroup(gamma=0.95, lambda_=0.9) == g
    assert nx.TraceGroup(None, 0.5).gamma is None
    assert repr(g) == "TraceGroup(gamma=0.95, lambda_=0.9)"
    assert pickle.loads(pickle.dumps(g)) == g and copy.deepcopy(nx.TraceGroup(None, 0.5)) == nx.TraceGroup(None, 0.5)
    with pytest.raises(ValueError, match="lambda"):
        nx.TraceGroup(0.9, 1.5)
    with pytest.raises(TypeError):  # both are needed: which one a lone number is would be a guess
        nx.TraceGroup(0.9)  # type: ignore[call-arg]


def test_the_package_namespace_holds_only_what_it_exports() -> None:
    # nexting.plot and nexting.mpi, public submodules that need matplotlib and mpi4py, appear once they are
    # imported (not by *).
    public = {name for name in dir(nx) if not name.startswith("_")} - {"plot", "mpi"}
    assert public == set(nx.__all__), public ^ set(nx.__all__)


@pytest.mark.parametrize("dtype", DTYPES)
def test_run_returns_an_array_and_run_with_td_errors_a_run_result(dtype: type[np.floating[Any]]) -> None:
    bank, (phis, cumulants, gammas, _) = learned_bank("td", dtype)
    twin = copy.deepcopy(bank)
    v = bank.run(phis, cumulants, gammas)
    result = twin.run_with_td_errors(phis, cumulants, gammas)
    assert isinstance(v, np.ndarray) and isinstance(result, nx.RunResult)
    assert np.array_equal(result.predictions, v) and result.td_errors.shape == v.shape
    assert np.array_equal(result.td_errors[-1], bank.td_errors)
    predictions, td_errors = result  # a named tuple
    assert predictions is result.predictions and td_errors is result.td_errors
    with pytest.raises(TypeError):  # the flag is gone: one result type per method
        bank.run(phis, cumulants, gammas, td_errors=True)  # type: ignore[call-arg]


def small_pipeline_run(steps: int = 300) -> tuple[nx.Pipeline, NDArray[Any], list[int]]:
    cb = nx.critterbot
    sim = cb.PenSimulator(1)
    raw = np.vstack([sim.sensors, sim.run(steps)[0]])
    pipeline = cb.paper_pipeline(1)
    pipeline.start(raw[0])
    record = [cb.sensor_gvf(cb.sensor_index("Light0"), k) for k in range(4)] + [cb.power_gvf]
    return pipeline, pipeline.run(raw[1:], record=record), record


def test_horde_names_its_questions() -> None:
    pipeline, _, record = small_pipeline_run(steps=5)
    names = pipeline.horde.names()
    assert len(names) == len(pipeline.horde)
    assert names[record[3]] == "Light0 (scaled) gamma=0.9875 lambda=0.9"
    assert names[record[4]] == f"{nx.critterbot.POWER_SIGNAL} gamma={nx.critterbot.LIGHT_GAMMA} lambda=0.9"
    assert any(n.startswith("phi[") for n in names)
    plain = nx.Horde(2, 8, policies=["pi"])
    plain.add_sensor(1, gamma=0.5, lambda_=0.0, policy="pi")
    assert plain.names() == ["sensor 1 gamma=0.5 lambda=0 policy=pi"]
    assert plain.names(["a", "b"]) == ["b gamma=0.5 lambda=0 policy=pi"]
    with pytest.raises(ValueError, match="3 sensor names for 2 sensors"):
        plain.names(["a", "b", "c"])
    with pytest.raises(ValueError, match="got 1 names for 2 sensors"):
        plain.sensor_names = ["a"]
    plain.sensor_names = ("x", "y")
    assert plain.names()[0].startswith("y gamma")


def test_predictions_as_a_labelled_pandas_frame_and_xarray() -> None:
    pd = pytest.importorskip("pandas")
    xr = pytest.importorskip("xarray")
    pipeline, v, record = small_pipeline_run()
    horde = pipeline.horde
    frame = horde.to_pandas(v, record=record)
    assert isinstance(frame, pd.DataFrame) and frame.shape == v.shape
    assert list(frame.columns) == [horde.names()[i] for i in record]
    assert frame.index.name == "time (s)" and frame.index[0] == pytest.approx(0.1) and frame.index[-1] == pytest.approx(30.0)
    assert np.array_equal(frame.to_numpy(), v)
    array = horde.to_xarray(v, record=record, first_step=0, step_seconds=0.5)
    assert isinstance(array, xr.DataArray) and array.dims == ("time", "gvf")
    assert np.array_equal(array.values, v) and list(array["index"].values) == record
    assert array["time"].values[1] == 0.5 and array["step"].values[0] == 0
    assert array["lambda_"].values[0] == 0.9 and array["gamma"].values[3] == "0.9875"
    with pytest.raises(ValueError, match="5 columns, but record names 2"):
        horde.to_pandas(v, record=record[:2])
    with pytest.raises(ValueError, match="record names GVF"):
        horde.to_pandas(v[:, :1], record=[len(horde)])
    with pytest.raises(ValueError, match="T x GVFs"):
        horde.to_xarray(v[0])
    with pytest.raises(ValueError, match="step_seconds"):
        horde.to_pandas(v, record=record, step_seconds=0)
