"""The two-link arm as a system (TwoLinkArm.ssp, fxsmc.fmi.systems.TWO_LINK_ARM): its
generated sources, its parameter sets per component, the library loop against its golden
traces, and (slow) every FMU engine against the library and the golden traces.

Tolerances: the library loop reproduces its golden trace to 1e-9 relative to
(1 + |reference|) (as tests/test_golden.py: a different libm's last bits); the FMUs in
Gauss-Seidel order equal the library bit for bit; a Jacobi master is held to the committed
fmu_src/fxsmc/golden/two-link-arm/tolerances-jacobi.json (how it was measured: its description
and docs/two-link-arm.md)."""
import os
from pathlib import Path

import numpy as np
import pytest

from fxsmc import parameters
from fxsmc import resources
from fxsmc.engines import inprocess_arm
from fxsmc.fmi import ssp, systems
from fxsmc.results import golden, traces

ROOT = Path(__file__).parents[1]
REF = resources.GOLDEN           # the golden traces, package data (fxsmc/golden)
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


def test_a_sets_changes_apply_in_their_order_a_later_value_wins():
    """--set lambda1=5 --set controller2.lambda1=4: controller2's own value comes later and
    wins; given the other way round, the plain name sets both (negative control). The
    set's values are kept from one call to the next: the changes of a call are not."""
    v = ARM.values("nominal", **{"lambda1": 5.0, "controller2.lambda1": 4.0})
    assert (v["controller1.lambda1"], v["controller2.lambda1"]) == (5.0, 4.0)
    v = ARM.values("nominal", **{"controller2.lambda1": 4.0, "lambda1": 5.0})
    assert (v["controller1.lambda1"], v["controller2.lambda1"]) == (5.0, 5.0)
    v = ARM.values("nominal")
    assert (v["controller1.lambda1"], v["controller2.lambda1"]) == (3.0, 3.0)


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


# -- the FMUs (slow: the fmus fixture builds them) -------------------------------------------
from fxsmc import engines                                      # noqa: E402
from fxsmc.cli import main                                     # noqa: E402
from fxsmc.engines import omsimulator                          # noqa: E402
from fxsmc.engines.trace import SimulationError                # noqa: E402
from fxsmc.results import validate                             # noqa: E402
from conftest import require_ecos, require_tool                # noqa: E402

GAUSS_SEIDEL = validate.load_tolerances(REF / "two-link-arm" / "tolerances-gauss-seidel.json")
JACOBI = validate.load_tolerances(REF / "two-link-arm" / "tolerances-jacobi.json")


@pytest.fixture(scope="module")
def arm_ssp(fmus):
    return fmus[ARM.file]


def failures(trace, name, tmp_path, tolerances):
    """The signals of `trace` outside the committed tolerances of set `name`'s golden."""
    path = tmp_path / f"{name}.csv"
    traces.write_csv(path, trace, ARM.columns)
    return [(r.name, r.worst, r.worst_time) for r in
            validate.compare_each(path, golden.path(REF, ARM, name), tolerances)
            if not r.passed]


@pytest.fixture(scope="module")
def jacobi(arm_ssp):
    """Our fmpy master's trace of every set in Jacobi order."""
    return {name: engines.run(ARM.values(name), "fmpy", order="jacobi", ssp=arm_ssp)
            for name in SETS}


def test_the_ssp_holds_every_set_as_its_record_says(arm_ssp):
    system = ssp.load(arm_ssp)
    assert system.spec is ARM and sorted(system.parameter_sets) == sorted(SETS)
    assert {c.name: c.fmu.name for c in system.components.values()} == {
        c: m.fmu_file("native") for c, m in ARM.components.items()}
    # both controllers run the very file the single-link loop runs
    assert system.components["controller1"].fmu == system.components["controller2"].fmu
    for name in SETS:
        read = ssp.read_set(system, name)
        assert read == {k: v for k, v in ARM.values(name).items() if k not in ("step", "stop")}


@pytest.mark.parametrize("name", SETS)
def test_fmpy_gauss_seidel_equals_the_library_bit_for_bit(arm_ssp, library, tmp_path, name):
    trace = engines.run(ARM.values(name), "fmpy", ssp=arm_ssp)
    for c in ARM.columns:
        assert np.array_equal(trace[c], library[name][c]), c
    assert failures(trace, name, tmp_path, GAUSS_SEIDEL) == []


def test_the_fmi3_fmus_and_the_pythonfmu_ones_give_the_library_loop_too(arm_ssp):
    v = ARM.values("payload-plus30", stop=1.0)
    lib = inprocess_arm.run(v)
    fmi3 = engines.run(v, "fmpy", ssp=arm_ssp, controller_fmu="fmi3", plant_fmu="fmi3")
    python = engines.run(v, "fmpy", ssp=arm_ssp, controller_fmu="python", plant_fmu="python")
    for c in ARM.columns:
        assert np.array_equal(fmi3[c], lib[c]), c
        np.testing.assert_allclose(python[c], lib[c], rtol=1e-12, atol=1e-12, err_msg=c)
    # the lagged mode (libcosim's) is the same in the Python, FMI 2.0 and FMI 3.0 torque
    # blocks, its actuator-limit correction too (both joints' commands exceed their limits)
    lag = {**v, "torque.v_applied_feedthrough": False, "arm.tau1_max": 100.0,
           "arm.tau2_max": 40.0}
    runs = [engines.run(lag, "fmpy", order="jacobi", ssp=arm_ssp, controller_fmu=k,
                        plant_fmu=k) for k in ("native", "fmi3", "python")]
    assert np.max(np.abs(runs[0]["tau_1"])) > 100.0 and np.max(np.abs(runs[0]["tau_2"])) > 40
    for c in ARM.columns:
        assert np.array_equal(runs[1][c], runs[0][c]), c
        np.testing.assert_allclose(runs[2][c], runs[0][c], rtol=1e-12, atol=1e-12, err_msg=c)


@pytest.mark.parametrize("name", SETS)
def test_fmpy_jacobi_passes_the_golden_trace_with_the_jacobi_tolerances(jacobi, tmp_path,
                                                                        name):
    assert failures(jacobi[name], name, tmp_path, JACOBI) == []


def test_a_wrong_set_or_the_other_joint_fails_the_committed_tolerances(arm_ssp, jacobi,
                                                                       tmp_path):
    """Negative controls: the payload set's FMU run against the nominal golden (Gauss-Seidel
    tolerances), joint 2 read as joint 1 (Jacobi tolerances), Li's law on the wrong joint."""
    wrong = engines.run(ARM.values("payload-plus30"), "fmpy", ssp=arm_ssp)
    assert {"tau_1", "d_hat_1", "e1_1"} <= {f[0] for f in failures(wrong, "nominal", tmp_path,
                                                                   GAUSS_SEIDEL)}
    swapped = {f[0] for f in failures(swap_joints(jacobi["nominal"]), "nominal", tmp_path,
                                      JACOBI)}
    assert {"q_1", "q_ref_1", "e1_1", "q_2", "q_ref_2"} <= swapped
    assert {"e1_1", "e1_2", "v_1", "v_2"} <= {f[0] for f in failures(
        jacobi["li-joint2"], "li-joint1", tmp_path, JACOBI)}


@pytest.mark.omsimulator
@pytest.mark.parametrize("name", SETS)
def test_omsimulator_passes_the_golden_trace_and_equals_our_jacobi_master(arm_ssp, jacobi,
                                                                          tmp_path, name):
    """OMSimulator reads the SSD with its own parser (units checked: the controllers' u and
    u_applied connectors carry rad/s2 here) and propagates the torque block's direct
    feedthrough as our master does: equal to 1e-8 (measured: 3.5e-9, Li's law on joint 1;
    its clock is a sum of steps)."""
    require_tool("OMSimulator", find=omsimulator.find)
    log = []
    trace = engines.run(ARM.values(name), "omsimulator", order="jacobi", ssp=arm_ssp, log=log)
    assert log == []
    assert failures(trace, name, tmp_path, JACOBI) == []
    for c in ARM.columns:
        np.testing.assert_allclose(trace[c], jacobi[name][c], rtol=1e-8, atol=1e-8, err_msg=c)


LAGGED = "torque.v_applied_feedthrough"


@pytest.mark.parametrize("name", SETS)
def test_the_lagged_torque_block_equals_the_feedthrough_in_our_jacobi_master(arm_ssp, jacobi,
                                                                             name):
    """v_applied_feedthrough = false (libcosim's setting) computes at doStep what re-reading
    v_applied after the arm's step gives: bit for bit while nothing saturates (no set
    does)."""
    lagged = engines.run({**ARM.values(name), LAGGED: False}, "fmpy", order="jacobi",
                         ssp=arm_ssp)
    for c in ARM.columns:
        assert np.array_equal(lagged[c], jacobi[name][c]), c


@pytest.mark.libcosim
@pytest.mark.parametrize("name", SETS)
def test_libcosim_passes_the_golden_trace_and_equals_our_jacobi_master(arm_ssp, jacobi,
                                                                       tmp_path, name):
    """libcosim reads outputs only after doStep: its engine runs the torque block with
    v_applied_feedthrough = false; it then equals our Jacobi master to 1e-8 (measured: at
    most 4e-11 relative, docs/two-link-arm.md) and passes the Jacobi tolerances."""
    trace = engines.run(ARM.values(name), "libcosim", order="jacobi", ssp=arm_ssp)
    assert failures(trace, name, tmp_path, JACOBI) == []
    for c in ARM.columns:
        np.testing.assert_allclose(trace[c], jacobi[name][c], rtol=1e-8, atol=1e-8,
                                   err_msg=c)


@pytest.mark.ecos
@pytest.mark.parametrize("name", ["nominal", "li-joint2"])
def test_ecos_and_fmpy_ssp_run_the_arm_with_the_lagged_torque_block(arm_ssp, jacobi,
                                                                     tmp_path, name):
    """Ecos and fmpy's simulate_ssp also read outputs after doStep only: their records run
    the torque block lagged, as libcosim's does (with the set's feedthrough the arm diverges
    in both within 0.1 s: measured). Ecos then equals our Jacobi master to 1e-8 (measured
    3e-12 against libcosim) and passes the Jacobi tolerances; simulate_ssp, which exchanges
    nothing before its first step, equals our Jacobi master with every input 0 at its first
    step (its trace from t = h)."""
    from fxsmc.engines import fmpy_master
    require_ecos()
    trace = engines.run(ARM.values(name), "ecos", ssp=arm_ssp)
    assert failures(trace, name, tmp_path, JACOBI) == []
    for c in ARM.columns:
        np.testing.assert_allclose(trace[c], jacobi[name][c], rtol=1e-8, atol=1e-8, err_msg=c)
    runner = engines.run(ARM.values(name), "fmpy-ssp", ssp=arm_ssp)
    ours = fmpy_master.simulate({**ARM.values(name), LAGGED: False}, ssp.load(arm_ssp), "jacobi",
                           initial_exchange=False)
    tol = 1e-6 if name.startswith("li") else 1e-9      # Li's sig(s)^0.5, as on libcosim
    for c in ARM.columns:
        np.testing.assert_allclose(runner[c], ours[c][1:], rtol=0, atol=tol, err_msg=c)


@pytest.mark.libcosim
def test_libcosim_with_the_feedthrough_setting_pairs_v_applied_late_and_the_arm_diverges(
        arm_ssp):
    """Negative control: with v_applied_feedthrough = true libcosim (which never reads
    v_applied again after setting tau_applied) hands the controllers v_applied one step late;
    their observers take that for a disturbance and the arm diverges within 0.1 s."""
    from fxsmc.engines import libcosim
    from fxsmc.engines.engine import Request
    from fxsmc.engines.trace import check_diverged
    values = ARM.values("nominal", stop=0.2)
    assert values["torque.v_applied_feedthrough"] is True         # the set's (and default)
    with pytest.raises(SimulationError, match="diverged"):     # as given, not as the record
        check_diverged(libcosim.run(values, ssp.load(arm_ssp), Request("jacobi")), ARM)


@pytest.mark.libcosim
def test_libcosim_runs_the_lagged_setting_given_or_not(arm_ssp, tmp_path):
    """The engine's record sets v_applied_feedthrough = false: the same trace with the set's
    true, with --set ...=false, and as our Jacobi master runs false."""
    runs = []
    for extra in ([], ["--set", "torque.v_applied_feedthrough=false"]):
        out = tmp_path / f"run{len(runs)}"
        assert main(["simulate", "--ssp", str(arm_ssp), "--engine", "libcosim", "--stop",
                     "0.2", *extra, "--out", str(out)]) == 0
        runs.append(traces.read_csv(out / "trace.csv"))
    ours = engines.run({**ARM.values("nominal", stop=0.2), LAGGED: False}, "fmpy",
                       order="jacobi", ssp=arm_ssp)
    for c in ARM.columns:
        assert np.array_equal(runs[0][c], runs[1][c]), c
        np.testing.assert_allclose(runs[0][c], ours[c], rtol=1e-8, atol=1e-8, err_msg=c)


def test_the_lagged_setting_in_gauss_seidel_order_is_refused_by_the_tube(arm_ssp, tmp_path):
    """Negative control: in Gauss-Seidel order the arm integrates the torque block's tau of
    the same step, so the lagged setting pairs v_applied with the step before: the run
    diverges or the golden trace's tube catches it."""
    v = {**ARM.values("nominal"), LAGGED: False}
    try:
        trace = engines.run(v, "fmpy", ssp=arm_ssp)
    except SimulationError:
        return
    assert {"d_hat_1", "d_hat_2"} & {f[0] for f in failures(trace, "nominal", tmp_path,
                                                            JACOBI)}


def test_the_cli_runs_a_set_per_joint_and_applies_it_to_the_right_joint(arm_ssp, library,
                                                                        tmp_path, capsys):
    out = tmp_path / "li2"
    assert main(["simulate", "--ssp", str(arm_ssp), "--parameter-set", "li-joint2",
                 "--engine", "fmpy", "--out", str(out)]) == 0
    trace = traces.read_csv(out / "trace.csv")
    li2 = golden.max_deviation(trace, golden.decimate(library["li-joint2"], 1), SIGNALS)
    assert all(d == 0.0 for d, _ in li2.values())
    li1 = golden.max_deviation(trace, golden.decimate(library["li-joint1"], 1), ["e1_1"])
    assert li1["e1_1"][0] > 1e-2
    import json
    m = json.loads((out / "metrics.json").read_text())
    assert set(m) == {"joint1", "joint2", "fmus"}
    assert m["joint2"]["settling_time"]["0.001"] < 1.0
    assert (out / "plot.png").is_file()
    assert "li-joint2: joint1: IAE" in capsys.readouterr().out
    # a qualified --set reaches its own controller only
    assert main(["simulate", "--ssp", str(arm_ssp), "--set", "controller2.lambda1=4",
                 "--stop", "0.5", "--engine", "fmpy", "--out", str(tmp_path / "q")]) == 0
    q = traces.read_csv(tmp_path / "q" / "trace.csv")
    ref = inprocess_arm.run(ARM.values("nominal", **{"controller2.lambda1": 4.0}, stop=0.5))
    assert np.array_equal(q["S_2"], ref["S_2"]) and np.array_equal(q["S_1"], ref["S_1"])
    assert not np.array_equal(q["S_2"], library["nominal"]["S_2"][:501])


@pytest.mark.parametrize("argv, message", [
    # the native engine runs the single-link loop's library loop only: one line
    (["--engine", "native"], "--engine native runs the library loop of ClosedLoop only; "
                             "TwoLinkArm runs on its FMUs: --engine fmpy, cmaster, libcosim"),
    (["--set", "controller3.lambda1=2"], "no component 'controller3'"),
    (["--set", "controller1.sigma=2"], "sigma = 2.0: must be in (0, 1)"),
    # a name no component of the arm has, or a qualified one its component lacks
    (["--set", "m=3"], "m: no component of TwoLinkArm has it"),
    (["--set", "controller1.m1=3"], "controller1.m1: component 'controller1' of TwoLinkArm "
                                    "has no parameter 'm1'"),
    (["--set", "arm.m1_nominal=3"], "component 'arm' of TwoLinkArm has no parameter"),
    # a value the engine would not run is refused, not overridden in silence
    (["--engine", "libcosim", "--set", "torque.v_applied_feedthrough=true"],
     "--set torque.v_applied_feedthrough=true: --engine libcosim runs v_applied_feedthrough "
     "= false (it reads v1_applied, v2_applied only after doStep)"),
])
def test_the_cli_refuses_a_bad_arm_request_in_one_line(arm_ssp, tmp_path, capsys, argv,
                                                       message):
    assert main(["simulate", "--ssp", str(arm_ssp), *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and not (tmp_path / "o").exists()


# -- bounds and campaign -----------------------------------------------------------------
from fxsmc.arm.dynamics import Links                           # noqa: E402
from fxsmc.campaigns import arm as arm_campaign, campaign, instances  # noqa: E402
from fxsmc.fmi.systems import TWO_LINK_ARM                     # noqa: E402


def test_the_lumped_disturbance_bound_is_the_largest_row_of_the_inverse_inertia():
    """Nominal: sup over q2 of |(M^-1)_j1| 2.5 + |(M^-1)_j2| 0.5 (Example 1's d on joint 1,
    0.5 sin 2t on joint 2), against numpy's inverse on a grid ten times finer; a mismatch
    has no bound unless one assumes |v| and |q'|, and then a larger one, growing with them."""
    v = ARM.values("nominal")
    bound = arm_campaign.lumped_disturbance_bound(v)
    links = Links.of(arm_campaign._component(v, "arm"))
    q2 = np.linspace(0.0, 2.0 * np.pi, 36001)
    m11, m12, m22 = (np.array([arm_campaign.M(links, x)[k] for x in q2]) for k in range(3))
    inv = np.linalg.inv(np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2))
    for r, j in enumerate((1, 2)):
        want = np.max(np.abs(inv[:, r, 0])) * 2.5 + np.max(np.abs(inv[:, r, 1])) * 0.5
        assert bound[j][0] == pytest.approx(want, rel=1e-6)
    assert bound[1][0] == pytest.approx(2.011, abs=1e-3) and bound[2][0] == pytest.approx(
        6.718, abs=1e-3)
    plus = ARM.values("payload-plus30")
    assert all(b is None for b, _ in arm_campaign.lumped_disturbance_bound(plus).values())
    small = arm_campaign.lumped_disturbance_bound(plus, v_max=100.0, qd_max=2.0)
    large = arm_campaign.lumped_disturbance_bound(plus, v_max=200.0, qd_max=5.0)
    for j in (1, 2):
        assert bound[j][0] < small[j][0] < large[j][0]
    assert large[1][0] == pytest.approx(380.86, abs=0.01)


def test_bounds_per_joint_on_the_command_line(arm_ssp, capsys):
    assert main(["bounds", "--ssp", str(arm_ssp), "--parameter-set", "li-joint1"]) == 0
    out = capsys.readouterr().out
    assert out.count("joint1: disturbance |d| <= 2.011 (M(q)^-1 d") == 1
    assert "joint2: disturbance |d| <= 6.718 (M(q)^-1 d" in out
    assert "not guaranteed: needs gamma*k2 = 0.1342 > sup|d - d_hat| = 5" in out
    assert main(["bounds", "--ssp", str(arm_ssp), "--parameter-set", "payload-plus30",
                 "--v-max", "200", "--qd-max", "5", "--d-tilde-max", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "joint1: disturbance |d| <= 380.9 (" in out
    t_r = [line for line in out.splitlines() if line.startswith("  t_r ")]
    assert len(t_r) == 2 and all("1.9087 s" in line for line in t_r)   # gamma*k2 > 0.1
    assert main(["bounds", "--v-max", "200"]) == 2


def test_a_campaign_run_of_the_arm_is_the_library_run_and_a_divergence_is_a_failed_row():
    fixed = {"reference2.ref_phase": 0.0, "stop": 3.0}
    vary = campaign.parse_vary("arm.q1_0+arm.q2_0=0.5,100")
    assert vary.name == "arm.q1_0+arm.q2_0" and vary.values == (0.5, 100.0)
    ok = campaign.run_one("TwoLinkArm:nominal", fixed, {vary.name: 0.5})
    v = ARM.values("nominal", **fixed, **{"arm.q1_0": 0.5, "arm.q2_0": 0.5})
    assert ok == dict(instances.metric_row(inprocess_arm.run(v), v, TWO_LINK_ARM), status="ok",
                      error="")
    assert 2.0 < ok["settling_0.001_1"] < 2.5 and 2.0 < ok["settling_0.001_2"] < 2.5
    bad = campaign.run_one("TwoLinkArm:nominal", fixed, {vary.name: 100.0})
    assert bad["status"] == "failed" and "Diverged" in bad["error"]
    assert set(bad) == set(instances.metric_columns(TWO_LINK_ARM)) | {"status", "error"}
    with pytest.raises(campaign.SpecError, match="take different values"):
        campaign.parse_vary("arm.q1_0+controller1.controller=1,2")


@pytest.mark.slow  # a Dask LocalCluster
def test_sweep_of_the_arm_writes_per_joint_rows_and_its_summary(arm_ssp, tmp_path, capsys):
    out = tmp_path / "sweep"
    assert main(["sweep", "--ssp", str(arm_ssp), "--set", "reference2.ref_phase=0",
                 "--vary", "arm.q1_0+arm.q2_0=log:1e-1:1e1:3", "--vary", "arm.m2=2.5,3.25",
                 "--stop", "3", "--workers", "2", "--out", str(out)]) == 0
    # the C master where every FMU is native (engines.default_for): the library loop's rows
    assert "6 runs (6 ok, 0 failed, cmaster engine," in capsys.readouterr().out
    import csv
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert len(rows) == 6 and all(float(r["settling_0.001_2"]) < 3.0 for r in rows)
    text = (out / "summary.md").read_text()
    assert "## joint1: settling time into |e1| <= 0.001 rad" in text and "runs/s" in text
    assert (out / "settling.png").read_bytes()[:4] == b"\x89PNG"


def test_tune_searches_both_joints_gains_and_refuses_the_guarantee(arm_ssp, tmp_path, capsys):
    """A tune of the arm searches the gains of both controllers at once (plain names set
    every component that has them) for the lowest total IAE, on its library loop; its
    Theorem 3.6 check needs a disturbance bound the SSP does not give: one line, exit 2."""
    path = tmp_path / "arm.ssp"
    path.write_bytes(arm_ssp.read_bytes())
    assert main(["tune", "--ssp", str(path), "--budget", "4", "--set", "stop=2",
                 "--workers", "1", "--no-fmu-check", "--out", str(tmp_path / "t")]) == 0
    out = capsys.readouterr().out
    assert "best of 4 evaluations" in out
    import csv
    with open(tmp_path / "t" / "runs.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "ok"]
    assert rows and all(float(r["IAE"]) == float(r["IAE_1"]) + float(r["IAE_2"])
                        for r in rows)
    assert main(["tune", "--ssp", str(path), "--budget", "4", "--guaranteed", "--out",
                 str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err
    assert "--guaranteed: Theorem 3.6's conditions need the disturbance's bound" in err
    assert err.count("\n") == 1
