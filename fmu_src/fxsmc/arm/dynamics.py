"""The planar two-link arm with gravity in the plane of motion: Spong, Hutchinson &
Vidyasagar, "Robot Modeling and Control" (Wiley, 2006), section 7.4, the planar elbow
manipulator, with viscous friction added:

    M(q) q'' + C(q, q') q' + G(q) + B q' = tau + d

q1 is link 1's angle from the +x axis, q2 link 2's angle relative to link 1; gravity g acts
along -y. With lc_i the distance from joint i to link i's centre of mass and I_i link i's
inertia about its centre of mass (Spong's d_ij, c_ijk = Christoffel symbols, phi_i):

    M11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2
    M12 = M21 = m2 (lc2^2 + l1 lc2 cos q2) + I2
    M22 = m2 lc2^2 + I2
    h = -m2 l1 lc2 sin q2
    C = [[h q2', h (q1' + q2')], [-h q1', 0]]
    G1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),   G2 = m2 lc2 g cos(q1 + q2)
    B = diag(b1, b2)

M(q) - 2 C(q, q') is skew-symmetric, and G = dV/dq for the potential energy V below
(tests/test_arm_models.py checks both, and M's positive definiteness, by finite
differences). l2 does not enter the dynamics (only through lc2 and I2).

The default parameters (fxsmc.parameters, rows m1 ... g) are uniform slender links,
lc = l/2 and I = m l^2/12, of 1 m and 4 kg, and 0.8 m and 2.5 kg: the size of a light
two-link arm, chosen by us (not taken from a source).

Plain floats and math, one function per formula, so that the C port
(plant/TwoLinkArm/arm.c) performs the same operations in the same order.
"""
import math
from dataclasses import dataclass

FIELDS = ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "b1", "b2", "g")


@dataclass(frozen=True)
class Links:
    """The arm's physical parameters (the rows FIELDS; with suffix "_nominal", the
    computed-torque law's model of them)."""
    m1: float
    m2: float
    l1: float
    l2: float
    lc1: float
    lc2: float
    I1: float
    I2: float
    b1: float
    b2: float
    g: float

    @classmethod
    def of(cls, values, suffix=""):
        """The links of resolved parameter values: the arm's, or suffix "_nominal"."""
        return cls(*(float(values[f + suffix]) for f in FIELDS))


def M(p, q2):
    """The inertia matrix M(q) as (M11, M12, M22); it depends on q2 only."""
    c2 = math.cos(q2)
    m22 = p.m2 * (p.lc2 * p.lc2) + p.I2
    m12 = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.I2
    m11 = (p.m1 * (p.lc1 * p.lc1) + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2
                                             + 2.0 * p.l1 * p.lc2 * c2) + p.I1 + p.I2)
    return m11, m12, m22


def h(p, q2):
    """Spong's h = -m2 l1 lc2 sin q2, the one Christoffel symbol value of C."""
    return -p.m2 * p.l1 * p.lc2 * math.sin(q2)


def C(p, q2, qd1, qd2):
    """The Coriolis and centrifugal matrix C(q, q') as ((C11, C12), (C21, C22))."""
    k = h(p, q2)
    return (k * qd2, k * (qd1 + qd2)), (-k * qd1, 0.0)


def C_qd(p, q2, qd1, qd2):
    """C(q, q') q', the Coriolis and centrifugal torques."""
    (c11, c12), (c21, _) = C(p, q2, qd1, qd2)
    return c11 * qd1 + c12 * qd2, c21 * qd1


def G(p, q1, q2):
    """The gravity torques G(q) = dV/dq."""
    g12 = p.m2 * p.lc2 * p.g * math.cos(q1 + q2)
    return (p.m1 * p.lc1 + p.m2 * p.l1) * p.g * math.cos(q1) + g12, g12


def B_qd(p, qd1, qd2):
    """B q', the viscous friction torques."""
    return p.b1 * qd1, p.b2 * qd2


def solve(m, x1, x2):
    """M^-1 x for M = (M11, M12, M22), by the 2 x 2 inverse (M is positive definite)."""
    m11, m12, m22 = m
    det = m11 * m22 - m12 * m12
    return (m22 * x1 - m12 * x2) / det, (m11 * x2 - m12 * x1) / det


def acceleration(p, q1, q2, qd1, qd2, tau1, tau2):
    """q'' = M(q)^-1 (tau + d - C(q, q') q' - G(q) - B q'), with tau1, tau2 the torques
    and disturbances together."""
    c1, c2 = C_qd(p, q2, qd1, qd2)
    g1, g2 = G(p, q1, q2)
    f1, f2 = B_qd(p, qd1, qd2)
    return solve(M(p, q2), tau1 - c1 - g1 - f1, tau2 - c2 - g2 - f2)


def V(p, q1, q2):
    """The potential energy (G = dV/dq, zero with both links along +x at the joint)."""
    return ((p.m1 * p.lc1 + p.m2 * p.l1) * p.g * math.sin(q1)
            + p.m2 * p.lc2 * p.g * math.sin(q1 + q2))


def energy(p, q1, q2, qd1, qd2):
    """The total energy q'^T M(q) q' / 2 + V(q)."""
    m11, m12, m22 = M(p, q2)
    return 0.5 * (m11 * qd1 * qd1 + 2.0 * m12 * qd1 * qd2 + m22 * qd2 * qd2) + V(p, q1, q2)
