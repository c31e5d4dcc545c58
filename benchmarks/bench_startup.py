"""The fixed cost of ``workbench continue``: start-up, imports and writing, against the
analysis itself.

    ../.venv/bin/python bench_startup.py [--repeat 3] [--against DIR]

Runs ``python -m workbench continue`` in a subprocess on two small models, pp2 of the
zoo (equilibria only: three branches, BP, LP, HB) and examples/bautin.py (a Hopf point
and its cycles, an LPC), with and without figures, ``--repeat`` times each, and records
per case the median wall time, the median CPU time (user + system), the analysis time
that the command itself reports (``timings_s.total`` in the manifest: loading the model
and the analysis), the fixed cost (wall time minus that), and which of the heavy
modules the run imported (``python -X importtime``: numba, scipy.optimize, matplotlib;
with their cumulative import times).  ``--against DIR`` runs the same cases on another
checkout of the package (its directory put first on PYTHONPATH) in the same session,
alternating with this one, so that the ratio is measured under the same load.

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
HEAVY = ("numba", "scipy.optimize", "matplotlib", "matplotlib.figure", "scipy.sparse",
         "casadi", "numpy")


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(tree: Path, args: list[str], figures: bool, importtime: bool = False):
    out = Path(tempfile.mkdtemp(prefix="startup-")) / "out"
    args = [str(ROOT / args[0]), *args[1:]]        # the same model file for every tree
    cmd = [sys.executable] + (["-X", "importtime"] if importtime else []) + [
        "-m", "workbench", "continue", *args, "--out", str(out), "--quiet"] + (
        [] if figures else ["--no-figures"])
    env = dict(os.environ, PYTHONPATH=str(tree))
    t, c = time.perf_counter(), _cpu()
    # run from the tree: ``-m`` puts the working directory first on sys.path
    r = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True, timeout=900)
    wall, cpu = time.perf_counter() - t, _cpu() - c
    try:
        man = json.loads((out / "manifest.json").read_text())
        analysis = float(man["timings_s"]["total"])
    except (OSError, ValueError, KeyError):
        analysis = None
    imports = {}
    if importtime:
        for ln in r.stderr.splitlines():
            if ln.startswith("import time:") and ln.count("|") == 2:
                _, cum, name = (x.strip() for x in ln.split("|"))
                if name in HEAVY:
                    imports[name] = int(cum) / 1e6
    subprocess.run(["rm", "-rf", str(out.parent)])
    return {"wall": wall, "cpu": cpu, "analysis": analysis, "exit": r.returncode,
            "imports": imports}


def main(argv):
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 3
    trees = {"this": ROOT}
    if "--against" in argv:
        trees["against"] = Path(argv[argv.index("--against") + 1]).resolve()
    rows = {}
    for case, args in CASES.items():
        for figures in (True, False):
            key = f"{case}, {'figures' if figures else '--no-figures'}"
            runs = {name: [] for name in trees}
            for _ in range(repeat):
                for name, tree in trees.items():        # alternating: the same load
                    runs[name].append(run_once(tree, args, figures))
            for name, tree in trees.items():
                imp = run_once(tree, args, figures, importtime=True)
                rs = runs[name]
                med = {k: statistics.median(r[k] for r in rs if r[k] is not None)
                       for k in ("wall", "cpu", "analysis")}
                rows.setdefault(key, {})[name] = {
                    "wall_s": med["wall"], "cpu_s": med["cpu"], "analysis_s": med["analysis"],
                    "fixed_s": med["wall"] - med["analysis"], "exit": [r["exit"] for r in rs],
                    "imports_s": imp["imports"], "walls": [r["wall"] for r in rs]}
            line = f"{key:40s}" + "".join(
                f"  {n}: wall {v['wall_s']:5.2f} s cpu {v['cpu_s']:5.2f} s fixed "
                f"{v['fixed_s']:5.2f} s" for n, v in rows[key].items())
            print(line, flush=True)
    record("startup", {"cases": rows, "repeat": repeat, "load_average": os.getloadavg(),
                       "trees": {k: v.name for k, v in trees.items()}})


if __name__ == "__main__":
    main(sys.argv[1:])
