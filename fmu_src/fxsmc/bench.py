"""`fxsmc bench`: microseconds per macro step of each engine on one scenario (median of
several runs), and what one call of the native controller costs from a C host with no
Python. A command that prints its figures, not a timed test."""
import platform
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from . import engines, scenarios, simulate

CASES = (
    ("inprocess", dict(engine="inprocess")),
    ("native (the in-process loop in C)", dict(engine="native")),
    ("fmpy gauss-seidel, pythonfmu controller", dict(engine="fmpy", controller_fmu="python")),
    ("fmpy gauss-seidel, native controller", dict(engine="fmpy", controller_fmu="native")),
    ("fmpy gauss-seidel, native FMI 3 controller", dict(engine="fmpy", controller_fmu="fmi3")),
    ("fmpy jacobi, pythonfmu controller", dict(engine="fmpy", order="jacobi",
                                                controller_fmu="python")),
    ("fmpy jacobi, native controller", dict(engine="fmpy", order="jacobi",
                                             controller_fmu="native")),
    ("libcosim (jacobi), pythonfmu controller", dict(engine="libcosim", order="jacobi",
                                                      controller_fmu="python")),
    ("libcosim (jacobi), native controller", dict(engine="libcosim", order="jacobi",
                                                   controller_fmu="native")),
)


def c_host_rows(ssp_path, repeat, log):
    """The C host (tests/host/host.c): one set + doStep + get of the native controller, and
    its whole closed loop against the C plant (wall time of `host trace`, CSV writing
    included)."""
    from . import native, ssp
    so = next((ssp.folder_of(ssp_path) / "resources").glob("FixedTimeSMC-native.fmu"))
    with tempfile.TemporaryDirectory(prefix="fxsmc-bench-") as tmp:
        tmp = Path(tmp)
        import zipfile
        with zipfile.ZipFile(so) as z:
            z.extractall(tmp / "fmu")
        lib = next((tmp / "fmu" / "binaries").glob("*/FixedTimeSMC.so"))
        host = native.build_host(tmp / "host")
        env = {"PATH": "/usr/bin:/bin", "LC_ALL": "C"}
        run = subprocess.run([str(host), "bench", str(lib), "5"], env=env, check=True,
                             capture_output=True, text=True)
        call = float(re.search(r"median ([0-9.]+) us", run.stdout).group(1))
        times = []
        for i in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([str(host), "trace", str(lib), str(tmp / "trace.csv")], env=env,
                           check=True, capture_output=True, cwd=tmp)
            times.append(time.perf_counter() - t0)
        log(f"bench: C host: {call:.3f} µs per call, loop {statistics.median(times):.3f} s")
    return [{"engine": "C host: native set+doStep+get (per call)", "us_per_step": call,
             "us_per_step_min": call, "runs": 1},
            {"engine": "C host: native controller + C plant, whole run",
             "us_per_step": 1e6 * statistics.median(times) / 10000,
             "us_per_step_min": 1e6 * min(times) / 10000, "runs": repeat}]


def run(scenario="example1-case1", repeat=5, log=print):
    values = scenarios.values(scenario)
    n = simulate.steps(values)
    path = engines.built_ssp(log=log)
    rows = []
    for label, opts in CASES:
        opts = dict(opts, ssp=path) if opts["engine"] not in ("inprocess", "native") else opts
        engines.run(values, **opts)                 # warm-up: unpack, import, caches
        times = []
        # a native run takes ~1 ms: more of them for a median that load does not dominate
        for i in range(max(repeat, 50) if opts["engine"] == "native" else repeat):
            t0 = time.perf_counter()
            engines.run(values, **opts)
            times.append(time.perf_counter() - t0)
            if opts["engine"] != "native":
                log(f"bench: {label} run {i + 1}/{repeat}: {times[-1]:.3f} s")
        rows.append({"engine": label, "us_per_step": 1e6 * statistics.median(times) / n,
                     "us_per_step_min": 1e6 * min(times) / n, "runs": len(times)})
    if scenario == "example1-case1":
        rows += c_host_rows(path, repeat, log)
    by = {r["engine"]: r["us_per_step"] for r in rows}
    speedup = (by["fmpy gauss-seidel, pythonfmu controller"]
               / by["fmpy gauss-seidel, native controller"])
    native_speedup = by["inprocess"] / by["native (the in-process loop in C)"]
    return {"scenario": scenario, "steps": n, "repeat": repeat,
            "machine": f"{platform.machine()}, {platform.python_implementation()} "
                       f"{platform.python_version()}", "results": rows,
            "fmpy_native_speedup": speedup, "native_engine_speedup": native_speedup}


def table(result):
    lines = [f"{result['scenario']}, {result['steps']} steps, median of {result['repeat']} "
             f"runs ({result['machine']})",
             f"{'engine':48s} {'µs/step':>10s} {'min':>10s}"]
    for r in result["results"]:
        lines.append(f"{r['engine']:48s} {r['us_per_step']:10.3f} {r['us_per_step_min']:10.3f}")
    lines.append(f"fmpy gauss-seidel: native controller {result['fmpy_native_speedup']:.2f}x "
                 "faster per step than the pythonfmu one")
    lines.append(f"native engine: {result['native_engine_speedup']:.1f}x faster per run than "
                 "inprocess (target >= 40x)")
    return "\n".join(lines)
