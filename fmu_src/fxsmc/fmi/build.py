"""`fxsmc build`: every FMU of every model (fxsmc.models): the pythonfmu FMU of its face,
carrying the fxsmc package in its resources, and its C FMUs, FMI 2.0 and 3.0
(fxsmc.fmi.native); the closed loop ClosedLoop.ssp (ssp/'s SSD and SSVs with those FMUs);
and the native engine's library (fxsmc.fmi.engine_library)."""
import os
import shutil
import tempfile
from pathlib import Path

from fxsmc import models, resources
from fxsmc.fmi import native, ssp

DEFAULT_OUT = resources.CHECKOUT_OUT
SSP_SOURCES = "ssp"                     # the SSD and the SSVs, relative to the source root


def build_python(out, log=print, models=models.MODELS):
    """The pythonfmu FMU of each model's face into `out`; returns {file stem: path}."""
    from pythonfmu.builder import FmuBuilder
    built = {}
    with tempfile.TemporaryDirectory(prefix="fxsmc-build-") as tmp:
        # A clean copy of the package: its Python sources only (no caches, no data/).
        clean = Path(tmp) / "fxsmc"
        shutil.copytree(resources.PACKAGE, clean,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "data"))
        for model in models:
            file = model.fmu_file("python")
            log(f"build: {file}")
            built[file[:-len(".fmu")]] = Path(FmuBuilder.build_FMU(
                resources.source(model.face), dest=out / file, project_files=[clean]))
    return built


def build(out=DEFAULT_OUT, log=print, platforms=None):
    """Build every FMU into `out` (the C ones for `platforms`, fxsmc.fmi.platforms rows;
    default: all whose compiler is found), the SSP and the engine library; returns
    {name: path}."""
    from fxsmc.fmi import engine_library
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    built = build_python(out, log)
    built.update(native.build_native(out, log=log, targets=platforms))
    log("build: ClosedLoop.ssp")
    built["ClosedLoop"] = ssp.pack(out / "ClosedLoop.ssp", built,
                                   resources.source(SSP_SOURCES))
    built["engine"] = engine_library.build(out, log=log)
    return built


def needs_build(out=DEFAULT_OUT):
    """True when an FMU or the SSP is missing or older than any source it is built from."""
    out = Path(out)
    sources = (list(resources.PACKAGE.rglob("*.py"))
               + [resources.source(m.face) for m in models.MODELS]
               + list(resources.source(SSP_SOURCES).iterdir()) + native.source_files())
    newest = max(os.path.getmtime(p) for p in sources)
    outputs = ([out / m.fmu_file(kind) for m in models.MODELS for kind in models.KINDS]
               + [out / "ClosedLoop.ssp"])
    return any(not p.exists() or os.path.getmtime(p) < newest for p in outputs)
