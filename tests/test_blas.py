"""workbench.blas.single_threaded: one OpenBLAS thread inside, the old count after."""

import numpy as np
import pytest
import scipy.linalg  # noqa: F401 (loads scipy's own OpenBLAS too)

from workbench import blas


def _counts():
    return [fg() for _fs, fg in blas._controls()]


pytestmark = pytest.mark.skipif(not blas._controls(), reason="no OpenBLAS thread API")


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
