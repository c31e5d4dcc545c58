"""The anticontrol loop of Alonso's plant with dead zone and Coulomb friction as a hybrid
model (workbench.papers.alonso.hybrid_branch), against the smooth model (9) where they
must agree and by event-driven simulation where they differ."""

import numpy as np
import pytest

import workbench as wb
from workbench.core import InputError
from workbench.models import alonso
from workbench.papers.alonso import hybrid_branch as HB


def values(**kw):
    v = alonso.anticontrol().param_values()
    v.update(k1=-10.0, vdz=31.0, sigma_c2_rho=40.0)
    v.update(kw)
    return v


def test_exact_compensation_without_coulomb_is_the_smooth_cycle():
    """With v_dz = v+ = v- (exact compensation) and no Coulomb term the hybrid model is
    model (9) cut at its |cos q1| kink: its cycle is the smooth collocated one.  The
    smooth collocation loses order at the kink, so its error falls slowly with the mesh:
    it must fall towards the hybrid values (which treat the kink as a surface)."""
    v = values(vdz_plus=31.0, vdz_minus=31.0, sigma_c2_rho=0.0)
    o = HB.start_orbit(v, [-1.0, -9.0, 50.0], t_transient=4.0)
    assert o.status == "success", o.message
    assert {t.surface for t in o.sequence} == {"cos", "q4", "u"}
    assert abs(o.trivial_error) < 1e-9
    model = alonso.anticontrol().restrict(("q1", "q3", "q4"))
    t, X = o.states()
    keep = np.concatenate([[True], np.diff(t) > 0])
    err = []
    for n in (20, 80):
        sm = wb.solve_orbit(model, (t[keep], X[keep], o.period), model.subset(v),
                            options=wb.CollocationOptions(ntst=n, degree=4))
        assert sm.success, sm.message
        mu = np.sort(np.abs(sm.multipliers))[::-1]
        err.append((abs(sm.period / o.period - 1), abs(sm.extreme(0)[1] / X[:, 0].max() - 1),
                    abs(mu[1] - abs(o.nontrivial[0]))))
    assert all(b < a for a, b in zip(*err, strict=True)), err
    assert err[1][0] < 1e-6 and err[1][1] < 1e-6 and err[1][2] < 1e-3, err


def test_nonsmooth_model_structure_and_bad_input():
    v = values()
    m = HB.plant_model(HB.hybrid_values(v))
    # v+ = 31.8 > v_dz = 31 > v- = 30.4: a residual dead zone above u = 0 only
    assert set(m.h) == {"cos", "q4", "u", "u-a"} and len(m.modes) == 12
    # u = k1 q3 + k2 q3^3: 9.9 (above the residual dead zone 0 < u < 0.8), -0.49999,
    # 0.49999 (inside it)
    assert HB.mode_of(v, [2.0, -1.0, -3.0]) == "c- w- pos"
    assert HB.mode_of(v, [0.1, 0.05, 1.0]) == "c+ w+ neg"
    assert HB.mode_of(v, [0.1, -0.05, 1.0]) == "c+ w+ dz+"
    with pytest.raises(InputError, match="values"):
        HB.hybrid_values({"k1": -10.0})
    with pytest.raises(InputError, match="k1_range"):
        HB.nonsmooth_branch(v, [0.0, 0.0, 1.0], k1_range=(-5.0, 0.0))
    with pytest.raises(InputError, match="recheck_periods"):
        HB.nonsmooth_branch(v, [0.0, 0.0, 1.0], k1_range=(-10.0, 0.0), recheck_periods=-1)


# about 3 s of CPU: the default run covers nonsmooth_branch (start by simulation,
# continuation, re-checks) in alonso-anticontrol's fast mode (test_problems); the full
# problem run ends at this SLIDING point and checks it the same way
@pytest.mark.slow
def test_onset_of_sliding_located_and_confirmed_by_simulation():
    """Near k1 = -4.43 the disk starts to stick at its velocity reversals: the branch
    ends at a SLIDING point, and simulations on both sides confirm it."""
    nb = HB.nonsmooth_branch(values(k1=-4.5), [0.0, -4.0, 8.0], k1_range=(-4.5, -4.3),
                             t_transient=10.0, recheck_periods=2, recheck_every=10)
    assert nb.status == "success", nb.message
    slide = [s for s in nb.special_points if s["kind"] == "SLIDING"]
    assert len(slide) == 1 and -4.5 < slide[0]["k1"] < -4.3, nb.special_points
    assert nb.sticks == (False, True)
    assert nb.rows[-1]["k1"] < slide[0]["k1"] and nb.rows[-1]["sliding_test"] > 0
    assert all(r["sim_same_sequence"] and r["sim_switch_time_error"] < 1e-8
               for r in nb.rows if "sim_same_sequence" in r)


def test_the_smooth_multipliers_lose_accuracy_at_the_kink_and_only_there():
    """The branch table's note (problems/alonso_anticontrol.py, module notes): the
    smooth collocation's trivial multiplier is off 1 by far more than its tolerance on a
    cycle that crosses the |cos q1| kink (q1^max > pi/2, k1 = -10) and not on one that
    stays inside (k1 = -5), while two references over the same orbit give 1: a CVODES
    shooting of model (9) and the multi-segment collocation cut at cos q1 = 0."""
    from workbench.shooting import (
        Section,
        ShootingOptions,
        crossings,
        guess_from_trajectory,
        poincare_orbit,
    )

    full = alonso.anticontrol()
    model = full.restrict(("q1", "q3", "q4"))
    exact = values(vdz_plus=31.0, vdz_minus=31.0, sigma_c2_rho=0.0)
    up = Section(normal=(1.0, 0.0, 0.0), offset=0.0, direction=1)

    def smooth(k1):
        """The cycle of (9) on 60 uniform intervals, from a simulation's last period."""
        v = model.subset(dict(exact, k1=k1))
        sim = wb.simulate(full, [1.0, 0.0, 0.0, 0.0], np.arange(0.0, 150.0, 2e-3),
                          full.subset(dict(exact, k1=k1)),
                          options=wb.SimOptions(rtol=1e-10, atol=1e-12))
        x = sim.x[:, [0, 2, 3]]
        tc, _xc = crossings(sim.t, x, up)
        keep = (sim.t >= tc[-2]) & (sim.t <= tc[-1])
        sm = wb.solve_orbit(model, (sim.t[keep] - tc[-2], x[keep], tc[-1] - tc[-2]), v,
                            options=wb.CollocationOptions(ntst=60, degree=4, adapt=0))
        assert sm.success, sm.message
        return v, sm

    v, sm = smooth(-10.0)
    assert sm.extreme(0)[1] > np.pi / 2
    # measured 2.7e-3 (3.4e-3 from another guess: where the kinks fall in the mesh, module
    # notes); 1e-5 is 10^9 times the error of the cycle inside the kink (1.5e-14, below)
    assert sm.trivial_error > 1e-5
    x0, _T = guess_from_trajectory(*sm.sample(np.linspace(0.0, 2.0, 801)), up)
    sh = poincare_orbit(model, x0, sm.period, v, up,
                        options=ShootingOptions(integrator_tol=1e-12))
    assert sh.status == "success", sh.message
    assert sh.trivial_error < 1e-6                                  # measured 9.3e-8
    hy = HB.start_orbit(exact, [-1.0, -9.0, 50.0], t_transient=4.0)  # cut at cos q1 = 0
    assert hy.status == "success" and hy.trivial_error < 1e-9      # measured 3.1e-10
    assert abs(hy.period - sh.period) < 1e-6                        # measured 3.7e-10
    # the non-trivial multipliers: the references agree, the smooth collocation is off by
    # about as much as its trivial one (measured 1.9e-3 against 2.7e-3)
    mu_sh = np.sort(np.abs(sh.multipliers))[1]
    assert abs(mu_sh - abs(hy.nontrivial[0])) < 1e-5                # measured 6.7e-8
    assert abs(np.sort(np.abs(sm.multipliers))[1] - mu_sh) < 10 * sm.trivial_error
    _v, inside = smooth(-5.0)
    assert inside.extreme(0)[1] < np.pi / 2 and inside.trivial_error < 1e-9


# about 10 s of CPU
@pytest.mark.slow
def test_stick_slip_cycles_past_the_onset_of_sliding():
    """Through the onset of sticking at k1 = -4.4302 (a sticking segment of zero length
    inserted there, the grazing-sliding transition) into the stick-slip cycles: the
    onset solved on the new sequence agrees with the one located on the old, the
    sticking time grows from 0, one multiplier is 0, and every orbit is re-checked by
    an event-driven simulation that follows the sticking; the rows before the onset are
    those of the branch that stops there."""
    kw = dict(k1_range=(-4.5, -4.33), t_transient=10.0, recheck_periods=2)
    ref = HB.nonsmooth_branch(values(k1=-4.5), [0.0, -4.0, 8.0], **kw)
    nb = HB.nonsmooth_branch(values(k1=-4.5), [0.0, -4.0, 8.0], sliding=True, **kw)
    assert nb.status == "success", nb.message
    slide = [s for s in nb.special_points if s["kind"] == "SLIDING"]
    assert len(slide) == 1 and abs(slide[0]["k1_onset"] - slide[0]["k1"]) < 1e-8
    before = [r for r in nb.rows if not r["n_stick"]]
    assert len(before) == len(ref.rows)
    for a, b in zip(before, ref.rows, strict=True):
        assert abs(a["period"] - b["period"]) < 1e-10 and a["k1"] == b["k1"]
    after = [r for r in nb.rows if r["n_stick"]]
    assert len(after) >= 3 and -4.35 < after[-1]["k1"] <= -4.33     # up to the bound
    assert after[0]["stick_fraction"] == 0.0 and after[0]["k1"] == pytest.approx(
        slide[0]["k1"], abs=1e-8)
    frac = [r["stick_fraction"] for r in after]
    assert all(b > a for a, b in zip(frac, frac[1:], strict=False)), frac
    assert all(min(np.hypot(*m) for m in r["multipliers"]) < 1e-12 for r in after)
    assert all(r["sim_same_sequence"] and r["sim_switch_time_error"] < 1e-8
               and r["sim_period_error"] < 1e-8 for r in nb.rows)
    fd = [r["fd_multiplier_error"] for r in after[1:]]
    assert after[0]["fd_multiplier_error"] is None and max(fd) < 1e-5, fd
