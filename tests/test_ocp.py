"""The Gauss-Newton SQP on HPIPM (workbench.ocp) against closed forms and IPOPT."""

import casadi as ca
import numpy as np
import pytest

from workbench.ocp import GaussNewtonOCP, GNOptions, pack, unpack, warm_start_inputs


def _pendulum(h=0.05):
    """A damped pendulum x = (theta, omega), torque u, one RK4 step; cost
    |x - (pi, 0)|^2 weighted + 0.1 u^2 per interval; parameter: a target offset."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 1)

    def f(z):
        return ca.vertcat(z[1], -ca.sin(z[0]) - 0.1 * z[1] + u)

    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    xn = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    r = ca.vertcat(np.sqrt(h) * (x[0] - np.pi - p[0]), 0.3 * np.sqrt(h) * x[1],
                   np.sqrt(0.1 * h) * u)
    stage = ca.Function("pend_stage", [x, u, p], [xn, r])
    xN, pN = ca.SX.sym("x", 2), ca.SX.sym("pN", 1)
    terminal = ca.Function("pend_terminal", [xN, pN], [3 * (xN - ca.vertcat(np.pi, 0))])
    return stage, terminal


def _ipopt(stage, terminal, N, x0, P, umax):
    X = ca.MX.sym("X", 2, N + 1)
    U = ca.MX.sym("U", 1, N)
    J, g = 0, [X[:, 0] - x0]
    for k in range(N):
        xn, r = stage(X[:, k], U[k], P[k])
        J += ca.sumsqr(r)
        g.append(xn - X[:, k + 1])
    J += ca.sumsqr(terminal(X[:, N], 0))
    w = ca.veccat(X, U)
    s = ca.nlpsol("s", "ipopt", {"x": w, "f": J, "g": ca.vertcat(*g)},
                  {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                   "ipopt.tol": 1e-12, "ipopt.bound_relax_factor": 0})   # exact bounds
    lb = np.concatenate([np.full(2 * (N + 1), -np.inf), np.full(N, -umax)])
    sol = s(x0=0, lbx=lb, ubx=-lb, lbg=0, ubg=0)
    assert s.stats()["success"]
    return float(sol["f"]), np.array(sol["x"]).ravel()[2 * (N + 1):]


@pytest.mark.parametrize("umax", [0.6, 10.0])            # with and without active bounds
def test_converged_gauss_newton_is_the_ipopt_optimum(umax):
    stage, terminal = _pendulum()
    N, x0 = 60, np.array([0.3, 0.0])
    P = 0.02 * np.sin(np.arange(N))[None, :]
    ocp = GaussNewtonOCP(stage, terminal, N, -umax, umax, GNOptions(max_iter=100, tol=1e-11,
                                                                      qp_tol=1e-12))
    w0 = np.zeros(ocp.nw)
    sol = ocp.solve(x0, w0, P, 0.0)
    J, U = _ipopt(stage, terminal, N, x0, P[0], umax)
    assert sol.success, sol.message
    assert sol.cost == pytest.approx(J, rel=1e-10)
    np.testing.assert_allclose(sol.w[2::3], U, atol=1e-6)
    assert np.max(np.abs(sol.w[2::3])) <= umax + 1e-12
    if umax < 1:
        assert np.mean(np.abs(sol.w[2::3]) > umax - 1e-6) > 0.2      # bounds really active


def test_uncompiled_linearisation_gives_the_same_solution(monkeypatch):
    stage, terminal = _pendulum()
    P = np.zeros((1, 20))
    a = GaussNewtonOCP(stage, terminal, 20, -1, 1, GNOptions(max_iter=50))
    b = GaussNewtonOCP(stage, terminal, 20, -1, 1, GNOptions(max_iter=50, compile=False))
    assert not b.compiled
    sa, sb = a.solve([0.2, 0.0], np.zeros(a.nw), P, 0.0), b.solve([0.2, 0.0], np.zeros(b.nw),
                                                                   P, 0.0)
    np.testing.assert_allclose(sa.w, sb.w, rtol=0, atol=1e-12)


def test_iteration_limit_and_bad_bounds_are_reported():
    from workbench.core import InputError

    stage, terminal = _pendulum()
    ocp = GaussNewtonOCP(stage, terminal, 30, -0.5, 0.5, GNOptions(max_iter=1, tol=1e-14))
    sol = ocp.solve([1.0, 0.0], np.zeros(ocp.nw), np.zeros((1, 30)), 0.0)
    assert sol.status == "not_converged" and "max_iter" in sol.message
    with pytest.raises(InputError, match="lbu"):
        GaussNewtonOCP(stage, terminal, 30, 1.0, -1.0)
    with pytest.raises(InputError, match="N = 0"):
        GaussNewtonOCP(stage, terminal, 0, -1.0, 1.0)


def test_warm_start_shifts_by_one_interval_and_by_a_fraction():
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p")
    stage = ca.Function("lin_stage", [x, u, p], [x + u + p, x])
    q = ca.MX.sym("q")
    params = ca.Function("ps", [q], [q * ca.DM.ones(1, 3), q])
    X = np.arange(8.0).reshape(4, 2).T          # N = 3: states (2, 4)
    U = np.array([[10.0, 11.0, 12.0]])
    w = np.array(pack(ca.DM(X), ca.DM(U))).ravel()
    one = warm_start_inputs(stage, 3, params, 1.0)
    ws, P, pN = one(w, 0.5, 1)
    Xs, Us = (np.array(a) for a in unpack(ws, 3, 2, 1))
    np.testing.assert_array_equal(Xs[:, :3], X[:, 1:])
    np.testing.assert_array_equal(Xs[:, 3], X[:, 3] + 12.0 + 0.5)   # propagated by stage
    np.testing.assert_array_equal(Us.ravel(), [11.0, 12.0, 12.0])
    np.testing.assert_array_equal(np.array(one(w, 0.5, 0)[0]).ravel(), w)   # no shift
    quarter = warm_start_inputs(stage, 3, params, 0.25)
    Xq, Uq = (np.array(a) for a in unpack(quarter(w, 0.5, 1)[0], 3, 2, 1))
    np.testing.assert_allclose(Xq[:, 0], 0.75 * X[:, 0] + 0.25 * X[:, 1])
    np.testing.assert_array_equal(Uq.ravel(), [10.0, 11.0, 12.0])
