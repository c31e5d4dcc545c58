"""CasADi functions generated as C and compiled with the system's C compiler, cached on disk.

:func:`compiled` turns a ``casadi.Function`` into the same function loaded from a shared
library (``casadi.external``).  The C source is CasADi's ``CodeGenerator`` output; the
library is named by a hash of that source and the compiler flags, so a second process (a
test, a benchmark, a sweep worker) loads it without compiling again.  The cache is
``$IWP_CACHE/compiled`` (default ``~/.cache/iwp-workbench/compiled``); the workbench writes
only files it names there, each by an atomic rename.

Without a C compiler (``$CC``, else ``cc``, else ``gcc``) the function is returned as it
is, evaluated by CasADi's virtual machine, and :data:`FALLBACK` says why: to ``say`` when
given, else as one ``RuntimeWarning`` per process.  The numbers are the same, only slower.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

#: flags of every compiled function (-O2: -O3 gave no measurable gain on the OCP stages)
FLAGS = ("-O2", "-fPIC", "-shared")


def cache_dir() -> Path:
    """Where compiled libraries are kept (``$IWP_CACHE/compiled``)."""
    root = os.environ.get("IWP_CACHE") or Path.home() / ".cache" / "iwp-workbench"
    return Path(root) / "compiled"


def compiler() -> str | None:
    """Return the C compiler, or None when there is none.

    ``$CC`` if set (an empty value disables compilation), else ``cc`` or ``gcc`` on the
    PATH.
    """
    cc = os.environ.get("CC")
    if cc is not None:
        return shutil.which(cc) if cc else None
    return shutil.which("cc") or shutil.which("gcc")


@dataclass(frozen=True)
class Compiled:
    """What :func:`compiled` did.

    The function to call, whether it is compiled C, the library's path and a one-line
    message (the reason when it fell back).
    """

    function: ca.Function
    is_compiled: bool
    library: str
    message: str


#: message of the fallback without a C compiler
FALLBACK = ("no C compiler found (set CC, or install gcc): CasADi's virtual machine "
            "evaluates {name} instead (same numbers, slower)")

_LOADED: dict[str, Compiled] = {}


def compiled(fn: ca.Function, *, say=None, extra: str = "") -> Compiled:
    """``fn`` generated as C, compiled and loaded, or ``fn`` itself without a compiler.

    Parameters
    ----------
    fn : casadi.Function
        Any function CasADi can generate code for (SX, MX of SX calls, ``map``,
        ``mapaccum``).
    say : callable, optional
        Receives the fallback message.
    extra : str
        More C code compiled into the same library (see :class:`Loop`).

    Returns
    -------
    Compiled
    """
    src = _source(fn) + extra
    key = hashlib.sha256((src + " ".join(FLAGS)).encode()).hexdigest()[:20]
    cc = compiler()
    if cc is None:
        out = Compiled(fn, False, "", FALLBACK.format(name=repr(fn.name())))
        _tell(out.message, say, "no compiler")
        return out
    if key in _LOADED:
        return _LOADED[key]
    lib = _library(f"{fn.name()}_{key}.so", say)
    if not lib.exists():
        with tempfile.TemporaryDirectory(dir=lib.parent, prefix=".build-") as d:
            c = Path(d) / f"{fn.name()}.c"
            c.write_text(src)
            tmp = Path(d) / "lib.so"
            r = subprocess.run([cc, *FLAGS, str(c), "-o", str(tmp), "-lm"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                out = Compiled(fn, False, "", f"{cc} failed on {fn.name()!r} "
                               f"({r.stderr.strip().splitlines()[-1:]}); CasADi's virtual "
                               "machine evaluates it instead")
                _tell(out.message, say, "compiler failed")
                return out
            os.replace(tmp, lib)
    out = Compiled(ca.external(fn.name(), str(lib)), True, str(lib),
                   f"{fn.name()} compiled by {Path(cc).name} ({' '.join(FLAGS[:1])})")
    _LOADED[key] = out
    return out


def _library(name: str, say) -> Path:
    """Return where the library ``name`` is kept.

    The cache, or the system's temporary folder when the cache cannot be written (said).
    """
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.access(folder, os.W_OK):
            return folder / name
        reason = "permission denied"
    except OSError as e:
        reason = e.strerror or str(e)
    _tell(f"compile cache {folder} not writable ({reason}); set IWP_CACHE to a writable "
          "folder (building in the system's temporary folder)", say, "cache")
    folder = Path(tempfile.gettempdir()) / "iwp-workbench-compiled"
    folder.mkdir(parents=True, exist_ok=True)
    return folder / name


_WARNED: set[str] = set()


def _tell(message: str, say, kind: str) -> None:
    """Pass the fallback's message to ``say``, else warn once per ``kind`` per process."""
    if say:
        say(message)
        return
    if kind not in _WARNED:
        import warnings

        _WARNED.add(kind)
        warnings.warn(message, RuntimeWarning, stacklevel=3)


def _source(fn: ca.Function) -> str:
    cg = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
    cg.add(fn)
    return cg.dump()


_LOOP_C = """
CASADI_SYMBOL_EXPORT long {name}_loop(const casadi_real* x0, const casadi_real* U,
    const casadi_real* p, const casadi_real* hs, long n, casadi_real* X) {{
  const casadi_real* arg[{sz_arg}]; casadi_real* res[{sz_res}];
  casadi_int iw[{sz_iw}]; casadi_real w[{sz_w}];
  const casadi_real* xp = x0;
  long k; int i;
  for (k = 0; k < n; ++k) {{
    arg[0] = xp; arg[1] = U + {nu} * k; arg[2] = p; arg[3] = hs + k; res[0] = X + {nx} * k;
    if ({name}(arg, res, iw, w, 0)) return k;
    for (i = 0; i < {nx}; ++i) if (!isfinite(X[{nx} * k + i])) return k;
    xp = X + {nx} * k;
  }}
  return n;
}}
"""


class Loop:
    """A one-step map ``step(x, u, p, h) -> x+`` iterated over a grid in compiled C.

    ``loop(x0, U, p, hs)`` returns the states after each step, (n, nx), and the number of
    steps taken before a non-finite state (n when none).  Without a C compiler the same
    iteration runs as CasADi's ``mapaccum`` (``is_compiled`` False, ``message`` why).
    A C loop, not a compiled ``mapaccum``: CasADi's code generator unrolls ``mapaccum``,
    which for the 250 000 steps of a 500 s run is 0.8 GB of C.
    """

    def __init__(self, step: ca.Function, *, say=None):
        import ctypes

        self.step = step
        self.nx, self.nu = step.nnz_in(0), step.nnz_in(1)
        extra = _LOOP_C.format(name=step.name(), nx=self.nx, nu=self.nu,
                               sz_arg=step.sz_arg(), sz_res=step.sz_res(),
                               sz_iw=max(1, step.sz_iw()), sz_w=max(1, step.sz_w()))
        c = compiled(step, say=say, extra=extra)
        self.is_compiled, self.message = c.is_compiled, c.message
        self._fn = None
        if c.is_compiled:
            lib = ctypes.CDLL(c.library)
            fn = getattr(lib, f"{step.name()}_loop")
            fn.restype = ctypes.c_long
            fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_long, ctypes.c_void_p]
            self._fn = fn

    def __call__(self, x0, U, p, hs):
        """Iterate from ``x0`` with inputs ``U`` (n, nu), parameters ``p`` and steps ``hs``."""
        import numpy as np

        x0 = np.ascontiguousarray(x0, dtype=float)
        hs = np.ascontiguousarray(hs, dtype=float).ravel()
        n = hs.size
        U = np.ascontiguousarray(np.reshape(U, (n, self.nu)), dtype=float)
        p = np.ascontiguousarray(p, dtype=float).ravel()
        if self._fn is None:
            X = np.array(self.step.mapaccum(n)(x0, U.T, np.repeat(p[:, None], n, 1),
                                               hs[None, :])).T
            bad_rows = np.nonzero(~np.all(np.isfinite(X), axis=1))[0]
            return X, int(bad_rows[0]) if bad_rows.size else n
        X = np.empty((n, self.nx))
        k = self._fn(x0.ctypes.data, U.ctypes.data, p.ctypes.data, hs.ctypes.data, n,
                     X.ctypes.data)
        return X, int(k)
