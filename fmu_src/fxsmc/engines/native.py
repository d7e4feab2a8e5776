"""The C plant, reference and closed loop (plant/Manipulator/ and plant/Reference/, fmu_src/engine/) through ctypes.

`run(values)` is the native engine: fxsmc.engines.inprocess.run in one C call, writing the trace into
a numpy buffer. The plant's and reference's C functions are exposed one by one as well, for
the back-to-back tests against fxsmc.paper.plant.

The C structs get their values by the parameter table's names: each field of the plant's,
the reference's and the run's struct is named after its row (MAPPED gives the few whose C
name differs), and choice parameters are their 1-based position in the row's choices, as
the FMUs number their items (Integer 1..N).
"""
import ctypes
import functools

import numpy as np

from fxsmc import parameters
from fxsmc.engines import cmaster
from fxsmc.engines.trace import COLUMNS, Diverged, INPUT_COLUMNS, SimulationError, steps
from fxsmc.fmi import engine_library, model_description


class FxDisturbance(ctypes.Structure):
    _fields_ = [("kind", ctypes.c_int), ("amplitude", ctypes.c_double),
                ("frequency", ctypes.c_double), ("scale", ctypes.c_double)]


class FxManipulator(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("m", "b_viscous", "n", "m_nominal",
                                               "b_viscous_nominal", "n_nominal", "max_step",
                                               "u_max")] + [("d", FxDisturbance)]


class FxReference(ctypes.Structure):
    _fields_ = [("kind", ctypes.c_int)] + [(n, ctypes.c_double) for n in (
        "amplitude", "frequency", "phase", "offset")]


class FxPyRandom(ctypes.Structure):
    _fields_ = [("mt", ctypes.c_uint32 * 624), ("index", ctypes.c_int),
                ("has_gauss_next", ctypes.c_int), ("gauss_next", ctypes.c_double)]


class FxSensor(ctypes.Structure):
    _fields_ = [("noise_q", ctypes.c_double), ("noise_qd", ctypes.c_double),
                ("rng", FxPyRandom)]


class FxClosedLoop(ctypes.Structure):
    _fields_ = [("plant", FxManipulator), ("reference", FxReference)] + [
        (n, ctypes.c_double) for n in ("noise_q", "noise_qd", "noise_seed", "q0", "qd0",
                                       "step")] + [("n_steps", ctypes.c_long)]


# struct field -> table row, where the C name is not the row's name
MAPPED = {
    (FxManipulator, "u_max"): "actuator_u_max",
    (FxDisturbance, "kind"): "disturbance", (FxDisturbance, "amplitude"): "d_amplitude",
    (FxDisturbance, "frequency"): "d_frequency", (FxDisturbance, "scale"): "d_scale",
    (FxReference, "kind"): "reference", (FxReference, "amplitude"): "ref_amplitude",
    (FxReference, "frequency"): "ref_frequency", (FxReference, "phase"): "ref_phase",
    (FxReference, "offset"): "ref_offset",
}
_BUFFERS = cmaster.TraceBuffers()      # metrics's: a campaign's worker reuses one per run
NOMINAL = {"m_nominal": "m", "b_viscous_nominal": "b_viscous", "n_nominal": "n"}
ERRORS = {1: parameters.ParameterError, 2: SimulationError, 3: Diverged,
          4: parameters.ParameterError}


def fill(struct_type, values):
    """A ctypes struct of struct_type with its fields taken from the resolved values by the
    table's names (nested structs filled the same way)."""
    s = struct_type()
    for field, ftype in struct_type._fields_:
        if isinstance(ftype, type) and issubclass(ftype, ctypes.Structure):
            if ftype is not FxPyRandom:
                setattr(s, field, fill(ftype, values))
            continue
        name = MAPPED.get((struct_type, field), field)
        if name not in values:
            continue
        x = values[name]
        if x is None and name in NOMINAL:            # the nominal defaults to the true one
            x = values[NOMINAL[name]]
        if parameters.lookup(name).kind == "choice":
            x = parameters.lookup(name).item_value(x)
        setattr(s, field, x)
    return s


_LIB = {}


def library(out=None, path=None):
    """The engine's library, loaded once per process (a process cannot load a rebuilt copy
    from the same path: it keeps the first): `path` as it is (a campaign's workers get the
    one the campaign built), else the one in `out` (default build/out), built if missing or
    stale."""
    if path is None:
        path = str(engine_library.library_path(out))
        if path not in _LIB:
            engine_library.ensure(out)
    path = str(path)
    if path not in _LIB:
        lib = ctypes.CDLL(path)
        dp = ctypes.POINTER(ctypes.c_double)
        lib.fx_closed_loop_run.argtypes = [dp, ctypes.POINTER(FxClosedLoop), dp,
                                           ctypes.c_char_p, ctypes.c_size_t]
        lib.fx_closed_loop_run.restype = ctypes.c_int
        lib.fx_closed_loop_columns.restype = ctypes.c_char_p
        lib.fx_closed_loop_sizeof.restype = ctypes.c_size_t
        lib.fx_closed_loop_sizeof.argtypes = [ctypes.c_int]
        for fn, res, args in (
                ("fx_disturbance", ctypes.c_double, [ctypes.POINTER(FxDisturbance),
                                                     ctypes.c_double]),
                ("fx_manipulator_f_nominal", ctypes.c_double,
                 [ctypes.POINTER(FxManipulator), ctypes.c_double, ctypes.c_double]),
                ("fx_manipulator_applied", ctypes.c_double,
                 [ctypes.POINTER(FxManipulator), ctypes.c_double]),
                ("fx_manipulator_advance", None,
                 [ctypes.POINTER(FxManipulator), dp, dp, ctypes.c_double, ctypes.c_double,
                  ctypes.c_double]),
                ("fx_sensor_init", None, [ctypes.POINTER(FxSensor), ctypes.c_double,
                                          ctypes.c_double, ctypes.c_uint32]),
                ("fx_sensor_measure", None, [ctypes.POINTER(FxSensor), ctypes.c_double,
                                             ctypes.c_double, dp, dp]),
                ("fx_reference_eval", None, [ctypes.POINTER(FxReference), ctypes.c_double,
                                             dp, dp, dp]),
                ("fx_pyrandom_seed", None, [ctypes.POINTER(FxPyRandom), ctypes.c_uint32]),
                ("fx_pyrandom_random", ctypes.c_double, [ctypes.POINTER(FxPyRandom)]),
                ("fx_pyrandom_gauss", ctypes.c_double, [ctypes.POINTER(FxPyRandom),
                                                        ctypes.c_double, ctypes.c_double])):
            getattr(lib, fn).restype = res
            getattr(lib, fn).argtypes = args
        _check_layout(lib)
        _LIB[path] = lib
    return _LIB[path]


def _check_layout(lib):
    """The ctypes mirrors must be the C structs (a changed header fails here, not later)."""
    for i, t in enumerate((FxClosedLoop, FxManipulator, FxReference, FxSensor)):
        if lib.fx_closed_loop_sizeof(i) != ctypes.sizeof(t):
            raise RuntimeError(f"{t.__name__}: the ctypes mirror does not match the C struct")
    if lib.fx_closed_loop_sizeof(4) != len(_controller_variables()):
        raise RuntimeError("the engine library was built from another variable table")
    if lib.fx_closed_loop_columns().decode() != ",".join(COLUMNS + INPUT_COLUMNS):
        raise RuntimeError("the C trace columns are not fxsmc.engines.trace's")


@functools.lru_cache(maxsize=None)
def _controller_variables():
    vs = model_description.variables()
    return tuple(vs + [model_description.time_variable(len(vs))])


def controller_values(values):
    """The controller's parameters by value reference (fxsmc_variables.h): Reals, Booleans
    as 0/1, choices as their 1-based position."""
    vs = _controller_variables()
    out = np.zeros(len(vs))
    for v in vs:
        if v.causality != "parameter":
            continue
        x = values[v.name]
        out[v.vr] = v.row.item_value(x) if v.row.kind == "choice" else float(x)
    return out


def setup(values):
    """The FxClosedLoop of resolved parameter values."""
    s = fill(FxClosedLoop, values)
    s.n_steps = steps(values)
    return s


def run(values, progress=None, out=None, library_path=None):
    """fxsmc.engines.inprocess.run in C: the same dict of arrays, bit for bit. Errors raise what the
    in-process loop raises (ParameterError, SimulationError, Diverged) with C's message.
    library_path: a built library to use as it is (default: build/out's, or out's)."""
    rows = _rows(values, out, library_path)
    if progress is not None:
        progress(len(rows) - 1, len(rows) - 1)
    return {c: rows[:, i] for i, c in enumerate(COLUMNS + INPUT_COLUMNS)}


def metrics(values, library_path=None):
    """The metrics of one run (fxsmc.results.metrics.compute's with d_error_rms, bit for
    bit), computed in C on the run's buffer (fxsmc.engines.cmaster.metrics_of); None where
    the C master's library is not built here (the caller computes them from the run's
    trace: the same bits). The errors of `run`."""
    if cmaster.library_if_built() is None:
        return None
    with _BUFFERS.take((steps(values) + 1, len(COLUMNS + INPUT_COLUMNS))) as (rows, work):
        _rows(values, None, library_path, rows)
        cols = COLUMNS[1:] + INPUT_COLUMNS          # after time
        e1_u_S = {n: cols.index(n) for n in ("e1", "u", "S")}
        return cmaster.metrics_of(rows, [e1_u_S], [values["sigma"]],
                                  (cols.index("d"), cols.index("d_hat"), values["m"]),
                                  work)[0]


def metrics_batch(values_list, library_path=None, limit=None, processes=1):
    """`metrics` of each run (None: see `metrics`), or the exception of a run that failed
    (its row). A run is ~2 ms of the loop's own C, no FMU: it runs in the caller's process
    (`limit` and `processes` unused)."""
    out = []
    for values in values_list:
        try:
            out.append(metrics(values, library_path))
        except Exception as exc:             # a run's failure is its row, not the batch's
            out.append(exc)
    return out


def _rows(values, out=None, library_path=None, rows=None):
    """The run's trace buffer, rows of COLUMNS + INPUT_COLUMNS: `rows` (a C-contiguous
    float64 array of that shape) or a new one."""
    lib = library(out, library_path)
    s = setup(values)
    ctrl = controller_values(values)
    shape = (s.n_steps + 1, len(COLUMNS + INPUT_COLUMNS))
    if rows is None:
        rows = np.empty(shape)
    elif rows.shape != shape or rows.dtype != np.float64 or not rows.flags.c_contiguous:
        raise ValueError(f"rows: a C-contiguous float64 array of shape {shape} expected")
    msg = ctypes.create_string_buffer(2048)
    dp = ctypes.POINTER(ctypes.c_double)
    status = lib.fx_closed_loop_run(ctrl.ctypes.data_as(dp), ctypes.byref(s),
                                    rows.ctypes.data_as(dp), msg, len(msg))
    if status:
        raise ERRORS.get(status, SimulationError)(msg.value.decode(errors="replace"))
    return rows
