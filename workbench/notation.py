"""One notation for every output: LaTeX math between ``$...$``.

Captions, table headers and figure labels are written once, with symbols in LaTeX math
(``$k_{4,1}$``, ``$\\sigma_{a1}$``, ``$\\theta_1^{\\max}$``).  LaTeX typesets them,
matplotlib's mathtext draws them, and :func:`to_text` turns them into Unicode text for
Markdown, the terminal and HTML.  :func:`symbol` typesets a parameter or state name
(``k4_1``, ``sigma_a1``, ``theta1``) and :func:`si` a unit (``rad/s`` ->
``\\si{\\radian\\per\\second}``).
"""

from __future__ import annotations

import html as _html
import re
import unicodedata
from typing import Any, Mapping, NamedTuple, Sequence

GREEK = ("alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi pi rho "
         "sigma tau upsilon phi chi psi omega Gamma Delta Theta Lambda Xi Pi Sigma Upsilon "
         "Phi Psi Omega").split()
_UNI = dict(zip(GREEK, "αβγδεζηθικλμνξπρστυφχψωΓΔΘΛΞΠΣΥΦΨΩ", strict=True))
_TEX_GREEK = {g: ("\\varepsilon" if g == "epsilon" else "\\" + g) for g in GREEK}
_EXPR = re.compile(r"^(?P<head>[A-Za-z]\w*)\((?P<inner>[\w+\-*/. ]+)\)$", re.ASCII)
_SPECIAL = {"vdz_plus": r"v_{\mathrm{dz}}^{+}", "vdz_minus": r"v_{\mathrm{dz}}^{-}"}
_IDENT = re.compile(r"^(?P<base>[A-Za-z]+?)(?P<digits>\d*)(?:_(?P<sub>[A-Za-z0-9]{1,3}))?$",
                    re.ASCII)


def symbol(name: str) -> str | None:
    """LaTeX math (without ``$``) for a symbol-like name, or None for words.

    A symbol is a Greek letter's name or one letter, then digits, then an
    optional ``_suffix``: ``k4`` -> ``k_{4}``, ``k4_1`` -> ``k_{4,1}``, ``sigma_a1`` ->
    ``\\sigma_{a1}``, ``Omega`` -> ``\\Omega``, ``I1`` -> ``I_{1}``.
    """
    name = str(name)
    if name in _SPECIAL:
        return _SPECIAL[name]
    e = _EXPR.match(name)
    if e:                               # p2(1+rho) -> p_{2}(1+\rho)
        inner = [symbol(t) or (t if re.fullmatch(r"[\d.+\-*/ ]+", t) else None)
                 for t in re.split(r"([+\-*/])", e["inner"])]
        head = symbol(e["head"])
        if head is None or None in inner:
            return None
        return f"{head}({''.join(t for t in inner if t is not None)})"
    m = _IDENT.match(name)
    if not m or not (m["base"] in _TEX_GREEK or len(m["base"]) == 1):
        return None
    base = _TEX_GREEK.get(m["base"], m["base"])
    subs = [s for s in (m["digits"], m["sub"]) if s]
    return base + (f"_{{{','.join(subs)}}}" if subs else "")


def math(name: str) -> str:
    """``$symbol(name)$`` for a symbol-like name, else the name as :func:`literal` text
    (a user's name with a ``$`` is not math)."""
    s = symbol(name)
    return f"${s}$" if s else literal(name)


#: Stands for a literal ``$`` inside strings of this notation (a user's name put in a
#: caption): :func:`tex_text` writes ``\$``, :func:`to_text` a ``$``.
DOLLAR = "\ue024"


def literal(name: str) -> str:
    """A user's name (a model's, a state's) to put into a caption or header of this
    notation: its ``$`` are dollars, not math, so no name can open math mode (every
    other character is escaped or mapped by :func:`tex_text`)."""
    return str(name).replace("$", DOLLAR)


def tex_label(text: str) -> str:
    """A LaTeX ``\\label`` key from any text: ASCII letters, digits and ``:._-`` kept,
    anything else (spaces, ``#``, ``%``, braces, non-ASCII) becomes ``-``."""
    return re.sub(r"[^A-Za-z0-9:._-]", "-", str(text))


# ------------------------------------------------------------------------------ units
_SI = {"s": r"\second", "ms": r"\milli\second", "rad": r"\radian", "deg": r"\degree",
       "N": r"\newton", "m": r"\metre", "kg": r"\kilogram", "Hz": r"\hertz", "V": r"\volt",
       "A": r"\ampere", "%": r"\percent", "J": r"\joule", "W": r"\watt"}
_POW = {"2": r"\squared", "3": r"\cubed"}
NO_UNIT = ("", "-", "rel", "fraction", "1")


def si(unit: str) -> str:
    """A unit as ``\\si{...}`` (``1/s`` -> ``\\si{\\per\\second}``, ``kg m^2`` ->
    ``\\si{\\kilogram\\metre\\squared}``); unknown units as escaped text."""
    unit = str(unit).strip()
    if unit in NO_UNIT:
        return ""
    num, _, den = unit.partition("/")
    out = []
    for part, per in ((num, ""), (den, r"\per")):
        for tok in part.split():
            if tok == "1" and not per:
                continue
            base, _, power = tok.partition("^")
            if base not in _SI or (power and power not in _POW):
                return tex_text(unit)
            out.append(per + _SI[base] + (_POW[power] if power else ""))
    return rf"\si{{{''.join(out)}}}" if out else ""


# --------------------------------------------------------------------------- escaping
_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
        "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\^{}",
        # OT1 has no <, > or |: they print as inverted marks in text mode
        "<": r"\ensuremath{<}", ">": r"\ensuremath{>}", "|": r"\ensuremath{|}"}


# Characters pdflatex (OT1/T1, utf8 input) does not know, mapped to commands that every
# LaTeX kernel since 2018 has; anything else is written as its code point, [U+XXXX].
_UNICODE_TEXT = {
    "ß": r"\ss{}", "æ": r"\ae{}", "Æ": r"\AE{}", "ø": r"\o{}", "Ø": r"\O{}",
    "œ": r"\oe{}", "Œ": r"\OE{}", "ł": r"\l{}", "Ł": r"\L{}", "ı": r"\i{}",
    "–": "--", "—": "---", "‘": "`", "’": "'", "“": "``", "”": "''", "…": r"\ldots{}",
    "§": r"\S{}", "¶": r"\P{}", "©": r"\copyright{}", "£": r"\pounds{}",
    "\u00a0": "~", DOLLAR: r"\$"}
_UNICODE_MATH = {"°": r"^\circ", "µ": r"\mu", "×": r"\times", "±": r"\pm",
                 "·": r"\cdot", "−": "-", "≤": r"\leq", "≥": r"\geq", "≈": r"\approx",
                 "∞": r"\infty", "→": r"\to", "′": "'", "√": r"\surd", "∂": r"\partial",
                 "ℓ": r"\ell", "‖": r"\|"}
_UNICODE_MATH.update({u: _TEX_GREEK[g] for g, u in _UNI.items()})
_ACCENT_TEX = {"\u0301": "'", "\u0300": "`", "\u0302": "^", "\u0308": '"', "\u0303": "~",
               "\u0304": "=", "\u0307": ".", "\u0306": "u", "\u030a": "r", "\u030b": "H",
               "\u030c": "v", "\u0327": "c", "\u0328": "k"}


def _unicode_tex(ch: str) -> str:
    """A character outside ASCII (or a control character) as LaTeX text."""
    if ch in _UNICODE_TEXT:
        return _UNICODE_TEXT[ch]
    if ch in _UNICODE_MATH:
        return rf"\ensuremath{{{_UNICODE_MATH[ch]}}}"
    if ch in "\t\n\r\v\f":
        return " "
    nfd = unicodedata.normalize("NFD", ch)
    base, marks = nfd[0], list(nfd[1:])
    if marks and base.isascii() and base.isalpha() and all(m in _ACCENT_TEX for m in marks):
        out = base
        for m in marks:
            out = rf"\{_ACCENT_TEX[m]}{{{out}}}"
        return out
    return f"[U+{ord(ch):04X}]"


def _tex_char(ch: str) -> str:
    if ch.isascii() and ch.isprintable():
        return _TEX.get(ch, ch)
    return _unicode_tex(ch)


def _tex_math(p: str) -> str:
    """Math as written, with any character LaTeX's math mode lacks mapped."""
    if p.isascii():
        return p
    return "".join(ch if ch.isascii() else (
        "{" + _UNICODE_MATH[ch] + "}" if ch in _UNICODE_MATH else
        r"\mbox{" + _unicode_tex(ch) + "}") for ch in p)


def tex_text(s: str, math: bool = True) -> str:
    """Text for LaTeX: special characters escaped outside ``$...$``, math kept
    (``math=False``: every ``$`` is a dollar).  Characters LaTeX does not know are
    mapped (Greek letters, accented letters, symbols) or written as ``[U+XXXX]``, so
    no name (a user's state ``y θ``) can break the document."""
    parts = str(s).split("$") if math else [str(s)]
    if len(parts) % 2 == 0:          # an unmatched $: all of it is text
        parts = [str(s)]
    return "".join(f"${_tex_math(p)}$" if i % 2 else _tex_words(p)
                   for i, p in enumerate(parts))


_LONG_WORD = 30


def _tex_words(p: str) -> str:
    """Text escaped character by character; a word longer than 30 characters (a long
    name, a path) may break every 15, so it never runs out of its column."""
    out = []
    for w in re.split(r"(\s+)", p):
        pieces = [w[i:i + 15] for i in range(0, len(w), 15)] if len(w) > _LONG_WORD \
            else [w]
        out.append(r"\allowbreak{}".join("".join(_tex_char(ch) for ch in q)
                                         for q in pieces))
    return "".join(out)


_CMD = re.compile(r"\\([A-Za-z]+)|\\([,;:! ])")
_WORDS = {"max": "max", "min": "min", "ln": "ln", "log": "log", "Re": "Re", "Im": "Im",
          "arg": "arg", "cdot": "·", "times": "×", "pm": "±", "le": "≤", "leq": "≤",
          "ge": "≥", "geq": "≥", "approx": "≈", "infty": "∞", "partial": "∂",
          "varepsilon": "ε", "to": "→", "circ": "°", "top": "⊤", "prime": "′", "ell": "ℓ",
          "lVert": "‖", "rVert": "‖",
          "Vert": "‖", "lvert": "|", "rvert": "|", "left": "", "right": "", "mathrm": "",
          "text": "", "mathit": "", "bar": "", "dot": "", "hat": "", "tilde": "",
          "operatorname": "", "quad": " "}
_ACCENT = {"dot": "\u0307", "bar": "\u0304", "hat": "\u0302", "tilde": "\u0303"}


def _group(s: str, i: int) -> tuple[str, int]:
    """The brace group, command or character at ``s[i]`` and the index after it."""
    while i < len(s) and s[i] == " ":
        i += 1
    if i < len(s) and s[i] == "\\":
        m = _CMD.match(s, i)
        if m:
            return m[0], m.end()
    if i < len(s) and s[i] == "{":
        depth, j = 0, i
        while j < len(s):
            depth += {"{": 1, "}": -1}.get(s[j], 0)
            if depth == 0:
                return s[i + 1:j], j + 1
            j += 1
        return s[i + 1:], len(s)
    return (s[i], i + 1) if i < len(s) else ("", i)


def _math_text(s: str, html: bool) -> str:
    out, i = [], 0
    while i < len(s):
        ch = s[i]
        if ch in "_^":
            g, i = _group(s, i + 1)
            g = _math_text(g, html)
            if g in ("°", "′", "⊤"):
                out.append(g)
                continue
            out.append((f"<sub>{g}</sub>" if ch == "_" else f"<sup>{g}</sup>") if html
                       else (g if ch == "_" else "^" + g))
            continue
        if ch == "\\":
            m = _CMD.match(s, i)
            if m is None:
                out.append(_html.escape(s[i + 1:i + 2]) if html else s[i + 1:i + 2])
                i += 2
                continue
            name, i = m[1], m.end()
            if name is None:
                out.append(" " if m[2] in ", ;:" else "")
            elif name == "frac":
                a, i = _group(s, i)
                b, i = _group(s, i)
                a, b = _math_text(a, html), _math_text(b, html)
                out.append(f"{a}/{b}" if len(b) == 1 or b.isalnum() else f"{a}/({b})")
            elif name == "sqrt":
                g, i = _group(s, i)
                out.append(f"√({_math_text(g, html)})")
            elif name in _ACCENT:
                g, i = _group(s, i)
                out.append(_math_text(g, html) + _ACCENT[name])
            elif name in _UNI:
                out.append(_UNI[name])
            else:
                out.append(_WORDS.get(name, name))
            continue
        if ch in "{}":
            i += 1
            continue
        out.append(_html.escape(ch) if html else ch)
        i += 1
    return "".join(out)


def to_text(s: str, html: bool = False) -> str:
    """Unicode text of a string with ``$...$`` math (``$\\theta_1^{\\max}$`` -> ``θ1^max``;
    with ``html=True``, escaped HTML with ``<sub>``/``<sup>``)."""
    parts = str(s).split("$")
    if len(parts) % 2 == 0:
        parts = [str(s)]
    return "".join(_math_text(p, html) if i % 2 else (_html.escape(p) if html else p)
                   for i, p in enumerate(parts)).replace(DOLLAR, "$")


# ------------------------------------------------------------------ display names
#: Display names of the code names a reader would otherwise see (controllers,
#: scenarios, settings): the one place they are looked up, at render time, by the
#: tables (LaTeX, Markdown, HTML; CSV keeps the code names for machines) and by the
#: figures (legends, tick labels, text).  The papers' names are registered here so that
#: stored results render the same without importing the papers; a user's code adds its
#: own with :func:`register_names`.
NAMES: dict[str, str] = {
    # controllers of a registered tracking comparison
    "lmi": "LMI", "lmi-dz": "LMI, dead zone", "lqr": "LQR", "nmpc": "NMPC 100 Hz",
    "nmpc-400": "NMPC 400 Hz",
    # the scenarios of that comparison's problem
    "nominal_10deg": "nominal, 10°", "nominal_0deg": "nominal, 0°",
    "nominal_90deg": "nominal, 90°", "nominal_180deg": "nominal, 180°",
    "nominal_10deg_deadzone": "nominal, 10°, dead zone",
    "friction_const": "constant friction", "friction_random": "random friction",
    "disturbance_random_5": "random disturbance 5 N m",
    "disturbance_sin": "sinusoidal disturbance", "disturbance_exp": "exponential disturbance",
    # settings and record keys that reach tables
    "timings_s": "wall time (s)",
}
#: Name patterns (a family of registered names with a number in them).
NAME_PATTERNS: list[tuple[re.Pattern, str]] = [
    (re.compile(r"disturbance_const_(\d+(?:\.\d+)?)"), r"constant disturbance \1 N m"),
    (re.compile(r"disturbance_random_(\d+(?:\.\d+)?)"), r"random disturbance \1 N m"),
]


def register_names(names: dict[str, str]) -> None:
    """Register display names (``{"my_ctrl": "my controller"}``) for :func:`display`.

    Raises :class:`ValueError` for a display name that is itself a code name (with an
    ``_`` or a ``\\``): what a reader sees must be words."""
    for k, v in names.items():
        if not isinstance(v, str) or "_" in v or "\\" in v or not v.strip():
            raise ValueError(f"display name of {k!r}: {v!r}; expected words without "
                             "'_' or '\\'")
    NAMES.update({str(k): v for k, v in names.items()})


def display(name: str) -> str:
    """The display name of a registered code name (``"lmi-dz"`` -> ``"LMI, dead zone"``),
    or the name unchanged."""
    name = str(name)
    if name in NAMES:
        return NAMES[name]
    for pat, rep in NAME_PATTERNS:
        if pat.fullmatch(name):
            return pat.sub(rep, name)
    return name


def display_keys() -> list[str]:
    """Every registered code name (for the reviewer tests)."""
    return sorted(NAMES)


_KEY_CHARS = r"[\w.\-]"


def display_text(text: str) -> str:
    """``text`` with every registered code name in it (a whole token: not part of a
    longer name) replaced by its display name, outside math."""
    s = str(text)
    if not s:
        return s
    parts = s.split("$")
    if len(parts) % 2 == 0:
        parts = [s]
    keys = sorted(NAMES, key=len, reverse=True)
    rx = re.compile(r"(?<![\w\-])(" + "|".join(map(re.escape, keys))
                    + r"|disturbance_(?:const|random)_\d+(?:\.\d+)?)(?![\w\-]|\.\d)")
    return "$".join(p if i % 2 else rx.sub(lambda m: display(m[1]), p)
                    for i, p in enumerate(parts))


#: The minus sign (U+2212) a reader sees in a number; a hyphen is not one.
MINUS = "\N{MINUS SIGN}"


def format_number(value: float, spec: str = ".4g") -> str:
    """Format a number for text set outside math (a figure's label, a legend entry).

    Parameters
    ----------
    value : float
        The number.
    spec : str
        A format specification (:func:`format`), e.g. ``".4g"``, ``".6g"``, ``".4f"``.

    Returns
    -------
    str
        ``format(value, spec)`` with its minus signs as :data:`MINUS`, as matplotlib
        sets its tick labels and as math (``$-1$``) is set: ``format_number(-4.43017)`` is
        ``"−4.43"``.
    """
    return format(value, spec).replace("-", MINUS)


_SCI = re.compile(r"(?<![\w.])(-?\d+(?:\.\d+)?)[eE]([+-]?\d+)(?![\w.])")


def sci_math(text: str) -> str:
    """Numbers in e-notation outside math (``3.11749e-09``) as math
    (``$3.11749 \\times 10^{-9}$``): no reader sees e-notation."""
    def rep(m: re.Match) -> str:
        exp = int(m[2])
        mant = m[1]
        return f"${mant} \\times 10^{{{exp}}}$" if mant not in ("1", "1.0") \
            else f"$10^{{{exp}}}$"

    s = str(text)
    parts = s.split("$")
    if len(parts) % 2 == 0:
        parts = [s]
    return "$".join(p if i % 2 else _SCI.sub(rep, p) for i, p in enumerate(parts))


def caption_tex(text: str) -> str:
    """A caption (this notation: math between ``$``) as LaTeX text: display names,
    special characters escaped outside math.  The one conversion every caption goes
    through (tables, figure captions in a paper)."""
    return tex_text(sci_math(display_text(text)))


def caption_html(text: str) -> str:
    """A caption as escaped HTML (math converted to Unicode, display names)."""
    return to_text(sci_math(display_text(text)), html=True)


# ------------------------------------------------------------------ headline numbers
class Headline(NamedTuple):
    """What a headline number of a ``summary.json`` is: its ``symbol`` (math without
    ``$``, or empty), its ``unit`` (as in the tables: ``1/s``, ``rad``; empty for none)
    and its ``meaning`` (words)."""

    symbol: str
    unit: str
    meaning: str


#: The headline descriptions: problem -> summary key -> :class:`Headline`.  A key is a
#: path into ``summary.json``: ``closed_form.k4_1``, a list entry by a field's value
#: ``special_points[label=HB1].k4`` or by position ``hopf_points.0.k4``, and ``*`` for
#: every key of one level (``ipopt.*``; ``{}`` in its symbol and meaning stands for the
#: key it matched, typeset by :func:`symbol`).  The named problems fill it from their
#: ``HEADLINES`` (:func:`workbench.problem.problem_headlines`); other code calls
#: :func:`register_headlines`.
HEADLINES: dict[str, dict[str, Headline]] = {}


def register_headlines(problem: str, descriptions: Mapping[str, Sequence[str]]) -> None:
    """Register what the headline numbers of ``problem`` are:
    ``{"closed_form.k4_1": ("k_{4,1}", "1/s", "first Hopf point, closed form (84)")}``.

    Raises :class:`ValueError` for a description that is not (symbol, unit, meaning)
    or whose meaning is no words (empty, or with a ``_`` or ``\\`` outside math)."""
    out: dict[str, Headline] = {}
    for key, d in descriptions.items():
        if not isinstance(key, str) or not key or not isinstance(d, (tuple, list)) \
                or len(d) != 3 or not all(isinstance(x, str) for x in d):
            raise ValueError(f"headline {key!r} of {problem}: {d!r}; expected (symbol, "
                             "unit, meaning), three strings")
        words = "".join(str(d[2]).split("$")[::2])
        if not words.strip() or "_" in words or "\\" in words:
            raise ValueError(f"headline {key!r} of {problem}: meaning {d[2]!r}; expected "
                             "words (math between $), without '_' or '\\' outside math")
        out[key] = Headline(*d)
    HEADLINES.setdefault(str(problem), {}).update(out)


_SEL = re.compile(r"^(?P<name>[^\[\]]+)(?:\[(?P<field>[^=\]]+)=(?P<value>[^\]]*)\])?$")


def _segments(key: str) -> list[str]:
    """``a[label=HB1.x].b`` -> ``["a[label=HB1.x]", "b"]`` (dots inside brackets kept)."""
    out, depth, cur = [], 0, ""
    for ch in key:
        depth += {"[": 1, "]": -1}.get(ch, 0)
        if ch == "." and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    return out + [cur]


def summary_value(summary: Any, key: str) -> Any:
    """The value at ``key`` (a :data:`HEADLINES` path without ``*``) in ``summary``, or
    None where the path does not lead."""
    cur = summary
    for seg in _segments(key):
        m = _SEL.match(seg)
        if m is None:
            return None
        name = m["name"]
        if isinstance(cur, list) and name.isdigit():
            cur = cur[int(name)] if int(name) < len(cur) else None
        elif isinstance(cur, dict):
            cur = cur.get(name)
        else:
            return None
        if m["field"] is not None:
            cur = next((x for x in cur if isinstance(x, dict)
                        and str(x.get(m["field"])) == m["value"]), None) \
                if isinstance(cur, list) else None
        if cur is None:
            return None
    return cur


def describe(problem: str, key: str, registry: Mapping[str, Sequence[str]] | None = None,
             units: Mapping[str, str] | None = None) -> Headline | None:
    """The registered description of ``key`` (``registry``: descriptions to use instead
    of :data:`HEADLINES`, those a results folder's manifest stores), a ``*`` pattern's
    filled in (a unit ``{unit}``: the unit ``units`` gives the matched key, a
    parameter's); None if none is registered."""
    table = {k: Headline(*v) for k, v in registry.items()} if registry is not None \
        else HEADLINES.get(problem, {})
    if key in table:
        return table[key]
    segs = _segments(key)
    for pat, h in table.items():
        ps = _segments(pat)
        if "*" in ps and len(ps) == len(segs) and all(p in ("*", s) for p, s in
                                                      zip(ps, segs, strict=True)):
            hit = segs[ps.index("*")]
            sym = symbol(hit) or ""
            unit = h.unit
            if unit == "{unit}":
                unit = str((units or {}).get(hit, ""))
                unit = "" if unit in NO_UNIT else unit
            return Headline(h.symbol.replace("{}", sym), unit,
                            h.meaning.replace("{}", f"${sym}$" if sym else literal(hit)))
    return None


_UNIT_SUFFIX = {"s": "s", "deg": "deg", "rad": "rad", "pct": "%", "percent": "%",
                "hz": "Hz"}


def fallback_headline(key: str) -> Headline:
    """A readable description of an unregistered key: the symbol of its last part
    (``k4_1`` -> ``k_{4,1}``), the unit its suffix names (``_s``, ``_deg``, ``_rad``,
    ``_pct``) and its words (``fig5.tau_observed_s`` -> "fig5: tau observed")."""
    segs = [_SEL.sub(lambda m: m["name"] + (f" {m['value']}" if m["value"] else ""), s)
            for s in _segments(key)]
    last = segs[-1]
    head, _, suffix = last.rpartition("_")
    unit = _UNIT_SUFFIX.get(suffix.lower(), "") if head else ""
    if unit:
        last = head
    sym = symbol(last) or ""
    words = [re.sub(r"[_\s]+", " ", s).strip() for s in segs[:-1]]
    words.append("" if sym else re.sub(r"[_\s]+", " ", last).strip())
    meaning = ": ".join(w for w in words if w) or "value"
    return Headline(sym, unit, literal(meaning.replace("\\", "/")))
