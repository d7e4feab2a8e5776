"""Campaigns: many closed-loop runs over varied parameters, on Dask or, where the engine
keeps each run's faults in that run by itself (the C master, the native engine), in the
command's own process (Runner).

A campaign is a scenario, a list of `--vary NAME=SPEC` and fixed `--set` values. Grid specs
(lists, lin/log ranges) multiply; distribution specs draw `samples` joint Monte Carlo
samples (seeded) for every grid point. Each run is one row of DIR/runs.csv, written as its
result arrives, so an interrupted campaign resumes where it stopped. A run that diverges,
raises or returns an FMI error is a `failed` row with its reason; it never stops the rest.

SPEC forms:
    1,2,5 | proposed,li          a list (text values for text parameters)
    lin:A:B:N                    N values evenly spaced from A to B
    log:A:B:N                    N values evenly spaced in log10 from A to B (A, B > 0)
    ...:pm                       lin/log: each value and its negative (± pairs)
    normal:MU:SD | uniform:A:B   a distribution (Monte Carlo)

A campaign on an SSP's system other than the single-link loop (the two-link arm, a user's
own loop: `fxsmc sweep --ssp PATH`) has the scenario "<system>:<set>" (the system's `ident`,
fxsmc.fmi.systems: its name, or the path of the SSP it was read from), qualified names
(`arm.m2`), names joined by "+" that take the same value (`arm.q1_0+arm.q2_0`), and one
set of metric columns per FixedTimeSMC instance plus their totals (fxsmc.campaigns.instances).
"""
import contextlib
import csv
import hashlib
import itertools
import json
import math
import os
import random
import sys
import time
from dataclasses import dataclass

from fxsmc import engines, extras, parameters, scenarios
from fxsmc.campaigns import instances
from fxsmc.fmi import systems
from fxsmc.results import metrics

METRIC_COLUMNS = ["IAE", "ISE", "peak_u", "u_total_variation", "d_error_rms"] + [
    f"settling_{b:g}" for b in metrics.BANDS] + ["reach_time_S"]


class SpecError(ValueError):
    """A SPEC or NAME that cannot be used."""


@dataclass(frozen=True)
class Vary:
    name: str
    values: tuple = ()              # grid values
    dist: tuple = ()                # ("normal", mu, sd) or ("uniform", a, b)

    def draw(self, rng):
        kind, a, b = self.dist
        return rng.gauss(a, b) if kind == "normal" else rng.uniform(a, b)


def _floats(parts, spec):
    try:
        return [float(p) for p in parts]
    except ValueError:
        raise SpecError(f"{spec!r}: not a number in it") from None


def parse_vary(text, system=None):
    """NAME=SPEC -> Vary; SpecError with a one-line reason. `system`: the record whose rows
    the names are (fxsmc.fmi.systems; None: the table's)."""
    name, eq, spec = text.partition("=")
    name, spec = name.strip(), spec.strip()
    if not eq or not spec:
        raise SpecError(f"--vary {text!r}: expected NAME=SPEC")
    try:          # "a+b": both names take each value; "component.name": that component's
        rows = [system.row_for(n) if system is not None and system.per_component
                else parameters.lookup(n.rpartition(".")[2]) for n in name.split("+")]
    except parameters.ParameterError as exc:
        raise SpecError(str(exc)) from None
    row = rows[0]
    if len({(r.kind, r.range, r.choices) for r in rows}) > 1:
        raise SpecError(f"--vary {name}: the names joined by '+' take different values")
    head, _, rest = spec.partition(":")
    if head in ("lin", "log"):
        parts = rest.split(":")
        pm = parts[-1] == "pm"
        if pm:
            parts = parts[:-1]
        if len(parts) != 3:
            raise SpecError(f"{name}={spec}: expected {head}:A:B:N[:pm]")
        a, b, n = _floats(parts, spec)
        if not (n >= 1 and n == int(n)):
            raise SpecError(f"{name}={spec}: N must be a whole number >= 1")
        n = int(n)
        if head == "log":
            if not (a > 0 and b > 0):
                raise SpecError(f"{name}={spec}: log needs A, B > 0")
            a, b = math.log10(a), math.log10(b)
        grid = [a + (b - a) * i / (n - 1) if n > 1 else a for i in range(n)]
        if head == "log":
            grid = [10.0 ** x for x in grid]
        if pm:
            grid = [s * x for x in grid for s in (1.0, -1.0)]
        values = grid
    elif head in ("normal", "uniform"):
        parts = rest.split(":")
        if len(parts) != 2:
            raise SpecError(f"{name}={spec}: expected {head}:A:B")
        a, b = _floats(parts, spec)
        if head == "normal" and not b >= 0:
            raise SpecError(f"{name}={spec}: the standard deviation must be >= 0")
        if head == "uniform" and not a <= b:
            raise SpecError(f"{name}={spec}: uniform needs A <= B")
        if row.kind != "real":
            raise SpecError(f"{name}={spec}: a distribution needs a real parameter")
        return Vary(name, dist=(head, a, b))
    else:
        values = [v.strip() for v in spec.split(",")]
    try:
        checked = tuple(row.parse(str(v)) for v in values)
    except parameters.ParameterError as exc:
        raise SpecError(f"--vary {name}: {exc}") from None
    return Vary(name, values=checked)


def iter_runs(varies, samples=1, seed=0):
    """The campaign's runs, in a fixed order, one {name: value} at a time."""
    grid = [v for v in varies if v.values]
    dists = [v for v in varies if v.dist]
    rng = random.Random(seed)
    for combo in itertools.product(*[v.values for v in grid]) if grid else [()]:
        point = dict(zip([v.name for v in grid], combo))
        for _ in range(samples if dists else 1):
            row = dict(point)
            row.update({v.name: v.draw(rng) for v in dists})
            yield row


def runs(varies, samples=1, seed=0):
    """The campaign's runs, in a fixed order: [{name: value}]."""
    return list(iter_runs(varies, samples, seed))


def count_runs(varies, samples=1):
    """len(runs(varies, samples)), without making them."""
    return math.prod(len(v.values) for v in varies if v.values) * (
        samples if any(v.dist for v in varies) else 1)


def run_key(index, varied):
    """A run's identity in runs.csv: its index and a hash of its values."""
    text = json.dumps(varied, sort_keys=True, default=str)
    return f"{index}-{hashlib.sha1(text.encode()).hexdigest()[:10]}"


def system_of(scenario):
    """(system record, set) of a campaign's scenario "<system>:<set>", or None for a
    scenario of the single-link loop."""
    name, sep, set_name = scenario.rpartition(":")
    if not sep:
        return None
    try:
        return systems.of_values({"system": name}), set_name
    except Exception as exc:            # not one of ours, and no SSP there
        raise SpecError(f"unknown system {name!r} (one of: {', '.join(systems.BY_NAME)}, "
                        f"or the path of an SSP): {exc}") from None


def scenario_values(scenario, changes):
    """The resolved values of a campaign's scenario with `changes` ("a+b" keys set both)."""
    changes = {n: v for key, v in changes.items() for n in key.split("+")}
    system = system_of(scenario)
    if system is None:
        return scenarios.values(scenario, **changes)
    spec, set_name = system
    return spec.values(set_name, **changes)


def metric_columns(scenario):
    """The metric columns of a campaign's runs.csv: one set per FixedTimeSMC instance (and
    their totals) in a system other than the single-link loop."""
    system = system_of(scenario)
    return METRIC_COLUMNS if system is None else instances.metric_columns(system[0])


def run_one(scenario, fixed, varied, engine="inprocess", ssp=None, library=None):
    """One closed loop; a row of metrics with status ok, or status failed and the reason.
    Module level, so that Dask workers can import and call it. ssp: the FMU engines' SSP;
    library: the native engine's library (both built by the campaign before it starts)."""
    try:
        values = _run_values(scenario, fixed, varied)
        record, trace, m = engines.get(engine), None, None
        if record.metrics:      # computed where the run is (in C): no trace here
            m = record.run_metrics(values, ssp=ssp, library=library)
        if m is None:           # not an engine that computes them, or not here
            trace = engines.run(values, engine, ssp=ssp, library=library)   # its order
        return _metric_row(scenario, values, trace, m)
    except Exception as exc:                     # a run's failure is data, not a crash
        return _failed_row(scenario, exc)


def _run_values(scenario, fixed, varied):
    values = scenario_values(scenario, dict(fixed, **varied))
    systems.of_values(values).check(values)
    return values


def _metric_row(scenario, values, trace, m=None):
    """The ok row of a run: from its metrics `m` (an engine's) or its trace."""
    system = system_of(scenario)
    if system is not None:
        return dict(instances.metric_row(trace, values, system[0], m), status="ok", error="")
    m = m or metrics.compute(trace, values["sigma"])
    row = {k: m[k] for k in ("IAE", "ISE", "peak_u", "u_total_variation", "reach_time_S")}
    row.update({f"settling_{b}": m["settling_time"][b] for b in m["settling_time"]})
    row["d_error_rms"] = m["d_error_rms"] if "d_error_rms" in m else \
        metrics.d_error_rms(trace, values["m"])
    if not all(math.isfinite(row[k]) for k in ("IAE", "ISE", "peak_u")):
        raise ArithmeticError("a metric is not finite")
    return dict(row, status="ok", error="")


def _failed_row(scenario, exc):
    reason = f"{type(exc).__name__}: {exc}".replace("\n", " ")
    return dict({k: "" for k in metric_columns(scenario)}, status="failed", error=reason[:300])


class Table:
    """DIR/runs.csv, appended row by row; knows which runs were done before: `done`, the
    keys of the rows in the file when resumed (with rows=True, each key's row as read
    back; else None). The rows it adds are written, not kept: a campaign of 10^5 runs
    does not hold them."""

    def __init__(self, path, varied_names, resume, metric_columns=METRIC_COLUMNS,
                 rows=False):
        self.path = path
        self.columns = ["run"] + list(varied_names) + metric_columns + ["status", "error"]
        self.done = {}
        if resume and os.path.exists(path):
            with open(path, newline="") as fh:
                reader = csv.DictReader(fh)
                if reader.fieldnames != self.columns:
                    raise SpecError(f"{path}: its columns are not this campaign's; "
                                    "use another --out or drop --resume")
                self.done = {r["run"]: r if rows else None for r in reader}
        elif os.path.exists(path):
            os.remove(path)
        new = not os.path.exists(path)
        self.fh = open(path, "a", newline="")
        self.writer = csv.DictWriter(self.fh, fieldnames=self.columns)
        if new:
            self.writer.writeheader()
            self.fh.flush()

    def add(self, key, varied, result):
        """Write a run's row; returns it."""
        row = dict(varied, run=key, **result)
        self.writer.writerow({c: _cell(row.get(c, "")) for c in self.columns})
        self.fh.flush()
        return row

    def close(self):
        self.fh.close()


def _cell(x):
    if x is None:
        return ""
    return repr(x) if isinstance(x, float) else x


class Progress:
    """A one-line progress bar on stderr (a terminal) or a line every 10 % (a log)."""

    def __init__(self, total, label="sweep"):
        self.total, self.label, self.count, self.failed = total, label, 0, 0
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.shown = -1

    def update(self, failed=False):
        self.count += 1
        self.failed += failed
        frac = self.count / max(1, self.total)
        if self.tty:
            bar = "#" * int(30 * frac)
            print(f"\r{self.label} [{bar:30s}] {self.count}/{self.total} "
                  f"({self.failed} failed) {time.perf_counter() - self.t0:.0f} s", end="",
                  file=sys.stderr, flush=True)
            if self.count == self.total:
                print(file=sys.stderr)
        elif int(10 * frac) > self.shown:
            self.shown = int(10 * frac)
            print(f"{self.label}: {self.count}/{self.total} runs ({self.failed} failed), "
                  f"{time.perf_counter() - self.t0:.0f} s", file=sys.stderr, flush=True)


def default_engine():
    """The engine campaigns use when none is named (fxsmc.engines.default_campaign_engine)."""
    return engines.default_campaign_engine()


def batch_size(engine, n_runs, n_workers):
    """Runs per task: up to the engine's batch (its record: a task costs the scheduler and
    the worker a few ms), but small enough that every worker gets about four tasks (so that
    the last tasks do not leave workers idle)."""
    return max(1, min(engines.get(engine).batch, math.ceil(n_runs / (4 * max(1, n_workers)))))


def run_batch(scenario, fixed, batch, engine="inprocess", ssp=None, library=None,
              limit=None, processes=1):
    """run_one for each (key, varied) of a batch, in one Dask task: [(key, varied, row)].
    An engine whose record computes metrics (the C master) runs the batch in one call
    (Engine.run_metrics_batch), each fault in its run: a run that crashes its process or
    outlives `limit` s (None: the engine's own limit) is one failed row naming the fault;
    `processes`: the runs it may run at once (the C master's child processes)."""
    record = engines.get(engine)
    if not record.metrics:
        return [(k, r, run_one(scenario, fixed, r, engine, ssp, library)) for k, r in batch]
    rows, todo = {}, []
    for k, r in batch:
        try:
            todo.append((k, _run_values(scenario, fixed, r)))
        except Exception as exc:
            rows[k] = _failed_row(scenario, exc)
    try:
        results = record.run_metrics_batch([v for _, v in todo], limit=limit,
                                           processes=processes, ssp=ssp,
                                           library=library) if todo else []
    except Exception as exc:                     # the batch could not start: every run
        results = [exc] * len(todo)
    for (k, values), m in zip(todo, results):
        try:
            if isinstance(m, Exception):
                raise m
            trace = None if m is not None else \
                engines.run(values, engine, ssp=ssp, library=library)   # not computed there
            rows[k] = _metric_row(scenario, values, trace, m)
        except Exception as exc:
            rows[k] = _failed_row(scenario, exc)
    return [(k, r, rows[k]) for k, r in batch]


def execute(out, scenario, varies, fixed=None, samples=1, seed=0, engine=None,
            scheduler=None, workers=None, resume=False, label="sweep", log=None, plan=None,
            ssp=None):
    """Run a campaign (Runner: in this process, or on Dask: a LocalCluster, or
    `scheduler`); returns the rows of runs.csv (a RunsFile). Runs already in runs.csv are
    skipped with resume=True. engine None: the default_engine(). `plan`: the runs
    ([{name: value}]) when they are not the product of `varies` (e.g. paired values).
    `ssp`: the FMU engines' SSP (default: the packaged ClosedLoop.ssp). Runs go in batches
    (batch_size); each row is still written as its batch arrives, and a failed run is
    still its own failed row."""
    engine = engine or default_engine()
    check_engine(engine)
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    fixed = dict(fixed or {})
    os.makedirs(out, exist_ok=True)
    if plan is None:            # made as the runs go: a sweep of 10^5 runs holds a few
        n_plan, plan = count_runs(varies, samples), iter_runs(varies, samples, seed)
        names = list(dict.fromkeys(v.name for v in varies))
    else:
        n_plan, names = len(plan), list(dict.fromkeys(k for r in plan for k in r))
    table = Table(os.path.join(out, "runs.csv"), names, resume, metric_columns(scenario))
    todo = ((k, r) for k, r in ((run_key(i, r), r) for i, r in enumerate(plan))
            if k not in table.done)
    n_todo = max(0, n_plan - len(table.done))
    resources = prepare(engine, log) if ssp is None else (str(ssp), library_of(engine, log))
    progress = Progress(n_todo, f"{label} ({engine} engine)")
    try:
        with Runner(engine, resources, scheduler, workers, label, log) as runner:
            for k, r, result in runner.evaluate(scenario, fixed, todo, total=n_todo):
                table.add(k, r, result)
                progress.update(result["status"] != "ok")
    finally:
        table.close()
    return RunsFile(table.path)


class RunsFile:
    """The rows of a campaign's runs.csv (dicts of text), read from the file each time
    they are iterated: a summary goes over them without the campaign holding them all."""

    def __init__(self, path):
        self.path = path
        with open(path, newline="") as fh:
            self._len = max(0, sum(1 for _ in csv.reader(fh)) - 1)

    def __len__(self):
        return self._len

    def __iter__(self):
        with open(self.path, newline="") as fh:
            yield from csv.DictReader(fh)


def check_engine(engine):
    """SpecError unless `engine` is one campaigns may use (its record says)."""
    try:
        engines.get(engine).check_campaign()
    except engines.EngineError as exc:
        raise SpecError(str(exc)) from None


def prepare(engine, log=None):
    """What the workers of `engine` need, built once before they start: (ssp, library), the
    FMU engines' SSP or the native engine's library (None where not needed)."""
    built = engines.get(engine).prepare(log)
    return built.get("ssp"), built.get("library")


def library_of(engine, log=None):
    """The built library the workers of `engine` load on a campaign of a given SSP (the C
    master's), or None."""
    record = engines.get(engine)
    return record.prepare_library(log).get("library") if record.prepare_library else None


def evaluate(client, scenario, fixed, todo, engine, resources, label="runs", log=None,
             total=None):
    """Run todo = [(key, varied)] (or an iterator of `total` of them) on the Dask client in
    batches (batch_size); yields (key, varied, row) as the batches complete. A few batches
    per worker are in flight at a time, each released once its rows are out: the client and
    the scheduler hold a few batches, not the campaign. resources: prepare(engine)."""
    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    total = len(todo) if total is None else total
    n_workers = sum(client.nthreads().values()) or 1
    size = batch_size(engine, total, n_workers)
    log(f"{label}: {total} runs on the {engine} engine, {n_workers} worker(s), "
        f"{size} run(s) per task")
    batches = _chunks(todo, size)

    def submit(b):
        return client.submit(run_batch, scenario, fixed, b, engine, *resources,
                             key=f"{label}-{b[0][0]}-{len(b)}", pure=False, retries=2)
    running = _distributed().as_completed(
        [submit(b) for b in itertools.islice(batches, IN_FLIGHT * n_workers)])
    for fut in running:
        rows = fut.result()
        fut.release()
        for b in itertools.islice(batches, 1):
            running.add(submit(b))
        yield from rows


IN_FLIGHT = 4           # batches per worker submitted ahead


def _chunks(items, size):
    """Lists of `size` items (the last shorter) of an iterable, one at a time."""
    items = iter(items)
    while True:
        chunk = list(itertools.islice(items, size))
        if not chunk:
            return
        yield chunk


# A campaign whose engine keeps each run's faults in that run by itself (Engine.isolates)
# starts in its own process. One whose batches also use every core (Engine.parallel: the C
# master's child processes) stays there: a LocalCluster would run the same runs on the same
# cores after its start. One that runs on one core here (the native engine) goes to Dask
# for the rest once the time the other cores would save passes the cluster's start.
CLUSTER_START = 3.0     # s: a LocalCluster of 2 workers starting on 2 cores (measured)
FIRST_BATCH = 8         # runs of each of the first two batches here (the second timed)


class Runner:
    """Where a campaign's runs go: its own process while its engine isolates them and Dask
    would not finish sooner (CLUSTER_START), else Dask (a LocalCluster of `workers`, or
    `scheduler`; either given: Dask from the start); once on Dask, it stays there. A
    context manager; `evaluate` as the module's evaluate, with `later`: the runs still to
    come after these (a tune's next generations), counted in the decision."""

    def __init__(self, engine, resources, scheduler=None, workers=None, label="runs",
                 log=None):
        self.engine, self.resources, self.label = engine, resources, label
        self.scheduler, self.workers = scheduler, workers
        self.log = log or (lambda s: print(s, file=sys.stderr, flush=True))
        record = engines.get(engine)
        self.local = scheduler is None and workers is None and record.isolates
        self.cores = os.cpu_count() or 1        # a LocalCluster's workers by default
        self.processes = self.cores if record.parallel else 1
        self.seconds_per_run = None         # measured here, on self.processes cores
        self.warm = False
        self.client = None
        self._stack = None

    def __enter__(self):
        self._stack = contextlib.ExitStack()
        return self

    def __exit__(self, *exc):
        self._stack.close()

    def evaluate(self, scenario, fixed, todo, later=0, total=None):
        """(key, varied, row) of each run of todo = [(key, varied)] (or an iterator of
        `total` of them), as they complete."""
        left = len(todo) if total is None else total
        todo = iter(todo)
        while self.local and left:
            cost = self.seconds_per_run         # None until a batch ran after the first
            saved = 0.0 if cost is None else \
                cost * (left + later) * (1.0 - self.processes / self.cores)
            if saved > CLUSTER_START:
                self.local = False
                self.log(f"{self.label}: {left + later} runs of {1e3 * cost:.1f} ms here: on "
                         f"Dask ({self.cores} workers) for the rest")
                break
            size = FIRST_BATCH if cost is None else engines.get(self.engine).batch
            batch = list(itertools.islice(todo, size))
            if not batch:
                return
            t0 = time.perf_counter()
            rows = run_batch(scenario, fixed, batch, self.engine, *self.resources,
                             processes=self.processes)
            if self.warm:       # the first batch loads the FMUs: not timed
                self.seconds_per_run = (time.perf_counter() - t0) / len(batch)
            self.warm = True
            left -= len(batch)
            yield from rows
        if left:
            if self.client is None:
                self.client = self._stack.enter_context(_client(self.scheduler,
                                                                self.workers))
            yield from evaluate(self.client, scenario, fixed, todo, self.engine,
                                self.resources, self.label, self.log, total=left)


def _distributed():
    """Dask's distributed (the 'campaigns' extra), imported when a campaign starts."""
    return extras.require("distributed", "a Dask campaign")


# The dashboard on a free port: `None` still means the default 8787, which a second cluster
# (another campaign, a user's own) finds taken and warns about.
DASHBOARD = ":0"


class _client:
    """A Dask client on an existing scheduler, or on a LocalCluster of one worker process
    per core (one thread each: a run is pure Python and holds the GIL)."""

    def __init__(self, scheduler, workers):
        self.scheduler, self.workers = scheduler, workers

    def __enter__(self):
        distributed = _distributed()
        if self.scheduler:
            self.cluster = None
            self.client = distributed.Client(self.scheduler)
        else:
            n = self.workers or os.cpu_count() or 1
            self.cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1,
                                                    processes=True, dashboard_address=DASHBOARD,
                                                    silence_logs=40)
            self.client = distributed.Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _ok(rows, engine):
    """A benchmark counts runs that ran: RuntimeError naming the first that failed."""
    bad = next((r for r in rows if r["status"] != "ok"), None)
    if bad is not None:
        raise RuntimeError(f"bench campaign: a run on the {engine} engine failed: "
                           f"{bad['error']}")


def scale_benchmark(n_runs=20, scenario="example1-case1", log=print, native_runs=None):
    """Runs per second: serial in one process, on a LocalCluster of 1 and of 2 workers (the
    in-process engine), the fmpy engine on 2 workers, and the engines of ~1 ms runs (native,
    cmaster) on 2 workers in batched tasks as campaigns submit them (native_runs runs,
    default 20 * n_runs), each against its compute bound (2 / its time of one run alone,
    the median of 50 in this process); cluster start-up not counted."""
    d = _distributed()
    Client, LocalCluster, wait = d.Client, d.LocalCluster, d.wait
    plan = [{"q0": -1.0 - 0.01 * i} for i in range(n_runs)]
    result = {"runs": n_runs, "scenario": scenario}
    t0 = time.perf_counter()
    for r in plan:
        run_one(scenario, {}, r, "inprocess")
    serial = time.perf_counter() - t0
    result["serial_runs_per_s"] = n_runs / serial
    log(f"bench campaign: serial {n_runs / serial:.2f} runs/s")
    native_plan = [{"q0": -1.0 - 0.01 * i} for i in range(native_runs or 20 * n_runs)]
    # the engines of ~1 ms runs (their records ask bench for many runs): batched tasks
    batched = [e for e in engines.campaign_engines() if engines.get(e).bench_runs]
    resources = {e: prepare(e, log) for e in ["fmpy", *batched]}   # each its own library
    resources["inprocess"] = (None, None)
    alone = {}
    for engine in batched:      # the compute bound: 2 workers / the time of one run alone
        _ok([run_one(scenario, {}, {"q0": -1.0}, engine, *resources[engine])], engine)
        times = []
        for r in native_plan[:50]:
            t0 = time.perf_counter()
            row = run_one(scenario, {}, r, engine, *resources[engine])
            times.append(time.perf_counter() - t0)
            _ok([row], engine)
        alone[engine] = sorted(times)[len(times) // 2]
        result[f"{engine}_compute_bound_2_workers_runs_per_s"] = 2 / alone[engine]
        log(f"bench campaign: {engine}: one run alone {1e3 * alone[engine]:.3f} ms (median), "
            f"compute bound on 2 workers {2 / alone[engine]:.0f} runs/s")
    for workers, engine, runs_ in ((1, "inprocess", plan), (2, "inprocess", plan),
                                   (2, "fmpy", plan),
                                   *((2, e, native_plan) for e in batched)):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=DASHBOARD, silence_logs=40) as cluster, \
                Client(cluster) as client:
            # warm-up: import fxsmc (and unpack the FMUs, load the library) on every worker
            res = resources[engine]
            wait([client.submit(run_one, scenario, {"stop": 0.01}, {"q0": float(i)}, engine,
                                *res, pure=False) for i in range(2 * workers)])
            client.run(run_one, scenario, {"stop": 0.01}, {"q0": -1.0}, engine, *res)
            size = batch_size(engine, len(runs_), workers)
            batches = [[(str(i), r) for i, r in enumerate(runs_[j:j + size], j)]
                       for j in range(0, len(runs_), size)]
            t0 = time.perf_counter()
            futures = [client.submit(run_batch, scenario, {}, b, engine, *res, pure=False)
                       for b in batches]
            wait(futures)
            dt = time.perf_counter() - t0
            _ok([row for f in futures for _, _, row in f.result()], engine)
        key = f"{engine}_{workers}_workers_runs_per_s"
        result[key] = len(runs_) / dt
        log(f"bench campaign: {engine}, {workers} worker(s), {size} run(s) per task: "
            f"{len(runs_) / dt:.2f} runs/s")
        if engine in alone and workers == 2:
            result[f"{engine}_of_compute_bound"] = len(runs_) / dt * alone[engine] / 2
            log(f"bench campaign: {engine}: {100 * result[f'{engine}_of_compute_bound']:.0f} % "
                "of the compute bound")
    for engine in (e for e in batched if engines.get(e).parallel):
        # as a campaign runs it with no --workers: in this process, a child per core
        with Runner(engine, resources[engine], label="bench", log=lambda s: None) as runner:
            todo = [(str(i), r) for i, r in enumerate(native_plan)]
            _ok([row for _, _, row in runner.evaluate(scenario, {}, todo[:2 * FIRST_BATCH])],
                engine)                         # warm: the FMUs loaded, its cost measured
            t0 = time.perf_counter()
            rows = [row for _, _, row in runner.evaluate(scenario, {}, todo)]
            dt = time.perf_counter() - t0
        _ok(rows, engine)
        key, share = f"{engine}_own_process_runs_per_s", f"{engine}_own_process_of_compute_bound"
        result[key] = len(todo) / dt
        result[share] = result[key] * alone[engine] / runner.processes   # its cores' bound
        log(f"bench campaign: {engine} in the campaign's own process, {runner.processes} "
            f"children: {result[key]:.2f} runs/s, {100 * result[share]:.0f} % of the compute "
            "bound")
    one, two = result["inprocess_1_workers_runs_per_s"], result["inprocess_2_workers_runs_per_s"]
    result["scaling_2_over_1"] = two / one
    # what Dask adds to each run, against the same run in one plain process
    result["dask_overhead_per_run_fraction"] = (1.0 / one - serial / n_runs) / (serial / n_runs)
    result["native_over_inprocess_2_workers"] = result["native_2_workers_runs_per_s"] / two
    log(f"bench campaign: native batched / inprocess on 2 workers: "
        f"{result['native_over_inprocess_2_workers']:.1f}x (target >= 25x)")
    return result
