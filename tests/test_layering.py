"""Dependency direction: the toolkit (every module of workbench/ outside workbench/papers/)
imports no paper and no problem script, and names neither as a string, nor in a comment
or a docstring; the papers reach the toolkit only through their registration
(workbench.plugins)."""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "workbench"
FORBIDDEN_STRINGS = ("workbench.papers", "problems/")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The absolute module an ``import from`` statement names."""
    if not node.level:
        return node.module or ""
    base = module.split(".")
    base = base if is_package else base[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _forbidden(name: str) -> bool:
    return (name == "workbench.papers" or name.startswith("workbench.papers.")
            or name == "problems" or name.startswith("problems."))


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Each import of a paper or a problem, and each string naming one, in ``source``."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [f"line {node.lineno}: import {a.name}" for a in node.names
                    if _forbidden(a.name)]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node, module, is_package)
            names = [base] + [f"{base}.{a.name}" for a in node.names]
            out += [f"line {node.lineno}: from {base} import {n.rsplit('.', 1)[-1]}"
                    for n in names if _forbidden(n)][:1]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            out += [f"line {node.lineno}: string naming {s!r}" for s in FORBIDDEN_STRINGS
                    if s in node.value]
    return out


TOOLKIT = sorted(p for p in ROOT.rglob("*.py") if "papers" not in p.relative_to(ROOT).parts)


def test_the_toolkit_is_every_module_outside_papers():
    names = {_module_name(p) for p in TOOLKIT}
    assert {"workbench", "workbench.problem", "workbench.models", "workbench.cli.data",
            "workbench.sweeps", "workbench.plotting", "workbench.plugins"} <= names
    assert not any(n.startswith("workbench.papers") for n in names)


@pytest.mark.parametrize("path", TOOLKIT, ids=lambda p: str(p.relative_to(ROOT.parent)))
def test_no_toolkit_module_knows_a_paper_or_a_problem(path):
    found = violations(path.read_text(encoding="utf-8"), _module_name(path),
                       path.name == "__init__.py")
    assert not found, f"{path.relative_to(ROOT.parent)}: " + "; ".join(found)


@pytest.mark.parametrize("source, module, package", [
    ("from .papers import REFERENCES", "workbench.problem", False),
    ("from ..papers.gritli.optimal import CONTROLLERS", "workbench.cli.problems", False),
    ("from . import papers", "workbench.problem", False),
    ("from .. import papers", "workbench.cli", True),
    ("from workbench.papers.alonso import identification", "workbench.plotting", False),
    ("import workbench.papers.gritli", "workbench.sweeps", False),
    ("import problems.gritli_hopf", "workbench.problem", False),
    ("def f():\n    from ..papers import x\n", "workbench.cli.data", False),
    ("X = 'workbench.papers.gritli.sweeps:BASIN'", "workbench.sweeps", False),
    ("D = Path(__file__).parent / 'problems/'", "workbench.problem", False),
])
def test_the_checker_finds_each_kind_of_violation(source, module, package):
    assert violations(source, module, package)


@pytest.mark.parametrize("source, module, package", [
    ("from .plugins import registry", "workbench.problem", False),
    ("from .. import problem as P", "workbench.cli.problems", False),
    ("from .models.base import Model", "workbench", True),
    ("X = 'the named problems'", "workbench.problem", False),
])
def test_the_checker_passes_the_toolkits_own_imports(source, module, package):
    assert not violations(source, module, package)


#: What names a paper or a problem in text: each paper's package under workbench/papers/
#: (its first author: gritli, ...) and each problem script's name, with - or _ (read from
#: the tree, so that a new paper or problem is covered without editing this list).
PROBLEMS = sorted(p.stem for p in (ROOT.parent / "problems").glob("*.py")
                  if not p.stem.startswith("_"))
PAPER_NAMES = sorted({p.name for p in (ROOT / "papers").iterdir()
                      if (p / "__init__.py").is_file()}
                     | set(PROBLEMS) | {s.replace("_", "-") for s in PROBLEMS})
_NAMED = re.compile(r"(?<![\w-])(" + "|".join(sorted(map(re.escape, PAPER_NAMES), key=len,
                                                      reverse=True)) + r")(?!\w)", re.I)


def named_papers(source: str) -> list[str]:
    """Each paper or problem name (:data:`PAPER_NAMES`, any case, as a whole word) in a
    comment, a docstring or another string of ``source``."""
    out = []
    text = (tokenize.COMMENT, tokenize.STRING, getattr(tokenize, "FSTRING_MIDDLE", -1))
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in text:
            out += [f"line {tok.start[0] + tok.string[:m.start()].count(chr(10))}: "
                    f"{m.group(0)!r}" for m in _NAMED.finditer(tok.string)]
    return out


def test_the_names_cover_every_paper_and_problem():
    assert {"gritli", "alonso", "aguilar", "gritli-hopf", "gritli_hopf",
            "tracking-comparison"} <= set(PAPER_NAMES)


@pytest.mark.parametrize("path", TOOLKIT, ids=lambda p: str(p.relative_to(ROOT.parent)))
def test_no_toolkit_comment_or_docstring_names_a_paper_or_a_problem(path):
    """The toolkit is general: an example, a reference or a measurement in its text is
    restated without the paper's or the problem's name."""
    found = named_papers(path.read_text(encoding="utf-8"))
    assert not found, f"{path.relative_to(ROOT.parent)}: " + "; ".join(found)


@pytest.mark.parametrize("source", [
    "# near the fold of gritli-bifurcation\nx = 1\n",
    'def f():\n    """Conditions (75) of Gritli 2017."""\n',
    "ref = 'Aguilar et al. (7)'\n",
    "s = f'{x} as in alonso_anticontrol'\n",
    '"""Module notes.\n\nThe ALONSO model."""\n',
])
def test_the_text_checker_finds_each_kind_of_naming(source):
    assert named_papers(source)


@pytest.mark.parametrize("source", [
    "# a fold of cycles next to a branch point\nx = 1\n",
    "gritli_x = 1  # a code name, not text\n",
    "s = 'the tracking comparison of a registered problem'\n",
    "s = 'agritlix'\n",
])
def test_the_text_checker_passes_general_text(source):
    assert not named_papers(source)


def test_the_papers_reach_the_toolkit_through_the_entry_point():
    """The registry the toolkit reads is what workbench.papers.register put there."""
    from workbench import plugins
    from workbench.models import names

    reg = plugins.registry()
    assert {"gritli", "alonso", "aguilar"} <= set(names())
    assert plugins.resolve(reg.models["gritli"]).__name__.startswith("workbench.papers.")
    assert any((d / "gritli_hopf.py").is_file() for d in reg.problem_dirs)
    assert {"gritli-stability-map", "tracking-monte-carlo", "gritli-basin"} <= set(reg.sweeps)
    assert "gritli2017" in reg.references and "tracking" in reg.comparisons


# ------------------------------------------------------------------ status hygiene
def _is_text(node: ast.AST | None) -> bool:
    """A string literal or an f-string, or a conditional choosing between them."""
    if isinstance(node, ast.IfExp):
        return _is_text(node.body) or _is_text(node.orelse)
    return isinstance(node, ast.JoinedStr) or (isinstance(node, ast.Constant)
                                                and isinstance(node.value, str))


def string_statuses(source: str) -> list[str]:
    """Each status made from a string in ``source``: ``status="..."`` keywords,
    ``status = "..."`` and ``status, msg = "...", ...`` assignments."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call):
            out += [f"line {node.lineno}: status={ast.unparse(k.value)}"
                    for k in node.keywords if k.arg == "status" and _is_text(k.value)]
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name) and target.id == "status" and _is_text(
                        node.value):
                    out.append(f"line {node.lineno}: status = {ast.unparse(node.value)}")
                elif (isinstance(target, ast.Tuple) and isinstance(node.value, ast.Tuple)
                      and len(target.elts) == len(node.value.elts)):
                    out += [f"line {node.lineno}: status = {ast.unparse(v)}"
                            for t, v in zip(target.elts, node.value.elts, strict=True)
                            if isinstance(t, ast.Name) and t.id == "status" and _is_text(v)]
    return out


STATUS_FILES = sorted(ROOT.rglob("*.py"))


@pytest.mark.parametrize("path", STATUS_FILES, ids=lambda p: str(p.relative_to(ROOT.parent)))
def test_statuses_are_members_never_strings(path):
    found = string_statuses(path.read_text(encoding="utf-8"))
    assert not found, f"{path.relative_to(ROOT.parent)}: " + "; ".join(found)


@pytest.mark.parametrize("source", [
    'r = Result(status="success", message="")',
    'r = Result(status=f"branch_{b.status}", message="")',
    'status = "success" if ok else "not_converged"',
    'status, msg = "zeno", "events accumulate"',
    'raise Stop(status=f"branch_{s}")',
])
def test_the_status_checker_finds_strings(source):
    assert string_statuses(source)


def test_the_status_checker_passes_members():
    assert not string_statuses("status = Status.SUCCESS if ok else Status.NOT_CONVERGED\n"
                               "r = Result(status=b.status.for_run(), message='')\n"
                               "status, msg = Status.ZENO, 'events accumulate'")


def test_solver_and_run_statuses_are_told_apart():
    from workbench.core import Status

    assert Status.STEP_FAILED.level == "solver" and Status.ZENO.level == "solver"
    assert Status.CHECKS_FAILED.level == "run" and Status.POINTS_FAILED.level == "run"
    assert Status.SUCCESS.level == "any"
    # every branch_ member is the run-level form of a solver-level member
    for m in Status:
        if m.value.startswith("branch_") and m is not Status.BRANCH_ENDED:
            base = Status(m.value.removeprefix("branch_"))
            assert m.level == "run" and base.for_run() is m
    assert Status.SUCCESS.for_run() is Status.SUCCESS
    assert Status.NO_CYCLE.for_run() is Status.NO_CYCLE
    # a legitimate end without its own run-level member is "branch_ended" (the message
    # names the cause), never a string that is no Status
    assert Status.HOMOCLINIC.for_run() is Status.BRANCH_ENDED
    assert Status.ZENO.for_run() is Status.BRANCH_ENDED
    # the string values are what summary.json files hold: unchanged
    assert Status.BRANCH_STEP_FAILED == "branch_step_failed" and Status.SUCCESS == "success"


def test_the_plugins_load_only_when_a_registry_is_asked():
    """Importing the toolkit imports no paper; the first question to a registry does."""
    import subprocess
    import sys

    code = ("import sys, workbench, workbench.models, workbench.sweeps, workbench.problem, "
            "workbench.cli\n"
            "assert not [m for m in sys.modules if m.startswith('workbench.papers')], 1\n"
            "from workbench.models import gritli\n"
            "assert gritli.__name__ == 'workbench.papers.gritli.model', gritli.__name__\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
