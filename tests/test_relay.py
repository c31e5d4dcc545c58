"""Two-relay design and exact relay orbits: harmonic balance, python-control, event-driven
simulation, and the saltation-matrix multipliers against a finite-difference Poincare map."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from workbench.core import InputError
from workbench.models import aguilar
from workbench.papers.aguilar import relay as R

V = aguilar.plant().param_values()


@settings(max_examples=60, deadline=None)
@given(st.floats(0.5, 40.0), st.floats(1e-4, 0.1))
def test_design_satisfies_harmonic_balance(omega, A1):
    d = R.design(V, omega, A1)
    N = 4 * (d.c1 + 1j * d.c2) / (np.pi * A1)
    assert abs(1 + d.W * N) < 1e-12                           # (10)
    assert d.quadrant == R.quadrant(d.W)
    # (17) and (23) are the same test
    _, tf = R.plant(V)
    eq17 = d.stability_lhs / omega + d.c1 * d.c2 / (omega * (d.c1 ** 2 + d.c2 ** 2))
    assert (eq17 < 0) == d.df_stable


def test_python_control_finds_the_design_intersection():
    for omega, A1 in ((12.0, 0.005), (20.0, 0.002)):
        d = R.design(V, omega, A1)
        cc = R.df_crosscheck(V, d)
        assert cc["found"] and cc["rel_error_A"] < 1e-4 and cc["rel_error_omega"] < 1e-4


@pytest.fixture(scope="module")
def orbit12():
    d = R.design(V, 12.0, 0.005)
    return d, R.exact_orbit(V, d.c1, d.c2, 12.0, 0.005)


def test_exact_orbit_matches_event_driven_linear_loop(orbit12):
    d, o = orbit12
    assert o.success and not o.sliding and o.transversality > 0
    sim = R.simulate(V, d.c1, d.c2, o.x0 * 1.5, nonlinear=False, t_final=6.0, t_from=3.0)
    assert sim.omega == pytest.approx(o.omega, rel=1e-6)
    assert sim.amplitude == pytest.approx(o.amplitude, rel=1e-5)
    # and the nonlinear pendulum's y follows the same orbit (exact linearisation)
    nl = R.simulate(V, d.c1, d.c2, [3.1, 0.1, 0, 0], nonlinear=True, t_final=8.0)
    assert nl.omega == pytest.approx(o.omega, rel=1e-6)


def _poincare(A, B, c1, c2, x0):
    """First return to {y = 0, y' > 0} by root-finding on the segment formulas."""
    levels = (-c1 - c2, -c1 + c2, c1 + c2, c1 - c2)
    x = x0.copy()
    for k, u in enumerate(levels):
        comp = 1 if k % 2 == 0 else 0                     # end of segment: y' = 0 or y = 0
        f = lambda tau: R._segment(A, B, u, x, tau)[0][comp]  # noqa: E731
        taus = np.linspace(1e-6, 1.0, 2000)
        vals = np.array([f(t) for t in taus])
        i = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][0]
        tau = brentq(f, taus[i], taus[i + 1], xtol=1e-15)
        x = R._segment(A, B, u, x, tau)[0]
    return x


def test_saltation_multipliers_match_finite_difference_poincare_map(orbit12):
    d, o = orbit12
    A, B = o.A, o.B
    base = _poincare(A, B, d.c1, d.c2, o.x0)
    np.testing.assert_allclose(base, o.x0, atol=1e-9)       # a fixed point of the map
    J = np.zeros((3, 3))
    for j in range(3):                                       # coordinates on the section
        e = np.zeros(4)
        e[j + 1] = 1e-7 * max(1.0, abs(o.x0[j + 1]))
        J[:, j] = (_poincare(A, B, d.c1, d.c2, o.x0 + e)[1:]
                   - _poincare(A, B, d.c1, d.c2, o.x0 - e)[1:]) / (2 * e[j + 1])
    mu_fd = np.sort(np.abs(np.linalg.eigvals(J)))
    mu = np.abs(o.multipliers)
    mu_nt = np.sort(np.delete(mu, np.argmin(np.abs(o.multipliers - 1))))
    np.testing.assert_allclose(mu_fd, mu_nt, atol=1e-5)
    # the trivial multiplier (the flow direction) is 1 itself, not only |mu| = 1
    assert np.min(np.abs(o.multipliers - 1)) < 1e-9


def test_failures_are_statuses_not_exceptions():
    d = R.design(V, 1.0, 0.3)                                # Q4 for this W: c1 < 0
    o = R.exact_orbit(V, d.c1, d.c2, 1.0, 0.3)
    assert d.quadrant == "Q4" and d.c1 < 0
    assert o.status in ("not_converged", "structure_mismatch", "invalid")
    with pytest.raises(InputError, match="Omega"):
        R.design(V, -1.0, 0.01)


def test_effort_of_a_sampled_sine_is_its_closed_form():
    from workbench.papers.aguilar.nmpc import effort

    a, w = 0.3, 12.0
    t = np.linspace(0.0, 20 * 2 * np.pi / w, 4001)           # 20 whole periods
    e = effort(t, a * np.sin(w * t[:-1]), 0.0)
    assert e["tau_rms"] == pytest.approx(a / np.sqrt(2), rel=1e-3)
    assert e["tau_peak"] == pytest.approx(a, rel=1e-3)
    assert e["total_variation_per_s"] == pytest.approx(2 * a * w / np.pi, rel=2e-3)


def test_nmpc_on_the_pendulum_reaches_the_prescribed_oscillation():
    """400 Hz NMPC on (1) tracking y_r = A1 sin(Omega t) from the relay experiment's
    state: the frequency is the prescribed one, the amplitude within 5 %, |tau| bounded."""
    from workbench.papers.aguilar.nmpc import OscillationNMPCOptions, track

    o = OscillationNMPCOptions()
    r = track(V, 12.0, 0.005, [3.1, 0.1, 0.0, 0.0], t_final=3.0, t_from=1.5, options=o)
    assert r.success, r.message
    assert r.omega == pytest.approx(12.0, rel=1e-3)
    assert r.amplitude == pytest.approx(0.005, rel=0.05)
    assert np.max(np.abs(r.tau)) <= o.tau_max + 1e-9
    assert r.step_ms.size == r.t.size - 1
