"""Time per exact relay-orbit solve (switching-time BVP with matrix exponentials, plus
multipliers) over the Table I grid of aguilar-two-relay, against the simulation route
(event-driven simulation of the linear relay loop for 10 s, frequency read off the last
half) at the same design points."""

import sys

from _common import record, timed

from workbench.models import aguilar
from workbench.papers.aguilar import relay as R

FAST = "--fast" in sys.argv


def main():
    v = aguilar.plant().param_values()
    grid = [(w, a) for w in (5.0, 8.0, 12.0, 15.0, 20.0) for a in (0.002, 0.005, 0.01)]
    if FAST:
        grid = grid[::5]
    designs = [R.design(v, w, a) for w, a in grid]
    t_orbit, runs, orbits = timed(
        lambda: [R.exact_orbit(v, d.c1, d.c2, d.omega, d.A1) for d in designs],
        3 if FAST else 7)
    t_sim, _, sims = timed(
        lambda: [R.simulate(v, d.c1, d.c2, o.x0 * 1.3, nonlinear=False, t_final=10.0)
                 for d, o in zip(designs, orbits, strict=False)], 1)
    err = max(abs(s.omega / o.omega - 1) for s, o in zip(sims, orbits, strict=False))
    per = t_orbit / len(grid)
    record("relay", {"points": len(grid), "orbit_solve_ms_per_point": 1e3 * per,
                     "orbit_runs_s": runs, "all_success": all(o.success for o in orbits),
                     "simulation_route_ms_per_point": 1e3 * t_sim / len(grid),
                     "ratio_simulation_over_orbit": t_sim / t_orbit,
                     "max_rel_frequency_difference": err, "target_ms": 50.0, "fast": FAST})


if __name__ == "__main__":
    main()
