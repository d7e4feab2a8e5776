"""The paper's test bench: the single-link manipulator of section 4, its disturbances and
the reference, integrated by RK4 with u held over each step (zero-order hold).

    m q'' + b_v q' + n sin(q) = u + d(t)

In the form (2.2): f = -(b_v q' + n sin q)/m, input gain 1/m, and the lumped disturbance of
(2.2) is d/m (plus any model mismatch, when f is computed with nominal parameters).
"""
import math
import random


def margin(t):
    """How close to a communication point t a jump of d counts as on it: rounding, not time."""
    return 1e-12 * max(1.0, abs(t))


def limit(u, u_max):
    """An actuator's saturation: u clipped to [-u_max, u_max]; u_max = 0 is no limit."""
    if u_max > 0.0:
        return max(-u_max, min(u_max, u))
    return u


class Disturbance:
    """d(t) as smooth pieces between jump times, so that integration can split at jumps."""

    def __init__(self, kind, amplitude=1.0, frequency=1.0, scale=1.0):
        self.kind = kind
        self.amplitude = amplitude
        self.scale = scale
        a, w = amplitude, frequency
        if kind == "none":
            self.jumps, self.pieces = (), (lambda t: 0.0,)
        elif kind == "constant":
            self.jumps, self.pieces = (), (lambda t: a,)
        elif kind == "sine":
            self.jumps, self.pieces = (), (lambda t: a * math.sin(w * t),)
        elif kind == "example1":
            # Example 1: 0.5 cos t for t < 2; 0.5 cos t + 2 for 2 <= t < 6; -1 for t >= 6.
            self.jumps = (2.0, 6.0)
            self.pieces = (lambda t: 0.5 * math.cos(t),
                           lambda t: 0.5 * math.cos(t) + 2.0,
                           lambda t: -1.0)
        else:
            raise ValueError(f"unknown disturbance {kind!r}")
        if scale != 1.0:
            self.pieces = tuple((lambda f: (lambda t: scale * f(t)))(f) for f in self.pieces)

    def piece(self, t):
        """The smooth piece in force at t (right-continuous: a jump belongs to what follows).
        A jump less than margin(t) ahead of t counts as passed: a master whose clock is a
        sum of steps (OMSimulator: 2000 steps of 1 ms end a hair before 2 s) samples the
        jump at the communication point it sits on, as advance integrates it."""
        i = 0
        while i < len(self.jumps) and t >= self.jumps[i] - margin(t):
            i += 1
        return self.pieces[i]

    def __call__(self, t):
        return self.piece(t)(t)

    def bound(self):
        """sup |d(t)| over t >= 0 (for the bounds' conditions)."""
        return abs(self.scale) * {"none": 0.0, "example1": 2.5}.get(self.kind,
                                                                    abs(self.amplitude))


class Sensor:
    """The plant's measured outputs: q and q' plus seeded Gaussian noise (none by default).
    One measurement per sample, q's draw first, so that every engine sees the same noise."""

    def __init__(self, noise_q=0.0, noise_qd=0.0, seed=0):
        self.noise_q, self.noise_qd = noise_q, noise_qd
        self.rng = random.Random(int(seed))

    def measure(self, q, qd):
        if self.noise_q == 0.0 and self.noise_qd == 0.0:
            return q, qd
        return q + self.rng.gauss(0.0, self.noise_q), qd + self.rng.gauss(0.0, self.noise_qd)


class Reference:
    """q_r(t) and its first two derivatives."""

    def __init__(self, kind="sine", amplitude=1.0, frequency=1.0, phase=0.0, offset=0.0):
        if kind not in ("sine", "constant"):
            raise ValueError(f"unknown reference {kind!r}")
        self.sine = kind == "sine"
        self.a, self.w, self.phase, self.offset = amplitude, frequency, phase, offset

    def __call__(self, t):
        """(q_r, q_r', q_r'') at t."""
        if not self.sine:
            return self.offset, 0.0, 0.0
        x = self.w * t + self.phase
        s, c = math.sin(x), math.cos(x)
        return (self.offset + self.a * s, self.a * self.w * c, -self.a * self.w ** 2 * s)


class Manipulator:
    def __init__(self, m, b_viscous, n, disturbance, max_step=1e-3, u_max=0.0,
                 m_nominal=None, b_viscous_nominal=None, n_nominal=None):
        self.m, self.b, self.n = m, b_viscous, n
        self.mn = m if m_nominal is None else m_nominal
        self.bn = b_viscous if b_viscous_nominal is None else b_viscous_nominal
        self.nn = n if n_nominal is None else n_nominal
        self.d = disturbance
        self.max_step = max_step
        self.u_max = u_max

    def f_nominal(self, q, qd):
        """The known part f of (2.2), with the nominal parameters."""
        return -(self.bn * qd + self.nn * math.sin(q)) / self.mn

    def applied(self, u):
        """The u the actuator delivers (after its limit, if any)."""
        return limit(u, self.u_max)

    def advance(self, q, qd, t, h, u):
        """(q, q') at t + h from (q, q') at t, with u held and d split at its jumps.

        Each stretch between jumps is cut into equal RK4 steps no longer than max_step."""
        m, b, n = self.m, self.b, self.n
        end = t + h
        # Jumps that fall inside (t, end), with a margin so that rounding of t never makes a
        # step of ~1e-16 s out of a jump that sits on a communication point.
        eps = margin(end)
        cuts = [j for j in self.d.jumps if t + eps < j < end - eps] + [end]
        a = t
        for c in cuts:
            d = self.d.piece(0.5 * (a + c))
            k = max(1, math.ceil((c - a) / self.max_step - 1e-9))
            dt = (c - a) / k
            for i in range(k):
                s = a + i * dt
                q, qd = _rk4(q, qd, s, dt, u, d, m, b, n)
            a = c
        return q, qd


def _rk4(q, qd, t, dt, u, d, m, b, n):
    """One classical RK4 step of q'' = (u + d(t) - b q' - n sin q)/m."""
    def acc(s, x, v):
        return (u + d(s) - b * v - n * math.sin(x)) / m
    h2 = 0.5 * dt
    a1 = acc(t, q, qd)
    a2 = acc(t + h2, q + h2 * qd, qd + h2 * a1)
    v2 = qd + h2 * a1
    a3 = acc(t + h2, q + h2 * v2, qd + h2 * a2)
    v3 = qd + h2 * a2
    a4 = acc(t + dt, q + dt * v3, qd + dt * a3)
    v4 = qd + dt * a3
    q_new = q + dt / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4)
    qd_new = qd + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return q_new, qd_new


def manipulator(v):
    """The manipulator of resolved parameter values (its plant rows)."""
    return Manipulator(v["m"], v["b_viscous"], v["n"],
                       Disturbance(v["disturbance"], v["d_amplitude"], v["d_frequency"],
                                   v["d_scale"]),
                       v["max_step"], v["actuator_u_max"],
                       v["m_nominal"], v["b_viscous_nominal"], v["n_nominal"])


def sensor(v):
    """The plant's measurement noise of resolved parameter values."""
    return Sensor(v["noise_q"], v["noise_qd"], v["noise_seed"])


def reference(v):
    """The reference of resolved parameter values (its reference rows)."""
    return Reference(v["reference"], v["ref_amplitude"], v["ref_frequency"], v["ref_phase"],
                     v["ref_offset"])
