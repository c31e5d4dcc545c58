"""The model zoo as tests: ``workbench continue`` on its defaults against independent
references.

Every file ``examples/zoo/NAME.py`` defines ``model()``, ``CONTINUE`` (the only CLI
arguments: ``--param``, ``--range``, ``--x0``) and ``REFERENCE``: every special point
(HB, LP, BP, LPC, BPC, PD, NS) of the diagram within the range up to depth 2, each with
its source (closed form, AUTO-07p, shooting; docs/zoo.md).  For each model the command
runs in a subprocess with everything else on its defaults, and the test asserts:

* exit code 0 and no traceback;
* every reference point is reported, same kind, within 1e-6 relative (1e-8 absolute
  near zero), with the reference's criticality at HB points and, where the reference
  gives one, the period within 1e-6 relative;
* no reported point of those kinds that the reference does not list;
* no cycle family followed twice: a family that ends at a Hopf point ('hopf_end')
  is not started again from that Hopf point.
"""

import json
import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ZOO = ROOT / "examples" / "zoo"
KINDS = ("HB", "LP", "BP", "LPC", "BPC", "PD", "NS")
RTOL, ATOL = 1e-6, 1e-8
#: models whose run takes long (depth-2 cycle families, homoclinic ends, canards)
SLOW = {"rossler", "lorenz", "ab", "van_der_pol", "fitzhugh_nagumo", "morris_lecar",
        "morris_lecar_snic", "langford", "steinmetz_larter", "catalytic_oscillator",
        "langford_asym"}


def _models():
    out = []
    for p in sorted(ZOO.glob("*.py")):
        marks = [pytest.mark.slow] if p.stem in SLOW else []
        out.append(pytest.param(p, id=p.stem, marks=marks))
    return out


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= max(RTOL * abs(b), ATOL)


def _match(refs: list[dict], found: list[dict], par: str):
    """Pair each reference point with the nearest unused reported point of its kind.

    Returns (pairs, missing refs, unmatched found)."""
    left = list(found)
    pairs, missing = [], []
    for ref in sorted(refs, key=lambda r: r["value"]):
        cand = [f for f in left if f["kind"] == ref["kind"] and f.get(par) is not None]
        if not cand:
            missing.append(ref)
            continue
        best = min(cand, key=lambda f: abs(f[par] - ref["value"]))
        if not _close(best[par], ref["value"]):
            missing.append(ref)
            continue
        left.remove(best)
        pairs.append((ref, best))
    return pairs, missing, left


def test_zoo_files_are_complete():
    """Every zoo file has the three names of the contract and a source per value."""
    files = sorted(ZOO.glob("*.py"))
    assert len(files) >= 17
    for p in files:
        d = runpy.run_path(str(p))
        assert callable(d["model"]), p.stem
        c = d["CONTINUE"]
        assert set(c) == {"param", "range", "x0"}, p.stem
        m = d["model"]()
        assert len(c["x0"]) == m.nx and c["param"] in m.parameters, p.stem
        for r in d["REFERENCE"]:
            assert r["kind"] in KINDS and r.get("source"), (p.stem, r)
            assert c["range"][0] < r["value"] < c["range"][1], (p.stem, r)
            if r["kind"] == "HB":
                assert r["criticality"] in ("subcritical", "supercritical"), (p.stem, r)


@pytest.mark.e2e
@pytest.mark.parametrize("path", _models())
def test_zoo_model(path, cli, tmp_path):
    d = runpy.run_path(str(path))
    c = d["CONTINUE"]
    par = c["param"]
    lo, hi = c["range"]
    out = tmp_path / "out"
    r = cli("continue", str(path), "--param", par, "--range", repr(float(lo)),
            repr(float(hi)), "--x0=" + ",".join(repr(float(v)) for v in c["x0"]),
            "--out", str(out), "--quiet")
    assert "Traceback" not in r.stderr, r.stderr[-3000:]
    assert r.returncode == 0, (r.returncode, r.stderr[-3000:], r.stdout[-2000:])
    summary = json.loads((out / "summary.json").read_text())
    found = [sp for sp in summary["special_points"] if sp["kind"] in KINDS]
    pairs, missing, extra = _match(d["REFERENCE"], found, par)

    def show(points):
        return [(p["kind"], p.get("value", p.get(par)), p.get("branch")) for p in points]

    assert not missing, f"reference points not found: {show(missing)}; found {show(found)}"
    assert not extra, f"reported points the reference does not have: {show(extra)}"
    for ref, sp in pairs:
        if ref["kind"] == "HB":
            assert sp.get("criticality") == ref["criticality"], (ref, sp.get("criticality"),
                                                                 sp.get("l1_kuznetsov"))
        if ref.get("period") is not None:
            assert sp.get("period") is not None and _close(sp["period"], ref["period"]), \
                (ref, sp.get("period"))
    # a family that shrank onto a Hopf point is that point's family too: not followed twice
    hbs = [sp for sp in summary["special_points"] if sp["kind"] == "HB"]
    for br in summary["branches"]:
        if br["status"] != "hopf_end" or not hbs:
            continue
        end = br["rows"][-1][par]
        near = min((h for h in hbs if h["label"] != br["from"]),
                   key=lambda h: abs(h[par] - end), default=None)
        twins = [b["label"] for b in summary["branches"]
                 if near is not None and b["from"] == near["label"] and b["kind"] == "cycle"]
        assert not twins, (f"{br['label']} ends at {near['label']} ({par} = {end}), "
                           f"which starts {twins} again")


def test_fold_confirmed_by_a_split_jordan_pair():
    """A fold of cycles whose Jordan pair at 1 the location splits (the crossing
    multiplier sweeps fast: Hodgkin-Huxley's spike orbits at I = 6.2603, pair 0.9896 and
    1.0105 at the located point) is confirmed by the pair's mean; a lone multiplier
    0.98 next to the trivial one, a pair far from 1 and a Hopf-like row are not."""
    from types import SimpleNamespace

    import numpy as np

    from workbench import continuation as cn

    def confirm(mu, kind="LPC", hopf=False):
        stub = SimpleNamespace(_hopf_like=lambda row: hopf, _past_homoclinic=lambda row: False)
        row = {"accurate": True, "multipliers": np.array(mu, complex)}
        return cn.CycleProblem.confirm(stub, kind, row)

    assert confirm([1.01052, 0.9896, 0.0, 0.0])                  # HH's fold: accepted
    assert not confirm([1.01052, 0.9896, 0.0, 0.0], hopf=True)   # a Hopf end is no fold
    assert not confirm([1.0, 0.98, 0.2])                         # mean 0.99: no fold
    assert not confirm([1.15, 0.85, 0.0])                        # split 0.3: no fold
    assert not confirm([1.01052, 0.9896, 0.0], kind="BPC")       # BPC keeps its 1e-3
    assert confirm([1.0, 0.995, 0.3])                            # the old rule still holds


def test_doubled_family_ends_on_the_double_cover():
    """A family of doubled cycles ends ('pd_end') where x(tau + 1/2) - x(tau) shrinks
    below 5 % of its largest along the family (it has reached another PD point of its
    parent: Hodgkin-Huxley's PD bubble between I = 7.8453 and 7.9178), not at its start,
    where the difference grows from zero, nor while it still shrinks from its largest."""
    from types import SimpleNamespace

    import numpy as np

    from workbench import continuation as cn

    mesh = np.linspace(0.0, 1.0, 41)

    def evaluate(w, _mesh, tau):     # x = cos(4 pi tau) + eps cos(2 pi tau), eps = w[0]
        t = np.asarray(tau)
        return (np.cos(4 * np.pi * t) + w[0] * np.cos(2 * np.pi * t))[:, None]

    stub = SimpleNamespace(mesh=mesh, sys=SimpleNamespace(evaluate=evaluate),
                           shift_max=0.0, _last_shift=np.inf)
    ends = [cn.CycleProblem._pd_end(stub, np.array([eps, 0.0]), "p = 1")
            for eps in (0.005, 0.05, 0.3, 0.5, 0.3, 0.1, 0.015, 0.005)]
    assert [e is not None for e in ends] == [False] * 6 + [True, True]
    assert ends[6][0] == "pd_end"


def test_step_failed_hint_names_the_cause():
    """The message of a cycle branch whose steps failed: a resolved orbit with |M| past
    monodromy_max (the Oregonator's canard explosion at f = 0.51254265, |M| = 1e17,
    mesh error 8e-4) is not blamed on the mesh; an unresolved one asks for a finer mesh,
    and for mesh adaptation only where the branch does not adapt already."""
    from types import SimpleNamespace

    import numpy as np

    from workbench import collocation as col
    from workbench import continuation as cn

    def message(mesh_error, big, adapt_every=5):
        problem = SimpleNamespace(kind="cycle", name="f", opts=col.CollocationOptions(),
                                  adapt_every=adapt_every)
        row = {"accurate": False, "trivial_error": 81.0, "monodromy_norm": big,
               "mesh_error": mesh_error}
        fails = [cn._Failed("corrector", "no convergence in 15 iterations")]
        return cn._step_failed_message(problem, np.array([0.0, 0.51254265]), [row], fails,
                                       cn.ContinuationOptions())

    canard = message(8e-4, 9.5e16)
    assert "canard" in canard and "finer mesh" not in canard
    coarse = message(1e-2, 9.5e16)
    assert "finer mesh" in coarse and "adapt_every" not in coarse
    assert "adapt_every" in message(1e-2, 10.0, adapt_every=0)


def test_no_fold_beyond_the_homoclinic_end():
    """A fold located on an orbit that meets the family's homoclinic end (Wilson-Cowan at
    P = 1.0517372: period 10.3 times the first, |M| = 3e14, the parameter 1e-8 from its
    neighbours) is not reported; the same unresolved-multiplier fold at 6.9 times the
    first period (a canard, FitzHugh-Nagumo's at 2.9 times) still is."""
    from types import SimpleNamespace

    import numpy as np

    from workbench import collocation as col
    from workbench import continuation as cn

    stub = SimpleNamespace(period0=2.914, opts=col.CollocationOptions(),
                           _hopf_like=lambda row: False)
    stub._past_homoclinic = lambda row: cn.CycleProblem._past_homoclinic(stub, row)

    def confirm(period):
        row = {"period": period, "monodromy_norm": 3.4e14, "mesh_error": 1e-6,
               "accurate": False, "resolved": True, "multipliers": np.array([3e14, 1.0])}
        return cn.CycleProblem.confirm(stub, "LPC", row)

    assert not confirm(29.913)
    assert confirm(20.0)
