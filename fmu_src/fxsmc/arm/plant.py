"""The two-link arm as a plant: its dynamics (fxsmc.arm.dynamics) with a disturbance torque
per joint (the single-link plant's choices, fxsmc.paper.plant.Disturbance), an actuator
limit per joint, and seeded measurement noise, integrated by RK4 with tau held over each
step and split at every jump of either disturbance, as fxsmc.paper.plant.Manipulator is."""
import math

from fxsmc.arm.dynamics import Links, acceleration
from fxsmc.paper.plant import Disturbance, Sensor, limit, margin


class TwoLinkArm:
    def __init__(self, links, d1, d2, max_step=1e-3, tau1_max=0.0, tau2_max=0.0):
        self.p = links
        self.d1, self.d2 = d1, d2
        self.max_step = max_step
        self.tau1_max, self.tau2_max = tau1_max, tau2_max
        self.jumps = tuple(sorted(set(d1.jumps) | set(d2.jumps)))

    def applied(self, tau1, tau2):
        """The torques the actuators deliver (after their limits, if any)."""
        return limit(tau1, self.tau1_max), limit(tau2, self.tau2_max)

    def d(self, t):
        """The disturbance torques (d1(t), d2(t))."""
        return self.d1(t), self.d2(t)

    def advance(self, x, t, h, tau1, tau2):
        """The state x = (q1, q2, q1', q2') at t + h from x at t, tau held, each stretch
        between jumps (of d1 or d2) cut into equal RK4 steps no longer than max_step."""
        end = t + h
        eps = margin(end)       # as Manipulator.advance: no ~1e-16 s step at a jump
        cuts = [j for j in self.jumps if t + eps < j < end - eps] + [end]
        a = t
        for c in cuts:
            mid = 0.5 * (a + c)
            d1, d2 = self.d1.piece(mid), self.d2.piece(mid)
            k = max(1, math.ceil((c - a) / self.max_step - 1e-9))
            dt = (c - a) / k
            for i in range(k):
                x = rk4(self.p, x, a + i * dt, dt, tau1, tau2, d1, d2)
            a = c
        return x


def rk4(p, x, t, dt, tau1, tau2, d1, d2):
    """One classical RK4 step of q'' = acceleration(q, q', tau + d(t)), the same
    operations per joint as fxsmc.paper.plant._rk4."""
    q1, q2, qd1, qd2 = x

    def acc(s, x1, x2, v1, v2):
        return acceleration(p, x1, x2, v1, v2, tau1 + d1(s), tau2 + d2(s))
    h2 = 0.5 * dt
    a11, a12 = acc(t, q1, q2, qd1, qd2)
    v21, v22 = qd1 + h2 * a11, qd2 + h2 * a12
    a21, a22 = acc(t + h2, q1 + h2 * qd1, q2 + h2 * qd2, v21, v22)
    v31, v32 = qd1 + h2 * a21, qd2 + h2 * a22
    a31, a32 = acc(t + h2, q1 + h2 * v21, q2 + h2 * v22, v31, v32)
    v41, v42 = qd1 + dt * a31, qd2 + dt * a32
    a41, a42 = acc(t + dt, q1 + dt * v31, q2 + dt * v32, v41, v42)
    return (q1 + dt / 6.0 * (qd1 + 2.0 * v21 + 2.0 * v31 + v41),
            q2 + dt / 6.0 * (qd2 + 2.0 * v22 + 2.0 * v32 + v42),
            qd1 + dt / 6.0 * (a11 + 2.0 * a21 + 2.0 * a31 + a41),
            qd2 + dt / 6.0 * (a12 + 2.0 * a22 + 2.0 * a32 + a42))


def measure(sensor, x):
    """The measured (q1, q2, q1', q2') of the state x: draws in the order q1, q1', q2, q2'
    (the single-link Sensor's per joint)."""
    q1, qd1 = sensor.measure(x[0], x[2])
    q2, qd2 = sensor.measure(x[1], x[3])
    return q1, q2, qd1, qd2


def disturbance(v, joint):
    """Joint `joint`'s disturbance of resolved parameter values."""
    j = str(joint)
    return Disturbance(v["disturbance" + j], v["d_amplitude" + j], v["d_frequency" + j],
                       v["d_scale" + j])


def two_link_arm(v):
    """The arm of resolved parameter values (its arm rows)."""
    return TwoLinkArm(Links.of(v), disturbance(v, 1), disturbance(v, 2), v["arm_max_step"],
                      v["tau1_max"], v["tau2_max"])


def sensor(v):
    """The arm's measurement noise of resolved parameter values."""
    return Sensor(v["arm_noise_q"], v["arm_noise_qd"], v["arm_noise_seed"])


def initial_state(v):
    """(q1, q2, q1', q2') at the start."""
    return v["q1_0"], v["q2_0"], v["qd1_0"], v["qd2_0"]
