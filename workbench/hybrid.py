"""Switched (hybrid) systems and their periodic orbits.

Models with switching surfaces, event-driven simulation, periodic orbits by
multi-segment collocation, their multipliers (saltation) and their continuation.

Model
-----
A :class:`HybridModel` has states x, parameters p, a vector field f_m(x, p) per discrete
mode m, switching functions h_s(x, p) (CasADi expressions) and transitions
(m, s) -> (m', direction, reset): in mode m the flow switches to m' when h_s crosses zero
in ``direction`` (-1 downwards, +1 upwards), with the state mapped by the reset
x+ = R(x-, p) (the identity for a switch, an impact law for a stop).  The relay element
(with or without hysteresis), the two-relay element (a relay on an output and one on its
derivative), a dead zone and Coulomb friction build such models (:func:`relay_feedback`,
:func:`two_relay_feedback`, :func:`dead_zone_feedback`, :func:`coulomb_friction`,
:func:`impact_model`).

Periodic orbits (multi-segment collocation)
-------------------------------------------
A periodic orbit is a cyclic sequence of S smooth segments; segment j runs in mode m_j
for an unknown duration T_j and ends on the surface s_j.  Each segment lives on its own
mesh of N intervals in the scaled time tau in [0, 1], with the states at d + 1 equispaced
nodes per interval (Lagrange polynomials) collocated at the d Gauss-Legendre points
(de Boor & Swartz 1973; the collocation of AUTO, Doedel 2007, per segment):

    sum_k l_k'(c) X_{i,k} - h T_j f_{m_j}(sum_k l_k(c) X_{i,k}, p) = 0     (collocation)
    h_{s_j}(x_j(1), p) = 0                                                 (event)
    x_{j+1}(0) - R_j(x_j(1), p) = 0,     x_S = x_0                         (junction)

Unknowns: S (N d + 1) n node values and the S durations, as many as the equations: the
event at the end of the last segment is the phase condition (the orbit starts on that
surface, as a Poincare section).  It is solved by :func:`workbench.newton.newton` with a
sparse LU, and continued by the pseudo-arclength driver
(:func:`workbench.continuation.continue_branch`) through :class:`HybridCycleProblem`.

Monodromy matrix (saltation)
----------------------------
M = S_{S-1} Phi_{S-1} ... S_0 Phi_0, with Phi_j = d x_j(1) / d x_j(0) at fixed T_j (from
the collocation Jacobian of segment j: -[C_rest^-1 C_x0], last block) and the saltation
matrix at the end of segment j (Aizerman & Gantmacher 1958; di Bernardo et al. 2008,
eq. (2.47); Leine & Nijmeijer 2004)

    S_j = R_x + (f+ - R_x f-) h_x / (h_x f-),    f- = f_{m_j}(x-), f+ = f_{m_{j+1}}(R(x-)).

One multiplier is 1 (the flow direction); the others decide orbital stability.

Sliding segments (Filippov)
---------------------------
Where both vector fields point into a surface h_s = 0 that two modes m- (h < 0) and m+
cross into each other, the motion slides on it with Filippov's convex field
f_s = (1 - a) f- + a f+, a = h_x f- / (h_x (f- - f+)) (Filippov 1988; di Bernardo et
al. 2008, Sect. 2.3; on q4 = 0 with Coulomb friction: sticking).  A sliding mode
(:meth:`HybridModel.sliding_mode`) is an ordinary mode of the model with that field and
two exit surfaces, h_x f- (a = 0, into m-) and h_x f+ (a = 1, into m+), so that a
sliding segment is collocated, evented and continued like the others; h is a first
integral of f_s (h_x f_s = 0), so that it stays on the surface.  Its saltation matrices
come out of the formula above: at the entry S = I + (f_s - f-) h_x / (h_x f-), with
h_x S = 0 (di Bernardo et al. 2008, (2.57)): the monodromy matrix has a zero multiplier;
at the exit f_s = f- (or f+) and S = I.  :func:`simulate` follows sliding motions with
``sliding``; at a located SLIDING point :func:`continue_through_sliding` inserts a
sliding segment of zero length (:func:`insert_sliding`, the grazing-sliding
transition) and continues on the new sequence.

Events along a branch
---------------------
Recorded per orbit, as test functions of the driver: ``GRAZING`` (the smallest interior
minimum of the guards of each segment's mode, on the side they start from; zero where a
segment touches a surface tangentially), ``SLIDING`` (the smallest margin
-direction' h_x f+ over the switches, direction' that of the next mode's guard on the same
surface: negative where the flow after the switch points straight back across it, i.e.
both vector fields point into the surface and a sliding motion starts),
``TRANSVERSAL`` (the smallest direction h_x f- at the segment ends: zero where a segment
reaches its own surface tangentially, the grazing impact), ``SEGMENT`` (the shortest
duration over the period: zero where a segment vanishes), ``PD``
(prod (mu + 1) / (1 + |mu|)) and the fold ``LPC`` (the tangent's parameter component).
A sign change of GRAZING, SLIDING, TRANSVERSAL or SEGMENT is the end of the assumed
segment sequence (the branch ends there with status 'structure_mismatch').  The driver
locates each sign change by Brent's method on the arclength; the GRAZING minimum is
taken on the collocation polynomial between the nodes (golden section), so that it is
located where the polynomial touches the surface; :func:`end_at_event` then drops the
rows past the located event (orbits that are not orbits of the hybrid system), so that
the branch ends on it.  Folds (LPC) and period doublings (PD) come from the tangent and
from the multipliers with saltation, located like the smooth ones; branch points of
hybrid cycles (``BPC``: a symmetry-breaking pitchfork, a transcritical point) from the
smooth cycles' test, sign det [G_z; (W t)^T] / (1 + |c^T [G_z; (W t)^T]^-1 c|) of the
bordered collocation Jacobian, which keeps its sign through a fold.  A located PD is
confirmed by a multiplier at -1, a BPC by a second one at +1.

Switching
---------
:func:`continue_hybrid` with ``on_event='switch'`` goes on across a change of the
segment sequence (GRAZING, TRANSVERSAL, SEGMENT): from the orbit located at the event a
simulation just past it (:func:`orbit_from_simulation`, :class:`SwitchOptions`) reads
off the new sequence, whose branch is continued in turn; at an onset of sliding
(SLIDING) the new sequence is the old one with a sliding segment of zero length
(:func:`continue_through_sliding`); one call returns the family as
a :class:`HybridFamily` of pieces, with the events between them.  At a located BPC or
PD :func:`switch_hybrid` follows the other branch: at a BPC along the second null vector
of the bordered Jacobian, at a PD on the orbit taken twice (its sequence repeated),
where the doubled family branches off the double cover
(:func:`workbench.continuation.switch_onto`, the step of the smooth ``switch_at``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .continuation import BranchProblem
from .core import InputError, Options, Result, Status, bad
from .floquet import floquet, nontrivial
from .newton import ChordSolve, newton


# ------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class Transition:
    """One transition of a hybrid model.

    In mode ``source`` the flow switches to ``target`` when the surface ``surface``
    is crossed in ``direction`` (-1: h decreasing through 0, +1: increasing), with the
    state mapped by ``reset`` (a CasADi expression of the model's x and p; None: the
    identity).
    """

    source: str
    surface: str
    target: str
    direction: int = -1
    reset: Any = None


class HybridModel:
    """A switched system: a vector field per mode, switching surfaces and transitions.

    Parameters
    ----------
    name : str
    x, p : casadi.SX
        State and parameter symbols (column vectors).
    states, parameters : sequence of str
        Their names.
    values : mapping
        Default parameter values (every name of ``parameters``).
    fields : mapping of str to casadi.SX
        The vector field f_m(x, p) of each mode m.
    surfaces : mapping of str to casadi.SX
        The switching functions h_s(x, p) (scalars).
    transitions : sequence of Transition
    reference : str
        Where the model comes from.
    """

    def __init__(self, name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                 parameters: Sequence[str], values: Mapping[str, float],
                 fields: Mapping[str, ca.SX], surfaces: Mapping[str, ca.SX],
                 transitions: Sequence[Transition], reference: str = ""):
        self.name, self.reference = name, reference
        #: a model file's start() (a simulation or a guess), set by load_model
        self.file_start: Any = None
        self.x, self.p = x, p
        self.states, self.parameters = tuple(states), tuple(parameters)
        self.nx, self.np = int(x.numel()), int(p.numel())
        if len(self.states) != self.nx:
            raise bad("states", list(states), f"{self.nx} names (one per state)")
        if len(self.parameters) != self.np:
            raise bad("parameters", list(parameters), f"{self.np} names")
        missing = [k for k in self.parameters if k not in values]
        if missing:
            raise bad("values", sorted(values), "a value for " + ", ".join(missing))
        self.values = {k: float(values[k]) for k in self.parameters}
        self.modes: tuple[str, ...] = ()
        self.f: dict[str, ca.Function] = {}
        self.fx: dict[str, ca.Function] = {}
        self.h: dict[str, ca.Function] = {}
        self.hx: dict[str, ca.Function] = {}
        self._fexpr: dict[str, ca.SX] = {}
        self._hexpr: dict[str, ca.SX] = {}
        for m, e in fields.items():
            self._add_mode(m, e)
        for s, e in surfaces.items():
            self._add_surface(s, e)
        self.transitions: dict[tuple[str, str], Transition] = {}
        self.R: dict[tuple[str, str], ca.Function] = {}
        self.Rx: dict[tuple[str, str], ca.Function] = {}
        for i, tr in enumerate(transitions):
            for key, what in ((tr.source, "mode"), (tr.target, "mode"), (tr.surface,
                                                                         "surface")):
                pool = self.modes if what == "mode" else tuple(surfaces)
                if key not in pool:
                    raise bad(f"transitions[{i}].{what}", key, "one of " + ", ".join(pool))
            if tr.direction not in (-1, 1):
                raise bad(f"transitions[{i}].direction", tr.direction, "-1 or +1")
            self._add_transition(tr)
        #: the sliding modes made so far (:meth:`sliding_mode`): surface, minus, plus
        self.sliding: dict[str, dict] = {}
        #: the entries into sliding, (source, surface, sliding mode) -> Transition
        self.entries: dict[tuple[str, str, str], Transition] = {}

    def _add_mode(self, m: str, e: ca.SX) -> None:
        i = len(self.modes)
        self.modes = self.modes + (m,)
        self._fexpr[m] = ca.vec(e)
        self.f[m] = ca.Function(f"f_{i}", [self.x, self.p], [ca.vec(e)])
        self.fx[m] = ca.Function(f"fx_{i}", [self.x, self.p],
                                 [ca.jacobian(ca.vec(e), self.x)])

    def _add_surface(self, s: str, e: ca.SX) -> None:
        i = len(self.h)
        self._hexpr[s] = e
        self.h[s] = ca.Function(f"h_{i}", [self.x, self.p], [e])
        self.hx[s] = ca.Function(f"hx_{i}", [self.x, self.p], [ca.jacobian(e, self.x)])

    def _add_transition(self, tr: Transition) -> None:
        i = len(self.transitions)
        self.transitions[(tr.source, tr.surface)] = tr
        r = self.x if tr.reset is None else ca.vec(tr.reset)
        self.R[(tr.source, tr.surface)] = ca.Function(f"R_{i}", [self.x, self.p], [r])
        self.Rx[(tr.source, tr.surface)] = ca.Function(f"Rx_{i}", [self.x, self.p],
                                                       [ca.jacobian(r, self.x)])

    def sliding_mode(self, surface: str, minus: str, plus: str) -> str:
        """Return (and make, once) the sliding mode on ``surface`` between two modes.

        Filippov's convex field (Filippov 1988; di Bernardo et al. 2008, Sect. 2.3) on
        h = 0 between ``minus`` (the mode on the side h < 0) and ``plus`` (h > 0):

            f_s = (1 - a) f- + a f+,    a = h_x f- / (h_x (f- - f+)),

        so that h_x f_s = 0: h is a first integral of f_s and the flow stays on the
        surface (for a surface q4 = 0 with Coulomb friction: sticking, q4 held at 0).
        Attracting sliding has h_x f- > 0 > h_x f+ (a in (0, 1)); it ends where a leaves
        [0, 1]: on the exit surface ``"<mode>.exit-"`` (h_x f-, falling through 0: a = 0,
        into ``minus``) or ``"<mode>.exit+"`` (h_x f+, rising through 0: a = 1, into
        ``plus``), with the identity reset (the saltation matrix there is the identity:
        f_s = f- at a = 0).  Entries: the model's crossings of ``surface`` out of
        ``plus`` and ``minus`` (identity resets), with the sliding mode as target
        (:attr:`entries`); their saltation S = I + (f_s - f-) h_x / (h_x f-) has
        h_x S = 0 (di Bernardo et al. 2008, eq. (2.57)): entry into sliding drops a
        dimension, the monodromy matrix gains a zero multiplier.  The crossings of
        another surface s2 by both modes in the same direction (the region of u, the
        sign of cos q1) carry over: the sliding mode switches to the sliding mode between
        the modes they lead to.
        """
        name = f"slide {surface} ({minus} | {plus})"
        if name in self.sliding:
            return name
        for what, m in (("minus", minus), ("plus", plus)):
            if m not in self._fexpr:
                raise bad(what, m, "one of " + ", ".join(self.modes))
        if surface not in self._hexpr:
            raise bad("surface", surface, "one of " + ", ".join(self.h))
        cross = {m: self.transitions.get((m, surface)) for m in (minus, plus)}
        want = {minus: (plus, 1), plus: (minus, -1)}
        for m, tr in cross.items():
            if tr is None or (tr.target, tr.direction) != want[m] or tr.reset is not None:
                raise bad("surface", surface, f"a surface that {minus!r} and {plus!r} cross "
                          "into each other (identity reset)")
        hx = ca.jacobian(self._hexpr[surface], self.x)
        fm, fp = self._fexpr[minus], self._fexpr[plus]
        nm, npl = ca.mtimes(hx, fm), ca.mtimes(hx, fp)
        a = nm / (nm - npl)
        self._add_mode(name, (1 - a) * fm + a * fp)
        self._add_surface(f"{name}.exit-", nm)
        self._add_surface(f"{name}.exit+", npl)
        self.sliding[name] = {"surface": surface, "minus": minus, "plus": plus}
        self._add_transition(Transition(name, f"{name}.exit-", minus, -1))
        self._add_transition(Transition(name, f"{name}.exit+", plus, 1))
        for m in cross:
            self.entries[(m, surface, name)] = Transition(m, surface, name, want[m][1])
        for (src, s2), tm in list(self.transitions.items()):
            tp = self.transitions.get((plus, s2))
            if src != minus or s2 == surface or tp is None or tm.direction != tp.direction \
                    or tm.reset is not None or tp.reset is not None:
                continue
            try:
                other = self.sliding_mode(surface, tm.target, tp.target)
            except InputError:      # the modes there do not cross into each other
                continue
            self._add_transition(Transition(name, s2, other, tm.direction))
        return name

    def transition(self, source: str, surface: str, target: str) -> Transition:
        """Return the transition (source, surface) -> target.

        A crossing of the model or an entry into sliding (:meth:`sliding_mode`).
        """
        tr = self.transitions.get((source, surface))
        if tr is not None and tr.target == target:
            return tr
        tr = self.entries.get((source, surface, target))
        if tr is None:
            raise bad("transition", (source, surface, target), "a transition of the model "
                      "or an entry into one of its sliding modes")
        return tr

    def knows(self, tr: Transition) -> bool:
        """Whether ``tr`` is a transition of the model or an entry into sliding."""
        return self.transitions.get((tr.source, tr.surface)) == tr or \
            self.entries.get((tr.source, tr.surface, tr.target)) == tr

    def __repr__(self) -> str:
        return (f"HybridModel({self.name!r}: {self.nx} states, modes {list(self.modes)}, "
                f"surfaces {list(self.h)})")

    def p_vector(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """Return the parameter vector: the defaults overridden by ``values``."""
        v = dict(self.values)
        for k, val in (values or {}).items():
            if k not in v:
                raise bad("parameter", k, "one of " + ", ".join(self.parameters))
            v[k] = float(val)
        return np.array([v[k] for k in self.parameters])

    def guards(self, mode: str) -> list[Transition]:
        """Return the transitions out of ``mode``."""
        if mode not in self.modes:
            raise bad("mode", mode, "one of " + ", ".join(self.modes))
        return [tr for (m, _s), tr in self.transitions.items() if m == mode]

    def field(self, mode: str, x, p) -> np.ndarray:
        """f_mode(x, p) as a numpy vector."""
        return np.array(self.f[mode](x, p), dtype=float).ravel()

    def surface(self, s: str, x, p) -> float:
        """h_s(x, p)."""
        return float(self.h[s](x, p))


def _feedback(name, x, p, states, parameters, values, rhs, levels, surfaces, transitions,
              reference):
    fields = {m: rhs(u) for m, u in levels.items()}
    return HybridModel(name, x, p, states, parameters, values, fields, surfaces,
                       transitions, reference)


def relay_feedback(name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                   parameters: Sequence[str], values: Mapping[str, float],
                   rhs: Callable[[Any], ca.SX], y: ca.SX, c: Any,
                   hysteresis: Any = None, reference: str = "") -> HybridModel:
    """Build the loop x' = rhs(u) under the relay u = -c sign(y), with optional hysteresis.

    Modes ``"u-"`` (u = -c) and ``"u+"`` (u = +c).  Without hysteresis one surface
    ``"y"``: u- switches to u+ when y falls through 0, u+ to u- when it rises.  With a
    hysteresis half-width eps the surfaces are ``"y+eps"`` (y + eps: u- -> u+ when y
    falls through -eps) and ``"y-eps"`` (u+ -> u- when y rises through eps).
    ``c`` and ``hysteresis`` are numbers or expressions of p.
    """
    levels = {"u-": -c, "u+": c}
    if hysteresis is None:
        surfaces = {"y": y}
        trs = [Transition("u-", "y", "u+", -1), Transition("u+", "y", "u-", +1)]
    else:
        surfaces = {"y+eps": y + hysteresis, "y-eps": y - hysteresis}
        trs = [Transition("u-", "y+eps", "u+", -1), Transition("u+", "y-eps", "u-", +1)]
    return _feedback(name, x, p, states, parameters, values, rhs, levels, surfaces, trs,
                     reference)


def two_relay_feedback(name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                       parameters: Sequence[str], values: Mapping[str, float],
                       rhs: Callable[[Any], ca.SX], y: ca.SX, dy: ca.SX, c1: Any, c2: Any,
                       reference: str = "") -> HybridModel:
    """Build the loop x' = rhs(u) under the two relays u = -c1 sign(y) - c2 sign(y').

    Modes ``"++"``, ``"+-"``, ``"--"``, ``"-+"`` (the signs of y and y'), surfaces
    ``"y"`` and ``"dy"``; each relay flips its sign when its input crosses zero.
    """
    def sgn(c):
        return 1 if c == "+" else -1

    modes = ("++", "+-", "--", "-+")
    levels = {m: -c1 * sgn(m[0]) - c2 * sgn(m[1]) for m in modes}
    flip = {"+": "-", "-": "+"}
    trs = []
    for m in modes:
        trs.append(Transition(m, "y", flip[m[0]] + m[1], -sgn(m[0])))
        trs.append(Transition(m, "dy", m[0] + flip[m[1]], -sgn(m[1])))
    return _feedback(name, x, p, states, parameters, values, rhs, levels,
                     {"y": y, "dy": dy}, trs, reference)


def dead_zone_feedback(name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                       parameters: Sequence[str], values: Mapping[str, float],
                       rhs: Callable[[Any], ca.SX], v: ca.SX, width: Any,
                       reference: str = "") -> HybridModel:
    """Build the loop x' = rhs(u) through a dead zone u = dz(v) of half-width ``width``.

    u = v - width above it (mode ``"above"``), 0 inside (``"inside"``), v + width below
    (``"below"``); surfaces ``"v-w"`` = v - width and ``"v+w"`` = v + width.
    """
    levels = {"above": v - width, "inside": 0 * v, "below": v + width}
    surfaces = {"v-w": v - width, "v+w": v + width}
    trs = [Transition("above", "v-w", "inside", -1), Transition("inside", "v-w", "above", 1),
           Transition("inside", "v+w", "below", -1), Transition("below", "v+w", "inside", 1)]
    return _feedback(name, x, p, states, parameters, values, rhs, levels, surfaces, trs,
                     reference)


def coulomb_friction(name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                     parameters: Sequence[str], values: Mapping[str, float],
                     rhs: Callable[[Any], ca.SX], velocity: ca.SX, Fc: Any,
                     reference: str = "") -> HybridModel:
    """Build x' = rhs(F) with the Coulomb friction force F = -Fc sign(velocity).

    Modes ``"v+"`` (F = -Fc) and ``"v-"`` (F = +Fc), surface ``"v"``.  Sticking (velocity at 0
    with |applied force| < Fc) is a sliding motion on ``"v"``: the SLIDING test detects
    its onset; the sliding mode (:meth:`HybridModel.sliding_mode`) follows it.
    """
    levels = {"v+": -Fc, "v-": Fc}
    trs = [Transition("v+", "v", "v-", -1), Transition("v-", "v", "v+", 1)]
    return _feedback(name, x, p, states, parameters, values, rhs, levels,
                     {"v": velocity}, trs, reference)


def impact_model(name: str, x: ca.SX, p: ca.SX, states: Sequence[str],
                 parameters: Sequence[str], values: Mapping[str, float], f: ca.SX,
                 contact: ca.SX, reset: ca.SX, reference: str = "") -> HybridModel:
    """Build a model with impacts on a stop.

    One mode ``"free"`` with vector field ``f``; an impact when ``contact`` falls
    through 0 (surface ``"contact"``), with the reset x+ = ``reset`` (for a stop with
    restitution r: the normal velocity v -> -r v).
    """
    return HybridModel(name, x, p, states, parameters, values, {"free": f},
                       {"contact": contact},
                       [Transition("free", "contact", "free", -1, reset)], reference)


# ------------------------------------------------------------- event-driven simulation
@dataclass(frozen=True, eq=False, kw_only=True)
class HybridSim(Result):
    """An event-driven run.

    ``events`` (dicts t, source, surface, target, x_minus, x_plus), ``pieces`` (one (t0, t1,
    mode, dense solution) per smooth piece), ``x_end``
    and ``mode_end``.
    """

    events: list = field(default_factory=list, repr=False)
    pieces: list = field(default_factory=list, repr=False)
    x_end: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mode_end: str = ""

    def at(self, t: float) -> np.ndarray:
        """Return the state at time t (from the dense output of its piece)."""
        for t0, t1, _m, sol in self.pieces:
            if t0 <= t <= t1:
                return sol(t)
        raise bad("t", t, "a time inside the run")


def simulate(model: HybridModel, x0: Any, mode: str, p: np.ndarray | Mapping | None = None,
             *, t_final: float = np.inf, max_events: int = 1000, rtol: float = 1e-12,
             atol: float = 1e-14, method: str = "DOP853", max_step: float = np.inf,
             sliding: bool = False) -> HybridSim:
    """Integrate a hybrid model from (x0, mode), event by event.

    scipy's ``solve_ivp`` and its event location, switching mode (and applying the reset) at
    every guard crossing.  solve_ivp looks for sign changes of the guards between its
    steps: a guard that crosses zero twice within one step (an orbit close to grazing a
    surface) is missed unless ``max_step`` is below the time spent beyond the surface.

    Events are located where h changes sign between two steps: a surface crossed and
    left again within one step (a shallow, near-grazing crossing) is missed unless
    ``max_step`` is below the time spent beyond it.

    Ends at ``t_final`` or after ``max_events`` events (status 'max_events' only when
    ``t_final`` is finite and was not reached); 'zeno' when events come closer than
    1e-12 s ten times in a row or when a sliding motion starts (after a switch the new
    mode's field points straight back across the surface: both vector fields point into
    it); 'integrator_failed' when solve_ivp fails.

    With ``sliding``, a sliding motion on a surface that two modes cross into each
    other with identity resets is followed instead: the run continues in the sliding
    mode (:meth:`HybridModel.sliding_mode`, Filippov's convex field, the event's
    ``target``) until its exit event (a leaves [0, 1]) or a crossing of another surface;
    only sliding on two surfaces at once (or after an impact) still ends as 'zeno'.
    After the exit, the surface is left tangentially (h ~ t^2): its guard counts as on
    the starting side while |h| < 1e-12 within 1e-3 (time units) of the exit, so that
    the rounding of h near 0 gives no spurious crossing.
    """
    from scipy.integrate import solve_ivp

    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    x = np.asarray(x0, dtype=float).copy()
    if x.shape != (model.nx,):
        raise bad("x0", x.tolist(), f"{model.nx} numbers")
    model.guards(mode)
    t, close = 0.0, 0
    left = ""               # the surface just left by a sliding exit
    events: list[dict] = []
    pieces: list = []
    status, msg = Status.SUCCESS, ""
    while t < t_final and len(events) < max_events:
        guards = model.guards(mode)
        # Function.call on a list: about half the binding overhead of f(x, p)
        fun = (lambda fc: (lambda _t, xx: fc([xx, pv])[0].full().ravel()))(
            model.f[mode].call)
        evs = []
        for tr in guards:
            # a reset that leaves the state on a surface (an impact keeps the position on
            # the stop) makes h exactly 0 at the start of the piece: then a return to
            # that surface within the solver's first step would be located at the start
            # (the root finder takes the bracket's end where h = 0), a spurious event
            # instead of the true one; at the start h counts as just on its guard's
            # starting side (the dense output may move it by rounding there)
            start_on = abs(float(model.h[tr.surface](x, pv))) < 1e-13
            # after a sliding exit (module notes of simulate): a tangential departure
            near = 1e-3 if tr.surface == left and start_on else 1e-15 * max(1.0, abs(t))
            tiny = 1e-12 if tr.surface == left and start_on else 1e-13

            def g(t_, xx, hc=model.h[tr.surface].call, t0=t, side=-tr.direction,
                  at0=start_on, near=near, tiny=tiny):
                val = float(hc([xx, pv])[0])
                if at0 and t_ <= t0 + near and abs(val) < tiny:
                    return side * max(abs(val), 1e-300)
                return val
            g.terminal, g.direction = True, tr.direction  # type: ignore[attr-defined]  # read by solve_ivp
            evs.append(g)
        span = t_final - t if np.isfinite(t_final) else 1e3
        sol = solve_ivp(fun, (t, t + span), x, method=method, rtol=rtol, atol=atol,
                        events=evs, dense_output=True, max_step=max_step)
        if sol.status == -1:
            status, msg = Status.INTEGRATOR_FAILED, f"solve_ivp: {sol.message}"
            break
        pieces.append((t, float(sol.t[-1]), mode, sol.sol))
        hit = [k for k, te in enumerate(sol.t_events) if te.size]
        if sol.status != 1 or not hit:
            t, x = float(sol.t[-1]), sol.y[:, -1]
            break
        k = min(hit, key=lambda i: sol.t_events[i][0])
        tr = guards[k]
        te, xm = float(sol.t_events[k][0]), sol.y_events[k][0]
        xp = np.array(model.R[(mode, tr.surface)](xm, pv), dtype=float).ravel()
        close = close + 1 if te - t < 1e-12 else 0
        events.append({"t": te, "source": mode, "surface": tr.surface, "target": tr.target,
                       "x_minus": xm.copy(), "x_plus": xp.copy()})
        source = mode
        t, x, mode = te, xp, tr.target
        sl = model.sliding.get(source)
        left = sl["surface"] if sl is not None and tr.target in (sl["minus"], sl["plus"]) \
            else ""
        back = model.transitions.get((mode, tr.surface))
        if back is not None and back.direction * float(
                np.array(model.hx[tr.surface](xp, pv)).ravel() @ model.field(mode, xp, pv)) > 0:
            # the new mode's guard on the same surface fires at once: both vector fields
            # point into the surface (Filippov), a sliding motion: followed with
            # ``sliding`` (Filippov's field), else the run ends (integrating on would
            # run the new mode on the wrong side of the surface)
            if sliding and tr.reset is None and back.target == source and \
                    back.reset is None and not model.sliding.get(source) \
                    and not model.sliding.get(mode):
                minus, plus = (mode, source) if tr.direction < 0 else (source, mode)
                mode = model.sliding_mode(tr.surface, minus, plus)
                events[-1]["target"] = mode
                continue
            status, msg = Status.ZENO, (f"sliding on the surface {tr.surface!r} at t = "
                                        f"{t:.12g}: both vector fields point into it")
            break
        if close >= 10:
            status, msg = Status.ZENO, f"events accumulate at t = {t:.12g}"
            break
    else:
        if np.isfinite(t_final) and t < t_final:
            status = Status.MAX_EVENTS
            msg = f"stopped after {max_events} events at t = {t:.6g}"
    return HybridSim(status=status, message=msg or f"{len(events)} events up to t = {t:.6g}",
                     events=events, pieces=pieces, x_end=x, mode_end=mode)


# ----------------------------------------------------------- multi-segment collocation
@dataclass(frozen=True)
class HybridOptions(Options):
    """Multi-segment collocation settings.

    ``ntst`` intervals per segment (20), ``degree`` (5; equispaced Lagrange nodes, so
    higher degrees lose digits to conditioning), Newton ``tol`` (1e-13 on the residual,
    relative to the state scale; a slow multiplier mu amplifies the residual by about
    1 / (1 - mu) in the state, 1e-11 left 1e-8 relative errors at mu = 0.988) and
    ``max_iter`` (30).
    """

    ntst: int = 20
    degree: int = 5
    tol: float = 1e-13
    max_iter: int = 30

    def validate(self) -> None:
        """Check the fields."""
        self.integer("ntst", 1)
        self.integer("degree", 1, 8)
        self.positive("tol")
        self.integer("max_iter", 1)


def _basis(d: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the Lagrange basis values and derivatives at the Gauss points.

    The polynomials on d + 1 equispaced nodes of [0, 1], at the d Gauss-Legendre
    points: matrices (d, d + 1).
    """
    nodes = np.linspace(0.0, 1.0, d + 1)
    g, _ = np.polynomial.legendre.leggauss(d)
    c = (g + 1) / 2
    V, D = np.zeros((d, d + 1)), np.zeros((d, d + 1))
    for k in range(d + 1):
        others = np.delete(nodes, k)
        poly = np.poly1d(others, r=True) / np.prod(nodes[k] - others)
        V[:, k], D[:, k] = poly(c), poly.deriv()(c)
    return V, D


class Segments:
    """The discretisation of one segment sequence (module notes).

    Residual G(w, p), its sparse Jacobians in w and p, and the monodromy matrix with saltation.

    ``sequence`` is a list of transitions; segment j runs in ``sequence[j].source`` and
    ends on ``sequence[j].surface``; ``sequence[j].target`` must be the mode of segment
    j + 1 (cyclically).  Transitions are the model's or entries into its sliding modes
    (:meth:`HybridModel.transition`); a sliding segment is collocated with Filippov's
    field like any other (module notes).
    """

    def __init__(self, model: HybridModel, sequence: Sequence[Transition],
                 opts: HybridOptions):
        S = len(sequence)
        if S < 1:
            raise bad("sequence", [], "at least one transition")
        for j, tr in enumerate(sequence):
            if not model.knows(tr):
                raise bad(f"sequence[{j}]", (tr.source, tr.surface), "a transition of the "
                          "model (or an entry into one of its sliding modes)")
            nxt = sequence[(j + 1) % S].source
            if tr.target != nxt:
                raise bad(f"sequence[{j}].target", tr.target, f"the mode of the next "
                          f"segment ({nxt!r})")
        self.model, self.seq, self.opts = model, list(sequence), opts
        self._hmaps: dict = {}
        n, N, d = model.nx, opts.ntst, opts.degree
        self.n, self.N, self.d, self.S = n, N, d, S
        self.nodes = N * d + 1
        self.block = self.nodes * n
        self.nw = S * self.block + S
        V, D = _basis(d)
        w = ca.MX.sym("w", self.nw)
        p = ca.MX.sym("p", model.np)
        X = [ca.reshape(w[j * self.block:(j + 1) * self.block], n, self.nodes)
             for j in range(S)]
        T = w[S * self.block:]
        res, self.rows = [], []
        row = 0
        for j, tr in enumerate(self.seq):
            Xc, dX = [], []
            for i in range(N):
                Xi = X[j][:, i * d:i * d + d + 1]
                Xc.append(ca.mtimes(Xi, ca.DM(V.T)))
                dX.append(ca.mtimes(Xi, ca.DM(D.T)))
            Xm, dXm = ca.horzcat(*Xc), ca.horzcat(*dX)
            F = model.f[tr.source].map(N * d)(Xm, ca.repmat(p, 1, N * d))
            res.append(ca.vec(dXm - (T[j] / N) * F))
            xe = X[j][:, -1]
            res.append(model.h[tr.surface](xe, p))
            res.append(X[(j + 1) % S][:, 0] - model.R[(tr.source, tr.surface)](xe, p))
            self.rows.append(row)
            row += n * N * d + 1 + n
        G = ca.vertcat(*res)
        self._G = ca.Function("G", [w, p], [G])
        self._GJ = ca.Function("GJ", [w, p], [G, ca.jacobian(G, w), ca.jacobian(G, p)])

    # -- layout
    def X(self, w: np.ndarray, j: int) -> np.ndarray:
        """Return the node values of segment j, shape (N d + 1, n)."""
        return np.asarray(w[j * self.block:(j + 1) * self.block]).reshape(self.nodes, self.n)

    def durations(self, w: np.ndarray) -> np.ndarray:
        """Return the segment durations T_j."""
        return np.asarray(w[self.S * self.block:], dtype=float)

    def pack(self, Xs: Sequence[np.ndarray], T: Sequence[float]) -> np.ndarray:
        """Return the unknowns from node values per segment ((N d + 1, n) each) and durations."""
        return np.concatenate([np.asarray(x, dtype=float).ravel() for x in Xs]
                              + [np.asarray(T, dtype=float)])

    def tau(self) -> np.ndarray:
        """Return the scaled node times in [0, 1] of one segment."""
        return np.linspace(0.0, 1.0, self.nodes)

    # -- evaluation
    def residual(self, w, p) -> np.ndarray:
        """Return G(w, p)."""
        return np.array(self._G(w, p), dtype=float).ravel()

    def linearise(self, w, p) -> tuple[np.ndarray, sp.csc_matrix, sp.csc_matrix]:
        """Return G, G_w (CSC) and G_p (CSC)."""
        G, Jw, Jp = self._GJ(w, p)
        return np.array(G, dtype=float).ravel(), _csc(Jw), _csc(Jp)

    def monodromy(self, w, p, Jw: sp.csc_matrix | None = None) -> tuple[np.ndarray, list]:
        """Return M = prod S_j Phi_j (module notes) and the facts of each switch.

        Per switch a dict: x_minus, x_plus, n_f_minus, n_f_plus (h_x f on both
        sides), slide_margin, the saltation matrix and Phi.
        """
        if Jw is None:
            Jw = self.linearise(w, p)[1]
        n, m = self.n, self.n * self.N * self.d
        M = np.eye(n)
        info = []
        for j, tr in enumerate(self.seq):
            r0, c0 = self.rows[j], j * self.block
            C = Jw[r0:r0 + m, c0:c0 + self.block]
            Cx0, Crest = C[:, :n].toarray(), C[:, n:].tocsc()
            sol = spla.splu(Crest).solve(-Cx0)
            Phi = sol[-n:, :]
            Xj = self.X(w, j)
            xm = Xj[-1]
            key = (tr.source, tr.surface)
            xp = np.array(self.model.R[key](xm, p), dtype=float).ravel()
            Rx = np.array(self.model.Rx[key](xm, p), dtype=float)
            fm = self.model.field(tr.source, xm, p)
            fp = self.model.field(tr.target, xp, p)
            hx = np.array(self.model.hx[tr.surface](xm, p), dtype=float).ravel()
            a = float(hx @ fm)
            Sj = Rx + np.outer(fp - Rx @ fm, hx) / a if a != 0 else np.full((n, n), np.nan)
            hxp = np.array(self.model.hx[tr.surface](xp, p), dtype=float).ravel()
            b = float(hxp @ fp)
            back = self.model.transitions.get((tr.target, tr.surface))
            # sliding: the next mode's own guard on this surface fires at once
            slide = -back.direction * b if back is not None else np.inf
            info.append({"x_minus": xm, "x_plus": xp, "n_f_minus": a, "n_f_plus": b,
                         "slide_margin": float(slide), "saltation": Sj, "Phi": Phi})
            M = Sj @ Phi @ M
        return M, info

    def initial(self, w) -> np.ndarray:
        """Return the state at the start of segment 0."""
        return self.X(w, 0)[0].copy()

    def switch_times(self, w) -> np.ndarray:
        """Return the times of the segment ends from the start of segment 0."""
        return np.cumsum(self.durations(w))

    def guard_margins(self, w, p) -> list[float]:
        """Return the grazing margins, one per segment (:meth:`grazing_points`)."""
        return [g["margin"] for g in self.grazing_points(w, p)]

    def grazing_points(self, w, p) -> list[dict]:
        """Return, per segment, where it comes closest to a guard of its mode.

        The smallest interior value of -direction h_s over the guards of the segment's
        mode (positive: the segment stays on the side the guard starts from; the
        segment's own end and start nodes excluded): the grazing test.  A smallest value
        at an interior local minimum of the nodes is refined on the collocation
        polynomial (golden section on [tau_{k-1}, tau_{k+1}], :meth:`state_at`), so that
        the test crosses zero where the polynomial, not a node, touches the surface.
        Per segment a dict: ``margin``, ``surface`` and ``tau`` (the scaled time of the
        minimum in the segment, nan when no guard applies).
        """
        out = []
        for j, tr in enumerate(self.seq):
            Xj = self.X(w, j)
            prev = self.seq[j - 1]
            best: dict[str, Any] = {"margin": np.inf, "surface": "", "tau": np.nan}
            for g in self.model.guards(tr.source):
                hmap = self._hmaps.get(g.surface)
                if hmap is None:
                    hmap = self._hmaps[g.surface] = self.model.h[g.surface].map(self.nodes)
                hv = -g.direction * np.array(hmap(Xj.T, p), dtype=float).ravel()
                inner = hv[1:-1]
                if not inner.size:
                    continue
                if g.surface in (tr.surface, prev.surface):
                    # own surfaces: interior local minima only (their zero is at an end)
                    loc = [i for i in range(1, len(inner) - 1)
                           if inner[i] <= inner[i - 1] and inner[i] <= inner[i + 1]]
                    k = min(loc, key=lambda i: inner[i]) if loc else None
                    if np.min(inner) < 0 and (k is None or np.min(inner) < inner[k]):
                        k = int(np.argmin(inner))
                else:
                    k = int(np.argmin(inner))
                if k is None:
                    continue
                val, tau = self._refine_min(Xj, p, g, k + 1, hv)
                if val < best["margin"]:
                    best = {"margin": float(val), "surface": g.surface, "tau": float(tau)}
            out.append(best)
        return out

    def state_at(self, Xj: np.ndarray, tau: float) -> np.ndarray:
        """Return the collocation polynomial of one segment at a scaled time.

        ``Xj``: the segment's node values; ``tau`` in [0, 1].
        """
        N, d = self.N, self.d
        i = min(int(tau * N), N - 1)
        s = tau * N - i
        return _lagrange(d, s) @ Xj[i * d:i * d + d + 1]

    def _refine_min(self, Xj, p, g: Transition, k: int, hv: np.ndarray
                    ) -> tuple[float, float]:
        """Return the minimum of -direction h_g along the polynomial around node k.

        Node k is a local minimum of the node values ``hv``: golden section on
        [tau_{k-1}, tau_{k+1}]; node k itself where it is not a local minimum (a
        segment end).  Returns (value, tau).
        """
        tau = self.tau()
        if not (0 < k < self.nodes - 1 and hv[k] <= hv[k - 1] and hv[k] <= hv[k + 1]):
            return float(hv[k]), float(tau[k])

        def H(t):
            return -g.direction * self.model.surface(g.surface, self.state_at(Xj, t), p)

        a, b = tau[k - 1], tau[k + 1]
        r = (np.sqrt(5.0) - 1) / 2
        c, d = b - r * (b - a), a + r * (b - a)
        fc, fd = H(c), H(d)
        while b - a > 1e-9 * (tau[1] - tau[0]):      # the value to ~1e-18 (quadratic)
            if fc <= fd:
                b, d, fd = d, c, fc
                c = b - r * (b - a)
                fc = H(c)
            else:
                a, c, fc = c, d, fd
                d = a + r * (b - a)
                fd = H(d)
        t = (a + b) / 2
        val = min(H(t), float(hv[k]))
        return float(val), float(t if val < hv[k] else tau[k])


def _lagrange(d: int, s: float) -> np.ndarray:
    """Return the d + 1 Lagrange polynomials on equispaced nodes of [0, 1] at s."""
    nodes = np.linspace(0.0, 1.0, d + 1)
    out = np.ones(d + 1)
    for k in range(d + 1):
        for m in range(d + 1):
            if m != k:
                out[k] *= (s - nodes[m]) / (nodes[k] - nodes[m])
    return out


def _csc(M: ca.DM) -> sp.csc_matrix:
    spy = M.sparsity()
    colind, row = spy.get_ccs()
    return sp.csc_matrix((np.array(M.nonzeros()), np.array(row), np.array(colind)),
                         shape=(M.size1(), M.size2()))


class _SparseSolve(ChordSolve):
    """Full Newton with a sparse LU at every step."""

    def __init__(self):
        super().__init__(None, refactor=0.0)


@dataclass(frozen=True, eq=False, kw_only=True)
class HybridOrbit(Result):
    """A periodic orbit of a hybrid model (module notes).

    Attributes
    ----------
    sequence : list of Transition
    durations : ndarray
        T_j of each segment.
    period : float
    x0 : ndarray
        The state at the start of segment 0 (after the last reset).
    switch_times : ndarray
        The segment ends, from the start of segment 0.
    switches : list of dict
        Per switch: x_minus, x_plus, n_f_minus, n_f_plus (h_x f on both sides).
    multipliers : ndarray
        Eigenvalues of the monodromy matrix with saltation, sorted by modulus.
    trivial_error : float
    stable : bool
    sliding : list of int
        Switches after which the next mode's own guard on the same surface fires at
        once (h_x f+ points back across it: both vector fields point into the surface,
        a sliding motion starts; ``switches[j]["slide_margin"]`` <= 0).
    guard_margin : float
        The grazing test (:meth:`Segments.guard_margins`, smallest over the segments).
    grazing : list of dict
        Per segment, its closest approach to a guard of its mode: margin, surface and
        tau (:meth:`Segments.grazing_points`).
    residual : float
    w, parameters : ndarray
    """

    sequence: list = field(default_factory=list, repr=False)
    durations: np.ndarray = field(default_factory=lambda: np.zeros(0))
    period: float = np.nan
    x0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    switch_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    switches: list = field(default_factory=list, repr=False)
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    monodromy: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    trivial_error: float = np.nan
    stable: bool = False
    sliding: list = field(default_factory=list)
    guard_margin: float = np.nan
    grazing: list = field(default_factory=list, repr=False)
    residual: float = np.inf
    w: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    parameters: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    segments: Any = field(default=None, repr=False)

    def states(self) -> tuple[np.ndarray, np.ndarray]:
        """Return (t, x) at the collocation nodes over one period.

        The segment ends are repeated: before and after each reset.
        """
        seg = self.segments
        ts, xs, t0 = [], [], 0.0
        for j, T in enumerate(self.durations):
            ts.append(t0 + T * seg.tau())
            xs.append(seg.X(self.w, j))
            t0 += T
        return np.concatenate(ts), np.vstack(xs)

    @property
    def nontrivial(self) -> np.ndarray:
        """The multipliers without the trivial one."""
        return nontrivial(self.multipliers)


def analyse(seg: Segments, w: np.ndarray, p: np.ndarray, residual: float = np.nan,
            status: Status = Status.SUCCESS, message: str = "", Jw=None) -> HybridOrbit:
    """Analyse the orbit of the unknowns w.

    Period, switches, multipliers, sliding and grazing tests (status 'structure_mismatch'
    when a segment crosses a guard of its mode in
    its interior, 'invalid' for a negative duration or a zero one outside sliding: a
    sliding segment of zero length is the onset of sliding, :func:`insert_sliding`).
    """
    T = seg.durations(w)
    M, info = seg.monodromy(w, p, Jw)
    if np.all(np.isfinite(M)):
        mu, triv, _ = floquet(M)
    else:
        mu, triv = np.full(seg.n, np.nan + 0j), np.nan
    nt = nontrivial(mu)
    stable = bool(np.all(np.abs(nt) < 1))
    sliding = [j for j, s in enumerate(info) if s["slide_margin"] <= 0]
    graze = seg.grazing_points(w, p)
    margin = float(min(g["margin"] for g in graze))
    # a sliding segment may have zero length: the grazing-sliding point where it starts
    slides = np.array([tr.source in seg.model.sliding for tr in seg.seq])
    if status is Status.SUCCESS:
        if np.any(T < 0) or np.any((T == 0) & ~slides):
            status, message = Status.INVALID, f"a segment duration is not positive: {T}"
        elif margin < 0:
            status = Status.STRUCTURE_MISMATCH
            message = ("a segment crosses a switching surface of its mode in its interior "
                       f"(margin {margin:.3g}): the segment sequence is not this one")
        else:
            message = message or (
                f"period {T.sum():.10g}, {seg.S} segments, |mu| = "
                f"{np.round(np.abs(nt), 6).tolist()}"
                + (f", sliding at switch(es) {sliding}" if sliding else ""))
    switches = [{k: v for k, v in s.items() if k not in ("Phi",)} for s in info]
    return HybridOrbit(status=status, message=message, options=seg.opts,
                       sequence=list(seg.seq), durations=T, period=float(T.sum()),
                       x0=seg.initial(w), switch_times=seg.switch_times(w),
                       switches=switches, multipliers=mu, monodromy=M, trivial_error=triv,
                       stable=stable, sliding=sliding, guard_margin=margin,
                       grazing=graze, residual=residual, w=np.array(w, dtype=float),
                       parameters=p.copy(), segments=seg)


def _state_scale(seg: Segments, w) -> float:
    X = np.vstack([seg.X(w, j) for j in range(seg.S)])
    return float(max(1e-300, np.max(np.abs(X))))


def solve_orbit(seg: Segments, w0: np.ndarray, p: np.ndarray | Mapping | None = None
                ) -> HybridOrbit:
    """Solve the collocation system from w0.

    Newton (:func:`workbench.newton.newton`, sparse LU); returns the analysed orbit,
    or status 'not_converged' with the best iterate.
    """
    pv = p if isinstance(p, np.ndarray) else seg.model.p_vector(p)
    scale = max(_state_scale(seg, w0), 1e-12)

    def fj(w, jac=True):
        if not jac:
            return seg.residual(w, pv), None
        G, Jw, _ = seg.linearise(w, pv)
        return G, Jw

    rep = newton(fj, w0, _SparseSolve(), tol=seg.opts.tol * scale,
                 max_iter=seg.opts.max_iter, backtrack=8)
    # rounding may stall the last digits: within 1e3 tol the iterate counts (relay.py)
    if not rep.converged and not rep.residual <= 1e3 * seg.opts.tol * scale:
        o = analyse(seg, rep.w, pv, rep.residual)
        return HybridOrbit(**{**_fields(o), "status": Status.NOT_CONVERGED,
                              "message": f"Newton did not converge (residual "
                              f"{rep.residual:.2e}, {rep.failure}): try a guess closer to "
                              "the orbit or more intervals"})
    return analyse(seg, rep.w, pv, rep.residual)


def _fields(o: HybridOrbit) -> dict:
    import dataclasses

    return {f.name: getattr(o, f.name) for f in dataclasses.fields(o)}


def periodic_sequence(sim: HybridSim, rtol: float = 1e-3, max_len: int = 8
                      ) -> tuple[list[tuple[str, str]], list[dict]] | None:
    """Find the periodic event sequence at the end of a run.

    The shortest cyclic sequence of transitions that the last events of ``sim``
    repeat, with the state returning within ``rtol`` (relative to its size): the
    (source mode, surface) keys of its transitions and the events of the last period
    (None when no period is found).
    """
    ev = sim.events
    for k in range(1, min(max_len, len(ev) // 2) + 1):
        last, prev = ev[-k:], ev[-2 * k:-k]
        if [(e["source"], e["surface"], e["target"]) for e in last] != [
                (e["source"], e["surface"], e["target"]) for e in prev]:
            continue
        x1, x0 = last[-1]["x_plus"], prev[-1]["x_plus"]
        if np.max(np.abs(x1 - x0)) <= rtol * max(1.0, np.max(np.abs(x1))):
            model_tr = []
            for e in last:
                model_tr.append((e["source"], e["surface"]))
            return model_tr, [prev[-1]] + last
    return None


def orbit_from_simulation(model: HybridModel, x0: Any, mode: str,
                          p: np.ndarray | Mapping | None = None, *, t_transient: float,
                          options: HybridOptions | None = None, periods_max: int = 8,
                          rtol: float = 1e-3, start: str | None = None,
                          max_step: float = np.inf) -> HybridOrbit:
    """Find a hybrid orbit from a simulation.

    Simulate from (x0, mode) past ``t_transient`` (the transient), read the segment
    sequence and the guess off the last period, and solve the collocation system.

    The sequence is the shortest one (at most ``periods_max`` events) that the next
    ``2 periods_max`` events repeat with the state back within ``rtol``: a rough return
    is enough, Newton converges the guess.  ``start``: the mode of the first segment
    (the sequence is rotated so; default: as the run met it).  ``max_step``: of the
    integrator on the run the sequence is read from (:func:`simulate`: a double crossing
    within one step is missed; the transient before it only has to converge).

    Status 'not_converged' (with a message) when the run shows no periodic event
    sequence (lengthen ``t_transient``) or Newton fails.
    """
    opts = options or HybridOptions()
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    sim = simulate(model, x0, mode, pv, t_final=t_transient, rtol=1e-8, atol=1e-11,
                   sliding=True)
    if sim.status != "success":
        return HybridOrbit(status=sim.status, message=f"the simulation failed: {sim.message}",
                           options=opts, parameters=pv)
    run = simulate(model, sim.x_end, sim.mode_end, pv, max_events=2 * periods_max,
                   rtol=1e-10, atol=1e-13, max_step=max_step, sliding=True)
    found = periodic_sequence(run, rtol, periods_max)
    if not found:
        return HybridOrbit(status=Status.NOT_CONVERGED, message="no periodic event sequence "
                           f"after t = {t_transient:g}: lengthen t_transient", options=opts,
                           parameters=pv)
    keys, evs = found
    k = 0
    if start is not None:
        first = next((i for i, kk in enumerate(keys) if kk[0] == start), None)
        if first is None:
            return HybridOrbit(status=Status.STRUCTURE_MISMATCH, message=f"the periodic "
                               f"sequence {keys} has no segment in mode {start!r}",
                               options=opts, parameters=pv)
        k = first
    seq = [model.transition(e["source"], e["surface"], e["target"]) for e in evs[1:]]
    seg = Segments(model, seq[k:] + seq[:k], opts)
    Xs, T = [], []
    for j in range(len(seq)):
        ta, tb = evs[j]["t"], evs[j + 1]["t"]
        ts = ta + (tb - ta) * seg.tau()
        piece = next(pc for pc in run.pieces if abs(pc[0] - ta) < 1e-12 * max(1, ta))
        X = np.array([piece[3](t) for t in ts])
        X[0] = evs[j]["x_plus"]
        X[-1] = evs[j + 1]["x_minus"]
        Xs.append(X)
        T.append(tb - ta)
    return solve_orbit(seg, seg.pack(Xs[k:] + Xs[:k], T[k:] + T[:k]), pv)


def orbit_from_guess(model: HybridModel, sequence: Sequence[Transition],
                     durations: Sequence[float], x_of_t: Callable[[float], np.ndarray],
                     p: np.ndarray | Mapping | None = None,
                     options: HybridOptions | None = None) -> HybridOrbit:
    """Find a hybrid orbit from a given guess.

    The guess: the segment sequence, its durations and the state as a function of time from
    the start of segment 0 (for instance the describing-function
    prediction y = A sin(Omega t) mapped to the states).
    """
    opts = options or HybridOptions()
    seg = Segments(model, sequence, opts)
    if len(durations) != seg.S:
        raise bad("durations", list(durations), f"{seg.S} numbers (one per segment)")
    Xs, t0 = [], 0.0
    for T in durations:
        if not T > 0:
            raise bad("durations", list(durations), "positive segment durations")
        Xs.append(np.array([x_of_t(t0 + T * s) for s in seg.tau()], dtype=float))
        t0 += T
    pv = p if isinstance(p, np.ndarray) else model.p_vector(p)
    return solve_orbit(seg, seg.pack(Xs, durations), pv)


# -------------------------------------------------------------- checks by simulation
def recheck(orbit: HybridOrbit, periods: int = 3, rtol: float = 1e-12,
            atol: float = 1e-14, max_step: float = np.inf) -> dict:
    """Re-check an orbit by event-driven simulation.

    :func:`simulate` from the orbit's x0 over ``periods`` periods: the largest error of the
    switching times (against k T + the orbit's
    switch times), of the period (from the last event), of the states at the switches,
    and whether the simulation met the same sequence.  ``max_step`` bounds the
    integrator's step (:func:`simulate`: for orbits that reach a surface slowly).
    Sliding motions are followed (:func:`simulate` with ``sliding``); the sequence
    compares source, surface and target of each event.
    """
    _solved(orbit)
    seg = orbit.segments
    model, pv = seg.model, orbit.parameters
    sim = simulate(model, orbit.x0, seg.seq[0].source, pv, max_events=periods * seg.S,
                   rtol=rtol, atol=atol, max_step=max_step, sliding=True)
    ev = sim.events
    expected = np.concatenate([k * orbit.period + orbit.switch_times for k in range(periods)])
    same = len(ev) == periods * seg.S and all(
        (e["source"], e["surface"], e["target"]) == (seg.seq[i % seg.S].source,
                                                     seg.seq[i % seg.S].surface,
                                                     seg.seq[i % seg.S].target)
        for i, e in enumerate(ev))
    if not same:
        return {"same_sequence": False, "switch_time_error": np.inf, "period_error": np.inf,
                "state_error": np.inf, "events": len(ev)}
    t = np.array([e["t"] for e in ev])
    xs = np.array([e["x_minus"] for e in ev])
    xo = np.array([orbit.switches[i % seg.S]["x_minus"] for i in range(len(ev))])
    return {"same_sequence": True, "switch_time_error": float(np.max(np.abs(t - expected))),
            "period_error": float(abs(t[-1] / periods - orbit.period)),
            "state_error": float(np.max(np.abs(xs - xo))), "events": len(ev)}


def _solved(orbit: HybridOrbit) -> None:
    if orbit.segments is None or not np.all(np.isfinite(orbit.w)) or not orbit.w.size:
        raise bad("orbit", str(orbit.status), "a solved hybrid orbit")


def poincare_multipliers(orbit: HybridOrbit, delta: float = 1e-6, rtol: float = 1e-12,
                         atol: float = 1e-14, max_step: float = np.inf) -> np.ndarray:
    """Return the non-trivial multipliers from a finite-difference Poincare map.

    P(x) = the state after the orbit's S events from x (mode of segment 0), differentiated by
    central differences of step ``delta`` times the state scale in each coordinate.
    The eigenvalues of DP are the non-trivial multipliers and one 0 (the direction off
    the section); returned without the one nearest 0, sorted by modulus.  ``max_step``:
    as in :func:`recheck`.
    """
    _solved(orbit)
    seg = orbit.segments
    model, pv, x0 = seg.model, orbit.parameters, orbit.x0
    n = model.nx
    scale = max(1e-12, float(np.max(np.abs(x0))))

    def P(x):
        sim = simulate(model, x, seg.seq[0].source, pv, max_events=seg.S, rtol=rtol,
                       atol=atol, max_step=max_step, sliding=True)
        if len(sim.events) != seg.S:
            raise RuntimeError("the perturbed orbit did not meet the same sequence")
        return sim.events[-1]["x_plus"]

    DP = np.zeros((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = delta * scale
        DP[:, i] = (P(x0 + e) - P(x0 - e)) / (2 * delta * scale)
    mu = np.linalg.eigvals(DP)
    mu = np.delete(mu, int(np.argmin(np.abs(mu))))  # type: ignore[assignment]  # one less
    return mu[np.argsort(-np.abs(mu))]


# ------------------------------------------------------------------- continuation
@dataclass(frozen=True, eq=False)
class HybridPoint:
    """One stored point of a hybrid branch.

    The unknowns ``z`` = (w, lambda), the full parameter vector there and the
    discretisation; :meth:`orbit` rebuilds the orbit.
    """

    kind: str
    z: np.ndarray = field(repr=False)
    parameter: str
    parameters: np.ndarray = field(repr=False)
    segments: Segments = field(repr=False)

    @property
    def value(self) -> float:
        """The continuation parameter at this point."""
        return float(self.z[-1])

    def orbit(self) -> HybridOrbit:
        """Return the hybrid orbit of this point (analysed again)."""
        return analyse(self.segments, self.z[:-1], self.parameters)


class HybridCycleProblem(BranchProblem):
    """Hybrid periodic orbits as one parameter varies.

    A :class:`workbench.continuation.BranchProblem` for the pseudo-arclength driver
    (:func:`workbench.continuation.continue_branch`).

    z = (w, lambda): the collocation unknowns of :class:`Segments` and the parameter.
    The parameter vector is ``path(lambda)`` (default: the named parameter of the model
    set to lambda, the others as in the start orbit), so that a design rule may move
    several parameters with one (the relays (c1, c2) redesigned at each frequency
    Omega); G_lambda = G_p dp/dlambda, with dp/dlambda by central differences of
    ``path`` (step ``fd_step`` max(1, |lambda|)) or exactly e_k for a named parameter.
    ``state_scale`` ('range' or 'size') chooses how the arclength weights scale the
    states (:meth:`weights`).

    Rows: the parameter, ``period``, ``durations``, ``multipliers``, ``stable``,
    ``trivial_error``, ``sliding``, ``guard_margin``, ``<state>_max``/``_min`` (at the
    nodes) and the tests ``PD``, ``GRAZING``, ``SLIDING``, ``TRANSVERSAL``,
    ``SEGMENT`` (module notes) and, from the
    tangent, ``LPC``.
    """

    kind = "hybrid_cycle"
    kinds = ("LPC", "BPC", "PD", "GRAZING", "SLIDING", "TRANSVERSAL", "SEGMENT")
    tangent_tests = ("LPC",)
    noisy_tests = ("BPC", "PD")

    def __init__(self, orbit: HybridOrbit, name: str,
                 path: Callable[[float], np.ndarray] | None = None,
                 value: float | None = None, param_scale: float = 1.0,
                 fd_step: float = 1e-6, graze_tol: float = 1e-6,
                 state_scale: str = "range"):
        from .core import check_choice

        if orbit.segments is None or not np.all(np.isfinite(orbit.w)):
            raise bad("orbit", orbit.status, "a solved hybrid orbit")
        #: how the arclength weights scale the states (:meth:`weights`)
        self.state_scale = check_choice("state_scale", state_scale, ("range", "size"))
        self.seg, self.model, self.name = orbit.segments, orbit.segments.model, name
        self.pv = np.array(orbit.parameters, dtype=float)
        self.param_scale, self.fd_step = float(param_scale), float(fd_step)
        if path is None:
            if name not in self.model.parameters:
                raise bad("name", name, "a parameter of the model: "
                          + ", ".join(self.model.parameters))
            self.k = self.model.parameters.index(name)
            self.path = None
            lam0 = float(self.pv[self.k]) if value is None else float(value)
        else:
            if value is None:
                raise bad("value", value, "the parameter value of the start orbit (with a "
                          "path)")
            self.k, self.path, lam0 = None, path, float(value)
        self.z0 = np.concatenate([orbit.w, [lam0]])
        self.period0 = float(orbit.period)
        #: the branch ends (grazing) where the cosine between h_x and f- at a segment
        #: end falls below this
        self.graze_tol = float(graze_tol)
        #: (z, G_w, G_p) of the last record(), reused by extra_tests at the same z
        self._lin: tuple = (None, None, None)

    # -- parameters
    def params(self, lam: float) -> np.ndarray:
        """Return the full parameter vector at lambda."""
        if self.path is None:
            pv = self.pv.copy()
            pv[self.k] = lam
            return pv
        return np.asarray(self.path(float(lam)), dtype=float)

    def dparams(self, lam: float) -> np.ndarray:
        """Return dp/dlambda (exact for a named parameter, central differences for a path)."""
        if self.path is None:
            e = np.zeros(self.pv.size)
            e[self.k] = 1.0
            return e
        h = self.fd_step * max(1.0, abs(lam))
        return (self.params(lam + h) - self.params(lam - h)) / (2 * h)

    # -- the BranchProblem interface
    def residual(self, z):
        """Return G(z) (the BranchProblem interface)."""
        return self.seg.residual(z[:-1], self.params(z[-1]))

    def _linearise(self, z) -> tuple[sp.csc_matrix, sp.csc_matrix]:
        """Return (G_w, G_p) at z, from record()'s evaluation at the same z if any."""
        at, Jw, Jp = self._lin
        if at is None or not np.array_equal(at, z):
            _, Jw, Jp = self.seg.linearise(z[:-1], self.params(z[-1]))
            self._lin = (np.array(z, dtype=float), Jw, Jp)
        return Jw, Jp

    def jacobian(self, z):
        """Return [G_w, G_lambda] (CSC)."""
        Jw, Jp = self._linearise(z)
        col = Jp @ self.dparams(z[-1])
        return sp.hstack([Jw, sp.csc_matrix(col[:, None])], format="csc")

    def weights(self, z):
        """Return the arclength weights: states by their range, durations, lambda.

        A state's scale is its range over the nodes (``state_scale`` 'range') or the
        larger of its range and its size, the root mean square over the nodes ('size',
        as :func:`workbench.collocation.orbit_scales`), floored at 1e-3 of the largest:
        a state constant on the orbits (0 on the symmetric ones of a pitchfork) must
        not freeze the steps, and on the branch that leaves them (z ~ sqrt(mu), hardly
        moving along an orbit) a state is measured by its size.
        """
        seg, w = self.seg, z[:-1]
        X = np.vstack([seg.X(w, j) for j in range(seg.S)])
        span = X.max(axis=0) - X.min(axis=0)
        if self.state_scale == "size":
            span = np.maximum(span, np.sqrt(np.mean(X ** 2, axis=0)))
        rng = np.maximum(span, max(1e-3 * span.max(), 1e-12 * max(1.0, np.abs(X).max())))
        wx = np.tile(1.0 / rng ** 2, seg.S * seg.nodes) / (seg.S * seg.nodes)
        T = seg.durations(w)
        wt = np.full(seg.S, 1.0 / (seg.S * max(T.sum(), 1e-12) ** 2))
        return np.concatenate([wx, wt, [1.0 / self.param_scale ** 2]])

    def accept(self, z):
        """Do nothing: the discretisation is fixed."""
        pass

    def correct(self, zp, a, tol, max_iter, hint=None):
        """Newton on G(z) = 0, a^T (z - zp) = 0 from zp, sparse LU at each step."""
        def fj(z, jac=True):
            return self.bordered(z, a, zp, jacobian=jac)

        return newton(fj, zp, _SparseSolve(), tol=tol, max_iter=max_iter)

    def orbit(self, z) -> HybridOrbit:
        """Return the analysed orbit at z."""
        return analyse(self.seg, z[:-1], self.params(z[-1]), Jw=self._linearise(z)[0])

    def record(self, z, lin=None) -> dict:
        """Return the row of z (class notes)."""
        o = self.orbit(z)
        mu = o.nontrivial
        pd = np.prod((mu + 1) / (1 + np.abs(mu))) if mu.size else 1.0
        slide = min((s["slide_margin"] for s in o.switches
                     if np.isfinite(s["slide_margin"])), default=1.0)
        t, X = o.states()
        trans = min(tr.direction * sw["n_f_minus"] for tr, sw in zip(o.sequence, o.switches,
                                                                      strict=True))
        # the same, relative to |h_x| |f-| (a cosine): the grazing end of a family
        rel = []
        for j, (tr, sw) in enumerate(zip(o.sequence, o.switches, strict=True)):
            hx = np.array(self.model.hx[tr.surface](sw["x_minus"], o.parameters)).ravel()
            fm = self.model.field(tr.source, sw["x_minus"], o.parameters)
            rel.append((tr.direction * sw["n_f_minus"] / max(1e-300, np.linalg.norm(hx)
                                                             * np.linalg.norm(fm)), j))
        jg = int(np.argmin([g["margin"] for g in o.grazing]))
        row = {self.name: float(z[-1]), "period": o.period, "durations": o.durations.copy(),
               "multipliers": o.multipliers, "stable": o.stable,
               "n_unstable": int(np.sum(np.abs(mu) > 1)), "trivial_error": o.trivial_error,
               "sliding": o.sliding, "guard_margin": o.guard_margin, "status": o.status,
               "transversality": float(min(rel)[0]), "grazing_switch": int(min(rel)[1]),
               "grazing_segment": jg, "grazing_surface": o.grazing[jg]["surface"],
               "grazing_time": float(o.grazing[jg]["tau"] * o.durations[jg]),
               "tests": {"PD": float(np.real(pd)), "GRAZING": o.guard_margin,
                         "SLIDING": float(slide), "TRANSVERSAL": float(trans),
                         "SEGMENT": float(np.min(o.durations) / o.period)}}
        for i, s in enumerate(self.model.states):
            row[f"{s}_max"], row[f"{s}_min"] = float(X[:, i].max()), float(X[:, i].min())
        return row

    def snapshot(self, z) -> HybridPoint:  # type: ignore[override]  # a hybrid branch's points
        """Return the stored point of z."""
        return HybridPoint("hybrid_cycle", z.copy(), self.name, self.params(z[-1]), self.seg)

    def extra_tests(self, z, t):
        """Return the fold test LPC and the branch point test BPC.

        LPC is the tangent's parameter component.
        BPC = sign det A / (1 + |c^T A^-1 c|), A = [G_z; (W t)^T] the bordered Jacobian
        of the collocation system, c a fixed unit vector: the test of
        :class:`workbench.continuation.CycleProblem` (AUTO's and MATCONT's), on the
        sparse LU of A (sign det A from the pivots of U and the parities of SuperLU's
        row and column permutations).  det A keeps its sign through a fold, where only
        the tangent turns, and changes it where G_z gains a second null vector, at a
        branch point of cycles (Kuznetsov 2004, Sect. 10.2.2); the bordering value
        makes the zero simple.
        """
        from .collocation import _perm_parity
        from .continuation import _probe

        try:
            A = sp.vstack([self.jacobian(z), sp.csr_matrix((self.weights(z) * t)[None, :])],
                          format="csc")
            lu = spla.splu(A)
            du = lu.U.diagonal()
            neg = int(np.sum(du < 0)) + _perm_parity(lu.perm_r) + _perm_parity(lu.perm_c)
            c = _probe(z.size)
            q = float(c @ lu.solve(c))
            bpc = 0.0 if np.any(du == 0) or not np.isfinite(q) else (-1.0) ** neg / (
                1.0 + abs(q))
        except (RuntimeError, np.linalg.LinAlgError, ArithmeticError):
            bpc = 0.0
        return {"LPC": float(t[-1]), "BPC": float(bpc)}

    def confirm(self, kind, row):
        """Confirm a located point by its crossing multiplier.

        PD: a non-trivial multiplier within 1e-3 of -1; BPC: a real non-trivial one
        within 1e-3 of +1 (a branch point has its second multiplier at +1, a period
        doubling at -1: the two are told apart by it); the others as located.
        """
        mu = nontrivial(row["multipliers"])
        if kind == "PD":
            return bool(mu.size and np.min(np.abs(mu + 1)) < 1e-3)
        if kind == "BPC":
            return bool(mu.size and np.min(np.abs(mu - 1)) < 1e-3)
        return True

    def ended(self, z, row, options=None):
        """End the branch where the segment sequence ends.

        'structure_mismatch' at a grazing end (a segment reaches its own surface
        tangentially: the cosine between h_x and f- below ``graze_tol``), or when the
        orbit left its segment sequence (a guard
        crossed inside a segment, a sliding switch, a non-positive duration), else
        the driver's default (a period past ``max_period_ratio`` times the first).
        """
        if row["transversality"] < self.graze_tol:
            j = row["grazing_switch"]
            tr = self.seg.seq[j]
            return Status.STRUCTURE_MISMATCH, (
                f"grazing at {self.name} = {z[-1]:.8g}: segment {j} (mode {tr.source!r}) "
                f"reaches the surface {tr.surface!r} tangentially (cosine "
                f"{row['transversality']:.1e} between h_x and f), period {row['period']:.6g};"
                " beyond it the segment sequence changes or the family ends")
        if row["status"] != "success" or row["sliding"]:
            why = ("a sliding motion starts at switch(es) " + str(row["sliding"])
                   if row["sliding"] else row["status"])
            return Status.STRUCTURE_MISMATCH, (
                f"the segment sequence ends at {self.name} = {z[-1]:.8g}: {why}; a "
                "GRAZING or SLIDING special point marks where")
        return super().ended(z, row, options)


@dataclass(frozen=True)
class SwitchOptions(Options):
    """How :func:`continue_hybrid` goes on past a change of the segment sequence.

    At a located GRAZING, TRANSVERSAL or SEGMENT event (module notes) the orbit there is
    simulated (:func:`orbit_from_simulation`) at ``restart_step`` beyond the event in
    the parameter (the sense the branch was travelling), for a transient of
    ``restart_periods`` periods of the located orbit; the new sequence is the shortest
    one of at most ``periods_max`` events that the run repeats with the state back
    within ``rtol``, its first segment in the mode of the located orbit's first one;
    ``max_step`` bounds the integrator's step on that run (:func:`simulate`: a double
    crossing within one step is missed).  At most ``max_pieces`` sequences are followed.
    ``branch_points``: the kinds of located special points (of 'PD', 'BPC') whose other
    branch is followed too (:func:`switch_hybrid`, ``direction`` +1: the mirror image
    at a pitchfork, the other phase of a doubled orbit, is the same family), each into
    :attr:`HybridFamily.branches`.  ``back``: the branch of a sequence found by a restart
    is continued back towards the event as well (steps as near an onset of sliding,
    below), where it ends from the other side (the event's ``back`` branch and
    ``value_back``), so that the family has no gap.  ``sliding``: at a located SLIDING
    event (the onset of
    a sliding motion) the family goes on with a sliding segment of zero length
    (:func:`continue_through_sliding`, steps ds <= ``restart_step`` / 2, ds_max <=
    ``restart_step`` near the onset); False: it ends there.
    """

    restart_step: float = 0.02
    restart_periods: float = 12.0
    periods_max: int = 16
    rtol: float = 1e-2
    max_step: float = np.inf
    max_pieces: int = 8
    branch_points: tuple = ()
    sliding: bool = True
    back: bool = False

    def validate(self) -> None:
        """Check the fields."""
        for k in ("sliding", "back"):
            if not isinstance(getattr(self, k), bool):
                raise bad(self._name(k), getattr(self, k), "True or False")
        if not isinstance(self.branch_points, tuple) or any(
                k not in ("PD", "BPC") for k in self.branch_points):
            raise bad(self._name("branch_points"), self.branch_points,
                      "a tuple of 'PD', 'BPC'")
        self.positive("restart_step", "restart_periods", "rtol")
        if not (isinstance(self.max_step, (int, float)) and self.max_step > 0):
            raise bad(self._name("max_step"), self.max_step, "a positive number (inf: no "
                      "bound)")
        self.integer("periods_max", 1)
        self.integer("max_pieces", 1)


@dataclass(frozen=True, eq=False, kw_only=True)
class HybridFamily(Result):
    """A family of hybrid orbits across changes of its segment sequence.

    ``pieces``: the :class:`workbench.continuation.BranchResult` of each sequence, in
    the order followed; ``sequences``: the (mode, surface) keys of each piece's
    sequence; ``events``: between piece i and i + 1, a dict with ``kind`` (GRAZING,
    TRANSVERSAL or SEGMENT), ``value`` (the parameter where piece i ends, located),
    ``restart`` (where piece i + 1 starts; with ``SwitchOptions.back`` ``back``, its
    branch from there back to the event, and ``value_back``, where it ends, None where
    no event ended it), ``before`` and ``after`` (the two
    sequences), ``orbit`` (the located orbit at the event) and ``start`` (the first
    orbit of piece i + 1); ``end``: why the family ends (``reason``: 'branch' (the last
    piece's own end: a bound, the step budget ...), 'sliding', 'range', 'no_orbit',
    'same_sequence' or 'max_pieces'; ``value``, the parameter there; ``message``; after
    a restart that was tried, ``restart``, and ``orbit``, what the simulation found);
    ``branches``: per special point of ``SwitchOptions.branch_points`` on a piece, a
    dict ``kind``, ``value``, ``piece`` (its index) and ``branch`` (the
    :class:`workbench.continuation.BranchResult` of :func:`switch_hybrid` there).
    """

    parameter: str = ""
    pieces: list = field(default_factory=list, repr=False)
    sequences: list = field(default_factory=list, repr=False)
    events: list = field(default_factory=list, repr=False)
    end: dict = field(default_factory=dict, repr=False)
    branches: list = field(default_factory=list, repr=False)

    @property
    def rows(self) -> list[dict]:
        """The rows of every piece, in order, each with its ``piece`` index."""
        return [dict(r, piece=i) for i, br in enumerate(self.pieces) for r in br.rows]

    def as_branch(self):
        """Join the pieces into one :class:`workbench.continuation.BranchResult`.

        Rows (each with its ``piece`` index), points and special points (re-indexed)
        of every piece in order; the family's status and message; the last piece's
        problem.  Between two pieces the parameter jumps by the restart step
        (``SwitchOptions.restart_step``) past the located event that ends the first,
        unless the piece was continued back to the event (``SwitchOptions.back``):
        then its rows from the event on come first.
        """
        import dataclasses

        from .analysis import both_ways

        rows, points, specials, guesses, off = [], [], [], [], 0
        for i, br in enumerate(self.pieces):
            bk = self.events[i - 1].get("back") if 0 < i <= len(self.events) else None
            if bk is not None and len(bk.rows) > 2:
                # the piece continued back to the event comes first (both_ways: the
                # restart orbit once), without its last rows: the event itself on the
                # new sequence (a segment of length zero: the previous piece ends on
                # it) and the other points located there
                nb = len(bk.rows) - 1
                at = bk.rows[-1][self.parameter]
                while nb > 1 and abs(bk.rows[nb - 1][self.parameter] - at) <= 1e-9 * max(
                        1.0, abs(at)):
                    nb -= 1
                br = both_ways(dataclasses.replace(
                    bk, rows=bk.rows[:nb], points=bk.points[:nb],
                    special_points=[q for q in bk.special_points if q.index < nb],
                    guesses=[q for q in bk.guesses if q.index < nb]), br)
            rows += [dict(r, piece=i) for r in br.rows]
            points += list(br.points)
            specials += [dataclasses.replace(q, index=q.index + off)
                         for q in br.special_points]
            guesses += [dataclasses.replace(q, index=q.index + off) for q in br.guesses]
            off += len(br.rows)
        last = self.pieces[-1]
        return dataclasses.replace(last, status=self.status, message=self.message,
                                   rows=rows, points=points, special_points=specials,
                                   guesses=guesses)


def _keys(seq: Sequence[Transition]) -> list[tuple[str, str]]:
    return [(tr.source, tr.surface) for tr in seq]


def continue_hybrid(orbit: HybridOrbit, name: str, *,
                    path: Callable[[float], np.ndarray] | None = None,
                    value: float | None = None, direction: int = 1,
                    options: Any = None, param_scale: float = 1.0, progress=None,
                    on_event: str = "stop", switching: SwitchOptions | None = None):
    """Continue a hybrid orbit in a parameter with the pseudo-arclength driver.

    In ``name``, or along ``path`` (lambda = ``value`` at the start).  With
    ``on_event`` = 'stop' (the default) the branch ends where its segment sequence
    ends (:func:`end_at_event`): returns its
    :class:`workbench.continuation.BranchResult` (rows, special points LPC, BPC, PD,
    GRAZING, SLIDING, TRANSVERSAL, SEGMENT, USER; points are :class:`HybridPoint`).
    With 'switch' it goes on across every change of the sequence (GRAZING, TRANSVERSAL,
    SEGMENT), restarting on the new sequence read off a simulation from the located
    orbit (``switching``, :class:`SwitchOptions`), and returns a :class:`HybridFamily`
    of the pieces; at the onset of sliding (SLIDING) it goes on with a sliding segment
    of zero length (:func:`continue_through_sliding`; ``SwitchOptions.sliding`` False:
    it stops there); it stops at the parameter bounds, or where no orbit of another
    sequence is found.  A restart by simulation finds the new orbit where it attracts
    (the simulation settles on it); past an unstable orbit's event it finds the
    attractor instead, or nothing ('no_orbit', 'same_sequence').  Branch points (BPC)
    and period doublings (PD) are switched at by :func:`switch_hybrid`.
    """
    from .continuation import ContinuationOptions, continue_branch, tangent
    from .core import check_choice

    if direction not in (-1, 1):
        raise bad("direction", direction, "+1 or -1")
    check_choice("on_event", on_event, ("stop", "switch"))
    if on_event == "switch":
        return _continue_family(orbit, name, path, value, direction,
                                options or ContinuationOptions(), param_scale, progress,
                                switching or SwitchOptions())
    prob = HybridCycleProblem(orbit, name, path, value, param_scale)
    z0 = prob.z0
    W = prob.weights(z0)
    e = np.zeros(z0.size)
    e[-1] = float(direction)
    t0 = tangent(prob, z0, e, W)
    br = continue_branch(prob, z0, t0, options or ContinuationOptions(), progress)
    return end_at_event(br)


def _ending_event(br):
    """Return the located structure event that ended a branch, or None.

    Its first by arclength; SLIDING tied with TRANSVERSAL is the grazing impact, as in
    :func:`end_at_event`.
    """
    ev = [q for q in br.special_points if q.kind in STRUCTURE_TESTS and q.located
          and q.point is not None]
    if br.status != Status.STRUCTURE_MISMATCH or not ev:
        return None
    sp = min(ev, key=lambda q: q.index)
    tie = [q for q in ev if q.kind == "TRANSVERSAL"
           and abs(q.parameter - sp.parameter) <= 1e-8 * max(1.0, abs(sp.parameter))]
    return tie[0] if sp.kind == "SLIDING" and tie else sp


def _continue_family(orbit, name, path, value, direction, opts, param_scale, progress,
                     sw: SwitchOptions) -> HybridFamily:
    """Run the loop of :func:`continue_hybrid` with ``on_event`` = 'switch'."""
    pieces, sequences, events = [], [], []
    o, lam, d = orbit, value, direction
    end: dict = {}
    nxt = None                     # a piece already continued through an onset of sliding
    # the steps next to an event (through an onset of sliding, back to an event)
    fine = opts.replace(ds=min(opts.ds, sw.restart_step / 2),
                        ds_max=min(opts.ds_max, sw.restart_step))
    for _piece in range(sw.max_pieces):
        br = nxt if nxt is not None else continue_hybrid(
            o, name, path=path, value=lam, direction=d, options=opts,
            param_scale=param_scale, progress=progress)
        nxt = None
        pieces.append(br)
        sequences.append(_keys(o.sequence))
        sp = _ending_event(br)
        if sp is None:
            end = {"reason": "branch", "value": float(br.rows[-1][name]) if br.rows
                   else np.nan, "message": br.message}
            break
        lam_e = float(sp.parameter)
        if sp.kind == "SLIDING":
            if not sw.sliding:
                end = {"reason": "sliding", "value": lam_e, "message": (
                    f"sliding starts at {name} = {lam_e:.10g}: the family is not followed "
                    "onto the sliding orbits (SwitchOptions.sliding)")}
                break
            nxt, on = continue_through_sliding(br, options=fine, progress=progress)
            if nxt is None:
                end = {"reason": "sliding", "value": lam_e, "orbit": on, "message": (
                    f"sliding starts at {name} = {lam_e:.10g} and the onset does not solve "
                    f"with a sliding segment: {on.message}")}
                break
            events.append({"kind": sp.kind, "value": lam_e,
                           "restart": float(nxt.rows[0][name]) if nxt.rows else lam_e,
                           "before": sequences[-1], "after": _keys(on.sequence),
                           "orbit": sp.point.orbit(), "start": on})
            o = on
            continue
        seed = sp.point.orbit()
        t = np.asarray(sp.data.get("tangent", []), dtype=float)
        k = sp.index
        if t.size and t[-1] != 0:
            d = int(np.sign(t[-1]))
        elif k > 0:
            d = int(np.sign(br.rows[k][name] - br.rows[k - 1][name]) or d)
        lam_new = lam_e + d * sw.restart_step
        if not opts.p_min < lam_new < opts.p_max:
            end = {"reason": "range", "value": lam_e, "restart": lam_new, "message": (
                f"the segment sequence changes at {name} = {lam_e:.10g} ({sp.kind}), at "
                "the range's end")}
            break
        pv = br.problem.params(lam_new)
        new = orbit_from_simulation(seed.segments.model, seed.x0, seed.sequence[0].source,
                                    pv, t_transient=sw.restart_periods * seed.period,
                                    periods_max=sw.periods_max, rtol=sw.rtol,
                                    options=seed.segments.opts, max_step=sw.max_step)
        if new.status != Status.SUCCESS or _keys(new.sequence) == sequences[-1]:
            same = new.status == Status.SUCCESS
            end = {"reason": "same_sequence" if same else "no_orbit", "value": lam_e,
                   "restart": lam_new, "orbit": new, "message": (
                       f"the segment sequence ends at {name} = {lam_e:.10g} ({sp.kind}) and "
                       f"no orbit of another sequence was found at {name} = {lam_new:.10g}"
                       f": {new.message}")}
            break
        events.append({"kind": sp.kind, "value": lam_e, "restart": lam_new,
                       "before": sequences[-1], "after": _keys(new.sequence),
                       "orbit": seed, "start": new})
        o, lam = new, (lam_new if path is not None else None)
        if sw.back:
            bk = continue_hybrid(o, name, path=path, value=lam, direction=-d, options=fine,
                                 param_scale=param_scale, progress=progress)
            events[-1]["back"] = bk
            events[-1]["value_back"] = (float(bk.rows[-1][name]) if
                                        _ending_event(bk) is not None else None)
    else:
        end = {"reason": "max_pieces", "value": events[-1]["value"] if events else np.nan,
               "message": f"stopped after {sw.max_pieces} segment sequences "
               "(SwitchOptions.max_pieces)"}
    branches = [{"kind": q.kind, "value": float(q.parameter), "piece": i,
                 "branch": switch_hybrid(br, q, opts, progress=progress)}
                for i, br in enumerate(pieces) for q in br.special_points
                if q.kind in sw.branch_points and q.located and q.point is not None]
    last = pieces[-1]
    status = last.status if end["reason"] == "branch" else (
        Status.SUCCESS if end["reason"] in ("sliding", "range", "max_pieces")
        else Status.STRUCTURE_MISMATCH)
    msg = (f"{len(pieces)} segment sequence(s), {len(events)} change(s)"
           + "".join(f"; {e['kind']} at {name} = {e['value']:.10g}: {len(e['before'])} -> "
                     f"{len(e['after'])} segments" for e in events)
           + f"; end: {end['message']}")
    msg += "".join(f"; {b['kind']} at {name} = {b['value']:.10g} switched: "
                   f"{b['branch'].status}, {len(b['branch'].rows)} points" for b in branches)
    return HybridFamily(status=status, message=msg, options=sw, parameter=name,
                        pieces=pieces, sequences=sequences, events=events, end=end,
                        branches=branches)


def switch_hybrid(branch, special, options: Any = None, *, direction: int = 1,
                  ds: float | None = None, progress=None):
    """Switch onto the other branch at a located BPC or PD of a hybrid branch.

    ``branch`` is the :class:`workbench.continuation.BranchResult` of
    :func:`continue_hybrid` and ``special`` one of its located special points.  At a
    BPC (a branch point of hybrid cycles: a symmetry-breaking pitchfork, a
    transcritical point) the new branch leaves along the second null vector of the
    bordered collocation Jacobian (:func:`workbench.continuation.switch_onto`); at a PD
    the orbit is taken twice (its segment sequence repeated, the durations and the
    tangent too), where the doubled family meets the double cover at a simple branch
    point, and the null vector there is the direction of the doubled orbits (the -1
    eigenvector of the monodromy, alternating in sign between the two copies).
    ``direction`` (+1 or -1) chooses between the two senses (the mirror images at a
    pitchfork, the two phases of the doubled orbit).  Returns the new branch, its row 0
    the special point, ended at a change of its sequence (:func:`end_at_event`).
    """
    from .continuation import ContinuationOptions, switch_onto

    prob = getattr(branch, "problem", None)
    if not isinstance(prob, HybridCycleProblem):
        raise bad("branch", type(prob).__name__, "the branch of continue_hybrid")
    if (getattr(special, "kind", None) not in ("BPC", "PD")
            or not isinstance(special.point, HybridPoint)
            or "tangent" not in special.data):
        raise bad("special", getattr(special, "kind", special),
                  "a BPC or PD point located on the branch")
    if direction not in (-1, 1):
        raise bad("direction", direction, "+1 or -1")
    opts = options or ContinuationOptions()
    pt = special.point
    z, t = pt.z.copy(), np.asarray(special.data["tangent"], dtype=float).copy()
    seg = pt.segments
    if special.kind == "PD":
        seg2 = Segments(seg.model, seg.seq + seg.seq, seg.opts)
        nb = seg.S * seg.block

        def twice(v):
            return np.concatenate([v[:nb], v[:nb], v[nb:-1], v[nb:-1], v[-1:]])

        z, t = twice(z), twice(t)
        seg = seg2
    start = analyse(seg, z[:-1], pt.parameters)
    # past a pitchfork a state that was constant (0) on the old branch moves as a whole
    # (z ~ sqrt(mu)) and hardly along an orbit: measured by its size, not its range
    problem = HybridCycleProblem(start, prob.name, prob.path, float(z[-1]),
                                 prob.param_scale, prob.fd_step, prob.graze_tol,
                                 "size" if special.kind == "BPC" else prob.state_scale)
    br = switch_onto(problem, z, t, special.kind, opts, direction=direction, ds=ds,
                     progress=progress)
    return end_at_event(br)


#: the tests whose zero ends the assumed segment sequence (module notes)
STRUCTURE_TESTS = ("GRAZING", "SLIDING", "TRANSVERSAL", "SEGMENT")


def end_at_event(br):
    """End a hybrid branch at the located event that ended its segment sequence.

    When the branch ended ('structure_mismatch') on a step whose new orbit left the
    sequence (a guard crossed inside a segment, a sliding switch, an end reached from
    the wrong side, a vanished segment) and that step located the event (a zero of
    GRAZING, SLIDING, TRANSVERSAL or SEGMENT, by Brent's method on the arclength), the
    rows after the event (orbits that are not orbits of the hybrid system) are dropped:
    the branch's last row is the event, and the message says which segment and surface
    and where.  Otherwise the branch is returned as it is.
    """
    import dataclasses

    rows = br.rows
    if br.status != Status.STRUCTURE_MISMATCH or len(rows) < 2 or _valid(rows[-1]):
        return br
    step = rows[-1].get("step")
    ev = [sp for sp in br.special_points if sp.kind in STRUCTURE_TESTS and sp.located
          and rows[sp.index].get("step") == step]
    if not ev:
        return br
    sp = min(ev, key=lambda q: q.index)
    tie = [q for q in ev if q.kind == "TRANSVERSAL"
           and abs(q.parameter - sp.parameter) <= 1e-8 * max(1.0, abs(sp.parameter))]
    if sp.kind == "SLIDING" and tie:
        # an impact grazing its stop: the velocity before and after the reset vanish
        # together (v+ = -r v-), SLIDING with TRANSVERSAL; the grazing names it
        sp = tie[0]
    k, row, name = sp.index, rows[sp.index], br.parameter
    where = f"{name} = {row[name]:.10g}"
    if sp.kind == "GRAZING":
        j = row["grazing_segment"]
        what = (f"interior grazing at {where}: segment {j} touches the surface "
                f"{row['grazing_surface']!r} {row['grazing_time']:.6g} after its start "
                f"(margin {row['tests']['GRAZING']:.1e}); beyond it the segment crosses "
                "the surface there")
    elif sp.kind == "TRANSVERSAL":
        what = (f"grazing at {where}: segment {row['grazing_switch']} reaches its surface "
                f"tangentially (h_x f = {row['tests']['TRANSVERSAL']:.1e})")
    elif sp.kind == "SLIDING":
        what = f"sliding starts at {where} (margin {row['tests']['SLIDING']:.1e})"
    else:
        what = f"a segment vanishes at {where} (T_j / T = {row['tests']['SEGMENT']:.1e})"
    msg = (f"{what}, period {row['period']:.10g}: the segment sequence changes there and "
           f"the branch ends ({k + 1} points)")
    return dataclasses.replace(br, message=msg, rows=rows[:k + 1], points=br.points[:k + 1],
                               special_points=[q for q in br.special_points
                                               if q.index <= k])


def _valid(row: dict) -> bool:
    """Whether a branch row is an orbit of its segment sequence.

    Its status is 'success' and the structure tests are positive.
    """
    t = row["tests"]
    return row["status"] == "success" and all(t[k] > 0 for k in STRUCTURE_TESTS)


# ------------------------------------------------------- through the onset of sliding
def insert_sliding(orbit: HybridOrbit, switch: int) -> HybridOrbit:
    """Return the orbit with a sliding segment of zero length after switch ``switch``.

    At the onset of sliding (the SLIDING test zero at switch j: the field of the next
    mode m' is tangent to the surface there, h_x f_{m'} = 0) the crossing (m, s) -> m'
    becomes an entry into sliding on s (:meth:`HybridModel.sliding_mode`) followed by
    the exit into m' where a leaves [0, 1] (h_x f_{m'} = 0, the exit event): the
    grazing-sliding transition (di Bernardo et al. 2008, Sect. 2.3), where the new
    segment has zero length.  The new sequence has S + 1 segments, the sliding one with
    all its nodes at the switch point and duration 0; solved by :func:`solve_orbit` at
    the orbit's parameters (off the onset, Newton moves the sliding duration to the
    sign of the side: negative before the onset).  :func:`continue_through_sliding`
    solves the onset itself on the new sequence.
    """
    new, w1, pv = _with_sliding(orbit, switch)
    return solve_orbit(new, w1, pv)


def _with_sliding(orbit: HybridOrbit, switch: int) -> tuple[Segments, np.ndarray,
                                                            np.ndarray]:
    """Return the segments and unknowns of :func:`insert_sliding` (not solved)."""
    _solved(orbit)
    seg, w, pv = orbit.segments, orbit.w, orbit.parameters
    if isinstance(switch, bool) or not isinstance(switch, (int, np.integer)) \
            or not 0 <= switch < seg.S:
        raise bad("switch", switch, f"an integer in [0, {seg.S - 1}]")
    model, tr = seg.model, seg.seq[switch]
    if tr.source in model.sliding or tr.target in model.sliding:
        raise bad("switch", switch, "a crossing between two ordinary modes (not into or "
                  "out of sliding)")
    m, mp = tr.source, tr.target
    minus, plus = (mp, m) if tr.direction < 0 else (m, mp)
    sm = model.sliding_mode(tr.surface, minus, plus)     # checks the crossing
    exit_ = model.transitions[(sm, f"{sm}.exit-" if mp == minus else f"{sm}.exit+")]
    seq = seg.seq[:switch + 1] + [exit_] + seg.seq[switch + 1:]
    seq[switch] = model.transition(m, tr.surface, sm)
    new = Segments(model, seq, seg.opts)
    Xs = [seg.X(w, j) for j in range(seg.S)]
    xp = np.array(model.R[(m, tr.surface)](Xs[switch][-1], pv), dtype=float).ravel()
    Xs.insert(switch + 1, np.tile(xp, (new.nodes, 1)))
    T = list(seg.durations(w))
    T.insert(switch + 1, 0.0)
    return new, new.pack(Xs, T), pv


def _solve_onset(seg: Segments, w: np.ndarray, j: int, prob: "HybridCycleProblem",
                 lam: float) -> tuple[HybridOrbit, float]:
    """Solve G(w, lambda) = 0 with T_j = 0 and lambda free.

    The onset of sliding on the sequence with the sliding segment j; returns (orbit,
    lambda).
    """
    o1 = analyse(seg, w, prob.params(lam))
    pb = HybridCycleProblem(o1, prob.name, prob.path, lam, prob.param_scale)
    iT = seg.S * seg.block + j
    scale = max(_state_scale(seg, w), 1e-12)

    def fj(z, jac=True):
        G = np.concatenate([pb.residual(z), [z[iT]]])
        if not jac:
            return G, None
        e = sp.csc_matrix(([1.0], ([0], [iT])), shape=(1, z.size))
        return G, sp.vstack([pb.jacobian(z), e], format="csc")

    rep = newton(fj, pb.z0, _SparseSolve(), tol=seg.opts.tol * scale,
                 max_iter=seg.opts.max_iter, backtrack=8)
    z = rep.w.copy()
    z[iT] = 0.0             # its equation (linear: exact to rounding after one step)
    o = analyse(seg, z[:-1], pb.params(z[-1]), rep.residual)
    if not rep.converged and not rep.residual <= 1e3 * seg.opts.tol * scale:
        o = HybridOrbit(**{**_fields(o), "status": Status.NOT_CONVERGED,
                           "message": f"the onset of sliding on the new sequence: Newton "
                           f"did not converge (residual {rep.residual:.2e}, {rep.failure})"})
    return o, float(z[-1])


def continue_through_sliding(br, *, options: Any = None, progress=None):
    """Continue a hybrid branch that ended at the onset of sliding on the new sequence.

    ``br``: a branch of :func:`continue_hybrid` whose last row is a located SLIDING
    point (:func:`end_at_event`).  The crossing whose SLIDING margin vanishes there gains
    a sliding segment of zero length (:func:`insert_sliding`), the onset is solved again
    on the new sequence (Newton on G(w, lambda) = 0 with the sliding duration held at 0,
    lambda free), and the branch is continued from it in the same direction of the
    parameter (the sliding duration grows from 0) by :func:`continue_hybrid`, with
    ``options`` (default those of ``br``).  Returns (the new branch, the orbit at the
    onset on the new sequence); the branch is None when ``br`` has no located SLIDING
    end or the onset does not solve on the new sequence (the orbit's status and message
    say why).
    """
    prob = br.problem
    if not isinstance(prob, HybridCycleProblem):
        raise bad("br", type(prob).__name__, "a branch of continue_hybrid")
    rows = br.rows
    ev = [q for q in br.special_points if q.kind == "SLIDING" and q.located
          and q.index == len(rows) - 1 and q.point is not None]
    if not ev or len(rows) < 2:
        return None, HybridOrbit(status=Status.INVALID, message="the branch does not end "
                                 "at a located onset of sliding", options=prob.seg.opts)
    at = ev[0].point.orbit()
    j = int(np.argmin([s["slide_margin"] for s in at.switches]))
    seg, w1, _pv = _with_sliding(at, j)
    o, lam = _solve_onset(seg, w1, j + 1, prob, float(ev[0].point.value))
    if o.status != Status.SUCCESS:
        return None, o
    direction = 1 if rows[-1][prob.name] > rows[-2][prob.name] else -1
    new = continue_hybrid(o, prob.name, path=prob.path,
                          value=None if prob.path is None else lam, direction=direction,
                          options=options or br.options, param_scale=prob.param_scale,
                          progress=progress)
    return new, o
