"""Compile exported tables with pdflatex in the documented one-page document.

Used by the table and problem tests.  Without pdflatex they skip with the command that
installs it (``.ci/run`` installs it when it is missing)."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from workbench.tables import DOCUMENT

INSTALL = ("apt-get install --no-install-recommends texlive-latex-base "
           "texlive-latex-recommended texlive-science")


def need_pdflatex() -> str:
    exe = shutil.which("pdflatex")
    if exe is None:
        pytest.skip(f"pdflatex not installed; install a TeX engine with: {INSTALL}")
    return exe


def compile_tex(tex: str, work: Path) -> tuple[list[str], list[float]]:
    """LaTeX errors and the widths (pt) of overfull boxes of ``tex`` in :data:`DOCUMENT`."""
    exe = need_pdflatex()
    work.mkdir(parents=True, exist_ok=True)
    (work / "doc.tex").write_text(DOCUMENT % tex)
    subprocess.run([exe, "-interaction=nonstopmode", "-halt-on-error", "doc.tex"], cwd=work,
                   capture_output=True, text=True, timeout=120)
    log = (work / "doc.log").read_text(errors="replace")
    errors = [ln for ln in log.splitlines() if ln.startswith("!")]
    if not (work / "doc.pdf").exists() and not errors:
        errors = ["no PDF written"]
    over = [float(x) for x in re.findall(r"Overfull \\[hv]box \(([\d.]+)pt too", log)]
    return errors, over


def assert_compiles(tex: str, work: Path, what: str) -> None:
    """No LaTeX error, and nothing wider than its column or the text (0.5 pt slack)."""
    errors, over = compile_tex(tex, work)
    assert not errors, f"{what}: {errors[:3]}"
    assert not [o for o in over if o > 0.5], f"{what}: overfull by {over} pt"
