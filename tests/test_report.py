"""Tables and atomic result folders."""

import json

import pytest

from workbench.report import Column, Table, atomic_folder


def table():
    t = Table("demo", "A demo_table & 50% caption", [Column("k4", "1/s", ".4f"),
                                                     Column("name"), Column("ok")])
    t.add(27.2, "a_b", True)
    t.add(None, "c", False)
    return t


def test_formats_have_units_caption_label_and_booktabs():
    t = table()
    tex = t.to_latex()
    assert r"\toprule" in tex and r"\midrule" in tex and r"\bottomrule" in tex
    assert r"\caption{A demo\_table \& 50\% caption}" in tex and r"\label{tab:demo}" in tex
    assert r"$k_{4}$ (\si{\per\second})" in tex and r"\num{27.2000}" in tex
    assert r"a\_b" in tex
    md = t.to_markdown()
    assert "| k4 [1/s] | name | ok |" in md and "| -- | c | no |" in md
    csv = t.to_csv()
    assert csv.splitlines()[0] == "k4 [1/s],name,ok" and "27.2" in csv


def test_row_length_is_checked():
    with pytest.raises(ValueError):
        table().add(1.0)


def _ours(d, name, text):
    """Fill a results folder the way the workbench does: files plus a manifest."""
    (d / name).write_text(text)
    (d / "manifest.json").write_text(json.dumps({"written_by": "iwp-workbench",
                                                 "files": [name]}))


def test_atomic_folder_keeps_previous_results_on_failure(tmp_path):
    target = tmp_path / "res"
    atomic_folder(target, lambda d: _ours(d, "a.txt", "first"))

    def crash(d):
        (d / "a.txt").write_text("half")
        raise RuntimeError("solver crashed")

    with pytest.raises(RuntimeError):
        atomic_folder(target, crash)
    assert (target / "a.txt").read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["res"]  # no half-written sibling
    atomic_folder(target, lambda d: _ours(d, "b.txt", "second"))
    assert sorted(p.name for p in target.iterdir()) == ["b.txt", "manifest.json"]


def test_csv_cells_are_plain_numbers():
    import numpy as np

    t = Table("t", "c", [Column("x"), Column("y")])
    t.add(np.float64(-77.28317927828415), np.int64(3))
    assert t.to_csv().splitlines()[1] == "-77.28317927828415,3"


def test_figure_names_with_dots_keep_their_digits(tmp_path):
    from workbench.plotting import figure, save_figure

    fig, _ = figure()
    paths = save_figure(fig, tmp_path / "fig11_disturbance_0.5")
    assert [p.name for p in paths] == ["fig11_disturbance_0.5.pdf", "fig11_disturbance_0.5.png"]
    assert all(p.exists() for p in paths)
