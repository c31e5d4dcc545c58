"""Off the papers' path: legitimate overrides, foreign output folders, interrupts, files.

These are the tests of the cases a new user tries (issue 10): each asserts the behaviour
a workbench owes its user, not a number.
"""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT, run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from overrides import draw_value, random_overrides

from workbench import problem as P
from workbench.core import InputError
from workbench.report import atomic_folder, check_target

NAMES = sorted(P.registry())
#: Statuses a legitimate override may end in: success, or a named phenomenon/solve status.
NAMED = ("success", "checks_failed", "no_hopf_point", "no_cycle", "nonsmooth_model",
         "user_points_missing", "bad_interval", "time_limit")


# ------------------------------------------------------------------ checks and overrides
def test_paper_checks_are_not_applicable_when_their_inputs_are_overridden():
    res = P.solve("gritli-hopf", {"k3": 30.0}, fast=True)
    assert res.success, res.message
    na = [c for c in res.checks if c.outcome == "n/a"]
    assert na and all(c.kind == "paper" and "k3" in c.overridden for c in na)
    assert all(c.outcome == "passed" for c in res.checks if c.kind == "method")


def test_a_paper_check_recomputed_at_the_papers_values_still_applies():
    # the paper-I checks recompute at I = paper_I: overriding I1 does not touch them
    res = P.solve("gritli-hopf", {"I1": 0.0315}, fast=True)
    assert res.success
    recomputed = [c for c in res.checks if "at I = paper_I" in c.name]
    assert recomputed and all(c.outcome == "passed" for c in recomputed)


def test_a_removed_phenomenon_is_a_status_with_its_cause():
    res = P.solve("gritli-hopf", {"k4_min": 50.0}, fast=True)
    assert res.status == "no_hopf_point" and "k4_min" in res.message
    res = P.solve("alonso-anticontrol", {"k1_end": -0.5}, fast=True)
    assert res.status == "no_cycle" and "k1_end" in res.message


def test_negative_k2_has_one_hopf_point_by_both_methods():
    res = P.solve("gritli-hopf", {"k2": -0.001}, fast=True)
    assert res.success, res.message
    assert len(res.summary["hopf_points"]) == 1 == res.summary["closed_form"]["count"]


@pytest.mark.parametrize("name,param,hint", [("gritli-hopf", "k4", "k4_min"),
                                             ("gritli-bifurcation", "k4", "k4_end"),
                                             ("alonso-anticontrol", "k1", "k1_end")])
def test_overriding_the_swept_parameter_is_refused_with_the_setting_to_use(name, param,
                                                                          hint):
    with pytest.raises(InputError, match=hint):
        P.solve(name, {param: 10.0})


@pytest.mark.parametrize("name,setting,value", [
    ("gritli-bifurcation", "ntst", 40.5), ("gritli-bifurcation", "adapt_every", 2.5),
    ("gritli-bifurcation", "degree", 0.5), ("alonso-identification", "replications", 2.7),
    ("alonso-identification", "belt", 0.5)])
def test_fractions_for_integer_and_flag_settings_are_refused(name, setting, value):
    with pytest.raises(InputError, match=f"parameter {setting} = {value}"):
        P.solve(name, {setting: value})


def test_error_messages_print_plain_numbers():
    with pytest.raises(InputError) as e:
        P.solve("aguilar-two-relay", {"t_final": np.float64(1e300)})
    assert "np.float64" not in str(e.value) and "1e+300" in str(e.value)


def test_the_manifest_records_the_values_used(tmp_path):
    spec = P.get("gritli-hopf")
    res = P.solve("gritli-hopf", {"k4_max": 50.0}, fast=True)
    folder = P.write(res, tmp_path / "h", spec, {"k4_max": 50.0}, True, figures=False)
    man = json.loads((folder / "manifest.json").read_text())
    used = {p["name"]: p["value"] for p in man["parameters"]}
    assert used["k4_max"] == 50.0 and len(used) == len(spec.parameters)
    summ = json.loads((folder / "summary.json").read_text())
    assert all("outcome" in c for c in summ["checks"])
    assert (folder / "checks.csv").exists()


def test_fast_mode_honours_explicit_overrides():
    GB = P.get("gritli-bifurcation").module

    assert P.fast_values(GB.FAST, {"t_fig5": 300.0}, True) == {"t_transient": 30.0,
                                                               "stage_time": 60.0}
    assert P.fast_values(GB.FAST, {"stage_time": 5.0}, True) == {"t_fig5": 150.0,
                                                                 "t_transient": 30.0}
    assert P.fast_values(GB.FAST, {}, False) == {}


#: The stages of gritli-bifurcation that always run, each with its wall time in the
#: manifest (paper_override and fig5 run when the branch reaches the Fig. 4 cycles).
GB_STAGES = ("equilibria", "branch", "cycles", "bpc", "branch_hb1", "branch_bpc", "curves",
             "simulation_diagram")
#: A generous bound on one fast run, in CPU seconds of the process (the wall time on an
#: idle 2-core machine; issue 27: the run at k3 = 30 took 351 s before, with nothing
#: written for minutes). Fast mode's stage budgets are 60 CPU seconds each; on a machine
#: shared with other jobs the wall time stretches, so the bound is on the CPU time.
GB_CPU_S = 240.0


@pytest.mark.parametrize("ov", [
    # k3 = 30: the branch from HB2 folds below k4 = 27.2 and ends on a homoclinic orbit
    # with a cascade of BPC and PD points; the switched branch has NS and PD points where
    # single shooting is ill-conditioned (issue 27)
    pytest.param({"k3": 30.0}, id="k3=30"),
    # k3 = 25: both Hopf points move down (HB2 at k4 = 17.7)
    pytest.param({"k3": 25.0}, id="k3=25", marks=pytest.mark.slow),
    # k1 = 2: HB2 moves past the Fig. 4 values (k4 = 28.56)
    pytest.param({"k1": 2.0}, id="k1=2", marks=pytest.mark.slow)])
def test_gritli_bifurcation_fast_mode_is_bounded_at_other_gains(ov, tmp_path):
    """Fast mode at gains that change the diagram: it ends in a Status with its results
    written and one wall time per stage in the manifest, within GB_CPU_S."""
    from workbench.core import Status

    spec = P.get("gritli-bifurcation")
    t0, c0 = time.perf_counter(), time.process_time()
    res = P.solve("gritli-bifurcation", ov, fast=True)
    folder = P.write(res, tmp_path / "out", spec, ov, True, figures=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert Status.of(res.status) == res.status
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == res.status and summary["branches"]
    assert (folder / "branch.csv").exists() and (folder / "checks.csv").exists()
    man = json.loads((folder / "manifest.json").read_text())
    times = man["timings_s"]
    assert set(GB_STAGES) <= set(times), times
    assert all(times[k] >= 0 for k in GB_STAGES)
    assert sum(times[k] for k in times if k not in ("total", "write")) <= times["total"]
    assert set(GB_STAGES) <= set(man["settings"]["stage_cpu_s"])
    if res.status == "time_limit":      # a stage hit its budget: named, with the setting
        assert "stage '" in res.message and "stage_time" in res.message, res.message
    assert cpu < GB_CPU_S, (cpu, wall, times)


def test_a_stage_that_hits_its_budget_ends_the_run_in_time_limit(tmp_path):
    """A tiny stage budget: every stage stops at it, what was computed is written, and
    the status and message name the stages and the setting to raise."""
    spec = P.get("gritli-bifurcation")
    ov = {"stage_time": 1.0}
    res = P.solve("gritli-bifurcation", ov, fast=True)
    assert res.status in ("time_limit", "branch_time_limit"), res.message
    assert re.search(r"stage '\w+' hit its 1 s budget", res.message), res.message
    assert "raise stage_time" in res.message
    folder = P.write(res, tmp_path / "out", spec, ov, True, figures=False)
    man = json.loads((folder / "manifest.json").read_text())
    assert {"equilibria", "branch"} <= set(man["timings_s"])
    assert man["status"] == res.status


def _solve(name, ov):
    """Solve in fast mode; a joint constraint between parameters (J1 > J2) may refuse a
    combination of individually valid values: that is a one-line InputError naming a
    drawn parameter, and None is returned."""
    try:
        return P.solve(name, ov, fast=True)
    except InputError as e:
        assert any(re.search(rf"\b{k} = ", str(e)) for k in ov), (ov, str(e))
        return None


@pytest.mark.parametrize("name", [n for n in NAMES
                                  if n not in ("tracking-comparison", "gritli-tracking")])
@settings(max_examples=2, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_legitimate_overrides_never_raise(name, data, tmp_path):
    """Property: any legitimate override runs to a named status and writes its results;
    paper checks whose inputs changed are not applicable."""
    _check_random_override(name, data.draw(st.integers(0, 2 ** 31 - 1)), tmp_path)


@pytest.mark.parametrize("name", ["gritli-tracking", "tracking-comparison"])
@settings(max_examples=1, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_legitimate_overrides_never_raise_tracking(name, data, tmp_path):
    """The same property for the two tracking problems (about 20 s a run in fast mode)."""
    _check_random_override(name, data.draw(st.integers(0, 2 ** 31 - 1)), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=6, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_legitimate_overrides_never_raise_many(name, data, tmp_path):
    _check_random_override(name, data.draw(st.integers(0, 2 ** 31 - 1)), tmp_path)


def _check_random_override(name, seed, tmp_path):
    spec = P.get(name)
    ov = random_overrides(spec, np.random.default_rng(seed))
    res = _solve(name, ov)
    if res is None:
        return
    assert res.status in NAMED or res.status.startswith("branch_"), (ov, res.message)
    for c in res.checks:
        if c.kind == "paper" and c.inputs is None:
            case = [n for n in ov if spec.parameters[n].role == "case"]
            assert (c.outcome == "n/a") == bool(case), (c, ov)
    folder = P.write(res, tmp_path / name, spec, ov, True, figures=False)
    assert (folder / "summary.json").exists() and (folder / "manifest.json").exists()


@given(u=st.floats(0, 1, exclude_max=True), v=st.floats(0, 1, exclude_max=True))
@settings(max_examples=200, deadline=None)
def test_drawn_values_are_legitimate(u, v):
    for spec in P.registry().values():
        for p in spec.parameters:
            p.validate(draw_value(p, u, v))      # raises if the draw is out of range


# ------------------------------------------------------------------ output folders
def test_a_foreign_out_folder_is_refused_and_left_intact(tmp_path, cli):
    out = tmp_path / "thesis"
    out.mkdir()
    (out / "thesis.tex").write_text("my thesis")
    (out / "data.csv").write_text("1,2")
    r = cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(out))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "--out" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == ["data.csv", "thesis.tex"]
    f = tmp_path / "file.txt"
    f.write_text("keep")
    r = cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(f))
    assert r.returncode == 2 and f.read_text() == "keep"


def test_user_files_inside_a_results_folder_survive_a_rewrite(tmp_path):
    def fill(d, text):
        (d / "summary.json").write_text(text)
        (d / "manifest.json").write_text(json.dumps({"written_by": "iwp-workbench",
                                                     "files": ["summary.json"]}))

    target = tmp_path / "res"
    atomic_folder(target, lambda d: fill(d, "1"))
    (target / "notes.txt").write_text("mine")
    atomic_folder(target, lambda d: fill(d, "2"))
    assert (target / "summary.json").read_text() == "2"
    assert (target / "notes.txt").read_text() == "mine"
    assert oct(target.stat().st_mode & 0o777) != oct(0o700)


def test_stale_temporary_folders_of_dead_writers_are_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = tmp_path / f".res.tmp-{dead}-abc123"
    stale.mkdir()
    (stale / "half.csv").write_text("x")
    other = tmp_path / ".unrelated"
    other.mkdir()
    atomic_folder(tmp_path / "res", lambda d: (d / "manifest.json").write_text(
        json.dumps({"written_by": "iwp-workbench"})))
    assert not stale.exists() and other.exists()


def test_concurrent_writers_to_one_folder_never_raise(tmp_path):
    code = ("import json, sys\nfrom workbench.report import atomic_folder\n"
            "for i in range(15):\n"
            "    atomic_folder(sys.argv[1], lambda d: (d / 'manifest.json').write_text("
            "json.dumps({'written_by': 'iwp-workbench', 'i': i})))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "res")], env=env,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    errs = [p.communicate(timeout=120)[1] for p in procs]
    assert all(p.returncode == 0 for p in procs), errs
    assert json.loads((tmp_path / "res" / "manifest.json").read_text())["i"] == 14
    assert [p.name for p in tmp_path.iterdir()] == ["res"]


def test_check_target_accepts_absent_empty_and_results_folders(tmp_path):
    check_target(tmp_path / "absent")
    (tmp_path / "empty").mkdir()
    check_target(tmp_path / "empty")
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="a file"):
        check_target(tmp_path / "f" / "below")


# ------------------------------------------------------------------ interrupts
@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_ends_the_run_and_keeps_the_previous_results(tmp_path, sig, code):
    out = tmp_path / "bif"
    r = run_cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr
    before = (out / "summary.json").read_bytes()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    rng = np.random.default_rng(int(sig))
    for delay in rng.uniform(1.5, 4.0, 2):
        p = subprocess.Popen([sys.executable, "-m", "workbench", "solve",
                              "gritli-bifurcation", "--fast", "--quiet", "--out", str(out)],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
        time.sleep(delay)
        p.send_signal(sig)
        _, err = p.communicate(timeout=120)
        assert p.returncode == code, err
        assert "Traceback" not in err and "interrupted" in err or "terminated" in err
        assert (out / "summary.json").read_bytes() == before
        assert not [q for q in tmp_path.iterdir() if q.name.startswith(".bif.")]


# ------------------------------------------------------------------ other commands
def test_list_into_a_closed_pipe_has_no_traceback():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run(f"{sys.executable} -m workbench list | head -c 10 >/dev/null",
                       shell=True, env=env, capture_output=True, text=True, timeout=60)
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr


def test_show_refuses_another_problems_folder(tmp_path, cli):
    out = tmp_path / "h"
    assert cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(out)).returncode == 0
    r = cli("show", "alonso-anticontrol", "--results", str(out))
    assert r.returncode == 2 and "gritli-hopf" in r.stderr
    for args in (["--out", str(tmp_path / "missing" / "t.tex")],
                 ["--out", str(tmp_path / "h" / "summary.json" / "t.tex")],
                 ["--out", str(tmp_path / "h")], ["--format", "md"]):
        fmt = [] if "--format" in args else ["--format", "latex"]
        r = cli("export", "gritli-hopf", "--results", str(out), *fmt, *args)
        assert "Traceback" not in r.stderr, (args, r.stderr)
    assert (tmp_path / "missing" / "t.tex").exists()
    r = cli("export", "gritli-hopf", "--results", str(out), "--format", "csv", "--out",
            str(tmp_path / "all.csv"))
    assert r.returncode == 2 and "folder" in r.stderr
    r = cli("export", "gritli-hopf", "--results", str(out), "--format", "csv", "--out",
            str(tmp_path / "csv") + "/")
    assert r.returncode == 0 and (tmp_path / "csv" / "hopf_points.csv").exists()


@pytest.mark.parametrize("name,ov", [
    ("gritli-hopf", {"k3": 35.0}),
    pytest.param("gritli-tracking", {}, marks=pytest.mark.slow),
    pytest.param("alonso-identification", {}, marks=pytest.mark.slow),
    pytest.param("tracking-comparison", {}, marks=pytest.mark.slow)])
def test_the_same_run_gives_the_same_bytes(tmp_path, name, ov):
    """summary.json, every table and every figure are byte-identical across two runs with
    the same seed (wall times, solver times among them, live in the manifest only)."""
    spec = P.get(name)
    folders = [P.write(P.solve(name, ov, fast=True, seed=3), tmp_path / f"run{i}", spec, ov,
                       True) for i in range(2)]
    names = sorted(p.name for p in folders[0].iterdir() if p.name != "manifest.json")
    assert names and names == sorted(p.name for p in folders[1].iterdir()
                                     if p.name != "manifest.json")
    for n in names:
        assert (folders[0] / n).read_bytes() == (folders[1] / n).read_bytes(), n


def test_a_stage_budget_caps_the_solvers_and_names_the_stage():
    """Timer/Stage: the budget counts CPU seconds; cap() lowers a solver's own limit to
    what is left (never below the floor, never above the solver's own), cut() is
    reported with the stage and the setting; without a budget nothing changes."""
    timer = P.Timer(0.2, "stage_time")
    with timer("idle") as stage:
        # 0.2 s left, below the 1 s floor: the floor, stretched by the slowdown
        assert stage.cap(60.0) == pytest.approx(stage.slowdown(), rel=1e-2)
        assert stage.cap(0.5, floor=0.01) <= 0.5 * stage.slowdown() * 1.01
        assert not stage.expired and stage.capped(60.0) and not stage.capped(0.1)
    with timer("busy") as stage:
        x = 0.0
        while not stage.expired:         # burn CPU until the budget is used up
            x += sum(i * i for i in range(1000))
        assert stage.used() >= 0.2 and stage.left() == 0.0
        assert stage.cap(60.0, floor=1.0) == pytest.approx(1.0 * stage.slowdown())
        stage.cut("the rest not computed")
    assert set(timer.total()) == {"idle", "busy", "total"}
    assert timer.cpu["busy"] >= 0.2 and timer.times["busy"] > 0
    msg = timer.limit_message()
    assert "stage 'busy' hit its 0.2 s budget (the rest not computed)" in msg
    assert "raise stage_time" in msg and "idle" not in msg
    free = P.Timer()
    with free("any") as stage:
        assert stage.left() == float("inf")
        assert stage.cap(7.0) == pytest.approx(7.0 * stage.slowdown(), rel=1e-2)
    assert free.limit_message() == ""


def test_a_removed_phenomenon_keeps_the_stage_timings(tmp_path):
    """A run that ends early (k3 = 50 moves HB2 past k4_end: no supercritical Hopf point)
    still writes the wall time of the stages it ran."""
    spec = P.get("gritli-bifurcation")
    res = P.solve("gritli-bifurcation", {"k3": 50.0}, fast=True)
    assert res.status == "no_hopf_point", res.message
    folder = P.write(res, tmp_path / "out", spec, {"k3": 50.0}, True, figures=False)
    times = json.loads((folder / "manifest.json").read_text())["timings_s"]
    assert {"equilibria", "total"} <= set(times) and times["equilibria"] <= times["total"]
