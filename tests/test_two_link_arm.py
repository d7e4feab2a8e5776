"""The two-link arm as a system (TwoLinkArm.ssp, fxsmc.fmi.systems.TWO_LINK_ARM): its
generated sources, its parameter sets per component, the library loop against its golden
traces, and (slow) every FMU engine against the library and the golden traces.

Tolerances: the library loop reproduces its golden trace to 1e-9 relative to
(1 + |reference|) (as tests/test_golden.py: a different libm's last bits); the FMUs in
Gauss-Seidel order equal the library bit for bit; a Jacobi master is held to the committed
tests/reference/two-link-arm/tolerances-jacobi.json (how it was measured: its description
and docs/two-link-arm.md)."""
import os
from pathlib import Path

import numpy as np
import pytest

from fxsmc import parameters
from fxsmc.engines import inprocess_arm
from fxsmc.fmi import ssp, systems
from fxsmc.results import golden, traces

ROOT = Path(__file__).parents[1]
REF = ROOT / "tests" / "reference"
ARM = systems.TWO_LINK_ARM
SETS = list(ARM.set_names())
SIGNALS = [c for c in ARM.columns if c != "time"]


def test_arm_ssp_sources_are_current():
    files = ssp.sources(ARM)
    assert sorted(files) == sorted(os.listdir(ROOT / ARM.sources))
    for name, text in files.items():
        assert (ROOT / ARM.sources / name).read_text() == text, f"regenerate {name}"


def test_arm_sources_are_valid_ssp_1_0():
    assert ssp.schema_problems(ROOT / ARM.sources / ssp.SSD_NAME, "ssd") == []
    for name in SETS:
        for comp in ARM.components:
            path = ROOT / ARM.sources / ssp.ssv_name(name, comp)
            assert ssp.schema_problems(path, "ssv") == [], path.name


def test_the_ssd_wires_what_the_interface_says():
    """22 connections, each joint's controller fed by its own reference and joint, and its
    u_applied by the torque block's v_applied of that joint; no controller's f connected."""
    links = set(ARM.connections)
    assert len(links) == len(ARM.connections) == 22
    for i in (1, 2):
        c = f"controller{i}"
        assert {((f"reference{i}", s), (c, s)) for s in ("q_ref", "qd_ref", "qdd_ref")} <= links
        assert (("arm", f"q{i}"), (c, "q")) in links and (("arm", f"qd{i}"), (c, "qd")) in links
        assert ((c, "u"), ("torque", f"v{i}")) in links
        assert (("torque", f"v{i}_applied"), (c, "u_applied")) in links
        assert (("torque", f"tau{i}"), ("arm", f"tau{i}")) in links
        assert (("arm", f"tau{i}_applied"), ("torque", f"tau{i}_applied")) in links
        assert not any(end == (c, "f") for _, end in links)
    for (a, av), (b, bv) in ARM.connections:      # every end is a declared signal
        assert av in {s.name for s in ARM.components[a].outputs}
        assert bv in {s.name for s in ARM.components[b].inputs}


def test_sets_differ_from_nominal_exactly_where_they_say():
    nominal = ARM.values("nominal")
    changed = {name: {k for k, v in ARM.values(name).items() if nominal[k] != v}
               for name in SETS}
    assert changed["payload-plus30"] == changed["payload-minus30"] == {"arm.m2", "arm.I2"}
    assert changed["li-joint1"] == {"controller1.controller"}
    assert changed["li-joint2"] == {"controller2.controller"}
    assert changed["noisy"] == {"arm.arm_noise_q", "arm.arm_noise_qd", "arm.arm_noise_seed",
                                "controller1.observer_L", "controller2.observer_L"}
    plus = ARM.values("payload-plus30")
    assert plus["arm.m2"] == 1.3 * plus["torque.m2_nominal"]
    assert plus["arm.I2"] == 1.3 * plus["torque.I2_nominal"]
    # nominal: the torque block's model is the arm's, and the controllers command
    # accelerations
    for f in ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "b1", "b2", "g"):
        assert nominal[f"arm.{f}"] == nominal[f"torque.{f}_nominal"]
    assert nominal["controller1.input_gain"] == nominal["controller2.input_gain"] == 1.0


def test_a_plain_name_sets_every_component_that_has_it_a_qualified_one_its_own():
    v = ARM.resolve({**ARM.values("nominal"), "lambda1": 5.0, "controller2.lambda2": 4.0})
    assert v["controller1.lambda1"] == v["controller2.lambda1"] == 5.0
    assert v["controller2.lambda2"] == 4.0 and v["controller1.lambda2"] == 3.0
    with pytest.raises(parameters.ParameterError, match="sigma = 1.5: must be in"):
        ARM.resolve({**ARM.values("nominal"), "controller1.sigma": 1.5})
    with pytest.raises(parameters.ParameterError, match="no component 'controller3'"):
        ARM.resolve({**ARM.values("nominal"), "controller3.sigma": 0.5})
    with pytest.raises(parameters.ParameterError, match="unknown parameter set 'nope'"):
        ARM.values("nope")


def _golden(name):
    return traces.read_csv(golden.path(REF, ARM, name))


@pytest.fixture(scope="module")
def library():
    """The library loop's trace of every set."""
    return {name: inprocess_arm.run(ARM.values(name)) for name in SETS}


@pytest.mark.parametrize("name", SETS)
def test_library_loop_matches_its_golden_trace(library, name):
    dev = golden.max_deviation(library[name], _golden(name), SIGNALS)
    assert all(d < 1e-9 for d, _ in dev.values()), dev


def swap_joints(trace):
    """The trace with joint 1's and joint 2's columns exchanged."""
    out = dict(trace)
    for s in systems.JOINT_SIGNALS:
        out[f"{s}_1"], out[f"{s}_2"] = trace[f"{s}_2"], trace[f"{s}_1"]
    return out


def test_golden_comparison_fails_for_the_other_joint_or_another_set(library):
    """Negative controls: joint 2's golden trace read as joint 1's, and the payload set's
    run against the nominal golden, each fail the 1e-9 comparison by far."""
    ref = _golden("nominal")
    dev = golden.max_deviation(swap_joints(library["nominal"]), ref, SIGNALS)
    assert dev["e1_1"][0] > 1e-2 and dev["q_ref_2"][0] > 1e-2
    dev = golden.max_deviation(library["payload-plus30"], ref, SIGNALS)
    assert dev["tau_1"][0] > 1e-3 and dev["d_hat_2"][0] > 1e-3


def test_nominal_both_joints_settle_below_1e_3_rad_by_2_5_s(library):
    """The page's claim (docs/two-link-arm.md): from 1 rad errors, the paper's gains bring
    each joint's |e1| below 1e-3 rad by 2.5 s and keep it there to the end."""
    tr = library["nominal"]
    t = tr["time"]
    for i in (1, 2):
        e1 = np.abs(tr[f"e1_{i}"])
        assert e1[0] == pytest.approx(1.0) and np.max(e1[t >= 2.5]) < 1e-3, i
        assert np.max(e1[(t > 1.0) & (t < 2.0)]) > 1e-3        # not before: the bound bites
