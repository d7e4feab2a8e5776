"""A scripted fixed-step co-simulation master over fmpy's FMU2Slave, driven by an SSP.

It reads the system (components, FMUs, connections, default experiment) from the SSD
(fxsmc.fmi.ssp.load) and steps it in Gauss-Seidel order (the controller steps first on the
samples at t_k, then the plant gets this step's u, then the rest) or in Jacobi order (every
FMU steps on the previous exchange's values, as libcosim and many tools do). Each component
takes the parameter values whose names it has (the SSP rule), so a value goes from the
table to the FMU under one name. Per FMU and step: one set of its inputs, one doStep, one
get of its outputs, through buffers allocated once.
"""
import numpy as np

from fxsmc import parameters
from fxsmc.engines.trace import COLUMNS, Diverged, FmuError, SAMPLED_AFTER_STEP, steps, TRACE

GAUSS_SEIDEL_FIRST = ("controller", "plant")       # then every other component
_EXTRACTED = {}        # FMU path -> (model description, unzip directory): unpack once


class Unit:
    """One instantiated FMU (FMI 2.0 or 3.0 co-simulation) with its variables by name and
    the messages it logged. `call` takes fmpy's FMI 2.0 method names for both versions."""

    FMI3_NAMES = {"setReal": "setFloat64", "getReal": "getFloat64"}

    def __init__(self, path, instance_name):
        from fmpy import extract, read_model_description
        key = str(path)
        if key not in _EXTRACTED:
            _EXTRACTED[key] = (read_model_description(key), extract(key))
        md, unzipped = _EXTRACTED[key]
        self.name = instance_name
        self.fmi3 = md.fmiVersion.startswith("3")
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages = []
        self.start_time = 0.0
        if self.fmi3:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped,
                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=instance_name)
            self.fmu.instantiate(loggingOn=True, logMessage=self._log3)
        else:
            from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions
            from fmpy.fmi2 import fmi2CallbackLoggerTYPE
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=instance_name)
            # Our own logger, without fmpy's addLoggerProxy: that proxy keeps one global
            # target (the last one registered), so with several instances messages would
            # go to the wrong one, and to freed memory once it is gone. A C FMU
            # passes its message as a format with every '%' doubled; pythonfmu's are plain.
            self.callbacks = fmi2CallbackFunctions()
            self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
            self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
            self.callbacks.freeMemory = defaultCallbacks.freeMemory
            # pythonfmu passes on no message, not even an error, unless logging is on.
            self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)

    def _log2(self, component, instance, status, category, message):
        text = message.decode("utf-8", "replace").replace("%%", "%")
        self.messages.append((status, text.strip()))

    def _log3(self, environment, status, category, message):
        self.messages.append((status, message.decode("utf-8", "replace").strip()))

    def vrs(self, names):
        return [self.vars[n].valueReference for n in names]

    def set_values(self, values):
        """Start values by name, each with the setter of its FMI type."""
        for name, value in values.items():
            v = self.vars[name]
            if v.type in ("Int32", "Integer"):   # a choice by name, or an item value
                item = (value if isinstance(value, int) and not isinstance(value, bool)
                        else parameters.lookup(name).item_value(value))
                self.call("setInt32" if self.fmi3 else "setInteger", [v.valueReference],
                          [item])
            elif v.type == "Boolean":
                self.call("setBoolean", [v.valueReference], [bool(value)])
            else:
                self.call("setReal", [v.valueReference], [float(value)])

    def call(self, what, *args):
        """Call an FMU function through fmpy; an error status becomes FmuError with its log."""
        from fmpy.fmi1 import FMICallException
        if self.fmi3:
            if what == "setupExperiment":      # FMI 3.0 takes the start time on entering
                self.start_time = args[1]
                return None
            if what == "enterInitializationMode":
                args = (None, self.start_time)
        try:
            return getattr(self.fmu, self.FMI3_NAMES.get(what, what) if self.fmi3 else what)(*args)
        except FMICallException as exc:
            raise self.error(what, exc.status) from None

    def error(self, what, status):
        name = ("ok", "warning", "discard", "error", "fatal", "pending")[status]
        # What the FMU itself reported (status error), not pythonfmu's fatal wrapper.
        ours = [m for st, m in self.messages if st == 3] or [m for _, m in self.messages]
        logged = "; ".join(ours[-3:]).replace("\n", " ")
        return FmuError(f"{self.name}: {what} returned {name}: {logged}")

    def port(self, names):
        """A fast, reusable get/set of these Real variables for the stepping loop."""
        return Port(self, names)

    def step(self, t, h):
        if self.fmi3:
            from ctypes import byref
            flags = self._step_flags
            status = self.fmu.dll.fmi3DoStep(self.fmu.component, t, h, True,
                                             *(byref(f) for f in flags))
        else:
            status = self.fmu.dll.fmi2DoStep(self.fmu.component, t, h, 1)
        if status > 1:
            raise self.error("doStep", status)

    @property
    def _step_flags(self):
        if not hasattr(self, "_flags"):
            from fmpy.fmi3 import fmi3Boolean, fmi3Float64
            self._flags = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
        return self._flags

    def free(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()


class Port:
    """Real variables of one FMU with their value-reference and value buffers allocated once:
    the loop calls the FMU's own get/set functions with no per-call allocation."""

    def __init__(self, unit, names):
        from ctypes import c_double, c_uint32
        self.unit, self.n = unit, len(names)
        self.vr = (c_uint32 * self.n)(*unit.vrs(names))
        self.values = (c_double * self.n)()
        dll = unit.fmu.dll
        self.component = unit.fmu.component
        if unit.fmi3:
            get3, set3 = dll.fmi3GetFloat64, dll.fmi3SetFloat64
            self._get = lambda c, vr, n, v: get3(c, vr, n, v, n)
            self._set = lambda c, vr, n, v: set3(c, vr, n, v, n)
        else:
            self._get, self._set = dll.fmi2GetReal, dll.fmi2SetReal

    def get(self):
        status = self._get(self.component, self.vr, self.n, self.values)
        if status > 1:
            raise self.unit.error("getReal", status)
        return self.values

    def set(self, values):
        self.values[:] = values
        status = self._set(self.component, self.vr, self.n, self.values)
        if status > 1:
            raise self.unit.error("setReal", status)


def component_parameters(values, unit):
    """The values whose names are parameters of this FMU (the rest are not its own)."""
    return {n: v for n, v in values.items()
            if n in unit.vars and unit.vars[n].causality == "parameter"}


def run(values, system, order="gauss-seidel", wire_u_applied=True, progress=None):
    """Run the SSP `system` (fxsmc.fmi.ssp.System) with parameter values `values` for
    values['stop'] s at steps of values['step']; returns a trace dict like the in-process
    engine's. `order`: one of the fmpy engine's (its record in fxsmc.engines checks it)."""
    connections = [c for c in system.connections
                   if wire_u_applied or c[1] != ("controller", "u_applied")]
    units = {}
    try:
        for name, comp in system.components.items():
            u = units[name] = Unit(comp.fmu, name)
            u.call("setupExperiment", None, 0.0)
            u.call("enterInitializationMode")
            u.set_values(component_parameters(values, u))
            u.call("exitInitializationMode")
        return _loop(units, connections, values["step"], steps(values), order, progress)
    finally:
        for u in units.values():
            u.free()


def _loop(units, connections, h, n, order, progress):
    names = list(GAUSS_SEIDEL_FIRST) + [u for u in units if u not in GAUSS_SEIDEL_FIRST]
    outputs = {u: [] for u in units}        # connected and traced outputs of each unit
    for (src, var), _ in connections:
        outputs[src].append(var)
    for comp, var in TRACE.values():
        outputs[comp].append(var)
    outputs = {u: list(dict.fromkeys(v)) for u, v in outputs.items()}
    out_port = {u: units[u].port(outputs[u]) for u in units}
    wiring = {u: [(a, outputs[a].index(av), bv) for (a, av), (b, bv) in connections if b == u]
              for u in units}
    in_port = {u: units[u].port([bv for *_, bv in wiring[u]]) for u in units if wiring[u]}
    sources = {u: [(a, i) for a, i, _ in wiring[u]] for u in in_port}
    cache = {u: out_port[u].get() for u in units}           # the outputs after init
    trace = [(c, comp, outputs[comp].index(var)) for c, (comp, var) in TRACE.items()]
    rows = np.empty((n + 1, len(COLUMNS)))
    jacobi = order == "jacobi"
    for k in range(n + 1):
        t = k * h
        row = {c: cache[comp][i] for c, comp, i in trace if comp not in SAMPLED_AFTER_STEP}
        if jacobi:                       # everyone on the previous exchange's values
            for u, port in in_port.items():
                port.set([cache[a][i] for a, i in sources[u]])
        for u in names:
            if k == n and u not in SAMPLED_AFTER_STEP:
                continue                 # the last row only needs the controller's outputs
            if not jacobi and u in in_port:
                in_port[u].set([cache[a][i] for a, i in sources[u]])
            units[u].step(t, h)
            cache[u] = out_port[u].get()
        row.update({c: cache[comp][i] for c, comp, i in trace if comp in SAMPLED_AFTER_STEP})
        row["time"] = t
        rows[k] = [row[c] for c in COLUMNS]
        if not (abs(row["q"]) < 1e12 and abs(row["qd"]) < 1e12):
            raise Diverged(f"the closed loop diverged at t = {t:g} s (|q| = {abs(row['q']):.3g})")
        if progress is not None and k % 1000 == 0:
            progress(k, n)
    return {c: rows[:, i] for i, c in enumerate(COLUMNS)}
