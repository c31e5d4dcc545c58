"""Pseudo-arclength continuation of equilibria and periodic orbits in any named parameter.

The driver (:func:`continue_branch`) is generic: a *branch problem* supplies the residual
G(z) = 0, z = (w, lambda), its Jacobian [G_w, G_lambda], the weights of the arclength
norm, what to record per point and the test functions of its special points.

Algorithm (Keller's pseudo-arclength; Kuznetsov 2004, Sect. 10.2; BifurcationKit PALC)
---------------------------------------------------------------------------------------
predictor   z_p = z_k + ds t_k,            |t_k|_W = 1
corrector   G(z) = 0,  t_k^T W (z - z_p) = 0        (Newton, sparse LU)
tangent     [G_z; t_k^T W] t_{k+1} = [0; 1],  normalised, t_{k+1}^T W t_k > 0
step        the predictor error e = |z_{k+1} - z_p|_W measures the curvature; the next
            ds = ds sqrt(target_error / e), clipped to [shrink, grow] and [ds_min, ds_max]
            (Allgower & Georg 1990, Sect. 6.1).  A step fails when its corrector does not
            converge (a diverging or non-finite iterate, a singular factorisation, an
            exception of the model's right-hand side), lands more than max_correction ds
            from its predictor (another branch), has e > max_error target_error (a turn
            too sharp for ds, or a jump across an S), or its point cannot be recorded; it
            is retried once along the true tangent at z_k (a secant points off a coming
            fold at a finite angle, so that every ds would fail), then at halved ds;
            below ds_min the branch ends with status 'step_failed' and keeps the points
            and special points computed so far (it never raises them away)
events      a sign change of a test function between two points is located by
            Brent's method (newton.root_in_bracket) on the arclength s in (0, ds),
            re-correcting each time; a corrector there that stalls within the
            residual's rounding level counts as converged (next to a branch point the
            bordered matrix is nearly singular, and a large-scaled orbit's residual
            cannot be brought below tol reliably: :func:`_corrector`)

The weighted norm |z|_W^2 = sum W_i z_i^2 scales each state by its size along the current
solution (for orbits: its range over the period), the period by itself and the parameter
by ``param_scale``, so that one large state (the wheel angle) does not starve the step.

Special points (test functions)
-------------------------------
equilibria  H  (Hopf)  prod_{i<j} (lambda_i + lambda_j)   [bialternate product]
            LP (fold)  det F_x
cycles      LPC        d lambda / ds (tangent component)
            BPC        sign det [G_z; t^T] of the collocation system (does not vanish at
                       an LPC), scaled by a bordering value to a simple zero
            PD         prod (mu_i + 1) / (1 + |mu_i|), confirmed by a real mu = -1
            NS         prod_{i<j} (mu_i mu_j - 1), with a complex pair on |mu| = 1
            compared only between rows whose orbits are accurate (trivial multiplier,
            mesh error; :class:`CycleProblem`)
user        lambda - value   for each requested value (``stops``)
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from . import collocation as col
from .blas import single_threaded
from .core import Options, Result, Status, bad
from .models.base import Model
from .newton import attempt as _attempt
from .newton import describe as _describe
from .newton import failure as _failure
from .newton import splu
from .stability import HopfPoint, first_lyapunov, jacobian

#: The parameter's arclength scale on a range wider than this many units is
#: (p_max - p_min) / RANGE_STEPS (:meth:`ContinuationOptions.scale`).
RANGE_STEPS = 20


@dataclass(frozen=True)
class ContinuationOptions(Options):
    """Pseudo-arclength settings (BifurcationKit's ContinuationPar, in spirit).

    These defaults are THE defaults: the Python API and ``workbench continue`` use them
    unless told otherwise (issue 22, one set).  They are chosen for a new model to
    succeed untuned: a first step of 0.01 and at most 0.1 in the weighted norm (a state
    counts relative to max(|x|, 1), the parameter by ``param_scale``), so that at least
    ten steps cross a unit of the parameter and pairs of special points close together
    fall in different steps (AUTO's demos use DSMAX 0.05-0.5); the step follows the
    curvature (``target_error``), a failed step is retried along the true tangent and
    then halved down to ``ds_min``; the step budget follows the parameter range
    (:attr:`step_budget`) and the wall time is bounded (``max_time``), so a branch
    always ends with a status.

    Attributes
    ----------
    ds : float
        Initial arclength step (weighted norm). Default 0.01.
    ds_min, ds_max : float
        Step bounds. Defaults 1e-7 and 0.1.
    max_steps : int or None
        Maximum number of accepted points. Default None: :attr:`step_budget`, enough
        for the parameter range (at least 400).
    p_min, p_max : float
        Bounds on the parameter; the branch ends exactly on a bound. Defaults -inf, inf.
        The public calls (:mod:`workbench.analysis`) set them from their ``interval``,
        the one source of a range, and refuse options that carry another one.
    tol : float
        Corrector tolerance (residual infinity norm). Default 1e-10.
    max_newton : int
        Corrector iterations before the step is declared failed. Default 15.
    target_error : float
        Target predictor error in the weighted norm (step control). Default 0.01.
    grow, shrink : float
        Bounds on the step factor. Defaults 1.5 and 0.5.
    param_scale : float or None
        Scale of the parameter in the arclength norm.  Default None: 1, or
        (p_max - p_min) / RANGE_STEPS where that is larger (:meth:`scale`), so that the
        number of steps follows the range and not the parameter's unit.
    detect : bool
        Detect and locate special points. Default True.
    stops : tuple of float
        Parameter values at which a point is located exactly (user points); one on
        ``p_min`` or ``p_max`` is the BOUND point there.
    locate_tol : float
        Relative tolerance on the arclength when locating events. Default 1e-10.
    predictor : str
        'secant' (default: direction of the last step, no extra factorisation) or
        'tangent' (solve [G_z; t^T W] t = e at every point).
    max_time : float
        Wall-clock limit in seconds; a branch still running then ends with status
        'time_limit' and keeps its points (a stalled branch never hangs). Default 120.
    max_correction : float
        A corrector that converges farther than this multiple of ds from its predictor
        has jumped to another branch (for instance onto the zero-amplitude orbit past a
        fold of cycles): the step is rejected and halved. Default 1.
    max_error : float
        A step whose predictor error |z - z_p|_W exceeds this multiple of
        ``target_error`` (a step the controller would have cut below ``shrink`` times
        itself: a sharp turn, or a jump across an S of the branch that passes two folds
        at once) is rejected and retried at ``shrink`` ds, unless ds is at ds_min.
        Default 4.
    max_period_ratio : float
        A cycle branch whose period exceeds this multiple of its first period ends with
        status 'period_blowup': it approaches a homoclinic orbit (AUTO and MATCONT stop
        there too). Default 50.
    period_max : float
        A user stop: a cycle branch ends (status 'success') at the first point whose
        period exceeds it. Default inf (no stop).
    state_bounds : tuple of (name, lo, hi)
        User stops: a branch ends (status 'success') at the first point where a named
        state leaves [lo, hi] (for cycles: its maximum or minimum over the period).
        Default () (no stop).
    """

    ds: float = 0.01
    ds_min: float = 1e-7
    ds_max: float = 0.1
    max_steps: int | None = None
    p_min: float = -np.inf
    p_max: float = np.inf
    tol: float = 1e-10
    max_newton: int = 15
    target_error: float = 0.01
    grow: float = 1.5
    shrink: float = 0.5
    param_scale: float | None = None
    detect: bool = True
    stops: tuple = ()
    locate_tol: float = 1e-10
    predictor: str = "secant"
    max_time: float = 120.0
    max_period_ratio: float = 50.0
    max_correction: float = 1.0
    max_error: float = 4.0
    period_max: float = np.inf
    state_bounds: tuple = ()

    @property
    def step_budget(self) -> int:
        """The step limit: ``max_steps``, or by default max(400, 3 (p_max - p_min) /
        (param_scale ds_max)): room for three passes over a finite parameter range at
        the largest step (a branch that folds back crosses it more than once)."""
        if self.max_steps is not None:
            return int(self.max_steps)
        span = self.p_max - self.p_min
        if not np.isfinite(span):
            return 400
        return int(max(400, np.ceil(3 * span / (self.scale() * self.ds_max))))

    def scale(self) -> float:
        """The parameter's scale in the arclength norm: ``param_scale``, or by default 1
        and, on a range wider than RANGE_STEPS units, (p_max - p_min) / RANGE_STEPS.

        The states count relative to max(|x|, 1); a parameter counted in its raw units
        took 1900 steps of at most ds_max = 0.1 over Morris-Lecar's current range
        [60, 250] (its cycles 1400)."""
        if self.param_scale is not None:
            return float(self.param_scale)
        span = self.p_max - self.p_min
        return float(span / RANGE_STEPS) if np.isfinite(span) and span > RANGE_STEPS else 1.0

    def validate(self) -> None:
        self.choice("predictor", ("secant", "tangent"))
        self.positive("max_time", "max_period_ratio", "max_correction", "max_error")
        self.positive("ds", "ds_min", "ds_max", "tol", "locate_tol")
        if self.param_scale is not None:
            self.positive("param_scale")
        if not self.ds_min <= self.ds <= self.ds_max:
            from .core import bad as _bad
            raise _bad("ContinuationOptions.ds", self.ds,
                       f"ds_min ({self.ds_min}) <= ds <= ds_max ({self.ds_max})")
        if not self.p_min < self.p_max:
            raise bad("ContinuationOptions.p_min", self.p_min, f"< p_max = {self.p_max}")
        if self.max_steps is not None:
            self.integer("max_steps", 1)
        self.integer("max_newton", 1)
        if not float(self.period_max) > 0:      # inf: no stop
            raise bad("ContinuationOptions.period_max", self.period_max, "a period > 0")
        for b in self.state_bounds:
            if not (isinstance(b, tuple) and len(b) == 3 and isinstance(b[0], str)
                    and float(b[1]) < float(b[2])):
                raise bad("ContinuationOptions.state_bounds", b, "(name, lo, hi), lo < hi")
        self.positive("target_error")
        if not (self.grow >= 1 and 0 < self.shrink < 1):
            raise bad("ContinuationOptions.grow/shrink", (self.grow, self.shrink),
                      "grow >= 1 and 0 < shrink < 1")


@dataclass(frozen=True, eq=False)
class BranchPoint:
    """One stored point of a branch, self-contained: its unknowns ``z`` = (w, lambda),
    the model, the full parameter vector, the inputs, and for a cycle the mesh it lives
    on and the collocation options.  :meth:`orbit` / :meth:`equilibrium` rebuild the
    solution (a later remesh of the branch cannot change it)."""

    kind: str
    z: np.ndarray = field(repr=False)
    model: Model = field(repr=False)
    parameter: str
    parameters: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    mesh: np.ndarray | None = field(default=None, repr=False)
    collocation: col.CollocationOptions | None = field(default=None, repr=False)

    @property
    def value(self) -> float:
        """The continuation parameter at this point."""
        return float(self.z[-1])

    def orbit(self) -> col.OrbitResult:
        """The periodic orbit of this point (multipliers recomputed on its own mesh)."""
        if self.kind != "cycle":
            raise bad("BranchPoint.orbit()", self.kind, "a point of a cycle branch")
        mesh, copts = self.cycle_parts()
        sysm = col.system(self.model, len(mesh) - 1, copts.degree, self.u)
        rep = col.NewtonReport(True, 0, np.nan, self.z[:-1])
        return col.finish(sysm, rep, self.parameters, mesh, copts.replace(recheck=False))

    def cycle_parts(self) -> tuple[np.ndarray, col.CollocationOptions]:
        """The mesh and collocation options of a cycle point (every cycle point has both)."""
        if self.mesh is None or self.collocation is None:
            raise bad("BranchPoint", self.kind, "a point of a cycle branch (with its mesh)")
        return self.mesh, self.collocation

    def equilibrium(self):
        """The equilibrium of this point, with its Jacobian and eigenvalues."""
        from .stability import EquilibriumResult

        if self.kind != "equilibrium":
            raise bad("BranchPoint.equilibrium()", self.kind, "a point of an equilibrium "
                      "branch")
        x = self.z[:-1]
        J = jacobian(self.model, x, self.parameters, self.u)
        res = float(np.max(np.abs(self.model.rhs_numeric(x, self.u, self.parameters))))
        return EquilibriumResult(status=Status.SUCCESS, message=f"equilibrium at {self.parameter}"
                                 f" = {self.value:.10g}", x=x.copy(), jacobian=J,
                                 eigenvalues=np.linalg.eigvals(J), residual=res)


@dataclass(frozen=True, eq=False)
class SpecialPoint:
    """A special point of a branch: located to ``locate_tol``, or a guess.

    ``kind`` is one of HB (Hopf), LP (fold), BP (branch point) on equilibria; LPC, BPC,
    PD, NS on cycles; GH, BT, ZH on Hopf curves; USER (a requested parameter value),
    BOUND (the parameter bound).  ``index`` is its row in the branch, ``parameter`` its
    parameter value, ``label`` its name in an analysis (``HB1``, ``LPC1``; set by
    :func:`workbench.analysis.analyse`), ``point`` the solution there and ``data`` extra
    facts (the refined ``hopf`` point at HB points, ``tangent``).

    The typed fields: ``state`` (the equilibrium x at equilibrium points, None on
    cycles), ``test`` (the value of its test function at the point, None for USER and
    BOUND), ``omega``, ``l1`` (Kuznetsov's convention) and ``criticality`` at HB points,
    ``located`` (False: the test function changed sign between two rows but the point
    could not be located, BifurcationKit's ``:guess``; it is never reported as a
    bifurcation) and ``bracket`` (the parameter values of those two rows).
    """

    kind: str
    index: int
    parameter: float
    note: str = ""
    data: dict = field(default_factory=dict, repr=False)
    point: BranchPoint | None = field(default=None, repr=False)
    label: str = ""
    state: np.ndarray | None = field(default=None, repr=False)
    test: float | None = None
    omega: float | None = None
    l1: float | None = None
    criticality: str | None = None
    located: bool = True
    bracket: tuple[float, float] | None = None

    @property
    def status(self) -> str:
        """'located' or 'guess' (BifurcationKit's ``status`` of a special point)."""
        return "located" if self.located else "guess"


def _special(kind: str, index: int, value: float, note: str = "", *, data: dict | None = None,
             point: BranchPoint | None = None, row: Mapping | None = None,
             located: bool = True, bracket: tuple[float, float] | None = None
             ) -> SpecialPoint:
    """A :class:`SpecialPoint` with its typed fields filled from ``data`` (what the
    problem's ``describe`` found: omega, l1, criticality at HB) and its ``row``."""
    data = dict(data or {})
    row = row or {}
    x = row.get("x")
    test = (row.get("tests") or {}).get(kind)

    def num(v):
        return None if v is None else float(v)

    return SpecialPoint(kind, index, float(value), note, data=data, point=point,
                        state=None if x is None else np.array(x, dtype=float),
                        test=num(test), omega=num(data.get("omega")),
                        l1=num(data.get("l1_kuznetsov")),
                        criticality=data.get("criticality"), located=located,
                        bracket=None if bracket is None else (float(bracket[0]),
                                                              float(bracket[1])))


@dataclass(frozen=True, eq=False, kw_only=True)
class BranchResult(Result):
    """A continued branch.

    Attributes
    ----------
    kind : {"equilibrium", "cycle"}
    parameter : str
        The continuation parameter.
    rows : list of dict
        One per point, keyed by the columns of :data:`workbench.branch_table.SCHEMA` for
        the branch's kind: the parameter value under its own name, ``stable``, for cycles
        ``period``, ``<state>_max``/``<state>_min`` and ``multipliers``, and on every row
        ``step``, ``ds`` and ``newton`` (the step that reached it, its length and the
        corrector's Newton iterations; None on start rows and located points).
    special_points : list of SpecialPoint
        The located special points (to ``locate_tol``).
    guesses : list of SpecialPoint
        Sign changes of a test function that could not be located (``located`` False,
        ``bracket`` the two rows' parameter values, note 'guess'); counted in the
        message, never reported as bifurcations.
    points : list of BranchPoint or None
        The solution of each row (None for the Hopf point that starts a cycle branch).

    Use :meth:`column` or :attr:`columns` for arrays, :meth:`orbit` / :meth:`point` for
    the solution at a row, :meth:`to_rows` for plain rows, :meth:`plot` for a figure.
    """

    kind: str = ""
    parameter: str = ""
    rows: list = field(default_factory=list)
    special_points: list = field(default_factory=list)
    points: list = field(default_factory=list, repr=False)
    problem: Any = field(default=None, repr=False)
    #: special points whose test function changed sign but that could not be located
    #: (note 'guess', ``data['bracket']``); not in ``special_points``
    guesses: list = field(default_factory=list, repr=False)

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        lo, hi = (np.nanmin(self.column(self.parameter)), np.nanmax(self.column(
            self.parameter))) if self.rows else (np.nan, np.nan)
        sp = ", ".join(f"{s.label or s.kind} {s.parameter:.6g}" for s in self.special_points
                       if s.kind not in ("USER", "BOUND"))
        return (f"<BranchResult {self.kind} in {self.parameter}: {len(self.rows)} points, "
                f"{self.parameter} in [{lo:.6g}, {hi:.6g}], status {self.status!s}"
                + (f"; {sp}" if sp else "") + ">")

    def _repr_html_(self) -> str:
        from html import escape

        head = escape(repr(self))
        rows = "".join(f"<tr><td>{escape(s.label or s.kind)}</td><td>{s.parameter:.8g}</td>"
                       f"<td>{escape(s.note)}</td></tr>" for s in self.special_points)
        return (f"<p>{head}</p><p>{escape(self.message)}</p>"
                + (f"<table><tr><th>point</th><th>{escape(self.parameter)}</th><th>note</th>"
                   f"</tr>{rows}</table>" if rows else ""))

    def column(self, key: str) -> np.ndarray:
        """One column as an array (NaN where a row lacks it)."""
        return np.array([r.get(key, np.nan) if r.get(key) is not None else np.nan
                         for r in self.rows], dtype=float)

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """Every scalar column as an array, by name."""
        keys = [k for k, v in (self.rows[-1].items() if self.rows else ())
                if isinstance(v, (int, float, bool, np.floating, np.bool_))]
        return {k: self.column(k) for k in keys}

    def specials(self, kind: str) -> list[SpecialPoint]:
        """The special points of one kind, in the order found."""
        return [s for s in self.special_points if s.kind == kind]

    @property
    def solutions(self) -> list:
        """The unknowns z = (w, lambda) of each row (None for a start row)."""
        return [None if p is None else p.z for p in self.points]

    def orbit(self, i: int) -> col.OrbitResult:
        """The periodic orbit at row ``i`` of a cycle branch (its own mesh)."""
        return self._point(i).orbit()

    def point(self, i: int):
        """The equilibrium (EquilibriumResult) at row ``i`` of an equilibrium branch."""
        return self._point(i).equilibrium()

    def _point(self, i: int) -> BranchPoint:
        n = len(self.points)
        if not -n <= i < n:
            raise bad("row", i, f"an index into the branch's {n} rows")
        if self.points[i] is None:
            raise bad("row", i, "a computed point (row 0 of a cycle branch is the Hopf "
                      "point itself, of zero amplitude; use row 1)")
        return self.points[i]

    def to_rows(self) -> list[dict]:
        """Plain rows (numbers, booleans, and multipliers as [re, im] pairs)."""
        from .core import jsonable

        out = []
        for r in self.rows:
            row = {k: v for k, v in r.items() if k not in ("tests", "x", "eigenvalues",
                                                            "multipliers")}
            if "x" in r:
                row.update({f"{n}": float(v) for n, v in zip(self.problem.model.states,
                                                             r["x"], strict=False)})
            for key in ("multipliers", "eigenvalues"):
                if key in r:
                    row[key] = [[float(np.real(m)), float(np.imag(m))] for m in r[key]]
            out.append(jsonable(row))
        return out

    def to_pandas(self):
        """The rows as a pandas DataFrame (pandas is optional)."""
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - optional dependency
            raise ImportError("to_pandas() needs pandas: pip install pandas") from None
        return pd.DataFrame(self.to_rows())

    def plot(self, y: str | None = None, ax=None, **kwargs):
        """The branch in (parameter, y): stable solid, unstable dashed, special points
        marked (see :func:`workbench.plotting.plot_branch`)."""
        from .plotting import plot_branch

        return plot_branch(self, y=y, ax=ax, **kwargs)


# ------------------------------------------------------------------ branch problems
class BranchProblem:
    """Interface of a branch problem (see the module notes).

    A problem supplies ``residual``, ``jacobian``, ``weights``, ``record(z, lin=None)``
    (a row with its ``tests``), ``extra_tests(z, t)`` (test functions that need the
    tangent), ``snapshot(z)`` (a :class:`BranchPoint`), and may override ``correct``,
    ``tangent_solve``, ``accept``, ``remesh`` and ``confirm``.
    """

    name: str = ""
    kind: str = ""
    kinds: tuple = ()
    #: tests that are the tangent itself (re-solved at each trial point when located);
    #: the other ``extra_tests`` keep the step's tangent (at a branch point the bordered
    #: matrix that gives the tangent is singular)
    tangent_tests: tuple = ()
    #: tests with a rounding floor well above machine precision (from multipliers)
    noisy_tests: tuple = ()

    def residual(self, z: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def jacobian(self, z: np.ndarray):
        raise NotImplementedError

    def weights(self, z: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def accept(self, z: np.ndarray) -> None:
        raise NotImplementedError

    def bordered(self, z: np.ndarray, a: np.ndarray, zp: np.ndarray, jacobian: bool = True):
        """(H, dH) of the system G(z) = 0, a^T (z - zp) = 0."""
        H = np.concatenate([self.residual(z), [a @ (z - zp)]])
        if not jacobian:
            return H, None
        import scipy.sparse as sp  # on first use: the dense equilibrium curve never needs it

        return H, sp.vstack([self.jacobian(z), sp.csr_matrix(a[None, :])], format="csc")

    def correct(self, zp: np.ndarray, a: np.ndarray, tol: float, max_iter: int,
                hint=None) -> col.NewtonReport:
        """Newton on G(z) = 0, a^T (z - zp) = 0 from zp (``hint``: a factorisation to start
        a chord iteration from).  Override for structured linear algebra."""
        def fj(z, jac=True):
            return self.bordered(z, a, zp, jacobian=jac)

        rep = col.sparse_newton(fj, zp, tol, max_iter, lu=hint)
        if not rep.converged and hint is not None:
            rep = col.sparse_newton(fj, zp, tol, max_iter)
        return rep

    def tangent_solve(self, z: np.ndarray, a: np.ndarray):
        """Solve [G_z; a^T] t = e_last; returns (t, factorisation)."""
        A = self.bordered(z, a, z)[1]
        rhs = np.zeros(A.shape[0])
        rhs[-1] = 1.0
        lu = splu(A)
        return lu.solve(rhs), lu

    def bordered_solve(self, z: np.ndarray, a: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Solve [G_z; a^T] v = rhs at z."""
        return splu(self.bordered(z, a, z)[1]).solve(rhs)

    def record(self, z: np.ndarray, lin=None) -> dict:
        raise NotImplementedError

    def snapshot(self, z: np.ndarray) -> BranchPoint:
        raise NotImplementedError

    def residual_floor(self, z: np.ndarray, a: np.ndarray, zp: np.ndarray) -> float:
        """A bound on the rounding error of the bordered residual at z (border a, through
        zp): a corrector whose best residual lies below it has converged as far as the
        arithmetic allows (:func:`_corrector` with ``floor``).  0 by default (no
        bound: only the tolerance counts)."""
        return 0.0

    def extra_tests(self, z: np.ndarray, t: np.ndarray) -> dict:
        return {}

    def tangent_at(self, z: np.ndarray, t_old: np.ndarray, W: np.ndarray, rep) -> np.ndarray:
        """The tangent at an accepted point z (oriented like ``t_old``); ``rep`` is the
        corrector's report, whose last linear system a problem may reuse."""
        return tangent(self, z, t_old, W)

    def remesh(self, z: np.ndarray, t: np.ndarray, step: int):
        return z, t, False

    def inside(self, z: np.ndarray) -> bool:
        """False ends the branch (a bound on an unknown other than the parameter)."""
        return True

    def exit_message(self, z: np.ndarray) -> str:
        """Why the branch ended where :meth:`inside` became false."""
        return "left the region of the other parameter"

    def confirm(self, kind: str, row: dict) -> bool:
        return True

    def describe(self, kind: str, z: np.ndarray, row: dict) -> dict:
        """Extra facts of a special point of ``kind`` located at z (its ``data``), for
        instance the refined Hopf point at an HB; {} by default."""
        return {}

    def comparable(self, row: dict, kind: Any = None) -> bool:
        """Whether a row's test function ``kind`` may be compared with its neighbours'
        (a row that is not accurate enough for it never brackets a special point)."""
        return True

    def located_ok(self, kind: str, row: dict) -> bool:
        """Whether a point of test ``kind`` located at ``row`` (after :meth:`confirm`)
        satisfies its defining condition there, not just a sign change of its test
        function across a jump.  True by default; :meth:`EquilibriumProblem.located_ok`
        asks an LP for a singular F_x.  (Not asked of the guesses, which sit on a
        branch row beside the point.)"""
        return True

    def off_branch(self, row: dict) -> str:
        """Why the corrected point of a step, recorded as ``row``, is no point of this
        branch (the step fails and is retried shorter), or ''.  None by default;
        :meth:`CycleProblem.off_branch`: an orbit collapsed onto its equilibrium."""
        return ""

    def ended(self, z: np.ndarray, row: dict, options: "ContinuationOptions | None" = None
              ) -> tuple[str, str] | None:
        """(status, message) when the branch ends at the accepted point z (its row), or
        None.  By default 'period_blowup' when a problem with a first period
        ``period0`` records a period past ``options.max_period_ratio`` times it (cycles
        and curves of cycle folds approaching a homoclinic orbit);
        :meth:`CycleProblem.ended` adds homoclinic orbits and Hopf ends."""
        T, T0 = row.get("period") or 0.0, getattr(self, "period0", 0.0) or 0.0
        if options is not None and T0 > 0 and T > options.max_period_ratio * T0:
            return "period_blowup", (
                f"the period grew to {T:.4g} s ({T / T0:.0f} times the first) at "
                f"{self.name} = {z[-1]:.8g}: the cycles approach a homoclinic orbit, "
                "which ends the branch")
        return None


class _DenseLU:
    """A small dense matrix to solve with, with ``solve`` like SuperLU's (LAPACK gesv
    through numpy, which factorises at each solve: at this size that costs less than
    the wrappers of a kept factorisation, and it spares an equilibrium run the import of
    scipy.linalg, about 0.3 s); an exactly singular or non-finite matrix raises
    LinAlgError."""

    def __init__(self, A):
        A = np.asarray(A, dtype=float)
        if not np.all(np.isfinite(A)):
            raise np.linalg.LinAlgError("non-finite matrix")
        self.A = A

    def solve(self, b):
        return np.linalg.solve(self.A, np.asarray(b, dtype=float))


def _dense_fast(f):
    """``f`` (an SX function of one input) with dense outputs, evaluated into buffers
    (:class:`~workbench.cas.FastFunction`: a CasADi call with DM conversions costs
    about as much as the whole Newton step of a small system); False for an MX
    function."""
    import casadi as ca

    from .cas import FastFunction

    if not f.is_a("SXFunction"):
        return False
    z = ca.SX.sym("z", f.sparsity_in(0))
    fast = FastFunction(ca.Function(f.name() + "_dense", [z],
                                    [ca.densify(o) for o in f(z)]))
    fast.shape = (f.size1_out(1), f.size2_out(1))       # of the Jacobian
    return fast


class _CasadiProblem(BranchProblem):
    """A problem whose G and G_z come from one CasADi function ``self._f`` (dense, small
    systems: equilibria and Hopf curves); nothing to update on acceptance.

    The linear algebra is dense (LAPACK on the (n+1) x (n+1) bordered matrix; sparse
    structures cost more than they save at this size), and the last evaluation of
    ``self._f`` is cached, so that the residual, the Jacobian, the eigenvalues and the
    test functions at one point cost one CasADi call."""

    _last: tuple = (None, None, None)
    _fast: Any = None
    _f: Any = None          # the CasADi function z -> (G, G_z), set by the subclass

    def _eval(self, z):
        zl, F, J = self._last
        if zl is None or zl.shape != z.shape or not (zl == z).all():
            if self._fast is None:
                self._fast = _dense_fast(self._f)
            if self._fast is not False:      # into preallocated buffers (workbench.cas)
                F, J = self._fast(z)
                J = J.reshape(self._fast.shape, order="F")
            else:
                out = self._f(z)
                F, J = np.array(out[0], dtype=float).ravel(), np.array(out[1], dtype=float)
            self._last = (np.array(z, dtype=float), F, J)
        return F, J

    def residual(self, z):
        return self._eval(z)[0].copy()

    def jacobian(self, z):
        import scipy.sparse as sp

        return sp.csc_matrix(self._eval(z)[1])

    def bordered(self, z, a, zp, jacobian=True):
        F, J = self._eval(z)
        m = F.size
        H = np.empty(m + 1)
        H[:m] = F
        H[m] = a @ (z - zp)
        if not jacobian:
            return H, None
        A = np.empty((m + 1, z.size))
        A[:m] = J
        A[m] = a
        return H, A

    def correct(self, zp, a, tol, max_iter, hint=None):
        """Full Newton on the bordered system, dense: at this size a factorisation
        costs less than the CasADi evaluation that a chord iteration's extra, linearly
        converging steps would cost (``hint`` is not needed)."""
        from .newton import DenseSolve, newton

        def fj(z, jac=True):
            return self.bordered(z, a, zp, jacobian=jac)

        return newton(fj, zp, DenseSolve(), tol=tol, max_iter=max_iter)

    def tangent_solve(self, z, a):
        lu = _DenseLU(self.bordered(z, a, z)[1])
        rhs = np.zeros(z.size)
        rhs[-1] = 1.0
        return lu.solve(rhs), lu

    def bordered_solve(self, z, a, rhs):
        return _DenseLU(self.bordered(z, a, z)[1]).solve(rhs)

    def accept(self, z):
        pass


class EquilibriumProblem(_CasadiProblem):
    """Equilibria x of ``model`` as the parameter ``name`` varies: G = F(x, lambda)."""

    kind = "equilibrium"
    kinds = ("HB", "LP", "BP")
    tangent_tests = ("LP",)

    def __init__(self, model: Model, name: str, p: Mapping[str, float] | np.ndarray,
                 u: Any = None, param_scale: float = 1.0):
        import casadi as ca

        self.model, self.name = model, name
        self.k = model.parameters.index(name)
        self.pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
        self.u = model.u_vector(u)
        n = model.nx
        z = ca.SX.sym("z", n + 1)
        psym = ca.SX(ca.DM(self.pv))
        psym[self.k] = z[n]
        Fz = model.vector_field(self.u)(z[:n], psym)
        self._f = ca.Function("G", [z], [Fz, ca.jacobian(Fz, z)])
        self.param_scale = param_scale

    def _params(self, lam: float) -> np.ndarray:
        pv = self.pv.copy()
        pv[self.k] = lam
        return pv

    def weights(self, z):
        n = self.model.nx
        s = np.maximum(np.abs(z[:n]), 1.0)
        return np.concatenate([1.0 / (n * s ** 2), [1.0 / self.param_scale ** 2]])

    def record(self, z, lin=None):
        n = self.model.nx
        lam = np.linalg.eigvals(self._eval(z)[1][:, :n])
        sums = [lam[i] + lam[j] for i in range(n) for j in range(i + 1, n)]
        return {self.name: float(z[n]), "x": z[:n].copy(), "eigenvalues": lam,
                "stable": bool(np.all(lam.real < 0)), "n_unstable": int(np.sum(lam.real > 0)),
                "tests": {"HB": float(np.real(np.prod(sums))) if sums else 1.0}}

    def extra_tests(self, z, t):
        """LP: the tangent's parameter component; BP: det [G_z; t^T] (Kuznetsov 2004,
        Sect. 10.2.2; MATCONT's test functions), which changes sign at a simple branch
        point but not at a fold."""
        A = np.vstack([self._eval(z)[1], t[None, :]])
        return {"LP": float(t[-1]), "BP": float(np.linalg.det(A))}

    def snapshot(self, z):
        return BranchPoint("equilibrium", z.copy(), self.model, self.name,
                           self._params(z[-1]), self.u.copy())

    def describe(self, kind, z, row):
        """At an HB point: the Hopf point refined on its defining system with this
        branch's own parameter vector (:func:`workbench.stability.refine_hopf`): omega,
        the period, l1 in both conventions, the criticality, and ``hopf`` (the
        :class:`~workbench.stability.HopfPoint`, which starts cycles).  A refinement
        that fails leaves a ``hopf_error`` note instead."""
        if kind != "HB":
            return {}
        from .stability import refine_hopf

        try:
            hp = refine_hopf(self.model, self.k, float(z[-1]), self._params(z[-1]),
                             z[:-1].copy(), self.u)
        except Exception as exc:     # noqa: BLE001 - FAILURES only
            if not _failure(exc):
                raise
            return {"hopf_error": _describe(exc)}
        if hp is None:
            return {"hopf_error": "a neutral saddle (real eigenvalues), not a Hopf point"}
        return dict(hp.summary(), hopf=hp)

    def confirm(self, kind, row):
        lam = row["eigenvalues"]
        if kind == "HB":
            # exclude neutral saddles: the pair whose sum vanishes (the factor of the
            # test prod (lam_i + lam_j) that changed sign) must be a complex pair on the
            # axis.  Looking at the eigenvalue nearest the axis instead took a neutral
            # saddle (real +-0.88) next to an unrelated pair 0.55 +- 1.40 i for a Hopf
            # point (two coupled Brusselators), and its refinement converged to another
            # Hopf point of the branch
            n = len(lam)
            if n < 2:
                return False
            i, j = min(((i, j) for i in range(n) for j in range(i + 1, n)),
                       key=lambda ij: abs(lam[ij[0]] + lam[ij[1]]))
            return abs(lam[i].imag) > 1e-8 and abs(lam[j].imag) > 1e-8
        return True

    def located_ok(self, kind, row):
        """A located LP is a fold only where F_x is singular there (its tangent has no
        parameter component), to the location's accuracy: sigma_min(F_x) ~ 1e-12
        |[F_x | F_p]| at a located fold.  Where the bracket closed on a jump instead (two
        coupled enzyme cells: the correctors inside a step across a pitchfork converged
        onto the symmetric branch for part of it), the "fold" had sigma_min(F_x) = 7e-7
        to 2e-2 of it and the tangent's parameter component 1e-3 to 0.2."""
        if kind != "LP":
            return True
        G = self._eval(np.concatenate([np.asarray(row["x"], float), [row[self.name]]]))[1]
        low = np.linalg.svd(G[:, :-1], compute_uv=False)[-1]
        return bool(low <= 1e-8 * np.linalg.norm(G, 2))


class CycleProblem(BranchProblem):
    """Periodic orbits of ``model`` as ``name`` varies, by collocation (module notes).

    Every row carries its own accuracy: ``trivial_error`` (|mu_triv - 1|), ``mesh_error``
    (:func:`workbench.collocation.mesh_error`) and ``accurate`` (both, and the
    multipliers' range, within the tolerances of
    :class:`~workbench.collocation.CollocationOptions`); test functions are compared
    only between accurate rows (:meth:`comparable`).  The mesh is equidistributed every
    ``adapt_every`` steps (default ``opts.adapt_every``) and grows where the error
    estimate stays above ``opts.mesh_tol`` (:meth:`remesh`).

    Test functions: LPC the tangent's parameter component; BPC the sign of
    det [G_z; t^T] of the bordered collocation Jacobian (AUTO's and MATCONT's branch
    point test, which does not vanish at a fold), scaled by the bordering value
    1 / (1 + |c^T [G_z; t^T]^-1 c|) so that it is continuous with a simple zero; PD
    prod (mu_i + 1) / (1 + |mu_i|) and NS prod_{i<j} (mu_i mu_j - 1) / (1 + |mu_i mu_j|)
    over the non-trivial multipliers (each factor bounded, so no product overflows).  A
    located PD is confirmed by a real multiplier at -1, a BPC and an LPC by a second
    multiplier at +1 (:meth:`confirm`).
    """

    kind = "cycle"
    kinds = ("LPC", "BPC", "PD", "NS")
    tangent_tests = ("LPC",)
    noisy_tests = ("BPC", "PD", "NS")

    def __init__(self, model: Model, name: str, p: Mapping[str, float] | np.ndarray,
                 w0: np.ndarray, mesh: np.ndarray, opts: col.CollocationOptions,
                 u: Any = None, param_scale: float = 1.0, record_states: tuple = (),
                 adapt_every: int | None = None):
        self.model, self.name = model, name
        self.k = model.parameters.index(name)
        self.pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
        self.u = model.u_vector(u)
        self.opts = opts
        self.sys = col.system(model, opts.ntst, opts.degree, self.u)
        self.mesh = np.asarray(mesh, dtype=float)
        self.h = np.diff(self.mesh)
        self.param_scale = param_scale
        self.record_states = record_states or tuple(range(model.nx))
        self.adapt_every = opts.adapt_every if adapt_every is None else adapt_every
        self.ntst_max = max(opts.ntst_max, opts.ntst)
        #: the period the homoclinic test compares with (the Hopf period from a Hopf point)
        self.period0 = float(w0[-1])
        #: the sign of the BPC test's ordering constant, carried across mesh changes
        self.bpc_flip = 1.0
        self.amplitude_max = 0.0
        self._last_amplitude = np.inf
        #: a family of doubled cycles (started at a PD point, :func:`switch_at`): it ends
        #: where it shrinks onto the double cover of its parent ('pd_end', :meth:`ended`)
        self.doubled = False
        self.shift_max = 0.0
        self._last_shift = np.inf
        self._rec_lin: col.Linearisation | None = None
        self._indicator: tuple = (None, None, None)
        self.set_reference(np.concatenate([w0, [self.pv[self.k]]]))

    def params(self, lam: float) -> np.ndarray:
        pv = self.pv.copy()
        pv[self.k] = lam
        return pv

    def set_reference(self, z: np.ndarray) -> None:
        w, lam = z[:-1], z[-1]
        self.xref, self.fref = self.sys.reference(w, self.params(lam), self.h)
        self.scale, self.Tscale = col.orbit_scales(self.sys, w)

    def _lin(self, z, a, zp) -> col.Linearisation:
        return self.sys.linearise(z, self.pv, self.h, self.xref, self.fref, a, zp, self.k)

    def residual(self, z):
        r = self._lin(z, np.zeros_like(z), z).residual
        assert r is not None                  # set by linearise
        return r[:-1]

    def correct(self, zp, a, tol, max_iter, hint=None):
        """Good Broyden from zp on ``hint`` (the linearisation at the previous point)
        or on the linearisation at zp (:meth:`Collocation.newton`)."""
        return self.sys.newton(zp, self.pv, self.h, self.xref, self.fref, a, zp, self.k, tol,
                               max_iter, hint, quasi=True)

    def tangent_solve(self, z, a):
        lin = self._lin(z, a, z)
        rhs = np.zeros(z.size)
        rhs[-1] = 1.0
        return lin.solve(rhs), lin

    def bordered_solve(self, z, a, rhs):
        return self._lin(z, a, z).solve(rhs)

    def residual_floor(self, z, a, zp):
        """The collocation residual's rounding bound (:meth:`Collocation.rounding_floor`)."""
        return self.sys.rounding_floor(z, self.pv, self.h, self.xref, self.fref, a, zp,
                                       self.k)

    def weights(self, z):
        N, d, _n = self.sys.N, self.sys.d, self.sys.n
        wx = np.tile(1.0 / (self.scale ** 2), N * (d + 1)) / (N * (d + 1))
        return np.concatenate([wx, [1.0 / self.Tscale ** 2, 1.0 / self.param_scale ** 2]])

    def accept(self, z):
        self.set_reference(z)

    def remesh(self, z: np.ndarray, t: np.ndarray, step: int):
        """Every ``adapt_every`` steps: equidistribute the mesh (AUTO's adaptation), and
        where the error estimate on the equidistributed mesh still exceeds
        ``opts.mesh_tol``, grow the number of intervals (by the factor the O(h^(d+1))
        estimate asks for, at least 3/2, up to ``ntst_max``); regrid z and t."""
        if not self.adapt_every or step % self.adapt_every:
            return z, t, False
        old_sys, old_mesh = self.sys, self.mesh
        before = self._bpc_sign(z, t)
        zi, mi, ind = self._indicator
        ind = ind if zi is z and mi is old_mesh else None    # record()'s, at this point
        new = col.equidistribute(old_sys, z[:-1], old_mesh, ind=ind)
        sysn = old_sys
        err = col.mesh_error(old_sys, col.regrid(old_sys, z[:-1], old_mesh, old_sys, new), new)
        N, d = old_sys.N, old_sys.d
        if err > self.opts.mesh_tol and N < self.ntst_max:
            grow = max(1.5, 1.1 * (err / self.opts.mesh_tol) ** (1.0 / (d + 1)))
            N2 = int(min(self.ntst_max, np.ceil(grow * N)))
            new = col.equidistribute(old_sys, z[:-1], old_mesh, N2, ind=ind)
            sysn = col.system(self.model, N2, d, self.u)
            self.opts = self.opts.replace(ntst=N2)
        zn = np.concatenate([col.regrid(old_sys, z[:-1], old_mesh, sysn, new), z[-1:]])
        tn = np.concatenate([col.regrid(old_sys, t[:-1], old_mesh, sysn, new), t[-1:]])
        self.sys, self.mesh, self.h = sysn, new, np.diff(new)
        self.set_reference(zn)
        after = self._bpc_sign(zn, tn)
        if before and after:    # the same orbit: the BPC test keeps its sign
            self.bpc_flip *= before * after
        return zn, tn, True

    def _bpc_sign(self, z, t) -> float:
        """bpc_flip times sign det [G_z; (W t)^T] at z (the phase row of the present
        reference): from record()'s linearisation at z where there is one (its phase and
        border rows replaced, :meth:`~workbench.collocation.RowUpdate.det_sign`: a 2 x 2
        determinant instead of a new factorisation), else a new linearisation."""
        try:
            a = self.weights(z) * t
            lin = self._rec_lin
            if lin is not None and lin.at is z and lin.sys is self.sys and np.any(lin.a):
                return self.bpc_flip * lin.updated(
                    self.sys._phase_weights(self.h, self.fref), a).det_sign()
            return self.bpc_flip * self._lin(z, a, z).det_sign()
        except (ZeroDivisionError, np.linalg.LinAlgError, RuntimeError):
            return 0.0

    def extra_tests(self, z, t):
        """LPC: the tangent's parameter component; BPC: sign det [G_z; (W t)^T] times
        1 / (1 + |c^T [G_z; (W t)^T]^-1 c|) (class notes), on the corrector's last
        linearisation at z when :meth:`record` kept it (its border row is the step's
        tangent, as good as t for a sign)."""
        lin = self._rec_lin
        if lin is None or lin.at is not z or not np.any(lin.a):
            lin = self._lin(z, self.weights(z) * t, z)
        try:
            sign = lin.det_sign()
            c = _probe(z.size)
            q = float(c @ lin.solve(c))
            bpc = self.bpc_flip * sign / (1.0 + abs(q)) if np.isfinite(q) else 0.0
        except (ZeroDivisionError, np.linalg.LinAlgError, RuntimeError):
            bpc = 0.0
        return {"LPC": float(t[-1]), "BPC": float(bpc)}

    def tangent_at(self, z, t_old, W, rep):
        """Reuse the corrector's last condensed linearisation (its border row is
        (W t_old)^T, as in :func:`tangent`): one back-substitution instead of a new
        linearisation; exact to the corrector's last step, ample for a sign test."""
        if not isinstance(rep.lu, col.Linearisation):
            return tangent(self, z, t_old, W)
        return _unit_like(rep.lu.last_column(), t_old, W)

    def snapshot(self, z):
        return BranchPoint("cycle", z.copy(), self.model, self.name, self.params(z[-1]),
                           self.u.copy(), self.mesh.copy(), self.opts)

    def orbit(self, z, lin=None) -> col.OrbitResult:
        if lin is None:
            lin = self._lin(z, np.zeros_like(z), z)
        rep = col.NewtonReport(True, 0, np.nan, z[:-1], lin)
        return col.finish(self.sys, rep, self.params(z[-1]), self.mesh,
                          self.opts.replace(recheck=False))

    def record(self, z, lin=None):
        if lin is None or getattr(lin, "at", None) is not z:
            lin = self._lin(z, np.zeros_like(z), z)
        self._rec_lin = lin if isinstance(lin, col.Linearisation) else None
        M = lin.monodromy()
        multipliers, triv, stable = col.floquet(M)
        mu = col.nontrivial(multipliers)
        # the scale of the multipliers' errors: |M| >= max |mu|, and far larger where the
        # orbit lingers near a saddle (a non-normal M of eigenvalues 1 and ~0)
        big = max(1.0, float(np.linalg.norm(M, 2))) if np.all(np.isfinite(M)) else np.inf
        ind = col.error_estimate(self.sys, z[:-1], self.mesh)[0]
        self._indicator = (z, self.mesh, ind)        # for remesh() at the same point
        merr = col.mesh_error(self.sys, z[:-1], self.mesh, ind)
        o = self.opts
        resolved = bool(merr <= o.accuracy_mesh_tol)
        accurate = bool(resolved and np.isfinite(big)
                        and _trivial_accuracy(multipliers) <= o.trivial_tol
                        and big <= o.monodromy_max)
        lo, hi = self.sys.extrema(z[:-1], self.mesh)
        real = mu[np.abs(mu.imag) <= 1e-8 * np.maximum(1.0, np.abs(mu))].real
        pd = np.prod((mu + 1) / (1 + np.abs(mu))) if mu.size else 1.0
        pairs = [(mu[i] * mu[j] - 1) / (1 + abs(mu[i] * mu[j])) for i in range(len(mu))
                 for j in range(i + 1, len(mu))]
        row = {self.name: float(z[-1]), "period": float(z[-2]), "multipliers": multipliers,
               "stable": stable, "n_unstable": int(np.sum(np.abs(mu) > 1)),
               "trivial_error": triv, "mesh_error": float(merr), "resolved": resolved,
               "accurate": accurate,
               "monodromy_norm": big,
               "ntst": self.sys.N,
               "mu_plus": float(real[np.argmin(np.abs(real - 1))]) if real.size else None,
               "mu_minus": float(real[np.argmin(np.abs(real + 1))]) if real.size else None,
               "tests": {"PD": float(np.real(pd)),
                         "NS": float(np.real(np.prod(pairs))) if pairs else 1.0}}
        for i in self.record_states:
            s = self.model.states[i]
            row[f"{s}_max"], row[f"{s}_min"] = float(hi[i]), float(lo[i])
        return row

    def comparable(self, row: dict, kind: Any = None) -> bool:
        """Test functions are compared only between rows accurate enough for them: the
        fold's (LPC: the tangent's parameter component) needs the orbit resolved on its
        mesh (``resolved``); the multiplier tests (BPC, PD, NS) need the multipliers
        too (``accurate``: the trivial one at 1, |M| bounded).  Along a canard
        explosion |M| reaches 1e8 and more while the orbits stay resolved: its fold of
        cycles is found, no multiplier event is."""
        if kind in self.tangent_tests:
            return bool(row.get("resolved", row.get("accurate", True)))
        return bool(row.get("accurate", True))

    def confirm(self, kind, row):
        """A located point counts when its orbit is accurate and the crossing multiplier
        is where the bifurcation puts it: PD a real multiplier at -1, BPC and LPC a
        second multiplier at +1 (besides the trivial one; at a fold it is a Jordan pair,
        split by the square root of the location error), NS a complex pair on |mu| = 1."""
        if self._past_homoclinic(row):
            # located on an orbit beyond the family's homoclinic end (the step that ends
            # it): there the parameter has converged to the homoclinic value to rounding
            # and the tangent's turns are noise (Wilson-Cowan: an "LPC" 1e-8 from its
            # neighbours at 10.3 times the first period, |M| = 3e14)
            return False
        if not row.get("accurate", True):
            # an LPC located on a resolved orbit whose multipliers cannot be trusted (a
            # canard, |M| >> 1): the fold is the tangent's turn; the multipliers can
            # neither confirm nor refute it, but a Hopf point can
            return bool(kind == "LPC" and row.get("resolved") and not self._hopf_like(row))
        mu = col.nontrivial(row["multipliers"])
        if kind == "NS":
            on = [m for m in mu if abs(abs(m) - 1) < 1e-4 and abs(m.imag) > 1e-6]
            return bool(on)
        if not mu.size:
            return False
        if kind == "PD":
            return bool(np.min(np.abs(mu + 1)) < 1e-3)
        if kind in ("BPC", "LPC"):
            # at a Hopf point the pair exp(+-i omega T) = 1 is double too: a family
            # that turns there (it reached the Hopf point) has no fold of cycles
            return bool((np.min(np.abs(mu - 1)) < (1e-3 if kind == "BPC" else 1e-2)
                         or (kind == "LPC" and _jordan_pair_at_one(row["multipliers"])))
                        and not self._hopf_like(row))
        return True

    def ended(self, z, row, options=None):
        """The end of a family (contract of :meth:`BranchProblem.ended`).

        'period_blowup' when the period exceeds ``options.max_period_ratio`` times the
        first (as before); 'homoclinic' when the period has grown past ten times the
        first with |M| above ``opts.monodromy_max``, or past twice the first with the
        mesh error estimate above 100 ``opts.accuracy_mesh_tol`` (the orbit spends ever
        longer near a saddle: a homoclinic orbit ends the family, as in AUTO and
        MATCONT); 'hopf_end' when the
        amplitude has shrunk onto an equilibrium with a pair +-i omega, 2 pi / omega the
        period (another Hopf point: :meth:`_hopf_like`, at an amplitude below 5 % of the
        family's largest and shrinking)."""
        end = super().ended(z, row, options)
        if end is not None:
            return end
        T = row.get("period") or 0.0
        ratio = T / self.period0 if self.period0 > 0 else 0.0
        lam = f"{self.name} = {z[-1]:.8g}"
        # (a lost trivial multiplier alone is no end: canards lose it too, and their
        # family goes on to the other Hopf point)
        big = row["monodromy_norm"]
        # (|M| alone is no end either: along a canard explosion |M| passes 1e8 at three
        # times the first period, and the family goes on through its fold of cycles to
        # the relaxation oscillation; near a homoclinic orbit the period keeps growing)
        if self._past_homoclinic(row):
            why = (f"the monodromy matrix reached |M| = {big:.2g}"
                   if big > self.opts.monodromy_max
                   else f"the mesh error estimate reached {row['mesh_error']:.2g}")
            return "homoclinic", (
                f"the period grew to {T:.6g} ({ratio:.3g} times the first) and {why} at "
                f"{lam}: the cycles approach a homoclinic orbit, which ends the family")
        if self.doubled:
            end = self._pd_end(z, lam)
            if end is not None:
                return end
        amp = self._amplitude(row)
        shrinking = amp < self._last_amplitude
        self._last_amplitude = amp
        self.amplitude_max = max(self.amplitude_max, amp)
        if shrinking and self._hopf_like(row):
            return "hopf_end", (
                f"the amplitude shrank to {amp:.2g} ({amp / self.amplitude_max:.1g} of "
                f"the largest) at {lam}, with T = {T:.6g} near 2 pi / omega of the "
                "equilibrium there: the family ends at a Hopf point")
        return None

    def _past_homoclinic(self, row) -> bool:
        """The homoclinic end of :meth:`ended`: the period past ten times the first with
        |M| above ``opts.monodromy_max``, or past twice the first with the mesh error
        estimate above 100 ``opts.accuracy_mesh_tol``."""
        T = row.get("period") or 0.0
        ratio = T / self.period0 if self.period0 > 0 else 0.0
        big = row.get("monodromy_norm") or 0.0
        return bool((ratio > 10 and big > self.opts.monodromy_max) or (
            ratio > 2 and (row.get("mesh_error") or 0.0) > 100 * self.opts.accuracy_mesh_tol))

    def off_branch(self, row: dict) -> str:
        """'' unless the orbit's amplitude has collapsed below 1e-6 of the family's
        largest: a constant solution, the equilibrium, which solves the periodic problem
        for every period (the corrector fell onto it from a step that passed the family's
        Hopf end: AUTO's abc, from D = 0.25973 next to HB3 at 0.25996 onto the
        equilibrium at D = 0.2588139, whose period then grew to 286 at constant D).  The
        step is retried shorter and the family ends at the Hopf point ('hopf_end')."""
        amp = self._amplitude(row)
        if self.amplitude_max > 0 and amp <= 1e-6 * self.amplitude_max:
            return (f"the orbit collapsed onto the equilibrium (amplitude {amp:.1g}, "
                    f"{amp / self.amplitude_max:.1g} of the largest)")
        return ""

    def _pd_end(self, z: np.ndarray, lam: str) -> tuple[str, str] | None:
        """'pd_end' where a doubled family shrinks onto the double cover of its parent:
        the largest |x(tau + 1/2) - x(tau)| over the mesh points, relative to each
        state's range, falls below 5 % of its largest along the family while shrinking
        (the family has reached another PD point of its parent, where it meets the
        double cover at a pitchfork of the doubled-period problem; followed on, it turns
        there and retraces itself)."""
        w = z[:-1]
        tau = self.mesh[:-1]
        a = self.sys.evaluate(w, self.mesh, tau)
        b = self.sys.evaluate(w, self.mesh, tau + 0.5)
        size = np.maximum(np.ptp(a, axis=0), 1e-12)
        d = float(np.max(np.abs(a - b) / size))
        shrinking = d < self._last_shift
        self._last_shift = d
        self.shift_max = max(self.shift_max, d)
        if shrinking and d < 0.05 * self.shift_max:
            return "pd_end", (
                f"the doubled cycles shrank onto the double cover of their parent at {lam} "
                f"(x(t + T/2) - x(t) down to {d:.2g} of the orbit's size, "
                f"{d / self.shift_max:.1g} of its largest): the family ends at a period "
                "doubling of its parent")
        return None

    def _amplitude(self, row) -> float:
        return max(row[f"{s}_max"] - row[f"{s}_min"] for s in
                   (self.model.states[i] for i in self.record_states))

    def _hopf_like(self, row) -> bool:
        """A small orbit (amplitude below 5 % of the family's largest) around an
        equilibrium with a pair +-i omega near the axis, 2 pi / omega within 2 % of its
        period: the family is at a Hopf point (its end, or its start)."""
        amp = self._amplitude(row)
        if not amp < 0.05 * self.amplitude_max:
            return False
        xm = np.array([(row.get(f"{s}_max", np.nan) + row.get(f"{s}_min", np.nan)) / 2
                       for s in self.model.states])
        if not np.all(np.isfinite(xm)):
            return False
        try:
            ev = np.linalg.eigvals(jacobian(self.model, xm, self.params(row[self.name]),
                                            self.u))
        except (np.linalg.LinAlgError, RuntimeError, ValueError):
            return False
        T = row["period"]
        om = np.abs(ev.imag)
        if not np.any(om > 0):
            return False
        j = int(np.argmin(np.abs(2 * np.pi / np.maximum(om, 1e-300) - T)))
        return bool(om[j] > 0 and abs(2 * np.pi / om[j] / T - 1) < 0.02
                    and abs(ev[j].real) < 0.05 * om[j])


def _trivial_accuracy(mu: np.ndarray) -> float:
    """The error of the trivial multiplier: |mu_a - 1| for the multiplier nearest 1, or,
    where a second one mu_b is close (at a fold or branch point of cycles the pair is a
    double eigenvalue, split by rounding or by the distance to the point like the
    square root of it), the error of their mean |(mu_a + mu_b) / 2 - 1|, which a
    double eigenvalue keeps to first order."""
    if not mu.size:
        return np.inf
    d = np.abs(mu - 1)
    o = np.argsort(d)
    if mu.size < 2:
        return float(d[o[0]])
    return float(min(d[o[0]], abs(mu[o[0]] + mu[o[1]] - 2) / 2))


def _jordan_pair_at_one(mu: np.ndarray, mean_tol: float = 1e-3,
                        split_max: float = 0.1) -> bool:
    """Whether the two multipliers nearest 1 are the Jordan pair of a fold of cycles.

    At a fold the trivial multiplier and the crossing one form a Jordan block at 1; a
    location error delta in the arclength splits them like 1 +- sqrt(c delta), and c is
    large where the crossing multiplier sweeps fast (a spike orbit whose second
    multiplier falls from 1e4 to 1 over a few steps: at Hodgkin-Huxley's fold near
    I = 6.2603 the located orbit has the pair 0.9896, 1.0105).  The pair's mean
    stays at 1 to first order, so the pair is accepted when its mean is within
    ``mean_tol`` of 1 and its split below ``split_max``."""
    if mu.size < 2:
        return False
    a, b = mu[np.argsort(np.abs(mu - 1))[:2]]
    return bool(abs((a + b) / 2 - 1) < mean_tol and abs(a - b) < split_max)


@lru_cache(maxsize=8)
def _probe(size: int) -> np.ndarray:
    """A fixed unit vector of the given size (the bordering vector of the BPC test)."""
    v = np.random.default_rng(12345).standard_normal(size)
    return v / np.linalg.norm(v)


class HopfCurveProblem(_CasadiProblem):
    """A curve of Hopf points in two parameters (``names`` = (a, b); ``b`` is the one the
    options' bounds apply to).

    Unknowns z = (x, v_re, v_im, omega, a, b); equations F(x) = 0, J v = i omega v
    (real and imaginary parts), <c, v_re> = 1, <c, v_im> = 0 with c the first
    eigenvector (Kuznetsov 2004, Sect. 10.2.3, the standard augmented system).  The
    test functions along the curve find the codimension-two points: GH (generalised
    Hopf, l1 = 0), BT (Bogdanov-Takens, omega = 0) and ZH (zero-Hopf, a real eigenvalue
    through 0).  ``bounds_a`` ends the curve when ``a`` leaves it."""

    kind = "hopf_curve"
    kinds = ("GH", "BT", "ZH")
    tangent_tests = ()

    def __init__(self, model: Model, names: tuple[str, str], p: np.ndarray, c: np.ndarray,
                 u: Any = None, bounds_a: tuple[float, float] = (-np.inf, np.inf),
                 param_scale: float = 1.0):
        import casadi as ca

        self.model, self.names = model, tuple(names)
        self.name = self.names[1]
        self.ka, self.kb = (model.parameters.index(n) for n in self.names)
        self.pv = np.asarray(p, dtype=float).copy()
        self.u = model.u_vector(u)
        self.bounds_a = bounds_a
        self.param_scale = param_scale
        self.omega_sign = 1.0
        n = model.nx
        z = ca.SX.sym("z", 3 * n + 3)
        x, vr, vi, om = z[:n], z[n:2 * n], z[2 * n:3 * n], z[3 * n]
        psym = ca.SX(ca.DM(self.pv))
        psym[self.ka], psym[self.kb] = z[3 * n + 1], z[3 * n + 2]
        F = model.vector_field(self.u)(x, psym)
        J = ca.jacobian(F, x)
        cc = ca.DM(np.asarray(c, dtype=float))
        G = ca.vertcat(F, ca.mtimes(J, vr) + om * vi, ca.mtimes(J, vi) - om * vr,
                       ca.dot(cc, vr) - 1, ca.dot(cc, vi))
        self._f = ca.Function("HBcurve", [z], [G, ca.jacobian(G, z)])

    def params(self, z: np.ndarray) -> np.ndarray:
        pv = self.pv.copy()
        pv[self.ka], pv[self.kb] = z[-2], z[-1]
        return pv

    def weights(self, z):
        n = self.model.nx
        s = np.maximum(np.abs(z[:n]), 1.0)
        return np.concatenate([1.0 / (n * s ** 2), np.full(2 * n, 1e-3 / n), [1e-3, 1.0,
                               1.0 / self.param_scale ** 2]])

    def inside(self, z) -> bool:
        n = self.model.nx
        return bool(self.bounds_a[0] <= z[-2] <= self.bounds_a[1]
                    and z[3 * n] * self.omega_sign > 0)

    def exit_message(self, z) -> str:
        if z[3 * self.model.nx] * self.omega_sign <= 0:
            return ("omega reached 0: the Hopf curve ends at a Bogdanov-Takens point (a "
                    "neutral saddle beyond it)")
        return super().exit_message(z)

    def record(self, z, lin=None):
        n = self.model.nx
        x, om = z[:n], float(z[3 * n])
        pv = self.params(z)
        lam = np.linalg.eigvals(jacobian(self.model, x, pv, self.u))
        others = np.delete(lam, np.argsort(np.abs(lam - 1j * om))[:1])
        others = np.delete(others, np.argsort(np.abs(others + 1j * om))[:1])
        l1 = first_lyapunov(self.model, x, pv, self.u)["l1_kuznetsov"] if abs(om) > 1e-8 \
            else float("nan")
        return {self.names[0]: float(z[-2]), self.names[1]: float(z[-1]), "omega": om,
                "x": x.copy(), "eigenvalues": lam, "l1_kuznetsov": float(l1),
                "tests": {"GH": float(l1) if np.isfinite(l1) else 0.0, "BT": om,
                          "ZH": float(np.real(np.prod(others))) if others.size else 1.0}}

    def snapshot(self, z):
        return BranchPoint("hopf_curve", z.copy(), self.model, self.name, self.params(z),
                           self.u.copy())


def hopf_curve_branch(model: Model, hopf: HopfPoint, other: str, pv: np.ndarray, *,
                      bounds: tuple[float, float] = (-np.inf, np.inf),
                      options: ContinuationOptions | None = None, direction: int = 1,
                      u: Any = None, progress=None) -> BranchResult:
    """Continue a Hopf point in two parameters: ``hopf.parameter`` and ``other``.

    The algorithm under :func:`workbench.hopf_curve` (the public call, which checks its
    input).  ``pv`` is the full parameter vector the curve starts at (its entry of
    ``hopf.parameter`` is set to ``hopf.value``; nothing else is replaced).  The curve
    is parametrised by arclength; ``options.p_min``/``p_max`` bound ``other`` and
    ``bounds`` bound ``hopf.parameter``.  Rows hold both parameters, omega, the
    equilibrium, the eigenvalues and l1 (Kuznetsov); GH, BT and ZH points are located
    (see :class:`HopfCurveProblem`).  Row ``i`` of the result is a Hopf point of the
    model at ``(rows[i][hopf.parameter], rows[i][other])``."""
    opts = options or ContinuationOptions()
    pv = np.asarray(pv, dtype=float).copy()
    ka = model.parameters.index(hopf.parameter)
    kb = model.parameters.index(other)
    pv[ka] = hopf.value
    q = np.asarray(hopf.q, dtype=complex)
    q = q / q[np.argmax(np.abs(q))]            # real and large in one component
    c = np.real(q) / np.dot(np.real(q), np.real(q))
    prob = HopfCurveProblem(model, (hopf.parameter, other), pv, c, u, bounds,
                            opts.scale())
    z0 = np.concatenate([hopf.x, np.real(q), np.imag(q), [hopf.omega, hopf.value,
                                                            pv[kb]]])
    rep = prob.correct(z0, np.eye(z0.size)[-1], opts.tol, opts.max_newton)
    if not rep.converged:
        raise bad("hopf", hopf.value, "a Hopf point the augmented system converges from")
    z0 = rep.w
    prob.omega_sign = float(np.sign(z0[3 * model.nx]) or 1.0)
    t0 = np.zeros_like(z0)
    t0[-1] = float(direction)
    t0 = tangent(prob, z0, t0, prob.weights(z0))
    return continue_branch(prob, z0, t0, opts, progress)


# ----------------------------------------------------------------------- the driver
def _corrector(problem: BranchProblem, zp: np.ndarray, t: np.ndarray, W: np.ndarray,
               opts: ContinuationOptions, lu=None, floor: bool = False) -> col.NewtonReport:
    """Newton on G(z) = 0, (W t)^T (z - zp) = 0 (``lu``: a factorisation to reuse).

    Never raises on a failed evaluation (:data:`workbench.newton.FAILURES`: an exception
    of the model's right-hand side, a singular factorisation): that, and a non-finite
    solution, is an unconverged report with the reason in ``failure``.

    With ``floor`` (the steps of a branch and the location of special points), an
    iteration that ends above ``tol`` but with its best residual within the residual's
    own rounding bound (:meth:`BranchProblem.residual_floor`) has converged as far as
    the arithmetic allows, and counts as converged.  On a model in units of 1e4 (the
    Brusselator with X = 1e4 x) that bound is ~1e-8 and the cycles' steps stalled at
    3.3e-10 against tol = 1e-10 until every step failed (step_failed at b = 3.534); the
    steps use the bound too since.  Next to a branch point of cycles, where the
    bordered matrix is nearly singular, the residual of a large-scaled model stalls
    there (a state of order 10^3 on the orbit: a bound of 1e-10 on the phase row
    against tol = 1e-10), and whether the tolerance is met was a matter of rounding (a
    BPC next to a fold of cycles was located on one algebra and lost on the other).
    Only iterations that would have failed are affected."""
    try:
        rep = problem.correct(zp, W * t, opts.tol, opts.max_newton, lu)
    except Exception as exc:     # noqa: BLE001 - FAILURES only, bad input re-raised
        if not _failure(exc):
            raise
        return col.NewtonReport(False, 0, np.inf, np.array(zp, dtype=float),
                                failure=_describe(exc))
    if rep.converged and not np.all(np.isfinite(rep.w)):
        rep.converged, rep.failure = False, "non-finite solution"
    elif floor and not rep.converged and np.all(np.isfinite(rep.w)) \
            and np.isfinite(rep.residual):
        bound, why = _attempt(problem.residual_floor, rep.w, W * t, zp)
        if not why and rep.residual <= bound:
            rep.converged, rep.failure = True, ""
    return rep


def tangent(problem: BranchProblem, z: np.ndarray, t_old: np.ndarray,
            W: np.ndarray, with_lu: bool = False):
    """Tangent at z oriented like ``t_old`` and normalised in the W-norm.

    Solves [G_z; (W t_old)^T] t = e_last.  With ``with_lu`` also returns the
    factorisation, which is the chord matrix of the next corrector."""
    t, lu = problem.tangent_solve(z, W * t_old)
    t = _unit_like(t, t_old, W)
    return (t, lu) if with_lu else t


def _unit_like(t: np.ndarray, t_old: np.ndarray, W: np.ndarray) -> np.ndarray:
    """``t`` normalised in the W-norm and oriented like ``t_old``."""
    t = t / np.sqrt(np.sum(W * t * t))
    return t if np.sum(W * t * t_old) >= 0 else -t


def _signs_changed(a: dict, b: dict) -> list[str]:
    return [k for k in a if k in b and np.sign(a[k]) * np.sign(b[k]) < 0]


@single_threaded    # one BLAS thread: long vectors, small blocks (workbench.blas)
def continue_branch(problem: BranchProblem, z0: np.ndarray, t0: np.ndarray,
                    options: ContinuationOptions | None = None, progress=None,
                    first_row: dict | None = None) -> BranchResult:
    """Continue a branch from (z0, t0) with pseudo-arclength (module notes).

    Returns a :class:`BranchResult` whose status is 'success' when the branch reached a
    parameter bound (or left the problem's region), 'max_steps' when it ran out of steps
    first, 'time_limit' when it ran past ``options.max_time`` seconds, 'period_blowup'
    when a cycle's period grew past ``max_period_ratio`` times the first, a status of
    the problem's :meth:`BranchProblem.ended` hook (for cycles also 'homoclinic' and
    'hopf_end'), and 'step_failed' when every step
    down to ds_min failed.  A step fails, and is retried at a smaller ds, when its
    corrector does not converge (a diverging or non-finite iterate, a singular
    factorisation, an exception raised by the model's right-hand side), when it jumps
    away from its predictor, or when the new point cannot be recorded.  In every case
    the points and special points computed so far are kept; nothing is raised but bad
    input.
    """
    opts = options or ContinuationOptions()
    say = progress or (lambda m: None)
    z = np.array(z0, dtype=float)
    W = problem.weights(z)
    t = np.array(t0, dtype=float) / np.sqrt(np.sum(W * np.asarray(t0) ** 2))
    rows: list[dict] = []
    points: list = []
    specials: list = []
    notes: list[str] = []
    guesses_kept: list = []

    def wnorm(v):
        return float(np.sqrt(np.sum(W * v * v)))

    z_first, W_first, travelled = z.copy(), W.copy(), 0.0

    # a user point on a parameter bound is the BOUND point that ends the branch there
    # (landed on to 4e-16 relative, either side: a USER twin would be one point twice)
    user_values = [float(v) for v in opts.stops if not any(
        np.isfinite(b) and abs(v - b) <= 1e-15 * max(1.0, abs(b))
        for b in (opts.p_min, opts.p_max))]

    def tests(zz, tt, rec):
        rec["tests"].update(problem.extra_tests(zz, tt))
        rec["tests"].update({("USER", v): zz[-1] - v for v in user_values})
        return rec

    def add(rec, zz, kind=None, note="", tt=None):
        rows.append(rec)
        points.append(None if zz is None else problem.snapshot(zz))
        if kind:
            data = {} if tt is None else {"tangent": tt.copy()}
            if zz is not None:
                data.update(problem.describe(kind, zz, rec))
            specials.append(_special(kind, len(rows) - 1, rec[problem.name], note,
                                     data=data, point=points[-1], row=rec))

    def result(status, msg):
        if guesses_kept:
            msg += (f"; {len(guesses_kept)} special point(s) bracketed but not located, "
                    "kept as guesses (BranchResult.guesses), not reported")
        if notes:
            msg += "; " + "; ".join(notes)
        return BranchResult(status=Status.of(status), message=msg, options=opts,
                            kind=problem.kind, parameter=problem.name, rows=rows,
                            special_points=specials, points=points, problem=problem,
                            guesses=guesses_kept)

    if first_row is not None:
        add(first_row, None, first_row.get("special"), first_row.get("note", ""))
    try:
        problem.accept(z)
        add(dict(tests(z, t, problem.record(z)), step=0, ds=None, newton=None), z)
    except Exception as exc:     # noqa: BLE001 - FAILURES only, bad input re-raised
        if not _failure(exc):
            raise
        return result(Status.START_FAILED, f"the first point ({problem.name} = "
                      f"{z[-1]:.8g}) could not be evaluated: {_describe(exc)}")
    ds = opts.ds
    lu = None
    t_start = time.perf_counter()

    def attempt(ds, lu):
        """One step of length ds from (z, t): the accepted point and what goes with it,
        or the reason (a string) why the step failed."""
        zpred = z + ds * t
        rep = _corrector(problem, zpred, t, W, opts, lu, floor=True)
        if not rep.converged:
            return _Failed("corrector", rep.failure or "no convergence", rep.residual)
        dist = wnorm(rep.w - zpred)
        if dist > opts.max_correction * ds:
            return _Failed("jump", f"the corrector converged {dist / ds:.3g} ds from its "
                           "predictor (onto another branch?)", dist / ds)
        if dist > opts.max_error * opts.target_error and ds * opts.shrink >= opts.ds_min:
            # the predictor error asks for a step below shrink * ds: the step passed a
            # sharp turn (or jumped across an S of the branch, two folds at once)
            return _Failed("error", f"predictor error {dist:.2g} > max_error * "
                           f"target_error", dist)
        znew, rep_step, bound = rep.w, rep, None
        if not opts.p_min <= znew[-1] <= opts.p_max:
            # the step overshoots a bound: end the branch exactly on it (after the usual
            # event detection over the shortened step)
            bound = opts.p_max if znew[-1] > opts.p_max else opts.p_min
            try:
                found = _locate(problem, z, t, ds, W, opts,
                                lambda zz, _r, b=bound: zz[-1] - b,
                                4e-16 * max(1.0, abs(bound)), lu=lu, end=rep)
            except _NotLocated as e:
                found = None
                why = e.args[0]
            else:
                why = "no root"
            if found is None:
                return _Failed("bound", f"could not land on the bound {problem.name} = "
                               f"{bound:g} ({why})")
            znew, rep = found
        if opts.predictor == "tangent":
            tnew, lu_new = tangent(problem, znew, t, W, with_lu=True)
        else:  # secant; the corrector's last factorisation is the next chord matrix
            tnew = znew - z
            tnew = tnew / wnorm(tnew)
            lu_new = rep.lu
        # the tangent tests (LP, LPC) need the true tangent at znew: the secant lags a
        # fold by one step (it still points back across it), so a fold would be missed
        # and then mislocated on the next step
        ttrue = (problem.tangent_at(znew, t, W, rep) if opts.detect and problem.tangent_tests
                 and opts.predictor != "tangent" else tnew)
        if not (np.all(np.isfinite(tnew)) and np.all(np.isfinite(ttrue))):
            return _Failed("record", "non-finite tangent")
        rec = tests(znew, ttrue, problem.record(znew, rep.lu))
        off = problem.off_branch(rec)
        if off:
            return _Failed("jump", off, dist / ds)
        return {"z": znew, "zpred": zpred, "rep_step": rep_step, "bound": bound,
                "t": tnew, "ttrue": ttrue, "lu": lu_new, "rec": rec}

    status, msg = Status.MAX_STEPS, ""
    t_true = None         # the true tangent at z where known (the predictor is a secant)
    for step in range(opts.step_budget):
        if time.perf_counter() - t_start > opts.max_time:
            status = Status.TIME_LIMIT
            msg = (f"stopped after {opts.max_time:g} s at {problem.name} = {z[-1]:.8g} "
                   f"({len(rows)} points, step {ds:.2g}): the branch stalls; try a finer "
                   "mesh, a smaller ds_max or a shorter parameter range (or raise "
                   "ContinuationOptions.max_time)")
            break
        fails: list[_Failed] = []
        while True:
            try:
                got = attempt(ds, lu)
            except Exception as exc:   # noqa: BLE001 - FAILURES only, bad input re-raised
                if not _failure(exc):
                    raise
                got = _Failed("record", _describe(exc))
            if not isinstance(got, _Failed):
                break
            fails.append(got)
            if t_true is None and len(fails) == 1 and opts.predictor == "secant":
                try:
                    t_true = tangent(problem, z, t, W)
                except Exception as exc:   # noqa: BLE001 - FAILURES only
                    if not _failure(exc):
                        raise
            if t_true is not None and np.all(np.isfinite(t_true)):
                # the secant lags the branch by one step: before a fold it points off
                # the turn at a finite angle, so that every ds fails (the corrector
                # lands ~tan(angle) ds from the predictor); retry the same ds along the
                # tangent at z
                alt, t_true = t_true, None
                if wnorm(alt - t) > 0.05:
                    t = alt
                    continue
            ds *= opts.shrink
            if ds < opts.ds_min:
                break
        if isinstance(got, _Failed):
            status, msg = Status.STEP_FAILED, _step_failed_message(problem, z, rows, fails,
                                                                   opts)
            break
        znew, rep_step, bound = got["z"], got["rep_step"], got["bound"]
        tnew, ttrue, lu, rec = got["t"], got["ttrue"], got["lu"], got["rec"]
        # the row's provenance (branch_table.SCHEMA): the step that reached it, its
        # length and the corrector's Newton iterations
        rec.update(step=step + 1, ds=float(ds), newton=int(rep_step.iterations))
        t_true = None if ttrue is tnew else ttrue
        changed = _signs_changed(rows[-1]["tests"], rec["tests"])
        if any(k in problem.tangent_tests for k in changed):
            # a fold was passed: the secant spans the turn and may point at a large
            # angle from the branch; go on from the true tangent
            tnew = ttrue
        # a row not accurate enough for a test brackets none of its points (user points
        # are always kept)
        changed = [k for k in changed if isinstance(k, tuple)
                   or (problem.comparable(rows[-1], k) and problem.comparable(rec, k))]
        guesses, prev = [], len(rows) - 1
        if opts.detect:
            found = []          # every event of the step, located, then in arclength order
            for kind in changed:
                user = isinstance(kind, tuple)
                label = "USER" if user else kind
                try:
                    pt = _locate_event(problem, z, t, ds, W, opts, kind, lu, rep_step)
                    if pt is None:   # the sign changed through a pole, not a zero
                        continue
                    zk, rk = pt
                    if not (user or (problem.confirm(kind, rk)
                                     and problem.located_ok(kind, rk))):
                        continue
                except Exception as exc:   # noqa: BLE001 - FAILURES only
                    if not isinstance(exc, _NotLocated) and not _failure(exc):
                        raise
                    why = exc.args[0] if isinstance(exc, _NotLocated) else _describe(exc)
                    guesses.append((kind, label, why))
                    continue
                found.append((float(np.sum(W * t * (zk - z))), kind, label, zk, rk))
            for _s, kind, label, zk, rk in sorted(found, key=lambda f: f[0]):
                if _fold_pair_below_resolution(specials, kind, zk[-1], opts):
                    # the branch turned back and forth within the corrector's resolution
                    # in the parameter (a canard explosion, where the parameter moves by
                    # 1e-10 while the orbit changes by O(1)): the two folds are noise
                    gone = specials.pop()
                    rows[gone.index].pop("special", None)
                    notes.append(f"two {kind} at {problem.name} = {gone.parameter:.10g} "
                                 f"and {zk[-1]:.10g}, closer than the corrector resolves, "
                                 "not reported")
                    continue
                rk["special"] = label
                rk.update(step=step + 1, ds=None, newton=None)     # located inside the step
                add(rk, zk, label, f"{problem.name} = {kind[1]:g}"
                    if isinstance(kind, tuple) else "", t)
        _, why = _attempt(problem.accept, znew)
        if why:
            status = Status.STEP_FAILED
            msg = (f"the point at {problem.name} = {znew[-1]:.8g} could not be accepted "
                   f"({why}) after {len(rows)} points")
            break
        add(rec, znew)
        for kind, label, why in guesses:
            _keep_guess(problem, specials, rows, points, prev, kind, label, why, notes,
                        guesses_kept)
        stop = _user_stop(opts, problem, rec)
        if stop:
            status, msg = Status.SUCCESS, f"{stop} after {len(rows)} points (a user stop)"
            break
        travelled += float(ds)
        if _passes_through(z_first, z, znew, W_first, travelled):
            status, msg = Status.SUCCESS, (
                f"back at its first point ({problem.name} = {z_first[-1]:.8g}) after "
                f"{len(rows)} points: the branch is a closed loop")
            break
        end = problem.ended(znew, rec, opts)
        if end is not None:
            status, msg = Status.of(end[0]), end[1]
            if end[0] == "homoclinic":
                _drop_homoclinic_folds(specials, rows, znew[-1], opts, notes, problem.name,
                                       getattr(getattr(problem, "opts", None),
                                               "monodromy_max", np.inf))
            break
        if bound is None and not problem.inside(znew):
            status, msg = Status.SUCCESS, (f"{problem.exit_message(znew)} after "
                                           f"{len(rows)} points")
            break
        if bound is not None:
            rec["special"] = "BOUND"
            specials.append(_special("BOUND", len(rows) - 1, znew[-1], "parameter bound",
                                     point=points[-1], row=rec))
            status = Status.SUCCESS
            msg = f"reached the bound {problem.name} = {bound:g} after {len(rows)} points"
            break
        z, t = znew, tnew
        Wk = problem.weights(znew)     # znew's own weights (the mesh may grow below)
        meshed, why = _attempt(problem.remesh, z, t, step + 1)
        if why:
            status = Status.STEP_FAILED
            msg = (f"mesh adaptation failed at {problem.name} = {z[-1]:.8g} "
                   f"({why}) after {len(rows)} points")
            break
        z, t, changed_mesh = meshed
        if changed_mesh:
            lu = t_true = None
        W = problem.weights(z) if changed_mesh else Wk
        t = t / wnorm(t)
        if t_true is not None:
            t_true = _unit_like(t_true, t, W)
        # the chord matrix of the next corrector differs from the factorised one only by
        # O(ds) and in the border row; the chord iteration refactorises when it stalls
        # (the predictor error on the new mesh, or on the old one where the mesh grew)
        err = float(np.sqrt(np.sum((W if W.size == znew.size else Wk)
                                   * (znew - got["zpred"]) ** 2)))
        factor = opts.grow if err == 0 else np.sqrt(opts.target_error / err)
        # np.clip's arithmetic (minimum of maximum), on scalars without its overhead
        ds = float(min(max(ds * min(max(factor, opts.shrink), opts.grow), opts.ds_min),
                       opts.ds_max))
        if step % 10 == 0:
            say(f"{problem.name} = {z[-1]:.6g} ({len(rows)} points)")
    else:
        msg = _max_steps_message(problem, rows, opts)
    return result(status, msg)


@dataclass
class _Failed:
    """Why one step failed: ``kind`` ('corrector', 'jump', 'bound' or 'record'), a
    description, and a number (the corrector's best residual; the jump in units of ds)."""

    kind: str
    why: str
    value: float = np.nan


def _step_failed_message(problem: BranchProblem, z: np.ndarray, rows: list,
                         fails: list, opts: ContinuationOptions) -> str:
    """The message of a branch whose steps failed down to ds_min: where, why (the
    failure at the smallest step), and the setting that helps, with a value."""
    last = fails[-1]
    where = (f"every step from {problem.name} = {z[-1]:.8g} failed, down to ds_min = "
             f"{opts.ds_min:g}, after {len(rows)} points")
    row = rows[-1] if rows else {}
    if problem.kind == "cycle" and (row.get("accurate") is False
                                    or (row.get("trivial_error") or 0.0) > 1e-3):
        # the orbits are not resolved: the steps fail on discretisation noise, and
        # no step setting helps
        big = row.get("monodromy_norm") or 0.0
        copts = getattr(problem, "opts", None)
        if (copts is not None and big > copts.monodromy_max
                and (row.get("mesh_error") or 0.0) <= copts.accuracy_mesh_tol):
            # the orbit is resolved but its multipliers are astronomically large: it
            # lingers near a repelling slow manifold (a canard explosion) or a saddle;
            # the mesh is not the cause, and neither mesh nor step settings are known
            # to pass it (AUTO-07p stalls at such explosions too)
            return (f"{where}: the orbit is resolved (mesh error "
                    f"{row.get('mesh_error', np.nan):.2g}) but its multipliers reach "
                    f"|M| = {big:.2g}: it follows a repelling slow manifold (a canard "
                    "explosion, the parameter nearly constant while the period changes) "
                    "or lingers near a saddle, where the corrector's linear systems "
                    "lose their accuracy; the points so far are kept, the branch ends "
                    f"here (the last failure: {last.why})")
        adapting = getattr(problem, "adapt_every", 0)
        return (f"{where}: the last orbit is not resolved on its mesh (trivial "
                f"multiplier off by {row.get('trivial_error', np.nan):.2g}); a finer mesh "
                "(CollocationOptions.ntst, twice the present)"
                + ("" if adapting else " or mesh adaptation (CollocationOptions.adapt_every)")
                + f" helps (the last failure: {last.why})")
    if last.kind == "jump":
        worst = max(f.value for f in fails if f.kind == "jump")
        hint = (f"the corrector keeps converging far from its predictor ({last.why}); if "
                f"that is the same branch, raise ContinuationOptions.max_correction to "
                f"{max(2.0, 2 * worst):.2g}")
    elif last.kind == "corrector" and np.isfinite(last.value) and \
            last.value < 1e4 * opts.tol:
        hint = (f"the corrector stalls at residual {last.value:.1e}, just above tol = "
                f"{opts.tol:g} (rounding at this point); raise ContinuationOptions.tol to "
                f"{10 ** np.ceil(np.log10(10 * last.value)):.0e}")
    elif last.kind == "bound":
        hint = last.why
    else:
        hint = (f"{last.why}: the model's right-hand side or its Jacobian fails or is "
                "singular next to this point (a pole, a NaN, a blow-up of the solution), "
                "where the branch ends"
                + ("; if the orbits are resolved too coarsely, a finer mesh "
                   "(CollocationOptions.ntst) helps" if problem.kind == "cycle" else ""))
    return f"{where}: {hint}"


def _max_steps_message(problem: BranchProblem, rows: list, opts: ContinuationOptions
                       ) -> str:
    """The message of a branch that used its ``max_steps``: how far it is from the bound
    it is heading for and the ``max_steps`` that would reach it at the recent pace."""
    lam = np.array([r[problem.name] for r in rows if r.get("special") is None], float)
    budget = opts.step_budget
    head = (f"the step budget max_steps = {budget} was used at {problem.name} = "
            f"{lam[-1]:.8g} ({len(rows)} points)")
    k = min(20, lam.size - 1)
    pace = (lam[-1] - lam[-1 - k]) / k if k > 0 else 0.0
    bound = opts.p_max if pace > 0 else opts.p_min
    if not np.isfinite(bound) or pace == 0:
        return (head + "; no parameter bound ahead: set ContinuationOptions.p_min/p_max "
                f"(or raise max_steps above {budget})")
    left = abs(bound - lam[-1])
    if abs(pace) < 1e-3 * opts.scale() * opts.ds_max:
        return (head + f"; the parameter hardly moves ({abs(pace):.2g} per step, "
                f"{left:.4g} to the bound {problem.name} = {bound:g}): the branch stalls "
                "or turns back (an isola, a loop); raise ContinuationOptions.ds_max or "
                "check the branch")
    need = int(np.ceil(1.5 * left / abs(pace)))
    total = budget + need
    total = int(np.ceil(total / 10 ** np.floor(np.log10(total)) * 2) / 2
                * 10 ** np.floor(np.log10(total)))
    return (head + f", {left:.4g} before the bound {problem.name} = {bound:g} at about "
            f"{abs(pace):.2g} per step: raise ContinuationOptions.max_steps to {total}"
            + (f" (or ds_max above {opts.ds_max:g})" if abs(pace) > 0.5 * opts.scale()
               * opts.ds_max else ""))


def _keep_guess(problem: BranchProblem, specials: list, rows: list, points: list,
                prev: int, kind, label: str, why: str, notes: list, guesses: list) -> None:
    """A special point whose test changed sign between rows ``prev`` and the last one,
    but could not be located: an HB located on the Hopf defining system instead is a
    special point; otherwise it is kept in ``guesses`` (note 'guess', the secant root
    of its test function, at the nearer of the two rows, with ``data['bracket']``), or
    dropped where the nearer row does not confirm it; a note says which."""
    a, b = rows[prev], rows[-1]
    la, lb = float(a[problem.name]), float(b[problem.name])
    ga, gb = float(a["tests"][kind]), float(b["tests"][kind])
    s = ga / (ga - gb) if ga != gb else 0.5
    s = min(1.0, max(0.0, s))
    near = prev if s < 0.5 else len(rows) - 1
    what = f"{label} between {problem.name} = {la:.8g} and {lb:.8g} not located ({why})"
    if label == "USER":
        notes.append(what)
        return
    try:
        ok = problem.confirm(kind, rows[near])
    except Exception as exc:   # noqa: BLE001 - FAILURES only
        if not _failure(exc):
            raise
        ok = False
    if not ok:
        notes.append(what + "; not confirmed there, dropped")
        return
    data: dict[str, Any] = {"bracket": (la, lb)}
    if points[near] is not None:
        data.update(problem.describe(kind, points[near].z, rows[near]))
    hp = data.get("hopf")
    if hp is not None and hp.success and min(la, lb) <= hp.value <= max(la, lb):
        # the Hopf defining system, solved from the nearer point, located it after all
        specials.append(_special(kind, near, hp.value, "located on the Hopf system",
                                 data=data, point=points[near], row=rows[near]))
        notes.append(what + "; located on the Hopf defining system instead")
        return
    # an unlocated point is not a special point (a consumer takes special points as
    # located to tolerance): it is kept aside, with its bracket, and named in the message
    guesses.append(_special(kind, near, la + s * (lb - la), "guess", data=data,
                            point=points[near], row=rows[near], located=False,
                            bracket=(la, lb)))
    notes.append(what + "; kept as a guess")


def _fold_pair_below_resolution(specials: list, kind: Any, value: float,
                                opts: ContinuationOptions) -> bool:
    """Whether a fold (LP, LPC) at ``value`` and the branch's previous special point, a
    fold of the same kind, lie closer in the parameter than 100 ``tol`` (relative to
    max(1, |value|)): a back-and-forth of the branch below what the corrector resolves."""
    if kind not in ("LP", "LPC") or not specials or specials[-1].kind != kind:
        return False
    return abs(specials[-1].parameter - value) <= 100 * opts.tol * max(1.0, abs(value))


def _passes_through(z0: np.ndarray, za: np.ndarray, zb: np.ndarray, W: np.ndarray,
                    travelled: float) -> bool:
    """Whether the step from ``za`` to ``zb`` passes through the branch's first point
    ``z0`` (within a quarter of the step's length, in the first point's weighted norm)
    after the branch has travelled more than five such steps: a closed loop (the
    asymmetric branch of two coupled enzyme cells, which joins two pitchforks and came
    round to its start again and again until max_steps).  Points of another size (a
    cycle's mesh changed) never match."""
    if not (z0.shape == za.shape == zb.shape):
        return False
    step = zb - za
    length = float(np.sqrt(np.sum(W * step * step)))
    if not length > 0 or travelled <= 5 * length:
        return False
    u = float(np.clip(np.sum(W * (z0 - za) * step) / length ** 2, 0.0, 1.0))
    d = z0 - (za + u * step)
    return bool(np.sqrt(np.sum(W * d * d)) <= 0.25 * length)


def _drop_homoclinic_folds(specials: list, rows: list, end: float,
                           opts: ContinuationOptions, notes: list, name: str,
                           monodromy_max: float) -> None:
    """Drop the folds of cycles (LPC) a family located just before its homoclinic end
    on orbits whose multipliers are lost (|M| above ``monodromy_max``) and whose
    parameter is within 100 ``tol`` (relative to max(1, |end|)) of the end's.

    There the parameter has converged to the homoclinic value exponentially,
    p - p_hom ~ exp(-lambda_u T), to below what the corrector resolves, and a sign change
    of the tangent's parameter component is rounding, not a fold; with the multipliers
    lost, no second multiplier at 1 can confirm it.  (A fold whose multipliers are still
    there, as where ab's stable family turns 1e-10 before its loop, |M| < 1e8, is
    kept.)  A no-op unless the family ended 'homoclinic'."""
    while specials and specials[-1].kind == "LPC" and specials[-1].located:
        sp = specials[-1]
        row = rows[sp.index] if 0 <= sp.index < len(rows) else {}
        if not (row.get("monodromy_norm") or 0.0) > monodromy_max or (
                abs(sp.parameter - end) > 100 * opts.tol * max(1.0, abs(end))):
            return
        specials.pop()
        row.pop("special", None)
        notes.append(f"an LPC at {name} = {sp.parameter:.12g}, {abs(sp.parameter - end):.1e} "
                     "from the homoclinic end, on an orbit whose multipliers are lost: the "
                     "parameter's turn is rounding, not reported")


def _user_stop(opts: ContinuationOptions, problem: BranchProblem, rec: dict) -> str:
    """Why a point ends its branch by the user's stops (period_max, state_bounds), or
    ''."""
    at = f"at {problem.name} = {rec[problem.name]:.8g}"
    if (rec.get("period") or 0.0) > opts.period_max:
        return f"the period {rec['period']:.8g} exceeds period_max = {opts.period_max:g} {at}"
    states = getattr(getattr(problem, "model", None), "states", ())
    for name, lo, hi in opts.state_bounds:
        if name not in states:
            continue
        vals = ([rec["x"][states.index(name)]] if "x" in rec else
                [rec.get(f"{name}_max"), rec.get(f"{name}_min")])
        if any(v is not None and not float(lo) <= v <= float(hi) for v in vals):
            return f"{name} left [{float(lo):g}, {float(hi):g}] {at}"
    return ""


def null_direction(problem: BranchProblem, z: np.ndarray, t: np.ndarray, W: np.ndarray,
                   iterations: int = 4, seed: int = 0) -> np.ndarray:
    """The second branch's direction at a simple branch point.

    There G_z has the two-dimensional kernel span(t, phi), so the bordered matrix
    [G_z; (W t)^T] is singular with kernel phi (Kuznetsov 2004, Sect. 10.2.2; AUTO's and
    BifurcationKit's branch switching).  Inverse iteration with that matrix, W-orthogonal
    to t, gives phi; a few solves suffice because the located point is close to
    singular."""
    v = np.random.default_rng(seed).standard_normal(z.size)
    at = z
    for _ in range(iterations):
        try:
            u = problem.bordered_solve(at, W * t, v)
        except (RuntimeError, np.linalg.LinAlgError):
            u = np.full_like(v, np.nan)
        if not np.all(np.isfinite(u)):
            # located exactly (the matrix is singular to working precision): iterate with
            # the matrix a hair along the branch, nonsingular but as close to singular
            at = z + 1e-6 * t / np.sqrt(np.sum(W * t * t))
            u = problem.bordered_solve(at, W * t, v)
        v = u - np.sum(W * u * t) / np.sum(W * t * t) * t
        v = v / np.sqrt(np.sum(W * v * v))
    return v


def switch_at(special: SpecialPoint, options: ContinuationOptions | None = None, *,
              direction: int = 1, ds: float | None = None,
              adapt_every: int | None = None, progress=None) -> BranchResult:
    """Switch onto the other branch at a branch point and continue it.

    The algorithm under :func:`workbench.switch_branch` (the public call, which checks
    its input).  ``special`` is a located BP (equilibria), BPC (cycles: a pitchfork or
    transcritical branch point of cycles) or PD (period doubling: the switch is made on the orbit
    traversed twice, where the doubled branch meets the old one at a simple branch
    point).  The new direction is :func:`null_direction`; ``direction``
    (+1 or -1) chooses between its two senses (the mirror images at a symmetry-breaking
    pitchfork).  Row 0 of the result is the branch point itself."""
    if (special.kind not in ("BP", "BPC", "PD") or special.point is None
            or "tangent" not in special.data):
        raise bad("start", special.kind, "a BP, BPC or PD point located on a branch")
    if direction not in (-1, 1):
        raise bad("direction", direction, "+1 or -1")
    opts = options or ContinuationOptions()
    pt, t = special.point, np.asarray(special.data["tangent"], dtype=float)
    z = pt.z.copy()
    if pt.kind == "equilibrium":
        problem: BranchProblem = EquilibriumProblem(pt.model, pt.parameter, pt.parameters,
                                                    pt.u, opts.scale())
    else:
        mesh, copts = pt.cycle_parts()
        copts = copts.replace(ntst=len(mesh) - 1)
        w = z[:-1]
        if special.kind == "PD":        # the orbit traversed twice, on a mesh twice the size:
            # there the doubled branch meets the old one at a simple branch point
            sysm = col.system(pt.model, copts.ntst, copts.degree, pt.u)
            X, T = sysm.split(w)
            tX, tT = sysm.split(t[:-1])
            mesh = np.concatenate([mesh / 2, 0.5 + mesh[1:] / 2])
            copts = copts.replace(ntst=2 * copts.ntst)
            sys2 = col.system(pt.model, copts.ntst, copts.degree, pt.u)
            w = sys2.pack(np.concatenate([X, X]), 2 * T)
            t = np.concatenate([sys2.pack(np.concatenate([tX, tX]), 2 * tT), t[-1:]])
            z = np.concatenate([w, z[-1:]])
        problem = CycleProblem(pt.model, pt.parameter, pt.parameters, w, mesh, copts, pt.u,
                               opts.scale(), adapt_every=adapt_every)
        problem.doubled = special.kind == "PD"
    return switch_onto(problem, z, t, special.kind, opts, direction=direction, ds=ds,
                       progress=progress)


def switch_onto(problem: BranchProblem, z: np.ndarray, t: np.ndarray, kind: str,
                options: ContinuationOptions, *, direction: int = 1,
                ds: float | None = None, progress=None) -> BranchResult:
    """Leave a simple branch point z (tangent t of the old branch) along the new one.

    The step of :func:`switch_at` for any :class:`BranchProblem` whose G_z at z has the
    two-dimensional kernel span(t, phi): phi from :func:`null_direction` (its sense by
    ``direction``), one corrector from z + ds phi, then :func:`continue_branch`.  Row 0
    of the result is z itself (``special`` = ``kind``); status 'start_failed' when the
    first corrector fails."""
    opts = options
    W = problem.weights(z)
    t = t / np.sqrt(np.sum(W * t * t))
    step = ds if ds is not None else opts.ds

    def failed(why):
        return BranchResult(status=Status.START_FAILED, message=f"no point on the new "
                            f"branch at distance {step:g} from the {kind} ({why}); try "
                            "a smaller ds", options=opts, kind=problem.kind,
                            parameter=problem.name, rows=[], special_points=[], points=[],
                            problem=problem)

    try:
        phi = null_direction(problem, z, t, W)
        lead = phi[-1] if abs(phi[-1]) > 1e-6 else phi[np.argmax(np.abs(phi[:-1]))]
        phi = direction * np.sign(lead or 1.0) * phi
        rep = _corrector(problem, z + step * phi, phi, W, opts)
        if not rep.converged:
            return failed(rep.failure or "the corrector did not converge")
        z1 = rep.w
        problem.accept(z1)
        t1 = tangent(problem, z1, phi, W)
        first = dict(problem.record(z), special=kind, note=f"{kind}: branch switch")
    except Exception as exc:     # noqa: BLE001 - FAILURES only
        if not _failure(exc):
            raise
        return failed(_describe(exc))
    first["tests"] = {}
    return continue_branch(problem, z1, t1, opts, progress, first_row=first)


class _Found(Exception):
    """Ends the root search of :func:`_locate` at an evaluated point."""


class _NotLocated(Exception):
    """A root bracketed by a sign change could not be located (``args[0]``: why)."""


def _locate(problem, z, t, ds, W, opts, g, gtol: float = 0.0, lu=None, noisy: bool = False,
            end: col.NewtonReport | None = None
            ) -> tuple[np.ndarray, col.NewtonReport] | None:
    """Root of g along the arclength s in (0, ds) from (z, t): Brent's method
    (newton.root_in_bracket) on s -> g(corrected point at z + s t).

    ``g(z, report)`` sees the corrector's report (its linearisation at z); ``end`` is
    the report at s = ds when the caller has it (the step's own corrector).  Stops when
    the bracket is below ``locate_tol * ds``, when |g| <= ``gtol``, or, for a ``noisy``
    test, when two successive |g| lie below 1e-8 of g's change over the step: the
    rounding floor of a test function computed from multipliers (accurate to about
    1e-10), where the bracket would only shrink in noise.  Each corrector starts from
    the linearisation of the last one.  A test with ``gtol`` > 0 is located until
    |g| <= gtol.  Returns the root and its report, or None where the sign change does not
    recur or passes through a pole; raises :class:`_NotLocated` when a corrector or an
    evaluation of g fails on the way."""
    # scipy's brentq, step for step, without importing scipy.optimize (0.5 s)
    from .newton import root_in_bracket

    try:
        ga = g(z, None if lu is None else col.NewtonReport(True, 0, 0.0, z, lu))
        rep_b = end if end is not None else _corrector(problem, z + ds * t, t, W, opts, lu,
                                                         floor=True)
        if not rep_b.converged:
            raise _NotLocated(f"the corrector failed at the step's end ({rep_b.failure})")
        gb = g(rep_b.w, rep_b)
    except Exception as exc:     # noqa: BLE001 - FAILURES only
        if isinstance(exc, _NotLocated) or not _failure(exc):
            raise
        raise _NotLocated(_describe(exc)) from None
    if abs(gb) <= gtol:
        return rep_b.w, rep_b
    floor = 1e-8 * abs(gb - ga) if noisy else -1.0
    reps = {ds: rep_b}
    state = {"lu": rep_b.lu if rep_b.lu is not None else lu, "small": 0}

    def f(s):
        if s == 0.0:
            return ga
        if s in reps:
            return gb
        rep = _corrector(problem, z + s * t, t, W, opts, state["lu"], floor=True)
        if not rep.converged:
            raise _NotLocated(f"the corrector failed at s = {s / ds:.3g} ds "
                              f"({rep.failure})")
        reps[s], state["lu"] = rep, rep.lu
        try:
            gs = g(rep.w, rep)
        except Exception as exc:     # noqa: BLE001 - FAILURES only
            if not _failure(exc):
                raise
            raise _NotLocated(_describe(exc)) from None
        state["small"] = state["small"] + 1 if abs(gs) <= floor else 0
        if abs(gs) <= gtol or state["small"] == 2:
            raise _Found(s)
        return gs

    try:
        # a test with a tolerance on g (user points, bounds) is located to it
        xtol = (opts.locate_tol if gtol <= 0 else 1e-15) * ds
        s = root_in_bracket(f, 0.0, ds, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=60)
    except _Found as hit:
        s = hit.args[0]
    except ValueError:           # brentq: no sign change between the re-evaluated ends
        return None
    except RuntimeError as exc:  # brentq: no convergence in maxiter
        raise _NotLocated(_describe(exc)) from None
    if s not in reps:
        reps[s] = _corrector(problem, z + s * t, t, W, opts, state["lu"], floor=True)
    rep = reps[s]
    if not rep.converged:
        raise _NotLocated(f"the corrector failed at the root ({rep.failure})")
    try:
        gs = g(rep.w, rep)
    except Exception as exc:     # noqa: BLE001 - FAILURES only
        if not _failure(exc):
            raise
        raise _NotLocated(_describe(exc)) from None
    if gtol <= 0 and abs(gs) > max(abs(ga), abs(gb)):
        return None      # the sign changed through a pole (l1 at a zero-Hopf point)
    return rep.w, rep


def _locate_event(problem, z, t, ds, W, opts, kind, lu=None, end=None):
    """Locate the zero of test ``kind`` (a name, or ("USER", value)) between z and the
    next point; returns (z_k, row_k) or None."""
    if isinstance(kind, tuple):
        value = kind[1]

        def g(zz, _rep):
            return zz[-1] - value
        gtol = 4e-16 * max(1.0, abs(value))
    else:
        extra = set(problem.extra_tests(z, t))

        def g(zz, rep):
            if kind in problem.tangent_tests:
                return problem.extra_tests(zz, tangent(problem, zz, t, W))[kind]
            if kind in extra:
                return problem.extra_tests(zz, t)[kind]
            return problem.record(zz, None if rep is None else rep.lu)["tests"][kind]
        gtol = 0.0
    found = _locate(problem, z, t, ds, W, opts, g, gtol, lu,
                    noisy=kind in problem.noisy_tests, end=end)
    if found is None:
        return None
    zk, rep = found
    try:
        return zk, problem.record(zk, rep.lu)
    except Exception as exc:     # noqa: BLE001 - FAILURES only
        if not _failure(exc):
            raise
        raise _NotLocated(f"the located point could not be recorded ({_describe(exc)})"
                          ) from None


# ----------------------------------------------------------------------- entry points
def equilibrium_branch(model: Model, name: str, x0: Any, p: Mapping[str, float], *,
                       u: Any = None, direction: int = 1,
                       options: ContinuationOptions | None = None,
                       progress=None) -> BranchResult:
    """Continue the equilibrium through ``x0`` in parameter ``name`` (Hopf/fold detection).

    ``direction`` = +1 starts towards increasing ``name``, -1 towards decreasing.
    """
    if direction not in (-1, 1):
        raise bad("direction", direction, "+1 or -1")
    prob = EquilibriumProblem(model, name, p, u, (options or ContinuationOptions()).scale())
    z0 = np.concatenate([np.asarray(x0, float), [prob.pv[prob.k]]])
    t0 = np.zeros_like(z0)
    t0[-1] = float(direction)
    try:
        t0 = tangent(prob, z0, t0, prob.weights(z0))
    except Exception as exc:     # noqa: BLE001 - FAILURES only
        if not _failure(exc):
            raise
        # a start exactly at a fold or branch point (or where the Jacobian is not
        # finite): go on along the parameter; the corrector finds the branch
    return continue_branch(prob, z0, t0, options, progress)


def hopf_predictor(model: Model, hopf: HopfPoint, p: Mapping[str, float], amplitude: float,
                   u: Any = None) -> dict[str, Any]:
    """Cycle predictor near a Hopf point from the normal form: x = x0 + 2 Re(z q e^{it}),
    |z| = amplitude, and the parameter offset d_lambda = -Re(c1) |z|^2 / Re(lambda')."""
    pv = model.p_vector(p)
    k = model.parameters.index(hopf.parameter)
    pv[k] = hopf.value
    l1 = first_lyapunov(model, hopf.x, pv, u)
    dlam = -np.real(l1["c1"]) * amplitude ** 2 / hopf.dmu
    return {"q": l1["q"], "omega": l1["omega"], "dlam": float(dlam), "c1": l1["c1"],
            "l1_kuznetsov": l1["l1_kuznetsov"]}


def cycle_branch_from_hopf(model: Model, hopf: HopfPoint, p: Mapping[str, float], *,
                           amplitude: float = 1e-2, dlam: float | None = None,
                           u: Any = None,
                           collocation: col.CollocationOptions | None = None,
                           options: ContinuationOptions | None = None,
                           adapt_every: int | None = None, progress=None) -> BranchResult:
    """Branch switching at a Hopf point onto the bifurcating cycles, then continuation.

    The first orbit is corrected at lambda_H + d_lambda with the amplitude predicted from
    the first Lyapunov coefficient (:func:`hopf_predictor`); the branch then continues by
    pseudo-arclength.  Row 0 is the Hopf point itself (zero amplitude, T = 2 pi / omega).
    Give either ``amplitude`` (|z| with |q| = 1, scale dependent) or ``dlam`` (the first
    parameter offset, scale free; its sign is taken from the normal form).
    ``adapt_every`` (default ``collocation.adapt_every``) sets the mesh adaptation.
    """
    copts = collocation or col.CollocationOptions()
    opts = options or ContinuationOptions()
    if hopf.l1_kuznetsov == 0 or not np.isfinite(hopf.dmu) or hopf.dmu == 0:
        raise bad("hopf", hopf.value, "a non-degenerate Hopf point (l1 != 0, transversal)")
    pred = hopf_predictor(model, hopf, p, 1.0, u)
    if dlam is not None:
        amplitude = float(np.sqrt(abs(dlam) / abs(pred["dlam"])))
    pred["dlam"] *= amplitude ** 2
    sysm = col.system(model, copts.ntst, copts.degree, u)
    mesh = np.linspace(0, 1, copts.ntst + 1)
    s = sysm.gauss["s"]
    tau = (mesh[:-1, None] + s[None, :] * np.diff(mesh)[:, None]).ravel()
    X = hopf.x[None, :] + 2 * amplitude * np.real(pred["q"][None, :] *
                                                  np.exp(2j * np.pi * tau)[:, None])
    T0 = 2 * np.pi / pred["omega"]
    w0 = sysm.pack(X.reshape(copts.ntst, copts.degree + 1, model.nx), T0)
    prob = CycleProblem(model, hopf.parameter, p, w0, mesh, copts, u, opts.scale(),
                        adapt_every=adapt_every)
    prob.period0 = 2 * np.pi / hopf.omega
    lam1 = hopf.value + pred["dlam"]
    pv1 = prob.params(lam1)
    rep = sysm.solve_fixed(w0, pv1, mesh, copts.tol, copts.max_iter, k=prob.k)
    hb_row = {hopf.parameter: hopf.value, "period": 2 * np.pi / hopf.omega,
              "multipliers": np.exp(hopf.eigenvalues * 2 * np.pi / hopf.omega),
              "stable": None, "special": "HB", "note": "Hopf point (branch start)",
              "trivial_error": 0.0, "mesh_error": 0.0, "accurate": True, "tests": {}}
    for i, sname in enumerate(model.states):
        hb_row[f"{sname}_max"] = hb_row[f"{sname}_min"] = float(hopf.x[i])
    if not rep.converged:
        return BranchResult(status=Status.START_FAILED,
                            message=f"first orbit near the Hopf point did not converge "
                            f"(residual {rep.residual:.1e}); try a smaller amplitude",
                            options=opts, kind="cycle", parameter=hopf.parameter,
                            rows=[hb_row], special_points=[SpecialPoint("HB", 0, hopf.value)],
                            points=[None], problem=prob)
    z1 = np.concatenate([rep.w, [lam1]])
    prob.set_reference(z1)
    t0 = np.zeros_like(z1)
    t0[-1] = np.sign(pred["dlam"]) or 1.0
    t1 = tangent(prob, z1, t0, prob.weights(z1))
    return continue_branch(prob, z1, t1, opts, progress, first_row=hb_row)
