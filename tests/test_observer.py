"""The sampled fixed-time disturbance observer (3.19)-(3.22)."""
import math

import pytest

from fxsmc import scenarios
from fxsmc.engines import inprocess as simulate
from fxsmc.paper import bounds
from fxsmc.paper.observer import Observer
from fxsmc.paper.plant import Disturbance, Manipulator

ALPHA, BETA, SIGMA, K3 = 10.0, 10.0, 0.5, 4.0


def open_loop(obs, plant, times, u=lambda t: 0.3 * math.sin(5 * t)):
    """Drive the observer from a plant sampled at `times`; yields (t, d/m, observer)."""
    q, qd = 0.2, -0.1
    u_prev = 0.0
    for i, t in enumerate(times):
        obs.update(t, qd, plant.f_nominal(q, qd), u_prev)
        yield t, plant.d(t) / plant.m, obs
        if i + 1 < len(times):
            u_prev = u(t)
            q, qd = plant.advance(q, qd, t, times[i + 1] - t, u_prev)


def test_estimate_identity_at_every_sample():
    """d_hat = (E' + alpha*E) - alpha*E_tilde, the algebra behind d - d_hat = alpha*E_tilde."""
    plant = Manipulator(1.0, 1.0, 1.0, Disturbance("sine", 1.0, 2.0))
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, E_hat0=0.3)
    for _, _, o in open_loop(obs, plant, [k * 1e-3 for k in range(2000)]):
        assert o.d_hat == pytest.approx(o.E_dot + ALPHA * o.E - ALPHA * o.E_tilde, abs=1e-9)


def test_error_is_alpha_times_E_tilde():
    """d - d_hat = alpha*E_tilde (Theorem 3.5's identity) up to the O(h) of sampling."""
    plant = Manipulator(2.0, 0.5, 1.5, Disturbance("sine", 1.0, 2.0))
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0 / 2.0, E_hat0=0.8)
    worst = 0.0
    for t, d, o in open_loop(obs, plant, [k * 1e-4 for k in range(20000)]):
        if t > 0:
            worst = max(worst, abs((d - o.d_hat) - ALPHA * o.E_tilde))
    assert worst < 2e-3


@pytest.mark.parametrize("E0", [1.0, 10.0, 100.0, 1e3, 1e4, -1e4])
def test_E_tilde_reaches_sigma_within_T_obs(E0):
    """|E_tilde| <= sigma_obs within T_obs = (5/k3 + 1/k2)/beta, from |E_tilde(0)| = 1..1e4."""
    v = scenarios.values("example1-case1")
    t_obs = {b.name: b for b in bounds.compute(v, 2.5)}["T_obs"].value
    assert t_obs == pytest.approx(0.59075, abs=1e-5)
    plant = Manipulator(1.0, 1.0, 1.0, Disturbance("example1"))
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, E_hat0=-E0)
    reached = None
    for t, _, o in open_loop(obs, plant, [k * 1e-4 for k in range(10000)]):
        if reached is None and abs(o.E_tilde) <= SIGMA:
            reached = t
        if reached is not None:
            assert abs(o.E_tilde) <= SIGMA + 1e-12       # and it stays there
    assert reached is not None and reached <= t_obs


def test_E_tilde_follows_euler_of_323_exactly():
    plant = Manipulator(1.0, 1.0, 1.0, Disturbance("example1"))
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, E_hat0=-3.0)
    h, prev = 1e-3, None
    for _, _, o in open_loop(obs, plant, [k * h for k in range(500)]):
        if prev is not None:
            assert o.E_tilde == pytest.approx(prev - h * BETA * o.phi.odd(prev), abs=1e-12)
        prev = o.E_tilde


def test_variable_steps_use_the_step_actually_taken():
    """Irregular sample times: d_hat still converges to a constant disturbance."""
    plant = Manipulator(1.0, 1.0, 1.0, Disturbance("constant", 0.7))
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0)
    times, t = [], 0.0
    for k in range(3000):
        times.append(t)
        t += (0.4e-3, 1.3e-3, 0.7e-3)[k % 3]
    *_, (tl, d, o) = open_loop(obs, plant, times)
    assert d == 0.7
    assert o.d_hat == pytest.approx(0.7, abs=5e-3)


def test_jump_is_followed_one_sample_late():
    """With xi(0) = x2(0), E_hat(0) = 0 the observer is E' + alpha*E: the jump of d at t = 2
    appears in d_hat at the first sample after it (paper-notes 3)."""
    tr = simulate.run(scenarios.values("example1-case1"))
    k = 2000                                             # t = 2.000 s, the jump instant
    assert tr["time"][k] == pytest.approx(2.0)
    assert tr["d"][k] - tr["d"][k - 1] == pytest.approx(2.0, abs=1e-3)
    assert abs(tr["d_hat"][k] - tr["d"][k - 1]) < 0.02   # still the old value
    assert abs(tr["d_hat"][k + 1] - tr["d"][k + 1]) < 0.02   # caught up one sample later


def test_observer_off_gives_zero_estimate():
    tr = simulate.run(scenarios.values("example1-case1", observer=False, stop=0.5))
    assert not tr["d_hat"].any()
