"""`fxsmc tune`: gains for the user's own loop and actuator, by CMA-ES on Dask.

The search runs over ranges LO:HI of the law's (and optionally the observer's) gains in log
space, scaled to [0, 1] per gain. Why CMA-ES (the `cma` package): it is an ask/tell
optimizer, so each generation is one batch of closed loops evaluated in parallel on Dask;
with a seed its asks depend only on the values told before, so a run is reproducible and a
killed run resumes by re-telling the rows of runs.csv in order (nothing is lost or repeated);
it is the usual choice for 5-10 continuous dimensions and a few hundred evaluations, and it
is rank based, so constraints can rank every infeasible point below every feasible one.

Constraints (peak |u| <= U, TV(u) <= X, Theorem 3.6's conditions) give the fitness
    objective                       feasible
    INFEASIBLE * (1 + violation)     violation = sum of log(value / limit) over broken limits
    FAILED                           the run diverged or failed
With --guaranteed a setting whose theorem conditions fail is not simulated: it is a row with
status `rejected`, ranked by how far its conditions are from holding (they are known from the
gains alone, fxsmc.paper.bounds).

Each evaluation is a row of DIR/runs.csv (fxsmc.campaigns.campaign's rows; the run key is the
evaluation's index and a hash of its values); DIR/tune.json holds the problem, so that
--resume refuses another problem's rows.
"""
import csv
import json
import math
import os
from dataclasses import asdict, dataclass, field

from fxsmc import engines, extras, parameters
from fxsmc.campaigns import campaign
from fxsmc.paper import bounds
from fxsmc.results import metrics

# The search when no --vary is given: the running law's box of its registry entry
# (fxsmc.parameters.LAWS, Law.ranges); DEFAULT_RANGES is the proposed law's (3.24)/(3.25).
def _law_box(law):
    """A law's own box, or (a variant that shares its gains: proposed-as-printed,
    proposed-discontinuous) the box of the first law with all its gains, on its gains."""
    if law.ranges:
        return {n: (lo, hi) for n, lo, hi in law.ranges}
    for other in parameters.LAWS:
        box = {n: (lo, hi) for n, lo, hi in other.ranges}
        if box and set(law.gains) <= set(box):
            return {n: box[n] for n in box if n in law.gains}
    return {}


LAW_RANGES = {law.name: _law_box(law) for law in parameters.LAWS}
DEFAULT_RANGES = LAW_RANGES[parameters.LAWS[0].name]
# objective name -> runs.csv column
OBJECTIVES = {"IAE": "IAE", "ISE": "ISE", "TV": "u_total_variation", "peak_u": "peak_u"}
INFEASIBLE = 1e12          # above any objective value a run can have
FAILED = 1e15              # a run that diverged or failed ranks last
SIGMA0 = 0.25              # CMA-ES initial step, in the [0, 1] scaled coordinates


class TuneError(ValueError):
    """A problem that cannot be tuned (one line for the CLI, exit 2)."""


@dataclass
class Problem:
    scenario: str
    ranges: dict                            # name -> (lo, hi), searched in log space
    objective: str = "IAE"
    max_peak_u: float = None
    max_tv: float = None
    guaranteed: bool = False
    budget: int = 100
    seed: int = 0
    fixed: dict = field(default_factory=dict)   # values on top of the scenario (SSV, --set);
                                                # the searched ones are the start point

    def values(self, varied):
        return campaign.scenario_values(self.scenario, dict(self.fixed, **varied))

    @property
    def system(self):
        """The record of the system tuned (None: the single-link loop's scenario)."""
        found = campaign.system_of(self.scenario)
        return found and found[0]

    def start(self):
        """The scaled start point: the scenario's own gains (clipped into the box); a plain
        name in a system of several controllers starts from its first instance's value."""
        base = self.values({})
        return [min(0.95, max(0.05, _scale(_value(base, n), *self.ranges[n])))
                for n in self.ranges]


    def point(self, x):
        """{name: value} of a scaled point x in [0, 1]^n."""
        return {n: _unscale(xi, *self.ranges[n]) for n, xi in zip(self.ranges, x)}


def _value(values, name):
    """The value of `name` in resolved values: its own, or its first component's."""
    if name in values:
        return values[name]
    return next(v for k, v in values.items() if k.rpartition(".")[2] == name)


def _scale(v, lo, hi):
    return (math.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))


def _unscale(x, lo, hi):
    # clipped: CMA-ES's bound handling may hand back a point a rounding error outside
    return math.exp(math.log(lo) + min(1.0, max(0.0, float(x))) * (math.log(hi) - math.log(lo)))


def tunable(name, system=None):
    """The parameter row of a value that can be searched in log space (a real > 0: a gain
    of the law or the observer, or in an SSP's system any such parameter of any
    component), or TuneError."""
    try:
        row = system.row_for(name) if system is not None else parameters.lookup(name)
    except parameters.ParameterError as exc:
        raise TuneError(str(exc)) from None
    ours = row.component in ("controller", "observer") or system is not None
    if not ours or row.kind != "real" or row.range.low != 0.0 or row.name == "u_max":
        raise TuneError(f"--vary {name}: not a gain of the law or the observer that can be "
                        "searched in log space (a real > 0)" if system is None else
                        f"--vary {name}: not a real parameter > 0 (searched in log space)")
    return row


def parse_range(text, system=None):
    """NAME=LO:HI -> (name, (lo, hi)); TuneError with a one-line reason."""
    name, eq, spec = text.partition("=")
    name = name.strip()
    lo_hi = spec.split(":")
    if not eq or len(lo_hi) != 2:
        raise TuneError(f"--vary {text!r}: expected NAME=LO:HI")
    row = tunable(name, system)
    try:
        lo, hi = (float(p) for p in lo_hi)
    except ValueError:
        raise TuneError(f"--vary {text!r}: LO and HI must be numbers") from None
    if not lo < hi:
        raise TuneError(f"--vary {text!r}: empty range (needs LO < HI)")
    for x in (lo, hi):
        try:
            row.check(x)
        except parameters.ParameterError as exc:
            raise TuneError(f"--vary {text!r}: {exc}") from None
    return name, (lo, hi)


def ssp_scenario(system, set_name=None):
    """(scenario, base) of a tune of an SSP's system (fxsmc.fmi.ssp's System) from its set
    `set_name` (None: the one its SSD binds): a system of several components (the arm, a
    user's loop) is the scenario of its set; the single-link loop's SSP gives the set's
    values, with the SSP's step and stop, as the base of the default scenario (--set goes
    on top)."""
    from fxsmc.fmi import ssp
    spec = system.spec
    if spec.per_component:
        return f"{spec.ident}:{set_name or spec.default_set}", None
    base = ssp.read_set(system, set_name)
    base.update(step=system.step, stop=system.stop)
    return ssp.DEFAULT_SET, base


def make_problem(scenario, varies=(), fixed=None, objective="IAE", max_peak_u=None,
                 max_tv=None, guaranteed=False, budget=100, seed=0, base=None, also=()):
    """A checked Problem; TuneError (or ParameterError) on bad input. fixed: the user's
    --set (a default gain set there is not searched); base: values under them (an SSV's),
    the searched gains' start among them; also: NAME=LO:HI ranges searched besides the
    box (the law's default box, or varies'), e.g. the observer's gains, checked as --vary's
    (fxsmc.campaigns.front)."""
    fixed = dict(fixed or {})
    if budget < 1:
        raise TuneError(f"--budget {budget}: must be >= 1")
    if objective not in OBJECTIVES:
        raise TuneError(f"--objective {objective}: one of {', '.join(OBJECTIVES)}")
    for opt, x in (("--max-peak-u", max_peak_u), ("--max-tv", max_tv)):
        if x is not None and not (0 < x < math.inf):
            raise TuneError(f"{opt} {x!r}: must be finite and > 0")
    system = campaign.system_of(scenario)
    system = system and system[0]
    base_values = Problem(scenario, {}, fixed=dict(base or {}, **fixed)).values({})
    controllers = system.controllers if system is not None else ("",)
    laws = sorted({_value(base_values, f"{c}.controller" if c else "controller")
                   for c in controllers})
    if varies:
        ranges = dict(parse_range(v, system) for v in varies)
        if len(ranges) < len(varies):
            raise TuneError("--vary: a name is given twice")
    else:
        boxes = [LAW_RANGES.get(law, {}) for law in laws]
        if len(laws) > 1 or not boxes[0]:
            raise TuneError(f"the loop runs {' and '.join(laws)}'s law, which has no default "
                            "search box of one law: give --vary for its gains")
        ranges = {n: r for n, r in boxes[0].items() if n not in fixed}
    if also:
        extra = dict(parse_range(v, system) for v in also)
        if len(extra) < len(also) or set(extra) & set(ranges):
            raise TuneError("--vary: a name is given twice")
        ranges = dict(ranges, **extra)
    both = sorted(set(ranges) & set(fixed))
    if both:
        raise TuneError(f"{both[0]}: both --set and --vary")
    if not ranges:
        raise TuneError("nothing to tune: every default gain is --set; give --vary")
    problem = Problem(scenario, ranges, objective, max_peak_u, max_tv, guaranteed, budget,
                      seed, dict(base or {}, **fixed))
    base = problem.values({})                    # a bad scenario or --set fails here
    if guaranteed and system is not None:
        raise TuneError(f"--guaranteed: Theorem 3.6's conditions need the disturbance's "
                        f"bound, which {system.name}'s SSP does not give (see 'fxsmc bounds "
                        "--ssp PATH --d-max D')")
    if guaranteed and not base["observer"]:
        raise TuneError("--guaranteed: Theorem 3.6 needs the observer on (observer=true)")
    return problem


# -- the fitness of a row -------------------------------------------------------------------
def guarantee(values):
    """(holds, violation): Theorem 3.6's T_max is guaranteed; sum of log(rhs/lhs) over its
    broken inequalities (0 when they hold)."""
    d_max = bounds.disturbance_bound(values)
    holds = {b.name: b for b in bounds.compute(values, d_max)}["T_max"].guaranteed
    violation = sum(math.log(rhs / lhs) + 1e-9 for _, lhs, _, rhs in
                    bounds.theorem_3_6_conditions(values, d_max) if not lhs > rhs)
    return holds, violation


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def violation(problem, row):
    """How far an ok row is outside the constraints on peak |u| and TV(u) (0: inside)."""
    v = 0.0
    for limit, col in ((problem.max_peak_u, "peak_u"), (problem.max_tv, "u_total_variation")):
        if limit is not None and _num(row[col]) > limit:
            v += math.log(_num(row[col]) / limit)
    return v


def fitness(problem, row):
    """(fitness CMA-ES is told, feasible) of a row of runs.csv: a pure function of the row."""
    if row["status"] == "rejected":
        _, v = guarantee(problem.values({n: _num(row[n]) for n in problem.ranges}))
        return INFEASIBLE * (1.0 + v), False
    if row["status"] != "ok":
        return FAILED, False
    v = violation(problem, row)
    if v > 0:
        return INFEASIBLE * (1.0 + v), False
    return _num(row[OBJECTIVES[problem.objective]]), True


# -- the search -------------------------------------------------------------------------------
def _optimizer(problem):
    cma = extras.require("cma", "the tune's CMA-ES")
    opts = {"bounds": [0.0, 1.0], "seed": problem.seed + 1, "verbose": -9,
            # run to the budget: no stop on small steps or flat fitness
            "tolx": 0, "tolfun": 0, "tolfunhist": 0, "tolflatfitness": 10 ** 9,
            "tolstagnation": 10 ** 9, "tolconditioncov": 1e16}
    # cma's seed 0 means "from the clock": seeds are shifted by one
    return cma.CMAEvolutionStrategy(problem.start(), SIGMA0, opts)


def _drop_cut_line(path):
    """A run killed while writing leaves a last row without its line end: drop it (it is
    evaluated again, as it was never recorded)."""
    if not os.path.exists(path):
        return
    with open(path, "rb") as fh:
        data = fh.read()
    if data and not data.endswith(b"\n"):
        with open(path, "wb") as fh:
            fh.write(data[:data.rfind(b"\n") + 1])


def _config(problem):
    d = asdict(problem)
    d["ranges"] = {k: list(v) for k, v in d["ranges"].items()}
    return d


def search(problem, out, engine=None, ssp=None, workers=None, scheduler=None,
           resume=False, label="tune", log=None):
    """Run the tune: returns the rows of runs.csv in evaluation order (dicts of text).
    engine None: campaign.default_engine() (native when built: the same traces as
    inprocess, bit for bit)."""
    engine = engine or campaign.default_engine()
    campaign.check_engine(engine)
    os.makedirs(out, exist_ok=True)
    cfg_path, runs_path = os.path.join(out, "tune.json"), os.path.join(out, "runs.csv")
    config = dict(_config(problem), engine=engine)
    if resume and os.path.exists(cfg_path):
        with open(cfg_path) as fh:
            old = json.load(fh)
        old_budget, new_budget = old.pop("budget", None), config.pop("budget")
        # Engines that give the same traces bit for bit (native and inprocess): a resume
        # may switch between them (e.g. once the native library is built).
        old["engine"] = engines.same_trace(old.get("engine"))
        if old != dict(config, engine=engines.same_trace(engine)):
            raise TuneError(f"{cfg_path}: another problem was tuned in {out}; use another "
                            "--out or drop --resume")
        config["budget"] = max(new_budget, old_budget or 0)
    with open(cfg_path, "w") as fh:
        json.dump(config, fh, indent=2)
        fh.write("\n")
    if resume:
        _drop_cut_line(runs_path)
    columns = campaign.metric_columns(problem.scenario)
    table = campaign.Table(runs_path, list(problem.ranges), resume, columns, rows=True)
    by_index = {int(k.split("-")[0]): k for k in table.done}
    resources = (str(ssp), campaign.library_of(engine, log)) if ssp and \
        engines.get(engine).runs_fmus \
        else campaign.prepare(engine, log)
    es = _optimizer(problem)
    progress = campaign.Progress(problem.budget - sum(i < problem.budget for i in by_index),
                                 label)
    rows = {}
    index = 0
    try:
        with campaign.Runner(engine, resources, scheduler, workers, label,
                             log or (lambda s: None)) as runner:
            while index < problem.budget:
                xs = es.ask()
                batch = [(index + j, problem.point(x)) for j, x in
                         enumerate(xs[:problem.budget - index])]
                todo = []
                for i, varied in batch:
                    key = campaign.run_key(i, varied)
                    if key in table.done:                     # resumed: re-tell it
                        rows[i] = table.done[key]
                    elif i in by_index:
                        raise TuneError(f"{runs_path}: evaluation {i} holds other values "
                                        "than this tune asks; use another --out or drop "
                                        "--resume")
                    elif problem.guaranteed and not guarantee(problem.values(varied))[0]:
                        rows[i] = _add(table, key, varied, dict(
                            {c: "" for c in columns}, status="rejected",
                            error="Theorem 3.6's conditions fail"))
                        progress.update()
                    else:
                        todo.append((i, key, varied))
                if todo:
                    index_of = {key: i for i, key, _ in todo}
                    for key, varied, result in runner.evaluate(
                            problem.scenario, problem.fixed,
                            [(key, varied) for _, key, varied in todo],
                            later=problem.budget - index - len(batch)):
                        rows[index_of[key]] = _add(table, key, varied, result)
                        progress.update(result["status"] != "ok")
                index += len(batch)
                if len(batch) == len(xs):        # a whole generation: tell it, in order
                    es.tell(xs, [fitness(problem, rows[i])[0] for i, _ in batch])
    finally:
        table.close()
    # as recorded (text), in evaluation order: a resumed run returns what a whole one does
    with open(runs_path, newline="") as fh:
        recorded = {int(r["run"].split("-")[0]): r for r in csv.DictReader(fh)}
    return [recorded[i] for i in range(problem.budget)]


def _add(table, key, varied, result):
    return table.add(key, varied, result)


def best(problem, rows):
    """(index, row) of the best feasible ok row (lowest objective, then lowest index), or
    None."""
    scored = [(fitness(problem, r)[0], i, r) for i, r in enumerate(rows)
              if fitness(problem, r)[1]]
    return min(scored, key=lambda s: s[:2])[1:] if scored else None


def best_so_far(problem, rows):
    """The best feasible objective after each evaluation (nan before the first)."""
    out, cur = [], math.nan
    for r in rows:
        f, ok = fitness(problem, r)
        if ok and not f >= cur:
            cur = f
        out.append(cur)
    return out


def varied_of(problem, row):
    return {n: _num(row[n]) for n in problem.ranges}


def set_args(varied):
    """The setting as --set options, exact (repr) so that they give the same run."""
    return " ".join(f"--set {n}={float(v)!r}" for n, v in varied.items())


def metrics_of(trace, values):
    """IAE, ISE, peak |u| and TV(u) of a run (in a system of several controllers their
    totals, fxsmc.campaigns.instances)."""
    from fxsmc.fmi import systems
    spec = systems.of_values(values)
    if spec.per_component:
        from fxsmc.campaigns import instances
        row = instances.metric_row(trace, values, spec)
        return {k: row[k] for k in instances.TOTALS}
    m = metrics.compute(trace, values["sigma"])
    return {k: m[k] for k in ("IAE", "ISE", "peak_u", "u_total_variation")}
