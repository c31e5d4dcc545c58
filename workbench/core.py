"""Shared conventions: input errors, self-validating options and result objects.

Every public function of the workbench takes a problem (a model and parameter values),
sometimes a method, and a frozen ``Options`` dataclass, and it returns a ``Result``.
A failed solve is a *status* on the result (with the best iterate and a hint), never an
exception.  Bad *input* raises :class:`InputError` (a ``ValueError``), whose message names
the argument, the value received and what was expected; the CLI prints it as one line.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass, field
from typing import Any, Self

import numpy as np


class InputError(ValueError):
    """Bad user input: the message names the argument, its value and what is expected."""


def plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into plain Python objects."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return type(value)(plain(v) for v in value)
    return value


def show(value: Any) -> str:
    """How a value is quoted in a message: ``2.5``, ``'abc'``, never ``np.float64(2.5)``."""
    return repr(plain(value))


def bad(name: str, value: Any, expected: str) -> InputError:
    """Build the one-line error used everywhere for bad input."""
    return InputError(f"{name} = {show(value)} is invalid: expected {expected}")


def check_positive(name: str, value: float, strict: bool = True) -> float:
    """Return ``value`` as float if it is finite and positive (or non-negative)."""
    v = as_float(name, value)
    if (strict and v <= 0) or (not strict and v < 0):
        raise bad(name, value, "a number > 0" if strict else "a number >= 0")
    return v


def as_float(name: str, value: Any) -> float:
    """Convert to a finite float or raise :class:`InputError`."""
    if isinstance(value, bool):
        raise bad(name, value, "a finite number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise bad(name, value, "a finite number") from None
    if not math.isfinite(v):
        raise bad(name, value, "a finite number")
    return v


def check_int(name: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as int within ``[lo, hi]`` or raise :class:`InputError`."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise bad(name, value, "an integer")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = f"between {lo} and {hi}" if hi is not None else f">= {lo}"
        raise bad(name, value, f"an integer {rng}")
    return v


def check_choice(name: str, value: Any, choices: tuple[str, ...] | list[str]) -> str:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise bad(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


@dataclass(frozen=True)
class Options:
    """Base of all option sets: frozen, self-validating, copied with :meth:`replace`.

    Subclasses declare fields with documented defaults and implement ``validate`` to raise
    :class:`InputError` naming the bad field (``Options.field = value``).
    """

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:  # pragma: no cover - default: nothing to check
        """Check every field; raise :class:`InputError` on a bad value."""

    def _name(self, fld: str) -> str:
        return f"{type(self).__name__}.{fld}"

    def positive(self, *names: str, strict: bool = True) -> None:
        """Check that the named fields are positive numbers."""
        for n in names:
            check_positive(self._name(n), getattr(self, n), strict=strict)

    def integer(self, name: str, lo: int | None = None, hi: int | None = None) -> None:
        """Check that the named field is an integer within bounds."""
        check_int(self._name(name), getattr(self, name), lo, hi)

    def choice(self, name: str, choices: tuple[str, ...]) -> None:
        """Check that the named field is one of ``choices``."""
        check_choice(self._name(name), getattr(self, name), choices)

    def replace(self, **changes: Any) -> Self:
        """Return a validated copy with some fields changed."""
        for k in changes:
            if k not in {f.name for f in dataclasses.fields(self)}:
                raise bad(f"{type(self).__name__} field", k,
                          "one of " + ", ".join(f.name for f in dataclasses.fields(self)))
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON view of the options (for manifests)."""
        return {k: jsonable(v) for k, v in dataclasses.asdict(self).items()}


class Status(enum.StrEnum):
    """Every status a result can carry (one enumeration, as scipy's ``solve_bvp`` and
    diffrax's ``RESULTS``).  A member compares equal to its string (``"success"``);
    :attr:`meaning` says what it means.  ``Status.of(x)`` accepts a member or its string
    and refuses anything else.

    Two groups, told apart by :attr:`level`:

    * **solver level** (``"solver"``): the outcome of one solve, integration, branch or
      optimisation (``not_converged``, ``step_failed``, ``homoclinic``, ``zeno``, ...);
    * **run level** (``"run"``): the outcome of a whole run of a named problem, a
      ``workbench continue`` or a sweep (``checks_failed``, ``no_hopf_point``,
      ``branch_step_failed``, ``points_failed``, ...).  A run that ends because one of
      its branches did takes the ``branch_`` member of the branch's status
      (:meth:`for_run`), never a string built from it.

    ``success`` and ``time_limit`` belong to both (``"any"``).
    """

    meaning: str

    def __new__(cls, value: str, meaning: str) -> "Status":
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.meaning = meaning
        return obj

    SUCCESS = "success", "solved, and every applicable check passed"
    CHECKS_FAILED = "checks_failed", "solved, but an applicable check failed"
    NOT_CONVERGED = "not_converged", "the iteration did not converge (best iterate kept)"
    EQUILIBRIUM = "equilibrium", "an orbit solve converged to an equilibrium"
    START_FAILED = "start_failed", "a branch could not start (no first point)"
    STEP_FAILED = "step_failed", "a branch's corrector failed at the smallest step"
    MAX_STEPS = "max_steps", "a branch used its steps before the parameter bound"
    TIME_LIMIT = "time_limit", "a solver ran past its wall-clock limit"
    PERIOD_BLOWUP = "period_blowup", "cycles approach a homoclinic orbit (period grows)"
    HOMOCLINIC = "homoclinic", ("a cycle family ended at a homoclinic orbit (period without "
                                "bound, multipliers out of range): a legitimate end")
    HOPF_END = "hopf_end", ("a cycle family shrank to zero amplitude at another Hopf point: "
                            "a legitimate end")
    PD_END = "pd_end", ("a family of doubled cycles shrank onto the double cover of its "
                        "parent at another period doubling: a legitimate end")
    NOT_FIRST_RETURN = "not_first_return", "the shooting orbit is not the first return"
    PERIOD_RANGE = "period_range", "the return time left its allowed range"
    INTEGRATOR_FAILED = "integrator_failed", "the ODE integrator failed"
    SIMULATION_FAILED = "simulation_failed", "a closed-loop simulation failed"
    MAX_EVENTS = "max_events", "a hybrid simulation hit its event limit"
    ZENO = "zeno", "events accumulate (Zeno behaviour)"
    TERMINATED = "terminated", "a terminal event ended the simulation (later states NaN)"
    WRONG_DIRECTION = "wrong_direction", "the orbit crosses the section the other way"
    STRUCTURE_MISMATCH = "structure_mismatch", "the switching structure is not the assumed one"
    INVALID = "invalid", "the solution violates a constraint (e.g. a negative duration)"
    INACCURATE = "inaccurate", "the solver finished with reduced accuracy"
    INFEASIBLE = "infeasible", "the optimisation problem is infeasible"
    SOLVER_ERROR = "solver_error", "the solver stopped with an error"
    ERROR = "error", "a step failed (see the message)"
    NO_HOPF_POINT = "no_hopf_point", "the parameters leave no Hopf point in the range"
    NO_CYCLE = "no_cycle", "the parameters leave no limit cycle"
    NONSMOOTH_MODEL = "nonsmooth_model", "the model is not smooth where it must be"
    BAD_INTERVAL = "bad_interval", "the requested interval holds no solution"
    USER_POINTS_MISSING = "user_points_missing", "requested parameter values not reached"
    BRANCH_START_FAILED = "branch_start_failed", "a branch of the run could not start"
    BRANCH_STEP_FAILED = "branch_step_failed", "a branch of the run ended on a failed step"
    BRANCH_MAX_STEPS = "branch_max_steps", "a branch of the run used its steps"
    BRANCH_TIME_LIMIT = "branch_time_limit", "a branch of the run hit its time limit"
    BRANCH_PERIOD_BLOWUP = "branch_period_blowup", "a branch of the run went homoclinic"
    BRANCH_NOT_CONVERGED = "branch_not_converged", "a branch of the run did not converge"
    BRANCH_ENDED = "branch_ended", ("a branch of the run ended before its range for another "
                                    "reason (homoclinic orbit, another Hopf point, ...: see "
                                    "the message)")
    POINTS_FAILED = "points_failed", "points of a sweep failed (each is a row with its status)"

    def __repr__(self) -> str:
        return repr(self.value)

    @property
    def level(self) -> str:
        """``"solver"``, ``"run"`` or ``"any"`` (see the class docstring)."""
        if self in _ANY_LEVEL:
            return "any"
        return "run" if self in _RUN_LEVEL else "solver"

    def for_run(self) -> "Status":
        """The run-level status of a run that ends because a branch ended with this status:
        ``step_failed`` -> ``branch_step_failed``, ``time_limit`` ->
        ``branch_time_limit``, ...; a run-level status and ``success`` are returned as
        they are.  A solver-level status without a ``branch_`` member (``homoclinic``,
        ``hopf_end``, ...) gives ``branch_ended``: the message names the cause."""
        if self is Status.SUCCESS or self.level == "run":
            return self
        member = Status._value2member_map_.get("branch_" + self.value)
        return Status.BRANCH_ENDED if member is None else Status.of(member)

    @classmethod
    def of(cls, value: Any) -> "Status":
        member = cls._value2member_map_.get(value) if isinstance(value, str) else None
        if not isinstance(member, cls):
            raise ValueError(f"status {value!r} is not a workbench Status; one of "
                             + ", ".join(m.value for m in cls))
        return member


#: Statuses of a whole run (see :class:`Status`).
_RUN_LEVEL = frozenset({
    Status.CHECKS_FAILED, Status.NO_HOPF_POINT, Status.NO_CYCLE, Status.NONSMOOTH_MODEL,
    Status.BAD_INTERVAL, Status.USER_POINTS_MISSING, Status.BRANCH_START_FAILED,
    Status.BRANCH_STEP_FAILED, Status.BRANCH_MAX_STEPS, Status.BRANCH_TIME_LIMIT,
    Status.BRANCH_PERIOD_BLOWUP, Status.BRANCH_NOT_CONVERGED, Status.BRANCH_ENDED,
    Status.POINTS_FAILED})
#: Statuses of either level.
_ANY_LEVEL = frozenset({Status.SUCCESS, Status.TIME_LIMIT})


@dataclass(frozen=True, eq=False, kw_only=True)
class Result:
    """Base of all results: ``status`` (a :class:`Status`), ``message``, options.

    ``success`` is true only for status ``'success'``.  A failure keeps the best iterate
    in the subclass's data fields and says in ``message`` what failed and what to try.
    """

    status: Status
    message: str
    options: Options | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status.of(self.status))

    @property
    def success(self) -> bool:
        return self.status == Status.SUCCESS

    def _repr_html_(self) -> str:
        """A short HTML card for notebooks: the type, status, message and scalar fields."""
        from html import escape

        rows = "".join(
            f"<tr><td>{escape(f.name)}</td><td>{escape(show(getattr(self, f.name)))}</td></tr>"
            for f in dataclasses.fields(self)
            if f.repr and f.name not in ("status", "message")
            and isinstance(getattr(self, f.name), (int, float, str, bool, np.floating)))
        return (f"<p><b>{escape(type(self).__name__)}</b> {escape(str(self.status))}: "
                f"{escape(self.message)}</p>" + (f"<table>{rows}</table>" if rows else ""))


def jsonable(obj: Any) -> Any:
    """Convert numpy / dataclass / complex values into JSON-serialisable Python objects."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        if isinstance(obj, Options):
            return obj.to_dict()
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if f.repr}
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, complex):
        return [jsonable(obj.real), jsonable(obj.imag)]
    return obj


def complex_pairs(values: Any) -> list[list[float]]:
    """Complex numbers as ``[re, im]`` pairs (the JSON convention for eigenvalues)."""
    return [[float(np.real(v)), float(np.imag(v))] for v in np.atleast_1d(values)]


# ----------------------------------------------------------------------- interrupts
_INTERRUPTS: list[int] = []


def note_interrupt(signum: int) -> None:
    """Record that SIGINT/SIGTERM arrived (called by the CLI's signal handler).

    Native solvers (CasADi callbacks, IPOPT) may catch the ``KeyboardInterrupt`` that the
    handler raises and report a failed step instead; the record survives that, and
    :func:`raise_if_interrupted` stops the run before any result is written."""
    _INTERRUPTS.append(int(signum))


def raise_if_interrupted() -> None:
    """Raise ``KeyboardInterrupt`` if an interrupt was recorded (see :func:`note_interrupt`)."""
    if _INTERRUPTS:
        raise KeyboardInterrupt(f"signal {_INTERRUPTS[0]}")


def interrupt_signal() -> int | None:
    """The first recorded signal number, or None."""
    return _INTERRUPTS[0] if _INTERRUPTS else None
