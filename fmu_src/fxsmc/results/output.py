"""The three files of a run: trace.csv, metrics.json, plot.png — written whole or not at all."""
import json
import os

from fxsmc.results import metrics, plots, traces
from fxsmc.engines.trace import COLUMNS


def write(out_dir, trace, values, title=""):
    """Compute the metrics and write DIR/trace.csv, metrics.json, plot.png; returns metrics.

    Each file is written under a temporary name and renamed, so an interrupted run never
    leaves a half-written file behind."""
    m = metrics.compute(trace, values["sigma"])
    os.makedirs(out_dir, exist_ok=True)
    final = {n: os.path.join(out_dir, n) for n in ("trace.csv", "metrics.json", "plot.png")}
    tmp = {n: os.path.join(out_dir, f".{n}.partial{os.path.splitext(n)[1]}") for n in final}
    try:
        traces.write_csv(tmp["trace.csv"], trace, COLUMNS)
        with open(tmp["metrics.json"], "w") as fh:
            json.dump(m, fh, indent=2)
            fh.write("\n")
        plots.trace_figure(tmp["plot.png"], trace, title)
        for n in final:
            os.replace(tmp[n], final[n])
    finally:
        for p in tmp.values():
            if os.path.exists(p):
                os.remove(p)
    return m
