"""Named problems: registry, result object, checks, and the atomic results writer.

A named problem is a module in ``problems/`` with ``NAME``, ``DESCRIPTION``,
``PARAMETERS`` (a list of :class:`~workbench.models.base.Parameter`: model parameters plus
problem settings, all overridable by name), optionally ``DEFAULT_SEED``, and
``main(params=None, *, fast=False, seed=None, progress=None) -> ProblemResult``.

From a notebook, :func:`solve` is one call::

    from workbench.problem import solve
    res = solve("gritli-hopf", {"I1": 0.0315})
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Iterator, Mapping

from .core import InputError, Result, as_float, bad, check_int
from .models.base import ParameterSet
from .report import (
    Table,
    atomic_folder,
    git_commit,
    machine,
    package_versions,
    write_json,
    write_tables,
)

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Check:
    """One check of a problem against an independent reference.

    ``value`` is compared with ``reference`` to ``tolerance`` (relative if ``relative``);
    for qualitative checks pass ``passed`` directly.
    """

    name: str
    passed: bool
    value: Any = None
    reference: Any = None
    tolerance: float | None = None
    note: str = ""


def close(name: str, value: float, reference: float, tol: float, relative: bool = True,
          note: str = "") -> Check:
    """A numeric check |value - reference| <= tol (times |reference| if relative)."""
    err = abs(value - reference)
    lim = tol * abs(reference) if relative else tol
    return Check(name, bool(err <= lim), float(value), float(reference), tol,
                 note or f"{'relative' if relative else 'absolute'} tolerance")


@dataclass(frozen=True, eq=False)
class ProblemResult(Result):
    """What a named problem returns.

    Attributes
    ----------
    name : str
    summary : dict
        Headline numbers (written to ``summary.json``).
    tables : list of Table
    figures : dict of str to callable
        Figure builders returning a matplotlib figure (called only when writing).
    checks : list of Check
    params : dict
        Parameter values used (defaults with overrides).
    conventions, tolerances : dict
        Recorded in the manifest.
    timings : dict
        Wall time per stage, seconds.
    data : dict
        The underlying result objects (not serialised).
    """

    name: str = ""
    summary: dict = field(default_factory=dict)
    tables: list = field(default_factory=list)
    figures: dict = field(default_factory=dict, repr=False)
    checks: list = field(default_factory=list)
    params: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    conventions: dict = field(default_factory=dict)
    tolerances: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    seed: int | None = None
    data: dict = field(default_factory=dict, repr=False)

    @property
    def checks_passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def table(self, name: str) -> Table:
        for t in self.tables:
            if t.name == name:
                return t
        raise KeyError(name)


class Timer:
    """Records wall times of named stages: ``with timer("stage"): ...``."""

    def __init__(self) -> None:
        self.times: dict[str, float] = {}
        self._t0 = time.perf_counter()

    @contextmanager
    def __call__(self, stage: str) -> Iterator[None]:
        t = time.perf_counter()
        try:
            yield
        finally:
            self.times[stage] = self.times.get(stage, 0.0) + time.perf_counter() - t

    def total(self) -> dict[str, float]:
        return {**self.times, "total": time.perf_counter() - self._t0}


# ----------------------------------------------------------------------- registry
@dataclass(frozen=True)
class ProblemSpec:
    name: str
    description: str
    module: ModuleType
    parameters: ParameterSet
    default_seed: int | None


def _problems_package() -> ModuleType:
    try:
        return importlib.import_module("problems")
    except ImportError:  # pragma: no cover - only outside the repository
        root = Path(__file__).resolve().parent.parent
        sys.path.insert(0, str(root))
        return importlib.import_module("problems")


def registry() -> dict[str, ProblemSpec]:
    """All named problems, discovered from the modules of ``problems/``."""
    pkg = _problems_package()
    out: dict[str, ProblemSpec] = {}
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"problems.{info.name}")
        name = getattr(mod, "NAME", None)
        if name:
            out[name] = ProblemSpec(name, mod.DESCRIPTION, mod,
                                    ParameterSet(mod.PARAMETERS),
                                    getattr(mod, "DEFAULT_SEED", None))
    return out


def get(name: str) -> ProblemSpec:
    reg = registry()
    if name not in reg:
        raise bad("problem", name, "one of " + ", ".join(reg))
    return reg[name]


def parse_sets(items: list[str] | None, spec: ProblemSpec) -> dict[str, float]:
    """Parse ``--set name=value`` items against a problem's parameters."""
    out: dict[str, float] = {}
    for item in items or []:
        if "=" not in item:
            raise bad("--set", item, "name=value")
        k, v = (s.strip() for s in item.split("=", 1))
        if k not in spec.parameters:
            raise bad("--set name", k, f"a parameter of {spec.name}: "
                      + ", ".join(spec.parameters.names))
        try:
            num = as_float(f"--set {k}", v)
        except InputError:
            raise bad(f"--set {k}", v, "a number") from None
        out[k] = spec.parameters[k].validate(num)
    return out


def solve(name: str, overrides: Mapping[str, Any] | None = None, *, fast: bool = False,
          seed: int | None = None, progress: Progress | None = None,
          **choices: Any) -> ProblemResult:
    """Run a named problem with parameter overrides; validates every override first.

    ``choices`` are non-numeric selections that a problem's ``main`` accepts as keywords
    (e.g. ``controllers`` and ``scenarios`` of tracking-comparison)."""
    spec = get(name)
    spec.parameters.values(overrides)  # validates names and ranges before any work
    if seed is not None:
        seed = check_int("seed", seed, 0, 2 ** 32 - 1)
    seed = spec.default_seed if seed is None else seed
    t0 = time.perf_counter()
    res: ProblemResult = spec.module.main(dict(overrides or {}), fast=fast, seed=seed,
                                          progress=progress, **choices)
    res.timings.setdefault("total", time.perf_counter() - t0)
    return res


def manifest(res: ProblemResult, spec: ProblemSpec | None, overrides: Mapping[str, Any],
             fast: bool, argv: list[str] | None = None) -> dict[str, Any]:
    """Provenance of a result: parameters, options, conventions, versions, commit, times.

    ``spec`` is None for results that are not a named problem (``workbench identify``):
    the parameters are then the values in ``res.params``."""
    params = []
    for p in (spec.parameters if spec else []):
        params.append({"name": p.name, "value": res.params.get(p.name, p.default),
                       "default": p.default, "overridden": p.name in overrides,
                       "unit": p.unit, "source": p.source, "description": p.description})
    if spec is None:
        params = [{"name": k, "value": v} for k, v in res.params.items()]
    return {
        "problem": res.name, "description": spec.description if spec else res.message,
        "status": res.status,
        "message": res.message, "fast": fast, "seed": res.seed,
        "parameters": params, "overrides": dict(overrides), "settings": res.settings,
        "options": {k: (v.to_dict() if hasattr(v, "to_dict") else v)
                    for k, v in (res.data.get("options") or {}).items()},
        "conventions": res.conventions, "tolerances": res.tolerances,
        "checks": [c.__dict__ for c in res.checks],
        "tables": [t.name for t in res.tables], "figures": sorted(res.figures),
        "timings_s": res.timings, "packages": package_versions(), "git": git_commit(),
        "machine": machine(), "command": argv,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def write(res: ProblemResult, out: Path, spec: ProblemSpec | None, overrides: Mapping[str, Any],
          fast: bool, argv: list[str] | None = None, figures: bool = True) -> Path:
    """Write a problem result folder atomically (summary, tables, figures, manifest)."""

    def fill(folder: Path) -> None:
        t = time.perf_counter()
        write_tables(folder, res.tables)
        if figures and res.figures:
            from .plotting import save_figure  # plotting is imported only here

            for fname, build in res.figures.items():
                save_figure(build(), folder / fname)
        res.timings["write"] = time.perf_counter() - t
        write_json(folder / "summary.json", {"problem": res.name, "status": res.status,
                                             **res.summary})
        write_json(folder / "manifest.json", manifest(res, spec, overrides, fast, argv))

    return atomic_folder(Path(out), fill)


def problem_values(parameters, params: Mapping[str, Any] | None, model
                   ) -> tuple[dict[str, Any], dict[str, float]]:
    """A problem's settings (its PARAMETERS' defaults with ``params``) and the validated
    values of ``model``'s parameters among them: the first two lines of every ``main``."""
    allv = {p.name: p.default for p in parameters} | dict(params or {})
    return allv, model.param_values({k: allv[k] for k in model.parameters.names})


def new_table(name: str, caption: str, columns, notes: str = "") -> Table:
    """Shorthand used by the problem scripts."""
    return Table(name, caption, columns, [], notes)


def standard_checks_message(checks: list[Check]) -> tuple[str, str]:
    """Status and message from a list of checks."""
    failed = [c.name for c in checks if not c.passed]
    if failed:
        return "checks_failed", "failed checks: " + ", ".join(failed)
    return "success", f"all {len(checks)} checks passed"
