"""The computed-torque (inverse dynamics) law: each joint's acceleration command v_i (a
FixedTimeSMC instance's u, with input_gain = 1 and f = 0) turned into joint torques with a
nominal model of the arm (Links of the *_nominal rows, which may differ from the arm's):

    tau = M^(q) v + C^(q, q') q' + G^(q) + B^ q'

With a perfect model the arm's q'' is then v + M(q)^-1 d: each joint is the double
integrator of (2.2) with f = 0, input gain 1 and a lumped disturbance that also holds the
coupling left by any model mismatch, which each joint's observer estimates.

What the arm applied, in acceleration units (for each controller's u_applied):

    v_applied = v + M^(q)^-1 (tau_applied - tau)

of the last step's v, q and tau. With no actuator limit, tau_applied is the very double tau
was, so tau_applied - tau = 0 exactly and v_applied = v bit for bit; the inverse dynamics
M^^-1 (tau_applied - C^ q' - G^ - B^ q') would round differently and feed the observers a
spurious disturbance of the rounding's size, divided by the step."""
from fxsmc.arm.dynamics import B_qd, C_qd, G, Links, M, solve


class ComputedTorque:
    def __init__(self, nominal):
        self.p = nominal

    def tau(self, v1, v2, q1, q2, qd1, qd2):
        """The torques (tau1, tau2) for the acceleration commands v1, v2 at q, q'."""
        p = self.p
        m11, m12, m22 = M(p, q2)
        c1, c2 = C_qd(p, q2, qd1, qd2)
        g1, g2 = G(p, q1, q2)
        f1, f2 = B_qd(p, qd1, qd2)
        return (m11 * v1 + m12 * v2 + c1 + g1 + f1,
                m12 * v1 + m22 * v2 + c2 + g2 + f2)

    def v_applied(self, v1, v2, q2, tau1, tau2, tau1_applied, tau2_applied):
        """(v1_applied, v2_applied): v + M^(q)^-1 (tau_applied - tau), of the step's v, q
        (M^ depends on q2 only) and tau, and the torques the arm applied over it."""
        w1, w2 = solve(M(self.p, q2), tau1_applied - tau1, tau2_applied - tau2)
        return v1 + w1, v2 + w2


def computed_torque(v):
    """The law of resolved parameter values (its torque rows)."""
    return ComputedTorque(Links.of(v, "_nominal"))
