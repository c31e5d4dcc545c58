"""Command-line interface: a thin layer over :mod:`workbench.problem` and friends.

    workbench list
    workbench solve NAME|all [--set name=value ...] [--out DIR] [--fast] [--seed N]
    workbench show NAME [--results DIR]
    workbench export NAME --format latex|markdown|csv [--table T] [--out FILE]
    workbench compare tracking [--controllers ...] [--scenarios ...]
    workbench identify FILE.csv [--validate FILE.csv ...]
    workbench continue MODEL.py --param NAME --range LO HI [--x0 ...] [--set ...]
    workbench sweep NAME [--grid p=LO:HI:N ...] [--samples N --seed S] [--resume] ...

The commands live by concept: :mod:`.problems` (the named problems), :mod:`.data`
(identification from measured files), :mod:`.models` (a user's model file);
:mod:`.common` has what they share.

Bad input prints one line ``workbench: error: ...`` and exits with status 2.  A problem
whose solve or checks fail still writes its results and exits with status 1.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from ..core import InputError, interrupt_signal, note_interrupt, raise_if_interrupted
from . import data, models, problems, sweeps
from .common import Parser


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="workbench", description="iwp-workbench: named IWP problems, "
                "identification and continuation of any model")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in (problems, data, models, sweeps):
        module.add(sub)
    return ap


def _interrupted() -> int:
    sig = interrupt_signal() or signal.SIGINT
    name = "terminated" if sig == signal.SIGTERM else "interrupted"
    print(f"workbench: {name} (previous results left untouched)", file=sys.stderr)
    return 128 + int(sig)


def _on_signal(signum, frame) -> None:
    # raise once: a second delivery (CasADi re-raises a pending SIGINT, or a second
    # Ctrl-C) while the first unwinds must not escape main's handlers
    first = interrupt_signal() is None
    note_interrupt(signum)
    if first:
        raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status.

    0 success, 1 a failed solve or failed checks (results written), 2 bad input,
    130/143 interrupted by SIGINT/SIGTERM (previous results left untouched), 141 a closed
    output pipe, 3 an internal error (a bug: one line; WORKBENCH_TRACEBACK=1 shows it)."""
    old = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        args = build_parser().parse_args(argv)
        code = int(args.func(args) or 0)
        sys.stdout.flush()           # a closed pipe shows here, inside the handlers
        raise_if_interrupted()
        return code
    except InputError as e:
        print(f"workbench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as e:  # a bug, not bad input: one line unless asked for more
        if interrupt_signal() is not None:
            # the interrupt surfaced inside a native call as another error (CasADi:
            # "SystemError: ... returned a result with an exception set")
            return _interrupted()
        if os.environ.get("WORKBENCH_TRACEBACK"):
            raise
        print(f"workbench: internal error: {type(e).__name__}: {e} (a bug; rerun with "
              "WORKBENCH_TRACEBACK=1 for the traceback)", file=sys.stderr)
        return 3
    finally:
        if interrupt_signal() is None:   # after an interrupt keep ours: a late second
            for sig, h in old.items():   # delivery must not kill the exit with a signal
                signal.signal(sig, h)


def run() -> None:
    """The console entry point: :func:`main`, then exit with its status.

    After an interrupt the process blocks SIGINT/SIGTERM and leaves at once
    (``os._exit``): a late second delivery, or one that a native library re-raises from
    a destructor during interpreter shutdown, would otherwise kill the exit with the
    signal (status -2) after the results were already safe."""
    code = main()
    if interrupt_signal() is not None:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
