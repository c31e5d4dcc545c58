"""Statuses and results: one enumeration, keyword-only results."""

import json

import pytest

from workbench.collocation import OrbitResult
from workbench.core import Status


def test_a_status_is_its_string_and_unknown_ones_are_refused():
    r = OrbitResult(status="not_converged", message="m")
    assert r.status is Status.NOT_CONVERGED and r.status == "not_converged"
    assert f"{r.status}" == "not_converged" and json.dumps(r.status) == '"not_converged"'
    assert not r.success and Status.SUCCESS.meaning
    with pytest.raises(ValueError, match="not a workbench Status"):
        OrbitResult(status="done", message="m")


def test_results_take_keywords_only():
    with pytest.raises(TypeError):
        OrbitResult("success", "m")
