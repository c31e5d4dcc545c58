"""Poincare shooting: closed-form orbit, agreement with collocation, failure statuses."""

import numpy as np
import pytest
from reference_systems import circle

from workbench import collocation as C
from workbench import shooting as S
from workbench import simulation as sim
from workbench.models import gritli

SEC = S.Section((0.0, 1.0), 0.0, 1)   # y = 0 crossed upwards


def test_closed_form_period_and_multipliers():
    m, ref = circle()
    r = S.poincare_orbit(m, [1.1, 0.0], ref["T"] * 0.95, {}, SEC)   # damped Newton
    assert r.success
    assert r.period == pytest.approx(ref["T"], rel=1e-9)
    assert abs(C.nontrivial(r.multipliers)[0] - ref["mu"]) < 1e-8
    np.testing.assert_allclose(r.x0, [1.0, 0.0], atol=1e-9)


def test_equilibrium_and_wrong_direction_are_reported():
    m, ref = circle()
    assert S.poincare_orbit(m, [1e-12, 0.0], 1.0, {}, SEC).status == "equilibrium"
    r = S.poincare_orbit(m, [-1.0, 0.0], ref["T"], {}, SEC)   # crosses y = 0 downwards
    assert r.status == "wrong_direction"


def test_agrees_with_collocation_on_the_gritli_cycle():
    m = gritli.closed_loop()
    v = m.param_values({"k4": 27.25})
    sec = S.Section((0, 0, 1, 0), 0.0, -1)
    # 150 s = 5 time constants (|mu| = 0.979): a guess from 40 s lies half-way between the
    # cycle and the equilibrium, and Newton finds the equilibrium (reported as such)
    s = sim.simulate(m, gritli.reference_ic(v), np.linspace(0, 150, 150001), v)
    xg, Tg = S.guess_from_trajectory(s.t, s.x, sec)
    sh = S.poincare_orbit(m, xg, Tg, v, sec, options=S.ShootingOptions(tol=3e-13,
                                                                       integrator_tol=1e-14))
    o = C.solve_orbit(m, (sh.t, sh.x, sh.period), v,
                      options=C.CollocationOptions(ntst=40, degree=4, adapt=1))
    assert sh.success and o.success
    assert o.period == pytest.approx(sh.period, rel=1e-9)
    assert np.rad2deg(o.extreme(0)[1]) == pytest.approx(np.rad2deg(sh.x0[0]), abs=1e-6)
    np.testing.assert_allclose(np.sort(np.abs(o.multipliers)), np.sort(np.abs(sh.multipliers)),
                               atol=1e-6)


def test_limits_end_shooting_with_a_status_and_the_best_iterate():
    m, ref = circle()
    r = S.poincare_orbit(m, [1.5, 0.0], ref["T"] * 0.9, {}, SEC,
                         options=S.ShootingOptions(max_time=1e-9))
    assert r.status == "not_converged" and "max_time" in r.message
    r = S.poincare_orbit(m, [1.5, 0.0], ref["T"] * 0.9, {}, SEC,
                         options=S.ShootingOptions(period_range=1.0001))
    assert r.status == "not_converged" and "return time left" in r.message
    np.testing.assert_allclose(r.x0, [1.5, 0.0])     # the best iterate: the start
