"""Branch tables: the column schema of each kind, one labelling and rendering routine.

No matplotlib here.  A branch's rows
(:attr:`workbench.continuation.BranchResult.rows`) are dicts keyed by the columns of
:data:`SCHEMA` for its kind, with ``{p}`` the continuation parameter, ``{q}`` the second
parameter of a two-parameter curve and ``{s}`` each state.  Every row also carries its
provenance: ``step`` (0 for a start row), ``ds`` (the arclength step that reached it;
None for a start row and for a special point located inside a step) and ``newton``
(the corrector's Newton iterations, None where ``ds`` is).

The same rows feed three renderings: :func:`summary_rows` (``summary.json`` of an
analysis, :meth:`workbench.analysis.AnalysisResult.summary`), :func:`branch_table`
(the ``branch_*`` tables of ``workbench continue``) and :func:`special_points` /
:func:`special_points_table` (the special points, labelled once: HB1, LPC1, UZ1);
:func:`select_rows` and :func:`special_rows` give a curve's rows and points in chosen
columns (the two-parameter curves of a problem's summary), checked against the kind's
:func:`schema` when it is given (a Hopf curve: ``hopf_curve``; a fold or branch-point
curve of cycles: ``cycle_curve``).  :func:`stability_runs` splits a branch into its
stable and unstable runs as the figures draw them
(:func:`workbench.plotting.plot_segments`), and :func:`drawn_styles` names the styles
drawn, for a caption built without drawing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from .core import bad, jsonable


@dataclass(frozen=True)
class BranchColumn:
    """One column of a branch kind's schema.

    Parameters
    ----------
    key : str
        The key in a row; ``{p}``, ``{q}`` and ``{s}`` stand for the continuation
        parameter, the second parameter of a curve and each state (one column per state).
    meaning : str
        What the column holds.
    kind : str
        The type of a cell: 'float', 'int', 'bool', 'str', 'vector' (states) or
        'complex' (eigenvalues, multipliers).
    """

    key: str
    meaning: str
    kind: str = "float"

    def keys(self, parameter: str, states: Sequence[str], other: str = "") -> list[str]:
        """Return the row keys of this column for one branch (one per state for ``{s}``)."""
        if "{s}" in self.key:
            return [self.key.format(s=s, p=parameter, q=other) for s in states]
        return [self.key.format(p=parameter, q=other, s="")]


#: Provenance of every row (module notes).
PROVENANCE = (
    BranchColumn("step", "the continuation step that reached the row (0: start)", "int"),
    BranchColumn("ds", "the arclength step that reached the row (None: start or located)"),
    BranchColumn("newton", "the corrector's Newton iterations (None where ds is)", "int"),
    BranchColumn("special", "the kind of special point on this row, if any", "str"),
)

#: The columns of a periodic orbit, shared by the kinds ``cycle`` (a branch of cycles)
#: and ``cycle_curve`` (a two-parameter curve of LPC or BPC points of cycles).
ORBIT = (
    BranchColumn("period", "the period"),
    BranchColumn("{s}_max", "the maximum of each state over the orbit"),
    BranchColumn("{s}_min", "the minimum of each state over the orbit"),
    BranchColumn("multipliers", "the Floquet multipliers (the trivial one included)",
                 "complex"),
    BranchColumn("stable", "all non-trivial |mu| < 1", "bool"),
)

#: The distance of the computed trivial multiplier from 1 (both cycle kinds).
TRIVIAL_ERROR = BranchColumn("trivial_error", "|mu_trivial - 1|")

#: The columns of each branch kind (the keys of its rows besides ``tests``, the test
#: functions, and the kind's internal diagnostics).
SCHEMA: dict[str, tuple[BranchColumn, ...]] = {
    "equilibrium": (
        BranchColumn("{p}", "the continuation parameter"),
        BranchColumn("x", "the equilibrium", "vector"),
        BranchColumn("eigenvalues", "the eigenvalues of the Jacobian", "complex"),
        BranchColumn("stable", "all Re lambda < 0", "bool"),
        BranchColumn("n_unstable", "eigenvalues with Re lambda > 0", "int"),
    ) + PROVENANCE,
    "cycle": (
        BranchColumn("{p}", "the continuation parameter"),
    ) + ORBIT + (
        BranchColumn("n_unstable", "multipliers with |mu| > 1", "int"),
        BranchColumn("accurate", "the orbit is resolved and its multipliers trusted",
                     "bool"),
        TRIVIAL_ERROR,
        BranchColumn("ntst", "mesh intervals", "int"),
    ) + PROVENANCE,
    "hopf_curve": (
        BranchColumn("{p}", "the first parameter (of the Hopf point)"),
        BranchColumn("{q}", "the second parameter"),
        BranchColumn("omega", "the Hopf frequency"),
        BranchColumn("x", "the equilibrium", "vector"),
        BranchColumn("eigenvalues", "the eigenvalues of the Jacobian", "complex"),
        BranchColumn("l1_kuznetsov", "the first Lyapunov coefficient (Kuznetsov)"),
    ) + PROVENANCE,
    "cycle_curve": (
        BranchColumn("{p}", "the first parameter (of the cycle branch's LPC or BPC point)"),
        BranchColumn("{q}", "the second parameter"),
    ) + ORBIT + (
        TRIVIAL_ERROR,
        BranchColumn("amplitude", "the largest peak-to-peak range of a state (the curve "
                     "ends where it falls below amplitude_min)"),
        BranchColumn("normal_form_b", "fold curves (LPC) only: the normal-form "
                     "coefficient whose zero is a cusp of cycles (CPC)"),
    ) + PROVENANCE,
}

#: Special-point kinds reported in a diagram (user points, USER, are reported too,
#: labelled UZ1, ...; BOUND rows are not).
REPORTED = ("HB", "LP", "BP", "LPC", "BPC", "PD", "NS")


def schema(kind: str, parameter: str, states: Sequence[str], other: str = "") -> list[str]:
    """Return the row keys of a branch of ``kind`` (:data:`SCHEMA`) in order.

    Parameters
    ----------
    kind : {"equilibrium", "cycle", "hopf_curve", "cycle_curve"}
    parameter : str
        The continuation parameter.
    states : sequence of str
        The model's states.
    other : str
        The second parameter of a curve.

    Returns
    -------
    list of str
    """
    return [k for c in SCHEMA[kind] for k in c.keys(parameter, states, other)]


def point_label(row: dict) -> str:
    """Return the label of a row in a table's ``point`` column: its special point's kind."""
    return row.get("special") or ""


def stability_runs(stable: Sequence[bool | None]) -> list[tuple[int, int, bool]]:
    """Split a branch into the runs drawn in one style (stable solid, unstable dashed).

    A point of unknown stability (None) joins the run of the next point (of the previous
    one at the end; stable if every point is None).  Each run but the last is drawn up
    to the first point of the next run, so that the curve has no gap.

    Parameters
    ----------
    stable : sequence of bool or None
        The stability of each point of the branch.

    Returns
    -------
    list of (int, int, bool)
        ``(start, stop, stable)``: the points ``start:stop`` drawn in one style.
    """
    st = [bool(s) if s is not None else None for s in stable]
    for i in range(len(st)):
        if st[i] is None:
            st[i] = st[i + 1] if i + 1 < len(st) and st[i + 1] is not None else (
                st[i - 1] if i > 0 else True)
    runs, start = [], 0
    for i in range(1, len(st) + 1):
        if i == len(st) or st[i] != st[start]:
            runs.append((start, i + 1 if i < len(st) else i, bool(st[start])))
            start = i
    return runs


#: special points where a branch changes stability, the reported bifurcations: their
#: own row is marginal (an eigenvalue or multiplier on the boundary, its computed sign
#: is rounding)
MARGINAL = REPORTED


def drawing_stability(rows: Sequence[Mapping]) -> list[bool | None]:
    """Return the stability to draw a branch's rows with.

    A row located at a special point where the stability changes (:data:`MARGINAL`) is
    drawn as unknown (None), so that it joins the run after it and the run before it
    ends on it (:func:`stability_runs`): the line style changes at the bifurcation, not
    at the next computed point.

    Parameters
    ----------
    rows : sequence of mapping
        Branch rows with ``stable`` and, at located points, ``special`` (the kind).

    Returns
    -------
    list of bool or None
    """
    return [None if r.get("special") in MARGINAL else r.get("stable") for r in rows]


def drawn_styles(stable: Sequence[bool | None]) -> tuple[str, ...]:
    """Return the styles a branch is drawn with as lines.

    What :func:`workbench.plotting.plot_segments` returns and a caption names: a style
    counts once a run of it (:func:`stability_runs`) has two points or more.

    Parameters
    ----------
    stable : sequence of bool or None
        The stability of each point of the branch.

    Returns
    -------
    tuple of str
        ``"stable"`` and/or ``"unstable"``, in the order they first appear.
    """
    out: list[str] = []
    for start, stop, s in stability_runs(stable):
        name = "stable" if s else "unstable"
        if stop - start > 1 and name not in out:
            out.append(name)
    return tuple(out)


def _pairs(values: Iterable) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in values]


def summary_rows(br: Any, states: Sequence[str]) -> list[dict]:
    """Return the rows of a branch as plain dicts (``summary.json``).

    Parameters
    ----------
    br : BranchResult
    states : sequence of str
        The model's states.

    Returns
    -------
    list of dict
        The parameter, ``stable``; for cycles the period, ``max``/``min`` per state and
        the multipliers as [re, im]; for equilibria ``x`` per state and the eigenvalues;
        ``special`` on the rows of a reported special point (or a user point).
    """
    par = br.parameter
    out = []
    for r in br.rows:
        row = {par: r[par], "stable": r.get("stable")}
        if br.kind == "cycle":
            row["period"] = r.get("period")
            row["max"] = {s: r.get(f"{s}_max") for s in states}
            row["min"] = {s: r.get(f"{s}_min") for s in states}
            row["multipliers"] = _pairs(r.get("multipliers", []))
        else:
            row["x"] = dict(zip(states, map(float, r["x"]), strict=False))
            row["eigenvalues"] = _pairs(r["eigenvalues"])
        if r.get("special") in REPORTED + ("USER",):
            row["special"] = r["special"]
        out.append(row)
    return out


def _checked(keys: Sequence[str], columns: Sequence[str] | None) -> Sequence[str]:
    """``keys``, each refused in one line unless it is one of ``columns`` (if given)."""
    if columns is None:
        return keys
    for k in keys:
        if k not in columns:
            raise bad("keys", k, "a column of the branch kind's schema: "
                      + ", ".join(columns))
    return keys


def select_rows(rows: Iterable[dict], keys: Sequence[str],
                derived: Mapping[str, Callable[[dict], Any]] | None = None, *,
                columns: Sequence[str] | None = None) -> list[dict]:
    """Return chosen columns of rows as plain dicts (a curve's rows in ``summary.json``).

    Parameters
    ----------
    rows : iterable of dict
        A branch's rows (``BranchResult.rows``).
    keys : sequence of str
        The columns kept, in order (a missing one is None).
    derived : mapping of str to callable, optional
        More columns computed from each row (e.g. an angle in degrees).
    columns : sequence of str, optional
        The columns of the rows' kind (:func:`schema`); a key outside them is refused.

    Returns
    -------
    list of dict

    Raises
    ------
    InputError
        A key that is not one of ``columns``.
    """
    derived = derived or {}
    keys = _checked(keys, columns)
    return [{**{k: r.get(k) for k in keys}, **{k: f(r) for k, f in derived.items()}}
            for r in rows]


def special_rows(br: Any, kinds: Sequence[str], keys: Sequence[str], *,
                 columns: Sequence[str] | None = None) -> list[dict]:
    """Return the special points of ``kinds`` on a branch with chosen columns of their rows.

    Parameters
    ----------
    br : BranchResult
    kinds : sequence of str
        The kinds kept (GH, BT, ZH on a Hopf curve; CPC on a fold curve of cycles).
    keys : sequence of str
        The columns of the point's row.
    columns : sequence of str, optional
        The columns of the branch's kind (:func:`schema`); a key outside them is refused.

    Returns
    -------
    list of dict
        ``{"kind": ..., key: value, ...}`` in the order found (guesses excluded).

    Raises
    ------
    InputError
        A key that is not one of ``columns``.
    """
    keys = _checked(keys, columns)
    return [{"kind": sp.kind, **{k: br.rows[sp.index].get(k) for k in keys}}
            for sp in br.special_points if sp.kind in kinds and sp.located]


def special_points(branches: Iterable, parameter: str, states: Sequence[str]) -> list[dict]:
    """Return the labelled special points of an analysis's branches as plain dicts.

    Parameters
    ----------
    branches : iterable of (label, from, BranchResult)
    parameter : str
    states : sequence of str

    Returns
    -------
    list of dict
        Each with its kind, label, parameter value (under the parameter's own name) and
        branch, plus omega, the period, l1 and the criticality at HB points, ``x`` at
        equilibrium points, the period and multipliers at cycle points, and
        ``note: 'guess'`` where the point was bracketed but not located.
    """
    out = []
    for lab, _frm, br in branches:
        for sp in br.special_points:
            if sp.kind not in REPORTED + ("USER",) or not sp.label:
                continue
            d = {"kind": sp.kind, "label": sp.label, parameter: sp.parameter, "branch": lab}
            if not sp.located:
                d["note"] = "guess"
            row = br.rows[sp.index]
            if sp.kind == "HB":
                d.update({k: sp.data.get(k) for k in ("omega", "period", "l1_kuznetsov",
                                                      "l1_matcont", "criticality")})
            if br.kind == "equilibrium":
                d["x"] = dict(zip(states, map(float, row["x"]), strict=False))
            else:
                d["period"] = row.get("period")
                d["multipliers"] = _pairs(row.get("multipliers", []))
            out.append(jsonable(d))
    return out


def special_points_table(points: list[dict], parameter: str, punit: str, title: str):
    """Return the special points (:func:`special_points`) as a Table.

    Parameters
    ----------
    points : list of dict
    parameter : str
    punit : str
        The parameter's unit.
    title : str
        The table's caption.

    Returns
    -------
    Table
    """
    from .report import Column, Table

    t = Table("special_points", title,
              [Column("label"), Column("kind"), Column("branch"),
               Column(parameter, punit, ".10g"), Column("omega", "", ".10g"),
               Column("period", "", ".10g"),
               Column("l1 (Kuznetsov)", "", ".6g", tex=r"$\ell_1$ (Kuznetsov)"),
               Column("criticality")],
              notes=r"$\ell_1$ in Kuznetsov's convention ($\|q\| = 1$); MATCONT's is "
                    r"$\omega$ times it")
    for d in points:
        t.add(d["label"], d["kind"], d["branch"], d[parameter], d.get("omega"),
              d.get("period"), d.get("l1_kuznetsov"), d.get("criticality"))
    return t


def branch_table(label: str, frm: str | None, br: Any, model: Any, title_name: str):
    """Return one branch as a :class:`~workbench.report.Table` (``branch_<label>``).

    Parameters
    ----------
    label, frm : str
        The branch's label and that of the special point it started at.
    br : BranchResult
    model : Model
        The model (its states, units and parameter units).
    title_name : str
        The model's name as typeset in the caption.

    Returns
    -------
    Table
        Cycles: the parameter, the period, max/min per state, max |mu| of the
        non-trivial multipliers, ``stable`` and the special point; equilibria: the
        parameter, x per state, max Re lambda, ``stable`` and the special point.
    """
    from .notation import symbol
    from .report import Column, Table

    par = br.parameter
    unit = {s: u for s, u in zip(model.states, model.state_units, strict=True)}
    punit = model.parameters[par].unit if par in model.parameters else ""

    def env(s: str, e: str) -> Column:      # the max or min of a state over a cycle
        sym = symbol(s)
        return Column(f"{s} {e}", unit.get(s, ""), ".8g",
                      tex=f"${sym}^{{\\{e}}}$" if sym else None)

    if br.kind == "cycle":
        from .collocation import nontrivial

        cols = [Column(par, punit, ".10g"), Column("period", "", ".10g")] + [
            env(s, e) for s in model.states for e in ("max", "min")
        ] + [Column("max |mu|", "", ".6g", tex=r"$\max|\mu|$"), Column("stable"),
             Column("point")]
        t = Table(f"branch_{label}", f"Cycle branch {label} of {title_name} (from {frm})",
                  cols)
        for r in br.rows:
            mu = np.asarray(r.get("multipliers", []))
            nt = nontrivial(mu) if mu.size else mu
            t.add(r[par], r.get("period"),
                  *[r.get(f"{s}_{e}") for s in model.states for e in ("max", "min")],
                  float(np.max(np.abs(nt))) if nt.size else None, r.get("stable"),
                  point_label(r))
        return t
    cols = [Column(par, punit, ".10g")] + [Column(s, unit.get(s, ""), ".8g")
                                           for s in model.states] \
        + [Column("max Re lambda", "", ".6g", tex=r"$\max\,\mathrm{Re}\,\lambda$"),
           Column("stable"), Column("point")]
    t = Table(f"branch_{label}", f"Equilibrium branch {label} of {title_name}", cols)
    for r in br.rows:
        t.add(r[par], *map(float, r["x"]), float(np.max(r["eigenvalues"].real)),
              r.get("stable"), point_label(r))
    return t
