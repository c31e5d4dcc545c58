"""``workbench identify --model alonso``: LS (13) and the IPOPT output-error fit on a
measured CSV (t, q1, q2, u), registered with the toolkit's ``identify`` command
(:func:`workbench.papers.register`)."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable

from .... import problem as P


def identify(file: str, validate: list[str], window: dict[str, Any], model: str,
             say: Callable[[str], None]) -> tuple[str, P.ProblemResult]:
    """Run the pipeline on ``file`` (and the held-out records ``validate``); returns the
    experiment's name and the result the command writes."""
    from . import data, pipeline
    from .figures import identification_captions, plot_identification
    from .fits import FitOptions

    t0 = time.perf_counter()
    e = data.load_csv(file, **window)
    vals = [data.load_csv(v, **window) for v in validate]
    say(f"{e.name}: {e.kind} experiment, {e.t.size} samples, Ts = {e.Ts * 1e3:g} ms")
    res = pipeline.identify(e, vals)
    oe = res.oe
    assert oe is not None and isinstance(oe.options, FitOptions)   # identify() sets both
    say(res.message)
    warnings = pipeline.fit_warnings(res)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    pres = P.ProblemResult(
        status=res.status, message=res.message, options=res.options, name=f"identify-{e.name}",
        summary={"kind": e.kind, "ipopt": oe.params, "se": oe.se,
                 "ci95": oe.ci95, "ls": {k: r.theta | r.derived for k, r in res.ls.items()},
                 "fit_percent": res.fit_percent,
                 "validation_fit_percent": {v.name: f for v, _, f in res.validation},
                 "ipopt_iterations": oe.iterations, "residual_std": oe.sigma,
                 "warnings": warnings},
        tables=pipeline.identify_tables(res), figures=plot_identification(res),
        captions=identification_captions(res),
        params=res.fixed,
        settings={"reference": "alonso", "file": str(file),
                  "validate": list(validate), "model": model,
                  "samples": int(e.t.size), "Ts": e.Ts, **window},
        conventions={"units": "SI (t in s, angles in rad); u is the input of the "
                     "compensated model (9)", "differentiator": "Savitzky-Golay 21/3",
                     "parameters": "identified: see summary; others fixed at the values "
                     "recorded here (Table 1)"},
        tolerances={"ipopt_tol": oe.options.tol},
        timings={"total": time.perf_counter() - t0}, data={"options": {"fit": res.options}})
    return e.name, pres
