"""A demanding reviewer's checks of every figure and table (issue 25's rules).

``review_figure(fig)`` and ``review_table(table, work)`` return the defects found, as
``{rule: [what, ...]}``; :func:`check_figures` and :func:`check_tables` assert that a
results folder has none.  The figure checks work on the figure objects (fonts, sizes,
bounding boxes, colours and line styles of the artists); the table checks compile each
table in the documented page (:data:`workbench.tables.DOCUMENT`) and read what a reader
sees with pdftotext.  Used by ``test_problems.py`` (every problem in fast mode) and
``test_figures.py`` (the committed ``results/``).

Rules (issue 25): 1 no code names, ``_``, ``\\`` or e-notation in what a reader sees, and
no hyphen for a minus sign in a figure's numbers (:func:`hyphen_minus_defects`);
2 captions compile and render; 3 tables fit the page; 4 every part of a split table
identifies its rows; 5 one decimal count per column, at most the declared digits;
6 one type size (>= 7 pt), the preset's widths, everything inside the figure, legends
off the data, curves distinct in greyscale, panel letters, no titles; 7 special-point
labels inside the axes with their kind's marker, UZ for user points, every legend entry
drawn; 8 what a figure says is true: its caption names only the special points
it shows, "$A$ against $B$" has A up and B across, one colour means one thing in
all its panels, a line style, marker or shading a caption names is drawn in the
panels the caption names, no axes overlays more than :data:`MAX_COINCIDENT`
curves that lie on top of each other, no axes overlays curves of which one turns
more than :data:`MAX_PERIODS_PER_INCH` times per inch where they coincide.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

import numpy as np

from workbench import plotting
from workbench.notation import caption_html, caption_tex, display_keys

E_NOTATION = re.compile(r"\d(?:\.\d+)?[eE][+\-\u2212]?\d")   # 1e-3, 1e\u22123 (a minus sign)
PANEL = re.compile(r"^\([a-z]\)$")
_KEYS = None


def reader_text_defects(text: str, what: str) -> list[str]:
    """Rule 1 on text a reader sees (pdftotext of a figure or a typeset table)."""
    global _KEYS
    if _KEYS is None:
        keys = [k for k in display_keys() if not k.isalpha() or k.islower()]
        _KEYS = re.compile(r"(?<![\w\-])(" + "|".join(map(re.escape, keys))
                           + r"|disturbance_\w+)(?![\w\-])")
    out = []
    for bad, rx in (("a code name", _KEYS), ("e-notation", E_NOTATION)):
        for m in rx.finditer(text):
            out.append(f"{what}: {bad} {m[0]!r}")
    for ch in "_\\^":
        if ch in text:
            i = text.index(ch)
            out.append(f"{what}: {ch!r} in {text[max(0, i - 25):i + 25]!r}")
    return out


#: A hyphen-minus that is a number's sign: before a digit (or ``.5``) and after no word
#: character, dot or closing bracket, so that ``R1-R4``, ``1-2`` and ``10 -> 6`` pass.
HYPHEN_MINUS = re.compile(r"(?<![\w.)\]])-(?=\.?\d)")


def hyphen_minus_defects(text: str, what: str) -> list[str]:
    """Rule 1: a negative number in a figure's text outside math is set with the minus
    sign U+2212 (:func:`workbench.format_number`), never a hyphen ("SL -4.43"): math
    (``$-4.43$``) and matplotlib's tick labels set one themselves.  ``text``: a text
    artist's string (math between ``$`` skipped) or a figure PDF's text."""
    parts = str(text).split("$")
    if len(parts) % 2 == 0:
        parts = [str(text)]
    return [f"{what}: a hyphen for a minus sign in {p[max(0, m.start() - 20):m.end() + 8]!r}"
            for i, p in enumerate(parts) if not i % 2 for m in HYPHEN_MINUS.finditer(p)]


def spaced_code_names(text: str, what: str) -> list[str]:
    """Rule 1: a code name with its underscores made spaces (``"nominal 10deg"``,
    ``"friction const"``) is still a code name; checked on the figure objects (the
    display name is what a reader should see)."""
    keys = [k.replace("_", " ") for k in display_keys() if "_" in k]
    rx = re.compile(r"(?<![\w\-])(" + "|".join(map(re.escape, keys))
                    + r"|disturbance (?:const|random) \d[\d.]*)(?![\w\-])")
    return [f"{what}: a code name with spaces {m[0]!r}" for m in rx.finditer(text)]


def pdf_text(path: Path) -> str:
    exe = shutil.which("pdftotext")
    if exe is None:
        import pytest

        pytest.skip("pdftotext not installed (poppler-utils)")
    return subprocess.run([exe, "-q", str(path), "-"], capture_output=True, text=True,
                          timeout=60).stdout


# ------------------------------------------------------------------------ figures
def _luminance(color, alpha: float = 1.0) -> float:
    """Greyscale value (Rec. 601 luma) of a colour over white paper."""
    from matplotlib.colors import to_rgba

    r, g, b, a = to_rgba(color)
    a = a * (alpha if alpha is not None else 1.0)
    y = 0.299 * r + 0.587 * g + 0.114 * b
    return a * y + (1 - a)


def _dash(line) -> tuple:
    ls = line.get_linestyle()
    if ls in ("None", "none", " ", ""):
        return ("none",)
    off, seq = line._unscaled_dash_pattern
    return ("solid",) if seq is None else tuple(round(s, 1) for s in seq)


def _drawn_texts(fig, renderer):
    """Every text artist that is drawn (visible, non-empty, tick labels in view)."""
    from matplotlib.text import Text

    texts = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for axis in (ax.xaxis, ax.yaxis):
            if not axis.get_visible():
                continue
            for tick in axis._update_ticks():
                for t in (tick.label1, tick.label2):
                    if t.get_visible() and t.get_text().strip():
                        texts.append(t)
            for t in (axis.label, axis.offsetText):
                if t.get_visible() and t.get_text().strip():
                    texts.append(t)
        texts += [t for t in ax.texts if t.get_visible() and t.get_text().strip()]
        for loc in ("left", "center", "right"):
            t = ax._left_title if loc == "left" else (
                ax.title if loc == "center" else ax._right_title)
            if t.get_text().strip():
                texts.append(t)
    for lg in _legends(fig):
        texts += [t for t in lg.get_texts() if t.get_text().strip()]
        if lg.get_title().get_text().strip():
            texts.append(lg.get_title())
    texts += [t for t in fig.texts if isinstance(t, Text) and t.get_visible()
              and t.get_text().strip()]
    return texts


def _legends(fig):
    out = list(fig.legends)
    for ax in fig.axes:
        if ax.get_legend() is not None and ax.get_legend().get_visible():
            out.append(ax.get_legend())
    return out


def _data_axes(fig):
    """The axes that show data (not colorbars, not empty or hidden axes)."""
    out = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison or hasattr(ax, "_colorbar"):
            continue
        if ax.lines or ax.collections or ax.images or ax.patches:
            out.append(ax)
    return out


def _curves(ax):
    """Lines of an axes that are curves (two or more finite points, visible)."""
    out = []
    for ln in ax.lines:
        if not ln.get_visible() or ln.get_label().startswith("_child_proxy"):
            continue
        xy = np.asarray(ln.get_xydata(), float)
        if xy.ndim == 2 and np.isfinite(xy).all(axis=1).sum() >= 2 and _dash(ln) != ("none",):
            out.append(ln)
    return out


def review_figure(fig, name: str = "figure", widths=None) -> dict[int, list[str]]:
    """The defects of one figure (rules 1, 6, 7), ``{rule: [...]}``, drawn in the style
    it was saved in (fonts resolve at draw time: outside the style a serif is DejaVu)."""
    style = getattr(plotting, "style", None)
    if style is None:
        return _review_figure(fig, name, widths)
    with style():
        return _review_figure(fig, name, widths)


def _review_figure(fig, name: str, widths) -> dict[int, list[str]]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.text import Annotation

    bad: dict[int, list[str]] = defaultdict(list)
    if not hasattr(fig.canvas, "get_renderer"):     # a closed or bare figure
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    widths = widths or (plotting.WIDTHS[plotting.current_style()]
                        if hasattr(plotting, "WIDTHS") else (3.5, 7.16))
    if not any(abs(fig.get_figwidth() - w) < 0.01 for w in widths):
        bad[6].append(f"{name}: width {fig.get_figwidth():.3f} in, not one of {widths}")
    texts = _drawn_texts(fig, renderer)
    sizes = {round(t.get_fontsize(), 2) for t in texts}
    if sizes and (min(sizes) < 7 or len(sizes) > 1):
        bad[6].append(f"{name}: type sizes {sorted(sizes)} pt (one size, >= 7 pt)")
    for t in texts:
        bad[1] += reader_text_defects(_shown(t.get_text()), f"{name} text")
        bad[1] += spaced_code_names(t.get_text(), f"{name} text")
        bad[1] += hyphen_minus_defects(t.get_text(), f"{name} text")
        bb = t.get_window_extent(renderer)
        if bb.x0 < -1 or bb.y0 < -1 or bb.x1 > W + 1 or bb.y1 > H + 1:
            bad[6].append(f"{name}: text {t.get_text()!r} outside the figure")
    for ax in fig.axes:             # units in parentheses, as in the tables
        for lab in (ax.get_xlabel(), ax.get_ylabel()):
            if re.search(r"\s\[[^\[\]]+\]$", lab):
                bad[6].append(f"{name}: axis label {lab!r} gives its unit in brackets")
    for lg in _legends(fig):
        bb = lg.get_window_extent(renderer)
        if bb.x0 < -1 or bb.y0 < -1 or bb.x1 > W + 1 or bb.y1 > H + 1:
            bad[6].append(f"{name}: legend outside the figure")
        axes = [lg.axes] if lg.axes is not None and lg in lg.axes.get_children() \
            else fig.axes
        inner = bb.shrunk(0.97, 0.9)
        for ax in axes:
            covered = 0
            for ln in _curves(ax) + [ln for ln in ax.lines if _dash(ln) == ("none",)]:
                xy = ax.transData.transform(np.asarray(ln.get_xydata(), float))
                ok = np.isfinite(xy).all(axis=1)
                xy = xy[ok]
                abox = ax.bbox
                inax = ((xy[:, 0] >= abox.x0) & (xy[:, 0] <= abox.x1)
                        & (xy[:, 1] >= abox.y0) & (xy[:, 1] <= abox.y1))
                covered += int(((xy[:, 0] > inner.x0) & (xy[:, 0] < inner.x1)
                                & (xy[:, 1] > inner.y0) & (xy[:, 1] < inner.y1)
                                & inax).sum())
            if covered:
                bad[6].append(f"{name}: a legend covers {covered} plotted points")
        # rule 7: every legend entry is something drawn
        handles = getattr(lg, "legend_handles", None) or []
        drawn = [ln for ax in (axes if lg.axes is not None else fig.axes)
                 for ln in ax.lines if ln.get_visible()]
        for h, txt in zip(handles, lg.get_texts(), strict=False):
            if isinstance(h, Patch):        # a colour swatch: that colour is drawn
                if not _colour_drawn(h.get_facecolor(), axes if lg.axes is not None
                                     else fig.axes):
                    bad[7].append(f"{name}: legend entry {txt.get_text()!r}: its colour is "
                                  "not drawn")
                continue
            if not isinstance(h, Line2D) or h.get_marker() in ("None", "none", None, "") \
                    and _dash(h) == ("none",):
                continue
            generic = _luminance(h.get_color()) < 0.05 or h.get_color() in ("0.5", "grey")

            def same(ln, h=h, generic=generic):
                return ((_dash(ln) == _dash(h) or _dash(h) == ("none",))
                        and (str(ln.get_marker()) == str(h.get_marker())
                             or h.get_marker() in ("None", "none", "", None))
                        and (generic or _luminance(ln.get_color())
                             == _luminance(h.get_color())))
            if not any(same(ln) for ln in drawn):
                bad[7].append(f"{name}: legend entry {txt.get_text()!r} is not drawn")
    data_axes = _data_axes(fig)
    for ax in data_axes:
        for loc in ("left", "center", "right"):
            if ax.get_title(loc).strip():
                bad[6].append(f"{name}: axes title {ax.get_title(loc)!r}")
        styles = {}
        for ln in _curves(ax):
            key = (ln.get_color() if isinstance(ln.get_color(), str) else
                   tuple(ln.get_color()), _dash(ln), str(ln.get_marker()),
                   ln.get_alpha())
            styles.setdefault(key, ln)
        keys = list(styles)
        for i, a in enumerate(keys):
            for b in keys[i + 1:]:
                if a[1:3] == b[1:3] and abs(_luminance(a[0], a[3])
                                            - _luminance(b[0], b[3])) < 0.1:
                    bad[6].append(f"{name}: curves {styles[a].get_label()!r} and "
                                  f"{styles[b].get_label()!r} share line style and grey")
        abox = ax.bbox
        for t in ax.texts:
            if not isinstance(t, Annotation) or not t.get_visible() or PANEL.match(
                    t.get_text()):
                continue
            if not _drawn(t, ax):      # a point outside the view: matplotlib skips it
                continue
            bb = t.get_window_extent(renderer)
            if bb.x0 < abox.x0 - 1 or bb.y0 < abox.y0 - 1 or bb.x1 > abox.x1 + 1 \
                    or bb.y1 > abox.y1 + 1:
                bad[7].append(f"{name}: label {t.get_text()!r} crosses the axes frame")
            kind = re.match(r"[A-Z]+", t.get_text())
            if kind and kind[0] == "USER":
                bad[7].append(f"{name}: user point labelled {t.get_text()!r}, not UZ")
            if kind and kind[0] in plotting.MARKERS:
                want = plotting.MARKERS[kind[0]]
                at = [ln for ln in ax.lines if _dash(ln) == ("none",)
                      and len(ln.get_xydata()) == 1
                      and np.allclose(ln.get_xydata()[0], t.xy, rtol=1e-9, atol=1e-12)]
                if at and not any(ln.get_marker() == want for ln in at):
                    bad[7].append(f"{name}: {t.get_text()!r} marked "
                                  f"{at[0].get_marker()!r}, not {want!r}")
    if len(data_axes) > 1:
        letters = sum(bool(PANEL.match(t.get_text().strip()))
                      for t in [*fig.texts, *(x for a in fig.axes for x in a.texts)])
        if letters < len(data_axes):
            bad[6].append(f"{name}: {len(data_axes)} panels, {letters} panel letters")
    if getattr(fig, "_suptitle", None) is not None and fig._suptitle.get_text():
        bad[6].append(f"{name}: a figure title")
    for ax in data_axes:
        bad[8] += _overlay_defects(ax, name)
    return {r: ms for r, ms in bad.items() if ms}


def _colour_drawn(colour, axes) -> bool:
    """Whether some line with data, or some filled area, of ``axes`` has ``colour``."""
    from matplotlib.colors import to_hex

    want = to_hex(colour)
    for ax in axes:
        for ln in ax.lines:
            if ln.get_visible() and len(ln.get_xydata()) and to_hex(ln.get_color()) == want:
                return True
        for c in ax.collections:
            fc = np.asarray(c.get_facecolor(), float).reshape(-1, 4)
            if c.get_visible() and any(to_hex(f) == want for f in fc):
                return True
        for p in ax.patches:        # axvspan, bars: a filled patch (not the axes' own)
            if p.get_visible() and p.get_fill() and to_hex(p.get_facecolor()) == want:
                return True
    return False


# ---------------------------------------------------------------- rule 8: truth
#: At most this many curves of one axes may lie on top of each other (within
#: :data:`COINCIDENT_FRACTION` of the axes' height over half their common span).
MAX_COINCIDENT = 3
COINCIDENT_FRACTION = 0.03
#: Two curves that coincide are told apart by their line styles only while one of them
#: turns less often than this per inch of axes width (a 300 s chirp measured and
#: simulated in 3.5 in is one solid band, whatever the dashes).
MAX_PERIODS_PER_INCH = 10.0


def _series(ax) -> list:
    """The data curves of an axes that are functions of x (a time series, a response):
    (line, display x, display y) of the points in view, x non-decreasing."""
    box = ax.bbox
    out = []
    for ln in ax.lines:
        if (not ln.get_visible() or ln.get_transform() != ax.transData
                or _dash(ln) == ("none",)):
            continue
        xy = np.asarray(ln.get_xydata(), float)
        if xy.ndim != 2 or len(xy) < 10:
            continue
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) < 10 or np.any(np.diff(xy[:, 0]) < 0):
            continue
        d = ax.transData.transform(xy)
        d = d[(d[:, 0] >= box.x0 - 0.5) & (d[:, 0] <= box.x1 + 0.5)]
        if len(d) >= 10:
            out.append((ln, d[:, 0], d[:, 1]))
    return out


def _turns(y: np.ndarray, h: float) -> int:
    """Reversals of ``y`` by more than ``h`` (a zigzag count with hysteresis)."""
    n, lo, hi, up = 0, y[0], y[0], None
    for v in y:
        if up is not False and v > hi:
            hi = v
        if up is not True and v < lo:
            lo = v
        if up is not False and hi - v > h:          # turned down
            n += up is True
            up, lo = False, v
        elif up is not True and v - lo > h:         # turned up
            n += up is False
            up, hi = True, v
    return n


def _overlay_defects(ax, name: str) -> list[str]:
    """Rule 8 on one axes: no more than :data:`MAX_COINCIDENT` curves on top of each
    other, and no coinciding curves too dense to tell apart."""
    out = []
    ser = _series(ax)
    box = ax.bbox
    dpi = ax.figure.dpi
    tol = COINCIDENT_FRACTION * box.height
    # -- curves on top of each other (union of pairs that coincide)
    parent = list(range(len(ser)))
    pairs: list = []

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i
    for i in range(len(ser)):
        for j in range(i + 1, len(ser)):
            (_, xa, ya), (_, xb, yb) = ser[i], ser[j]
            x0, x1 = max(xa[0], xb[0]), min(xa[-1], xb[-1])
            if x1 - x0 < 0.5 * box.width:
                continue
            xs = np.linspace(x0, x1, 400)
            a = np.clip(np.interp(xs, xa, ya), box.y0, box.y1)
            b = np.clip(np.interp(xs, xb, yb), box.y0, box.y1)
            seen = ~(((a == box.y0) & (b == box.y0)) | ((a == box.y1) & (b == box.y1)))
            if seen.sum() > 40 and np.mean(np.abs(a - b)[seen] < tol) >= 0.5:
                parent[root(j)] = root(i)
                pairs.append((i, j))
    def label(k):
        lab = ser[k][0].get_label()
        return f"curve {k + 1}" if lab.startswith("_") else repr(lab)
    groups: dict = defaultdict(list)
    for i in range(len(ser)):
        groups[root(i)].append(label(i))
    for g in groups.values():
        if len(g) > MAX_COINCIDENT:
            out.append(f"{name}: {len(g)} curves lie on top of each other in one axes "
                       f"({', '.join(g)}): small multiples or an error panel")
    # -- coinciding curves too dense to tell apart (the dashes of a curve that turns
    #    every few points are lost: measured and simulated become one band)
    def rate(k):
        _ln, x, y = ser[k]
        return _turns(y, tol) / 2 / max((x[-1] - x[0]) / dpi, 1e-3)
    for i, j in pairs:             # the smoother of the two stays visible if it is slow
        fast = min(rate(i), rate(j))
        if fast > MAX_PERIODS_PER_INCH:
            out.append(f"{name}: {label(i)} and {label(j)} coincide and turn "
                       f"{fast:.0f} times per inch: zoom windows")
            break
    return out


STYLE_WORDS = {"dash-dotted": "dashdot", "dash-dot": "dashdot", "solid": "solid",
               "dashed": "dashed", "dotted": "dotted"}
MARKER_WORDS = {"cross": "xX+P1234", "circle": "o", "dot": "o.", "star": "*",
                "square": "s", "triangle": "^v<>", "diamond": "Dd"}
_STYLE_RX = re.compile(r"(?<![\w-])(dash-dotted|dash-dot|solid|dashed|dotted|shaded|"
                       r"(?:cross|circle|dot|star|square|triangle|diamond)(?:es|s)?)(?![\w-])",
                       re.I)
_LETTERS = re.compile(r"\(([a-z])\)\s*[-\u2013]\s*\(([a-z])\)|\(([a-z](?:,\s*[a-z])*)\)")


def _style_class(line) -> str:
    d = _dash(line)
    if d == ("none",):
        return "none"
    if d == ("solid",):
        return "solid"
    ons = d[0::2]
    if all(o <= 1.5 for o in ons):
        return "dotted"
    return "dashdot" if any(o <= 1.5 for o in ons) else "dashed"


def _draws(ax, word: str) -> bool:
    """Whether ``ax`` draws what a caption's style word names."""
    from matplotlib.collections import PathCollection

    w = word.lower()
    if w == "shaded":
        return bool(ax.patches) or any(not isinstance(c, PathCollection)
                                       for c in ax.collections)
    if w in STYLE_WORDS:
        return any(_style_class(ln) == STYLE_WORDS[w] for ln in ax.lines
                   if ln.get_visible() and len(ln.get_xydata()) >= 2)
    base = re.sub(r"(es|s)$", "", w)
    if base not in MARKER_WORDS:
        base = w[:-1] if w[:-1] in MARKER_WORDS else w
    marks = MARKER_WORDS.get(base, "")
    return (any(str(ln.get_marker()) in marks for ln in ax.lines if ln.get_visible())
            or any(isinstance(c, PathCollection) for c in ax.collections))


def caption_style_defects(fig, caption: str, name: str = "figure") -> list[str]:
    """Rule 8: every line style, marker or shading the caption names is drawn where the
    caption says.  The caption is cut into clauses (at ``;`` and at sentence ends); a
    clause's first panel letters ``(b)``, ``(c)-(e)``, ``(a, f)`` are its scope (none:
    every panel).  A key ``dashed: the fitted slopes`` (the word, then a colon) says the
    thing is drawn so in every panel of the scope; a convention ``unstable dashed``,
    ``(cross)``, ``the dot is ...`` in at least one (a marker word is read as a
    key only in these forms: not in "crosses zero" or "the square root")."""
    axes = _data_axes(fig)
    letter_of = {}
    for ax in axes:
        for t in ax.texts:
            m = PANEL.match(t.get_text().strip())
            if m:
                letter_of[t.get_text().strip()[1]] = ax
    out = []
    for clause in re.split(r";|\.\s+(?=[A-Z(])", caption):
        scope = axes
        m = _LETTERS.search(clause)
        if m and letter_of:
            if m[1]:
                names = [chr(k) for k in range(ord(m[1]), ord(m[2]) + 1)]
            else:
                names = [x.strip() for x in m[3].split(",")]
            scope = [letter_of[k] for k in names if k in letter_of] or axes
        for w in _STYLE_RX.finditer(clause):
            word = w[1]
            base = word.lower()
            is_marker = not (base in STYLE_WORDS or base == "shaded")
            before, after = clause[:w.start()], clause[w.end():]
            key = re.match(r"[^:;.()]{0,40}:", after) is not None
            if is_marker and not (key or before.rstrip().endswith("(")
                                  or re.search(r"\bthe\s*$", before, re.I)
                                  and re.match(r"\s+(is|are|marks?)\b", after)):
                continue                     # "crosses zero", "a square root": not a key
            have = [ax for ax in scope if _draws(ax, word)]
            if (key and len(have) < len(scope)) or not have:
                where = "every panel of its clause" if key else "any panel of its clause"
                out.append(f"{name}: the caption's {word!r} is not drawn in {where} "
                           f"({len(have)} of {len(scope)}): {clause.strip()[:90]!r}")
    return out


def _shown(text: str) -> str:
    """What mathtext shows of a label (math rendered: ``$k_4$`` has no ``_``)."""
    from workbench.notation import to_text

    parts = str(text).replace("\\mathdefault", "").split("$")
    if len(parts) % 2 == 0:
        parts = [str(text)]
    return "".join(to_text(f"${p}$").replace("^", "") if i % 2 else p
                   for i, p in enumerate(parts))


# ---------------------------------------------------------- rule 8: a figure is true
#: Special-point abbreviations a caption may name (with a number: HB1, BPC2).
POINT_NAMES = re.compile(r"(?<![\w-])((?:HB|LPC|BPC|LP|BP|UZ|PD|NS|GH|BT|CPC|CP|ZH)\d*"
                         r"|R[1-4])(?![\w-])")
#: ``$A$ against [a few words] $B$``: A is drawn against B (A up, B across).
AGAINST = re.compile(r"\$([^$]+)\$ against (?:[A-Za-z ]{0,40}?)\$([^$]+)\$")


def caption_point_defects(name: str, caption: str, shown: str) -> list[str]:
    """Rule 8: every special point a caption names (HB1, GH, CPC) is drawn: it appears
    in the figure's text (``shown``: the PDF's text, or the drawn texts joined)."""
    drawn = set(POINT_NAMES.findall(shown))
    kinds = {re.sub(r"\d+$", "", d) for d in drawn}
    out = []
    for m in dict.fromkeys(POINT_NAMES.findall(caption)):
        if m not in drawn and not (m.isalpha() and m in kinds):
            out.append(f"{name}: the caption names {m}, which the figure does not show")
    return out


def caption_axes_defects(name: str, caption: str, fig) -> list[str]:
    """Rule 8: a caption's "$A$ against $B$" is drawn so: some axes has A in its y label
    and B in its x label."""
    out = []
    for a, b in AGAINST.findall(caption):
        if not any(a.strip() in ax.get_ylabel() and b.strip() in ax.get_xlabel()
                   for ax in fig.axes):
            out.append(f"{name}: the caption draws ${a}$ against ${b}$, the axes do not")
    return out


def _colour_key(art) -> tuple | None:
    """What a reader tells an artist by: its colour if it has one (chromatic), else its
    grey, line style and marker (black and greys are told apart by style)."""
    from matplotlib.colors import to_hex, to_rgba
    from matplotlib.lines import Line2D

    if isinstance(art, Line2D):
        c = art.get_color()
    elif hasattr(art, "get_facecolor"):
        c = np.asarray(art.get_facecolor(), float)
        if c.ndim == 2:
            if not len(c):
                return None
            c = c[0]
    else:
        return None
    rgb = np.asarray(to_rgba(c))[:3]
    if rgb.max() - rgb.min() > 0.1:
        return ("colour", to_hex(rgb))
    style = (_dash(art), str(art.get_marker())) if isinstance(art, Line2D) else ()
    return ("grey", to_hex(rgb), *style)


_STABILITY = re.compile(r"\s*\((?:stable|unstable)\)$")


def _meaning(label: str) -> str:
    """What a legend label names: its words up to a detail (``: ...`` or `` (...)``
    outside math: "LMI, dead zone: range over 20 ms" names "LMI, dead zone"), with its
    white space (a wrapped label) made one space."""
    from workbench.notation import display_text

    text = " ".join(_STABILITY.sub("", display_text(label)).split())
    parts = text.split("$")
    out = []
    for i, part in enumerate(parts):
        if i % 2 == 0 and len(parts) % 2 == 1:
            m = re.search(r":\s| \(", part)
            if m:
                out.append(part[:m.start()])
                break
        out.append(part)
    return "$".join(out).strip()


def colour_defects(fig, name: str = "figure") -> list[str]:
    """Rule 8: one colour, one meaning in all panels of a figure: the labelled curves,
    points and areas of every axes and every legend entry of one colour name one thing
    (:func:`_meaning`: stable and unstable parts of one branch, or a detail of it, are
    one meaning)."""
    meanings: dict[tuple, set[str]] = defaultdict(set)

    def add(art, label: str) -> None:
        key = _colour_key(art)
        if key is not None and label and not label.startswith("_"):
            meanings[key].add(_meaning(label))
    for ax in fig.axes:
        for art in [*ax.lines, *ax.collections, *ax.patches]:
            add(art, art.get_label())
    for lg in _legends(fig):
        for h, t in zip(getattr(lg, "legend_handles", None) or [], lg.get_texts(),
                        strict=False):
            if h is not None:
                add(h, t.get_text())
    return [f"{name}: {k[1]} means {len(v)} things: " + "; ".join(sorted(v))
            for k, v in meanings.items() if len(v) > 1]


def check_figures(folder: Path, figures: dict) -> dict[int, list[str]]:
    """Rules 1, 2, 6, 7 over a results folder: the figure objects ``figures`` (name ->
    Figure, as :func:`workbench.plotting.keep_figures` collects them when the folder
    is written), the text of every figure PDF, and every caption of the manifest
    compiled in the documented page and rendered as HTML.  Asserts no defect."""
    bad = review_folder_figures(folder, figures)
    assert not any(bad.values()), "\n".join(f"rule {r}: {m}" for r, ms in
                                            sorted(bad.items()) for m in ms[:20])
    return bad


def review_folder_figures(folder: Path, figures: dict | None) -> dict[int, list[str]]:
    folder = Path(folder)
    bad: dict[int, list[str]] = defaultdict(list)
    captions = json.loads((folder / "manifest.json").read_text()).get("captions", {})
    for name, fig in sorted((figures or {}).items()):
        for r, ms in review_figure(fig, name).items():
            bad[r] += ms
        bad[8] += colour_defects(fig, name) + caption_axes_defects(
            name, captions.get(name, ""), fig)
    for pdf in sorted(folder.glob("*.pdf")):
        text = pdf_text(pdf)
        bad[1] += reader_text_defects(text, pdf.name) + hyphen_minus_defects(text, pdf.name)
        if pdf.stem in captions:
            bad[8] += caption_point_defects(pdf.stem, captions[pdf.stem], text)
    bad[2] += caption_defects(captions, folder / ".captions")
    for name, fig in sorted((figures or {}).items()):
        if name in captions:
            bad[8] += caption_style_defects(fig, captions[name], name)
    return {r: ms for r, ms in bad.items() if ms}


def caption_defects(captions: dict, work: Path) -> list[str]:
    """Rule 2: every caption compiles as a figure caption and renders as HTML without a
    backslash or a dollar left over."""
    from latex import compile_tex

    out = []
    for name, c in captions.items():
        h = caption_html(c)
        if "\\" in h or "$" in h:
            out.append(f"caption of {name}: HTML {h[:80]!r}")
    if captions:
        body = "\n".join(f"\\begin{{figure}}\\caption{{{caption_tex(c)}}}\\end{{figure}}"
                         "\\clearpage" for c in captions.values())
        errors, _ = compile_tex(body, Path(work))
        shutil.rmtree(work, ignore_errors=True)
        out += [f"captions: {e}" for e in errors]
    return out


# ------------------------------------------------------------------------- tables
def _body_rows(tex: str) -> list[list[list[str]]]:
    """The body cells of every tabular part of a LaTeX table (rows of cells)."""
    parts = []
    for m in re.finditer(r"\\midrule\n(.*?)\\bottomrule", tex, re.S):
        rows = []
        for ln in m[1].strip().split("\n"):
            ln = ln.strip()
            if ln.endswith(r"\\"):
                ln = ln[:-2]
            rows.append([c.strip() for c in re.split(r"(?<!\\)&", ln)])
        parts.append(rows)
    return parts


def _digits(num: str) -> tuple[int, int, str]:
    """(decimals, significant digits, kind) of a number as printed in ``\\num{}``."""
    mant, _, exp = num.lstrip("+-").partition("e")
    whole, _, frac = mant.partition(".")
    sig = len((whole + frac).lstrip("0")) or 1
    return len(frac), sig, "e" if exp else ("f" if frac else "d")


def review_table(t, work: Path) -> dict[int, list[str]]:
    """The defects of one table (rules 1, 3, 4, 5), compiled in the documented page."""
    from latex import compile_tex

    bad: dict[int, list[str]] = defaultdict(list)
    tex = t.to_latex()
    errors, over = compile_tex(tex, Path(work))
    log = (Path(work) / "doc.log").read_text(errors="replace")
    bad[3] += [f"{t.name}: {e}" for e in errors[:3]]
    if "Float too large" in log:
        m = re.search(r"Float too large for page by ([\d.]+)pt", log)
        bad[3].append(f"{t.name}: float too large by {m[1] if m else '?'} pt")
    if re.search(r"Overfull \\vbox", log):
        bad[3].append(f"{t.name}: overfull vbox")
    if [o for o in over if o > 0.5]:
        bad[3].append(f"{t.name}: overfull by {over} pt")
    pdf = Path(work) / "doc.pdf"
    if pdf.exists():
        text = pdf_text(pdf)
        bad[1] += reader_text_defects(text, f"{t.name}.tex")
    shutil.rmtree(work, ignore_errors=True)
    parts = _body_rows(tex)
    layout = t._layout()[0]
    numeric = [t._numeric(i) for i in range(len(t.columns))]
    shared = set.intersection(*map(set, layout)) if len(layout) > 1 else set()
    for p, (cols, rows) in enumerate(zip(layout, parts, strict=False)):
        if len(layout) == 1:
            break                   # one part: the identical-rows check below
        ident = [k for k, i in enumerate(cols) if not numeric[i] or i in shared]
        seen = [tuple(r[k] for k in ident) for r in rows]
        dup = {s for s in seen if seen.count(s) > 1}
        if dup:
            bad[4].append(f"{t.name} part {p + 1}: rows not identified "
                          f"({len(dup)} repeated, e.g. {sorted(dup)[0]})")
    whole = [tuple(r) for r in t.rows]
    if len(set(map(repr, whole))) < len(whole):
        bad[5].append(f"{t.name}: identical rows")
    for cols, rows in zip(layout, parts, strict=False):
        for k, i in enumerate(cols):
            col = t.columns[i]
            nums = [m for r in rows for m in re.findall(r"\\num\{([^}]*)\}", r[k])]
            info = [_digits(n) for n in nums]
            if any(kind != "d" for _, _, kind in info):
                over = [n for n, (_, s, kind) in zip(nums, info, strict=True)
                        if kind != "d" and s > getattr(col, "digits", 6)]
                if over:
                    bad[5].append(f"{t.name}.{col.name}: {over[0]} has more than "
                                  f"{getattr(col, 'digits', 6)} significant digits")
            if col.uniform and len({(d, kind) for d, _, kind in info}) > 1:
                bad[5].append(f"{t.name}.{col.name}: mixed decimals "
                              f"{sorted({n for n in nums})[:4]}")
    return {r: ms for r, ms in bad.items() if ms}


def review_tables(folder: Path, tmp: Path) -> dict[int, list[str]]:
    from workbench.report import stored_tables

    bad: dict[int, list[str]] = defaultdict(list)
    for t in stored_tables(Path(folder)) or []:
        for r, ms in review_table(t, Path(tmp) / f"review-{t.name}").items():
            bad[r] += ms
    return {r: ms for r, ms in bad.items() if ms}


def check_tables(folder: Path, tmp: Path) -> dict[int, list[str]]:
    """Rules 1, 3, 4, 5 over every table of a results folder (``tables.json``, rendered
    by the current code).  Asserts no defect."""
    bad = review_tables(folder, tmp)
    assert not any(bad.values()), "\n".join(f"rule {r}: {m}" for r, ms in
                                            sorted(bad.items()) for m in ms[:20])
    return bad


def _drawn(t, ax) -> bool:
    """Whether matplotlib draws the annotation ``t``: one whose point (in data
    coordinates) lies outside the axes' view is clipped unless annotation_clip is False."""
    if t.get_annotation_clip() is False or t.xycoords != "data":
        return True
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    x, y = t.xy
    return bool(x0 <= x <= x1 and y0 <= y <= y1)


# ------------------------------------------------------- rule 9: headline numbers
def headline_defects(folder: Path, stored: bool = True) -> list[str]:
    """Rule 9: every headline number of a results folder's summary has a registered
    description (symbol, unit, meaning), not the fallback; ``stored=False`` uses the
    problem's registered descriptions instead of those in the manifest (a folder
    written before the manifest held them)."""
    from workbench.browse import headline_rows

    folder = Path(folder)
    man = json.loads((folder / "manifest.json").read_text())
    summary = json.loads((folder / "summary.json").read_text())
    units = {p["name"]: p.get("unit", "") for p in man.get("parameters", [])}
    rows = headline_rows(man["problem"], summary, man.get("headlines") if stored else None,
                         units)
    out = [f"{folder.name}: headline {k!r} has no description" for k, _v, _h, reg in rows
           if not reg]
    if not rows:
        out.append(f"{folder.name}: no headline numbers")
    return out


def check_headlines(folder: Path) -> None:
    """Asserts :func:`headline_defects` finds none."""
    bad = headline_defects(folder)
    assert not bad, "\n".join(bad)
