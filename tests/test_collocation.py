"""Collocation: measured convergence order, multipliers, mesh adaptation, failures."""

import numpy as np
import pytest
from reference_systems import circle

from workbench import collocation as C
from workbench.core import InputError


def guess(T, n=200):
    t = np.linspace(0, T, n)
    return t, np.c_[np.cos(2 * np.pi * t / T), np.sin(2 * np.pi * t / T)], 1.05 * T


@pytest.mark.parametrize("degree", [2, 3])
def test_measured_convergence_order_is_2d(degree):
    """Gauss collocation is superconvergent: period error O(h^(2d))."""
    m, ref = circle()
    errs = []
    Ns = (8, 16, 32)
    for N in Ns:
        o = C.solve_orbit(m, guess(ref["T"]), {}, options=C.CollocationOptions(ntst=N,
                                                                             degree=degree))
        assert o.success
        errs.append(abs(o.period - ref["T"]))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders >= 2 * degree - 0.5), orders


def test_multipliers_closing_error_and_phase():
    m, ref = circle()
    o = C.solve_orbit(m, guess(ref["T"]), {}, options=C.CollocationOptions(ntst=30, degree=4))
    assert o.trivial_error < 1e-10
    assert abs(C.nontrivial(o.multipliers)[0] - ref["mu"]) < 1e-9
    assert o.stable and o.closing_error < 1e-8
    # superconvergence O(h^(2d)) at the mesh points, O(h^(d+1)) in between
    xm = o.system.evaluate(o.w, o.mesh, o.mesh[:-1])
    np.testing.assert_allclose(np.hypot(xm[:, 0], xm[:, 1]), 1.0, atol=1e-9)
    _, x = o.states()
    np.testing.assert_allclose(np.hypot(x[:, 0], x[:, 1]), 1.0, atol=1e-5)
    lo, hi = o.extreme(0)
    assert hi == pytest.approx(1.0, abs=1e-5) and lo == pytest.approx(-1.0, abs=1e-5)


def test_mesh_adaptation_reduces_the_error():
    """Strongly non-uniform speed (a = 0.95): equidistribution lowers the error at fixed N."""
    from workbench.simulation import simulate

    m, ref = circle(a=0.95)
    t = np.linspace(0, ref["T"], 4001)
    g = (t, simulate(m, [1.0, 0.0], t, {}).x, ref["T"])
    opts = C.CollocationOptions(ntst=12, degree=3)
    uni = C.solve_orbit(m, g, {}, options=opts)
    ada = C.solve_orbit(m, g, {}, options=opts.replace(adapt=3))
    assert uni.success and ada.success
    assert ada.error_estimate < 0.5 * uni.error_estimate
    assert abs(ada.period - ref["T"]) < 0.2 * abs(uni.period - ref["T"])
    assert np.all(np.diff(ada.mesh) > 0) and not np.allclose(np.diff(ada.mesh), 1 / 12)


def test_failed_solve_is_a_status_with_the_best_iterate():
    m, ref = circle()
    t = np.linspace(0, 1, 50)
    bad_guess = (t, np.c_[3 * np.cos(2 * np.pi * t), np.sin(4 * np.pi * t)], 0.3)
    o = C.solve_orbit(m, bad_guess, {}, options=C.CollocationOptions(max_iter=2))
    assert o.status == "not_converged" and "try" in o.message
    assert np.isfinite(o.residual) and o.w.size > 0
    eq = C.solve_orbit(m, (t, np.zeros((50, 2)) + 1e-9, 1.0), {})
    assert eq.status == "equilibrium"


def test_bad_input():
    m, _ = circle()
    with pytest.raises(InputError, match="guess"):
        C.solve_orbit(m, (np.arange(3), np.zeros((3, 5)), 1.0), {})
    with pytest.raises(InputError, match="CollocationOptions.degree"):
        C.CollocationOptions(degree=9)


def test_a_grown_equidistributed_mesh_carries_the_orbit():
    """equidistribute with more intervals, regrid, re-solve: the orbit on the grown mesh
    is the same circle (period of the closed form) and its error estimate falls like
    h^(d+1)."""
    m, ref = circle()
    o = C.solve_orbit(m, guess(ref["T"]), {}, options=C.CollocationOptions(ntst=12))
    new = C.equidistribute(o.system, o.w, o.mesh, 24)
    assert new.size == 25 and new[0] == 0 and new[-1] == 1 and np.all(np.diff(new) > 0)
    sys2 = C.system(m, 24, 4)
    w2 = C.regrid(o.system, o.w, o.mesh, sys2, new)
    e1 = C.mesh_error(o.system, o.w, o.mesh)
    # the interpolant on the new nodes is within the old polynomial's own error (range 2)
    tau = np.linspace(0, 1, 501)
    assert np.abs(sys2.evaluate(w2, new, tau) - o.system.evaluate(o.w, o.mesh, tau)).max() \
        <= 2 * e1
    o2 = C._solve_fixed(sys2, w2, o.parameters, new, o.options.replace(ntst=24))
    assert o2.success and abs(o2.period - ref["T"]) < 1e-10
    e2 = C.mesh_error(sys2, o2.w, new)
    assert e2 < e1 / 2 ** 4, (e1, e2)


def _circle_linearisation(N=20, seed=0):
    """The circle's orbit on N intervals and a bordered linearisation at it with a random
    border row (N n^2 = 4 N: the numpy algebra)."""
    m, ref = circle()
    o = C.solve_orbit(m, guess(ref["T"]), {}, options=C.CollocationOptions(ntst=N))
    assert o.success
    sysm, h = o.system, np.diff(o.mesh)
    pv = np.array(o.parameters, dtype=float)
    xref, fref = sysm.reference(o.w, pv, h)
    z = np.concatenate([o.w, [pv[0]]])
    a = np.random.default_rng(seed).standard_normal(z.size)
    return sysm, z, pv, h, xref, fref, a


def test_the_numpy_algebra_solves_as_the_kernels_do():
    """The numpy algebra's solve (one batched product for the interior right-hand side,
    SuperLU on the reduced system) and its row columns J^-1 [e_phase, e_border] (a
    two-column solve) against the compiled kernels' factorisation of the same Jacobian,
    an independent implementation: equal to 1e-12 relative (rounding of a system of
    condition ~1e3), the same determinant sign, and J x = b to 1e-12 through the
    linearisation's own residual's derivative (a central difference of the residual,
    exact for the affine border and to O(eps^(2/3)) elsewhere: 1e-6 relative)."""
    sysm, z, pv, h, xref, fref, a = _circle_linearisation()
    assert not sysm.compiled                        # N n^2 = 80: the numpy algebra
    lin = sysm.linearise(z, pv, h, xref, fref, a, z, 0)
    b = np.random.default_rng(1).standard_normal(z.size)
    x = lin.solve(b)
    # J x by a central difference of the bordered residual
    eps = 1e-6 / np.abs(x).max()
    res = [sysm.residual(z + s * eps * x, pv, h, xref, fref, a, z, 0) for s in (1, -1)]
    Jx = (res[0] - res[1]) / (2 * eps)
    assert np.abs(Jx - b).max() < 1e-6 * np.abs(b).max()
    if not C._compiled_available():
        pytest.skip("numba missing: no kernels to compare with")
    sysm.compiled = True
    try:
        ker = sysm.linearise(z, pv, h, xref, fref, a, z, 0)
        xk = ker.solve(b)
        assert np.abs(x - xk).max() < 1e-12 * np.abs(xk).max()
        cols, colk = lin._row_columns(), ker._row_columns()
        assert np.abs(cols - colk).max() < 1e-12 * np.abs(colk).max()
        assert lin.det_sign() == ker.det_sign() != 0
    finally:
        sysm._compiled = None                 # back to the size rule (a cached system)
