"""workbench.blas.single_threaded: one OpenBLAS thread inside, the old count after;
one_thread_environment: one thread for a whole process, set before numpy loads."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg  # noqa: F401 (loads scipy's own OpenBLAS too)

from workbench import blas


def _counts():
    return [fg() for _fs, fg in blas._controls()]


needs_openblas = pytest.mark.skipif(not blas._controls(), reason="no OpenBLAS thread API")
ROOT = Path(__file__).resolve().parent.parent


@needs_openblas
def test_one_thread_inside_restored_after():
    fs = [f for f, _g in blas._controls()]
    original = _counts()
    try:
        for f in fs:
            f(2)
        before = _counts()
        # a library built for one thread keeps 1 (seen on a fresh install: a third
        # OpenBLAS loaded by a dependency); the test needs one that took the 2
        if 2 not in before:
            pytest.skip("no loaded OpenBLAS accepts two threads here")
        with blas.single_threaded():
            assert _counts() == [1] * len(fs)
            with blas.single_threaded():            # nested: still one, nothing restored
                assert _counts() == [1] * len(fs)
            assert _counts() == [1] * len(fs)
        assert _counts() == before
    finally:
        for f, n in zip(fs, original, strict=True):
            f(n)


@needs_openblas
def test_decorator_keeps_the_result_and_restores_on_error():
    @blas.single_threaded
    def dot(a, b):
        assert _counts() == [1] * len(_counts())
        return float(a @ b)

    a = np.arange(30000.0)
    assert dot(a, a) == float(np.sum(a * a))

    @blas.single_threaded
    def fails():
        raise RuntimeError("boom")

    before = _counts()
    with pytest.raises(RuntimeError):
        fails()
    assert _counts() == before


_FRESH = """
import json, os, sys
import {module}
first = "numpy" in sys.modules          # numpy loaded by the import: too late for BLAS
{call}
import numpy, scipy.linalg
from workbench import blas
print(json.dumps({{"numpy_first": first, "counts": [fg() for _s, fg in blas._controls()],
                  "env": {{v: os.environ.get(v) for v in blas.THREAD_VARIABLES}}}}))
"""


def _fresh(module: str, call: str = "", **env: str) -> dict:
    """Import ``module`` in a fresh interpreter whose environment has none of the thread
    variables but ``env``, then numpy and scipy: what loaded first, the OpenBLAS thread
    counts and the variables."""
    base = {k: v for k, v in os.environ.items() if k not in blas.THREAD_VARIABLES}
    r = subprocess.run([sys.executable, "-c", _FRESH.format(module=module, call=call)],
                       capture_output=True, text=True, cwd=ROOT, timeout=120,
                       env=dict(base, PYTHONPATH=str(ROOT), **env))
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def test_the_command_line_sets_one_thread_before_numpy_loads():
    """Importing the CLI (as ``workbench`` and ``python -m workbench`` do) sets the three
    variables without importing numpy, and every OpenBLAS numpy and scipy load then
    runs one thread; ``workbench.blas`` and the package import no numpy either."""
    got = _fresh("workbench.cli")
    assert got["numpy_first"] is False
    assert got["env"] == dict.fromkeys(blas.THREAD_VARIABLES, "1")
    if blas._controls():
        assert set(got["counts"]) == {1}, got
    got = _fresh("workbench.blas", "workbench.blas.one_thread_environment()")
    assert got["numpy_first"] is False and set(got["counts"]) <= {1}
    # the reference: without the call, OpenBLAS takes a thread per core (when there are
    # two or more and it has a thread API), so the counts above are the variables' doing
    plain = _fresh("workbench")
    assert plain["numpy_first"] is False and plain["env"] == dict.fromkeys(
        blas.THREAD_VARIABLES)
    if (os.cpu_count() or 1) > 1 and plain["counts"]:
        assert max(plain["counts"]) > 1, plain


def test_a_count_the_caller_set_is_kept():
    got = _fresh("workbench.cli", OPENBLAS_NUM_THREADS="2")
    assert got["env"] == {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "1",
                          "MKL_NUM_THREADS": "1"}
