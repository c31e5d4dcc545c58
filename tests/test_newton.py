"""The one Newton iteration and the one bisection (closed forms)."""

import numpy as np
import pytest
import scipy.sparse as sp

from workbench.newton import ChordSolve, DenseSolve, NewtonStop, bisect_threshold, newton


def _circle(x, jac=True):
    """x^2 + y^2 = 4, x = y: root (sqrt 2, sqrt 2)."""
    r = np.array([x[0] ** 2 + x[1] ** 2 - 4.0, x[0] - x[1]])
    J = np.array([[2 * x[0], 2 * x[1]], [1.0, -1.0]])
    return r, J


def test_dense_newton_converges_quadratically_to_the_root():
    rep = newton(_circle, [3.0, 1.0], DenseSolve(), tol=1e-14, max_iter=20)
    assert rep.converged and rep.iterations <= 7
    np.testing.assert_allclose(rep.w, [np.sqrt(2)] * 2, rtol=1e-14)


def test_a_chord_iteration_reuses_a_factorisation():
    def fun(x, jac=True):
        r, J = _circle(x)
        return r, (sp.csc_matrix(J) if jac else None)

    first = newton(fun, [3.0, 1.0], ChordSolve(), tol=1e-12, max_iter=20)
    again = newton(fun, first.w + 1e-3, ChordSolve(first.lu), tol=1e-12, max_iter=20)
    assert again.converged and again.factorizations <= 1 < first.factorizations


def test_a_failed_iteration_returns_the_best_iterate_and_the_stop_message():
    def no_root(x, jac=True):          # x^2 + 1 = 0 has no real root
        return np.array([x[0] ** 2 + 1.0]), np.array([[2 * x[0]]])

    rep = newton(no_root, [1.0], DenseSolve(), tol=1e-12, max_iter=30, backtrack=10)
    assert not rep.converged and rep.residual >= 1.0

    def stop(x):
        raise NewtonStop("integration failed")

    rep = newton(_circle, [3.0, 1.0], DenseSolve(), tol=1e-14, max_iter=20, check_step=stop)
    assert not rep.converged and rep.message == "integration failed" and rep.steps == 0


@pytest.mark.parametrize("threshold", [0.0, 0.3, 1.7, 4.99])
def test_bisection_finds_the_threshold(threshold):
    calls = []

    def holds(x):
        calls.append(x)
        return x <= threshold

    got = bisect_threshold(holds, 0.0, 5.0, tol=1e-6)
    assert got <= threshold < got + 1e-6 + 1e-15 and calls[:2] == [0.0, 5.0]
    assert bisect_threshold(lambda x: False, 0.0, 5.0, tol=1e-3) is None
    assert bisect_threshold(lambda x: True, 0.0, 5.0, tol=1e-3) == 5.0


def test_broyden_on_a_stale_factorisation_beats_the_chord_method():
    """Good Broyden (Kelley's brsol) on the Jacobian at a distant point converges
    superlinearly where the chord method on the same matrix is linear."""
    from workbench.newton import BroydenSolve

    def fun(x, jac=True):
        r, J = _circle(x)
        return r, (sp.csc_matrix(J) if jac else None)

    stale = fun(np.array([2.2, 0.9]))[1]
    import scipy.sparse.linalg as spla

    runs = {}
    for name, cls in (("chord", ChordSolve), ("broyden", BroydenSolve)):
        runs[name] = newton(fun, [1.6, 1.3], cls(spla.splu(stale), refactor=10.0),
                            tol=1e-13, max_iter=60)
    assert runs["broyden"].converged and runs["chord"].converged
    np.testing.assert_allclose(runs["broyden"].w, [np.sqrt(2)] * 2, rtol=1e-13)
    assert runs["broyden"].factorizations == 0
    assert runs["broyden"].steps < runs["chord"].steps
