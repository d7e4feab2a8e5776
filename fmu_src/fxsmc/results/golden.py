"""Golden traces: one reference trace per scenario, decimated, with its options file.

Written by `fxsmc golden --out tests/reference`; the tests compare every engine against them.
The options file follows the FMI cross-check style (StartTime, StopTime, StepSize, RelTol).
"""
import os

import numpy as np

from fxsmc import scenarios
from fxsmc.engines import inprocess as simulate
from fxsmc.engines.trace import COLUMNS
from fxsmc.results import traces

EVERY = 10      # keep every 10th control step (10 ms): ~1000 rows a scenario


def decimate(trace, every=EVERY):
    return {c: x[::every] for c, x in trace.items()}


def write(out, every=EVERY, log=print):
    os.makedirs(out, exist_ok=True)
    for name in scenarios.SCENARIOS:
        v = scenarios.values(name)
        log(f"golden: {name}")
        tr = decimate(simulate.run(v), every)
        traces.write_csv(os.path.join(out, f"{name}.csv"), tr, COLUMNS)
        with open(os.path.join(out, f"{name}_ref.opt"), "w") as fh:
            fh.write(f"StartTime, 0.0\nStopTime, {v['stop']!r}\nStepSize, {v['step']!r}\n"
                     "RelTol, 1e-9\n")


def max_deviation(trace, ref, signals):
    """{signal: (max |x - x_ref| / (1 + |x_ref|), time of it)} at the reference's times."""
    idx = np.searchsorted(trace["time"], ref["time"])
    if np.any(idx >= len(trace["time"])) or not np.allclose(trace["time"][idx], ref["time"],
                                                            rtol=0, atol=1e-9):
        raise ValueError("the trace does not contain the reference's time points")
    out = {}
    for s in signals:
        dev = np.abs(trace[s][idx] - ref[s]) / (1.0 + np.abs(ref[s]))
        i = int(np.argmax(dev))
        out[s] = (float(dev[i]), float(ref["time"][i]))
    return out
