"""The C co-simulation master's shared library (fmu_src/master/master.c, the engine
`--engine cmaster`: fxsmc.engines.cmaster), compiled for a platform of fxsmc.fmi.platforms
(its compiler and flags, as the FMUs and the native engine are) against the FMI 2.0 and
3.0 headers into `libfxsmc_master-<platform>.so` (`.dll` on Windows).

`fxsmc build` builds it for every platform whose compiler is found, beside the native
engine's library; a wheel carries those under fxsmc/data/prebuilt/. The engine loads this
interpreter's: the installed package's, or in a checkout build/out's, built on demand when
it is missing or older than its sources.
"""
from pathlib import Path

from fxsmc import resources
from fxsmc.fmi.shared_library import NoLibrary, SharedLibrary  # noqa: F401  (callers catch it here)

MASTER = "fmu_src/master"               # the master's C, relative to the source root
FILES = ("master.h", "shortest_pow10.h", "shortest.h", "shortest.c", "pool.h", "pool.c", "master.c")


def _fmi_headers():
    from fxsmc.fmi.native import fmi_headers
    return [fmi_headers()]


LIBRARY = SharedLibrary(
    "libfxsmc_master", "C master", "--engine fmpy",
    lambda: {n: resources.source(MASTER) / n for n in FILES},
    lambda: [*(resources.source(MASTER) / n for n in FILES), Path(__file__)], _fmi_headers)
file_name, library_path, needs_build = LIBRARY.file_name, LIBRARY.library_path, \
    LIBRARY.needs_build
build, build_all, available, ensure = LIBRARY.build, LIBRARY.build_all, LIBRARY.available, \
    LIBRARY.ensure
