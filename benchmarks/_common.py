"""Benchmark helpers: median wall time of repeated runs and a JSON record per benchmark.

Benchmarks are not tests: they measure ratios against a baseline run in the same process
and write ``benchmarks/results/NAME.json``.  Run them with ``python benchmarks/NAME.py``.
"""

import json
import statistics
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def timed(fn, repeat: int = 5):
    """Median and all wall times of ``repeat`` calls; returns (median, times, last result)."""
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), times, out


def record(name: str, data: dict) -> None:
    RESULTS.mkdir(exist_ok=True)
    from workbench.core import jsonable
    from workbench.report import git_commit, machine, package_versions

    data = {"benchmark": name, **data, "packages": package_versions(), "git": git_commit(),
            "machine": machine(), "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    (RESULTS / f"{name}.json").write_text(json.dumps(jsonable(data), indent=2) + "\n")
    print(json.dumps(jsonable({k: v for k, v in data.items()
                               if k not in ("packages", "machine")}), indent=2))
