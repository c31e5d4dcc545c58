"""The branch-table schema and its one rendering (workbench.branch_table), on branches
whose rows are known in closed form."""

from dataclasses import replace

import numpy as np
import pytest
from reference_systems import fold, hopf_normal_form

from workbench import branch_table as bt
from workbench import continuation as K
from workbench.core import InputError


def _fold_branch():
    # x' = lam - x^2 (reference_systems.fold): equilibria x = +-sqrt(lam), a fold at 0
    return K.equilibrium_branch(fold(), "lam", [1.0], {"lam": 1.0}, direction=-1,
                                options=K.ContinuationOptions(p_min=-1.0, p_max=2.0))


def test_summary_rows_are_the_branch_rows_in_the_schema():
    br = _fold_branch()
    m = fold()
    rows = bt.summary_rows(br, m.states)
    assert len(rows) == len(br.rows)
    for r, raw in zip(rows, br.rows, strict=True):
        x = r["x"][m.states[0]]
        assert abs(x * x - r["lam"]) < 1e-9              # on the closed-form branch
        assert r["stable"] == (x > 0)                    # f'(x) = -2x
        (re, im), = r["eigenvalues"]
        assert abs(re + 2 * x) < 1e-9 and im == 0
        reported = raw.get("special") in bt.REPORTED + ("USER",)
        assert r.get("special") == (raw["special"] if reported else None)
    assert [r.get("special") for r in rows].count("LP") == 1
    assert set(bt.schema("equilibrium", "lam", m.states)) - {"special"} <= set(br.rows[1])


def test_the_table_renders_every_row_with_its_point_label():
    br = _fold_branch()
    t = bt.branch_table("EQ1", None, br, fold(), "fold")
    names = [c.name for c in t.columns]
    assert names[0] == "lam" and names[-1] == "point" and "max Re lambda" in names
    assert len(t.rows) == len(br.rows)
    for row, raw in zip(t.rows, br.rows, strict=True):
        assert row[0] == raw["lam"] and row[-1] == bt.point_label(raw)
        assert row[names.index("max Re lambda")] == float(np.max(raw["eigenvalues"].real))


def test_special_points_skip_unlabelled_and_mark_guesses():
    h = K.equilibrium_branch(hopf_normal_form(), "alpha", [0.0, 0.0], {"alpha": -0.5},
                             options=K.ContinuationOptions(p_max=0.5 - 1e-9))
    (hb,) = h.specials("HB")
    assert bt.special_points([("EQ1", None, h)], "alpha", ["x", "y"]) == []   # no label
    lab = replace(h, special_points=[replace(hb, label="HB1")])
    (d,) = bt.special_points([("EQ1", None, lab)], "alpha", ["x", "y"])
    assert d["label"] == "HB1" and d["omega"] == hb.omega and "note" not in d
    assert abs(d["alpha"]) < 1e-12 and d["x"] == {"x": 0.0, "y": 0.0}
    guess = replace(hb, label="HB1", located=False, bracket=(-0.1, 0.1))
    (g,) = bt.special_points([("EQ1", None, replace(h, special_points=[guess]))], "alpha",
                             ["x", "y"])
    assert g["note"] == "guess"
    assert bt.special_rows(replace(h, special_points=[guess]), ("HB",), ["alpha"]) == []
    assert bt.special_rows(h, ("HB",), ["alpha"]) == [{"kind": "HB",
                                                       "alpha": h.rows[hb.index]["alpha"]}]


def test_select_rows_keeps_chosen_and_derived_columns():
    rows = [{"a": 1.0, "b": 2.0}, {"a": 3.0}]
    assert bt.select_rows(rows, ["a", "b"], {"twice_a": lambda r: 2 * r["a"]}) == [
        {"a": 1.0, "b": 2.0, "twice_a": 2.0}, {"a": 3.0, "b": None, "twice_a": 6.0}]
    # a key outside the kind's columns is refused in one line, not filled with None
    cols = bt.schema("cycle_curve", "a", ["x"], "b")
    assert bt.select_rows(rows, ["a", "b"], columns=cols)[1] == {"a": 3.0, "b": None}
    with pytest.raises(InputError, match="keys = 'x_maxx' is invalid.*x_max, x_min"):
        bt.select_rows(rows, ["a", "x_maxx"], columns=cols)
    with pytest.raises(InputError, match="keys = 'omega'"):
        bt.special_rows(_fold_branch(), ("LP",), ["omega"],
                        columns=bt.schema("equilibrium", "lam", ["x"]))


def test_both_cycle_kinds_share_the_orbit_columns():
    # one tuple of orbit columns (branch_table.ORBIT), the same objects in both kinds and in
    # the same order, so that a column added to an orbit reaches both
    for kind in ("cycle", "cycle_curve"):
        cols = bt.SCHEMA[kind]
        i = cols.index(bt.ORBIT[0])
        assert cols[i:i + len(bt.ORBIT)] == bt.ORBIT
        assert bt.TRIVIAL_ERROR in cols
    # no key is listed twice in any kind
    for kind, cols in bt.SCHEMA.items():
        keys = [c.key for c in cols]
        assert len(keys) == len(set(keys)), kind
    assert bt.schema("cycle", "a", ["x"])[:6] == ["a", "period", "x_max", "x_min",
                                                   "multipliers", "stable"]


def test_stability_runs_join_each_run_to_the_next_point():
    # two stable, two unstable points: solid over 0..2 (joined to the first unstable
    # point), dashed over 2..3
    assert bt.stability_runs([True, True, False, False]) == [(0, 3, True), (2, 4, False)]
    # None takes the next point's stability, at the end the previous one's
    assert bt.stability_runs([None, False, True, None]) == [(0, 3, False), (2, 4, True)]
    assert bt.stability_runs([None, None]) == [(0, 2, True)]
    assert bt.stability_runs([]) == []
    # a lone unstable last point is drawn as one point, no dashed line: not a style drawn
    assert bt.drawn_styles([True, True, False]) == ("stable",)
    assert bt.drawn_styles([True, False, True]) == ("stable", "unstable")
    assert bt.drawn_styles([False, None]) == ("unstable",)
    assert bt.drawn_styles([True]) == ()
