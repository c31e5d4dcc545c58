"""Measured data files: CSV with columns t, q1, q2, u (SI units), read streaming with
a time window and decimation.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

import array
import csv
import math
from pathlib import Path

import numpy as np

from ....core import InputError, bad, check_int, show
from .experiments import Experiment

REQUIRED = ("t", "q1", "q2", "u")
#: Largest record fitted (rows after the time window and decimation); a longer one is
#: refused as soon as the reader passes this many rows, with the options to use.
#: Measured end to end (``workbench identify``, complete system, Ts = 5 ms, 2 cores):
#: 1 000 000 rows (83 min of data) peak at 1.5 GiB and take about 2.5 minutes.
MAX_ROWS = 1_000_000
#: Largest magnitude accepted in any column (SI units: s, rad, input units).
MAX_ABS = 1e6


def _open_text(path: Path):
    """The file as a text stream: UTF-8 (with or without the BOM spreadsheets write) or
    UTF-16 with a BOM; a binary file is refused in one line."""
    with path.open("rb") as fh:
        head = fh.read(65536)
    if head.startswith((b"\xff\xfe", b"\xfe\xff")):
        encoding = "utf-16"
    elif b"\x00" in head:
        raise InputError(f"{path.name}: a binary file (NUL bytes), not a CSV text file")
    else:
        encoding = "utf-8-sig"
    return path.open("r", encoding=encoding, newline="")


def _read_rows(path: Path, t_start, t_end, step: int):
    """Parse the rows of the time window, every ``step``-th, as an (n, 4) array in the
    order of REQUIRED (stops reading past ``t_end``; refuses more than MAX_ROWS)."""
    out, rows = array.array("d"), array.array("q")
    kept = seen = 0
    encoding = "UTF-8"
    with _open_text(path) as fh:
        encoding = "UTF-16" if fh.encoding == "utf-16" else "UTF-8"
        reader = csv.reader(fh)
        rownum = 1
        try:
            try:
                header = [h.strip() for h in next(reader)]
            except StopIteration:
                raise bad("FILE", str(path), "a CSV file with a header row t,q1,q2,u") from None
            missing = [c for c in REQUIRED if c not in header]
            if missing:
                raise InputError(f"{path.name}: missing column(s) {', '.join(missing)}; "
                                 f"expected columns {', '.join(REQUIRED)} (found "
                                 f"{', '.join(header)})")
            cols = [(c, header.index(c)) for c in REQUIRED]
            for rownum, row in enumerate(reader, start=2):
                if not row or all(not x.strip() for x in row):
                    continue
                vals = []
                for c, i in cols:
                    try:
                        val = float(row[i])
                    except (ValueError, IndexError):
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: "
                                         f"{row[i] if i < len(row) else '(missing)'!r} is "
                                         "not a number") from None
                    if not math.isfinite(val):
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: {val} "
                                         "(NaN or infinite values are not accepted)")
                    if abs(val) > MAX_ABS:
                        raise InputError(f"{path.name}: row {rownum}, column {c!r}: "
                                         f"{val:g} is implausible (|value| > {MAX_ABS:g}; "
                                         "SI units: s, rad)")
                    vals.append(val)
                t = vals[0]
                if t_start is not None and t < t_start:
                    continue
                if t_end is not None and t > t_end:
                    break
                seen += 1
                if (seen - 1) % step:
                    continue
                kept += 1
                if kept > MAX_ROWS:
                    raise InputError(
                        f"{path.name}: more than {MAX_ROWS} rows to fit (the limit); fit a "
                        "time window (--t-start/--t-end) or decimate (--decimate N)")
                out.extend(vals)
                rows.append(rownum)
        except UnicodeDecodeError:
            raise InputError(f"{path.name}: not {encoding} text (near row {rownum + 1}); "
                             "save the CSV as UTF-8") from None
    return np.frombuffer(out, dtype=float).reshape(-1, len(REQUIRED)), np.frombuffer(rows,
                                                                                    "q")


def load_csv(path: str | Path, name: str | None = None, *, t_start: float | None = None,
             t_end: float | None = None, decimate: int = 1) -> Experiment:
    """Read measured data (columns t, q1, q2, u; SI units) and check them.

    ``t_start``/``t_end`` keep a time window and ``decimate`` every N-th sample of it
    (the rows kept may be at most :data:`MAX_ROWS`; the file itself may be longer).

    Raises InputError naming the row and column of the first problem: a file that is not
    UTF-8/UTF-16 text, missing columns, non-numeric, NaN or implausibly large entries,
    non-increasing time, a non-uniform or implausible sample time (outside 0.1 ms .. 1 s,
    or varying by more than 1 %).
    """
    path = Path(path)
    if not path.is_file():
        raise bad("FILE", str(path), "an existing CSV file")
    step = check_int("--decimate", decimate, 1)
    data, rownum = _read_rows(path, t_start, t_end, step)
    t = data[:, 0]
    if t.size < 100:
        raise InputError(f"{path.name}: {t.size} data rows; expected at least 100")
    dt = np.diff(t)
    bad_i = np.nonzero(dt <= 0)[0]
    if bad_i.size:
        raise InputError(f"{path.name}: row {rownum[bad_i[0] + 1]}, column 't': time "
                         f"{show(t[bad_i[0] + 1])} does not increase "
                         f"(previous {show(t[bad_i[0]])})")
    Ts = float(np.median(dt))
    if not 1e-4 <= Ts <= 1.0:
        raise InputError(f"{path.name}: column 't': sample time {Ts:g} s is implausible; "
                         "expected 0.1 ms to 1 s (t in seconds)")
    off = np.nonzero(np.abs(dt - Ts) > 0.01 * Ts)[0]
    if off.size:
        raise InputError(f"{path.name}: row {rownum[off[0] + 1]}, column 't': step "
                         f"{dt[off[0]]:g} s "
                         f"differs from the sample time {Ts:g} s by more than 1 %")
    q1, u = data[:, 1].copy(), data[:, 3].copy()
    kind = "fixed" if np.ptp(q1) < 1e-9 else ("free" if not np.any(u) else "full")
    return Experiment(name or path.stem, kind, t.copy(), u, u, q1, data[:, 2].copy(), None,
                      f"measured data from {path.name}")


def write_csv(e: Experiment, path: str | Path) -> None:
    """Write an experiment in the measured-data format (t, q1, q2, u)."""
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(REQUIRED)
        for row in zip(e.t, e.q1, e.q2, e.u, strict=False):
            w.writerow([repr(float(x)) for x in row])
