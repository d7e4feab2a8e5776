"""The controller FMU against your own plant, with fmpy: a scripted co-simulation.

The plant is yours, in plain Python: a mass on a spring and a damper,
    m x'' + c x' + k x = sat(u) + d(t),
with an actuator that saturates at |u| <= U_MAX and a disturbance force d(t) the controller
does not know. FixedTimeSMC-native.fmu (FMI 2.0, compiled C, no Python inside) tracks
x_r(t) = 0.5 sin(t) through its model x'' = f + b u + d/m, with f = -(c x' + k x)/m, b = 1/m.

The one connection that matters is u_applied: the force your plant actually applied over
the last step (after your saturation). The controller's disturbance observer compares the
measured motion with the model driven by that force; fed its own u instead, it would take
the saturation for a disturbance.

Run: python fmpy_own_plant.py   (needs fxsmc, which carries the FMU, and fmpy);
     python fmpy_own_plant.py --no-u-applied feeds the controller its own u instead.
"""
import math
import shutil
import sys

import fxsmc
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

M, C, K = 2.0, 0.8, 5.0         # kg, N.s/m, N/m: your plant
U_MAX = 8.0                     # N: your actuator's limit (reached at the start and at 2 s)
H, STOP = 1e-3, 10.0            # s: communication step, end


def disturbance(t):
    """The force the controller does not know: a step at t = 2 s and a slow wave."""
    return (1.5 if t >= 2.0 else 0.0) + 0.5 * math.sin(2.0 * t)


def reference(t):
    return 0.5 * math.sin(t), 0.5 * math.cos(t), -0.5 * math.sin(t)


def plant_step(x, v, u, t, h):
    """One step of your plant (RK4, u held over the step)."""
    def acc(t, x, v):
        return (u + disturbance(t) - C * v - K * x) / M
    k1x, k1v = v, acc(t, x, v)
    k2x, k2v = v + h / 2 * k1v, acc(t + h / 2, x + h / 2 * k1x, v + h / 2 * k1v)
    k3x, k3v = v + h / 2 * k2v, acc(t + h / 2, x + h / 2 * k2x, v + h / 2 * k2v)
    k4x, k4v = v + h * k3v, acc(t + h, x + h * k3x, v + h * k3v)
    return (x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x),
            v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))


def main(connect_u_applied=True):
    fmu = fxsmc.fmu_path("FixedTimeSMC", "native")
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu)
    ctrl = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                     modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ctrl")
    ctrl.instantiate()
    ctrl.setupExperiment(startTime=0.0, stopTime=STOP)
    ctrl.enterInitializationMode()
    ctrl.setReal([vr["input_gain"]], [1.0 / M])           # b of x'' = f + b u + d
    ctrl.exitInitializationMode()
    inputs = [vr[n] for n in ("q", "qd", "q_ref", "qd_ref", "qdd_ref", "f", "u_applied")]
    outputs = [vr[n] for n in ("u", "e1", "d_hat")]

    x, v, fed_back = 0.0, 0.0, 0.0
    peak_u, worst_e1_late, worst_d_err_late = 0.0, 0.0, 0.0
    for k in range(round(STOP / H)):
        t = k * H
        q_ref, qd_ref, qdd_ref = reference(t)
        f = -(C * v + K * x) / M                          # the dynamics you know
        ctrl.setReal(inputs, [x, v, q_ref, qd_ref, qdd_ref, f, fed_back])
        ctrl.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        u, e1, d_hat = ctrl.getReal(outputs)
        applied = max(-U_MAX, min(U_MAX, u))              # your actuator saturates
        fed_back = applied if connect_u_applied else u    # u_applied of the next step
        peak_u = max(peak_u, abs(u))
        if t >= 5.0:                                      # settled: after the transient
            worst_e1_late = max(worst_e1_late, abs(e1))
            worst_d_err_late = max(worst_d_err_late, abs(d_hat - disturbance(t) / M))
        x, v = plant_step(x, v, applied, t, H)
    ctrl.terminate()
    ctrl.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)
    print(f"final x = {x:.6f} m, reference {reference(STOP)[0]:.6f} m")
    print(f"peak |u| commanded: {peak_u:.2f} N (actuator limit {U_MAX:g} N)")
    print(f"max |e1| over t in [5, 10] s: {worst_e1_late:.3e} m")
    print(f"max |d_hat - d/m| over t in [5, 10] s: {worst_d_err_late:.3e} m/s2")
    return peak_u, worst_e1_late, worst_d_err_late


if __name__ == "__main__":
    main(connect_u_applied="--no-u-applied" not in sys.argv[1:])
