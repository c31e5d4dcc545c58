"""Reporting: paper-ready tables (CSV, Markdown, booktabs LaTeX), atomic result folders and
provenance manifests.  Reads result objects; never computes anything itself."""

from __future__ import annotations

import csv
import fcntl
import io
import json
import math
import os
import platform
import re
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from .core import bad, jsonable, plain, raise_if_interrupted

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
        return [[c.format(v) for c, v in zip(self.columns, r, strict=False)] for r in self.rows]

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([c.header() for c in self.columns])
        for r in self.rows:
            w.writerow([_csv_cell(v) for v in r])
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
    return v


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
        # results/ is what the workbench writes: re-solving does not make the code dirty
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                ":/", ":(top,exclude)results"],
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


WRITER = "iwp-workbench"
_SIDE = re.compile(r"^\.(?P<name>.+)\.(?:tmp|old)-(?P<pid>\d+)-[A-Za-z0-9_]+$")


def read_manifest(folder: Path) -> dict | None:
    """The ``manifest.json`` of a folder as a dict, or None (absent, unreadable, not JSON)."""
    try:
        man = json.loads((Path(folder) / "manifest.json").read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    return man if isinstance(man, dict) else None


def is_results_folder(folder: Path) -> bool:
    """True if ``folder`` holds a ``manifest.json`` written by the workbench."""
    man = read_manifest(folder)
    return man is not None and (man.get("written_by") == WRITER
                                or {"problem", "timings_s", "packages"} <= set(man))


def check_parent(path: Path, arg: str = "--out") -> None:
    """Refuse a path whose nearest existing ancestor is a file, not a folder."""
    for parent in Path(path).parents:
        if parent.exists():
            if not parent.is_dir():
                raise bad(arg, str(path), f"a path inside folders ({parent} is a file)")
            return


def check_target(target: Path, arg: str = "--out") -> Path:
    """Refuse an output path that would destroy what the workbench did not write.

    The target may be absent, an empty folder, or a workbench results folder (its
    ``manifest.json`` says so).  A file, or a folder with other content, is refused with
    :class:`~workbench.core.InputError`.  The look is taken under the lock that
    :func:`atomic_folder` swaps under, so a concurrent writer's swap is never seen
    half-way (a folder listed, then renamed away before its manifest is read)."""
    target = Path(target)
    if target.parent.is_dir():
        with _locked(target.parent):
            return _check_target(target, arg)
    return _check_target(target, arg)


def _check_target(target: Path, arg: str) -> Path:
    if target.is_symlink() or (target.exists() and not target.is_dir()):
        raise bad(arg, str(target), "a folder (absent, empty or a workbench results "
                  "folder); this path is a file")
    if target.is_dir() and any(target.iterdir()) and not is_results_folder(target):
        raise bad(arg, str(target), "an absent or empty folder, or a workbench results "
                  "folder; this folder holds other files, which the workbench will not "
                  "replace (choose another --out)")
    check_parent(target, arg)
    return target


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _clean_stale(parent: Path, name: str) -> None:
    """Remove ``.NAME.tmp-PID-*`` / ``.NAME.old-PID-*`` folders left by dead writers.

    A writer killed between its two renames leaves the previous results in
    ``.NAME.old-PID-*/prev`` and no ``NAME``: those are put back, not removed."""
    for p in sorted(parent.iterdir()):
        m = _SIDE.match(p.name)
        if m and m["name"] == name and p.is_dir() and not _alive(int(m["pid"])):
            prev, target = p / "prev", parent / name
            if prev.is_dir() and not target.exists():
                os.rename(prev, target)
            shutil.rmtree(p, ignore_errors=True)


@contextmanager
def _locked(folder: Path):
    """An exclusive lock on a folder (flock on its descriptor): one swap at a time."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _ours(folder: Path) -> set[str]:
    """The files of a results folder that the workbench wrote (from its manifest)."""
    man = read_manifest(folder) or {}
    if "files" in man:
        return set(man["files"]) | {"manifest.json"}
    out = {"manifest.json", "summary.json"}
    out |= {f"{t}.{e}" for t in man.get("tables", []) for e in EXT.values()}
    out |= {f"{f}.{e}" for f in man.get("figures", []) for e in ("pdf", "png")}
    return out


def atomic_folder(target: Path, fill: Callable[[Path], None]) -> Path:
    """Create the results folder ``target`` atomically, never destroying foreign files.

    ``fill`` writes into a hidden sibling ``.NAME.tmp-PID-*``; then, under a lock on the
    parent folder, the previous folder is renamed aside, the new one renamed in place,
    and the previous one removed.  Guarantees:

    * ``target`` must be absent, empty or a workbench results folder
      (:func:`check_target`); files in it that the workbench did not write are moved
      into the new folder, not deleted;
    * if ``fill`` raises, or an interrupt was recorded (Ctrl-C swallowed by a native
      solver), the sibling is removed and the previous results are untouched;
    * siblings left by killed writers (``kill -9``) are removed by the next write;
      concurrent writers to one folder are serialised (the last one wins);
    * the folder gets the user's normal permissions (``0777 & ~umask``).
    """
    target = Path(target)
    parent = target.parent
    check_parent(target)
    parent.mkdir(parents=True, exist_ok=True)
    with _locked(parent):
        _check_target(target, "--out")
        _clean_stale(parent, target.name)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-{os.getpid()}-",
                                dir=parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
        fill(tmp)
        raise_if_interrupted()
        with _locked(parent):
            _check_target(target, "--out")
            old = None
            if target.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-{os.getpid()}-",
                                            dir=parent))
                os.rename(target, old / "prev")
            os.rename(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        prev = old / "prev"
        ours = _ours(prev)
        for p in prev.iterdir():
            if p.name not in ours and not (target / p.name).exists():
                os.rename(p, target / p.name)    # a file of the user's: keep it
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
