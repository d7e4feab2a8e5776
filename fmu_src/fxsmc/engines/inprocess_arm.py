"""The two-link arm's closed loop in the library: the reference for its FMUs (TwoLinkArm.ssp).

Two references, two sampled controllers (fxsmc.paper.sampled, the FixedTimeSMC FMU's own
step), the computed torque and the arm (fxsmc.arm), stepped as the fmpy master steps the
SSP in Gauss-Seidel order (fxsmc.fmi.systems.TWO_LINK_ARM): at t_k = k*h both controllers
see the arm's and their reference's samples and the acceleration applied over the last
period (u_applied = the torque block's v_applied); the torque block turns their commands
into torques at the sampled q, q'; the arm integrates [t_k, t_k + h] with them held; then
the torque block, given what the arm applied, says what that was in acceleration units for
the next instant (its v_applied depends directly on tau_applied). Samples are taken at
t_k + h as computed in floating point, as the FMUs take them, so that the FMUs reproduce
this loop bit for bit.
"""
import numpy as np

from fxsmc.arm.plant import initial_state, measure, sensor, two_link_arm
from fxsmc.arm.torque import computed_torque
from fxsmc.engines.trace import Diverged, steps
from fxsmc.fmi.systems import JOINTS, TWO_LINK_ARM, component_values, joint_column
from fxsmc.paper.plant import reference
from fxsmc.paper.sampled import SampledController, check_parameters as check_controller


def component(values, name):
    """The plain values of one component of the arm's system (its rows)."""
    rows = TWO_LINK_ARM.components[name].rows
    return component_values(values, name, [p.name for p in rows])


def check_parameters(values):
    """ParameterError unless each controller's law and observer can be made."""
    for i in JOINTS:
        check_controller(component(values, f"controller{i}"))


def run(values, progress=None):
    """Simulate the arm's resolved values (fxsmc.fmi.systems.TWO_LINK_ARM.values); returns
    a dict of arrays keyed by TWO_LINK_ARM.columns."""
    arm_values = component(values, "arm")
    arm, meter = two_link_arm(arm_values), sensor(arm_values)
    torque = computed_torque(component(values, "torque"))
    refs = [reference(component(values, f"reference{i}")) for i in JOINTS]
    ctrls = [SampledController(component(values, f"controller{i}")) for i in JOINTS]
    h, n = values["step"], steps(values)
    columns = TWO_LINK_ARM.columns
    rows = np.empty((n + 1, len(columns)))
    x = initial_state(arm_values)
    t_sample = 0.0               # when the arm and the references took their samples
    v_applied = (0.0, 0.0)       # the torque block's outputs before its first step
    for k in range(n + 1):
        t = k * h
        q1, q2, qd1, qd2 = measure(meter, x)
        q, qd = (q1, q2), (qd1, qd2)
        r = [ref(t_sample) for ref in refs]
        s = [c.step(t, q[j], qd[j], *r[j], 0.0, v_applied[j])
             for j, c in enumerate(ctrls)]
        v1, v2 = s[0].u, s[1].u
        tau1, tau2 = torque.tau(v1, v2, q1, q2, qd1, qd2)
        d = arm.d(t_sample)
        row = {"time": t}
        for j, i in enumerate(JOINTS):
            row.update({joint_column("q", i): q[j], joint_column("qd", i): qd[j],
                        joint_column("q_ref", i): r[j][0], joint_column("e1", i): s[j].e1,
                        joint_column("e2", i): s[j].e2, joint_column("S", i): s[j].S,
                        joint_column("v", i): s[j].u, joint_column("d", i): d[j],
                        joint_column("d_hat", i): s[j].d_hat,
                        joint_column("tau", i): (tau1, tau2)[j]})
        rows[k] = [row[c] for c in columns]
        if k == n:
            break
        applied = arm.applied(tau1, tau2)
        x = arm.advance(x, t, h, *applied)
        v_applied = torque.v_applied(v1, v2, q2, tau1, tau2, *applied)
        t_sample = t + h
        if not all(abs(z) < 1e12 for z in x):
            raise Diverged(f"the closed loop diverged at t = {t + h:g} s "
                           f"(q1, q2 = {x[0]:.3g}, {x[1]:.3g})")
        if progress is not None and k % 1000 == 0:
            progress(k, n)
    return {c: rows[:, i] for i, c in enumerate(columns)}
