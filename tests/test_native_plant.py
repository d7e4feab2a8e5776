"""The C plant, reference and closed loop (plant/Manipulator/ and plant/Reference/, fmu_src/engine/, fxsmc.engines.native)
back to back with the Python ones (fxsmc.paper.plant, fxsmc.engines.inprocess): bit-for-bit equality over
every disturbance kind, scale, mismatch, actuator limit, max_step below the step, variable
steps and seeded noise, the MT19937 port against CPython's random, and the native engine
against the in-process loop on every scenario, with its errors."""
import ctypes
import math
import random

import numpy as np
import pytest

from fxsmc import engines, parameters, scenarios
from fxsmc.engines import inprocess as simulate, native as ne
from fxsmc.engines.trace import Diverged, SimulationError
from fxsmc.paper.plant import Disturbance, Manipulator, Reference, Sensor

D = ctypes.c_double


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    from fxsmc.fmi import engine_library
    out = tmp_path_factory.mktemp("engine")
    engine_library.build(out, log=lambda s: None)
    return ne.library(out), out


def bits(x):
    """A double's bit pattern (so that -0.0 != 0.0 and NaN == NaN of the same payload)."""
    return np.float64(x).view(np.uint64)


def same(a, b):
    return bits(a) == bits(b)


def c_disturbance(kind, a, w, scale):
    return ne.fill(ne.FxDisturbance, {"disturbance": kind, "d_amplitude": a,
                                      "d_frequency": w, "d_scale": scale})


def c_manipulator(py, kind, a, w, scale):
    s = ne.FxManipulator(py.m, py.b, py.n, py.mn, py.bn, py.nn, py.max_step, py.u_max)
    s.d = c_disturbance(kind, a, w, scale)
    return s


KINDS = parameters.lookup("disturbance").choices
SCALES = (1.0, -1.0, 0.3, 2.5, 0.0)


@pytest.mark.parametrize("kind", KINDS)
def test_disturbance_every_kind_and_scale(lib, kind):
    lib = lib[0]
    times = [0.0, 1.0, 1.999999999999, 2.0 - 2e-13, 2.0 - 1e-12, 2.0, 2.0000000001, 3.3,
             5.9999999, 6.0, 6.5, 10.0, -0.5, 1e6]
    times += [random.Random(1).uniform(0, 10) for _ in range(50)]
    for scale in SCALES:
        for a, w in ((1.0, 1.0), (-0.7, 3.1), (2.0, 0.0)):
            py = Disturbance(kind, a, w, scale)
            c = c_disturbance(kind, a, w, scale)
            for t in times:
                assert same(lib.fx_disturbance(ctypes.byref(c), t), py(t)), (kind, scale, t)


def test_reference_sine_and_constant(lib):
    lib = lib[0]
    rng = random.Random(2)
    for kind in parameters.lookup("reference").choices:
        for _ in range(40):
            a, w, ph, off = (rng.uniform(-3, 3), rng.choice([0.0, 1.0, rng.uniform(0, 20)]),
                             rng.uniform(-4, 4), rng.uniform(-2, 2))
            py = Reference(kind, a, w, ph, off)
            c = ne.fill(ne.FxReference, {"reference": kind, "ref_amplitude": a,
                                         "ref_frequency": w, "ref_phase": ph,
                                         "ref_offset": off})
            for t in (0.0, 0.001, rng.uniform(0, 10), 1234.5):
                out = [D(), D(), D()]
                lib.fx_reference_eval(ctypes.byref(c), t, *out)
                assert all(same(x.value, y) for x, y in zip(out, py(t))), (kind, a, w, t)


PLANTS = [  # m, b, n, nominal (m, b, n) or None, max_step, u_max
    (1.0, 1.0, 1.0, None, 1e-3, 0.0),
    (1.3, 0.4, 2.0, (1.0, 1.0, 1.0), 1e-3, 0.0),          # mismatch
    (0.8, 0.0, -1.5, (0.9, 0.2, -1.0), 3e-4, 2.0),        # limit, max_step < step
    (1.0, 1.0, 1.0, None, 7e-4, 0.5),                     # limit, uneven split
]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("plant", range(len(PLANTS)))
def test_manipulator_advance_applied_f_nominal(lib, kind, plant):
    """advance over variable steps (some across the jumps at 2 and 6, some with a jump on a
    communication point, some longer than max_step), applied, f_nominal."""
    lib = lib[0]
    m, b, n, nominal, max_step, u_max = PLANTS[plant]
    rng = random.Random(plant * 10 + KINDS.index(kind))
    for scale in (1.0, -0.5):
        d = Disturbance(kind, 0.8, 2.0, scale)
        py = Manipulator(m, b, n, d, max_step, u_max, *(nominal or (None,) * 3))
        c = c_manipulator(py, kind, 0.8, 2.0, scale)
        q, qd, t = rng.uniform(-2, 2), rng.uniform(-2, 2), 0.0
        cq, cqd = D(q), D(qd)
        while t < 7.0:
            h = rng.choice([1e-3, 1e-3, 2.5e-3, 0.0137, 2.0 - t if t < 2.0 else 1e-3])
            u = rng.choice([rng.uniform(-5, 5), 0.0, 3.0, -3.0])
            ua = py.applied(u)
            assert same(lib.fx_manipulator_applied(ctypes.byref(c), u), ua)
            q, qd = py.advance(q, qd, t, h, ua)
            lib.fx_manipulator_advance(ctypes.byref(c), ctypes.byref(cq), ctypes.byref(cqd),
                                       t, h, ua)
            assert same(cq.value, q) and same(cqd.value, qd), (kind, plant, t, h)
            assert same(lib.fx_manipulator_f_nominal(ctypes.byref(c), q, qd),
                        py.f_nominal(q, qd))
            t += h
    assert same(lib.fx_manipulator_applied(ctypes.byref(c), math.nan), py.applied(math.nan))


SEEDS = (0, 1, 7, 12345, 2**31 - 1)


@pytest.mark.parametrize("seed", SEEDS)
def test_pyrandom_is_cpython_random(lib, seed):
    """random() and gauss() (with its cached second value) draw CPython's numbers."""
    lib = lib[0]
    r = ne.FxPyRandom()
    lib.fx_pyrandom_seed(ctypes.byref(r), seed)
    py = random.Random(seed)
    for i in range(1500):                   # past 624 words: the state is regenerated
        if i % 3 == 0:
            assert same(lib.fx_pyrandom_random(ctypes.byref(r)), py.random())
        else:
            mu, sd = (0.0, 1.0) if i % 2 else (0.5, 0.01)
            assert same(lib.fx_pyrandom_gauss(ctypes.byref(r), mu, sd), py.gauss(mu, sd))


@pytest.mark.parametrize("seed", SEEDS)
def test_sensor_noise(lib, seed):
    lib = lib[0]
    for noise in ((1e-3, 0.0), (0.0, 2e-2), (1e-3, 1e-2), (0.0, 0.0)):
        py = Sensor(*noise, seed=float(seed))
        c = ne.FxSensor()
        lib.fx_sensor_init(ctypes.byref(c), *noise, seed)
        for k in range(700):
            q, qd = math.sin(k), math.cos(3 * k)
            out = [D(), D()]
            lib.fx_sensor_measure(ctypes.byref(c), q, qd, *out)
            expect = py.measure(q, qd)
            assert same(out[0].value, expect[0]) and same(out[1].value, expect[1])


def assert_same_trace(a, b):
    assert a.keys() == b.keys()
    for c in a:
        assert a[c].shape == b[c].shape
        assert np.array_equal(a[c].view(np.uint64), b[c].view(np.uint64)), c


VARIANTS = [(name, {}) for name in scenarios.SCENARIOS] + [
    ("example1-case1", {"controller": "proposed-as-printed", "stop": 3.0}),
    ("example1-case1", {"controller": "proposed-discontinuous", "stop": 3.0}),
    ("example1-case1", {"noise_q": 1e-3, "noise_qd": 1e-2, "noise_seed": 3.0, "stop": 4.0}),
    ("example1-case1", {"noise_q": 1e-4, "noise_seed": 2147483647.0, "stop": 2.0}),
    ("example1-case2", {"m": 1.2, "b_viscous": 0.5, "n": 2.0, "stop": 4.0}),     # mismatch
    ("example1-case1", {"actuator_u_max": 3.0, "u_max": 5.0, "stop": 4.0}),
    ("example1-case1", {"disturbance": "sine", "d_amplitude": 0.7, "d_frequency": 3.0,
                        "d_scale": 2.0, "stop": 3.0}),
    ("example1-case1", {"disturbance": "constant", "d_amplitude": -0.4, "stop": 2.0}),
    ("example1-case1", {"disturbance": "none", "reference": "constant", "ref_offset": 0.3,
                        "stop": 2.0}),
    ("example1-case1", {"step": 3e-3, "max_step": 1e-3, "stop": 7.0}),
    ("example1-case1", {"step": 7e-4, "max_step": 3e-4, "d_scale": -1.5, "stop": 6.5}),
    ("example1-case1", {"observer": False, "ref_phase": 0.5, "ref_amplitude": 2.0,
                        "ref_frequency": 2.0, "q0": 0.5, "qd0": -1.0, "stop": 2.0}),
]


@pytest.mark.parametrize("scenario,sets", VARIANTS)
def test_native_engine_equals_inprocess(lib, scenario, sets):
    values = scenarios.values(scenario, **sets)
    assert_same_trace(ne.run(values, out=lib[1]), simulate.run(values))


@pytest.mark.slow  # builds the native engine's library
def test_engine_registered_builds_on_demand():
    values = scenarios.values("example1-case3", stop=0.5)
    assert_same_trace(engines.run(values, "native"), simulate.run(values))


def test_bad_parameter_named(lib):
    values = dict(scenarios.values("example1-case1"), sigma=1.5)
    with pytest.raises(ValueError, match="sigma"):
        simulate.run(values)
    with pytest.raises(parameters.ParameterError,
                       match=r"^invalid parameter: sigma = 1\.5: must be in \(0, 1\)$"):
        ne.run(values, out=lib[1])


def test_nan_input_named(lib):
    values = dict(scenarios.values("example1-case1"), q0=math.nan)
    with pytest.raises(ValueError, match="input q = nan"):
        simulate.run(values)
    with pytest.raises(SimulationError, match=r"^input q = nan at t = 0: must be finite$"):
        ne.run(values, out=lib[1])


def test_divergence_same_message(lib):
    """A wrong-signed input gain pushes the plant away: both raise Diverged, same text."""
    values = scenarios.values("example1-case1", input_gain=-1.0, observer=False)
    with pytest.raises(Diverged) as py:
        simulate.run(values)
    with pytest.raises(Diverged) as c:
        ne.run(values, out=lib[1])
    assert str(c.value) == str(py.value)
    assert "diverged at t = " in str(c.value)


def test_batch_size_amortises_and_balances():
    from fxsmc.campaigns.campaign import batch_size
    assert batch_size("native", 10000, 2) == 50
    assert batch_size("native", 40, 2) == 5            # four tasks per worker
    assert batch_size("inprocess", 10000, 2) == 4
    assert batch_size("fmpy", 10000, 2) == 1
    assert batch_size("native", 1, 8) == 1


@pytest.mark.slow  # the engine's library, a Dask LocalCluster
def test_campaign_native_batched_equals_inprocess(tmp_path, capsys):
    """Same rows (metrics to the last digit, failures with their reason) whichever engine,
    batched; the summary and the progress name the engine."""
    from fxsmc.campaigns import campaign
    from fxsmc.cli import main
    rows = {}
    for engine in ("native", "inprocess"):
        out = tmp_path / engine
        assert main(["sweep", "--scenario", "example1-case1", "--vary", "q0=-1,0.5,1e4",
                     "--vary", "controller=proposed,li", "--stop", "0.5", "--workers", "1",
                     "--engine", engine, "--out", str(out)]) == 0
        assert f"Engine: {engine}." in (out / "summary.md").read_text()
        assert f"{engine} engine" in capsys.readouterr().err
        rows[engine] = sorted(read_rows(out / "runs.csv"), key=lambda r: r["run"])
    assert len(rows["native"]) == 6
    assert rows["native"] == rows["inprocess"]
    failed = [r for r in rows["native"] if r["status"] == "failed"]
    assert [r["controller"] for r in failed] == ["li"] and "Diverged" in failed[0]["error"]
    assert campaign.default_engine() in ("native", "inprocess")


def read_rows(path):
    import csv
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))
