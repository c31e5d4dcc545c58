"""Named problems: registry, result object, checks, and the atomic results writer.

A named problem is a script in a registered problem folder with ``NAME``, ``DESCRIPTION``,
``PARAMETERS`` (a list of :class:`~workbench.models.base.Parameter`: model parameters plus
problem settings, all overridable by name), optionally ``DEFAULT_SEED``, and
``main(params=None, *, fast=False, seed=None, progress=None) -> ProblemResult``.

From a notebook, :func:`solve` is one call::

    from workbench.problem import solve
    res = solve("NAME", {"PARAMETER": 0.0315})
"""

from __future__ import annotations

import importlib.util
import os
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Iterator, Mapping

from .core import InputError, Result, Status, as_float, bad, check_int, plain
from .models.base import ParameterSet
from .report import (
    WRITER,
    Column,
    Table,
    atomic_folder,
    git_commit,
    machine,
    package_versions,
    write_json,
    write_tables,
)

Progress = Callable[[str], None]


CHECK_KINDS = ("method", "paper")


@dataclass(frozen=True)
class Check:
    """One check of a problem against a reference.

    Two kinds, kept apart because they answer different questions:

    * ``kind="method"``: an independent second method, a closed form, a re-integration or
      a residual.  It applies to any parameter values and always counts.
    * ``kind="paper"``: a number (or claim) printed in a paper or in its errata.  It holds
      only for the paper's own inputs: ``inputs`` names the parameters it depends on
      (``None``: every parameter of role ``"case"``).  When one of them is overridden
      the check is recorded as *not applicable*, with the overridden names in
      ``overridden``, and does not count.

    ``value`` is compared with ``reference`` to ``tolerance``; for qualitative checks
    ``passed`` is given directly.
    """

    name: str
    passed: bool
    value: Any = None
    reference: Any = None
    tolerance: float | None = None
    note: str = ""
    kind: str = "method"
    inputs: tuple[str, ...] | None = None
    overridden: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in CHECK_KINDS:
            raise ValueError(f"check {self.name!r}: kind {self.kind!r} not in {CHECK_KINDS}")

    @property
    def applicable(self) -> bool:
        return not self.overridden

    @property
    def outcome(self) -> str:
        """``'passed'``, ``'failed'`` or ``'n/a'`` (a paper check whose inputs changed)."""
        if not self.applicable:
            return "n/a"
        return "passed" if self.passed else "failed"

    def for_overrides(self, overrides: Mapping[str, Any],
                      parameters: "ParameterSet") -> "Check":
        """This check with its applicability decided by the user's ``overrides``."""
        if self.kind != "paper":
            return self
        inputs = self.inputs if self.inputs is not None else tuple(
            p.name for p in parameters if p.role == "case")
        hit = tuple(n for n in inputs if n in overrides)
        return replace(self, overridden=hit) if hit else self

    def to_dict(self) -> dict[str, Any]:
        """The manifest's and summary's record of this check."""
        return {"name": self.name, "kind": self.kind, "outcome": self.outcome,
                "passed": bool(self.passed), "value": self.value,
                "reference": self.reference, "tolerance": self.tolerance,
                "note": self.note, "overridden": list(self.overridden)}


def close(name: str, value: float, reference: float, tol: float, relative: bool = True,
          note: str = "", kind: str = "method",
          inputs: tuple[str, ...] | None = None) -> Check:
    """A numeric check |value - reference| <= tol (times |reference| if relative)."""
    err = abs(value - reference)
    lim = tol * abs(reference) if relative else tol
    return Check(name, bool(err <= lim), float(value), float(reference), tol,
                 note or f"{'relative' if relative else 'absolute'} tolerance", kind,
                 inputs)


def paper_close(name: str, value: float, reference: float, tol: float,
                relative: bool = True, note: str = "",
                inputs: tuple[str, ...] | None = None) -> Check:
    """:func:`close` against a number printed in a paper or its errata."""
    return close(name, value, reference, tol, relative, note, "paper", inputs)


def paper_check(name: str, passed: bool, value: Any = None, reference: Any = None,
                note: str = "", inputs: tuple[str, ...] | None = None) -> Check:
    """A qualitative check of a paper's claim (``passed`` given directly)."""
    return Check(name, bool(passed), value, reference, None, note, "paper", inputs)


class Stop(Exception):
    """Raised by a problem's ``main`` when the user's parameters remove the phenomenon
    it studies (no Hopf point for these gains, a branch that cannot reach its end).

    :func:`solve` turns it into a :class:`ProblemResult` with ``status`` and ``message``
    and whatever was computed before (``checks``, ``tables``, ``summary``, the stage
    ``timings``), so the results folder is written and the CLI exits with status 1,
    never a traceback.
    """

    def __init__(self, status: Status | str, message: str, *, checks: list | None = None,
                 tables: list | None = None, summary: dict | None = None,
                 timings: Mapping[str, float] | None = None) -> None:
        super().__init__(message)
        self.status, self.message = Status.of(status), message
        self.checks, self.tables = list(checks or []), list(tables or [])
        self.summary = dict(summary or {})
        self.timings = dict(timings or {})


@dataclass(frozen=True, eq=False, kw_only=True)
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
    captions : dict of str to str
        A caption per figure (math between ``$``): written to the manifest and shown
        beside the figure in the report, never inside it.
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
    captions: dict = field(default_factory=dict, repr=False)
    checks: list = field(default_factory=list)
    params: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    conventions: dict = field(default_factory=dict)
    tolerances: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    seed: int | None = None
    data: dict = field(default_factory=dict, repr=False)

    def _repr_html_(self) -> str:
        """Status, every check and every table (notebooks)."""
        from html import escape

        from .browse import checks_html

        return (f"<p><b>{escape(self.name)}</b>: {escape(str(self.status))} - "
                f"{escape(self.message)}</p>" + checks_html([c.to_dict() for c in self.checks])
                + "".join(t.to_html() for t in self.tables))

    def table(self, name: str) -> Table:
        for t in self.tables:
            if t.name == name:
                return t
        raise KeyError(name)


class Stage:
    """One timed stage of a run and its time budget (``budget`` seconds, None for none):
    what :meth:`Timer.__call__` yields.

    The budget is counted in CPU seconds of this process, which on an idle machine is
    the wall time: on a machine shared with other jobs the wall time stretches, but what
    the budget admits, and so the results, stay the same.  A stage passes what is left
    down to the toolkit's own wall-time bounds (``ContinuationOptions.max_time``,
    ``ShootingOptions.max_time``) with :meth:`cap`, asks :attr:`expired` before each
    further unit of work, and records with :meth:`cut` what the budget left out; the
    run's status then names the stage."""

    def __init__(self, name: str, budget: float | None,
                 slowdown: Callable[[], float] = lambda: 1.0) -> None:
        self.name, self.budget, self.slowdown = name, budget, slowdown
        self.t0, self.cpu0 = time.perf_counter(), time.process_time()
        self.cuts: list[str] = []

    def elapsed(self) -> float:
        """Wall seconds since the stage started."""
        return time.perf_counter() - self.t0

    def used(self) -> float:
        """CPU seconds of this process since the stage started (what the budget counts)."""
        return time.process_time() - self.cpu0

    def left(self) -> float:
        """CPU seconds left of the budget (inf without one; never negative)."""
        if self.budget is None:
            return float("inf")
        return max(0.0, self.budget - self.used())

    @property
    def expired(self) -> bool:
        """True once the budget is used up."""
        return self.left() <= 0.0

    def cap(self, max_time: float, floor: float = 1.0) -> float:
        """A solver's own wall-time limit ``max_time`` (seconds on an idle machine),
        lowered to what is left of the budget (at least ``floor``, so that a started
        solve returns its best iterate), and stretched by the machine's current
        slowdown (wall over CPU time of the run so far, 1 on an idle machine, at most
        10), so that other jobs on the machine do not end a solve earlier."""
        return float(min(max_time, max(floor, self.left())) * self.slowdown())

    def capped(self, max_time: float) -> bool:
        """True when the budget, not ``max_time``, sets :meth:`cap` now."""
        return self.left() < max_time

    def cut(self, what: str) -> None:
        """Record that the budget cut ``what`` short (kept: what was computed)."""
        if what not in self.cuts:
            self.cuts.append(what)


class Timer:
    """Records wall times of named stages: ``with timer("stage") as stage: ...``.

    ``budget`` (seconds, or None) is the time budget of every stage (CPU seconds, see
    :class:`Stage`) and ``setting`` the name of the problem setting that sets it (named
    in the message of a run whose stage hit its budget).  :attr:`cpu` holds the CPU
    seconds of each stage beside the wall seconds of :meth:`total`."""

    def __init__(self, budget: float | None = None, setting: str = "") -> None:
        self.times: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self.budget, self.setting = budget, setting
        self.cuts: dict[str, list[str]] = {}
        self._t0, self._cpu0 = time.perf_counter(), time.process_time()

    def slowdown(self) -> float:
        """Wall over CPU time of the run so far, in [1, 10] (1 until 0.5 s of CPU)."""
        cpu = time.process_time() - self._cpu0
        if cpu < 0.5:
            return 1.0
        return float(min(10.0, max(1.0, (time.perf_counter() - self._t0) / cpu)))

    @contextmanager
    def __call__(self, stage: str, budget: float | None = None) -> Iterator[Stage]:
        st = Stage(stage, self.budget if budget is None else budget, self.slowdown)
        try:
            yield st
        finally:
            self.times[stage] = self.times.get(stage, 0.0) + st.elapsed()
            self.cpu[stage] = self.cpu.get(stage, 0.0) + st.used()
            if st.cuts:
                self.cuts.setdefault(stage, []).extend(st.cuts)

    def total(self) -> dict[str, float]:
        return {**self.times, "total": time.perf_counter() - self._t0}

    def limit_message(self) -> str:
        """What the stage budgets cut, naming each stage and the setting to raise ("" if
        nothing was cut)."""
        if not self.cuts:
            return ""
        parts = [f"stage '{k}' hit its {self.budget:g} s budget ({'; '.join(v)})"
                 for k, v in self.cuts.items()]
        how = (f"; raise {self.setting} (--set {self.setting}=...) for the complete run"
               if self.setting else "")
        return ", ".join(parts) + how


# ----------------------------------------------------------------------- skeleton
class ProblemRun:
    """The skeleton of a named problem's ``main``: progress, timed stages, checks,
    tables, figures with captions, and the :class:`ProblemResult`.

    A problem's ``main`` then reads compute -> check -> tabulate -> draw::

        def main(params=None, *, fast=False, seed=DEFAULT_SEED, progress=None):
            run = ProblemRun(NAME, PARAMETERS, params, fast=fast, seed=seed,
                             progress=progress)
            values = run.model_values(model)
            with run.stage("continuation", "continuing the cycles"):
                ...
            run.check("period", T, T_ref, 1e-8, note="closed form (84)")
            t = run.table("branch", "caption", [Column("k4"), ...])
            t.add(...)
            run.figure("fig3", lambda: _fig3(...), "caption")
            return run.result(summary, params=..., settings=...)

    Parameters
    ----------
    name : str
        The problem's ``NAME``.
    parameters : sequence of Parameter
        The problem's ``PARAMETERS`` (model parameters and settings).
    params : mapping, optional
        The user's overrides (validated by :func:`solve`).
    fast : bool
        Fast mode.
    seed : int, optional
        The seed of the run (recorded in the result).
    progress : callable, optional
        Called with one line of text per step (None: silent).
    fast_defaults : mapping, optional
        Settings that fast mode replaces where the user did not set them
        (:func:`fast_values`); they are already in :attr:`values`.
    budget : str, optional
        The name of the setting that holds every stage's time budget (CPU seconds,
        see :class:`Stage`); None: no budget.

    Attributes
    ----------
    values : dict
        Every setting: the defaults of ``parameters``, the overrides, the fast values.
    overrides : dict
        The user's overrides.
    timer : Timer
        The stages' wall and CPU times and what their budgets cut.
    checks : list of Check
    tables : list of Table
    figures, captions : dict
        Figure builders and their captions, by figure name.
    """

    def __init__(self, name: str, parameters, params: Mapping[str, Any] | None = None, *,
                 fast: bool = False, seed: int | None = None,
                 progress: Progress | None = None,
                 fast_defaults: Mapping[str, Any] | None = None,
                 budget: str | None = None) -> None:
        self.name, self.fast, self.seed = name, bool(fast), seed
        self.parameters = list(parameters)
        self.overrides = dict(params or {})
        self.values = ({p.name: p.default for p in self.parameters} | self.overrides
                       | fast_values(fast_defaults or {}, self.overrides, fast))
        self._progress = progress
        self.timer = (Timer(self.values[budget], budget) if budget is not None
                      else Timer())
        self.checks: list[Check] = []
        self.tables: list[Table] = []
        self.figures: dict[str, Callable[[], Any]] = {}
        self.captions: dict[str, str] = {}

    # -- inputs -------------------------------------------------------------------
    def model_values(self, model) -> dict[str, float]:
        """The validated values of ``model``'s parameters among :attr:`values`.

        Parameters
        ----------
        model : Model
            Its ``parameters`` name the values taken from :attr:`values`.

        Returns
        -------
        dict of str to float
        """
        return model.param_values({k: self.values[k] for k in model.parameters.names})

    def setting(self, name: str, fast: Any = None) -> Any:
        """The value of a setting, shortened in fast mode.

        Parameters
        ----------
        name : str
            A name of the problem's ``PARAMETERS``.
        fast : optional
            The value in fast mode, used unless the user set ``name`` (nothing the
            user typed is dropped); None: the same value in both modes.

        Returns
        -------
        Any
        """
        if self.fast and fast is not None and name not in self.overrides:
            return fast
        return self.values[name]

    def inputs(self, default: str, names: tuple[str, ...] | None = None) -> str:
        """What a caption says the numbers are for (:func:`inputs_phrase` of the
        overrides)."""
        return inputs_phrase(self.overrides, default, names)

    # -- progress and stages ------------------------------------------------------
    def say(self, message: str) -> None:
        """One line of progress (nothing without a ``progress`` callable)."""
        if self._progress is not None:
            self._progress(message)

    @contextmanager
    def stage(self, name: str, message: str | None = None,
              budget: float | None = None) -> Iterator[Stage]:
        """A timed stage (:class:`Timer`), announced by ``message`` when given.

        Parameters
        ----------
        name : str
            Stage name (a key of the result's ``timings``).
        message : str, optional
            Progress line said when the stage starts.
        budget : float, optional
            This stage's budget (CPU seconds) instead of the run's.

        Yields
        ------
        Stage
        """
        with self.timer(name, budget) as st:
            if message:
                self.say(message)
            yield st

    # -- checks -------------------------------------------------------------------
    def check(self, name: str, value: float, reference: float, tol: float,
              note: str = "", *, relative: bool = True, kind: str = "method",
              inputs: tuple[str, ...] | None = None) -> Check:
        """Record the numeric check ``|value - reference| <= tol`` (times
        ``|reference|`` if ``relative``).

        Parameters
        ----------
        name : str
            What is checked, as the reader sees it.
        value, reference : float
            The computed number and the independent one (closed form, second method,
            a paper's number with ``kind="paper"``).
        tol : float
            Relative (default) or absolute tolerance.
        note : str
            Why the tolerance is what it is (default: its kind).
        relative : bool
            Scale ``tol`` by ``|reference|``.
        kind : {"method", "paper"}
            See :class:`Check`.
        inputs : tuple of str, optional
            The parameters a paper check depends on (see :class:`Check`).

        Returns
        -------
        Check
            The record (:func:`close`), also appended to :attr:`checks`.
        """
        c = close(name, value, reference, tol, relative, note, kind, inputs)
        self.checks.append(c)
        return c

    def claim(self, name: str, passed: bool, value: Any = None, reference: Any = None,
              tol: float | None = None, note: str = "", *, kind: str = "method",
              inputs: tuple[str, ...] | None = None) -> Check:
        """Record a check whose outcome is decided by the caller (a qualitative
        claim, a count, a bound).

        Parameters
        ----------
        name : str
            What is checked.
        passed : bool
            The outcome.
        value, reference : optional
            Recorded beside it (numbers, text or lists).
        tol : float, optional
            Recorded beside it.
        note : str
            Recorded beside it.
        kind : {"method", "paper"}
            See :class:`Check`.
        inputs : tuple of str, optional
            The parameters a paper check depends on.

        Returns
        -------
        Check
            The record, also appended to :attr:`checks`.
        """
        c = Check(name, bool(passed), value, reference, tol, note, kind, inputs)
        self.checks.append(c)
        return c

    def add_check(self, check: Check) -> Check:
        """Record a :class:`Check` built elsewhere."""
        self.checks.append(check)
        return check

    # -- tables and figures -------------------------------------------------------
    def table(self, name: str, caption: str, columns, notes: str = "",
              key: int = 1) -> Table:
        """A new empty table, recorded in the order of the calls (:func:`new_table`).

        Parameters
        ----------
        name : str
            File stem of the table (``NAME.csv``, ``.md``, ``.tex``).
        caption : str
            Caption (notation with math between ``$``).
        columns : list of Column
        notes : str
            Notes under the table.
        key : int
            Leading columns repeated when the LaTeX table is split for width.

        Returns
        -------
        Table
            Fill it with :meth:`Table.add`."""
        t = new_table(name, caption, columns, notes, key)
        self.tables.append(t)
        return t

    def figure(self, name: str, build: Callable[[], Any], caption: str) -> None:
        """Record a figure and its caption.

        Parameters
        ----------
        name : str
            File stem of the figure (``NAME.pdf``, ``NAME.png``); each name once.
        build : callable
            Returns the matplotlib figure; called only when the results are written.
        caption : str
            LaTeX (math between ``$``), shown beside the figure in the report and
            compiled by the tests, never drawn inside the figure.
        """
        if name in self.figures:
            raise ValueError(f"{self.name}: figure {name!r} recorded twice")
        self.figures[name], self.captions[name] = build, caption

    # -- the end ------------------------------------------------------------------
    def stop(self, status: str, message: str, summary: Mapping[str, Any] | None = None
             ) -> Stop:
        """A :class:`Stop` carrying what was computed so far: ``raise run.stop(...)``.

        Parameters
        ----------
        status : str
            A :class:`~workbench.core.Status` value naming what is absent.
        message : str
            What happened and what to change.
        summary : mapping, optional
            Headline numbers computed before the stop.

        Returns
        -------
        Stop
        """
        return Stop(status, message, checks=self.checks, tables=self.tables,
                    summary=dict(summary or {}), timings=self.timer.total())

    def result(self, summary: Mapping[str, Any], *, params: Mapping[str, Any],
               settings: Mapping[str, Any] | None = None,
               conventions: Mapping[str, Any] | None = None,
               tolerances: Mapping[str, Any] | None = None,
               timings: Mapping[str, Any] | None = None,
               data: Mapping[str, Any] | None = None,
               status: Status | None = None, message: str | None = None) -> ProblemResult:
        """The :class:`ProblemResult` of the run.

        Parameters
        ----------
        summary : mapping
            Headline numbers (``summary.json``).
        params : mapping
            Parameter values used.
        settings, conventions, tolerances : mapping, optional
            Recorded in the manifest.
        timings : mapping, optional
            More times, merged into the stages' wall times.
        data : mapping, optional
            The underlying result objects (not serialised).
        status, message : str, optional
            The run's outcome when something other than the checks decides it (a
            branch that failed); by default :func:`standard_checks_message`.  A stage
            that hit its budget makes the status ``"time_limit"`` with the message
            naming it.

        Returns
        -------
        ProblemResult
        """
        if status is None:
            status, message = standard_checks_message(self.checks)
        if self.timer.cuts:
            status, message = Status.TIME_LIMIT, f"{self.timer.limit_message()}; {message}"
        return ProblemResult(
            status=status, message=message or "", options=None, name=self.name,
            summary=dict(summary), tables=list(self.tables), figures=dict(self.figures),
            captions=dict(self.captions), checks=list(self.checks), params=dict(params),
            settings=dict(settings or {}), conventions=dict(conventions or {}),
            tolerances=dict(tolerances or {}),
            timings=self.timer.total() | dict(timings or {}), seed=self.seed,
            data=dict(data or {}))


# ----------------------------------------------------------------------- registry
#: More folders of problem scripts, separated by the path separator.
PROBLEMS_ENV = "WORKBENCH_PROBLEMS"
#: Entry-point group under which installed packages register problems (name = problem
#: name, value = module path).
ENTRY_POINTS = "iwp_workbench.problems"


class ProblemSpec:
    """A named problem: its name and one-line description are read from the script
    without importing it (``workbench list`` stays fast); the module, its PARAMETERS,
    DEFAULT_SEED and SWEPT load on first use."""

    def __init__(self, name: str, description: str, path: Path | None = None,
                 entry_point: Any = None) -> None:
        self.name, self.description = name, description
        self.path, self._entry_point = path, entry_point
        self._module: ModuleType | None = None

    def __repr__(self) -> str:
        return f"ProblemSpec({self.name!r}, {self.path or self._entry_point})"

    @property
    def module(self) -> ModuleType:
        """The problem's module (imported by path or entry point on first use)."""
        if self._module is None:
            if self.path is not None:
                modname = f"workbench_problem_{self.path.stem}"
                spec = importlib.util.spec_from_file_location(modname, self.path)
                if spec is None or spec.loader is None:
                    raise bad("problem script", str(self.path), "a Python file")
                mod = importlib.util.module_from_spec(spec)
                sys.modules[modname] = mod       # dataclasses in the script need it
                try:
                    spec.loader.exec_module(mod)
                except BaseException:
                    sys.modules.pop(modname, None)
                    raise
                self._module = mod
            else:
                self._module = self._entry_point.load()
        return self._module

    @property
    def parameters(self) -> ParameterSet:
        return ParameterSet(self.module.PARAMETERS)

    @property
    def default_seed(self) -> int | None:
        return getattr(self.module, "DEFAULT_SEED", None)

    @property
    def swept(self) -> Mapping[str, str]:
        """Parameters the problem sweeps or continues itself, with the settings to use."""
        return dict(getattr(self.module, "SWEPT", {}))


def _literal(path: Path, names: tuple[str, ...]) -> dict[str, Any]:
    """Module-level string constants of a script, read with ``ast`` (no import)."""
    import ast

    out: dict[str, Any] = {}
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(
                node.targets[0], ast.Name) and node.targets[0].id in names:
            try:
                out[node.targets[0].id] = ast.literal_eval(node.value)
            except ValueError:
                pass
    return out


def problem_dirs() -> list[Path]:
    """Folders searched for problem scripts: those the applications registered
    (:mod:`workbench.plugins`) and those in the ``WORKBENCH_PROBLEMS`` environment
    variable."""
    from .plugins import registry

    extra = [Path(p) for p in os.environ.get(PROBLEMS_ENV, "").split(os.pathsep) if p]
    return [d for d in [*registry().problem_dirs, *extra] if d.is_dir()]


def registry() -> dict[str, ProblemSpec]:
    """All named problems: scripts (``NAME``, ``DESCRIPTION``, ``PARAMETERS``, ``main``)
    in :func:`problem_dirs`, then entry points of the group :data:`ENTRY_POINTS`."""
    out: dict[str, ProblemSpec] = {}
    for folder in problem_dirs():
        for path in sorted(folder.glob("*.py")):
            if path.name.startswith("_"):
                continue
            meta = _literal(path, ("NAME", "DESCRIPTION"))
            if isinstance(meta.get("NAME"), str) and meta["NAME"] not in out:
                out[meta["NAME"]] = ProblemSpec(meta["NAME"], str(meta.get("DESCRIPTION",
                                                                           "")), path)
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINTS):
        if ep.name not in out:
            out[ep.name] = ProblemSpec(ep.name, f"(from {ep.value})", entry_point=ep)
    return dict(sorted(out.items()))


def problem_headlines(name: str) -> dict[str, Any]:
    """What the headline numbers of the problem ``name`` are: its script's ``HEADLINES``
    (summary key -> (symbol, unit, meaning); read without importing the script, as
    ``NAME``), registered in :data:`workbench.notation.HEADLINES`; ``{}`` for an
    unknown problem or one without ``HEADLINES``."""
    from .notation import HEADLINES, register_headlines

    if name not in HEADLINES:
        spec = registry().get(name)
        found: Any = {}
        if spec is not None and spec.path is not None:
            found = _literal(spec.path, ("HEADLINES",)).get("HEADLINES", {})
        elif spec is not None:
            found = getattr(spec.module, "HEADLINES", {})
        register_headlines(name, found if isinstance(found, dict) else {})
    return {k: tuple(h) for k, h in HEADLINES.get(name, {}).items()}


def list_problems() -> list[tuple[str, str]]:
    """(name, description) of every named problem, without importing any of them."""
    return [(name, spec.description) for name, spec in registry().items()]


def get(name: str) -> ProblemSpec:
    reg = registry()
    if name not in reg:
        where = ", ".join(map(str, problem_dirs())) or "none found"
        raise bad("problem", name, ("one of " + ", ".join(reg)) if reg else
                  f"a named problem; none found (searched: {where}; put scripts in a "
                  f"folder listed in {PROBLEMS_ENV})")
    return reg[name]


def parse_set_items(items: list[str] | None, parameters: ParameterSet, owner: str,
                    refused: Mapping[str, str] | None = None) -> dict[str, float]:
    """Parse ``--set name=value`` items into numbers, by the names of ``parameters``.

    ``refused`` maps names that may not be set to the reason (shown in the error).
    The values are not yet range-checked (the caller validates them).
    """
    out: dict[str, float] = {}
    for item in items or []:
        if "=" not in item:
            raise bad("--set", item, "name=value")
        k, v = (s_.strip() for s_ in item.split("=", 1))
        if k not in parameters:
            raise bad("--set name", k, f"a parameter of {owner}: " + ", ".join(parameters.names))
        if refused and k in refused:
            raise bad(f"--set {k}", v, refused[k])
        try:
            out[k] = as_float(f"--set {k}", v)
        except InputError:
            raise bad(f"--set {k}", v, "a number") from None
    return out


def parse_sets(items: list[str] | None, spec: ProblemSpec) -> dict[str, float]:
    """Parse ``--set name=value`` items against a problem's parameters."""
    return validate_overrides(spec, parse_set_items(items, spec.parameters, spec.name))


def validate_overrides(spec: ProblemSpec, overrides: Mapping[str, Any] | None
                       ) -> dict[str, Any]:
    """Check every override of ``spec`` before any work: known name, number of the
    parameter's kind inside its range, and not a parameter the problem sweeps itself
    (those are refused with the name of the setting to use)."""
    out: dict[str, Any] = {}
    for k, v in (overrides or {}).items():
        if k not in spec.parameters:
            raise bad("parameter name", k, f"a parameter of {spec.name}: "
                      + ", ".join(spec.parameters.names))
        if k in spec.swept:
            raise bad(f"parameter {k}", v, f"no override: {spec.name} varies {k} itself; "
                      f"set {spec.swept[k]} instead")
        out[k] = spec.parameters[k].validate(v)
    return out


def solve(name: str, overrides: Mapping[str, Any] | None = None, *, fast: bool = False,
          seed: int | None = None, progress: Progress | None = None,
          **choices: Any) -> ProblemResult:
    """Run a named problem with parameter overrides; validates every override first.

    ``choices`` are non-numeric selections that a problem's ``main`` accepts as keywords
    (e.g. the ``controllers`` and ``scenarios`` of a registered comparison's problem).

    The checks of the result know what they check: paper checks whose inputs were
    overridden are marked not applicable, and the status counts the applicable ones
    only.  A :class:`Stop` raised by the problem (its phenomenon is absent for these
    parameters) becomes a result with that status and the partial results."""
    spec = get(name)
    overrides = validate_overrides(spec, overrides)
    if seed is not None:
        seed = check_int("seed", seed, 0, 2 ** 32 - 1)
    seed = spec.default_seed if seed is None else seed
    t0 = time.perf_counter()
    try:
        res: ProblemResult = spec.module.main(dict(overrides), fast=fast, seed=seed,
                                              progress=progress, **choices)
    except Stop as stop:
        res = ProblemResult(status=stop.status, message=stop.message, options=None, name=name,
                            summary=stop.summary, tables=stop.tables, checks=stop.checks,
                            params=spec.parameters.values(overrides), seed=seed,
                            timings=stop.timings)
    checks = [c.for_overrides(overrides, spec.parameters) for c in res.checks]
    status, message = res.status, res.message
    if status in (Status.SUCCESS, Status.CHECKS_FAILED):
        status, message = standard_checks_message(checks)
    return replace(res, status=status, message=message, checks=checks,
                   timings={"total": time.perf_counter() - t0, **res.timings})


def manifest(res: ProblemResult, spec: ProblemSpec | None, overrides: Mapping[str, Any],
             fast: bool, argv: list[str] | None = None) -> dict[str, Any]:
    """Provenance of a result: parameters, options, conventions, versions, commit, times.

    ``spec`` is None for results that are not a named problem (``workbench identify``):
    the parameters are then the values in ``res.params``.  The value recorded for a
    parameter is the one the run used: the override, else what the problem reports in
    ``res.params``, else the default."""
    params = []
    for p in (spec.parameters if spec else []):
        value = overrides[p.name] if p.name in overrides else res.params.get(p.name,
                                                                            p.default)
        params.append({"name": p.name, "value": value, "default": p.default,
                       "overridden": p.name in overrides, "kind": p.kind, "role": p.role,
                       "unit": p.unit, "source": p.source, "description": p.description})
    if spec is None:
        params = [{"name": k, "value": v} for k, v in res.params.items()]
    ref = getattr(spec.module, "REFERENCE", None) if spec else res.settings.get("reference")
    if isinstance(ref, str):         # a key of the registered references: its citation
        from .plugins import registry  # only then: the entry-point scan costs 0.03 s CPU

        ref = registry().references.get(ref, ref)
    return {
        "written_by": WRITER, "problem": res.name,
        "description": spec.description if spec else res.message,
        "reference": ref,
        "status": res.status,
        "message": res.message, "fast": fast, "seed": res.seed,
        "parameters": params, "overrides": dict(overrides), "settings": res.settings,
        "options": {k: (v.to_dict() if hasattr(v, "to_dict") else v)
                    for k, v in (res.data.get("options") or {}).items()},
        "conventions": res.conventions, "tolerances": res.tolerances,
        "checks": [c.to_dict() for c in res.checks],
        "tables": [t.name for t in res.tables], "figures": sorted(res.figures),
        "captions": {f: res.captions.get(f, "") for f in sorted(res.figures)},
        "headlines": problem_headlines(res.name) if spec else {},
        "timings_s": res.timings, "packages": package_versions(), "git": git_commit(),
        "machine": machine(), "command": argv,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def checks_table(res: ProblemResult) -> Table:
    """Every check of a result with its kind and outcome (passed, failed, n/a)."""
    t = Table("checks", f"Checks of {res.name}: method checks always apply; paper checks "
              "apply only where none of their inputs were overridden",
              [Column("check"), Column("kind"), Column("outcome"),
               Column("value", uniform=False), Column("reference", uniform=False),
               Column("tolerance", "", ".3g", uniform=False), Column("note")])
    for c in res.checks:
        note = c.note
        if c.overridden:
            note = "not applicable: overridden " + ", ".join(c.overridden)
        t.add(c.name, c.kind, c.outcome, _cell(c.value), _cell(c.reference), c.tolerance,
              note)
    return t


def _cell(v: Any) -> Any:
    """A check value as a table cell: numbers stay numbers, anything else is text."""
    v = plain(v)
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return str(v)


def write(res: ProblemResult, out: Path, spec: ProblemSpec | None, overrides: Mapping[str, Any],
          fast: bool, argv: list[str] | None = None, figures: bool = True) -> Path:
    """Write a problem result folder atomically (summary, tables, figures, manifest).

    ``summary.json`` and the tables hold only numbers that the parameters and the seed
    determine, so the same run gives the same bytes; wall times go to the manifest."""

    def fill(folder: Path) -> None:
        t = time.perf_counter()
        tables = list(res.tables) + ([checks_table(res)] if res.checks else [])
        write_tables(folder, tables, res.name)
        if figures and res.figures:
            from .plotting import save_figure, style  # plotting is imported only here

            for fname, build in res.figures.items():
                with style():
                    save_figure(build(), folder / fname)
        done = replace(res, timings={**res.timings, "write": time.perf_counter() - t})
        write_json(folder / "summary.json", {
            "problem": res.name, "status": res.status, "message": res.message,
            **res.summary,
            "checks": [{"name": c.name, "kind": c.kind, "outcome": c.outcome,
                        "overridden": list(c.overridden)} for c in res.checks]})
        man = manifest(done, spec, overrides, fast, argv)
        man["tables"] = [t.name for t in tables]
        man["files"] = sorted([p.name for p in folder.iterdir()] + ["manifest.json"])
        write_json(folder / "manifest.json", man)

    return atomic_folder(Path(out), fill)


def problem_values(parameters, params: Mapping[str, Any] | None, model
                   ) -> tuple[dict[str, Any], dict[str, float]]:
    """A problem's settings (its PARAMETERS' defaults with ``params``) and the validated
    values of ``model``'s parameters among them: the first two lines of every ``main``."""
    allv = {p.name: p.default for p in parameters} | dict(params or {})
    return allv, model.param_values({k: allv[k] for k in model.parameters.names})


def fast_values(fast_defaults: Mapping[str, Any], params: Mapping[str, Any] | None,
                fast: bool) -> dict[str, Any]:
    """Fast mode's values of the settings the user did not override.

    Fast mode shortens runs by replacing some defaults (``fast_defaults``); a value the
    user set explicitly is always honoured, so nothing the user typed is dropped."""
    if not fast:
        return {}
    return {k: v for k, v in fast_defaults.items() if k not in (params or {})}


def new_table(name: str, caption: str, columns, notes: str = "", key: int = 1) -> Table:
    """Shorthand used by the problem scripts (``key``: leading columns repeated when
    the LaTeX table is split for width)."""
    return Table(name, caption, columns, [], notes, key=key)


def inputs_phrase(params: Mapping[str, Any] | None, default: str,
                  names: tuple[str, ...] | None = None) -> str:
    """What a caption says the numbers are for: ``default`` (``"Table 1 values"``) when
    none of ``names`` (None: any parameter) is overridden, else the values as set.

    A caption must not claim the paper's values for a run with ``--set I1=0.0315``."""
    from .notation import math

    over = {k: v for k, v in (params or {}).items() if names is None or k in names}
    if not over:
        return default
    return ("with " + ", ".join(f"{math(k)} = {v:g}" if isinstance(v, (int, float))
                                else f"{math(k)} = {v}" for k, v in sorted(over.items()))
            + f"; otherwise {default}")


def standard_checks_message(checks: list[Check]) -> tuple[Status, str]:
    """Status and message from a list of checks (only the applicable ones count)."""
    failed = [c.name for c in checks if c.applicable and not c.passed]
    na = sum(not c.applicable for c in checks)
    names = sorted({n for c in checks if not c.applicable for n in c.overridden})
    extra = (f"; {na} check(s) not applicable (they depend on {', '.join(names)})"
             if na else "")
    if failed:
        return Status.CHECKS_FAILED, "failed checks: " + ", ".join(failed) + extra
    return Status.SUCCESS, f"all {len(checks) - na} applicable checks passed{extra}"
