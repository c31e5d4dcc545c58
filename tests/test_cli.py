"""The command line: listing, bad input (one line, exit 2, no traceback), atomic results."""

import json

import pytest

from workbench.problem import registry


def test_list_names_every_problem(cli):
    r = cli("list")
    assert r.returncode == 0
    for name in registry():
        assert name in r.stdout


@pytest.mark.parametrize("args,needle", [
    (["solve", "no-such-problem"], "problem = 'no-such-problem'"),
    (["solve", "gritli-hopf", "--set", "mass=1"], "--set name = 'mass'"),
    (["solve", "gritli-hopf", "--set", "m1=heavy"], "--set m1 = 'heavy'"),
    (["solve", "gritli-hopf", "--set", "m1=-2"], "parameter m1 = -2.0"),
    (["solve", "gritli-hopf", "--set", "I2"], "--set = 'I2'"),
    (["solve", "gritli-hopf", "--seed", "-3"], "seed = -3"),
    (["show", "gritli-hopf", "--results", "/nonexistent"], "results folder"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_is_one_line_exit_2(cli, args, needle, tmp_path):
    r = cli(*args, "--quiet", cwd=tmp_path) if args[0] == "solve" else cli(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert needle in lines[0]


@pytest.mark.e2e
def test_solve_show_export_and_override(cli, tmp_path):
    out = tmp_path / "hopf"
    r = cli("solve", "gritli-hopf", "--fast", "--quiet", "--out", str(out),
            "--set", "I1=0.04")
    assert r.returncode == 0, r.stdout + r.stderr
    man = json.loads((out / "manifest.json").read_text())
    assert man["overrides"] == {"I1": 0.04}
    for key in ("packages", "git", "timings_s", "parameters", "conventions", "tolerances",
                "seed"):
        assert key in man
    summ = json.loads((out / "summary.json").read_text())
    assert [h["criticality"] for h in summ["hopf_points"]] == ["subcritical", "supercritical"]
    for ext in ("pdf", "png"):
        assert (out / f"stability_chart.{ext}").stat().st_size > 1000
    r = cli("show", "gritli-hopf", "--results", str(out))
    assert r.returncode == 0 and "Hopf points" in r.stdout
    # the caption says what the numbers are for: not "Table 1 values" under an override
    assert "with I1 = 0.04; otherwise Table 1 values" in r.stdout
    tex = tmp_path / "t.tex"
    r = cli("export", "gritli-hopf", "--format", "latex", "--table", "hopf_points",
            "--results", str(out), "--out", str(tex))
    assert r.returncode == 0
    body = tex.read_text()
    assert r"\toprule" in body and r"\label{tab:gritli-hopf:hopf_points}" in body
    assert r"\si{\per\second}" in body and r"\num{" in body
    # one file per table into a folder; Markdown by its short name; tabular only
    r = cli("export", "gritli-hopf", "--format", "md", "--results", str(out),
            "--out", str(tmp_path / "md") + "/")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "md").iterdir()) == [
        "checks.md", "hopf_points.md", "paper_comparison.md", "routh.md"]
    r = cli("export", "gritli-hopf", "--format", "latex", "--tabular-only", "--table",
            "routh", "--results", str(out))
    assert r.returncode == 0 and r"\begin{tabular}" in r.stdout
    assert r"\begin{table" not in r.stdout and r"\caption" not in r.stdout
    r = cli("export", "gritli-hopf", "--format", "csv", "--results", str(out),
            "--out", str(tmp_path / "all.csv"))
    assert r.returncode == 2 and "a folder ending in '/'" in r.stderr
    assert not (tmp_path / "all.csv").exists()
    r = cli("export", "gritli-hopf", "--format", "csv", "--tabular-only",
            "--results", str(out))
    assert r.returncode == 2 and "--tabular-only" in r.stderr


def test_readme_quick_start_has_exactly_two_commands_and_ci_runs_the_second():
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    text = (root / "README.md").read_text()
    block = text.split("## Quick start", 1)[1].split("```", 2)[1]
    cmds = [ln for ln in block.splitlines() if ln.strip()]
    assert len(cmds) == 2
    assert "workbench solve all" in cmds[0] and "pytest" in cmds[1]
    ci = (root / ".ci" / "run").read_text()
    assert "sed -n 2p" in ci and "bash -c" in ci


def test_list_imports_no_problem_script_and_no_solver(tmp_path):
    """`workbench list` reads NAME/DESCRIPTION without importing the scripts (fast)."""
    import subprocess
    import sys

    code = ("import sys, io, contextlib; from workbench.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()): main(['list'])\n"
            "print(sorted(m for m in sys.modules if m.startswith('workbench_problem_')"
            " or m in ('cvxpy', 'control', 'matplotlib')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


@pytest.mark.e2e
def test_user_problems_register_by_path(cli, tmp_path, monkeypatch):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "toy.py").write_text(
        'NAME = "toy-problem"\nDESCRIPTION = "a user problem"\n'
        "from workbench.models.base import setting\n"
        'PARAMETERS = [setting("a", 1.0, "-", "user", "a number", 0.0, 10.0)]\n'
        "def main(params=None, *, fast=False, seed=None, progress=None):\n"
        "    from workbench.problem import ProblemResult, close\n"
        "    a = (params or {}).get('a', 1.0)\n"
        "    return ProblemResult(status='success', message='ok', name=NAME, params={'a': a},\n"
        "                         checks=[close('a * 2 / 2 == a', a * 2 / 2, a, 1e-15)])\n")
    import os
    env_cli = dict(os.environ, WORKBENCH_PROBLEMS=str(folder))
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "workbench", "list"], capture_output=True,
                       text=True, env=env_cli, cwd=tmp_path, timeout=60)
    assert "toy-problem" in r.stdout and "a user problem" in r.stdout
    r = subprocess.run([sys.executable, "-m", "workbench", "solve", "toy-problem", "--set",
                        "a=3", "--out", str(tmp_path / "o"), "--quiet"], capture_output=True,
                       text=True, env=env_cli, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["status"] == "success"


def test_show_and_export_read_any_results_folder(cli, tmp_path):
    """compare-* and identify-* folders are not named problems: show and export find them
    under results/ by name, or by path."""
    from workbench import problem as P
    from workbench.report import Column, Table

    t = Table("fit_percent", "Fit", [Column("signal", symbols=True),
                                     Column("fit", "%", ".2f")])
    t.add("q1", 97.5)
    res = P.ProblemResult(status="success", message="ok", name="identify-run", tables=[t],
                          timings={"total": 0.1})
    P.write(res, tmp_path / "results" / "identify-run", None, {}, False)
    r = cli("show", "identify-run", cwd=tmp_path)
    assert r.returncode == 0 and "97.50" in r.stdout, r.stderr
    r = cli("export", str(tmp_path / "results" / "identify-run"), "--format", "latex")
    assert r.returncode == 0 and r"\label{tab:identify-run:fit_percent}" in r.stdout
    r = cli("show", "compare-nothing", cwd=tmp_path)
    assert r.returncode == 2 and "identify-run" in r.stderr    # says what there is


# ------------------------------------------------ issue 23: negative numbers are values
@pytest.mark.parametrize("argv, dest, value", [
    (["continue", "m.py", "--param", "p", "--range", "-1e6", "1e6"], "range", ["-1e6", "1e6"]),
    (["continue", "m.py", "--param", "p", "--range", "-1E+06", "-.5"], "range",
     ["-1E+06", "-.5"]),
    (["continue", "m.py", "--param", "p", "--range", "-inf", "-1_000"], "range",
     ["-inf", "-1_000"]),
    (["continue", "m.py", "--param", "p", "--range", "0", "1", "--x0", "-1e-3,0"], "x0",
     "-1e-3,0"),
    (["continue", "m.py", "--param", "p", "--range", "0", "1", "--x0", "-1.,-2e-1"], "x0",
     "-1.,-2e-1"),
    (["continue", "m.py", "--param", "p", "--range", "0", "1", "--set", "a=-1"], "set",
     ["a=-1"]),
    (["continue", "m.py", "--param", "p", "--range", "0", "1", "--ds-max", "-1e-2"],
     "ds_max", -0.01),
    (["sweep", "s", "--grid", "k=-1:1:5"], "grid", ["k=-1:1:5"]),
    (["sweep", "s", "--grid", "-1e-3:1:5"], "grid", ["-1e-3:1:5"]),
    (["sweep", "s", "--set", "k4=-1e-3"], "set", ["k4=-1e-3"]),
    (["identify", "f.csv", "--t-start", "-2.5e-1"], "t_start", -0.25),
])
def test_negative_numbers_in_any_notation_are_values(argv, dest, value):
    from workbench.cli import build_parser

    assert getattr(build_parser().parse_args(argv), dest) == value


def test_options_are_still_options():
    from workbench.cli import build_parser
    from workbench.core import InputError

    with pytest.raises(InputError, match="expected 2 arguments"):
        build_parser().parse_args(["continue", "m.py", "--param", "p", "--range", "-1e6",
                                   "--quiet"])
    with pytest.raises(InputError, match="unrecognized arguments: -x"):
        build_parser().parse_args(["sweep", "s", "-x"])


@pytest.mark.parametrize("args, needle", [
    # --range and --x0 parsed: the run reaches the check of x0's length
    (["continue", "examples/bautin.py", "--param", "mu", "--range", "-1e6", "-1e5",
      "--x0", "-1e-3,0,5", "--quiet"], "--x0"),
    (["continue", "examples/bautin.py", "--param", "mu", "--range", "1e6", "-1e6",
      "--quiet"], "LO < HI"),
    (["sweep", "gritli-stability-map", "--grid", "m1=-1e-3:1:5", "--grid", "k4=1:2:3",
      "--quiet"], "--grid m1=-0.001:1:5: parameter m1"),
])
def test_negative_numbers_reach_the_commands(tmp_path, args, needle, capsys):
    from pathlib import Path

    from workbench.cli import main

    root = Path(__file__).resolve().parent.parent
    args = [str(root / a) if a.startswith("examples/") else a for a in args]
    code = main([*args, "--out", str(tmp_path / "o")])
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and needle in lines[0], lines
    assert "expected one argument" not in lines[0]
    assert "expected 2 arguments" not in lines[0]
