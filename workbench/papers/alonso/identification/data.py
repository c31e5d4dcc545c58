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

from ....core import InputError, as_float, bad, check_int, show
from .experiments import Experiment

REQUIRED = ("t", "q1", "q2", "u")
#: Largest record fitted (rows after the time window and decimation); a longer one is
#: refused as soon as the reader passes this many rows, with the options to use.
#: Measured end to end (``workbench identify``, complete system, Ts = 5 ms, 2 cores):
#: 1 000 000 rows (83 min of data) peak at 1.5 GiB and take about 2.5 minutes.
MAX_ROWS = 1_000_000
#: Largest magnitude accepted in any column (SI units: s, rad, input units).
MAX_ABS = 1e6
#: Longest line read (characters, without its end): a row of a few numbers is under
#: 200; a longer line is refused as soon as the reader passes this, so memory does not
#: grow with the length of a line (a 30 MB line of 10 M fields peaked at 881 MB).
MAX_LINE = 65536


def _open_text(path: Path):
    """The file as a text stream: UTF-8 (with or without the BOM spreadsheets write),
    UTF-16 or UTF-32 with a BOM; a binary file is refused in one line."""
    with path.open("rb") as fh:
        head = fh.read(65536)
    if head.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")):
        encoding = "utf-32"            # before UTF-16: its BOM starts with UTF-16's
    elif head.startswith((b"\xff\xfe", b"\xfe\xff")):
        encoding = "utf-16"
    elif b"\x00" in head:
        raise InputError(f"{path.name}: a binary file (NUL bytes), not a CSV text file")
    else:
        encoding = "utf-8-sig"
    return path.open("r", encoding=encoding, newline="")


def _lines(fh, path: Path):
    """The lines of a text stream with a bounded length (:data:`MAX_LINE`), read in
    blocks of 1 MiB: a longer line is refused in one line before it is held whole."""
    carry, n = "", 0

    def too_long(k: int) -> InputError:
        return InputError(f"{path.name}: line {k} is longer than {MAX_LINE} characters "
                          "(the limit); expected rows of a few numbers (t, q1, q2, u)")

    while True:
        block = fh.read(1 << 20)
        if not block:
            if carry:
                yield carry
            return
        parts = (carry + block).splitlines(keepends=True)
        carry = "" if parts[-1].endswith(("\n", "\r")) else parts.pop()
        for i, line in enumerate(parts):
            if len(line) > MAX_LINE and len(line.rstrip("\r\n")) > MAX_LINE:
                raise too_long(n + i + 1)
        if len(carry) > MAX_LINE:
            raise too_long(n + len(parts) + 1)
        n += len(parts)
        yield from parts


def _read_rows(path: Path, t_start, t_end, step: int):
    """Parse the rows of the time window, every ``step``-th, as an (n, 4) array in the
    order of REQUIRED (stops reading past ``t_end``; refuses more than MAX_ROWS)."""
    out, rows = array.array("d"), array.array("q")
    kept = seen = 0
    encoding = "UTF-8"
    with _open_text(path) as fh:
        encoding = {"utf-16": "UTF-16", "utf-32": "UTF-32"}.get(fh.encoding, "UTF-8")
        reader = csv.reader(_lines(fh, path))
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
        except csv.Error as e:            # e.g. a NUL byte in a line
            raise InputError(f"{path.name}: row {rownum + 1} is not CSV text ({e}); save "
                             "the CSV as UTF-8") from None
    return np.frombuffer(out, dtype=float).reshape(-1, len(REQUIRED)), np.frombuffer(rows,
                                                                                    "q")


def load_csv(path: str | Path, name: str | None = None, *, t_start: float | None = None,
             t_end: float | None = None, decimate: int = 1) -> Experiment:
    """Read measured data (columns t, q1, q2, u; SI units) and check them.

    ``t_start``/``t_end`` keep a time window and ``decimate`` every N-th sample of it
    (the rows kept may be at most :data:`MAX_ROWS`; the file itself may be longer).

    Raises InputError naming the row and column of the first problem: a file that is not
    UTF-8/UTF-16/UTF-32 text, a line longer than :data:`MAX_LINE`, missing columns,
    non-numeric, NaN or implausibly large entries, non-increasing time, a non-uniform or
    implausible sample time (outside 0.1 ms .. 1 s, or varying by more than 1 %), a
    record without excitation (every signal constant); and a window that is not finite
    or not ``t_start < t_end``.
    """
    path = Path(path)
    if not path.is_file():
        raise bad("FILE", str(path), "an existing CSV file")
    step = check_int("--decimate", decimate, 1)
    t_start = None if t_start is None else as_float("--t-start", t_start)
    t_end = None if t_end is None else as_float("--t-end", t_end)
    if t_start is not None and t_end is not None and not t_start < t_end:
        raise bad("--t-start", t_start, f"a time before --t-end = {show(t_end)}")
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
    if np.ptp(q1) < 1e-9 and np.ptp(data[:, 2]) < 1e-9 and np.ptp(u) < 1e-9:
        raise InputError(f"{path.name}: no excitation (q1, q2 and u are constant over the "
                         f"{t.size} rows fitted); expected a record of a moving system")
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
