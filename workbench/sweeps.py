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

import importlib
import itertools
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .core import Options, Result, bad, jsonable

#: name -> "module:attribute" of the definitions (importable on every worker)
REGISTRY = {
    "gritli-stability-map": "workbench.papers.gritli.sweeps:STABILITY_MAP",
    "tracking-monte-carlo": "workbench.papers.gritli.sweeps:TRACKING_MC",
    "gritli-basin": "workbench.papers.gritli.sweeps:BASIN",
}
KIND = "sweep"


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
    line of the last axis).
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
        if len({ax[0] for ax in self.axes}) != len(self.axes):
            raise bad("--grid", ",".join(ax[0] for ax in self.axes), "distinct names")
        self.integer("samples", 0, 10 ** 7)
        self.integer("chunk", 1, 10 ** 7)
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
    mod, attr = REGISTRY[name].split(":")
    return getattr(importlib.import_module(mod), attr)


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
    if d.parameter_check is not None:
        d.parameter_check(st, axes)
    n_line = axes[-1][3] if axes else 1
    spec = SweepSpec(name=name, axes=tuple(axes), samples=int(n_samples), seed=int(seed),
                     settings=tuple(sorted(st.items())), fast=bool(fast),
                     chunk=int(chunk or d.chunk or n_line))
    return spec


def points(spec: SweepSpec) -> list[dict]:
    """The points of a sweep in their stable order: the grid row-major (last axis
    fastest), and within each grid point the samples 0..S-1 (``sample`` column)."""
    grids = [np.linspace(lo, hi, int(n)) if n > 1 else np.array([lo])
             for _, lo, hi, n in spec.axes]
    names = [a[0] for a in spec.axes]
    out = []
    for vals in itertools.product(*grids) if grids else [()]:
        base = {k: float(v) for k, v in zip(names, vals, strict=True)}
        if spec.samples:
            out += [dict(base, sample=s) for s in range(spec.samples)]
        else:
            out.append(base)
    return out


def sample_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of point ``index``: child ``index`` of SeedSequence(seed)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def run_chunk(spec_json: str, chunk: int) -> tuple[int, list[dict], float]:
    """Evaluate one chunk (on a worker): (chunk index, rows, seconds).  Every point gets
    its parameters, its index, and a status and message; an exception in the
    definition fails the chunk's points with its message instead of the task."""
    spec = spec_from_dict(json.loads(spec_json))
    d = definition(spec.name)
    pts = points(spec)
    lo, hi = chunk * spec.chunk, min(len(pts), (chunk + 1) * spec.chunk)
    sub = pts[lo:hi]
    rngs = [sample_rng(spec.seed, i) for i in range(lo, hi)] if spec.samples else None
    t0 = time.perf_counter()
    try:
        res = d.evaluate(sub, dict(spec.settings), rngs, spec.fast)
    except Exception as e:   # the definition's failure: recorded per point
        res = [{"status": "error", "message": f"{type(e).__name__}: {e}"}] * len(sub)
    rows = []
    for i, (p, r) in enumerate(zip(sub, res, strict=True)):
        row = {"index": lo + i, **p}
        row.update({c: r.get(c) for c in d.columns})
        row["status"] = r.get("status", "success")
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


def _prepare(folder: Path, spec: SweepSpec, resume: bool) -> None:
    """Create or reopen the sweep folder: absent or empty, or (with ``resume``) a sweep
    folder of the same definition."""
    from .report import WRITER, check_parent, read_manifest

    check_parent(folder)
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
    (folder / "chunks").mkdir(parents=True, exist_ok=True)
    if not stored.exists():
        stored.write_text(json.dumps(jsonable(spec.to_dict()), indent=2) + "\n")
    if not (folder / "manifest.json").exists():
        (folder / "manifest.json").write_text(json.dumps(
            {"written_by": WRITER, "kind": KIND, "sweep": spec.name, "status": "running",
             "files": ["sweep.json"]}, indent=2) + "\n")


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


def _client(scheduler: str | None, workers: int):
    """A Dask client: on ``scheduler`` (an address), or on a local cluster of
    ``workers`` single-threaded worker processes (closed with the client)."""
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="20s"), None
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
    _prepare(folder, spec, resume)
    pts = points(spec)
    n_chunks = (len(pts) + spec.chunk - 1) // spec.chunk
    rows: dict[int, list[dict]] = {}
    for c in range(n_chunks):
        got = _read_chunk(folder, c)
        if got is not None:
            rows[c] = got
    todo = [c for c in range(n_chunks) if c not in rows]
    prog = _Progress(len(pts), sum(len(r) for r in rows.values()), quiet=quiet)
    t0 = time.perf_counter()
    computed, chunk_s = 0, []
    spec_json = json.dumps(jsonable(spec.to_dict()))
    if todo:
        client, cluster = _client(scheduler, workers)
        try:
            futs = [client.submit(run_chunk, spec_json, c, pure=False,
                                  key=f"{spec.name}-chunk-{c}-{os.getpid()}-{t0}")
                    for c in todo]
            for fut in as_completed(futs):
                c, rr, sec = fut.result()
                _write_chunk(folder, c, rr)
                rows[c] = _read_chunk(folder, c)    # as a resumed run will read it
                computed += len(rr)
                chunk_s.append(sec)
                prog.update(len(rr), sum(r["status"] != "success" for r in rr))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    prog.close()
    wall = time.perf_counter() - t0
    allrows = [r for c in range(n_chunks) for r in rows[c]]
    failed = sum(r["status"] != "success" for r in allrows)
    settings = dict(spec.settings)
    stats = d.summarize(allrows, settings) if d.summarize else {}
    summary = {"sweep": spec.name, "points_total": len(allrows),
               "points_computed": computed, "points_failed": failed, **stats}
    figs = d.figures(allrows, settings, spec) if (make_figures and d.figures) else {}
    cols = (["index"] + [a[0] for a in spec.axes] + (["sample"] if spec.samples else [])
            + list(d.columns) + ["status", "message"])
    chunk_files = [f"chunks/{_chunk_path(folder, c).name}" for c in range(n_chunks)]
    manifest = {"written_by": R.WRITER, "kind": KIND, "sweep": spec.name,
                "description": d.description, "status": "success" if not failed
                else "points_failed", "definition": spec.to_dict(),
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
    return SweepResult(status="success" if not failed else "points_failed",
                       message=f"{len(allrows)} points ({computed} computed in this run, "
                       f"{failed} failed) in {wall:.1f} s", options=spec, spec=spec,
                       rows=allrows, summary=summary, folder=folder,
                       points_computed=computed)
