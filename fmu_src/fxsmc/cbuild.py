"""The native engine's shared library: the controller's model code
(fmu_src/controller/model.c and the glue's variables.c, what the native FMUs compile), the plant and reference in C (plant/native/) and the
closed loop (fmu_src/engine/closed_loop.c), compiled with gcc into
build/out/libfxsmc_engine.so. `fxsmc build` builds it; fxsmc.native_engine builds it on
demand when it is missing or older than any of its sources.
"""
import os
import subprocess
import tempfile
from pathlib import Path

from . import native, platforms

ROOT = native.ROOT
PLANT_SOURCES = ROOT / "plant" / "native"
ENGINE_SOURCES = ROOT / "fmu_src" / "engine"
LIBRARY = "libfxsmc_engine.so"
CONTROLLER_SOURCES = native.CONTROLLER.sources["model.c"].parent
C_FILES = (CONTROLLER_SOURCES / "model.c", native.SOURCES / "variables.c",
           PLANT_SOURCES / "pyrandom.c",
           PLANT_SOURCES / "manipulator.c", PLANT_SOURCES / "reference.c",
           ENGINE_SOURCES / "closed_loop.c")
# The FMUs' options on this machine (fxsmc.platforms: -ffp-contract=off keeps every + and *
# rounding as in CPython) minus -fvisibility=hidden, so that ctypes sees the API; -Bsymbolic
# binds the library's own calls to its own functions even next to a native FMU in the same
# process.
CFLAGS = tuple(f for f in platforms.COMMON_CFLAGS + platforms.NATIVE.cflags
               if f != "-fvisibility=hidden")
LDFLAGS = ("-shared", "-Wl,-z,defs", "-Wl,-Bsymbolic", "-lm")


def default_out():
    from .fmubuild import DEFAULT_OUT
    return DEFAULT_OUT


def library_path(out=None):
    return Path(out if out is not None else default_out()) / LIBRARY


def _inputs():
    files = [*native.source_files(), *PLANT_SOURCES.iterdir(), *ENGINE_SOURCES.iterdir(),
             Path(__file__)]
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
    header, text = native.generated_header(native.CONTROLLER)
    with tempfile.TemporaryDirectory(prefix="fxsmc-engine-") as tmp:
        (Path(tmp) / header).write_text(text)
        partial = Path(tmp) / lib.name
        cmd = [cc, *CFLAGS, f"-I{tmp}", f"-I{CONTROLLER_SOURCES}", f"-I{native.SOURCES}",
               f"-I{PLANT_SOURCES}",
               f"-I{ENGINE_SOURCES}", *map(str, C_FILES), "-o", str(partial), *LDFLAGS]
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
