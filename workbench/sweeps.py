"""Parameter sweeps and Monte-Carlo studies on Dask, chunked and resumable.

A sweep is a named definition (:class:`SweepDefinition`) and a run of it
(:class:`SweepSpec`): grid axes and/or a number of random samples, a seed, parameter
overrides, a chunk size.  :func:`run_sweep` splits the points into chunks of consecutive
indices and sends one task per chunk to a Dask ``distributed`` cluster (a local one
started and closed by the call, or an existing one by address).  Each finished chunk is
stored at once in ``OUT/chunks/`` (a parquet file written to a temporary name and
renamed), so a crash or ``kill -9`` loses at most the chunks in flight, and a rerun with
``resume=True`` computes only the missing ones (refused if the stored definition
differs).  At the end ``points.csv`` (one row per point: parameters, then results, in
the definition's order), ``summary.json``, ``manifest.json`` and the figures are written
by :func:`workbench.report.atomic_folder`, which keeps the chunks.

Random samples get their own generators from ``numpy.random.SeedSequence(seed)``, child
``i`` for sample ``i`` (the ``spawn_key`` of :meth:`SeedSequence.spawn`), so a result
never depends on the number of workers or on the order in which chunks finish; a failed
point is a row with its status and message, never the end of the sweep.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
import threading
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .core import Options, Result, Status, bad, check_int, jsonable
from .plugins import LazyMapping, resolve

#: name -> "module:attribute" of the definitions (importable on every worker), as the
#: applications registered them (:mod:`workbench.plugins`, ``sweeps``; loaded on first use)
REGISTRY = LazyMapping("sweeps")
KIND = "sweep"
#: Largest number of points of one sweep (grid points times samples), refused up front:
#: the driver keeps one row per point in memory (a few hundred bytes each), and the
#: cheapest point, a default basin run, takes about 0.1 s (measured in a chunk of 100),
#: so 10**6 points is more than a day of work on one core.
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class SweepDefinition:
    """What a sweep computes.

    ``axes``: default grid axes ((name, lo, hi, n), ...); ``samples``: default number of
    random samples (0: a grid sweep); ``settings``: the parameters a run may override
    (name -> default; a number, or a string among ``choices[name]``); ``columns``: the
    result columns in their order; ``evaluate(points, settings, rngs, fast)`` returns
    one dict per point (``rngs`` a Generator per point, None in grid sweeps);
    ``summarize(rows, settings)`` the headline statistics; ``figures(rows, settings,
    spec)`` a dict of figure makers; ``chunk``: the default chunk size (None: one grid
    line of the last axis).  ``unit``: ``"point"`` (each point's result depends on that
    point only, so ``evaluate`` may get any run of points) or ``"line"`` (a point's
    result is computed with its grid line, as by a continuation along the last axis:
    ``evaluate`` always gets whole lines, whatever the chunk size, and a chunk keeps its
    own points of them; so a result never depends on how the work is cut).
    """

    name: str
    description: str
    axes: tuple = ()
    samples: int = 0
    settings: Mapping[str, Any] = field(default_factory=dict)
    choices: Mapping[str, tuple] = field(default_factory=dict)
    columns: tuple = ()
    evaluate: Callable | None = None
    summarize: Callable | None = None
    figures: Callable | None = None
    chunk: int | None = None
    fast_axes: tuple = ()
    fast_samples: int = 0
    parameter_check: Callable | None = None
    unit: str = "point"


@dataclass(frozen=True)
class SweepSpec(Options):
    """One run of a sweep (all that determines its numbers; stored as ``sweep.json``).

    Attributes
    ----------
    name : str
    axes : tuple of (name, lo, hi, n)
        Grid axes (row-major: the last varies fastest).
    samples : int
        Random samples per grid point (0: none).
    seed : int
    settings : tuple of (name, value)
        Overrides of the definition's settings.
    fast : bool
    chunk : int
        Points per chunk.
    """

    name: str = ""
    axes: tuple = ()
    samples: int = 0
    seed: int = 0
    settings: tuple = ()
    fast: bool = False
    chunk: int = 1

    def validate(self) -> None:
        if self.name not in REGISTRY:
            raise bad("sweep", self.name, "one of " + ", ".join(REGISTRY))
        for ax in self.axes:
            if len(ax) != 4 or not isinstance(ax[0], str):
                raise bad("--grid", ax, "NAME=LO:HI:N")
            if not (int(ax[3]) == ax[3] and ax[3] >= 1):
                raise bad(f"--grid {ax[0]}", ax[3], "N a positive integer")
            if not (np.isfinite(ax[1]) and np.isfinite(ax[2])) or (ax[3] > 1
                                                                   and not ax[1] < ax[2]):
                raise bad(f"--grid {ax[0]}", f"{ax[1]}:{ax[2]}", "finite LO < HI")
            if ax[3] > MAX_POINTS:
                raise bad(f"--grid {ax[0]}", int(ax[3]), f"N at most {MAX_POINTS} (the "
                          "limit on the points of a sweep)")
        if len({ax[0] for ax in self.axes}) != len(self.axes):
            raise bad("--grid", ",".join(ax[0] for ax in self.axes), "distinct names")
        check_int("--samples", self.samples, 0, MAX_POINTS)
        check_int("--chunk", self.chunk, 1, 10 ** 7)
        total = n_points(self)
        if total > MAX_POINTS:
            what = " x ".join([str(int(ax[3])) for ax in self.axes]
                              + ([f"{self.samples} samples"] if self.samples else []))
            raise bad("--grid" if self.axes else "--samples", what,
                      f"at most {MAX_POINTS} points in all (this sweep has {total}); "
                      "use coarser axes or fewer samples")
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise bad("--seed", self.seed, "a non-negative integer")

    def to_dict(self) -> dict:
        return {"name": self.name, "axes": [list(a) for a in self.axes],
                "samples": self.samples, "seed": self.seed,
                "settings": {k: v for k, v in self.settings}, "fast": self.fast,
                "chunk": self.chunk}


def spec_from_dict(d: Mapping[str, Any]) -> SweepSpec:
    """Inverse of :meth:`SweepSpec.to_dict` (what ``sweep.json`` stores)."""
    return SweepSpec(name=d["name"], axes=tuple(tuple(a) for a in d["axes"]),
                     samples=int(d["samples"]), seed=int(d["seed"]),
                     settings=tuple(sorted(d["settings"].items())), fast=bool(d["fast"]),
                     chunk=int(d["chunk"]))


def definition(name: str) -> SweepDefinition:
    """The registered definition ``name`` (InputError naming the sweeps otherwise)."""
    if name not in REGISTRY:
        raise bad("sweep", name, "one of " + ", ".join(REGISTRY))
    d: SweepDefinition = resolve(REGISTRY[name])
    return d


def make_spec(name: str, grid: Sequence[tuple] | None = None, samples: int | None = None,
              seed: int = 0, settings: Mapping[str, Any] | None = None, fast: bool = False,
              chunk: int | None = None) -> SweepSpec:
    """A validated :class:`SweepSpec` with the definition's defaults filled in; an axis
    given in ``grid`` replaces the default axis of that name (or the first default axes
    in order, for a grid over other parameters)."""
    d = definition(name)
    axes = list(d.fast_axes if fast and d.fast_axes else d.axes)
    for i, ax in enumerate(grid or ()):
        ax = (str(ax[0]), float(ax[1]), float(ax[2]), int(ax[3]))
        names = [a[0] for a in axes]
        if ax[0] in names:
            axes[names.index(ax[0])] = ax
        elif i < len(axes):
            axes[i] = ax
        else:
            axes.append(ax)
    n_samples = (d.fast_samples if fast and d.fast_samples else d.samples) \
        if samples is None else samples
    if d.samples == 0 and n_samples:
        raise bad("--samples", n_samples, f"none: {name} is a grid sweep")
    if d.samples and not (isinstance(n_samples, (int, np.integer)) and n_samples >= 1):
        raise bad("--samples", n_samples, f"a positive integer: {name} is a Monte-Carlo "
                  "sweep (every point is a sample with its own generator)")
    st = dict(d.settings)
    for k, v in (settings or {}).items():
        if k not in st and not any(k == a[0] for a in axes):
            raise bad("--set", k, f"a setting of {name}: one of " + ", ".join(st))
        if k in d.choices and v not in d.choices[k]:
            raise bad(f"--set {k}", v, "one of " + ", ".join(map(str, d.choices[k])))
        if k not in d.choices and k in st and not isinstance(st[k], str):
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise bad(f"--set {k}", v, "a number") from None
            if not np.isfinite(v):
                raise bad(f"--set {k}", v, "a finite number")
        st[k] = v
    n_line = axes[-1][3] if axes else 1
    spec = SweepSpec(name=name, axes=tuple(axes), samples=int(n_samples), seed=int(seed),
                     settings=tuple(sorted(st.items())), fast=bool(fast),
                     chunk=int(chunk or d.chunk or n_line))
    if d.parameter_check is not None:       # on axes the spec has checked (finite, sizes)
        d.parameter_check(st, axes)
    return spec


def n_points(spec: SweepSpec) -> int:
    """The number of points of a sweep: grid points times samples (at least one each)."""
    return math.prod(int(a[3]) for a in spec.axes) * max(1, int(spec.samples))


def line_length(spec: SweepSpec) -> int:
    """Points per grid line: the last axis's points times the samples (consecutive
    indices; the points of a line share every axis value but the last)."""
    return (int(spec.axes[-1][3]) if spec.axes else 1) * max(1, int(spec.samples))


def points(spec: SweepSpec, lo: int = 0, hi: int | None = None) -> list[dict]:
    """The points ``lo <= index < hi`` (default all) of a sweep in their stable order:
    the grid row-major (last axis fastest), and within each grid point the samples
    0..S-1 (``sample`` column).  Only the requested points are built."""
    grids = [np.linspace(a_lo, a_hi, int(n)) if n > 1 else np.array([a_lo])
             for _, a_lo, a_hi, n in spec.axes]
    names = [a[0] for a in spec.axes]
    per = max(1, int(spec.samples))
    total = n_points(spec)
    hi = total if hi is None else min(int(hi), total)
    out = []
    for i in range(max(0, int(lo)), hi):
        g, s = divmod(i, per)
        vals = []
        for grid in reversed(grids):          # row-major: the last axis varies fastest
            g, k = divmod(g, grid.size)
            vals.append(float(grid[k]))
        base = dict(zip(names, reversed(vals), strict=True))
        out.append(dict(base, sample=s) if spec.samples else base)
    return out


def sample_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of point ``index``: child ``index`` of SeedSequence(seed)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def _evaluate(spec: SweepSpec, lo: int, hi: int) -> list[dict]:
    """The definition's results for the points ``lo..hi-1``: one dict per point; an
    exception in the definition (or a wrong number of results) fails these points
    with its message instead of the task."""
    d = definition(spec.name)
    sub = points(spec, lo, hi)
    rngs = [sample_rng(spec.seed, i) for i in range(lo, hi)] if spec.samples else None
    if d.evaluate is None:
        raise bad("sweep", spec.name, "a definition with an evaluate function")
    try:
        res = list(d.evaluate(sub, dict(spec.settings), rngs, spec.fast))
        if len(res) != len(sub) or not all(isinstance(r, Mapping) for r in res):
            raise RuntimeError(f"the definition gave {len(res)} results for {len(sub)} "
                               "points")
    except Exception as e:   # the definition's failure: recorded per point
        res = [{"status": "error", "message": f"{type(e).__name__}: {e}"}] * len(sub)
    return res


@lru_cache(maxsize=4)
def _line_results(spec_json: str, line: int) -> tuple[dict, ...]:
    """The results of grid line ``line`` computed whole (``unit = "line"``), cached in
    the worker process: the chunks that share a line compute it once per process.
    ``spec_json`` has no chunk size, so the key and the numbers do not depend on it."""
    spec = spec_from_dict({**json.loads(spec_json), "chunk": 1})
    n = line_length(spec)
    return tuple(_evaluate(spec, line * n, (line + 1) * n))


def run_chunk(spec_json: str, chunk: int) -> tuple[int, list[dict], float]:
    """Evaluate one chunk (on a worker): (chunk index, rows, seconds).  Every point gets
    its parameters, its index, and a status and message; an exception in the
    definition fails the chunk's points with its message instead of the task.  With
    ``unit = "line"`` the grid lines the chunk touches are computed whole and the
    chunk keeps its points of them."""
    spec = spec_from_dict(json.loads(spec_json))
    d = definition(spec.name)
    lo, hi = chunk * spec.chunk, min(n_points(spec), (chunk + 1) * spec.chunk)
    sub = points(spec, lo, hi)
    t0 = time.perf_counter()
    if d.unit == "line":
        n = line_length(spec)
        key = json.dumps({k: v for k, v in json.loads(spec_json).items() if k != "chunk"},
                         sort_keys=True)
        res: list[dict] = []
        for line in range(lo // n, (hi - 1) // n + 1):
            whole = _line_results(key, line)
            res += whole[max(lo, line * n) - line * n:min(hi, (line + 1) * n) - line * n]
    else:
        res = _evaluate(spec, lo, hi)
    rows = []
    for i, (p, r) in enumerate(zip(sub, res, strict=True)):
        row = {"index": lo + i, **p}
        row.update({c: r.get(c) for c in d.columns})
        row["status"] = r.get("status", Status.SUCCESS)
        row["message"] = r.get("message", "")
        rows.append(jsonable(row))
    return chunk, rows, time.perf_counter() - t0


# ----------------------------------------------------------------------- the runner
@dataclass(frozen=True, eq=False, kw_only=True)
class SweepResult(Result):
    """A finished (or partly finished) sweep: ``rows`` in index order, ``summary``,
    the folder, and what this run computed."""

    spec: SweepSpec | None = None
    rows: list = field(default_factory=list, repr=False)
    summary: dict = field(default_factory=dict)
    folder: Path | None = None
    points_computed: int = 0


def _chunk_path(folder: Path, c: int) -> Path:
    return folder / "chunks" / f"chunk-{c:06d}.parquet"


def _write_chunk(folder: Path, c: int, rows: list[dict]) -> None:
    import pandas as pd

    p = _chunk_path(folder, c)
    tmp = p.with_name(f".{p.name}.tmp-{os.getpid()}")
    pd.DataFrame(rows).to_parquet(tmp, index=False)
    os.replace(tmp, p)


def _read_chunk(folder: Path, c: int) -> list[dict] | None:
    import pandas as pd

    p = _chunk_path(folder, c)
    if not p.is_file():
        return None
    try:
        df = pd.read_parquet(p)
    except Exception:
        return None            # a damaged chunk is computed again
    return [{k: (None if v is None or (isinstance(v, float) and np.isnan(v)) else v)
             for k, v in r.items()} for r in df.to_dict("records")]


def _check_folder(folder: Path, spec: SweepSpec, resume: bool) -> None:
    """Refuse an output folder before any work: a symbolic link, a file, a folder of
    other files, or one of another sweep (or, without ``resume``, of a sweep)."""
    from .report import WRITER, check_parent, read_manifest

    check_parent(folder)         # first: a path the OS refuses cannot even be looked at
    if folder.is_symlink():
        raise bad("--out", str(folder), "a folder (absent, empty or a sweep folder of "
                  "the workbench); this path is a symbolic link, which the workbench "
                  "does not follow")
    stored = folder / "sweep.json"
    if folder.is_dir() and any(folder.iterdir()):
        man = read_manifest(folder) or {}
        if man.get("written_by") != WRITER or man.get("kind") != KIND:
            raise bad("--out", str(folder), "an absent or empty folder, or a sweep folder "
                      "of the workbench (with --resume); this folder holds other files, "
                      "which the workbench will not replace")
        if not resume:
            raise bad("--out", str(folder), "a new folder: it holds a sweep already "
                      "(continue it with --resume, or choose another --out)")
        try:
            old = json.loads(stored.read_text())
        except (OSError, ValueError):
            old = None
        if old != json.loads(json.dumps(jsonable(spec.to_dict()))):
            raise bad("--resume", str(folder), "the same sweep definition as the stored "
                      f"one ({json.dumps(old)}); this run asks for "
                      f"{json.dumps(jsonable(spec.to_dict()))}")
    elif folder.exists() and not folder.is_dir():
        raise bad("--out", str(folder), "a folder; this path is a file")


def _prepare(folder: Path, spec: SweepSpec, resume: bool) -> list[Path]:
    """Create or reopen the sweep folder (checked by :func:`_check_folder`); returns
    what this call created (removed again if the run ends before its first chunk)."""
    from .report import WRITER

    _check_folder(folder, spec, resume)
    stored = folder / "sweep.json"
    made = [q for q in (folder, folder / "chunks") if not q.exists()]
    (folder / "chunks").mkdir(parents=True, exist_ok=True)
    if not stored.exists():
        stored.write_text(json.dumps(jsonable(spec.to_dict()), indent=2) + "\n")
        made.append(stored)
    if not (folder / "manifest.json").exists():
        (folder / "manifest.json").write_text(json.dumps(
            {"written_by": WRITER, "kind": KIND, "sweep": spec.name, "status": "running",
             "files": ["sweep.json"]}, indent=2) + "\n")
        made.append(folder / "manifest.json")
    return made


def _unmake(made: list[Path]) -> None:
    """Remove what :func:`_prepare` created, newest first (the files it wrote; its
    folders only if they are empty): a start refused or failed before the first chunk
    leaves nothing that would block the retry."""
    for q in reversed(made):
        try:
            if q.is_dir() and not q.is_symlink():
                q.rmdir()                 # only if empty
            elif q.is_file():
                q.unlink()
        except OSError:
            pass


class _Progress:
    """A progress line on stderr: points done, failures, elapsed and remaining time."""

    def __init__(self, total: int, done: int, stream=None, quiet: bool = False):
        self.total, self.done, self.failed = total, done, 0
        self.t0, self.start_done = time.perf_counter(), done
        self.stream, self.quiet = stream or sys.stderr, quiet
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.last = -1.0

    def update(self, n: int, failed: int) -> None:
        self.done += n
        self.failed += failed
        if self.quiet:
            return
        el = time.perf_counter() - self.t0
        new = self.done - self.start_done
        left = (self.total - self.done) * el / new if new else float("nan")
        frac = self.done / self.total if self.total else 1.0
        if not self.tty and frac < 1 and frac - self.last < 0.1:
            return
        self.last = frac
        bar = "#" * int(30 * frac) + "." * (30 - int(30 * frac))
        msg = (f"[{bar}] {self.done}/{self.total} points, {self.failed} failed, "
               f"{el:.1f} s, ~{left:.0f} s left")
        print(("\r" + msg) if self.tty else msg, end="" if self.tty else "\n",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.tty and not self.quiet:
            print(file=self.stream, flush=True)


#: Wall-clock bound (s) on reaching a scheduler given by address: the connection, the
#: Dask handshake and its answer to an ``identity`` request.
SCHEDULER_TIMEOUT = 5.0
_ADDRESS = re.compile(r"(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?"
                      r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(?P<port>\d{1,5})")


def scheduler_address(address: str) -> str:
    """``address`` as ``tcp://HOST:PORT`` (``HOST:PORT`` means tcp), or InputError: the
    other schemes of Dask (``tls`` needs a security context, ``inproc`` lives inside
    one process, ``ws``/``ucx`` need extras) are not what a command line can use."""
    expected = "tcp://HOST:PORT, the address of a running Dask scheduler (PORT 1..65535)"
    text = str(address).strip()
    m = _ADDRESS.fullmatch(text)
    scheme = ((m["scheme"] or "tcp") if m
              else text.split("://", 1)[0] if "://" in text else "tcp")
    if scheme.lower() == "tls":
        raise bad("--scheduler", address, expected + "; tls:// needs a security context "
                  "(certificates), which the command line does not take")
    if scheme.lower() != "tcp":
        raise bad("--scheduler", address, expected + f"; not the scheme {scheme}://")
    if not m or not 1 <= int(m["port"]) <= 65535:
        raise bad("--scheduler", address, expected)
    return f"tcp://{m['host']}:{int(m['port'])}"


def probe_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT) -> str:
    """Check that a Dask scheduler answers at ``address`` within ``timeout`` seconds
    (connection, handshake and an ``identity`` request, all bounded); returns the
    address as ``tcp://HOST:PORT``.  Anything else (refused, unreachable, a service
    that is not Dask, or one that never answers) is an InputError with the reason."""
    return _probe(address, timeout)[0]


def _probe(address: str, timeout: float) -> tuple[str, dict]:
    """:func:`probe_scheduler`, with the scheduler's ``identity`` answer."""
    import asyncio

    addr = scheduler_address(address)
    box: dict[str, Any] = {}

    async def ask():
        from distributed.comm import connect

        comm = await connect(addr, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def run() -> None:
        try:
            box["answer"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as e:       # reported by the caller, never raised here
            box["error"] = e

    th = threading.Thread(target=run, name="workbench-probe-scheduler", daemon=True)
    th.start()
    th.join(timeout + 2.0)
    why = None
    if th.is_alive():
        why = f"no answer within {timeout:g} s"
    elif "error" in box:
        e = box["error"]
        why = (f"no answer within {timeout:g} s" if isinstance(e, (TimeoutError,
               asyncio.TimeoutError)) else f"{type(e).__name__}: {e}")
    elif not (isinstance(box.get("answer"), dict)
              and box["answer"].get("type") == "Scheduler"):
        why = "the service there is not a Dask scheduler"
    if why:
        why = " ".join(why.split())[:160]
        raise bad("--scheduler", address, f"a running Dask scheduler, reached within "
                  f"{timeout:g} s ({why})")
    return addr, box["answer"]


def _client(scheduler: str | None, workers: int):
    """A Dask client: on ``scheduler`` (an address checked by :func:`probe_scheduler`),
    or on a local cluster of ``workers`` single-threaded worker processes (closed with
    the client)."""
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT:g}s"), None
        except (OSError, TimeoutError) as e:
            raise bad("--scheduler", scheduler, f"a reachable Dask scheduler ({e})") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.CRITICAL)
    return Client(cluster), cluster


def run_sweep(spec: SweepSpec, out: Path | str, *, scheduler: str | None = None,
              workers: int | None = None, resume: bool = False, quiet: bool = False,
              make_figures: bool = True) -> SweepResult:
    """Run (or resume) a sweep into the folder ``out`` (module notes).

    Parameters
    ----------
    spec : SweepSpec
        From :func:`make_spec`.
    out : path
        Absent or empty, or the folder of the same sweep with ``resume``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); default a local
        cluster of ``workers`` processes (default the number of cores).
    resume : bool
        Compute only the chunks missing from ``out``.

    Returns
    -------
    SweepResult
        ``summary`` holds points_total, points_computed (in this run), points_failed and
        the definition's statistics.
    """
    from dask.distributed import as_completed

    from . import report as R

    d = definition(spec.name)
    folder = Path(out)
    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise bad("--workers", workers, "a positive integer")
    # everything is checked before the folder is touched and before the first chunk
    SweepSpec.validate(spec)
    if d.parameter_check is not None:
        d.parameter_check(dict(spec.settings), list(spec.axes))
    _check_folder(folder, spec, resume)
    if scheduler is not None:
        scheduler, ident = _probe(scheduler, SCHEDULER_TIMEOUT)
        if not ident.get("workers") and not quiet:
            print(f"sweep: the scheduler at {scheduler} has no workers yet; the chunks "
                  f"wait for one (dask worker {scheduler})", file=sys.stderr, flush=True)
    made = _prepare(folder, spec, resume)
    n_total = n_points(spec)
    n_chunks = (n_total + spec.chunk - 1) // spec.chunk
    rows: dict[int, list[dict]] = {}
    for c in range(n_chunks):
        got = _read_chunk(folder, c)
        if got is not None:
            rows[c] = got
    todo = [c for c in range(n_chunks) if c not in rows]
    prog = _Progress(n_total, sum(len(r) for r in rows.values()), quiet=quiet)
    t0 = time.perf_counter()
    computed, chunk_s = 0, []
    spec_json = json.dumps(jsonable(spec.to_dict()))
    if todo:
        try:
            client, cluster = _client(scheduler, workers)
        except BaseException:
            _unmake(made)                 # nothing computed: leave no folder behind
            raise
        try:
            futs = [client.submit(run_chunk, spec_json, c, pure=False,
                                  key=f"{spec.name}-chunk-{c}-{os.getpid()}-{t0}")
                    for c in todo]
            for fut in as_completed(futs):
                try:
                    c, rr, sec = fut.result()
                except Exception as e:
                    if scheduler is None:
                        raise                 # our own local workers: a bug
                    # run_chunk records the definition's failures; a task that fails
                    # is a worker that cannot run the workbench (or that died)
                    why = " ".join(f"{type(e).__name__}: {e}".split())[:200]
                    raise bad("--scheduler", scheduler, "workers that run the "
                              f"workbench's chunks; a chunk failed on a worker ({why}); "
                              "start the workers from this environment (they import "
                              "workbench); the chunks done are kept for --resume"
                              ) from None
                _write_chunk(folder, c, rr)
                rows[c] = _read_chunk(folder, c) or rr   # as a resumed run will read it
                computed += len(rr)
                chunk_s.append(sec)
                prog.update(len(rr), sum(r["status"] != Status.SUCCESS for r in rr))
        except BaseException:
            if not computed:
                _unmake(made)
            raise
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    prog.close()
    wall = time.perf_counter() - t0
    allrows = [r for c in range(n_chunks) for r in rows[c]]
    failed = sum(r["status"] != Status.SUCCESS for r in allrows)
    settings = dict(spec.settings)
    stats = d.summarize(allrows, settings) if d.summarize else {}
    summary = {"sweep": spec.name, "points_total": len(allrows),
               "points_computed": computed, "points_failed": failed, **stats}
    figs = d.figures(allrows, settings, spec) if (make_figures and d.figures) else {}
    cols = (["index"] + [a[0] for a in spec.axes] + (["sample"] if spec.samples else [])
            + list(d.columns) + ["status", "message"])
    chunk_files = [f"chunks/{_chunk_path(folder, c).name}" for c in range(n_chunks)]
    manifest = {"written_by": R.WRITER, "kind": KIND, "sweep": spec.name,
                "description": d.description, "status": Status.SUCCESS if not failed
                else Status.POINTS_FAILED, "definition": spec.to_dict(),
                "scheduler": scheduler or f"local ({workers} worker processes)",
                "workers": workers if not scheduler else None,
                "seeds": {"seed": spec.seed, "rule": "numpy.random.SeedSequence(seed), "
                          "child i (spawn_key (i,)) for point i"} if spec.samples else None,
                "columns": cols, "timings_s": {"wall": wall, "chunks_computed": len(chunk_s),
                                               "chunk_median": float(np.median(chunk_s))
                                               if chunk_s else None},
                "packages": R.package_versions(), "git": R.git_commit(),
                "machine": R.machine()}

    def fill(tmp: Path) -> None:
        import pandas as pd

        (tmp / "chunks").mkdir()
        for f in chunk_files:
            os.link(folder / f, tmp / f)
        (tmp / "sweep.json").write_text((folder / "sweep.json").read_text())
        df = pd.DataFrame(allrows)
        df.reindex(columns=cols).to_csv(tmp / "points.csv", index=False)
        R.write_json(tmp / "summary.json", summary)
        names = []
        if figs:
            from .plotting import save_figure, style

            with style():
                for name, make in figs.items():
                    save_figure(make(), tmp / name)
                    names.append(name)
        files = (["sweep.json", "points.csv", "summary.json"] + chunk_files
                 + [f"{n}.{e}" for n in names for e in ("pdf", "png")])
        R.write_json(tmp / "manifest.json", {**manifest, "figures": names, "files": files})

    R.atomic_folder(folder, fill)
    return SweepResult(status=Status.SUCCESS if not failed else Status.POINTS_FAILED,
                       message=f"{len(allrows)} points ({computed} computed in this run, "
                       f"{failed} failed) in {wall:.1f} s", options=spec, spec=spec,
                       rows=allrows, summary=summary, folder=folder,
                       points_computed=computed)
