"""Stability and Hopf tools against closed forms, eigenvalues and a known normal form."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench import stability as S
from workbench.models import gritli
from workbench.models.base import Model, free


def test_faddeev_leverrier_matches_numpy_poly():
    rng = np.random.default_rng(0)
    for n in (2, 3, 4, 6):
        A = rng.normal(size=(n, n))
        np.testing.assert_allclose(S.faddeev_leverrier(A), np.poly(A), rtol=1e-9, atol=1e-10)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.1, 10), st.floats(0.01, 5), st.floats(1e-4, 0.05), st.floats(1, 60),
       st.floats(0.05, 60))
def test_routh_hurwitz_agrees_with_eigenvalues(gamma, k1, k2, k3, k4):
    """Routh array, (75) and (77) against the eigenvalues of (10), random gains."""
    v = gritli.closed_loop().param_values(dict(gamma=gamma, k1=k1, k2=k2, k3=k3, k4=k4))
    J = gritli.matrices(v)["J"]
    lam = np.linalg.eigvals(J)
    margin = np.max(lam.real)
    if abs(margin) < 1e-7 * max(1, np.max(np.abs(lam))):
        return  # on the boundary: the test is not decisive
    stable = margin < 0
    coeffs = gritli.charpoly_74(v)
    np.testing.assert_allclose(coeffs, np.poly(J), rtol=1e-8, atol=1e-8)
    assert S.routh_array(coeffs).stable == stable
    assert S.routh_array(coeffs).sign_changes == int(np.sum(lam.real > 0))
    q = S.quartic_conditions(coeffs)
    assert (all(val > 0 for val in q.values())) == stable           # (75)
    c = gritli.routh_hurwitz_77(v)
    assert (c["C1"] > 0 and c["C2"] > 0) == stable                   # (77), k_i > 0


def test_hurwitz_determinants_vanish_at_hopf_point():
    v = gritli.closed_loop().param_values()
    cf = gritli.hopf_closed_form(v)
    d = S.hurwitz_determinants(gritli.charpoly_74(dict(v, k4=cf["k4_2"])))
    assert abs(d[2]) < 1e-9 * abs(S.hurwitz_determinants(gritli.charpoly_74(v))[2]) + 1e-6


def _planar(coeffs):
    """x' = a x - w y + f2 + f3, y' = w x + a y + g2 + g3 (a the parameter)."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)  # (alpha, omega)
    X, Y = x[0], x[1]
    f2, f3, g2, g3 = coeffs
    mon2 = ca.vertcat(X * X, X * Y, Y * Y)
    mon3 = ca.vertcat(X ** 3, X * X * Y, X * Y * Y, Y ** 3)
    rhs = ca.vertcat(p[0] * X - p[1] * Y + ca.dot(ca.DM(f2), mon2) + ca.dot(ca.DM(f3), mon3),
                     p[1] * X + p[0] * Y + ca.dot(ca.DM(g2), mon2) + ca.dot(ca.DM(g3), mon3))
    params = [free("alpha", 0.0, "", "test", ""), free("omega", 1.3, "", "test", "")]
    return Model("planar", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (), params)


def gh_coefficient(coeffs, w):
    """Guckenheimer-Holmes (3.4.11): r' = a r^3 for the planar normal form above."""
    f2, f3, g2, g3 = coeffs
    fxx, fxy, fyy = 2 * f2[0], f2[1], 2 * f2[2]
    gxx, gxy, gyy = 2 * g2[0], g2[1], 2 * g2[2]
    fxxx, fxyy = 6 * f3[0], 2 * f3[2]
    gxxy, gyyy = 2 * g3[1], 6 * g3[3]
    return ((fxxx + fxyy + gxxy + gyyy) / 16
            + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / (16 * w))


coef = st.lists(st.floats(-1, 1), min_size=3, max_size=3)
coef3 = st.lists(st.floats(-1, 1), min_size=4, max_size=4)


@settings(max_examples=60, deadline=None)
@given(coef, coef3, coef, coef3)
def test_first_lyapunov_matches_guckenheimer_holmes(f2, f3, g2, g3):
    """Kuznetsov's l1 (|q| = 1) equals 2 a / w, a from the planar formula (GH 3.4.11)."""
    coeffs = (f2, f3, g2, g3)
    m = _planar(coeffs)
    w = 1.3
    out = S.first_lyapunov(m, np.zeros(2), np.array([0.0, w]))
    a = gh_coefficient(coeffs, w)
    assert out["omega"] == pytest.approx(w)
    assert out["l1_kuznetsov"] == pytest.approx(2 * a / w, rel=1e-9, abs=1e-12)
    assert out["l1_matcont"] == pytest.approx(2 * a, rel=1e-9, abs=1e-12)


def test_first_lyapunov_is_invariant_under_orthogonal_embedding():
    """Embed a planar Hopf system in 3-D with a stable direction and rotate: l1 unchanged."""
    coeffs = ([0.3, -0.2, 0.5], [-1.0, 0.2, 0.1, -0.4], [0.1, 0.4, -0.3], [0.2, -0.6, 0.3, -0.5])
    planar = _planar(coeffs)
    z = ca.SX.sym("z", 3)
    Q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
    y = ca.mtimes(ca.DM(Q.T), z)          # z = Q y
    fy = ca.substitute(planar.rhs, planar.x, y[:2])
    rhs = ca.mtimes(ca.DM(Q), ca.vertcat(fy, -2.0 * y[2] + y[0] ** 2))
    m = Model("embedded", z, ca.SX.sym("u", 0), planar.p, rhs, ("a", "b", "c"), (),
              list(planar.parameters))
    w = 1.3
    l1_3d = S.first_lyapunov(m, np.zeros(3), np.array([0.0, w]))["l1_kuznetsov"]
    # the y0^2 coupling into the stable direction does not feed back: l1 is the planar one
    assert l1_3d == pytest.approx(2 * gh_coefficient(coeffs, w) / w, rel=1e-9)


def test_hopf_points_of_planar_normal_form():
    """x' = a x - w y - x r^2: Hopf at a = 0, supercritical, omega = w, dmu = 1."""
    m = _planar(([0, 0, 0], [-1, 0, -1, 0], [0, 0, 0], [0, -1, 0, -1]))
    r = S.hurwitz_scan(m, "alpha", np.zeros(2), (-1.0, 0.7), {"omega": 1.3})
    assert len(r.points) == 1
    h = r.points[0]
    assert abs(h.value) < 1e-12 and h.omega == pytest.approx(1.3)
    assert h.dmu == pytest.approx(1.0) and h.criticality == "supercritical"
    assert h.l1_kuznetsov == pytest.approx(-2 / 1.3)


def test_gritli_hopf_general_method_matches_closed_form_and_moves_with_I1():
    m = gritli.closed_loop()
    for I1 in (0.0314, 0.02, 0.06):
        v = m.param_values({"I1": I1})
        cf = gritli.hopf_closed_form(v)
        pts = S.hurwitz_scan(m, "k4", np.zeros(4), (0.05, 60), v).points
        assert [p.value for p in pts] == pytest.approx([cf["k4_1"], cf["k4_2"]], rel=1e-11)
        assert [p.omega for p in pts] == pytest.approx([cf["omega1"], cf["omega2"]],
                                                       rel=1e-11)


def test_eigenvalue_derivative_matches_finite_difference():
    m = gritli.closed_loop()
    v = m.param_values()
    h = S.hurwitz_scan(m, "k4", np.zeros(4), (10, 40), v).points[0]

    def crit(k4):
        lam = np.linalg.eigvals(S.jacobian(m, np.zeros(4), dict(v, k4=k4)))
        return lam[np.argmin(np.abs(lam - 1j * h.omega))].real

    d = 1e-6
    assert h.dmu == pytest.approx((crit(h.value + d) - crit(h.value - d)) / (2 * d), rel=1e-5)
    # and the closed form (88) needs the sign correction of (87)
    tr = gritli.transversality_88(v, h.value, h.omega)
    assert tr["corrected"] == pytest.approx(h.dmu, rel=1e-9)


def test_collision_case_85_86():
    """At k1 on the threshold (83) the two Hopf points merge at k4* of (86)."""
    m = gritli.closed_loop()
    v = m.param_values()
    thr = gritli.hopf_closed_form(v)["k1_threshold"]
    cf = gritli.hopf_closed_form(dict(v, k1=thr + 1e-7))
    star = gritli.hopf_closed_form(dict(v, k1=thr))
    assert star["collision"] and not star["exists"]
    assert cf["k4_1"] == pytest.approx(star["k4_star"], rel=1e-3)
    assert cf["k4_2"] == pytest.approx(star["k4_star"], rel=1e-3)
    assert not gritli.hopf_closed_form(dict(v, k1=thr - 0.1))["exists"]


def test_equilibrium_newton():
    m = gritli.closed_loop()
    r = S.equilibrium(m, [0.01, -0.02, 0.001, 0.0], m.param_values({"k4": 10.0}))
    assert r.success and np.allclose(r.x, 0, atol=1e-12) and r.stable


def test_a_stability_chart_agrees_with_the_jacobian_at_each_point():
    """Gritli's loop over (k3, k4): the chart's max Re equals the eigenvalues of the
    Jacobian evaluated one point at a time, and its boundary is the Hopf curve (84)."""
    from workbench.models import gritli

    m = gritli.closed_loop()
    v = m.param_values()
    k3, k4 = np.linspace(5, 50, 7), np.linspace(1, 40, 9)
    ch = S.stability_chart(m, ("k3", k3), ("k4", k4), v, np.zeros(4))
    for i, j in ((0, 0), (3, 4), (6, 8)):
        J = S.jacobian(m, np.zeros(4), dict(v, k3=k3[i], k4=k4[j]))
        assert ch.max_real[i, j] == pytest.approx(np.linalg.eigvals(J).real.max(), abs=1e-12)
    cf = gritli.hopf_closed_form(dict(v, k3=k3[3]))
    inside = (k4 > cf["k4_1"]) & (k4 < cf["k4_2"])
    assert np.array_equal(ch.stable[3], inside)
