"""Each law makes the closed loop follow its own reaching law: S' checked by finite
differences of the surface along the plant's true dynamics."""
import math

import pytest

from fxsmc import scenarios
from fxsmc.engines import inprocess as simulate
from fxsmc.paper.controllers import Discontinuous, Li, Liu, Proposed, saturate
from fxsmc.paper.functions import Phi, sig, Xi
from fxsmc.results import metrics

STATES = [(-1.0, -1.0), (-0.3, 0.4), (-0.07, -0.2), (0.2, 0.9), (0.7, -0.5), (1.8, 0.3),
          (-2.5, 1.2)]
QDD_REF, F, B, D, D_HAT = -0.4, -0.8, 0.9, 0.6, 0.25


def surface_rate(law, e1, e2, u, h=1e-7):
    """S' by a central difference along e1' = e2, e2' = f + b*u + d - q̈r (u held)."""
    e2dot = F + B * u + D - QDD_REF

    def surface(s):
        return law(e1 + s * e2, e2 + s * e2dot, QDD_REF, F, B, D_HAT)[1]
    return (surface(h) - surface(-h)) / (2 * h)


@pytest.mark.parametrize("e1,e2", STATES)
def test_proposed_reaching_law(e1, e2):
    law = Proposed(3.0, 3.0, 0.5, 2.5, 1.0)
    u, S = law(e1, e2, QDD_REF, F, B, D_HAT)
    expected = -(1.0 + 3.0) * Phi(0.5, 2.5).odd(S) + (D - D_HAT)
    assert surface_rate(law, e1, e2, u) == pytest.approx(expected, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("e1,e2", STATES)
def test_as_printed_leaves_twice_the_derivative_term_for_negative_e1(e1, e2):
    law = Proposed(3.0, 3.0, 0.5, 2.5, 1.0, as_printed=True)
    phi = Phi(0.5, 2.5)
    u, S = law(e1, e2, QDD_REF, F, B, D_HAT)
    residual = 2 * 3.0 * phi.slope(e1) * e2 if e1 < 0 else 0.0
    expected = -4.0 * phi.odd(S) + (D - D_HAT) + residual
    assert surface_rate(law, e1, e2, u) == pytest.approx(expected, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("e1,e2", STATES)
def test_discontinuous_reaching_law(e1, e2):
    law = Discontinuous(3.0, 3.0, 2.5, 1.0)
    u, S = law(e1, e2, QDD_REF, F, B, D_HAT)
    expected = -4.0 * Xi(2.5).odd(S) + (D - D_HAT)
    assert surface_rate(law, e1, e2, u) == pytest.approx(expected, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("e1,e2", STATES)
def test_li_and_liu_reaching_laws(e1, e2):
    li = Li(5, 4, 3, 2, 0.5, 1.5, 0.6, 1.7, 0.05)
    u, s = li(e1, e2, QDD_REF, F, B, D_HAT)
    expected = -3 * sig(s, 0.6) - 2 * sig(s, 1.7) + (D - D_HAT)
    assert surface_rate(li, e1, e2, u) == pytest.approx(expected, rel=1e-6, abs=1e-6)
    liu = Liu(5, 4, 3, 2, 0.5, 1.5, 0.6, 1.7, 0.05)
    u, s = liu(e1, e2, QDD_REF, F, B, D_HAT)
    expected = -3 * sig(s, 0.6) - 2 * sig(s, 1.7) + (D - D_HAT)
    assert surface_rate(liu, e1, e2, u) == pytest.approx(expected, rel=1e-6, abs=1e-6)


def test_liu_smoothing_is_c1_at_xi():
    f = Liu(5, 5, 5, 5, 0.5, 1.5, 0.5, 1.5, 0.05).f
    for x in (0.05, -0.05):
        assert f.value(x - 1e-12) == pytest.approx(f.value(x + 1e-12), abs=1e-9)
        assert f.slope(x - 1e-12) == pytest.approx(f.slope(x + 1e-12), rel=1e-9)
    assert f.value(0.2) == pytest.approx(math.sqrt(0.2))


def test_saturation():
    assert saturate(12.0, 5.0) == 5.0 and saturate(-12.0, 5.0) == -5.0
    assert saturate(12.0, 0.0) == 12.0


def test_li_reproduces_table_2():
    """Li's row of Table 2 (IAE 0.167, ISE 0.107) within 5 % with the +b*x2 reading."""
    v = scenarios.values("example2-li")
    m = metrics.compute(simulate.run(v), v["sigma"])
    assert m["IAE"] == pytest.approx(0.167, rel=0.05)
    assert m["ISE"] == pytest.approx(0.107, rel=0.05)


def test_u_max_limits_the_command():
    v = scenarios.values("example1-case1", u_max=40.0)
    tr = simulate.run(v)
    assert max(abs(tr["u"])) == pytest.approx(40.0)
