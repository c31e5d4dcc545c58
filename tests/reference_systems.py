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
    """The stable unit circle in (x, y), period 2 pi, times w' = (mu - nu^2) w - w^3
    (coupled to the circle's speed by w^2; nu = 0 by default): the cycle w = 0 has the
    multiplier exp(2 pi (mu - nu^2)), a symmetric pitchfork of cycles (BPC, w -> -w) on
    the curve mu = nu^2, and beyond it the cycles w = +-sqrt(mu - nu^2) with the period
    2 pi / (1 + mu - nu^2) (the speed is 1 + w^2)."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    X, Y, w = x[0], x[1], x[2]
    r2 = X * X + Y * Y
    om = 1 + w * w
    rhs = ca.vertcat(X * (1 - r2) - om * Y, Y * (1 - r2) + om * X,
                     (p[0] - p[1] ** 2) * w - w ** 3)
    return Model("cycle_pitchfork", x, ca.SX.sym("u", 0), p, rhs, ("x", "y", "w"), (),
                 [free("mu", -0.3, "", "test", ""), free("nu", 0.0, "", "test", "")])


def cusp_of_cycles():
    """r' = r R(r^2), phi' = 1 with R(u) = b1 + b2 (u - 1) - (u - 1)^3 (in x, y): the
    cycles are the circles r^2 = u with R(u) = 0, period 2 pi; their folds (LPC) lie on
    the curve b2 = 3 s^2, b1 = -2 s^3 (s = u - 1), which has a cusp of cycles (CPC) at
    b1 = b2 = 0 on the unit circle."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    s = x[0] ** 2 + x[1] ** 2 - 1
    R = p[0] + p[1] * s - s ** 3
    rhs = ca.vertcat(x[0] * R - x[1], x[1] * R + x[0])
    return Model("cusp_of_cycles", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
                 [free("b1", 0.0, "", "test", ""), free("b2", 0.3, "", "test", "")])


def period_doubling():
    """The stable unit circle in (x, y) (theta' = 1) with a transverse plane w that
    turns by half a revolution per period (a Moebius band).  In the frame turning with
    theta / 2, w = a e + b e_perp with a' = mu a - a^3, b' = -b, e = (cos theta/2,
    sin theta/2); the field only involves e e^T, so it is single-valued.  The cycle
    w = 0 has the multipliers -exp(2 pi mu) and -exp(-2 pi): a period doubling at
    mu = 0; beyond it the doubled cycle w = sqrt(mu) e(theta) has period 4 pi and
    max w1 = sqrt(mu)."""
    z = ca.SX.sym("z", 4)
    p = ca.SX.sym("p", 1)
    X, Y, w = z[0], z[1], z[2:4]
    r2 = X * X + Y * Y
    r = ca.sqrt(r2)
    c, s = X / r, Y / r                                  # cos theta, sin theta
    P = ca.vertcat(ca.horzcat(1 + c, s), ca.horzcat(s, 1 - c)) / 2    # e e^T
    Q = ca.SX.eye(2) - P                                 # e_perp e_perp^T
    Jm = ca.vertcat(ca.horzcat(0, -1), ca.horzcat(1, 0)) / 2          # theta' / 2 turn
    a2 = ca.mtimes(w.T, ca.mtimes(P, w))                 # (e . w)^2
    wdot = ca.mtimes(p[0] * P - Q + Jm, w) - a2 * ca.mtimes(P, w)
    rhs = ca.vertcat(X * (1 - r2) - Y, Y * (1 - r2) + X, wdot)
    return Model("period_doubling", z, ca.SX.sym("u", 0), p, rhs, ("x", "y", "w1", "w2"),
                 (), [free("mu", -0.3, "", "test", "")])


def bogdanov_takens():
    """x' = y, y' = b1 + b2 x + x^2 - x y (the Bogdanov-Takens normal form): the
    equilibrium at x = 0 (b1 = 0) has trace 0 and determinant -b2, so the Hopf curve is
    b1 = 0, b2 < 0 with omega = sqrt(-b2), ending at the Bogdanov-Takens point
    b1 = b2 = 0 (omega = 0)."""
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 2)
    rhs = ca.vertcat(x[1], p[0] + p[1] * x[0] + x[0] ** 2 - x[0] * x[1])
    return Model("bogdanov_takens", x, ca.SX.sym("u", 0), p, rhs, ("x", "y"), (),
                 [free("b1", 0.0, "", "test", ""), free("b2", -0.5, "", "test", "")])


def zero_hopf():
    """u' = b1 + u^2 + v^2 + w^2, (v, w)' = (b2 + u) (v, w) + (-w, v) (a zero-Hopf normal
    form): the equilibria (u0, 0, 0) with u0^2 = -b1 have the eigenvalues 2 u0 and
    b2 + u0 +- i, so the Hopf curve is b1 = -b2^2 (u0 = -b2), with the zero-Hopf point at
    b1 = b2 = 0 where the real eigenvalue 2 u0 passes through 0."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    u, v, w = x[0], x[1], x[2]
    g = p[1] + u
    rhs = ca.vertcat(p[0] + u ** 2 + v ** 2 + w ** 2, g * v - w, g * w + v)
    return Model("zero_hopf", x, ca.SX.sym("u", 0), p, rhs, ("u", "v", "w"), (),
                 [free("b1", -0.04, "", "test", ""), free("b2", -0.2, "", "test", "")])
