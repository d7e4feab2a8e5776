"""The three files of a run: trace.csv, metrics.json, plot.png — written whole or not at all."""
import io
import json
import os

from fxsmc import extras
from fxsmc.engines.trace import COLUMNS
from fxsmc.results import metrics, plots, traces

FILES = ("trace.csv", "metrics.json", "plot.png")


def trace_csv(trace):
    """trace.csv's text: a header line, one row per control step."""
    buf = io.StringIO()
    traces.write_csv(buf, trace, COLUMNS)
    return buf.getvalue()


def metrics_json(m):
    """metrics.json's text of the metrics `m` (fxsmc.results.metrics.compute)."""
    return json.dumps(m, indent=2) + "\n"


def write(out_dir, trace, values, title="", log=None):
    """Compute the metrics and write DIR/trace.csv, metrics.json, plot.png; returns (metrics,
    the names written). Without matplotlib (the 'plots' extra) plot.png is left out, with one
    line to `log`, and an older plot.png in DIR is removed: it would show another run.

    Each file is written under a temporary name and renamed, so an interrupted run never
    leaves a half-written file behind."""
    m = metrics.compute(trace, values["sigma"])
    names = list(FILES)
    try:
        plots.pyplot("plot.png")
    except extras.MissingExtra as exc:
        names.remove("plot.png")
        (log or (lambda s: None))(f"fxsmc: {exc} (trace.csv and metrics.json are written)")
    os.makedirs(out_dir, exist_ok=True)
    final = {n: os.path.join(out_dir, n) for n in names}
    tmp = {n: os.path.join(out_dir, f".{n}.partial{os.path.splitext(n)[1]}") for n in final}
    try:
        for n, text in (("trace.csv", trace_csv(trace)), ("metrics.json", metrics_json(m))):
            with open(tmp[n], "w") as fh:
                fh.write(text)
        if "plot.png" in tmp:
            plots.trace_figure(tmp["plot.png"], trace, title)
        for n in final:
            os.replace(tmp[n], final[n])
        _remove_stale(out_dir, names)
    finally:
        for p in tmp.values():
            if os.path.exists(p):
                os.remove(p)
    return m, names


def _remove_stale(out_dir, names):
    for n in FILES:
        if n not in names and os.path.exists(os.path.join(out_dir, n)):
            os.remove(os.path.join(out_dir, n))
