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


def _multiple_of_hold(v: dict) -> bool:
    # tracking_comparison.main: t_final is a multiple of the 5 ms hold of the optimal
    # transfer's controls
    n = v["t_final"] / 0.005
    return abs(n - round(n)) <= 1e-9 * n


def _nmpc_horizon(v: dict) -> bool:
    # NMPCOptions: the horizon spans at least one interval; tracking_comparison.main: at
    # most 600 NMPC intervals over it
    from workbench.core import InputError
    from workbench.papers.gritli.optimal import NMPCOptions

    try:
        return NMPCOptions(Ts=v["nmpc_Ts"], horizon=v["nmpc_horizon"]).intervals <= 600
    except InputError:
        return False


def _nmpc_sampling(v: dict) -> bool:
    # optimal.NMPC: Ts is a multiple of the simulation step (TrackingOptions.dt)
    from workbench.papers.gritli.tracking import TrackingOptions

    dt = TrackingOptions().dt
    return round(v["nmpc_Ts"] / dt) >= 1 and abs(round(v["nmpc_Ts"] / dt) * dt
                                                  - v["nmpc_Ts"]) <= 1e-9


#: Constraints between a problem's parameters that the single ranges do not state, by
#: problem: (a pattern of the refusal's message, whether the full values satisfy it).  A
#: draw that breaks one may be refused with a one-line InputError matching its pattern;
#: any other refusal of a drawn override is a failure.
JOINT = {
    "tracking-comparison": ((r"\bt_final\b", _multiple_of_hold),
                            (r"\bnmpc_horizon\b|NMPCOptions\.horizon", _nmpc_horizon),
                            (r"\bnmpc_Ts\b|NMPCOptions\.Ts", _nmpc_sampling)),
}


def joint_violations(name: str, values: dict) -> list[str]:
    """The message patterns of ``name``'s joint constraints (:data:`JOINT`) that
    ``values`` (every parameter, defaults included) break."""
    return [pat for pat, ok in JOINT.get(name, ()) if not ok(values)]
