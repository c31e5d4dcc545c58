"""The start-up shortcuts give what the slow ways give (speed itself is measured in
benchmarks/bench_startup.py)."""

import ast
import importlib.metadata as md
import os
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


def _continue_imports(tmp_path, model: str, *args: str) -> tuple[int, list[str]]:
    """Exit status of ``workbench continue MODEL ARGS`` in a fresh interpreter and the
    heavy modules it imported (looked at from an atexit handler: the command leaves by
    :func:`workbench.cli.leave`, after the handlers)."""
    heavy = ["scipy", "scipy.optimize", "numba", "matplotlib", "matplotlib.pyplot"]
    code = (
        "import atexit, runpy, sys\n"
        f"sys.argv = ['workbench', 'continue', {str(ROOT / model)!r}, *{list(args)!r}, "
        f"'--out', {str(tmp_path / 'out')!r}, '--quiet']\n"
        f"atexit.register(lambda: print('IMPORTED', sorted(set({heavy!r}) & "
        "set(sys.modules))))\n"
        "runpy.run_module('workbench', run_name='__main__')\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("IMPORTED ")]
    assert line, r.stderr
    assert (tmp_path / "out" / "manifest.json").exists()
    return r.returncode, ast.literal_eval(line[0][len("IMPORTED "):])


PP2 = ("examples/zoo/pp2.py", "--param", "p1", "--range", "0.1", "1.0", "--x0=0,0")


def test_an_equilibrium_run_imports_no_scipy_and_no_numba(tmp_path):
    """``workbench continue --no-figures`` on a model with equilibria only: scipy
    (about 0.5 s of imports), numba and matplotlib are never loaded."""
    assert _continue_imports(tmp_path, *PP2, "--no-figures") == (0, [])


def test_figures_of_an_equilibrium_run_need_matplotlib_alone(tmp_path):
    """With figures: matplotlib without pyplot (the figures are bare Figure objects),
    and still no scipy nor numba; both files of the diagram are written."""
    assert _continue_imports(tmp_path, *PP2) == (0, ["matplotlib"])
    assert {p.name for p in (tmp_path / "out").glob("bifurcation_diagram.*")} == {
        "bifurcation_diagram.pdf", "bifurcation_diagram.png"}


def test_a_cycle_run_without_figures_imports_no_matplotlib(tmp_path):
    """Cycles from a Hopf point (the collocation kernels: numba where installed, else
    scipy.sparse) with ``--no-figures``: no matplotlib, no scipy.optimize."""
    code, imported = _continue_imports(tmp_path, "examples/bautin.py", "--param", "mu",
                                       "--range", "-0.5", "0.5", "--x0=0,0", "--no-figures")
    assert code == 0
    assert not {"matplotlib", "matplotlib.pyplot", "scipy.optimize"} & set(imported)


LEAVE = """
import atexit, ctypes, sys, threading, time
from workbench.cli import leave
atexit.register(lambda: print("atexit handler ran"))
sys.stdout.write("python buffer, ")
ctypes.CDLL(None).printf(b"C stdio buffer, ")
if sys.argv[1] == "thread":
    def late():
        time.sleep(0.3)
        print("thread finished", flush=True)
    threading.Thread(target=late).start()
leave(int(sys.argv[2]))
"""


@pytest.mark.parametrize("case", ["plain", "thread"])
def test_leave_exits_as_a_normal_exit_does(case):
    """:func:`workbench.cli.leave` skips only the interpreter's teardown: into a pipe
    (fully buffered) the Python and the C stdio buffers arrive, the atexit handlers run,
    the status is kept, and a running non-daemon thread is waited for."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # buffered
    r = subprocess.run([sys.executable, "-c", LEAVE, case, "3"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 3, r.stderr
    assert "python buffer, " in r.stdout and "C stdio buffer, " in r.stdout
    assert "atexit handler ran" in r.stdout
    assert ("thread finished" in r.stdout) == (case == "thread")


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


def _labelled_figure():
    """A bare figure with point labels near its corners, three of them across the
    frame (for_reader must move them), its layout frozen as plot_analysis leaves it."""
    from workbench import plotting

    with plotting.style():
        fig, ax = plotting.figure(1, 1, "column", 2.4, managed=False)
        ax = ax[0, 0]
        x = [0.0, 0.02, 0.5, 0.98, 1.0]
        y = [1.0, 0.0, 0.5, 1.0, 0.02]
        ax.plot(x, y)
        for t in plotting.place_labels(ax, [(a, b, f"HB{i} $\\mu$ = {a:.2f}") for i, (a, b)
                                            in enumerate(zip(x, y, strict=True))]):
            t.set_position((4, 3))           # all up right: three cross the frame
            t.set_horizontalalignment("left")
            t.set_verticalalignment("bottom")
        fig.legend(["branch"], loc="outside lower center")
        fig.set_layout_engine("none")
    return fig


def test_for_reader_without_its_last_pass_places_every_label_as_with_it(monkeypatch):
    """The last redraw and label pass of ``for_reader``, skipped when nothing can have
    moved, would have left every label where it is: the same positions and the same
    PNG bytes as with the pass forced."""
    import io

    from workbench import plotting

    got = []
    for forced in (False, True):
        monkeypatch.setattr(plotting, "_moves_axes", lambda fig, f=forced: f)
        fig = _labelled_figure()
        with plotting.style():
            plotting.for_reader(fig)
            png = io.BytesIO()
            fig.savefig(png, format="png", metadata={"Software": None})
        labels = [(t.get_text(), t.get_position(), t.get_horizontalalignment(),
                   t.get_verticalalignment()) for t in fig.axes[0].texts]
        got.append((labels, png.getvalue()))
    assert len(got[0][0]) == 5
    assert sum(pos != (4, 3) for _t, pos, _h, _v in got[0][0]) >= 2    # labels moved
    assert got[0] == got[1]
