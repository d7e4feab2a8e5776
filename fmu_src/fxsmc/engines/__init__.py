"""Engines that run a scenario's closed loop and return its trace (dict of arrays).

inprocess: the library's own sampled-data loop (fxsmc.engines.inprocess), the reference.
fmpy:      the SSP's FMUs in our scripted fmpy master (Gauss-Seidel or Jacobi order).
libcosim:  the SSP run by the Open Simulation Platform's libcosim (Jacobi order).
native:    the in-process loop in C, one call per run (fxsmc.engines.native), bit for bit.
omsimulator: the SSP run by OpenModelica's OMSimulator (its fixed-step master oms-ma).
The FMU engines take the SSP (default: built_ssp(), the packaged one) and give
each component the parameter values whose names it has.
"""
ENGINES = ("inprocess", "native", "fmpy", "libcosim", "omsimulator")


def run(values, engine="inprocess", progress=None, order="gauss-seidel", wire_u_applied=True,
        ssp=None, controller_fmu=None, library=None, log=None, plant_fmu=None):
    """The trace of one run. FMU engines: `ssp` (default: the built one) and, to run other
    FMUs than the SSD's (the native FMI 2.0 ones), controller_fmu = python | native | fmi3
    and plant_fmu = python | native (the plant and the reference).
    native: `library`, the engine library to use (default: build/out's, built if needed)."""
    if engine == "inprocess":
        from fxsmc.engines.inprocess import run as run_inprocess
        return run_inprocess(values, progress=progress)
    if engine == "native":
        from fxsmc.engines.native import run as run_native
        return run_native(values, progress=progress, library_path=library)
    from fxsmc.fmi import ssp as ssp_module
    path = ssp if ssp is not None else built_ssp()
    if engine == "fmpy":
        from fxsmc.engines import fmpy_master
        system = ssp_module.load(path)
        ssp_module.use_fmus(system, controller_fmu, plant_fmu)
        return fmpy_master.run(values, system, order, wire_u_applied, progress)
    if engine == "libcosim":
        from fxsmc.engines import libcosim
        if order != "jacobi":
            raise ValueError("libcosim steps in Jacobi order only (use --order jacobi)")
        if controller_fmu == "fmi3":
            raise ValueError("libcosim runs FMI 2.0 FMUs only")
        return libcosim.run(values, path, wire_u_applied, progress, controller_fmu, plant_fmu)
    if engine == "omsimulator":
        from fxsmc.engines import omsimulator
        if order != "jacobi":
            raise ValueError("OMSimulator's master oms-ma exchanges values after every FMU "
                             "stepped, as Jacobi does (use --order jacobi)")
        return omsimulator.run(values, path, wire_u_applied, progress, controller_fmu, log,
                               plant_fmu)
    raise ValueError(f"unknown engine {engine!r} (one of: {', '.join(ENGINES)})")


def built_ssp(log=None):
    """The SSP the FMU engines run: the installed package's ClosedLoop.ssp, or in a checkout
    build/out's, built first if missing or older than its sources (one line per file on
    stderr, or to `log`)."""
    from fxsmc.fmi import build as fmubuild
    return fmubuild.packaged(fmubuild.SSP_FILE, log=log)
