"""Cycle branches against independent references: exact extrema of the collocation
polynomial (closed forms), the mesh error estimate (the true error of a closed-form
orbit), a branch point of cycles next to a fold of cycles (closed form), a period
doubling of the Rossler system (shooting with DOP853 at rtol 1e-12), the homoclinic end
of the Bogdanov-Takens cycles, and the Hopf-to-Hopf family of a relaxation oscillator
on the default (adaptive, growing) mesh."""

import casadi as ca
import numpy as np
import pytest
from reference_systems import bogdanov_takens, circle
from scipy.integrate import solve_ivp

import workbench as wb
from workbench import collocation as C
from workbench import continuation as cn
from workbench.models.base import Model, free


def circle_orbit(N, d):
    m, ref = circle()
    T = ref["T"]
    t = np.linspace(0, T, 200)
    g = (t, np.c_[np.cos(2 * np.pi * t / T), np.sin(2 * np.pi * t / T)], 1.05 * T)
    o = C.solve_orbit(m, g, {}, options=C.CollocationOptions(ntst=N, degree=d))
    assert o.success
    return o


@pytest.mark.parametrize("N,d", [(6, 4), (10, 3), (20, 4)])
def test_extrema_are_the_collocation_polynomials_own(N, d):
    """max/min from the roots of the polynomial's derivative on each interval equal a
    bounded scalar search on the same polynomial (OrbitResult.extreme), bound every dense
    sample, and lie within the estimated collocation error of the closed form (the unit
    circle: max x = max y = 1, min = -1) where 8 samples per interval miss more."""
    o = circle_orbit(N, d)
    lo, hi = o.system.extrema(o.w, o.mesh)
    tau = np.linspace(0, 1, 40001)
    x = o.system.evaluate(o.w, o.mesh, tau)
    assert np.all(hi >= x.max(axis=0)) and np.all(lo <= x.min(axis=0))
    np.testing.assert_allclose(hi, x.max(axis=0), atol=1e-8)
    for i in range(2):
        elo, ehi = o.extreme(i)
        assert abs(hi[i] - ehi) < 1e-11 and abs(lo[i] - elo) < 1e-11
    err = C.mesh_error(o.system, o.w, o.mesh) * 2            # the range is 2
    assert np.all(np.abs(hi - 1) <= err) and np.all(np.abs(lo + 1) <= err)
    coarse = o.system.evaluate(o.w, o.mesh, np.linspace(0, 1, 8 * N + 1))
    assert np.max(hi - coarse.max(axis=0)) > 0                # sampling only undershoots


@pytest.mark.parametrize("d", [3, 4])
def test_the_mesh_error_estimate_bounds_the_true_error(d):
    """On the circle with non-uniform speed the largest deviation of the polynomial from
    the unit circle (relative to the range 2) lies below the estimate, and the estimate
    is not more than 10 times too pessimistic."""
    for N in (10, 20, 40):
        o = circle_orbit(N, d)
        x = o.system.evaluate(o.w, o.mesh, np.linspace(0, 1, 20001))
        true = np.abs(np.hypot(x[:, 0], x[:, 1]) - 1).max() / 2
        est = C.mesh_error(o.system, o.w, o.mesh)
        assert true <= est <= 10 * true, (N, true, est)


def fold_pitchfork(b2, s_c, scale=1.0):
    """r' = r R(r^2 - 1), phi' = 1 with R(s) = b1 + b2 s - s^3 (the cusp-of-cycles form),
    and w' = (s - s_c) w - w^3.  The cycles w = 0 are circles with R(s) = 0, period
    2 pi; their multipliers are 1, exp(2 pi s R'(s)) and exp(2 pi (s - s_c)): a fold
    (LPC) at R'(s) = 0, s_f = -sqrt(b2 / 3), b1 = -b2 s_f + s_f^3, and a symmetric
    branch point (BPC, w -> -w) at s = s_c, b1 = -b2 s_c + s_c^3.  With ``scale`` the
    states are X = scale x (the same bifurcations in b1)."""
    X = ca.SX.sym("x", 3)
    x = X / scale
    p = ca.SX.sym("p", 2)
    s = x[0] ** 2 + x[1] ** 2 - 1
    R = p[0] + p[1] * s - s ** 3
    rhs = scale * ca.vertcat(x[0] * R - x[1], x[1] * R + x[0], (s - s_c) * x[2] - x[2] ** 3)
    return Model("fold_pitchfork", X, ca.SX.sym("u", 0), p, rhs, ("x", "y", "w"), (),
                 [free("b1", 0.0, "", "test", ""), free("b2", b2, "", "test", "")])


@pytest.mark.parametrize("scale", [1.0, 1e4])
def test_a_branch_point_of_cycles_next_to_a_fold_is_located_with_it(scale):
    """The BPC 1e-4 before the LPC falls in the same step at the default step sizes; both
    are located to 1e-9 of the closed form, each with its second multiplier at +1 (the
    old test prod(mu - 1) changes sign at both, and the BPC was dropped as the fold).

    With the states scaled by 1e4 the collocation residual's rounding bound (its phase
    row sums N d n terms of size 1e4 |dx/dtau|) reaches the corrector's tolerance 1e-10
    next to the two points, where the bordered matrix is nearly singular: the location's
    correctors stall at it, and they count as converged there
    (continuation._corrector's ``floor``); before that the LPC was dropped as not
    located (its corrector stalled at 1.0e-10 against tol = 1e-10)."""
    b2 = 0.3
    s_f = -np.sqrt(b2 / 3)
    s_c = s_f + 0.01
    b1_f, b1_c = -b2 * s_f + s_f ** 3, -b2 * s_c + s_c ** 3
    m = fold_pitchfork(b2, s_c, scale)
    t = np.linspace(0, 2 * np.pi, 100)
    o = C.solve_orbit(m, (t, scale * np.c_[np.cos(t), np.sin(t), 0 * t], 2 * np.pi), {},
                      options=C.CollocationOptions(tol=1e-10 * scale))
    br = wb.continue_cycles(m, "b1", o, (-0.2, 0.2), {})
    assert br.success, br.message
    kinds = [s.kind for s in br.special_points if s.kind != "BOUND"]
    assert kinds == ["BPC", "LPC"], br.message             # in the order along the branch
    assert not br.guesses
    bpc, lpc = br.specials("BPC")[0], br.specials("LPC")[0]
    assert abs(bpc.parameter - b1_c) < 1e-9 and abs(lpc.parameter - b1_f) < 1e-9
    assert lpc.index == bpc.index + 1                      # one step: nothing in between
    for sp in (bpc, lpc):
        mu = C.nontrivial(br.rows[sp.index]["multipliers"])
        assert np.min(np.abs(mu - 1)) < 1e-6
        assert br.rows[sp.index]["accurate"]


def test_the_rounding_level_of_the_collocation_residual_is_its_spread_under_rounding():
    """Collocation.rounding_floor (a first-order bound on how far the residual moves
    when the unknowns are rounded to floats) bounds the residual's change under random
    one-ulp perturbations of every unknown, on the fold-pitchfork model scaled by 1e4,
    and exceeds the largest change seen by at most 100 times (a bound of the right
    size: it decides when a stalled corrector has converged)."""
    m = fold_pitchfork(0.3, -0.3, 1e4)
    N, d, n = 20, 4, 3
    sysm = C.system(m, N, d)
    rng = np.random.default_rng(3)
    mesh = np.linspace(0, 1, N + 1)
    tau = (mesh[:-1, None] + sysm.gauss["s"][None, :] * np.diff(mesh)[:, None]).ravel()
    X = 1e4 * np.c_[np.cos(2 * np.pi * tau), np.sin(2 * np.pi * tau), 0.1 * np.sin(
        4 * np.pi * tau)]
    z = np.r_[sysm.pack(X.reshape(N, d + 1, n), 2 * np.pi), 0.01]
    pv, h = np.array([0.01, 0.3]), np.diff(mesh)
    xref, fref = sysm.reference(z[:-1], pv, h)
    a = rng.standard_normal(z.size) / np.sqrt(z.size)
    r0 = sysm.residual(z, pv, h, xref, fref, a, z, 0)
    spread = max(float(np.max(np.abs(sysm.residual(
        z * (1 + np.finfo(float).eps * rng.choice([-1.0, 1.0], z.size)), pv, h, xref, fref,
        a, z, 0) - r0))) for _ in range(8))
    bound = sysm.rounding_floor(z, pv, h, xref, fref, a, z, 0)
    assert 0 < spread <= bound <= 100 * spread, (spread, bound)


def rossler():
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 3)
    rhs = ca.vertcat(-x[1] - x[2], x[0] + p[0] * x[1], p[1] + x[2] * (x[0] - p[2]))
    return Model("rossler", x, ca.SX.sym("u", 0), p, rhs, ("x", "y", "z"), (),
                 [free("a", 0.2, "", "test", ""), free("b", 0.2, "", "test", ""),
                  free("c", 2.5, "", "test", "")])


def rossler_rhs(x, c, a=0.2, b=0.2):
    return np.array([-x[1] - x[2], x[0] + a * x[1], b + x[2] * (x[0] - c)])


def test_a_period_doubling_of_the_rossler_cycle_agrees_with_shooting():
    """The first period doubling of the Rossler cycle (a = b = 0.2, near c = 2.83): the
    located orbit, integrated with its variational equation by DOP853 (rtol 1e-12) from
    its own x(0) over its own period, closes to 1e-8 and has a multiplier -1 to 1e-7;
    no BPC or LPC is reported (PD and BPC are told apart)."""
    m = rossler()
    s = solve_ivp(lambda t, x: rossler_rhs(x, 2.5), (0, 300), [1, 1, 0], method="DOP853",
                  rtol=1e-10, atol=1e-12, dense_output=True)
    ts = np.linspace(200, 300, 100001)
    xs = s.sol(ts).T
    up = np.nonzero((xs[:-1, 1] < 0) & (xs[1:, 1] >= 0))[0]
    seg = slice(up[-2], up[-1] + 1)
    o = C.solve_orbit(m, (ts[seg] - ts[up[-2]], xs[seg], ts[up[-1]] - ts[up[-2]]),
                      {"c": 2.5})
    assert o.success
    br = wb.continue_cycles(m, "c", o, (2.5, 3.2))
    assert br.success, br.message
    assert [s_.kind for s_ in br.special_points] == ["PD", "BOUND"]
    pd = br.specials("PD")[0]
    assert br.rows[pd.index]["mu_minus"] == pytest.approx(-1, abs=1e-7)
    orb = pd.point.orbit()
    c = pd.parameter

    def var(t, y):
        x, P = y[:3], y[3:].reshape(3, 3)
        J = np.array([[0, -1, -1], [1, 0.2, 0], [x[2], 0, x[0] - c]])
        return np.concatenate([rossler_rhs(x, c), (J @ P).ravel()])

    x0 = orb.x0()
    r = solve_ivp(var, (0, orb.period), np.concatenate([x0, np.eye(3).ravel()]),
                  method="DOP853", rtol=1e-12, atol=1e-12)
    assert np.linalg.norm(r.y[:3, -1] - x0) < 1e-8
    mu = np.linalg.eigvals(r.y[3:, -1].reshape(3, 3))
    assert np.min(np.abs(mu + 1)) < 1e-7
    assert np.min(np.abs(mu - 1)) < 1e-7            # the trivial one


def test_cycles_running_into_a_homoclinic_orbit_end_there_with_no_false_points():
    """The Bogdanov-Takens cycles (b2 = -0.5) grow from the Hopf point at b1 = 0 into a
    homoclinic orbit near b1 = -0.0566: the family ends with status 'homoclinic', after
    its period has grown, and no LPC, BPC, PD or NS is reported among its orbits
    (the trivial multiplier is lost on the last ones, which are marked inaccurate)."""
    m = bogdanov_takens()
    an = wb.analyse(m, "b1", [0, 0], (-0.5, 0.5), {"b2": -0.5})
    cy = [br for _lab, _f, br in an.branches if br.kind == "cycle"]
    assert len(cy) == 1
    br = cy[0]
    assert br.status == "homoclinic", br.message
    assert [s.kind for s in br.special_points] == ["HB"]
    assert br.rows[-1]["period"] > 4 * br.rows[0]["period"]
    assert -0.06 < br.rows[-1]["b1"] < -0.055
    acc = [r["accurate"] for r in br.rows[1:]]
    assert acc[0] and not acc[-1]
    assert an.status == "success"


def bvp(eps=0.05):
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    rhs = ca.vertcat(x[0] - x[0] ** 3 / 3 - x[1], p[1] * (x[0] + p[0]))
    return Model("bvp", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
                 [free("a", -1.5, "", "test", ""), free("eps", eps, "", "test", "")])


def test_a_relaxation_oscillation_needs_no_ntst():
    """Bonhoeffer-van der Pol (eps = 0.05) from its Hopf point on the defaults: through
    the canards to the relaxation oscillations and back to the other Hopf point (closed
    form: trace 1 - a^2 = 0 at a = -+1, omega = sqrt(eps)), where the family ends with
    'hopf_end' (so that Hopf point starts no copy of it); the mesh grew, every accurate
    row has its mesh error within the tolerance, and no special point is reported (the
    reference has none: by the symmetry (x, y, a) -> (-x, -y, -a) the canard explosions
    are monotone).  A point on the grown mesh rebuilds its orbit."""
    m = bvp()
    an = wb.analyse(m, "a", [1.5, 1.5 - 1.5 ** 3 / 3], (-1.5, 1.5), {})
    cy = [br for _lab, _f, br in an.branches if br.kind == "cycle"]
    assert len(cy) == 1
    for br in cy:
        assert br.status == "hopf_end", br.message
        assert [s.kind for s in br.special_points] == ["HB"]
        assert abs(abs(br.rows[-1]["a"]) - 1) < 1e-3 and br.rows[-1]["a"] * \
            br.rows[0]["a"] < 0
        assert br.rows[-1]["period"] == pytest.approx(2 * np.pi / np.sqrt(0.05), rel=0.02)
        copts = C.CollocationOptions()
        assert max(r["ntst"] for r in br.rows[1:]) > copts.ntst
        assert all(r["mesh_error"] <= copts.accuracy_mesh_tol for r in br.rows[1:]
                   if r["accurate"])
        i = max(range(1, len(br.rows)), key=lambda k: br.rows[k]["ntst"])
        o = br.orbit(i)
        assert len(o.mesh) - 1 == br.rows[i]["ntst"]
        assert o.period == br.rows[i]["period"]
        assert o.residual <= 1e-8 or np.isnan(o.residual)
    big = max(br.rows, key=lambda r: r["x_max"] - r["x_min"])
    # relaxation oscillation: x jumps between the outer branches of the cubic, |x| < 2.1
    assert 1.9 < big["x_max"] < 2.1 and -2.1 < big["x_min"] < -1.9
    assert an.status == "success"


def test_accuracy_options_validate():
    with pytest.raises(Exception, match="trivial_tol"):
        C.CollocationOptions(trivial_tol=-1)
    with pytest.raises(Exception, match="adapt_every"):
        C.CollocationOptions(adapt_every=1.5)
    o = circle_orbit(10, 4)
    opts = o.options.replace(ntst=10, ntst_max=4)   # a cap below ntst keeps the size
    prob = cn.CycleProblem(o.model, "w", o.parameters, o.w, o.mesh, opts)
    assert prob.ntst_max == 10 and prob.adapt_every == opts.adapt_every == 5


def van_der_pol():
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 1)
    rhs = ca.vertcat(x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0])
    return Model("vdp", x, ca.SX.sym("u", 0), p, rhs, ("x", "v"), (),
                 [free("mu", 1.0, "", "test", "")])


def vdp_shooting(mu, t_end):
    """The van der Pol cycle by DOP853 (rtol 1e-12): the period between the last two
    maxima of x (v = 0 downwards, located as events) and the dense solution."""
    def cross(t, y):
        return y[1]
    cross.direction = -1
    s = solve_ivp(lambda t, y: [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]], (0, t_end),
                  [2.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True,
                  events=cross)
    tc = s.t_events[0]
    return tc[-1] - tc[-2], s, (tc[-2], tc[-1])


def test_a_relaxation_oscillation_continued_in_mu_on_the_defaults():
    """Van der Pol from mu = 1 to mu = 20 with no mesh settings: the mesh grows, every
    row is accurate, and at mu = 20 the period agrees with DOP853 shooting to 1e-8 and
    the sharp peak of v (27.39) to the mesh tolerance."""
    m = van_der_pol()
    T1, s, (a, b) = vdp_shooting(1.0, 200.0)
    tt = np.linspace(a, b, 400)
    o = C.solve_orbit(m, (tt - a, s.sol(tt).T, T1), {"mu": 1.0})
    assert o.success and abs(o.period - T1) < 1e-6
    br = wb.continue_cycles(m, "mu", o, (1.0, 20.0))
    assert br.success, br.message
    assert [sp.kind for sp in br.special_points] == ["BOUND"]
    assert all(r["accurate"] for r in br.rows)
    assert br.rows[-1]["ntst"] > C.CollocationOptions().ntst
    T20, s20, (a, b) = vdp_shooting(20.0, 300.0)
    r = br.rows[-1]
    assert abs(r["period"] / T20 - 1) < 1e-8
    xs = s20.sol(np.linspace(a, b, 200001))
    assert abs(r["x_max"] - xs[0].max()) < 1e-7
    assert abs(r["v_max"] / xs[1].max() - 1) < C.CollocationOptions().mesh_tol
