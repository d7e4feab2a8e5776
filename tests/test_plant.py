"""The manipulator's RK4 with u held: order of accuracy and steps split at jumps."""
import math

import pytest

from fxsmc.paper.plant import _rk4, Disturbance, Manipulator, Reference


def test_rk4_is_fourth_order():
    d = Disturbance("sine", 0.5, 3.0)
    exact = Manipulator(1.3, 0.7, 2.0, d, max_step=1e-5).advance(0.4, -1.0, 0.0, 1.0, 2.0)
    errs = []
    for hmax in (0.1, 0.05):
        q, qd = Manipulator(1.3, 0.7, 2.0, d, max_step=hmax).advance(0.4, -1.0, 0.0, 1.0, 2.0)
        errs.append(abs(q - exact[0]) + abs(qd - exact[1]))
    assert 12 < errs[0] / errs[1] < 20          # 2^4 = 16


def test_jump_splits_the_step():
    """One step across t = 2 equals the two steps up to and from the jump."""
    p = Manipulator(1.0, 1.0, 1.0, Disturbance("example1"))
    one = p.advance(0.3, 0.2, 1.9995, 1e-3, 1.5)
    a = p.advance(0.3, 0.2, 1.9995, 0.0005, 1.5)
    two = p.advance(*a, 2.0, 0.0005, 1.5)
    assert one == pytest.approx(two, abs=1e-15)
    # and it is as accurate as a fine integration, where one RK4 step that evaluates d at
    # its stage times (smearing the jump) is off by ~1e-4
    fine = Manipulator(1.0, 1.0, 1.0, Disturbance("example1"), max_step=1e-6)
    ref = fine.advance(0.3, 0.2, 1.9995, 1e-3, 1.5)
    assert one == pytest.approx(ref, abs=1e-13)
    d = Disturbance("example1")
    naive = _rk4(0.3, 0.2, 1.9995, 1e-3, 1.5, d, 1.0, 1.0, 1.0)
    assert abs(naive[1] - ref[1]) > 1e-4


def test_disturbance_example1_and_right_continuity():
    d = Disturbance("example1")
    assert d(1.0) == pytest.approx(0.5 * math.cos(1.0))
    assert d(2.0) == pytest.approx(0.5 * math.cos(2.0) + 2.0)
    assert d(5.999) == pytest.approx(0.5 * math.cos(5.999) + 2.0)
    assert d(6.0) == -1.0 and d(100.0) == -1.0


def test_a_jump_a_rounding_ahead_of_a_communication_point_is_on_it():
    """A summed clock (2000 steps of 1 ms) ends a rounding below 2 s: d there is the value
    after the jump, as at 2.0; a jump a real time ahead (1 ns) is not passed yet."""
    d = Disturbance("example1")
    t = 0.0
    for _ in range(2000):
        t += 1e-3
    assert t < 2.0 and d(t) == 0.5 * math.cos(t) + 2.0
    assert d(2.0 - 1e-9) == 0.5 * math.cos(2.0 - 1e-9)


def test_f_nominal_and_reference():
    p = Manipulator(2.0, 0.5, 3.0, Disturbance("none"), m_nominal=1.0, b_viscous_nominal=1.0,
                    n_nominal=1.0)
    assert p.f_nominal(0.5, 2.0) == pytest.approx(-(2.0 + math.sin(0.5)))
    r = Reference("sine", 2.0, 3.0, 0.1, 0.5)
    qr, qdr, qddr = r(0.7)
    assert qr == pytest.approx(0.5 + 2 * math.sin(2.2))
    assert qdr == pytest.approx(6 * math.cos(2.2))
    assert qddr == pytest.approx(-18 * math.sin(2.2))


def test_actuator_limit():
    p = Manipulator(1.0, 1.0, 1.0, Disturbance("none"), u_max=3.0)
    assert p.applied(10.0) == 3.0 and p.applied(-10.0) == -3.0 and p.applied(1.0) == 1.0
