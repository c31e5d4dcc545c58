"""Models: derivations cross-checked against each other, AD against finite differences,
parameter validation."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.core import InputError
from workbench.models import aguilar, alonso, gritli

floats = st.floats(-2.0, 2.0, allow_nan=False)


def fd_jacobian(model, x, u, p, h=1e-6):
    f0 = model.rhs_numeric(x, u, p)
    J = np.zeros((f0.size, x.size))
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        J[:, i] = (model.rhs_numeric(x + e, u, p) - model.rhs_numeric(x - e, u, p)) / (2 * h)
    return J


@pytest.mark.parametrize("factory,x,u", [
    (gritli.plant, [0.1, 0.3, 0.2, -0.5], [0.3, 0.1, 0.05]),
    (gritli.closed_loop, [0.1, 0.3, 0.002, -0.01], [0.1, 0.05]),
    (alonso.compensated, [0.4, 1.0, 0.3, 20.0], [15.0]),
    (alonso.anticontrol, [0.4, 1.0, 0.3, 20.0], [0.0]),
    (aguilar.linearised_loop, [3.0, 0.1, 0.2, -0.3], [0.01]),
])
def test_jacobian_ad_matches_finite_differences(factory, x, u):
    m = factory()
    x = np.array(x, float)
    p = m.p_vector({"delta1": 1e-3, "delta2": 2e-3} if "delta1" in m.parameters else {})
    J = np.array(m.jac_x(x, m.u_vector(u), p))
    np.testing.assert_allclose(J, fd_jacobian(m, x, u, p), rtol=1e-6, atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(st.tuples(floats, floats, floats, floats), st.tuples(floats, floats),
       st.floats(0, 0.01), st.floats(0, 0.01))
def test_plant_14_under_ida_pbc_is_closed_loop_17(th, vz, d1, d2):
    """(14) in theta coordinates + (7) + change (4) reproduces (17) in x."""
    cl, pl = gritli.closed_loop(), gritli.plant()
    vals = cl.param_values({"delta1": d1, "delta2": d2})
    th = np.array(th)
    x = gritli.theta_to_x(th, vals)
    u = float(cl.functions["ida_pbc"](x, cl.p_vector(vals)))
    dth = pl.rhs_numeric(th, [u, vz[0], vz[1]], pl.subset(vals))
    dx_from_theta = gritli.theta_to_x(np.r_[th[2:], dth[2:]], vals)  # linear map on rates
    np.testing.assert_allclose(cl.rhs_numeric(x, vz, vals), dx_from_theta, rtol=1e-10,
                               atol=1e-12)


def test_friction_terms_match_appendix_2_matrix():
    """The friction part of (17) is A~ x of (93) (and D5 zeta)."""
    cl = gritli.closed_loop()
    v = cl.param_values({"delta1": 3e-3, "delta2": 7e-3})
    v0 = dict(v, delta1=0.0, delta2=0.0)
    x = np.array([0.05, 0.2, 0.01, -0.002])
    diff = cl.rhs_numeric(x, [0, 0.4], v) - cl.rhs_numeric(x, [0, 0], v0)
    I, I2 = gritli.derived(v)["I"], v["I2"]
    At = np.array([[0, 0, 0], [0, -(v["delta1"] + v["delta2"]) / I, v["delta2"] / I2],
                   [0, v["delta2"] / I, -v["delta2"] / I2]])
    expected = np.r_[0.0, 0.0, (At @ x[[0, 2, 3]])[1:]] + np.array([0, 0, 0.4, 0])
    np.testing.assert_allclose(diff, expected, atol=1e-14)


def test_theta_x_round_trip_and_matrices():
    v = gritli.closed_loop().param_values()
    th = np.array([0.1, -2.0, 0.3, 4.0])
    np.testing.assert_allclose(gritli.x_to_theta(gritli.theta_to_x(th, v), v), th)
    J = gritli.matrices(v)["J"]
    np.testing.assert_allclose(
        J, np.array(gritli.closed_loop().jac_x(np.zeros(4), [0, 0], gritli.closed_loop()
                                               .p_vector(v))), rtol=1e-12)


@pytest.mark.parametrize("name,value", [("m1", -1.0), ("I2", 0.0), ("l1", -0.1),
                                        ("delta1", -1e-3)])
def test_impossible_gritli_values_rejected(name, value):
    with pytest.raises(InputError, match=f"parameter {name}"):
        gritli.closed_loop().param_values({name: value})


def test_sigma_and_aguilar_mass_matrix_rejected():
    from workbench.models.base import ParameterSet
    ps = ParameterSet(gritli.design_parameters())
    with pytest.raises(InputError, match="parameter sigma"):
        ps.values({"sigma": 0.0})
    with pytest.raises(InputError, match="J1"):
        aguilar.plant().param_values({"J1": 1e-3})
    with pytest.raises(InputError, match="parameter name"):
        gritli.closed_loop().param_values({"mass": 1.0})


def test_models_are_immutable():
    m = gritli.closed_loop()
    with pytest.raises(AttributeError):
        m.rhs = None


@settings(max_examples=50, deadline=None)
@given(st.floats(-80, 80).filter(lambda u: abs(u) > 1e-3), st.tuples(floats, floats, floats))
def test_dead_zone_compensation_recovers_model_9(u, xs):
    """(6) driven by v = u + compensation (7)-(8) equals (9) driven by u."""
    m6, m9 = alonso.uncompensated(), alonso.compensated()
    vals = m6.param_values()
    x = np.array([xs[0], 0.0, xs[1], 30 * xs[2]])
    v = float(alonso.compensation(u, vals["vdz_plus"], vals["vdz_minus"]))
    np.testing.assert_allclose(m6.rhs_numeric(x, [v], vals),
                               m9.rhs_numeric(x, [u], m9.subset(vals)), rtol=1e-12, atol=1e-12)


def test_dead_zone_blocks_small_commands():
    m6 = alonso.uncompensated()
    vals = m6.param_values()
    x = np.zeros(4)
    assert np.allclose(m6.rhs_numeric(x, [25.0], vals), 0)      # inside (-v-, v+)
    assert m6.rhs_numeric(x, [40.0], vals)[3] > 0


def test_restrict_drops_only_cyclic_states():
    m = alonso.anticontrol()
    r = m.restrict(("q1", "q3", "q4"))
    assert r.states == ("q1", "q3", "q4")
    with pytest.raises(InputError):
        gritli.closed_loop().restrict(("q1", "p1", "p2"))  # q2 enters through k2 q2


def test_aguilar_normal_form_is_exact_linearisation():
    """Under (3) and (5), the normal-form coordinates obey (6): x' = A x + B u."""
    m = aguilar.linearised_loop()
    vals = m.param_values()
    pv = m.p_vector(vals)
    A, B, _ = aguilar.linear_plant(vals)
    nf = m.functions["normal_form"]
    rng = np.random.default_rng(1)
    for _ in range(20):
        z = np.array([math.pi + rng.uniform(-0.4, 0.4), rng.uniform(-2, 2),
                      rng.uniform(-1, 1), rng.uniform(-5, 5)])
        u = rng.uniform(-1, 1)
        zdot = m.rhs_numeric(z, [u], vals)
        # d/dt of the normal form along the closed loop, by the chain rule (AD)
        import casadi as ca
        zs = ca.SX.sym("z", 4)
        Jn = ca.Function("Jn", [zs], [ca.jacobian(nf(zs, pv), zs)])
        xdot = np.array(Jn(z)) @ zdot
        x = np.array(nf(z, pv)).ravel()
        np.testing.assert_allclose(xdot, A @ x + B[:, 0] * u, rtol=1e-9, atol=1e-9)
        assert np.allclose(np.array(m.functions["relative_degree_check"](z, 0.3, pv)), 0)


def test_aguilar_printed_R_H_have_the_opposite_gravity_sign():
    """The printed R, H (below (4)) equal the exact ones of (1) with h -> -h."""
    m = aguilar.plant()
    vals = m.param_values()
    z = np.array([2.9, 0.3, 0.4, -1.0])
    flipped = np.array([-vals[n] if n == "h" else vals[n] for n in m.parameters.names])
    R = float(m.functions["R"](z, flipped))   # deliberately unphysical: bypass validation
    H = float(m.functions["H"](z, flipped))
    Rp, Hp = aguilar.printed_R_H(z, vals)
    assert R == pytest.approx(Rp, rel=1e-12) and H == pytest.approx(Hp, rel=1e-12)
    Rt = float(m.functions["R"](z, m.p_vector(vals)))
    assert abs(Rt - Rp) > 1e-3 * abs(Rp)


def test_alonso_anticontrol_hopf_closed_form_is_the_general_one():
    """alonso.hopf_closed_form against the Hopf points on the continued equilibrium."""
    import workbench as wb

    m = alonso.anticontrol().restrict(("q1", "q3", "q4"))
    vals = m.param_values({"sigma_c2": 0.0})
    cf = alonso.hopf_closed_form(vals)
    h = wb.hopf_points(m, "k1", np.zeros(3), (-20.0, 0.0), vals).points
    assert len(h) == 1
    assert h[0].value == pytest.approx(cf["k1"], rel=1e-10)
    assert h[0].omega == pytest.approx(cf["omega"], rel=1e-10)
