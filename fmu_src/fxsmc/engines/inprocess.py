"""The in-process closed loop: the sampled controller against the RK4 plant.

This is the reference ("model in the loop") for every FMU engine. It runs the loop exactly
as a Gauss-Seidel co-simulation master runs the FMUs: at t_k = k*h the controller sees the
plant's and the reference's samples and the u the plant applied over the last period; then
the plant integrates [t_k, t_k + h] with the controller's u held. Like an FMU, the plant and
the reference produce their next samples at the end of their step, at t_k + h as computed in
floating point (which is not always the same double as (k+1)*h): so the FMU engines can
reproduce this loop bit for bit.
"""
import numpy as np

from fxsmc.engines.trace import COLUMNS, Diverged, INPUT_COLUMNS, steps
from fxsmc.paper.plant import manipulator, reference, sensor
from fxsmc.paper.sampled import SampledController


def run(values, progress=None):
    """Simulate the resolved parameter values; returns a dict of arrays keyed by COLUMNS
    and INPUT_COLUMNS."""
    plant, ref, meter = manipulator(values), reference(values), sensor(values)
    ctrl = SampledController(values)
    h, n_steps = values["step"], steps(values)
    rows = np.empty((n_steps + 1, len(COLUMNS) + len(INPUT_COLUMNS)))
    q, qd = values["q0"], values["qd0"]
    t_sample = 0.0               # when the plant and the reference took their samples
    u_applied = None
    for k in range(n_steps + 1):
        t = k * h
        q_r, qd_r, qdd_r = ref(t_sample)
        qm, qdm = meter.measure(q, qd)          # what the plant's outputs report
        f = plant.f_nominal(qm, qdm)
        s = ctrl.step(t, qm, qdm, q_r, qd_r, qdd_r, f, u_applied)
        rows[k] = (t, qm, qdm, q_r, s.e1, s.e2, s.S, s.u, plant.d(t_sample), s.d_hat,
                   qd_r, qdd_r, f, 0.0 if u_applied is None else u_applied)
        if k == n_steps:
            break
        u_applied = plant.applied(s.u)
        q, qd = plant.advance(q, qd, t, h, u_applied)
        t_sample = t + h
        if not (abs(q) < 1e12 and abs(qd) < 1e12):
            raise Diverged(f"the closed loop diverged at t = {t + h:g} s (|q| = {abs(q):.3g})")
        if progress is not None and k % 1000 == 0:
            progress(k, n_steps)
    return {c: rows[:, i] for i, c in enumerate(COLUMNS + INPUT_COLUMNS)}
