"""Compiled CasADi functions: the same numbers as CasADi's VM, a cache by source, a loop
driver, and a clear fallback without a C compiler."""

import casadi as ca
import numpy as np
import pytest

from workbench import compiled as C


def _fn(name="wb_test_f"):
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p", 2)
    return ca.Function(name, [x, p], [ca.vertcat(ca.sin(x[0]) * p[0], x[1] * x[2] + p[1],
                                                 ca.exp(-x[2])), ca.sumsqr(x)])


def test_compiled_function_equals_the_virtual_machine(tmp_path, monkeypatch):
    monkeypatch.setenv("IWP_CACHE", str(tmp_path))
    if C.compiler() is None:
        pytest.skip("no C compiler on this machine (the fallback is tested below)")
    f = _fn()
    c = C.compiled(f)
    assert c.is_compiled and c.library.startswith(str(tmp_path))
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, p = rng.normal(size=3), rng.normal(size=2)
        for a, b in zip(c.function(x, p), f(x, p), strict=True):
            np.testing.assert_allclose(np.array(a), np.array(b), rtol=1e-15, atol=1e-15)
    # the cache: a second request loads the same library; nothing else is written there
    assert C.compiled(f).library == c.library
    assert sorted(p.name for p in (tmp_path / "compiled").iterdir()) == [
        c.library.rsplit("/", 1)[1]]


def test_without_a_compiler_the_function_falls_back_with_a_message(monkeypatch, tmp_path):
    monkeypatch.setenv("IWP_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "")
    said = []
    c = C.compiled(_fn("wb_test_g"), say=said.append)
    assert not c.is_compiled and said == [c.message]
    assert "no C compiler found" in c.message and "'wb_test_g'" in c.message
    assert not (tmp_path / "compiled").exists()
    np.testing.assert_allclose(np.array(c.function([1, 2, 3], [4, 5])[1]), 14.0)


def test_a_failing_compiler_falls_back(monkeypatch, tmp_path):
    monkeypatch.setenv("IWP_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "false")            # exits 1: a compiler that fails
    monkeypatch.setattr(C, "_WARNED", set())
    with pytest.warns(RuntimeWarning, match="false failed on 'wb_test_h'"):
        c = C.compiled(_fn("wb_test_h"))
    assert not c.is_compiled and "failed" in c.message
    assert [p for p in (tmp_path / "compiled").iterdir() if not p.name.startswith(".")] == []


def test_loop_iterates_the_step_and_stops_at_a_non_finite_state(tmp_path, monkeypatch):
    monkeypatch.setenv("IWP_CACHE", str(tmp_path))
    x, u, p, h = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p"), ca.SX.sym("h")
    step = ca.Function("wb_test_step", [x, u, p, h],
                       [ca.vertcat(x[0] + h * x[1], p * x[1] + u)])
    loop = C.Loop(step)
    assert loop.is_compiled == (C.compiler() is not None)
    U, hs = np.arange(6.0), np.full(6, 0.5)
    X, k = loop([1.0, 2.0], U, [1.5], hs)
    ref = np.array(step.mapaccum(6)([1.0, 2.0], U[None, :], 1.5, hs[None, :])).T
    assert k == 6
    np.testing.assert_allclose(X, ref, rtol=1e-15)
    _, k = loop([1.0, np.inf], U, [1.5], hs)
    assert k == 0


def test_the_fallback_warns_once_without_a_receiver(monkeypatch, tmp_path):
    monkeypatch.setenv("IWP_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "")
    monkeypatch.setattr(C, "_WARNED", set())
    with pytest.warns(RuntimeWarning, match="no C compiler found"):
        C.compiled(_fn("wb_test_w1"))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        C.compiled(_fn("wb_test_w2"))            # the same reason: said once already


def test_an_unwritable_cache_builds_in_the_temporary_folder(monkeypatch, tmp_path):
    if C.compiler() is None:
        pytest.skip("no C compiler on this machine")
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")       # the cache cannot be made under a file
    monkeypatch.setenv("IWP_CACHE", str(blocker / "cache"))
    said = []
    c = C.compiled(_fn("wb_test_ro"), say=said.append)
    assert len(said) == 1 and "not writable" in said[0] and "IWP_CACHE" in said[0]
    assert c.is_compiled and "iwp-workbench-compiled" in c.library
    assert blocker.read_text() == "not a folder"
