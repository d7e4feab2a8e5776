"""The noise-robust replacements of (3.21)'s E' in the observer (observer_tau: a filtered
derivative; observer_L: Levant's robust exact differentiator): closed forms, a constant
disturbance estimated without noise, the C model equal to the library bit for bit with each
design, the invalid combination, and the smallest configuration of `fxsmc study noise`."""
import math

import pytest

from fxsmc import parameters, scenarios
from fxsmc.campaigns import studies
from fxsmc.paper.observer import LEVANT_LAMBDA0, Observer
from fxsmc.paper.sampled import check_parameters
from fxsmc.parameters import ParameterError
from test_native import FmuError, controller, drive, fmu_parameters, library, random_inputs

ALPHA, BETA, SIGMA, K3 = 10.0, 10.0, 0.5, 4.0


def feed(obs, x2_of_t, times):
    """Drive the observer with f = -alpha*E and u = 0: then xi stays at x2(0) exactly, and
    E = x2 - x2(0) is whatever signal the test chooses. Yields (t, E, d_hat)."""
    x20 = x2_of_t(times[0])
    for t in times:
        x2 = x2_of_t(t)
        E = x2 - x20
        yield t, E, obs.update(t, x2, -ALPHA * E, 0.0)


def test_filtered_derivative_of_a_ramp_is_the_first_order_closed_form():
    """E = c*t: D_k = c*(1 - rho^k), rho = tau/(tau + h); E_tilde stays 0, so
    d_hat = alpha*E + D."""
    c, tau, h = 0.7, 0.02, 1e-3
    rho = tau / (tau + h)
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, tau=tau)
    for k, (t, E, d_hat) in enumerate(feed(obs, lambda t: 0.3 + c * t,
                                           [i * h for i in range(400)])):
        assert obs.E_tilde == 0.0
        assert obs.E_dot == pytest.approx(c * (1.0 - rho ** k), rel=1e-9, abs=1e-12)
        assert d_hat == pytest.approx(ALPHA * E + c * (1.0 - rho ** k), rel=1e-9, abs=1e-12)


def test_filtered_derivative_of_a_step_decays_with_tau():
    """A step of size a in E at sample 1: D_k = a/(tau + h) * rho^(k-1)."""
    a, tau, h = 0.5, 0.01, 1e-3
    rho = tau / (tau + h)
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, tau=tau)
    for k, _ in enumerate(feed(obs, lambda t: a if t > 0.5 * h else 0.0,
                               [i * h for i in range(200)])):
        want = 0.0 if k == 0 else a / (tau + h) * rho ** (k - 1)
        assert obs.E_dot == pytest.approx(want, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("h", [1e-3, 1e-4])
def test_levant_is_exact_on_a_parabola_up_to_its_sampling_accuracy(h):
    """E = p*t^2/2 + c*t (E'' = p <= L): after its finite-time convergence, Levant's z1 equals
    E' = p*t + c up to the discrete accuracy O(L*h): here within 2*lambda0*L*h."""
    p, c, L = 3.0, -0.4, 10.0
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=1.0, L=L)
    worst = 0.0
    n = int(round(4.0 / h))
    for t, _, _ in feed(obs, lambda t: 0.5 * p * t * t + c * t, [i * h for i in range(n)]):
        if t >= 2.0:
            worst = max(worst, abs(obs.E_dot - (p * t + c)))
    assert worst <= 2.0 * LEVANT_LAMBDA0 * L * h
    assert worst > 0.0          # sampled: it chatters, by about lambda0*L*h


@pytest.mark.parametrize("design", [{"tau": 0.02}, {"L": 30.0}, {}], ids=str)
def test_constant_disturbance_estimated_without_noise(design):
    """x2' = b*u + d with d = 0.8 constant, u held over each step (f = 0): xi's Euler step is
    then exact, E_k = E_{k-1} + h*(d - alpha*E_{k-1}) -> d/alpha, and d_hat -> d. Filtered:
    d - d_hat = tau*D' decays exponentially; Levant: exact up to its O(L*h) chatter."""
    d, b, h = 0.8, 2.0, 1e-3
    obs = Observer(ALPHA, BETA, SIGMA, K3, b=b, **design)
    x2, u = 0.4, 0.0
    worst = 0.0
    for k in range(5000):
        t = k * h
        d_hat = obs.update(t, x2, 0.0, u)
        if t >= 4.0:
            worst = max(worst, abs(d - d_hat))
        u = 0.3 * math.sin(5.0 * t)
        x2 += h * (b * u + d)
    bound = 2.0 * LEVANT_LAMBDA0 * design["L"] * h if "L" in design else 1e-9
    assert worst <= bound


def test_both_designs_at_once_are_an_invalid_combination():
    v = scenarios.values("example1-case1", observer_tau=0.01, observer_L=100.0)
    with pytest.raises(ParameterError, match="observer_tau = 0.01 and observer_L = 100.0"):
        check_parameters(v)
    assert parameters.BY_NAME["observer_tau"].default == 0.0
    assert parameters.BY_NAME["observer_L"].default == 0.0


DESIGNS = [{"observer_tau": 0.01}, {"observer_tau": 0.2}, {"observer_L": 50.0},
           {"observer_L": 3000.0}]


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: "-".join(map(str, d.items())))
@pytest.mark.parametrize("law", ["proposed", "li"])
def test_c_equals_the_library_with_each_design(native_fmus, design, law):
    values = scenarios.values("example1-case1", controller=law, **design)
    for connected, seed in ((True, 21), (False, 22)):
        inputs = random_inputs(seed, connected=connected)
        unit = controller(native_fmus, 2, fmu_parameters(values))
        got = drive(unit, inputs)
        unit.free()
        assert got == library(values, inputs)


def test_c_refuses_both_designs(native_fmus):
    unit = controller(native_fmus, 2, init=False)
    unit.set_values({"observer_tau": 0.01, "observer_L": 100.0})
    with pytest.raises(FmuError, match="observer_tau = 0.01 and observer_L = 100"):
        unit.call("exitInitializationMode")
    unit.free()


@pytest.mark.slow  # a Dask LocalCluster
def test_the_noise_studys_smallest_configuration_runs(tmp_path):
    """Two designs x no noise / the target noise, one period, one law, one seed: four runs
    on Dask, no failure, the table, the figure, and Levant's TV(u) well below the paper's
    observer's (the study measures about 7x at 10 ms)."""
    grid = dict(studies.NOISE_GRID, designs=(("paper", {}), ("L=10", {"observer_L": 10.0})),
                levels=((0.0, 0.0), (2e-3, 2e-2)), steps=(1e-2,), laws=("proposed",),
                seeds=1, target=dict(studies.NOISE_GRID["target"], step=1e-2))
    assert len(studies.noise_plan(grid)) == 4
    rows, facts = studies.run_noise(str(tmp_path), workers=1, grid=grid)
    assert len(rows) == 4 and facts["failed"] == 0
    assert all(r["d_error_rms"] != "" for r in rows)
    assert facts["designs"]["paper"]["TV_ratio"] == 1.0
    assert facts["designs"]["L=10"]["TV_ratio"] > 3.0
    assert facts["designs"]["L=10"]["d_error_rms"] < facts["designs"]["paper"]["d_error_rms"]
    for name in ("runs.csv", "summary.md", "noise.md", "noise.png"):
        assert (tmp_path / name).stat().st_size > 0
