"""Hybrid periodic orbits (workbench.hybrid), each checked by a second method: closed
forms, the matrix-exponential relay orbit of Aguilar's linear plant (6), event-driven
simulation (scipy solve_ivp with events) and finite-difference Poincare maps."""

import casadi as ca
import numpy as np
import pytest

from workbench import hybrid as H
from workbench.core import InputError
from workbench.models import aguilar
from workbench.papers.aguilar import relay as R


def first_order_hysteresis():
    """x' = -a x + b u, u = -c sign(x) with hysteresis +-eps."""
    x, p = ca.SX.sym("x", 1), ca.SX.sym("p", 4)
    a, b, c, eps = p[0], p[1], p[2], p[3]
    return H.relay_feedback("first_order", x, p, ["x"], ["a", "b", "c", "eps"],
                            {"a": 1.0, "b": 2.0, "c": 1.5, "eps": 0.3},
                            lambda u: -a * x + b * u, x[0], c, hysteresis=eps)


def hysteresis_period(a, b, c, eps):
    """Closed form: x runs between -eps and eps towards -+K, K = b c / a, so that each
    half period is ln((K + eps) / (K - eps)) / a."""
    K = b * c / a
    return 2 * np.log((K + eps) / (K - eps)) / a


@pytest.fixture(scope="module")
def hyst():
    m = first_order_hysteresis()
    return m, H.orbit_from_simulation(m, [0.0], "u+", t_transient=3.0)


def test_first_order_hysteresis_relay_closed_form(hyst):
    m, o = hyst
    assert o.status == "success", o.message
    assert abs(o.period - hysteresis_period(1.0, 2.0, 1.5, 0.3)) < 1e-10
    _t, X = o.states()
    assert abs(X.max() - 0.3) < 1e-10 and abs(X.min() + 0.3) < 1e-10     # amplitude eps
    assert abs(o.multipliers[0] - 1) < 1e-10            # one state: only the trivial one
    chk = H.recheck(o, periods=4)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
    assert chk["period_error"] < 1e-8
    assert not o.sliding


def test_hysteresis_branch_follows_the_closed_form(hyst):
    from workbench.continuation import ContinuationOptions

    _m, o = hyst
    br = H.continue_hybrid(o, "eps", options=ContinuationOptions(
        p_max=2.5, ds=0.05, ds_max=0.2, stops=(1.0,), max_time=60))
    assert br.status == "success", br.message
    eps = np.array([r["eps"] for r in br.rows])
    assert eps.max() == pytest.approx(2.5) and len(br.rows) > 5
    err = max(abs(r["period"] - hysteresis_period(1.0, 2.0, 1.5, r["eps"])) for r in br.rows)
    assert err < 1e-9
    user = [s for s in br.special_points if s.kind == "USER"]
    assert len(user) == 1 and abs(user[0].parameter - 1.0) < 1e-10
    o2 = br.points[user[0].index].orbit()
    assert abs(o2.period - hysteresis_period(1.0, 2.0, 1.5, 1.0)) < 1e-10


def linear_two_relay(values, c1, c2):
    A, B, _ = aguilar.linear_plant(values)
    x, p = ca.SX.sym("x", 4), ca.SX.sym("p", 2)
    return H.two_relay_feedback("aguilar_linear", x, p, ["eta", "deta", "ddeta", "p1"],
                                ["c1", "c2"], {"c1": c1, "c2": c2},
                                lambda u: ca.mtimes(ca.DM(A), x) + ca.DM(B) * u,
                                x[0], x[1], p[0], p[1])


@pytest.fixture(scope="module")
def linear_relay():
    values = aguilar.linearised_loop().param_values()
    d = R.design(values, 12.0, 0.005)
    exact = R.exact_orbit(values, d.c1, d.c2, 12.0, 0.005)
    m = linear_two_relay(values, d.c1, d.c2)
    o = H.orbit_from_simulation(m, 1.1 * exact.x0, "++", t_transient=2.0, start="++",
                                periods_max=4)
    return values, d, exact, m, o


def test_linear_plant_relay_orbit_matches_matrix_exponential(linear_relay):
    _values, _d, exact, _m, o = linear_relay
    assert exact.status == "success" and o.status == "success", o.message
    assert [t.source for t in o.sequence] == ["++", "+-", "--", "-+"]
    assert abs(o.period - exact.period) < 1e-10 * exact.period
    assert np.max(np.abs(o.durations - np.array(exact.tau))) < 1e-10 * exact.period
    scale = np.max(np.abs(exact.x0))
    assert np.max(np.abs(o.x0 - exact.x0)) < 1e-10 * scale
    amp = o.switches[0]["x_minus"][0]               # y at the switch y' = 0
    assert abs(amp - exact.amplitude) < 1e-10 * exact.amplitude
    # saltation monodromy: the same multipliers as the segment-map product of relay.py
    mu_c = np.sort(np.abs(o.multipliers))
    mu_e = np.sort(np.abs(exact.multipliers))
    assert np.max(np.abs(mu_c - mu_e)) < 1e-8
    assert o.stable == exact.stable and not o.sliding


def test_linear_plant_relay_orbit_by_simulation_and_poincare_map(linear_relay):
    *_, o = linear_relay
    chk = H.recheck(o, periods=3)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
    assert chk["period_error"] < 1e-8
    mu_fd = H.poincare_multipliers(o)
    nt = o.nontrivial
    nt = nt[np.argsort(-np.abs(nt))]
    assert np.max(np.abs(mu_fd - nt)) < 1e-5


def test_linear_plant_relay_orbit_from_the_describing_function_guess(linear_relay):
    values, d, exact, m, _o = linear_relay
    Om, A1 = d.omega, d.A1
    G = 1 / (1j * values["J1"] * Om + values["K"])       # p1 from eta: p1' = eta/J1 - K p1/J1

    def guess(t):          # y = A1 sin(Omega t), from its upward zero crossing
        return np.array([A1 * np.sin(Om * t), A1 * Om * np.cos(Om * t),
                         -A1 * Om ** 2 * np.sin(Om * t),
                         A1 * abs(G) / values["J1"] * np.sin(Om * t + np.angle(G))])

    seq = [m.transitions[k] for k in (("++", "dy"), ("+-", "y"), ("--", "dy"), ("-+", "y"))]
    o = H.orbit_from_guess(m, seq, [np.pi / (2 * Om)] * 4, guess)
    assert o.status == "success", o.message
    assert abs(o.period - exact.period) < 1e-10 * exact.period


def impact_oscillator():
    """x'' = -x + 2 zeta x' (energy grows) above a stop at x = -b, v -> -r v there."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 3)
    ze, b, r = p[0], p[1], p[2]
    return H.impact_model("impact", x, p, ["x", "v"], ["zeta", "b", "r"],
                          {"zeta": 0.1, "b": 0.5, "r": 0.6},
                          ca.vertcat(x[1], -x[0] + 2 * ze * x[1]), x[0] + b,
                          ca.vertcat(x[0], -r * x[1]))


def test_impact_orbit_reset_jacobian_against_poincare_map():
    m = impact_oscillator()
    o = H.orbit_from_simulation(m, [0.0, 1.0], "free", t_transient=40.0)
    assert o.status == "success", o.message
    assert len(o.sequence) == 1
    chk = H.recheck(o, periods=3)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
    assert np.max(np.abs(H.poincare_multipliers(o) - o.nontrivial)) < 1e-5
    assert abs(o.x0[0] + 0.5) < 1e-12 and o.x0[1] > 0        # starts at the stop, leaving


def test_dead_zone_and_coulomb_orbits_by_simulation():
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 3)
    ze, k, dl = p[0], p[1], p[2]
    dz = H.dead_zone_feedback("dead_zone", x, p, ["x", "v"], ["zeta", "k", "delta"],
                              {"zeta": 0.1, "k": 1.0, "delta": 0.5},
                              lambda u: ca.vertcat(x[1], -x[0] + 2 * ze * x[1] - k * u),
                              x[1], dl)
    q = ca.SX.sym("q", 2)
    ze2, Fc = q[0], q[1]
    cf = H.coulomb_friction("coulomb", x, q, ["x", "v"], ["zeta", "Fc"],
                            {"zeta": 0.1, "Fc": -0.1},
                            lambda F: ca.vertcat(x[1], -x[0] - 2 * ze2 * x[1] + F), x[1], Fc)
    for m, mode, n_seg in ((dz, "inside", 4), (cf, "v+", 2)):
        o = H.orbit_from_simulation(m, [0.0, 0.3], mode, t_transient=25.0)
        assert o.status == "success", o.message
        assert len(o.sequence) == n_seg
        chk = H.recheck(o, periods=2)
        assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
        assert np.max(np.abs(H.poincare_multipliers(o) - o.nontrivial)) < 1e-5
        assert o.stable and abs(o.trivial_error) < 1e-8


def test_bad_input_names_the_argument(hyst):
    m, _o = hyst
    with pytest.raises(InputError, match="sequence\\[0\\].target"):
        H.Segments(m, [m.transitions[("u-", "y+eps")]], H.HybridOptions())
    with pytest.raises(InputError, match="HybridOptions.degree"):
        H.HybridOptions(degree=0)
    with pytest.raises(InputError, match="x0"):
        H.simulate(m, [0.0, 1.0], "u+", t_final=1.0)
    with pytest.raises(InputError, match="mode"):
        H.simulate(m, [0.0], "nowhere", t_final=1.0)
    from workbench.papers.aguilar import relay_branch as RB

    with pytest.raises(InputError, match="recheck_periods"):
        RB.relay_branch(recheck_periods=-1)
    with pytest.raises(InputError, match="omega_range"):
        RB.relay_branch(omega0=12.0, omega_range=(13.0, 20.0))
    x, p = ca.SX.sym("x", 1), ca.SX.sym("p", 1)
    with pytest.raises(InputError, match="transitions\\[0\\].mode"):
        H.HybridModel("m", x, p, ["x"], ["a"], {"a": 1.0}, {"m": -x}, {"s": x},
                      [H.Transition("m", "s", "other")])


def test_pendulum_relay_orbit_is_the_linear_plant_orbit(linear_relay):
    """(3) and (5) linearise (1) exactly: the pendulum's relay orbit (collocated on the
    nonlinear vector field in q) is the matrix-exponential orbit of (6)."""
    from workbench.papers.aguilar import relay_branch as RB

    values, d, exact, _m, _o = linear_relay
    o = RB.start_orbit(values, 12.0, 0.005)
    assert o.status == "success", o.message
    assert abs(o.period - exact.period) < 1e-10 * exact.period
    assert np.max(np.abs(o.durations - np.array(exact.tau))) < 1e-10 * exact.period
    row = RB._row(values, 0.005, 12.0, o)
    assert abs(row["A_orbit"] - exact.amplitude) < 1e-9 * exact.amplitude
    assert abs(row["omega_orbit"] - row["omega_linear"]) < 1e-10 * row["omega_linear"]
    assert row["c1"] == pytest.approx(d.c1, rel=1e-12)
    # the errata: about 1.5 % frequency error of the describing function at Omega = 12
    assert 1.0 < row["df_error_pct"] < 2.0
    chk = H.recheck(o, periods=2)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8


@pytest.mark.slow
def test_pendulum_relay_branch_in_omega():
    from workbench.continuation import ContinuationOptions
    from workbench.papers.aguilar import relay_branch as RB

    rb = RB.relay_branch(omega_range=(10.0, 13.0), options=ContinuationOptions(
        p_min=10.0, p_max=13.0, ds=0.02, ds_max=0.1, max_time=600))
    assert rb.status == "success", rb.message
    om = [r["Omega"] for r in rb.rows]
    assert min(om) == pytest.approx(10.0) and max(om) == pytest.approx(13.0)
    assert rb.max_linear_gap < 1e-9
    values = aguilar.linearised_loop().param_values()
    for r in rb.rows:            # the path: the relays of (13)-(16) at each Omega
        d = R.design(values, r["Omega"], 0.005)
        assert r["c1"] == pytest.approx(d.c1, rel=1e-10)
        assert r["c2"] == pytest.approx(d.c2, rel=1e-10)
    cross = [s for s in rb.special_points if s["kind"] == "DF_ERROR_1%"]
    assert len(cross) == 1 and 10.0 < cross[0]["Omega"] < 12.0


@pytest.mark.slow
def test_relay_branch_of_the_linear_plant_ends_at_a_grazing():
    """Down in Omega the y' = 0 switch of the segments ++ and -- turns tangential (the
    period grows without bound): the branch ends there, where the matrix-exponential
    orbit of relay.py loses its transversality too."""
    from workbench.continuation import ContinuationOptions

    values = aguilar.linearised_loop().param_values()
    d = R.design(values, 6.0, 0.005)
    m = linear_two_relay(values, d.c1, d.c2)
    ex = R.exact_orbit(values, d.c1, d.c2, 6.0, 0.005)
    o = H.orbit_from_simulation(m, ex.x0, "++", t_transient=2.0, start="++")
    assert abs(o.period - ex.period) < 1e-10 * ex.period

    def path(om):
        dd = R.design(values, om, 0.005)
        return np.array([dd.c1, dd.c2])

    br = H.continue_hybrid(o, "Omega", path=path, value=6.0, direction=-1,
                           param_scale=6.0, options=ContinuationOptions(
                               p_min=3.0, p_max=7.0, ds=0.02, ds_max=0.1, max_time=300))
    assert br.status == "structure_mismatch" and "grazing" in br.message, br.message
    last = br.rows[-1]
    assert 4.55 < last["Omega"] < 4.7 and last["grazing_switch"] in (0, 2)
    dd = R.design(values, last["Omega"], 0.005)
    ex2 = R.exact_orbit(values, dd.c1, dd.c2, last["Omega"], 0.005)
    assert ex2.status == "success"
    assert abs(ex2.period - last["period"]) < 1e-8 * last["period"]
    assert ex2.transversality < 1e-4 * ex.transversality


def test_continue_cycles_accepts_a_hybrid_start(hyst):
    """wb.continue_cycles dispatches a hybrid orbit to continue_hybrid in the one
    convention: both ways within the interval, against the closed form."""
    import workbench as wb

    m, o = hyst
    br = wb.continue_cycles(m, "eps", o, (0.1, 1.0), direction="both",
                            options=wb.ContinuationOptions(ds=0.05, ds_max=0.2,
                                                           max_time=60))
    assert br.status == "success", br.message
    eps = np.array([r["eps"] for r in br.rows])
    assert eps.min() == pytest.approx(0.1) and eps.max() == pytest.approx(1.0)
    assert np.all(np.diff(eps) > 0)           # joined through the start, once
    err = max(abs(r["period"] - hysteresis_period(1.0, 2.0, 1.5, r["eps"]))
              for r in br.rows)
    assert err < 1e-9
    with pytest.raises(InputError, match="params"):
        wb.continue_cycles(m, "eps", o, (0.1, 1.0), {"a": 2.0})
    with pytest.raises(InputError, match="start eps"):
        wb.continue_cycles(m, "eps", o, (0.5, 1.0))
    with pytest.raises(InputError, match="parameter"):
        wb.continue_cycles(m, "zeta", o, (0.1, 1.0))


def test_workbench_continue_on_a_model_file_with_switching_surfaces(cli, tmp_path):
    """`workbench continue` on examples/relay_first_order.py: the first orbit from the
    file's simulation start, the branch both ways, its table and figure, exit 0; the
    periods and amplitudes against the closed form of the file's docstring."""
    import json
    from pathlib import Path

    ex = Path(__file__).resolve().parent.parent / "examples" / "relay_first_order.py"
    out = tmp_path / "out"
    r = cli("continue", str(ex), "--param", "eps", "--range", "0.1", "2.5", "--set",
            "c=1.5", "--out", str(out), "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "success" and s["start"]["period"] == pytest.approx(
        hysteresis_period(1.0, 2.0, 1.5, 0.3), rel=1e-10)
    eps = np.array([row["eps"] for row in s["rows"]])
    assert eps.min() == pytest.approx(0.1) and eps.max() == pytest.approx(2.5)
    for row in s["rows"]:
        T = hysteresis_period(1.0, 2.0, 1.5, row["eps"])
        # the corrector stops at a residual of 1e-10 (ContinuationOptions.tol), which
        # leaves about 1e-9 of the period on the shortest orbits
        assert abs(row["period"] - T) < 1e-8 * T
        assert abs(row["x_max"] - row["eps"]) < 1e-9 and abs(row["x_min"] + row["eps"]) < 1e-9
    for ext in ("csv", "md", "tex"):
        assert (out / f"branch.{ext}").exists()
    assert (out / "branch.pdf").exists() and (out / "branch.png").exists()
    assert all(c["outcome"] == "passed" for c in s["checks"])
    for args, needle in ((["--set", "eps=1"], "--set"), (["--mode", "up"], "--mode"),
                         (["--depth", "1"], "--depth")):
        r = cli("continue", str(ex), "--param", "eps", "--range", "0.1", "2.5", *args,
                "--out", str(tmp_path / "bad"), cwd=tmp_path)
        lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
        assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr


def test_workbench_continue_from_the_guess_of_a_model_file(cli, tmp_path):
    """A model file whose start() is a guess (segment sequence, durations, a rough
    triangle wave): no simulation, Newton converges it to the closed-form orbit."""
    import json
    import textwrap
    from pathlib import Path

    ex = Path(__file__).resolve().parent.parent / "examples" / "relay_first_order.py"
    f = tmp_path / "guess.py"
    f.write_text(ex.read_text() + textwrap.dedent('''

        def start():
            def x(t):            # -eps -> eps in 0.25 s, back in 0.25 s (T is 0.405)
                return [-0.3 + 2.4 * t if t < 0.25 else 0.3 - 2.4 * (t - 0.25)]
            return {"sequence": [("u+", "y-eps"), ("u-", "y+eps")],
                    "durations": [0.25, 0.25], "x": x}
        '''))
    out = tmp_path / "out"
    r = cli("continue", str(f), "--param", "eps", "--range", "0.2", "0.6", "--no-figures",
            "--out", str(out), "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    man = json.loads((out / "manifest.json").read_text())
    assert man["settings"]["start"]["from"] == "guess"
    assert s["start"]["period"] == pytest.approx(hysteresis_period(1.0, 2.0, 1.5, 0.3),
                                                 rel=1e-10)
    assert [r_["eps"] for r_ in s["rows"]][0] == pytest.approx(0.2)


def coulomb_driven_oscillator(zeta=0.1, Fc=-0.1):
    """x'' + 2 zeta x' + x = -Fc sign(x') (Fc < 0: a drive along the velocity)."""
    x, q = ca.SX.sym("x", 2), ca.SX.sym("q", 2)
    return H.coulomb_friction("coulomb", x, q, ["x", "v"], ["zeta", "Fc"],
                              {"zeta": zeta, "Fc": Fc},
                              lambda F: ca.vertcat(x[1], -x[0] - 2 * q[0] * x[1] + F), x[1],
                              q[1])


def test_coulomb_builder_closed_form_orbit():
    """Closed form: between two zeros of x' the motion is a damped oscillation about
    c = -Fc sign(x'), whose velocity vanishes again after exactly pi / omega_d
    (omega_d = sqrt(1 - zeta^2)) with the offset from c scaled by -r, r =
    exp(-zeta pi / omega_d).  So T = 2 pi / omega_d at every amplitude, the symmetric
    orbit turns at +-X with X = c (1 + r) / (1 - r), and the return map of the
    turning point has the slope r^2: the non-trivial multiplier (with saltation)."""
    zeta, c = 0.1, 0.1
    wd = np.sqrt(1 - zeta ** 2)
    r = np.exp(-zeta * np.pi / wd)
    o = H.orbit_from_simulation(coulomb_driven_oscillator(zeta, -c), [0.0, 0.3], "v+",
                                t_transient=25.0)
    assert o.status == "success", o.message
    assert abs(o.period - 2 * np.pi / wd) < 1e-10
    _t, X = o.states()
    assert abs(X[:, 0].max() - c * (1 + r) / (1 - r)) < 1e-10
    assert abs(X[:, 0].min() + c * (1 + r) / (1 - r)) < 1e-10
    assert abs(o.nontrivial[0] - r ** 2) < 1e-9 and abs(o.trivial_error) < 1e-9
    assert not o.sliding


# --------------------------------------------- sliding (Filippov): a stick-slip oscillator
def belt_oscillator(F=1.0, v0=0.5, gamma=0.1):
    """A mass on a spring, dragged by a belt at speed v0 through Coulomb friction:
    x'' + x = F sgn(v0 - x') + gamma (x' - v0), relative velocity v0 - x'.

    The friction sgn(vr) (F - gamma |vr|) decreases with the relative speed (the
    Stribeck effect, Leine et al. 1998) and has the same static and kinetic level F at
    vr = 0.  Surface h = x' - v0; modes ``"v-"`` (x' < v0, force +F) and ``"v+"``."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 3)
    return H.coulomb_friction("belt", x, p, ["x", "v"], ["F", "v0", "gamma"],
                              {"F": F, "v0": v0, "gamma": gamma},
                              lambda f: ca.vertcat(x[1], -x[0] + f + p[2] * (x[1] - p[1])),
                              x[1] - p[1], p[0])


def stick_slip_closed_form(F, v0, gamma):
    """The stick-slip orbit of :func:`belt_oscillator`.

    Stick: on h = 0 both fields point into the surface (h_x f- = F - x > 0, h_x f+ =
    -F - x < 0) for |x| < F; Filippov's a = (F - x) / (2 F) gives x' = v0, v' = 0: the
    mass rides on the belt until the spring force reaches the static level, x = F
    (a = 0, the exit into "v-").  Slip from (F, v0) in "v-": with xi = x - x_e,
    x_e = F - gamma v0, xi'' - gamma xi' + xi = 0, so that xi = e^{s t} (A cos w t +
    B sin w t), s = gamma / 2, w = sqrt(1 - s^2), A = xi(0) = gamma v0, B = (v0 - s A) / w
    (xi'(0) = v0).  The velocity first falls (v'' = -v0 at t = 0: the exit is tangential)
    and returns to v0 at the first root t1 in (pi / w, 2 pi / w) of xi'(t1) = v0 (the
    spiral grows, so the return is transversal), at x1 = x_e + xi(t1), |x1| < F: it
    sticks again.  Stick time t_s = (F - x1) / v0, period T = t1 + t_s.  Entry into
    sliding loses the direction across the surface (h_x S = 0): with the trivial one, the
    multipliers are exactly 1 and 0 (two states).  (With gamma = 0 the slip is the
    circle of radius v0 about (F, 0), which returns to the belt speed tangentially at
    x = F: stick time 0 and a continuum of orbits inside; gamma > 0 makes the stick-slip
    orbit isolated.)  Returns (t1, t_s, T, x1)."""
    from scipy.optimize import brentq

    s = gamma / 2
    w = np.sqrt(1 - s * s)
    A = gamma * v0
    B = (v0 - s * A) / w

    def xi(t):
        return np.exp(s * t) * (A * np.cos(w * t) + B * np.sin(w * t))

    def v(t):
        return np.exp(s * t) * ((s * A + w * B) * np.cos(w * t) + (s * B - w * A)
                                * np.sin(w * t))

    t1 = brentq(lambda t: v(t) - v0, np.pi / w, 2 * np.pi / w, xtol=1e-15, rtol=1e-15)
    x1 = F - gamma * v0 + xi(t1)
    ts = (F - x1) / v0
    return t1, ts, t1 + ts, x1


def test_stick_slip_orbit_against_its_closed_form():
    F, v0, gamma = 1.0, 0.5, 0.1
    t1, ts, T, x1 = stick_slip_closed_form(F, v0, gamma)
    assert abs(x1) < F
    m = belt_oscillator(F, v0, gamma)
    # found by an event-driven simulation that follows the sliding motion
    o = H.orbit_from_simulation(m, [0.0, 0.0], "v-", t_transient=40.0)
    assert o.status == "success", o.message
    sm = "slide v (v- | v+)"
    assert [(tr.source, tr.surface, tr.target) for tr in o.sequence] == [
        (sm, sm + ".exit-", "v-"), ("v-", "v", sm)]
    assert abs(o.period - T) < 1e-10
    assert abs(o.durations[0] - ts) < 1e-10 and abs(o.durations[1] - t1) < 1e-10
    _t, X = o.states()
    assert np.max(np.abs(X[:o.segments.nodes, 1] - v0)) < 1e-12   # sticks: x' = v0
    assert abs(o.switches[1]["x_minus"][0] - x1) < 1e-10
    mu = np.sort(np.abs(o.multipliers))
    assert mu[0] < 1e-10 and abs(mu[1] - 1) < 1e-10
    # entry into sliding: h_x S = 0 (di Bernardo et al. 2008, (2.57)); exit: S = I
    assert np.max(np.abs(np.array([0.0, 1.0]) @ o.switches[1]["saltation"])) < 1e-14
    assert np.max(np.abs(o.switches[0]["saltation"] - np.eye(2))) < 1e-12
    # the event-driven simulation with sliding, over three periods
    chk = H.recheck(o, periods=3)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8, chk
    assert chk["period_error"] < 1e-8
    # from elsewhere: the simulation sticks, slips and lands on the same orbit
    sim = H.simulate(m, [-0.5, 0.5], "v-", t_final=5 * T, sliding=True)
    assert sim.status == "success", sim.message
    stick = [e for e in sim.events if e["target"] == sm]
    assert len(stick) >= 4 and abs(stick[-1]["x_minus"][0] - x1) < 1e-10
    assert abs((stick[-1]["t"] - stick[-2]["t"]) - T) < 1e-10
    # without ``sliding`` the run stops where the sticking starts (as before)
    assert H.simulate(m, [0.0, 0.0], "v-", t_final=40.0).status == "zeno"


def test_sliding_mode_bad_input():
    m = belt_oscillator()
    with pytest.raises(InputError, match="minus"):
        m.sliding_mode("v", "nope", "v+")
    with pytest.raises(InputError, match="surface"):
        m.sliding_mode("v", "v+", "v-")          # plus and minus the wrong way round
    o = H.orbit_from_simulation(m, [0.0, 0.0], "v-", t_transient=40.0)
    with pytest.raises(InputError, match="switch"):
        H.insert_sliding(o, 0)                   # the exit from sliding, not a crossing
    with pytest.raises(InputError, match="switch"):
        H.insert_sliding(o, 5)


# ------------------------------------------- events along a branch: a forced impact oscillator
FORCED = {"omega": 2.5, "zeta": 0.05, "r": 0.8, "sigma": -0.1, "kappa": 1.0}


def forced_impact_oscillator():
    """x'' + 2 zeta x' + x = cos(omega t) below a stop at x = sigma, v -> -r v there.

    The forcing is made autonomous by the oscillator (c, s) whose attracting cycle
    c = cos(omega t), s = sin(omega t) is exact (radius 1, radial multiplier
    exp(-2 kappa T)), so that the single-impact orbits of period T = 2 pi / omega are
    isolated and have a closed form (:func:`forced_impact_closed_form`)."""
    x, p = ca.SX.sym("x", 4), ca.SX.sym("p", 5)
    om, ze, r, sig, ka = (p[i] for i in range(5))
    rad = 1 - x[2] ** 2 - x[3] ** 2
    f = ca.vertcat(x[1], -x[0] - 2 * ze * x[1] + x[2], -om * x[3] + ka * x[2] * rad,
                   om * x[2] + ka * x[3] * rad)
    return H.impact_model("forced_impact", x, p, ["x", "v", "c", "s"], list(FORCED),
                          FORCED, f, sig - x[0], ca.vertcat(x[0], -r * x[1], x[2], x[3]))


def _forced_parts(om, ze):
    """Particular solution a cos + b sin of x'' + 2 ze x' + x = cos(om t), the period
    and the homogeneous flow exp(A t), A = [[0, 1], [-1, -2 ze]], in closed form."""
    D = (1 - om ** 2) ** 2 + 4 * ze ** 2 * om ** 2
    wd = np.sqrt(1 - ze ** 2)

    def E(t):
        t = np.asarray(t, float)
        ex, c, s = np.exp(-ze * t), np.cos(wd * t), np.sin(wd * t)
        return ex[..., None, None] * np.stack(
            [np.stack([c + ze / wd * s, s / wd], -1),
             np.stack([-s / wd, c - ze / wd * s], -1)], -2)

    return (1 - om ** 2) / D, 2 * ze * om / D, 2 * np.pi / om, E


def forced_impact_closed_form(sig, om=2.5, ze=0.05, r=0.8):
    """The single-impact orbits of period T (the impact at the forcing phase phi, the
    velocity v before it) and the fold sigma of the family.

    Periodicity z- = exp(A T) z+ of y = x - x_p, with z+- = (sig - x_p, -+r v - x_p'),
    eliminates v: C cos phi + S sin phi = -alpha sig, two solutions where
    |alpha sig| < rho = |(C, S)|, which merge at the fold |sig| = rho / |alpha|."""
    a, b, T, Ef = _forced_parts(om, ze)
    E = Ef(T)
    al = r * E[0, 1] * E[1, 0] - (1 + r * E[1, 1]) * (E[0, 0] - 1)
    be = E[0, 1] * (1 + r)
    C, S = be * om * b - al * a, -al * b - be * om * a
    rho = np.hypot(C, S)
    out = []
    for sgn in (1, -1):
        phi = np.arctan2(S, C) + sgn * np.arccos(np.clip(-al * sig / rho, -1, 1))
        q = sig - (a * np.cos(phi) + b * np.sin(phi))
        wp = om * (b * np.cos(phi) - a * np.sin(phi))
        out.append((phi % (2 * np.pi), ((E[0, 0] - 1) * q - E[0, 1] * wp) / (r * E[0, 1])))
    return out, rho / abs(al)


def _forced_path(sig, which, om=2.5, ze=0.05, r=0.8):
    """x(t) and x'(t) from the impact of orbit ``which`` (closed form)."""
    a, b, T, Ef = _forced_parts(om, ze)
    phi, v = forced_impact_closed_form(sig, om, ze, r)[0][which]
    t0 = phi / om
    z0 = np.array([sig - a * np.cos(phi) - b * np.sin(phi),
                   -r * v - om * (b * np.cos(phi) - a * np.sin(phi))])

    def x(t):
        return a * np.cos(om * t) + b * np.sin(om * t) + (Ef(t - t0) @ z0)[..., 0]

    def dx(t):
        return om * (b * np.cos(om * t) - a * np.sin(om * t)) + (Ef(t - t0) @ z0)[..., 1]

    return t0, T, x, dx


def _forced_impact_map(sig, phi, v, om=2.5, ze=0.05, r=0.8):
    """The impact map (phi_n, v_n) -> (phi_n+1, v_n+1) of the closed-form flow: from an
    impact at the forcing phase phi with the velocity v before it, the next impact (its
    time by brentq on the closed-form x(t) - sigma)."""
    from scipy.optimize import brentq

    a, b, T, Ef = _forced_parts(om, ze)
    t0 = phi / om
    z0 = np.array([sig - a * np.cos(phi) - b * np.sin(phi),
                   -r * v - om * (b * np.cos(phi) - a * np.sin(phi))])

    def g(t):
        return a * np.cos(om * t) + b * np.sin(om * t) + (Ef(t - t0) @ z0)[..., 0] - sig

    ts = t0 + np.linspace(1e-9, 1.5 * T, 3001)
    gs = g(ts)
    k = np.nonzero((gs[:-1] < 0) & (gs[1:] >= 0))[0][0]
    t1 = brentq(g, ts[k], ts[k + 1], xtol=1e-15, rtol=1e-15)
    z1 = Ef(t1 - t0) @ z0
    return np.array([om * t1, om * (b * np.cos(om * t1) - a * np.sin(om * t1)) + z1[1]])


def _forced_impact_map_jacobian(sig, which=0, h=1e-6):
    """The impact map (:func:`_forced_impact_map`) differentiated by central
    differences at the closed-form orbit ``which``."""
    phi0, v0 = forced_impact_closed_form(sig)[0][which]

    def P(phi, v):
        return _forced_impact_map(sig, phi, v)

    J = np.zeros((2, 2))
    for i in range(2):
        d = np.zeros(2)
        d[i] = h
        J[:, i] = (P(phi0 + d[0], v0 + d[1]) - P(phi0 - d[0], v0 - d[1])) / (2 * h)
    return J


@pytest.fixture(scope="module")
def forced():
    m = forced_impact_oscillator()
    o = H.orbit_from_simulation(m, [0.0, 0.0, 1.0, 0.0], "free", t_transient=80.0,
                                options=H.HybridOptions(ntst=10))
    return m, o


def test_forced_impact_orbit_against_its_closed_form(forced):
    _m, o = forced
    assert o.status == "success", o.message
    (phi, v), _ = forced_impact_closed_form(-0.1)[0][0], None
    T = 2 * np.pi / 2.5
    assert abs(o.period - T) < 1e-10
    assert abs(np.arctan2(o.x0[3], o.x0[2]) % (2 * np.pi) - phi) < 1e-10
    assert abs(-o.x0[1] / 0.8 - v) < 1e-10 and abs(o.x0[0] + 0.1) < 1e-12
    mu = o.nontrivial[np.argsort(-np.abs(o.nontrivial))]
    # the impact map's two multipliers: their product is r^2 exp(-2 zeta T) (the flow
    # contracts areas by exp(-2 zeta T), the impact by r at equal impact speeds); the
    # forcing oscillator's radial one is exp(-2 kappa T)
    assert abs(mu[0] * mu[1] - 0.8 ** 2 * np.exp(-2 * 0.05 * T)) < 1e-9
    assert abs(mu[2] - np.exp(-2 * T)) < 1e-9
    mu_map = np.linalg.eigvals(_forced_impact_map_jacobian(-0.1))
    assert np.max(np.abs(np.sort_complex(mu[:2]) - np.sort_complex(mu_map))) < 1e-6
    chk = H.recheck(o, periods=3)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8


def test_forced_impact_branch_period_doubling_then_grazing_end(forced):
    """Up in sigma: a period doubling, where the closed-form impact map has a
    multiplier -1, then the grazing impact (v -> 0) at sigma = the amplitude of the
    non-impacting response 1 / sqrt(D), where the branch ends on the located point."""
    from scipy.optimize import brentq

    from workbench.continuation import ContinuationOptions

    _m, o = forced
    br = H.continue_hybrid(o, "sigma", options=ContinuationOptions(
        p_max=1.0, ds=0.02, ds_max=0.1, max_time=60))
    assert br.status == "structure_mismatch", br.message
    pd = br.specials("PD")
    # the branch point test does not vanish at a period doubling (G_z stays regular)
    assert len(pd) == 1 and not br.specials("LPC") and not br.specials("BPC")
    pd_ref = brentq(lambda s: np.linalg.det(np.eye(2) + _forced_impact_map_jacobian(s)),
                    0.05, 0.11, xtol=1e-14)
    assert abs(pd[0].parameter - pd_ref) < 1e-8
    mu = br.rows[pd[0].index]["multipliers"]
    assert np.min(np.abs(mu + 1)) < 1e-6
    om, ze = 2.5, 0.05
    sig_g = 1 / np.sqrt((1 - om ** 2) ** 2 + 4 * ze ** 2 * om ** 2)
    last = br.rows[-1]
    assert last["special"] == "TRANSVERSAL" and "grazing at sigma" in br.message
    assert abs(last["sigma"] - sig_g) < 1e-9
    assert all(H._valid(r) for r in br.rows[:-1])      # no virtual orbit kept


def test_forced_impact_branch_fold_then_interior_grazing(forced):
    """Down in sigma: the fold where the two closed-form orbits merge, then, on the
    other orbit, the interior maximum of x rises to the stop: the interior grazing
    (located on the collocation polynomial, between nodes) ends the branch."""
    from scipy.optimize import brentq

    from workbench.continuation import ContinuationOptions

    _m, o = forced
    br = H.continue_hybrid(o, "sigma", direction=-1, options=ContinuationOptions(
        p_min=-2.0, ds=0.02, ds_max=0.1, max_time=60))
    assert br.status == "structure_mismatch", br.message
    lpc = br.specials("LPC")
    _orbits, fold = forced_impact_closed_form(-0.1)
    assert len(lpc) == 1 and abs(lpc[0].parameter + fold) < 1e-9
    # the branch point test keeps its sign through a fold (only the tangent turns)
    assert not br.specials("BPC")

    def interior_max(sig):        # the largest interior maximum of x on orbit 1
        t0, T, x, dx = _forced_path(sig, 1)
        ts = t0 + np.linspace(0, T, 2001)[1:-1]
        g = dx(ts)
        ks = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0]
        tm = max((brentq(dx, ts[k], ts[k + 1], xtol=1e-15) for k in ks), key=x)
        return float(x(tm)), tm - t0

    sig_i = brentq(lambda s: interior_max(s)[0] - s, -0.38, -0.34, xtol=1e-15)
    last = br.rows[-1]
    assert last["special"] == "GRAZING" and "interior grazing" in br.message
    # the polynomial between the mesh points is accurate to O(h^(d+1)), not to the
    # superconvergent O(h^(2d)) of the period: 4e-9 on ntst = 10 (1e-11 on 20)
    assert abs(last["sigma"] - sig_i) < 1e-8
    assert abs(last["grazing_time"] - interior_max(sig_i)[1]) < 1e-6
    assert all(H._valid(r) for r in br.rows[:-1])


def van_der_pol_on_a_belt():
    """x'' - mu (1 - x^2) x' + x = F sgn(v0 - x'): a self-excited oscillator with Coulomb
    friction against a belt at v0; its slipping cycle crosses x' = v0 twice per period
    and, as F grows, starts to stick (the v+ field at a downward crossing turns back:
    the onset of sliding), then stick-slips."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 3)
    return H.coulomb_friction("vdp_belt", x, p, ["x", "v"], ["F", "v0", "mu"],
                              {"F": 0.5, "v0": 0.2, "mu": 1.0},
                              lambda f: ca.vertcat(x[1], -x[0] + p[2] * (1 - x[0] ** 2)
                                                   * x[1] + f), x[1] - p[1], p[0])


def test_continuation_through_the_onset_of_sliding():
    """The slipping branch in F ends at the located SLIDING point; the onset solved on
    the sequence with a sticking segment of zero length (Newton, the sticking time held
    at 0, F free) is the same point; past it the sticking time grows from 0, the
    multipliers are 1 and 0, and each orbit is re-checked by a simulation that follows
    the sticking."""
    from workbench.continuation import ContinuationOptions

    m = van_der_pol_on_a_belt()
    o = H.orbit_from_simulation(m, [2.0, 0.0], "v-", t_transient=40.0)
    assert o.status == "success" and o.segments.S == 2, o.message
    br = H.continue_hybrid(o, "F", options=ContinuationOptions(
        ds=0.05, ds_max=0.2, param_scale=1.0, max_time=60, p_min=0.0, p_max=2.0))
    assert br.status == "structure_mismatch" and "sliding starts" in br.message
    F_slide = br.rows[-1]["F"]
    new, on = H.continue_through_sliding(br)
    assert on.status == "success" and new is not None, on.message
    assert abs(on.parameters[0] - F_slide) < 1e-8       # two methods for the onset
    sm = "slide v (v- | v+)"
    j = next(i for i, tr in enumerate(on.sequence) if tr.source == sm)
    assert on.durations[j] == 0.0 and on.segments.S == 3
    rows = [r for r in new.rows if r["status"] == "success"]
    assert len(rows) >= 5 and rows[0]["F"] == pytest.approx(F_slide, abs=1e-8)
    stick = [r["durations"][j] for r in rows]
    assert stick[0] == 0.0 and all(b > a for a, b in zip(stick[:4], stick[1:5],
                                                          strict=True)), stick
    for r, pt in zip(new.rows, new.points, strict=True):
        if r["status"] != "success":
            continue
        mu = np.sort(np.abs(r["multipliers"]))
        # the trivial one is 1 to the discretisation error (up to 1.4e-10 measured on
        # these orbits, T ~ 10, at the default 20 intervals); the zero one is exact
        assert mu[0] < 1e-12 and abs(mu[1] - 1) < 1e-8
        if r["durations"][j] > 0:
            chk = H.recheck(pt.orbit(), periods=2)
            assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8, (r["F"], chk)
    # a branch that did not end at sliding is refused politely
    none, why = H.continue_through_sliding(new)
    assert none is None and why.status == "invalid"


def test_forced_impact_period_doubling_switch_onto_the_doubled_orbits(forced):
    """At the PD of the single-impact orbits, switch_hybrid follows the doubled orbits
    (two impacts per two forcing periods, the sequence taken twice): their period is
    exactly 2 T (the forcing's), each is a fixed point of the closed-form impact map
    taken twice but not once, and a simulation re-checks it."""
    from workbench.continuation import ContinuationOptions

    _m, o = forced
    opts = ContinuationOptions(p_max=1.0, ds=0.02, ds_max=0.1, max_time=60)
    br = H.continue_hybrid(o, "sigma", options=opts)
    pd = br.specials("PD")[0]
    nb = H.switch_hybrid(br, pd, opts)
    assert nb.rows[0]["special"] == "PD" and len(nb.rows) > 10, nb.message
    T = 2 * np.pi / 2.5
    # ntst = 10 per segment: the period is exact to the collocation's 1e-9 (the grazing
    # end of the doubled family, mu = 1e13, loses a few more digits)
    assert all(abs(r["period"] - 2 * T) < 1e-8 for r in nb.rows[1:-1])
    assert all(len(r["durations"]) == 2 for r in nb.rows)
    # supercritical: the doubled orbits are born at sigma > sigma_PD, stable
    assert nb.rows[1]["sigma"] > pd.parameter and nb.rows[1]["stable"]
    for i in (2, len(nb.rows) // 3):
        od = nb.points[i].orbit()
        sig = od.parameters[3]
        q = [(np.arctan2(x[3], x[2]), -x[1] / 0.8)          # after the impact, in (phi, v)
             for x in (od.x0, od.switches[0]["x_plus"])]
        q1 = _forced_impact_map(sig, *q[0])
        q2 = _forced_impact_map(sig, *q1)

        def dist(p, qq):
            dphi = (p[0] - qq[0] + np.pi) % (2 * np.pi) - np.pi
            return max(abs(dphi), abs(p[1] - qq[1]))
        assert dist(q1, q[1]) < 1e-7 and dist(q2, q[0]) < 1e-7     # period 2 of the map
        assert dist(q[0], q[1]) > 1e-3                             # not period 1
        chk = H.recheck(od, periods=3)
        assert chk["same_sequence"] and chk["switch_time_error"] < 1e-7
    with pytest.raises(InputError, match="special"):
        H.switch_hybrid(br, br.specials("TRANSVERSAL")[0], opts)


def test_family_ends_where_no_orbit_of_another_sequence_is_found(forced):
    """Past the grazing impact (sigma_g = 1 / sqrt(D)) the forced oscillator settles on
    the response that never reaches the stop: no event, no hybrid orbit; the family
    ends there with 'no_orbit' and the message says where."""
    from workbench.continuation import ContinuationOptions

    _m, o = forced
    fam = H.continue_hybrid(o, "sigma", options=ContinuationOptions(
        p_max=1.0, ds=0.02, ds_max=0.1, max_time=60), on_event="switch",
        switching=H.SwitchOptions(restart_periods=20.0))
    assert fam.status == "structure_mismatch" and fam.end["reason"] == "no_orbit", \
        fam.message
    sig_g = 1 / np.sqrt((1 - 2.5 ** 2) ** 2 + 4 * 0.05 ** 2 * 2.5 ** 2)
    assert len(fam.pieces) == 1 and not fam.events
    assert abs(fam.end["value"] - sig_g) < 1e-9 and "TRANSVERSAL" in fam.end["message"]
    assert fam.end["restart"] == pytest.approx(sig_g + 0.02, abs=1e-12)
    assert fam.end["orbit"].status != "success"


def pitchfork_relay():
    """The first-order hysteresis relay (x) with a pitchfork in the transverse state z:
    z' = (mu + k x) z - z^3.

    Symmetric orbits z = 0 at every mu, with the multiplier exp(mu T + k int x dt) =
    exp(mu T) in z (int x dt = 0 over the symmetric relay orbit): a branch point at mu
    = 0 exactly.  Beyond it, the pair +-z(t) with w = 1 / z^2 periodic of
    w' = -2 (mu + k x) w + 2 (closed form :func:`pitchfork_z0`) and the multiplier
    exp(-2 mu T) (int z^2 = mu T along them)."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 6)
    a, b, c, eps, mu, k = (p[i] for i in range(6))
    return H.relay_feedback("pitchfork", x, p, ["x", "z"], ["a", "b", "c", "eps", "mu", "k"],
                            {"a": 1.0, "b": 2.0, "c": 1.5, "eps": 0.3, "mu": -0.5, "k": 0.8},
                            lambda u: ca.vertcat(-a * x[0] + b * u,
                                                 (mu + k * x[0]) * x[1] - x[1] ** 3),
                            x[0], c, hysteresis=eps)


def pitchfork_z0(mu, a=1.0, b=2.0, c=1.5, eps=0.3, k=0.8):
    """|z| at the start of the u+ segment (x = -eps) on the asymmetric orbits: w(0) =
    2 int_0^T exp(-2 int_s^T (mu + k x)) ds / (1 - exp(-2 mu T)), x(t) the closed-form
    relay orbit (x' = -a x +- b c between -eps and eps), by quadrature."""
    from scipy.integrate import quad

    K, h = b * c / a, hysteresis_period(a, b, c, eps) / 2

    def X(t):                    # int_0^t x: the u+ half from -eps, then the u- half
        if t <= h:
            return K * t + (-eps - K) * (1 - np.exp(-a * t)) / a
        return X(h) - K * (t - h) + (eps + K) * (1 - np.exp(-a * (t - h))) / a

    T = 2 * h

    def f(s):
        return np.exp(-2 * (mu * (T - s) + k * (X(T) - X(s))))
    w0 = 2 * (quad(f, 0, h, epsabs=1e-15, epsrel=1e-13)[0]
              + quad(f, h, T, epsabs=1e-15, epsrel=1e-13)[0]) / (1 - np.exp(-2 * mu * T))
    return 1 / np.sqrt(w0)


def test_pitchfork_of_relay_orbits_located_and_switched():
    """The branch point test locates the symmetry breaking at mu = 0 (confirmed by a
    second multiplier at +1, with neither a PD nor a fold there); switch_hybrid follows
    both halves of the pitchfork, each against the closed form of z and of its
    multiplier, re-checked by simulation and a finite-difference Poincare map."""
    from workbench.continuation import ContinuationOptions

    m = pitchfork_relay()
    o = H.orbit_from_simulation(m, [0.0, 0.0], "u+", t_transient=3.0, start="u+")
    assert o.status == "success", o.message
    T = hysteresis_period(1.0, 2.0, 1.5, 0.3)
    assert abs(o.nontrivial[0] - np.exp(-0.5 * T)) < 1e-10
    # tol 1e-12: next to the pitchfork the slow multiplier exp(-2 mu T) ~ 1 amplifies
    # the corrector's residual in the states (HybridOptions notes): a corrector that
    # stopped at 5e-13 left z off by 2.8e-9 at mu = 0.005 (1 - mu = 0.004), Newton
    # at fixed mu from there brings it to 5e-11
    opts = ContinuationOptions(p_min=-1.0, p_max=1.0, ds=0.05, ds_max=0.2, max_time=60,
                               tol=1e-12)
    br = H.continue_hybrid(o, "mu", options=opts)
    assert br.status == "success", br.message
    bpc = br.specials("BPC")
    assert len(bpc) == 1 and not br.specials("PD") and not br.specials("LPC")
    # the test's zero (noisy at 1e-11: from an LU of the bordered Jacobian)
    assert abs(bpc[0].parameter) < 1e-9
    mu_b = H.nontrivial(br.rows[bpc[0].index]["multipliers"])
    assert np.min(np.abs(mu_b - 1)) < 1e-8
    for direction, sign in ((1, 1.0), (-1, -1.0)):
        nb = H.switch_hybrid(br, bpc[0], opts, direction=direction)
        assert nb.status == "success" and nb.rows[0]["special"] == "BPC", nb.message
        mus = np.array([r["mu"] for r in nb.rows])
        # the pitchfork's new branch leaves vertically (mu ~ z^2): its first points sit
        # at the branch point's mu to rounding
        assert mus.max() == pytest.approx(1.0) and np.all(mus[1:] > -1e-10)
        far = [i for i in range(1, len(nb.rows)) if mus[i] > 1e-3]
        assert len(far) > 5
        for i in far[::3]:
            r = nb.rows[i]
            od = nb.points[i].orbit()
            assert abs(r["period"] - T) < 1e-10
            assert abs(od.x0[0] + 0.3) < 1e-12
            assert abs(od.x0[1] - sign * pitchfork_z0(r["mu"])) < 5e-9
            fixed = H.solve_orbit(od.segments, od.w, od.parameters)
            assert abs(fixed.x0[1] - sign * pitchfork_z0(r["mu"])) < 2e-10
            assert abs(od.nontrivial[0] - np.exp(-2 * r["mu"] * T)) < 1e-8
        od = nb.points[len(nb.rows) // 2].orbit()
        chk = H.recheck(od, periods=3)
        assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
        assert abs(H.poincare_multipliers(od)[0] - od.nontrivial[0]) < 1e-5
        if direction == 1:
            first = nb
    # the same switch from the family driver, as the user asks (SwitchOptions)
    fam = H.continue_hybrid(o, "mu", options=opts, on_event="switch",
                            switching=H.SwitchOptions(branch_points=("BPC",)))
    assert fam.end["reason"] == "branch" and len(fam.branches) == 1, fam.message
    got = fam.branches[0]["branch"]
    assert fam.branches[0]["kind"] == "BPC" and len(got.rows) == len(first.rows)
    assert max(abs(a["z_max"] - b["z_max"]) for a, b in zip(got.rows, first.rows,
                                                            strict=True)) < 1e-12
    with pytest.raises(InputError, match="SwitchOptions.branch_points"):
        H.SwitchOptions(branch_points=("LPC",))


def _filtered_example():
    import runpy
    from pathlib import Path

    return runpy.run_path(str(Path(__file__).resolve().parent.parent / "examples"
                              / "relay_filtered.py"))


def filtered_relay():
    """The model of examples/relay_filtered.py: the hysteresis relay x' = -a x +- b c
    gain, its output filtered y' = 5 (x - y), the gain ``gamma`` above y = theta (modes
    'u+- lo' / 'u+- hi').

    Above y_max of the plain relay orbit (closed form :func:`filtered_relay_ymax`) its
    two segments never reach y = theta; below it they cross it (the interior grazing
    at theta = y_max) and the orbit has four segments."""
    return _filtered_example()["model"]()


def filtered_relay_ymax(**kw):
    """y_max of the plain relay orbit and its time after the u- segment's start (the
    closed form of examples/relay_filtered.py, ``ymax``)."""
    return _filtered_example()["ymax"](**kw)


def test_family_switches_at_an_interior_grazing():
    """continue_hybrid(on_event='switch') down in theta: the two-segment orbits graze
    y = theta at the closed-form y_max; past it a simulation finds the four-segment
    orbit, whose branch goes on (a second change follows, at a corner where the y
    crossing passes the relay switch).  The new orbit is re-checked by simulation, and
    its branch continued back up ends at the same theta from the other side (its new
    segment in 'hi' vanishing)."""
    from workbench.continuation import ContinuationOptions

    m = filtered_relay()
    o = H.orbit_from_simulation(m, [0.0, 0.0], "u+ lo", t_transient=5.0, start="u+ lo")
    assert o.status == "success" and len(o.sequence) == 2, o.message
    opts = ContinuationOptions(p_min=-0.2, ds=0.02, ds_max=0.05, max_time=60)
    fam = H.continue_hybrid(o, "theta", direction=-1, options=opts, on_event="switch")
    assert isinstance(fam, H.HybridFamily) and fam.status == "success", fam.message
    assert fam.end["reason"] == "branch" and len(fam.pieces) == len(fam.events) + 1 >= 2
    ymax, tmax = filtered_relay_ymax()
    ev = fam.events[0]
    assert ev["kind"] == "GRAZING" and abs(ev["value"] - ymax) < 1e-9
    assert fam.pieces[0].rows[-1]["special"] == "GRAZING"
    assert abs(fam.pieces[0].rows[-1]["grazing_time"] - tmax) < 1e-6
    assert len(ev["before"]) == 2 and len(ev["after"]) == 4
    assert sum(k[1] == "y" for k in ev["after"]) == 2          # up and down through y
    assert ev["restart"] == pytest.approx(ymax - 0.02, abs=1e-12)
    new = ev["start"]
    chk = H.recheck(new, periods=3)
    assert chk["same_sequence"] and chk["switch_time_error"] < 1e-8
    assert fam.sequences[1] == ev["after"] and fam.pieces[1].rows[0]["theta"] == \
        pytest.approx(ev["restart"], abs=1e-12)
    assert all(H._valid(r) for br in fam.pieces for r in br.rows[:-1])
    assert fam.pieces[-1].rows[-1]["theta"] == pytest.approx(-0.2)
    back = H.continue_hybrid(new, "theta", direction=1, options=ContinuationOptions(
        p_max=0.5, ds=0.005, ds_max=0.01, max_time=60))
    assert back.status == "structure_mismatch", back.message
    # the segment in 'hi' shrinks to nothing where the old orbit grazed (the two
    # crossings of y merge): SEGMENT or the grazing of its neighbour, located there
    assert abs(back.rows[-1]["theta"] - ymax) < 1e-8, back.message
    with pytest.raises(InputError, match="on_event"):
        H.continue_hybrid(o, "theta", on_event="jump")
    with pytest.raises(InputError, match="SwitchOptions.restart_step"):
        H.SwitchOptions(restart_step=-0.1)
    with pytest.raises(InputError, match="SwitchOptions.max_step"):
        H.SwitchOptions(max_step=0.0)


def test_workbench_continue_switches_at_a_change_of_the_segment_sequence(cli, tmp_path):
    """`workbench continue examples/relay_filtered.py --on-event switch`: down in theta
    the two-segment orbits graze y = theta at the closed-form y_max (the file's
    ``ymax``); the family goes on with the four-segment orbits, continued back to the
    grazing as well, so that the branch has no gap; every orbit re-checked by
    simulation, exit 0.  With ``stop`` (the default) the branch ends at the grazing;
    ``--on-event`` on a smooth model is refused in one line."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    ex = root / "examples" / "relay_filtered.py"
    ymax, _ = filtered_relay_ymax()
    out = tmp_path / "sw"
    r = cli("continue", str(ex), "--param", "theta", "--range", "-0.2", "0.9",
            "--on-event", "switch", "--no-figures", "--out", str(out), "--quiet",
            cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    graze = [p["theta"] for p in s["special_points"] if p["kind"] == "GRAZING"]
    assert graze and abs(max(graze) - ymax) < 1e-9, graze
    rows = sorted(s["rows"], key=lambda q: q["theta"])
    th = np.array([q["theta"] for q in rows])
    nseg = np.array([len(q["durations"]) for q in rows])
    assert th.min() == pytest.approx(-0.2) and th.max() == pytest.approx(0.9)
    assert set(nseg) == {2, 4} and np.all(nseg[th > ymax + 1e-9] == 2)
    assert np.all(nseg[th < ymax - 1e-9] == 4)
    # no gap at the grazing: the four-segment branch was continued back to it
    near = th[(th < ymax - 1e-9) & (nseg == 4)]
    assert ymax - near.max() < 1e-3, ymax - near.max()
    # the two-segment orbits are the plain relay's (the gain never acts):
    # T = (2 / a) ln((K + eps) / (K - eps)), K = b c / a
    K = 4.0 / 2.0
    T2 = np.log((K + 0.5) / (K - 0.5))
    for q in rows:
        if len(q["durations"]) == 2:
            assert abs(q["period"] - T2) < 1e-8 * T2
    assert all(c["outcome"] == "passed" for c in s["checks"]), s["checks"]
    man = json.loads((out / "manifest.json").read_text())
    assert "'on_event': 'switch'" in json.dumps(man).replace('"', "'"), "not recorded"
    out2 = tmp_path / "stop"
    r = cli("continue", str(ex), "--param", "theta", "--range", "-0.2", "0.9",
            "--no-figures", "--out", str(out2), "--quiet", cwd=tmp_path)
    s2 = json.loads((out2 / "summary.json").read_text())
    assert min(q["theta"] for q in s2["rows"]) == pytest.approx(ymax, abs=1e-9)
    assert all(len(q["durations"]) == 2 for q in s2["rows"])
    smooth = root / "examples" / "bautin.py"
    r = cli("continue", str(smooth), "--param", "mu", "--range", "-0.5", "0.5",
            "--on-event", "switch", "--out", str(tmp_path / "bad"), cwd=tmp_path)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "--on-event" in lines[0], r.stderr
