"""The reviewer's rules (issue 25, :mod:`reviewer`) over the committed ``results/`` and
on small figures built here: the rules hold for what a reader of the repository sees,
and the checks catch each kind of defect they are written for."""

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from reviewer import (
    caption_axes_defects,
    caption_point_defects,
    check_tables,
    colour_defects,
    pdf_text,
    review_figure,
    review_folder_figures,
    review_table,
)

from workbench import plotting
from workbench import problem as P
from workbench.notation import caption_html, caption_tex, display, display_text, sci_math
from workbench.tables import Column, Table

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = sorted(p.parent for p in (ROOT / "results").glob("*/manifest.json"))


def _stale(folder: Path) -> str | None:
    """The commit a folder was written at, when the plotting code changed after it."""
    commit = json.loads((folder / "manifest.json").read_text()).get("git", {}).get("commit")
    if not commit:
        return None
    r = subprocess.run(["git", "log", "--format=%H", f"{commit}..HEAD", "--",
                        "workbench/plotting.py", "workbench/notation.py"], cwd=ROOT,
                       capture_output=True, text=True)
    return commit[:7] if r.returncode == 0 and r.stdout.strip() else None


@pytest.mark.parametrize("folder", FOLDERS, ids=[f.name for f in FOLDERS])
def test_committed_tables_follow_the_rules(folder, tmp_path):
    """Every stored table, typeset by the current code, in the documented page."""
    check_tables(folder, tmp_path)


@pytest.mark.parametrize("folder", FOLDERS, ids=[f.name for f in FOLDERS])
def test_committed_figures_and_captions_follow_the_rules(folder):
    """The text of every committed figure PDF (pdftotext) and every caption."""
    old = _stale(folder)
    if old:
        pytest.skip(f"results/{folder.name} was written at {old}, before the plotting "
                    "rules changed: regenerate it (workbench solve)")
    bad = review_folder_figures(folder, None)
    assert not bad, bad


def test_display_names_and_numbers_for_a_reader():
    assert display("lmi-dz") == "LMI, dead zone" and display("nmpc-400") == "NMPC 400 Hz"
    assert display("disturbance_const_1.5") == "constant disturbance 1.5 N m"
    assert display_text("lmi and lmi-dz on nominal_10deg") == (
        "LMI and LMI, dead zone on nominal, 10°")
    assert display_text("$k_4$ lmi") == "$k_4$ LMI"             # math is left alone
    assert sci_math("l1 = 3.11749e-09") == r"l1 = $3.11749 \times 10^{-9}$"
    assert "e-09" not in caption_tex("l1 = 3.11749e-09")
    assert caption_html(r"$\Omega = 12$ s") == "Ω = 12 s"


def _table(rows, cols=("scenario", "controller"), key=1):
    t = Table("t", "demo", [Column(c) for c in cols]
              + [Column(f"value {i}", "rad s", ".6g") for i in range(14)], key=key)
    for r in rows:
        t.add(*r, *np.linspace(1.123456, 99.98765, 14))
    return t


def test_split_tables_repeat_every_identifying_column(tmp_path):
    rows = [(s, c) for s in ("nominal_10deg", "friction_const") for c in ("lmi", "lqr")]
    t = _table(rows)
    tex = t.to_latex()
    n = tex.count(r"\begin{tabular}{@{}")
    assert n >= 2                                              # split for width
    assert tex.count("LQR") == 2 * n                           # in every part
    assert "nominal\\_10deg" not in tex and "nominal, 10" in tex
    assert 4 not in review_table(t, tmp_path / "t")


def test_tall_tables_are_split_by_rows_and_rounded(tmp_path):
    t = Table("tall", "a long listing", [Column("check"), Column("x", "s", ".10g"),
                                         Column("note")])
    for i in range(150):
        t.add(f"check {i} with a name", 1.0 / (i + 1) + 27.0, "a note " * (i % 5))
    tex = t.to_latex()
    assert tex.count(r"\begin{table") >= 2 and "(continued)" in tex
    assert tex.count(r"\label{") == 1
    bad = review_table(t, tmp_path / "t")
    assert 3 not in bad and 5 not in bad, bad
    assert "27.5000" in tex and "27.50000000" not in tex          # 6 digits


def test_the_table_review_catches_each_defect(tmp_path):
    t = Table("bad", "a code name nmpc-400 and 1e-5 in the caption",
              [Column("name"), Column("x", "", ".3f", uniform=True)])
    t.add("a", 1.0)
    t.add("a", 1.0)
    bad = review_table(t, tmp_path / "t")
    assert 5 in bad and any("identical" in m for m in bad[5])
    # display names are applied when rendering: the caption is already clean
    assert 1 not in bad


def _fig(**kw):
    fig, ax = plotting.figure(managed=False)
    x = np.linspace(0, 1, 50)
    ax[0, 0].plot(x, x, color="#0072B2", ls="-", label="lmi")
    ax[0, 0].plot(x, x ** 2, color="#0072B2", ls="-", alpha=0.999, label="nmpc-400")
    ax[0, 0].legend(loc="upper left", fontsize=6)
    ax[0, 0].set_title("a title")
    return fig


def test_the_figure_review_catches_each_defect_and_save_fixes_them(tmp_path):
    fig = _fig()
    bad = review_figure(fig, "raw")
    assert any("type sizes" in m for m in bad[6])
    assert any("share line style and grey" in m for m in bad[6])
    assert any("axes title" in m for m in bad[6])
    assert any("code name" in m for m in bad[1])
    plotting.save_figure(fig, tmp_path / "f")
    after = review_figure(fig, "saved")
    assert not after, after
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert texts == ["LMI", "NMPC 400 Hz"]


def test_width_presets():
    try:
        plotting.use_style("elsevier")
        fig, _ = plotting.figure(1, 2, "page", managed=False)
        assert fig.get_figwidth() == 7.48
        assert review_figure(fig, "e", plotting.WIDTHS["elsevier"]).get(6) is None
    finally:
        plotting.use_style("ieee")
    fig, _ = plotting.figure(managed=False)
    assert fig.get_figwidth() == 3.5
    with pytest.raises(Exception, match="style"):
        plotting.use_style("nature")


def test_multi_panel_figures_get_letters(tmp_path):
    fig, ax = plotting.figure(1, 2, "page", managed=False)
    for a in ax.flat:
        a.plot([0, 1], [0, 1])
    ax[0, 0].set_title("(a) first")
    assert any("panel letters" in m for m in review_figure(fig, "p").get(6, []))
    plotting.save_figure(fig, tmp_path / "p")
    assert not review_figure(fig, "p").get(6)
    letters = sorted(t.get_text() for a in fig.axes for t in a.texts)
    assert letters == ["(a)", "(b)"]


def test_units_in_axis_labels_go_in_parentheses(tmp_path):
    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([0, 1], [0, 1])
    ax[0, 0].set_xlabel("$t$ [s]")
    ax[0, 0].set_ylabel("x[0]")                    # an index, not a unit: kept
    assert any("unit in brackets" in m for m in review_figure(fig, "raw").get(6, []))
    plotting.save_figure(fig, tmp_path / "u")
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == ("$t$ (s)", "x[0]")
    assert not any("unit in brackets" in m for m in review_figure(fig, "saved").get(6, []))


# ------------------------------------------------------- rules 7 and 8 on planted cases
KINDS = ("HB", "LP", "BP", "UZ", "LPC", "BPC", "PD", "NS", "GH", "BT", "CP", "ZH", "CPC",
         "R1", "R2", "R3", "R4")


def test_every_special_point_kind_has_a_marker_of_its_own():
    assert set(KINDS) <= set(plotting.MARKERS)
    assert len(set(plotting.MARKERS.values())) == len(plotting.MARKERS)
    assert plotting.OTHER_MARKER not in plotting.MARKERS.values()
    fig, ax = plotting.figure(managed=False)
    plotting.mark_point(ax[0, 0], 1.0, 1.0, "USER", "")      # a user point is a UZ
    plotting.mark_point(ax[0, 0], 2.0, 1.0, "design", "")    # no kind: not HB's circle
    assert [ln.get_marker() for ln in ax[0, 0].lines] == ["*", plotting.OTHER_MARKER]


def _diagram(tmp_path, label="HB1"):
    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([0, 1, 2], [0, 1, 0], label="cycles")
    plotting.mark_point(ax[0, 0], 1.0, 1.0, label[:2], f"{label} $k_4$ = 1")
    ax[0, 0].set_xlabel("$k_4$ (1/s)")
    ax[0, 0].set_ylabel(r"$\theta_1^{\max}$ (deg)")
    plotting.save_figure(fig, tmp_path / "d")
    return fig, pdf_text(tmp_path / "d.pdf")


def test_a_caption_names_only_the_special_points_drawn(tmp_path):
    fig, text = _diagram(tmp_path)
    ok = "The cycles from the Hopf point HB1; HB: a Hopf point."
    assert not caption_point_defects("d", ok, text)
    bad = caption_point_defects("d", ok + " GH: a generalised Hopf point, CPC: a cusp "
                                "of cycles, HB2.", text)
    assert [m.split("names ")[1].split(",")[0] for m in bad] == ["GH", "CPC", "HB2"]


def test_a_caption_says_what_is_drawn_against_what(tmp_path):
    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([0, 1], [1, 0])
    ax[0, 0].set_xlabel("$q_1$ (rad)")
    ax[0, 0].set_ylabel("$q_2$ (rad)")
    assert not caption_axes_defects("f", "The wheel angle $q_2$ against the pendulum "
                                    "angle $q_1$.", fig)
    assert caption_axes_defects("f", "The pendulum angle $q_1$ against the wheel angle "
                                "$q_2$.", fig)


def test_one_colour_means_one_thing_in_every_panel():
    def build(peaks_color):
        fig, ax = plotting.figure(1, 2, "page", managed=False)
        t = np.linspace(0, 1, 20)
        ax[0, 0].plot(t, t, color=plotting.PALETTE[0], label="reference run")
        ax[0, 0].plot(t, t ** 2, color=plotting.PALETTE[1], label="from -10 deg")
        ax[0, 0].axhline(0.5, color="k", ls=":", label="maximum of the cycle")
        ax[0, 1].plot(t, np.exp(-t), ".", color=peaks_color, label="peaks from -10 deg")
        ax[0, 1].plot(t, np.exp(-t), "k--", label="predicted decay")
        fig.legend(loc="outside lower center", ncols=3)
        return fig
    swapped = colour_defects(build(plotting.PALETTE[0]), "swap")   # blue: two meanings
    assert len(swapped) == 1 and "reference run" in swapped[0] and "peaks" in swapped[0]
    # the same colour with a second label is still a second meaning: one label per run
    assert colour_defects(build(plotting.PALETTE[1]), "same")
    fig, ax = plotting.figure(managed=False)
    plotting.plot_segments(ax[0, 0], [0, 1, 2, 3], [0, 1, 2, 3], [True, True, False, False],
                           "cycles")                       # stable and unstable: one meaning
    ax[0, 0].fill_between([0, 1], [0, 0], [1, 1], color=plotting.PALETTE[0], alpha=0.3,
                          label="cycles: range over 20 ms")  # a detail of the same thing
    ax[0, 0].plot([0, 1], [1, 0], "k:", label="optimal transfer (no terminal\ncost)")
    ax[0, 0].legend()
    fig.legend([ax[0, 0].lines[-1]], ["optimal transfer (no terminal cost)"])  # re-wrapped
    assert not colour_defects(fig, "branch"), colour_defects(fig, "branch")


def test_plot_segments_returns_the_styles_it_drew():
    """The styles a caption names come from the lines drawn (branch_table.drawn_styles):
    each returned style is a line of two points or more in that line style, and a lone
    last unstable point draws no dashed line, so none is returned."""
    for stable, want in (([True, True, False, False], ("stable", "unstable")),
                         ([True, True, True, False], ("stable",)),
                         ([None, False, False], ("unstable",))):
        fig, ax = plotting.figure(managed=False)
        got = plotting.plot_segments(ax[0, 0], range(len(stable)), range(len(stable)),
                                     stable, "cycles")
        drawn = {"stable" if ln.get_linestyle() == "-" else "unstable"
                 for ln in ax[0, 0].lines if len(ln.get_xdata()) > 1}
        assert got == want and set(got) == drawn, (stable, got, drawn)
        # the legend names what is drawn as a line, no more (a lone unstable point has
        # no 'unstable' entry)
        labels = {ln.get_label() for ln in ax[0, 0].lines
                  if not ln.get_label().startswith("_")}
        assert labels == {f"cycles ({w})" for w in want}, (stable, labels)
        # the lines cover every point once, joined at the runs' ends (no gap)
        xs = np.concatenate([ln.get_xdata() for ln in ax[0, 0].lines])
        assert set(xs) == set(range(len(stable)))


def test_a_hyphen_is_no_minus_sign_in_a_figure():
    """Rule 1: "SL -4.43" (alonso-anticontrol's sliding label) is a hyphen before a
    number; format_number sets the minus sign, as the tick labels and math do."""
    from reviewer import hyphen_minus_defects

    from workbench import format_number
    from workbench.notation import MINUS

    assert format_number(-4.43017) == MINUS + "4.43" and format_number(0.5, ".2f") == "0.50"
    for bad in ("SL -4.43", "HB $k_1$ = -0.9447", "extremes (-2.5679, 2.5679 rad)",
                "-.5 at the start", "k = [-1, 1]"):
        assert hyphen_minus_defects(bad, "f"), bad
    for ok in (f"SL {format_number(-4.43017)}", "$k_1 = -0.9447$", "R1-R4", "1-2 Hz",
               "10 -> 6 segments", "two-relay", "q1-q4", "(a)-(b)"):
        assert not hyphen_minus_defects(ok, "f"), ok
    # on a drawn figure: the label as text and its PDF text
    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([-5, 0], [0, 1])
    ax[0, 0].annotate("SL -4.43", (-4.43, 0.1))
    bad = review_figure(fig, "f").get(1, [])
    assert any("hyphen" in m and "SL -4.43" in m for m in bad), bad
    ax[0, 0].texts[0].set_text(f"SL {format_number(-4.43)}")
    assert not [m for m in review_figure(fig, "f").get(1, []) if "hyphen" in m]


def test_point_labels_keep_off_the_curves():
    """Issue 25, rule 7: a label's white box hides no piece of a curve where another
    place is free (the BPC1 label hid the branch it sits on)."""
    fig, ax = plotting.figure(managed=False)
    x = np.linspace(0, 1, 50)
    ax[0, 0].plot(x, x, ls="-")                       # through the up-right place
    ax[0, 0].set_xlim(0, 1)
    ax[0, 0].set_ylim(0, 1)
    (ann,) = plotting.place_labels(ax[0, 0], [(0.5, 0.5, "BPC1 $k_4$ = 1.0")])
    bb = ann.get_window_extent(plotting._renderer(fig))
    line = ax[0, 0].transData.transform(np.column_stack([x, x]))
    inside = ((line[:, 0] > bb.x0) & (line[:, 0] < bb.x1) & (line[:, 1] > bb.y0)
              & (line[:, 1] < bb.y1))
    assert not inside.any() and ann.get_position() != plotting.LABEL_OFFSETS[0]


def test_a_colour_swatch_in_a_legend_is_a_drawn_colour():
    from matplotlib.patches import Patch

    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([0, 1], [0, 1], color=plotting.PALETTE[0], ls="--")
    handles = [Patch(color=plotting.PALETTE[0], label="cycles"),
               Patch(color=plotting.PALETTE[1], label="cycles from HB1")]  # none drawn
    fig.legend(handles=handles, loc="outside lower center")
    bad = review_figure(fig, "s").get(7, [])
    assert bad == ["s: legend entry 'cycles from HB1': its colour is not drawn"]


# ------------------------------------------------------------ rule 8: what is true
def _saved(fig, tmp_path, name="f"):
    plotting.for_reader(fig)          # what save_figure does before writing (letters...)
    return fig


def _converging(n, t):
    return [np.exp(-(3 + 0.1 * k) * t) * 19 for k in range(n)]


def test_curves_on_top_of_each_other_are_caught_and_small_multiples_pass(tmp_path):
    """The overlays' defect: five controllers that all converge lie on one curve."""
    from reviewer import MAX_COINCIDENT

    t = np.linspace(0, 10, 400)
    fig, ax = plotting.figure(1, 1, "column", managed=False)
    for k, y in enumerate(_converging(5, t)):
        ax[0, 0].plot(t, y, color=plotting.PALETTE[k], label=f"controller {k}")
    ax[0, 0].set_xlabel("$t$ (s)")
    bad = review_figure(_saved(fig, tmp_path), "overlay").get(8, [])
    assert any("5 curves lie on top of each other" in m for m in bad), bad
    # at most MAX_COINCIDENT coinciding curves, or one panel per curve: no defect
    for n, (rows, cols) in ((MAX_COINCIDENT, (1, 1)), (5, (1, 2))):
        fig, ax = plotting.figure(rows, cols, "page", managed=False, sharey=True)
        for k, y in enumerate(_converging(n, t)):
            ax.ravel()[k % ax.size].plot(t, y, color=plotting.PALETTE[k])
        assert 8 not in review_figure(_saved(fig, tmp_path, f"ok{n}"), "ok"), n


def test_dense_coinciding_curves_are_caught_and_zoom_windows_pass(tmp_path):
    """fig9's defect: measured and simulated over a 300 s chirp in one column are one
    band; the same curves in a 6 s window can be told apart."""
    t = np.arange(0, 300, 0.005)
    y = 0.1 * np.sin((3 + t / 100) * t)
    for tag, sel, flagged in (("full", t >= 0, True), ("window", (t > 97) & (t < 103),
                                                        False)):
        fig, ax = plotting.figure(1, 1, "column", managed=False)
        ax[0, 0].plot(t[sel], y[sel], label="measured")
        ax[0, 0].plot(t[sel], y[sel] * 1.001, "--", label="simulated")
        bad = review_figure(_saved(fig, tmp_path, tag), tag).get(8, [])
        assert any("times per inch" in m for m in bad) is flagged, (tag, bad)
    # one dense curve alone (a record, a noise band) is not a comparison: no defect
    fig, ax = plotting.figure(1, 1, "column", managed=False)
    ax[0, 0].plot(t, y)
    assert 8 not in review_figure(_saved(fig, tmp_path, "alone"), "alone")


def _two_panels(tmp_path, dashed_in_b: bool):
    fig, ax = plotting.figure(1, 2, "page", managed=False)
    x = np.linspace(-1, 1, 21)
    for a in ax[0]:
        a.plot(x, 2 * x, "o")
    ax[0, 0].plot(x, 2 * x, "k--")
    if dashed_in_b:
        ax[0, 1].plot(x, 2 * x, "k--")
    return _saved(fig, tmp_path, f"two{dashed_in_b}")


def test_caption_styles_must_be_drawn_where_the_caption_says(tmp_path):
    """fig2's defect: 'dashed: the fitted slopes' for two panels, drawn in (a) only."""
    from reviewer import caption_style_defects

    fig = _two_panels(tmp_path, False)
    bad = caption_style_defects(fig, "The map (a) without and (b) with the "
                                     "compensation; dashed: the fitted slopes.")
    assert len(bad) == 1 and "'dashed'" in bad[0] and "1 of 2" in bad[0], bad
    # scoped to the panel that draws it, or drawn in both: true
    assert not caption_style_defects(fig, "(a) The map, dashed: the fitted slopes; (b) "
                                          "the compensated map.")
    assert not caption_style_defects(_two_panels(tmp_path, True),
                                     "(a) and (b); dashed: the fitted slopes.")
    # a convention needs its style somewhere; a marker word only as a key
    bad = caption_style_defects(fig, "Stable dashed, unstable dotted; crosses: the "
                                     "simulation; the pair that crosses zero (cross).")
    words = sorted(re.search(r"caption's '([\w-]+)'", m)[1] for m in bad)
    assert words == ["cross", "crosses", "dotted"], bad
    assert not caption_style_defects(fig, "Circles: the measured map; the curve crosses "
                                          "zero at the square root of 2.")
    # a range of panels: every panel of (a)-(b) must draw it
    bad = caption_style_defects(fig, "(a)-(b) the maps, dashed: the fitted slopes.")
    assert bad and "1 of 2" in bad[0], bad


def _stop_runs():
    """Two synthetic runs with the stops: one free for 10 s; one that hits the stop at
    -10 deg, bounces, sticks and ends at 0.62 s (the wheel-speed limit), before its
    disturbance would start at 2 s (gritli-tracking's defect: the caption blamed it)."""
    from workbench.core import Status
    from workbench.models import gritli
    from workbench.papers.gritli import tracking as T
    from workbench.problem import ProblemRun

    G = P.get("gritli-tracking").module
    values = ProblemRun(G.NAME, G.PARAMETERS, None, fast=True).model_values(
        gritli.closed_loop())
    opts = T.TrackingOptions(stops=True)
    t = np.arange(0.0, 10.0005, 5e-3)
    scns = {s.name: s for s in T.paper_scenarios()}
    sig = np.deg2rad(opts.sigma_deg)
    ref = gritli.theta_to_x(np.array([0.15 * np.sin(10 * t), 0 * t, 1.5 * np.cos(10 * t),
                                      200 * np.cos(10 * t)]), values).T
    free = T.TrackingResult(status=Status.SUCCESS, message="", options=opts,
                            scenario=scns["nominal_10deg"], t=t, x=ref * 1.01, xr=ref,
                            v=0.1 * np.sin(10 * t))
    x = ref.copy()
    stuck = t >= 0.58
    x[stuck, 0], x[stuck, 2] = -sig, 0.0
    x[t > 0.62] = np.nan

    def state(q1, p1, mode):
        return np.array([q1, 0, p1, 0, 0, 0, 0, 0, mode])
    events = [(0.575, "impact", state(-sig, -0.02, 0), state(-sig, 0.01, 0)),
              (0.58, "impact", state(-sig, -0.005, 0), state(-sig, 0.0, -1)),
              (0.62, "wheel_runaway", state(-sig, 0, -1), state(-sig, 0, -1))]
    ended = T.TrackingResult(status=Status.TERMINATED, message="terminal event",
                             options=opts, scenario=scns["disturbance_const_1.5"], t=t, x=x,
                             xr=ref, v=np.where(stuck, opts.vmax, 0.0), events=events)
    return G, values, free, ended


def test_the_stops_caption_says_why_each_run_ends_and_the_figure_marks_it(tmp_path):
    from reviewer import caption_style_defects

    G, values, free, ended = _stop_runs()
    cap = G._stops_caption([free, ended], values)
    assert "nominal_10deg" not in cap and "disturbance_const" not in cap  # display names
    one, two = cap.split("nominal, 10$^\\circ$ (")[1].split("constant disturbance 1.5 N m")
    assert "no impact" in one and "runs to $t = 10$ s" in one
    assert "2 impacts" in two and "then sticks" in two
    assert "$t = 0.620$ s, where the run ends" in two
    assert "before its disturbance starts at $t = 2$ s" in two
    with plotting.style():            # as the problem builds and saves it
        fig = _saved(G._stops_fig([free, ended], values), tmp_path, "stops")
    assert not review_figure(fig, "stops") and not caption_style_defects(fig, cap, "stops")
    for ax in fig.axes[::2]:          # whole-run column: the end is marked where it ends
        ends = [ln.get_xydata()[0] for ln in ax.lines if ln.get_marker() == "X"]
        assert ends and abs(ends[0][0] - 0.62) < 6e-3, ends
    # no run ended: the caption names no end marker and no impact window
    cap = G._stops_caption([free], values)
    assert "(cross)" not in cap and "right:" not in cap


def test_string_tick_labels_get_display_names():
    """set_ticks(locs, labels) (a FuncFormatter since matplotlib 3.10) in display names:
    tracking-comparison/costs ticks read "nominal 10deg" before."""
    fig, ax = plotting.figure(managed=False)
    ax[0, 0].plot([0, 1], [0, 1])
    ax[0, 0].set_yticks([0, 1], ["nominal_10deg", "lmi-dz"])
    plotting.for_reader(fig)
    fig.draw_without_rendering()
    assert [t.get_text() for t in ax[0, 0].get_yticklabels()] == ["nominal, 10°",
                                                                   "LMI, dead zone"]


def test_the_line_style_changes_at_the_bifurcation_not_at_the_next_point():
    """A branch stable past its Hopf point (rows: unstable, unstable, the HB row whose
    computed stability is rounding, stable, stable): the dashed line ends at the HB
    point and the solid one starts there (branch_table.drawing_stability), not at the
    next computed point."""
    from workbench.branch_table import drawing_stability, stability_runs

    rows = [{"stable": False}, {"stable": False}, {"stable": False, "special": "HB"},
            {"stable": True}, {"stable": True, "special": "UZ"}]
    st = drawing_stability(rows)
    assert st == [False, False, None, True, True]
    assert stability_runs(st) == [(0, 3, False), (2, 5, True)]
    back = [{"stable": True}, {"stable": True, "special": "LPC"}, {"stable": False}]
    assert stability_runs(drawing_stability(back)) == [(0, 2, True), (1, 3, False)]
