"""Reporting: paper-ready tables (CSV, Markdown, booktabs LaTeX), atomic result folders and
provenance manifests.  Reads result objects; never computes anything itself."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from .core import jsonable

FORMATS = ("csv", "markdown", "latex")
EXT = {"csv": "csv", "markdown": "md", "latex": "tex"}


@dataclass(frozen=True)
class Column:
    """A table column: header, unit (shown in the header) and number format."""

    name: str
    unit: str = ""
    fmt: str = ".6g"
    latex: str | None = None

    def header(self, latex: bool = False) -> str:
        name = self.latex if (latex and self.latex) else (
            _tex_escape(self.name) if latex else self.name)
        if not self.unit or self.unit == "-":
            return name
        unit = _tex_escape(self.unit) if latex else self.unit
        return f"{name} ({unit})" if latex else f"{name} [{unit}]"

    def format(self, v: Any) -> str:
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return "--"
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return format(v, self.fmt)
        if isinstance(v, complex):
            sign = "+" if v.imag >= 0 else "-"
            return f"{format(v.real, self.fmt)}{sign}{format(abs(v.imag), self.fmt)}j"
        return str(v)


@dataclass
class Table:
    """A paper table: name (file stem), caption, label, columns, rows and notes."""

    name: str
    caption: str
    columns: Sequence[Column]
    rows: list[list[Any]] = field(default_factory=list)
    notes: str = ""

    @property
    def label(self) -> str:
        return f"tab:{self.name}"

    def add(self, *row: Any) -> None:
        if len(row) != len(self.columns):
            raise ValueError(f"table {self.name}: row has {len(row)} cells, "
                             f"expected {len(self.columns)}")
        self.rows.append(list(row))

    def _cells(self) -> list[list[str]]:
        return [[c.format(v) for c, v in zip(self.columns, r)] for r in self.rows]

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([c.header() for c in self.columns])
        for r in self.rows:
            w.writerow(["" if v is None else (repr(v) if isinstance(v, float) else v)
                        for v in r])
        return buf.getvalue()

    def to_markdown(self) -> str:
        head = [c.header() for c in self.columns]
        out = [f"**Table: {self.caption}**", "",
               "| " + " | ".join(head) + " |",
               "|" + "|".join("---:" if _numeric(c, self.rows, i) else ":---"
                              for i, c in enumerate(self.columns)) + "|"]
        out += ["| " + " | ".join(r) + " |" for r in self._cells()]
        if self.notes:
            out += ["", self.notes]
        return "\n".join(out) + "\n"

    def to_latex(self) -> str:
        align = "".join("r" if _numeric(c, self.rows, i) else "l"
                        for i, c in enumerate(self.columns))
        lines = [r"\begin{table}[htbp]", r"\centering",
                 rf"\caption{{{_tex_escape(self.caption)}}}", rf"\label{{{self.label}}}",
                 rf"\begin{{tabular}}{{{align}}}", r"\toprule",
                 " & ".join(c.header(latex=True) for c in self.columns) + r" \\",
                 r"\midrule"]
        lines += [" & ".join(_tex_escape(x) for x in r) + r" \\" for r in self._cells()]
        lines += [r"\bottomrule", r"\end{tabular}"]
        if self.notes:
            lines += [rf"\par\smallskip\footnotesize {_tex_escape(self.notes)}"]
        lines += [r"\end{table}"]
        return "\n".join(lines) + "\n"

    def render(self, fmt: str) -> str:
        return {"csv": self.to_csv, "markdown": self.to_markdown,
                "latex": self.to_latex}[fmt]()


def _numeric(col: Column, rows: list, i: int) -> bool:
    vals = [r[i] for r in rows if r[i] is not None]
    return bool(vals) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                              for v in vals)


_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
        "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\^{}"}


def _tex_escape(s: str) -> str:
    return "".join(_TEX.get(ch, ch) for ch in str(s))


# ------------------------------------------------------------------------ provenance
def package_versions() -> dict[str, str]:
    """Versions of Python and the numerical stack."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for pkg in ("casadi", "numpy", "scipy", "cvxpy", "clarabel", "scs", "control",
                "matplotlib", "iwp-workbench"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def git_commit(path: Path | None = None) -> dict[str, Any]:
    """Commit hash and dirty flag of the repository holding ``path`` (or the package)."""
    where = Path(path or Path(__file__).resolve().parent)
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=where, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return {"commit": None, "dirty": None, "note": "not a git checkout"}
        return {"commit": head.stdout.strip(), "dirty": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "note": "git not available"}


def machine() -> dict[str, Any]:
    return {"platform": platform.platform(), "processor": platform.machine(),
            "cpu_count": os.cpu_count()}


# ----------------------------------------------------------------- atomic folders
def write_json(path: Path, obj: Any) -> None:
    path.write_text(json.dumps(jsonable(obj), indent=2, sort_keys=False) + "\n")


def atomic_folder(target: Path, fill: Callable[[Path], None]) -> Path:
    """Create ``target`` atomically: ``fill`` writes into a hidden sibling, then swap.

    If ``fill`` raises, the half-written sibling is removed and ``target`` (the previous
    results) is untouched.  The swap renames the old folder aside, renames the new one in
    place and only then deletes the old one, so a crash at any point leaves either the
    old or the new complete folder (the old one possibly under ``.NAME.old-*``).
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        fill(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = target.parent / f".{target.name}.old-{os.getpid()}-{int(time.time() * 1e3)}"
        os.rename(target, old)
    os.rename(tmp, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return target


def write_tables(folder: Path, tables: Iterable[Table]) -> list[str]:
    """Write every table in all three formats; return the file names."""
    names = []
    for t in tables:
        for fmt in FORMATS:
            fn = f"{t.name}.{EXT[fmt]}"
            (folder / fn).write_text(t.render(fmt))
            names.append(fn)
    return names


def read_stored_tables(folder: Path, fmt: str = "markdown") -> dict[str, str]:
    """The stored tables of a results folder, by name, in one format."""
    folder = Path(folder)
    out = {}
    manifest = json.loads((folder / "manifest.json").read_text())
    for name in manifest.get("tables", []):
        p = folder / f"{name}.{EXT[fmt]}"
        if p.exists():
            out[name] = p.read_text()
    return out
