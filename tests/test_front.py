"""`fxsmc study front` (fxsmc.campaigns.front): its --quick run writes its files with sane
content (every law, both noise levels, every pair of limits, each best setting inside its
limits and reproduced by a run of its own), wrong options fail, and the shipped front sets
(fxsmc/front_sets.json, SSP sets front-<law>-<noise>-u<U>-tv<X>) give the numbers they
state."""
import json
import math
import re

import pytest

from conftest import require_extras
from fxsmc import engines, parameters, scenarios
from fxsmc.campaigns import campaign, front, tune
from fxsmc.cli import main
from fxsmc.results import metrics


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    require_extras("matplotlib")
    out = tmp_path_factory.mktemp("front")
    assert main(["study", "front", "--quick", "--out", str(out), "--workers", "2"]) == 0
    return out


def test_quick_front_has_every_law_noise_and_limit(quick):
    rows = front.read_csv(quick / "front.csv")
    cells = {(r["noise"], r["law"], r["max_peak_u"], r["max_tv"]) for r in rows}
    assert cells == {(n, law, p, x) for n in front.NOISE for law in front.LAWS
                     for p in front.QUICK["peaks"] for x in front.QUICK["tvs"]}
    assert len(rows) == len(cells) == 40
    for r in rows:
        assert int(r["evaluations"]) == front.QUICK["budget"]
        if int(r["feasible"]) == 0:
            assert math.isnan(r["IAE"]) and r["settings"] == {}
            continue
        assert 0 < r["IAE"] < 10 and r["peak_u"] <= r["max_peak_u"]
        assert r["max_tv"] is None or r["TV"] <= r["max_tv"]
        observer = {v.partition("=")[0] for v in front.OBSERVER_BOX[r["noise"]]}
        assert set(r["settings"]) == set(tune.LAW_RANGES[r["law"]]) | observer
    assert sum(int(r["feasible"]) > 0 for r in rows) >= 30


def test_a_best_setting_is_reproduced_by_its_own_run(quick):
    rows = front.read_csv(quick / "front.csv")
    r = next(r for r in rows if r["law"] == "super-twisting" and r["noise"] == "noisy"
             and r["settings"])
    assert {"alpha", "observer_L"} <= set(r["settings"])     # its own observer
    v = scenarios.values(front.SCENARIO, stop=front.QUICK["stop"], controller=r["law"],
                         **dict(front.noise_values(), **r["settings"]))
    m = metrics.compute(engines.run(v, "inprocess"), v["sigma"])
    assert (m["IAE"], m["peak_u"], m["u_total_variation"]) == (r["IAE"], r["peak_u"], r["TV"])
    # negative controls: without the noise it is another run, and so it is with the noisy
    # scenario's observer in place of the tuned one
    clean = scenarios.values(front.SCENARIO, stop=front.QUICK["stop"], controller=r["law"],
                             **r["settings"])
    assert metrics.compute(engines.run(clean, "inprocess"), v["sigma"])["IAE"] != r["IAE"]
    gains = {k: x for k, x in r["settings"].items() if k not in ("alpha", "observer_L")}
    stock = scenarios.values(front.SCENARIO, stop=front.QUICK["stop"], controller=r["law"],
                             **front.noise_values(), **gains)
    assert metrics.compute(engines.run(stock, "inprocess"), v["sigma"])["IAE"] != r["IAE"]


@pytest.mark.parametrize("law", front.LAWS)
def test_the_observer_box_has_no_dead_dimension(law):
    """Every law takes d_hat: its u changes with the searched alpha (and observer_L with
    noise); beta, not searched, changes IAE and TV(u) by rounding errors only (E_tilde
    stays 0, front.OBSERVER_BOX)."""
    def run(noise, **kw):
        extra = front.noise_values() if noise == "noisy" else {}
        v = scenarios.values(front.SCENARIO, stop=3.0, controller=law, **dict(extra, **kw))
        trace = engines.run(v, campaign.default_engine())
        return trace["u"], metrics.compute(trace, v["sigma"])
    for noise, box in front.OBSERVER_BOX.items():
        u0, m0 = run(noise)
        for name, (lo, hi) in (tune.parse_range(b) for b in box):
            assert lo < scenarios.values(front.NOISY)[name] < hi     # today's value inside
            assert list(run(noise, **{name: 2 * lo})[0]) != list(u0), (noise, name)
        for beta in (0.1, 1000.0):
            _, m = run(noise, beta=beta, alpha=37.0)
            _, ref = run(noise, alpha=37.0)
            for k in ("IAE", "u_total_variation", "peak_u"):
                assert m[k] == pytest.approx(ref[k], rel=1e-6), (noise, beta, k)
    assert "beta" not in str(front.OBSERVER_BOX)


def test_quick_front_writes_figures_report_and_sets(quick):
    for noise in front.NOISE:
        assert (quick / f"front-{noise}.png").stat().st_size > 10_000
    text = (quick / "report.md").read_text()
    assert all(law in text for law in front.LAWS) and "--quick" in text
    assert re.search(r"40 tunes of 4 evaluations \(--quick\), \d+ s wall time", text)
    sets = json.loads((quick / "front_sets.json").read_text())
    for name, (description, overrides) in sets.items():
        law, noise = overrides["controller"], "noisy" if "noise_q" in overrides else "clean"
        assert name == front.set_name(law, noise, front.PAPER_PEAK, None)
        assert "stop" not in overrides and "IAE " in description
        assert parameters.resolve_single_link(overrides)["controller"] == law
    assert len(sets) >= 8          # most of the 10 (law, noise) tunes at the paper's peak


def test_wrong_options_fail(tmp_path, capsys):
    assert main(["study", "front", "--quick"]) == 2             # no --out
    assert "required: --out" in capsys.readouterr().err
    assert main(["study", "front", "--quick", "--samples", "3", "--out",
                 str(tmp_path)]) == 2
    assert "no --samples" in capsys.readouterr().err
    assert main(["study", "tradeoff", "--quick", "--out", str(tmp_path)]) == 2
    assert "--quick goes with study front" in capsys.readouterr().err


@pytest.mark.parametrize("name", sorted(scenarios.FRONT_SETS))
def test_shipped_front_sets_give_what_they_state(name):
    """Each set's run has the IAE, peak |u| and TV(u) its description states, within its
    limits (the description rounds to 4 and 1 digits)."""
    text, _ = scenarios.FRONT_SETS[name]
    v = scenarios.values(name)
    m = metrics.compute(engines.run(v, campaign.default_engine()), v["sigma"])
    got = re.search(r"IAE ([\d.]+), peak \|u\| ([\d.]+), TV\(u\) ([\d.]+)", text)
    assert f"{m['IAE']:.4f}" == got.group(1) and f"{m['peak_u']:.1f}" == got.group(2)
    assert f"{m['u_total_variation']:.1f}" == got.group(3)
    limit = re.search(r"peak \|u\| <= ([\d.]+), TV\(u\) <= (\w[\w.]*)", text)
    assert m["peak_u"] <= float(limit.group(1)) + 0.05
    if limit.group(2) != "none":
        assert m["u_total_variation"] <= float(limit.group(2)) + 0.05


def test_an_unknown_front_set_is_refused():
    with pytest.raises(ValueError, match="unknown scenario 'front-pid"):
        scenarios.values("front-pid-clean-u138.6-tvnone")
