"""`fxsmc study front`: the (IAE, peak |u|, TV(u)) front of every law, noise-free and noisy.

For each law of LAWS, each noise level of NOISE and each pair (U, X) of limits on peak |u|
(PEAK_LIMITS) and TV(u) (TV_LIMITS, None: no limit), one `fxsmc tune` (CMA-ES on Dask, the
law's own search box of its registry entry, fxsmc.parameters.LAWS) for the lowest IAE with
peak |u| <= U and TV(u) <= X on Example 1, case 1. The front at (U, X) is the lowest IAE of
every setting any of the law's tunes at that noise level evaluated inside both limits (all
run the same loop), so a looser limit never shows a worse IAE than a tighter one. Each tune
searches the observer's gains too (OBSERVER_BOX), so each law gets the observer that suits
it: noise-free the paper's observer ((3.21)'s backward difference) with its alpha searched;
noisy the noisy scenario's noise and its observer (Levant's differentiator), alpha and
observer_L searched from the noisy scenario's (alpha = 10, observer_L = 10, the noise
study's recommendation).
Each tune is a folder DIR/<noise>/<law>/u<U>-tv<X>/ (runs.csv, tune.json), so the study
resumes like a tune. Written:

    DIR/front.csv        one row per tune's limits: the front's IAE, peak |u|, TV(u), how
                         many settings were inside, the tune that found the best and its
                         gains (exact); nan and {} when none was inside
    DIR/front-<noise>.png  IAE against TV(u) of the best settings, one curve per law, one
                         panel per peak-|u| limit
    DIR/report.md        the table of settings and where each law wins
    DIR/front_sets.json  the best settings as parameter sets front-<law>-<noise>-u<U>-tv<X>
                         (SET_LIMITS only), in fxsmc.scenarios' format: copy it to
                         fmu_src/fxsmc/front_sets.json to ship them as SSP sets

--quick: a size for the test suite (2 x 2 limits, a 1 s run, 4 evaluations per tune).
"""
import csv
import json
import math
import os
import time

from fxsmc import scenarios
from fxsmc.campaigns import tune
from fxsmc.results import plots

LAWS = ("proposed", "li", "liu", "super-twisting", "generalized-super-twisting")
SCENARIO = "example1-case1"
NOISY = "example1-noisy"
NOISE_ROWS = ("noise_q", "noise_qd", "noise_seed", "observer_L")
NOISE = ("clean", "noisy")
PAPER_PEAK = 138.56607152980953          # the paper's gains' peak |u| and TV(u), case 1
PAPER_TV = 166.69222662740296
PEAK_LIMITS = (50.0, 100.0, PAPER_PEAK, 250.0)
TV_LIMITS = (PAPER_TV, 1000.0, 5000.0, None)
# The observer's gains every law's tunes search besides the law's own box (log space, as
# `fxsmc tune --vary`). Every law takes d_hat (u = (1/b)[-f - d_hat + ...], the
# super-twisting laws included: fxsmc.paper.controllers), so every law's box has them.
#   alpha in [0.1, 1000] 1/s: holds the paper's 10 in the middle of its log range; the top
#     is 1/h: the sampled (3.19) gives E_k = E_(k-1) + h(d - alpha E_(k-1)), deadbeat at
#     alpha h = 1, oscillating beyond and unstable past 2/h. Noise-free alpha moves IAE
#     little (its O(alpha h) sampling error) but TV(u) (the super-twisting law's 1298 at 10,
#     1167 at 37); with noise alpha*E carries the velocity noise into d_hat and u
#     (alpha = 1: the proposed law's TV(u) 1845 against 3801 at 10), the trade the noisy
#     TV limits need.
#   observer_L in [0.1, 1000] rad/s3 (noisy only; noise-free (3.21)'s backward difference is
#     exact and any differentiator only delays E': the noise study's L = 10 costs +3.5 % IAE
#     there): holds the noise study's whole grid (10 ... 1000, its best L = 10 and 30) and two
#     decades below it, where z1's chatter lambda0 L h and its noise are smaller (the TV side
#     that study's grid did not reach); the centre of the log range is the recommended 10.
#   beta (and observer_sigma, observer_k3) are not searched: with xi(0) = x2(0) and
#     E_hat(0) = 0, E_tilde starts at 0 and (3.22) keeps it there (E_hat gains E's exact
#     increment), so beta*Phi(E_tilde) acts on rounding errors only: IAE and TV(u) equal to
#     6 digits for beta from 0.1 to 1000 (tests/test_front.py), a dead dimension.
OBSERVER_BOX = {"clean": ("alpha=0.1:1000",),
                "noisy": ("alpha=0.1:1000", "observer_L=0.1:1000")}
# 400 evaluations per tune as before: the box grows by 1 (clean) or 2 (noisy) dimensions,
# to 4-7 (CMA-ES's population 8-9: 44-50 generations), and each front cell pools the best
# of its law's 16 tunes (6400 evaluations per law and noise level).
BUDGET = 400
PARALLEL = 3                 # tunes at a time: one tune's CMA-ES step leaves workers idle
SEED = 1
# The tunes whose best settings become parameter sets (users start from them).
SET_LIMITS = ((PAPER_PEAK, None), (PAPER_PEAK, PAPER_TV))
QUICK = dict(peaks=(100.0, PAPER_PEAK), tvs=(500.0, None), budget=4, stop=1.0)
FULL = dict(peaks=PEAK_LIMITS, tvs=TV_LIMITS, budget=BUDGET, stop=None)
COLUMNS = ("noise", "law", "max_peak_u", "max_tv", "IAE", "peak_u", "TV", "evaluations",
           "feasible", "tune", "settings")


class FrontError(ValueError):
    """A study that cannot run (one line for the CLI)."""


def limit_text(x):
    return "none" if x is None else f"{x:.4g}"


def tune_name(noise, law, peak, tv):
    return os.path.join(noise, law, f"u{limit_text(peak)}-tv{limit_text(tv)}")


def set_name(law, noise, peak, tv):
    return f"front-{law}-{noise}-u{limit_text(peak)}-tv{limit_text(tv)}"


def noise_values():
    """The noisy scenario's noise and observer, as overrides."""
    v = scenarios.values(NOISY)
    return {k: v[k] for k in NOISE_ROWS}


def problems(size):
    """[(noise, law, peak, tv, Problem)] of the study, in the order they run."""
    out = []
    for noise in NOISE:
        # the noisy scenario's noise and observer under the tune's values: its observer_L
        # is the search's start (searched, so not fixed)
        base = noise_values() if noise == "noisy" else {}
        fixed = {} if size["stop"] is None else {"stop": size["stop"]}
        for law in LAWS:
            for peak in size["peaks"]:
                for tv in size["tvs"]:
                    problem = tune.make_problem(
                        SCENARIO, fixed=dict(fixed, controller=law), objective="IAE",
                        max_peak_u=peak, max_tv=tv, budget=size["budget"], seed=SEED,
                        base=base, also=OBSERVER_BOX[noise])
                    out.append((noise, law, peak, tv, problem))
    return out


def run(out, quick=False, workers=None, scheduler=None, resume=False, engine=None,
        log=print):
    """Run the study into `out`; returns (rows of front.csv, wall time in s)."""
    size = QUICK if quick else FULL
    os.makedirs(out, exist_ok=True)
    t0 = time.perf_counter()
    plan = problems(size)
    from fxsmc.campaigns.campaign import _client
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    with _client(scheduler, workers) as client:
        address = client.scheduler.address
        jobs = [(out, tune_name(noise, law, peak, tv), problem, engine, address, resume)
                for noise, law, peak, tv, problem in plan]
        # Tunes in processes of their own: CMA-ES draws from numpy's global generator, so
        # tunes in threads of one process would draw each other's numbers. Each tune is its
        # own Dask client and folder, its result a pure function of its rows.
        with ProcessPoolExecutor(PARALLEL, mp_context=multiprocessing.get_context("spawn")) \
                as pool:
            points = []
            for i, rows in enumerate(pool.map(_tune_one, jobs)):
                log(f"front {i + 1}/{len(plan)}: {jobs[i][1]}")
                points += _points(plan[i], jobs[i][1], rows)
        results = [_cell(noise, law, peak, tv, problem, points)
                   for noise, law, peak, tv, problem in plan]
    seconds = time.perf_counter() - t0
    write_csv(os.path.join(out, "front.csv"), results)
    for noise in NOISE:
        figure(os.path.join(out, f"front-{noise}.png"), results, noise, size["peaks"])
    sets = front_sets(results, size)
    with open(os.path.join(out, "front_sets.json"), "w") as fh:
        json.dump(sets, fh, indent=1)
        fh.write("\n")
    report(os.path.join(out, "report.md"), results, size, seconds, quick, resume)
    return results, seconds


def _tune_one(job):
    out, name, problem, engine, address, resume = job
    return tune.search(problem, os.path.join(out, name), engine, scheduler=address,
                       resume=resume, label=f"front {name}", log=lambda s: None)


def _points(item, name, rows):
    """Every ok evaluation of a tune as a point (noise, law, metrics, gains)."""
    noise, law, _, _, problem = item
    return [dict(noise=noise, law=law, IAE=float(r["IAE"]), peak_u=float(r["peak_u"]),
                 TV=float(r["u_total_variation"]), settings=tune.varied_of(problem, r),
                 fixed=dict(problem.fixed), tune=name)
            for r in rows if r["status"] == "ok"]


def _cell(noise, law, peak, tv, problem, points):
    """The front at limits (peak, tv) for a law and noise level: the lowest IAE of every
    setting evaluated by any of its tunes (the same loop: the law, the noise, the
    scenario) with peak |u| <= peak and TV(u) <= tv; ties: the first evaluated."""
    mine = [p for p in points if p["noise"] == noise and p["law"] == law]
    inside = [p for p in mine if p["peak_u"] <= peak and (tv is None or p["TV"] <= tv)]
    row = dict(noise=noise, law=law, max_peak_u=peak, max_tv=tv,
               evaluations=problem.budget, feasible=len(inside))
    if not inside:
        return dict(row, IAE=math.nan, peak_u=math.nan, TV=math.nan, settings={}, tune="")
    best = min(inside, key=lambda p: p["IAE"])
    return dict(row, **{k: best[k] for k in ("IAE", "peak_u", "TV", "settings", "fixed",
                                              "tune")})


def write_csv(path, results):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for r in results:
            w.writerow([r["noise"], r["law"], limit_text(r["max_peak_u"]),
                        limit_text(r["max_tv"]), repr(r["IAE"]), repr(r["peak_u"]),
                        repr(r["TV"]), r["evaluations"], r["feasible"], r["tune"],
                        json.dumps({k: float(v) for k, v in r["settings"].items()})])


def _limit(text, known):
    """A limit of front.csv (as limit_text writes it) as the study's own number."""
    return next((x for x in known if limit_text(x) == text), None if text == "none" else
                float(text))


def read_csv(path):
    """front.csv's rows with numbers as floats (limits: the study's own, None for none)."""
    out = []
    peaks = set(PEAK_LIMITS) | set(QUICK["peaks"])
    tvs = set(TV_LIMITS) | set(QUICK["tvs"])
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            out.append(dict(r, max_peak_u=_limit(r["max_peak_u"], peaks),
                            max_tv=_limit(r["max_tv"], tvs),
                            IAE=float(r["IAE"]), peak_u=float(r["peak_u"]), TV=float(r["TV"]),
                            settings=json.loads(r["settings"])))
    return out


def front_sets(results, size):
    """{set name: [description, overrides]} of the best settings of SET_LIMITS' tunes (those
    of the run's size that match them)."""
    sets = {}
    for r in results:
        if not r["settings"] or not any(
                r["max_peak_u"] == p and r["max_tv"] == x for p, x in SET_LIMITS):
            continue
        overrides = dict(scenarios.overrides(SCENARIO), **{
            k: v for k, v in r["fixed"].items() if k != "stop"})
        overrides.update(r["settings"])         # the searched observer's over the start's
        text = (f"fxsmc study front's best {r['law']} setting, {r['noise']}, peak |u| <= "
                f"{limit_text(r['max_peak_u'])}, TV(u) <= {limit_text(r['max_tv'])}: IAE "
                f"{r['IAE']:.4f}, peak |u| {r['peak_u']:.1f}, TV(u) {r['TV']:.1f}")
        sets[set_name(r["law"], r["noise"], r["max_peak_u"], r["max_tv"])] = [
            text, {k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool)
                       else v) for k, v in overrides.items()}]
    return sets


def figure(path, results, noise, peaks):
    plt = plots.pyplot("the front's figures")
    fig, axes = plt.subplots(1, len(peaks), figsize=(4.2 * len(peaks), 3.8), squeeze=False)
    for ax, peak in zip(axes[0], peaks):
        for i, law in enumerate(LAWS):
            pts = sorted((r["TV"], r["IAE"]) for r in results
                         if r["noise"] == noise and r["law"] == law and
                         r["max_peak_u"] == peak and math.isfinite(r["IAE"]))
            if pts:     # Liu's law is Li's under other names: dashed, open, over Li's
                ax.plot(*zip(*pts), "o--" if law == "liu" else "o-", color=f"C{i}",
                        ms=6 if law == "liu" else 4, lw=1, label=law,
                        mfc="none" if law == "liu" else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_minor_formatter(plt.NullFormatter())      # no crowded minor labels
        ax.set_xlabel("TV(u) of the best setting")
        ax.set_ylabel("IAE")
        ax.set_title(f"{noise}: peak |u| <= {peak:.4g}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=7)
    plots.save(fig, path, dpi=100)


def best_law(results, noise, peak, tv):
    cell = [r for r in results if r["noise"] == noise and r["max_peak_u"] == peak
            and r["max_tv"] == tv and math.isfinite(r["IAE"])]
    return min(cell, key=lambda r: r["IAE"]) if cell else None


def report(path, results, size, seconds, quick, resumed=False):
    lines = ["# Study: front (IAE, peak |u|, TV(u)) of every law\n",
             f"{len(results)} tunes of {size['budget']} evaluations "
             f"({'--quick' if quick else 'full size'}), {seconds:.0f} s wall time"
             + (" (--resume: this run's time, not the tunes')" if resumed else "") + ".\n",
             "| noise | peak \\|u\\| <= | TV(u) <= | winner | its IAE | "
             + " | ".join(LAWS) + " |",
             "|---|---|---|---|---|" + "---|" * len(LAWS)]
    for noise in NOISE:
        for peak in size["peaks"]:
            for tv in size["tvs"]:
                win = best_law(results, noise, peak, tv)
                cells = []
                for law in LAWS:
                    r = next(r for r in results if (r["noise"], r["law"], r["max_peak_u"],
                                                    r["max_tv"]) == (noise, law, peak, tv))
                    cells.append(f"{r['IAE']:.4f}" if math.isfinite(r["IAE"]) else "none")
                head = f"| {noise} | {limit_text(peak)} | {limit_text(tv)} | "
                head += f"{win['law']} | {win['IAE']:.4f} |" if win else "- | - |"
                lines.append(head + " " + " | ".join(cells) + " |")
    lines += ["", "## The best settings\n", "| noise | law | peak \\|u\\| <= | TV(u) <= | IAE | "
              "peak \\|u\\| | TV(u) | settings |", "|---|---|---|---|---|---|---|---|"]
    for r in results:
        gains = ", ".join(f"{k} = {v:.4g}" for k, v in r["settings"].items()) or "none feasible"
        lines.append(f"| {r['noise']} | {r['law']} | {limit_text(r['max_peak_u'])} | "
                     f"{limit_text(r['max_tv'])} | {r['IAE']:.4f} | {r['peak_u']:.1f} | "
                     f"{r['TV']:.1f} | {gains} |")
    lines += ["", *(f"![{n}](front-{n}.png)" for n in NOISE), ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
