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


@pytest.mark.e2e
def test_every_folder_gets_a_page_and_the_index_counts_them(results):
    index = (results / "index.html").read_text()
    for name in ("gritli-hopf", "alonso-anticontrol", "identify-demo"):
        assert f"href='{name}.html'" in index and (results / f"{name}.html").exists()
    page = (results / "gritli-hopf.html").read_text()
    assert "class='override'" in page            # I1 = 0.04 highlighted
    assert "doi:10.1007/s11071-017-3578-y" in page
    assert "<figcaption>" in page and "stability_chart.png" in page
    assert "http" not in page.replace("doi:", "")  # nothing fetched from a network


@pytest.mark.e2e
def test_report_refuses_a_page_it_did_not_write(results, tmp_path):
    own = tmp_path / "res"
    shutil.copytree(results / "identify-demo", own / "identify-demo")
    (own / "index.html").write_text("<html>my notes</html>")
    with pytest.raises(InputError, match="index.html"):
        write_report(own)
    assert (own / "index.html").read_text() == "<html>my notes</html>"
    assert not (own / "identify-demo.html").exists()      # refused before any write
    assert not (own / "report.css").exists()


@pytest.mark.e2e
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


@pytest.mark.e2e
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


# ------------------------------------------------------------------ hostile folders (issue 23)
def _small(folder, figure=False):
    """A small results folder from the workbench's writer (no solve); with ``figure`` a
    figure entry whose PNG and PDF exist (stand-ins: the links are what is checked)."""
    t = Table("a", "fake", [Column("x")])
    t.add(1.0)
    res = P.ProblemResult(status="success", message="fake", name=folder.name, tables=[t],
                          timings={"total": 0.0})
    P.write(res, folder, None, {}, False)
    if figure:
        man = json.loads((folder / "manifest.json").read_text())
        man["figures"], man["captions"] = ["fig"], {"fig": "a figure"}
        (folder / "manifest.json").write_text(json.dumps(man))
        (folder / "fig.png").write_bytes(b"\x89PNG\r\n")
        (folder / "fig.pdf").write_bytes(b"%PDF-1.4\n")
    return folder


def _spoil(folder, file, key, value):
    path = folder / file
    if key is None:
        path.write_text(json.dumps(value))
        return
    data = json.loads(path.read_text())
    data[key] = value
    path.write_text(json.dumps(data))


#: Structurally wrong files, each in its own folder: (file, key or None for the whole
#: file, value).
SPOILED = {"summary-list": ("summary.json", None, [1, 2]),
           "summary-null": ("summary.json", None, None),
           "checks-string": ("manifest.json", "checks", "all passed"),
           "captions-string": ("manifest.json", "captions", "a caption"),
           "parameters-string": ("manifest.json", "parameters", "I1=0.04"),
           "git-null": ("manifest.json", "git", None),
           "timings-list": ("manifest.json", "timings_s", [1.0, 2.0]),
           "figure-escape": ("manifest.json", "figures", ["../../../../../etc/passwd"]),
           "table-escape": ("tables.json", "tables", [{"name": "../../x", "caption": "c",
                                                       "columns": [], "rows": []}]),
           "table-absolute": ("tables.json", "tables", [{"name": "/tmp/x", "caption": "c",
                                                         "columns": [], "rows": []}]),
           "checks-items": ("manifest.json", "checks", [["passed"]]),
           "figures-number": ("manifest.json", "figures", [3]),
           "figures-hidden": ("manifest.json", "figures", [".x"]),
           "packages-list": ("manifest.json", "packages", ["numpy"]),
           "command-string": ("manifest.json", "command", "rm -rf /")}
GOOD = ["good", "a#b", "c?d", "e%41f g", "index"]


@pytest.fixture
def hostile(tmp_path):
    root = tmp_path / "results"
    for name in GOOD:
        _small(root / name, figure=True)
    for name, (file, key, value) in SPOILED.items():
        _spoil(_small(root / name, figure=True), file, key, value)
    return root


def _links(html_text):
    import re

    links = re.findall(r"(?:href|src)='([^']*)'", html_text)
    for a in (x for x in links if x.startswith("#")):      # the table of contents
        assert f"id='{a[1:]}'" in html_text, a
    return [x for x in links if not x.startswith("#")]


def test_hostile_report_skips_wrong_folders_and_finishes_the_others(hostile):
    rep = write_report(hostile)
    assert sorted(f.name for f, _ in rep.skipped) == sorted(SPOILED)
    assert not rep.success and f"{len(SPOILED)} folder(s) skipped" in rep.message
    assert sorted(e["name"] for e in rep.folders) == sorted(GOOD)
    index = (hostile / "index.html").read_text()
    assert "id='totals'" in index and "5 of 5 results folders succeeded" in index
    for name in SPOILED:                          # no page, no link for a skipped folder
        assert not (hostile / f"{name}.html").exists() and name not in index
    for page in [hostile / "index.html"] + rep.pages:
        text = page.read_text()
        assert "passwd" not in text and "../" not in text.replace("&larr;", "")
        for link in _links(text):
            target = hostile / unquote(link)
            assert target.exists(), (page.name, link)
            assert target.resolve().is_relative_to(hostile.resolve()), link
    # the folder named index has its own page, and the index is still the index
    page = {e["name"]: e["page"] for e in rep.folders}["index"]
    assert page != "index.html" and f"href='{page}'" in index
    assert "<h1>index</h1>" in (hostile / page).read_text()
    # '#', '?' and '%' are encoded in hrefs and image sources
    assert "href='a%23b.html'" in index and "href='c%3Fd.html'" in index
    assert "href='e%2541f%20g.html'" in index
    assert "src='a%23b/fig.png'" in (hostile / "a#b.html").read_text()


def test_hostile_report_cli_names_each_skipped_folder_in_one_line(hostile, cli):
    r = cli("report", "--results", str(hostile))
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == len(SPOILED)
    for name in SPOILED:
        assert sum(f"skipped {hostile / name}:" in ln for ln in lines) == 1, lines
    assert "5 pages" in r.stdout and (hostile / "index.html").exists()


def _png(path):
    """A valid 1 x 1 PNG (so a browser can load it)."""
    import struct
    import zlib

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2,
                                                                      0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(b"\x00\xff\x00\x00"))
                     + chunk(b"IEND", b""))


def test_hostile_folder_names_resolve_in_headless_chromium(hostile):
    """Folder names with #, ?, % and a space, and one named index: in a real browser
    every link of the index and of their pages resolves and every image loads."""
    exe, sync = _browser()
    for name in GOOD:
        _png(hostile / name / "fig.png")
    rep = write_report(hostile)
    with sync.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        page = browser.new_page()
        for html in [hostile / "index.html"] + rep.pages:
            page.goto(html.as_uri())
            page.wait_for_load_state("load")
            broken = page.evaluate("Array.from(document.images).filter(i => !(i.complete "
                                   "&& i.naturalWidth > 0)).map(i => i.src)")
            assert not broken, (html.name, broken)
            hrefs = page.evaluate("Array.from(document.links).map(a => a.href)")
            assert hrefs
            for href in hrefs:
                assert Path(unquote(urlparse(href).path)).exists(), (html.name, href)
        page.goto((hostile / "index.html").as_uri())
        names = page.evaluate("Array.from(document.querySelectorAll('#index a'))"
                              ".map(a => a.textContent)")
        assert sorted(names) == sorted(GOOD)
        browser.close()
