"""Reference systems with closed-form answers, shared by the tests (cf. CasADi's
Hock-Schittkowski set, diffrax's DETEST): each returns a Model and its known answers."""

import casadi as ca
import numpy as np

from workbench.models.base import Model, free


def circle(omega=1.0, a=0.7, scale_y=1.0):
    """x' = x(1-r^2) - y(w + a x), y' = y(1-r^2) + x(w + a x).

    The unit circle is a periodic orbit with non-uniform speed theta' = w + a cos theta:
    T = 2 pi / sqrt(w^2 - a^2); non-trivial multiplier exp(-2T).  ``scale_y`` rescales the
    second state (y_model = scale_y * y) to test the arclength weights.
    """
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    X, Y = x[0], x[1] / scale_y
    r2 = X * X + Y * Y
    rhs = ca.vertcat(X * (1 - r2) - Y * (p[0] + p[1] * X),
                     scale_y * (Y * (1 - r2) + X * (p[0] + p[1] * X)))
    m = Model("circle", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
              [free("w", omega, "", "test", ""), free("a", a, "", "test", "")])
    T = 2 * np.pi / np.sqrt(omega ** 2 - a ** 2)
    return m, {"T": T, "mu": np.exp(-2 * T)}


def hopf_normal_form(omega=1.3, s=-1.0, scale_y=1.0):
    """x' = a x - w y + s x r^2, y' = w x + a y + s y r^2: cycles r^2 = -a/s, T = 2pi/w."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    X, Y = x[0], x[1] / scale_y
    r2 = X * X + Y * Y
    rhs = ca.vertcat(p[0] * X - p[1] * Y + s * X * r2,
                     scale_y * (p[1] * X + p[0] * Y + s * Y * r2))
    return Model("hopf_nf", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
                 [free("alpha", 0.0, "", "test", ""), free("omega", omega, "", "test", "")])


def fold():
    """x' = lam - x^2: fold (LP) at lam = 0, branch x = sqrt(lam)."""
    x = ca.SX.sym("x", 1)
    p = ca.SX.sym("p", 1)
    return Model("fold", x, ca.SX.sym("u", 0), p, ca.vertcat(p[0] - x[0] ** 2), ("x",), (),
                 [free("lam", 1.0, "", "test", "")])


def linear(A):
    """x' = A x (closed form expm)."""
    n = A.shape[0]
    x = ca.SX.sym("x", n)
    p = ca.SX.sym("p", 1)
    return Model("linear", x, ca.SX.sym("u", 0), p, ca.mtimes(ca.DM(A), x),
                 tuple(f"x{i}" for i in range(n)), (), [free("dummy", 0.0, "", "test", "")])


def pitchfork():
    """x' = mu x - x^3, y' = -y: a pitchfork of equilibria at mu = 0, x = +-sqrt(mu)."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 1)
    rhs = ca.vertcat(p[0] * x[0] - x[0] ** 3, -x[1])
    return Model("pitchfork", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
                 [free("mu", -0.5, "", "test", "")])


def cycle_pitchfork():
    """The stable unit circle in (x, y), period 2 pi, times w' = mu w - w^3 (coupled to the
    circle's speed by w^2): the cycle w = 0 has the multiplier exp(2 pi mu), a pitchfork
    of cycles (BPC) at mu = 0, and beyond it the cycles w = +-sqrt(mu) with the period
    2 pi / (1 + mu) (the speed is 1 + w^2)."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 1)
    X, Y, w = x[0], x[1], x[2]
    r2 = X * X + Y * Y
    om = 1 + w * w
    rhs = ca.vertcat(X * (1 - r2) - om * Y, Y * (1 - r2) + om * X, p[0] * w - w ** 3)
    return Model("cycle_pitchfork", x, ca.SX.sym("u", 0), p, rhs, ("x", "y", "w"), (),
                 [free("mu", -0.3, "", "test", "")])
