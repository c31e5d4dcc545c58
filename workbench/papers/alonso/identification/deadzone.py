"""The dead zone (5): the static map of the disk model (14) at constant input and its
identification.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Mapping

import numpy as np

from ....core import bad
from .experiments import ExperimentOptions, synthesize


def static_map(truth: Mapping[str, float], levels: np.ndarray,
               options: ExperimentOptions | None = None, *, compensated: bool = False,
               seed: int | None = None, settle: float = 4.0, record: float = 2.0
               ) -> dict[str, np.ndarray]:
    """The static relationship of Fig. 2: steady disk speed against a constant command,
    measured from the quantised disk angle (slope over the recording window).

    The map is always taken on the rigid disk model (14) with the dead zone (5): the
    flexible-belt model (15) is written for the compensated input and has no dead zone.
    """
    opts = replace(options or ExperimentOptions(), belt=False)
    rng = np.random.default_rng(seed)
    speeds = []
    for lev in levels:
        u_const = float(lev)
        e = synthesize("static", "fixed", settle + record, lambda t, c=u_const: np.full(t.size, c),
                       truth, replace(opts, compensation=opts.compensation if compensated
                                     else "none"),
                       seed=int(rng.integers(2 ** 31)))
        w = e.t >= settle
        speeds.append(np.polyfit(e.t[w], e.q2[w], 1)[0])
    return {"levels": np.asarray(levels, float), "speed": np.array(speeds)}


def identify_dead_zone(levels: np.ndarray, speed: np.ndarray, min_speed: float = 20.0
                       ) -> dict[str, float]:
    """v+ and v- from the straight parts of the static map (|speed| > min_speed),
    extrapolated to zero speed (Sect. 5.1)."""
    out = {}
    for side, sel in (("plus", (levels > 0) & (speed > min_speed)),
                      ("minus", (levels < 0) & (speed < -min_speed))):
        if sel.sum() < 2:
            raise bad("static map", f"{sel.sum()} points on the {side} side",
                      f"at least 2 points with |speed| > {min_speed}")
        a, b = np.polyfit(levels[sel], speed[sel], 1)
        out[f"vdz_{side}"] = float(-b / a) if side == "plus" else float(b / a)
        out[f"slope_{side}"] = float(a)
    return out


# ------------------------------------------------------------------ differentiation
