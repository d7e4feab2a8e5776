"""`fxsmc build`: the pythonfmu FMUs (controller, plant, reference), built from the faces in
fmu_src/ and plant/, each carrying the fxsmc package in its resources; the native FMUs of
the controller, the plant and the reference (FMI 2.0 and 3.0, fxsmc.native); and the closed loop ClosedLoop.ssp (ssp/'s SSD and
SSVs with those FMUs)."""
import os
import shutil
import tempfile
from pathlib import Path

from . import native, ssp

ROOT = Path(__file__).resolve().parents[2]          # the repository (fmu_src/fxsmc/..)
DEFAULT_OUT = ROOT / "build" / "out"
FACES = {
    "FixedTimeSMC": ROOT / "fmu_src" / "FixedTimeSMC.py",
    "Manipulator": ROOT / "plant" / "Manipulator.py",
    "Reference": ROOT / "plant" / "Reference.py",
}


def build(out=DEFAULT_OUT, log=print, platforms=None):
    """Build every FMU into `out` (the native ones for `platforms`, fxsmc.platforms rows;
    default: all whose compiler is found); returns {name: path}."""
    from pythonfmu.builder import FmuBuilder
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    package = ROOT / "fmu_src" / "fxsmc"
    built = {}
    with tempfile.TemporaryDirectory(prefix="fxsmc-build-") as tmp:
        # A clean copy of the package: no caches, nothing but sources.
        clean = Path(tmp) / "fxsmc"
        shutil.copytree(package, clean, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        for name, script in FACES.items():
            log(f"build: {name}.fmu")
            built[name] = Path(FmuBuilder.build_FMU(script, dest=out / f"{name}.fmu",
                                                    project_files=[clean]))
    built.update(native.build_native(out, log=log, targets=platforms))
    log("build: ClosedLoop.ssp")
    built["ClosedLoop"] = ssp.pack(out / "ClosedLoop.ssp", built, ROOT / "ssp")
    from . import cbuild                         # the native engine's library (--engine native)
    built["engine"] = cbuild.build(out, log=log)
    return built


def needs_build(out=DEFAULT_OUT):
    """True when an FMU is missing or older than any source it is built from."""
    out = Path(out)
    sources = (list((ROOT / "fmu_src").rglob("*.py")) + list(FACES.values())
               + list((ROOT / "ssp").iterdir()) + native.source_files())
    newest = max(os.path.getmtime(p) for p in sources)
    outputs = ([out / f"{n}.fmu" for n in list(FACES)
                + [n for m in native.MODELS for n in m.fmu_names.values()]]
               + [out / "ClosedLoop.ssp"])
    return any(not p.exists() or os.path.getmtime(p) < newest for p in outputs)
