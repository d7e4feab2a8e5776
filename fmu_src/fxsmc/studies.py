"""The campaigns' reports: summary.md and plots of any sweep, and the three studies.

fixed-time   |e1(0)| from 1e-2 to 1e4 (both signs) for the proposed law, Li and Liu: the
             reaching time of |S| <= sigma and the settling times against |e1(0)|.
robustness   Monte Carlo over plant mismatch (±30 % on m, b, n), disturbance size, noise
             and control period: IAE, peak |u| and failure rate per controller.
tradeoff     a grid over lambda1, lambda2, k3, gamma: IAE against peak |u| (colour: total
             variation of u), Li's and Liu's points, settings whose theorems hold marked.
"""
import math
import os
from collections import defaultdict

from . import bounds, campaign, scenarios
from .plant import Disturbance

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


def summary(out, rows, varies, title="sweep", engine=None):
    """DIR/summary.md and DIR/metrics.png: counts, failures, metric ranges per value, and
    the engine that ran the campaign."""
    from .plots import plt
    ok = _ok(rows)
    lines = [f"# {title}\n", f"{len(rows)} runs: {len(ok)} ok, {len(rows) - len(ok)} failed.\n"]
    if engine:
        lines.append(f"Engine: {engine}.\n")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        reasons = defaultdict(int)
        for r in failed:
            reasons[r["error"].split(":")[0]] += 1
        lines.append("Failures by reason: " + ", ".join(f"{k} {n}" for k, n in
                                                       sorted(reasons.items())) + "\n")
    lines.append("| metric | min | median | max |\n|---|---|---|---|")
    for m in ("IAE", "ISE", "peak_u", "u_total_variation", "reach_time_S", "settling_0.02"):
        xs = sorted(x for x in (_num(r[m]) for r in ok) if math.isfinite(x))
        if xs:
            lines.append(f"| {m} | {xs[0]:.4g} | {xs[len(xs) // 2]:.4g} | {xs[-1]:.4g} |")
    lines.append("")
    numeric = [v for v in varies if all(math.isfinite(_num(r[v.name])) for r in rows)]
    if numeric:
        fig, ax = plt.subplots(len(numeric), 2, figsize=(9, 2.8 * len(numeric)),
                               squeeze=False)
        for i, v in enumerate(numeric):
            for j, m in enumerate(("IAE", "peak_u")):
                xs = [_num(r[v.name]) for r in ok]
                ax[i, j].plot(xs, [_num(r[m]) for r in ok], ".", ms=4)
                bad = [_num(r[v.name]) for r in failed]
                if bad:
                    ax[i, j].plot(bad, [0.0] * len(bad), "x", color="C3", label="failed")
                    ax[i, j].legend(fontsize=8)
                ax[i, j].set_xlabel(v.name)
                ax[i, j].set_ylabel(m)
                if all(x > 0 for x in xs + bad) and max(xs + bad) / max(min(xs + bad),
                                                                      1e-300) > 100:
                    ax[i, j].set_xscale("log")
                ax[i, j].grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "metrics.png"), dpi=100)
        plt.close(fig)
        lines.append("![metrics against the varied parameters](metrics.png)\n")
    with open(os.path.join(out, "summary.md"), "w") as fh:
        fh.write("\n".join(lines))


# -- the three studies ----------------------------------------------------------------------
def run_study(name, out, workers=None, scheduler=None, engine=None, resume=False):
    spec = STUDIES[name]
    engine = engine or campaign.default_engine()
    varies = [campaign.parse_vary(v) for v in spec["vary"]]
    rows = campaign.execute(out, spec["scenario"], varies, spec["fixed"], spec["samples"],
                            seed=1, engine=engine, workers=workers, scheduler=scheduler,
                            resume=resume, label=name)
    summary(out, rows, varies, f"Study: {name}", engine)
    figure = {"fixed-time": fixed_time_figure, "robustness": robustness_figure,
              "tradeoff": tradeoff_figure}[name]
    return rows, figure(out, rows)


def fixed_time_figure(out, rows):
    from .plots import plt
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
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fixed-time.png"), dpi=110)
    plt.close(fig)
    return facts


def robustness_figure(out, rows):
    from .plots import plt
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
    fig.tight_layout()
    fig.savefig(os.path.join(out, "robustness.png"), dpi=110)
    plt.close(fig)
    return facts


def tradeoff_figure(out, rows):
    from . import metrics as metrics_module, simulate
    from .plots import plt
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
    ax.set_xscale("log")
    ax.set_xlabel("peak |u| [N m]")
    ax.set_ylabel("IAE of e1 [rad s]")
    ax.set_title("Tuning trade-off of the proposed law (grid over λ1, λ2, k3, γ)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tradeoff.png"), dpi=110)
    plt.close(fig)
    best = min(ok, key=lambda r: _num(r["IAE"])) if ok else None
    return {"runs": len(rows), "ok": len(ok), "conditions_hold": sum(held),
            "best_IAE": {k: best[k] for k in ("lambda1", "lambda2", "k3", "gamma", "IAE",
                                              "peak_u")} if best else None,
            **{law: {k: m[k] for k in ("IAE", "peak_u")} for law, m in others.items()}}
