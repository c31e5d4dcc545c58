"""Tracking simulations: the saturated law tracks, identical systems stay identical,
seeds reproduce disturbances, metrics and stops behave as defined."""

import numpy as np
import pytest

from workbench.core import InputError
from workbench.models import gritli
from workbench.papers.gritli import lmi
from workbench.papers.gritli import reference as paper
from workbench.papers.gritli import tracking as T

V = gritli.closed_loop().param_values()


@pytest.fixture(scope="module")
def K01():
    return lmi.design(V, 0.1, 10.0).K


def test_saturated_deadzone_free_law_tracks_nominal(K01):
    r = T.run(T.Scenario("nominal_10deg"), K01, V)
    assert r.success
    assert 0 < r.metrics["settle_time_s"] < 3.0
    assert np.max(np.abs(r.v)) <= 10.0 + 1e-12
    assert np.rad2deg(np.abs(r.e[-500:, 0])).max() < 0.05


def test_plant_started_on_the_reference_stays_on_it():
    xr0 = gritli.reference_ic(V)
    th = gritli.x_to_theta(xr0, V)
    scn = T.Scenario("same", (np.rad2deg(th[0]), th[1], th[2], th[3]))
    r = T.run(scn, [500.0, 900.0, 300.0], V, options=T.TrackingOptions(t_final=3.0))
    assert np.max(np.abs(r.e)) < 1e-9 and np.max(np.abs(r.v)) < 1e-6


def test_seed_reproduces_the_disturbance_and_is_required():
    scn = T.Scenario("rand", epsilon=0.005, disturbance=T.Disturbance("random", 5.0))
    opts = T.TrackingOptions()
    t = np.arange(0, 10.0005, 1e-3)
    a = T.signals(scn, t, opts, np.random.default_rng(3))
    b = T.signals(scn, t, opts, np.random.default_rng(3))
    c = T.signals(scn, t, opts, np.random.default_rng(4))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    on = (t[:-1] >= 2) & (t[:-1] < 5)
    assert np.all(a[~on, 2] == 0) and np.all(np.abs(a[on, 2]) <= 5)
    assert len(np.unique(a[on, 2])) == 300          # redrawn every 10 ms
    with pytest.raises(InputError, match="seed"):
        T.run(scn, [1, 1, 1], V)


def test_metrics_on_a_known_signal():
    t = np.linspace(0, 10, 10001)
    e1 = np.deg2rad(0.5) * np.exp(-t)                 # crosses 0.1 deg at t = ln 5
    x = np.zeros((t.size, 4))
    x[:, 0] = e1
    r = T.TrackingResult(status="success", message="", options=T.TrackingOptions(),
                         scenario=T.Scenario("s"), t=t, x=x,
                         xr=np.zeros_like(x), v=np.full(t.size, 10.0), inputs=np.zeros((t.size, 4)))
    m = T.metrics(r)
    assert m["settle_time_s"] == pytest.approx(np.log(5), abs=2e-3)
    assert m["saturated_fraction"] == 1.0 and m["energy"] == pytest.approx(1000.0)
    assert m["iae"] == pytest.approx(np.deg2rad(0.5) * (1 - np.exp(-10)), rel=1e-5)


def test_stops_keep_the_pendulum_inside(K01):
    r = T.run(T.Scenario("stops", (10.0, 0, 0, 0), 0.1,
                         disturbance=T.Disturbance("constant", 0.5)), K01, V,
              options=T.TrackingOptions(stops=True, t_final=6.0))
    q1 = r.x[np.isfinite(r.x[:, 0]), 0]
    assert np.all(np.abs(q1) <= np.deg2rad(10.0) + 1e-9)
    impacts = [(before, after) for _, name, before, after in r.events if name == "impact"]
    assert impacts, "the disturbance pushes the pendulum onto a stop: it must hit it"
    assert T.metrics(r)["impacts"] == len(impacts)
    sig = np.deg2rad(10.0)
    for before, after in impacts:
        assert abs(after[0]) == pytest.approx(sig)          # on the stop
        if after[8] == 0:   # a bounce: p1 reversed with restitution 0.5, p2 unchanged
            assert after[2] == pytest.approx(-0.5 * before[2])
            assert after[3] == before[3]
        else:               # too slow to bounce: stuck on the stop it hit
            assert after[2] == 0.0 and after[8] == np.sign(after[0])
    assert any(after[8] == 0 for _, after in impacts)      # at least one bounce


def test_deadzone_keeps_degrees_of_error(K01):
    r = T.run(T.Scenario("nominal_10deg"), paper.PAPER_TABLE2[0.1], V,
              options=T.TrackingOptions(deadzone=True, t_final=4.0))
    assert np.rad2deg(np.abs(r.e[r.t > 2.4, 0])).max() > 1.0   # errata
