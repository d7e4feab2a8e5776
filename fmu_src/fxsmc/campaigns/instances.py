"""Campaign rows and summaries of a system with FixedTimeSMC instances other than the
single-link loop (the two-link arm, a user's own loop, fxsmc.fmi.systems): one set of metric
columns per instance, named by its suffix ("IAE_1" for the arm's joint 1, "IAE_smc" for a
component smc), and their totals under the single-link loop's names, which a tune of all
instances minimises.
"""
import math

from fxsmc.results import metrics

# One FixedTimeSMC instance's metrics in a row; the totals over the instances (the
# objective of a tune of several) sum IAE, ISE and TV(u) and take the largest peak |u|.
INSTANCE_METRICS = ("IAE", "ISE", "peak_u", "u_total_variation") + tuple(
    f"settling_{b:g}" for b in metrics.BANDS) + ("reach_time_S",)
TOTALS = {"IAE": sum, "ISE": sum, "peak_u": max, "u_total_variation": sum}


def metric_columns(spec):
    """The metric columns of a campaign on `spec`: "<metric>_<instance suffix>" for each
    FixedTimeSMC instance ("IAE_1" on the arm), then the totals ("IAE", ...)."""
    return [f"{k}_{spec.instance_suffix(c)}" for c in spec.controllers
            for k in INSTANCE_METRICS] + list(TOTALS)


def metric_row(trace, values, spec, m=None):
    """One campaign row of a run on `spec` (metric_columns), from its trace or from its
    metrics `m` (fxsmc.results.output.system_metrics's, computed by the engine)."""
    from fxsmc.results import output
    m = m if m is not None else output.system_metrics(trace, values)
    row = {}
    for c in spec.controllers:
        x, j = m[spec.instance_name(c)], spec.instance_suffix(c)
        row.update({f"{k}_{j}": x[k] for k in ("IAE", "ISE", "peak_u", "u_total_variation",
                                                "reach_time_S")})
        row.update({f"settling_{b}_{j}": x["settling_time"][b] for b in x["settling_time"]})
    for k, total in TOTALS.items():
        row[k] = total(row[f"{k}_{spec.instance_suffix(c)}"] for c in spec.controllers)
    if not all(math.isfinite(row[k]) for k in TOTALS):
        raise ArithmeticError("a metric is not finite")
    return row


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def summary(out, rows, varies, title, engine, spec, seconds=None, band="0.001"):
    """DIR/summary.md and DIR/settling.png of a sweep of `spec`: per FixedTimeSMC instance
    (the arm's joints), the settling time into |e1| <= band (and the largest reach time of
    |S| <= sigma) against each numeric varied value, one column per value of the others;
    `seconds`: the campaign's wall time, for runs/s. Returns {instance name: largest
    settling time of the ok runs (None: some never settled)}."""
    import os
    from collections import defaultdict
    from fxsmc.results import plots
    numeric = [v for v in varies if v.values and all(isinstance(x, float) for x in v.values)]
    x_var = max(numeric, key=lambda v: len(v.values)) if numeric else None
    others = [v for v in varies if v is not x_var]
    # one pass over the rows (a campaign.RunsFile: read from runs.csv), keeping per instance
    # the settling and reach times it shows, not the rows
    n_rows, n_ok, failed = 0, 0, []
    latest = {c: 0.0 for c in spec.controllers}         # the largest settling time; NaN: never
    by_instance = {c: defaultdict(dict) for c in spec.controllers}
    for r in rows:
        n_rows += 1
        if r["status"] != "ok":
            if len(failed) < 5:
                failed.append(r)
            continue
        n_ok += 1
        label = ", ".join(f"{v.name} = {r[v.name]}" for v in others) or "all"
        for c in spec.controllers:
            j = spec.instance_suffix(c)
            t = _num(r[f"settling_{band}_{j}"])
            latest[c] = math.nan if math.isnan(t) or math.isnan(latest[c]) else max(latest[c],
                                                                                  t)
            if x_var is not None:
                by_instance[c][label][_num(r[x_var.name])] = (t, _num(r[f"reach_time_S_{j}"]))
    lines = [f"# {title}\n", f"{n_rows} runs: {n_ok} ok, {n_rows - n_ok} failed; "
             f"engine {engine}" + (f"; {n_rows / seconds:.2f} runs/s ({seconds:.1f} s)"
                                   if seconds else "") + ".\n"]
    for r in failed:
        lines.append(f"- failed: {', '.join(f'{v.name} = {r[v.name]}' for v in varies)}: "
                     f"{r['error']}")
    if failed:
        lines.append("")
    worst = {}
    plt = plots.pyplot("settling.png")
    fig, ax = plt.subplots(1, len(spec.controllers), figsize=(5.5 * len(spec.controllers), 4),
                           squeeze=False)
    for col, c in enumerate(spec.controllers):
        j, who = spec.instance_suffix(c), spec.instance_name(c)
        worst[who] = None if math.isnan(latest[c]) or failed or not n_ok else latest[c]
        if x_var is None:
            continue
        groups = by_instance[c]
        lines.append(f"## {who}: settling time into |e1| <= {band} rad [s] against "
                     f"{x_var.name}\n")
        labels = sorted(groups)
        lines.append(f"| {x_var.name} | " + " | ".join(labels) + " |")
        lines.append("|---" * (len(labels) + 1) + "|")
        for x in sorted({k for g in groups.values() for k in g}):
            cells = [groups[g].get(x, (math.nan, math.nan))[0] for g in labels]
            lines.append(f"| {x:g} | " + " | ".join(
                "never" if math.isnan(c) else f"{c:.3f}" for c in cells) + " |")
        lines.append("")
        for g in labels:
            xs = sorted(groups[g])
            a = ax[0, col]
            a.plot([abs(x) for x in xs], [groups[g][x][0] for x in xs], ".-", label=g)
        ax[0, col].set_xscale("log")
        ax[0, col].set_xlabel(f"|{x_var.name}|")
        ax[0, col].set_ylabel(f"settling into |e1| <= {band} [s]")
        ax[0, col].set_title(who)
        ax[0, col].grid(True, alpha=0.3)
        ax[0, col].legend(fontsize=7)
    plots.save(fig, os.path.join(out, "settling.png"), dpi=100)
    lines.append("![settling time against the varied initial error](settling.png)\n")
    lines.append("Largest settling time per controller: " + ", ".join(
        f"{j}: {'some run never settled' if t is None else f'{t:.3f} s'}"
        for j, t in worst.items()) + ".\n")
    with open(os.path.join(out, "summary.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return worst
