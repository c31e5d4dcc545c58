"""The browsable report: static HTML pages over the results folders.

:func:`write_report` reads every workbench results folder under ``results/`` (named
problems, ``compare-*`` and ``identify-*`` folders alike) and writes ``results/index.html``
and one page ``results/NAME.html`` per folder: status and every check, the headline
numbers, every table, every figure with its caption, the manifest (parameters with the
overrides highlighted, versions, commit, seed, wall times) and the paper it reproduces.
The pages need no server, no network and no script; they link the folders' own PNG and
PDF files.  Reads what the solvers wrote; computes nothing.
"""

from __future__ import annotations

import hashlib
import html
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable
from urllib.parse import quote

from .core import InputError, Result, Status, bad
from .notation import Headline, caption_html, describe, fallback_headline, summary_value, to_text
from .report import (
    commits_behind,
    git_commit,
    is_results_folder,
    plain_name,
    read_manifest,
    stored_tables,
)

GENERATOR = '<meta name="generator" content="iwp-workbench report">'

CSS = """
body{font-family:Georgia,'Times New Roman',serif;max-width:1100px;margin:1.5em auto;
padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #ccc;
margin-top:1.6em}
table.wb{border-collapse:collapse;margin:.8em 0;font-size:.85em}
table.wb caption{caption-side:top;text-align:left;font-style:italic;padding:.3em 0}
table.wb th,table.wb td{padding:.2em .6em;border-bottom:1px solid #ddd;vertical-align:top}
table.wb thead th{border-bottom:2px solid #555;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
p.notes{font-size:.8em;color:#444;max-width:60em}
.status{display:inline-block;padding:.1em .5em;border-radius:.3em;color:#fff}
.success,.passed{background:#1b7837}.failed,.checks_failed{background:#b2182b}
.na{background:#777}.other{background:#b35806}
tr.outcome-failed td{background:#fbe3e3}tr.outcome-n\\/a td{color:#666}
tr.override td{background:#fff3c4;font-weight:bold}
figure{margin:1em 0;page-break-inside:avoid}figure img{max-width:100%;height:auto;
border:1px solid #eee}figcaption{font-size:.85em;max-width:60em}
.ref{font-size:.9em;background:#f6f6f6;padding:.5em .8em;border-left:3px solid #0072B2}
code{font-size:.9em}details{margin:.5em 0}
nav.toc{font-size:.9em;background:#f6f6f6;padding:.4em .8em;margin:.8em 0}
nav.toc ol{margin:.2em 0;padding-left:1.4em}nav.toc ol ol li{display:inline;margin-right:.6em}
.banner{background:#fff3c4;border-left:4px solid #b35806;padding:.5em .8em}
div.scroll{overflow-x:auto}div.scroll td{white-space:normal;overflow-wrap:anywhere;
max-width:28em}p.tnum{margin:.8em 0 0}
"""


@dataclass(frozen=True, eq=False, kw_only=True)
class ReportResult(Result):
    """What :func:`write_report` wrote: ``index`` and one page per folder in ``pages``;
    ``folders`` holds per-folder status and check counts, ``skipped`` the folders left
    out, each with the reason (a structurally wrong ``summary.json`` or manifest)."""

    index: Path | None = None
    pages: list = field(default_factory=list)
    folders: list = field(default_factory=list)
    skipped: list = field(default_factory=list)


def _e(s: Any) -> str:
    return html.escape(str(s))


def _href(*parts: str) -> str:
    """A relative link to ``parts`` (a folder, a file in it): every part URL-encoded
    (``#``, ``?``, ``%`` and spaces in folder names), then escaped for the attribute."""
    return html.escape("/".join(quote(p, safe="") for p in parts))


_DICTS = ("captions", "git", "timings_s", "packages", "options", "conventions",
          "tolerances", "settings", "overrides")
_LISTS = ("checks", "parameters", "figures", "tables")


def _checked(folder: Path, man: dict, summary: Any) -> None:
    """Refuse (:class:`~workbench.core.InputError`) a results folder whose manifest or
    summary does not have the shape the workbench writes: the report skips it."""
    where = f"{folder.name}/"
    if not isinstance(summary, dict):
        raise bad(where + "summary.json", summary, "a JSON object")
    for key in _DICTS:
        if key in man and not isinstance(man[key], dict):
            raise bad(f"{where}manifest.json: {key}", man[key], "a JSON object")
    for key in _LISTS:
        if key in man and not isinstance(man[key], list):
            raise bad(f"{where}manifest.json: {key}", man[key], "a JSON list")
    for key in ("checks", "parameters"):
        for item in man.get(key, []):
            if not isinstance(item, dict) or not isinstance(item.get("overridden", []),
                                                            (list, bool)):
                raise bad(f"{where}manifest.json: {key}", item, "a list of JSON objects")
    for c in summary.get("checks", []) if isinstance(summary.get("checks"), list) else []:
        if not isinstance(c, dict):
            raise bad(where + "summary.json: checks", c, "a list of JSON objects")
    for f in man.get("figures", []):
        plain_name(f, "figure name", folder / "manifest.json")
    for key in ("command",):
        if man.get(key) is not None and not (isinstance(man[key], list)
                                             and all(isinstance(a, str) for a in man[key])):
            raise bad(f"{where}manifest.json: {key}", man[key], "a list of strings")


def _status_class(status: str) -> str:
    return {"success": "success", "checks_failed": "failed", "passed": "passed",
            "failed": "failed", "n/a": "na"}.get(status, "other")


def _value(v: Any) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, float):
        return f"{v:.10g}"
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return _e(json.dumps(v[:8])[:-1] + ", ...]")
    return _e(json.dumps(v) if isinstance(v, (list, tuple, dict)) else v)


def checks_html(checks: list[dict]) -> str:
    """Every check (passed, failed, not applicable) as an HTML table."""
    rows = "".join(
        f"<tr class='outcome-{_e(c.get('outcome'))}'><td>{to_text(c.get('name', ''), True)}"
        f"</td><td>{_e(c.get('kind', ''))}</td><td><span class='status "
        f"{_status_class(c.get('outcome', ''))}'>{_e(c.get('outcome'))}</span></td>"
        f"<td class='num'>{_value(c.get('value'))}</td><td class='num'>"
        f"{_value(c.get('reference'))}</td><td class='num'>{_value(c.get('tolerance'))}</td>"
        f"<td>{to_text(_note(c), True)}</td></tr>" for c in checks)
    return ("<table class='wb' id='checks'><thead><tr><th>check</th><th>kind</th>"
            "<th>outcome</th><th>value</th><th>reference</th><th>tolerance</th>"
            f"<th>note</th></tr></thead><tbody>{rows}</tbody></table>")


def _note(c: dict) -> str:
    if c.get("overridden"):
        return "not applicable: overridden " + ", ".join(c["overridden"])
    return c.get("note") or ""


_SCALAR = (int, float, str, bool)
_POWER = re.compile(r"\^(-?\d+)")


def _unit_html(unit: str) -> str:
    """A unit as HTML, its powers raised: ``kg m^2`` -> ``kg m<sup>2</sup>``."""
    return _POWER.sub(r"<sup>\1</sup>", _e(unit))


def headline_rows(problem: str, summary: dict, stored: dict | None = None,
                  units: dict | None = None) -> list[tuple[str, Any, Headline, bool]]:
    """The headline numbers of a summary as (key, value, description, registered): the
    entries the problem's :data:`~workbench.notation.HEADLINES` names (in their order),
    then every other scalar of the summary and one level down.  ``stored``: the
    descriptions a results folder's manifest holds (else those registered for
    ``problem``; ``units``: the parameters' units, name -> unit); an undescribed entry
    gets :func:`~workbench.notation.fallback_headline` (``registered`` False)."""
    from .problem import problem_headlines

    table = stored if isinstance(stored, dict) and stored else problem_headlines(problem)
    keys = [k for k in table if "*" not in k]
    for k, v in summary.items():
        if k in ("problem", "status", "message", "checks"):
            continue
        if isinstance(v, _SCALAR):
            keys.append(k)
        elif isinstance(v, dict):
            keys += [f"{k}.{k2}" for k2, v2 in v.items() if isinstance(v2, _SCALAR)]
    rows = []
    for k in dict.fromkeys(keys):
        v = summary_value(summary, k)
        if not isinstance(v, _SCALAR):
            continue
        h = describe(problem, k, table, units)
        rows.append((k, v, h or fallback_headline(k), h is not None))
    return rows


def _headline(summary: dict, man: dict) -> str:
    """The headline numbers as a table: meaning, symbol, value, unit (the summary key
    in a tooltip)."""
    units = {p.get("name"): p.get("unit", "") for p in man.get("parameters", [])
             if isinstance(p, dict)}
    rows = headline_rows(str(man.get("problem", summary.get("problem", ""))), summary,
                         man.get("headlines"), units)
    body = "".join(
        f"<tr><td title='{_e(k)}'>{caption_html(h.meaning)}</td><td>"
        + (to_text(f"${h.symbol}$", True) if h.symbol else "")
        + f"</td><td class='num' data-key='{_e(k)}'>"
        + (caption_html(f"{v:.10g}") if isinstance(v, float) else _value(v))
        + f"</td><td>{_unit_html(h.unit)}</td></tr>"
        for k, v, h, _ in rows)
    return ("<table class='wb' id='headline'><thead><tr><th>quantity</th><th>symbol</th>"
            "<th>value</th><th>unit</th></tr></thead><tbody>" + body + "</tbody></table>"
            ) if rows else "<p>No scalar headline numbers (see the tables).</p>"


def _parameters(man: dict) -> str:
    rows = []
    for p in man.get("parameters", []):
        cls = " class='override'" if p.get("overridden") else ""
        rows.append(f"<tr{cls}><td><code>{_e(p.get('name'))}</code></td><td class='num'>"
                    f"{_value(p.get('value'))}</td><td class='num'>"
                    f"{_value(p.get('default', ''))}</td><td>{_e(p.get('unit', ''))}</td>"
                    f"<td>{_e(p.get('description', ''))}</td><td>{_e(p.get('source', ''))}"
                    "</td></tr>")
    return ("<table class='wb' id='parameters'><caption>Parameters (overridden values "
            "highlighted)</caption><thead><tr><th>name</th><th>value</th><th>default</th>"
            "<th>unit</th><th>meaning</th><th>source</th></tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


def _kv(title: str, d: dict, ident: str) -> str:
    rows = "".join(f"<tr><td><code>{_e(k)}</code></td><td>{_value(v)}</td></tr>"
                   for k, v in d.items())
    return (f"<table class='wb' id='{ident}'><caption>{_e(title)}</caption><tbody>{rows}"
            "</tbody></table>")


#: The style sheet every page links (written once beside the pages).
STYLESHEET = "report.css"
_CSS_TAG = "/* iwp-workbench report */"


def _page(title: str, body: str, up: str = "") -> str:
    nav = f"<p><a href='{up}'>&larr; all results</a></p>" if up else ""
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"{GENERATOR}<title>{_e(title)}</title><link rel='stylesheet' "
            f"href='{STYLESHEET}'></head><body>{nav}{body}</body></html>\n")


def _counts(checks: list[dict]) -> dict[str, int]:
    out = {"passed": 0, "failed": 0, "n/a": 0}
    for c in checks:
        out[c.get("outcome", "failed")] = out.get(c.get("outcome", "failed"), 0) + 1
    return out


def folder_page(folder: Path, page: str | None = None) -> tuple[str, dict]:
    """The HTML page of one results folder and its entry for the index (``page``: the
    page's file name, default ``NAME.html``).  A folder whose manifest or summary has
    the wrong shape, or names a file outside itself, is refused with
    :class:`~workbench.core.InputError`."""
    folder = Path(folder)
    man = read_manifest(folder) or {}
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    _checked(folder, man, summary)
    name = folder.name
    status = man.get("status", summary.get("status", "unknown"))
    checks = man.get("checks", [])
    n = _counts(checks)
    total = man.get("timings_s", {}).get("total")
    parts = [f"<h1>{_e(name)}</h1>",
             f"<p>{_e(man.get('description', ''))}</p>",
             f"<p>Status: <span class='status {_status_class(status)}' id='status'>"
             f"{_e(status)}</span> {_e(man.get('message', ''))}</p>",
             f"<p>Checks: <b id='checks-passed'>{n['passed']}</b> passed, "
             f"<b id='checks-failed'>{n['failed']}</b> failed, {n['n/a']} not applicable"
             + (f"; wall time {total:.1f} s" if isinstance(total, (int, float)) else "")
             + ("; <b>fast mode</b>" if man.get("fast") else "") + ".</p>"]
    if man.get("reference"):
        parts.append(f"<p class='ref'>Reproduces: {_e(man['reference'])}</p>")
    git = man.get("git", {})
    behind = commits_behind(git.get("commit"))      # against the code of this package
    if behind:
        head = (git_commit().get("commit") or "")[:7]
        parts.append(f"<p class='banner stale' id='stale'>These results were written at "
                     f"commit <code>{_e(str(git.get('commit'))[:7])}</code>, {behind} "
                     f"commit{'s' * (behind > 1)} behind the code (<code>{_e(head)}</code>)"
                     ": solve again for results of the current code.</p>")
    figs = man.get("figures", [])
    caps = man.get("captions", {})
    tables = [t for t in (stored_tables(folder) or []) if t.name != "checks"]
    toc = ([("figures", "Figures")] * bool(figs) + [("tables", "Tables")]
           + [("checks-section", "Checks"), ("headline-section", "Headline numbers"),
              ("provenance", "Provenance")])
    parts.append("<nav class='toc' id='toc'><b>Contents</b><ol>" + "".join(
        f"<li><a href='#{a}'>{t}</a>" + ("<ol>" + "".join(
            f"<li><a href='#fig-{_e(f)}'>Fig. {i}</a></li>" for i, f in enumerate(figs, 1))
            + "</ol>" if a == "figures" else "<ol>" + "".join(
            f"<li><a href='#{_e(x.label)}'>Table {i}</a></li>" for i, x in enumerate(
                tables, 1)) + "</ol>" if a == "tables" and tables else "") + "</li>"
        for a, t in toc) + "</ol></nav>")
    if figs:
        parts.append("<h2 id='figures'>Figures</h2>")
    for i, f in enumerate(figs, 1):
        cap = caps.get(f, "")
        parts.append(f"<figure id='fig-{_e(f)}'><img src='{_href(name, f + '.png')}' "
                     f"alt='{_e(to_text(cap))}'><figcaption><b>Fig. {i}.</b> "
                     f"{caption_html(cap)} (<a href='{_href(name, f + '.pdf')}'>PDF</a>, "
                     f"<code>{_e(f)}</code>)</figcaption></figure>")
    parts.append("<h2 id='tables'>Tables</h2>")
    if stored_tables(folder) is not None:
        for i, t in enumerate(tables, 1):
            links = ", ".join(f"<a href='{_href(name, t.name + '.' + ext)}'>{lab}</a>"
                              for ext, lab in (("csv", "CSV"), ("tex", "TeX"),
                                               ("md", "MD")) if (folder / f"{t.name}.{ext}"
                                                                 ).exists())
            parts.append(f"<div class='table'><p class='tnum'><b>Table {i}</b> "
                         f"(<code>{_e(t.name)}</code>; {links})</p>{t.to_html()}</div>")
    else:
        for t in man.get("tables", []):
            p = folder / f"{plain_name(t, 'table name', folder / 'manifest.json')}.md"
            if p.exists():
                parts.append(f"<pre>{_e(p.read_text())}</pre>")
    parts += [f"<h2 id='checks-section'>Checks</h2><details><summary>{n['passed']} passed, "
              f"{n['failed']} failed, {n['n/a']} not applicable (show all)</summary>"
              f"<div class='scroll'>{checks_html(checks)}</div></details>",
              "<h2 id='headline-section'>Headline numbers</h2>", _headline(summary, man)]
    git = man.get("git", {})
    parts += ["<h2 id='provenance'>Provenance</h2>",
              f"<p>Seed: <code>{_e(man.get('seed'))}</code>; commit <code>"
              f"{_e(git.get('commit'))}</code>" + (" (uncommitted changes)" if git.get("dirty")
                                                   else "")
              + f"; written {_e(man.get('created', ''))}; command <code>"
              f"{_e(' '.join(man.get('command') or []))}</code>.</p>",
              _parameters(man),
              _kv("Wall times (s)", {k: (round(v, 3) if isinstance(v, float) else v)
                                     for k, v in man.get("timings_s", {}).items()}, "timings"),
              _kv("Package versions", man.get("packages", {}), "packages"),
              "<details><summary>Options, conventions and tolerances</summary>",
              _kv("Options", man.get("options", {}), "options"),
              _kv("Conventions", man.get("conventions", {}), "conventions"),
              _kv("Tolerances", man.get("tolerances", {}), "tolerances"),
              _kv("Settings", man.get("settings", {}), "settings"), "</details>"]
    entry = {"name": name, "status": status, "checks": n, "total_s": total,
             "description": man.get("description", ""), "page": page or f"{name}.html"}
    return _page(f"{name}: iwp-workbench results", "\n".join(parts), "index.html"), entry


def _ours(path: Path) -> bool:
    """True if ``path`` is absent or a page (or the style sheet) this module wrote."""
    if not path.exists():
        return True
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            head = fh.read(4096)
            return GENERATOR in head or head.startswith(_CSS_TAG)
    except OSError:
        return False


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _page_names(names: list[str]) -> dict[str, str]:
    """The page file of each results folder: ``NAME.html``, unless that is the index's
    (a folder named ``index``) or another folder's, or too long for the OS: then
    ``NAME-2.html`` (and on), or a cut name with a hash."""
    used, out = {"index.html"}, {}
    for name in names:
        stem = name
        if len(name.encode("utf-8", "surrogateescape")) > 200:
            tag = hashlib.sha256(name.encode("utf-8", "surrogateescape")).hexdigest()[:8]
            stem = name.encode("utf-8", "surrogateescape")[:180].decode("utf-8", "ignore")
            stem = f"{stem}-{tag}"
        page, k = f"{stem}.html", 2
        while page in used:
            page, k = f"{stem}-{k}.html", k + 1
        used.add(page)
        out[name] = page
    return out


def write_report(results: Path | str = "results",
                 progress: Callable[[str], None] | None = None) -> ReportResult:
    """Write ``results/index.html`` and a page per results folder.

    A page is only replaced if the workbench wrote it (its generator tag says so); a
    user's file of the same name is refused with :class:`~workbench.core.InputError`
    before anything is written.  Each page is written atomically.  A folder whose
    ``summary.json`` or manifest has the wrong shape (``[1, 2]``, ``null``, a string
    for a list) or names a file outside itself is skipped, with the reason in
    ``skipped`` (status ``error``); the others are written, and the index last."""
    say = progress or (lambda m: None)
    results = Path(results)
    if not results.is_dir():
        raise bad("--results", str(results), "a folder of results (run 'workbench solve "
                  "all' first)")
    folders = sorted(f for f in results.iterdir() if f.is_dir() and is_results_folder(f)
                     and not f.name.startswith("."))
    names = _page_names([f.name for f in folders])
    targets = [results / names[f.name] for f in folders] + [results / "index.html",
                                                             results / STYLESHEET]
    foreign = [p for p in targets if not _ours(p)]
    if foreign:
        raise bad("--results", str(results), f"a folder whose {foreign[0].name} the "
                  "workbench wrote; that file is someone else's (move it, or write the "
                  "report elsewhere)")
    _write(results / STYLESHEET, _CSS_TAG + CSS)
    entries, pages, skipped = [], [], []
    for f in folders:
        say(f"page for {f.name}")
        try:
            text, entry = folder_page(f, names[f.name])
        except (InputError, TypeError, ValueError, AttributeError, KeyError) as e:
            why = str(e) if isinstance(e, InputError) else f"{type(e).__name__}: {e}"
            skipped.append((f, why))
            continue
        _write(results / entry["page"], text)
        entries.append(entry)
        pages.append(results / entry["page"])
    rows = "".join(
        f"<tr><td><a href='{_href(e['page'])}'>{_e(e['name'])}</a></td><td><span "
        f"class='status {_status_class(e['status'])}'>{_e(e['status'])}</span></td>"
        f"<td class='num'>{e['checks']['passed']}</td><td class='num'>"
        f"{e['checks']['failed']}</td><td class='num'>{e['checks']['n/a']}</td>"
        "<td class='num'>"
        + (f"{e['total_s']:.1f}" if isinstance(e["total_s"], (int, float)) else "")
        + f"</td><td>{_e(e['description'])}</td></tr>" for e in entries)
    solved = sum(e["status"] == Status.SUCCESS for e in entries)
    passed = sum(e["checks"]["passed"] for e in entries)
    applicable = sum(e["checks"]["passed"] + e["checks"]["failed"] for e in entries)
    body = ("<h1>iwp-workbench results</h1>"
            f"<p id='totals'>{solved} of {len(entries)} results folders succeeded; "
            f"{passed} of {applicable} applicable checks passed.</p>"
            "<table class='wb' id='index'><thead><tr><th>results</th><th>status</th>"
            "<th>passed</th><th>failed</th><th>n/a</th><th>wall time (s)</th>"
            f"<th>what</th></tr></thead><tbody>{rows}</tbody></table>"
            "<p class='notes'>The papers, and the errata the workbench relies on, are in "
            "the repository's docs/papers.md.</p>")
    _write(results / "index.html", _page("iwp-workbench results", body))
    message = (f"{len(entries)} pages; {solved} of {len(entries)} folders succeeded, "
               f"{passed} of {applicable} applicable checks passed")
    if skipped:
        message += f"; {len(skipped)} folder(s) skipped"
    return ReportResult(status=Status.ERROR if skipped else Status.SUCCESS,
                        message=message, options=None, index=results / "index.html",
                        pages=pages, folders=entries, skipped=skipped)
