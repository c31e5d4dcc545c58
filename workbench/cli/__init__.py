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

from ..blas import one_thread_environment

# Only the standard library above (workbench.blas imports nothing else): the console
# entry point (run) installs its signal handlers before the numerical stack is imported,
# so an early Ctrl-C is not a traceback.

# One BLAS thread for the command line's process and for what it starts (Dask workers,
# subprocesses: they inherit the environment), set before numpy is first imported; a
# count the caller set is kept.  The workbench's algebra is small, and OpenBLAS's helper
# threads only wait for a core: with its default threads a 5 x 5 expm took 1.05 ms of
# CPU and 17 us with one, the exact relay orbit of the linear plant 6.6 s and 0.03 s
# (workbench.blas.one_thread_environment, the tests' too; workbench.blas.single_threaded
# for the continuation inside a notebook, where the caller's process is not ours to
# configure).
one_thread_environment()


def build_parser() -> argparse.ArgumentParser:
    from . import data, models, problems, sweeps
    from .common import Parser

    ap = Parser(prog="workbench", description="iwp-workbench: named IWP problems, "
                "identification and continuation of any model")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in (problems, data, models, sweeps):
        module.add(sub)
    return ap


def _interrupted(args=None, since: int = 0) -> int:
    """The line and the exit status of an interrupted run: what is on disk decides.

    No results folder written yet: 130/143, "previous results left untouched".  The
    command's results folder already in place (the interrupt came during or after the
    swap): the status of those results (0 or 1) and a line that says they are in
    place.  ``solve all`` interrupted after some problems: 130/143 and the folders
    written.  ``since``: folders committed before this run (in-process calls) are not
    this run's."""
    from ..core import Status, interrupt_signal
    from ..report import committed

    sig = interrupt_signal() or signal.SIGINT
    name = "terminated" if sig == signal.SIGTERM else "interrupted"
    done = committed()[since:]
    if not done:
        print(f"workbench: {name} (previous results left untouched)", file=sys.stderr)
        return 128 + int(sig)
    several = getattr(args, "command", None) == "solve" and getattr(args, "name",
                                                                     None) == "all"
    if not several:
        folder, status = done[-1]
        print(f"workbench: {name} after the new results were written: {folder} holds "
              f"them (status {status})", file=sys.stderr)
        return 0 if status == Status.SUCCESS else 1
    print(f"workbench: {name}; new results written before it: "
          + ", ".join(str(f) for f, _ in done) + "; the others left untouched",
          file=sys.stderr)
    return 128 + int(sig)


def _on_signal(signum, frame) -> None:
    from ..core import interrupt_signal, note_interrupt

    # raise once: a second delivery (CasADi re-raises a pending SIGINT, or a second
    # Ctrl-C) while the first unwinds must not escape main's handlers
    first = interrupt_signal() is None
    note_interrupt(signum)
    if first:
        raise KeyboardInterrupt


def _reader_gone(stream) -> bool:
    """True if ``stream`` is a pipe whose reader closed before reading all we wrote
    (``workbench export | head -c 10``: the output fitted in the pipe, so no write
    failed).  Waits at most two seconds for the reader to drain the pipe or close."""
    import fcntl
    import select
    import stat
    import struct
    import termios
    import time

    try:
        fd = stream.fileno()
        if not stat.S_ISFIFO(os.fstat(fd).st_mode):
            return False
        poll = select.poll()
        poll.register(fd, select.POLLOUT)
        end = time.monotonic() + 2.0
        while True:
            if any(ev & select.POLLERR for _, ev in poll.poll(0)):
                left = struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD,
                                                      b"\0\0\0\0"))[0]
                return left > 0
            left = struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]
            if left == 0 or time.monotonic() > end:
                return False
            time.sleep(0.01)
    except (OSError, ValueError, AttributeError):
        return False


def main(argv: list[str] | None = None, _early: list[int] | None = None) -> int:
    """Run the CLI; returns the exit status.

    0 success, 1 a failed solve or failed checks (results written), 2 bad input,
    130/143 interrupted by SIGINT/SIGTERM (previous results left untouched; if the new
    results were already in place, their status 0 or 1 and a line saying so), 141 a
    closed output pipe, 3 an internal error (a bug: one line; WORKBENCH_TRACEBACK=1
    shows it).  ``_early`` holds signals :func:`run` recorded before the handlers were
    installed (during the imports)."""
    from ..core import InputError, interrupt_signal, note_interrupt, raise_if_interrupted
    from ..report import committed

    old: dict = {}
    since = len(committed())
    args = None
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, _on_signal)
        if _early:
            note_interrupt(_early[0])
            raise KeyboardInterrupt
        args = build_parser().parse_args(argv)
        code = int(args.func(args) or 0)
        sys.stdout.flush()           # a closed pipe shows here, inside the handlers
        if _reader_gone(sys.stdout):
            raise BrokenPipeError
        raise_if_interrupted()
        return code
    except InputError as e:
        print(f"workbench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted(args, since)
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as e:  # a bug, not bad input: one line unless asked for more
        if interrupt_signal() is not None:
            # the interrupt surfaced inside a native call as another error (CasADi:
            # "SystemError: ... returned a result with an exception set")
            return _interrupted(args, since)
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

    The signal handlers come first: a Ctrl-C while the numerical stack is imported is
    recorded (no traceback) and ends the run with 130 as soon as the imports are done.
    Once :func:`main` returned (its status line printed, the results safe), SIGINT and
    SIGTERM are ignored: a late delivery, or one that a native library re-raises from a
    destructor during interpreter shutdown, must not kill the exit with the signal.
    After an interrupt the process leaves at once (``os._exit``); otherwise by
    :func:`leave`, which skips only the interpreter's teardown of its modules."""
    early: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: early.append(signum))
    code = main(None, early)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    from ..core import interrupt_signal

    if interrupt_signal() is not None:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    leave(code)


def leave(code: int) -> None:
    """Exit with ``code`` without the interpreter's teardown of its modules.

    Everything a normal exit does for the outside world is done first: the Python and
    the C standard streams are flushed (a native solver's ``printf`` output included)
    and the ``atexit`` handlers run (logging, weakref finalizers such as temporary
    directories, numba's and matplotlib's).  What is skipped is the destruction of
    every module and object, which costs more CPU than many a run's analysis: 0.3 to
    0.8 s for a run that imported numba or matplotlib (benchmarks/README.md).  Where
    the fast way cannot promise the same (a non-daemon thread still running, a stream
    that cannot be flushed, no C library to flush), the normal ``sys.exit``."""
    import atexit
    import threading

    main_thread = threading.main_thread()
    if any(t.is_alive() and not t.daemon and t is not main_thread
           for t in threading.enumerate()):
        sys.exit(code)
    try:
        import ctypes

        fflush = ctypes.CDLL(None).fflush
        sys.stdout.flush()
        sys.stderr.flush()
        atexit._run_exitfuncs()   # what Py_Finalize runs first (CPython's atexit module)
        sys.stdout.flush()
        sys.stderr.flush()
        fflush(None)              # every C stdio stream
    except Exception:         # anything unusual: the normal exit decides
        sys.exit(code)
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
