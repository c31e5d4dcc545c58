"""Pseudo-arclength continuation: closed-form branches, special points, step failure,
weighted norm, and the Gritli branch's start at the Hopf point."""

import numpy as np
import pytest
from reference_systems import fold, hopf_normal_form

import workbench as wb
from workbench import collocation as C
from workbench import continuation as K
from workbench import stability as S
from workbench.core import InputError
from workbench.models import gritli


def test_fold_is_detected_and_located():
    m = fold()
    br = K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0}, direction=-1,
                              options=K.ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=60,
                                                            p_max=2.0))
    lps = br.specials("LP")
    assert len(lps) == 1 and abs(lps[0].parameter) < 1e-9
    x = np.array([r["x"][0] for r in br.rows])
    lam = br.column("lam")
    np.testing.assert_allclose(x ** 2, lam, atol=1e-9)      # on x^2 = lam
    assert x.min() < -0.5                                     # went around the fold


def _cycle_branch(scale_y=1.0, stops=()):
    m = hopf_normal_form(scale_y=scale_y)
    h = S.hurwitz_scan(m, "alpha", np.zeros(2), (-0.5, 0.5), {}).points[0]
    return m, K.cycle_branch_from_hopf(
        m, h, {}, dlam=1e-6, collocation=C.CollocationOptions(ntst=10, degree=4),
        options=K.ContinuationOptions(ds=0.05, ds_max=0.3, p_max=1.0, stops=stops))


def test_cycle_branch_matches_the_normal_form():
    """r^2 = alpha on the whole branch, T = 2 pi / omega, stable (s = -1)."""
    m, br = _cycle_branch(stops=(0.25,))
    assert br.success and br.rows[-1]["alpha"] == pytest.approx(1.0)
    alpha = br.column("alpha")[1:]
    # non-trivial multiplier of the computed orbit: radial rate alpha - 3 r^2 (= -2 alpha
    # on the exact orbit r^2 = alpha)
    mu = np.array([C.nontrivial(r["multipliers"])[0].real for r in br.rows[1:]])
    r = br.column("x_max")[1:]
    # rtol: discretisation error of the collocated variational equation at ntst = 10
    np.testing.assert_allclose(mu, np.exp((alpha - 3 * r ** 2) * 2 * np.pi / 1.3), rtol=1e-5,
                               atol=1e-8)
    # amplitude: near the Hopf point it is determined only to ~ tol / (1 - mu)
    # (the corrector stops at |G| <= tol); add the collocation/sampling error
    bound = 10 * 1e-10 / (1 - mu) + 1e-3 * np.sqrt(alpha)
    assert np.all(np.abs(br.column("x_max")[1:] - np.sqrt(alpha)) <= bound)
    np.testing.assert_allclose(br.column("period")[1:], 2 * np.pi / 1.3, rtol=1e-9)
    assert all(r["stable"] for r in br.rows[1:])
    user = br.specials("USER")
    assert len(user) == 1 and user[0].parameter == pytest.approx(0.25, abs=1e-12)


def test_a_user_point_on_the_bound_is_the_bound_point_once():
    """stops = (0.25, p_max): the branch lands on p_max = 1 to 4e-16 relative, either
    side of it; the user point there is the BOUND point, not a USER twin of it (the
    one at 0.25 stays)."""
    _m, br = _cycle_branch(stops=(0.25, 1.0))
    assert br.success
    assert [round(s.parameter, 9) for s in br.specials("USER")] == [0.25]
    bound = br.specials("BOUND")
    assert len(bound) == 1 and bound[0].parameter == pytest.approx(1.0, abs=1e-14)


def test_weighted_norm_does_not_let_a_large_state_starve_the_step():
    """Rescaling y by 1000 leaves the branch (in scaled units) essentially unchanged."""
    _, a = _cycle_branch(1.0)
    _, b = _cycle_branch(1000.0)
    assert b.success and abs(len(b.rows) - len(a.rows)) <= 0.2 * len(a.rows)


def test_failed_step_ends_the_branch_with_its_points():
    m = fold()
    br = K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0},
                              options=K.ContinuationOptions(ds=0.5, ds_min=0.25, ds_max=0.5,
                                                            tol=1e-300, max_newton=2))
    assert br.status == "step_failed" and "ds_min" in br.message
    assert len(br.rows) >= 1


def test_options_validate_themselves():
    with pytest.raises(InputError, match="ContinuationOptions.ds"):
        K.ContinuationOptions(ds=1.0, ds_max=0.5)
    with pytest.raises(InputError, match="predictor"):
        K.ContinuationOptions(predictor="euler")


def test_gritli_branch_starts_at_the_hopf_point_and_loses_stability_at_a_bpc():
    m = gritli.closed_loop()
    v = m.param_values()
    h = S.hurwitz_scan(m, "k4", np.zeros(4), (10, 40), v).points[0]
    br = K.cycle_branch_from_hopf(m, h, v, amplitude=0.05,
                                  collocation=C.CollocationOptions(ntst=20, degree=4),
                                  options=K.ContinuationOptions(ds=0.05, ds_max=0.2,
                                                                p_max=30.0))
    assert br.rows[0]["k4"] == pytest.approx(gritli.hopf_closed_form(v)["k4_2"], rel=1e-12)
    assert br.rows[1]["period"] == pytest.approx(2 * np.pi / h.omega, rel=1e-6)
    bpc = br.specials("BPC")
    assert len(bpc) == 1 and 29.9 < bpc[0].parameter < 30.0
    assert br.rows[-1]["stable"] is False and br.rows[-3]["stable"] is True


def test_switching_at_a_pitchfork_of_equilibria_follows_x_squared_equals_mu():
    from reference_systems import pitchfork

    m = pitchfork()
    br = K.equilibrium_branch(m, "mu", [0.0, 0.0], {"mu": -0.5},
                               options=K.ContinuationOptions(ds=0.05, ds_max=0.1,
                                                              p_max=0.5))
    bp = br.specials("BP")
    assert len(bp) == 1 and abs(bp[0].parameter) < 1e-8
    for d in (1, -1):
        new = wb.switch_branch(m, "mu", bp[0], (-0.5, 0.5),
                               options=K.ContinuationOptions(ds=0.02, ds_max=0.1),
                               direction=d)
        assert new.success, new.message
        rows = new.rows[1:]
        x = np.array([r["x"][0] for r in rows])
        mu = np.array([r["mu"] for r in rows])
        np.testing.assert_allclose(x ** 2, mu, atol=1e-9)     # the new branch, exactly
        assert np.all(np.sign(x[1:]) == d) and mu[-1] == pytest.approx(0.5)
        assert all(r["stable"] for r in rows[1:])               # supercritical: stable


def test_switching_at_a_pitchfork_of_cycles_follows_the_closed_form():
    from reference_systems import cycle_pitchfork

    m = cycle_pitchfork()
    copts = C.CollocationOptions(ntst=20, degree=4)
    tau = np.linspace(0, 1, 201)
    X = np.c_[np.cos(2 * np.pi * tau), np.sin(2 * np.pi * tau), 0 * tau]
    o = C.solve_orbit(m, (tau * 2 * np.pi, X, 2 * np.pi), {"mu": -0.3}, options=copts)
    assert o.success

    br = wb.continue_cycles(m, "mu", o, (-0.3, 0.4), collocation=copts)
    bpc = br.specials("BPC")
    assert len(bpc) == 1 and abs(bpc[0].parameter) < 1e-7      # exp(2 pi mu) = 1
    new = wb.switch_branch(m, "mu", bpc[0], (-0.3, 0.4),
                           options=K.ContinuationOptions(ds=0.02, ds_max=0.1, stops=(0.25,)))
    assert new.success, new.message
    rows = new.rows[1:]
    mu = np.array([r["mu"] for r in rows])
    np.testing.assert_allclose(np.square([r["w_max"] for r in rows]), mu, atol=1e-8)
    np.testing.assert_allclose([r["period"] for r in rows], 2 * np.pi / (1 + mu),
                               rtol=1e-8)
    user = new.specials("USER")[0]
    assert new.rows[user.index]["w_min"] == pytest.approx(0.5, rel=1e-6)   # w = sqrt(mu)
    with pytest.raises(InputError, match="BP, BPC or PD"):
        wb.switch_branch(m, "mu", br.special_points[-1], (-0.3, 0.4))


def test_hopf_curve_of_the_bautin_normal_form_finds_its_generalised_hopf_point():
    """Bautin: Hopf points at mu = 0 for every beta, omega = 1, l1 = 2 beta (|q| = 1):
    the curve in (mu, beta) is mu = 0 and its GH point is beta = 0."""
    from pathlib import Path


    m = wb.load_model(Path(__file__).resolve().parent.parent / "examples" / "bautin.py")
    h = wb.hopf_points(m, "mu", [0, 0], (-0.5, 0.5), {"beta": 1.0}).points[0]
    c = wb.hopf_curve(m, "beta", h, (-1.0, 1.5), {"beta": 1.0}, direction=-1,
                      options=K.ContinuationOptions(ds=0.05, ds_max=0.2))
    assert c.success, c.message
    rows = c.rows
    np.testing.assert_allclose([r["mu"] for r in rows], 0.0, atol=1e-12)
    np.testing.assert_allclose([r["omega"] for r in rows], 1.0, rtol=1e-12)
    ok = [r for r in rows if abs(r["beta"]) > 1e-6]
    np.testing.assert_allclose([r["l1_kuznetsov"] for r in ok],
                               [2 * r["beta"] for r in ok], rtol=1e-8)
    gh = c.specials("GH")
    assert len(gh) == 1 and abs(gh[0].parameter) < 1e-8
    assert rows[-1]["beta"] == pytest.approx(-1.0)


def test_a_hopf_curve_ends_at_a_bogdanov_takens_point():
    """BT normal form: the Hopf curve b1 = 0, omega = sqrt(-b2) ends at b1 = b2 = 0."""
    from reference_systems import bogdanov_takens


    m = bogdanov_takens()
    hp = wb.hopf_points(m, "b1", [0.0, 0.0], (-0.3, 0.3), {"b2": -0.5})
    assert len(hp.points) == 1 and hp.points[0].value == pytest.approx(0.0, abs=1e-14)
    c = wb.hopf_curve(m, "b2", hp.points[0], (-1.0, 0.5), {"b2": -0.5},
                      options=K.ContinuationOptions(ds_max=0.1))
    assert c.success and "Bogdanov-Takens" in c.message, c.message
    # the last row is the first past the BT point; the BT row itself is checked below
    # (there omega = sqrt(-b2) amplifies the corrector's 1e-10 in b2 to 1e-5 in omega)
    inside = [r for r in c.rows[:-1] if r.get("special") != "BT"]
    np.testing.assert_allclose([r["b1"] for r in inside], 0.0, atol=1e-12)
    np.testing.assert_allclose([r["omega"] for r in inside],
                               np.sqrt(np.maximum(-np.array([r["b2"] for r in inside]),
                                                  0.0)), atol=1e-8)
    bt = c.specials("BT")
    assert len(bt) == 1
    row = c.rows[bt[0].index]
    assert abs(row["b2"]) < 1e-9 and abs(row["omega"]) < 1e-8


def test_a_hopf_curve_passes_a_zero_hopf_point_and_no_false_gh():
    """Zero-Hopf normal form: the Hopf curve b1 = -b2^2 through the ZH point b = 0, where
    l1 has a pole (its sign changes through infinity): a ZH, and no GH."""
    from reference_systems import zero_hopf


    m = zero_hopf()
    hp = wb.hopf_points(m, "b2", [0.2, 0.0, 0.0], (-0.5, 0.0), {"b1": -0.04})
    c = wb.hopf_curve(m, "b1", hp.points[0], (-0.2, 0.0), {"b1": -0.04},
                      options=K.ContinuationOptions(ds_max=0.05))
    assert c.success, c.message
    b1, b2 = c.column("b1"), c.column("b2")
    np.testing.assert_allclose(b1, -b2 ** 2, atol=1e-9)
    # through the ZH point, from the start at b2 = -0.2 (to the corrector's round-off)
    assert b2.min() < -0.2 + 1e-9 and b2.max() > 0.2
    zh = c.specials("ZH")
    assert len(zh) == 1 and not c.specials("GH")
    row = c.rows[zh[0].index]
    assert abs(row["b1"]) < 1e-9 and abs(row["b2"]) < 1e-9
    np.testing.assert_allclose(row["x"], 0.0, atol=1e-8)     # u0 = -b2 = 0


def test_switching_at_a_period_doubling_follows_the_doubled_closed_form():
    from reference_systems import period_doubling


    m = period_doubling()
    copts = C.CollocationOptions(ntst=20, degree=4)
    tau = np.linspace(0, 1, 201)
    X = np.c_[np.cos(2 * np.pi * tau), np.sin(2 * np.pi * tau), 0 * tau, 0 * tau]
    o = C.solve_orbit(m, (tau * 2 * np.pi, X, 2 * np.pi), {"mu": -0.3}, options=copts)
    assert o.success
    # the Moebius twist: multipliers -exp(2 pi mu) and -exp(-2 pi), the radial exp(-4 pi)
    mu_nt = np.sort(C.nontrivial(o.multipliers).real)
    np.testing.assert_allclose(mu_nt, [-np.exp(-0.6 * np.pi), -np.exp(-2 * np.pi),
                                       np.exp(-4 * np.pi)], rtol=1e-6, atol=1e-9)
    br = wb.continue_cycles(m, "mu", o, (-0.3, 0.3), collocation=copts)
    pd = br.specials("PD")
    assert len(pd) == 1 and abs(pd[0].parameter) < 1e-7
    new = wb.switch_branch(m, "mu", pd[0], (-0.3, 0.3),
                           options=K.ContinuationOptions(ds=0.02, ds_max=0.1))
    assert new.success, new.message
    rows = new.rows[1:]
    np.testing.assert_allclose([r["period"] for r in rows], 4 * np.pi, rtol=1e-9)
    # the amplitude equation a' = mu a - a^3 has the rate 2 mu: next to the bifurcation a
    # is fixed only to the corrector's tolerance over mu, so compare away from it
    away = [r for r in rows if r["mu"] > 1e-3]
    assert len(away) > 5
    np.testing.assert_allclose([r["w1_max"] for r in away],
                               np.sqrt([r["mu"] for r in away]), rtol=1e-6)
    assert rows[-1]["mu"] == pytest.approx(0.3) and rows[-1]["stable"]
    via = wb.continue_cycles(m, "mu", pd[0], (-0.3, 0.3),        # the same from the API
                             options=K.ContinuationOptions(ds=0.02, ds_max=0.1))
    assert via.success and via.rows[-1]["period"] == pytest.approx(4 * np.pi, rel=1e-9)


# ------------------------------------------------ never crash, never lose work (issue 22)
def _model(name, states, params, rhs):
    """A model from expressions: ``rhs(x, p)`` with dicts of symbols."""
    import casadi as ca


    xs = {s: ca.SX.sym(s) for s in states}
    ps = {k: ca.SX.sym(k) for k in params}
    return wb.Model.from_expressions(
        name=name, states=xs, parameters={k: (ps[k], v) for k, v in params.items()},
        rhs=rhs(xs, ps))


def test_a_right_hand_side_that_overflows_ends_the_branch_with_its_points():
    """x' = exp(x^2) (lam - x): the branch x = lam exists for every lam, but exp(x^2)
    overflows past x = 26.6 (the LU of an infinite Jacobian raised out of the driver)."""
    import casadi as ca

    m = _model("overflow", ["x"], {"lam": 0.0},
               lambda x, p: [ca.exp(x["x"] ** 2) * (p["lam"] - x["x"])])
    br = K.equilibrium_branch(m, "lam", [0.0], {"lam": 0.0},
                              options=K.ContinuationOptions(p_max=40.0))
    assert br.status == "step_failed" and "ds_min" in br.message
    x, lam = np.array([r["x"][0] for r in br.rows]), br.column("lam")
    np.testing.assert_allclose(x, lam, rtol=1e-12, atol=1e-12)     # every point kept
    assert 26.0 < lam[-1] < np.sqrt(np.log(np.finfo(float).max))


def test_a_nan_past_the_end_of_the_domain_ends_the_branch_there():
    """lam = x + 1 - sqrt(1 - x) ends at (x, lam) = (1, 2): beyond, the residual is NaN."""
    import casadi as ca

    m = _model("sqrt_end", ["x"], {"lam": 0.0},
               lambda x, p: [p["lam"] - x["x"] - 1 + ca.sqrt(1 - x["x"])])
    br = K.equilibrium_branch(m, "lam", [0.0], {"lam": 0.0},
                              options=K.ContinuationOptions(p_max=3.0))
    assert br.status == "step_failed" and "non-finite" in br.message
    x, lam = np.array([r["x"][0] for r in br.rows]), br.column("lam")
    np.testing.assert_allclose(lam, x + 1 - np.sqrt(1 - x), atol=1e-9)
    assert lam[-1] > 2 - 1e-3 and len(br.rows) > 10


class _RecordFails(K.EquilibriumProblem):
    """The fold x' = lam - x^2 whose points cannot be recorded for lam > 0.5 (as the
    eigenvalues of a non-finite Jacobian raise LinAlgError)."""

    def record(self, z, lin=None):
        if z[-1] > 0.5:
            raise np.linalg.LinAlgError("Array must not contain infs or NaNs")
        return super().record(z, lin)


def test_an_exception_while_recording_a_point_ends_the_branch_with_a_status():
    prob = _RecordFails(fold(), "lam", {"lam": 0.0})
    z0 = np.array([-0.5, 0.25])                  # x = -sqrt(lam), towards the fold
    br = K.continue_branch(prob, z0, K.tangent(prob, z0, np.array([0.0, -1.0]),
                                               prob.weights(z0)),
                           K.ContinuationOptions(p_min=-1.0, p_max=2.0))
    assert br.status == "step_failed" and "LinAlgError" in br.message
    lps = br.specials("LP")                        # the fold before it is kept
    assert len(lps) == 1 and abs(lps[0].parameter) < 1e-9
    lam = br.column("lam")
    assert 0.49 < lam[-1] <= 0.5 and np.all(lam <= 0.5)


def test_a_special_point_that_cannot_be_located_is_kept(monkeypatch):
    """Location failing (a corrector failure inside the root search): the LP is kept
    aside as a guess between the two rows around it (the bound is then not landed on either),
    the HB is located on the Hopf defining system, and the message says so."""
    def fails(*args, **kwargs):
        raise K._NotLocated("the corrector failed")

    monkeypatch.setattr(K, "_locate", fails)
    m = fold()
    br = K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0}, direction=-1,
                              options=K.ContinuationOptions(p_min=-1.0, p_max=1.0 - 1e-9))
    assert not br.specials("LP")               # not located: not a special point
    (lp,) = [g for g in br.guesses if g.kind == "LP"]
    lo, hi = sorted(lp.data["bracket"])        # two rows on either side of the fold
    assert lp.note == "guess" and 0.0 <= lo <= lp.parameter <= hi < 0.5
    assert not lp.located and lp.status == "guess" and lp.bracket == lp.data["bracket"]
    # the fold's test (the tangent's parameter component) changed sign across the bracket
    ga, gb = (r["tests"]["LP"] for r in br.rows if r["lam"] in lp.bracket)
    assert ga * gb < 0 and lp.test in (ga, gb)
    assert "LP between" in br.message and "kept as a guess" in br.message
    n = sum(1 for g in br.guesses)
    assert f"{n} special point(s) bracketed but not located" in br.message
    h = K.equilibrium_branch(hopf_normal_form(), "alpha", [0.0, 0.0], {"alpha": -0.5},
                             options=K.ContinuationOptions(p_max=0.5 - 1e-9))
    (hb,) = h.specials("HB")
    assert abs(hb.parameter) < 1e-12 and hb.data["omega"] == pytest.approx(1.3, rel=1e-12)
    assert "Hopf defining system" in h.message
    assert hb.located and hb.omega == hb.data["omega"] and hb.l1 == hb.data["l1_kuznetsov"]


def test_rows_follow_the_schema_and_carry_their_provenance():
    """Every row has the keys of its kind's schema (branch_table.SCHEMA); a computed row
    its step number, step size and Newton count, the start row step 0; the typed fields
    of a special point agree with its row and its refined Hopf point."""
    from workbench import branch_table as bt

    m = hopf_normal_form()
    opts = K.ContinuationOptions(p_max=0.5 - 1e-9, max_newton=15)
    h = K.equilibrium_branch(m, "alpha", [0.0, 0.0], {"alpha": -0.5}, options=opts)
    keys = bt.schema("equilibrium", "alpha", m.states)
    assert all(set(keys) - {"special"} <= set(r) for r in h.rows)
    first, rest = h.rows[0], [r for r in h.rows[1:] if r.get("special") is None]
    assert first["step"] == 0 and first["ds"] is None and first["newton"] is None
    steps = [r["step"] for r in rest]
    assert steps == sorted(steps) and len(set(steps)) == len(steps) and steps[0] == 1
    assert all(opts.ds_min <= r["ds"] <= opts.ds_max for r in rest)
    # the normal form's equilibrium is x = 0 for every alpha: the predictor is exact
    assert all(r["newton"] == 0 for r in rest)
    f = K.equilibrium_branch(fold(), "lam", [1.0], {"lam": 1.0}, direction=-1,
                             options=K.ContinuationOptions(p_min=-1.0, p_max=2.0))
    its = [r["newton"] for r in f.rows[1:] if r.get("special") is None]
    assert its and all(1 <= n <= 15 for n in its)   # a curved branch (max_newton 15)
    (hb,) = h.specials("HB")
    row = h.rows[hb.index]
    assert row["special"] == "HB" and np.array_equal(hb.state, row["x"])
    assert hb.test == row["tests"]["HB"] and abs(hb.test) < 1e-8
    assert hb.criticality == hb.data["hopf"].criticality
    assert bt.point_label(row) == "HB" and bt.point_label(first) == ""


# --------------------------------------------------------- folds and the step budget
@pytest.mark.parametrize("s,a,ds_max", [(1.0, 1.0, None), (0.1, 1.0, None),
                                        (0.1, 10.0, None), (1.0, 10.0, None),
                                        (1.0, 1.0, 0.3), (1.0, 10.0, 0.3)])
def test_an_s_curve_passes_both_folds_on_the_default_steps(s, a, ds_max):
    """lam / a = (x/s)^3 - x/s: folds at lam = -+ 2 a / (3 sqrt 3), x = +- s / sqrt 3.
    (On the former defaults, ds_max = 0.3: with s = 0.1 both folds were skipped in one
    step, with s = 0.1, a = 10 every step before the first fold failed down to ds_min,
    and at ds_max = 0.1 with a = 10 the step budget ended the branch.)"""
    ds_max = ds_max or K.ContinuationOptions().ds_max
    m = _model("S", ["x"], {"lam": 0.0, "s": s, "a": a},
               lambda x, p: [p["lam"] / p["a"] + x["x"] / p["s"] - (x["x"] / p["s"]) ** 3])
    u = np.roots([1.0, 0.0, -1.0, 2.0])                      # lam = -2a: u^3 - u + 2 = 0
    x0 = float(u[np.abs(u.imag) < 1e-12].real[0]) * s
    br = K.equilibrium_branch(m, "lam", [x0], {"lam": -2 * a, "s": s, "a": a},
                              options=K.ContinuationOptions(ds_max=ds_max, p_min=-2 * a,
                                                            p_max=2 * a))
    assert br.success, br.message
    lps = sorted(sp_.parameter for sp_ in br.specials("LP"))
    ref = 2 * a / (3 * np.sqrt(3))
    np.testing.assert_allclose(lps, [-ref, ref], rtol=1e-9)
    assert not br.specials("BP") and not br.specials("HB")


def test_the_cstr_hysteresis_passes_its_folds():
    """AUTO's 'ab' demo (B = 14, beta = 2): the folds of x2 = B x1 / (1 + beta),
    D = x1 exp(-x2) / (1 - x1) are the roots of (B/3) x1^2 - (B/3) x1 + 1 = 0."""
    import casadi as ca

    def rhs(x, p):
        e = ca.exp(x["x2"])
        return [-x["x1"] + p["D"] * (1 - x["x1"]) * e,
                -x["x2"] + p["D"] * p["B"] * (1 - x["x1"]) * e - p["beta"] * x["x2"]]

    m = _model("ab", ["x1", "x2"], {"D": 0.0, "B": 14.0, "beta": 2.0}, rhs)
    br = K.equilibrium_branch(m, "D", [0.0, 0.0], {"D": 0.0},
                              options=K.ContinuationOptions(p_min=0.0, p_max=0.25))
    assert br.success, br.message
    x1 = np.roots([14 / 3, -14 / 3, 1.0])
    ref = sorted(x1 * np.exp(-14 * x1 / 3) / (1 - x1))
    np.testing.assert_allclose(sorted(sp_.parameter for sp_ in br.specials("LP")), ref,
                               rtol=1e-9)
    (hb,) = br.specials("HB")
    assert hb.data["criticality"] in ("subcritical", "supercritical")
    assert hb.data["hopf"].residual < 1e-10


def test_a_max_steps_message_names_the_budget_that_reaches_the_bound():
    import re

    m = fold()
    opts = K.ContinuationOptions(ds_max=0.1, p_min=-1.0, p_max=30.0, max_steps=20)
    br = K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0}, options=opts)
    assert br.status == "max_steps"
    need = int(re.search(r"max_steps to (\d+)", br.message).group(1))
    again = K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0},
                                 options=opts.replace(max_steps=need))
    assert again.success, again.message
    # the default budget is enough for the range
    assert K.equilibrium_branch(m, "lam", [1.0], {"lam": 1.0},
                                options=opts.replace(max_steps=None)).success


# -------------------------------------------- Hopf data on every equilibrium branch
def test_a_hopf_point_on_a_switched_branch_carries_its_data():
    """x' = x (mu - x); (y, w) a Hopf normal form whose rate is x - c: the branch
    x = mu (reached by switching at the transcritical BP mu = 0) has a supercritical
    Hopf point at mu = c, omega = 1, l1 = -2 (|q| = 1); c = 0.3 is not the model's
    default, so the refinement must use the branch's own parameters."""
    def rhs(x, p):
        r2 = x["y"] ** 2 + x["w"] ** 2
        g = x["x"] - p["c"]
        return [x["x"] * (p["mu"] - x["x"]), g * x["y"] - x["w"] - x["y"] * r2,
                x["y"] + g * x["w"] - x["w"] * r2]

    m = _model("tc_hopf", ["x", "y", "w"], {"mu": -0.5, "c": 0.5}, rhs)
    opts = K.ContinuationOptions(p_min=-0.5, p_max=0.8)
    br = K.equilibrium_branch(m, "mu", [0.0, 0.0, 0.0], {"mu": -0.5, "c": 0.3},
                              options=opts)
    (bp,) = br.specials("BP")
    assert abs(bp.parameter) < 1e-9 and not br.specials("HB")
    other = wb.switch_branch(m, "mu", bp, (-0.5, 0.8), options=opts)
    hbs = other.specials("HB")
    assert len(hbs) == 1, other.message
    hb = hbs[0]
    assert hb.parameter == pytest.approx(0.3, abs=1e-10)
    d = hb.data
    assert d["hopf"].value == pytest.approx(0.3, abs=1e-12)
    assert d["omega"] == pytest.approx(1.0, rel=1e-12)
    assert d["period"] == pytest.approx(2 * np.pi, rel=1e-12)
    assert d["l1_kuznetsov"] == pytest.approx(-2.0, rel=1e-9)
    assert d["l1_matcont"] == pytest.approx(-2.0, rel=1e-9)
    assert d["criticality"] == "supercritical"


def test_a_branch_started_exactly_at_a_branch_point_goes_on():
    """x' = mu x - x^3 from (x, mu) = (0, 0), the pitchfork itself: the start tangent's
    bordered matrix is singular (it raised out of equilibrium_branch); the branch goes
    on along the parameter and keeps to an equilibrium branch."""
    from reference_systems import pitchfork

    br = K.equilibrium_branch(pitchfork(), "mu", [0.0, 0.0], {"mu": 0.0},
                              options=K.ContinuationOptions(p_min=-1.0, p_max=1.0))
    assert br.success, br.message
    x, mu = np.array([r["x"][0] for r in br.rows]), br.column("mu")
    assert mu[-1] == pytest.approx(1.0)
    assert np.all((np.abs(x) < 1e-9) | (np.abs(x ** 2 - mu) < 1e-9))


def test_a_zero_pivot_of_the_condensed_kernel_ends_a_cycle_branch_with_its_points(
        monkeypatch):
    """The condensed collocation kernel divides by a zero pivot (ZeroDivisionError) at
    every corrector past alpha = 0.3, as it did on a diverging iterate (issue 22): the
    branch ends with step_failed, its orbits r^2 = alpha and its user point kept."""
    real = K.CycleProblem.correct

    def correct(self, zp, a, tol, max_iter, hint=None):
        if zp[-1] > 0.3:
            raise ZeroDivisionError("division by zero")
        return real(self, zp, a, tol, max_iter, hint)

    monkeypatch.setattr(K.CycleProblem, "correct", correct)
    m, br = _cycle_branch(stops=(0.25,))
    assert br.status == "step_failed" and "ZeroDivisionError" in br.message
    alpha = br.column("alpha")[1:]
    assert 0.25 < alpha[-1] <= 0.3
    np.testing.assert_allclose(br.column("x_max")[1:], np.sqrt(alpha), rtol=2e-3)
    (user,) = br.specials("USER")
    assert user.parameter == pytest.approx(0.25, abs=1e-12)


def test_no_fold_of_cycles_in_the_rounding_at_a_homoclinic_end():
    """Next to a homoclinic orbit whose saddle has real eigenvalues the parameter
    converges monotonically, p - p_hom ~ exp(-lambda_u T), and a family that ends
    'homoclinic' must not report the tangent's turn in the rounding as a fold (Chen's
    system at c = 19.680160975, 6.5e-10 from the end, multipliers lost: AUTO-07p's c is
    monotone there).  A fold on an accurate orbit just as close (a stable family turning
    before its loop, AUTO's ab, |M| < 1e8) and a fold far from the end on a
    lost-multiplier orbit (a canard) stay."""
    opts = K.ContinuationOptions()

    def run(p_fold, accurate, end=19.6801609759638):
        # |M| = 1e17 on Chen's; an accurate orbit's multipliers are there (|M| < 1e8)
        rows = [{"monodromy_norm": 1.0}, {"monodromy_norm": 1e6 if accurate else 1e17,
                                          "special": "LPC"}, {"monodromy_norm": 6e19}]
        specials = [K._special("HB", 0, 20.07), K._special("LPC", 1, p_fold)]
        notes: list = []
        K._drop_homoclinic_folds(specials, rows, end, opts, notes, "c", 1e8)
        return [s.kind for s in specials], notes

    kinds, notes = run(19.680160975313363, accurate=False)
    assert kinds == ["HB"] and "homoclinic end" in notes[0]
    assert run(19.680160975313363, accurate=True)[0] == ["HB", "LPC"]
    assert run(19.6812, accurate=False)[0] == ["HB", "LPC"]     # 5e-5 from the end
    # the bound is 100 tol relative to max(1, |p|): 1.97e-7 at p = 19.68
    assert run(19.6801609759638 + 1.9e-7, accurate=False)[0] == ["HB"]
    assert run(19.6801609759638 + 2.1e-7, accurate=False)[0] == ["HB", "LPC"]


def _brusselator(scale):
    import casadi as ca
    S = scale
    x, y = ca.SX.sym("X"), ca.SX.sym("Y")
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="brusselator-scaled", states={"X": x, "Y": y},
        parameters={"b": (b, 1.5), "a": (a, 1.5)},
        rhs=[a * S - (b + 1) * x + x ** 2 * y / S ** 2, b * x - x ** 2 * y / S ** 2])


def test_a_model_in_units_of_1e4_continues_as_the_unscaled_one():
    """The Brusselator with X = S x, Y = S y, S = 1e4 (concentrations of order 1e4): the
    collocation residual's rounding level (eps times its largest row's terms, ~1e-8
    here) lies above the corrector's tol = 1e-10, and every cycle step failed at
    b = 3.534 (step_failed, residual stalled at 3.3e-10).  A step whose residual is
    within that level has converged as far as the arithmetic allows and is accepted:
    the branch reaches b = 4.5 with the unscaled branch's period there (the scaling
    leaves T unchanged), HB at the closed form b = 1 + a^2."""
    out = {}
    for scale in (1.0, 1.0e4):
        res = wb.analyse(_brusselator(scale), "b", [1.5 * scale, scale], (1.5, 4.5))
        assert res.success, res.message
        cyc = [br for _lab, _frm, br in res.branches if br.kind == "cycle"]
        assert len(cyc) == 1 and cyc[0].success, cyc[0].message
        hb = [sp for _l, _f, br in res.branches if br.kind == "equilibrium"
              for sp in br.special_points if sp.kind == "HB"]
        assert len(hb) == 1 and hb[0].parameter == pytest.approx(3.25, rel=1e-12)
        assert cyc[0].rows[-1]["b"] == pytest.approx(4.5, rel=1e-14)
        out[scale] = cyc[0].rows[-1]["period"]
    # the same steps on the same branch: T at b = 4.5 to the corrector's accuracy
    assert out[1.0e4] == pytest.approx(out[1.0], rel=1e-9)


def test_a_closed_branch_ends_back_at_its_first_point():
    """x' = x^2 + mu^2 - 1, y' = -y: the equilibria are the unit circle in (x, mu), a
    closed branch with folds at mu = +-1 (closed form), inside the range [-2, 2].  It
    ends where it comes back to its first point (status success, one round: the folds
    once each) instead of going round until max_steps."""
    import casadi as ca
    x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
    m = wb.Model.from_expressions(name="circle", states={"x": x, "y": y},
                                  parameters={"mu": (mu, 0.0)},
                                  rhs=[x ** 2 + mu ** 2 - 1, -y])
    br = K.equilibrium_branch(m, "mu", [1.0, 0.0], {"mu": 0.0},
                              options=K.ContinuationOptions(p_min=-2.0, p_max=2.0))
    assert br.success and "closed loop" in br.message, br.message
    lps = sorted(s.parameter for s in br.specials("LP"))
    assert len(lps) == 2 and lps[0] == pytest.approx(-1, abs=1e-9) \
        and lps[1] == pytest.approx(1, abs=1e-9)
    x_, mu_ = np.array([r["x"][0] for r in br.rows]), br.column("mu")
    np.testing.assert_allclose(x_ ** 2 + mu_ ** 2, 1.0, atol=1e-9)


def test_an_orbit_collapsed_onto_its_equilibrium_is_no_point_of_the_family():
    """A step that lands on a constant solution (amplitude 1e-10 of the family's
    largest: the equilibrium solves the periodic problem for every period) is refused
    and retried; an orbit at 1e-3 of the largest, next to a Hopf end, is kept."""
    from types import SimpleNamespace

    stub = SimpleNamespace(amplitude_max=2.0,
                           _amplitude=lambda row: row["amp"])

    def off(amp):
        return K.CycleProblem.off_branch(stub, {"amp": amp})

    assert "collapsed" in off(2e-10)
    assert off(2e-3) == ""
    stub.amplitude_max = 0.0                 # the first orbit: nothing to compare with
    assert off(0.0) == ""


def test_two_enzyme_cells_fold_only_where_the_jacobian_is_singular():
    """Two diffusively coupled cells with substrate inhibition (AUTO-07p's demo enz, mu
    = 0): the asymmetric branches from the two pitchforks form a closed loop that
    crosses the symmetric branch at both.  Closed forms on the symmetric branch (rho R'(s)
    = -1: LP, -3: BP, R(s) = s / (1 + s + s^2), rho = 100).  Where a step of the loop
    crossed a pitchfork, the correctors of the fold's location converged onto the
    symmetric branch for part of the bracket and Brent's method closed on that jump: four
    "LP" within 5e-3 of the pitchforks with the tangent's s0 component still 1e-3 to 0.2,
    and F_x not singular (smallest singular value 2e-6 to 0.05).  Now a fold is
    confirmed only where F_x is singular (sigma_min <= 1e-8 sigma_max), and the loop
    branches end back at their first point (they went round until max_steps)."""
    import casadi as ca
    s1, s2, s0 = ca.SX.sym("s1"), ca.SX.sym("s2"), ca.SX.sym("s0")

    def r(s):
        return s / (1 + s + s ** 2)
    rhs = [(s0 - s1) + (s2 - s1) - 100 * r(s1), (s0 - s2) + (s1 - s2) - 100 * r(s2)]
    m = wb.Model.from_expressions(name="enz", states={"s1": s1, "s2": s2},
                                  parameters={"s0": (s0, 0.0)}, rhs=rhs)
    jac = ca.Function("J", [ca.vertcat(s1, s2), s0],
                      [ca.jacobian(ca.vertcat(*rhs), ca.vertcat(s1, s2))])

    def closed(c):      # s0 where 100 R'(s) = -c on the symmetric branch, s > 1
        q = np.polyadd(c * np.polymul([1.0, 1.0, 1.0], [1.0, 1.0, 1.0]), [-100.0, 0, 100.0])
        ss = [z.real for z in np.roots(q) if abs(z.imag) < 1e-12 and z.real > 1]
        return sorted(s + 100 * s / (1 + s + s * s) for s in ss)

    res = wb.analyse(m, "s0", [0.0, 0.0], (0.0, 40.0))
    assert res.success, res.message
    lp = [p for p in res.special_points() if p["kind"] == "LP"]
    bp = sorted(p["s0"] for p in res.special_points() if p["kind"] == "BP")
    np.testing.assert_allclose(bp, closed(3.0), rtol=1e-10)
    sym = sorted(p["s0"] for p in lp if abs(p["x"]["s1"] - p["x"]["s2"]) < 1e-8)
    np.testing.assert_allclose(sym, closed(1.0), rtol=1e-10)
    for p in lp:
        assert min(abs(p["s0"] - b) for b in bp) > 0.05, p
        J = np.asarray(jac([p["x"]["s1"], p["x"]["s2"]], p["s0"]))
        assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-8, p
    assert len(lp) == 6          # 2 symmetric, 2 on each asymmetric half (AUTO-07p)
