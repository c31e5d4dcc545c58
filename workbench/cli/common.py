"""What the sub-commands share: the one-line-error parser, progress lines, the check
report and the default results folder."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..core import InputError, raise_if_interrupted

RESULTS = Path("results")


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one-line InputErrors (exit 2, no usage dump)."""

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
