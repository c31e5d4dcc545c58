"""The problem skeleton: :class:`workbench.problem.ProblemRun` builds the same
:class:`ProblemResult` a problem built by hand, and every problem's ``main`` reads
compute -> check -> tabulate -> draw in at most 80 lines."""

import ast
import time
from pathlib import Path

import pytest

from workbench import problem as P
from workbench.models.base import Parameter
from workbench.report import Column

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"
MAX_MAIN = 80


def _main_length(path: Path) -> int:
    """Lines of the module-level ``main`` (decorators and signature included)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    assert len(mains) == 1, f"{path.name}: one module-level main()"
    node = mains[0]
    start = min([node.lineno] + [d.lineno for d in node.decorator_list])
    return node.end_lineno - start + 1


@pytest.mark.parametrize("path", [
    pytest.param(p, id=p.name)
    for p in sorted(PROBLEMS.glob("*.py")) if not p.name.startswith("_")])
def test_main_is_at_most_80_lines(path):
    n = _main_length(path)
    assert n <= MAX_MAIN, f"{path.name}: main() is {n} lines (at most {MAX_MAIN})"


def test_main_length_counts_the_whole_function(tmp_path):
    """The measure itself: a 3-line main measures 3, a decorated one counts the
    decorator, and a module without main is refused."""
    f = tmp_path / "p.py"
    f.write_text("X = 1\n\ndef main():\n    a = 1\n    return a\n")
    assert _main_length(f) == 3
    f.write_text("import functools\n@functools.cache\ndef main():\n    return 1\n")
    assert _main_length(f) == 3
    f.write_text("def other():\n    return 1\n")
    with pytest.raises(AssertionError):
        _main_length(f)


PARAMS = [Parameter("a", 2.0, "-", "test", "model parameter"),
          Parameter("n", 10, "-", "test", "a setting", lower=0, upper=100,
                    lower_strict=False, kind="int", role="numerics")]


def _run(params=None, fast=False, **kw):
    lines = []
    run = P.ProblemRun("demo", PARAMS, params, fast=fast, seed=3, progress=lines.append,
                       **kw)
    return run, lines


def test_values_and_fast_settings_honour_what_the_user_set():
    run, _ = _run()
    assert run.values == {"a": 2.0, "n": 10} and run.setting("n", fast=2) == 10
    run, _ = _run(fast=True)
    assert run.setting("n", fast=2) == 2 and run.setting("n") == 10
    run, _ = _run({"n": 7}, fast=True)
    assert run.setting("n", fast=2) == 7          # typed by the user: never dropped
    run, _ = _run(fast=True, fast_defaults={"n": 4})
    assert run.values["n"] == 4
    run, _ = _run({"n": 7}, fast=True, fast_defaults={"n": 4})
    assert run.values["n"] == 7
    assert run.inputs("defaults", names=("a",)) == "defaults"   # only n was set
    assert _run()[0].inputs("defaults") == "defaults"
    run, _ = _run({"a": 3.0})
    assert run.inputs("defaults") != "defaults" and "3" in run.inputs("defaults")


def test_checks_are_the_same_records_as_close_and_check():
    run, _ = _run()
    a = run.check("rel", 1.0 + 1e-9, 1.0, 1e-8)
    b = run.check("abs", 0.5, 0.0, 0.1, relative=False, note="n")
    q = run.claim("claim", 1 < 2, 3, 4, None, "why", kind="paper", inputs=("a",))
    assert a == P.close("rel", 1.0 + 1e-9, 1.0, 1e-8) and a.passed
    assert b == P.close("abs", 0.5, 0.0, 0.1, False, "n") and not b.passed
    assert q == P.Check("claim", True, 3, 4, None, "why", "paper", ("a",))
    pre = P.Check("given", False)
    assert run.add_check(pre) is pre
    assert run.checks == [a, b, q, pre]
    with pytest.raises(ValueError, match="kind"):
        run.claim("bad kind", True, kind="other")


def test_result_holds_everything_recorded_in_order():
    run, lines = _run()
    with run.stage("first", "step one") as st:
        time.sleep(0.02)
        assert st.budget is None
    with run.stage("second"):
        pass
    run.check("ok", 1.0, 1.0, 1e-12)
    t1 = run.table("t1", "first table", [Column("x")])
    t1.add(1)
    t2 = run.table("t2", "second table", [Column("y")], notes="n", key=1)
    run.figure("fig_b", lambda: "B", "caption of b")
    run.figure("fig_a", lambda: "A", "caption of a")
    with pytest.raises(ValueError, match="fig_a"):
        run.figure("fig_a", lambda: "A", "again")
    res = run.result({"x": 1}, params={"a": 2.0}, settings={"s": 1}, timings={"extra": 5},
                     data={"d": 1})
    assert lines == ["step one"]
    assert res.status == "success" and res.message == "all 1 applicable checks passed"
    assert res.name == "demo" and res.seed == 3 and res.summary == {"x": 1}
    assert [t.name for t in res.tables] == ["t1", "t2"] and res.tables[0].rows == [[1]]
    assert t2.notes == "n"
    assert list(res.figures) == ["fig_b", "fig_a"] and res.figures["fig_a"]() == "A"
    assert res.captions == {"fig_b": "caption of b", "fig_a": "caption of a"}
    assert res.params == {"a": 2.0} and res.settings == {"s": 1} and res.data == {"d": 1}
    assert res.timings["first"] >= 0.02 and "second" in res.timings
    assert res.timings["extra"] == 5 and res.timings["total"] >= res.timings["first"]


def test_result_status_failed_check_given_outcome_and_budget():
    run, _ = _run()
    run.check("off", 2.0, 1.0, 0.1)
    res = run.result({}, params={})
    assert res.status == "checks_failed" and "off" in res.message
    res = run.result({}, params={}, status="branch_step_failed", message="the branch failed")
    assert (res.status, res.message) == ("branch_step_failed", "the branch failed")
    # a stage that hits its budget names itself and the setting to raise
    run, _ = _run({"n": 0}, budget="n")
    with run.stage("slow") as st:
        assert st.budget == 0 and st.expired
        st.cut("the rest")
    res = run.result({}, params={})
    assert res.status == "time_limit"
    assert "stage 'slow'" in res.message and "raise n" in res.message


def test_stop_carries_what_was_computed():
    run, _ = _run()
    with run.stage("s"):
        pass
    run.claim("c", True)
    run.table("t", "cap", [Column("x")])
    stop = run.stop("no_hopf_point", "none found", summary={"k": 1})
    assert isinstance(stop, P.Stop) and stop.status == "no_hopf_point"
    assert [c.name for c in stop.checks] == ["c"] and [t.name for t in stop.tables] == ["t"]
    assert stop.summary == {"k": 1} and "s" in stop.timings
