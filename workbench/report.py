"""Reporting: atomic result folders and provenance manifests.  The tables themselves are
:mod:`workbench.tables` (re-exported here).  Reads result objects; never computes."""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import platform
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterable

from .core import bad, jsonable, raise_if_interrupted
from .tables import EXT, FORMATS, Column, Table

__all__ = ["EXT", "FORMATS", "Column", "Table", "atomic_folder", "check_target",
           "write_tables", "read_stored_tables", "read_manifest", "is_results_folder",
           "safe_name", "plain_name", "committed"]

# ------------------------------------------------------------------------ provenance
def _dist_info_versions(names: Iterable[str]) -> dict[str, str]:
    """The installed versions of ``names`` read from their ``*.dist-info/METADATA``
    (the ``Version:`` line that :func:`importlib.metadata.version` returns), found by
    one directory listing per ``sys.path`` entry: importing importlib.metadata and its
    search of every distribution cost about 0.3 s of a command's start-up."""
    want = {re.sub(r"[-_.]+", "_", n).lower(): n for n in names}
    out: dict[str, str] = {}
    for entry in sys.path:
        try:
            listing = os.listdir(entry or ".")
        except OSError:
            continue
        for d in listing:
            if not d.endswith(".dist-info"):
                continue
            key = re.sub(r"[-_.]+", "_", d[:-len(".dist-info")].rsplit("-", 1)[0]).lower()
            if key not in want or want[key] in out:
                continue
            try:
                with open(os.path.join(entry or ".", d, "METADATA"), encoding="utf-8") as f:
                    for line in f:
                        if line.startswith("Version:"):
                            out[want[key]] = line.split(":", 1)[1].strip()
                            break
                        if not line.strip():     # the end of the headers
                            break
            except OSError:
                continue
    return out


def package_versions() -> dict[str, str]:
    """Versions of Python and the numerical stack."""
    pkgs = ("casadi", "numpy", "scipy", "cvxpy", "clarabel", "scs", "control",
            "matplotlib", "iwp-workbench")
    found = _dist_info_versions(pkgs)
    out = {"python": platform.python_version()}
    for pkg in pkgs:
        if pkg in found:
            out[pkg] = found[pkg]
            continue
        from importlib.metadata import PackageNotFoundError, version  # egg-info, zips

        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def git_commit(path: Path | None = None) -> dict[str, Any]:
    """Commit hash and dirty flag of the repository holding ``path`` (or the package)."""
    where = Path(path or Path(__file__).resolve().parent)
    try:
        # one git call for both (the commit in the "# branch.oid" header line); results/
        # is what the workbench writes: re-solving does not make the code dirty
        st = subprocess.run(["git", "status", "--porcelain=v2", "--branch",
                             "--untracked-files=no", "--", ":/", ":(top,exclude)results"],
                            cwd=where, capture_output=True, text=True, timeout=10)
        lines = st.stdout.splitlines()
        oid = next((ln.split()[2] for ln in lines if ln.startswith("# branch.oid ")), None)
        if st.returncode != 0 or oid is None or oid == "(initial)":
            return {"commit": None, "dirty": None, "note": "not a git checkout"}
        return {"commit": oid, "dirty": any(not ln.startswith("#") for ln in lines)}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None, "note": "git not available"}


def commits_behind(commit: str | None, path: Path | None = None) -> int | None:
    """How many commits that change the code (the workbench and problems folders and
    pyproject.toml) lie between ``commit`` (a results folder's manifest commit) and
    HEAD of the repository holding ``path``: 0 when none does (a later commit that only
    adds the results is no change of the code), None when git or the commit is not
    available."""
    if not commit:
        return None
    where = Path(path or Path(__file__).resolve().parent)
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=where,
                             capture_output=True, text=True, timeout=10).stdout.strip()
        r = subprocess.run(["git", "rev-list", "--count", f"{commit}..HEAD", "--",
                            "workbench", "problems", "pyproject.toml"], cwd=top or where,
                           capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return int(r.stdout.strip()) if r.returncode == 0 and r.stdout.strip().isdigit() \
        else None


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


#: Bytes a hidden sibling adds to a name (``.NAME.tmp-PID-XXXXXXXX``, ``.NAME.old-...``).
_SIBLING = 40


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _os_refusal(e: OSError) -> str:
    return os.strerror(e.errno) if e.errno else str(e)


def check_parent(path: Path, arg: str = "--out", sibling: int = _SIBLING) -> None:
    """Refuse a path the workbench could not create: one below a file, one with a NUL
    byte or a name longer than the file system allows (``sibling`` bytes are kept for
    the hidden sibling it is written through), or one in a folder where the OS refuses
    to create anything (``/proc``, ``/sys``, read-only or foreign folders).  The OS is
    asked (a probe folder is created and removed in the nearest existing folder), and
    its reason is named in the one-line error."""
    path = Path(path)
    if "\0" in str(path):
        raise bad(arg, str(path), "a path without NUL bytes")

    def there(p: Path) -> bool:
        try:
            return p.exists() or p.is_symlink()
        except OSError:                 # a name too long for the OS: checked below
            return False

    ancestor = next((p for p in path.parents if there(p)), Path("."))
    if not ancestor.is_dir():
        raise bad(arg, str(path), f"a path inside folders ({ancestor} is a file)")
    limit = _name_max(ancestor)
    for i, part in enumerate(path.parts):
        room = limit - (sibling if i == len(path.parts) - 1 else 0)
        if len(os.fsencode(part)) > room:
            raise bad(arg, str(path), f"names the OS accepts ({os.strerror(errno.ENAMETOOLONG)}"
                      f": a name of {len(os.fsencode(part))} bytes, at most {room} here)")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".wb-probe-", dir=ancestor))
    except OSError as e:
        raise bad(arg, str(path), f"a path the OS lets the workbench create "
                  f"({ancestor}: {_os_refusal(e)})") from None


def check_target(target: Path, arg: str = "--out") -> Path:
    """Refuse an output path that would destroy what the workbench did not write, or
    that the OS would refuse (:func:`check_parent`).

    The target may be absent, an empty folder, or a workbench results folder (its
    ``manifest.json`` says so).  A file, or a folder with other content, is refused with
    :class:`~workbench.core.InputError`.  The look is taken under the lock that
    :func:`atomic_folder` swaps under, so a concurrent writer's swap is never seen
    half-way (a folder listed, then renamed away before its manifest is read)."""
    target = Path(target)
    check_parent(target, arg)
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
    return target


# ------------------------------------------------------------------------------- names
_UNSAFE = re.compile(r"[^\w.+-]+")
#: Longest folder or file name :func:`safe_name` derives (bytes, UTF-8), leaving room for
#: suffixes (``.html``, ``.csv``) and hidden siblings within the usual 255.
NAME_BYTES = 120


def safe_name(name: str) -> str:
    """A folder or file name derived from a user's name (a model's, for ``continue``).

    Letters, digits and ``. + - _`` are kept; anything else (``/``, spaces, newlines,
    NUL, other control characters) becomes ``-``; leading dots and dashes are dropped
    (no hidden or option-like names).  A name longer than :data:`NAME_BYTES` bytes is
    cut and ends in the first 8 hex digits of the original's SHA-256, so two long names
    stay apart.  A plain name is returned unchanged: ``safe_name(n) == n`` tells the
    caller nothing was derived."""
    name = str(name)
    out = _UNSAFE.sub("-", name).lstrip(".-") or "unnamed"
    if len(out.encode()) > NAME_BYTES:
        tag = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        cut = out.encode()[:NAME_BYTES - 9].decode("utf-8", "ignore").rstrip(".-")
        out = f"{cut}-{tag}"
    return out


def plain_name(name: Any, what: str, folder: Path | str = "") -> str:
    """``name`` if it is a plain file name (read from a results folder: a table's or a
    figure's), else :class:`~workbench.core.InputError`.

    A plain name is a non-empty string without a path separator, NUL or control
    characters, not ``.``/``..`` nor hidden, and short enough for its suffixes: every
    file the workbench derives from it stays inside the folder it was read from
    (``export --out DIR/``, the report's links and images)."""
    ok = (isinstance(name, str) and name and name == name.strip() and "/" not in name
          and "\\" not in name and not name.startswith(".")
          and not any(ord(c) < 32 or ord(c) == 127 for c in name)
          and len(name.encode("utf-8", "surrogatepass")) <= 200)
    if not ok:
        where = f" in {folder}" if folder else ""
        raise bad(what, name, f"a plain file name{where} (no folders, no '..', no "
                  "hidden or control characters, at most 200 bytes); this results folder "
                  "was not written by the workbench as it stands")
    return name


# ------------------------------------------------------------------ stale siblings
def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _listed(folder: Path) -> set[str] | None:
    """The relative paths the manifest of ``folder`` lists as written by the workbench
    (with ``manifest.json``), or None for a folder without a readable manifest."""
    man = read_manifest(folder)
    if man is None:
        return None
    if isinstance(man.get("files"), list):
        out = {f for f in man["files"] if isinstance(f, str)}
    else:                                   # manifests older than "files"
        out = {"summary.json", TABLES_JSON}
        out |= {f"{t}.{e}" for t in man.get("tables", []) if isinstance(t, str)
                for e in EXT.values()}
        out |= {f"{f}.{e}" for f in man.get("figures", []) if isinstance(f, str)
                for e in ("pdf", "png")}
    return out | {"manifest.json"}


def _foreign(folder: Path, new: Path | None = None) -> list[str]:
    """Top-level entries of a results folder that hold anything the workbench did not
    write (its manifest lists what it wrote): the user's files and folders.

    With ``new`` (the folder about to replace it), a folder whose every file is also in
    ``new``, as the same file (a sweep's chunks, hard-linked into the new results), is
    not counted: nothing in it is lost."""
    listed = _listed(folder)
    if listed is None:
        return sorted(p.name for p in folder.iterdir())
    out = []
    for p in folder.iterdir():
        if p.name in listed and not p.is_dir():
            continue
        if p.is_dir() and not p.is_symlink() and (
                _only_listed(p, p.name, listed)
                or (new is not None and _carried(p, new / p.name))):
            continue
        out.append(p.name)
    return sorted(out)


def _carried(folder: Path, other: Path) -> bool:
    """True if every file under ``folder`` is the same file at the same place under
    ``other`` (no symlinks)."""
    if not other.is_dir() or other.is_symlink():
        return False
    for root, dirs, files in os.walk(folder):
        rel = os.path.relpath(root, folder)
        for f in files:
            mine, theirs = os.path.join(root, f), os.path.join(other, rel, f)
            try:
                if os.path.islink(mine) or not os.path.samefile(mine, theirs):
                    return False
            except OSError:
                return False
        if any(os.path.islink(os.path.join(root, d)) for d in dirs):
            return False
    return True


def _only_listed(folder: Path, rel: str, listed: set[str]) -> bool:
    """True if every file under ``folder`` (relative path ``rel``) is listed, and at
    least one is (an empty folder the manifest does not mention is not ours)."""
    found = False
    for root, dirs, files in os.walk(folder):
        base = os.path.relpath(root, folder.parent)
        for f in files:
            if f"{base}/{f}" not in listed:
                return False
            found = True
        for d in dirs:
            if os.path.islink(os.path.join(root, d)):
                return False
    return found or any(x.startswith(rel + "/") for x in listed)


def _clean_stale(parent: Path, name: str) -> None:
    """Deal with ``.NAME.tmp-PID-*`` / ``.NAME.old-PID-*`` folders left by dead writers.

    A temporary folder holds only what a killed writer had written: it is removed.  An
    ``old`` folder holds the previous results (``prev``): put back when ``NAME`` is
    missing (killed between the two renames), else the user's files in it are carried
    into ``NAME`` (killed before it carried them), and it is removed only when nothing
    but the workbench's own files is left in it.  A folder of the user's is never
    deleted."""
    for p in sorted(parent.iterdir()):
        m = _SIDE.match(p.name)
        if not (m and m["name"] == name and p.is_dir() and not p.is_symlink()
                and not _alive(int(m["pid"]))):
            continue
        if ".tmp-" in p.name:
            shutil.rmtree(p, ignore_errors=True)
            continue
        prev, target = p / "prev", parent / name
        if prev.is_dir() and not target.exists():
            os.rename(prev, target)
        elif prev.is_dir() and is_results_folder(target):
            for f in _foreign(prev):
                if not (target / f).exists() and not (target / f).is_symlink():
                    os.rename(prev / f, target / f)
        left = [q.name for q in p.iterdir() if q.name != "prev"]
        if not left and (not prev.exists() or not _foreign(prev)):
            shutil.rmtree(p, ignore_errors=True)
        else:
            print(f"workbench: warning: kept {p}: it holds files the workbench did not "
                  "write", file=sys.stderr)


@contextmanager
def _locked(folder: Path):
    """An exclusive lock on a folder (flock on its descriptor): one swap at a time."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


# --------------------------------------------------------------- the one-step swap
#: Folders that :func:`atomic_folder` put in place in this process, with their status:
#: after an interrupt, what is on disk (the CLI says so and exits accordingly).
_COMMITTED: list[tuple[Path, str]] = []
#: A test hook: called with the name of each stage of the swap ("swapped", "carried").
_stage_hook: Callable[[str], None] | None = None


def committed() -> list[tuple[Path, str]]:
    """The results folders written in place by this process so far, with the status
    their manifest records (``success``, ``checks_failed``, ...)."""
    return list(_COMMITTED)


def _stage(name: str) -> None:
    if _stage_hook is not None:
        _stage_hook(name)


@contextmanager
def _signals_held():
    """SIGINT and SIGTERM wait until the block ends (main thread only): a swap and the
    carrying-over of the user's files are one step that an interrupt cannot split.  A
    signal that arrived is then handed to the handler that was installed (the CLI's
    raises ``KeyboardInterrupt``; the default one kills as usual)."""
    sigs = (signal.SIGINT, signal.SIGTERM)
    old = ({sig: signal.getsignal(sig) for sig in sigs}
           if threading.current_thread() is threading.main_thread() else {})
    if not old or any(h is None for h in old.values()):   # not ours to replace
        yield
        return
    got: list[int] = []
    for sig in sigs:
        signal.signal(sig, lambda signum, frame: got.append(signum))
    try:
        yield
    finally:
        for sig in sigs:
            signal.signal(sig, old[sig])
        for signum in dict.fromkeys(got):
            got_sig = signal.Signals(signum)
            handler = old[got_sig]
            if callable(handler):
                handler(got_sig, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(got_sig)


def atomic_folder(target: Path, fill: Callable[[Path], None]) -> Path:
    """Create the results folder ``target`` atomically, never destroying foreign files.

    ``fill`` writes into a hidden sibling ``.NAME.tmp-PID-*``; then, under a lock on the
    parent folder and with SIGINT/SIGTERM held, the previous folder is renamed aside,
    the new one renamed in place and the user's files carried over into it, one step
    that an interrupt cannot split; then the previous folder is removed.  Guarantees:

    * ``target`` must be absent, empty or a workbench results folder
      (:func:`check_target`); files in it that the workbench did not write (its
      manifest lists what it wrote) are moved into the new folder, never deleted;
    * a file of the user's whose name the new results also have is never overwritten:
      the write is refused (:class:`~workbench.core.InputError` naming the file), the
      previous results and the user's file untouched;
    * if ``fill`` raises, or an interrupt was recorded (Ctrl-C swallowed by a native
      solver), the sibling is removed and the previous results are untouched; an
      interrupt during the swap takes effect after it (:func:`committed` then lists
      the new folder, so the CLI can say that the new results are in place);
    * siblings left by killed writers (``kill -9``) are dealt with by the next write,
      which never deletes a folder that holds files the workbench did not write;
      concurrent writers to one folder are serialised (the last one wins);
    * the folder gets the user's normal permissions (``0777 & ~umask``).
    """
    target = Path(target)
    parent = target.parent
    check_parent(target)
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise bad("--out", str(target), f"a path the OS lets the workbench create "
                  f"({parent}: {_os_refusal(e)})") from None
    with _locked(parent):
        _check_target(target, "--out")
        _clean_stale(parent, target.name)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-{os.getpid()}-",
                                dir=parent))
    old: Path | None = None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
        fill(tmp)
        raise_if_interrupted()
        status = str((read_manifest(tmp) or {}).get("status", "unknown"))
        with _signals_held(), _locked(parent):
            _check_target(target, "--out")
            carry = _foreign(target, tmp) if target.exists() else []
            clash = [f for f in carry if os.path.lexists(tmp / f)]
            if clash:
                raise bad("--out", str(target), f"a results folder without files of "
                          f"yours that this run writes: {clash[0]} is not the workbench's "
                          "(its manifest does not list it), and the new results have a "
                          "file of that name; move or rename yours and run again")
            if target.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-{os.getpid()}-",
                                            dir=parent))
                os.rename(target, old / "prev")
            os.rename(tmp, target)
            _COMMITTED.append((target, status))
            _stage("swapped")
            for f in carry:       # carry is non-empty only when an old folder was moved
                assert old is not None
                os.rename(old / "prev" / f, target / f)    # a file of the user's: kept
            _stage("carried")
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        raise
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
    or None for a folder written before it existed.  A table whose name is not a plain
    file name (:func:`plain_name`: ``/tmp/x``, ``../../x``) is refused with
    :class:`~workbench.core.InputError`, so nothing derived from it leaves the folder."""
    try:
        data = json.loads((Path(folder) / TABLES_JSON).read_text())
        tables = [Table.from_dict(d) for d in data["tables"]]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    for t in tables:
        plain_name(t.name, "table name", Path(folder) / TABLES_JSON)
    return tables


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
    names = manifest.get("tables", [])
    for name in names if isinstance(names, list) else []:
        p = folder / f"{plain_name(name, 'table name', folder / 'manifest.json')}.{EXT[fmt]}"
        if p.exists():
            out[name] = p.read_text()
    return out
