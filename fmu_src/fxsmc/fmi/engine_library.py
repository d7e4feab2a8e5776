"""The native engine's shared library: the controller's model code (fmu_src/controller/model.c
and the glue's variables.c, what the C FMUs compile), the plant's and the reference's physics
(plant/Manipulator/, plant/Reference/) and the closed loop (fmu_src/engine/closed_loop.c),
compiled with gcc into
build/out/libfxsmc_engine.so. `fxsmc build` builds it; fxsmc.engines.native builds it on
demand when it is missing or older than any of its sources.
"""
import os
import subprocess
import tempfile
from pathlib import Path

from fxsmc import resources
from fxsmc.fmi import c_header, native, platforms
from fxsmc.models import CONTROLLER, MANIPULATOR, REFERENCE

ENGINE = "fmu_src/engine"               # the closed loop's C, relative to the source root
LIBRARY = "libfxsmc_engine.so"
# (model, C files of its folder): the controller's law, the plant's and reference's physics.
MODEL_C = ((CONTROLLER, ("model.c",)),
           (MANIPULATOR, ("pyrandom.c", "manipulator.c")), (REFERENCE, ("reference.c",)))


def _dirs():
    """The include folders: the glue's, each model's, the engine's."""
    return [native.glue_dir(), *(native.model_dir(m) for m, _ in MODEL_C),
            resources.source(ENGINE)]


def _c_files():
    return ([native.model_dir(m) / n for m, names in MODEL_C for n in names]
            + [native.glue_dir() / "variables.c", resources.source(ENGINE) / "closed_loop.c"])
# The FMUs' options on this machine (fxsmc.fmi.platforms: -ffp-contract=off keeps every + and *
# rounding as in CPython) minus -fvisibility=hidden, so that ctypes sees the API; -Bsymbolic
# binds the library's own calls to its own functions even next to a native FMU in the same
# process.
CFLAGS = tuple(f for f in platforms.COMMON_CFLAGS + platforms.NATIVE.cflags
               if f != "-fvisibility=hidden")
LDFLAGS = ("-shared", "-Wl,-z,defs", "-Wl,-Bsymbolic", "-lm")


def default_out():
    from fxsmc.fmi.build import DEFAULT_OUT
    return DEFAULT_OUT


def library_path(out=None):
    return Path(out if out is not None else default_out()) / LIBRARY


def _inputs():
    files = [*native.source_files(), *resources.source(ENGINE).iterdir(), Path(__file__)]
    return [p for p in files if p.is_file()]


def needs_build(out=None):
    """True when the library is missing or older than a source or its generators."""
    lib = library_path(out)
    if not lib.exists():
        return True
    return os.path.getmtime(lib) < max(os.path.getmtime(p) for p in _inputs())


def build(out=None, log=print, cc="gcc"):
    """Compile the library into `out` (default build/out); returns its path. Written under a
    temporary name and renamed, so that a process that loads it never sees half a file."""
    lib = library_path(out)
    lib.parent.mkdir(parents=True, exist_ok=True)
    log(f"build: {lib.name} (native engine)")
    header, text = c_header.generated_header(CONTROLLER)
    with tempfile.TemporaryDirectory(prefix="fxsmc-engine-") as tmp:
        (Path(tmp) / header).write_text(text)
        partial = Path(tmp) / lib.name
        cmd = [cc, *CFLAGS, f"-I{tmp}", *(f"-I{d}" for d in _dirs()),
               *map(str, _c_files()), "-o", str(partial), *LDFLAGS]
        try:
            subprocess.run(cmd, check=True, capture_output=True, text=True)
        except FileNotFoundError:
            raise RuntimeError(f"the native engine needs a C compiler ({cc} not found)") from None
        except subprocess.CalledProcessError as exc:
            raise RuntimeError(f"{cc} failed for the native engine:\n{exc.stderr}") from None
        tmp_in_out = lib.with_name(f".{lib.name}.{os.getpid()}.partial")
        tmp_in_out.write_bytes(partial.read_bytes())
        os.replace(tmp_in_out, lib)
    return lib


def ensure(out=None, log=None):
    """The library's path, built first if needed."""
    if needs_build(out):
        build(out, log=log or (lambda s: None))
    return library_path(out)
