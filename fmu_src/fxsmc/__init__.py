"""fxsmc: fixed-time sliding-mode control with a fixed-time disturbance observer.

For scripts: fxsmc.fmu_path(model, kind) and fxsmc.ssp_path(), the packaged FMUs and SSP
(fxsmc.fmus)."""
__version__ = "0.1.0"
API = ("fmu_path", "ssp_path")


def __getattr__(name):
    # Imported on first use: `import fxsmc` (in every pythonfmu FMU, every worker) stays
    # as cheap as the version number.
    if name in API:
        from fxsmc import fmus
        return getattr(fmus, name)
    raise AttributeError(f"module 'fxsmc' has no attribute {name!r}")
