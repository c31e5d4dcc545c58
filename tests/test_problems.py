"""Every named problem, in fast mode, end to end: it runs, its checks pass, it writes
tables that parse and compile, and figures with captions."""

import html
import json
import re

import pytest
from latex import assert_compiles, compile_tex
from reviewer import check_figures, check_headlines, check_tables
from test_tables import md_cells

from workbench import problem as P
from workbench.plotting import keep_figures

#: every test here runs a whole named problem
pytestmark = pytest.mark.e2e

NAMES = sorted(P.registry())


@pytest.mark.parametrize("name", NAMES)
def test_problem_fast_mode(name, tmp_path):
    spec = P.get(name)
    res = P.solve(name, fast=True)
    failed = [c for c in res.checks if not c.passed]
    assert not failed, failed
    assert res.success, res.message
    with keep_figures() as figs:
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
        assert len(man["captions"][f]) > 20, f"{f} has no caption"
    assert man["reference"], "the paper the problem reproduces"
    check_exported_tables(folder, name, tmp_path)
    check_captions(folder, tmp_path)
    check_figures(folder, figs)           # the reviewer's rules (tests/reviewer.py)
    check_tables(folder, tmp_path)
    check_headlines(folder)               # rule 9: every headline number described


def check_exported_tables(folder, name, tmp_path):
    """CSVs parse as numbers, Markdown rows have the header's count, labels are
    tab:PROBLEM:TABLE, and every .tex compiles in the documented page without overflow."""
    pd = pytest.importorskip("pandas")
    from workbench.report import stored_tables

    for t in stored_tables(folder):
        df = pd.read_csv(folder / f"{t.name}.csv")
        assert "np.float" not in (folder / f"{t.name}.csv").read_text()
        assert len(df) == len(t.rows)
        for i, c in enumerate(t.columns):   # a column of numbers (and blanks) reads as numbers
            vals = [r[i] for r in t.rows if r[i] is not None]
            if vals and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                            for v in vals):
                assert df[c.header()].dtype.kind in "fi", (t.name, c.name, df[c.header()])
    for md in sorted(folder.glob("*.md")):
        rows = [ln for ln in md.read_text().splitlines() if ln.startswith("|")]
        assert all(len(md_cells(r)) == len(md_cells(rows[0])) for r in rows), md
    for tex in sorted(folder.glob("*.tex")):
        body = tex.read_text()
        assert f"\\label{{tab:{name}:{tex.stem}}}" in body
        assert_compiles(body, tmp_path / "tex" / tex.stem, str(tex))


def _figure_tex(caption: str) -> str:
    return ("\\begin{figure}[!ht]\\centering\\rule{1in}{0.5in}\\caption{" + caption
            + "}\\end{figure}\\clearpage\n")


def check_captions(folder, tmp_path):
    """Every figure caption of a results folder is LaTeX that pdflatex compiles in the
    documented page, and reads in the report page with no LaTeX left over (no backslash,
    no ``$``)."""
    from workbench.browse import folder_page

    caps = json.loads((folder / "manifest.json").read_text())["captions"]
    if not caps:
        return
    errors, _ = compile_tex("".join(_figure_tex(c) for c in caps.values()),
                            tmp_path / "captions")
    if errors:          # name the captions that fail, one document each
        bad = {f: compile_tex(_figure_tex(c), tmp_path / "captions" / f)[0]
               for f, c in caps.items()}
        raise AssertionError({f: e[:2] for f, e in bad.items() if e} or errors[:3])
    page, _ = folder_page(folder)
    shown = re.findall(r"<figcaption>(.*?)</figcaption>", page, re.S)
    assert len(shown) == len(caps)
    for text in shown:
        text = html.unescape(re.sub(r"<[^>]+>", "", text))
        assert "\\" not in text and "$" not in text, text
