"""`fxsmc bench`: microseconds per macro step of each engine on one scenario (median of
several runs), and what one call of the native controller costs from a C host with no
Python. A command that prints its figures, not a timed test."""
import os
import platform
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from fxsmc import engines, scenarios
from fxsmc.engines.trace import steps

# The FMU engines run the SSD's FMUs (all native FMI 2.0) unless a case picks others.
ALL_NATIVE_FMPY = "fmpy gauss-seidel, all native FMUs"
PY_PLANT_FMPY = "fmpy gauss-seidel, native controller, pythonfmu plant+reference"
ALL_NATIVE_LIBCOSIM = "libcosim (jacobi), all native FMUs"
ALL_NATIVE_CMASTER = "cmaster gauss-seidel, all native FMUs"
PY_PLANT_LIBCOSIM = "libcosim (jacobi), native controller, pythonfmu plant+reference"
CASES = (
    ("inprocess", dict(engine="inprocess")),
    ("native (the in-process loop in C)", dict(engine="native")),
    ("fmpy gauss-seidel, all pythonfmu FMUs", dict(engine="fmpy", controller_fmu="python",
                                                   plant_fmu="python")),
    (PY_PLANT_FMPY, dict(engine="fmpy", plant_fmu="python")),
    (ALL_NATIVE_FMPY, dict(engine="fmpy")),
    ("fmpy gauss-seidel, native FMI 3 controller", dict(engine="fmpy", controller_fmu="fmi3")),
    ("fmpy jacobi, all native FMUs", dict(engine="fmpy", order="jacobi")),
    (ALL_NATIVE_CMASTER, dict(engine="cmaster")),
    ("cmaster jacobi, all native FMUs", dict(engine="cmaster", order="jacobi")),
    ("libcosim (jacobi), all pythonfmu FMUs", dict(engine="libcosim", order="jacobi",
                                                   controller_fmu="python",
                                                   plant_fmu="python")),
    (PY_PLANT_LIBCOSIM, dict(engine="libcosim", order="jacobi", plant_fmu="python")),
    (ALL_NATIVE_LIBCOSIM, dict(engine="libcosim", order="jacobi")),
)


C_HOST_LOOP = "C host: loop of the three native FMUs (per step)"
ECOS_OWN_LOOP = "ecos: its own loop (sim.step(n), no value read)"


def c_host_rows(ssp_path, repeat, log):
    """The C host (fmu_src/host/host.c) with the SSP's native FMI 2.0 FMUs: one set + doStep
    + get of the controller, one step of the whole loop of the three FMUs (the same loop
    the FMU engines run, with no master around it), and the wall time of `host trace`
    (process start and CSV writing included)."""
    from fxsmc.fmi import host as c_host, ssp
    from fxsmc.models import CONTROLLER, MANIPULATOR, REFERENCE
    resources = ssp.folder_of(ssp_path) / "resources"
    with tempfile.TemporaryDirectory(prefix="fxsmc-bench-") as tmp:
        tmp = Path(tmp)
        import zipfile
        libs = []
        for model in (CONTROLLER, MANIPULATOR, REFERENCE):
            with zipfile.ZipFile(resources / model.fmu_file("native")) as z:
                z.extractall(tmp / model.name)
            libs.append(str(next((tmp / model.name / "binaries").glob(f"*/{model.name}.so"))))
        host = c_host.build_host(tmp / "host")
        env = {"PATH": "/usr/bin:/bin", "LC_ALL": "C"}
        run = subprocess.run([str(host), "bench", *libs, "5"], env=env, check=True,
                             capture_output=True, text=True)
        call = float(re.search(r"set\+doStep\+get median ([0-9.]+) us", run.stdout).group(1))
        loop = float(re.search(r"loop step median ([0-9.]+) us", run.stdout).group(1))
        times = []
        for i in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([str(host), "trace", *libs, str(tmp / "trace.csv")], env=env,
                           check=True, capture_output=True, cwd=tmp)
            times.append(time.perf_counter() - t0)
        log(f"bench: C host: {call:.3f} µs per call, {loop:.3f} µs per loop step, "
            f"run {statistics.median(times):.3f} s")
    return [{"engine": "C host: native set+doStep+get (per call)", "us_per_step": call,
             "us_per_step_min": call, "runs": 1},
            {"engine": C_HOST_LOOP, "us_per_step": loop, "us_per_step_min": loop, "runs": 1},
            {"engine": "C host: the three native FMUs, whole run",
             "us_per_step": 1e6 * statistics.median(times) / 10000,
             "us_per_step_min": 1e6 * min(times) / 10000, "runs": repeat}]


def _c_host_rows_if_compiler(ssp_path, repeat, log):
    """c_host_rows, or none (one line to `log`) where the C host cannot be compiled."""
    from fxsmc.fmi import platforms
    if platforms.BUILD_HOST.compiler() is None:
        log(f"bench: C host rows skipped: they compile fmu_src/host/host.c, and no C "
            f"compiler ({platforms.BUILD_HOST.cc}) is found")
        return []
    return c_host_rows(ssp_path, repeat, log)


def profile(scenario="example1-case1", top=15, out=print):
    """cProfile of one all-native run in our fmpy master: where the time per step goes."""
    import cProfile
    import io
    import pstats
    values = scenarios.values(scenario)
    path = engines.built_ssp()
    engines.run(values, "fmpy", ssp=path)               # warm-up
    prof = cProfile.Profile()
    prof.enable()
    engines.run(values, "fmpy", ssp=path)
    prof.disable()
    text = io.StringIO()
    pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(top)
    out(text.getvalue())


def timed(label, engine, values, options, repeat, log, every_run=False):
    """The row of one engine: µs per step, median and min over max(repeat,
    engine.bench_runs) runs after a warm-up; or, where it cannot run here (its extra or
    program missing, a run it cannot make), a row saying why: the other rows are kept."""
    from fxsmc import extras
    from fxsmc.engines import EngineError
    from fxsmc.engines.trace import SimulationError
    from fxsmc.parameters import ParameterError
    n = steps(values)
    try:
        engine.check_system(values)
        engine.run(values, **options)                # warm-up: unpack, import, caches
    except (EngineError, extras.MissingExtra, SimulationError, ParameterError,
            OSError) as exc:
        row = {"engine": label, "skipped": str(exc).splitlines()[0]}
        log(f"bench: {label}: skipped: {row['skipped']}")
        return row
    times = []
    for i in range(max(repeat, engine.bench_runs)):
        t0 = time.perf_counter()
        engine.run(values, **options)
        times.append(time.perf_counter() - t0)
        if every_run and not engine.bench_runs:   # a ~1 ms run's many repeats: unlogged
            log(f"bench: {label} run {i + 1}/{repeat}: {times[-1]:.3f} s")
    if not every_run:
        log(f"bench: {label}: {1e6 * statistics.median(times) / n:.3f} µs/step")
    return {"engine": label, "us_per_step": 1e6 * statistics.median(times) / n,
            "us_per_step_min": 1e6 * min(times) / n, "runs": len(times)}


# The targets the issues set, as (name, numerator row, denominator row, op, target):
# the ratio of two rows' µs per step.
TARGETS = (
    ("fmpy gauss-seidel: all native, against the pythonfmu plant+reference",
     ALL_NATIVE_FMPY, PY_PLANT_FMPY, "<=", 0.6),
    ("libcosim: all native, against the pythonfmu plant+reference", ALL_NATIVE_LIBCOSIM,
     PY_PLANT_LIBCOSIM, "<=", 0.3),
    ("native engine: inprocess, against the native engine (its speed-up)", "inprocess",
     "native (the in-process loop in C)", ">=", 40.0),
    # the C master (docs/c-master.md): near the C host's own loop of the same FMUs, far
    # from the Python masters stepping the same binaries
    ("cmaster: its time per step over the C host's loop of the same FMUs",
     ALL_NATIVE_CMASTER, C_HOST_LOOP, "<=", 2.0),
    ("cmaster: fmpy's time per step over the C master's", ALL_NATIVE_FMPY, ALL_NATIVE_CMASTER,
     ">=", 20.0),
    ("cmaster: libcosim's time per step over the C master's", ALL_NATIVE_LIBCOSIM,
     ALL_NATIVE_CMASTER, ">=", 20.0),
)


def targets(by, which=None):
    """Each of `which` (default TARGETS) for the rows' µs per step `by` ({row: µs}): its
    ratio and whether it is met, or why it was not measured (a row that could not run
    here)."""
    out = []
    for name, top, bottom, op, target in TARGETS if which is None else which:
        entry = {"name": name, "ratio": None, "target": f"{op} {target:g}", "met": None}
        if top in by and bottom in by:
            entry["ratio"] = by[top] / by[bottom]
            entry["met"] = (entry["ratio"] <= target if op == "<=" else
                            entry["ratio"] >= target)
        else:
            entry["why"] = f"no row {next(r for r in (top, bottom) if r not in by)!r} here"
        out.append(entry)
    return out


# The C master's targets on an SSP of the single-link loop's native FMUs (bench --ssp).
SSP_TARGETS = (
    ("cmaster: its time per step over the C host's loop of the same FMUs",
     "cmaster gauss-seidel", C_HOST_LOOP, "<=", 2.0),
    ("cmaster: fmpy's time per step over the C master's", "fmpy gauss-seidel",
     "cmaster gauss-seidel", ">=", 20.0),
    ("cmaster: libcosim's time per step over the C master's", "libcosim jacobi",
     "cmaster gauss-seidel", ">=", 20.0),
    ("cmaster: Ecos's own loop's time per step over the C master's", ECOS_OWN_LOOP,
     "cmaster gauss-seidel", ">=", 4.0),
)


def run(scenario="example1-case1", repeat=5, log=print):
    values = scenarios.values(scenario)
    n = steps(values)
    path = engines.built_ssp(log=log)
    rows = []
    for label, opts in CASES:
        opts = dict(opts)
        engine = engines.get(opts.pop("engine"))
        if engine.runs_fmus:
            opts["ssp"] = path
        rows.append(timed(label, engine, values, opts, repeat, log, every_run=True))
    if scenario == "example1-case1":
        rows += _c_host_rows_if_compiler(path, repeat, log)
    by = {r["engine"]: r["us_per_step"] for r in rows if "us_per_step" in r}
    c_loop = by.get(C_HOST_LOOP)
    return {"scenario": scenario, "steps": n, "repeat": repeat,
            "machine": f"{platform.machine()}, {platform.python_implementation()} "
                       f"{platform.python_version()}", "results": rows,
            "targets": targets(by),
            "over_c_host_loop": {e: by[row] / c_loop for e, row in
                                 (("fmpy", ALL_NATIVE_FMPY), ("libcosim", ALL_NATIVE_LIBCOSIM),
                                  ("cmaster", ALL_NATIVE_CMASTER))
                                 if c_loop and row in by}}


def run_ssp(path, set_name=None, repeat=5, log=print):
    """µs per macro step of every engine and order that can run the SSP at `path` (any
    system: its library loops where its record has them, every FMU engine over its FMUs)
    on its set `set_name`, median of `repeat` runs; an engine that cannot run here (its
    extra or program missing) is a row saying why, and the rest are kept."""
    from fxsmc.fmi import ssp
    system = ssp.load(path)
    values = ssp.run_values(system, set_name)
    rows = []
    for engine in engines.ENGINES.values():
        for order in engine.orders:
            label = f"{engine.name} {order}" if engine.runs_fmus else engine.name
            if engine.target:           # its host time is the UART's; its cost is on target
                rows.append({"engine": label, "skipped": "its cost is instructions per "
                             "control step on the target: fxsmc target compare"})
                continue
            rows.append(timed(label, engine, values, dict(order=order, ssp=str(path)),
                              repeat, log))
    if any(r["engine"].startswith("ecos ") and "us_per_step" in r for r in rows):
        rows.append(_ecos_own_loop(system, values, path, repeat, log))
    if _c_host_runs(system):
        rows += _c_host_rows_if_compiler(path, repeat, log)
    by = {r["engine"]: r["us_per_step"] for r in rows if "us_per_step" in r}
    return {"scenario": f"{system.spec.name} ({path}), set {set_name or system.spec.default_set}",
            "targets": targets(by, SSP_TARGETS),
            "steps": steps(values), "repeat": repeat,
            "machine": f"{platform.machine()}, {platform.python_implementation()} "
                       f"{platform.python_version()}", "results": rows,
            "over_cmaster": _over(rows, "cmaster gauss-seidel")}


def _ecos_own_loop(system, values, path, repeat, log):
    """The row of Ecos's own stepping loop (fxsmc.engines.ecos.stepping_seconds): what the
    C master is measured against, Ecos with no master of ours reading its values."""
    from fxsmc.engines import ecos
    from fxsmc.engines.engine import Request
    n = steps(values)
    times = [ecos.stepping_seconds(values, system, Request(ssp=str(path)))
             for _ in range(max(1, repeat))]
    log(f"bench: {ECOS_OWN_LOOP}: {1e6 * statistics.median(times) / n:.3f} µs/step")
    return {"engine": ECOS_OWN_LOOP, "us_per_step": 1e6 * statistics.median(times) / n,
            "us_per_step_min": 1e6 * min(times) / n, "runs": len(times)}


def _c_host_runs(system):
    """Whether the C host (fmu_src/host/host.c) runs this SSP's loop: its components are
    the single-link loop's three models (the host's own loop of their native FMUs, at their
    start values: example1-case1's), and the SSP carries those FMUs."""
    from fxsmc.fmi import ssp
    from fxsmc.models import CONTROLLER, MANIPULATOR, REFERENCE
    ours = (CONTROLLER, MANIPULATOR, REFERENCE)
    resources = ssp.folder_of(system.source) / "resources"
    return sorted(m.name for m in system.spec.components.values()) == \
        sorted(m.name for m in ours) and \
        all((resources / m.fmu_file("native")).is_file() for m in ours)


def _over(rows, label):
    """{row: its µs/step over row `label`'s} (None without that row)."""
    by = {r["engine"]: r["us_per_step"] for r in rows if "us_per_step" in r}
    if label not in by:
        return None
    return {k: v / by[label] for k, v in by.items()}


def ssp_table(result):
    over = result.get("over_cmaster") or {}
    head = _head(result, 50)
    if over:
        head[-1] += f" {'x cmaster':>10s}"
    return "\n".join(head + [line + (f" {over[r['engine']]:10.2f}" if r["engine"] in over
                                     else "")
                             for line, r in zip(_rows(result, 50), result["results"])]
                     + _target_lines(result))


def _head(result, width):
    return [f"{result['scenario']}, {result['steps']} steps, median of {result['repeat']} "
            f"runs ({result['machine']})", f"{'engine':{width}s} {'µs/step':>10s} {'min':>10s}"]


def _rows(result, width):
    return [f"{r['engine']:{width}s} " + (f"skipped: {r['skipped']}" if "skipped" in r else
                                          f"{r['us_per_step']:10.3f} "
                                          f"{r['us_per_step_min']:10.3f}")
            for r in result["results"]]


def _target_lines(result):
    lines = []
    for t in result.get("targets", ()):
        if t["ratio"] is None:
            lines.append(f"{t['name']}: not measured ({t['why']}; target {t['target']})")
        else:
            verdict = "met" if t["met"] else "MISSED"
            lines.append(f"{t['name']}: {t['ratio']:.3f}x (target {t['target']}x: {verdict})")
    return lines


def table(result):
    lines = _head(result, 66) + _rows(result, 66) + _target_lines(result)
    if result["over_c_host_loop"]:
        lines.append("all native, against the C host's loop of the same three FMUs: " + ", ".join(
            f"{e} {x:.3g}x" for e, x in result["over_c_host_loop"].items())
            + " its time per step")
    return "\n".join(lines)


# A tune's evaluations on the C master against the same tune on fmpy (bench --tune).
TUNE_TARGET = ("a tune on fmpy over the same tune on the C master", ">=", 20.0)
TUNE_ENGINES = ("cmaster", "fmpy")


def tune_times(path, set_name=None, budget=200, log=print):
    """The seconds of one tune's search (fxsmc.campaigns.tune.search: `budget` evaluations
    of the SSP's loop in its law's default box, seed 0) on the C master and on fmpy, each
    where `fxsmc tune` runs it (the C master's batch processes in this process; fmpy on a
    LocalCluster of a worker per core, its start counted), and whether the two made the same
    evaluations (runs.csv row for row). cma is imported first: its import (0.4-0.8 s, with
    matplotlib) is the same on both and no evaluation."""
    from fxsmc import extras
    from fxsmc.campaigns import tune
    from fxsmc.fmi import ssp
    system = ssp.load(path)
    scenario, base = tune.ssp_scenario(system, set_name)
    for engine in TUNE_ENGINES:
        engines.get(engine).check_fmus(system)
    extras.require("cma", "bench --tune")
    seconds, rows = {}, {}
    with tempfile.TemporaryDirectory(prefix="fxsmc-bench-tune-") as tmp:
        for engine in TUNE_ENGINES:
            problem = tune.make_problem(scenario, budget=budget, base=base)
            t0 = time.perf_counter()
            rows[engine] = tune.search(problem, os.path.join(tmp, engine), engine, str(path),
                                       label=f"bench tune {engine}")
            seconds[engine] = time.perf_counter() - t0
            log(f"bench tune: {engine}: {budget} evaluations in {seconds[engine]:.2f} s")
    name, op, target = TUNE_TARGET
    ratio = seconds["fmpy"] / seconds["cmaster"]
    return {"scenario": f"{system.spec.name} ({path}), set "
                        f"{set_name or system.spec.default_set}", "budget": budget,
            "seconds": seconds, "same_evaluations": rows["cmaster"] == rows["fmpy"],
            "machine": f"{platform.machine()}, {platform.python_implementation()} "
                       f"{platform.python_version()}",
            "targets": [{"name": name, "ratio": ratio, "target": f"{op} {target:g}",
                         "met": ratio >= target}]}


def tune_table(result):
    lines = [f"tune of {result['budget']} evaluations: {result['scenario']} "
             f"({result['machine']})"]
    lines += [f"{e:10s} {s:8.2f} s" for e, s in result["seconds"].items()]
    lines.append("the same evaluations on both (runs.csv): "
                 + ("yes" if result["same_evaluations"] else "NO"))
    return "\n".join(lines + _target_lines(result))
