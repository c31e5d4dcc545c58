"""Paper tables (workbench.tables) and the notation they share (workbench.notation)."""

import io
import re

import numpy as np
import pytest
from latex import assert_compiles

from workbench.notation import si, symbol, tex_text, to_text
from workbench.tables import Column, Table, column_format


def md_cells(line: str) -> list[str]:
    """The cells of a Markdown table row (an escaped \\| is not a separator)."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def demo() -> Table:
    t = Table("demo", "Values of $k_4$ with |v| <= 10 and 50 % of e_bar",
              [Column("k4", "1/s", ".10g"), Column("|mu| slowest", "", ".6g",
                                                   tex=r"slowest $|\mu|$"),
               Column("parameter", symbols=True), Column("ok"), Column("note")],
              problem="some-problem")
    t.add(np.float64(0.8702203495458252), 0.99, "sigma_a1", True, "a | b")
    t.add(27.19817632, 1e-3, "k4_1", False, None)
    t.add(None, float("nan"), "p2(1+rho)", None, "plain")
    return t


def test_symbols_units_and_text_notation():
    assert symbol("k4_1") == "k_{4,1}" and symbol("sigma_a1") == r"\sigma_{a1}"
    assert symbol("theta1") == r"\theta_{1}" and symbol("p2(1+rho)") == r"p_{2}(1+\rho)"
    assert symbol("LS") is None and symbol("scenario") is None      # words stay words
    assert si("rad/s") == r"\si{\radian\per\second}"
    assert si("kg m^2") == r"\si{\kilogram\metre\squared}" and si("fraction") == ""
    assert to_text(r"$\theta_1^{\max}$ [deg] at $-10^\circ$") == "θ1^max [deg] at -10°"
    assert to_text(r"$\dot q_2$", html=True) == "q̇<sub>2</sub>"
    # OT1 has no < > |: they go to math; math itself is kept
    assert tex_text("|v| <= 10, e_bar, $x_1$ 5 %") == (
        r"\ensuremath{|}v\ensuremath{|} \ensuremath{<}= 10, e\_bar, $x_1$ 5 \%")


def test_markdown_rows_have_the_header_count_and_escaped_pipes():
    md = demo().to_markdown()
    rows = [ln for ln in md.splitlines() if ln.startswith("|")]
    n = len(md_cells(rows[0]))
    assert n == 5 and all(len(md_cells(r)) == n for r in rows)
    assert r"slowest \|μ\|" in rows[0] and r"a \| b" in md
    assert "σa1" in md and "k4,1" in md           # symbol cells in Unicode
    assert "**Table: Values of k4 with \\|v\\| <= 10" in md


def test_csv_parses_as_numbers_with_pandas():
    pd = pytest.importorskip("pandas")
    df = pd.read_csv(io.StringIO(demo().to_csv()))
    assert df["k4 [1/s]"].dtype == float and df["|mu| slowest"].dtype == float
    assert df["k4 [1/s]"][0] == 0.8702203495458252           # full precision
    assert "np.float64" not in demo().to_csv()
    assert df["k4 [1/s]"].isna()[2]                           # missing: empty cell
    frame = demo().to_pandas()
    assert list(frame.columns) == list(df.columns) and frame.iloc[1, 0] == 27.19817632


def test_same_decimals_down_a_column():
    # at most 6 significant digits unless a column says why it needs more
    assert column_format(Column("k4", fmt=".10g"), [0.87022, 27.198]) == ".4f"
    assert column_format(Column("k4", fmt=".10g", digits=10, why="vs (84) to 1e-10"),
                         [0.87022, 27.198]) == ".8f"
    assert column_format(Column("x", fmt=".8f"), [123.456789]) == ".3f"
    assert column_format(Column("x", fmt=".8e"), [1.5]) == ".5e"
    with pytest.raises(ValueError, match="needs a reason"):
        Column("k4", digits=9)
    assert column_format(Column("x", fmt=".4g"), [3.1e-9, 2.0]) == ".3e"   # many decades
    assert column_format(Column("n", fmt=".4g"), [1, 2, 30]) == "d"
    assert column_format(Column("f", fmt=".3f"), [1.0, 2.0]) == ".3f"      # kept
    tex = demo().to_latex()
    cells = re.findall(r"\\num\{([^}]*)\}", tex)
    k4 = [c for c in cells if c.startswith(("0.87", "27.19"))]
    assert k4 == ["0.8702", "27.1982"]


def test_latex_has_math_headers_units_label_and_no_e_notation_text():
    tex = demo().to_latex()
    assert r"\label{tab:some-problem:demo}" in tex
    assert r"$k_{4}$" in tex and r"\si{\per\second}" in tex and r"$|\mu|$" in tex
    assert r"$\sigma_{a1}$" in tex and r"$k_{4,1}$" in tex
    assert r"\caption{Values of $k_4$ with \ensuremath{|}v\ensuremath{|}" in tex
    body = tex.split(r"\midrule")[1]
    assert not re.search(r"(?<!\\num\{)\d\.\d+e[+-]\d", body.replace(r"\num{", "\\num{"))
    only = demo().to_latex(tabular_only=True)
    assert r"\begin{table" not in only and r"\caption" not in only
    assert only.count(r"\begin{tabular}{") == 1


def wide() -> Table:
    cols = [Column("case")] + [Column(f"K{i}", "rad/s", ".6g") for i in range(1, 19)]
    t = Table("wide", "Eighteen gains", cols, problem="p")
    for j in range(3):
        t.add(f"case {j}", *np.linspace(-100.123, 100.456, 18) * (j + 1))
    return t


def notes() -> Table:
    t = Table("notes", "Checks with long notes", [Column("check"), Column("value"),
                                                  Column("note")], problem="p")
    t.add("a_rather_long_check_name_without_spaces_at_all", 1.5,
          "a note that goes on and on " * 12 + "$(\\Omega A_1 / h) J_1 \\Omega$")
    t.add("short", "text/with/slashes,and,commas", "short")
    return t


def test_wide_tables_use_the_page_or_are_split():
    w = wide()
    tex = w.to_latex()
    assert w.wide() and r"\begin{table*}" in tex
    assert tex.count(r"\begin{tabular}{@{}") >= 2          # split into stacked parts
    assert tex.count("case 0") >= 2                        # the key column repeats
    n = notes().to_latex()
    assert "p{" in n                                       # long text wraps
    small = Table("s", "small", [Column("a"), Column("b", fmt=".3f")], problem="p")
    small.add("x", 1.0)
    assert not small.wide() and r"\begin{table}[htbp]" in small.to_latex()


@pytest.mark.parametrize("make", [demo, wide, notes])
def test_tables_compile_and_fit_the_page(make, tmp_path):
    t = make()
    assert_compiles(t.to_latex(), tmp_path / "float", t.name)
    env = "table*" if t.wide() else "table"     # the user's own float around the tabular
    assert_compiles(f"\\begin{{{env}}}\n{t.to_latex(tabular_only=True)}\\end{{{env}}}",
                    tmp_path / "tabular", t.name)


def test_stored_form_renders_the_same():
    t = demo()
    t.add(1.0, complex(1, -2), "x", True, "c")
    back = Table.from_dict(t.to_dict())
    for fmt in ("csv", "markdown", "latex"):
        assert back.render(fmt) == t.render(fmt)
    assert "<table" in t._repr_html_() and "σ<sub>a1</sub>" in t.to_html()
