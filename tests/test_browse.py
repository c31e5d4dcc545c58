"""The browsable report (workbench.browse), rendered in headless Chromium."""

import json
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from workbench import problem as P
from workbench.browse import write_report
from workbench.core import InputError
from workbench.report import Column, Table

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Two problems in fast mode (one with an override) and an identify-style folder."""
    root = tmp_path_factory.mktemp("results")
    for name, over in (("gritli-hopf", {"I1": 0.04}), ("alonso-anticontrol", {})):
        res = P.solve(name, over, fast=True)
        P.write(res, root / name, P.get(name), over, True)
    t = Table("estimates", "Identification of $q_1$", [Column("parameter", symbols=True),
                                                       Column("value", "", ".4g")])
    t.add("sigma_a1", 0.0031)
    res = P.ProblemResult(status="success", message="fit converged", name="identify-demo",
                          summary={"residual_std": 0.002}, tables=[t],
                          params={"Ts": 0.005}, timings={"total": 0.1})
    P.write(res, root / "identify-demo", None, {}, False)
    write_report(root)
    return root


def test_every_folder_gets_a_page_and_the_index_counts_them(results):
    index = (results / "index.html").read_text()
    for name in ("gritli-hopf", "alonso-anticontrol", "identify-demo"):
        assert f"href='{name}.html'" in index and (results / f"{name}.html").exists()
    page = (results / "gritli-hopf.html").read_text()
    assert "class='override'" in page            # I1 = 0.04 highlighted
    assert "doi:10.1007/s11071-017-3578-y" in page
    assert "<figcaption>" in page and "stability_chart.png" in page
    assert "http" not in page.replace("doi:", "")  # nothing fetched from a network


def test_report_refuses_a_page_it_did_not_write(results, tmp_path):
    own = tmp_path / "res"
    shutil.copytree(results / "identify-demo", own / "identify-demo")
    (own / "index.html").write_text("<html>my notes</html>")
    with pytest.raises(InputError, match="index.html"):
        write_report(own)
    assert (own / "index.html").read_text() == "<html>my notes</html>"
    assert not (own / "identify-demo.html").exists()      # refused before any write
    assert not (own / "report.css").exists()


def test_report_cli(cli, results, tmp_path):
    r = cli("report", "--results", str(results))
    assert r.returncode == 0 and "3 pages" in r.stdout, r.stdout + r.stderr
    r = cli("report", "--results", str(tmp_path / "none"))
    assert r.returncode == 2 and "--results" in r.stderr


def _browser():
    exe = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                if shutil.which(n)), None)
    if exe is None:
        pytest.skip("no Chromium: install Debian's 'chromium' package (.ci/run does)")
    sync = pytest.importorskip("playwright.sync_api",
                               reason="playwright not installed (pip install playwright)")
    return exe, sync


def test_pages_render_in_headless_chromium(results, tmp_path):
    exe, sync = _browser()
    pages = sorted(results.glob("*.html"))
    with sync.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1200, "height": 1400})
        for html in pages:
            page.goto(html.as_uri())
            page.wait_for_load_state("load")
            broken = page.evaluate("Array.from(document.images).filter(i => !(i.complete "
                                   "&& i.naturalWidth > 0)).map(i => i.src)")
            assert not broken, (html.name, broken)
            for href in page.evaluate("Array.from(document.links).map(a => a.href)"):
                target = Path(unquote(urlparse(href).path))
                assert target.exists(), (html.name, href)        # no broken link
            if html.name == "index.html":
                assert "3 results folders succeeded" in page.inner_text("#totals")
                continue
            man = json.loads((results / html.stem / "manifest.json").read_text())
            passed = sum(c["outcome"] == "passed" for c in man["checks"])
            assert int(page.inner_text("#checks-passed")) == passed
            assert page.inner_text("#status") == man["status"]
            # the style sheet beside the pages is applied (no network, no script)
            colour = page.evaluate("getComputedStyle(document.querySelector('#status'))"
                                   ".backgroundColor")
            assert colour == "rgb(27, 120, 55)", colour
            assert page.locator("table.wb caption").count() >= len(man["tables"])
            assert page.locator("figure img").count() == len(man["figures"])
        # the numbers as rendered, read back from the DOM
        page.goto((results / "alonso-anticontrol.html").as_uri())
        summary = json.loads((results / "alonso-anticontrol" / "summary.json").read_text())
        shown = float(page.inner_text("td[data-key='amplitude_rad']"))
        assert shown == pytest.approx(summary["amplitude_rad"], rel=1e-9)
        shot = tmp_path / "alonso-anticontrol.png"
        page.screenshot(path=str(shot), full_page=True)
        browser.close()
    assert shot.stat().st_size > 20_000
