"""Curves of cycle bifurcations in two parameters: folds of cycles (LPC) and the branch
points of symmetric cycles (BPC), with the cusp of cycles (CPC) on fold curves.

The extended system (Kuznetsov 2004, Sect. 10.3.3; the standard augmented system of
MATCONT's LPC curves, Doedel, Govaerts & Kuznetsov 2003) in the unknowns
z = (w, v, a, b), w = (x(.), T) the collocation unknowns of :mod:`workbench.collocation`,
v a vector of the same size and (a, b) the two parameters::

    G(w, a, b) = 0           the periodic BVP (collocation, continuity, phase condition)
    G_w(w, a, b) v = 0       v spans the kernel of its Jacobian at fixed (a, b)
    <c, v> - 1 = 0           normalisation (c: v at the last point, |c| = 1/|v|)

A fold of cycles makes G_w singular with the kernel along the branch tangent.  A
symmetry-breaking branch point of Z2-symmetric cycles (the pitchfork of cycles at
which the symmetric cycles of a Z2-symmetric system lose stability) makes G_w singular
too, with an antisymmetric kernel, and is a codimension-one event in symmetric systems,
so the same system continues it (Werner & Spence 1984).  A branch point of cycles
without symmetry is of codimension two in general and has no curve here.

Along a fold curve the cusp of cycles (CPC) is where the fold's quadratic normal-form
coefficient vanishes, b_nf = <psi, G_ww[v, v]> with psi the left null vector of G_w
(Kuznetsov 2004, Sect. 8.2; MATCONT's CPC test); it changes sign there.  A fold curve
that reaches a generalised Hopf point ends there: the cycles shrink to the equilibrium.

The derivatives, the second ones included, come from CasADi (one SX function of the
whole extended system and its sparse Jacobian, built once per curve); Newton's method
uses a sparse LU (the generic :class:`~workbench.continuation.BranchProblem` path).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from . import collocation as col
from .cas import FastFunction
from .continuation import (
    BranchPoint,
    BranchProblem,
    BranchResult,
    ContinuationOptions,
    SpecialPoint,
    continue_branch,
    tangent,
)
from .core import Status, bad
from .newton import BroydenSolve, newton


class CycleCurveProblem(BranchProblem):
    """A curve of LPC or (symmetric) BPC points in two parameters (``names`` = (a, b);
    ``b`` is the one the options' bounds apply to, ``bounds_a`` ends the curve when
    ``a`` leaves it).  See the module notes for the extended system."""

    kind = "cycle_curve"
    tangent_tests = ()

    def __init__(self, model, names: tuple[str, str], pv: np.ndarray, w0: np.ndarray,
                 mesh: np.ndarray, copts: col.CollocationOptions, curve: str,
                 u: Any = None, bounds_a: tuple[float, float] = (-np.inf, np.inf),
                 param_scale: float = 1.0, amplitude_min: float = 0.0):
        self.model, self.names, self.curve = model, tuple(names), curve
        self.kinds = ("CPC",) if curve == "LPC" else ()
        self.name = self.names[1]
        self.ka, self.kb = (model.parameters.index(n_) for n_ in self.names)
        self.pv = np.asarray(pv, dtype=float).copy()
        self.u = model.u_vector(u)
        self.copts, self.mesh = copts, np.asarray(mesh, dtype=float)
        self.h = np.diff(self.mesh)
        self.sys = col.system(model, copts.ntst, copts.degree, self.u)
        self.nw = self.sys.nw
        self.bounds_a, self.param_scale = bounds_a, param_scale
        self.amplitude_min = amplitude_min
        self.period0 = float(w0[-1])     # the first period (BranchProblem.ended)
        self._build()
        z0 = np.concatenate([w0, np.zeros(self.nw), [self.pv[self.ka], self.pv[self.kb]]])
        self.c = np.zeros(self.nw)
        self.psi_ref = np.ones(self.nw) / np.sqrt(self.nw)
        self._last_psi: tuple | None = None
        self._set_reference(z0)

    # -- the extended system -------------------------------------------------------------
    def _build(self) -> None:
        self._f = _extended_system(self.model, self.sys.N, self.sys.d,
                                   tuple(self.u.tolist()), self.ka, self.kb)

    def _eval(self, z):
        return self._f(z, self.pv, self.h, self.xref, self.fref, self.c)

    def residual(self, z):
        return self._eval(z)[0]

    def jacobian(self, z):
        return self._f.csc(1, self._eval(z)[1])

    def correct(self, zp, a, tol, max_iter, hint=None):
        """Good Broyden on the Jacobian at zp, full Newton if that fails.  (Not on the
        previous point's factorisation: its phase, normalisation and arclength rows
        change from point to point.)"""
        def fj(z, jac=True):
            return self.bordered(z, a, zp, jacobian=jac)

        rep = newton(fj, zp, BroydenSolve(None, 0.9), tol=tol, max_iter=max_iter)
        if not rep.converged:
            rep = col.sparse_newton(fj, zp, tol, max_iter)
        return rep

    # -- branch-problem interface ----------------------------------------------------------
    def params(self, z: np.ndarray) -> np.ndarray:
        pv = self.pv.copy()
        pv[self.ka], pv[self.kb] = z[-2], z[-1]
        return pv

    def _set_reference(self, z: np.ndarray) -> None:
        w = z[:self.nw]
        self.xref, self.fref = self.sys.reference(w, self.params(z), self.h)
        self.scale, self.Tscale = col.orbit_scales(self.sys, w)
        vv = z[self.nw:2 * self.nw]
        if np.any(vv):
            self.c = vv / float(vv @ vv)

    def accept(self, z):
        self._set_reference(z)
        if self.curve == "LPC":
            if self._last_psi is None or self._last_psi[0] is not z:
                self.normal_form(z)
            assert self._last_psi is not None     # set by normal_form
            psi = self._last_psi[1]
            self.psi_ref = psi / np.linalg.norm(psi)

    def weights(self, z):
        N, d = self.sys.N, self.sys.d
        wx = np.tile(1.0 / self.scale ** 2, N * (d + 1)) / (N * (d + 1))
        return np.concatenate([wx, [1.0 / self.Tscale ** 2], np.full(self.nw, 1e-3 / self.nw),
                               [1.0 / self.param_scale ** 2, 1.0 / self.param_scale ** 2]])

    def amplitude(self, z) -> float:
        X, _ = self.sys.split(z[:self.nw])
        return float(np.ptp(X.reshape(-1, self.sys.n), axis=0).max())

    def inside(self, z) -> bool:
        return bool(self.bounds_a[0] <= z[-2] <= self.bounds_a[1]
                    and self.amplitude(z) > self.amplitude_min)

    def exit_message(self, z) -> str:
        if self.amplitude(z) <= self.amplitude_min:
            return ("the cycles shrink to the equilibrium: the curve ends at a generalised "
                    "Hopf point")
        return super().exit_message(z)

    def normal_form(self, z) -> float:
        """b_nf = <psi, G_ww[v, v]>, psi the left null vector of G_w normalised by
        <psi, psi_ref> = 1 with psi_ref that of the last point (so that psi, like v,
        varies continuously along the curve): the fold's quadratic coefficient, which
        changes sign at a cusp of cycles.  (A normalisation by a parameter derivative
        G_b would fail there: at a cusp G_b may lie in the range of G_w.)"""
        import scipy.sparse as sp  # here, not at the top: an equilibrium run never loads it
        import scipy.sparse.linalg as spla

        H, Jd, Gvv = self._eval(z)
        Jz = self._f.csc(1, Jd)
        nw = self.nw
        v = z[nw:2 * nw]
        B = sp.bmat([[Jz[:nw, :nw], sp.csc_matrix(self.psi_ref[:, None])],
                     [sp.csr_matrix(v[None, :]), None]], format="csc")
        e = np.zeros(nw + 1)
        e[-1] = 1.0
        psi = spla.splu(B).solve(e, trans="T")[:nw]
        self._last_psi = (z, psi)
        return float(psi @ Gvv)

    def record(self, z, lin=None):
        nw = self.nw
        pv = self.params(z)
        w = z[:nw]
        M = self.sys.monodromy(w, pv, self.h, self.kb)
        mu, triv, stable = col.floquet(M)
        tau = np.linspace(0, 1, self.sys.N * 8 + 1)
        xs = self.sys.evaluate(w, self.mesh, tau)
        row = {self.names[0]: float(z[-2]), self.names[1]: float(z[-1]),
               "period": float(w[-1]), "multipliers": mu, "trivial_error": triv,
               "stable": stable, "amplitude": self.amplitude(z)}
        tests: dict[str, float] = {}
        row["tests"] = tests
        for i, s_ in enumerate(self.model.states):
            row[f"{s_}_max"], row[f"{s_}_min"] = float(xs[:, i].max()), float(xs[:, i].min())
        if self.curve == "LPC":
            b_nf = self.normal_form(z)
            row["normal_form_b"] = b_nf
            tests["CPC"] = b_nf
        return row

    def snapshot(self, z):
        """The orbit at this point of the curve, as a point of a cycle branch in b."""
        w = z[:self.nw]
        return BranchPoint("cycle", np.concatenate([w, z[-1:]]), self.model, self.name,
                           self.params(z), self.u.copy(), self.mesh.copy(), self.copts)


def _null_vectors(problem: CycleCurveProblem, z: np.ndarray, iterations: int = 3
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Right and left kernel vectors of G_w at a located LPC or BPC (G_w nearly
    singular), unit length: bordered inverse iteration, [G_w r; l^T 0] (v, s) = (0, 1)
    with the borders refined to the current left and right vectors (MATCONT's
    bordering)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    nw = problem.nw
    Jz = problem.jacobian(z)
    Gw = Jz[:nw, :nw].tocsc()
    rng = np.random.default_rng(0)
    r, left = rng.standard_normal(nw), rng.standard_normal(nw)
    e = np.zeros(nw + 1)
    e[-1] = 1.0
    for _ in range(iterations):
        B = sp.bmat([[Gw, sp.csc_matrix(r[:, None])], [sp.csr_matrix(left[None, :]), None]],
                    format="csc")
        lu = spla.splu(B)
        v = lu.solve(e)[:nw]
        psi = lu.solve(e, trans="T")[:nw]
        left, r = v / np.linalg.norm(v), psi / np.linalg.norm(psi)
    return left, r


def cycle_curve_branch(sp_: SpecialPoint, other: str, *,
                       options: ContinuationOptions | None = None,
                       bounds: tuple[float, float] = (-np.inf, np.inf), direction: int = 1,
                       amplitude_min: float | None = None, progress=None) -> BranchResult:
    """Continue a located LPC or BPC point of a cycle branch in two parameters: the
    branch's parameter and ``other`` (the algorithm under :func:`workbench.cycle_curve`,
    the public call, which checks its input).

    The extended system (orbit, kernel vector of the orbit's Jacobian, both parameters;
    CasADi gives the second derivatives) is continued by pseudo-arclength.  The curve
    ends when the cycles shrink below ``amplitude_min``: a fold curve ends at a
    generalised Hopf point, and below that amplitude the fold's parameter offset (of the
    order of the amplitude to the fourth) falls under the corrector's tolerance.  The
    cusp of cycles (CPC) is located on fold curves.

    Parameters
    ----------
    sp_ : SpecialPoint
        An LPC (a fold of cycles) or a BPC of symmetric cycles (the symmetry-breaking
        pitchfork, see the module notes) from
        :func:`~workbench.continuation.continue_branch`.
    other : str
        The second parameter (not the branch's own).
    options : ContinuationOptions, optional
        Step control; ``options.p_min``/``p_max`` bound ``other``.
    bounds : (float, float)
        Range of the branch's parameter.
    direction : {1, -1}
        Start towards increasing or decreasing ``other``.
    amplitude_min : float, optional
        Smallest cycle amplitude followed (default 1 % of the first amplitude).
    progress : callable, optional
        Called with a line of text per step.

    Returns
    -------
    BranchResult
        Rows hold both parameters, the period, the multipliers, the state extremes and,
        on fold curves, the normal-form coefficient whose zero is the CPC; row ``i`` is
        a cycle of the model with that fold or branch point at ``(rows[i][parameter],
        rows[i][other])``, and ``result.orbit(i)`` is the orbit.

    Raises
    ------
    InputError
        ``sp_`` is not a located LPC or BPC of cycles, ``direction`` is not +1 or -1,
        or ``other`` is not another parameter of the model.
    """
    if sp_.kind not in ("LPC", "BPC") or sp_.point is None or sp_.point.kind != "cycle":
        raise bad("start", sp_.kind, "an LPC or BPC point located on a cycle branch")
    if direction not in (-1, 1):
        raise bad("direction", direction, "+1 or -1")
    pt = sp_.point
    if pt.mesh is None or pt.collocation is None:     # a cycle point carries both
        raise bad("start", sp_.kind, "a point of a cycle branch (with its mesh)")
    if other not in pt.model.parameters or other == pt.parameter:
        raise bad("other", other, f"a parameter of {pt.model.name} other than "
                  f"{pt.parameter}: one of {', '.join(pt.model.parameters.names)}")
    opts = options or ContinuationOptions()
    copts = pt.collocation.replace(ntst=len(pt.mesh) - 1)
    w0 = pt.z[:-1]
    sysm = col.system(pt.model, copts.ntst, copts.degree, pt.u)
    X, _ = sysm.split(w0)
    amp0 = float(np.ptp(X.reshape(-1, sysm.n), axis=0).max())
    prob = CycleCurveProblem(pt.model, (pt.parameter, other), pt.parameters, w0, pt.mesh,
                             copts, sp_.kind, pt.u, bounds, opts.scale(),
                             1e-2 * amp0 if amplitude_min is None else amplitude_min)
    z0 = np.concatenate([w0, np.zeros(prob.nw), [pt.parameters[prob.ka],
                                                 pt.parameters[prob.kb]]])
    v, prob.psi_ref = _null_vectors(prob, z0)
    z0[prob.nw:2 * prob.nw] = v
    prob.c = v / float(v @ v)
    rep = prob.correct(z0, np.eye(z0.size)[-1], opts.tol, opts.max_newton)
    if not rep.converged:
        return BranchResult(status=Status.START_FAILED, message=f"the extended system did not "
                            f"converge at the {sp_.kind} (residual {rep.residual:.1e}); "
                            "locate the point on a finer mesh", options=opts,
                            kind=prob.kind, parameter=other, rows=[], special_points=[],
                            points=[], problem=prob)
    z0 = rep.w
    prob.accept(z0)
    t0 = np.zeros_like(z0)
    t0[-1] = float(direction)
    t0 = tangent(prob, z0, t0, prob.weights(z0))
    return continue_branch(prob, z0, t0, opts, progress)


@lru_cache(maxsize=8)
def _extended_system(model, N: int, d: int, u: tuple, ka: int, kb: int) -> FastFunction:
    """The extended system of the module notes and its sparse Jacobian, as one CasADi
    function (z, p, h, xref, fref, c) -> (H, dH/dz, G_ww[v, v]); built once per model,
    mesh size, degree and pair of parameters (the build dominates a short curve)."""
    sysm = col.system(model, N, d, np.array(u) if u else None)
    n, nw = sysm.n, sysm.nw
    G = sysm.gauss
    z = ca.SX.sym("z", 2 * nw + 2)
    pin = ca.SX.sym("p", model.p.numel())
    h, xref, fref = ca.SX.sym("h", N), ca.SX.sym("xref", N * d * n), ca.SX.sym(
        "fref", N * d * n)
    c = ca.SX.sym("c", nw)
    w, v = z[:nw], z[nw:2 * nw]
    p = ca.vertcat(*[z[-2] if i == ka else (z[-1] if i == kb else pin[i])
                     for i in range(model.p.numel())])
    T = w[nw - 1]

    def node(i, j):
        return w[(i * (d + 1) + j) * n:(i * (d + 1) + j + 1) * n]

    coll, cont, phase = [], [], 0
    for i in range(N):
        X = ca.horzcat(*[node(i, j) for j in range(d + 1)])        # n x (d+1)
        for k in range(d):
            dx = ca.mtimes(X, ca.DM(G["D"][k]))
            coll.append(dx - h[i] * T * sysm.F(node(i, k + 1), p))
            off = (i * d + k) * n
            phase += h[i] * G["b"][k] * ca.dot(node(i, k + 1) - xref[off:off + n],
                                               fref[off:off + n])
        cont.append(node((i + 1) % N, 0) - ca.mtimes(X, ca.DM(G["E"])))
    Gw = ca.vertcat(*coll, *cont, phase)
    Gv = ca.jtimes(Gw, w, v)
    H = ca.vertcat(Gw, Gv, ca.dot(c, v) - 1)
    return FastFunction(ca.Function("cycle_curve", [z, pin, h, xref, fref, c],
                                    [H, ca.jacobian(H, z), ca.jtimes(Gv, w, v)]))
