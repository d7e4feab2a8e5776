"""The parts of `fxsmc app` that need no browser: the display decimation, the sliders'
scales, the parsing of the fields, the SSP the page offers, the command's arguments."""
import io
import zipfile
from contextlib import redirect_stderr

import numpy as np
import pytest

from conftest import require_extras
from fxsmc import cli, extras, parameters, scenarios
from fxsmc.app import controls, loop


def test_decimation_keeps_each_buckets_extremes_and_the_ends():
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 10.0, 10001)
    y = rng.normal(size=t.size)
    y[4321] = 50.0                          # one spike: a stride of 10 would miss it
    td, yd = loop.decimate(t, y, buckets=500)
    assert len(td) <= 2 * 500 + 2 and np.all(np.diff(td) > 0)
    assert (td[0], td[-1]) == (t[0], t[-1]) and yd.max() == 50.0
    size = t.size // 500
    for b in range(500):
        block = y[b * size:(b + 1) * size]
        assert block.min() in yd and block.max() in yd
    assert y[::10].max() < 50.0             # the negative control: plain striding loses it
    short = np.arange(10.0)
    assert loop.decimate(short, short, buckets=500)[1] is short


def test_slider_scales_and_values():
    for name, (low, high) in controls.SPANS.items():
        row = parameters.lookup(name)
        assert row.kind == "real"
        row.check(low), row.check(high)     # every slider position is a valid value
    assert controls.log_scale("lambda1") and controls.log_scale("gamma")
    assert not controls.log_scale("q0") and not controls.log_scale("observer_tau")
    for name, x in (("lambda1", 3.0), ("sigma", 0.5), ("gamma", 0.01), ("q0", -1.0)):
        assert controls.value_of(name, controls.position_of(name, x)) == x
    assert controls.value_of("lambda1", controls.position_of("lambda1", 3.0) + 0.015) == 3.11
    assert controls.position_of("lambda1", 1e6) == 2.0          # clamped into the span
    row = parameters.lookup("lambda1")
    assert [controls.text_of(row, x) for x in (3.0, 0.001, 1e-5, 2.5)] == \
        ["3", "0.001", "1e-05", "2.5"]
    assert controls.text_of(parameters.lookup("observer"), True) == "true"


def test_fields_parse_to_the_tables_values_and_messages():
    values = scenarios.values("example1-case1")
    texts = {p.name: controls.text_of(p, values[p.name]) for p in loop.rows()}
    parsed, errors = loop.parse(texts)
    assert errors == {} and parsed == values
    texts.update(sigma="1.5", k3="fast", controller="pid")
    _, errors = loop.parse(texts)
    assert errors == {"sigma": "sigma = 1.5: must be in (0, 1)",
                      "k3": "k3 = 'fast': not a number",
                      "controller": "controller = 'pid': must be one of proposed, "
                                    "proposed-as-printed, proposed-discontinuous, li, liu, "
                                    "super-twisting, generalized-super-twisting"}


def test_the_metrics_shown_are_every_metric():
    values = scenarios.values("example1-case1")
    from fxsmc import engines
    from fxsmc.results import metrics
    m = metrics.compute(engines.run(values, "inprocess"), values["sigma"])
    texts = loop.metric_texts(m)
    assert list(texts) == [k for k, _ in loop.metric_labels()]
    assert texts["IAE"] == f"{m['IAE']:.6g}" and len(texts) == 4 + len(m["settling_time"]) + 1


@pytest.mark.slow
def test_the_offered_ssp_binds_the_pages_set(tmp_path):
    from fxsmc import engines
    from fxsmc.fmi import ssp
    values = scenarios.values("example1-case1", q0=0.25, gamma=3.0, step=2e-3, stop=5.0)
    packaged = engines.built_ssp().read_bytes()
    for bind, binds in ((True, loop.SET_NAME), (False, ssp.DEFAULT_SET)):
        path = tmp_path / f"bind-{bind}.ssp"
        path.write_bytes(ssp.with_parameter_set(packaged, loop.SET_NAME, values, bind))
        system = ssp.load(path)
        bound = ssp.read_set(system)
        assert bound == ssp.read_set(system, binds)
        assert set(system.parameter_sets) == set(ssp.load(engines.built_ssp())
                                                  .parameter_sets) | {loop.SET_NAME}
        if bind:
            assert (bound["q0"], bound["gamma"], system.step, system.stop) == \
                (0.25, 3.0, 2e-3, 5.0)
        else:                               # negative control: the old binding stays
            assert bound["q0"] == -1.0 and (system.step, system.stop) == (1e-3, 10.0)
    with zipfile.ZipFile(io.BytesIO(packaged)) as z:
        assert f"{loop.SET_NAME}.controller.ssv" not in z.namelist()   # not written into


def _app_without(monkeypatch, refused):
    """(exit code, stderr) of `fxsmc app` with the modules `refused` not installed: not
    found, and failing to import."""
    real, real_find = extras.importlib.import_module, extras.importlib.util.find_spec

    def refuse(name, *a):
        if name.split(".")[0] in refused:
            raise ImportError(name)
        return real(name, *a)

    def not_found(name, *a):
        return None if name.split(".")[0] in refused else real_find(name, *a)
    err = io.StringIO()
    with monkeypatch.context() as m, redirect_stderr(err):
        m.setattr(extras.importlib, "import_module", refuse)
        m.setattr(extras.importlib.util, "find_spec", not_found)
        code = cli.main(["app"])
    return code, err.getvalue()


def test_app_arguments_and_missing_extra(monkeypatch):
    assert _app_without(monkeypatch, {"dash", "plotly"}) == (
        1, "fxsmc: app needs dash, plotly: pip install 'fxsmc[app]'\n")
    # the rest needs the 'app' extra: `fxsmc app` checks it before its arguments
    require_extras("dash", "plotly")
    err = io.StringIO()
    with redirect_stderr(err):
        assert cli.main(["app", "--port", "70000"]) == 2
    assert err.getvalue() == "fxsmc: error: --port 70000: must be in [0, 65535]\n"
    assert _app_without(monkeypatch, {"dash"}) == (
        1, "fxsmc: app needs dash: pip install 'fxsmc[app]'\n")
