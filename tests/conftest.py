"""Shared fixtures: close figures after each test, run CLI commands in a subprocess, and
one gritli-hopf results folder solved once per session (copied by the tests that change
it).

One BLAS thread per test process (and per xdist worker and CLI subprocess, which inherit
the environment), set here before numpy is first imported.  The workbench's own
continuation runs single-threaded anyway (:mod:`workbench.blas`), but the tests call
numpy and scipy outside it too: on the shared 2-core machine a 5 x 5 ``scipy.linalg.expm``
took 1.05 ms of CPU with OpenBLAS's default threads and 17 us with one (the relay orbit
of tests/test_relay.py: 6.6 s -> 0.03 s of CPU), the helper threads spinning while they
wait for a core.  A count set by the caller is kept.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from workbench.blas import one_thread_environment

one_thread_environment()        # before numpy's first import (module notes)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(autouse=True)
def mplcleanup():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


def run_cli(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "workbench", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, env=env, timeout=600)


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture(scope="session")
def hopf_results(tmp_path_factory):
    """gritli-hopf solved once in fast mode by the CLI in a subprocess, for every test
    that only reads a problem's results folder (copy it with :func:`copy_results` before
    writing into it)."""
    out = tmp_path_factory.mktemp("shared") / "gritli-hopf"
    r = run_cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out


def copy_results(src, dst):
    """A private copy of a shared results folder (manifest and all)."""
    shutil.copytree(src, dst)
    return dst


def pytest_collection_modifyitems(config, items):
    """The ``e2e`` tests first (a stable sort: the order within each group is kept).  On
    the README's two xdist workers the long runs (whole problems, CLI runs, zoo models)
    then start at once and the short unit tests fill in behind them, instead of a long
    test starting last and holding up the end of the run."""
    items.sort(key=lambda item: item.get_closest_marker("e2e") is None)
