"""The public library API on a user's model: Model.from_expressions, load_model, the
four analysis calls, self-describing branches, and `workbench continue`.

References are closed forms: the Bautin normal form r' = r (mu + beta r^2 - r^4),
phi' = 1 (examples/bautin.py) has its Hopf point at mu = 0 (omega = 1, l1 = 2 beta with
|q| = 1), cycles r^2 = (beta +- sqrt(beta^2 + 4 mu)) / 2 of period 2 pi, a fold of cycles
at mu = -beta^2 / 4, and the non-trivial multiplier exp(2 pi (mu + 3 beta r^2 - 5 r^4)).
"""

import json
import textwrap

import casadi as ca
import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as hst

import workbench as wb
from workbench.core import InputError
from workbench.models import gritli

EXAMPLE = ROOT / "examples" / "bautin.py"


@pytest.fixture(scope="module")
def bautin():
    return wb.load_model(EXAMPLE)


@pytest.fixture(scope="module")
def analysis(bautin):
    return wb.analyse(bautin, "mu", [0.0, 0.0], (-0.5, 0.5), {})


def test_the_readme_model_builds_and_evaluates():
    x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
    m = wb.Model.from_expressions(
        name="hopf-normal-form", states={"x": x, "y": y}, parameters={"mu": (mu, -0.5)},
        rhs=[mu * x - y - x * (x ** 2 + y ** 2), x + mu * y - y * (x ** 2 + y ** 2)],
        inputs=None)
    np.testing.assert_allclose(m.rhs_numeric([1.0, 0.0], None, {"mu": 0.1}), [-0.9, 1.0])
    h = wb.hopf_points(m, "mu", [0.0, 0.0], (-0.5, 0.5), {}).points
    assert len(h) == 1 and abs(h[0].value) < 1e-12 and h[0].omega == pytest.approx(1.0)
    assert h[0].criticality == "supercritical"


@pytest.mark.parametrize("kwargs,needle", [
    ({"states": {"x": 1.0}}, "scalar casadi.SX symbol"),
    ({"rhs": [1.0, 2.0]}, "one per state"),
    ({"parameters": {"mu": (ca.SX.sym("mu"), "big")}}, "default of parameter mu"),
    ({"rhs": [ca.SX.sym("k") * ca.SX.sym("x")]}, "undeclared symbol"),
    ({"parameters": {"x": (ca.SX.sym("x2"), 1.0)}}, "distinct state, parameter"),
])
def test_from_expressions_refuses_bad_models_by_name(kwargs, needle):
    x, mu = ca.SX.sym("x"), ca.SX.sym("mu")
    args = {"name": "m", "states": {"x": x}, "parameters": {"mu": (mu, 0.0)},
            "rhs": [mu * x], **kwargs}
    with pytest.raises(InputError, match=needle):
        wb.Model.from_expressions(**args)


def test_unknown_parameter_names_are_refused():
    m = gritli.closed_loop()
    with pytest.raises(InputError, match="'K4'.*one of .*k4"):
        m.p_vector({"K4": 3})


def test_a_one_parameter_model_continues_its_cycles():
    """Defect: CasADi sliced the 1x1 parameter into 1x0 pieces."""
    x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
    m = wb.Model.from_expressions(name="one", states={"x": x, "y": y},
                                  parameters={"mu": (mu, 0.0)},
                                  rhs=[mu * x - y - x * (x * x + y * y),
                                       x + mu * y - y * (x * x + y * y)])
    h = wb.hopf_points(m, "mu", None, (-0.5, 0.5)).points[0]
    br = wb.continue_cycles(m, "mu", h, (-0.5, 0.5))
    assert br.success and br.rows[-1]["mu"] == pytest.approx(0.5)
    np.testing.assert_allclose(br.column("x_max")[2:], np.sqrt(br.column("mu")[2:]),
                               rtol=1e-6)


def test_an_orbit_keeps_its_inputs():
    """Defect: OrbitResult.system dropped u, so adapt() re-solved at u = 0 (period pi
    became 2 pi).  x' = -u y + x g, y' = u x + y g rotates at rate u: T = 2 pi / u."""
    x, y, u, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("u"), ca.SX.sym("mu")
    g = mu - x * x - y * y
    m = wb.Model.from_expressions(name="spin", states={"x": x, "y": y},
                                  parameters={"mu": (mu, 1.0)}, inputs={"u": (u, 2.0)},
                                  rhs=[-u * y + x * g, u * x + y * g])
    t = np.linspace(0, np.pi, 50)
    guess = (t, np.column_stack([np.cos(2 * t), np.sin(2 * t)]), np.pi)
    o = wb.solve_orbit(m, guess, {}, options=wb.CollocationOptions(ntst=10, adapt=1))
    assert o.success and o.period == pytest.approx(np.pi, rel=1e-9)
    from workbench.collocation import adapt

    a = adapt(o)
    assert a.success and a.period == pytest.approx(np.pi, rel=1e-9)


# ------------------------------------------------------------- the Bautin example
def test_the_example_matches_its_closed_form(analysis):
    assert analysis.success, analysis.message
    sp = {d["label"]: d for d in analysis.special_points()}
    assert set(sp) == {"HB1", "LPC1"}
    hb, lpc = sp["HB1"], sp["LPC1"]
    assert abs(hb["mu"]) < 1e-12 and hb["omega"] == pytest.approx(1.0, rel=1e-12)
    assert hb["l1_kuznetsov"] == pytest.approx(2.0, rel=1e-9)
    assert hb["criticality"] == "subcritical"
    # the fold of cycles: mu = -1/4 within the collocation and location tolerance
    assert lpc["mu"] == pytest.approx(-0.25, abs=1e-8)
    assert lpc["period"] == pytest.approx(2 * np.pi, rel=1e-9)
    cy = analysis.branch("CY2")
    mu, r = cy.column("mu")[1:], cy.column("x_max")[1:]
    # on the cycles mu = r^4 - beta r^2 (smooth in r, also at the fold where r(mu) is not)
    np.testing.assert_allclose(mu, r ** 4 - r ** 2, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(cy.column("period")[1:], 2 * np.pi, rtol=1e-9)
    mult = np.array([max(np.abs(wb.continuation.col.nontrivial(row["multipliers"])))
                     for row in cy.rows[1:]])
    # Floquet exponents log|mu| / T (multipliers reach 1e-13, so compare exponents);
    # rtol: discretisation error of the collocated variational equation at ntst = 20,
    # which grows with |exponent| T (up to 30 on the large cycles: 1.6e-5 measured)
    far = np.abs(r ** 2 - 0.5) > 0.05            # the multiplier is 1 at the fold itself
    np.testing.assert_allclose(np.log(mult[far]) / (2 * np.pi),
                               (mu + 3 * r ** 2 - 5 * r ** 4)[far], rtol=5e-5, atol=1e-6)
    st = cy.column("stable")[1:].astype(bool)
    assert np.all(st[far] == (r[far] ** 2 > 0.5))


def test_a_branch_describes_itself(analysis):
    cy = analysis.branch("CY2")
    assert cy.kind == "cycle" and "CY" not in repr(cy) and "points" in repr(cy)
    assert "<table>" in cy._repr_html_()
    assert set(cy.columns) >= {"mu", "period", "x_max", "y_min"}
    o = cy.orbit(5)
    assert isinstance(o, wb.OrbitResult) and o.period == pytest.approx(2 * np.pi)
    t, X = o.sample(np.linspace(0, 1, 9))
    np.testing.assert_allclose(np.hypot(X[:, 0], X[:, 1]), cy.rows[5]["x_max"], rtol=1e-6)
    with pytest.raises(InputError, match="row 0 of a cycle branch is the Hopf point"):
        cy.orbit(0)
    eq = analysis.branch("EQ1")
    p = eq.point(3)
    np.testing.assert_allclose(p.eigenvalues.real, eq.rows[3]["mu"], atol=1e-12)
    rows = cy.to_rows()
    assert rows[3]["mu"] == cy.rows[3]["mu"] and isinstance(rows[3]["multipliers"][0], list)
    ax = cy.plot()
    assert ax.get_xlabel() == r"$\mu$"          # the parameter as a math label


def test_a_remeshed_branch_keeps_each_point_on_its_own_mesh(bautin, analysis):
    hb = analysis.branch("EQ1").specials("HB")[0]
    br = wb.continue_cycles(bautin, "mu", hb, (-0.5, 0.5), adapt_every=3)
    meshes = {p.mesh.tobytes() for p in br.points[1:]}
    assert br.success and len(meshes) > 1
    for i in (2, len(br.rows) // 2, len(br.rows) - 1):
        t, X = br.orbit(i).sample(np.linspace(0, 1, 7))
        np.testing.assert_allclose(np.hypot(X[:, 0], X[:, 1]), br.rows[i]["x_max"],
                                   rtol=1e-6)


def test_cycles_continue_from_an_orbit_in_both_directions(bautin, analysis):
    cy = analysis.branch("CY2")
    i = next(i for i, r in enumerate(cy.rows) if r["x_max"] ** 2 > 0.6 and r["mu"] < -0.15)
    o = cy.orbit(i)
    with pytest.raises(InputError, match="inside the interval"):
        wb.continue_cycles(bautin, "mu", o, (0.0, 0.5))
    with pytest.raises(InputError, match="params.*beta = 1"):      # never ignored
        wb.continue_cycles(bautin, "mu", o, (-0.5, 0.5), {"beta": 2.0})
    up = wb.continue_cycles(bautin, "mu", o, (-0.5, 0.5), direction=1)
    down = wb.continue_cycles(bautin, "mu", o, (-0.5, -0.1), direction=-1)
    assert up.success and up.rows[-1]["mu"] == pytest.approx(0.5)
    # down: through the fold of cycles onto the small cycles, ending at mu = -0.1
    assert [s.kind for s in down.special_points if s.kind == "LPC"] == ["LPC"]
    assert down.success and down.rows[-1]["mu"] == pytest.approx(-0.1)
    assert down.rows[-1]["x_max"] ** 2 == pytest.approx((1 - np.sqrt(0.6)) / 2, rel=1e-6)


def test_equilibria_finds_distinct_points():
    x, lam = ca.SX.sym("x"), ca.SX.sym("lam")
    m = wb.Model.from_expressions(name="fold", states={"x": x},
                                  parameters={"lam": (lam, 1.0)}, rhs=[lam - x ** 2])
    r = wb.equilibria(m, [[2.0], [-3.0], [1.5]])
    assert sorted(float(p.x[0]) for p in r.points) == pytest.approx([-1.0, 1.0])
    br = wb.continue_equilibria(m, "lam", [1.0], (-1.0, 1.0), {"lam": 1.0},
                                options=wb.ContinuationOptions(ds=0.05, ds_max=0.1))
    # from lam = -1 there is no equilibrium: a status, not an exception
    assert br.status == "start_failed"
    br = wb.continue_equilibria(m, "lam", [-1.0], (0.5, 2.0))
    assert br.success and not br.specials("LP")


def test_a_branch_point_is_told_from_a_fold():
    """Transcritical x' = lam x - x^2: BP at lam = 0 (det [G_z; t] changes sign); the
    fold x' = lam - x^2 gives LP only."""
    x, lam = ca.SX.sym("x"), ca.SX.sym("lam")
    tc = wb.Model.from_expressions(name="tc", states={"x": x},
                                   parameters={"lam": (lam, 0.0)}, rhs=[lam * x - x ** 2])
    br = wb.continue_equilibria(tc, "lam", [0.0], (-1.0, 1.0))
    assert [s.kind for s in br.special_points if s.kind in ("BP", "LP")] == ["BP"]
    assert abs(br.specials("BP")[0].parameter) < 1e-9


def test_the_paper_model_goes_through_the_same_calls():
    """Gritli's closed loop: the Hopf points of wb.hopf_points (on the continued
    equilibrium) are the closed form (84) of gritli.hopf_closed_form."""
    m = gritli.closed_loop()
    vals = m.param_values()
    cf = gritli.hopf_closed_form(vals)
    h = wb.hopf_points(m, "k4", np.zeros(4), (0.05, 30.0), vals,
                       options=wb.ContinuationOptions(ds=0.5, ds_max=2.0))
    got = sorted(p.value for p in h.points)
    ref = sorted(cf[k] for k in ("k4_1", "k4_2") if k in cf and 0.05 < cf[k] < 30)
    np.testing.assert_allclose(got, ref, rtol=1e-10)


# -------------------------------------------------------------- the command line
@pytest.mark.e2e
def test_continue_runs_on_a_model_file_outside_the_repository(cli, tmp_path):
    (tmp_path / "mymodel.py").write_text(EXAMPLE.read_text())
    out = tmp_path / "out"
    r = cli("continue", str(tmp_path / "mymodel.py"), "--param", "mu", "--range", "-0.5",
            "0.5", "--x0", "0,0", "--set", "beta=1", "--out", str(out), "--quiet",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    kinds = [(d["label"], d["kind"]) for d in s["special_points"]]
    assert kinds == [("HB1", "HB"), ("LPC1", "LPC")]
    assert s["special_points"][1]["mu"] == pytest.approx(-0.25, abs=1e-8)
    cy = [b for b in s["branches"] if b["kind"] == "cycle"][0]
    assert cy["from"] == "HB1" and cy["rows"][3]["max"]["x"] > 0
    assert isinstance(cy["rows"][3]["multipliers"][0], list)
    man = json.loads((out / "manifest.json").read_text())
    assert man["settings"]["param"] == "mu" and man["written_by"]
    assert (out / "bifurcation_diagram.pdf").is_file() and (out / "special_points.tex").is_file()


@pytest.mark.parametrize("extra,needle", [
    (["--param", "nu"], "parameter name = 'nu'"),
    (["--param", "mu", "--range", "0.5", "-0.5"], "LO < HI"),
    (["--param", "mu", "--range", "-0.5", "0.5", "--set", "mu=0"], "continued parameter"),
    (["--param", "mu", "--range", "-0.5", "0.5", "--set", "beta=-1"], "parameter beta"),
    (["--param", "mu", "--range", "-0.5", "0.5", "--x0", "0"], "--x0"),
    (["--param", "mu", "--range", "-0.5", "0.5", "--ntst", "4.5"], "invalid int"),
])
def test_continue_refuses_bad_input_in_one_line(cli, tmp_path, extra, needle):
    args = extra if "--range" in extra else extra + ["--range", "-0.5", "0.5"]
    r = cli("continue", str(EXAMPLE), *args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], r.stderr


def test_a_broken_model_file_is_one_line(cli, tmp_path):
    (tmp_path / "broken.py").write_text(textwrap.dedent("""
        import casadi as ca
        import workbench as wb

        def model():
            x = ca.SX.sym("x")
            return wb.Model.from_expressions(name="b", states={"x": x},
                                             parameters={}, rhs=[undefined_name * x])
        """))
    r = cli("continue", str(tmp_path / "broken.py"), "--param", "mu", "--range", "0", "1",
            cwd=tmp_path)
    assert r.returncode == 2 and "NameError" in r.stderr and "line 8" in r.stderr
    assert "Traceback" not in r.stderr


def test_the_aguilar_pendulum_goes_through_equilibria():
    """Aguilar's plant (1) without input, on (q1, dq1) (neither the wheel angle q2 nor its
    rate enters them): equilibria at sin q1 = 0, one a saddle, the other a centre."""
    from workbench.models import aguilar

    m = aguilar.plant().restrict(("q1", "dq1"))
    r = wb.equilibria(m, [[0.2, 0.0], [np.pi - 0.2, 0.0]])
    q1 = sorted(float(np.mod(p.x[0] + 0.1, 2 * np.pi) - 0.1) for p in r.points)
    np.testing.assert_allclose(q1, [0.0, np.pi], atol=1e-12)
    ev = [p.eigenvalues for p in r.points]
    saddle = [e for e in ev if np.sum(e.real > 1e-9) == 1]
    centre = [e for e in ev if np.all(np.abs(e.real) < 1e-9) and np.all(np.abs(e.imag) > 0)]
    assert len(saddle) == 1 and len(centre) == 1
    # the same |lambda|: q1'' = -c sin q1 linearised at 0 and at pi gives +-i w and +-w
    assert np.abs(saddle[0]).max() == pytest.approx(np.abs(centre[0]).max(), rel=1e-12)
    assert "<b>EquilibriaResult</b>" in r._repr_html_()


@settings(max_examples=5, deadline=None)
@given(beta=hst.floats(0.3, 2.0), lo=hst.floats(-1.5, -0.3))
def test_the_example_off_its_defaults(bautin, beta, lo):
    """Random legitimate beta and range: HB at 0 with l1 = 2 beta, LPC at -beta^2 / 4
    when it lies inside the range (a closed form that holds for every beta > 0)."""
    a = wb.analyse(bautin, "mu", [0.0, 0.0], (lo, 0.5), {"beta": beta})
    sp = {d["kind"]: d for d in a.special_points()}
    assert abs(sp["HB"]["mu"]) < 1e-12
    assert sp["HB"]["l1_kuznetsov"] == pytest.approx(2 * beta, rel=1e-9)
    if -beta ** 2 / 4 > lo + 0.01:
        assert sp["LPC"]["mu"] == pytest.approx(-beta ** 2 / 4, abs=1e-7)


def test_a_start_refuses_other_parameter_values(bautin):
    """A Hopf point carries the parameters it was found at: other values are refused by
    name, not silently used or ignored."""
    h = wb.hopf_points(bautin, "mu", [0, 0], (-0.5, 0.5), {"beta": 1.0}).points[0]
    with pytest.raises(InputError, match="params.*Hopf point.*beta = 1"):
        wb.continue_cycles(bautin, "mu", h, (-0.5, 0.5), {"beta": 2.0})
    assert wb.continue_cycles(bautin, "mu", h, (-0.5, 0.5), {"beta": 1.0}).success


# ------------------------------------------------- the whole diagram (issue 22)
PITCHFORK_HOPF = '''
import casadi as ca
import workbench as wb


def model():
    """x' = mu x - x^3 (a pitchfork at mu = 0) drives the damping of a Hopf normal form
    in (y, z): on the branch x = sqrt(mu) the pair sqrt(mu) - c +- i crosses the axis at
    mu = c^2; the cycles there are the circles y^2 + z^2 = sqrt(mu) - c, period 2 pi."""
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    mu, c = ca.SX.sym("mu"), ca.SX.sym("c")
    r2 = y ** 2 + z ** 2
    return wb.Model.from_expressions(
        name="pitchfork-hopf", states={"x": x, "y": y, "z": z},
        parameters={"mu": (mu, 0.0), "c": (c, 0.5)},
        rhs=[mu * x - x ** 3, (x - c) * y - z - y * r2, y + (x - c) * z - z * r2])
'''

LORENZ = '''
import casadi as ca
import workbench as wb


def model():
    x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    s, r, b = ca.SX.sym("sigma"), ca.SX.sym("rho"), ca.SX.sym("b")
    return wb.Model.from_expressions(
        name="lorenz", states={"x": x, "y": y, "z": z},
        parameters={"sigma": (s, 10.0), "rho": (r, 0.5), "b": (b, 8.0 / 3.0)},
        rhs=[s * (y - x), r * x - y - x * z, x * y - b * z])
'''

#: x' = x (x - mu)(x + mu - 1): the lines x = 0, x = mu and x = 1 - mu cross pairwise at
#: three branch points, (0, 0), (1, 0) and (1/2, 1/2); the last is met from both
#: switched branches
THREE_LINES = '''
import casadi as ca
import workbench as wb


def model():
    x, mu = ca.SX.sym("x"), ca.SX.sym("mu")
    return wb.Model.from_expressions(name="three-lines", states={"x": x},
                                     parameters={"mu": (mu, 0.0)},
                                     rhs=[x * (x - mu) * (x + mu - 1)])
'''


def _model_file(tmp_path_factory, name, text):
    path = tmp_path_factory.mktemp("models") / f"{name}.py"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def pitchfork_file(tmp_path_factory):
    return _model_file(tmp_path_factory, "pitchfork_hopf", PITCHFORK_HOPF)


@pytest.fixture(scope="module")
def pitchfork(pitchfork_file):
    m = wb.load_model(pitchfork_file)
    return m, wb.analyse(m, "mu", [0.0, 0.0, 0.0], (-0.5, 1.0), {})


def test_the_diagram_switches_at_a_branch_point_and_follows_its_hopf_cycles(pitchfork):
    m, a = pitchfork
    assert a.success, a.message
    branches = {lab: (frm, br) for lab, frm, br in a.branches}
    assert list(branches) == ["EQ1", "EQ2", "EQ3", "CY4"]
    assert [branches[k][0] for k in branches] == [None, "BP1", "BP1", "HB1"]
    sp = {d["label"]: d for d in a.special_points()}
    assert set(sp) == {"BP1", "HB1"}
    assert sp["BP1"]["branch"] == "EQ1" and abs(sp["BP1"]["mu"]) < 1e-8
    hb = sp["HB1"]
    # the Hopf point on the switched branch x = +sqrt(mu): mu = c^2, omega = 1,
    # l1 = -2 (|q| = 1, as for the Bautin example with beta = -1)
    assert hb["mu"] == pytest.approx(0.25, abs=1e-8) and hb["omega"] == pytest.approx(1.0)
    assert hb["l1_kuznetsov"] == pytest.approx(-2.0, rel=1e-8)
    assert hb["criticality"] == "supercritical"
    for lab, sign in (("EQ2", 1), ("EQ3", -1)):
        br = branches[lab][1]
        mu, x = br.column("mu")[1:], np.array([r["x"][0] for r in br.rows[1:]])
        assert np.all(mu > 0)
        # the corrector stops at |F| <= tol = 1e-10; near the BP F_x = -2 mu is small,
        # so the error it leaves in x is |F| / |F_x| (conditioning, not a defect)
        np.testing.assert_array_less(np.abs(x - sign * np.sqrt(mu)),
                                     1e-10 / (2 * mu) + 1e-12)
    cy = branches["CY4"][1]
    assert cy.success and cy.rows[-1]["mu"] == pytest.approx(1.0)
    mu = cy.column("mu")[1:]
    np.testing.assert_allclose(cy.column("y_max")[1:] ** 2, np.sqrt(mu) - 0.5, rtol=1e-6)
    np.testing.assert_allclose(cy.column("x_max")[1:], np.sqrt(mu), rtol=1e-8)
    np.testing.assert_allclose(cy.column("period")[1:], 2 * np.pi, rtol=1e-9)


def test_the_depth_limits_what_starts_from_special_points(pitchfork):
    m, full = pitchfork
    one = wb.analyse(m, "mu", [0.0, 0.0, 0.0], (-0.5, 1.0), {}, depth=1)
    assert [b[0] for b in one.branches] == ["EQ1", "EQ2", "EQ3"]     # HB1: no cycles
    assert {d["label"] for d in one.special_points()} == {"BP1", "HB1"}
    zero = wb.analyse(m, "mu", [0.0, 0.0, 0.0], (-0.5, 1.0), {}, depth=0)
    assert [b[0] for b in zero.branches] == ["EQ1"]
    assert [d["label"] for d in zero.special_points()] == ["BP1"]
    assert full.summary()["branches"][3]["from"] == "HB1"
    with pytest.raises(InputError, match="depth"):
        wb.analyse(m, "mu", [0.0, 0.0, 0.0], (-0.5, 1.0), {}, depth=-1)


def test_lorenz_branch_point_then_hopf_points_on_both_switched_branches(tmp_path_factory):
    """Lorenz: the origin has a pitchfork at rho = 1; on the two branches
    C+- = (+-sqrt(b (rho - 1)), same, rho - 1) a Hopf pair crosses at
    rho_H = sigma (sigma + b + 3) / (sigma - b - 1) with omega^2 = b (sigma + rho_H)
    (from lambda^3 + (sigma + b + 1) lambda^2 + b (sigma + rho) lambda
    + 2 b sigma (rho - 1))."""
    m = wb.load_model(_model_file(tmp_path_factory, "lorenz", LORENZ))
    a = wb.analyse(m, "rho", [0.0, 0.0, 0.0], (0.0, 30.0), {}, depth=1)
    assert a.success, a.message
    s, b = 10.0, 8.0 / 3.0
    rho_h = s * (s + b + 3) / (s - b - 1)
    sp = {d["label"]: d for d in a.special_points()}
    assert set(sp) == {"BP1", "HB1", "HB2"}
    assert sp["BP1"]["rho"] == pytest.approx(1.0, abs=1e-8)
    xs = []
    for lab in ("HB1", "HB2"):
        assert sp[lab]["rho"] == pytest.approx(rho_h, abs=1e-8)
        assert sp[lab]["omega"] == pytest.approx(np.sqrt(b * (s + rho_h)), rel=1e-10)
        assert sp[lab]["criticality"] == "subcritical"
        xs.append(sp[lab]["x"]["x"])
    # the two Hopf points are mirror images (not one point met twice)
    np.testing.assert_allclose(sorted(xs), [-np.sqrt(b * (rho_h - 1)),
                                            np.sqrt(b * (rho_h - 1))], rtol=1e-9)
    for lab in ("EQ2", "EQ3"):
        br = a.branch(lab)
        rho, x = br.column("rho")[1:], np.array([r["x"] for r in br.rows[1:]])
        # the corrector stops at |F| <= tol = 1e-10; near the BP the Jacobian's smallest
        # singular value shrinks like rho - 1, so the error it leaves grows like
        # tol / (rho - 1) (conditioning, not a defect)
        atol = 1e-10 / (rho - 1)
        np.testing.assert_array_less(np.abs(np.abs(x[:, 0]) - np.sqrt(b * (rho - 1))),
                                     1e-9 * np.sqrt(b * (rho - 1)) + atol)
        np.testing.assert_array_less(np.abs(x[:, 2] - (rho - 1)), 1e-9 * (rho - 1) + atol)


def test_a_point_met_from_two_branches_is_labelled_and_followed_once(tmp_path_factory):
    m = wb.load_model(_model_file(tmp_path_factory, "three_lines", THREE_LINES))
    a = wb.analyse(m, "mu", [0.0], (-1.0, 2.0), {}, depth=2)
    assert a.success, a.message
    bps = [d for d in a.special_points() if d["kind"] == "BP"]
    got = sorted((round(d["mu"], 6), round(d["x"]["x"], 6)) for d in bps)
    assert got == [(0.0, 0.0), (0.5, 0.5), (1.0, 0.0)]
    for d in bps:
        assert abs(d["mu"] - round(d["mu"] * 2) / 2) < 1e-8
    assert sorted(d["label"] for d in bps) == ["BP1", "BP2", "BP3"]
    # (1/2, 1/2) lies on x = mu (from BP1) and on x = 1 - mu (from BP2); (1, 0) on the
    # branches from BP3 as well: met again, each is only marked the same as its first
    twins = [sp.data["same_as"] for _l, _f, br in a.branches for sp in br.special_points
             if "same_as" in sp.data]
    assert twins and set(twins) <= {"BP2", "BP3"}
    starts = [frm for _l, frm, _b in a.branches if frm]
    assert sorted(set(starts)) == ["BP1", "BP2", "BP3"]
    assert all(starts.count(lab) == 2 for lab in ("BP1", "BP2", "BP3"))  # both senses


def test_user_points_and_stops_end_and_mark_branches():
    """Hopf normal form whose frequency falls with the amplitude: r' = r (mu - r^2),
    phi' = 1 - r^2 / 2, so the cycles r^2 = mu have the period 2 pi / (1 - mu / 2)."""
    x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
    r2 = x ** 2 + y ** 2
    w = 1 - r2 / 2
    m = wb.Model.from_expressions(name="slowing", states={"x": x, "y": y},
                                  parameters={"mu": (mu, 0.0)},
                                  rhs=[(mu - r2) * x - w * y, w * x + (mu - r2) * y])
    opts = wb.ContinuationOptions(stops=(-0.2, 0.3), period_max=9.0)
    a = wb.analyse(m, "mu", [0.0, 0.0], (-0.5, 1.0), {}, options=opts)
    assert a.success, a.message
    uz = [d for d in a.special_points() if d["kind"] == "USER"]
    assert [d["label"] for d in uz] == ["UZ1", "UZ2", "UZ3"]
    assert [d["branch"] for d in uz] == ["EQ1", "EQ1", "CY2"]
    np.testing.assert_allclose([d["mu"] for d in uz], [-0.2, 0.3, 0.3], atol=1e-12)
    assert uz[2]["period"] == pytest.approx(2 * np.pi / (1 - 0.3 / 2), rel=1e-8)
    cy = a.branch("CY2")
    T = cy.column("period")
    assert T[-1] > 9.0 >= T[-2] and "period_max" in cy.message
    assert cy.rows[-1]["mu"] == pytest.approx(2 * (1 - 2 * np.pi / T[-1]), rel=1e-6)
    box = wb.ContinuationOptions(state_bounds=(("x", -0.5, 0.5),))
    b = wb.analyse(m, "mu", [0.0, 0.0], (-0.5, 1.0), {}, options=box)
    cy = b.branch("CY2")
    xm = cy.column("x_max")
    assert b.success and xm[-1] > 0.5 >= xm[-2] and "x left [-0.5, 0.5]" in cy.message
    with pytest.raises(InputError, match="state_bounds"):
        wb.ContinuationOptions(state_bounds=(("x", 1.0, 0.0),))


def test_the_accuracy_check_counts_inaccurate_rows_and_fails_on_their_points(analysis):
    """A cycle row that is not accurate (CollocationOptions' per-row flag; the trivial
    multiplier where a branch lacks it) may be part of a family, but a special point on
    a row too inaccurate for its test (an LPC on an orbit not resolved on its mesh)
    fails the run's check."""
    import copy

    from workbench.cli.models import method_checks

    def check(a):
        return next(c for c in method_checks(a) if "accurate enough" in c.name)

    ok = check(analysis)
    assert ok.passed and ok.value == 0
    cy = analysis.branch("CY2")
    lpc = cy.specials("LPC")[0].index
    rows = copy.deepcopy(cy.rows)
    for i in (2, 3, lpc):
        rows[i]["accurate" if "accurate" in rows[i] else "trivial_error"] = (
            False if "accurate" in rows[i] else 1.0)
    rows[lpc]["resolved"] = False          # the fold's own test needs a resolved orbit
    worse = [(lab, frm, br if lab != "CY2" else type(br)(**{**br.__dict__, "rows": rows}))
             for lab, frm, br in analysis.branches]
    bad = check(type(analysis)(**{**analysis.__dict__, "branches": worse}))
    assert not bad.passed and bad.value == 1
    assert bad.note.startswith(f"3 of {len(cy.rows) - 1} rows with multipliers beyond")
    assert "LPC1" in bad.note


def test_the_diagram_labels_each_point_once_inside_the_axes(pitchfork, analysis):
    m, a = pitchfork
    for an in (a, analysis):
        ax = an.plot()
        fig = ax.figure
        fig.canvas.draw()
        texts = [t for t in ax.texts if t.get_text()]
        labels = [t.get_text().split()[0] for t in texts]
        assert sorted(labels) == sorted(d["label"] for d in an.special_points())
        box = ax.get_window_extent()
        for t in texts:
            e = t.get_window_extent()
            assert box.x0 - 1 <= e.x0 and e.x1 <= box.x1 + 1, t.get_text()
            assert box.y0 - 1 <= e.y0 and e.y1 <= box.y1 + 1, t.get_text()
    ax = analysis.plot()
    # stable solid, unstable dashed on every branch (EQ1: stable for mu < 0)
    styles = {ln.get_linestyle() for ln in ax.lines if len(ln.get_xdata()) > 1}
    assert styles == {"-", "--"}


# ------------------------------------------- `workbench continue`: options and speed
@pytest.fixture
def main(capsys):
    """`workbench ...` in this process (the entry point returns main's status):
    (status, stderr)."""
    from workbench.cli import main as cli_main

    def run(*args):
        code = cli_main(list(args))
        return code, capsys.readouterr().err

    return run


@pytest.mark.e2e
def test_continue_takes_its_defaults_from_the_option_classes(cli, tmp_path, pitchfork,
                                                             pitchfork_file):
    """No option given: the manifest records the option classes' defaults and the
    command gives the API's answer (contract 1); negative numbers in any notation parse;
    --no-figures writes none."""
    m, a = pitchfork
    out = tmp_path / "o"
    r = cli("continue", str(pitchfork_file), "--param", "mu", "--range", "-5e-1", "1E0",
            "--x0", "-0e-3,0,0", "--out", str(out), "--quiet", "--no-figures",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["range"] == [-0.5, 1.0]
    got = [(d["label"], d["mu"]) for d in s["special_points"]]
    want = [(d["label"], d["mu"]) for d in a.special_points()]
    assert [g[0] for g in got] == [w[0] for w in want]
    np.testing.assert_allclose([g[1] for g in got], [w[1] for w in want], rtol=0,
                               atol=1e-12)
    assert [b["from"] for b in s["branches"]] == [None, "BP1", "BP1", "HB1"]
    man = json.loads((out / "manifest.json").read_text())
    assert man["settings"]["collocation"] == wb.CollocationOptions().to_dict()
    assert man["settings"]["continuation"] == wb.ContinuationOptions().to_dict()
    assert man["settings"]["depth"] == 2 and man["settings"]["given"] == {}
    assert man["figures"] == [] and not list(out.glob("*.png"))


@pytest.mark.e2e
def test_continue_options_reach_the_analysis(cli, tmp_path):
    out = tmp_path / "o"
    r = cli("continue", str(EXAMPLE), "--param", "mu", "--range", "-0.5", "0.5",
            "--x0", "-1e-9,0", "--at", "mu=-0.3,2e-1", "--depth", "1", "--ntst", "30",
            "--ds", "0.02", "--ds-max", "0.2", "--max-steps", "300", "--no-adapt",
            "--stop-state", "x=-1:1", "--out", str(out), "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    uz = [d for d in s["special_points"] if d["kind"] == "USER"]
    # on the equilibria; the cycles, stopped at mu ~ 0 (below), reach neither value
    assert [(d["label"], d["branch"]) for d in uz] == [("UZ1", "EQ1"), ("UZ2", "EQ1")]
    np.testing.assert_allclose([d["mu"] for d in uz], [-0.3, 0.2], atol=1e-12)
    cy = s["branches"][1]
    # the large cycles r^2 = (1 + sqrt(1 + 4 mu)) / 2 leave |x| <= 1 at mu = 0
    assert "x left [-1, 1]" in cy["message"] and abs(cy["rows"][-1]["mu"]) < 0.1
    man = json.loads((out / "manifest.json").read_text())["settings"]
    assert man["collocation"]["ntst"] == 30 and man["continuation"]["ds_max"] == 0.2
    assert man["continuation"]["stops"] == [-0.3, 0.2] and man["depth"] == 1
    assert man["given"]["max_steps"] == 300
    assert (out / "bifurcation_diagram.png").is_file()


@pytest.mark.parametrize("extra,needle", [
    (["--at", "nu=1"], "--at = 'nu=1'"),
    (["--at", "mu=0.9"], "inside --range"),
    (["--stop-state", "q=0:1"], "one of x, y"),
    (["--stop-state", "x=1:0"], "LO < HI"),
    (["--stop-period", "-1"], "--stop-period"),
    (["--depth", "-1"], "--depth"),
    (["--ds", "0"], "--ds"),
    # negative numbers are values (the error is the depth's, after parsing them)
    (["--range", "-1e6", "1e6", "--x0", "-1e-3,0", "--depth", "-1"], "--depth = -1"),
    (["--range", "-1E+6", "-.5", "--x0", "-inf,0"], "--x0 = '-inf'"),
])
def test_continue_refuses_bad_options_in_one_line(main, tmp_path, extra, needle):
    code, err = main("continue", str(EXAMPLE), "--param", "mu", "--range", "-0.5", "0.5",
                     *extra, "--out", str(tmp_path / "o"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and needle in lines[0], err
    assert not (tmp_path / "o").exists()


HOSTILE = {
    "reciprocal": ("rhs=[mu - 1 / x]", "right-hand side is -inf at mu = -1"),
    "sqrt": ("rhs=[mu + ca.sqrt(-1 - x ** 2)]", "right-hand side is nan at mu = -1"),
    "log": ("rhs=[mu - ca.log(x)]", "right-hand side is inf at mu = -1"),
    "casadi_name": ('rhs=[mu * x], name="a__b"', "non-consecutive underscores"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_continue_refuses_a_model_that_is_not_finite_or_not_named(main, tmp_path, case):
    """Issue 23: 1/x at x0 = 0, sqrt(-1 - x^2), log(x) at 0 and a name CasADi rejects
    are exit 2 with the reason, one line, nothing written."""
    body, needle = HOSTILE[case]
    kw = body if "name=" in body else body + ', name="h"'
    (tmp_path / "h.py").write_text(textwrap.dedent(f"""
        import casadi as ca
        import workbench as wb

        def model():
            x, mu = ca.SX.sym("x"), ca.SX.sym("mu")
            return wb.Model.from_expressions(states={{"x": x}},
                                             parameters={{"mu": (mu, 0.0)}}, {kw})
        """))
    code, err = main("continue", str(tmp_path / "h.py"), "--param", "mu", "--range", "-1",
                     "1", "--x0", "0", "--out", str(tmp_path / "o"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1, err
    assert needle in lines[0] and "Traceback" not in err
    if case != "casadi_name":
        assert lines[0].startswith("workbench: error: --x0 = [0.0] is invalid")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text,needle", [
    ("import sys\nsys.exit(0)\n", "model file quits.py (line 2): calls sys.exit(0)"),
    ("class Stop(BaseException):\n    pass\n\n\ndef model():\n    raise Stop('no')\n",
     "model file quits.py (line 6): Stop: no"),
])
def test_a_model_file_that_exits_or_raises_base_exceptions_is_one_line(main, tmp_path,
                                                                      monkeypatch, text,
                                                                      needle):
    (tmp_path / "quits.py").write_text(text)
    monkeypatch.chdir(tmp_path)                  # the file by a relative path
    code, err = main("continue", "quits.py", "--param", "mu", "--range", "0", "1", "--out",
                     str(tmp_path / "o"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and needle in lines[0], err
    assert not (tmp_path / "o").exists()


@pytest.mark.e2e
def test_continue_imports_no_pyplot_and_no_unused_stack(tmp_path):
    """The fixed cost of `workbench continue`: no pyplot (the diagram is a bare Figure),
    no pandas, dask, cvxpy or control, and with --no-figures no matplotlib at all."""
    import subprocess
    import sys

    code = textwrap.dedent(f"""
        import sys
        from workbench.cli import main
        code = main(["continue", {str(EXAMPLE)!r}, "--param", "mu", "--range", "-0.5",
                     "0.5", "--out", sys.argv[1], "--quiet"] + sys.argv[2:])
        print(code, sorted(m for m in ("matplotlib", "matplotlib.pyplot", "pandas",
                                       "dask", "cvxpy", "control") if m in sys.modules))
        """)
    for extra, loaded in (([], ["matplotlib"]), (["--no-figures"], [])):
        r = subprocess.run([sys.executable, "-c", code, str(tmp_path / f"o{len(extra)}"),
                            *extra], capture_output=True, text=True, cwd=ROOT, timeout=600)
        last = r.stdout.strip().splitlines()[-1]
        assert last == f"0 {loaded}", r.stdout + r.stderr


def test_the_hopf_start_check_extrapolates_the_period_of_a_fast_family():
    """r' = r (mu - r^2), phi' = 1 / (1 + K r^2): the cycles r^2 = mu have the period
    2 pi (1 + K mu), exactly linear in mu; with K = 100 the first orbit (mu = 1.5e-4) is
    already 1.5 % slower than the Hopf point, correct all the same."""
    from workbench.cli.models import method_checks

    x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
    r2 = x ** 2 + y ** 2
    w = 1 / (1 + 100 * r2)
    m = wb.Model.from_expressions(name="fast", states={"x": x, "y": y},
                                  parameters={"mu": (mu, 0.0)},
                                  rhs=[(mu - r2) * x - w * y, w * x + (mu - r2) * y])
    a = wb.analyse(m, "mu", [0.0, 0.0], (-0.5, 1.0), {})
    cy = a.branch("CY2")
    mu1, T1 = cy.rows[1]["mu"], cy.rows[1]["period"]
    assert T1 == pytest.approx(2 * np.pi * (1 + 100 * mu1), rel=1e-8)
    assert T1 / (2 * np.pi) - 1 > 0.01                       # the raw first period is off
    c = next(c for c in method_checks(a) if "Hopf point" in c.name)
    assert c.passed and c.value == pytest.approx(2 * np.pi, rel=1e-7)


def test_a_state_stop_ends_an_equilibrium_branch(pitchfork):
    """On the switched branch x = sqrt(mu) of the pitchfork, x leaves [-3/2, 1/2] past
    mu = 1/4; the mirror branch x = -sqrt(mu) stays inside and reaches the bound."""
    m, _a = pitchfork
    opts = wb.ContinuationOptions(state_bounds=(("x", -1.5, 0.5),))
    a = wb.analyse(m, "mu", [0.0, 0.0, 0.0], (-0.5, 1.0), {}, options=opts, depth=1)
    assert a.success, a.message
    up, down = a.branch("EQ2"), a.branch("EQ3")
    if up.rows[-1]["x"][0] < 0:
        up, down = down, up
    x = [r["x"][0] for r in up.rows]
    # the Hopf point mu = 1/4 of this branch lies on the box's edge, x = 1/2 (located to
    # 1e-13): the point before the stop may be it
    assert x[-1] > 0.5 >= x[-2] - 1e-10 and "x left [-1.5, 0.5]" in up.message
    assert down.rows[-1]["mu"] == pytest.approx(1.0) and "bound" in down.message


def test_the_first_branch_goes_both_ways_from_an_interior_start(bautin):
    a = wb.analyse(bautin, "mu", [0.0, 0.0], (-0.5, 0.5), {}, at=0.2, depth=1)
    assert a.success, a.message
    (l1, f1, up), (l2, f2, down) = a.branches[:2]
    assert (l1, f1, l2, f2) == ("EQ1", None, "EQ2", None)
    assert up.rows[0]["mu"] == down.rows[0]["mu"] == pytest.approx(0.2)
    assert up.rows[-1]["mu"] == pytest.approx(0.5) and down.rows[-1]["mu"] == pytest.approx(-0.5)
    hb = [d for d in a.special_points() if d["kind"] == "HB"]
    assert len(hb) == 1 and hb[0]["branch"] == "EQ2" and abs(hb[0]["mu"]) < 1e-12


def test_without_an_equilibrium_at_lo_the_branch_starts_at_hi():
    """x' = mu - x^2 has no equilibrium for mu < 0: from mu = 1 the branch x = sqrt(mu)
    folds at mu = 0 (LP) onto x = -sqrt(mu) and returns to mu = 1."""
    x, mu = ca.SX.sym("x"), ca.SX.sym("mu")
    m = wb.Model.from_expressions(name="fold", states={"x": x},
                                  parameters={"mu": (mu, 0.0)}, rhs=[mu - x ** 2])
    a = wb.analyse(m, "mu", [1.0], (-1.0, 1.0), {})
    assert a.success and "starts at mu = 1" in a.message, a.message
    br = a.branch("EQ1")
    assert br.rows[0]["mu"] == pytest.approx(1.0) and br.rows[-1]["mu"] == pytest.approx(1.0)
    assert br.rows[-1]["x"][0] == pytest.approx(-1.0, rel=1e-9)
    lp = [d for d in a.special_points() if d["kind"] == "LP"]
    assert len(lp) == 1 and abs(lp[0]["mu"]) < 1e-9 and abs(lp[0]["x"]["x"]) < 1e-8
