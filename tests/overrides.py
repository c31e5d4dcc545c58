"""Random *legitimate* parameter overrides of a named problem, for property tests.

A value is drawn for one to three parameters: a real one within a factor of two of its
default (sign kept, inside its documented range; a zero default gets a small positive
value where the range allows), an integer one between its lower bound and twice its
default, a flag 0 or 1.  Parameters the problem sweeps itself are never drawn.
"""

from __future__ import annotations

import math

import numpy as np


def draw_value(p, u: float, v: float):
    """A legitimate value of parameter ``p`` from two uniform numbers u, v in [0, 1)."""
    lo = -math.inf if p.lower is None else p.lower
    hi = math.inf if p.upper is None else p.upper
    if p.kind == "flag":
        return int(u < 0.5)
    if p.kind == "int":
        a = int(math.ceil(lo + (1 if p.lower_strict and lo.is_integer() else 0))) \
            if math.isfinite(lo) else 0
        b = int(min(hi if math.isfinite(hi) else 2 * p.default, max(2 * p.default, a)))
        return int(a + math.floor(u * (b - a + 1)))
    d = float(p.default)
    if d == 0:
        val = (0.5 + v) * 1e-3 if hi > 0 else -(0.5 + v) * 1e-3
    else:
        val = d * 2.0 ** (2 * u - 1)
    span = (hi - lo) if math.isfinite(hi - lo) else None
    if val <= lo or (p.lower_strict and val == lo):
        val = lo + (0.5 * span if span else abs(d) * 0.5 + 1e-3)
    if val >= hi or (p.upper_strict and val == hi):
        val = hi - (0.5 * span if span else abs(d) * 0.5 + 1e-3)
    return float(f"{val:.6g}")


def random_overrides(spec, rng: np.random.Generator, max_names: int = 3) -> dict:
    """One to ``max_names`` random legitimate overrides of ``spec``'s parameters."""
    names = [n for n in spec.parameters.names if n not in spec.swept]
    k = int(rng.integers(1, max_names + 1))
    chosen = rng.choice(names, size=min(k, len(names)), replace=False)
    out = {}
    for n in chosen:
        out[str(n)] = draw_value(spec.parameters[n], float(rng.random()), float(rng.random()))
    return out
