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

#: The workbench's figure style (used inside :func:`style`).
STYLE = {
    "pdf.fonttype": 42, "ps.fonttype": 42, "figure.dpi": 110, "savefig.dpi": 150,
    "axes.grid": True, "grid.alpha": 0.3, "font.size": 9, "legend.fontsize": 8,
    "figure.constrained_layout.use": True,
}


@contextmanager
def style():
    """Apply :data:`STYLE` for the figures built and saved inside the block."""
    with plt.rc_context(STYLE):
        yield

STABLE = dict(color="tab:blue", lw=1.6)
UNSTABLE = dict(color="tab:red", lw=1.2, ls="--")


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


def figure(nrows: int = 1, ncols: int = 1, width: float = 6.4, height: float = 3.6,
           **kw):
    """A new figure and axes array."""
    return plt.subplots(nrows, ncols, figsize=(width, height), squeeze=False, **kw)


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


def plot_fit(panels, title: str = "", width_per_panel: float = 5.0):
    """Measured against predicted signals, with the error below each panel.

    ``panels``: sequence of (t, measured, predicted, ylabel, panel title)."""
    fig, ax = figure(2, len(panels), max(width_per_panel * len(panels), 6.0), 4.6,
                     sharex="col")
    for j, (t, y, yhat, ylabel, ptitle) in enumerate(panels):
        ax[0, j].plot(t, y, lw=0.7, label="measurement")
        ax[0, j].plot(t, yhat, "--", lw=0.7, label="identified model")
        ax[0, j].set_ylabel(ylabel)
        ax[0, j].set_title(ptitle)
        ax[1, j].plot(t, y - yhat, lw=0.6)
        ax[1, j].set_ylabel("error")
        ax[1, j].set_xlabel("t [s]")
    ax[0, 0].legend()
    if title:
        fig.suptitle(title)
    return fig


def plot_identification(res):
    """Figures of :func:`workbench.papers.alonso.identification.identify`: one per experiment."""
    from workbench.papers.alonso.identification import PIPELINE, measured_signal

    outputs = PIPELINE[res.experiment.kind][3]
    unit = {"q1": "q1 [rad]", "q2": "q2 [rad]", "q4": "q4 [rad/s]"}
    figs = {}
    for i, (e, pred) in enumerate([(res.experiment, res.prediction)]
                                  + [(v, p) for v, p, _ in res.validation]):
        role = "estimation" if i == 0 else "validation"
        figs[f"fit_{role}_{e.name}"] = lambda e=e, pred=pred, role=role: plot_fit(
            [(e.t, measured_signal(e, s), pred[:, k], unit[s], f"{e.name}: {s}")
             for s, k in outputs.items()], f"Identified model on {role} data")
    return figs


#: Marker per special-point kind in bifurcation diagrams.
MARKERS = {"HB": "o", "LP": "s", "BP": "D", "LPC": "^", "BPC": "v", "PD": "P", "NS": "X"}


def plot_branch(branch, y: str | None = None, ax=None, label: str = "", **kw):
    """A branch in (parameter, y): stable solid, unstable dashed, special points marked.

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
                ax.plot(xs[sp.index], ys[sp.index], MARKERS[sp.kind], color="k", ms=5,
                        mfc="none")
                ax.annotate(sp.label or sp.kind, (xs[sp.index], ys[sp.index]),
                            textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xlabel(branch.parameter)
        ax.set_ylabel(y)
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
            ax.set_xlabel("t")
            ax.set_ylabel(states[ix])
        else:
            iy = states.index(y) if isinstance(y, str) else int(y)
            ax.plot(X[:, ix], X[:, iy], **kw)
            ax.set_xlabel(states[ix])
            ax.set_ylabel(states[iy])
    return ax


def plot_analysis(analysis, y: str | None = None, ax=None):
    """Bifurcation diagram of :func:`workbench.analysis.analyse`: every branch, special
    points labelled.  ``y`` is a state name (its max/min envelope for cycles)."""
    states = analysis.model.states
    y = y or states[0]
    with style():
        if ax is None:
            ax = figure(1, 1, 6.4, 4.0)[1][0, 0]
        for lab, _frm, br in analysis.branches:
            if br.kind == "cycle":
                plot_branch(br, f"{y}_max", ax=ax, label=f"{lab} max")
                plot_branch(br, f"{y}_min", ax=ax, label=f"{lab} min", alpha=0.6)
            else:
                plot_branch(br, y, ax=ax, label=f"{lab} equilibria")
        ax.set_ylabel(y)
        ax.legend(loc="best")
    return ax
