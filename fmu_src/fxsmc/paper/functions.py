"""The paper's shaping functions Xi (3.1) and Phi (3.15) and their gains (3.2), (3.16).

Both functions are even in y; `value(y)` returns Xi(y) / Phi(y) and `slope(y)` their
derivative with respect to |y| (written Xi', Phi' in the docs). The odd terms that the
laws use, sign(y)*Xi(y) and sign(y)*Phi(y), are `odd(y)`; the time derivative of
sign(y)*Phi(y) along y' = v is slope(y)*v, with no sign(y) factor (paper-notes item 1).

Per-step code: plain floats and `math` only.
"""
import math

# Denominator shared by k1 and k2 in (3.2).
_D = 2.0 * math.sin(2.0) - math.sin(1.0) ** 2


class InvalidConstant(ValueError):
    """A shaping-function constant outside its valid range."""


def xi_gains(k3):
    """(3.2): k1, k2 that make Xi and Xi' continuous at |y| = 1, from k3 > 0."""
    if not k3 > 0 or math.isinf(k3):
        raise InvalidConstant(f"k3 = {float(k3)!r}: must be a finite number > 0")
    k1 = 1.4 * k3 / _D
    k2 = (math.sin(2.0) - 1.2 * math.sin(1.0) ** 2) / _D * k3
    return k1, k2


def phi_gains(sigma, k1):
    """(3.16): k4, k5 that make Phi and Phi' continuous at |y| = sigma, 0 < sigma < 1.

    sin^2(sigma) - sigma*sin(2 sigma) < 0 on (0, 1), so both come out negative."""
    if not 0.0 < sigma < 1.0:
        raise InvalidConstant(f"sigma = {float(sigma)!r}: must be in (0, 1)")
    s2 = math.sin(sigma) ** 2
    c = s2 - sigma * math.sin(2.0 * sigma)
    k4 = sigma * (s2 / c + 1.0)
    k5 = k1 * c / sigma ** 2
    return k4, k5


def power(a, p):
    """a ** p for a >= 0, with +inf where the result does not fit a double (Python raises
    OverflowError) or at the pole 0 ** negative (ZeroDivisionError): what C's pow returns,
    so the C model computes the same doubles. The sampled controller checks S, u and d_hat
    and names the one an infinity reaches (fxsmc.paper.sampled)."""
    try:
        return a ** p
    except (OverflowError, ZeroDivisionError):
        return math.inf


def _odd(f, y):
    """sign(y)*f(y), with sign(0) = 0."""
    if y > 0.0:
        return f(y)
    if y < 0.0:
        return -f(y)
    return 0.0


class Xi:
    """Xi (3.1): k1 sin^2|y| + k2(|y| + 1) below |y| = 1, k3 |y|^(6/5) above."""

    def __init__(self, k3):
        self.k3 = float(k3)
        self.k1, self.k2 = xi_gains(self.k3)

    def value(self, y):
        a = abs(y)
        if a < 1.0:
            return self.k1 * math.sin(a) ** 2 + self.k2 * (a + 1.0)
        return self.k3 * power(a, 1.2)

    def slope(self, y):
        """dXi/d|y| (the bracket of (3.13))."""
        a = abs(y)
        if a < 1.0:
            return self.k1 * math.sin(2.0 * a) + self.k2
        return 1.2 * self.k3 * a ** 0.2          # |y| ** 0.2 < 1e62: cannot overflow

    def odd(self, y):
        return _odd(self.value, y)


class Phi:
    """Phi (3.15): Xi with the jump at 0 replaced by a quadratic below |y| = sigma."""

    def __init__(self, sigma, k3):
        self.sigma = float(sigma)
        self.k3 = float(k3)
        self.k1, self.k2 = xi_gains(self.k3)
        self.k4, self.k5 = phi_gains(self.sigma, self.k1)

    def value(self, y):
        a = abs(y)
        s = self.sigma
        if a < s:
            return self.k2 * a * (-a / s ** 2 + 2.0 / s + 1.0) + self.k5 * a * (self.k4 - a)
        if a < 1.0:
            return self.k1 * math.sin(a) ** 2 + self.k2 * (a + 1.0)
        return self.k3 * power(a, 1.2)

    def slope(self, y):
        """dPhi/d|y| (the bracket of (3.26), without its factor e2)."""
        a = abs(y)
        s = self.sigma
        if a < s:
            return (-2.0 * self.k2 / s ** 2 * a + self.k2 * (2.0 / s + 1.0)
                    + self.k4 * self.k5 - 2.0 * self.k5 * a)
        if a < 1.0:
            return self.k1 * math.sin(2.0 * a) + self.k2
        return 1.2 * self.k3 * a ** 0.2

    def odd(self, y):
        return _odd(self.value, y)


def sig(y, p):
    """sig(y)^p = |y|^p sign(y): the power law of the comparison controllers."""
    return math.copysign(power(abs(y), p), y) if y != 0.0 else 0.0
