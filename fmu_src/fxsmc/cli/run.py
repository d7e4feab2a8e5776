"""The commands that run one loop and report on it: simulate, scenarios, bounds,
reproduce, bench."""
import json
import math
import os
import sys

from fxsmc import engines, extras, parameters, scenarios
from fxsmc.cli.common import (UsageError, engine_help, fmi3_engines, laws, one_source,
                              progress, scenario_opts, set_pairs, ssp_opts, ssp_system,
                              stderr, values_of, write_json)
from fxsmc.engines.engine import EngineError, ORDERS
from fxsmc.engines.trace import MAX_STEPS
from fxsmc.fmi import systems
from fxsmc.models import KINDS
from fxsmc.paper import bounds


# simulate's options for an engine that runs the controller on a target (Request's fields)
TARGET_OPTIONS = ("mcu", "precision", "firmware", "target_instance")


def cmd_simulate(args):
    from fxsmc.results import output as results
    one_source(args)
    engine = engines.get(args.engine)
    try:                                  # refused before the SSP is read or anything built
        order = engine.check(args.order, args.controller_fmu, args.plant_fmu)
    except EngineError as exc:
        raise UsageError(str(exc)) from None
    values = values_of(args)
    try:
        engine.check_system(values)
        engine.check_given(set_pairs(args.set, systems.of_values(values)))
    except EngineError as exc:
        raise UsageError(str(exc)) from None
    on_target = {k: getattr(args, k) for k in TARGET_OPTIONS if getattr(args, k)}
    if on_target and not engine.target:
        raise UsageError(f"--{next(iter(on_target)).replace('_', '-')} goes with --engine "
                         f"{'|'.join(engines.names(lambda e: e.target))}")
    if args.firmware and not os.path.isfile(args.firmware):
        raise UsageError(f"--firmware {args.firmware}: no such file")
    label = args.scenario or args.parameter_set or os.path.basename(args.ssp)
    if args.max_steps is not None and args.max_steps < 1:
        raise UsageError(f"--max-steps {args.max_steps}: must be >= 1")
    log = []
    try:
        trace = engine.run(values, progress=progress(label), order=order,
                           wire_u_applied=not args.no_u_applied, ssp=args.ssp,
                           controller_fmu=args.controller_fmu, plant_fmu=args.plant_fmu,
                           max_steps=args.max_steps or MAX_STEPS, log=log, **on_target)
    except EngineError as exc:
        raise UsageError(str(exc)) from None
    for line in log:
        stderr(line)
    title = f"{label} ({laws(values)}, engine {engine.name}"
    if engine.target:
        from fxsmc.engines.pil import DEFAULT_MCU
        title += (f", {order}, controller on {args.mcu or DEFAULT_MCU}, "
                  f"{args.plant_fmu or 'native'} plant FMUs")
    elif engine.runs_fmus:
        title += (f", {order}, {args.controller_fmu or 'native'} controller FMU, "
                  f"{args.plant_fmu or 'native'} plant FMUs")
    title += ")"
    fmus = None
    if engine.runs_fmus:                  # metrics.json names each FMU file that ran
        from fxsmc.results import validate_fmu
        fmus = validate_fmu.identities(args.ssp, args.controller_fmu, args.plant_fmu)
    m, written = results.write(args.out, trace, values, title, log=stderr, fmus=fmus)
    per_instance = {"": m} if "IAE" in m else {f"{j}: ": x for j, x in m.items() if j != "fmus"}
    print(f"{label}: " + "; ".join(f"{j}IAE {x['IAE']:.4f}  ISE {x['ISE']:.4f}  peak |u| "
                                   f"{x['peak_u']:.2f}" for j, x in per_instance.items())
          + f"  -> {args.out}/{', '.join(written)}")


def cmd_scenarios(args):
    if args.markdown:
        print(parameters.markdown_table())
        return
    if args.show is None:
        for name, (text, _) in scenarios.SETS.items():
            print(f"{name:20s} {text}")
        return
    values = scenarios.values(args.show)
    explicit = scenarios.overrides(args.show)
    print(f"{args.show}: {scenarios.SETS[args.show][0]}")
    print(f"{'name':18s} {'value':>12s} {'unit':12s} {'symbol':6s} {'valid':22s} description")
    for p in (p for p in parameters.TABLE if p.name in values):   # the loop's rows
        v = values[p.name]
        shown = f"{v:g}" if p.kind == "real" else str(v).lower()
        mark = "*" if p.name in explicit else " "
        print(f"{p.name:18s} {shown:>11s}{mark} {p.unit:12s} {p.symbol:6s} {p.valid:22s} "
              f"{p.description}")
    print("(* set by the scenario; the rest are the table's defaults)")


def cmd_bounds(args):
    if not args.ssp and not args.scenario:
        args.scenario = "example1-case1"
    one_source(args)
    for opt in ("d_max", "d_tilde_max", "v_max", "qd_max"):
        x = getattr(args, opt)
        if x is not None and not 0 <= x < float("inf"):
            raise UsageError(f"--{opt.replace('_', '-')} {x!r}: must be finite and >= 0")
    values = values_of(args)
    spec = systems.of_values(values)
    if spec.per_component:
        return _instance_bounds(args, values, spec)
    if args.v_max is not None or args.qd_max is not None:
        raise UsageError("--v-max and --qd-max go with --ssp TwoLinkArm.ssp")
    d_max = args.d_max if args.d_max is not None else bounds.disturbance_bound(values)
    rows = bounds.compute(values, d_max, args.d_tilde_max)
    if args.json:
        print(json.dumps([b.as_dict() for b in rows], indent=2))
        return
    _print_bounds(rows)


def _instance_bounds(args, values, spec):
    """`fxsmc bounds --ssp`: each FixedTimeSMC instance's disturbance bound (--d-max, else
    its record's where it has one: the arm's lumped disturbance; else unknown), then its
    bounds (fxsmc.paper.bounds, with the instance's own input gain: d of (2.2) is the
    disturbance in its units)."""
    import importlib
    known = {}
    if spec.disturbance_bounds and args.d_max is None:
        known = importlib.import_module(spec.disturbance_bounds).instance_disturbance_bounds(
            values, args.v_max, args.qd_max)
    elif args.v_max is not None or args.qd_max is not None:
        raise UsageError("--v-max and --qd-max go with --ssp TwoLinkArm.ssp")
    out = []
    for c in spec.controllers:
        if args.d_max is not None:
            d, why = args.d_max, "--d-max"
        else:
            d, why = known.get(c, (None, "not known from the SSP: give --d-max D, a bound on "
                                         "|d| of (2.2) in the controller's units"))
        ctrl = dict(spec.controller_values(values, c), m=1.0)   # d of (2.2) as given
        rows = bounds.compute(ctrl, d if d is not None else math.inf, args.d_tilde_max)
        out.append((spec.instance_name(c), d, why, rows))
    if args.json:
        print(json.dumps([{"controller": n, "disturbance_bound": d, "why": why,
                           "bounds": [b.as_dict() for b in rows]}
                          for n, d, why, rows in out], indent=2))
        return
    for n, d, why, rows in out:
        shown = "unknown" if d is None else f"{d:.4g}"
        print(f"{n}: disturbance |d| <= {shown} ({why})")
        _print_bounds(rows, "  ")


def _print_bounds(rows, indent=""):
    print(f"{indent}{bounds.law_note(rows)}")
    for b in rows:
        head = f"{indent}{b.name:6s} {b.theorem:16s}"
        if b.guaranteed:
            print(f"{head} {bounds.shown(b)}   {b.meaning}")
        else:
            print(f"{head} not guaranteed: needs {'; '.join(b.failed())}"
                  f"   ({b.meaning})")


def cmd_reproduce(args):
    from fxsmc.campaigns import reproduce as report
    report.reproduce(args.out, log=lambda s: print(s, file=sys.stderr))
    print(f"wrote {args.out}/report.md")


def cmd_bench(args):
    from fxsmc.campaigns import bench
    if args.repeat < 1:
        raise UsageError(f"--repeat {args.repeat}: must be >= 1")
    if args.tune is not None and not args.ssp:
        raise UsageError("--tune goes with --ssp")
    if args.ssp:
        if args.campaign or args.profile or args.scenario:
            raise UsageError("--ssp goes without --scenario, --campaign and --profile")
        ssp_system(args)
        if args.tune is not None:
            return _bench_tune(args)
        result = bench.run_ssp(args.ssp, args.parameter_set, args.repeat,
                               log=lambda s: print(s, file=sys.stderr))
        print(bench.ssp_table(result))
        return write_json(args.json, result)
    if args.parameter_set:
        raise UsageError("--parameter-set goes with --ssp")
    args.scenario = args.scenario or "example1-case1"
    scenarios.overrides(args.scenario)                  # a bad name fails before any work
    if args.profile:
        bench.profile(args.scenario)
        return
    if args.campaign:
        from fxsmc.campaigns import campaign
        extras.require("distributed", "bench --campaign")
        result = campaign.scale_benchmark(args.runs, args.scenario,
                                          log=lambda s: print(s, file=sys.stderr))
        for k, v in result.items():
            print(f"{k:40s} {v:.3f}" if isinstance(v, float) else f"{k:40s} {v}")
    else:
        result = bench.run(args.scenario, args.repeat,
                           log=lambda s: print(s, file=sys.stderr))
        print(bench.table(result))
    write_json(args.json, result)


def _bench_tune(args):
    from fxsmc.campaigns import bench, campaign, tune
    if args.tune < 1:
        raise UsageError(f"--tune {args.tune}: must be >= 1")
    try:
        result = bench.tune_times(args.ssp, args.parameter_set, args.tune,
                                  log=lambda s: print(s, file=sys.stderr))
    except (tune.TuneError, campaign.SpecError, EngineError) as exc:
        raise UsageError(str(exc)) from None
    print(bench.tune_table(result))
    return write_json(args.json, result)


def add_parsers(sub):
    s = sub.add_parser("simulate", help="run one closed loop; write trace.csv, metrics.json, "
                       "plot.png")
    scenario_opts(s, required=False, default=None)
    ssp_opts(s, "run this SSP instead of --scenario; FMU engines run its FMUs")
    s.add_argument("--step", type=float, help="control period h [s] (default 1e-3)")
    s.add_argument("--stop", type=float, help="stop time [s] (default 10; a whole number "
                   "of steps)")
    s.add_argument("--max-steps", type=int, metavar="N", help=f"refuse a run of more steps "
                   f"(default {MAX_STEPS:.0e}: the trace is held in memory, 8 bytes per column "
                   "and step)")
    s.add_argument("--engine", default="inprocess", choices=tuple(engines.ENGINES),
                   help=engine_help())
    s.add_argument("--order", choices=tuple(ORDERS),
                   help="FMU stepping order: gauss-seidel (the plant gets this step's u; "
                   "fmpy's default) or jacobi (every FMU steps on the previous exchange; "
                   "libcosim's and OMSimulator's only order)")
    s.add_argument("--no-u-applied", action="store_true",
                   help="leave the controller's u_applied input unconnected (FMU engines)")
    s.add_argument("--controller-fmu", metavar="|".join(KINDS) + "|PATH",
                   help="which controller FMU the FMU engines run: the SSP's native one "
                   "(FMI 2.0, the SSD's default), its pythonfmu one, its native FMI 3.0 "
                   f"one ({fmi3_engines()}), or the .fmu file at PATH (your own; "
                   "'fxsmc validate-fmu PATH' checks its interface first)")
    s.add_argument("--plant-fmu", choices=KINDS,
                   help="which plant and reference FMUs of the SSP the FMU engines run: the "
                   "native FMI 2.0 ones (the SSD's default: no Python in the loop), the "
                   f"pythonfmu ones, or the native FMI 3.0 ones ({fmi3_engines()})")
    from fxsmc.fmi import target
    s.add_argument("--mcu", choices=tuple(target.MCUS), help="--engine pil: the MCU the "
                   "controller runs on (qemu's MPS2 boards; default cortex-m4; "
                   "docs/embedded.md)")
    s.add_argument("--precision", choices=target.PRECISIONS, help="--engine pil: the law "
                   "in double (default, the FMUs' arithmetic) or float")
    s.add_argument("--firmware", metavar="ELF", help="--engine pil: this PIL firmware "
                   "(its own parameters; 'fxsmc target build') instead of one built for "
                   "the run's values")
    s.add_argument("--target-instance", metavar="COMPONENT", help="--engine pil with "
                   "--ssp: the FixedTimeSMC component on the target (default: the only one)")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder")
    s.set_defaults(func=cmd_simulate)

    s = sub.add_parser("scenarios", help="list the scenarios, or show one's parameters")
    s.add_argument("--show", metavar="NAME", help="list every parameter of scenario NAME")
    s.add_argument("--markdown", action="store_true",
                   help="print the parameter table (defaults) as Markdown")
    s.set_defaults(func=cmd_scenarios)

    s = sub.add_parser("bounds", help="every theorem's time bound and whether its conditions "
                       "hold")
    scenario_opts(s, required=False, default=None)
    s.add_argument("--d-tilde-max", type=float, metavar="X",
                   help="assert sup|d - d_hat| <= X for the reaching condition (default: the "
                   "observer's guarantee alpha*sigma_obs, or sup|d|/m without observer)")
    ssp_opts(s, "instead: each FixedTimeSMC instance's bounds in this SSP's system (the "
             "two-link arm's with each joint's lumped disturbance)")
    s.add_argument("--d-max", type=float, metavar="D", help="the disturbance's bound sup|d| "
                   "(for --ssp: of (2.2) in each controller's units; default: the "
                   "scenario's, the arm's lumped one, else unknown)")
    s.add_argument("--v-max", type=float, metavar="V", help="arm with a model mismatch: "
                   "assume |v| <= V rad/s2 to bound the lumped disturbance")
    s.add_argument("--qd-max", type=float, metavar="W", help="arm with a model mismatch: "
                   "assume |q'| <= W rad/s to bound the lumped disturbance")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(func=cmd_bounds)

    s = sub.add_parser("reproduce", help="run Examples 1 and 2; write report.md with the "
                       "paper's numbers beside ours, and its figures")
    s.add_argument("--out", required=True, metavar="DIR")
    s.set_defaults(func=cmd_reproduce)

    s = sub.add_parser("bench", help="µs per macro step of each engine (median of runs)")
    s.add_argument("--scenario", help="scenario (default example1-case1)")
    ssp_opts(s, "instead: every engine and order that can run this SSP, on its set")
    s.add_argument("--repeat", type=int, default=5, help="timed runs per engine (default 5)")
    s.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    s.add_argument("--campaign", action="store_true", help="instead: campaign runs per second "
                   "(serial, Dask LocalCluster with 1 and 2 workers, fmpy engine, native engine in "
                   "batched tasks)")
    s.add_argument("--runs", type=int, default=20, help="runs per campaign measurement "
                   "(the native engine runs 20 times as many)")
    s.add_argument("--profile", action="store_true", help="instead: cProfile of one run of "
                   "the all-native SSP in the fmpy master (where its time per step goes)")
    s.add_argument("--tune", type=int, metavar="N", help="with --ssp of native FMUs, "
                   "instead: the seconds of a tune of N evaluations (its law's default box) "
                   "on the C master and on fmpy, and whether they made the same evaluations")
    s.set_defaults(func=cmd_bench)
