"""The campaigns' reports: summary.md and plots of any sweep, and the three studies.

fixed-time   |e1(0)| from 1e-2 to 1e4 (both signs) for the proposed law, Li and Liu: the
             reaching time of |S| <= sigma and the settling times against |e1(0)|.
robustness   Monte Carlo over plant mismatch (±30 % on m, b, n), disturbance size, noise
             and control period: IAE, peak |u| and failure rate per controller.
tradeoff     a grid over lambda1, lambda2, k3, gamma: IAE against peak |u| (colour: total
             variation of u), Li's and Liu's points, settings whose theorems hold marked.
noise        measurement noise on q and q' x observer design (the paper's (3.21), the
             filtered derivative observer_tau, Levant's differentiator observer_L) and its
             parameter x control period x law, Monte Carlo over noise seeds: TV(u), peak |u|,
             IAE, RMS of d - d_hat; the targets of issue 12 and the TV-IAE front.
"""
import math
import os
from array import array
from collections import defaultdict

import numpy as np

from fxsmc import scenarios
from fxsmc.campaigns import campaign
from fxsmc.paper import bounds
from fxsmc.paper.plant import Disturbance
from fxsmc.results import plots

STUDIES = {
    "fixed-time": dict(
        scenario="example1-case1",
        vary=["q0=log:1e-2:1e4:25:pm", "controller=proposed,li,liu"], samples=1,
        fixed={}),
    "robustness": dict(
        scenario="example1-case1",
        vary=["m=uniform:0.7:1.3", "b_viscous=uniform:0.7:1.3", "n=uniform:0.7:1.3",
              "d_scale=uniform:0.5:2", "noise_q=uniform:0:2e-3", "noise_qd=uniform:0:2e-2",
              "step=1e-3,5e-3,1e-2,2e-2", "controller=proposed,li,liu"], samples=30,
        # the controller keeps the nominal model: the mismatch is real
        fixed={"m_nominal": 1.0, "b_viscous_nominal": 1.0, "n_nominal": 1.0,
               "input_gain": 1.0}),
    "tradeoff": dict(
        scenario="example1-case1",
        vary=["lambda1=2,4,6", "lambda2=1,3,6", "k3=1.5,2.5,4", "gamma=1,10,50"], samples=1,
        fixed={}),
}


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def _ok(rows):
    return [r for r in rows if r["status"] == "ok"]


SUMMARY_METRICS = ("IAE", "ISE", "peak_u", "u_total_variation", "reach_time_S",
                   "settling_0.02")
DRAWN = ("IAE", "peak_u")           # against each numeric varied value, in metrics.png


def summary(out, rows, varies, title="sweep", engine=None):
    """DIR/summary.md and DIR/metrics.png: counts, failures, metric ranges per value, and
    the engine that ran the campaign. One pass over `rows` (a campaign.RunsFile: read from
    runs.csv), keeping only the floats it shows: a sweep of 10^5 runs is summarised in a
    few MB."""
    plt = plots.pyplot("metrics.png")
    names = [v.name for v in varies]
    n_rows, reasons = 0, defaultdict(int)
    # doubles, 8 bytes a value (a list holds a 32-byte float object each)
    shown = {m: array("d") for m in SUMMARY_METRICS}
    x_ok, x_bad = {n: array("d") for n in names}, {n: array("d") for n in names}
    numeric = dict.fromkeys(names, True)
    for r in rows:
        n_rows += 1
        ok = r["status"] == "ok"
        if not ok:
            reasons[r["error"].split(":")[0]] += 1
        for n in names:
            x = _num(r[n])
            numeric[n] = numeric[n] and math.isfinite(x)
            (x_ok if ok else x_bad)[n].append(x)
        if ok:
            for m in SUMMARY_METRICS:
                shown[m].append(_num(r[m]))
    n_ok = len(shown["IAE"])
    lines = [f"# {title}\n", f"{n_rows} runs: {n_ok} ok, {n_rows - n_ok} failed.\n"]
    if engine:
        lines.append(f"Engine: {engine}.\n")
    if reasons:
        lines.append("Failures by reason: " + ", ".join(f"{k} {n}" for k, n in
                                                       sorted(reasons.items())) + "\n")
    lines.append("| metric | min | median | max |\n|---|---|---|---|")
    for m in SUMMARY_METRICS:
        xs = np.sort(np.frombuffer(shown[m]))
        xs = xs[np.isfinite(xs)]
        if len(xs):
            lines.append(f"| {m} | {xs[0]:.4g} | {xs[len(xs) // 2]:.4g} | {xs[-1]:.4g} |")
    lines.append("")
    numeric = [n for n in names if numeric[n]] if n_rows else []
    if numeric:
        fig, ax = plt.subplots(len(numeric), 2, figsize=(9, 2.8 * len(numeric)),
                               squeeze=False)
        for i, n in enumerate(numeric):
            for j, m in enumerate(DRAWN):
                xs, bad = x_ok[n], x_bad[n]
                ax[i, j].plot(xs, shown[m], ".", ms=4)
                if bad:
                    ax[i, j].plot(bad, [0.0] * len(bad), "x", color="C3", label="failed")
                    ax[i, j].legend(fontsize=8)
                ax[i, j].set_xlabel(n)
                ax[i, j].set_ylabel(m)
                both = np.frombuffer(xs + bad)
                if np.all(both > 0) and both.max() / max(both.min(), 1e-300) > 100:
                    ax[i, j].set_xscale("log")
                ax[i, j].grid(True, alpha=0.3)
        plots.save(fig, os.path.join(out, "metrics.png"), dpi=100)
        lines.append("![metrics against the varied parameters](metrics.png)\n")
    with open(os.path.join(out, "summary.md"), "w") as fh:
        fh.write("\n".join(lines))


# -- the studies ----------------------------------------------------------------------------
def run_study(name, out, workers=None, scheduler=None, engine=None, resume=False,
              samples=None):
    """One documented study; samples: Monte Carlo samples per point (None: the study's)."""
    engine = engine or campaign.default_engine()
    if name == "noise":
        return run_noise(out, workers, scheduler, engine, resume,
                         dict(NOISE_GRID, seeds=samples or NOISE_GRID["seeds"]))
    spec = dict(STUDIES[name], **({"samples": samples} if samples else {}))
    varies = [campaign.parse_vary(v) for v in spec["vary"]]
    rows = campaign.execute(out, spec["scenario"], varies, spec["fixed"], spec["samples"],
                            seed=1, engine=engine, workers=workers, scheduler=scheduler,
                            resume=resume, label=name)
    summary(out, rows, varies, f"Study: {name}", engine)
    figure = {"fixed-time": fixed_time_figure, "robustness": robustness_figure,
              "tradeoff": tradeoff_figure}[name]
    return rows, figure(out, rows)


def fixed_time_figure(out, rows):
    plt = plots.pyplot("a study's figures")
    base = scenarios.values("example1-case1")
    bnds = {b.name: b for b in bounds.compute(base, Disturbance("example1").bound())}
    fig, ax = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    facts = {}
    for a, law in zip(ax, ("proposed", "li", "liu")):
        mine = [r for r in rows if r["controller"] == law]
        e0 = [abs(_num(r["q0"])) for r in mine]
        for color, (m, style) in enumerate((("reach_time_S", "o"), ("settling_0.1", "s"),
                                            ("settling_0.02", "^"), ("settling_0.001", "v"))):
            label = {"reach_time_S": "|S| ≤ σ"}.get(m, "|e1| ≤ " + m[9:])
            for sign, ls, mfc in ((1, "-", None), (-1, "--", "none")):
                # a time of 0 means inside the band from the start: nothing to draw on log axes
                pts = sorted((abs(_num(r["q0"])), _num(r[m])) for r in _ok(mine)
                             if sign * _num(r["q0"]) > 0 and _num(r[m]) > 0)
                if pts:
                    a.plot(*zip(*pts), style, ls=ls, color=f"C{color}", ms=4, lw=0.8,
                           mfc=mfc, label=label + (" (e1(0) > 0)" if sign > 0 else
                                                   " (e1(0) < 0)"))
        bad = sorted(abs(_num(r["q0"])) for r in mine if r["status"] != "ok")
        if bad:
            a.plot(bad, [0.05] * len(bad), "x", color="C3", ms=7, label="diverged / failed")
        if law == "proposed":
            for b in ("t_r", "T_max"):
                if bnds[b].guaranteed:
                    a.axhline(bnds[b].value, color="k", ls="--", lw=0.8, label=f"{b} bound")
            a.text(0.02, 0.97, "T_max, t_r: not guaranteed for\nthese parameters "
                   "(see fxsmc bounds)", transform=a.transAxes, va="top", fontsize=8)
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_title(law)
        a.set_xlabel("|e1(0)| [rad]")
        a.grid(True, which="both", alpha=0.3)
        facts[law] = {"runs": len(mine), "failed": len(bad),
                      "first_failure": bad[0] if bad else None, "e0_max": max(e0)}
    ax[0].set_ylabel("time [s]")
    ax[0].legend(fontsize=6, loc="lower right", ncol=2)
    fig.suptitle("Fixed-time property: times against the initial error (h = 1 ms)")
    plots.save(fig, os.path.join(out, "fixed-time.png"))
    return facts


def robustness_figure(out, rows):
    plt = plots.pyplot("a study's figures")
    laws = ("proposed", "li", "liu")
    steps = sorted({_num(r["step"]) for r in rows})
    facts = {}
    for law in laws:
        for h in steps:
            mine = [r for r in rows if r["controller"] == law and _num(r["step"]) == h]
            fail = sum(r["status"] != "ok" for r in mine)
            iae = sorted(_num(r["IAE"]) for r in _ok(mine))
            facts[f"{law} h={h:g}"] = {"runs": len(mine), "failure_rate": fail / len(mine),
                                       "IAE_median": iae[len(iae) // 2] if iae else None}
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.5))
    for j, m in enumerate(("IAE", "peak_u", "u_total_variation")):
        data, labels = [], []
        for law in laws:
            for h in steps:
                xs = [_num(r[m]) for r in _ok(rows) if r["controller"] == law
                      and _num(r["step"]) == h]
                rate = facts[f"{law} h={h:g}"]["failure_rate"]
                data.append(xs or [math.nan])
                labels.append(f"{law}\n{h * 1e3:g} ms" + (f"\n{rate:.0%} fail" if rate else ""))
        ax[j].boxplot(data, showfliers=True)
        ax[j].set_xticks(range(1, len(labels) + 1), labels, fontsize=6)
        ax[j].set_ylabel({"u_total_variation": "total variation of u"}.get(m, m))
        ax[j].set_yscale("log")
        ax[j].grid(True, alpha=0.3)
    fig.suptitle("Robustness: ±30 % plant mismatch, disturbance ×0.5–2, measurement noise, "
                 "control period (failed runs are left out of the boxes)")
    plots.save(fig, os.path.join(out, "robustness.png"))
    return facts


def tradeoff_figure(out, rows):
    from fxsmc.results import metrics as metrics_module
    from fxsmc.engines import inprocess as simulate
    plt = plots.pyplot("a study's figures")
    ok = _ok(rows)
    held = []
    for r in ok:
        v = scenarios.values("example1-case1", **{k: _num(r[k]) for k in
                                                  ("lambda1", "lambda2", "k3", "gamma")})
        b = {x.name: x for x in bounds.compute(v, Disturbance("example1").bound())}
        held.append(b["T_max"].guaranteed)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    sc = ax.scatter([_num(r["peak_u"]) for r in ok], [_num(r["IAE"]) for r in ok],
                    c=[math.log10(_num(r["u_total_variation"])) for r in ok], cmap="viridis",
                    s=25)
    fig.colorbar(sc, label="log10 total variation of u")
    hx = [_num(r["peak_u"]) for r, h in zip(ok, held) if h]
    hy = [_num(r["IAE"]) for r, h in zip(ok, held) if h]
    if hx:
        ax.plot(hx, hy, "o", mfc="none", mec="k", ms=9, label="theorems' conditions hold")
    others = {}
    for law, marker, label in (("proposed", "P", "proposed, the paper's gains"),
                               ("li", "*", "Li (Table 1)"),
                               ("liu", "x", "Liu (Table 1; its law equals Li's)")):
        v = scenarios.values(f"example2-{law}")
        m = metrics_module.compute(simulate.run(v), v["sigma"])
        others[law] = m
        ax.plot(m["peak_u"], m["IAE"], marker, ms=12, mew=2, label=label)
    plots.iae_against_peak_u(ax, "Tuning trade-off of the proposed law (grid over λ1, λ2, k3, "
                                 "γ)", log_iae=False)
    plots.save(fig, os.path.join(out, "tradeoff.png"))
    best = min(ok, key=lambda r: _num(r["IAE"])) if ok else None
    return {"runs": len(rows), "ok": len(ok), "conditions_hold": sum(held),
            "best_IAE": {k: best[k] for k in ("lambda1", "lambda2", "k3", "gamma", "IAE",
                                              "peak_u")} if best else None,
            **{law: {k: m[k] for k in ("IAE", "peak_u")} for law, m in others.items()}}


# -- the noise study ---------------------------------------------------------------------------
# (sigma_q [rad], sigma_qd [rad/s]) pairs: none, low, the (middle), high.
NOISE_GRID = dict(
    scenario="example1-case1",
    levels=((0.0, 0.0), (5e-4, 5e-3), (2e-3, 2e-2), (5e-3, 5e-2)),
    designs=(("paper", {}),)
    + tuple((f"tau={x:g}", {"observer_tau": x}) for x in (0.005, 0.01, 0.02, 0.05, 0.1))
    + tuple((f"L={x:g}", {"observer_L": x}) for x in (10.0, 30.0, 100.0, 300.0, 1000.0)),
    steps=(1e-3, 5e-3, 1e-2),
    laws=("proposed", "li", "liu"),
    seeds=5,
    target=dict(controller="proposed", step=1e-3, noise_q=2e-3, noise_qd=2e-2),
)


def noise_plan(grid):
    """The runs of the noise study: every design (as its observer_tau, observer_L) x law x
    period x noise level, `seeds` noise seeds per noisy level (one run without noise)."""
    plan = []
    for _, design in grid["designs"]:
        for law in grid["laws"]:
            for h in grid["steps"]:
                for sq, sqd in grid["levels"]:
                    for seed in range(grid["seeds"] if sq or sqd else 1):
                        plan.append({"observer_tau": design.get("observer_tau", 0.0),
                                     "observer_L": design.get("observer_L", 0.0),
                                     "controller": law, "step": h, "noise_q": sq,
                                     "noise_qd": sqd, "noise_seed": float(seed)})
    return plan


def design_name(grid, row):
    for name, d in grid["designs"]:
        if (_num(row["observer_tau"]) == d.get("observer_tau", 0.0)
                and _num(row["observer_L"]) == d.get("observer_L", 0.0)):
            return name
    return "?"


def run_noise(out, workers=None, scheduler=None, engine=None, resume=False,
              grid=NOISE_GRID):
    engine = engine or campaign.default_engine()
    plan = noise_plan(grid)
    rows = campaign.execute(out, grid["scenario"], [], {}, engine=engine, workers=workers,
                            scheduler=scheduler, resume=resume, label="noise", plan=plan)
    summary(out, rows, [campaign.Vary(n) for n in ("noise_q", "noise_qd", "step")],
            "Study: noise", engine)
    cells = noise_cells(grid, rows)
    facts = noise_facts(grid, cells, rows)
    noise_table(out, grid, cells, facts)
    noise_figure(out, grid, cells, facts)
    return rows, facts


METRICS = ("u_total_variation", "peak_u", "IAE", "d_error_rms")


def noise_cells(grid, rows):
    """Mean of each metric over the seeds: {(design, law, h, sigma_q): {metric: mean}}."""
    groups = defaultdict(list)
    for r in rows:
        groups[(design_name(grid, r), r["controller"], _num(r["step"]),
                _num(r["noise_q"]))].append(r)
    cells = {}
    for key, rs in groups.items():
        ok = _ok(rs)
        cell = {m: (sum(_num(r[m]) for r in ok) / len(ok) if ok else math.nan)
                for m in METRICS}
        cell["runs"], cell["failed"] = len(rs), len(rs) - len(ok)
        cells[key] = cell
    return cells


def noise_facts(grid, cells, rows):
    """The issue's targets for every design at the target configuration, and the
    recommendation: the design that meets all targets with the least TV(u) (None if none
    does; then the front is what the page shows)."""
    tg = grid["target"]
    law, h, sq = tg["controller"], tg["step"], tg["noise_q"]
    paper_noisy = cells[("paper", law, h, sq)]
    paper_clean = cells[("paper", law, h, 0.0)]
    designs = {}
    for name, _ in grid["designs"]:
        noisy, clean = cells[(name, law, h, sq)], cells[(name, law, h, 0.0)]
        failed = sum(c["failed"] for k, c in cells.items() if k[0] == name)
        t = {"TV": noisy["u_total_variation"], "peak_u": noisy["peak_u"],
             "IAE": noisy["IAE"], "d_error_rms": noisy["d_error_rms"],
             "IAE_noise_free": clean["IAE"], "TV_noise_free": clean["u_total_variation"],
             "TV_ratio": paper_noisy["u_total_variation"] / noisy["u_total_variation"],
             "IAE_vs_noise_free": noisy["IAE"] / clean["IAE"] - 1.0,
             "IAE_noise_free_vs_paper": clean["IAE"] / paper_clean["IAE"] - 1.0,
             "failed_runs": failed}
        t["targets"] = {"TV <= paper/30": t["TV_ratio"] >= 30.0,
                        "IAE within 10 % of noise-free": abs(t["IAE_vs_noise_free"]) <= 0.10,
                        "noise-free IAE within 5 % of paper": abs(
                            t["IAE_noise_free_vs_paper"]) <= 0.05,
                        "no run fails": failed == 0}
        designs[name] = t
    meets = [n for n, t in designs.items() if n != "paper" and all(t["targets"].values())]
    best = min(meets, key=lambda n: designs[n]["TV"]) if meets else None
    front = pareto(grid, cells, law, h, sq)
    return {"runs": len(rows), "failed": sum(r["status"] != "ok" for r in rows),
            "target": tg, "designs": designs, "meets_all_targets": meets,
            "recommended": best, "front": front}


def pareto(grid, cells, law, h, sq):
    """The designs on the TV-IAE front (no other has both less TV and less IAE)."""
    pts = {n: (cells[(n, law, h, sq)]["u_total_variation"], cells[(n, law, h, sq)]["IAE"])
           for n, _ in grid["designs"]}
    return [n for n, (tv, iae) in pts.items()
            if not any(t2 < tv and i2 < iae for m, (t2, i2) in pts.items() if m != n)]


def noise_table(out, grid, cells, facts):
    """DIR/noise.md: the targets per design, and every design x law x period at the target
    noise level."""
    tg = facts["target"]
    lines = [f"# Noise study: targets at {tg['controller']}, h = {tg['step'] * 1e3:g} ms, "
             f"sigma_q = {tg['noise_q']:g} rad, sigma_qd = {tg['noise_qd']:g} rad/s "
             f"(mean over {grid['seeds']} seeds)\n",
             "| design | TV(u) | paper's TV / TV | peak \\|u\\| | IAE | IAE vs noise-free | "
             "noise-free IAE vs paper | RMS d - d_hat | failed | all targets |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, t in facts["designs"].items():
        lines.append(f"| {name} | {t['TV']:.4g} | {t['TV_ratio']:.3g} | {t['peak_u']:.4g} | "
                     f"{t['IAE']:.4f} | {100 * t['IAE_vs_noise_free']:+.1f} % | "
                     f"{100 * t['IAE_noise_free_vs_paper']:+.1f} % | {t['d_error_rms']:.3g} | "
                     f"{t['failed_runs']} | {'yes' if all(t['targets'].values()) else 'no'} |")
    lines.append(f"\nRecommended (all targets, least TV): {facts['recommended']}. "
                 f"TV-IAE front: {', '.join(facts['front'])}.\n")
    sq = tg["noise_q"]
    lines += [f"## Every law and period at sigma_q = {sq:g} rad (TV / IAE / RMS d - d_hat; "
              "noise-free IAE)\n",
              "| design | " + " | ".join(f"{law} {h * 1e3:g} ms" for law in grid["laws"]
                                       for h in grid["steps"]) + " |",
              "|---|" + "---|" * (len(grid["laws"]) * len(grid["steps"]))]
    for name, _ in grid["designs"]:
        cols = []
        for law in grid["laws"]:
            for h in grid["steps"]:
                c, c0 = cells[(name, law, h, sq)], cells[(name, law, h, 0.0)]
                cols.append(f"{c['u_total_variation']:.3g} / {c['IAE']:.3f} / "
                            f"{c['d_error_rms']:.3g}; {c0['IAE']:.3f}"
                            + (f" ({c['failed']} failed)" if c["failed"] else ""))
        lines.append(f"| {name} | " + " | ".join(cols) + " |")
    with open(os.path.join(out, "noise.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


def noise_figure(out, grid, cells, facts):
    """DIR/noise.png: TV(u) against IAE per law (columns) and period (rows) at the target
    noise level, each design a point; the paper's observer with and without noise marked,
    and the targets' lines where they apply (1 ms)."""
    plt = plots.pyplot("a study's figures")
    sq = facts["target"]["noise_q"]
    laws, steps = grid["laws"], grid["steps"]
    fig, ax = plt.subplots(len(steps), len(laws), figsize=(4.3 * len(laws), 3.4 * len(steps)),
                           squeeze=False)
    for i, h in enumerate(steps):
        for j, law in enumerate(laws):
            a = ax[i, j]
            for fam, marker, color in (("tau=", "o", "C0"), ("L=", "s", "C1")):
                names = [n for n, _ in grid["designs"] if n.startswith(fam)]
                xs = [cells[(n, law, h, sq)]["IAE"] for n in names]
                ys = [cells[(n, law, h, sq)]["u_total_variation"] for n in names]
                a.plot(xs, ys, marker + "-", color=color, ms=5, lw=0.8,
                       label={"tau=": "filtered derivative (observer_tau)",
                              "L=": "Levant (observer_L)"}[fam])
                for n, x, y in zip(names, xs, ys):
                    a.annotate(n.split("=")[1], (x, y), fontsize=6, xytext=(3, 2),
                               textcoords="offset points")
            p, p0 = cells[("paper", law, h, sq)], cells[("paper", law, h, 0.0)]
            a.plot(p["IAE"], p["u_total_variation"], "X", color="C3", ms=9,
                   label="paper's observer, noisy")
            a.plot(p0["IAE"], p0["u_total_variation"], "P", color="k", ms=8,
                   label="paper's observer, no noise")
            if h == facts["target"]["step"] and law == facts["target"]["controller"]:
                a.axhline(p["u_total_variation"] / 30.0, color="C3", ls=":", lw=1,
                          label="TV target: paper's / 30")
                a.axvline(1.1 * p0["IAE"], color="k", ls=":", lw=1,
                          label="IAE target: +10 % of noise-free")
            a.set_yscale("log")
            a.set_title(f"{law}, h = {h * 1e3:g} ms", fontsize=9)
            a.grid(True, which="both", alpha=0.3)
            if i == len(steps) - 1:
                a.set_xlabel("IAE of e1 [rad s]")
            if j == 0:
                a.set_ylabel("total variation of u [N m]")
    ax[0, 0].legend(fontsize=6, loc="best")
    fig.suptitle(f"Noise: sigma_q = {sq:g} rad, sigma_qd = {facts['target']['noise_qd']:g} "
                 f"rad/s, mean over {grid['seeds']} seeds (labels: tau [s] or L [rad/s3])")
    plots.save(fig, os.path.join(out, "noise.png"))
