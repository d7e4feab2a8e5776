"""The two-link arm's guarantees and campaign (docs/two-link-arm.md): Theorem 3.6 per joint
with the lumped disturbance each joint's observer faces, per-joint campaign rows for
`fxsmc sweep --ssp TwoLinkArm.ssp`, and the sweep's summary (settling time against the
initial error, per joint and payload).

Each joint j runs the double integrator of (2.2) with f = 0 and input gain 1, x2' = v_j +
delta_j, where, with the torque block's model M^, C^, G^, B^ against the arm's M, C, G, B,

    delta = M(q)^-1 (d + (M^ - M)(q) v + (C^ - C)(q, q') q' + (G^ - G)(q) + (B^ - B) q').

With the model exact, delta = M(q)^-1 d: bounded by the disturbances' bounds through the
largest |(M^-1)_jk| over q2 (M depends on q2 only). With a payload mismatch delta also holds
(M^ - M) v, the command itself, and the mismatched Coriolis and friction terms, which grow
with q': no bound holds before the motion is known, so Theorem 3.6's assumption (a known
sup|d - d_hat| that gamma*k2 dominates) holds only on the region where |v| and |q'| stay
below the bounds one assumes (`lumped_disturbance_bound`'s v_max, qd_max).
"""
import math

from fxsmc.arm.dynamics import Links, M
from fxsmc.arm.plant import disturbance
from fxsmc.fmi import systems
from fxsmc.fmi.systems import JOINTS, TWO_LINK_ARM
from fxsmc.paper import bounds
from fxsmc.results import metrics, output

GRID = 3600           # q2 over [0, 2 pi): the sup of |(M^-1)_jk| on a 0.1 degree grid


def _component(values, name):
    rows = TWO_LINK_ARM.components[name].rows
    return systems.component_values(values, name, [p.name for p in rows])


def inverse_inertia_sup(links):
    """((sup|M^-1_11|, sup|M^-1_12|), (sup|M^-1_21|, sup|M^-1_22|)) over q2 (grid)."""
    sup = [[0.0, 0.0], [0.0, 0.0]]
    for i in range(GRID):
        m11, m12, m22 = M(links, 2.0 * math.pi * i / GRID)
        det = m11 * m22 - m12 * m12
        for r, c, x in ((0, 0, m22), (0, 1, -m12), (1, 0, -m12), (1, 1, m11)):
            sup[r][c] = max(sup[r][c], abs(x / det))
    return sup


def lumped_disturbance_bound(values, v_max=None, qd_max=None):
    """{joint: (bound, how it was obtained)} of sup|delta_j| (module docstring). Where the
    torque block's model differs from the arm's, the bound needs v_max (sup|v|, both joints)
    and qd_max (sup|q'|); without them it is None: not known before the motion."""
    arm, torque = _component(values, "arm"), _component(values, "torque")
    true, model = Links.of(arm), Links.of(torque, "_nominal")
    d_max = [disturbance(arm, j).bound() for j in JOINTS]
    inv = inverse_inertia_sup(true)
    exact = true == model
    out = {}
    for r, j in enumerate(JOINTS):
        base = inv[r][0] * d_max[0] + inv[r][1] * d_max[1]
        if exact:
            out[j] = (base, f"M(q)^-1 d, the torque block's model exact: "
                            f"sup|(M^-1)_{j}1| sup|d1| + sup|(M^-1)_{j}2| sup|d2| = "
                            f"{inv[r][0]:.4g} x {d_max[0]:g} + {inv[r][1]:.4g} x {d_max[1]:g}")
            continue
        if v_max is None or qd_max is None:
            out[j] = (None, "the torque block's model differs from the arm's: delta holds "
                            "(M^ - M) v and the mismatched Coriolis and friction terms, "
                            "bounded only for an assumed sup|v| and sup|q'|")
            continue
        out[j] = (base + inv[r][0] * _mismatch(true, model, 0, v_max, qd_max)
                  + inv[r][1] * _mismatch(true, model, 1, v_max, qd_max),
                  f"M(q)^-1 (d + mismatch) for |v| <= {v_max:g} rad/s2, |q'| <= {qd_max:g} "
                  "rad/s")
    return out


def _mismatch(true, model, row, v_max, qd_max):
    """A bound on |((M^ - M) v + (C^ - C) q' + (G^ - G) + (B^ - B) q')_row| for |v_k| <=
    v_max, |q'_k| <= qd_max, every q: each term's largest coefficient."""
    # Each entry of M is a constant plus a coefficient times cos q2: the difference of the
    # two models' entries is at most the sum of the differences of both.
    def entries(p):
        return [(p.m1 * p.lc1 ** 2 + p.m2 * (p.l1 ** 2 + p.lc2 ** 2) + p.I1 + p.I2,
                 2.0 * p.m2 * p.l1 * p.lc2),
                (p.m2 * p.lc2 ** 2 + p.I2, p.m2 * p.l1 * p.lc2),
                (p.m2 * p.lc2 ** 2 + p.I2, 0.0)]
    (a11, c11), (a12, c12), (a22, c22) = [
        (abs(x - y), abs(u - w)) for (x, u), (y, w) in zip(entries(model), entries(true))]
    dM = ((a11 + c11, a12 + c12), (a12 + c12, a22 + c22))[row]
    dh = abs(model.m2 * model.l1 * model.lc2 - true.m2 * true.l1 * true.lc2)
    # (C q')_1 = h (2 q1' q2' + q2'^2), (C q')_2 = -h q1'^2, h = -m2 l1 lc2 sin q2
    coriolis = dh * (3.0 if row == 0 else 1.0) * qd_max ** 2
    g1 = abs((model.m1 * model.lc1 + model.m2 * model.l1) * model.g
             - (true.m1 * true.lc1 + true.m2 * true.l1) * true.g)
    g2 = abs(model.m2 * model.lc2 * model.g - true.m2 * true.lc2 * true.g)
    gravity = (g1 + g2) if row == 0 else g2
    friction = abs((model.b1, model.b2)[row] - (true.b1, true.b2)[row]) * qd_max
    return (dM[0] + dM[1]) * v_max + coriolis + gravity + friction


def joint_bounds(values, d_tilde_max=None, v_max=None, qd_max=None):
    """[(joint, lumped disturbance bound and its reason, Theorem 3.6's bounds of that
    joint's controller)] for the arm's resolved values. The reaching condition's
    sup|d - d_hat| is `d_tilde_max` if given, else the observer's guarantee alpha*sigma_obs
    (Theorem 3.5, after T_obs: it presumes the lumped disturbance satisfies that theorem's
    assumptions, which lumped_disturbance_bound states), else (no observer) the lumped
    disturbance's bound."""
    lumped = lumped_disturbance_bound(values, v_max, qd_max)
    out = []
    for j in JOINTS:
        ctrl = _component(values, f"controller{j}")
        ctrl["m"] = 1.0                     # the joint's input gain is 1: delta is d/m, m = 1
        bound, why = lumped[j]
        d_max = bound if bound is not None else math.inf
        out.append((j, bound, why, bounds.compute(ctrl, d_max, d_tilde_max)))
    return out


# -- the campaign ----------------------------------------------------------------------------
METRIC_COLUMNS = [f"{c}_{j}" for j in JOINTS for c in
                  ("IAE", "ISE", "peak_u", "u_total_variation")
                  + tuple(f"settling_{b:g}" for b in metrics.BANDS) + ("reach_time_S",)]


def metric_row(trace, values):
    """One campaign row of per-joint metrics (METRIC_COLUMNS) of an arm run."""
    m = output.system_metrics(trace, values)
    row = {}
    for j in JOINTS:
        x = m[f"joint{j}"]
        row.update({f"{k}_{j}": x[k] for k in ("IAE", "ISE", "peak_u", "u_total_variation",
                                                "reach_time_S")})
        row.update({f"settling_{b}_{j}": x["settling_time"][b] for b in x["settling_time"]})
    if not all(math.isfinite(row[f"IAE_{j}"]) for j in JOINTS):
        raise ArithmeticError("a metric is not finite")
    return row


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def summary(out, rows, varies, title, engine, seconds=None, band="0.001"):
    """DIR/summary.md and DIR/settling.png of an arm sweep: per joint, the settling time
    into |e1| <= band (and the largest reach time of |S| <= sigma) against each numeric
    varied value, one column per value of the others; `seconds`: the campaign's wall time,
    for runs/s. Returns {joint: largest settling time of the ok runs (None: some never
    settled)}."""
    import os
    from collections import defaultdict
    from fxsmc.results import plots
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    lines = [f"# {title}\n", f"{len(rows)} runs: {len(ok)} ok, {len(failed)} failed; "
             f"engine {engine}" + (f"; {len(rows) / seconds:.2f} runs/s ({seconds:.1f} s)"
                                   if seconds else "") + ".\n"]
    for r in failed[:5]:
        lines.append(f"- failed: {', '.join(f'{v.name} = {r[v.name]}' for v in varies)}: "
                     f"{r['error']}")
    if failed:
        lines.append("")
    numeric = [v for v in varies if v.values and all(isinstance(x, float) for x in v.values)]
    x_var = max(numeric, key=lambda v: len(v.values)) if numeric else None
    others = [v for v in varies if v is not x_var]
    worst = {}
    plt = plots.pyplot("settling.png")
    fig, ax = plt.subplots(1, len(JOINTS), figsize=(11, 4), squeeze=False)
    for col, j in enumerate(JOINTS):
        key = f"settling_{band}_{j}"
        times = [_num(r[key]) for r in ok]
        worst[j] = None if any(math.isnan(t) for t in times) or failed else max(times,
                                                                                 default=None)
        if x_var is None:
            continue
        groups = defaultdict(dict)
        for r in ok:
            label = ", ".join(f"{v.name} = {r[v.name]}" for v in others) or "all"
            groups[label][_num(r[x_var.name])] = (_num(r[key]), _num(r[f"reach_time_S_{j}"]))
        lines.append(f"## joint {j}: settling time into |e1| <= {band} rad [s] against "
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
        ax[0, col].set_title(f"joint {j}")
        ax[0, col].grid(True, alpha=0.3)
        ax[0, col].legend(fontsize=7)
    plots.save(fig, os.path.join(out, "settling.png"), dpi=100)
    lines.append("![settling time against the varied initial error](settling.png)\n")
    lines.append("Largest settling time per joint: " + ", ".join(
        f"joint {j}: {'some run never settled' if t is None else f'{t:.3f} s'}"
        for j, t in worst.items()) + ".\n")
    with open(os.path.join(out, "summary.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return worst
