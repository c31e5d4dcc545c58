"""Plotting layer (matplotlib).  Reads result objects; compute modules never import this.

Figures are written as PDF with TrueType fonts (``pdf.fonttype = 42``, journals reject
Type 3) and as PNG for quick looks.  The workbench's style is applied with
``matplotlib.rc_context(STYLE)`` around each figure it builds and saves (:func:`style`);
the user's global ``rcParams`` and backend are never changed.  pyplot is imported only
when a pyplot-managed figure is made (:func:`figure` with ``managed=True``, the
default): the command line builds bare :class:`matplotlib.figure.Figure` objects and
saves them without it.
"""

from __future__ import annotations

import re
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib
from cycler import cycler

from .core import bad
from .notation import format_number

#: Okabe & Ito's colour-blind-safe palette (blue, vermilion, green, purple, orange, sky
#: blue, black); every curve also gets its own line style, so none is told apart by
#: colour alone.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1)), (0, (8, 2)))
#: Print widths (in) of a column and of the page of the journals' two-column layouts:
#: IEEE (3.5 in, 7.16 in) and Elsevier (3.54 in, 7.48 in).  ``--style`` (or
#: :func:`use_style`) picks one; IEEE is the default.
WIDTHS = {"ieee": (3.5, 7.16), "elsevier": (3.54, 7.48)}
_STYLE = ["ieee"]
COLUMN, PAGE = WIDTHS["ieee"]


def use_style(name: str) -> None:
    """Make ``name`` (``"ieee"`` or ``"elsevier"``) the width preset of the figures
    built from now on (:func:`figure`'s ``"column"`` and ``"page"``)."""
    global COLUMN, PAGE
    from .core import bad

    if name not in WIDTHS:
        raise bad("style", name, "one of " + ", ".join(WIDTHS))
    _STYLE[0] = name
    COLUMN, PAGE = WIDTHS[name]


def current_style() -> str:
    """The width preset in use (:func:`use_style`)."""
    return _STYLE[0]


_KEPT: list = []


@contextmanager
def keep_figures():
    """Collect the figures :func:`save_figure` saves inside the block: yields a dict
    name -> Figure (for the reviewer tests, which check the figure objects of a run
    without building them again)."""
    kept: dict = {}
    _KEPT.append(kept)
    try:
        yield kept
    finally:
        _KEPT.remove(kept)

#: The workbench's paper style (applied inside :func:`style`): 8 pt text at print size,
#: STIX (Times-like) text and math, thin lines, the palette with line styles.
STYLE: dict[str, Any] = {
    "pdf.fonttype": 42, "ps.fonttype": 42, "figure.dpi": 150, "savefig.dpi": 200,
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 8,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "legend.title_fontsize": 8,
    "font.family": "serif",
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
    with matplotlib.rc_context(STYLE):  # type: ignore[arg-type]  # stubs: literal rc keys
        yield


#: A branch's stable part is solid, its unstable part dashed (AUTO, MATCONT).
STABLE = dict(color=PALETTE[0], lw=1.2, ls="-")
UNSTABLE = dict(color=PALETTE[0], lw=1.0, ls="--")


#: The one type size of every text in a figure (pt): tick labels, axis labels, legends,
#: point labels and panel letters alike.
TEXT_PT = 8.0


def save_figure(fig, stem: Path) -> list[Path]:
    """Save ``fig`` as ``stem.pdf`` and ``stem.png`` and close it.

    Before saving, :func:`for_reader` makes the figure follow the print rules whatever
    its builder did (one type size, display names, panel letters instead of titles,
    the preset's width, labels inside their axes, legends off the data, curves distinct
    in greyscale)."""
    stem = Path(stem)
    for_reader(fig)
    # append, not with_suffix: names such as "fig11_disturbance_0.5" contain dots
    paths = [stem.parent / f"{stem.name}.pdf", stem.parent / f"{stem.name}.png"]
    # no creation date or version stamp: the same figure gives the same bytes, so
    # re-solving on one commit leaves tracked results unchanged
    meta = {"pdf": {"CreationDate": None, "Producer": None, "Creator": None},
            "png": {"Software": None}}
    for p in paths:
        fig.savefig(p, metadata=meta[p.suffix[1:]])
    for kept in _KEPT:
        kept[stem.name] = fig
    if "matplotlib.pyplot" in sys.modules:      # a bare Figure needs no closing
        sys.modules["matplotlib.pyplot"].close(fig)
    return paths


#: An axis label that ends with its unit in brackets (written as in the tables instead)
UNIT_BRACKETS = re.compile(r"(.*\S)\s+\[([^\[\]]+)\]", re.S)


def for_reader(fig) -> None:
    """Apply the reader's rules (issue 25) to a finished figure, in place.

    * every text at :data:`TEXT_PT` (nothing smaller, one size);
    * code names (``lmi-dz``, ``nominal_10deg``) replaced by their display names
      (:func:`workbench.notation.display_text`) in texts, legends and tick labels;
    * axes titles removed: a title's panel letter ``(a)`` is kept as the panel's
      letter, and every panel of a multi-panel figure gets one (top left, outside);
    * the width snapped to the preset's column or page (:func:`use_style`);
    * units in axis labels in parentheses, as in the tables: ``$k_4$ (1/s)``; an axis
      offset or scale written as math (``×10^-3``), never in e-notation;
    * special-point labels moved inside their axes, legends off the data, curves of
      one axes that share a line style and a grey level given distinct line styles.
    """
    from matplotlib.text import Text

    from .notation import display_text

    if fig.get_figwidth() not in (COLUMN, PAGE):
        w = min((COLUMN, PAGE), key=lambda x: abs(x - fig.get_figwidth()))
        fig.set_size_inches(w, fig.get_figheight() * (w / fig.get_figwidth()
                                                      if fig.get_figwidth() > PAGE else 1))
    letters = _panel_titles(fig)
    for t in fig.findobj(Text):
        t.set_fontsize(TEXT_PT)
        txt = t.get_text()
        if txt:
            new = display_text(txt)
            if new != txt:
                t.set_text(new)
    from matplotlib.ticker import ScalarFormatter

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            _display_ticks(axis, display_text)
            if isinstance(axis.get_major_formatter(), ScalarFormatter):
                axis.get_major_formatter().set_useMathText(True)   # "×10^-3", not "1e-3"
            label = axis.get_label()
            unit = UNIT_BRACKETS.fullmatch(label.get_text())
            if unit:                       # "k4 [1/s]" -> "k4 (1/s)", as in the tables
                label.set_text(f"{unit[1]} ({unit[2]})")
        axis_sizes = dict(labelsize=TEXT_PT)
        ax.tick_params(which="both", **axis_sizes)
    _add_panel_letters(fig, letters)
    _distinct_greys(fig)
    _fit_texts(fig)


def _display_ticks(axis, display_text) -> None:
    """Tick labels given as strings (fixed or categorical) in display names."""
    from matplotlib.ticker import FixedFormatter, FuncFormatter

    fmt = axis.get_major_formatter()
    if isinstance(fmt, FixedFormatter):
        fmt.seq = [display_text(str(x)) for x in fmt.seq]
    elif isinstance(fmt, FuncFormatter):   # set_ticks(locs, labels) since matplotlib 3.10
        locs = list(axis.get_ticklocs())
        labels = [str(fmt(x, i)) for i, x in enumerate(locs)]
        shown = [display_text(x) for x in labels]
        if shown != labels:
            axis.set_ticks(locs, shown)
    elif type(fmt).__name__ == "StrCategoryFormatter":
        units = getattr(axis, "units", None)
        mapping = getattr(units, "_mapping", None)
        if mapping:
            locs = list(mapping.values())
            labels = [display_text(str(k)) for k in mapping]
            axis.set_ticks(locs, labels)


def _panel_titles(fig) -> dict:
    """Remove every axes title; return the panel letter each titled axes had."""
    letters = {}
    for ax in fig.axes:
        for loc in ("left", "center", "right"):
            title = ax.get_title(loc)
            if title.strip():
                m = re.match(r"\s*\(([a-z])\)", title)
                if m:
                    letters[ax] = f"({m[1]})"
                ax.set_title("", loc=loc)
    return letters


def _panels(fig) -> list:
    out = [ax for ax in fig.axes if ax.get_visible() and ax.axison
           and not hasattr(ax, "_colorbar")
           and (ax.lines or ax.collections or ax.images or ax.patches)]
    return sorted(out, key=lambda a: (-round(a.get_position().y1, 2),
                                      round(a.get_position().x0, 2)))


_LETTER = re.compile(r"^\([a-z]\)$")


def _add_panel_letters(fig, letters: dict) -> None:
    """A letter (a), (b), ... at the top left of every panel of a multi-panel figure
    (kept from its former title when it had one); none on a single panel."""
    panels = _panels(fig)
    if len(panels) < 2:
        return
    have = {ax for ax in panels if any(_LETTER.match(t.get_text().strip())
                                       for t in ax.texts)}
    for i, ax in enumerate(panels):
        if ax in have:
            continue
        ax.annotate(letters.get(ax, f"({'abcdefghijklmnopqrstuvwxyz'[i % 26]})"),
                    (0, 1), xycoords="axes fraction", xytext=(0, 3),
                    textcoords="offset points", ha="left", va="bottom",
                    fontsize=TEXT_PT, fontweight="bold", annotation_clip=False)


def _grey(color, alpha=None) -> float:
    from matplotlib.colors import to_rgba

    r, g, b, a = to_rgba(color)
    a *= 1.0 if alpha is None else alpha
    return a * (0.299 * r + 0.587 * g + 0.114 * b) + 1 - a


def _dash_key(line) -> tuple:
    if line.get_linestyle() in ("None", "none", " ", ""):
        return ("none",)
    _off, seq = line._unscaled_dash_pattern
    return ("solid",) if seq is None else tuple(round(x, 1) for x in seq)


def _distinct_greys(fig) -> None:
    """Curves of one axes that a greyscale print could not tell apart (the same line
    style and marker, grey levels within 0.1) get the first line style of
    :data:`LINESTYLES` that no curve of the axes uses; the legends follow."""
    import numpy as np

    for ax in fig.axes:
        groups: dict = {}
        for ln in ax.lines:
            xy = np.asarray(ln.get_xydata(), float)
            if (not ln.get_visible() or _dash_key(ln) == ("none",) or xy.ndim != 2
                    or np.isfinite(xy).all(axis=1).sum() < 2):
                continue
            key = (str(ln.get_color()), _dash_key(ln), str(ln.get_marker()), ln.get_alpha())
            groups.setdefault(key, []).append(ln)
        keys = list(groups)
        used = {k[1] for k in keys}
        for i, b in enumerate(keys):
            clash = any(a[1:3] == b[1:3] and abs(_grey(a[0], a[3]) - _grey(b[0], b[3]))
                        < 0.1 for a in keys[:i])
            if not clash:
                continue
            for ls in LINESTYLES:
                probe = groups[b][0]
                old = probe.get_linestyle()
                probe.set_linestyle(ls)
                k = _dash_key(probe)
                probe.set_linestyle(old)
                if k not in used:
                    break
            else:
                continue
            used.add(k)
            for ln in groups[b]:
                ln.set_linestyle(ls)
            for lg in [ax.get_legend(), *fig.legends]:
                for h in getattr(lg, "legend_handles", None) or []:
                    if (hasattr(h, "get_linestyle") and str(getattr(h, "get_color",
                                                                    lambda: "")()) == b[0]
                            and _dash_key(h) == b[1]):
                        h.set_linestyle(ls)
            keys[i] = (b[0], k, b[2], b[3])


def _renderer(fig):
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    return fig.canvas.get_renderer()


def _inside(bb, box, pad: float = 1.0) -> bool:
    return (bb.x0 >= box.x0 - pad and bb.y0 >= box.y0 - pad and bb.x1 <= box.x1 + pad
            and bb.y1 <= box.y1 + pad)


def _fit_texts(fig) -> None:
    """Point labels inside their axes (the first offset of :data:`LABEL_OFFSETS` that
    keeps the drawn text inside), and axes legends off the data (matplotlib's ``best``
    place; failing that, the legend goes below the axes, outside)."""
    import numpy as np

    r = _renderer(fig)
    _fit_labels(fig, r)
    changed = False                       # a legend re-made or moved since that drawing
    for lg in list(fig.legends):          # figure legends wider than the figure
        if lg.get_window_extent(r).width > 0.95 * fig.bbox.width:
            changed = True
            lg = _relegend(lg, fig, ncols=max(1, lg._ncols // 2), title=_wrap(lg))
            r = _renderer(fig)
            if lg.get_window_extent(r).width > 0.95 * fig.bbox.width:
                _relegend(lg, fig, ncols=1, title=_wrap(lg), wrap_labels=True)
                r = _renderer(fig)
    for ax in fig.axes:
        lg = ax.get_legend()
        if lg is None or not lg.get_visible():
            continue
        if lg.get_window_extent(r).width > 0.75 * ax.bbox.width:
            changed = True
            lg = _relegend(lg, ax, ncols=1, title=_wrap(lg))
            r = _renderer(fig)
        wide = lg.get_window_extent(r).width > 0.75 * ax.bbox.width

        def covered(lg=lg, ax=ax, r=r):
            bb = lg.get_window_extent(r)
            for ln in ax.lines:
                xy = ax.transData.transform(np.asarray(ln.get_xydata(), float))
                xy = xy[np.isfinite(xy).all(axis=1)]
                if ((xy[:, 0] > bb.x0) & (xy[:, 0] < bb.x1) & (xy[:, 1] > bb.y0)
                        & (xy[:, 1] < bb.y1)).any():
                    return True
            return False
        if not wide and not covered() and _inside(lg.get_window_extent(r), fig.bbox, -3):
            continue
        changed = True
        lg.set_loc("best")
        fig.draw_without_rendering()
        bb = lg.get_window_extent(r)
        lg.set_loc(tuple(ax.transAxes.inverted().transform((bb.x0, bb.y0))))  # frozen
        if wide or covered() or not _inside(lg.get_window_extent(r), ax.bbox, -3):
            # below the figure's axes, outside them: a figure legend in the layout
            if fig.get_layout_engine() is None or type(
                    fig.get_layout_engine()).__name__ != "ConstrainedLayoutEngine":
                fig.set_layout_engine("constrained")
            n = len(lg.get_texts())
            title = _wrap(lg)
            for nc in range(min(3, n), 0, -1):
                lg = _relegend(lg, fig, loc="outside lower center", ncols=nc,
                               frameon=False, title=title)
                if lg.get_window_extent(_renderer(fig)).width <= 0.95 * fig.bbox.width:
                    break
            else:
                _relegend(lg, fig, loc="outside lower center", ncols=1, frameon=False,
                          title=title, wrap_labels=True)
        _fit_labels(fig, _renderer(fig))       # the axes moved: fit the labels again
    # the legends' changes moved the axes: fit the labels to the final layout.  Nothing
    # changed and no layout engine that moves the axes: the labels already fit the
    # final layout, and drawing again (about 0.04 s) would leave every label in place
    if changed or _moves_axes(fig):
        _fit_labels(fig, _renderer(fig))


def _moves_axes(fig) -> bool:
    """Whether drawing ``fig`` may move its axes: a layout engine other than the
    placeholder that :meth:`~matplotlib.figure.Figure.set_layout_engine` ("none") leaves."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    engine = fig.get_layout_engine()
    return engine is not None and not isinstance(engine, PlaceHolderLayoutEngine)


def _fit_labels(fig, r) -> bool:
    """Move every point label that crosses its axes frame or overlaps a label before it
    to the first offset of :data:`LABEL_OFFSETS` (and farther) that is inside the
    axes and clear of the others (measured on the drawn text).  True if one moved."""
    from matplotlib.text import Annotation

    moved = False
    pad = -3 * fig.dpi / 72            # 3 pt inside: the PDF's layout differs slightly
    for ax in fig.axes:
        placed: list = []
        for t in ax.texts:
            if not isinstance(t, Annotation) or _LETTER.match(t.get_text().strip()) \
                    or t.get_annotation_clip() is False or t.xycoords != "data":
                continue

            def ok(t=t, ax=ax, placed=placed):
                bb = t.get_window_extent(r)
                return _inside(bb, ax.bbox, pad) and not any(bb.overlaps(b) for b in placed)
            if not ok():
                start = (t.get_position(), t.get_horizontalalignment(), t.get_verticalalignment())
                for dx, dy in LABEL_OFFSETS + ((0, 14), (0, -14), (0, 24), (0, -24),
                                               (-30, 0), (30, 0)):
                    t.set_position((dx, dy))
                    t.set_horizontalalignment("left" if dx > 0 else "right" if dx < 0 else "center")
                    t.set_verticalalignment("bottom" if dy > 0 else "top")
                    if ok():
                        moved = True
                        break
                else:                  # nothing clear of the others: inside at least
                    t.set_position(start[0])
                    t.set_horizontalalignment(start[1])
                    t.set_verticalalignment(start[2])
                    tries: tuple = ((None, None),) + LABEL_OFFSETS + (
                        (0, 14), (0, -14), (0, 24), (0, -24), (-30, 0), (30, 0))
                    for dx, dy in tries:
                        if dx is not None:
                            t.set_position((dx, dy))
                            t.set_horizontalalignment(
                                "left" if dx > 0 else "right" if dx < 0 else "center")
                            t.set_verticalalignment("bottom" if dy > 0 else "top")
                        if _inside(t.get_window_extent(r), ax.bbox, pad):
                            break
            placed.append(t.get_window_extent(r))
    return moved


def _wrap(lg, width: int = 45) -> str | None:
    """A legend's title over lines of ``width`` characters (None: no title)."""
    import textwrap

    t = lg.get_title().get_text()
    return textwrap.fill(t, width) if t else None


def _relegend(lg, owner, **kw):
    """The legend ``lg`` made again on ``owner`` (an axes or the figure) with ``kw``
    changed: same handles, labels and title, every text at :data:`TEXT_PT`."""
    handles = list(getattr(lg, "legend_handles", None) or [])
    labels = [t.get_text() for t in lg.get_texts()]
    if kw.pop("wrap_labels", False):
        import textwrap

        labels = [textwrap.fill(x, 48) if "$" not in x else x for x in labels]
    opts = dict(ncols=lg._ncols, frameon=lg.get_frame_on(), fontsize=TEXT_PT,
                title_fontsize=TEXT_PT)
    out = getattr(lg, "_outside_loc", None)
    opts["loc"] = {"lower": "outside lower center", "upper": "outside upper center",
                   "right": "outside right upper", "left": "outside left upper"
                   }.get(out, lg._loc) if out else lg._loc
    opts.update(kw)
    lg.remove()
    return owner.legend(handles, labels, **opts)


def figure(nrows: int = 1, ncols: int = 1, width: float | str = "column",
           height: float | None = None, managed: bool = True, **kw):
    """A new figure and axes array, sized for print.

    ``width`` is ``"column"`` (3.5 in), ``"page"`` (7.2 in) or inches; a wider request is
    scaled down to the page with its aspect ratio kept.  ``height`` defaults to a
    golden-ratio panel height.  ``managed=False`` makes a bare
    :class:`~matplotlib.figure.Figure` (no pyplot import, nothing to close: what a
    script that only saves the figure needs)."""
    if isinstance(width, str) and width not in ("column", "page"):
        raise bad("width", width, "'column', 'page' or a width in inches")
    w = {"column": COLUMN, "page": PAGE}[width] if isinstance(width, str) else float(width)
    h = float(height) if height is not None else min(w / ncols, COLUMN) / 1.5 * nrows
    if w > PAGE:
        w, h = PAGE, h * PAGE / w
    if not managed:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(w, h))
        return fig, fig.subplots(nrows, ncols, squeeze=False, **kw)
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, figsize=(w, h), squeeze=False, **kw)


def figure_legend(fig, axes=None, extra=None, ncols: int = 3, **kw):
    """One legend below the panels: the labelled curves of ``axes`` (default: every
    axes of ``fig``), each label once (its first artist), then ``extra`` (label ->
    handle, for what no curve carries: a shaded area).  Returns the legend."""
    legend: dict = {}
    for a in (fig.axes if axes is None else axes):
        for h, lab in zip(*a.get_legend_handles_labels(), strict=True):
            legend.setdefault(lab, h)
    legend.update(extra or {})
    return fig.legend(list(legend.values()), list(legend), loc="outside lower center",
                      ncols=ncols, **kw)


def mark_point(ax, x: float, y: float, kind: str, text: str, xytext=(4, 4), **kw) -> None:
    """A special point: its marker (:data:`MARKERS`) and a label with its kind and value,
    drawn above the curves (AUTO's and MATCONT's convention).  ``kind`` is a key of
    :data:`MARKERS` (``"USER"`` is drawn as ``"UZ"``); any other point (a design point,
    the end of a hybrid branch) gets :data:`OTHER_MARKER`, so none borrows a kind's."""
    kind = KIND_ALIASES.get(kind, kind)
    ax.plot(x, y, MARKERS.get(kind, OTHER_MARKER), mfc="white", mec="k", mew=0.8,
            ms=6.5 if kind == "UZ" else 5, zorder=6, ls="none", **kw)
    if not text:
        return
    ax.annotate(text, (x, y), textcoords="offset points", xytext=xytext, fontsize=TEXT_PT,
                zorder=7, bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none",
                                    alpha=0.8))


def plot_segments(ax, x, y, stable, label: str = "", **kw) -> tuple[str, ...]:
    """Plot a branch with stable parts solid and unstable parts dashed.

    ``stable`` is a boolean per point (None for points of unknown stability, which join
    the neighbouring segment; the runs: :func:`workbench.branch_table.stability_runs`).
    Returns the styles drawn as lines, ``"stable"`` and/or ``"unstable"``
    (:func:`workbench.branch_table.drawn_styles`, from which a caption names them)."""
    import numpy as np

    from .branch_table import drawn_styles, stability_runs

    x, y = np.asarray(x, float), np.asarray(y, float)
    first = {True: True, False: True}
    for start, stop, st in stability_runs(stable):
        style = dict(STABLE if st else UNSTABLE)
        style.update(kw)
        # a legend entry only for a run drawn as a line (two points or more), as
        # drawn_styles counts it: a lone last point is no dashed curve
        drawn = stop - start > 1
        lab = f"{label} ({'stable' if st else 'unstable'})" if (
            label and first[st] and drawn) else None
        first[st] = first[st] and not drawn
        ax.plot(x[start:stop], y[start:stop], label=lab, **style)
    return drawn_styles(stable)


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


#: Marker per special-point kind in bifurcation diagrams, one of its own for each kind
#: (UZ: a user point, AUTO's name; the codimension-two points GH, BT, CP, ZH, CPC and
#: the resonances R1-R4 of a Neimark-Sacker curve included).
MARKERS = {"HB": "o", "LP": "s", "BP": "D", "LPC": "^", "BPC": "v", "PD": "P", "NS": "X",
           "UZ": "*", "GH": "h", "BT": "d", "ZH": "p", "CPC": "<", "CP": ">",
           "R1": "1", "R2": "2", "R3": "3", "R4": "4"}
#: Kinds drawn under another name: a user point is AUTO's UZ.
KIND_ALIASES = {"USER": "UZ"}
#: The marker of a point that is no special-point kind (a design point, a branch end).
OTHER_MARKER = "8"
#: Offsets (points) tried in turn for a special point's label: up right, down right, up
#: left, down left, then farther out; the first that keeps the label inside the axes and
#: clear of the labels already placed is used.
LABEL_OFFSETS = ((4, 3), (4, -3), (-4, 3), (-4, -3), (4, 11), (4, -11), (-4, 11),
                 (-4, -11), (10, 19), (10, -19), (-10, 19), (-10, -19))
LABEL_SIZE = 8.0


def _text_size(text: str, size: float = LABEL_SIZE) -> tuple[float, float]:
    """Estimated (width, height) in points of a one-line label (math counted by the
    glyphs it renders: ``$\\rho$`` is one)."""
    import re

    plain = re.sub(r"\\[A-Za-z]+", "x", text).replace("$", "").replace("{", "")
    plain = plain.replace("}", "").replace("^", "").replace("_", "")
    return 0.52 * size * len(plain) + 3.0, 1.25 * size + 2.0


def place_labels(ax, items) -> list:
    """Label special points inside the axes, never on top of each other.

    ``items``: (x, y, text) in data coordinates.  Each label takes the first offset of
    :data:`LABEL_OFFSETS` whose box (estimated from the text) lies inside the axes,
    overlaps no label placed before and hides no piece of a curve; failing that, the
    first clear of the labels; failing that, the first that lies inside; the text
    is clipped to the axes in any case (it never spills over the tick labels).  Call it
    after the curves are drawn (the limits are final).  Returns the annotations."""
    import numpy as np

    if not items:
        return []
    fig = ax.figure
    if fig.get_layout_engine() is not None:
        fig.get_layout_engine().execute(fig)     # the axes' final size
    pos = ax.get_position()
    W, H = pos.width * fig.get_figwidth() * 72, pos.height * fig.get_figheight() * 72
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    def at(x, y):
        return (x - x0) / (x1 - x0) * W, (y - y0) / (y1 - y0) * H

    # every marker is an obstacle too: a label's white box must not hide another point
    placed: list = [(px - 3.5, py - 3.5, px + 3.5, py + 3.5)
                    for px, py in (at(x, y) for x, y, _t in items)]
    curves = _curve_points(ax)              # and, where it can, no piece of a curve
    out = []
    for x, y, text in items:
        if not (np.isfinite(x) and np.isfinite(y)):
            continue
        px, py = at(x, y)
        w, h = _text_size(text)
        choice: tuple | None = None
        first_inside: tuple | None = None
        for dx, dy in LABEL_OFFSETS:
            bx = px + dx if dx > 0 else px + dx - w
            by = py + dy if dy > 0 else py + dy - h
            box = (bx, by, bx + w, by + h)
            inside = box[0] >= 1 and box[1] >= 1 and box[2] <= W - 1 and box[3] <= H - 1
            if not inside:
                continue
            first_inside = first_inside or (dx, dy, box)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                       for b in placed):
                choice = choice or (dx, dy, box)
                if not ((curves[:, 0] > box[0] + 1) & (curves[:, 0] < box[2] - 1)
                        & (curves[:, 1] > box[1] + 1) & (curves[:, 1] < box[3] - 1)).any():
                    choice = (dx, dy, box)
                    break
        dx, dy, box = choice or first_inside or (
            (-4 if px > W / 2 else 4), (-3 if py > H / 2 else 3), None)
        if box is not None:
            placed.append(box)
        # a label moved off the first ring keeps a thin leader line to its point
        leader = (dict(arrowstyle="-", lw=0.4, color="0.35", shrinkA=0, shrinkB=2.5)
                  if abs(dy) > 5 else None)
        ann = ax.annotate(text, (x, y), textcoords="offset points", xytext=(dx, dy),
                          ha="left" if dx > 0 else "right",
                          va="bottom" if dy > 0 else "top", fontsize=LABEL_SIZE, zorder=7,
                          annotation_clip=True, clip_on=True, arrowprops=leader,
                          bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none",
                                    alpha=0.8))
        ann.set_in_layout(False)
        out.append(ann)
    return out


def _curve_points(ax, step: float = 2.0):
    """Points (in points from the axes' lower left corner) every ``step`` pt along the
    curves drawn in ``ax``: what a label's box should not hide."""
    import numpy as np

    fig = ax.figure
    scale = 72.0 / fig.dpi
    out = [np.zeros((0, 2))]
    for ln in ax.lines:
        if not ln.get_visible() or ln.get_linestyle() in ("None", "none", " ", ""):
            continue
        xy = np.asarray(ln.get_xydata(), float)
        if xy.ndim != 2 or len(xy) < 2:
            continue
        d = ax.transData.transform(xy[np.isfinite(xy).all(axis=1)])
        d = (d - (ax.bbox.x0, ax.bbox.y0)) * scale
        if len(d) < 2:
            continue
        s_ = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(d, axis=0).T))])
        t = np.arange(0.0, s_[-1] + step, step)
        out.append(np.column_stack([np.interp(t, s_, d[:, 0]), np.interp(t, s_, d[:, 1])]))
    return np.concatenate(out)


def _axis_label(name: str) -> str:
    r"""A column name as a math axis label: ``x_max`` -> ``$x^{\max}$``, ``k4`` ->
    ``$k_{4}$``."""
    from .notation import math, symbol

    base, _, env = name.rpartition("_")
    if env in ("max", "min") and base:
        sym = symbol(base)
        return f"${sym}^{{\\{env}}}$" if sym else f"{base} ({env})"
    return math(name)


def plot_branch(branch, y: str | None = None, ax=None, label: str | None = None,
                labels: str = "all", **kw):
    """A branch in (parameter, y): stable solid, unstable dashed, special points marked
    and labelled with their kind and value (AUTO's and MATCONT's convention).

    ``y`` defaults to the first state (its maximum for a cycle branch); for cycles any
    ``<state>_max``, ``<state>_min`` or ``period`` column works.  ``labels``: ``"all"``
    marks and labels every special point, ``"labelled"`` only those an analysis
    labelled (a point shared with another branch is labelled there), ``"marks"`` marks
    those without a label text, ``"none"`` neither; ``"defer"`` marks the labelled ones
    and returns ``(ax, items)`` for :func:`place_labels`.  ``label`` names the curve in
    the legend (default: the branch kind; ``""``: none).  Returns the axes.
    """
    import numpy as np

    from .branch_table import drawing_stability

    model = branch.problem.model if branch.problem is not None else None
    first = model.states[0] if model is not None else "x"
    if y is None:
        y = f"{first}_max" if branch.kind == "cycle" else first
    rows = branch.to_rows()
    with style():
        own = ax is None
        if own:
            ax = figure()[1][0, 0]
        xs = np.array([r[branch.parameter] for r in rows], dtype=float)
        ys = np.array([r.get(y, np.nan) if r.get(y) is not None else np.nan
                       for r in rows], dtype=float)
        plot_segments(ax, xs, ys, drawing_stability(rows),
                      f"{branch.kind} branch" if label is None else label, **kw)
        items = _special_items(branch, xs, ys, ax, labels)
        ax.set_xlabel(_axis_label(branch.parameter))
        ax.set_ylabel(_axis_label(y))
        if labels == "defer":
            return ax, items
        place_labels(ax, items)
        if own and items and ax.figure.get_layout_engine() is not None:
            # the layout was computed for the labels' placement (which are not part of
            # it): keep it, so that saving the PDF and the PNG does not redo it twice
            ax.figure.set_layout_engine("none")
    return ax


def _special_items(branch, xs, ys, ax, labels: str) -> list:
    """Mark the special points of ``branch`` and return their label items."""
    items: list = []
    if labels == "none":
        return items
    for sp in branch.special_points:
        kind = "UZ" if sp.kind == "USER" else sp.kind
        if kind not in MARKERS or (labels in ("labelled", "marks", "defer")
                                   and not sp.label):
            continue
        mark_point(ax, xs[sp.index], ys[sp.index], kind, "")
        if labels != "marks":
            items.append((xs[sp.index], ys[sp.index],
                          f"{_point_name(sp)} {_axis_label(branch.parameter)} = "
                          f"{format_number(sp.parameter, '.6g')}"))
    return items


def _point_name(sp) -> str:
    """A special point's label: its own (HB1, UZ2), else its kind, user points as UZ
    (AUTO's name)."""
    name = sp.label or sp.kind
    return re.sub(r"^USER", "UZ", name)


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


def plot_analysis(analysis, y: str | None = None, ax=None, managed: bool = True):
    """Bifurcation diagram of :func:`workbench.analysis.analyse`.

    Every branch in its own colour, stable solid and unstable dashed (for cycles the
    maximum and minimum of the state over the period), every labelled special point
    marked once per curve it lies on and labelled once (a point shared by two branches
    is labelled on the branch that found it first), user points as UZ stars; the labels
    stay inside the axes (:func:`place_labels`).  ``y`` is a state name; ``managed``:
    see :func:`figure`.
    """
    from matplotlib.lines import Line2D

    states = analysis.model.states
    y = y or states[0]
    with style():
        own = ax is None
        if own:
            ax = figure(1, 1, "column", 2.8, managed=managed)[1][0, 0]
        handles, items = [], []
        for i, (lab, _frm, br) in enumerate(analysis.branches):
            color = PALETTE[i % len(PALETTE)]
            if not br.rows:
                continue
            if br.kind == "cycle":
                _, it = plot_branch(br, f"{y}_max", ax=ax, label="", labels="defer",
                                    color=color)
                plot_branch(br, f"{y}_min", ax=ax, label="", labels="marks", color=color,
                            alpha=0.6)
            else:
                _, it = plot_branch(br, y, ax=ax, label="", labels="defer", color=color)
            items += it
            handles.append(Line2D([], [], color=color, lw=1.2,
                                  label=f"{lab}" + (" (max, min)" if br.kind == "cycle"
                                                    else "")))
        handles += [Line2D([], [], color="k", lw=1.0, ls="-", label="stable"),
                    Line2D([], [], color="k", lw=1.0, ls="--", label="unstable")]
        ax.set_ylabel(_axis_label(y))
        ax.figure.legend(handles=handles, loc="outside lower center",
                         ncols=min(4, len(handles)), fontsize=TEXT_PT, frameon=False,
                         handlelength=2.0, columnspacing=1.0)
        place_labels(ax, items)
        if own and items and ax.figure.get_layout_engine() is not None:
            # the layout was computed for the labels' placement (which are not part of
            # it): keep it, so that saving the PDF and the PNG does not redo it twice
            ax.figure.set_layout_engine("none")
    return ax
