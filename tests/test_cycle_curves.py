"""Two-parameter curves of cycle bifurcations against closed forms: the fold curve of
the Bautin normal form (and its end at the generalised Hopf point), the cusp of cycles
of a cubic radial law, the symmetric branch-point curve of a pitchfork of cycles."""

import sys
from pathlib import Path

import numpy as np
import pytest
from reference_systems import cusp_of_cycles, cycle_pitchfork

import workbench as wb
from workbench import collocation as C
from workbench import continuation as K
from workbench.core import InputError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import bautin  # noqa: E402

COPTS = C.CollocationOptions(ntst=20, degree=4)


def _radii(c):
    """Radius of each row's orbit in (x, y), from the collocation polynomial (the
    sampled x_max of a row depends on the orbit's phase)."""
    return np.array([np.hypot(*c.orbit(i).states()[1][:, :2].T).mean()
                     for i in range(len(c.rows))])


def _circle_orbit(m, p, n_states=2):
    tau = np.linspace(0, 1, 201)
    X = np.c_[np.cos(2 * np.pi * tau), np.sin(2 * np.pi * tau), np.zeros((201, n_states - 2))]
    o = C.solve_orbit(m, (2 * np.pi * tau, X, 2 * np.pi), p, options=COPTS)
    assert o.success
    return o


@pytest.fixture(scope="module")
def bautin_lpc():
    an = wb.analyse(bautin.model(), "mu", [0.0, 0.0], (-0.5, 0.5), {})
    cycles = [br for _lab, _frm, br in an.branches if br.kind == "cycle"]
    return cycles[0].specials("LPC")[0]


def test_the_fold_curve_of_the_bautin_form_is_mu_minus_beta_squared_over_4(bautin_lpc):
    """r' = r (mu + beta r^2 - r^4): folds of cycles at mu = -beta^2 / 4, r^2 = beta / 2,
    period 2 pi; towards beta = 0 the curve ends at the generalised Hopf point."""
    m = bautin.model()
    up = wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 2.0),
                        options=K.ContinuationOptions(ds_max=0.2, tol=1e-12))
    assert up.success and "bound beta = 2" in up.message
    down = wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 2.0), direction=-1,
                          options=K.ContinuationOptions(ds_max=0.2, tol=1e-12))
    assert down.success and "generalised Hopf point" in down.message, down.message
    for c in (up, down):
        beta, mu, r = c.column("beta"), c.column("mu"), _radii(c)
        np.testing.assert_allclose(mu, -beta ** 2 / 4, atol=1e-9)
        # the fold condition's terms are O(r^4) against an absolute corrector tolerance
        # of 1e-12: below r = 0.1 the radius loses digits (up to 1.0e-4 measured, at
        # r = 0.018)
        big = r > 0.1
        np.testing.assert_allclose(r[big], np.sqrt(beta[big] / 2), rtol=1e-6)
        np.testing.assert_allclose(r, np.sqrt(beta / 2), rtol=1e-3)
        np.testing.assert_allclose(c.column("period"), 2 * np.pi, rtol=1e-10)
        assert not c.specials("CPC")                     # no cusp on this curve
    assert down.column("beta")[-1] < 2e-4 and down.column("x_max")[-1] < 0.02
    o = up.orbit(3)                                      # each row is an orbit
    assert o.period == pytest.approx(2 * np.pi) and o.parameters[1] == up.rows[3]["beta"]


def test_a_cusp_of_cycles_is_located_on_the_fold_curve():
    """R(u) = b1 + b2 (u - 1) - (u - 1)^3: folds on b2 = 3 s^2, b1 = -2 s^3 (s = r^2 - 1),
    the cusp of cycles at b1 = b2 = 0 on the unit circle, where the fold's quadratic
    coefficient changes sign; the curve passes it onto the other fold."""
    m = cusp_of_cycles()
    br = wb.continue_cycles(m, "b1", _circle_orbit(m, {"b1": 0.0, "b2": 0.3}), (-0.3, 0.3),
                            collocation=COPTS)
    lpc = br.specials("LPC")[0]
    assert lpc.parameter == pytest.approx(2 * 0.1 ** 1.5, abs=1e-9)     # s = -sqrt(0.1)
    c = wb.cycle_curve(m, "b2", lpc, (-1.0, 0.3), direction=-1,
                       options=K.ContinuationOptions(ds_max=0.1))
    assert c.success, c.message
    s = _radii(c) ** 2 - 1
    np.testing.assert_allclose(c.column("b2"), 3 * s ** 2, atol=1e-8)
    np.testing.assert_allclose(c.column("b1"), -2 * s ** 3, atol=1e-8)
    cpc = c.specials("CPC")
    assert len(cpc) == 1
    row = c.rows[cpc[0].index]
    assert abs(row["b1"]) < 1e-8 and abs(row["b2"]) < 1e-8
    assert _radii(c)[cpc[0].index] == pytest.approx(1.0, abs=1e-8)
    assert c.column("b1")[-1] == pytest.approx(-2 * 0.1 ** 1.5, abs=1e-8)   # the other fold
    # every row has the columns of the cycle_curve kind (branch_table.SCHEMA; a fold
    # curve carries normal_form_b), and the cusp's row is the one special_rows gives
    keys = wb.branch_schema("cycle_curve", "b1", m.states, "b2")
    assert "normal_form_b" in keys and "b2" in keys
    assert all(set(keys) - {"special"} <= set(r) for r in c.rows)
    assert wb.special_rows(c, ("CPC",), ["b1", "b2", "period"], columns=keys) == [
        {"kind": "CPC", "b1": row["b1"], "b2": row["b2"], "period": row["period"]}]


def test_the_branch_point_curve_of_a_symmetric_pitchfork_of_cycles():
    """w' = (mu - nu^2) w - w^3 on the unit circle: the symmetric BPC on mu = nu^2."""
    m = cycle_pitchfork()
    o = _circle_orbit(m, {"mu": -0.3, "nu": 0.5}, n_states=3)
    br = wb.continue_cycles(m, "mu", o, (-0.3, 0.4), {"nu": 0.5}, collocation=COPTS)
    bpc = br.specials("BPC")[0]
    assert bpc.parameter == pytest.approx(0.25, abs=1e-8)
    c = wb.cycle_curve(m, "nu", bpc, (-0.8, 0.8), direction="both",
                       options=K.ContinuationOptions(ds_max=0.1, tol=1e-12))
    assert c.success and c.message.count("bound nu") == 2, c.message
    rows = c.rows               # both halves joined through the start, which is once
    assert len(rows) == len(c.backward.rows) + len(c.forward.rows) - 1
    nu, mu = np.array([r["nu"] for r in rows]), np.array([r["mu"] for r in rows])
    assert nu[0] == pytest.approx(-0.8) and nu[-1] == pytest.approx(0.8)
    assert np.all(np.diff(nu) > 0)
    np.testing.assert_allclose(mu, nu ** 2, atol=1e-9)
    np.testing.assert_allclose([r["period"] for r in rows], 2 * np.pi, rtol=1e-9)
    assert max(abs(r["w_max"]) for r in rows) < 1e-9       # the symmetric cycle, w = 0


def test_bad_starts_are_refused(bautin_lpc):
    m = bautin.model()
    with pytest.raises(InputError, match="other"):
        wb.cycle_curve(m, "mu", bautin_lpc, (-1.0, 2.0))
    hb = K.SpecialPoint("HB", 0, 0.0)
    with pytest.raises(InputError, match="an LPC or BPC point"):
        wb.cycle_curve(m, "beta", hb, (-1.0, 2.0))
    for d in (0, "sideways"):
        with pytest.raises(InputError, match="direction"):
            wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 2.0), direction=d)
    with pytest.raises(InputError, match="options.p_max"):      # one source of a range
        wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 2.0),
                       options=K.ContinuationOptions(p_max=1.0))
    with pytest.raises(InputError, match=r"start beta"):        # beta = 1 outside
        wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 0.5))
    with pytest.raises(InputError, match="params"):             # not the point's beta
        wb.cycle_curve(m, "beta", bautin_lpc, (-1.0, 2.0), {"beta": 0.5})
