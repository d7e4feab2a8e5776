"""Xi, Phi and their gains against closed forms, continuity and finite differences."""
import math

import pytest

from fxsmc.paper.functions import InvalidConstant, Phi, phi_gains, Xi, xi_gains


def test_xi_gains_closed_form():
    k1, k2 = xi_gains(2.5)
    d = 2 * math.sin(2) - math.sin(1) ** 2
    assert k1 == pytest.approx(1.4 * 2.5 / d, rel=1e-15)
    assert k1 / 2.5 == pytest.approx(1.26067, abs=1e-5)
    assert k2 / 2.5 == pytest.approx(0.053677, abs=1e-6)
    # the two conditions (3.2) is solved from: Xi and Xi' continuous at |y| = 1
    assert k1 * math.sin(1) ** 2 + 2 * k2 == pytest.approx(2.5, rel=1e-14)
    assert 2 * k1 * math.sin(1) * math.cos(1) + k2 == pytest.approx(1.2 * 2.5, rel=1e-14)
    assert k1 > 2.5 > k2 > 0                                          # (3.3)


@pytest.mark.parametrize("sigma", [0.05, 0.3, 0.5, 0.7, 0.95])
def test_phi_gains_solve_316_and_are_negative(sigma):
    k1, _ = xi_gains(4.0)
    k4, k5 = phi_gains(sigma, k1)
    assert k5 * sigma * (k4 - sigma) == pytest.approx(k1 * math.sin(sigma) ** 2, rel=1e-12)
    assert k4 * k5 - 2 * k5 * sigma == pytest.approx(k1 * math.sin(2 * sigma), rel=1e-12)
    assert k4 < 0 and k5 < 0                                          # paper-notes: both < 0


def test_phi_gains_at_half():
    k1, _ = xi_gains(1.0)
    k4, k5 = phi_gains(0.5, k1)
    assert k4 == pytest.approx(-0.10206, abs=1e-5)
    assert k5 / k1 == pytest.approx(-0.76355, abs=1e-5)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_invalid_k3(bad):
    with pytest.raises(InvalidConstant, match="k3"):
        Xi(bad)


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.2, 1.5, math.nan])
def test_invalid_sigma(bad):
    with pytest.raises(InvalidConstant, match="sigma"):
        Phi(bad, 2.5)


@pytest.mark.parametrize("sigma,k3", [(0.5, 2.5), (0.5, 4.0), (0.2, 1.0), (0.9, 7.0)])
def test_phi_and_slope_continuous_at_sigma_and_one(sigma, k3):
    phi = Phi(sigma, k3)
    eps = 1e-10
    for a in (sigma, 1.0):
        assert phi.value(a - eps) == pytest.approx(phi.value(a + eps), abs=1e-8)
        assert phi.slope(a - eps) == pytest.approx(phi.slope(a + eps), abs=1e-8)
    assert phi.value(0.0) == 0.0
    assert all(phi.value(s * sigma) > 0 for s in (0.01, 0.3, 0.7, 0.999))


def _central(fun, y, h=1e-6):
    return (fun(y + h) - fun(y - h)) / (2 * h)


@pytest.mark.parametrize("y", [0.013, 0.21, 0.49, 0.51, 0.77, 0.999 - 1e-3, 1.3, 4.0, 123.0])
def test_slopes_match_finite_differences(y):
    phi, xi = Phi(0.5, 2.5), Xi(2.5)
    assert phi.slope(y) == pytest.approx(_central(phi.value, y), rel=1e-7)
    assert xi.slope(y) == pytest.approx(_central(xi.value, y), rel=1e-7)
    # even functions: the slope is the derivative with respect to |y|
    assert phi.slope(-y) == phi.slope(y)


def test_odd_phi_is_c1_through_zero():
    phi = Phi(0.5, 2.5)
    h = 1e-7
    left = (phi.odd(0.0) - phi.odd(-h)) / h
    right = (phi.odd(h) - phi.odd(0.0)) / h
    assert left == pytest.approx(right, rel=1e-5)
    assert left == pytest.approx(phi.slope(0.0), rel=1e-5)


def test_time_derivative_of_odd_phi_along_a_trajectory():
    """d/dt[sign(e1)Phi(e1)] = Phi'(|e1|)*e2 with e2 = e1' (no extra sign(e1); paper-notes 1)."""
    phi = Phi(0.5, 2.5)

    def e1(t):
        return 1.6 * math.sin(3.0 * t) - 0.2          # crosses 0, ±sigma and ±1

    def e2(t):
        return 4.8 * math.cos(3.0 * t)
    h = 1e-6
    for k in range(1, 200):
        t = 0.0107 * k
        fd = (phi.odd(e1(t + h)) - phi.odd(e1(t - h))) / (2 * h)
        assert fd == pytest.approx(phi.slope(e1(t)) * e2(t), rel=1e-6, abs=1e-6)


def test_power_is_c_pow_where_python_raises():
    """a ** p, with +inf where Python raises (a result too large, 0 ** negative): what the
    C model's pow returns, so both compute the same doubles on the way to a named error."""
    from fxsmc.paper.functions import power
    assert power(1e300, 1.2) == math.inf            # (1e300) ** 1.2 raises OverflowError
    assert power(0.0, -0.5) == math.inf             # 0.0 ** -0.5 raises ZeroDivisionError
    assert power(1e-300, -2.0) == math.inf
    for a, p in ((2.0, 0.5), (1e-300, 3.0), (0.0, 1.5), (math.inf, 1.2), (7.3, -1.2)):
        assert power(a, p) == a ** p
