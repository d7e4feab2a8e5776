"""The system record (SystemSpec): which model every component instantiates, the
connections, the trace the engines record, the Gauss-Seidel order, the columns that tell a
divergence, the parameter sets; every command and engine reads it, and none asks a system's
name (tests/test_names.py).

A system is read from its SSP (fxsmc.fmi.ssp.load): the components, connections, sets and
default experiment from the SSD and SSVs, each component's model from its FMU (`model_of`:
ours where the FMU is one of our models, else one of the FMU's declared variables). Our two
loops have records written here, CLOSED_LOOP (the paper's single-link loop, ClosedLoop.ssp)
and TWO_LINK_ARM (one FixedTimeSMC instance per joint over a computed-torque decoupling,
TwoLinkArm.ssp, docs/two-link-arm.md): an SSP with their structure (`matching`: the same
components, models and connections, whatever its name) gets theirs, with what an SSP cannot
say (the library loops that run them bit for bit, their golden traces, their column names,
the arm's disturbance bounds). Any other SSP gets a record derived from its files
(`derive`), registered under its path.

Parameter values are one flat dict. In the single-link loop every name is one component's
(each component takes the names it has). Where components share names (two controllers
both have lambda1; every derived system) a value is qualified by its component,
"controller1.lambda1"; a plain name sets every component that has it, a qualified name wins
over the plain one (`value`). Such a system's values also carry "system": its `ident` (our
record's name, or the SSP's path), from which any process finds the record (`of_values`).
"""
import math
from dataclasses import dataclass, field

from fxsmc import models, parameters, scenarios


def grid_error(values):
    """Why [0, stop] is not a whole number of control periods (at least one), or None: a
    loop samples at k*h, so a stop between two samples would be moved to one in silence."""
    h, stop = values["step"], values["stop"]
    ratio = stop / h
    if not ratio >= 1.0 - 1e-9:
        return f"stop = {stop!r} s is below one step (step = {h!r} s): give stop >= step"
    if math.isfinite(ratio) and abs(ratio - round(ratio)) > 1e-9 * ratio:
        return (f"stop = {stop!r} s is not a whole number of steps of {h!r} s "
                f"({ratio:.10g} steps): give a stop that is a multiple of the step")
    return None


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
    # What an SSP cannot say, attached to the records of the loops we ship: the modules of
    # the library loops that run the system bit for bit as its SSP's FMUs do, by the engine
    # that runs each ({"inprocess": "fxsmc.engines.inprocess"}); the folder of its golden
    # traces under the reference folder ("" : its top).
    loops: dict = field(default_factory=dict)
    golden_folder: str = ""
    # the module whose instance_disturbance_bounds(values, v_max, qd_max) gives each
    # FixedTimeSMC instance's disturbance bound (the arm's lumped one; `fxsmc bounds --ssp`)
    disturbance_bounds: str = ""
    # Its parameter sets, {set: (description, {component: {name: value}})} ("": the set's
    # own step and stop), over `base` (every set's values); a system read from a user's SSP
    # (derive) has those its SSVs hold, and the key its values carry under "system" (the
    # SSP's path), so that any process finds the record again (of_values).
    sets: dict = field(default_factory=dict)
    base: dict = field(default_factory=dict)
    key: str = ""
    # Each FixedTimeSMC instance's name in metrics and figures ("joint1"; default: the
    # component's) and its columns under the single-link loop's names ({"e1": "e1_1"};
    # default: "component.e1" ...), for the metrics and figures of one controller.
    instance_names: dict = field(default_factory=dict)
    instance_columns: dict = field(default_factory=dict)
    instance_suffixes: dict = field(default_factory=dict)
    # the resolved values of each set asked for (values), filled as they are asked
    resolved_sets: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    def instance_name(self, component):
        return self.instance_names.get(component, component)

    def instance_trace(self, trace, component):
        """One FixedTimeSMC instance's columns under the single-link loop's names."""
        cols = self.instance_columns.get(component) or {
            n: f"{component}.{n}" for n in ("e1", "e2", "S", "u", "d_hat")}
        return {"time": trace["time"], **{n: trace[c] for n, c in cols.items()}}

    def check(self, values):
        """ParameterError unless the law and observer of every FixedTimeSMC instance can be
        made from `values` (the table checks each value alone, the constructors their
        combinations)."""
        from fxsmc.paper.sampled import check_parameters
        why = grid_error(values)
        if why:
            raise parameters.ParameterError(why)
        if not self.per_component:
            return check_parameters(values)
        for c in self.controllers:
            check_parameters(self.controller_values(values, c))

    def laws(self, values):
        """The control law of each FixedTimeSMC instance, for titles: 'li / proposed'."""
        if not self.per_component:
            return values["controller"]
        return " / ".join(value(values, c, "controller") for c in self.controllers)

    def controller_values(self, values, component):
        """The plain values of one component (its rows) of this system's `values`."""
        return component_values(values, component,
                                [p.name for p in self.components[component].rows])

    @property
    def ident(self):
        """What the values of a run of this system carry under "system"."""
        return self.key or self.name

    @property
    def controllers(self):
        """The FixedTimeSMC instances, in the SSD's order."""
        return tuple(c for c, m in self.components.items() if m is models.CONTROLLER)

    def row(self, component, name):
        """The parameter row `name` of `component`'s model, or None."""
        for p in self.components[component].rows:
            if p.name == name:
                return p
        return None

    def row_for(self, key):
        """The row of `--set key=...` in this system: the row of the component it names
        (COMPONENT.NAME), or of the first component that has NAME; ParameterError naming
        what is not there."""
        comp, _, name = key.rpartition(".")
        if comp and comp in self.components and self.row(comp, name):
            return self.row(comp, name)
        owners = [c for c in self.components if self.row(c, name)]
        if not comp and owners:
            return self.row(owners[0], name)
        if not comp and name in ("step", "stop"):
            return parameters.lookup(name)
        self.resolve({key: 0.0})             # the one line naming what is not there
        return parameters.lookup(name)

    def parse(self, key, text):
        """The value of `--set key=text` in this system, read by its row (row_for)."""
        return self.row_for(key).parse(text)

    def instance_suffix(self, component):
        """The suffix of a FixedTimeSMC instance's metric columns ("IAE_1" of the arm's
        controller1; "IAE_smc" of a user's component smc)."""
        return self.instance_suffixes.get(component, component)

    @property
    def file(self):
        return f"{self.name}.ssp"

    @property
    def columns(self):
        return ("time",) + tuple(self.trace)

    def set_names(self):
        return tuple(self.sets)

    def values(self, set_name, **changes):
        """The resolved values of one parameter set, `changes` on top in their order (plain
        names apply to every component that has them, qualified ones to theirs; a later
        value wins)."""
        if not self.per_component:
            return scenarios.values(set_name, **changes)
        return {**self._set_values(set_name), **self.resolve(changes)}

    def _set_values(self, set_name):
        """The resolved values of one parameter set, kept (a campaign asks for them at every
        run)."""
        if set_name in self.resolved_sets:
            return self.resolved_sets[set_name]
        try:
            _, overrides = self.sets[set_name]
        except KeyError:
            raise parameters.ParameterError(
                f"unknown parameter set {set_name!r} of {self.name} (one of: "
                + ", ".join(self.sets) + ")") from None
        out = {"system": self.ident}
        for comp, model in self.components.items():
            given = {**self.base.get(comp, {}), **overrides.get(comp, {})}
            if model.folder:                # one of our models: the table's ties apply
                full = parameters.resolve(given)
            else:                           # a user's FMU: its start values
                full = {**{p.name: p.default for p in model.rows}, **given}
            out.update({f"{comp}.{p.name}": full[p.name] for p in model.rows})
        sim = parameters.resolve({})
        out.update(step=sim["step"], stop=sim["stop"])
        out.update(overrides.get("", {}))   # the set's own step and stop (an SSP's)
        self.resolved_sets[set_name] = self.resolve(out)
        return self.resolved_sets[set_name]

    def resolve(self, values):
        """`values` checked, each by its row's range; for a per-component system, plain
        names (other than step and stop) set every component that has them, in the order
        given (a later value wins: `--set lambda1=5 --set controller2.lambda1=4`)."""
        if not self.per_component:
            return parameters.resolve_single_link(values)
        out = {"system": self.ident}
        for key, value in values.items():
            if key == "system":
                continue
            comp, _, name = key.rpartition(".")
            if comp and comp not in self.components:
                raise parameters.ParameterError(f"{key}: {self.name} has no component "
                                                f"{comp!r} (one of: {', '.join(self.components)})")
            if comp:
                row = self.row(comp, name)
                if row is None:
                    raise parameters.ParameterError(
                        f"{key}: component {comp!r} of {self.name} has no parameter {name!r}"
                        + _did_you_mean(name, [p.name for p in self.components[comp].rows]))
                out[key] = row.check(value)
                continue
            owners = [c for c in self.components if self.row(c, name)]
            if not owners:
                row = parameters.lookup(name)     # unknown anywhere: the table's message
                if row.component != "simulation":
                    raise parameters.ParameterError(f"{name}: no component of {self.name} "
                                                    "has it")
                out[key] = row.check(value)
                continue
            for c in owners:
                out[f"{c}.{name}"] = self.row(c, name).check(value)
        return out


def _did_you_mean(name, names):
    import difflib
    close = difflib.get_close_matches(name, names, n=3)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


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
    """The system whose loop `values` describe: one of ours by its name, or a system read
    from an SSP by that SSP's path (read again in a process that has not read it yet, a
    campaign's worker)."""
    key = values.get("system", CLOSED_LOOP.name)
    if key in BY_NAME:
        return BY_NAME[key]
    if key not in LOADED:
        from fxsmc.fmi import ssp
        ssp.load(key)
    return LOADED[key]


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
    "example1-case1",
    loops={"inprocess": "fxsmc.engines.inprocess", "native": "fxsmc.engines.native"},
    sets=dict(scenarios.SETS))

# -- the two-link arm ------------------------------------------------------------------------
JOINTS = (1, 2)
# One joint's columns, as the single-link loop names them; column "<signal>_<joint>".
# v is the joint's controller output u (an acceleration command, rad/s2 with input_gain 1),
# tau the torque the computed-torque block sends for it.
JOINT_SIGNALS = ("q", "qd", "q_ref", "e1", "e2", "S", "v", "tau", "d", "d_hat")


def joint_column(signal, joint):
    return f"{signal}_{joint}"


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
        "nominal", per_component=True, connector_units=ARM_CONNECTOR_UNITS,
        sets=_arm_sets(), base=ARM_BASE,
        loops={"inprocess": "fxsmc.engines.inprocess_arm"}, golden_folder="two-link-arm",
        disturbance_bounds="fxsmc.campaigns.arm",
        instance_names={f"controller{i}": f"joint{i}" for i in JOINTS},
        instance_suffixes={f"controller{i}": str(i) for i in JOINTS},
        instance_columns={f"controller{i}": {"u" if s == "v" else s: joint_column(s, i)
                                             for s in JOINT_SIGNALS} for i in JOINTS})


TWO_LINK_ARM = _two_link_arm()

SPECS = (CLOSED_LOOP,) + ((TWO_LINK_ARM,) if TWO_LINK_ARM else ())
BY_NAME = {s.name: s for s in SPECS}


# -- any other SSP: a system read from its files --------------------------------------------
LOADED = {}             # SSP path -> the system derived from it (of_values)


def model_of(component, md):
    """The model a component instantiates, from its FMU's model description (fmpy's): ours
    where the FMU is one of our models (its modelName, and each row, input and output of
    that model among its variables with that causality: the FixedTimeSMC instances of a
    user's loop, whatever the component is called), else a model of the FMU's own declared
    parameters, inputs and outputs."""
    declared = {v.name: v.causality for v in md.modelVariables}
    ours = models.BY_NAME.get(md.modelName)
    if ours is not None and all(declared.get(p.name) == "parameter" for p in ours.rows) \
            and all(declared.get(s.name) == "input" for s in ours.inputs) \
            and all(declared.get(s.name) == "output" for s in ours.outputs):
        return ours
    rows = tuple(r for r in (row_of(component, v) for v in md.modelVariables
                             if v.causality == "parameter") if r is not None)
    inputs = tuple(_signal(v) for v in md.modelVariables
                   if v.causality == "input" and v.type in REAL_TYPES)
    outputs = tuple(_signal(v) for v in md.modelVariables
                    if v.causality == "output" and v.type in REAL_TYPES)
    names = {s.name for s in inputs}
    feedthrough = {u.variable.name: tuple(d.name for d in u.dependencies or ()
                                          if d.name in names) for u in md.outputs}
    return models.Model(md.modelName, component, "", md.description or "", rows, inputs,
                        outputs, output_dependencies={o: d for o, d in feedthrough.items()
                                                      if d})


REAL_TYPES = ("Real", "Float64")
INTEGER_TYPES = ("Integer", "Int32")


def _unit(v):
    return v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""


def _number(text, default=0.0):
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


def row_of(component, v):
    """The parameter row of one FMU variable (a Real, Integer or Boolean parameter), its
    range the variable's min and max (closed), its default its start value; None for a type
    `--set` cannot give (String, Enumeration)."""
    desc = v.description or ""
    low = None if v.min is None else _number(v.min, None)
    high = None if v.max is None else _number(v.max, None)
    if v.type == "Boolean":
        return parameters.Parameter(v.name, component, str(v.start).lower() in ("true", "1"),
                                    desc)
    if v.type in INTEGER_TYPES:
        return parameters.Parameter(v.name, component, int(_number(v.start)), desc,
                                    range=parameters.Range(low, high, False, False, whole=True),
                                    integer=True)
    if v.type in REAL_TYPES:
        return parameters.Parameter(v.name, component, _number(v.start), desc, unit=_unit(v),
                                    range=parameters.Range(low, high, False, False))
    return None


def _signal(v):
    return models.Signal(v.name, _number(v.start), _unit(v), v.description or "")


def matching(components, connections):
    """The record of ours whose loop this is (the same components, each of the same model,
    and the same connections), or None."""
    for spec in SPECS:
        if {c: m.name for c, m in spec.components.items()} == \
                {c: m.name for c, m in components.items()} \
                and set(spec.connections) == set(connections):
            return spec
    return None


def derive(name, description, components, connections, sets, default_set, key):
    """The record of a system that is not one of ours, from its SSP: every output of every
    component traced as "component.output"; the FixedTimeSMC instances step first in
    Gauss-Seidel order (each computes its u at doStep from the samples at t_k, so that its
    outputs after its step are the values at t_k, as in our loops), the rest in the SSD's
    order, each traced at t_k before its step; the loop has diverged when a measurement a
    controller reads (its q or qd) grows past 1e12. Values are qualified by component."""
    components = dict(components)
    controllers = tuple(c for c, m in components.items() if m is models.CONTROLLER)
    trace = {f"{c}.{s.name}": (c, s.name) for c, m in components.items() for s in m.outputs}
    watch = tuple(dict.fromkeys(f"{a}.{av}" for (a, av), (b, bv) in connections
                                if b in controllers and bv in ("q", "qd")))
    spec = SystemSpec(name, description, "", components, tuple(connections), trace,
                      frozenset(controllers), controllers, watch or tuple(trace)[:1],
                      default_set, per_component=True, sets=sets, key=key)
    LOADED[key] = spec
    return spec

