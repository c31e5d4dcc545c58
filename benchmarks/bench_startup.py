"""The fixed cost of ``workbench continue``: start-up, imports and writing, against the
analysis itself.

    ../.venv/bin/python bench_startup.py [--repeat 3] [--against DIR]

Runs ``python -m workbench continue`` in a subprocess on two small models, pp2 of the
zoo (equilibria only: three branches, BP, LP, HB) and examples/bautin.py (a Hopf point
and its cycles, an LPC), with and without figures, ``--repeat`` times each, and records
per case the median wall and CPU time (user + system of the process and its children).

The fixed cost is counted in CPU seconds (wall times on a shared machine measure the
load): the command's CPU time minus that of the analysis itself, which a separate process
measures as the second of two identical ``workbench.analysis.analyse`` calls on the
command's defaults (warm: no imports, no first-use set-up such as numba's).  So numba's
first use in a cycle run counts as fixed cost, as the imports and the writing do.  The
wall-time version of the earlier records is kept too: the wall time minus the analysis
time that the command reports (``timings_s.total`` in its manifest, which includes
numba's first use).

One more run per case (the command in-process, ``runpy``) splits the CPU time into
phases: start-up and imports up to the analysis, the analysis as the command runs it
(cold), the tables, the figures (matplotlib's import, drawing, PDF and PNG), the
manifest, and the exit (the interpreter's teardown, the ``git status`` child); and
records which heavy modules the run imported.  ``--against DIR`` runs the same cases on
another checkout of the package (its directory put first on PYTHONPATH) in the same
session, alternating with this one, so that the ratio is measured under the same load.

Bytecode: the runs write and use ``__pycache__`` as a default Python does (an
environment's PYTHONDONTWRITEBYTECODE is dropped for them, else every run compiles the
workbench's modules again, about 0.15 s); one untimed run per tree comes first.

Writes benchmarks/results/startup.json.
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import record

ROOT = Path(__file__).resolve().parent.parent
CASES = {
    "pp2 (equilibria)": ["examples/zoo/pp2.py", "--param", "p1", "--range", "0.1", "1.0",
                         "--x0=0,0"],
    "bautin (cycles)": ["examples/bautin.py", "--param", "mu", "--range", "-0.5", "0.5",
                        "--x0=0,0"],
}
HEAVY = ("numba", "scipy", "scipy.linalg", "scipy.sparse", "scipy.optimize", "matplotlib",
         "matplotlib.figure", "matplotlib.pyplot", "matplotlib.backends.backend_pdf",
         "fontTools", "casadi", "importlib.metadata")

#: The command in-process with CPU clocks around its phases (the functions are looked
#: up at call time, so wrapping the module attributes times what the command calls).
PHASES = r"""
import atexit, json, runpy, sys, time
P = time.process_time
import workbench.analysis as A, workbench.problem as W
T = {"tables": 0.0, "manifest": 0.0}
def timed(mod, name, key, start=None):
    f = getattr(mod, name)
    def g(*a, **k):
        if start:
            T[start] = P()
        t = P()
        try:
            return f(*a, **k)
        finally:
            T[key] = T.get(key, 0.0) + P() - t
    setattr(mod, name, g)
timed(A, "analyse", "analysis", start="before_analysis")
timed(W, "write", "write")
timed(W, "write_tables", "tables")
timed(W, "manifest", "manifest")
def done():                    # at exit: the command may leave by os._exit after atexit
    T["total"] = P()
    T["figures"] = T.get("write", 0.0) - T["tables"] - T["manifest"]
    T["imported"] = sorted(m for m in HEAVY if m in sys.modules)
    print("PHASES " + json.dumps(T), flush=True)
atexit.register(done)
sys.argv = ["workbench"] + sys.argv[1:]
runpy.run_module("workbench", run_name="__main__")
"""

#: The analysis itself: the command's call, twice in one process; the second is timed.
WARM = r"""
import sys, time
from workbench import analysis as A
from workbench.collocation import CollocationOptions
from workbench.continuation import ContinuationOptions
from workbench.models.base import load_model
file, par, lo, hi, x0 = sys.argv[1:6]
m = load_model(file, hybrid=True)
x0 = [float(v) for v in x0.split(",")]
for _ in range(2):
    t = time.process_time()
    A.analyse(m, par, x0, (float(lo), float(hi)), m.param_values({}),
              options=ContinuationOptions(), collocation=CollocationOptions())
    cpu = time.process_time() - t
print("WARM", cpu)
"""


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _env(tree: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run_once(tree: Path, args: list[str], figures: bool, phases: bool = False):
    out = Path(tempfile.mkdtemp(prefix="startup-")) / "out"
    args = [str(ROOT / args[0]), *args[1:]]        # the same model file for every tree
    head = ["-c", f"HEAVY = {HEAVY!r}\n" + PHASES] if phases else ["-m", "workbench"]
    cmd = [sys.executable, *head, "continue", *args, "--out", str(out), "--quiet"] + (
        [] if figures else ["--no-figures"])
    t, c = time.perf_counter(), _cpu()
    # run from the tree: ``-m`` puts the working directory first on sys.path
    r = subprocess.run(cmd, cwd=tree, env=_env(tree), capture_output=True, text=True,
                       timeout=900)
    wall, cpu = time.perf_counter() - t, _cpu() - c
    try:
        man = json.loads((out / "manifest.json").read_text())
        analysis = float(man["timings_s"]["total"])
    except (OSError, ValueError, KeyError):
        analysis = None
    ph = {}
    for ln in r.stdout.splitlines():
        if ln.startswith("PHASES "):
            ph = json.loads(ln[len("PHASES "):])
    subprocess.run(["rm", "-rf", str(out.parent)])
    return {"wall": wall, "cpu": cpu, "analysis": analysis, "exit": r.returncode,
            "phases": ph}


def warm_analysis(tree: Path, args: list[str]) -> float:
    """CPU seconds of the analysis itself (the second of two calls in one process)."""
    file = str(ROOT / args[0])
    par = args[args.index("--param") + 1]
    i = args.index("--range")
    x0 = next(a.split("=", 1)[1] for a in args if a.startswith("--x0="))
    r = subprocess.run([sys.executable, "-c", WARM, file, par, args[i + 1], args[i + 2], x0],
                       cwd=tree, env=_env(tree), capture_output=True, text=True, timeout=900)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("WARM ")]
    if not line:
        raise RuntimeError(f"warm analysis failed in {tree}: {r.stderr[-400:]}")
    return float(line[-1].split()[1])


def main(argv):
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 3
    trees = {"this": ROOT}
    if "--against" in argv:
        trees["against"] = Path(argv[argv.index("--against") + 1]).resolve()
    for tree in trees.values():      # bytecode written, kernels' cache checked: untimed
        run_once(tree, CASES["bautin (cycles)"], True)
    rows = {}
    for case, args in CASES.items():
        warm = {name: warm_analysis(tree, args) for name, tree in trees.items()}
        for figures in (True, False):
            key = f"{case}, {'figures' if figures else '--no-figures'}"
            runs = {name: [] for name in trees}
            for _ in range(repeat):
                for name, tree in trees.items():        # alternating: the same load
                    runs[name].append(run_once(tree, args, figures))
            for name, tree in trees.items():
                pr = run_once(tree, args, figures, phases=True)
                ph = pr["phases"]
                if "total" in ph:   # the rest: the interpreter's exit, the git call
                    ph["exit"] = pr["cpu"] - ph["total"]
                rs = runs[name]
                med = {k: statistics.median(r[k] for r in rs if r[k] is not None)
                       for k in ("wall", "cpu", "analysis")}
                rows.setdefault(key, {})[name] = {
                    "cpu_s": med["cpu"], "analysis_cpu_s": warm[name],
                    "fixed_cpu_s": med["cpu"] - warm[name],
                    "wall_s": med["wall"], "analysis_s": med["analysis"],
                    "fixed_s": med["wall"] - med["analysis"], "exit": [r["exit"] for r in rs],
                    "cpus": [r["cpu"] for r in rs], "walls": [r["wall"] for r in rs],
                    "phases_cpu_s": {k: v for k, v in ph.items()
                                     if isinstance(v, float)},
                    "imported": ph.get("imported")}
            line = f"{key:32s}" + "".join(
                f"  {n}: cpu {v['cpu_s']:5.2f} s fixed {v['fixed_cpu_s']:5.2f} s"
                f" (wall {v['wall_s']:5.2f} s)" for n, v in rows[key].items())
            print(line, flush=True)
    record("startup", {"cases": rows, "repeat": repeat, "load_average": os.getloadavg(),
                       "bytecode": "written and used (PYTHONDONTWRITEBYTECODE dropped)",
                       "trees": {k: v.name for k, v in trees.items()}})


if __name__ == "__main__":
    main(sys.argv[1:])
