"""The systems shipped as SSPs, one record each: which model every component instantiates,
the connections, the trace the engines record, and the Gauss-Seidel order.

CLOSED_LOOP is the paper's single-link loop (ClosedLoop.ssp); TWO_LINK_ARM the two-link arm
with one FixedTimeSMC instance per joint over a computed-torque decoupling (TwoLinkArm.ssp,
docs/two-link-arm.md). The SSP writer and reader (fxsmc.fmi.ssp), every FMU engine and the
golden traces read these records, so that a system is described once.

Parameter values are one flat dict. In the single-link loop every name is one component's
(each component takes the names it has). Where two components have the same names (the two
controllers both have lambda1) a value is qualified by its component, "controller1.lambda1";
a qualified name wins over the plain one (`value`). Such a system's values also carry
"system": its name, so that an engine knows which loop to run.
"""
import math
from dataclasses import dataclass, field

from fxsmc import models, parameters, scenarios


@dataclass(frozen=True)
class SystemSpec:
    name: str                   # the ssd:System's name; its SSP is <name>.ssp
    description: str            # the ssd:System's description
    sources: str                # its SSD and SSVs, relative to the source root
    components: dict            # component -> fxsmc.models.Model, in the SSD's order
    connections: tuple          # ((from component, output), (to component, input))
    trace: dict                 # trace column (after "time") -> (component, output)
    sampled_after_step: frozenset   # components whose traced outputs are read after their
                                    # step at t_k (the rest: the samples at t_k, before it)
    gauss_seidel_first: tuple   # the Gauss-Seidel order (then every other component)
    watch: tuple                # columns whose size tells that the loop diverged
    default_set: str            # the set the SSD binds
    per_component: bool = False  # values qualified "component.name" (names repeat)
    # (component, connector) -> the unit its SSD connector declares where it is not its
    # FMU variable's (the arm's controllers: see ARM_CONNECTOR_UNITS)
    connector_units: dict = field(default_factory=dict)

    @property
    def file(self):
        return f"{self.name}.ssp"

    @property
    def columns(self):
        return ("time",) + tuple(self.trace)

    def set_names(self):
        return tuple(SETS[self.name])

    def values(self, set_name, **changes):
        """The resolved values of one parameter set, `changes` on top (plain names apply
        to every component that has them, qualified ones to theirs)."""
        if not self.per_component:
            return scenarios.values(set_name, **changes)
        try:
            _, overrides = SETS[self.name][set_name]
        except KeyError:
            raise parameters.ParameterError(
                f"unknown parameter set {set_name!r} of {self.name} (one of: "
                + ", ".join(SETS[self.name]) + ")") from None
        out = {"system": self.name}
        for comp, model in self.components.items():
            full = parameters.resolve({**BASE[self.name].get(comp, {}),
                                       **overrides.get(comp, {})})
            out.update({f"{comp}.{p.name}": full[p.name] for p in model.rows})
        sim = parameters.resolve({})
        out.update(step=sim["step"], stop=sim["stop"])
        return self.resolve({**out, **changes})

    def resolve(self, values):
        """`values` checked, each by its row's range; for a per-component system, plain
        names (other than step and stop) set every component that has them, in the order
        given (a later value wins: `--set lambda1=5 --set controller2.lambda1=4`)."""
        if not self.per_component:
            return parameters.resolve_single_link(values)
        out = {"system": self.name}
        for key, value in values.items():
            if key == "system":
                continue
            comp, _, name = key.rpartition(".")
            row = parameters.lookup(name)
            if comp and comp not in self.components:
                raise parameters.ParameterError(f"{key}: {self.name} has no component "
                                                f"{comp!r} (one of: {', '.join(self.components)})")
            if comp and row not in self.components[comp].rows:
                raise parameters.ParameterError(f"{key}: component {comp!r} of {self.name} "
                                                f"has no parameter {name!r}")
            row.check(value)
            if comp or row.component == "simulation":
                out[key] = value
                continue
            owners = [c for c, m in self.components.items() if row in m.rows]
            if not owners:
                raise parameters.ParameterError(f"{name}: no component of {self.name} has it")
            for c in owners:
                out[f"{c}.{name}"] = value
        return out


def value(values, component, name):
    """The value of `name` for `component`: its qualified value, else the plain one."""
    qualified = f"{component}.{name}"
    return values[qualified] if qualified in values else values[name]


def has_value(values, component, name):
    return f"{component}.{name}" in values or name in values


def component_values(values, component, names):
    """{name: value} of `component` for those of `names` that `values` has."""
    return {n: value(values, component, n) for n in names if has_value(values, component, n)}


def of_values(values):
    """The system whose loop `values` describe."""
    return BY_NAME[values.get("system", CLOSED_LOOP.name)]


# -- the single-link closed loop -------------------------------------------------------------
CLOSED_LOOP = SystemSpec(
    "ClosedLoop",
    "Chen & Krasnov (2025), section 4: the fixed-time sliding-mode controller with its "
    "disturbance observer on the single-link manipulator, tracking a reference",
    "ssp",
    {c: models.BY_COMPONENT[c] for c in ("reference", "controller", "plant")},
    ((("reference", "q_ref"), ("controller", "q_ref")),
     (("reference", "qd_ref"), ("controller", "qd_ref")),
     (("reference", "qdd_ref"), ("controller", "qdd_ref")),
     (("plant", "q"), ("controller", "q")),
     (("plant", "qd"), ("controller", "qd")),
     (("plant", "f_nominal"), ("controller", "f")),
     (("plant", "u_applied"), ("controller", "u_applied")),
     (("controller", "u"), ("plant", "u"))),
    # Plant and reference columns are the samples at t_k (before any step); the
    # controller's are its outputs after its step at t_k.
    {"q": ("plant", "q"), "qd": ("plant", "qd"), "q_ref": ("reference", "q_ref"),
     "e1": ("controller", "e1"), "e2": ("controller", "e2"), "S": ("controller", "S"),
     "u": ("controller", "u"), "d": ("plant", "d"), "d_hat": ("controller", "d_hat")},
    frozenset({"controller"}),
    ("controller", "plant"),
    ("q", "qd"),
    "example1-case1")

# -- the two-link arm ------------------------------------------------------------------------
JOINTS = (1, 2)
# One joint's columns, as the single-link loop names them; column "<signal>_<joint>".
# v is the joint's controller output u (an acceleration command, rad/s2 with input_gain 1),
# tau the torque the computed-torque block sends for it.
JOINT_SIGNALS = ("q", "qd", "q_ref", "e1", "e2", "S", "v", "tau", "d", "d_hat")


def joint_column(signal, joint):
    return f"{signal}_{joint}"


def joint_trace(trace, joint):
    """One joint's columns of an arm trace under the single-link loop's names (v as u), for
    the metrics and figures written for that loop."""
    out = {"time": trace["time"]}
    for s in JOINT_SIGNALS:
        out["u" if s == "v" else s] = trace[joint_column(s, joint)]
    return out


def _arm_connections():
    links = []
    for i in JOINTS:
        ref, ctrl = f"reference{i}", f"controller{i}"
        links += [((ref, s), (ctrl, s)) for s in ("q_ref", "qd_ref", "qdd_ref")]
        links += [(("arm", f"q{i}"), (ctrl, "q")), (("arm", f"qd{i}"), (ctrl, "qd")),
                  (("arm", f"q{i}"), ("torque", f"q{i}")),
                  (("arm", f"qd{i}"), ("torque", f"qd{i}")),
                  ((ctrl, "u"), ("torque", f"v{i}")),
                  (("torque", f"tau{i}"), ("arm", f"tau{i}")),
                  (("arm", f"tau{i}_applied"), ("torque", f"tau{i}_applied")),
                  (("torque", f"v{i}_applied"), (ctrl, "u_applied"))]
    return tuple(links)


def _arm_trace():
    trace = {}
    for i in JOINTS:
        ctrl = f"controller{i}"
        sources = {"q": ("arm", f"q{i}"), "qd": ("arm", f"qd{i}"),
                   "q_ref": (f"reference{i}", "q_ref"), "e1": (ctrl, "e1"),
                   "e2": (ctrl, "e2"), "S": (ctrl, "S"), "v": (ctrl, "u"),
                   "tau": ("torque", f"tau{i}"), "d": ("arm", f"d{i}"),
                   "d_hat": (ctrl, "d_hat")}
        trace.update({joint_column(s, i): sources[s] for s in JOINT_SIGNALS})
    return trace


# FixedTimeSMC's u and u_applied are declared N.m: it was written for a torque-driven plant,
# x2' = f + b u + d with b = 1/m. Here each instance runs with b = input_gain = 1
# rad/(s2.N.m), so the number it outputs is its joint's acceleration command, in rad/s2,
# which the torque block's v inputs (and v_applied outputs) declare. The FMU is unchanged;
# in this system its two connectors carry accelerations, and the SSD says so: without it a
# tool that checks units refuses the connection (OMSimulator 3.0: "Unit mismatch in
# connection: controller1.u -> torque.v1"; N.m and rad/s2 have different dimensions, and
# no unit conversion turns one into the other, only the gain b).
ARM_CONNECTOR_UNITS = {(f"controller{i}", c): "rad/s2" for i in JOINTS
                       for c in ("u", "u_applied")}


def _two_link_arm():
    arm, torque = models.BY_NAME.get("TwoLinkArm"), models.BY_NAME.get("ComputedTorque")
    if arm is None or torque is None:
        return None
    comps = {"reference1": models.REFERENCE, "reference2": models.REFERENCE,
             "controller1": models.CONTROLLER, "controller2": models.CONTROLLER,
             "torque": torque, "arm": arm}
    return SystemSpec(
        "TwoLinkArm",
        "A planar two-link arm under computed torque, one fixed-time sliding-mode controller "
        "(FixedTimeSMC, unchanged) per joint commanding that joint's acceleration",
        "ssp/TwoLinkArm", comps, _arm_connections(), _arm_trace(),
        frozenset({"controller1", "controller2", "torque"}),
        ("controller1", "controller2", "torque", "arm"),
        tuple(joint_column(s, i) for i in JOINTS for s in ("q", "qd")),
        "nominal", per_component=True, connector_units=ARM_CONNECTOR_UNITS)


TWO_LINK_ARM = _two_link_arm()

# Every component's values common to all sets of the arm: the controllers command an
# acceleration (input_gain 1, f unconnected = 0); the references differ per joint.
ARM_REFERENCES = {"reference1": {"ref_amplitude": 0.5, "ref_frequency": 1.0,
                                 "ref_phase": 0.0, "ref_offset": 0.0},
                  "reference2": {"ref_amplitude": 0.3, "ref_frequency": 1.0,
                                 "ref_phase": math.pi / 2, "ref_offset": 0.0}}
# Initial errors of 1 rad on both joints, as Example 1's e1(0) = -1: q1(0) = -1 against
# q_r1(0) = 0, q2(0) = 1.3 against q_r2(0) = 0.3.
ARM_BASE = {"controller1": {"input_gain": 1.0}, "controller2": {"input_gain": 1.0},
            "arm": {"q1_0": -1.0, "q2_0": 1.3}, **ARM_REFERENCES}
BASE = {"ClosedLoop": {}, "TwoLinkArm": ARM_BASE}
PAYLOAD = 0.3       # the payload sets: the arm's m2 and I2 are (1 +- PAYLOAD) times nominal


def _payload(factor):
    """The arm's second link carrying a payload: its mass and inertia times `factor`; the
    torque block keeps the table's (nominal) ones."""
    d = parameters.DEFAULTS
    return {"arm": {"m2": factor * d["m2"], "I2": factor * d["I2"]}}


def _arm_sets():
    return {
        "nominal": ("both joints on the proposed law, the torque block's model exact", {}),
        "payload-plus30": ("the arm's m2 and I2 30 % above the torque block's nominal ones",
                           _payload(1.0 + PAYLOAD)),
        "payload-minus30": ("the arm's m2 and I2 30 % below the torque block's nominal ones",
                            _payload(1.0 - PAYLOAD)),
        "li-joint1": ("joint 1 on Li's law, joint 2 on the proposed one",
                      {"controller1": {"controller": "li"}}),
        "li-joint2": ("joint 2 on Li's law, joint 1 on the proposed one",
                      {"controller2": {"controller": "li"}}),
        "noisy": ("sensor noise (sigma_q = 2e-3 rad, sigma_qd = 2e-2 rad/s, seed 1) and the "
                  "noise-robust observer (Levant's differentiator, L = 10) on both joints",
                  {"arm": {"arm_noise_q": 2e-3, "arm_noise_qd": 2e-2, "arm_noise_seed": 1.0},
                   "controller1": {"observer_L": 10.0}, "controller2": {"observer_L": 10.0}}),
    }


SETS = {"ClosedLoop": dict(scenarios.SCENARIOS)}
if TWO_LINK_ARM:
    SETS["TwoLinkArm"] = _arm_sets()
SPECS = (CLOSED_LOOP,) + ((TWO_LINK_ARM,) if TWO_LINK_ARM else ())
BY_NAME = {s.name: s for s in SPECS}
