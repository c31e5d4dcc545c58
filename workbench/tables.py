"""Paper tables: one :class:`Table`, written as CSV, Markdown, LaTeX and HTML.

* **CSV** holds plain numbers at full precision (``repr`` of a float), so pandas and
  pgfplots read every numeric column as numbers; a missing value is an empty cell.
* **Markdown** has the header's column count in every row (``|`` escaped) and math
  turned into Unicode text.
* **LaTeX** uses booktabs and siunitx (the preamble is :data:`PREAMBLE`): math headers,
  units with ``\\si``, numbers with ``\\num`` and the same decimals down a column.  A
  table that is wider than a column of a two-column journal page becomes a ``table*``;
  long text columns wrap, and a table wider than the page is split into stacked parts
  that repeat its key columns.  The label is ``tab:PROBLEM:TABLE``.
* **HTML** for the browsable report and for notebooks (``_repr_html_``).
"""

from __future__ import annotations

import csv
import dataclasses
import html
import io
import math
import re
from dataclasses import dataclass, field
from typing import Any, Sequence

from .core import plain
from .notation import (
    NO_UNIT,
    caption_tex,
    display,
    display_text,
    sci_math,
    si,
    symbol,
    tex_label,
    tex_text,
    to_text,
)

FORMATS = ("csv", "markdown", "latex")
EXT = {"csv": "csv", "markdown": "md", "latex": "tex"}

#: The LaTeX preamble the exported tables need (documented in the README).
PREAMBLE = r"""\usepackage{booktabs}
\usepackage{siunitx}
\usepackage{array}
\sisetup{group-digits=none}"""

#: A one-page two-column document that the exported tables compile in: the
#: page of IEEE and Elsevier journals (7.16 in text, 3.5 in columns).  ``%s`` is the
#: table.  The tests compile every exported table in it with pdflatex.
DOCUMENT = r"""\documentclass[10pt,twocolumn]{article}
\usepackage[letterpaper,textwidth=7.16in,textheight=9.5in,columnsep=0.16in]{geometry}
\usepackage{amsmath}
%s
\begin{document}
%%s
\end{document}
""" % PREAMBLE.replace("%", "%%")

#: Widths the LaTeX layout plans for (pt): a column and the text of a two-column page
#: (IEEE and Elsevier journals: 3.5 in and 7.16 in, less a margin).
COLUMN_PT, TEXT_PT = 238.0, 496.0
#: The height a float may fill (pt): 9.5 in of text, less a margin for the float's
#: separation; a taller table is split by rows (:meth:`Table.to_latex`).
TEXT_HEIGHT_PT = 640.0
_LINE_PT = 9.5         # a \footnotesize line
_CHAR_PT = 3.9         # a digit at \footnotesize is 4 pt; numbers have narrow . and -
_TEXT_CHAR_PT = 4.4    # an average text character, generous (capitals, m, w)
_SEP_PT = 8.0          # 2 x \tabcolsep (4 pt)
_WRAP_MIN_PT = 90.0    # a wrapped text column is never narrower


@dataclass(frozen=True)
class Column:
    """A table column.

    Parameters
    ----------
    name : str
        Plain header (CSV, Markdown, HTML), e.g. ``"max theta1"``.
    unit : str
        Unit in the plain notation (``"rad/s"``, ``"kg m^2"``, ``"1/s"``); typeset with
        siunitx in LaTeX.
    fmt : str
        Number format (Python format spec).  LaTeX and Markdown use the same decimals
        down a column (see :func:`column_format`); CSV keeps full precision.
    tex : str, optional
        LaTeX header (math between ``$``).  Default: the name as a symbol when it is one
        (``k4`` -> ``$k_{4}$``), else the name as text.
    symbols : bool
        String cells are symbol names (``sigma_a1``): typeset in math.
    uniform : bool
        Same decimals down the column (False: each number by ``fmt`` alone, for columns
        whose rows measure different things, such as a checks table's values).
    digits : int
        The most significant digits a number of this column prints (LaTeX, Markdown,
        HTML; CSV keeps full precision).  Default 6: a reader's table.  More only with
        ``why``.
    why : str
        Why the column needs more than 6 digits (a value compared with a reference to
        1e-10): required when ``digits > 6``, and said in the table's notes.
    """

    name: str
    unit: str = ""
    fmt: str = ".6g"
    tex: str | None = None
    symbols: bool = False
    uniform: bool = True
    digits: int = 6
    why: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.digits, int) or self.digits < 1:
            raise ValueError(f"column {self.name!r}: digits = {self.digits!r}; expected "
                             "a positive integer")
        if self.digits > 6 and not self.why:
            raise ValueError(f"column {self.name!r}: digits = {self.digits} needs a "
                             "reason (why=...): a reader's table prints at most 6")

    def header(self) -> str:
        """The plain header, ``name [unit]``."""
        return self.name if self.unit in NO_UNIT else f"{self.name} [{self.unit}]"

    def tex_header(self) -> tuple[str, str]:
        """LaTeX header and unit (the unit may be empty)."""
        sym = symbol(self.name)
        head = self.tex or (f"${sym}$" if sym else tex_text(display(self.name),
                                                             math=False))
        return head, si(self.unit) if self.unit not in NO_UNIT else ""

    def text_header(self, html_: bool = False) -> str:
        """The header in Unicode text (math of ``tex`` converted)."""
        name = to_text(self.tex, html_) if self.tex else (
            html.escape(display(self.name)) if html_ else display(self.name))
        if self.unit in NO_UNIT:
            return name
        return f"{name} [{html.escape(self.unit) if html_ else self.unit}]"


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def column_format(col: Column, values: Sequence[Any]) -> str:
    """The format spec that gives a column the same decimals in every row.

    ``f`` and ``e`` specs keep their kind, with no more than ``col.digits`` significant
    digits for the largest value.  A ``g`` spec of precision p (at most ``col.digits``)
    becomes fixed point with the decimals that give the largest value p significant
    digits (at least two for the smallest when that stays within ``col.digits``), or
    scientific with p - 1 mantissa decimals when the values span too many decades for
    that (or are very large or small).  Integers stay integers."""
    nums = [float(v) for v in values if _number(v) and math.isfinite(float(v))]
    m = re.fullmatch(r"(?P<head>[^.]*)\.(?P<p>\d+)(?P<t>[a-zA-Z%])", col.fmt)
    if not nums or m is None:
        return col.fmt
    digits = getattr(col, "digits", 6)
    mags = [abs(v) for v in nums if v != 0.0]
    # the magnitude after rounding (9.9999999 prints as 10.0000: two integer digits)
    emax = math.floor(math.log10(float(f"{max(mags):.{digits}g}"))) if mags else 0
    if m["t"] in "eE":
        return f"{m['head']}.{min(int(m['p']), digits - 1)}{m['t']}"
    if m["t"] in "fF":
        return f"{m['head']}.{min(int(m['p']), max(0, digits - 1 - emax))}{m['t']}"
    if m["t"] not in "gG":
        return col.fmt
    if all(isinstance(v, int) for v in values if _number(v)):
        return "d"
    p = min(max(int(m["p"]), 1), digits)
    if not mags:
        return ".0f"
    emin = math.floor(math.log10(min(mags)))
    d0 = max(0, p - 1 - emax)
    d = max(d0, 1 - emin)
    if emax >= 7 or emin < -4 or d - d0 > 3 or (emax + 1 + d > digits and d > d0):
        return f".{p - 1}e"
    return f".{d}f"


def _capped(col: Column) -> str:
    """A non-uniform column's spec with at most ``col.digits`` significant digits."""
    m = re.fullmatch(r"(?P<head>[^.]*)\.(?P<p>\d+)(?P<t>[gGeE])", col.fmt)
    if m is None:
        return col.fmt
    p = int(m["p"])
    cap = col.digits - 1 if m["t"] in "eE" else col.digits
    return f"{m['head']}.{min(p, cap)}{m['t']}"


def _fmt_number(v: Any, spec: str) -> str:
    if spec == "d":
        return str(int(v))
    return format(v, spec)


def _cell_text(v: Any, spec: str, col: Column | None = None, html_: bool = False) -> str:
    """A cell as Unicode text (Markdown, CSV) or escaped HTML; math converted."""
    v = plain(v)
    if isinstance(v, str):
        sym = symbol(v) if col is not None and col.symbols else None
        return to_text(f"${sym}$" if sym else sci_math(display_text(v)), html_)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "--"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if _number(v):
        return _fmt_number(v, spec)
    if isinstance(v, complex):
        sign = "+" if v.imag >= 0 else "-"
        return f"{_fmt_number(v.real, spec)}{sign}{_fmt_number(abs(v.imag), spec)}j"
    return html.escape(str(v)) if html_ else str(v)


def _num(s: str) -> str:
    return rf"\num{{{s}}}" if s not in ("inf", "-inf", "nan") else (
        {"inf": r"$\infty$", "-inf": r"$-\infty$"}.get(s, "--"))


def _cell_tex(v: Any, spec: str, col: Column, wrap: bool) -> str:
    v = plain(v)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "--"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if _number(v):
        return _num(_fmt_number(v, spec))
    if isinstance(v, complex):
        sign = "+" if v.imag >= 0 else "-"
        return (rf"${_num(_fmt_number(v.real, spec))} {sign} "
                rf"{_num(_fmt_number(abs(v.imag), spec))}\,\mathrm{{j}}$")
    s = str(v)
    sym = symbol(s) if col.symbols else None
    if sym:
        return f"${sym}$"
    out = caption_tex(_code_math(s))
    if wrap:                      # let long tokens break after , / = _ in a p column
        out = re.sub(r"(,|/|=|\\_)(?=\S)", r"\1\\allowbreak{}", out)
    return out


def _code_math(s: str) -> str:
    """A cell written in code notation as math: a power (``s^4``) or a subscript
    (``k4_1``) that a reader should see typeset, not as ``s\\^{}4``."""
    if "$" in s:
        return s
    if re.fullmatch(r"[A-Za-z]\^\{?-?\d+\}?", s):       # a Routh row label, s^4
        base, _, exp = s.partition("^")
        return f"${base}^{{{exp.strip('{}')}}}$"
    sym = symbol(s) if "_" in s else None
    return f"${sym}$" if sym else s


def _visible(tex: str) -> float:
    """Characters a LaTeX cell shows (for the width estimate; ``\\num{1.5e-09}`` shows
    as 1.5x10 and a small exponent)."""
    s = re.sub(r"\\num\{([^}e]*)e?([+-]?)0*([^}]*)\}", lambda m: m[1] + (
        "x10^" + m[2].strip("+") + m[3] if m[3] else ""), tex)
    s = re.sub(r"\\si\{([^}]*)\}", lambda m: "x" * (1 + 2 * m[1].count("\\")), s)
    s = re.sub(r"\\[A-Za-z]+", "x", s)
    s = re.sub(r"\\allowbreak|\\[,;:!]|[{}$_]", "", s)
    return len(s) + 0.2 * s.count("^")        # "x10^" is wider than four digits


@dataclass
class Table:
    """A paper table: name (file stem), caption, columns, rows and notes.

    ``caption`` and ``notes`` may hold math between ``$``.  ``problem`` (set by the
    results writer) makes the label ``tab:PROBLEM:NAME``; ``key`` leading columns are
    repeated in every part of a table split for width."""

    name: str
    caption: str
    columns: Sequence[Column]
    rows: list[list[Any]] = field(default_factory=list)
    notes: str = ""
    problem: str = ""
    key: int = 1

    @property
    def label(self) -> str:
        """``tab:PROBLEM:NAME`` (``tab:NAME`` outside a problem)."""
        return tex_label(f"tab:{self.problem}:{self.name}" if self.problem
                         else f"tab:{self.name}")

    def add(self, *row: Any) -> None:
        if len(row) != len(self.columns):
            raise ValueError(f"table {self.name}: row has {len(row)} cells, "
                             f"expected {len(self.columns)}")
        self.rows.append(list(row))

    def _notes(self) -> str:
        """The notes, with the reason of every column that prints more than 6 digits."""
        why = [f"{c.tex or display(c.name)}: {c.digits} significant digits ({c.why})"
               for c in self.columns if c.digits > 6]
        return " ".join([self.notes] * bool(self.notes) + (
            ["Digits: " + "; ".join(why) + "."] if why else []))

    def _specs(self) -> list[str]:
        return [column_format(c, [r[i] for r in self.rows]) if c.uniform
                else _capped(c) for i, c in enumerate(self.columns)]

    def _numeric(self, i: int) -> bool:
        vals = [plain(r[i]) for r in self.rows if plain(r[i]) is not None]
        return bool(vals) and all(_number(v) for v in vals)

    # ---------------------------------------------------------------------- CSV
    def to_csv(self) -> str:
        """CSV: header ``name [unit]``, numbers at full precision, missing empty."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([c.header() for c in self.columns])
        for r in self.rows:
            w.writerow([_csv_cell(v) for v in r])
        return buf.getvalue()

    # ----------------------------------------------------------------- Markdown
    def to_markdown(self) -> str:
        """GitHub Markdown: escaped ``|``, one cell per column in every row."""
        def md(s: str) -> str:
            return s.replace("|", "\\|").replace("\n", " ")

        specs = self._specs()
        head = [md(c.text_header()) for c in self.columns]
        out = [f"**Table: {md(_reader_text(self.caption))}**", "",
               "| " + " | ".join(head) + " |",
               "|" + "|".join("---:" if self._numeric(i) else ":---"
                              for i in range(len(self.columns))) + "|"]
        out += ["| " + " | ".join(md(_cell_text(v, s, c)) for v, s, c in
                                  zip(r, specs, self.columns, strict=True)) + " |"
                for r in self.rows]
        if self._notes():
            out += ["", md(_reader_text(self._notes()))]
        return "\n".join(out) + "\n"

    # --------------------------------------------------------------------- HTML
    def to_html(self) -> str:
        """An HTML ``<table>`` with its caption (for the report and notebooks)."""
        specs = self._specs()
        num = [self._numeric(i) for i in range(len(self.columns))]
        head = "".join(f"<th>{c.text_header(True)}</th>" for c in self.columns)
        body = "".join(
            "<tr>" + "".join(f'<td class="{"num" if n else "txt"}">'
                             f"{_cell_text(v, s, c, True)}</td>"
                             for v, s, n, c in zip(r, specs, num, self.columns, strict=True))
            + "</tr>"
            for r in self.rows)
        notes = (f"<p class='notes'>{_reader_text(self._notes(), True)}</p>"
                 if self._notes() else "")
        return (f"<table class='wb' id='{html.escape(self.label)}'><caption>"
                f"{_reader_text(self.caption, True)}</caption><thead><tr>{head}</tr>"
                "</thead>"
                f"<tbody>{body}</tbody></table>{notes}")

    def _repr_html_(self) -> str:
        return self.to_html()

    def to_pandas(self):
        """A pandas DataFrame (columns ``name [unit]``, numbers as numbers)."""
        import pandas as pd

        return pd.DataFrame([[_frame_cell(v) for v in r] for r in self.rows],
                            columns=[c.header() for c in self.columns])

    # -------------------------------------------------------------------- LaTeX
    def _layout(self) -> tuple[list[list[int]], list[str | None], list[str], list[float]]:
        """The LaTeX plan: parts (column indices per stacked tabular), wrap widths of
        text columns, heads, and the estimated width of every column (pt)."""
        specs = self._specs()
        heads, ones, width, unbroken = [], [], [], []
        for i, c in enumerate(self.columns):
            head, unit = c.tex_header()
            cells = [_cell_tex(r[i], specs[i], c, False) for r in self.rows]
            room = max([_visible(x) for x in cells] + [10])
            one = f"{head} ({unit})" if unit else head
            ones.append(one)
            if _visible(one) <= room:
                lines = [one]
            else:
                lines = ([head] if _visible(head) <= room or " " not in head
                         else _split_head(head, room)) + ([f"({unit})"] if unit else [])
            heads.append(lines[0] if len(lines) == 1 else
                         r"\begin{tabular}[b]{@{}c@{}}" + r"\\".join(lines)
                         + r"\end{tabular}")
            cpt = _CHAR_PT if self._numeric(i) else _TEXT_CHAR_PT
            width.append(max(_visible(x) for x in [*cells, *lines]) * cpt + _SEP_PT)
            # a wrapped column is never narrower than its longest word or formula
            unbroken.append(max([_visible(w) for x in [*cells, one] for w in _words(x)]
                                + [0]) * cpt + _SEP_PT)
        for limit in (COLUMN_PT, TEXT_PT):   # a column if wrapping text gets there
            wrap, w_, h_ = self._wrap(width, heads, ones, unbroken, limit)
            if sum(w_) <= limit:
                return [list(range(len(width)))], wrap, h_, w_
        width, heads = w_, h_
        key = self._key_columns(len(width))
        if len(key) >= len(width) or sum(width[i] for i in key) > TEXT_PT / 2:
            key = list(range(min(self.key, len(width) - 1)))   # text all the way
        rest = [i for i in range(len(width)) if i not in key]
        room = TEXT_PT - sum(width[i] for i in key)
        n = math.ceil(sum(width[i] for i in rest) / room)
        target = sum(width[i] for i in rest) / n
        parts: list = []
        cur: list = []
        cw = 0.0
        for i in rest:                 # n parts of about equal width, none over the page
            if cur and (cw + width[i] > room or (cw + width[i] / 2 > target
                                                 and len(parts) < n - 1)):
                parts.append(key + cur)
                cur, cw = [], 0.0
            cur.append(i)
            cw += width[i]
        return parts + [key + cur], wrap, heads, width

    def _wrap(self, width: list[float], heads: list[str], ones: list[str],
              unbroken: list[float], limit: float
              ) -> tuple[list[str | None], list[float], list[str]]:
        """Wrap the longest text columns (p columns) until the table fits ``limit``."""
        wrap: list[str | None] = [None] * len(width)
        width, heads = list(width), list(heads)
        total = sum(width)
        text = [i for i in range(len(width)) if not self._numeric(i)]
        for i in sorted(text, key=lambda j: -width[j]):
            if total <= limit:
                break
            w = max(_WRAP_MIN_PT, unbroken[i], limit - (total - width[i]))
            if w < width[i]:
                wrap[i] = f"{w - _SEP_PT:.0f}pt"
                heads[i] = ones[i]                   # a p column wraps its head too
                total, width[i] = total - width[i] + w, w
        return wrap, width, heads

    def _key_columns(self, n: int) -> list[int]:
        """The columns every part of a split table repeats: the declared ``key``
        leading columns and every leading text column (a scenario and its controller),
        and more text columns until the key identifies each row."""
        k = min(self.key, n)
        while k < n and not self._numeric(k):
            k += 1
        def unique(cols):
            seen = [tuple(repr(plain(r[i])) for i in cols) for r in self.rows]
            return len(set(seen)) == len(seen)
        key = list(range(k))
        for i in range(k, n):
            if unique(key) or len(key) >= 3:
                break
            if not self._numeric(i):
                key.append(i)
        return key

    def wide(self) -> bool:
        """True when the table needs the page width (a ``table*``)."""
        parts, _, _, width = self._layout()
        return _wide(parts, width)

    def to_latex(self, tabular_only: bool = False) -> str:
        """booktabs/siunitx LaTeX (preamble: :data:`PREAMBLE`).

        A float (``table``, or ``table*`` when wider than a column) with caption and
        label, or with ``tabular_only`` only the tabular(s) for the user's own float.
        A table taller than the page (a checks table, a full branch listing) is split
        by rows over floats of at most :data:`TEXT_HEIGHT_PT`, the later ones captioned
        "(continued)"; each repeats the header."""
        specs = self._specs()
        parts, wrap, heads, width = self._layout()
        cells = [[_cell_tex(r[i], specs[i], self.columns[i], bool(wrap[i]))
                  for i in range(len(self.columns))] for r in self.rows]
        env = "table*" if _wide(parts, width) else "table"
        chunks = self._row_chunks(parts, wrap, heads, width, cells,
                                  TEXT_PT if env == "table*" else COLUMN_PT)

        def body(rows: list[int]) -> str:
            blocks = []
            for part in parts:
                align = "".join(
                    (rf">{{\raggedright\arraybackslash}}p{{{wrap[i]}}}" if wrap[i] else
                     "r" if self._numeric(i) else "l") for i in part)
                lines = [rf"\begin{{tabular}}{{@{{}}{align}@{{}}}}", r"\toprule",
                         " & ".join(heads[i] for i in part) + r" \\", r"\midrule"]
                lines += [" & ".join(cells[j][i] for i in part) + r" \\" for j in rows]
                lines += [r"\bottomrule", r"\end{tabular}"]
                blocks.append("\n".join(lines))
            return "\n\\par\\medskip\n".join(blocks)

        size = [r"\footnotesize", r"\setlength{\tabcolsep}{4pt}"]
        if tabular_only:
            return "{" + "\n".join(size) + "\n" + body(list(range(len(self.rows)))) + "}\n"
        out = []
        for k, rows in enumerate(chunks):
            cap = caption_tex(self.caption) if k == 0 else (
                caption_tex(self.caption) + " (continued)")
            lines = [rf"\begin{{{env}}}[htbp]", r"\centering", rf"\caption{{{cap}}}"]
            if k == 0:
                lines.append(rf"\label{{{self.label}}}")
            lines += [*size, body(rows)]
            if self._notes() and k == len(chunks) - 1:
                lines += [rf"\par\smallskip{{\raggedright {caption_tex(self._notes())}\par}}"]
            lines += [rf"\end{{{env}}}"]
            out.append("\n".join(lines) + "\n")
        return "".join(out)

    def _row_chunks(self, parts, wrap, heads, width, cells, line_pt: float
                    ) -> list[list[int]]:
        """Rows per float so that none is taller than the page (estimated heights:
        \\footnotesize lines of 9.5 pt, wrapped cells by their length)."""
        def lines(tex: str, i: int) -> int:
            if not wrap[i]:
                return 1
            w = float(wrap[i][:-2])
            cpt = _CHAR_PT if self._numeric(i) else _TEXT_CHAR_PT
            return max(1, math.ceil(_visible(tex) * cpt / w))

        row_h = [sum(max(lines(c[i], i) for i in part) * _LINE_PT + 1.0 for part in parts)
                 for c in cells]
        head_h = sum((2 + max(h.count(r"\\") for h in [heads[i] for i in part])) * _LINE_PT
                     + 8 for part in parts)
        cap_h = (math.ceil(_visible(self.caption) * _TEXT_CHAR_PT * 1.1 / line_pt) * 12
                 + 14)
        notes_h = (math.ceil(_visible(self._notes()) * _TEXT_CHAR_PT / line_pt) * 10 + 6
                   if self._notes() else 0)
        room = TEXT_HEIGHT_PT - cap_h - head_h - notes_h
        chunks: list = []
        cur: list = []
        h = 0.0
        for j, rh in enumerate(row_h):
            if cur and h + rh > room:
                chunks.append(cur)
                cur, h = [], 0.0
            cur.append(j)
            h += rh
        return chunks + [cur] if cur or not chunks else chunks

    # ---------------------------------------------------------------- storage
    def to_dict(self) -> dict[str, Any]:
        """Everything needed to render the table again (``tables.json``)."""
        return {"name": self.name, "caption": self.caption, "notes": self.notes,
                "problem": self.problem, "key": self.key,
                "columns": [dataclasses.asdict(c) for c in self.columns],
                "rows": [[_cell_json(v) for v in r] for r in self.rows]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Table":
        """The table of :meth:`to_dict`."""
        return cls(d["name"], d["caption"], [Column(**c) for c in d["columns"]],
                   [[_cell_from_json(v) for v in r] for r in d["rows"]], d.get("notes", ""),
                   d.get("problem", ""), d.get("key", 1))

    def render(self, fmt: str, tabular_only: bool = False) -> str:
        """The table in ``fmt`` (``csv``, ``markdown`` or ``latex``)."""
        if fmt == "latex":
            return self.to_latex(tabular_only)
        return {"csv": self.to_csv, "markdown": self.to_markdown}[fmt]()


def _reader_text(s: str, html_: bool = False) -> str:
    """Caption or notes as Unicode text or HTML: display names, no e-notation."""
    return to_text(sci_math(display_text(s)), html_)


def _wide(parts: list[list[int]], width: list[float]) -> bool:
    """A layout needs the page: it is split, or its one part is wider than a column."""
    return len(parts) > 1 or sum(width[i] for i in parts[0]) > COLUMN_PT


def _words(tex: str) -> list[str]:
    """The pieces a paragraph can break between: words, with math kept whole."""
    out: list[str] = []
    for tok in re.findall(r"(?:\$[^$]*\$|[^\s$])+", tex or ""):
        out += tok.split(r"\allowbreak{}")
    return out


def _split_head(head: str, width: float) -> list[str]:
    """A header over lines of about ``width`` characters (breaks at spaces outside math)."""
    words, out, cur = re.findall(r"(?:\$[^$]*\$|\S)+", head), [], ""
    for w in words:
        if cur and _visible(cur) + 1 + _visible(w) > width:
            out.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    return out + [cur]


def _csv_cell(v: Any) -> Any:
    """A CSV cell: plain numbers at full precision (``repr`` of a Python float), never
    ``np.float64(...)``; empty for missing values."""
    v = plain(v)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, complex):
        return repr(v).strip("()")
    if isinstance(v, str):
        return to_text(v)
    return v


def _cell_json(v: Any) -> Any:
    v = plain(v)
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else {"float": repr(v)}
    if isinstance(v, complex):
        return {"re": _cell_json(v.real), "im": _cell_json(v.imag)}
    return v


def _cell_from_json(v: Any) -> Any:
    if isinstance(v, dict):
        if "float" in v:
            return float(v["float"])
        return complex(_cell_from_json(v["re"]) or 0.0, _cell_from_json(v["im"]) or 0.0)
    return v


def _frame_cell(v: Any) -> Any:
    v = plain(v)
    return float("nan") if v is None else v
