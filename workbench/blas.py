"""One BLAS thread while the workbench computes.

The workbench's linear algebra is small: vectors of up to 10^5 entries, dense blocks of
a few dozen rows.  OpenBLAS (numpy's and scipy's copies) splits a dot product or a
matrix-vector product of more than about 10^4 entries over threads, and on a busy
machine (or with Dask workers, or any other process wanting the cores) every such call
waits for its helper threads to be scheduled: a 2 x 10^4 dot product measured 2.9 ms
with two threads on a shared 2-core machine and 33 us with one (benchmarks/README.md).
A cycle branch on a fine mesh does thousands of them.

:func:`single_threaded` (a context manager and decorator) sets every OpenBLAS library
loaded in the process to one thread and restores the previous count on exit; nested
uses cost nothing.  Where no OpenBLAS with a thread-count API is loaded (another BLAS,
another platform), it does nothing.  The continuation driver
(:func:`workbench.continuation.continue_branch`) and the collocation Newton
(:meth:`workbench.collocation.Collocation.newton`) run inside it.

:func:`one_thread_environment` asks for one thread through the environment instead
(:data:`THREAD_VARIABLES`), which the BLAS libraries read when they load: for a whole
process and what it starts (Dask workers, subprocesses inherit the environment), called
before numpy is first imported.  The command line (:mod:`workbench.cli`) and the tests
(``tests/conftest.py``) call it; this module and the package's ``__init__`` import no
numpy, so that importing it comes first.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import os
import sys
import threading
from contextlib import contextmanager

#: (setter, getter) symbol names of OpenBLAS builds: the scipy-openblas wheels (64-bit
#: and 32-bit integer interfaces) and plain OpenBLAS.
_SYMBOLS = (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
            ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
            ("openblas_set_num_threads64_", "openblas_get_num_threads64_"),
            ("openblas_set_num_threads", "openblas_get_num_threads"))

#: The environment variables of the thread counts of OpenBLAS, OpenMP and MKL.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_thread_environment() -> dict[str, str]:
    """Ask for one BLAS thread through the environment, keeping a count the caller set.

    Each of :data:`THREAD_VARIABLES` unset in ``os.environ`` is set to ``"1"``.  A BLAS
    reads them when it is loaded, so this takes effect in the process only when called
    before numpy (and scipy) are first imported; the processes it starts inherit them
    in any case.  Inside a process that has loaded numpy already (a notebook), use
    :func:`single_threaded`.

    Returns
    -------
    dict of str to str
        The values of :data:`THREAD_VARIABLES` now in force.
    """
    for var in THREAD_VARIABLES:
        os.environ.setdefault(var, "1")
    return {var: os.environ[var] for var in THREAD_VARIABLES}


_lock = threading.Lock()
_depth = 0
_saved: list = []
_seen: dict[str, tuple | None] = {}
_cache: tuple[int, list] = (-1, [])


def _paths() -> set[str]:
    """Return the OpenBLAS shared libraries mapped into this process."""
    try:
        with open("/proc/self/maps") as f:
            return {ln.split(None, 5)[-1].strip() for ln in f
                    if "openblas" in ln.lower() and ".so" in ln}
    except OSError:         # not Linux: the wheels' bundled copies, where loaded
        out = set()
        for mod in ("numpy", "scipy"):
            file = getattr(sys.modules.get(mod), "__file__", None)
            if file:
                root = os.path.dirname(os.path.dirname(file))
                out |= set(glob.glob(os.path.join(root, f"{mod}.libs", "*openblas*")))
                out |= set(glob.glob(os.path.join(root, f"{mod}", ".dylibs", "*openblas*")))
        return out


def _controls() -> list[tuple]:
    """Return (set, get) ctypes functions of every loaded OpenBLAS.

    Each file is looked up once; the process's libraries are listed again only after
    new imports.
    """
    global _cache
    if _cache[0] == len(sys.modules):
        return _cache[1]
    out = []
    for path in _paths():
        if path not in _seen:
            _seen[path] = None
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for s, g in _SYMBOLS:
                try:
                    fs, fg = getattr(lib, s), getattr(lib, g)
                except AttributeError:
                    continue
                fs.argtypes, fs.restype, fg.restype = [ctypes.c_int], None, ctypes.c_int
                _seen[path] = (fs, fg)
                break
        found = _seen[path]
        if found is not None:
            out.append(found)
    _cache = (len(sys.modules), out)
    return out


@contextmanager
def _limit():
    global _depth, _saved
    with _lock:
        _depth += 1
        if _depth == 1:
            _saved = []
            for fs, fg in _controls():
                n = fg()
                if n > 1:
                    fs(1)
                    _saved.append((fs, n))
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                for fs, n in _saved:
                    fs(n)
                _saved = []


def single_threaded(fn=None):
    """One BLAS thread inside the block, or for the calls of the decorated function.

    ``with single_threaded(): ...`` or ``@single_threaded``; the previous thread counts
    are restored when the outermost block ends.  OpenBLAS libraries loaded inside the
    block (scipy's, on its first import) keep their own count until the next block.
    """
    if fn is None:
        return _limit()

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with _limit():
            return fn(*args, **kwargs)

    return wrapper
