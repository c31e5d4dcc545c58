"""Plotting layer (matplotlib).  Reads result objects; compute modules never import this.

Figures are written as PDF with TrueType fonts (``pdf.fonttype = 42``, journals reject
Type 3) and as PNG for quick looks.  The workbench's style is applied with
``plt.rc_context(STYLE)`` around each figure it builds and saves (:func:`style`); the
user's global ``rcParams`` and backend are never changed.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

import matplotlib.pyplot as plt
from cycler import cycler

#: Okabe & Ito's colour-blind-safe palette (blue, vermilion, green, purple, orange, sky
#: blue, black); every curve also gets its own line style, so none is told apart by
#: colour alone.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1)), (0, (8, 2)))
#: Print widths (in): a column and the page of a two-column journal.
COLUMN, PAGE = 3.5, 7.2

#: The workbench's paper style (applied inside :func:`style`): 8 pt text at print size,
#: STIX (Times-like) text and math, thin lines, the palette with line styles.
STYLE = {
    "pdf.fonttype": 42, "ps.fonttype": 42, "figure.dpi": 150, "savefig.dpi": 200,
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 7,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "font.family": "serif",
    "font.serif": ["STIXGeneral", "DejaVu Serif"], "mathtext.fontset": "stix",
    "axes.prop_cycle": cycler(color=PALETTE) + cycler(linestyle=LINESTYLES),
    "lines.linewidth": 1.0, "lines.markersize": 4, "axes.linewidth": 0.6,
    "grid.linewidth": 0.4, "axes.grid": True, "grid.alpha": 0.3,
    "xtick.direction": "in", "ytick.direction": "in", "xtick.major.width": 0.6,
    "ytick.major.width": 0.6, "legend.framealpha": 0.9, "legend.handlelength": 2.4,
    "legend.borderaxespad": 0.3, "figure.constrained_layout.use": True,
    "savefig.pad_inches": 0.02,
}


@contextmanager
def style():
    """Apply :data:`STYLE` for the figures built and saved inside the block."""
    with plt.rc_context(STYLE):
        yield


#: A branch's stable part is solid, its unstable part dashed (AUTO, MATCONT).
STABLE = dict(color=PALETTE[0], lw=1.2, ls="-")
UNSTABLE = dict(color=PALETTE[0], lw=1.0, ls="--")


def save_figure(fig, stem: Path) -> list[Path]:
    """Save ``fig`` as ``stem.pdf`` and ``stem.png`` and close it."""
    stem = Path(stem)
    # append, not with_suffix: names such as "fig11_disturbance_0.5" contain dots
    paths = [stem.parent / f"{stem.name}.pdf", stem.parent / f"{stem.name}.png"]
    # no creation date or version stamp: the same figure gives the same bytes, so
    # re-solving on one commit leaves tracked results unchanged
    meta = {"pdf": {"CreationDate": None, "Producer": None, "Creator": None},
            "png": {"Software": None}}
    for p in paths:
        fig.savefig(p, metadata=meta[p.suffix[1:]])
    plt.close(fig)
    return paths


def figure(nrows: int = 1, ncols: int = 1, width: float | str = "column",
           height: float | None = None, **kw):
    """A new figure and axes array, sized for print.

    ``width`` is ``"column"`` (3.5 in), ``"page"`` (7.2 in) or inches; a wider request is
    scaled down to the page with its aspect ratio kept.  ``height`` defaults to a
    golden-ratio panel height."""
    w = {"column": COLUMN, "page": PAGE}.get(width, width) if isinstance(width, str) \
        else float(width)
    h = float(height) if height is not None else min(w / ncols, COLUMN) / 1.5 * nrows
    if w > PAGE:
        w, h = PAGE, h * PAGE / w
    return plt.subplots(nrows, ncols, figsize=(w, h), squeeze=False, **kw)


def mark_point(ax, x: float, y: float, kind: str, text: str, xytext=(4, 4), **kw) -> None:
    """A special point: its marker (:data:`MARKERS`) and a label with its kind and value,
    drawn above the curves (AUTO's and MATCONT's convention)."""
    ax.plot(x, y, MARKERS.get(kind, "o"), mfc="white", mec="k", mew=0.8, ms=5, zorder=6,
            ls="none", **kw)
    ax.annotate(text, (x, y), textcoords="offset points", xytext=xytext, fontsize=6.5,
                zorder=7, bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none",
                                    alpha=0.8))


def plot_segments(ax, x, y, stable, label: str = "", **kw):
    """Plot a branch with stable parts solid and unstable parts dashed.

    ``stable`` is a boolean per point (None for points of unknown stability, which join
    the neighbouring segment)."""
    import numpy as np

    x, y = np.asarray(x, float), np.asarray(y, float)
    st = [bool(s) if s is not None else None for s in stable]
    for i in range(len(st)):
        if st[i] is None:
            st[i] = st[i + 1] if i + 1 < len(st) and st[i + 1] is not None else (
                st[i - 1] if i > 0 else True)
    start = 0
    first = {True: True, False: True}
    for i in range(1, len(st) + 1):
        if i == len(st) or st[i] != st[start]:
            style = dict(STABLE if st[start] else UNSTABLE)
            style.update(kw)
            lab = (f"{label} ({'stable' if st[start] else 'unstable'})"
                   if label and first[st[start]] else None)
            first[st[start]] = False
            ax.plot(x[start:i + 1 if i < len(st) else i], y[start:i + 1 if i < len(st) else i],
                    label=lab, **style)
            start = i
    return ax


def plot_fit(panels, model: str = "identified model", trim: int = 0):
    """Measured against predicted signals, with the error (same unit) below each panel.

    ``panels``: sequence of (t, measured, predicted, symbol, unit, panel title), the
    symbol in math (``"$q_4$"``).  ``trim`` samples are left out at both ends (a
    smoothing differentiator's end effect)."""
    import numpy as np

    n = len(panels)
    fig, ax = figure(2, n, "page" if n > 1 else "column", 3.0, sharex="col",
                     gridspec_kw={"height_ratios": [2, 1]})
    for j, (t, y, yhat, sym, unit, ptitle) in enumerate(panels):
        sl = slice(trim, len(t) - trim if trim else None)
        t, y, yhat = np.asarray(t)[sl], np.asarray(y)[sl], np.asarray(yhat)[sl]
        ax[0, j].plot(t, y, lw=0.7, label="measurement")
        ax[0, j].plot(t, yhat, lw=0.7, label=f"{model} (the difference is below)")
        ax[0, j].set_ylabel(f"{sym} [{unit}]")
        if ptitle:
            ax[0, j].set_title(ptitle)
        ax[1, j].plot(t, y - yhat, lw=0.6, color="k")
        ax[1, j].set_ylabel(f"error [{unit}]")
        ax[1, j].set_xlabel("$t$ [s]")
    fig.legend(*ax[0, 0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    return fig


def plot_identification(res):
    """Figures of :func:`workbench.papers.alonso.identification.identify`: one per experiment."""
    from workbench.papers.alonso.identification import PIPELINE, measured_signal

    outputs = PIPELINE[res.experiment.kind][3]
    unit = {"q1": ("$q_1$", "rad"), "q2": ("$q_2$", "rad"), "q4": ("$q_4$", "rad/s")}
    figs = {}
    for i, (e, pred) in enumerate([(res.experiment, res.prediction)]
                                  + [(v, p) for v, p, _ in res.validation]):
        role = "estimation" if i == 0 else "validation"
        figs[f"fit_{role}_{e.name}"] = lambda e=e, pred=pred: plot_fit(
            [(e.t, measured_signal(e, s), pred[:, k], *unit[s], f"{e.name}: {unit[s][0]}")
             for s, k in outputs.items()], "IPOPT output-error model",
            trim=10 if "q4" in outputs else 0)
    return figs


def identification_captions(res) -> dict[str, str]:
    """Captions of :func:`plot_identification`'s figures."""
    out = {}
    for i, e in enumerate([res.experiment] + [v for v, _, _ in res.validation]):
        role = "estimation" if i == 0 else "validation"
        out[f"fit_{role}_{e.name}"] = (
            f"The IPOPT output-error model on the {role} record {e.name} ({e.kind} "
            "experiment): measurement, simulated model and their difference.")
    return out


#: Marker per special-point kind in bifurcation diagrams.
MARKERS = {"HB": "o", "LP": "s", "BP": "D", "LPC": "^", "BPC": "v", "PD": "P", "NS": "X"}


def _axis_label(name: str) -> str:
    r"""A column name as a math axis label: ``x_max`` -> ``$x^{\max}$``, ``k4`` ->
    ``$k_{4}$``."""
    from .notation import math, symbol

    base, _, env = name.rpartition("_")
    if env in ("max", "min") and base:
        sym = symbol(base)
        return f"${sym}^{{\\{env}}}$" if sym else f"{base} ({env})"
    return math(name)


def plot_branch(branch, y: str | None = None, ax=None, label: str = "", **kw):
    """A branch in (parameter, y): stable solid, unstable dashed, special points marked
    and labelled with their kind and value (AUTO's and MATCONT's convention).

    ``y`` defaults to the first state (its maximum for a cycle branch); for cycles any
    ``<state>_max``, ``<state>_min`` or ``period`` column works.  Returns the axes.
    """
    import numpy as np

    model = branch.problem.model if branch.problem is not None else None
    first = model.states[0] if model is not None else "x"
    if y is None:
        y = f"{first}_max" if branch.kind == "cycle" else first
    rows = branch.to_rows()
    with style():
        if ax is None:
            ax = figure()[1][0, 0]
        xs = np.array([r[branch.parameter] for r in rows], dtype=float)
        ys = np.array([r.get(y, np.nan) if r.get(y) is not None else np.nan
                       for r in rows], dtype=float)
        plot_segments(ax, xs, ys, [r.get("stable") for r in rows],
                      label or f"{branch.kind} branch", **kw)
        for sp in branch.special_points:
            if sp.kind in MARKERS:
                mark_point(ax, xs[sp.index], ys[sp.index], sp.kind,
                           f"{sp.label or sp.kind} {_axis_label(branch.parameter)} = "
                           f"{sp.parameter:.4f}")
        ax.set_xlabel(_axis_label(branch.parameter))
        ax.set_ylabel(_axis_label(y))
    return ax


def plot_orbit(orbit, x: str | int = 0, y: str | int | None = None, ax=None, **kw):
    """One period of an orbit: state ``x`` against time, or ``x`` against ``y``."""
    states = orbit.model.states
    ix = states.index(x) if isinstance(x, str) else int(x)
    t, X = orbit.states(16)
    with style():
        if ax is None:
            ax = figure()[1][0, 0]
        if y is None:
            ax.plot(t, X[:, ix], **kw)
            ax.set_xlabel("$t$")
            ax.set_ylabel(_axis_label(states[ix]))
        else:
            iy = states.index(y) if isinstance(y, str) else int(y)
            ax.plot(X[:, ix], X[:, iy], **kw)
            ax.set_xlabel(_axis_label(states[ix]))
            ax.set_ylabel(_axis_label(states[iy]))
    return ax


def plot_analysis(analysis, y: str | None = None, ax=None):
    """Bifurcation diagram of :func:`workbench.analysis.analyse`: every branch, stable
    solid and unstable dashed, special points labelled.  ``y`` is a state name (its
    max/min envelope for cycles)."""
    states = analysis.model.states
    y = y or states[0]
    with style():
        if ax is None:
            ax = figure(1, 1, "column", 2.6)[1][0, 0]
        for i, (lab, _frm, br) in enumerate(analysis.branches):
            color = PALETTE[i % len(PALETTE)]
            if br.kind == "cycle":
                plot_branch(br, f"{y}_max", ax=ax, label=f"{lab} max", color=color)
                plot_branch(br, f"{y}_min", ax=ax, label=f"{lab} min", color=color,
                            alpha=0.6)
            else:
                plot_branch(br, y, ax=ax, label=f"{lab} equilibria", color=color)
        ax.set_ylabel(_axis_label(y))
        ax.legend(loc="best", fontsize=6)
    return ax
