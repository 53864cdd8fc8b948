"""The Python boundary, attacked systematically (issue 11): every argument of every method gets numpy
arrays and scalars of every dtype (int8 to uint64, float16 to float64, bool, complex, object, str), both
orders, strided views, 0-d to 3-d, and odd Python objects. Each call must raise ValueError or TypeError,
or succeed with the result that the same numbers give in the argument's own dtype (int64 indices or
float64 values), leaving the object as that call would. Never a crash, a truncated float or another
exception. make sanitize runs this file under AddressSanitizer too.
"""

import itertools
from typing import Any, Callable, cast

import numpy as np
import pytest
from numpy.typing import ArrayLike, DTypeLike, NDArray

import nexting as nx

INTEGERS: list[DTypeLike] = [np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.int64, np.uint64]
FLOATS: list[DTypeLike] = [np.float16, np.float32, np.float64]
DTYPES: list[DTypeLike] = INTEGERS + FLOATS + [np.bool_, np.complex64, object, "U3"]

ODD = [None, True, 0, -1, 2**64, 2**70, 3.5, float("nan"), float("inf"), "abc", b"x", [], [[1, 2], [3]], object(),
       {"a": 1}, np.int64(3), np.float32(0.5), np.array(7), np.zeros((2, 3, 4)), np.zeros((0, 3)), np.zeros(0)]


def variants(valid: object) -> list[object]:
    """The valid argument in every dtype, order, stride and number of dimensions, then odd objects."""
    a = np.asarray(valid)
    out: list[object] = []
    for dtype in DTYPES:
        try:
            out.append(a.astype(dtype))
        except (TypeError, ValueError, OverflowError):
            pass
    out += [np.asfortranarray(a), a[None], a[..., None], a.reshape(-1), a.tolist()]
    if a.ndim >= 1 and a.shape[0] > 0:
        strided = np.repeat(a, 2, axis=0)[::2]  # the same values, not contiguous
        out.append(strided)
        out.append(a[::-1])
    if a.ndim == 0:
        out.append(a.item())
    return out + ODD


def canonical(value: object, kind: str) -> NDArray[Any] | np.generic | None:
    """The same numbers as int64 indices or float64 values, or None when they have no exact such form
    (a float or a bool is never an index, however integral)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        return None
    if a.size == 0 and (isinstance(value, list) or a.dtype.kind in "iufb"):
        a = np.zeros(a.shape, np.int64)  # empty: no number to misread
    if a.dtype == object and kind == "index":  # Python integers in an object array are indices too
        items = a.ravel().tolist()
        if not all(isinstance(x, int) and not isinstance(x, bool) for x in items):
            return None
        a = np.array(items, dtype=np.int64 if all(-2**63 <= x < 2**63 for x in items) else object).reshape(a.shape)
    if a.dtype.kind not in ("iu" if kind == "index" else "iufb"):
        return None
    target = a.astype(np.int64 if kind == "index" else np.float64)
    if not np.array_equal(target.astype(object), a.astype(object)):  # compares values, not bits
        return None
    return target[()] if target.ndim == 0 else target  # a 0-d value as a numpy scalar


# --- the objects, small and fresh for every call ------------------------------------------------------
N, P = 20, 4
GROUPS = [nx.TraceGroup(0.9, 0.9), nx.TraceGroup(None, 0.5)]
GROUP_OF = [0, 1, 0, 1]
PHIS = np.array([[0, 5, 19], [1, 5, 18], [2, 6, 17]], np.int64)
CUMULANTS = np.array([[0.25, 1.0, 0.0, 0.5], [0.75, 0.0, 1.0, 0.5]])
GAMMAS = np.array([[0.9, 0.3], [0.9, 0.7]])
CURVE_GAMMAS = np.array([[0.5, 0.3], [0.5, 0.7]])
PIPE_X = np.array([[0.25, 0.5], [0.75, 0.125], [1.5, 0.0], [0.5, 0.5]])  # row 2 is clamped

#: A bank's weights, predictions and steps.
BankState = tuple[NDArray[Any], NDArray[Any], int]


def bank(dtype: type[np.floating[Any]] = np.float64) -> nx.LearnerBank:
    b = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, dtype=dtype)
    b.run(PHIS, CUMULANTS, GAMMAS)
    return b


RHOS = np.array([[1.0, 0.5], [0.0, 2.0]])


def gtd(beta: float = 0.005) -> nx.GTDBankFloat64:
    b = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, beta=beta, learner="gtd", dtype=np.float64)
    b.run(PHIS, CUMULANTS, GAMMAS, RHOS)
    assert isinstance(b, nx.GTDBankFloat64)  # the class that learner="gtd" and dtype=np.float64 make
    return b


def _gtd_step(rhos: ArrayLike) -> tuple[BankState, NDArray[Any]]:
    b = gtd()
    b.step(PHIS[1], PHIS[2], CUMULANTS[0], GAMMAS[0], rhos)
    return bank_state(b), b.secondary_weights()


def _gtd_run(rhos: ArrayLike) -> tuple[NDArray[Any], NDArray[Any]]:
    b = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, beta=0.005, learner="gtd", dtype=np.float64)
    assert isinstance(b, nx.GTDBankFloat64)
    return b.run(PHIS, CUMULANTS, GAMMAS, rhos), b.secondary_weights()


def bank_state(b: nx.LearnerBank | nx.GTDBankFloat64) -> BankState:
    return b.weights(), b.predictions.copy(), b.steps


def horde() -> nx.Horde:
    h = nx.Horde(3, N, signals=["s"], gamma_functions=["g"])
    h.add_sensor(0, gamma=0.5, lambda_=0.5)
    h.add_feature(3, gamma=0.9, lambda_=0.9)
    h.add_signal("s", gamma="g", lambda_=0.5)
    return h


SENSORS = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]])
SIGNAL = np.array([0.0, 1.0, 0.5])
GAMMA_VALUES = np.array([0.5, 0.2, 0.9])


def horde_run(sensors: ArrayLike = SENSORS, phis: ArrayLike = PHIS, signal: NDArray[np.float64] = SIGNAL,
              gamma: NDArray[np.float64] = GAMMA_VALUES,
              record: ArrayLike | None = None) -> tuple[NDArray[Any], BankState]:
    h = horde()
    b = h.make_bank(alpha=0.05, dtype=np.float64)
    out = h.run(b, sensors, phis, signals={"s": signal}, gammas={"g": gamma}, record=record)
    return out, bank_state(b)


POLICY_VALUES = np.array([0.5, 1.0, 0.25])
BEHAVIOUR_VALUES = np.array([0.5, 0.5, 1.0])


def off_policy_horde() -> nx.Horde:
    h = nx.Horde(3, N, policies=["p"])
    h.add_sensor(0, gamma=0.5, lambda_=0.5, policy="p")
    h.add_feature(3, gamma=0.9, lambda_=0.9)
    return h


def off_policy_run(policy: NDArray[np.float64] = POLICY_VALUES,
                   behaviour: NDArray[np.float64] = BEHAVIOUR_VALUES) -> tuple[NDArray[Any], BankState, NDArray[Any]]:
    h = off_policy_horde()
    b = h.make_bank(alpha=0.05, dtype=np.float64, learner="gtd", beta=0.005)
    out = h.run(b, SENSORS, PHIS, policies={"p": policy}, behaviour=behaviour)
    return out, bank_state(b), b.secondary_weights()


def curve() -> nx.eval.LearningCurve:
    return nx.eval.LearningCurve([nx.eval.Discount.constant(0.5), nx.eval.Discount.state_dependent(0.9)],
                                 GROUP_OF, window=1)


def curve_run(v: ArrayLike, r: ArrayLike, g: ArrayLike) -> tuple[NDArray[np.float64], int]:
    c = curve()
    c.run(v, r, g)
    return c.rmse, c.steps


def optimum_add(phis: ArrayLike, returns: ArrayLike) -> tuple[NDArray[Any], int]:
    o = nx.eval.OfflineOptimum(N, 2)
    o.add(phis, returns)
    return o.solve().weights, o.steps


def solution() -> nx.eval.OfflineSolution:
    o = nx.eval.OfflineOptimum(N, 2)
    o.add(PHIS, np.ones((3, 2)))
    return o.solve()


def coder(ranges: ArrayLike = ((0.0, 1.0),) * 3, seed: int = 0, hash_memory: int = 0) -> nx.TileCoder:
    return nx.TileCoder(ranges, [nx.strip(4, 2, [0, 1, 2])], seed=seed, hash_memory=hash_memory)


def coder_state(c: nx.TileCoder) -> tuple[int, int, NDArray[np.uint32]]:
    return c.dimension, c.active_count, c.encode_batch(SENSORS)


RAW = np.linspace(0.0, 200.0, 53)


def missing_apply(raw: ArrayLike, first_step: int = 0) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    m = nx.critterbot.MissingValues("hold")
    return m.apply(raw, first_step=first_step), m.held_counts


def _forced_step(action: int) -> tuple[NDArray[np.float64], int]:
    s = nx.critterbot.PenSimulator(1)
    return s.step(action), s.action_index


def _reseeded(seed: int) -> NDArray[np.float64]:
    s = nx.critterbot.PenSimulator(1)
    s.reseed(seed)
    return s.step()


def simulator_run(seed: int = 1, steps: int = 5) -> tuple[tuple[Any, ...], int]:
    s = nx.critterbot.PenSimulator(seed)
    return s.run(steps), s.steps


# (name, kind of the argument, its valid value, the call with that argument replaced)
SITES: list[tuple[str, str, object, Callable[[Any], object]]] = [
    ("LearnerBank.step phi", "index", PHIS[0], lambda v: bank_state(_step(phi=v))),
    ("LearnerBank.step phi_next", "index", PHIS[1], lambda v: bank_state(_step(phi_next=v))),
    ("LearnerBank.step cumulants", "value", CUMULANTS[0], lambda v: bank_state(_step(cumulants=v))),
    ("LearnerBank.step gammas", "value", GAMMAS[0], lambda v: bank_state(_step(gammas=v))),
    ("LearnerBank.run phis", "index", PHIS, lambda v: _run(phis=v)),
    ("LearnerBank.run cumulants", "value", CUMULANTS, lambda v: _run(cumulants=v)),
    ("LearnerBank.run gammas", "value", GAMMAS, lambda v: _run(gammas=v)),
    ("LearnerBank.run record", "index", np.array([3, 0]), lambda v: _run(record=v)),
    ("LearnerBank.predict", "index", PHIS[2], lambda v: bank().predict(v)),
    ("LearnerBank.weights", "index", np.int64(2), lambda v: bank().weights(v)),
    ("LearnerBank.trace", "index", np.int64(1), lambda v: bank().trace(v).copy()),
    ("LearnerBank.trace_scale", "index", np.int64(1), lambda v: bank().trace_scale(v)),
    ("LearnerBank threads", "index", np.int64(1), lambda v: _threads(v)),
    ("LearnerBank group_of", "index", np.array(GROUP_OF), lambda v: bank_state(_bank_with(group_of=v))),
    ("LearnerBank feature_dimension", "index", np.int64(N), lambda v: bank_state(_bank_with(n=v))),
    ("LearnerBank float32 run cumulants", "value", CUMULANTS, lambda v: _run(cumulants=v, dtype=np.float32)),
    ("LearnerBank.restore_state", "bytes", None, lambda v: bank().restore_state(v)),
    ("LearnerBank.set_weights", "value", np.full((P, N), 0.25), lambda v: _set_weights(v)),
    ("LearnerBank rebase_every", "index", np.int64(3), lambda v: bank_state(_bank_with(rebase_every=v))),
    ("GTD LearnerBank.step rhos", "value", RHOS[0], lambda v: _gtd_step(v)),
    ("GTD LearnerBank.run rhos", "value", RHOS, lambda v: _gtd_run(v)),
    ("GTD LearnerBank.secondary_weights", "index", np.int64(2), lambda v: gtd().secondary_weights(v)),
    ("GTD LearnerBank.restore_state", "bytes", None, lambda v: gtd().restore_state(v)),
    ("TileCoder ranges", "value", np.array([[0.0, 1.0]] * 3), lambda v: coder_state(coder(ranges=v))),
    ("TileCoder seed", "index", np.int64(4), lambda v: coder_state(coder(seed=v))),
    ("TileCoder hash_memory", "index", np.int64(0), lambda v: coder_state(coder(hash_memory=v))),
    ("TileCoder.encode", "value", SENSORS[0], lambda v: coder().encode(v)),
    ("TileCoder.encode_batch", "value", SENSORS, lambda v: coder().encode_batch(v)),
    ("strip inputs", "index", np.array([0, 2]), lambda v: nx.strip(4, 2, v)),
    ("strip resolution", "index", np.int64(4), lambda v: nx.strip(v, 2, [0])),
    ("joint pairs", "index", np.array([[0, 1], [1, 2]]), lambda v: nx.joint(4, 2, v)),
    ("Horde.run sensors", "value", SENSORS, lambda v: horde_run(sensors=v)),
    ("Horde.run phis", "index", PHIS, lambda v: horde_run(phis=v)),
    ("Horde.run signal", "value", SIGNAL, lambda v: horde_run(signal=v)),
    ("Horde.run gamma", "value", GAMMA_VALUES, lambda v: horde_run(gamma=v)),
    ("Horde.run record", "index", np.array([2]), lambda v: horde_run(record=v)),
    ("Horde.run policy", "value", POLICY_VALUES, lambda v: off_policy_run(policy=v)),
    ("Horde.run behaviour", "value", BEHAVIOUR_VALUES, lambda v: off_policy_run(behaviour=v)),
    ("Horde.rhos behaviour", "value", BEHAVIOUR_VALUES,
     lambda v: off_policy_horde().rhos(SENSORS, PHIS, policies={"p": POLICY_VALUES}, behaviour=v)),
    ("Horde.cumulants phis", "index", PHIS,
     lambda v: horde().cumulants(SENSORS, v, signals={"s": SIGNAL}, gammas={"g": GAMMA_VALUES})),
    ("Horde.evaluate phi_next", "index", PHIS[1],
     lambda v: horde().evaluate(SENSORS[1], v, signals={"s": 0.5}, gammas={"g": 0.5})),
    ("Horde.add_sensor", "index", np.int64(1), lambda v: horde().add_sensor(v, gamma=0.5, lambda_=0.5)),
    ("Horde.add_feature", "index", np.int64(7), lambda v: horde().add_feature(v, gamma=0.5, lambda_=0.5)),
    ("Horde sensor_count", "index", np.int64(3), lambda v: len(nx.Horde(v, N))),
    ("returns cumulants", "value", CUMULANTS, lambda v: nx.eval.returns(v, GAMMAS, GROUP_OF).values),
    ("returns gammas", "value", GAMMAS, lambda v: nx.eval.returns(CUMULANTS, v, GROUP_OF).values),
    ("returns constant gammas", "value", np.array([0.5, 0.9, 0.0, 1.0]),
     lambda v: nx.eval.returns(CUMULANTS, v).values),
    ("returns group_of", "index", np.array(GROUP_OF), lambda v: nx.eval.returns(CUMULANTS, GAMMAS, v).values),
    ("OfflineOptimum.add phis", "index", PHIS, lambda v: optimum_add(v, np.ones((3, 2)))),
    ("OfflineOptimum.add returns", "value", np.ones((3, 2)), lambda v: optimum_add(PHIS, v)),
    ("OfflineOptimum sizes", "index", np.int64(N), lambda v: nx.eval.OfflineOptimum(v, v).gvf_count),
    ("OfflineSolution.predict", "index", PHIS, lambda v: solution().predict(v)),
    ("OfflineOptimum.training_rmse", "object", None, lambda v: nx.eval.OfflineOptimum(N, 2).training_rmse(v)),
    ("LearningCurve.run predictions", "value", np.full((2, P), 0.5), lambda v: curve_run(v, CUMULANTS, CURVE_GAMMAS)),
    ("LearningCurve.run cumulants", "value", CUMULANTS, lambda v: curve_run(np.zeros((2, P)), v, CURVE_GAMMAS)),
    ("LearningCurve.run gammas", "value", CURVE_GAMMAS,
     lambda v: curve_run(np.zeros((2, P)), CUMULANTS, v)),
    ("LearningCurve discount_of", "index", np.array(GROUP_OF),
     lambda v: nx.eval.LearningCurve([nx.eval.Discount.constant(0.5)] * 2, v).horizons),
    ("LearningCurve ranges", "value", np.array([[0.0, 1.0]] * P),
     lambda v: nx.eval.LearningCurve([nx.eval.Discount.constant(0.5)], [0] * P, ranges=v).horizons),
    ("LearningCurve.final_rmse", "index", np.int64(1), lambda v: _finished_curve().final_rmse(v)),
    ("critterbot.normalise", "value", RAW, lambda v: nx.critterbot.normalise(v)),
    ("critterbot.motor_power", "value", np.full(53, 0.5), lambda v: nx.critterbot.motor_power(v)),
    ("critterbot.light_saturation_gamma", "value", np.full(53, 0.5),
     lambda v: nx.critterbot.light_saturation_gamma(v)),
    ("MissingValues.apply raw", "value", RAW, lambda v: missing_apply(v)),
    ("MissingValues.apply first_step", "index", np.int64(3), lambda v: missing_apply(RAW, first_step=v)),
    ("PenSimulator seed", "index", np.int64(2), lambda v: simulator_run(seed=v)),
    ("PenSimulator.run steps", "index", np.int64(5), lambda v: simulator_run(steps=v)),
    ("PenSimulator.restore_state", "bytes", None, lambda v: nx.critterbot.PenSimulator(1).restore_state(v)),
    ("PenSimulator.step action", "index", np.int64(6), lambda v: _forced_step(v)),
    ("PenSimulator.reseed", "index", np.int64(9), lambda v: _reseeded(v)),
    ("Pipeline.start", "value", PIPE_X[0], lambda v: _pipeline(start=v)),
    ("Pipeline.step", "value", PIPE_X[1], lambda v: _pipeline(step=v)),
    ("Pipeline.run", "value", PIPE_X[1:], lambda v: _pipeline(rows=v)),
    ("Pipeline.run record", "index", np.array([0, 2]), lambda v: _pipeline(record=v)),
    ("Pipeline.weights", "index", np.int64(1), lambda v: cast(nx.Pipeline, _pipeline()).weights(v)),
    ("Pipeline.restore_state", "bytes", None, lambda v: cast(nx.Pipeline, _pipeline()).restore_state(v)),
]


def _pipeline(start: ArrayLike | None = None, step: ArrayLike | None = None, rows: ArrayLike | None = None,
              record: ArrayLike | None = None) -> nx.Pipeline | bytes | tuple[NDArray[Any], bytes]:
    coder = nx.TileCoder([(0.0, 1.0)] * 2, [nx.strip(4, 2, [0, 1])], seed=1)
    horde = nx.Horde(2, coder.dimension)
    for gamma in (0.0, 0.5, 0.9):
        horde.add_sensor(0, gamma=gamma, lambda_=0.5, scaled=True)
    p = nx.Pipeline(coder, horde, alpha=0.1, dtype=np.float64)
    p.start(PIPE_X[0] if start is None else start)
    if step is not None:
        p.step(step)
    if rows is not None or record is not None:
        return p.run(PIPE_X[1:] if rows is None else rows, record=record), p.save_state()
    return p if start is None and step is None else p.save_state()


def _step(phi: ArrayLike = PHIS[0], phi_next: ArrayLike = PHIS[1], cumulants: ArrayLike = CUMULANTS[0],
          gammas: ArrayLike = GAMMAS[0]) -> nx.LearnerBank:
    b = bank()
    b.step(phi, phi_next, cumulants, gammas)
    return b


def _run(phis: ArrayLike = PHIS, cumulants: ArrayLike = CUMULANTS, gammas: ArrayLike = GAMMAS,
         record: ArrayLike | None = None,
         dtype: type[np.floating[Any]] = np.float64) -> tuple[NDArray[Any], BankState]:
    b = nx.LearnerBank(N, GROUPS, GROUP_OF, alpha=0.05, dtype=dtype)
    out = b.run(phis, cumulants, gammas, record=record)
    return out, bank_state(b)


def _threads(v: int) -> int:
    b = bank()
    b.threads = v
    return b.threads


def _bank_with(group_of: ArrayLike = GROUP_OF, n: int = N, rebase_every: int = 1000) -> nx.LearnerBank:
    b = nx.LearnerBank(n, GROUPS, group_of, alpha=0.05, rebase_every=rebase_every)
    b.run(PHIS, CUMULANTS, GAMMAS)
    return b


def _set_weights(weights: ArrayLike) -> BankState:
    b = bank()
    b.set_weights(weights)
    b.step(PHIS[1], PHIS[2], CUMULANTS[0], GAMMAS[0])
    return bank_state(b)


def _finished_curve() -> nx.eval.LearningCurve:
    c = curve()
    c.run(np.zeros((200, P)), np.tile(CUMULANTS, (100, 1)), np.tile(CURVE_GAMMAS, (100, 1)))
    return c


def same(a: object, b: object) -> bool:
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, (np.ndarray, list)) or isinstance(b, (np.ndarray, list)):
        try:
            return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
        except (TypeError, ValueError):
            return False
    return a == b or (a != a and b != b)


@pytest.mark.parametrize("name,kind,valid,call", SITES, ids=[s[0] for s in SITES])
def test_every_argument_takes_any_value_without_harm(name: str, kind: str, valid: object,
                                                    call: Callable[[Any], object]) -> None:
    values = variants(valid) if valid is not None else ODD + [bytearray(b"\x00" * 8), np.zeros(8, np.uint8)]
    reference = call(valid) if valid is not None else None
    for value in values:
        try:
            result = call(value)
        except (ValueError, TypeError):
            continue
        except Exception as e:  # noqa: BLE001
            pytest.fail(f"{name} with {value!r:.80} raised {type(e).__name__}: {e}")
        if value is None:
            continue  # None is the documented default of the arguments that accept it
        # It was accepted: it must mean the same numbers in the argument's own dtype.
        exact = canonical(value, kind) if kind in ("index", "value") else None
        assert exact is not None, f"{name} accepted {value!r:.80}, which has no exact {kind} form"
        expected = call(exact)
        assert same(result, expected), f"{name} with {value!r:.80} gave another result than {exact!r:.80}"
    if reference is not None:
        assert same(call(valid), reference)  # the valid call still works, the same way


def test_the_sites_cover_every_class() -> None:
    covered = {name.split(" ")[0].split(".")[0] for name, *_ in SITES}
    for cls in ["LearnerBank", "TileCoder", "Horde", "OfflineOptimum", "OfflineSolution", "LearningCurve",
                "MissingValues", "PenSimulator", "returns", "strip", "joint", "critterbot", "Pipeline"]:
        assert cls in covered, cls
    assert len(list(itertools.chain(*[variants(s[2]) for s in SITES if s[2] is not None]))) > 1500
