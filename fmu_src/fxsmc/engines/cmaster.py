"""The C master (`--engine cmaster`): any SSP whose components are native co-simulation FMUs
(FMI 2.0 or 3.0, with a binary for this platform) stepped by the C loop of
fmu_src/master/master.c, with no Python between two steps.

Python reads the system (fxsmc.fmi.ssp.load: its record, fxsmc.fmi.systems) and makes the
plan the fmpy master (fxsmc.engines.fmpy_master) makes for itself: each unit's outputs (the
connected ones, then the traced ones), each input's source, the feedthrough inputs, the
Gauss-Seidel order of the record (or Jacobi), the trace columns read before or after their
unit's step, the watched columns; each run's start values are the component's parameters
among the values, each with the setter of its type, in the order the fmpy master applies
them. The C side loads the FMUs' libraries, instantiates each FMU once, and for every run
resets them (fmi2Reset/fmi3Reset), initializes them with those values and steps them,
writing the trace into a numpy buffer: the same FMI calls on the same doubles as the fmpy
master, so the same trace bit for bit (tests/test_cmaster.py).

A master, with its instances, is kept per plan and process (`Plan.masters`): a campaign's
worker instantiates the FMUs once and resets them between its runs. A pythonfmu component
(it needs Python in the host) is refused in one line naming it, before anything loads.
"""
import atexit
import contextlib
import ctypes
import os
import shutil
import threading
from pathlib import Path

import numpy as np

from fxsmc import parameters
from fxsmc.engines.engine import EngineError
from fxsmc.engines.trace import BANDS, Diverged, FmuError, SimulationError, steps
from fxsmc.fmi import systems

API_VERSION = 5                     # master.c's FXM_API_VERSION
OK, FMU, DIVERGED, USAGE, CRASHED, TIMEOUT = 0, 1, 2, 3, 4, 5
# A campaign run's time limit (s) where none is given: far above any run of ours (a few ms
# to a second), so that only a run that hangs reaches it.
RUN_LIMIT = 60.0
MESSAGE = 512                       # bytes of a run's message in a batch
PROGRESS = ctypes.CFUNCTYPE(None, ctypes.c_long, ctypes.c_long)    # master.h's FxmProgress
REAL, INTEGER, BOOLEAN = 0, 1, 2
TYPES = {"Real": REAL, "Float64": REAL, "Integer": INTEGER, "Int32": INTEGER,
         "Boolean": BOOLEAN}

_EXTRACTED = {}                     # FMU path -> (model description, unzip directory)
_LIB = {}
_PLANS = {}                         # plan key -> Plan
_LOCK = threading.Lock()


def run(values, system, request):
    """The cmaster engine's run (fxsmc.engines.engine.Request): the trace in its order, its
    progress reported at every tenth of the run and at its end."""
    trace = plan(system, request.order, request.wire_u_applied, request.library).run(
        values, progress=request.progress)
    if request.progress is not None:
        request.progress(steps(values), steps(values))
    return trace


class RunFault(SimulationError):
    """A run whose process died (a segfault, an abort in an FMU) or that outlived its time
    limit: that run's failure, in a batch that went on (Plan.metrics_batch)."""


def metrics_batch(values_list, system, request, limit=None, processes=1):
    """The metrics of each run of `values_list` (as `metrics`), or the exception of a run
    that failed, each fault kept in its run, in `processes` child processes at once
    (Plan.metrics_batch)."""
    return plan(system, request.order, request.wire_u_applied, request.library).metrics_batch(
        values_list, RUN_LIMIT if limit is None else limit, processes=processes)


def metrics(values, system, request):
    """The metrics of one run (fxsmc.results.output.system_metrics's, and the single-link
    loop's d_error_rms), computed in C from a trace buffer the plan keeps: no trace is
    handed to Python (Plan.metrics)."""
    return plan(system, request.order, request.wire_u_applied, request.library).metrics(values)


def check(system):
    """EngineError naming the first component of the SSP `system` the C master cannot run:
    each must be a native co-simulation FMU with a binary for this platform (Unit)."""
    for name, comp in system.components.items():
        Unit(name, comp.fmu)


def runs(system):
    """Whether the C master runs the SSP `system` (check)."""
    try:
        check(system)
    except EngineError:
        return False
    return True


def plan(system, order="gauss-seidel", wire_u_applied=True, library_path=None):
    """The Plan of the SSP `system` (fxsmc.fmi.ssp.System) in `order`, made once per
    process; EngineError naming the component the C master cannot run. library_path: the
    master's built library to load as it is (a campaign's workers get the one the campaign
    built; default: build/out's, built if needed)."""
    if library_path is not None:
        library(library_path)
    key = _key(system, order, wire_u_applied)
    with _LOCK:
        if key not in _PLANS:
            _PLANS[key] = Plan(system, order, wire_u_applied)
            # freed at exit before the FMUs' folders (registered earlier) are removed
            atexit.register(_PLANS[key].close)
        return _PLANS[key]


def _key(system, order, wire_u_applied):
    spec = system.spec
    comps = tuple((n, str(c.fmu)) for n, c in system.components.items())   # absolute
    return (comps, tuple(system.connections), order, wire_u_applied, spec.ident,
            tuple(spec.trace.items()), spec.sampled_after_step, spec.gauss_seidel_first,
            spec.watch)


def library(path=None):
    """The C master's library, loaded once per process: `path` as it is, else the one
    loaded first, else build/out's, built if needed."""
    from fxsmc.fmi import master_library
    if path is None and _LIB:       # loaded: not checked against its sources again
        return next(iter(_LIB.values()))
    path = str(path if path is not None else master_library.ensure())
    if path not in _LIB:
        lib = ctypes.CDLL(path)
        ip, up, dp = (ctypes.POINTER(t) for t in (ctypes.c_int, ctypes.c_uint, ctypes.c_double))
        sigs = {"fxm_new": (ctypes.c_void_p, [ctypes.c_int]),
                "fxm_free": (None, [ctypes.c_void_p]),
                "fxm_message": (ctypes.c_char_p, [ctypes.c_void_p]),
                "fxm_version": (ctypes.c_int, []),
                "fxm_unit": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p,
                                            ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                            ctypes.c_char_p]),
                "fxm_outputs": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                               up]),
                "fxm_inputs": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, up,
                                              ip, ip, ip]),
                "fxm_order": (ctypes.c_int, [ctypes.c_void_p, ip, ctypes.c_int, ip]),
                "fxm_trace": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, ip, ip,
                                             ctypes.c_int, ip]),
                "fxm_run": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, ip, ip, up, dp,
                                           ctypes.c_double, ctypes.c_long, dp,
                                           ctypes.POINTER(ctypes.c_long), ip]),
                "fxm_metrics": (ctypes.c_int, [dp, ctypes.c_long, ctypes.c_int,
                                               ctypes.c_int, ip, dp, ctypes.c_int, dp, dp,
                                               dp]),
                "fxm_rms_error": (ctypes.c_double, [dp, ctypes.c_long, ctypes.c_int,
                                                    ctypes.c_int, ctypes.c_int,
                                                    ctypes.c_double, dp]),
                "fxm_sum": (ctypes.c_double, [dp, ctypes.c_long]),
                "fxm_progress": (None, [ctypes.c_void_p, PROGRESS]),
                "fxm_csv": (ctypes.c_long, [dp, ctypes.c_long, ctypes.c_int, ctypes.c_char_p,
                                            ctypes.c_size_t]),
                "fxm_run_batch": (ctypes.c_int, [
                    ctypes.c_void_p, ctypes.c_int, ip, ip, ip, up, dp, ctypes.c_double,
                    ctypes.c_long, ctypes.c_int, ip, dp, ctypes.c_int, dp, ctypes.c_int,
                    ctypes.c_int, dp, ctypes.c_double, ctypes.c_int, dp, ip, ctypes.c_char_p,
                    ctypes.c_size_t])}
        for name, (res, args) in sigs.items():
            getattr(lib, name).restype = res
            getattr(lib, name).argtypes = args
        if lib.fxm_version() != API_VERSION:
            raise RuntimeError(f"{path}: C master API {lib.fxm_version()}, "
                               f"this module speaks {API_VERSION}: rebuild (fxsmc build)")
        _LIB[path] = lib
    return _LIB[path]


def library_if_built():
    """The C master's library where it is built here and up to date (an installed package's,
    a checkout's build/out), loaded; None where it would have to be built first, or where
    this copy of the package has no sources to check it against (a campaign worker that
    imports fxsmc from a pythonfmu FMU's resources): the caller computes in numpy instead."""
    from fxsmc.fmi import master_library
    if _LIB:
        return next(iter(_LIB.values()))
    try:
        if master_library.needs_build():
            return None
        return library(master_library.library_path())
    except Exception:       # no library for this platform, no sources, one that will not load
        return None


def _extracted(fmu):
    from fmpy import extract, read_model_description
    key = str(fmu)
    if key not in _EXTRACTED:
        _EXTRACTED[key] = (read_model_description(key), extract(key))
        atexit.register(shutil.rmtree, _EXTRACTED[key][1], ignore_errors=True)
    return _EXTRACTED[key]


class TraceBuffers:
    """Idle trace buffers of runs whose metrics are computed in C (Plan.metrics, the native
    engine's metrics): (rows, work), by shape, reused run after run. A new (steps + 1) x
    columns buffer per run (1.6 MB for 10^4 steps) is an mmap and its page faults in a Dask
    worker, whose glibc has a fixed trim threshold (MALLOC_TRIM_THRESHOLD_): a third more
    time per run there (measured, docs/c-master.md)."""

    def __init__(self):
        self._idle = {}

    @contextlib.contextmanager
    def take(self, shape):
        """(rows of `shape`, work of shape[0] doubles) for one run, back to the idle ones
        after it."""
        with _LOCK:
            idle = self._idle.get(shape)
            buf = idle.pop() if idle else None
        if buf is None:
            buf = (np.empty(shape), np.empty(shape[0]))
        try:
            yield buf
        finally:
            with _LOCK:
                self._idle.setdefault(shape, []).append(buf)


def metrics_of(rows, instances, sigma, rms=None, work=None):
    """fxsmc.results.metrics.compute's metrics, bit for bit, computed in C (fxm_metrics;
    numpy's pairwise sums) on a trace buffer `rows` (C order: time, then the columns): one
    dict per instance, given as {e1, u, S: its column index after time}, with its sigma.
    rms = (d column, d_hat column, m): the single-link loop's d_error_rms too (fxm_rms_error).
    `work`: a scratch buffer of len(rows) doubles to reuse."""
    lib, dp = library(), ctypes.POINTER(ctypes.c_double)
    rows = np.ascontiguousarray(rows, dtype=float)
    work = np.empty(len(rows)) if work is None else work
    k = 5 + len(BANDS)
    out = np.empty(len(instances) * k)
    width = rows.shape[1] - 1
    if lib.fxm_metrics(rows.ctypes.data_as(dp), len(rows), width, len(instances),
                       _ints(c[x] for c in instances for x in ("e1", "u", "S")),
                       (ctypes.c_double * max(1, len(sigma)))(*map(float, sigma)), len(BANDS),
                       (ctypes.c_double * len(BANDS))(*BANDS), work.ctypes.data_as(dp),
                       out.ctypes.data_as(dp)) != OK:
        raise SimulationError("the C master: fxm_metrics: a column out of range")
    result = [_metric_dict(out[j * k:(j + 1) * k]) for j in range(len(instances))]
    if rms is not None:
        d, d_hat, m = rms
        result[0]["d_error_rms"] = float(lib.fxm_rms_error(
            rows.ctypes.data_as(dp), len(rows), width, d, d_hat, float(m),
            work.ctypes.data_as(dp)))
    return result


def _metric_dict(o):
    """One instance's metrics from fxm_metrics's 5 + len(BANDS) doubles (NaN: a time never
    reached, None)."""
    x = [float(v) for v in o]
    none = [None if v != v else v for v in x[4:]]
    return {"IAE": x[0], "ISE": x[1], "peak_u": x[2], "u_total_variation": x[3],
            "settling_time": {f"{b:g}": t for b, t in zip(BANDS, none)},
            "reach_time_S": none[-1]}


def _ints(xs, kind=ctypes.c_int):
    xs = list(xs)
    return (kind * max(1, len(xs)))(*xs)


class Unit:
    """One component as the master loads it: its FMU's library, version and variables."""

    def __init__(self, name, fmu):
        from fxsmc.fmi import platforms, ssp
        self.name, self.fmu = name, Path(fmu)
        if ssp.needs_python(self.fmu):
            raise EngineError(f"--engine cmaster runs native FMUs only: component {name!r} "
                              f"({self.fmu.name}) is a pythonfmu FMU, which needs Python in "
                              "the host (--engine fmpy runs it)")
        md, unzipped = _extracted(self.fmu)
        if md.coSimulation is None:
            raise EngineError(f"--engine cmaster: component {name!r} ({self.fmu.name}) is "
                              "not a co-simulation FMU")
        self.version = 3 if md.fmiVersion.startswith("3") else 2
        here = platforms.here()
        binary = None if here is None or not here.folder(self.version) else \
            Path(unzipped) / here.binary(self.version, md.coSimulation.modelIdentifier)
        if binary is None or not binary.is_file():
            raise EngineError(f"--engine cmaster: component {name!r} ({self.fmu.name}) has "
                              f"no binary for this platform "
                              f"({platforms.interpreter_tuple()})")
        self.library, self.token = str(binary), md.guid or ""
        res = Path(unzipped, "resources")
        self.resources = res.as_uri() if self.version == 2 else str(res) + "/"
        self.vars = {v.name: v for v in md.modelVariables}
        self.parameters = [n for n, v in self.vars.items() if v.causality == "parameter"]

    def vr(self, name):
        return self.vars[name].valueReference

    def starts(self, values):
        """[(type, value reference, value)] of this component's parameters among `values`,
        in the order and with the setters of fxsmc.engines.fmpy_master.Unit.set_values."""
        out = []
        for name, value in systems.component_values(values, self.name,
                                                    self.parameters).items():
            v = self.vars[name]
            kind = TYPES.get(v.type)
            if kind is None:
                raise EngineError(f"--engine cmaster: {self.name}.{name}: a {v.type} "
                                  "parameter is not set by this master")
            if kind == INTEGER:
                value = (value if isinstance(value, int) and not isinstance(value, bool)
                         else parameters.lookup(name).item_value(value))
            out.append((kind, v.valueReference, float(value)))
        return out


class Plan:
    """What the C master runs of one system in one order: the units, their wiring, the
    trace; `run(values)` one run on a master of this plan (made on first use, then reused
    and reset)."""

    def __init__(self, system, order, wire_u_applied=True):
        from fxsmc.engines.fmpy_master import _feedthrough
        from fxsmc.fmi.ssp import is_u_applied
        spec = self.spec = system.spec
        self.units = [Unit(n, c.fmu) for n, c in system.components.items()]
        index = {u.name: i for i, u in enumerate(self.units)}
        connections = [c for c in system.connections
                       if wire_u_applied or not is_u_applied(*c, spec)]
        outputs = {u.name: [] for u in self.units}
        for (src, var), _ in connections:
            outputs[src].append(var)
        for comp, var in spec.trace.values():
            outputs[comp].append(var)
        self.outputs = {u: list(dict.fromkeys(v)) for u, v in outputs.items()}
        self.inputs = {}
        for u in self.units:
            feed = _feedthrough(spec, u.name)
            wired = [(a, av, bv) for (a, av), (b, bv) in connections if b == u.name]
            self.inputs[u.name] = [(bv, index[a], self.outputs[a].index(av), bv in feed)
                                   for a, av, bv in wired]
        first = spec.gauss_seidel_first
        names = list(first) + [u.name for u in self.units if u.name not in first]
        self.order = [index[n] for n in names]
        self.jacobi = order == "jacobi"
        self.after = [int(u.name in spec.sampled_after_step) for u in self.units]
        self.trace = [(index[comp], self.outputs[comp].index(var))
                      for comp, var in spec.trace.values()]
        cols = list(spec.trace)
        self.watch = [cols.index(c) for c in spec.watch if c in cols]
        self.columns = spec.columns
        self.masters = []           # idle masters of this plan (one per concurrent run)
        self.buffers = TraceBuffers()   # Plan.metrics's

    def _new_master(self, lib):
        m = lib.fxm_new(len(self.units))
        if not m:
            raise MemoryError("the C master: no memory")
        try:
            for i, u in enumerate(self.units):
                self._check(lib, m, lib.fxm_unit(m, i, u.library.encode(), u.version,
                                                 u.name.encode(), u.token.encode(),
                                                 u.resources.encode()))
                outs = self.outputs[u.name]
                self._check(lib, m, lib.fxm_outputs(m, i, len(outs),
                                                    _ints((u.vr(o) for o in outs),
                                                          ctypes.c_uint)))
            for i, u in enumerate(self.units):
                ins = self.inputs[u.name]
                self._check(lib, m, lib.fxm_inputs(
                    m, i, len(ins), _ints((u.vr(v) for v, *_ in ins), ctypes.c_uint),
                    _ints(a for _, a, _, _ in ins), _ints(k for _, _, k, _ in ins),
                    _ints(int(f) for *_, f in ins)))
            self._check(lib, m, lib.fxm_order(m, _ints(self.order), int(self.jacobi),
                                              _ints(self.after)))
            self._check(lib, m, lib.fxm_trace(m, len(self.trace),
                                              _ints(u for u, _ in self.trace),
                                              _ints(k for _, k in self.trace),
                                              len(self.watch), _ints(self.watch)))
        except BaseException:
            lib.fxm_free(m)
            raise
        return m

    @staticmethod
    def _check(lib, m, status):
        if status == FMU:
            raise FmuError(lib.fxm_message(m).decode(errors="replace"))
        if status != OK:
            raise SimulationError("the C master: " + lib.fxm_message(m).decode(
                errors="replace"))

    def starts(self, values):
        """The start values of one run as master.c takes them: four arrays."""
        rows = [(i, *s) for i, u in enumerate(self.units) for s in u.starts(values)]
        return (len(rows), _ints(r[0] for r in rows), _ints(r[1] for r in rows),
                _ints((r[2] for r in rows), ctypes.c_uint),
                (ctypes.c_double * max(1, len(rows)))(*(r[3] for r in rows)))

    def _instances(self):
        """(name, {e1, u, S: column index after time}) of each FixedTimeSMC instance, as
        fxsmc.results.output.system_metrics takes them from the trace."""
        spec, cols = self.spec, list(self.spec.trace)
        if not spec.per_component:
            return [(None, {n: cols.index(n) for n in ("e1", "u", "S")})]
        out = []
        for c in spec.controllers:
            names = spec.instance_columns.get(c) or {n: f"{c}.{n}" for n in ("e1", "u", "S")}
            out.append((c, {n: cols.index(names[n]) for n in ("e1", "u", "S")}))
        return out

    def metrics(self, values):
        """The metrics of one run of `values`, computed in C (metrics_of): {instance name:
        metrics} in a system of several components, else one metrics dict with
        d_error_rms."""
        with self.buffers.take((steps(values) + 1, len(self.columns))) as (rows, work):
            self.run(values, rows)
            insts, spec = self._instances(), self.spec
            sigma = [values["sigma"] if c is None else systems.value(values, c, "sigma")
                     for c, _ in insts]
            cols = list(spec.trace)
            rms = None if spec.per_component else (cols.index("d"), cols.index("d_hat"),
                                                   values["m"])
            result = metrics_of(rows, [k for _, k in insts], sigma, rms, work)
            if not spec.per_component:
                return result[0]
            return {spec.instance_name(c): x for (c, _), x in zip(insts, result)}

    def _decode(self, values, o, insts):
        """The metrics of one run from its slice of fxm_run_batch's output `o`: {instance
        name: metrics}, or one dict with d_error_rms."""
        k = 5 + len(BANDS)
        result = {c: _metric_dict(o[j * k:(j + 1) * k]) for j, (c, _) in enumerate(insts)}
        if not self.spec.per_component:
            return dict(result[None], d_error_rms=float(o[len(insts) * k]))
        return {self.spec.instance_name(c): x for c, x in result.items()}

    def metrics_batch(self, values_list, limit=RUN_LIMIT, processes=1):
        """The metrics of each run of `values_list` ({instance: metrics} or one dict, as
        `metrics`), or the exception of a run that failed (FmuError, Diverged, RunFault),
        from one C call per group of runs of the same step and length (fxm_run_batch): where
        the platform can (POSIX), the runs go in `processes` child processes at once, each
        on its copy of the instances, so that a run that crashes or outlives `limit` s fails
        alone; processes 0: in this process (a crash is the process's)."""
        isolate = processes if os.name == "posix" else 0
        out = [None] * len(values_list)
        groups = {}
        for i, v in enumerate(values_list):
            groups.setdefault((steps(v), float(v["step"])), []).append(i)
        for (n, h), idx in groups.items():
            for i, r in zip(idx, self._batch([values_list[i] for i in idx], n, h, limit,
                                             isolate)):
                out[i] = r
        return out

    def _batch(self, values_list, n, h, limit, isolate):
        lib = library()
        insts, cols = self._instances(), list(self.spec.trace)
        starts = [[(i, *s) for i, u in enumerate(self.units) for s in u.starts(v)]
                  for v in values_list]
        offsets = [0]
        for s in starts:
            offsets.append(offsets[-1] + len(s))
        flat = [r for s in starts for r in s]
        sigma = [float(v["sigma"] if c is None else systems.value(v, c, "sigma"))
                 for v in values_list for c, _ in insts]
        single = not self.spec.per_component
        scale = [float(v["m"]) if single else 1.0 for v in values_list]
        stride = len(insts) * (5 + len(BANDS)) + 4
        runs = len(values_list)
        res = np.zeros(runs * stride)
        status = (ctypes.c_int * runs)()
        messages = ctypes.create_string_buffer(runs * MESSAGE)
        dp = ctypes.POINTER(ctypes.c_double)
        with _LOCK:
            m = self.masters.pop() if self.masters else None
        if m is None:
            m = self._new_master(lib)
        try:
            code = lib.fxm_run_batch(
                m, runs, _ints(offsets), _ints(r[0] for r in flat), _ints(r[1] for r in flat),
                _ints((r[2] for r in flat), ctypes.c_uint),
                (ctypes.c_double * max(1, len(flat)))(*(r[3] for r in flat)), h, n,
                len(insts), _ints(k[x] for _, k in insts for x in ("e1", "u", "S")),
                (ctypes.c_double * max(1, len(sigma)))(*sigma), len(BANDS),
                (ctypes.c_double * len(BANDS))(*BANDS),
                cols.index("d") if single else -1, cols.index("d_hat") if single else -1,
                (ctypes.c_double * runs)(*scale), float(limit or 0.0), isolate,
                res.ctypes.data_as(dp), status, messages, MESSAGE)
            self._check(lib, m, code)
        except BaseException:
            lib.fxm_free(m)
            raise
        broken = not isolate and any(s == FMU for s in status)
        if broken:                  # its instances ran the failed run: not reused
            lib.fxm_free(m)
        else:
            with _LOCK:
                self.masters.append(m)
        out = []
        for i, v in enumerate(values_list):
            o = res[i * stride:(i + 1) * stride]
            text = messages.raw[i * MESSAGE:(i + 1) * MESSAGE].split(b"\0", 1)[0].decode(
                errors="replace")
            if status[i] == OK:
                out.append(self._decode(v, o, insts))
            elif status[i] == DIVERGED:
                k, c = int(o[-3]), self.columns[1 + int(o[-2])]
                out.append(Diverged(f"the closed loop diverged at t = {k * h:g} s "
                                    f"(|{c}| = {abs(o[-1]):.3g})"))
            elif status[i] == FMU:
                out.append(FmuError(text))
            elif status[i] in (CRASHED, TIMEOUT):
                out.append(RunFault(text))
            else:
                out.append(SimulationError("the C master: " + text))
        return out

    def run(self, values, rows=None, progress=None):
        """One run of `values` ({column: array}, the record's columns); `rows`: a buffer
        of (steps + 1, columns) doubles to write into (default: a new one); `progress(k, n)`
        is called from C at every tenth of the run."""
        lib = library()
        n, h = steps(values), float(values["step"])
        starts = self.starts(values)
        if rows is None:
            rows = np.empty((n + 1, len(self.columns)))
        if rows.shape != (n + 1, len(self.columns)) or rows.dtype != np.float64 \
                or not rows.flags.c_contiguous:
            raise ValueError(f"rows: a C-contiguous float64 array of shape "
                             f"{(n + 1, len(self.columns))} expected")
        with _LOCK:
            m = self.masters.pop() if self.masters else None
        if m is None:
            m = self._new_master(lib)
        bad_row, bad_col = ctypes.c_long(-1), ctypes.c_int(-1)
        call = PROGRESS(progress) if progress is not None else PROGRESS()  # alive for the run
        lib.fxm_progress(m, call)
        try:
            status = lib.fxm_run(m, *starts, h, n,
                                 rows.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                 ctypes.byref(bad_row), ctypes.byref(bad_col))
        finally:
            lib.fxm_progress(m, PROGRESS())     # NULL
        if status not in (OK, DIVERGED):
            try:
                self._check(lib, m, status)
            finally:
                lib.fxm_free(m)          # its instances are in an error state: a new one next
        with _LOCK:
            self.masters.append(m)
        if status == DIVERGED:
            k, c = bad_row.value, self.columns[1 + bad_col.value]
            raise Diverged(f"the closed loop diverged at t = {k * h:g} s "
                           f"(|{c}| = {abs(rows[k, 1 + bad_col.value]):.3g})")
        return {c: rows[:, i] for i, c in enumerate(self.columns)}

    def close(self):
        """Free the idle masters of this plan (their instances and libraries)."""
        with _LOCK:
            masters, self.masters = self.masters, []
        for m in masters:
            library().fxm_free(m)
