"""LMI design: a-posteriori verification, Theorem 1's conclusion by sampling, rejection of
infeasible set-ups and of solver answers that do not verify."""

import numpy as np
import pytest

from workbench.core import InputError
from workbench.models import gritli
from workbench.papers.gritli import lmi

V = gritli.closed_loop().param_values()
SIGMA = 10.0


@pytest.fixture(scope="module")
def design01():
    return lmi.design(V, 0.1, SIGMA)


def test_design_is_verified_and_stabilising(design01):
    d = design01
    assert d.success and d.verified and not d.violated
    assert np.all(d.closed_loop_eigenvalues.real < 0)
    assert set(d.margins) >= {"71a", "71b", "71c", "71d", "29a", "29b", "Hurwitz A+BK"}


def test_theorem_1_conclusion_holds_on_samples(design01):
    """Independent of the LMI algebra: V = e' P e decreases along (23) wherever
    |e_bar| > eps and |e1| <= 2 sigma, for every nonlinearity difference |df| <= gamma_L."""
    d = design01
    E = lmi.error_matrices(V)
    P = np.linalg.inv(d.variables["S"])
    Acl = E["A"] + np.outer(E["Bbar"], d.K)
    sigma = np.deg2rad(SIGMA)
    gL = 2 * (sigma - np.sin(sigma))
    rng = np.random.default_rng(0)
    worst = -np.inf
    for _ in range(20000):
        e = rng.normal(size=3) * rng.choice([1e-1, 1, 10])
        e[0] = np.clip(e[0], -2 * sigma, 2 * sigma)
        if np.linalg.norm(e) <= 0.1:
            continue
        df = rng.uniform(-gL, gL)
        worst = max(worst, 2 * e @ P @ (Acl @ e + E["Dbar"] * df))
    assert worst < 0


def test_gains_grow_as_epsilon_shrinks():
    norms = [np.linalg.norm(lmi.design(V, e, SIGMA).K) for e in (0.1, 0.01, 0.001)]
    assert norms[0] < norms[1] < norms[2]


def test_infeasible_set_up_is_rejected():
    """The robust LMI cannot reject rho = 5 into a 0.005 ball: its gain is not accepted."""
    rob, opts = lmi.RobustBounds(rho=5.0), lmi.LMIOptions(mode="normalized")
    r = lmi.design(V, 0.005, SIGMA, robust=rob, options=opts)
    assert not r.verified and r.status != "success"
    if not r.variables:
        # no point returned: the solver's own verdict, nothing to verify
        assert r.status == "infeasible" and r.K is None and not r.violated
    else:
        # a point returned (today: 'optimal_inaccurate'): the a-posteriori check refutes
        # it, and checking the same point again from its variables alone agrees
        assert r.status in ("inaccurate", "infeasible") and r.violated
        again = lmi.verify(V, 0.005, SIGMA, r.variables, options=opts, robust=rob)
        assert not again.verified and set(again.violated) == set(r.violated)
        assert all(again.relative_margins[k] <= opts.verify_tol for k in r.violated)


def test_verification_does_not_trust_the_solver(design01):
    """A perturbed point is caught, with the violated inequality named."""
    var = dict(design01.variables)
    var["S"] = var["S"] - 2 * np.linalg.eigvalsh(var["S"]).max() * np.eye(3)
    r = lmi.verify(V, 0.1, SIGMA, var, "optimal")
    assert not r.verified and "71c" in r.violated and "violated" in r.message
    bad = lmi.verify(V, 0.1, SIGMA, {"K": -design01.K})
    assert not bad.verified and "Hurwitz A+BK" in bad.violated


def test_feasp_mode_and_robust_frontier():
    f = lmi.design(V, 0.1, SIGMA, options=lmi.LMIOptions(mode="feasp"))
    assert f.verified and f.variables["t"] > 0
    fr = lmi.robust_frontier(V, 0.1, SIGMA, lmi.RobustBounds(), tol=0.1)
    assert fr["rho_max"] is not None and 0 < fr["rho_max"] < 5
    assert fr["design"].verified and "95" in fr["design"].margins


def test_bad_options():
    with pytest.raises(InputError, match="LMIOptions.solver"):
        lmi.LMIOptions(solver="NOPE")
    with pytest.raises(InputError, match="epsilon"):
        lmi.design(V, 0.0, SIGMA)
    with pytest.raises(InputError, match="sigma"):
        lmi.design(V, 0.1, 0.0)
