"""The toolkit's one scalar root finder (workbench.newton.root_in_bracket, Brent) and the
state-event location of simulate_events that uses it, against closed forms."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

import workbench as wb
from workbench.newton import root_in_bracket
from workbench.simulation import Event, SimOptions, simulate_events


def test_brent_finds_closed_form_roots():
    # the Dottie number cos x = x (known to 16 digits) and sqrt(2) as a root of x^2 - 2
    assert root_in_bracket(lambda x: math.cos(x) - x, 0.0, 1.0, xtol=1e-15) == pytest.approx(
        0.7390851332151607, abs=2e-15)
    assert root_in_bracket(lambda x: x * x - 2, 1.0, 2.0, xtol=1e-15) == pytest.approx(
        math.sqrt(2), abs=2e-15)
    with pytest.raises(ValueError):
        root_in_bracket(lambda x: x * x + 1, -1.0, 1.0, xtol=1e-12)


def _ball():
    y, v, g = ca.SX.sym("y"), ca.SX.sym("v"), ca.SX.sym("g")
    return wb.Model.from_expressions(name="ball", states={"y": y, "v": v},
                                     parameters={"g": (g, 9.81)}, rhs=[v, -g])


def test_event_times_of_a_bouncing_ball_are_the_closed_form():
    """y'' = -g from y = 1 at rest, v -> -e v at y = 0: impacts at t1 = sqrt(2/g) and
    t_{k+1} = t_k + 2 e^k sqrt(2 g) / g; each event state lies on the crossed side."""
    g, e = 9.81, 0.8
    m = _ball()
    t = np.linspace(0.0, 2.0, 201)          # impacts fall inside grid steps
    ev = Event("impact", lambda X: X[:, 0], lambda x, _t: np.array([x[0], -e * x[1]]), -1)
    res = simulate_events(m, [1.0, 0.0], t, {"g": g}, [ev],
                          options=SimOptions(rtol=1e-12, atol=1e-12))
    assert res.status == wb.Status.SUCCESS, res.message
    v1 = math.sqrt(2 * g)
    want = [math.sqrt(2 / g)]
    while want[-1] + 2 * e ** len(want) * v1 / g < t[-1]:
        want.append(want[-1] + 2 * e ** len(want) * v1 / g)
    got = [tk for tk, *_ in res.events]
    assert len(got) == len(want) >= 3
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    for _tk, _name, before, after in res.events:
        assert before[0] <= 0.0 and abs(before[0]) < 1e-9   # on the crossed side, at 0
        assert after[1] > 0                                 # moving up after the reset


def test_the_rk8_tableau_is_dop853s_bit_for_bit():
    """Our DOP853 coefficients (workbench.cas) against scipy's copy: the same doubles,
    and the same step to the last bit on a nonlinear system (a forced pendulum)."""
    from scipy.integrate._ivp import dop853_coefficients as D

    from workbench.cas import DOP853_A, DOP853_B, _fixed_step, rk8_step

    A = np.zeros((12, 12))
    for i, row in enumerate(DOP853_A):
        for j, a in row.items():
            A[i, j] = a
    B = np.zeros(12)
    for j, b in DOP853_B.items():
        B[j] = b
    assert np.array_equal(A, D.A[:12, :12]) and np.array_equal(B, D.B)

    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 2)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[1], -p[0] * ca.sin(x[0]) - p[1] * x[1]
                                                 + u)])

    def scipy_advance(g, xs, dt):          # the formula as it read scipy's tableau
        K: list = []
        for i in range(12):
            K.append(g(xs + dt * sum(D.A[i, j] * K[j] for j in range(i) if D.A[i, j]))
                     if i else g(xs))
        return xs + dt * sum(D.B[i] * K[i] for i in range(12) if D.B[i])

    ours, ref = rk8_step(f, 3), _fixed_step(f, 3, "ref", scipy_advance)
    xs = np.array([2.5, -0.3])
    for k in range(20):
        a = np.array(ours(xs, 0.1 * k, [9.81, 0.2], 0.05)).ravel()
        b = np.array(ref(xs, 0.1 * k, [9.81, 0.2], 0.05)).ravel()
        assert np.array_equal(a, b)
        xs = a
    # and it is 8th order: x' = -x over 1 s in 4 steps is exp(-1) to ~ (1/4)^9 / 9!
    lin = ca.Function("lin", [x, u, p], [-x])
    y = np.array(rk8_step(lin, 4)([1.0, 2.0], 0, [0, 0], 1.0)).ravel()
    np.testing.assert_allclose(y, np.exp(-1) * np.array([1.0, 2.0]), rtol=1e-9, atol=0)
