"""One public API, one convention (issue 24).

* The named problems import only public names: those of ``workbench._API`` (from
  ``workbench`` or from the module that defines them), the application layer
  ``workbench.papers.*``, the problem skeleton ``workbench.problem`` and, until they move
  under ``workbench.papers``, the three paper models of ``workbench.models``; ``wb.X``
  on an alias of ``workbench`` must name a public ``X``.
* Every public analysis call takes ``(model, parameter, start, interval, params=None, *,
  options=None, ...)`` in that order (a call without a parameter or a range drops it).
* Ranges come only from ``interval``; ``params`` that conflict with a start point's own
  values are refused in one line; ``direction="both"`` joins two halves correctly; the
  one-parameter re-check of a fold finds the closed-form fold.
"""

import ast
import inspect
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from reference_systems import hopf_normal_form

import workbench as wb
from workbench import InputError

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.py"))
#: The paper models still in workbench.models (the layering work moves them under
#: workbench.papers, which is allowed anyway).
PAPER_MODELS = {"gritli", "alonso", "aguilar"}


def _home(name: str) -> str:
    return wb._API[name].partition(":")[0]


def _violations(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), str(path))
    aliases, bad = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "workbench":
                    aliases.add(a.asname or a.name)
                elif a.name.startswith("workbench.") and \
                        not a.name.startswith("workbench.papers"):
                    bad.append(f"line {node.lineno}: import {a.name}")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and (node.module == "workbench" or node.module.startswith("workbench.")):
            mod = node.module
            if mod.startswith("workbench.papers") or mod == "workbench.problem":
                continue
            for a in node.names:
                ok = (a.name in wb._API and (mod == "workbench" or _home(a.name) == mod)
                      or mod == "workbench.models" and a.name in PAPER_MODELS)
                if not ok:
                    bad.append(f"line {node.lineno}: from {mod} import {a.name}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in aliases and node.attr not in wb._API \
                and node.attr != "__version__":
            bad.append(f"line {node.lineno}: {node.value.id}.{node.attr}")
    return bad


def test_the_problems_are_found():
    assert len(PROBLEMS) >= 7 and ROOT / "problems" / "gritli_bifurcation.py" in PROBLEMS


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_a_problem_uses_only_the_public_api(path):
    assert _violations(path) == []


def test_the_import_check_catches_internal_calls(tmp_path):
    """The check above can fail: module imports and internal attributes are caught."""
    f = tmp_path / "p.py"
    f.write_text("import workbench as wb\nfrom workbench import stability as st\n"
                 "from workbench.continuation import cycle_branch_from_hopf\n"
                 "from workbench.core import complex_pairs\n"
                 "from workbench.models import gritli\n"
                 "from workbench.papers.gritli import lmi\n"
                 "wb.continue_cycles, wb.analysis\n")
    assert _violations(f) == ["line 2: from workbench import stability",
                              "line 3: from workbench.continuation import "
                              "cycle_branch_from_hopf", "line 7: wb.analysis"]


def test_every_public_name_resolves():
    for name in wb._API:
        assert getattr(wb, name) is not None, name
    assert sorted(wb.__all__) == sorted(list(wb._API) + ["__version__"])


# ------------------------------------------------------------------ the convention
#: call -> the leading positional arguments it takes, in order
CONVENTION = {
    "equilibria": ("model", "start", "params"),
    "hopf_points": ("model", "parameter", "start", "interval", "params"),
    "hurwitz_scan": ("model", "parameter", "start", "interval", "params"),
    "continue_equilibria": ("model", "parameter", "start", "interval", "params"),
    "continue_cycles": ("model", "parameter", "start", "interval", "params"),
    "switch_branch": ("model", "parameter", "start", "interval", "params"),
    "hopf_curve": ("model", "parameter", "start", "interval", "params"),
    "cycle_curve": ("model", "parameter", "start", "interval", "params"),
    "recheck_fold": ("model", "parameter", "start", "interval", "params"),
    "analyse": ("model", "parameter", "start", "interval", "params"),
}


@pytest.mark.parametrize("name", sorted(CONVENTION))
def test_a_public_call_takes_its_arguments_in_the_one_order(name):
    sig = inspect.signature(getattr(wb, name))
    params = list(sig.parameters.values())
    positional = [p.name for p in params if p.kind in (p.POSITIONAL_ONLY,
                                                      p.POSITIONAL_OR_KEYWORD)]
    assert tuple(positional) == CONVENTION[name]
    assert sig.parameters["params"].default is None
    assert all(p.default is inspect.Parameter.empty for p in params[:len(positional) - 1])
    keywords = [p for p in params if p.kind == p.KEYWORD_ONLY]
    assert keywords and keywords[0].name == "options" and keywords[0].default is None
    assert not any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params)
    doc = inspect.getdoc(getattr(wb, name))
    assert "Returns" in doc and "-------" in doc          # numpydoc sections


def test_the_hurwitz_scan_and_the_branch_search_have_their_own_names():
    assert wb.hurwitz_scan.__module__ == "workbench.stability"
    assert wb.hopf_points.__module__ == "workbench.analysis"
    m = hopf_normal_form()
    a = wb.hurwitz_scan(m, "alpha", np.zeros(2), (-0.5, 0.7))
    b = wb.hopf_points(m, "alpha", np.zeros(2), (-0.5, 0.7))
    assert [h.value for h in a.points] == pytest.approx([0.0], abs=1e-12)
    assert [h.value for h in b.points] == pytest.approx([0.0], abs=1e-12)


# ------------------------------------------------------------ ranges and parameters
def _line():
    x, lam = ca.SX.sym("x"), ca.SX.sym("lam")
    return wb.Model.from_expressions(name="line", states={"x": x},
                                     parameters={"lam": (lam, 0.0)}, rhs=[lam - x])


def _transcritical():
    x, lam = ca.SX.sym("x"), ca.SX.sym("lam")
    return wb.Model.from_expressions(name="tc", states={"x": x},
                                     parameters={"lam": (lam, 0.0)}, rhs=[lam * x - x ** 2])


def test_a_range_comes_only_from_the_interval():
    m = _line()
    with pytest.raises(InputError, match=r"^options.p_max = 2\.0 is invalid") as e:
        wb.continue_equilibria(m, "lam", [0.0], (-1.0, 1.0),
                               options=wb.ContinuationOptions(p_max=2.0))
    assert "\n" not in str(e.value)
    same = wb.ContinuationOptions(p_min=-1.0, p_max=1.0)          # no conflict: accepted
    br = wb.continue_equilibria(m, "lam", [-1.0], (-1.0, 1.0), options=same)
    assert br.success and br.rows[-1]["lam"] == pytest.approx(1.0, abs=1e-12)
    assert br.options.p_min == -1.0 and br.options.p_max == 1.0   # from the interval


def test_params_that_differ_from_a_start_point_are_refused():
    m = hopf_normal_form()
    h = wb.hopf_points(m, "alpha", np.zeros(2), (-0.5, 0.5)).points[0]
    with pytest.raises(InputError, match="^params = ") as e:
        wb.continue_cycles(m, "alpha", h, (-0.5, 0.5), {"omega": 2.0})
    assert "\n" not in str(e.value) and "omega = 1.3" in str(e.value)
    with pytest.raises(InputError, match="^params = "):        # no silent replacement
        wb.hopf_curve(m, "omega", h, (0.5, 2.0), {"omega": 2.0})
    c = wb.hopf_curve(m, "omega", h, (1.0, 1.5), {"omega": 1.3, "alpha": 7.0},
                      options=wb.ContinuationOptions(ds_max=0.1))
    # its own parameter is exempt; the curve of this normal form is alpha = 0
    assert c.success and c.rows[-1]["omega"] == pytest.approx(1.5)
    np.testing.assert_allclose(c.column("alpha"), 0.0, atol=1e-12)
    with pytest.raises(InputError, match="^start omega = 1.3"):
        wb.hopf_curve(m, "omega", h, (1.5, 2.0))


def test_both_ways_joins_the_halves_through_the_start():
    """x' = lam - x: the equilibrium x = lam, continued both ways from lam = 0.25."""
    m = _line()
    opts = wb.ContinuationOptions(ds_max=0.05)
    br = wb.continue_equilibria(m, "lam", [0.25], (-1.0, 1.0), at=0.25, options=opts)
    assert isinstance(br, wb.TwoWayResult) and br.success, br.message
    back, fwd = br.halves
    lam = br.column("lam")
    assert len(br.rows) == len(back.rows) + len(fwd.rows) - 1
    assert lam[0] == pytest.approx(-1.0) and lam[-1] == pytest.approx(1.0)
    assert np.all(np.diff(lam) > 0)
    assert np.count_nonzero(lam == 0.25) == 1                     # the start, once
    np.testing.assert_allclose([r["x"][0] for r in br.rows], lam, atol=1e-12)
    one = wb.continue_equilibria(m, "lam", [0.25], (-1.0, 1.0), at=0.25, direction=1,
                                 options=opts)
    assert not isinstance(one, wb.TwoWayResult) and one.rows[0]["lam"] == 0.25


@pytest.mark.parametrize("at", [0.5, -0.5])
def test_both_ways_moves_the_special_points_with_their_rows(at):
    """x' = lam x - x^2 on x = 0: the BP at lam = 0 lies in the backward half from 0.5
    and in the forward half from -0.5; its index is a row of the joined branch."""
    br = wb.continue_equilibria(_transcritical(), "lam", [0.0], (-1.0, 1.0), at=at,
                                direction="both")
    (bp,) = br.specials("BP")
    assert abs(bp.parameter) < 1e-9
    assert br.rows[bp.index]["lam"] == bp.parameter
    assert br.rows[bp.index].get("special") == "BP"


def test_a_fold_of_cycles_is_rechecked_on_the_one_parameter_branch():
    """Bautin's normal form: the cycles r^2 = (beta +- sqrt(beta^2 + 4 mu)) / 2 meet at
    the fold mu = -beta^2 / 4 (beta = 1: -0.25, r^2 = 1/2).  From the outer cycle just
    beside the fold the branch goes through it both ways."""
    sys.path.insert(0, str(ROOT / "examples"))
    import bautin

    m = bautin.model()
    mu = -0.2499
    r = np.sqrt((1 + np.sqrt(1 + 4 * mu)) / 2)
    tau = np.linspace(0, 1, 201)
    X = np.c_[r * np.cos(2 * np.pi * tau), r * np.sin(2 * np.pi * tau)]
    o = wb.solve_orbit(m, (2 * np.pi * tau, X, 2 * np.pi), {"mu": mu},
                       options=wb.CollocationOptions(ntst=20, degree=4))
    assert o.success
    br = wb.recheck_fold(m, "mu", o, (-0.3, -0.2),
                         options=wb.ContinuationOptions(ds=0.01, ds_max=0.02, max_steps=60))
    lpc = br.specials("LPC")
    assert len(lpc) == 1 and lpc[0].parameter == pytest.approx(-0.25, abs=1e-8)
    assert br.rows[lpc[0].index]["mu"] == lpc[0].parameter
    with pytest.raises(InputError, match="^params = "):
        wb.recheck_fold(m, "mu", o, (-0.3, -0.2), {"beta": 2.0})


def test_switch_branch_both_ways_follows_the_other_branch_through_the_point():
    """x' = lam x - x^2: at the BP (lam = 0) of x = 0 the other branch is x = lam; both
    senses joined run through the point once."""
    m = _transcritical()
    br = wb.continue_equilibria(m, "lam", [0.0], (-1.0, 1.0), at=-0.5, direction=1)
    (bp,) = br.specials("BP")
    with pytest.raises(InputError, match="^parameter = "):
        wb.switch_branch(m, "mu", bp, (-1.0, 1.0))
    with pytest.raises(InputError, match="^start lam = "):
        wb.switch_branch(m, "lam", bp, (0.5, 1.0))
    new = wb.switch_branch(m, "lam", bp, (-1.0, 1.0), direction="both",
                           options=wb.ContinuationOptions(ds_max=0.05))
    assert new.success, new.message
    lam = new.column("lam")
    np.testing.assert_allclose([r["x"][0] for r in new.rows], lam, atol=1e-9)
    assert lam.min() == pytest.approx(-1.0) and lam.max() == pytest.approx(1.0)
    assert np.count_nonzero(np.abs(lam - bp.parameter) < 1e-12) == 1
