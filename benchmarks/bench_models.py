"""The model zoo (examples/zoo): wall and CPU time of ``workbench continue`` end to end,
of the API ``wb.analyse`` for the same work, and of AUTO-07p's comparable run, side by
side in one run, with the ratios.

    AUTO_DIR=/path/to/auto-07p ../.venv/bin/python bench_models.py [NAME ...]
        [--no-api] [--no-cli] [--no-equal] [--out NAME]

What is compared, for every zoo model (or the NAMEs given):

* CLI: ``python -m workbench continue FILE --param P --range LO HI --x0 ... --out TMP
  --quiet`` in a subprocess (only the model's CONTINUE arguments, every other option on
  its default, figures included): wall time, CPU time (user + system of the process),
  exit code, and the reported special points matched against the model's REFERENCE
  (found, missing, extra, largest relative error).  This includes the start-up (imports,
  model loading) and writing the results folder.
* API: ``wb.analyse(model, P, x0, (LO, HI))`` in this process, on its defaults
  (the same answer as the CLI), timed from the loaded model.  Imports and the first-use
  costs of the process (numba's kernels, CasADi) are paid by an untimed warm-up
  analysis of examples/bautin.py and a first use of numba's kernels (used by systems of
  at least ``collocation.KERNEL_SIZE``), so this is the computation alone.
* API at AUTO's discretisation ("api_equal", models with an AUTO run): the same call
  with the cycles on AUTO's mesh: ``ntst`` = AUTO's NTST, ``degree`` = NCOL, the mesh
  equidistributed every IAD = 3 steps as AUTO does, and never refined
  (``ntst_max = ntst``; on its defaults the workbench grows the mesh where its error
  estimate asks for it, up to 1200 intervals on ab's upper family, where AUTO keeps 70).
  The range, the depth and the events are the same; the step sizes and the corrector
  tolerances are each program's own (the workbench's residual tolerance 1e-10 is
  stricter than AUTO's EPSL = EPSU = 1e-7), so the numbers of points differ and are
  recorded (``api_points_per_branch``).
* AUTO: where the environment variable AUTO_DIR points at a built AUTO-07p and the model
  is one of AUTO's demos (ab, pp2, lor), the demo's equations are copied to a temporary
  folder and run with a script that does the comparable work (equilibria over the same
  range, branch switching at BP, cycles from the Hopf points to the same depth); the
  demo is compiled by a first untimed run, then the run is timed (wall and the CPU of
  all its processes), with one OpenMP thread (OMP_NUM_THREADS=1; AUTO_OMP_THREADS
  sets another count).  AUTO's own front end (Python) start-up is included, as the
  CLI's is.

The ratios are workbench / AUTO: ``cli_auto``, ``api_auto`` and ``api_equal_auto`` of
the wall times, ``*_cpu`` of the CPU times, and ``*_cpu_per_point`` of the CPU time per
computed point (all branches), the comparison at the same number of steps.  On a shared
machine the CPU times are the steadier measure (other processes stretch the wall time of
all three alike).
Results go to benchmarks/results/models.json (``--out NAME``: NAME.json; a run with
NAMEs updates their rows only), copied to benchmarks/models.json (tracked), and a table
is printed.
"""

import json
import os
import resource
import runpy
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import RESULTS, record

ROOT = Path(__file__).resolve().parent.parent
ZOO = ROOT / "examples" / "zoo"
KINDS = ("HB", "LP", "BP", "LPC", "BPC", "PD", "NS")

# AUTO-07p scripts doing the zoo model's work with the demo's equations (same
# parameter values as the zoo file; the demo's constants files give the rest), and the
# discretisation of their cycle runs (NTST, NCOL; IAD = 3 in all three).
AUTO_RUNS = {
    "ab": ("ab", """
eq = run(e='ab', c='ab.2', IRS=0, PAR={1: 0.0, 2: 18.0, 3: 3.0}, UZSTOP={1: [0.0, 0.25]},
         NMX=1000)
for hb in eq('HB'):
    eq = eq + run(hb, c='ab.3', ILP=1, ISP=2, UZSTOP={1: [0.0, 0.25], 11: 1000.0}, NMX=1000)
""", (70, 4)),
    "pp2": ("pp2", """
eq = run(e='pp2', c='pp2', IRS=0, PAR={1: 0.1, 2: 3.0, 3: 5.0, 4: 3.0}, ISW=1, MXBF=10,
         UZSTOP={1: [0.1, 1.0]}, NMX=400, DS=0.02, DSMAX=0.06)
""", (90, 4)),
    "lorenz": ("lor", """
eq = run(e='lor', c='lor.1', IPS=1, IRS=0, ICP=[1], ISW=1, MXBF=10, ILP=1, ISP=1,
         PAR={1: 0.0, 2: 8.0 / 3.0, 3: 10.0}, UZSTOP={1: [0.0, 30.0]}, NMX=400,
         DS=0.05, DSMIN=1e-4, DSMAX=0.5)
for hb in eq('HB'):
    eq = eq + run(hb, c='lor.1', IPS=2, ICP=[1, 11], ISW=1, ISP=2, ILP=1, NTST=20,
                  UZSTOP={1: [0.0, 30.0], 11: 100.0}, NMX=400, DS=0.05, DSMAX=1.0)
""", (20, 4)),
}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def match(refs, found, par, rtol=1e-6, atol=1e-8):
    """Pair reference points with reported ones (nearest of the same kind); returns
    (pairs, missing, extra)."""
    left, pairs, missing = list(found), [], []
    for ref in sorted(refs, key=lambda r: r["value"]):
        cand = [f for f in left if f["kind"] == ref["kind"] and f.get(par) is not None]
        best = min(cand, key=lambda f: abs(f[par] - ref["value"])) if cand else None
        if best is None or abs(best[par] - ref["value"]) > max(rtol * abs(ref["value"]),
                                                               atol):
            missing.append(ref)
            continue
        left.remove(best)
        pairs.append((ref, best))
    return pairs, missing, left


def cli_run(path, d):
    c = d["CONTINUE"]
    out = Path(tempfile.mkdtemp(prefix="zoo-")) / "out"
    args = [sys.executable, "-m", "workbench", "continue", str(path), "--param", c["param"],
            "--range", repr(float(c["range"][0])), repr(float(c["range"][1])),
            "--x0=" + ",".join(repr(float(v)) for v in c["x0"]), "--out", str(out),
            "--quiet"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t, c0 = time.perf_counter(), _children_cpu()
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=1800)
    wall, cpu = time.perf_counter() - t, _children_cpu() - c0
    res = {"cli_s": wall, "cli_cpu_s": cpu, "exit": r.returncode,
           "traceback": "Traceback" in r.stderr,
           "error": (r.stderr.strip().splitlines() or [""])[-1][:300]}
    try:
        s = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        res.update(found=None)
        shutil.rmtree(out.parent, ignore_errors=True)
        return res
    par = c["param"]
    found = [p for p in s["special_points"] if p["kind"] in KINDS]
    pairs, missing, extra = match(d["REFERENCE"], found, par)
    errs = [abs(f[par] - r_["value"]) / max(abs(r_["value"]), 1e-300) if r_["value"] else
            abs(f[par]) for r_, f in pairs]
    crit = [(r_["value"], r_["criticality"], f.get("criticality")) for r_, f in pairs
            if r_["kind"] == "HB" and r_["criticality"] != f.get("criticality")]
    res.update(status=s.get("status"), message=s.get("message", "")[:400],
               found=[(p["kind"], p[par], p.get("branch")) for p in found],
               missing=[(m["kind"], m["value"]) for m in missing],
               extra=[(e["kind"], e[par], e.get("branch")) for e in extra],
               wrong_criticality=crit, max_rel_error=max(errs) if errs else None,
               branches=[(b["label"], b["kind"], b["status"], len(b["rows"]))
                         for b in s["branches"]],
               failed_checks=[ch["name"] for ch in s.get("checks", [])
                              if ch.get("outcome") == "failed"])
    shutil.rmtree(out.parent, ignore_errors=True)
    return res


def warm_up():
    """Imports and first-use costs (numba's kernels, CasADi) paid once, untimed."""
    import numpy as np

    import workbench as wb
    import workbench.analysis  # noqa: F401
    from workbench import collocation

    m = wb.load_model(str(ROOT / "examples" / "bautin.py"))
    wb.analyse(m, "mu", np.zeros(2), (-0.5, 0.5))
    if collocation._compiled_available():        # the kernels' first use, paid here
        collocation._kernels()


def api_run(path, d, equal=None, key="api"):
    """``wb.analyse`` on the defaults, or (``equal`` = (ntst, ncol)) with the cycles on
    AUTO's fixed-size mesh (module notes)."""
    import numpy as np

    import workbench as wb

    c = d["CONTINUE"]
    m = d["model"]()
    kw = {}
    if equal is not None:
        kw["collocation"] = wb.CollocationOptions(ntst=equal[0], degree=equal[1],
                                                  adapt_every=3, ntst_max=equal[0])
    t, c0 = time.perf_counter(), time.process_time()
    try:
        a = wb.analyse(m, c["param"], np.asarray(c["x0"], float), tuple(c["range"]),
                       **kw)
        status = str(a.status)
        n = len(a.special_points())
        per = {lab: len(br.rows) for lab, _f, br in a.branches}
        found = sorted((sp["kind"], sp[c["param"]]) for sp in a.special_points()
                       if sp["kind"] in KINDS)
    except Exception as e:      # a benchmark records failures, it does not stop
        status, n, per, found = f"{type(e).__name__}: {e}"[:200], None, None, None
    return {f"{key}_s": time.perf_counter() - t, f"{key}_cpu_s": time.process_time() - c0,
            f"{key}_status": status, f"{key}_points": n,
            f"{key}_points_per_branch": per, f"{key}_special": found}


def auto_run(name):
    auto = os.environ.get("AUTO_DIR")
    if not auto or name not in AUTO_RUNS or not (Path(auto) / "bin" / "auto").exists():
        return {"auto_s": None}
    demo, script, _disc = AUTO_RUNS[name]
    work = Path(tempfile.mkdtemp(prefix=f"auto-{demo}-"))
    src = Path(auto) / "demos" / demo
    for f in src.iterdir():
        if f.is_file() and (f.suffix in (".f90", ".f", ".c") or f.name.startswith("c.")):
            shutil.copy(f, work / f.name)
    (work / "zoo.auto").write_text(script + '\nprint("ZOOPOINTS", [len(b) for b in eq])\n')
    # one OpenMP thread: AUTO builds with -fopenmp, and its spinning threads would count
    # in its CPU time (the workbench computes with one BLAS thread too)
    env = dict(os.environ, PATH=f"{auto}/bin:" + os.environ.get("PATH", ""),
               OMP_NUM_THREADS=os.environ.get("AUTO_OMP_THREADS", "1"))
    cmd = [str(Path(auto) / "bin" / "auto"), "zoo.auto"]
    subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=1800)
    t, c0 = time.perf_counter(), _children_cpu()
    r = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=1800)
    wall, cpu = time.perf_counter() - t, _children_cpu() - c0
    labels = [ln.split()[2:5] for ln in r.stdout.splitlines()
              if len(ln.split()) > 4 and ln.split()[2] in KINDS + ("LP", "PD", "TR", "BP")]
    shutil.rmtree(work, ignore_errors=True)
    per = [ln.split(None, 1)[1] for ln in r.stdout.splitlines()
           if ln.startswith("ZOOPOINTS")]
    return {"auto_s": wall, "auto_cpu_s": cpu, "auto_exit": r.returncode,
            "auto_points_per_branch": json.loads(per[-1]) if per else None,
            "auto_points": [(k, float(v)) for k, _lab, v in labels]}


def ratios(row):
    """workbench / AUTO, wall and CPU (module notes), and per computed point: CPU time
    over the number of points of all branches (``*_per_point``), the comparison at the
    same number of steps."""
    out = {}
    for k in ("cli", "api", "api_equal"):
        for suffix in ("", "_cpu"):
            a, b = row.get(f"{k}{suffix}_s"), row.get(f"auto{suffix}_s")
            if a is not None and b:
                out[f"{k}_auto{suffix}"] = a / b
    auto_n = sum(row.get("auto_points_per_branch") or []) or None
    for k in ("api", "api_equal"):
        n = sum((row.get(f"{k}_points_per_branch") or {}).values()) or None
        if n and auto_n and row.get(f"{k}_cpu_s") is not None and row.get("auto_cpu_s"):
            out[f"{k}_points_total"], out["auto_points_total"] = n, auto_n
            out[f"{k}_auto_cpu_per_point"] = (row[f"{k}_cpu_s"] / n) / (
                row["auto_cpu_s"] / auto_n)
    return out


def main(argv):
    out = "models"
    if "--out" in argv:                 # another record name (runs in parallel)
        out = argv.pop(argv.index("--out") + 1)
        argv.remove("--out")
    names = [a for a in argv if not a.startswith("-")]
    paths = sorted(p for p in ZOO.glob("*.py") if not names or p.stem in names)
    if "--no-api" not in argv:
        warm_up()
    rows = {}
    for p in paths:
        d = runpy.run_path(str(p))
        row = {}
        if "--no-cli" not in argv:
            row.update(cli_run(p, d))
        if "--no-api" not in argv:
            row.update(api_run(p, d))
            if p.stem in AUTO_RUNS and "--no-equal" not in argv:
                row.update(api_run(p, d, AUTO_RUNS[p.stem][2], "api_equal"))
        row.update(auto_run(p.stem))
        row.update(ratios(row))
        rows[p.stem] = row
        print(f"{p.stem:18s} CLI {row.get('cli_s', float('nan')):7.2f} s (exit "
              f"{row.get('exit')})  API {row.get('api_s', float('nan')):7.2f} s  AUTO "
              + (f"{row['auto_s']:6.2f} s" if row.get("auto_s") else "    -"), flush=True)
    old = RESULTS / f"{out}.json"
    if names and old.exists():       # a partial run keeps the other models' rows
        try:
            rows = {**json.loads(old.read_text()).get("models", {}), **rows}
        except ValueError:
            pass
    record(out, {"models": rows, "load_average": os.getloadavg()})
    # results/ is not tracked: the zoo's table is also kept beside the script
    shutil.copy(RESULTS / f"{out}.json", Path(__file__).resolve().parent / f"{out}.json")
    print(table(rows))


def table(rows) -> str:
    """The comparison as a Markdown table (wall s / CPU s; ratios of the CPU times)."""
    def f(v, fmt=".2f"):
        return "-" if v is None else format(v, fmt)

    lines = ["| model | CLI s (CPU) | API s (CPU) | API at AUTO's mesh s (CPU) | "
             "AUTO s (CPU) | CLI/AUTO | API/AUTO | API equal/AUTO | per point: API equal/AUTO "
             "(points) | exit | max rel err | missing / extra |", "|" + "---|" * 12]
    for k, r in rows.items():
        err = r.get("max_rel_error")
        lines.append(
            f"| {k} | {f(r.get('cli_s'))} ({f(r.get('cli_cpu_s'))}) | {f(r.get('api_s'))} "
            f"({f(r.get('api_cpu_s'))}) | {f(r.get('api_equal_s'))} "
            f"({f(r.get('api_equal_cpu_s'))}) | {f(r.get('auto_s'))} "
            f"({f(r.get('auto_cpu_s'))}) | {f(r.get('cli_auto_cpu'))} | "
            f"{f(r.get('api_auto_cpu'))} | {f(r.get('api_equal_auto_cpu'))} | "
            f"{f(r.get('api_equal_auto_cpu_per_point'))} "
            f"({r.get('api_equal_points_total', '-')} / "
            f"{r.get('auto_points_total', '-')}) | {r.get('exit', '-')} | {f(err, '.1e')} | "
            f"{len(r.get('missing') or [])} / {len(r.get('extra') or [])} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main(sys.argv[1:])
