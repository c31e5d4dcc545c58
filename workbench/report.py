"""Reporting: atomic result folders and provenance manifests.  The tables themselves are
:mod:`workbench.tables` (re-exported here).  Reads result objects; never computes."""

from __future__ import annotations

import fcntl
import json
import os
import platform
import re
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterable

from .core import bad, jsonable, raise_if_interrupted
from .tables import EXT, FORMATS, Column, Table

__all__ = ["EXT", "FORMATS", "Column", "Table", "atomic_folder", "check_target",
           "write_tables", "read_stored_tables", "read_manifest", "is_results_folder"]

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


def write_tables(folder: Path, tables: Iterable[Table], problem: str = "") -> list[str]:
    """Write every table in all three formats, and all of them to ``tables.json`` (what
    ``export`` and the report render again); return the file names.

    ``problem`` names the tables' LaTeX labels (``tab:PROBLEM:TABLE``)."""
    names, stored = [], []
    for t in tables:
        if problem:
            t.problem = problem
        for fmt in FORMATS:
            fn = f"{t.name}.{EXT[fmt]}"
            (folder / fn).write_text(t.render(fmt))
            names.append(fn)
        stored.append(t.to_dict())
    write_json(folder / TABLES_JSON, {"tables": stored})
    return names + [TABLES_JSON]


TABLES_JSON = "tables.json"


def stored_tables(folder: Path) -> list[Table] | None:
    """The tables of a results folder as :class:`Table` objects (from ``tables.json``),
    or None for a folder written before it existed."""
    try:
        data = json.loads((Path(folder) / TABLES_JSON).read_text())
        return [Table.from_dict(d) for d in data["tables"]]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def read_stored_tables(folder: Path, fmt: str = "markdown", tabular_only: bool = False
                       ) -> dict[str, str]:
    """The tables of a results folder, by name, in one format: rendered again from
    ``tables.json`` where it exists, else the stored files."""
    folder = Path(folder)
    tables = stored_tables(folder)
    if tables is not None:
        return {t.name: t.render(fmt, tabular_only) for t in tables}
    if tabular_only:
        raise bad("--tabular-only", "given", f"a results folder with {TABLES_JSON}; "
                  f"{folder} was written by an older workbench (solve it again)")
    out = {}
    manifest = read_manifest(folder) or {}
    for name in manifest.get("tables", []):
        p = folder / f"{name}.{EXT[fmt]}"
        if p.exists():
            out[name] = p.read_text()
    return out
