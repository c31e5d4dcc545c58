"""Simulation: CasADi integrators against closed forms; sensitivities; input checks."""

import numpy as np
import pytest
from reference_systems import hopf_normal_form, linear
from scipy.linalg import expm

from workbench import simulation as S
from workbench.compiled import compiler
from workbench.core import InputError

A = np.array([[0.0, 1.0], [-4.0, -0.3]])


@pytest.mark.parametrize("method,tol", [("cvodes", 1e-8), ("rk", 1e-6), ("rk8", 1e-13)])
def test_linear_system_matches_expm(method, tol):
    m = linear(A)
    t = np.linspace(0, 5, 2001)
    r = S.simulate(m, [1.0, 0.0], t, {}, options=S.SimOptions(method=method))
    exact = np.array([expm(A * tk) @ [1.0, 0.0] for tk in t])
    assert r.success
    np.testing.assert_allclose(r.x, exact, atol=tol)


def test_flow_sensitivity_is_the_matrix_exponential():
    m = linear(A)
    xT, M, dT = (np.array(v) for v in S.flow_sensitivities(m)([1.0, 2.0], 1.7, [0.0]))
    np.testing.assert_allclose(M, expm(1.7 * A), atol=1e-9)
    np.testing.assert_allclose(dT.ravel(), A @ xT.ravel(), atol=1e-8)


def test_simulation_diagram_recovers_the_normal_form_amplitude():
    m = hopf_normal_form()
    d = S.simulation_diagram(m, "alpha", [0.04, 0.25], [0.1, 0.0], {}, 0, t_transient=200,
                             t_record=10)
    np.testing.assert_allclose(d.maxima, np.sqrt([0.04, 0.25]), rtol=1e-4)


def test_bad_inputs_are_rejected():
    m = linear(A)
    with pytest.raises(InputError, match="t ="):
        S.simulate(m, [1, 0], [0, 1, 1], {})
    with pytest.raises(InputError, match="x0"):
        S.simulate(m, [1, 0, 0], [0, 1], {})
    with pytest.raises(InputError, match="SimOptions.method"):
        S.SimOptions(method="euler")


def test_the_envelope_time_constant_of_a_decaying_oscillation():
    """y = 1 + 0.2 exp(-t / 7) cos(2 pi t): the fitted envelope constant is 7."""
    from workbench.simulation import envelope_time_constant

    t = np.linspace(0, 30, 30001)
    y = 1.0 + 0.2 * np.exp(-t / 7.0) * np.cos(2 * np.pi * t)
    tau, (tp, yp) = envelope_time_constant(t, y, 1.0, (2.0, 28.0))
    assert tau == pytest.approx(7.0, rel=1e-4) and len(tp) >= 28


@pytest.mark.filterwarnings("ignore:no C compiler found:RuntimeWarning")
def test_rk8_is_eighth_order_and_the_fallback_gives_the_same_numbers(monkeypatch):
    """The compiled fixed-step RK8: halving the step divides the error by ~2^8 (closed
    form expm), and without a C compiler CasADi's mapaccum gives the same states."""
    m = linear(A)
    exact = expm(A * 5.0) @ [1.0, 0.0]
    err = []
    # the path this machine takes: compiled C where compiled.compiler() finds one
    path = "compiled C" if compiler() is not None else "no C compiler"
    for n in (11, 21):
        t = np.linspace(0, 5, n)
        r = S.simulate(m, [1.0, 0.0], t, {}, options=S.SimOptions(method="rk8"))
        err.append(np.abs(r.x[-1] - exact).max())
        assert path in r.message, r.message
    assert 2 ** 7 < err[0] / err[1] < 2 ** 9.5
    S._fixed_step_loop.cache_clear()
    monkeypatch.setenv("CC", "")
    assert compiler() is None
    r2 = S.simulate(m, [1.0, 0.0], t, {}, options=S.SimOptions(method="rk8"))
    assert "no C compiler found" in r2.message and "compiled C" not in r2.message
    np.testing.assert_allclose(r2.x, r.x, rtol=0, atol=1e-14)
    S._fixed_step_loop.cache_clear()


def test_rk8_reports_a_blow_up_as_a_failed_integration():
    m = linear(np.array([[4000.0]]))         # x grows by ~1e24 per unit step: inf by t = 13
    r = S.simulate(m, [1.0], np.linspace(0, 100, 101), {}, options=S.SimOptions(method="rk8"))
    assert r.status == "integrator_failed" and "rk_substeps" in r.message
    assert np.isnan(r.x[-1, 0]) and np.isfinite(r.x[1, 0])
