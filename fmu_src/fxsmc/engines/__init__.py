"""The engines that run a scenario's closed loop and return its trace (dict of arrays,
fxsmc.engines.trace), one record each (fxsmc.engines.engine.Engine) in ENGINES:

inprocess:   the library's own sampled-data loop (fxsmc.engines.inprocess), the reference.
native:      the in-process loop in C, one call per run (fxsmc.engines.native), bit for bit.
fmpy:        the SSP's FMUs in our scripted fmpy master (Gauss-Seidel or Jacobi order).
cmaster:     the SSP's native FMUs in our C master (fxsmc.engines.cmaster): the fmpy
             master's loop in C, the same trace bit for bit, in either order.
libcosim:    the SSP run by the Open Simulation Platform's libcosim (Jacobi order).
omsimulator: the SSP run by OpenModelica's OMSimulator (its fixed-step master oms-ma).
fmpy-ssp:    the SSP run by fmpy's own runner, fmpy.ssp.simulate_ssp (Jacobi, no initial
             exchange).
ecos:        the SSP run by NTNU's Ecos through ecospy (Jacobi order; FMI 2.0 and 3.0).
pil:         processor in the loop: one controller of the SSP on an emulated Cortex-M
             (fxsmc.engines.pil), the other FMUs in our fmpy master.

The FMU engines take the SSP (default: built_ssp(), the packaged one; in a checkout built
on first use) and give each component the parameter values whose names it has. Every FMU
engine's module has one `run(values, system, request)` (fxsmc.engines.engine.Request: the
stepping order, the FMUs chosen, progress, log); the library engines run the module their
system's record names. A module is imported when its engine runs, so that listing the
engines (the CLI's --help) imports none of them.
"""
import os

from fxsmc.engines.engine import Engine, EngineError


# An engine that reads an FMU's outputs only after its doStep, never again after setting an
# input they depend on directly (the two-link arm's torque block: its v_applied on what the
# arm applied) runs that block with v_applied computed at doStep.
AFTER_DO_STEP = (("v_applied_feedthrough", False, "it reads v1_applied, v2_applied only "
                                                  "after doStep"),)


def _built_library(log):
    from fxsmc.fmi import engine_library
    return {"library": str(engine_library.ensure(log=log))}


def _built_ssp(log):
    return {"ssp": str(built_ssp())}


def _built_master(log):
    """The C master's library, built if needed: campaigns hand its path to their workers,
    which may import fxsmc from elsewhere (a pythonfmu FMU's copy of the package)."""
    from fxsmc.fmi import master_library
    return {"library": str(master_library.ensure(log=log))}


ENGINES = {e.name: e for e in (
    # A run costs ~0.1 s: a few per campaign task.
    Engine("inprocess", "the library's loop in Python, the reference", "", batch=4,
           library=True, prepare=lambda log: {}),
    # A run costs ~2 ms, less than a Dask task: many per task. It runs our own C only, no
    # FMU: nothing to isolate (campaigns start in their own process, campaign.Runner).
    Engine("native", "the same loop in C, built if needed; the same trace bit for bit", "",
           batch=50, bench_runs=50, same_trace_as="inprocess", library=True, metrics=True,
           takes_library=True, prepare=_built_library, isolates=True),
    Engine("fmpy", "our fmpy master over the SSP's FMUs", "fxsmc.engines.fmpy_master",
           orders=("gauss-seidel", "jacobi"), fmi_versions=(2, 3), prepare=_built_ssp),
    # The fmpy master's loop in C over native FMUs (no pythonfmu component): a run of
    # ~4 ms per 10^4 steps of three FMUs, instantiated once per process and reset. On POSIX
    # its batches run in forked children, one per core, that a crash or a hang costs one run.
    Engine("cmaster", "our C master over the SSP's native FMUs; the fmpy master's trace "
           "bit for bit", "fxsmc.engines.cmaster", orders=("gauss-seidel", "jacobi"),
           fmi_versions=(2, 3), native_only=True, batch=50, bench_runs=50,
           same_trace_as="fmpy", takes_library=True, metrics=True,
           prepare=lambda log: {**_built_ssp(log), **_built_master(log)},
           prepare_library=_built_master, isolates=os.name == "posix",
           parallel=os.name == "posix"),
    # libcosim 0.10 runs FMI 2.0 only, and exchanges values after every FMU stepped.
    # It reads an FMU's outputs only right after its doStep (fxsmc.engines.libcosim).
    Engine("libcosim", "the Open Simulation Platform's libcosim over the SSP's FMUs",
           "fxsmc.engines.libcosim", orders=("jacobi",), fmi_versions=(2,), needs="libcosimpy",
           prepare=_built_ssp, forces=AFTER_DO_STEP),
    # OMSimulator 3.0.0's master oms-ma exchanges values after every FMU stepped, as Jacobi
    # does; FMI 3.0 FMUs crash it (re-checked with the Int32 choices, tests/test_omsimulator.py).
    # One process per run of its own: not for campaigns.
    Engine("omsimulator", "OpenModelica's OMSimulator over the SSP's FMUs, if installed",
           "fxsmc.engines.omsimulator", orders=("jacobi",), fmi_versions=(2,),
           campaigns=False, tool="OMSimulator"),
    # fmpy.ssp.simulate_ssp, called as a user calls it: Jacobi with no initial exchange;
    # it instantiates FMI 1.0 and 2.0 FMUs only. It
    # unpacks the whole SSP per run and leaves it behind when an FMU fails: not for
    # campaigns.
    Engine("fmpy-ssp", "fmpy's own SSP runner, fmpy.ssp.simulate_ssp, over the SSP",
           "fxsmc.engines.fmpy_ssp", orders=("jacobi",), fmi_versions=(2,), campaigns=False,
           initial_exchange=False, forces=AFTER_DO_STEP),
    # Ecos 0.7.2's fixed-step algorithm steps every FMU, then exchanges (Jacobi); it reads
    # FMI 2.0 and 3.0 FMUs (not FMI 3.0 Enumerations: the choices are Int32). A run takes
    # over the process's stdout for Ecos's log: one at a time, not in campaigns' threads.
    Engine("ecos", "NTNU's Ecos (ecospy) over the SSP's FMUs, FMI 2.0 or 3.0",
           "fxsmc.engines.ecos", orders=("jacobi",), fmi_versions=(2, 3), campaigns=False,
           needs="ecospy", forces=AFTER_DO_STEP),
    # qemu-system-arm runs the controller's firmware (built with arm-none-eabi-gcc) in
    # lockstep with the plant FMUs: a few ms per step, one qemu per run: not for campaigns.
    Engine("pil", "processor in the loop: the controller's C on an emulated Cortex-M "
           "(qemu, --mcu), the plant FMUs in our fmpy master", "fxsmc.engines.pil",
           orders=("gauss-seidel", "jacobi"), fmi_versions=(2,), campaigns=False,
           tool="qemu-system-arm", target=True),
)}


def get(name):
    """The record of engine `name`, or EngineError naming the engines there are."""
    try:
        return ENGINES[name]
    except KeyError:
        raise EngineError(f"unknown engine {name!r} (one of: {', '.join(ENGINES)})") from None


def run(values: dict, engine: str = "inprocess", **options) -> dict:
    """The trace ({column: array}, the columns of the system's record) of one run of the
    resolved parameter values `values` (fxsmc.scenarios.values, or fxsmc.fmi.ssp.run_values
    of an SSP) on engine `engine` (a name of ENGINES). `options`: the fields of
    fxsmc.engines.engine.Request (order, ssp, controller_fmu, plant_fmu, progress,
    wire_u_applied, log, library). EngineError for a request the engine cannot run,
    fxsmc.engines.trace.SimulationError for a run that fails."""
    return get(engine).run(values, **options)


def names(where=lambda engine: True):
    """The names of the engines whose record satisfies `where`, in table order."""
    return [e.name for e in ENGINES.values() if where(e)]


def campaign_engines():
    """The names of the engines campaigns and tunes may use."""
    return names(lambda e: e.campaigns)


def same_trace(name):
    """The engine whose traces `name`'s equal bit for bit (itself if none, or unknown)."""
    engine = ENGINES.get(name)
    return (engine.same_trace_as or name) if engine else name


def default_campaign_engine():
    """The engine campaigns use when none is named: native once its library is there (an
    installed wheel's for this platform, or in a checkout build/out's, built by `fxsmc
    build` or an earlier native run; rebuilt on use when its sources changed), else
    inprocess. Both give the same trace bit for bit."""
    from fxsmc.fmi import engine_library
    return "native" if engine_library.available() else "inprocess"


def default_for(spec, system=None):
    """The engine a command runs the system `spec` (fxsmc.fmi.systems) on when none is
    named: default_campaign_engine's choice where the system's record has that library
    loop (native: C); else, given the SSP's `system` (fxsmc.fmi.ssp.System) whose every FMU
    is native, the first engine of native FMUs that runs it (cmaster: the loop in C, the
    fmpy master's traces bit for bit, which a system's library loops equal); else its first
    library loop; else the first FMU engine of ENGINES (fmpy), which runs any SSP."""
    import importlib
    preferred = default_campaign_engine()
    if preferred in spec.loops:
        return preferred
    if system is not None:
        for e in ENGINES.values():
            if e.native_only and importlib.import_module(e.code).runs(system):
                return e.name
    return next(iter(spec.loops), None) or names(lambda e: e.runs_fmus)[0]


def built_ssp(log=None):
    """The SSP the FMU engines run: the installed package's ClosedLoop.ssp, or in a checkout
    build/out's, built first if missing or older than its sources (one line per file on
    stderr, or to `log`)."""
    from fxsmc.fmi import build
    return build.packaged(build.SSP_FILE, log=log)
