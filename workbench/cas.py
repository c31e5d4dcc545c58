"""Small CasADi helpers shared by the numerical modules."""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp


class FastFunction:
    """Evaluate a ``casadi.Function`` into preallocated numpy buffers.

    ``casadi.Function.buffer`` avoids creating DM objects on every call (about 10x less
    overhead than ``f(*args)`` plus conversions for a 400-unknown collocation system).
    Dense outputs come back as flat arrays (column-major), sparse ones as their
    non-zeros; :meth:`csc` rebuilds a scipy matrix with the cached sparsity.
    """

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._buf, self._eval = fn.buffer()
        self._in = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._out = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))
        self._ccs = {}
        for i in range(fn.n_out()):
            s = fn.sparsity_out(i)
            colind, row = s.get_ccs()
            self._ccs[i] = (np.array(row), np.array(colind), (s.size1(), s.size2()))

    def __call__(self, *args) -> list[np.ndarray]:
        for dst, a in zip(self._in, args, strict=False):
            dst[:] = np.ravel(np.asarray(a, dtype=float), order="F")
        self._eval()
        return [o.copy() for o in self._out]

    def csc(self, i: int, data: np.ndarray) -> sp.csc_matrix:
        row, colind, shape = self._ccs[i]
        return sp.csc_matrix((data, row, colind), shape=shape)


def rk4_step(f: ca.Function, substeps: int = 1) -> ca.Function:
    """``step(x, u, p, h)``: ``substeps`` classical RK4 steps of x' = f(x, u, p) over h,
    with u and p held (the one integrator of the fixed-step simulations, the
    output-error fits and the OCP transcriptions)."""
    return _fixed_step(f, substeps, "rk4", lambda g, x, dt: rk4_stages(g, x, dt)[1])


def _fixed_step(f: ca.Function, substeps: int, name: str, advance) -> ca.Function:
    """``step(x, u, p, h)``: ``substeps`` steps ``advance(g, x, dt)`` of x' = g(x) =
    f(x, u, p) over h, with u and p held."""
    x, u, p = (ca.SX.sym(n, f.sparsity_in(i)) for i, n in enumerate("xup"))
    h = ca.SX.sym("h")
    xs, dt = x, h / substeps
    for _ in range(substeps):
        xs = advance(lambda z: f(z, u, p), xs, dt)
    return ca.Function(name, [x, u, p, h], [xs], ["x", "u", "p", "h"], ["xf"])


#: weights of the classical RK4 stages (times dt / 6): also the quadrature of a running
#: cost carried along, as the OCPs do
RK4_WEIGHTS = (1.0, 2.0, 2.0, 1.0)


def rk4_stages(f, x, dt):
    """One classical RK4 step of x' = f(x): the four stage points (x, x + dt/2 k1,
    x + dt/2 k2, x + dt k3) and the new state."""
    k1 = f(x)
    x2 = x + dt / 2 * k1
    k2 = f(x2)
    x3 = x + dt / 2 * k2
    k3 = f(x3)
    x4 = x + dt * k3
    k4 = f(x4)
    return (x, x2, x3, x4), x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk8_step(f: ca.Function, substeps: int = 1) -> ca.Function:
    """``step(x, u, p, h)`` like :func:`rk4_step` with the 12-stage, 8th-order
    Dormand-Prince formula (the propagating method of DOP853, Hairer, Norsett & Wanner,
    *Solving ODEs I*, Sect. II.10; scipy's tableau), used at a fixed step: no error
    estimate, so its accuracy is measured, not controlled."""
    from scipy.integrate._ivp import dop853_coefficients as D

    A, b = D.A[:12, :12], D.B

    def advance(g, xs, dt):
        K: list = []
        for i in range(12):
            K.append(g(xs + dt * sum(A[i, j] * K[j] for j in range(i) if A[i, j])) if i
                     else g(xs))
        return xs + dt * sum(b[i] * K[i] for i in range(12) if b[i])

    return _fixed_step(f, substeps, "rk8", advance)
