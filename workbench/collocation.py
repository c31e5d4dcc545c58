"""Periodic orbits by orthogonal collocation (Gauss-Legendre), Floquet multipliers, mesh
adaptation.  Works for any :class:`~workbench.models.base.Model`.

Discretisation (Ascher, Mattheij & Russell 1995, Sect. 5.6; Doedel's AUTO, Sect. 6)
------------------------------------------------------------------------------
Time is scaled, t = T tau with tau in [0, 1], on a mesh 0 = tau_0 < ... < tau_N = 1 with
h_i = tau_{i+1} - tau_i.  On interval i the orbit is the degree-d polynomial through the
interval start (s_0 = 0) and the d Gauss-Legendre points c_1..c_d in (0, 1)::

    x(tau_i + s h_i) = sum_{j=0..d} L_j(s) X_{i,j}

Unknowns w = (X_{0,0..d}, ..., X_{N-1,0..d}, T).  Equations::

    collocation   sum_j L_j'(c_k) X_{i,j} = h_i T f(X_{i,k}, p)        k = 1..d
    continuity    X_{(i+1) mod N, 0} = sum_j L_j(1) X_{i,j}            (periodicity at i = N-1)
    phase         sum_i h_i sum_k b_k <X_{i,k} - Xref_{i,k}, Fref_{i,k}> = 0

The phase condition is the integral condition of Doedel (AUTO) with respect to a reference
orbit (Xref, its derivative Fref).  The block structure of the Jacobian, for N = 3::

    [ C0  D0              |  t0 ]      C_i: d n x (d+1) n collocation blocks
    [ E0  -I              |     ]      E_i, -I: continuity (E_i = L(1) (x) I)
    [      C1  D1         |  t1 ]
    [      E1  -I         |     ]
    [ -I          C2 D2   |  t2 ]
    [           E2        |     ]
    [ phase row           |  0  ]

Newton solves it with exact CasADi Jacobians and condensed linear algebra: the interior
unknowns of each interval are eliminated (condensation of parameters) and the reduced
(N n + 2)-square system is solved by the compiled kernels of :mod:`workbench.condensed`
(numba), or by a sparse LU (SuperLU) of it where numba is missing.  Gauss collocation
is superconvergent at the mesh points, O(h^{2d}).

Floquet multipliers: eliminating the interior unknowns of each interval from the
linearised collocation equations gives the interval transition matrix
Phi_i = L_0(1) I - (L_{1..d}(1) (x) I) C_{i,c}^{-1} C_{i,0}; the monodromy matrix is
M = Phi_{N-1} ... Phi_0 (the collocation approximation of the variational equation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Mapping

import casadi as ca
import numpy as np

from .blas import single_threaded
from .cas import FastFunction
from .core import Options, Result, Status, bad
from .floquet import floquet, nontrivial, product  # noqa: F401 (re-exported)
from .models.base import Model
from .newton import BroydenSolve, ChordSolve, NewtonReport, OperatorSolve, newton

_condensed = None


def _kernels():
    """:mod:`workbench.condensed` (numba), imported on first use: a run without cycles
    never loads numba (about 1 s of start-up)."""
    global _condensed
    if _condensed is None:
        from . import condensed

        _condensed = condensed
    return _condensed


@lru_cache(maxsize=1)
def _compiled_available() -> bool:
    """Whether numba is installed (without importing it)."""
    import importlib.util

    return importlib.util.find_spec("numba") is not None


#: A linearisation at least this large (N n^2) uses the compiled kernels, a smaller one
#: the numpy/SuperLU algebra (equal to rounding).  Below 400 the numpy algebra costs
#: 0.5-0.7 ms more per linearisation, less over a small model's few hundred steps than
#: numba's first use (about 0.6-1 s of CPU: its import and its CPU target's set-up);
#: above 1000 it costs 2-15 times the kernels' (benchmarks/README.md).  The threshold
#: once had to be 0: near a fold of cycles the numpy algebra's rounding lost a branch
#: point of cycles (BPC) next to the fold (LPC) on a model with a state of order 10^3
#: (the location's corrector stalled at residual 1.04e-10 against tol = 1e-10, the
#: rounding level of that orbit's residual, and either algebra could lose it).  The
#: location now counts a corrector stalled within the residual's rounding level as
#: converged (continuation._corrector's ``floor``), and the point is found on both
#: algebras.  The choice depends on the
#: system alone, never on what the process computed before, so a run gives the same
#: digits alone or inside ``solve all``.
KERNEL_SIZE = 400.0


def _use_kernels(size: float) -> bool:
    """Whether a linearisation of ``size`` = N n^2 uses the compiled kernels: numba
    installed and the system at least :data:`KERNEL_SIZE`."""
    return _compiled_available() and size >= KERNEL_SIZE


# ----------------------------------------------------------------- Gauss-Legendre data
@lru_cache(maxsize=16)
def gauss_data(d: int) -> dict[str, Any]:
    """Collocation data for degree d: nodes s (0 and the Gauss points), derivative matrix
    D[k, j] = L_j'(c_k), end weights E[j] = L_j(1), quadrature weights b, and the d-th
    derivative weights Dd[j] = L_j^{(d)} (a constant)."""
    g, wq = np.polynomial.legendre.leggauss(d)
    c = (g + 1) / 2
    b = wq / 2
    s = np.concatenate([[0.0], c])
    polys = []
    for j in range(d + 1):
        others = np.delete(s, j)
        coef = np.poly(others) / np.prod(s[j] - others)
        polys.append(np.poly1d(coef))
    D = np.array([[polys[j].deriv()(ck) for j in range(d + 1)] for ck in c])
    E = np.array([polys[j](1.0) for j in range(d + 1)])
    Dd = np.array([polys[j].deriv(d)(0.0) for j in range(d + 1)])
    coef = np.array([p.coeffs if p.order == d else np.r_[np.zeros(d - p.order), p.coeffs]
                     for p in polys]).T               # vander(s, d+1) @ coef = [L_j(s)]
    return {"s": s, "c": c, "b": b, "D": D, "E": E, "Dd": Dd, "polys": polys, "coef": coef}


@lru_cache(maxsize=16)
def _bernstein(d: int) -> np.ndarray:
    """The (d+1)-square matrix from the values at the nodes (0 and the Gauss points) of a
    degree-d polynomial on [0, 1] to its Bernstein coefficients
    b_j = sum_{k <= j} C(j, k) / C(d, k) a_k (a_k the monomial coefficients)."""
    from math import comb

    mono = gauss_data(d)["coef"][::-1]             # ascending powers: a = mono @ values
    B = np.array([[comb(j, k) / comb(d, k) if k <= j else 0.0 for k in range(d + 1)]
                  for j in range(d + 1)])
    return B @ mono


# ------------------------------------------------------------------------- options
@dataclass(frozen=True)
class CollocationOptions(Options):
    """Collocation and Newton settings; the defaults are those of the API and of
    ``workbench continue`` alike.

    Attributes
    ----------
    ntst : int
        Number of mesh intervals (the first mesh of a branch). Default 40.
    degree : int
        Collocation degree d (Gauss-Legendre points per interval), 1..7. Default 4.
    tol : float
        Newton tolerance on the residual infinity norm. Default 1e-10.
    max_iter : int
        Newton iteration limit. Default 25.
    adapt : int
        Mesh adaptation passes after the first solve of :func:`solve_orbit`
        (equidistribution). Default 0.
    recheck : bool
        Re-integrate the orbit over one period with CVODES and report the closing error.
        Default True.
    recheck_tol : float
        Relative and absolute tolerance of that integration. Default 1e-12.
    adapt_every : int
        Cycle branches: equidistribute the collocation error over the mesh every this many
        steps (AUTO's IAD; 0: a fixed mesh). Default 5.
    ntst_max : int
        Cycle branches: where the error estimate still exceeds ``mesh_tol`` after
        equidistribution, the number of intervals grows by 3/2 up to this cap (never
        above it, never below ``ntst``: ``ntst_max <= ntst`` keeps the size). Default 1600
        (the upper cycles of AUTO's CSTR demo "ab" need 1200 near their fold; the
        mesh grows only where the error asks for it).
    mesh_tol : float
        Target of the mesh error estimate (:func:`mesh_error`: the estimated largest
        deviation of the collocation polynomial from the orbit, relative to each state's
        range along the orbit; the values at the mesh points, the period and the
        multipliers are accurate to O(h^(2d)), far better). Default 1e-5.
    accuracy_mesh_tol : float
        A branch row whose mesh error estimate exceeds this is not ``accurate``: its
        test functions are not compared (no special point is reported among such rows).
        Default 1e-3.
    trivial_tol : float
        A row is ``accurate`` only when its trivial multiplier is within this of 1
        (|mu_triv - 1|, the row's ``trivial_error``; where a second multiplier is near 1,
        at a fold or branch point of cycles, the mean of the pair, which a double
        eigenvalue keeps to first order while rounding splits it by sqrt(eps |M|)).  It
        measures the accuracy of the computed monodromy matrix where it matters, near
        the unit circle: the other
        multipliers are known to about the same absolute accuracy, so the sign of a test
        function of an accurate row is right unless its crossing multiplier lies within
        that distance of +-1 (located points are confirmed within 1e-3).  A check
        relative to |M| (the scale of M's rounding errors) was tried and rejected: where
        the orbit lingers near a saddle (canards, a homoclinic approach) |M| reaches 1e6
        while the trivial multiplier is lost altogether (|mu_triv - 1| ~ 1), and a
        relative check would call such a row accurate.  The orbit itself (period,
        states) stays accurate to ``mesh_error`` there; only its multipliers are not.
        Default 1e-4 (an absolute 1e-6, as before, fails on correct orbits a few
        periods from a homoclinic one, whose multipliers are still right to 1e-5).
    monodromy_max : float
        A row whose monodromy matrix has |M|_2 (>= max |mu|) beyond this is not
        ``accurate``: the multipliers have lost everything below |M| eps ~ 1e-8 to
        rounding.  A family that reaches it after its period has doubled ends as
        approaching a homoclinic orbit (:meth:`~workbench.continuation.CycleProblem.ended`).
        ``inf``: no bound (neither). Default 1e8.
    """

    ntst: int = 40
    degree: int = 4
    tol: float = 1e-10
    max_iter: int = 25
    adapt: int = 0
    recheck: bool = True
    recheck_tol: float = 1e-12
    adapt_every: int = 5
    ntst_max: int = 1600
    mesh_tol: float = 1e-5
    accuracy_mesh_tol: float = 1e-3
    trivial_tol: float = 1e-4
    monodromy_max: float = 1e8

    def validate(self) -> None:
        self.integer("ntst", 2, 100000)
        self.integer("degree", 1, 7)
        self.positive("tol", "recheck_tol", "mesh_tol", "accuracy_mesh_tol", "trivial_tol")
        if not (isinstance(self.monodromy_max, (int, float)) and self.monodromy_max > 0):
            raise bad("CollocationOptions.monodromy_max", self.monodromy_max,
                      "a positive number (inf: no bound)")
        self.integer("max_iter", 1)
        self.integer("adapt", 0, 20)
        self.integer("adapt_every", 0, 100000)
        self.integer("ntst_max", 2, 100000)


# ------------------------------------------------------------------ the discretisation
class Collocation:
    """The collocation system of one model for a given (ntst, degree), built once.

    The unknowns are z = (w, lambda) with lambda = p[k] for a chosen parameter index k.
    A *bordered* system adds one linear row a^T (z - zp) = 0: a = e_lambda pins the
    parameter (fixed-parameter solve), a = W t is the pseudo-arclength condition.

    Linear algebra: condensation of parameters (AUTO; Doedel, Keller & Kernevez 1991).
    The collocation equations of interval i are linear in the interior unknowns after
    Newton linearisation, C0_i dX_i0 + Cc_i dX_ic + g_i d(T, lambda) = r_i, so
    dX_ic = Cc_i^{-1} (r_i - C0_i dX_i0 - g_i dG) with batched dense solves; the
    continuity equations then give dX_{i+1,0} = Phi_i dX_i0 + Psi_i dG + rho_i, and with
    the phase and border rows a sparse (N n + 2)-square cyclic system remains.  Phi_i are
    the interval transition matrices, so the monodromy matrix M = Phi_{N-1} ... Phi_0 is a
    by-product.  Only a per-interval Jacobian is built symbolically (cheap), and every
    Newton iteration is a full Newton step.
    """

    def __init__(self, model: Model, ntst: int, degree: int, u: Any = None):
        self.model, self.N, self.d, self.n = model, ntst, degree, model.nx
        self.u = model.u_vector(u)
        self.gauss = gauss_data(degree)
        self.F = model.vector_field(self.u)
        self.nw = ntst * (degree + 1) * model.nx + 1
        self.np = model.p.numel()
        # the same map with p shared (not repeated), into preallocated buffers: the
        # residual alone, for chord steps
        self._uu = tuple(np.atleast_1d(self.u).tolist()) if self.u is not None else ()
        self._F_shared = _point_map(model, self._uu, None, ntst * degree)
        self.Ec = np.kron(self.gauss["E"][1:][None, :], np.eye(self.n))   # (n, dn)
        self._blocks: dict[int, FastFunction] = {}
        self._compiled: bool | None = None
        self._pc: tuple | None = None
        self._Dn: np.ndarray | None = None

    @property
    def compiled(self) -> bool:
        """Factorise with the compiled kernels of :mod:`workbench.condensed` (numba);
        False: the numpy/SuperLU implementation of the same algebra (equal to rounding).
        Unless set, the kernels are used for a large system (:data:`KERNEL_SIZE`,
        :func:`_use_kernels`)."""
        if self._compiled is not None:
            return self._compiled
        return _use_kernels(self.N * self.n * self.n)

    @compiled.setter
    def compiled(self, value: bool) -> None:
        self._compiled = bool(value)

    # -- per-interval blocks -------------------------------------------------------------
    def _point_jacobians(self, k: int) -> FastFunction:
        """Mapped over the N d collocation points: f, df/dx and df/dp[k] (expanded)."""
        if k not in self._blocks:
            self._blocks[k] = _point_map(self.model, self._uu, k, self.N * self.d)
        return self._blocks[k]

    def blocks(self, z: np.ndarray, pv: np.ndarray, h: np.ndarray, k: int):
        """(r (N, dn), J (N, dn, (d+1)n), JT (N, dn), Jl (N, dn)) at z = (w, lambda):
        the collocation residual r_i = D X_i - h_i T f(X_i,c) of each interval and its
        derivatives, J_i = D (x) I - h_i T blockdiag(f_x) over the interior nodes,
        JT = -h f, Jl = -h T f_lambda."""
        N, d, n = self.N, self.d, self.n
        X, T = self.split(z[:-1])
        p = np.array(pv, dtype=float)
        p[k] = z[-1]
        f, A, fl = self._point_jacobians(k)(X[:, 1:, :].reshape(-1, n).T, p)
        # mapped outputs are horizontally concatenated, column-major
        f, fl = f.reshape(N, d, n), fl.reshape(N, d, n)
        A = A.reshape(N, d, n, n).transpose(0, 1, 3, 2)          # A[i, j] = f_x at (i, j)
        r = self.gauss["D"] @ X - (h * T)[:, None, None] * f
        if self.compiled:
            J, JT, Jl = _kernels().interval_jacobians(np.ascontiguousarray(A), f, fl, h,
                                                     T, self.gauss["D"])
            return r.reshape(N, d * n), J, JT, Jl
        hT = (h * T)[:, None, None]
        if self._Dn is None:
            self._Dn = np.kron(self.gauss["D"], np.eye(n))      # D (x) I, constant
        J = np.empty((N, d * n, (d + 1) * n))
        J[:] = self._Dn
        J5 = J.reshape(N, d, n, d + 1, n)
        for j in range(d):
            J5[:, j, :, j + 1, :] -= hT * A[:, j]
        return (r.reshape(N, d * n), J, (-h[:, None, None] * f).reshape(N, d * n),
                (-hT * fl).reshape(N, d * n))

    # -- the bordered Newton system ------------------------------------------------------
    def linearise(self, z, pv, h, xref, fref, a, zp, k: int) -> "Linearisation":
        """Residual and condensed factorisation of the bordered system at z."""
        r, J, JT, Jl = self.blocks(z, pv, h, k)
        lin = Linearisation(self, J, JT, Jl, self._phase_weights(h, fref), a)
        lin.residual = self._assemble(r, z, h, xref, fref, a, zp)
        lin.at = z
        return lin

    def residual(self, z, pv, h, xref, fref, a, zp, k: int) -> np.ndarray:
        """Residual of the bordered system at z without the Jacobian (a chord step):
        the vector field at the N d collocation points in one mapped call."""
        N, d, n = self.N, self.d, self.n
        X, T = self.split(z[:-1])
        p = np.array(pv, dtype=float)
        p[k] = z[-1]
        f = self._F_shared(X[:, 1:, :].reshape(-1, n).T, p)[0].reshape(N, d, n)
        r = self.gauss["D"] @ X - (h * T)[:, None, None] * f       # (N, d, n)
        return self._assemble(r.reshape(N, d * n), z, h, xref, fref, a, zp)

    def rounding_floor(self, z, pv, h, xref, fref, a, zp, k: int) -> float:
        """The residual's rounding level at z: eps times, per row, the sum of the
        magnitudes of its terms, which is (to first order) how far the row moves when
        the unknowns are rounded to the nearest floats (collocation |D| |X| + |h T f|,
        continuity |X_{i+1,0}| + |E| |X_i|, phase sum |pc| (|X| + |xref|), border
        |a| (|z| + |zp|)); the largest row's.

        No iteration can bring the residual's infinity norm reliably below it: where it
        reaches a corrector's tolerance (a state of size 1e4 in a phase row summing N d n
        terms of size |dx/dtau|), whether that tolerance is met is a matter of
        rounding."""
        N, d, n = self.N, self.d, self.n
        X, T = self.split(z[:-1])
        p = np.array(pv, dtype=float)
        p[k] = z[-1]
        f = self._F_shared(X[:, 1:, :].reshape(-1, n).T, p)[0].reshape(N, d, n)
        aX = np.abs(X)
        coll = (np.abs(self.gauss["D"]) @ aX) + np.abs((h * T)[:, None, None] * f)
        cont = np.roll(aX[:, 0, :], -1, axis=0) + np.abs(self.gauss["E"]) @ aX
        pc = np.abs(self._phase_weights(h, fref))
        phase = np.vdot(pc, aX[:, 1:, :].reshape(N, d * n) + np.abs(xref).reshape(N, d * n))
        border = float(np.abs(a) @ (np.abs(z) + np.abs(zp)))
        return float(np.finfo(float).eps * max(coll.max(), cont.max(), phase, border))

    def _phase_weights(self, h, fref):
        """d phase / d X_c per interval, (N, d n): h_i b_k Fref_{i,k} (kept for the last
        (h, fref) pair: a branch reuses one reference for all its Newton steps)."""
        cached = self._pc
        if cached is not None and cached[0] is h and cached[1] is fref:
            return cached[2]
        N, d, n = self.N, self.d, self.n
        pc = (h[:, None, None] * self.gauss["b"][None, :, None]
              * fref.reshape(N, d, n)).reshape(N, d * n)
        self._pc = (h, fref, pc)
        return pc

    def _assemble(self, r, z, h, xref, fref, a, zp) -> np.ndarray:
        """Collocation (given), continuity, phase and border residuals, flat."""
        N, d, n = self.N, self.d, self.n
        X, _ = self.split(z[:-1])
        out = np.empty(N * (d + 1) * n + 2)
        m = N * d * n
        out[:m] = r.reshape(-1)
        cont = out[m:m + N * n].reshape(N, n)
        np.subtract(X[1:, 0, :], self.gauss["E"] @ X[:-1], out=cont[:-1])
        np.subtract(X[0, 0, :], self.gauss["E"] @ X[-1], out=cont[-1])
        out[-2] = np.vdot(self._phase_weights(h, fref), X[:, 1:, :] - xref.reshape(N, d, n))
        out[-1] = a @ (z - zp)
        return out

    # -- helpers -----------------------------------------------------------------------
    def split(self, w: np.ndarray) -> tuple[np.ndarray, float]:
        """Nodes as an array (N, d+1, n) and the period."""
        N, d, n = self.N, self.d, self.n
        return w[:self.nw - 1].reshape(N, d + 1, n), float(w[self.nw - 1])

    def reference(self, w: np.ndarray, p: np.ndarray, h: np.ndarray):
        """(xref, fref) at the collocation points: the orbit and dx/dtau there, flat."""
        X, T = self.split(w)
        Xc = X[:, 1:, :]                                       # N, d, n
        f = self._F_shared(Xc.reshape(-1, self.n).T, p)[0]     # column-major (n, N d)
        return Xc.reshape(-1), T * f                           # dx/dtau = T f

    def pack(self, X: np.ndarray, T: float) -> np.ndarray:
        """Inverse of :meth:`split` (X of shape (N, d+1, n))."""
        return np.concatenate([X.reshape(-1), [T]])

    def monodromy(self, w: np.ndarray, p: np.ndarray, h: np.ndarray, k: int = 0
                  ) -> np.ndarray:
        """Monodromy matrix M = Phi_{N-1} ... Phi_0 (class notes)."""
        z = np.concatenate([w, [p[k]]])
        _, J, _, _ = self.blocks(z, p, h, k)
        return product(self._transitions(J))

    @lru_cache(maxsize=1)  # noqa: B019 (systems live in the module cache anyway)
    def reduced_pattern(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """CSC structure of the reduced system (constant): (order, indices, indptr), where
        ``order`` sorts the values listed as identity blocks, -Phi_i blocks, -Psi_i
        columns, phase row, border row into CSC order.  Block row i (the continuity
        equation of interval i) is stored at position (i + 1) mod N, which puts its
        identity block on the diagonal."""
        N, n = self.N, self.n
        i_, r_, c_ = np.meshgrid(np.arange(N), np.arange(n), np.arange(n), indexing="ij")
        ig, rg, cg = np.meshgrid(np.arange(N), np.arange(n), np.arange(2), indexing="ij")
        at = (np.arange(N) + 1) % N                               # stored row block of i
        ii = at[:, None] * n + np.arange(n)[None, :]
        full = np.arange(N * n + 2)
        rows = np.concatenate([ii.ravel(), (at[i_] * n + r_).ravel(), (at[ig] * n + rg).ravel(),
                               np.full(full.size, N * n), np.full(full.size, N * n + 1)])
        cols = np.concatenate([(at[:, None] * n + np.arange(n)[None, :]).ravel(),
                               (i_ * n + c_).ravel(), (N * n + cg).ravel(), full, full])
        m = N * n + 2
        order = np.lexsort((rows, cols))
        indptr = np.searchsorted(cols[order], np.arange(m + 1))
        return order, rows[order].astype(np.int32), indptr.astype(np.int32)

    @lru_cache(maxsize=1)  # noqa: B019 (systems live in the module cache anyway)
    def reduced_matrix(self):
        """(A, lock): a CSC matrix of the reduced system's pattern (:meth:`reduced_pattern`),
        whose values a :class:`Linearisation` sets under the lock before it factorises."""
        import threading

        import scipy.sparse as sp  # the fallback only: an equilibrium run never loads it

        order, indices, indptr = self.reduced_pattern()
        m = self.N * self.n + 2
        A = sp.csc_matrix((np.zeros(order.size), indices, indptr), shape=(m, m))
        if not A.has_canonical_format:      # duplicates (one interval): not shared
            raise ValueError("the reduced pattern of one interval has duplicates")
        return A, threading.Lock()

    def _transitions(self, J: np.ndarray) -> np.ndarray:
        n, d = self.n, self.d
        B = -np.linalg.solve(J[:, :, n:], J[:, :, :n])          # dXc/dX0: (N, dn, n)
        E = self.gauss["E"]
        return E[0] * np.eye(n) + np.einsum("j,ijab->iab", E[1:],
                                            B.reshape(self.N, d, n, n))

    def evaluate(self, w: np.ndarray, mesh: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """The collocation polynomial at normalised times tau in [0, 1] -> (len(tau), n)."""
        X, _ = self.split(w)
        tau = np.mod(np.asarray(tau, dtype=float), 1.0)
        i = np.clip(np.searchsorted(mesh, tau, side="right") - 1, 0, self.N - 1)
        s = (tau - mesh[i]) / (mesh[i + 1] - mesh[i])
        L = np.vander(s, self.d + 1) @ self.gauss["coef"]                # len, d+1
        return np.einsum("kj,kjn->kn", L, X[i])

    def extrema(self, w: np.ndarray, mesh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) of every state of the collocation polynomial itself, exactly.

        On each interval the state is a polynomial of degree d in s in [0, 1] (the
        Lagrange basis through the interval start and the Gauss points, in monomial form
        ``coef``); its extrema lie at the interval ends or at the real roots in (0, 1) of
        its derivative, found as the eigenvalues of the derivative's companion matrices.
        No sampling grid.  Only the intervals that can hold a state's extremum are
        searched: a polynomial on [0, 1] lies between the least and the largest of its
        Bernstein coefficients (the convex hull property), so an interval whose
        coefficients stay inside the range of the interval ends (by a margin far above
        rounding) cannot raise it, and skipping it changes no digit."""
        X, _ = self.split(w)
        d, N, n = self.d, self.N, self.n
        # the nodes of every (interval, state) pair as columns: one product per basis
        Xt = X.transpose(1, 0, 2).reshape(d + 1, N * n)
        ends = np.concatenate([Xt[0], self.gauss["E"] @ Xt]).reshape(2 * N, n)   # s = 0, 1
        lo, hi = ends.min(axis=0), ends.max(axis=0)
        if d < 2:
            return lo, hi
        bern = _bernstein(d) @ Xt                                 # (d+1, N n)
        margin = 1e-9 * np.maximum(np.maximum(np.abs(lo), np.abs(hi)), 1e-300)
        ii, kk = np.nonzero((bern.max(axis=0).reshape(N, n) > hi - margin)
                            | (bern.min(axis=0).reshape(N, n) < lo + margin))   # pairs
        if not ii.size:
            return lo, hi
        P = (self.gauss["coef"] @ Xt[:, ii * n + kk]).T          # (K, d+1), highest first
        dP = P[:, :-1] * np.arange(d, 0, -1)                     # derivative, degree d-1
        lead = dP[:, 0]
        big = np.abs(dP).max(axis=1)
        ok = np.abs(lead) > 1e-13 * np.maximum(big, 1e-300)
        m = d - 1
        with np.errstate(divide="ignore", invalid="ignore"):
            monic = dP[:, 1:] / np.where(ok, lead, 1.0)[:, None]     # (K, m)
        if m == 1:
            roots = -monic                                       # (K, 1)
        else:
            C = np.zeros((ii.size, m, m))
            C[:, 0, :] = -monic
            C[:, np.arange(1, m), np.arange(m - 1)] = 1.0
            roots = np.linalg.eigvals(C)
        real = ok[:, None] & (np.abs(np.imag(roots)) <= 1e-9) & \
            (np.real(roots) > 0) & (np.real(roots) < 1)
        r = np.clip(np.real(roots), 0.0, 1.0)
        vals = np.zeros(r.shape)                                 # Horner at the roots
        for j in range(d + 1):
            vals = vals * r + P[:, j][:, None]
        np.minimum.at(lo, kk, np.where(real, vals, np.inf).min(axis=1))
        np.maximum.at(hi, kk, np.where(real, vals, -np.inf).max(axis=1))
        # a near-degenerate interval (derivative of lower degree): its own roots
        for q in np.nonzero(~ok & (big > 0))[0]:
            k = kk[q]
            rr = np.roots(dP[q])
            rr = np.real(rr[(np.abs(np.imag(rr)) <= 1e-9) & (np.real(rr) > 0)
                            & (np.real(rr) < 1)])
            if rr.size:
                v = np.polyval(P[q], rr)
                lo[k], hi[k] = min(lo[k], v.min()), max(hi[k], v.max())
        return lo, hi

    @single_threaded    # one BLAS thread: long vectors, small blocks (workbench.blas)
    def newton(self, z0, pv, h, xref, fref, a, zp, k: int, tol: float, max_iter: int,
               lin: "Linearisation | None" = None, quasi: bool = False,
               refactor: float = 0.9) -> NewtonReport:
        """Newton on the bordered system (condensed linear algebra: the linearisation
        solves itself, :class:`workbench.newton.OperatorSolve`).

        With ``quasi``, the iteration is good Broyden
        (:class:`workbench.newton.BroydenSolve`: residuals only, :meth:`residual`) on
        ``lin``, a linearisation at a nearby point (the previous point of a branch; its
        phase and border rows replaced by this system's, :class:`RowUpdate`), or on the
        linearisation at z0; it re-linearises when the residual falls by less than
        ``refactor`` per step and falls back to full Newton if it fails.  The report's
        ``lu`` is then a linearisation at the solution (its monodromy matrix gives the
        multipliers, its last column the tangent)."""
        def fun(z, jac=True):
            if not jac:
                return self.residual(z, pv, h, xref, fref, a, zp, k), None
            ln = self.linearise(z, pv, h, xref, fref, a, zp, k)
            return ln.residual, ln

        if not quasi:
            return newton(fun, z0, OperatorSolve(), tol=tol, max_iter=max_iter)
        chord = (lin.updated(self._phase_weights(h, fref), a)
                 if isinstance(lin, Linearisation) and lin.sys is self else None)
        rep = newton(fun, z0, BroydenSolve(chord, refactor, factor=lambda J: J), tol=tol,
                     max_iter=max_iter)
        if not rep.converged:
            return newton(fun, z0, OperatorSolve(), tol=tol, max_iter=max_iter)
        # one Newton step from the converged iterate, as full Newton would end: near a
        # branch point the system is ill-conditioned and a residual just below tol
        # leaves the parameter inaccurate; the step's linearisation (within tol of the
        # solution) is the one reported
        ln = self.linearise(rep.w, pv, h, xref, fref, a, zp, k)
        assert ln.residual is not None     # set by linearise
        w = rep.w + ln.solve(-ln.residual)
        r = float(np.max(np.abs(self.residual(w, pv, h, xref, fref, a, zp, k))))
        if r <= rep.residual:
            rep.w, rep.residual, ln.at = w, r, w
        rep.lu = ln
        return rep

    def solve_fixed(self, w0: np.ndarray, pv: np.ndarray, mesh: np.ndarray, tol: float,
                    max_iter: int, ref: tuple | None = None, k: int = 0) -> "NewtonReport":
        """Newton at fixed parameters (lambda = p[k] pinned by the border row)."""
        h = np.diff(mesh)
        xref, fref = ref if ref is not None else self.reference(w0, pv, h)
        a = np.zeros(self.nw + 1)
        a[-1] = 1.0
        z0 = np.concatenate([w0, [pv[k]]])
        rep = self.newton(z0, pv, h, xref, fref, a, z0, k, tol, max_iter)
        rep.w = rep.w[:-1]
        return rep


class Linearisation:
    """The Jacobian of the bordered collocation system at one point, condensed.

    ``solve(b)`` solves J dz = b for a right-hand side ordered like ``residual``:
    collocation (N d n), continuity (N n), phase (1), border (1).  ``at`` is the point.
    """

    def __init__(self, sysm: Collocation, J, JT, Jl, pc, a):
        N, d, n = sysm.N, sysm.d, sysm.n
        self.sys = sysm
        nX = N * (d + 1) * n
        aX = a[:nX].reshape(N, d + 1, n)
        self.a0 = np.ascontiguousarray(aX[:, 0, :])                     # (N, n)
        self.ac = np.ascontiguousarray(aX[:, 1:, :].reshape(N, d * n))  # (N, dn)
        self.aG = a[nX:]                                        # (T, lambda)
        self.pc, self.a = pc, a
        self._kernel = self._M = None
        self._lu: Any = None
        self._sign: float | None = None
        self._last: np.ndarray | None = None
        self.residual: np.ndarray | None = None
        self.at: np.ndarray | None = None
        if sysm.compiled:
            f = _kernels().factor(J, JT, Jl, pc, self.a0, self.ac, self.aG, sysm.gauss["E"])
            LUc, pivc, BG, self.Phi, self.Psi, S, pivs, Wb, F, pivf, self._M = f
            self._kernel = (LUc, pivc, BG, S, pivs, Wb, F, pivf, pc, self.ac,
                            sysm.gauss["E"])
            return
        self.Cc_inv = np.linalg.inv(J[:, :, n:])                # (N, dn, dn)
        # B = -Cc^-1 C0 (N, dn, n) and Gam = -Cc^-1 [g_T g_lambda] (N, dn, 2) in one product
        BG = -(self.Cc_inv @ np.concatenate([J[:, :, :n], JT[:, :, None], Jl[:, :, None]],
                                            axis=2))
        self.BG = BG
        # the products of :meth:`_solve_many` with the interior right-hand side at once
        self._R = np.concatenate([self.Cc_inv, sysm.Ec @ self.Cc_inv,
                                  np.stack([pc, self.ac], axis=1) @ self.Cc_inv], axis=1)
        # (N, n, n+2): Ec @ BG
        PP = np.tensordot(BG.reshape(N, d, n, n + 2), sysm.gauss["E"][1:], axes=([1], [0]))
        self.Phi = sysm.gauss["E"][0] * np.eye(n) + PP[:, :, :n]
        self.Psi = PP[:, :, n:]
        # phase and border rows: sum_i w_i (B_i dX_i0 + Gam_i dG) (+ a0_i dX_i0 + aG dG)
        rows = np.einsum("iwk,ikm->iwm", np.stack([pc, self.ac], axis=1), BG)   # (N, 2, n+2)
        rows[:, 1, :n] += self.a0
        gG = rows[:, :, n:].sum(axis=0)
        gG[1] += self.aG
        vals = np.concatenate([np.ones(N * n), -self.Phi.ravel(), -self.Psi.ravel(),
                               rows[:, 0, :n].ravel(), gG[0], rows[:, 1, :n].ravel(), gG[1]])
        # the values in CSC order, factorised on first use (:attr:`lu`)
        self._vals = vals[sysm.reduced_pattern()[0]]

    @property
    def lu(self):
        """Sparse LU of the reduced (N n + 2)-square system, computed on first use
        (natural column order and partial pivoting: the stored order puts the identity
        blocks on the diagonal, and the phase and border rows and (T, lambda) columns
        last).  The matrix is the system's one CSC matrix of the constant pattern
        (:meth:`Collocation.reduced_matrix`) with this linearisation's values: SuperLU
        keeps its own factors, so one matrix serves every linearisation, and building a
        CSC matrix (scipy's checks) cost a fifth of the factorisation."""
        if self._lu is None:
            import scipy.sparse.linalg as spla

            if self.sys.N > 1:
                A, lock = self.sys.reduced_matrix()
                with lock:
                    A.data[:] = self._vals
                    self._lu = spla.splu(A, permc_spec="NATURAL")
            else:
                import scipy.sparse as sp

                _o, indices, indptr = self.sys.reduced_pattern()
                m = self.sys.n + 2
                self._lu = spla.splu(sp.csc_matrix((self._vals, indices, indptr),
                                                   shape=(m, m)), permc_spec="NATURAL")
        return self._lu

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self._kernel is not None:
            return _kernels().solve(*self._kernel, np.ascontiguousarray(b, dtype=float))
        return self._solve_many(np.asarray(b, dtype=float)[:, None])[:, 0]

    def _solve_many(self, b: np.ndarray, interior: bool = True) -> np.ndarray:
        """The numpy algebra's solve for the k columns of b (M, k) (``interior`` False:
        b is zero in the collocation and continuity rows)."""
        sysm = self.sys
        N, d, n = sysm.N, sysm.d, sysm.n
        m1, m2, k = N * d * n, N * (d + 1) * n, b.shape[1]
        rhs = np.empty((N * n + 2, k))
        if interior:
            # R = [Cc^-1; Ec Cc^-1; pc^T Cc^-1; ac^T Cc^-1] per interval, one product
            u = self._R @ b[:m1].reshape(N, d * n, k)          # (N, dn + n + 2, k)
            aa = u[:, :d * n]                                   # Cc^-1 bR
            top = b[m1:m2].reshape(N, n, k) + u[:, d * n:d * n + n]
            rhs[:n] = top[-1]                                   # stored order: rolled
            rhs[n:N * n] = top[:-1].reshape((N - 1) * n, k)
            rhs[-2:] = b[-2:] - u[:, d * n + n:].sum(axis=0)
        else:
            rhs[:N * n] = 0.0
            rhs[-2:] = b[-2:]
        y = self.lu.solve(rhs)
        v = np.empty((N, n + 2, k))                             # (dX0_i, dG) per interval
        v[:, :n] = y[:N * n].reshape(N, n, k)
        v[:, n:] = y[N * n:]
        dXc = self.BG @ v                                       # B dX0 + Gam dG
        if interior:
            dXc += aa
        out = np.empty((b.shape[0], k))
        X = out[:m2].reshape(N, d + 1, n, k)
        X[:, 0] = v[:, :n]
        X[:, 1:] = dXc.reshape(N, d, n, k)
        out[m2:] = y[N * n:]
        return out

    def monodromy(self) -> np.ndarray:
        """Monodromy matrix at this linearisation point (fixed T and lambda)."""
        if self._M is None:
            self._M = product(self.Phi)
        return self._M

    def det_sign(self) -> float:
        """Sign of the determinant of this (bordered) Jacobian, up to a constant sign of
        the ordering that depends only on (ntst, degree, n): the product of the signs of
        the factors' pivots and of their row interchanges (the interval blocks Cc_i, the
        cyclic elimination's pivot rows, the last (n + 2)-square system).  It changes
        where the matrix passes through a singular one, as det [G_z; t^T] does at a
        branch point but not at a fold (Kuznetsov 2004, Sect. 10.2.2).  Computed once."""
        if self._sign is None:
            self._sign = self._det_sign()
        return self._sign

    def _det_sign(self) -> float:
        n = self.sys.n

        def parity(piv):
            piv = np.asarray(piv)
            return np.sum(piv != np.arange(piv.shape[-1]), axis=-1)

        if self._kernel is not None:
            LUc, pivc, _BG, S, pivs, _Wb, F, pivf = self._kernel[:8]
            dc = np.diagonal(LUc, axis1=1, axis2=2)
            ds = np.diagonal(S[1:, :n, :n], axis1=1, axis2=2)
            neg = (np.sum(dc < 0) + np.sum(parity(pivc)) + np.sum(ds < 0)
                   + np.sum(parity(pivs[1:])) + np.sum(np.diag(F) < 0) + parity(pivf))
            zero = (np.any(dc == 0) or np.any(ds == 0) or np.any(np.diag(F) == 0))
            return 0.0 if zero else float((-1) ** int(neg))
        sc, _ = np.linalg.slogdet(self.Cc_inv)          # sign det Cc = sign det Cc^-1
        lu = self.lu
        du = lu.U.diagonal()
        neg = (np.sum(sc < 0) + np.sum(du < 0) + _perm_parity(lu.perm_r)
               + _perm_parity(lu.perm_c))
        return 0.0 if np.any(du == 0) or np.any(sc == 0) else float((-1) ** int(neg))

    def last_column(self) -> np.ndarray:
        """J^-1 e_last (the tangent when the border row is (W t_old)^T), computed once."""
        return self._row_columns()[:, 1]

    def _row_columns(self) -> np.ndarray:
        """J^-1 [e_phase, e_border], computed once (columns of the row updates)."""
        if self._last is None:
            E = np.zeros((self.a.size, 2))
            E[-2, 0] = E[-1, 1] = 1.0
            if self._kernel is not None:
                self._last = np.stack([self.solve(E[:, 0]), self.solve(E[:, 1])], axis=1)
            else:
                self._last = self._solve_many(E, interior=False)
        return self._last

    def updated(self, pc: np.ndarray, a: np.ndarray) -> "Linearisation | RowUpdate":
        """This linearisation with the phase row of weights ``pc`` (a new reference
        orbit) and the border row a^T instead of its own (:class:`RowUpdate`)."""
        if np.array_equal(pc, self.pc) and np.array_equal(a, self.a):
            return self
        return RowUpdate(self, pc, a)


class RowUpdate:
    """A :class:`Linearisation` whose phase and border rows are replaced: a rank-two
    change of the last two rows, J' = J + E D^T with E = [e_phase, e_border], solved
    exactly by the Woodbury formula

        J'^-1 b = x - U (I + D^T U)^-1 D^T x,   x = J^-1 b,  U = J^-1 E.

    A chord iteration on the previous point's linearisation then sees the new phase
    condition and arclength condition: the reference orbit and the weights change at
    every point of a branch, and the phase row, which alone fixes the time shift (the
    direction of the trivial multiplier), would otherwise slow the chord iteration to a
    rate of order one."""

    def __init__(self, lin: Linearisation, pc: np.ndarray, a: np.ndarray):
        sysm = lin.sys
        N, d, n = sysm.N, sysm.d, sysm.n
        self.lin, self.sys, self.at = lin, sysm, None
        D = np.zeros((a.size, 2))
        Xc = D[:N * (d + 1) * n, 0].reshape(N, d + 1, n)
        Xc[:, 1:, :] = (pc - lin.pc).reshape(N, d, n)
        D[:, 1] = a - lin.a
        self.U, self.D = lin._row_columns(), D
        self.S = S = np.eye(2) + D.T @ self.U
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        if det == 0 or not np.isfinite(det):    # as numpy's inverse (NaN too) would
            raise np.linalg.LinAlgError("Singular matrix")
        self.K = np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]]) / det   # S^-1

    def solve(self, b: np.ndarray) -> np.ndarray:
        x = self.lin.solve(b)
        return x - self.U @ (self.K @ (self.D.T @ x))

    def det_sign(self) -> float:
        """Sign of the determinant, as :meth:`Linearisation.det_sign` (the same ordering
        constant): det J' = det J det(I + D^T U) (the matrix determinant lemma), so the
        sign is the linearisation's times that of the 2 x 2 determinant; 0 where either
        vanishes."""
        S = self.S
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        return float(self.lin.det_sign() * np.sign(det)) if np.isfinite(det) else 0.0


def _perm_parity(perm: np.ndarray) -> int:
    """Number of transpositions (mod 2) of a permutation."""
    perm = np.asarray(perm)
    seen = np.zeros(perm.size, dtype=bool)
    odd = 0
    for i in np.flatnonzero(perm != np.arange(perm.size)).tolist():   # fixed points: even
        if not seen[i]:
            j, length = i, 0
            while not seen[j]:
                seen[j] = True
                j = perm[j]
                length += 1
            odd += length - 1
    return odd % 2


#: Collocation points per expanded block of the mapped point functions
CHUNK = 64


@lru_cache(maxsize=64)
def _point_function(model: Model, uu: tuple, k: int | None, size: int) -> ca.Function:
    """The vector field at ``size`` points (p shared), expanded: k None, f alone; else
    f, df/dx and df/dp[k].  Built once per model, input and block size (module cache)."""
    F = model.vector_field(model.u_vector(np.array(uu) if uu else None))
    if k is None:
        return _expanded(F.map(size, [False, True], [False]))
    x, p = ca.SX.sym("x", model.nx), ca.SX.sym("p", model.p.numel())
    f = F(x, p)
    fn = ca.Function("point", [x, p], [f, ca.densify(ca.jacobian(f, x)),
                                       ca.densify(ca.jacobian(f, p)[:, k])])
    return _expanded(fn.map(size, [False, True], [False, False, False]))


class _PointMap:
    """A point function over M points, as a map of an expanded block of :data:`CHUNK`
    points (the last block padded with copies of the last point, whose values are
    dropped).

    Expanding a map of the whole mesh (N d points) costs about 0.1 s per mesh size,
    every time a branch's mesh grows; the block is expanded once per model, and its map
    over the blocks evaluates as fast (the same scalar operations per point, so the
    same values).  Called like :class:`~workbench.cas.FastFunction` with (X (n, M), p);
    returns the outputs flat, column-major, for the M points."""

    def __init__(self, block: ca.Function, size: int, M: int):
        K = -(-M // size)
        self.M, self.width = M, K * size
        self.fast = FastFunction(block if K == 1 else
                                 block.map(K, [False, True], [False] * block.n_out()))
        self.per_point = [block.nnz_out(i) // size for i in range(block.n_out())]

    def __call__(self, X, p) -> list[np.ndarray]:
        # straight into the function's input buffers (column-major (n, width): the
        # points' states one after the other), the padding included: the same values
        # as padding a copy first, without the copies
        fast, M = self.fast, self.M
        pts = fast._in[0].reshape(self.width, -1)
        pts[:M] = np.asarray(X, dtype=float).T
        pts[M:] = pts[M - 1]
        fast._in[1][:] = np.ravel(np.asarray(p, dtype=float), order="F")
        fast._eval()
        return [o[:M * m].copy() for o, m in zip(fast._out, self.per_point, strict=True)]


def _point_map(model: Model, uu: tuple, k: int | None, M: int):
    """f (k None) or (f, f_x, f_p[k]) at M points: one expanded map for a small M, else
    a map of the cached :data:`CHUNK`-point block (:class:`_PointMap`)."""
    if M <= CHUNK:
        return FastFunction(_point_function(model, uu, k, M))
    return _PointMap(_point_function(model, uu, k, CHUNK), CHUNK, M)


def _expanded(fn: ca.Function) -> ca.Function:
    """``fn`` expanded to scalar operations (a map of an SX function evaluates 2-3 times
    faster so); as it is when it holds operations that only MX has."""
    try:
        return fn.expand()
    except RuntimeError:
        return fn


@lru_cache(maxsize=32)
def _system(model: Model, ntst: int, degree: int, u: tuple) -> Collocation:
    return Collocation(model, ntst, degree, np.array(u) if u else None)


def system(model: Model, ntst: int, degree: int, u: Any = None) -> Collocation:
    """Cached :class:`Collocation` for (model, ntst, degree, u)."""
    uu = tuple(np.atleast_1d(model.u_vector(u)).tolist())
    return _system(model, int(ntst), int(degree), uu)


# ---------------------------------------------------------------------- sparse Newton
def sparse_newton(fun_jac, w0: np.ndarray, tol: float, max_iter: int,
                  lu: Any = None, refactor: float = 0.95) -> NewtonReport:
    """Newton (chord when ``lu`` is given) with a sparse LU; best iterate on failure.

    ``fun_jac(w, jac)`` returns (residual, CSC Jacobian or None when ``jac`` is False).
    With a factorisation ``lu`` of a nearby Jacobian the iteration starts as a chord method
    and refactorises only when the residual falls by less than ``refactor`` per step
    (:class:`workbench.newton.ChordSolve`).
    """
    return newton(fun_jac, w0, ChordSolve(lu, refactor), tol=tol, max_iter=max_iter)


# ------------------------------------------------------------------------- the result
@dataclass(frozen=True, eq=False, kw_only=True)
class OrbitResult(Result):
    """A periodic orbit.

    Attributes
    ----------
    period : float
    parameters : ndarray
        Full parameter vector of the model.
    w : ndarray
        Collocation unknowns (use :meth:`states`).
    mesh : ndarray, shape (ntst + 1,)
    multipliers : ndarray (complex)
        Floquet multipliers, sorted by modulus (descending).
    trivial_error : float
        Distance of the multiplier closest to 1 from 1 (an accuracy check).
    stable : bool
        All non-trivial multipliers inside the unit circle.
    closing_error : float
        |x(T) - x(0)| of an independent CVODES integration from x(0) (nan if skipped).
    residual : float
    iterations : int
    error_estimate : float
        max_i h_i^(d+1) |x^(d+1)| (scaled), the quantity mesh adaptation equidistributes.
    """

    period: float = np.nan
    parameters: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    w: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    mesh: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    trivial_error: float = np.nan
    stable: bool = False
    closing_error: float = np.nan
    residual: float = np.inf
    iterations: int = 0
    error_estimate: float = np.nan
    model: Model | None = field(default=None, repr=False)
    #: The inputs the orbit was computed at (held constant along it).
    u: np.ndarray | None = field(default=None, repr=False)

    @property
    def system(self) -> Collocation:
        """The collocation system of this orbit (its model, mesh size, degree and u)."""
        model, opts = self.parts()
        return system(model, len(self.mesh) - 1, opts.degree, self.u)

    def parts(self) -> tuple[Model, CollocationOptions]:
        """The orbit's model and collocation options (every solved orbit has both)."""
        if self.model is None or not isinstance(self.options, CollocationOptions):
            raise ValueError("this OrbitResult carries no model or collocation options")
        return self.model, self.options

    def states(self, n_per_interval: int = 8) -> tuple[np.ndarray, np.ndarray]:
        """(t, x) sampled along one period, t in [0, T], x of shape (len(t), n)."""
        return self.sample(np.linspace(0, 1, (len(self.mesh) - 1) * n_per_interval + 1))

    def sample(self, tau: Any) -> tuple[np.ndarray, np.ndarray]:
        """(t, x) at the phases ``tau`` in [0, 1] (t = tau T) of the collocation
        polynomial: the guess for another solver (shooting, a finer mesh)."""
        tau = np.asarray(tau, dtype=float)
        return tau * self.period, self.system.evaluate(self.w, self.mesh, tau)

    def plot(self, x: str | int = 0, y: str | int | None = None, ax=None, **kwargs):
        """Phase portrait (x vs y) or, with ``y=None``, x against time over one period
        (see :func:`workbench.plotting.plot_orbit`)."""
        from .plotting import plot_orbit

        return plot_orbit(self, x=x, y=y, ax=ax, **kwargs)

    def x0(self) -> np.ndarray:
        return self.system.split(self.w)[0][0, 0]

    def extreme(self, index: int, n_per_interval: int = 16) -> tuple[float, float]:
        """(min, max) of state ``index`` along the orbit: sampled, then refined on the
        collocation polynomial by a bounded scalar search around each sampled extreme."""
        from scipy.optimize import minimize_scalar

        tau = np.linspace(0, 1, (len(self.mesh) - 1) * n_per_interval + 1)
        x = self.system.evaluate(self.w, self.mesh, tau)[:, index]
        dt = tau[1] - tau[0]
        out = []
        for sign, i in ((1.0, int(np.argmin(x))), (-1.0, int(np.argmax(x)))):
            def f(s, sg=sign):
                return (sg * self.system.evaluate(self.w, self.mesh, np.array([s]))[0, index])
            r = minimize_scalar(f, bounds=(tau[i] - dt, tau[i] + dt), method="bounded",
                                options={"xatol": 1e-12})
            out.append(sign * min(r.fun, sign * x[i]))
        return float(out[0]), float(out[1])


# -------------------------------------------------------------------- public solve
def initial_guess(sysm: Collocation, t: np.ndarray, x: np.ndarray, period: float,
                  mesh: np.ndarray) -> np.ndarray:
    """Collocation unknowns interpolated from samples (t in [0, period], x (len, n))."""
    N, d, n = sysm.N, sysm.d, sysm.n
    s = sysm.gauss["s"]
    tau_nodes = (mesh[:-1, None] + s[None, :] * np.diff(mesh)[:, None]).ravel()
    tt = np.asarray(t, dtype=float) / period
    X = np.stack([np.interp(tau_nodes, tt, x[:, j], period=1.0) for j in range(n)], axis=1)
    return sysm.pack(X.reshape(N, d + 1, n), period)


def solve_orbit(model: Model, guess: tuple[np.ndarray, np.ndarray, float],
                p: Mapping[str, float] | np.ndarray, *, u: Any = None,
                mesh: np.ndarray | None = None,
                options: CollocationOptions | None = None) -> OrbitResult:
    """Periodic orbit of ``model`` at parameters ``p`` by collocation.

    Parameters
    ----------
    model : Model
    guess : (t, x, T)
        Samples of an approximate orbit over one period: t (m,), x (m, n), period T.
    p : dict or ndarray
        Parameter values.
    mesh : ndarray, optional
        Initial mesh in [0, 1] (uniform by default).
    options : CollocationOptions

    Returns
    -------
    OrbitResult
        With the multipliers, closing error of an independent re-integration and the
        mesh error estimate; on failure the best iterate with a hint in ``message``.
    """
    opts = options or CollocationOptions()
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    t, x, T = guess
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != model.nx or len(t) != x.shape[0]:
        raise bad("guess", f"x of shape {x.shape}", f"(len(t), {model.nx}) samples")
    if not T > 0:
        raise bad("guess period", T, "a positive number")
    sysm = system(model, opts.ntst, opts.degree, u)
    mesh = np.linspace(0, 1, opts.ntst + 1) if mesh is None else np.asarray(mesh, float)
    w0 = initial_guess(sysm, t, x, T, mesh)
    res = _solve_fixed(sysm, w0, pv, mesh, opts)
    for _ in range(opts.adapt):
        if not res.success:
            break
        res = adapt(res)
    return res


def _solve_fixed(sysm: Collocation, w0: np.ndarray, pv: np.ndarray, mesh: np.ndarray,
                 opts: CollocationOptions, ref: tuple | None = None) -> OrbitResult:
    rep = sysm.solve_fixed(w0, pv, mesh, opts.tol, opts.max_iter, ref)
    return finish(sysm, rep, pv, mesh, opts)


def finish(sysm: Collocation, rep: NewtonReport, pv: np.ndarray, mesh: np.ndarray,
           opts: CollocationOptions) -> OrbitResult:
    """Orbit result from a Newton report: multipliers, re-check, error estimate."""
    w = rep.w
    T = float(w[-1])
    ok = rep.converged and T > 0
    X, _ = sysm.split(w)
    if ok and np.ptp(X.reshape(-1, sysm.n), axis=0).max() <= 1e-8 * max(1.0, np.abs(X).max()):
        return OrbitResult(status=Status.EQUILIBRIUM,
                           message="Newton converged to an equilibrium (a trivial "
                           "solution of the collocation equations); start from a guess with "
                           "the orbit's amplitude", options=opts, period=T, parameters=pv, w=w,
                           mesh=mesh, residual=rep.residual,
                           iterations=rep.iterations, model=sysm.model, u=sysm.u)
    if ok:
        M = (rep.lu.monodromy() if isinstance(rep.lu, Linearisation)
             else sysm.monodromy(w, pv, np.diff(mesh)))
        mu, triv, stable = floquet(M)
    else:
        mu, triv, stable = np.zeros(0), np.nan, False
    closing = recheck(sysm, w, pv, opts.recheck_tol) if (ok and opts.recheck) else np.nan
    err = error_estimate(sysm, w, mesh)[1] if ok else np.nan
    if ok:
        msg = (f"converged in {rep.iterations} Newton steps, T = {T:.10g}, closing error "
               f"{closing:.1e}, trivial multiplier error {triv:.1e}")
    else:
        msg = (f"Newton did not converge (best residual {rep.residual:.2e} after "
               f"{rep.iterations} steps); try a better guess, a larger ntst or "
               "CollocationOptions.max_iter")
    return OrbitResult(status=Status.SUCCESS if ok else Status.NOT_CONVERGED, message=msg,
                       options=opts,
                       period=T, parameters=pv, w=w, mesh=mesh, multipliers=mu,
                       trivial_error=triv, stable=stable, closing_error=closing,
                       residual=rep.residual, iterations=rep.iterations, error_estimate=err,
                       model=sysm.model,
                       u=sysm.u)


def orbit_scales(sysm: Collocation, w: np.ndarray) -> tuple[np.ndarray, float]:
    """The states' scales along an orbit and its period, for arclength weights: a state's
    span, or its size where it hardly moves (a state that is constant on the cycles, as
    past a pitchfork, must not freeze the steps), floored at 1e-3 of the largest."""
    X, T = sysm.split(w)
    Xf = X.reshape(-1, sysm.n)
    span = np.maximum(np.ptp(Xf, axis=0), np.sqrt(np.mean(Xf ** 2, axis=0)))
    return np.maximum(span, 1e-3 * max(span.max(), 1e-12)), abs(T)


def recheck(sysm: Collocation, w: np.ndarray, pv: np.ndarray, tol: float) -> float:
    """Closing error of a CVODES integration over one period from the orbit's x(0)."""
    from .simulation import flow

    X, T = sysm.split(w)
    xT = np.array(flow(sysm.model, tuple(sysm.u.tolist()), tol)(X[0, 0], T, pv)).ravel()
    return float(np.linalg.norm(xT - X[0, 0])) / max(1.0, float(np.linalg.norm(X[0, 0])))


# ------------------------------------------------------------------- mesh adaptation
def error_estimate(sysm: Collocation, w: np.ndarray, mesh: np.ndarray
                   ) -> tuple[np.ndarray, float]:
    """Per-interval error indicator h_i^(d+1) |x^(d+1)| and its maximum.

    The collocation polynomial's d-th derivative is constant on each interval; its jump
    between neighbours estimates x^(d+1) (as in AUTO).  States are scaled by their range
    along the orbit so that every component counts.
    """
    X, _ = sysm.split(w)
    d = sysm.d
    h = np.diff(mesh)
    xd = np.einsum("j,ijn->in", sysm.gauss["Dd"], X) / h[:, None] ** d    # N, n
    Xf = X.reshape(-1, sysm.n)
    scale = Xf.max(axis=0) - Xf.min(axis=0)                 # the range of each state
    scale = np.where(scale > 1e-12 * max(1.0, scale.max()), scale, 1.0)
    xd = xd / scale
    # (cyclic neighbours by slicing: np.roll costs more than the arithmetic here)
    jump = np.empty_like(xd)
    np.subtract(xd[1:], xd[:-1], out=jump[:-1])
    np.subtract(xd[0], xd[-1], out=jump[-1])
    hbar = np.empty_like(h)
    np.add(h[:-1], h[1:], out=hbar[:-1])
    hbar[-1] = h[-1] + h[0]
    hbar /= 2
    q = jump / hbar[:, None]
    d1 = np.sqrt(np.add.reduce(q * q, axis=1))
    prev = np.empty_like(d1)
    prev[1:], prev[0] = d1[:-1], d1[-1]
    d1 = np.maximum(d1, prev)                    # interval sees both of its mesh points
    ind = h ** (d + 1) * d1
    return ind, float(ind.max())


@lru_cache(maxsize=16)
def _error_constant(d: int) -> float:
    """max_{s in [0, 1]} |prod_j (s - s_j)| / (d+1)! over the nodes s_j (0 and the Gauss
    points): the interpolation error of x on an interval is this times h^(d+1) x^(d+1)."""
    s = np.linspace(0, 1, 2001)
    nodes = gauss_data(d)["s"]
    return float(np.abs(np.prod(s[:, None] - nodes[None, :], axis=1)).max()
                 / np.prod(np.arange(1, d + 2)))


def mesh_error(sysm: Collocation, w: np.ndarray, mesh: np.ndarray,
               indicator: np.ndarray | None = None) -> float:
    """The estimated largest deviation of the collocation polynomial from the orbit,
    relative to each state's range along it: the indicator of :func:`error_estimate`
    (h^(d+1) |x^(d+1)|, x^(d+1) from the jumps of the constant d-th derivative, as in
    AUTO) times the interpolation error constant of the nodes (:func:`_error_constant`),
    so that it is comparable to a tolerance (``CollocationOptions.mesh_tol``).  Between
    the mesh points Gauss collocation is accurate to O(h^(d+1)), as this estimate; at the
    mesh points to O(h^(2d)).  ``indicator``: that of :func:`error_estimate` at (w, mesh)
    where the caller has it."""
    top = error_estimate(sysm, w, mesh)[1] if indicator is None else float(indicator.max())
    return _error_constant(sysm.d) * top


def equidistribute(sysm: Collocation, w: np.ndarray, mesh: np.ndarray,
                   ntst: int | None = None, ind: np.ndarray | None = None) -> np.ndarray:
    """New mesh equidistributing the monitor |x^(d+1)|^(1/(d+1)) (de Boor's rule), with
    ``ntst`` intervals (default: as many as now); ``ind`` is the indicator of
    :func:`error_estimate` at (w, mesh) where the caller has it."""
    if ind is None:
        ind, _ = error_estimate(sysm, w, mesh)
    h = np.diff(mesh)
    d = sysm.d
    dens = (ind / h ** (d + 1)) ** (1.0 / (d + 1))
    dens = np.maximum(dens, 1e-3 * dens.max() + 1e-300)
    cum = np.concatenate([[0.0], np.cumsum(dens * h)])
    targets = np.linspace(0, cum[-1], (ntst or sysm.N) + 1)
    new = np.interp(targets, cum, mesh)
    new[0], new[-1] = 0.0, 1.0
    return new


def regrid(sysm_old: Collocation, w: np.ndarray, mesh_old: np.ndarray,
           sysm_new: Collocation, mesh_new: np.ndarray) -> np.ndarray:
    """Interpolate an orbit onto a new mesh (and possibly new ntst/degree)."""
    s = sysm_new.gauss["s"]
    tau = (mesh_new[:-1, None] + s[None, :] * np.diff(mesh_new)[:, None]).ravel()
    X = sysm_old.evaluate(w, mesh_old, tau)
    return sysm_new.pack(X.reshape(sysm_new.N, sysm_new.d + 1, sysm_new.n), float(w[-1]))


def refine(orbit: OrbitResult, p: Mapping[str, float] | np.ndarray | None = None,
           factor: int = 2, adapt_passes: int = 0) -> OrbitResult:
    """The orbit solved again on its mesh with every interval split in ``factor``
    (optionally at other parameters ``p``, then ``adapt_passes`` adaptations): the
    collocation polynomial is carried over exactly, so the first residual is the finer
    discretisation's difference only (a second discretisation of the same orbit)."""
    if int(factor) != factor or factor < 1:
        raise bad("factor", factor, "a positive integer")
    factor = int(factor)
    sysm = orbit.system
    s_ = np.linspace(0, 1, factor + 1)[:-1]
    mesh = np.r_[(orbit.mesh[:-1, None] + s_[None, :] * np.diff(orbit.mesh)[:, None])
                 .ravel(), 1.0]
    model, copts = orbit.parts()
    opts = copts.replace(ntst=factor * (len(orbit.mesh) - 1))
    fine = system(model, opts.ntst, opts.degree, orbit.u)
    pv = orbit.parameters if p is None else (
        p if isinstance(p, np.ndarray) else model.p_vector(p))
    res = _solve_fixed(fine, regrid(sysm, orbit.w, orbit.mesh, fine, mesh), pv, mesh, opts)
    for _ in range(adapt_passes):
        if not res.success:
            break
        res = adapt(res)
    return res


def adapt(orbit: OrbitResult) -> OrbitResult:
    """One pass of mesh adaptation: equidistribute, interpolate, re-solve."""
    sysm = orbit.system
    new_mesh = equidistribute(sysm, orbit.w, orbit.mesh)
    w0 = regrid(sysm, orbit.w, orbit.mesh, sysm, new_mesh)
    ref = sysm.reference(w0, orbit.parameters, np.diff(new_mesh))
    return _solve_fixed(sysm, w0, orbit.parameters, new_mesh, orbit.parts()[1], ref)
