"""What the sub-commands share: the one-line-error parser, progress lines, the check
report and the default results folder."""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from ..core import InputError, raise_if_interrupted

RESULTS = Path("results")


class _FullMatch:
    """A pattern whose ``match`` matches the whole string (argparse calls ``match``)."""

    def __init__(self, pattern: re.Pattern):
        self.pattern = pattern

    def match(self, text: str):
        return self.pattern.fullmatch(text)


#: One unsigned number in any notation Python's float() reads (``1``, ``.5``, ``1e-3``,
#: ``1E+06``, ``1_000``, ``inf``, ``nan``).
_UNSIGNED = (r"(?:(?:\d(?:_?\d)*(?:\.(?:\d(?:_?\d)*)?)?|\.\d(?:_?\d)*)"
             r"(?:[eE][+-]?\d(?:_?\d)*)?|inf(?:inity)?|nan)")
#: An argument that starts with ``-`` but is a value, not an option: a negative number,
#: or a list of numbers that starts with one (``-1e-3,0``, ``-1:1:5``).
NEGATIVE_VALUE = re.compile(rf"-{_UNSIGNED}(?:\s*[,:;]\s*[+-]?{_UNSIGNED})*",
                            re.IGNORECASE)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one-line InputErrors (exit 2, no usage dump).

    A value that starts with ``-`` is read as a value, not as an option, when it is a
    negative number in any notation or a list of numbers (:data:`NEGATIVE_VALUE`):
    ``--range -1e6 1e6``, ``--x0 -1e-3,0``.  (argparse's own test, its
    ``_negative_number_matcher``, knows only ``-1`` and ``-1.5``.)  No option of the
    workbench looks like a number, so none is shadowed."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse declares a re.Pattern here and only ever calls its .match
        self._negative_number_matcher = _FullMatch(NEGATIVE_VALUE)  # type: ignore[assignment]

    def error(self, message: str):
        raise InputError(message)


def progress(name: str, quiet: bool):
    """A progress callback printing ``[name  t s] message`` to stderr (unless quiet)."""
    t0 = time.perf_counter()

    def report(msg: str) -> None:
        raise_if_interrupted()   # an interrupt a native solver swallowed ends the run here
        if not quiet:
            print(f"[{printable(name)} {time.perf_counter() - t0:6.1f}s] {printable(msg)}",
                  file=sys.stderr, flush=True)

    return report


def printable(text) -> str:
    """``text`` on one line: newlines, NUL and other control characters escaped (a
    user's model name in a status line)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def report(res, folder: Path, note: str = "") -> None:
    """The checks and the one-line status of a written result (``note``: appended,
    e.g. how the folder's name was derived)."""
    for c in res.checks:
        mark = {"passed": "ok  ", "failed": "FAIL", "n/a": "n/a "}[c.outcome]
        extra = ""
        if c.outcome == "failed" and c.note:
            extra = f": {c.note}"
        elif c.outcome == "n/a":
            extra = f" (paper check; overridden: {', '.join(c.overridden)})"
        print(f"  [{mark}] {printable(c.name)}{printable(extra)}")
    print(f"{printable(res.name)}: {res.status} - {printable(res.message)} "
          f"({res.timings.get('total', 0):.1f} s) -> {printable(folder)}"
          + (f" ({printable(note)})" if note else ""))
