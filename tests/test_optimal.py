"""Optimal tracking: LQR (Riccati), NMPC (against IPOPT and the LMI law), the transfer OCP
and the comparison's shared scenarios."""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from workbench.core import InputError
from workbench.models import gritli
from workbench.papers.gritli import optimal as O
from workbench.papers.gritli import tracking as T

VALUES = gritli.closed_loop().param_values({})
W = O.CostWeights()
SCN = {s.name: s for s in T.paper_scenarios()}


def test_lqr_solves_the_riccati_equation():
    lq = O.lqr_design(VALUES, W)
    E = O.error_matrices(VALUES)
    A, B = E["A"], E["Bbar"].reshape(3, 1)
    assert lq.riccati_residual < 1e-10
    # a perturbed P is not a solution: the residual check can fail
    assert O.riccati_residual(A, B, W.Q, W.r, 1.01 * lq.P) > 1e-3
    # second method: scipy's CARE, K = -R^-1 B' P
    P = solve_continuous_are(A, B, W.Q, np.array([[W.r]]))
    np.testing.assert_allclose(lq.K, -(B.T @ P).ravel() / W.r, rtol=1e-8)
    assert np.all(np.linalg.eigvals(A + B @ lq.K[None, :]).real < 0)


def test_tracking_cost_of_constant_signals_is_closed_form():
    class R:
        t = np.linspace(0.0, 2.0, 201)
        e = np.tile([0.01, 5.0, 0.002, -0.003], (201, 1))
        v = np.full(201, 0.5)

    eb = np.array([0.01, 0.002, -0.003])
    assert O.tracking_cost(R, W) == pytest.approx(2.0 * (eb @ W.Q @ eb + W.r * 0.25),
                                                  rel=1e-12)


@pytest.mark.parametrize("solver", ["hpipm", "sqp", "fatrop"])
def test_nmpc_solvers_agree_with_ipopt_on_the_same_ocp(solver):
    """Four solvers, one OCP (400 Hz, one-period horizon): the first move and the optimal
    cost agree with IPOPT's (bound_relax_factor 0, so that the bound |v| <= vmax, active
    at the first move, is the same bound)."""
    x0, xr0 = T.initial_state(SCN["nominal_10deg"], VALUES)
    z0 = np.concatenate([x0, xr0])
    o = O.NMPCOptions(Ts=0.0025, horizon=0.3, solver=solver, max_iter=60, tol=1e-10)
    ctrl = O.NMPC(VALUES, dt=0.0005, options=o)
    ip = O.NMPC(VALUES, dt=0.0005, options=o.replace(solver="ipopt", max_iter=200))
    v_s, st_s, *_ = ctrl.solve(z0)
    v_i, st_i, *_ = ip.solve(z0)
    assert st_s == "Solve_Succeeded" and st_i == "Solve_Succeeded"
    assert abs(v_s - v_i) < 1e-5
    # FATROP relaxes bounds by ~1e-8 relative, as IPOPT does by default (not settable)
    slack = 2e-7 if solver == "fatrop" else 1e-9
    assert -10 - slack <= v_s <= 10 + slack
    np.testing.assert_allclose(ctrl.planned_inputs, ip.planned_inputs, atol=1e-4)


@pytest.mark.parametrize("base,dt", [({}, 1e-3), (O.RT400, 5e-4)])
def test_real_time_iteration_reaches_the_converged_closed_loop_cost(base, dt):
    """The issue's criterion over 1.5 s, at 100 Hz and with the 400 Hz default: the
    real-time iteration (one Gauss-Newton step per sample) within 0.5 % of IPOPT
    converged at every sample on the same OCP."""
    opts = T.TrackingOptions(t_final=1.5, dt=dt)
    J = {}
    for name, no in (("rti", O.NMPCOptions(**base)),
                     ("ipopt", O.NMPCOptions(**{**base, "solver": "ipopt", "max_iter": 200,
                                                "tol": 1e-10}))):
        ctrl = O.NMPC(VALUES, opts.vmax, opts.dt, options=no)
        r = T.run(SCN["nominal_10deg"], [0.0, 0.0, 0.0], VALUES, options=opts, sampled=ctrl,
                  controller="nmpc")
        assert r.success
        J[name] = O.tracking_cost(r, W)
    assert abs(J["rti"] / J["ipopt"] - 1) < 0.005


def test_nmpc_cost_is_at_most_the_lmi_cost_on_the_nominal_scenario():
    """The NMPC optimises J; the LMI law does not."""
    opts = T.TrackingOptions(t_final=3.0)
    res = O.compare(VALUES, [SCN["nominal_10deg"]], controllers=("lmi", "nmpc"),
                    options=opts)
    J = {r["controller"]: r["cost"] for r in res.rows}
    assert res.success
    assert J["nmpc"] <= J["lmi"]


def test_every_controller_sees_the_same_realisation():
    opts = T.TrackingOptions(t_final=2.5)           # the disturbance starts at 2 s
    scns = [SCN["friction_random"], SCN["disturbance_random_5"]]
    res = O.compare(VALUES, scns, controllers=O.CONTROLLERS, seed=11, options=opts)
    for s in scns:
        tc = res.runs[("lmi", s.name)].t[:-1]
        ins = [T.held_inputs(res.runs[(c, s.name)], tc) for c in O.CONTROLLERS]
        assert np.ptp(ins[0]) > 0                      # really random
        for other in ins[1:]:
            np.testing.assert_array_equal(other, ins[0])
    # and a different seed gives a different realisation
    res2 = O.compare(VALUES, scns[:1], controllers=("lmi",), seed=12, options=opts)
    assert not np.array_equal(res2.runs[("lmi", "friction_random")].inputs,
                              res.runs[("lmi", "friction_random")].inputs)


def test_min_time_transfer_is_bang_bang_and_slower_with_less_authority():
    x0, xr0 = T.initial_state(SCN["nominal_10deg"], VALUES)
    z0 = np.concatenate([x0, xr0])
    opts = O.TransferOptions(kind="time", intervals=60)
    fast = O.transfer(VALUES, z0, 1.0, vmax=10.0, options=opts)
    slow = O.transfer(VALUES, z0, 1.0, vmax=5.0, options=opts)
    assert fast.success and slow.success
    assert slow.T > fast.T
    assert np.mean(np.abs(fast.v) > 0.99 * 10.0) > 0.8       # Pontryagin: bang-bang


def test_transfer_schedule_needs_a_compatible_grid():
    x0, xr0 = T.initial_state(SCN["nominal_10deg"], VALUES)
    tr = O.transfer(VALUES, np.concatenate([x0, xr0]), 0.2,
                    options=O.TransferOptions(h=0.01))
    with pytest.raises(InputError, match="dt = 0.003"):
        tr.schedule(0.003)
    with pytest.raises(InputError, match="t_final = 0.215"):
        O.transfer(VALUES, np.concatenate([x0, xr0]), 0.215,
                   options=O.TransferOptions(h=0.01))


@pytest.mark.parametrize("make,needle", [
    (lambda: O.NMPCOptions(solver="cplex"), "solver = 'cplex'"),
    (lambda: O.NMPCOptions(qpsol="qpoases"), "qpsol = 'qpoases'"),
    (lambda: O.NMPCOptions(Ts=0.01, horizon=0.001), "horizon = 0.001"),
    (lambda: O.NMPC(VALUES, dt=0.003), "Ts = 0.01"),
    (lambda: O.compare(VALUES, [SCN["nominal_10deg"]], controllers=("pid",)),
     "controllers = 'pid'"),
    (lambda: O.CostWeights(v=0), "v = 0"),
])
def test_bad_options_are_named(make, needle):
    with pytest.raises(InputError, match=needle.replace("(", r"\(")):
        make()


@pytest.mark.parametrize("args,needle", [
    (["compare", "tracking", "--controllers", "lmi,pid"], "--controllers = 'lmi,pid'"),
    (["compare", "tracking", "--scenarios", "windy"], "--scenarios = 'windy'"),
    (["compare", "speed"], "comparison = 'speed'"),
])
def test_compare_cli_bad_names(cli, args, needle):
    r = cli(*args)
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert "expected" in lines[0] and "Traceback" not in r.stderr     # lists the valid names
