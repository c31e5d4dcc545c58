"""Tables and atomic result folders."""

import json
import re
from pathlib import Path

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
    # a cell that reads as an identifier is typeset as one (issue 25, rule 1: no raw
    # underscore reaches the reader)
    assert r"$a_{b}$" in tex and "a_b" not in tex.replace("$a_{b}$", "")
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


# ------------------------------------------------------------------ user names in LaTeX (issue 23)
NASTY = ["y θ", "z_ü", "a#b & 50% ~^", "$\\oops$", "Ω·µ ≤ 3°", "tab\tnew\nline", "☃",
         "naïve Łódź straße", "x\x00y", "{}\\"]


def test_hostile_user_names_never_break_the_latex(tmp_path):
    """Every user name (column headers, a model name in the caption, string cells, the
    problem in the label) compiles with pdflatex; a name's $ never opens math.  Headers
    are names; captions, notes and cells are the notation (math between $), into which
    a user's name goes as notation.literal."""
    from latex import assert_compiles

    from workbench.notation import literal, math, tex_text, to_text

    cols = [Column(n, "rad" if i % 2 else "") for i, n in enumerate(NASTY[:4])]
    t = Table("nasty", f"Branch of {literal(NASTY[3])} in {math('y θ')} and {math('mu')}",
              cols, notes=f"state {literal('y θ')}: {literal('$x$ costs 5$')}")
    t.problem = "continue-y θ #1 {x}"
    for i in range(0, len(NASTY), 4):
        t.add(*(list(map(literal, NASTY[i:i + 4])) + ["", "", ""])[:4])
    for tabular_only in (False, True):
        tex = t.render("latex", tabular_only)
        assert "\\oops" not in tex.replace("\\textbackslash{}oops", "")
        assert_compiles(tex, tmp_path / f"t{tabular_only}", "nasty names")
    import re

    assert re.search(r"\\label\{tab:continue-y[A-Za-z0-9._-]*x-:nasty\}", t.to_latex())
    # the same names stay themselves in Markdown, HTML and the terminal
    assert to_text(literal(NASTY[3])) == NASTY[3] and "$" in t.to_markdown()
    assert tex_text(literal("$5")) == "\\$5" and tex_text("$\\theta$") == "$\\theta$"


def test_hostile_ctrl_c_at_the_swap_from_python_takes_effect_after_it(tmp_path, monkeypatch):
    """From Python (Python's own SIGINT handler): a Ctrl-C at the swap raises
    KeyboardInterrupt once the new folder is in place with the user's files."""
    import os
    import signal

    from workbench import report as R

    target = tmp_path / "res"
    atomic_folder(target, lambda d: _ours(d, "a.txt", "first"))
    (target / "mine.txt").write_text("mine")
    monkeypatch.setattr(R, "_stage_hook", lambda s: os.kill(os.getpid(), signal.SIGINT)
                        if s == "swapped" else None)
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            atomic_folder(target, lambda d: _ours(d, "a.txt", "second"))
    finally:
        signal.signal(signal.SIGINT, old)
    assert (target / "a.txt").read_text() == "second"
    assert (target / "mine.txt").read_text() == "mine"
    assert R.committed()[-1] == (target, "unknown")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_folder_page_is_a_page_to_work_from(tmp_path):
    """Rule 9 of issue 25: contents, figures first as Fig. N with the caption, tables
    with their downloads, checks once and collapsed, a banner for old results."""
    import subprocess

    from workbench import problem as P
    from workbench.browse import folder_page

    t = Table("gains", "Gains of lmi-dz", [Column("controller"), Column("k", "", ".3g")])
    t.add("lmi-dz", 1.5)
    res = P.ProblemResult(status="success", message="ok", name="demo", tables=[t],
                          checks=[P.Check("a check", True, 1.0, 1.0, 1e-9)],
                          summary={"x": 1.0}, timings={"total": 0.1})
    folder = P.write(res, tmp_path / "demo", None, {}, False)
    man = json.loads((folder / "manifest.json").read_text())
    man.update(figures=["f1"], captions={"f1": r"The $\Omega$ of nmpc-400"})
    first = subprocess.run(["git", "rev-list", "--max-parents=0", "HEAD"],
                           capture_output=True, text=True).stdout.split()
    man["git"] = {"commit": first[0] if first else None, "dirty": False}
    (folder / "manifest.json").write_text(json.dumps(man))
    page, _ = folder_page(folder)
    assert "id='toc'" in page and "href='#figures'" in page and "id='figures'" in page
    i_fig, i_tab, i_chk = (page.index(s) for s in ("<b>Fig. 1.</b>", "<b>Table 1</b>",
                                                   "id='checks'"))
    assert i_fig < i_tab < i_chk
    assert "Ω of NMPC 400 Hz" in page and "\\Omega" not in page
    assert page.count("id='checks'") == 1 and "<details><summary>1 passed" in page
    assert "gains.csv" in page and "gains.tex" in page and "gains.md" in page
    assert "LMI, dead zone" in page and "lmi-dz" not in page.split("id='checks'")[0]
    if first:
        assert "id='stale'" in page and "commits behind the code" in page


def test_commits_behind_counts_only_changes_of_the_code():
    """A results folder is stale when a commit after it changed the code; a commit that
    only adds results (or docs) is no change of the code."""
    import subprocess
    from pathlib import Path

    from workbench.report import commits_behind

    root = Path(__file__).resolve().parent.parent

    def git(*a):
        r = subprocess.run(["git", *a], cwd=root, capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None

    last_code = git("log", "-1", "--format=%H", "--", "workbench", "problems", "pyproject.toml")
    if not last_code or not git("rev-parse", "--verify", "-q", last_code + "^"):
        pytest.skip("not a git checkout with history")
    assert commits_behind(last_code, root) == 0      # later commits change no code
    assert commits_behind(last_code + "^", root) >= 1
    assert commits_behind("not-a-commit", root) is None


# ------------------------------------------------------------ headline numbers (rule 9)
ROOT = Path(__file__).resolve().parent.parent
FOLDERS = sorted(p.parent for p in (ROOT / "results").glob("*/manifest.json"))


@pytest.mark.parametrize("folder", FOLDERS, ids=[f.name for f in FOLDERS])
def test_every_committed_headline_has_symbol_unit_and_meaning(folder):
    """Issue 25, rule 9: each headline number of the committed results is described by
    its problem's HEADLINES (not the fallback), and every key a problem describes by
    name leads somewhere in its summary (a renamed key is caught)."""
    from reviewer import headline_defects

    from workbench.notation import summary_value
    from workbench.problem import problem_headlines

    assert not headline_defects(folder, stored=False)
    summary = json.loads((folder / "summary.json").read_text())
    name = json.loads((folder / "manifest.json").read_text())["problem"]
    named = [k for k in problem_headlines(name) if "*" not in k]
    assert named, f"{name} declares no HEADLINES"
    assert not [k for k in named if summary_value(summary, k) is None]


def test_headline_registry_refuses_code_names_and_falls_back_readably():

    from workbench.notation import describe, fallback_headline, register_headlines

    with pytest.raises(ValueError, match="meaning"):
        register_headlines("demo", {"x": ("x", "", "raw_key")})
    with pytest.raises(ValueError, match="three strings"):
        register_headlines("demo", {"x": ("x", "")})
    register_headlines("demo", {"fit.*": ("{}", "{unit}", "estimate of {}"),
                                "hb[label=HB1].k4": ("k_4", "1/s", "Hopf point HB1")})
    h = describe("demo", "fit.sigma_a1", units={"sigma_a1": "1/s"})
    assert h == ("\\sigma_{a1}", "1/s", "estimate of $\\sigma_{a1}$")
    assert describe("demo", "fit.rho", units={"rho": "-"}).unit == ""
    assert describe("demo", "other") is None
    assert fallback_headline("fig5.tau_observed_s") == ("", "s", "fig5: tau observed")
    assert fallback_headline("closed_form.k4_1") == ("k_{4,1}", "", "closed form")
    assert "_" not in fallback_headline("a_b.c_d_e").meaning


def test_the_headline_check_fails_on_an_undescribed_number(tmp_path):
    """The rule-9 check can fail: a summary number no HEADLINES entry describes."""
    from reviewer import headline_defects

    d = tmp_path / "gritli-hopf"
    d.mkdir()
    (d / "manifest.json").write_text(json.dumps({"problem": "gritli-hopf"}))
    (d / "summary.json").write_text(json.dumps({"closed_form": {"k4_1": 0.87},
                                                "new_number_s": 1.5}))
    bad = headline_defects(d, stored=False)
    assert bad == ["gritli-hopf: headline 'new_number_s' has no description"]


def test_the_page_shows_headlines_by_meaning_symbol_and_unit(tmp_path):
    from workbench.browse import folder_page

    d = tmp_path / "gritli-hopf"
    d.mkdir()
    man = {"written_by": "iwp-workbench", "problem": "gritli-hopf", "status": "success"}
    (d / "manifest.json").write_text(json.dumps(man))
    (d / "summary.json").write_text(json.dumps({
        "problem": "gritli-hopf", "hopf_points": [{"k4": 0.8702203495}],
        "paper": {"l1_matcont_1": 3.121836e-09}, "unknown_thing_s": 2.0}))
    page, _ = folder_page(d)
    body = page[page.index("id='headline'"):]
    body = body[:body.index("</table>")]
    assert "Hopf point HB1 of the upright equilibrium" in body
    assert "k<sub>4,1</sub>" in body and "<td>1/s</td>" in body and "0.8702203495" in body
    assert "3.121836 × 10<sup>-9</sup>" in body and "e-09" not in body
    assert "unknown thing" in body and "<td>s</td>" in body     # the fallback
    cells = re.sub(r"<[^>]*>", " ", body)                        # what a reader sees
    assert "_" not in cells
