"""Every named problem, in fast mode, end to end: it runs, its checks pass, it writes."""

import json

import pytest

from workbench import problem as P

NAMES = sorted(P.registry())


@pytest.mark.parametrize("name", NAMES)
def test_problem_fast_mode(name, tmp_path):
    spec = P.get(name)
    res = P.solve(name, fast=True)
    failed = [c for c in res.checks if not c.passed]
    assert not failed, failed
    assert res.success, res.message
    folder = P.write(res, tmp_path / name, spec, {}, True)
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "success"
    man = json.loads((folder / "manifest.json").read_text())
    assert man["timings_s"]["total"] > 0
    for t in res.tables:
        for ext in ("csv", "md", "tex"):
            assert (folder / f"{t.name}.{ext}").exists()
    for f in res.figures:
        assert (folder / f"{f}.pdf").exists() and (folder / f"{f}.png").exists()
