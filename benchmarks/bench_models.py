"""The model zoo (examples/zoo): wall time of ``workbench continue`` end to end, of the API
``wb.analyse`` for the same work, and of AUTO-07p's comparable run, side by side.

    ../.venv/bin/python bench_models.py [NAME ...] [--no-api] [--no-cli]

For every zoo model (or the NAMEs given):

* CLI: ``python -m workbench continue FILE --param P --range LO HI --x0 ... --out TMP
  --quiet`` in a subprocess (only the model's CONTINUE arguments, every other option on
  its default): wall time, exit code, and the reported special points matched against
  the model's REFERENCE (found, missing, extra, largest relative error);
* API: ``wb.analyse(model, P, x0, (LO, HI))`` in this process, same work, timed
  from the loaded model (imports and model loading excluded);
* AUTO: where the environment variable AUTO_DIR points at a built AUTO-07p and the model
  is one of AUTO's demos (ab, pp2, lor), the demo's equations are copied to a temporary
  folder and run with a script that does the comparable work (equilibria over the same
  range, branch switching at BP, cycles from the Hopf points to the same depth); the
  demo is compiled by a first untimed run, then the run is timed.  AUTO's own
  front end (Python) start-up is included, as the CLI's is.

Results go to benchmarks/results/models.json (a run with NAMEs updates their rows only)
and a table is printed.
"""

import json
import os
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
# parameter values as the zoo file; the demo's constants files give the rest).
AUTO_RUNS = {
    "ab": ("ab", """
eq = run(e='ab', c='ab.2', IRS=0, PAR={1: 0.0, 2: 18.0, 3: 3.0}, UZSTOP={1: [0.0, 0.25]},
         NMX=1000)
for hb in eq('HB'):
    eq = eq + run(hb, c='ab.3', ILP=1, ISP=2, UZSTOP={1: [0.0, 0.25], 11: 1000.0}, NMX=1000)
"""),
    "pp2": ("pp2", """
eq = run(e='pp2', c='pp2', IRS=0, PAR={1: 0.1, 2: 3.0, 3: 5.0, 4: 3.0}, ISW=1, MXBF=10,
         UZSTOP={1: [0.1, 1.0]}, NMX=400, DS=0.02, DSMAX=0.06)
"""),
    "lorenz": ("lor", """
eq = run(e='lor', c='lor.1', IPS=1, IRS=0, ICP=[1], ISW=1, MXBF=10, ILP=1, ISP=1,
         PAR={1: 0.0, 2: 8.0 / 3.0, 3: 10.0}, UZSTOP={1: [0.0, 30.0]}, NMX=400,
         DS=0.05, DSMIN=1e-4, DSMAX=0.5)
for hb in eq('HB'):
    eq = eq + run(hb, c='lor.1', IPS=2, ICP=[1, 11], ISW=1, ISP=2, ILP=1, NTST=20,
                  UZSTOP={1: [0.0, 30.0], 11: 100.0}, NMX=400, DS=0.05, DSMAX=1.0)
"""),
}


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
    t = time.perf_counter()
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=1800)
    wall = time.perf_counter() - t
    res = {"cli_s": wall, "exit": r.returncode,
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


def api_run(path, d):
    import numpy as np

    import workbench as wb

    c = d["CONTINUE"]
    m = d["model"]()
    t = time.perf_counter()
    try:
        a = wb.analyse(m, c["param"], np.asarray(c["x0"], float), tuple(c["range"]))
        status = str(a.status)
        n = len(a.special_points())
    except Exception as e:      # a benchmark records failures, it does not stop
        status, n = f"{type(e).__name__}: {e}"[:200], None
    return {"api_s": time.perf_counter() - t, "api_status": status, "api_points": n}


def auto_run(name):
    auto = os.environ.get("AUTO_DIR")
    if not auto or name not in AUTO_RUNS or not (Path(auto) / "bin" / "auto").exists():
        return {"auto_s": None}
    demo, script = AUTO_RUNS[name]
    work = Path(tempfile.mkdtemp(prefix=f"auto-{demo}-"))
    src = Path(auto) / "demos" / demo
    for f in src.iterdir():
        if f.is_file() and (f.suffix in (".f90", ".f", ".c") or f.name.startswith("c.")):
            shutil.copy(f, work / f.name)
    (work / "zoo.auto").write_text(script)
    env = dict(os.environ, PATH=f"{auto}/bin:" + os.environ.get("PATH", ""))
    cmd = [str(Path(auto) / "bin" / "auto"), "zoo.auto"]
    subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=1800)
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=1800)
    wall = time.perf_counter() - t
    labels = [ln.split()[2:5] for ln in r.stdout.splitlines()
              if len(ln.split()) > 4 and ln.split()[2] in KINDS + ("LP", "PD", "TR", "BP")]
    shutil.rmtree(work, ignore_errors=True)
    return {"auto_s": wall, "auto_exit": r.returncode,
            "auto_points": [(k, float(v)) for k, _lab, v in labels]}


def main(argv):
    names = [a for a in argv if not a.startswith("-")]
    paths = sorted(p for p in ZOO.glob("*.py") if not names or p.stem in names)
    rows = {}
    for p in paths:
        d = runpy.run_path(str(p))
        row = {}
        if "--no-cli" not in argv:
            row.update(cli_run(p, d))
        if "--no-api" not in argv:
            row.update(api_run(p, d))
        row.update(auto_run(p.stem))
        rows[p.stem] = row
        print(f"{p.stem:18s} CLI {row.get('cli_s', float('nan')):7.2f} s (exit "
              f"{row.get('exit')})  API {row.get('api_s', float('nan')):7.2f} s  AUTO "
              + (f"{row['auto_s']:6.2f} s" if row.get("auto_s") else "    -"), flush=True)
    old = RESULTS / "models.json"
    if names and old.exists():       # a partial run keeps the other models' rows
        try:
            rows = {**json.loads(old.read_text()).get("models", {}), **rows}
        except ValueError:
            pass
    record("models", {"models": rows})
    print(f"\n{'model':18s} {'CLI s':>8s} {'API s':>8s} {'AUTO s':>8s}  exit  max rel err  "
          "missing / extra")
    for k, r in rows.items():
        fmt = (lambda v: f"{v:8.2f}" if isinstance(v, float) else f"{'-':>8s}")  # noqa: E731
        err = r.get("max_rel_error")
        err = "-" if err is None else f"{err:.1e}"
        print(f"{k:18s} {fmt(r.get('cli_s'))} {fmt(r.get('api_s'))} {fmt(r.get('auto_s'))}"
              f"  {str(r.get('exit', '-')):>4}  {err:>11}  "
              f"{r.get('missing')} / {r.get('extra')}")


if __name__ == "__main__":
    main(sys.argv[1:])
