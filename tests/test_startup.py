"""The start-up shortcuts give what the slow ways give (speed itself is measured in
benchmarks/bench_startup.py)."""

import importlib.metadata as md
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from workbench import report

ROOT = Path(__file__).resolve().parent.parent


def test_package_versions_are_importlib_metadata_s():
    """The dist-info reading of report.package_versions against importlib.metadata."""
    got = report.package_versions()
    assert got.pop("python") == ".".join(map(str, sys.version_info[:3]))
    assert "iwp-workbench" in got
    for pkg, v in got.items():
        try:
            ref = md.version(pkg)
        except md.PackageNotFoundError:
            ref = "not installed"
        assert v == ref, pkg


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_git_commit_is_rev_parse_and_status():
    """The one-call git_commit against ``git rev-parse HEAD`` and ``git status``."""
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True)
    if head.returncode != 0:
        pytest.skip("not a git checkout")
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                            ":/", ":(top,exclude)results"], cwd=ROOT, capture_output=True,
                           text=True)
    got = report.git_commit(ROOT)
    assert got == {"commit": head.stdout.strip(), "dirty": bool(dirty.stdout.strip())}


def test_git_commit_outside_a_checkout(tmp_path):
    assert report.git_commit(tmp_path)["commit"] is None


def test_an_equilibrium_run_imports_no_scipy_and_no_numba(tmp_path):
    """``workbench continue --no-figures`` on a model with equilibria only: scipy
    (about 0.5 s of imports), numba and matplotlib are never loaded."""
    code = (
        "import sys, runpy\n"
        f"sys.argv = ['workbench', 'continue', {str(ROOT / 'examples/zoo/pp2.py')!r}, "
        "'--param', 'p1', '--range', '0.1', '1.0', '--x0=0,0', '--out', "
        f"{str(tmp_path / 'out')!r}, '--quiet', '--no-figures']\n"
        "try:\n    runpy.run_module('workbench', run_name='__main__')\n"
        "except SystemExit as e:\n    code = e.code\n"
        "print(code, sorted({m.split('.')[0] for m in sys.modules} & "
        "{'scipy', 'numba', 'matplotlib'}))\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[-2] == "0 []"
    assert (tmp_path / "out" / "manifest.json").exists()


def test_the_algebra_is_chosen_by_the_system_alone():
    """Kernels or numpy algebra by the system's size (collocation.KERNEL_SIZE), never by
    what the process computed before (the same digits alone or in solve all)."""
    from workbench import collocation as C

    if not C._compiled_available():
        pytest.skip("numba not installed")
    before = [C._use_kernels(s) for s in (1.0, 1e3, 1e6)]
    C._kernels()                                   # numba loaded: nothing changes
    assert [C._use_kernels(s) for s in (1.0, 1e3, 1e6)] == before
    assert before == [s >= C.KERNEL_SIZE for s in (1.0, 1e3, 1e6)]
