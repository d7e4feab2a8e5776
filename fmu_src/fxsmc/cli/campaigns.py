"""The campaign commands, on Dask: sweep, study, tune."""
import json
import os
import sys

from fxsmc import engines, parameters, scenarios
from fxsmc.cli.common import (UsageError, campaign_opts, check_campaign_opts, check_values,
                              one_source, set_pairs, ssp_opts, ssp_system)
from fxsmc.engines.engine import EngineError
from fxsmc.fmi import systems


def cmd_sweep(args):
    from fxsmc.campaigns import campaign, studies
    check_campaign_opts(args)
    if one_source(args):
        return _sweep_system(args)
    scenarios.overrides(args.scenario)
    varies, fixed = _sweep_plan(args)
    scenarios.values(args.scenario, **fixed)          # a bad --set fails before any run
    engine = args.engine or campaign.default_engine()
    try:
        rows = campaign.execute(args.out, args.scenario, varies, fixed, args.samples,
                                args.seed, engine, args.scheduler, args.workers,
                                args.resume)
    except campaign.SpecError as exc:
        raise UsageError(str(exc)) from None
    studies.summary(args.out, rows, varies, f"Sweep of {args.scenario}", engine)
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"{len(rows)} runs ({ok} ok, {len(rows) - ok} failed, {engine} engine) -> "
          f"{args.out}/runs.csv, summary.md, metrics.png")


def _sweep_plan(args, spec=None):
    """(varies, fixed) of a sweep's --vary, --set, --stop (names of the system `spec`, or
    the table's); UsageError on a bad one."""
    from fxsmc.campaigns import campaign
    if not args.vary:
        raise UsageError("give at least one --vary NAME=SPEC")
    if args.samples < 1:
        raise UsageError(f"--samples {args.samples}: must be >= 1")
    try:
        varies = [campaign.parse_vary(v, spec) for v in args.vary]
    except campaign.SpecError as exc:
        raise UsageError(str(exc)) from None
    fixed = set_pairs(args.set, spec)
    if args.stop is not None:
        fixed["stop"] = parameters.lookup("stop").parse(str(args.stop))
    return varies, fixed


def _sweep_system(args):
    """`fxsmc sweep --ssp PATH`: a campaign on the SSP's system (the two-link arm, a user's
    loop), one row of metrics per FixedTimeSMC instance per run; on the engine
    engines.default_for picks (the C master where every FMU is native, else its library
    loop, else the fmpy engine) unless --engine names one. Prints runs/s."""
    import time
    from fxsmc.campaigns import campaign, instances
    system = ssp_system(args)
    spec = system.spec
    if not spec.per_component:
        raise UsageError("--ssp: sweep the single-link loop with --scenario NAME")
    set_name = args.parameter_set if args.parameter_set is not None else spec.default_set
    scenario = f"{spec.ident}:{set_name}"
    varies, fixed = _sweep_plan(args, spec)
    values = campaign.scenario_values(scenario, fixed)    # bad names fail before any run
    check_values(values)
    engine = engines.get(args.engine or engines.default_for(spec, system))
    try:
        engine.check_system(values)
        engine.check_fmus(system)
    except EngineError as exc:
        raise UsageError(str(exc)) from None
    t0 = time.perf_counter()
    try:
        rows = campaign.execute(args.out, scenario, varies, fixed, args.samples, args.seed,
                                engine.name, args.scheduler, args.workers, args.resume,
                                ssp=args.ssp if engine.runs_fmus else None)
    except campaign.SpecError as exc:
        raise UsageError(str(exc)) from None
    seconds = time.perf_counter() - t0
    instances.summary(args.out, rows, varies, f"Sweep of {spec.name}, set {set_name}",
                      engine.name, spec, seconds)
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"{len(rows)} runs ({ok} ok, {len(rows) - ok} failed, {engine.name} engine, "
          f"{len(rows) / seconds:.2f} runs/s) -> {args.out}/runs.csv, summary.md, settling.png")


def cmd_study(args):
    from fxsmc.campaigns import studies
    check_campaign_opts(args)
    if args.samples is not None and args.samples < 1:
        raise UsageError(f"--samples {args.samples}: must be >= 1")
    if args.name == "pareto":
        from fxsmc.campaigns import pareto
        if args.engine is not None:
            raise UsageError("study pareto runs its tunes on the tune's engine (no --engine)")
        facts = pareto.run(args.out, args.workers, args.scheduler, args.resume,
                           log=lambda s: print(s, file=sys.stderr))
        print(json.dumps({k: v for k, v in facts.items()}, indent=2, default=str))
        print(f"-> {args.out}/report.md, pareto.png, front.csv, bounds.csv")
        return
    if args.name == "front":
        from fxsmc.campaigns import front
        if args.samples is not None:
            raise UsageError("study front runs tunes (no --samples; --quick for a small one)")
        results, seconds = front.run(args.out, args.quick, args.workers, args.scheduler,
                                     args.resume, args.engine,
                                     log=lambda s: print(s, file=sys.stderr))
        print(f"{len(results)} tunes in {seconds:.0f} s -> {args.out}/front.csv, report.md, "
              "front-clean.png, front-noisy.png, front_sets.json")
        return
    if args.quick:
        raise UsageError("--quick goes with study front")
    rows, facts = studies.run_study(args.name, args.out, args.workers, args.scheduler,
                                    args.engine, args.resume, args.samples)
    print(json.dumps(facts, indent=2, default=str))
    print(f"{len(rows)} runs -> {args.out}/runs.csv, summary.md, {args.name}.png")


def cmd_tune(args):
    import time
    from fxsmc.campaigns import campaign, tune, tune_report
    check_campaign_opts(args)
    system = one_source(args)
    spec = system and system.spec
    fixed = set_pairs(args.set, spec)
    scenario, base = args.scenario, None
    engine = args.engine or campaign.default_engine()
    if system is not None:
        scenario, base = tune.ssp_scenario(system, args.parameter_set)
    if spec is not None and spec.per_component:
        engine = args.engine or engines.default_for(spec, system)
    try:
        problem = tune.make_problem(scenario, args.vary, fixed, args.objective,
                                    args.max_peak_u, args.max_tv, args.guaranteed,
                                    args.budget, args.seed, base)
        values = problem.values({})
        check_values(values)
        engines.get(engine).check_system(values)
        if system is not None:
            engines.get(engine).check_fmus(system)
        t0 = time.perf_counter()
        rows = tune.search(problem, args.out, engine, args.ssp, args.workers,
                           args.scheduler, args.resume)
        seconds = time.perf_counter() - t0
    except (tune.TuneError, campaign.SpecError, EngineError) as exc:
        raise UsageError(str(exc)) from None
    found = tune.best(problem, rows)
    start = tune_report.start_metrics(problem, engine, args.ssp)
    fmu, path = None, args.ssp
    if found:
        values = problem.values(tune.varied_of(problem, found[1]))
        tune_report.write_best_ssv(args.out, values, systems.of_values(values))
        if not args.no_fmu_check:
            path = _ssp_copy(args.out, args.ssp)
            fmu = tune_report.fmu_check(values, path)
    tune_report.convergence_figure(os.path.join(args.out, "convergence.png"), problem, rows)
    tune_report.summary(args.out, problem, rows, found, start, fmu, seconds, engine, path)
    if not found:
        print(f"fxsmc: no setting of {len(rows)} evaluations met the constraints "
              f"-> {args.out}/runs.csv, summary.md", file=sys.stderr)
        return 1
    i, row = found
    best = tune.varied_of(problem, row)
    print(f"best of {len(rows)} evaluations (evaluation {i}, {seconds:.0f} s): "
          f"IAE {float(row['IAE']):.4f}  ISE {float(row['ISE']):.4f}  peak |u| "
          f"{float(row['peak_u']):.2f}  TV(u) {float(row['u_total_variation']):.4g}"
          + (f"  (fmpy: IAE {fmu['IAE']:.4f}, peak |u| {fmu['peak_u']:.2f})" if fmu else ""))
    print("  " + "  ".join(f"{n} = {v:.6g}" for n, v in best.items()))
    print(f"  {tune.set_args(best)}")
    print(f"-> {args.out}/best.*.ssv (the parameter set 'best'"
          + (f", also in {path}" if fmu else "") + "), summary.md, convergence.png, runs.csv")


def _ssp_copy(out, source=None):
    """A copy in `out` of the SSP `source` (default: the packaged ClosedLoop.ssp), for a
    command that adds a parameter set to it: neither the user's SSP nor the package's own is
    ever written into."""
    import shutil
    from fxsmc import engines
    from fxsmc.fmi.build import SSP_FILE
    if source is None:
        source = engines.built_ssp(log=lambda s: print(s, file=sys.stderr))
    path = os.path.join(out, os.path.basename(os.path.normpath(source)) or SSP_FILE)
    if os.path.isdir(source):                       # an unpacked SSP: its folder
        shutil.copytree(source, path, dirs_exist_ok=True)
    else:
        shutil.copyfile(source, path)
    return path


def add_parsers(sub):
    s = sub.add_parser("sweep", help="a campaign of closed-loop runs over varied parameters, "
                       "on Dask: DIR/runs.csv, summary.md, metrics.png")
    s.add_argument("--scenario", help="the single-link loop's scenario")
    ssp_opts(s, "instead: the system of this SSP (names qualified by component, arm.q1_0; "
             "A+B varies both together)", "the set to start from (default: the one its SSD "
             "binds)")
    s.add_argument("--vary", action="append", metavar="NAME=SPEC", help="vary a parameter: "
                   "1,2,5 | lin:A:B:N | log:A:B:N (add :pm for ± pairs) | normal:MU:SD | "
                   "uniform:A:B (repeatable)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE", help="fix a parameter")
    s.add_argument("--samples", type=int, default=1, help="Monte Carlo samples per grid "
                   "point (distribution specs)")
    s.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo draws")
    s.add_argument("--stop", type=float, help="stop time of each run [s]")
    campaign_opts(s)
    s.set_defaults(func=cmd_sweep)

    s = sub.add_parser("study", help="one of the documented studies: fixed-time, "
                       "robustness, tradeoff (a grid), noise, pareto (the IAE / peak |u| "
                       "front by tunes), front (every law's IAE / peak |u| / TV(u) front, "
                       "clean and noisy)")
    s.add_argument("name", choices=("fixed-time", "robustness", "tradeoff", "noise", "pareto",
                                    "front"))
    s.add_argument("--quick", action="store_true", help="front: a small study (2 x 2 limits, "
                   "1 s runs, 4 evaluations per tune), for the test suite")
    s.add_argument("--samples", type=int, metavar="N",
                   help="Monte Carlo samples per point (noise: seeds per noise level; "
                   "default: the study's own, see docs/)")
    campaign_opts(s)
    s.set_defaults(func=cmd_study)

    s = sub.add_parser("tune", help="search the law's gains (CMA-ES on Dask) for the lowest "
                       "IAE, ISE or TV(u) under limits on peak |u|, TV(u) and the theorem's "
                       "conditions: DIR/best.*.ssv, summary.md, convergence.png, runs.csv")
    s.add_argument("--scenario", help="the loop to tune (see 'fxsmc scenarios')")
    ssp_opts(s, "instead: the loop of this SSP's parameter set (every FixedTimeSMC "
             "instance's gains; COMPONENT.NAME for one); the set 'best' is added to a copy "
             "of it in DIR and re-checked there", "the set to start from")
    s.add_argument("--set", action="append", metavar="NAME=VALUE", help="fix a parameter "
                   "(a default gain that is --set is not searched)")
    from fxsmc.campaigns.tune import DEFAULT_RANGES, OBJECTIVES
    s.add_argument("--objective", default="IAE", choices=tuple(OBJECTIVES),
                   help="what to minimise (default IAE; TV: the total variation of u)")
    s.add_argument("--max-peak-u", type=float, metavar="U", help="limit on peak |u| [N m]")
    s.add_argument("--max-tv", type=float, metavar="X", help="limit on the total variation "
                   "of u")
    s.add_argument("--guaranteed", action="store_true", help="only settings for which "
                   "Theorem 3.6's conditions hold (its T_max is guaranteed)")
    s.add_argument("--vary", action="append", metavar="NAME=LO:HI", help="search NAME in "
                   "[LO, HI], log space (repeatable); default: the running law's box (its "
                   "registry entry), for the proposed law " + ", ".join(
                       f"{n}={lo:g}:{hi:g}" for n, (lo, hi) in DEFAULT_RANGES.items()))
    s.add_argument("--budget", type=int, required=True, metavar="N", help="closed-loop "
                   "evaluations")
    s.add_argument("--seed", type=int, default=0, help="seed of the search (default 0)")
    s.add_argument("--no-fmu-check", action="store_true", help="skip re-running the best "
                   "setting on the FMU engine (fmpy)")
    campaign_opts(s)
    s.set_defaults(func=cmd_tune, engine=None)

    for action in s._actions:                  # what the shared options mean for a tune
        if action.dest == "engine":
            action.help = ("what runs the evaluations (default: native when its library "
                           "is built, else inprocess)")
        if action.dest == "resume":
            action.help = ("continue a killed tune: re-tell the evaluations in DIR/runs.csv "
                           "in order, then run the rest")
