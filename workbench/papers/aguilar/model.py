"""Quanser inertia wheel pendulum and its exact linearisation (Aguilar, Boiko, Fridman, Freidovich).

Reference: L. T. Aguilar, I. Boiko, L. Fridman, L. Freidovich, "Inducing oscillations in an
inertia wheel pendulum via two-relays controller: theory and experiments".

Equations implemented here
--------------------------
(1) [[J1, J2], [J2, J2]] q'' + [h sin q1, 0] = [0, 1] tau,  q1 = 0 hanging, upright at pi.
(2) zeta = J1 q1' + J2 q2' (momentum conjugate to q1), q2'' = v.
(3) tau = J2 (1 - J2/J1) v - (J2/J1) h sin q1       (preliminary feedback; follows from (1)).
(4) eta = K p1 + zeta,  p1 = q1 - pi + (J2/J1) q2.
(5) v = H^{-1} (-u + a0 eta + a1 eta' + a2 eta'' + R),  eta''' = R(q, q') - H(q) v.
(6) x = (eta, eta', eta'', p1):  x' = A x + B u,  y = C x.

The Lie derivatives eta', eta'', R and H are computed here exactly (CasADi) from (1).
Finding (not among the errata of docs/papers.md): the printed (2) has zeta' = +h sin q1
and the printed R and H correspond to that sign, whereas (1) and (3) give
zeta' = -h sin q1; with (1) the
derived R and H are the printed ones with h replaced by -h (``printed_R_H`` keeps the
printed formulas so that a test can show this).  The workbench follows (1) and (3), which
place the inverted equilibrium at q1 = pi as the experiment does.

Defaults: Sect. IV-A (J1 = 4.572e-3, J2 = 2.495e-3, h = 0.3544) and Sect. IV-B
(K = 1e-4, a0 = 350, a1 = 155, a2 = 22).
"""

from __future__ import annotations

import math
from typing import Mapping

import casadi as ca
import numpy as np

from ...models.base import Model, Parameter, free, from_symbols, positive, sym

SA = "Aguilar et al., Sect. IV-A"
SB = "Aguilar et al., Sect. IV-B"


def parameters() -> list[Parameter]:
    """Quanser IWP parameters and the exact-linearisation gains."""
    return [
        positive("J1", 4.572e-3, "kg m^2", SA, "inertia J1 of (1)"),
        positive("J2", 2.495e-3, "kg m^2", SA, "inertia J2 of (1)"),
        positive("h", 0.3544, "N m", SA, "gravity coefficient h of (1)"),
        free("K", 1e-4, "N m s", SB, "output gain K of (4)"),
        positive("a0", 350.0, "1/s^3", SB, "characteristic coefficient a0 of (6)"),
        positive("a1", 155.0, "1/s^2", SB, "characteristic coefficient a1 of (6)"),
        positive("a2", 22.0, "1/s", SB, "characteristic coefficient a2 of (6)"),
    ]


def _mass_matrix_pd(v: Mapping[str, float]) -> str | None:
    if v["J1"] <= v["J2"]:
        # both are named: either may be the one the user set
        return (f"parameters J1 = {v['J1']!r} and J2 = {v['J2']!r} are invalid together: "
                "expected J1 > J2 (the mass matrix of (1) must be positive definite)")
    return None


def _s(params):
    p = sym("p", len(params))
    return p, {q.name: p[i] for i, q in enumerate(params)}


def _build():
    params = parameters()
    p, s = _s(params)
    z = sym("z", 4)  # (q1, q2, q1', q2')
    v = sym("v", 1)
    u = sym("u", 1)
    J1, J2, h, K = s["J1"], s["J2"], s["h"], s["K"]
    q1, q2, dq1, dq2 = z[0], z[1], z[2], z[3]
    # Dynamics of (1) with q2'' = v (normal form (2)): q1'' from the first row.
    ddq1 = (-h * ca.sin(q1) - J2 * v[0]) / J1
    zdot_v = ca.vertcat(dq1, dq2, ddq1, v[0])
    zeta = J1 * dq1 + J2 * dq2                        # (2)
    p1 = q1 - math.pi + J2 / J1 * q2                  # (4)
    eta = K * p1 + zeta                               # (4)
    # Relative degree three: d(eta')/dv and d(eta'')/dv vanish (they hold terms such as
    # -J2 v + J2 v that SX does not cancel); keep them for the check, then set v = 0.
    deta_v = ca.jtimes(eta, z, zdot_v)
    deta = ca.substitute(deta_v, v, 0)
    ddeta_v = ca.jtimes(deta, z, zdot_v)
    ddeta = ca.substitute(ddeta_v, v, 0)
    dddeta = ca.jtimes(ddeta, z, zdot_v)              # = R - H v
    H = -ca.jacobian(dddeta, v)
    R = ca.substitute(dddeta, v, 0)
    tau_v = J2 * (1 - J2 / J1) * v[0] - J2 / J1 * h * ca.sin(q1)   # (3)
    v_u = (-u[0] + s["a0"] * eta + s["a1"] * deta + s["a2"] * ddeta + R) / H  # (5)
    fns = {
        "normal_form": ca.Function("normal_form", [z, p], [ca.vertcat(eta, deta, ddeta, p1)],
                                   ["z", "p"], ["x"]),
        "R": ca.Function("R", [z, p], [R], ["z", "p"], ["R"]),
        "H": ca.Function("H", [z, p], [H], ["z", "p"], ["H"]),
        "tau_of_v": ca.Function("tau_of_v", [z, v, p], [tau_v], ["z", "v", "p"], ["tau"]),
        "v_of_u": ca.Function("v_of_u", [z, u, p], [v_u], ["z", "u", "p"], ["v"]),
        "relative_degree_check": ca.Function(
            "rd", [z, v, p], [ca.vertcat(ca.jacobian(deta_v, v), ca.jacobian(ddeta_v, v))]),
    }
    return params, p, s, z, u, v, fns, tau_v, v_u


def plant() -> Model:
    """Model (1): states (q1, q2, q1', q2'), input the wheel torque tau."""
    params, p, s, z, _, _, fns, _, _ = _build()
    tau = sym("tau", 1)
    J1, J2, h = s["J1"], s["J2"], s["h"]
    Mm = ca.vertcat(ca.horzcat(J1, J2), ca.horzcat(J2, J2))
    acc = ca.solve(Mm, ca.vertcat(-h * ca.sin(z[0]), tau[0]))
    return from_symbols("aguilar_plant", z, ("q1", "q2", "dq1", "dq2"), tau, ("tau",), p,
                        params, ca.vertcat(z[2], z[3], acc),
                        units=("rad", "rad", "rad/s", "rad/s"),
                        reference="Aguilar et al., eq. (1)", functions=fns,
                        description="Quanser inertia wheel pendulum",
                        constraints=(_mass_matrix_pd,))


def linearised_loop() -> Model:
    """Model (1) under the maps (3) and (5): input u of (6), states (q1, q2, q1', q2')."""
    params, p, s, z, u, v, fns, tau_v, v_u = _build()
    J1, J2, h = s["J1"], s["J2"], s["h"]
    tau = ca.substitute(tau_v, v, v_u)
    Mm = ca.vertcat(ca.horzcat(J1, J2), ca.horzcat(J2, J2))
    acc = ca.solve(Mm, ca.vertcat(-h * ca.sin(z[0]), tau))
    return from_symbols("aguilar_linearised_loop", z, ("q1", "q2", "dq1", "dq2"), u, ("u",),
                        p, params, ca.vertcat(z[2], z[3], acc),
                        units=("rad", "rad", "rad/s", "rad/s"),
                        reference="Aguilar et al., eq. (1), (3), (5)", functions=fns,
                        description="IWP exactly linearised by (3), (5)",
                        constraints=(_mass_matrix_pd,))


def linear_plant(values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Matrices (A, B, C) of (6)."""
    J1, K = values["J1"], values["K"]
    A = np.array([[0, 1, 0, 0], [0, 0, 1, 0],
                  [-values["a0"], -values["a1"], -values["a2"], 0],
                  [1 / J1, 0, 0, -K / J1]], dtype=float)
    B = np.array([[0.0], [0.0], [1.0], [0.0]])
    C = np.array([[1.0, 0.0, 0.0, 0.0]])
    return A, B, C


def printed_R_H(z, values: Mapping[str, float]) -> tuple[float, float]:
    """R and H exactly as printed below (4), with zeta' = h sin q1 as printed in (2)."""
    q1, _, dq1, _ = (float(v) for v in z)
    J1, J2, h, K = values["J1"], values["J2"], values["h"], values["K"]
    zdot = h * math.sin(q1)
    R = h / J1 * (K * math.cos(q1) * dq1 + math.cos(q1) * zdot) - h * math.sin(q1) * dq1 ** 2
    H = J2 / J1 * h * math.cos(q1)
    return R, H


def pendulum_amplitude_printed(omega: float, A1: float, values: Mapping[str, float]) -> float:
    """A^r ~ (Omega A1 / h) sqrt(1 + 1 / (J1^2 Omega^2 + K^2)), as printed in Sect. IV-B.

    The expression is not dimensionally consistent (1 is added to 1 / (kg m^2 / s)^2): the
    factor K of the K p1' term is missing.  See :func:`pendulum_amplitude_first_harmonic`.
    """
    J1, K, h = values["J1"], values["K"], values["h"]
    return omega * A1 / h * math.sqrt(1 + 1 / (J1 ** 2 * omega ** 2 + K ** 2))


def pendulum_amplitude_first_harmonic(omega: float, A1: float,
                                      values: Mapping[str, float]) -> float:
    """First-harmonic pendulum amplitude from h sin q1 = eta' - K p1' (Sect. IV-B).

    With eta = A1 sin(Omega t) and p1' + (K/J1) p1 = eta / J1, the phasors give
    q1 - pi ~ -(j Omega A1 / h) (1 - K / (j J1 Omega + K)), of modulus
    (Omega A1 / h) J1 Omega / sqrt(J1^2 Omega^2 + K^2).
    """
    J1, K, h = values["J1"], values["K"], values["h"]
    return omega * A1 / h * J1 * omega / math.sqrt(J1 ** 2 * omega ** 2 + K ** 2)
