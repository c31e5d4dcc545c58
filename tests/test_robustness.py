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
from conftest import ROOT, copy_results, run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from overrides import draw_value, joint_violations, random_overrides

from workbench import problem as P
from workbench.core import InputError
from workbench.report import atomic_folder, check_target

NAMES = sorted(P.registry())
#: Statuses a legitimate override may end in: success, or a named phenomenon/solve status.
NAMED = ("success", "checks_failed", "no_hopf_point", "no_cycle", "nonsmooth_model",
         "user_points_missing", "bad_interval", "time_limit")


# ------------------------------------------------------------------ checks and overrides
@pytest.mark.e2e
def test_paper_checks_are_not_applicable_when_their_inputs_are_overridden():
    res = P.solve("gritli-hopf", {"k3": 30.0}, fast=True)
    assert res.success, res.message
    na = [c for c in res.checks if c.outcome == "n/a"]
    assert na and all(c.kind == "paper" and "k3" in c.overridden for c in na)
    assert all(c.outcome == "passed" for c in res.checks if c.kind == "method")


@pytest.mark.e2e
def test_a_paper_check_recomputed_at_the_papers_values_still_applies():
    # the paper-I checks recompute at I = paper_I: overriding I1 does not touch them
    res = P.solve("gritli-hopf", {"I1": 0.0315}, fast=True)
    assert res.success
    recomputed = [c for c in res.checks if "at I = paper_I" in c.name]
    assert recomputed and all(c.outcome == "passed" for c in recomputed)


@pytest.mark.e2e
def test_a_removed_phenomenon_is_a_status_with_its_cause():
    res = P.solve("gritli-hopf", {"k4_min": 50.0}, fast=True)
    assert res.status == "no_hopf_point" and "k4_min" in res.message
    res = P.solve("alonso-anticontrol", {"k1_end": -0.5}, fast=True)
    assert res.status == "no_cycle" and "k1_end" in res.message


@pytest.mark.e2e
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


@pytest.mark.e2e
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


@pytest.mark.e2e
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


@pytest.mark.e2e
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
    """Solve in fast mode.  Every drawn value lies inside its documented range (checked
    here), so a refusal is a failure, unless the combination breaks one of the problem's
    documented joint constraints (``overrides.JOINT``, e.g. t_final a multiple of 5 ms):
    then the refusal must be one line naming that parameter, and None is returned."""
    spec = P.get(name)
    values = spec.parameters.values(ov)          # raises if a draw is out of range
    try:
        return P.solve(name, ov, fast=True)
    except InputError as e:
        broken = joint_violations(name, values)
        assert broken, f"a legitimate override {ov} was refused: {e}"
        assert any(re.search(pat, str(e)) for pat in broken), (ov, str(e))
        assert len(str(e).splitlines()) == 1, str(e)
        return None


# one derandomized draw per problem in the default run (each draw runs the whole problem
# in fast mode, and a second draw of the same problem runs the same code path); the slow
# test_random_legitimate_overrides_never_raise_many draws six per problem
@pytest.mark.e2e
@pytest.mark.parametrize("name", [n for n in NAMES
                                  if n not in ("tracking-comparison", "gritli-tracking")])
@settings(max_examples=1, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_legitimate_overrides_never_raise(name, data, tmp_path):
    """Property: any legitimate override runs to a named status and writes its results;
    paper checks whose inputs changed are not applicable."""
    _check_random_override(name, data.draw(st.integers(0, 2 ** 31 - 1)), tmp_path)


# tracking-comparison (the slowest fast mode: ten scenarios, five controllers) is in
# test_random_legitimate_overrides_never_raise_many (slow), with six draws
@pytest.mark.e2e
@pytest.mark.parametrize("name", ["gritli-tracking"])
@settings(max_examples=1, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_legitimate_overrides_never_raise_tracking(name, data, tmp_path):
    """The same property for gritli-tracking (about 20 s a run in fast mode)."""
    _check_random_override(name, data.draw(st.integers(0, 2 ** 31 - 1)), tmp_path)


@pytest.mark.e2e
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
    if res is None:                  # a documented joint constraint broken (_solve)
        return
    assert res.status in NAMED or res.status.startswith("branch_"), (ov, res.message)
    for c in res.checks:
        if c.kind == "paper" and c.inputs is None:
            case = [n for n in ov if spec.parameters[n].role == "case"]
            assert (c.outcome == "n/a") == bool(case), (c, ov)
    folder = P.write(res, tmp_path / name, spec, ov, True, figures=False)
    assert (folder / "summary.json").exists() and (folder / "manifest.json").exists()


#: every problem's parameters, read once (the registry imports every problem script)
SPECS = tuple(P.registry().values())


@given(u=st.floats(0, 1, exclude_max=True), v=st.floats(0, 1, exclude_max=True))
@settings(max_examples=200, deadline=None)
def test_drawn_values_are_legitimate(u, v):
    for spec in SPECS:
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
@pytest.mark.e2e
@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_ends_the_run_and_keeps_the_previous_results(tmp_path, sig, code,
                                                                  hopf_results):
    out = copy_results(hopf_results, tmp_path / "bif")     # a gritli-hopf folder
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
        assert "Traceback" not in err and ("interrupted" in err or "terminated" in err), err
        assert (out / "summary.json").read_bytes() == before
        assert not [q for q in tmp_path.iterdir() if q.name.startswith(".bif.")]


# ------------------------------------------------------------------ other commands
def test_list_into_a_closed_pipe_has_no_traceback():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run(f"{sys.executable} -m workbench list | head -c 10 >/dev/null",
                       shell=True, env=env, capture_output=True, text=True, timeout=60)
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr


@pytest.mark.e2e
def test_show_refuses_another_problems_folder(tmp_path, cli, hopf_results):
    out = copy_results(hopf_results, tmp_path / "h")        # solved by the CLI, fast mode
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


@pytest.mark.e2e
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


# ------------------------------------------------------------------ hostile but fair (issue 23)
#: A CLI run of ``solve gritli-hopf`` whose solve is replaced by an instant fake result
#: (tables from $WB_TABLES, status $WB_STATUS): the real parser, writer, signal handling
#: and exit, in about a second.  argv[1] is a mode: "plain", "hookN-STAGE-SIG" (the
#: writer's test hook sends SIG at STAGE of the N-th swap, default the first),
#: "atexit-SIG" (SIG during shutdown, after the status line).
FAKE_SOLVE = """
import atexit, os, signal, sys
from workbench import problem as P, report as R
from workbench.report import Column, Table
mode, out = sys.argv[1], sys.argv[2]

def fake_solve(name, overrides=None, **kw):
    tables = []
    for tname in os.environ.get("WB_TABLES", "a").split(","):
        t = Table(tname, "fake", [Column("x")])
        t.add(float(os.environ.get("WB_VALUE", "1")))
        tables.append(t)
    return P.ProblemResult(status=os.environ.get("WB_STATUS", "success"), message="fake",
                           name=name, tables=tables, timings={"total": 0.0})

P.solve = fake_solve
if mode.startswith("hook"):
    stage, sig = mode.split("-")[1:]
    nth = [int(mode[4:mode.index("-")] or 1)]

    def hook(s):
        if s == stage:
            nth[0] -= 1
            if nth[0] == 0:
                os.kill(os.getpid(), getattr(signal, sig))

    R._stage_hook = hook
if mode.startswith("atexit-"):
    sig = getattr(signal, mode.split("-")[1])
    atexit.register(lambda: os.kill(os.getpid(), sig))
what = os.environ.get("WB_PROBLEM", "gritli-hopf")
sys.argv = ["workbench", "solve", what, "--quiet", "--out", out]
from workbench.cli import run
run()
"""


def _fake_cli(mode, out, **env):
    e = dict(os.environ, PYTHONPATH=str(ROOT), **env)
    return subprocess.run([sys.executable, "-c", FAKE_SOLVE, mode, str(out)], env=e,
                          capture_output=True, text=True, timeout=300)


def _user_files(out, n=300):
    """A user's folder of n files and a notes file inside a results folder."""
    (out / "mine").mkdir()
    for i in range(n):
        (out / "mine" / f"f{i}.txt").write_text(str(i))
    (out / "notes.txt").write_text("my notes")


def _assert_user_files(out, n=300):
    assert (out / "notes.txt").read_text() == "my notes"
    assert sorted(int(p.stem[1:]) for p in (out / "mine").iterdir()) == list(range(n))
    assert all((out / "mine" / f"f{i}.txt").read_text() == str(i) for i in range(n))


@pytest.mark.parametrize("stage,sig,status,code", [
    ("swapped", "SIGINT", "success", 0), ("carried", "SIGTERM", "checks_failed", 1)])
def test_hostile_a_signal_at_the_swap_keeps_the_users_files_and_says_what_is_on_disk(
        tmp_path, stage, sig, status, code):
    out = tmp_path / "res"
    r = _fake_cli("plain", out, WB_VALUE="1")
    assert r.returncode == 0, r.stderr
    _user_files(out)
    r = _fake_cli(f"hook-{stage}-{sig}", out, WB_VALUE="2", WB_STATUS=status)
    assert "Traceback" not in r.stderr and "left untouched" not in r.stderr, r.stderr
    assert r.returncode == code, r.stderr          # the new results' status, not 130
    assert "new results were written" in r.stderr and str(out) in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    man = json.loads((out / "manifest.json").read_text())
    assert man["status"] == status and "2" in (out / "a.csv").read_text()
    _assert_user_files(out)
    assert [p.name for p in tmp_path.iterdir()] == ["res"]       # nothing left aside
    r = _fake_cli("plain", out, WB_VALUE="3")                    # the next run keeps them
    assert r.returncode == 0 and "3" in (out / "a.csv").read_text()
    _assert_user_files(out)


def test_hostile_solve_all_interrupted_after_two_problems_names_what_it_wrote(tmp_path):
    r = _fake_cli("hook2-carried-SIGINT", tmp_path / "all", WB_PROBLEM="all")
    assert r.returncode == 130 and "Traceback" not in r.stderr, r.stderr
    names = sorted(P.registry())
    written = sorted(p.name for p in (tmp_path / "all").iterdir())
    assert written == names[:2]                      # the third was never started
    line = r.stderr.strip().splitlines()[-1]
    assert all(str(tmp_path / "all" / n) in line for n in names[:2]), line
    assert "the others left untouched" in line


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_hostile_a_signal_during_shutdown_does_not_kill_the_exit(tmp_path, sig):
    r = _fake_cli(f"atexit-{sig}", tmp_path / "res")
    assert r.returncode == 0, (r.returncode, r.stderr)
    assert "gritli-hopf: success" in r.stdout and "Traceback" not in r.stderr


def test_hostile_an_interrupt_before_the_swap_leaves_the_previous_results(tmp_path):
    out = tmp_path / "res"
    assert _fake_cli("plain", out, WB_VALUE="1").returncode == 0
    # the fill's last step, before the swap: the interrupt is recorded by the handler
    code = FAKE_SOLVE.replace("P.solve = fake_solve", "P.solve = fake_solve\n"
                              "_w = R.write_json\n"
                              "def write_json(path, obj):\n"
                              "    _w(path, obj)\n"
                              "    if path.name == 'manifest.json':\n"
                              "        os.kill(os.getpid(), signal.SIGINT)\n"
                              "R.write_json = write_json\nP.write_json = write_json")
    env = dict(os.environ, PYTHONPATH=str(ROOT), WB_VALUE="2")
    r = subprocess.run([sys.executable, "-c", code, "plain", str(out)], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 130 and "left untouched" in r.stderr, r.stderr
    assert "1" in (out / "a.csv").read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["res"]


def test_hostile_a_user_file_with_a_name_the_run_writes_is_refused(tmp_path):
    out = tmp_path / "res"
    assert _fake_cli("plain", out, WB_TABLES="a").returncode == 0
    (out / "b.csv").write_text("my own b")          # a later run writes b.csv
    before = (out / "manifest.json").read_bytes()
    r = _fake_cli("plain", out, WB_TABLES="a,b")
    assert r.returncode == 2 and "b.csv" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert (out / "b.csv").read_text() == "my own b"
    assert (out / "manifest.json").read_bytes() == before      # previous results kept
    assert [p.name for p in tmp_path.iterdir()] == ["res"]


def _dead_pid():
    return subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()


def _results(d, name="summary.json", text="1"):
    (d / name).write_text(text)
    (d / "manifest.json").write_text(json.dumps({"written_by": "iwp-workbench",
                                                 "files": [name]}))


def test_hostile_the_stale_cleanup_never_deletes_the_users_files(tmp_path):
    """A writer killed (kill -9) after its swap left the previous folder, with the
    user's files in it, aside: the next write carries them over, and never deletes a
    folder that still holds anything the workbench did not write."""
    target = tmp_path / "res"
    atomic_folder(target, _results)
    dead = _dead_pid()
    old = tmp_path / f".res.old-{dead}-abc"
    (old / "prev").mkdir(parents=True)
    _results(old / "prev")
    _user_files(old / "prev")
    clash = tmp_path / f".res.old-{dead}-def"         # a user file whose name is taken
    (clash / "prev").mkdir(parents=True)
    _results(clash / "prev")
    (clash / "prev" / "notes.txt").write_text("older notes")
    unknown = tmp_path / f".res.old-{dead}-ghi"       # no prev, something else
    unknown.mkdir()
    (unknown / "thesis.tex").write_text("mine")
    atomic_folder(target, lambda d: _results(d, text="2"))
    assert (target / "summary.json").read_text() == "2"
    _assert_user_files(target)
    assert not old.exists()
    assert (clash / "prev" / "notes.txt").read_text() == "older notes"
    assert (unknown / "thesis.tex").read_text() == "mine"


def test_hostile_early_ctrl_c_during_the_imports_is_one_line(tmp_path):
    """SIGINT while the numerical stack is imported (deterministically: when
    workbench.core is looked up), before main's handlers exist."""
    code = ("import os, signal, sys\n"
            "class Hit:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'workbench.core':\n"
            "            os.kill(os.getpid(), signal.SIGINT)\n"
            "        return None\n"
            "sys.meta_path.insert(0, Hit())\n"
            "sys.argv = ['workbench', 'list']\n"
            "from workbench.cli import run\nrun()\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 130, r.stderr
    assert "Traceback" not in r.stderr and "KeyboardInterrupt" not in r.stderr
    assert r.stderr.strip().splitlines() == ["workbench: interrupted (previous results "
                                             "left untouched)"]
    assert r.stdout == ""                        # stopped before the command ran


def test_hostile_export_into_a_pipe_closed_early_exits_141(tmp_path):
    out = tmp_path / "res"
    assert _fake_cli("plain", out, WB_TABLES="a,b,c").returncode == 0
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = (f"{sys.executable} -m workbench export gritli-hopf --results {out} --format "
           "latex | head -c 10 >/dev/null; echo ${PIPESTATUS[0]}")
    r = subprocess.run(["bash", "-c", cmd], env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.stdout.strip() == "141" and "Traceback" not in r.stderr, r.stderr
    cmd = cmd.replace("head -c 10", "cat")       # a reader that reads it all: 0
    r = subprocess.run(["bash", "-c", cmd], env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.stdout.strip() == "0", r.stderr


def _fake_folder(folder, tables=("a",)):
    """A small results folder written by the workbench's own writer (no solve)."""
    from workbench.report import Column, Table

    ts = []
    for name in tables:
        t = Table(name, "fake", [Column("x")])
        t.add(1.0)
        ts.append(t)
    res = P.ProblemResult(status="success", message="fake", name="fake", tables=ts,
                          timings={"total": 0.0})
    return P.write(res, folder, None, {}, False)


def _main(capsys, *argv):
    from workbench.cli import main

    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("evil", ["ABS", "../../../../escaped/x", "sub/../../x", "..",
                                  ".hidden", "a\nb"])
def test_hostile_export_never_writes_outside_out(tmp_path, capsys, evil):
    folder = _fake_folder(tmp_path / "res")
    evil = str(tmp_path / "escaped" / "x") if evil == "ABS" else evil
    data = json.loads((folder / "tables.json").read_text())
    data["tables"][0]["name"] = evil
    (folder / "tables.json").write_text(json.dumps(data))
    out = tmp_path / "deep" / "er" / "out"
    for fmt in ("md", "latex", "csv"):
        code, _, err = _main(capsys, "export", str(folder), "--format", fmt, "--out",
                             f"{out}/")
        assert code == 2 and "table name" in err and len(err.strip().splitlines()) == 1
    code, _, err = _main(capsys, "show", str(folder))
    assert code == 2 and "table name" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]     # nothing made
    assert not (tmp_path.parent / "escaped").exists()


@pytest.mark.parametrize("where", ["/proc/wb-x", "/sys/wb-x", "LONG"])
def test_hostile_output_paths_the_os_refuses_are_bad_input(tmp_path, capsys, where):
    """continue, sweep and export (and every command that writes) refuse an output path
    the OS will not create, before any work: exit 2 naming the path and the reason."""
    if where == "LONG":
        where = str(tmp_path / ("y" * 300))
        reason = "File name too long"
    else:
        reason = "No such file or directory" if where.startswith("/proc") else \
            "Operation not permitted"
        probe = os.path.join(os.path.dirname(where), ".wb-probe-test")
        try:                                   # the OS's own answer, as the reference
            os.mkdir(probe)
            os.rmdir(probe)
            pytest.skip(f"this OS lets us create folders in {os.path.dirname(where)}")
        except OSError as e:
            reason = os.strerror(e.errno)
    folder = _fake_folder(tmp_path / "res")
    runs = [("continue", str(ROOT / "examples" / "bautin.py"), "--param", "mu", "--range",
             "-0.5", "0.5", "--quiet", "--out", where),
            ("sweep", "gritli-stability-map", "--fast", "--quiet", "--out", where),
            ("export", str(folder), "--format", "md", "--out", where + ".md"),
            ("export", str(folder), "--format", "md", "--out", where + "/"),
            ("solve", "gritli-hopf", "--fast", "--quiet", "--out", where)]
    for argv in runs:
        code, _, err = _main(capsys, *argv)
        assert code == 2, (argv, err)
        assert where[:60] in err and reason in err, (argv, err)
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.e2e
def test_hostile_model_names_become_safe_folder_names(tmp_path):
    """A model named with a slash, a newline, a NUL and 300 characters, with a state
    ``y θ`` and a parameter ``μ_ü #1``: the default folder is one safe name under
    results/, said in one status line, and every exported LaTeX table compiles."""
    from latex import assert_compiles

    name = "a/b\nc\x00d" + "x" * 300
    (tmp_path / "m.py").write_text(
        "import casadi as ca\nimport workbench as wb\n\n\ndef model():\n"
        "    x, y, mu = ca.SX.sym('x'), ca.SX.sym('y θ'), ca.SX.sym('μ_ü #1')\n"
        f"    return wb.Model.from_expressions(name={name!r}, states={{'x': x, 'y θ': y}},\n"
        "        parameters={'μ_ü #1': (mu, -0.5)},\n"
        "        rhs=[mu * x - y - x * (x**2 + y**2), x + mu * y - y * (x**2 + y**2)])\n")
    r = run_cli("continue", "m.py", "--param", "μ_ü #1", "--range", "-0.5", "0.5",
                "--quiet", "--max-steps", "15", cwd=tmp_path)
    assert r.returncode in (0, 1) and "Traceback" not in r.stderr, r.stderr
    made = list((tmp_path / "results").iterdir())
    assert len(made) == 1 and made[0].is_dir()
    folder = made[0].name
    assert folder.startswith("continue-a-b-c-dxxx") and len(folder.encode()) <= 120
    assert json.loads((made[0] / "manifest.json").read_text())["problem"] == \
        f"continue-{name}"                            # the name itself is recorded
    last = r.stdout.strip().splitlines()[-1]
    assert f"-> results/{folder}" in last and "derived from the model name" in last
    assert "\\n" in last and "\x00" not in r.stdout     # one line, escaped
    r = run_cli("export", str(made[0]), "--format", "latex", cwd=tmp_path)
    assert r.returncode == 0 and "y \\ensuremath{\\theta} max" in r.stdout, r.stderr
    assert_compiles(r.stdout, tmp_path / "tex", "continue tables with Unicode names")


def test_safe_name_keeps_plain_names_and_separates_long_ones():
    from workbench.report import safe_name

    assert safe_name("continue-bautin-normal-form") == "continue-bautin-normal-form"
    assert safe_name("continue-y θ") == "continue-y-θ"
    assert safe_name("../..") == "unnamed" and safe_name(".hidden") == "hidden"
    a, b = safe_name("x" * 300 + "1"), safe_name("x" * 300 + "2")
    assert a != b and len(a.encode()) <= 120 and len(b.encode()) <= 120
    assert "/" not in safe_name("a/b") and "\n" not in safe_name("a\nb")
    assert "\x00" not in safe_name("a\x00b")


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


@pytest.mark.e2e
def test_a_removed_phenomenon_keeps_the_stage_timings(tmp_path):
    """A run that ends early (k3 = 50 moves HB2 past k4_end: no supercritical Hopf point)
    still writes the wall time of the stages it ran."""
    spec = P.get("gritli-bifurcation")
    res = P.solve("gritli-bifurcation", {"k3": 50.0}, fast=True)
    assert res.status == "no_hopf_point", res.message
    folder = P.write(res, tmp_path / "out", spec, {"k3": 50.0}, True, figures=False)
    times = json.loads((folder / "manifest.json").read_text())["timings_s"]
    assert {"equilibria", "total"} <= set(times) and times["equilibria"] <= times["total"]
