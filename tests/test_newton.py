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


def _raising(exc):
    """x^2 + y^2 = 4, x = y, whose evaluation raises ``exc`` once |x| > 2.5 (a model
    whose right-hand side fails off the solution: a zero pivot, an overflow, a CasADi
    evaluation error, a NaN refused by numpy)."""
    def fun(x, jac=True):
        if abs(x[0]) > 2.5:
            raise exc
        return _circle(x)
    return fun


@pytest.mark.parametrize("exc", [ZeroDivisionError("division by zero"),
                                 OverflowError("overflow"), FloatingPointError("invalid"),
                                 np.linalg.LinAlgError("Singular matrix"),
                                 RuntimeError("Error in Function::call"),
                                 ValueError("array must not contain infs or NaNs")])
def test_an_exception_in_the_residual_ends_the_iteration_unconverged(exc):
    rep = newton(_raising(exc), [3.0, 1.0], DenseSolve(), tol=1e-14, max_iter=20)
    assert not rep.converged and type(exc).__name__ in rep.failure
    assert rep.message == ""            # not a NewtonStop
    # from a start where the residual evaluates, the same iteration converges
    assert newton(_raising(exc), [2.0, 1.0], DenseSolve(), tol=1e-14, max_iter=20).converged


def test_bad_input_raised_by_the_residual_is_not_swallowed():
    from workbench.core import InputError

    with pytest.raises(InputError):
        newton(_raising(InputError("x = 3 is invalid")), [3.0, 1.0], DenseSolve(),
               tol=1e-14, max_iter=20)


def test_a_singular_jacobian_and_a_diverging_iterate_end_the_iteration():
    def singular(x, jac=True):          # x^2 = 0 from x = 0: J = 0
        return np.array([x[0] ** 2 + 1e-3]), np.array([[2 * x[0]]])

    rep = newton(singular, [0.0], DenseSolve(), tol=1e-14, max_iter=20)
    assert not rep.converged and "LinAlgError" in rep.failure

    def steep(x, jac=True):             # exp(-x) - 1 from x = -30: |r_0| = 1e13
        return np.array([np.exp(-x[0]) - 1.0]), np.array([[-np.exp(-x[0])]])
    # Newton approaches the root 0 about one unit per step: the divergence bound is
    # relative to the first residual, so a large one is no divergence
    rep = newton(steep, [-30.0], DenseSolve(), tol=1e-14, max_iter=200, diverge=1e3)
    assert rep.converged and abs(rep.w[0]) < 1e-12

    def cubic(x, jac=True):             # Newton on x^(1/3): x_{k+1} = -2 x_k diverges
        r = np.sign(x[0]) * abs(x[0]) ** (1 / 3)
        return np.array([r]), np.array([[abs(x[0]) ** (-2 / 3) / 3]])
    rep = newton(cubic, [1e-3], DenseSolve(), tol=1e-14, max_iter=200, diverge=1e3)
    assert not rep.converged and "diverging" in rep.failure and rep.steps < 200
    assert rep.residual == pytest.approx(1e-1)          # the best iterate is the start
