"""Inertia wheel inverted pendulum under IDA-PBC (Gritli, Khraief, Chemori, Belghith 2017).

Reference: H. Gritli et al., "Self-generated limit cycle tracking of the underactuated
inertia wheel inverted pendulum under IDA-PBC", Nonlinear Dyn. 89(3), 2195-2226, 2017.

Equations implemented here
--------------------------
(2)/(14) plant in theta coordinates, with friction delta1, delta2, disturbance zeta on the
    pendulum and the extra tracking input v::

        [[I+I2, I2], [I2, I2]] theta'' - [b g sin(theta1), 0] + [delta1 theta1', delta2 theta2']
            = [0, 1] (u + v) + [1, 0] zeta

(4) q1 = theta1, q2 = theta1 + theta2;  p1 = I q1', p2 = I2 q2'  (Hamiltonian form (6)).
(7) IDA-PBC  u = gamma sin(q1) + k1 q1 + k2 q2 + k3 p1 + k4 p2.
(8)/(15)/(17) closed loop in x = (q1, q2, p1, p2), derived from (14) by (4)::

        q1' = p1 / I
        q2' = p2 / I2
        p1' = b g sin q1 - u - v + zeta - delta1 q1' + delta2 theta2'
        p2' = u + v - delta2 theta2',            theta2' = q2' - q1'

    With delta = zeta = v = 0 this is (8); with v it is (15); the friction terms reproduce
    the matrix A~ of (93) and D5 = [0, 1, 0] of Appendix 2.

Defaults: Table 1 masses and inertias, g = 9.81, and the Appendix 1.2 gains
(gamma = 6.1284, k1 = 1.036692, k2 = 0.0011, k3 = 38.4; k4 = 27.201 is the value used for
the reference limit cycle in Sect. 3).  Sect. 2.3 quotes different stabilising gains
(k3 = 16.62, k4 = 3.4640); see ``docs/papers.md``.
"""

from __future__ import annotations

from typing import Any, Mapping

import casadi as ca
import numpy as np

from ...models.base import Model, Parameter, free, from_symbols, nonnegative, positive, sym

T1 = "Gritli 2017, Table 1"
A12 = "Gritli 2017, Appendix 1.2 / Sect. 3"


def physical_parameters() -> list[Parameter]:
    """Table 1 of Gritli et al. 2017, plus g and the joint frictions of (2)."""
    return [
        positive("m1", 3.228, "kg", T1, "pendulum mass"),
        positive("m2", 0.33081, "kg", T1, "wheel mass"),
        positive("l1", 0.06, "m", T1, "pendulum centre-of-mass position"),
        positive("l2", 0.044, "m", T1, "wheel centre-of-mass position"),
        positive("I1", 0.0314, "kg m^2", T1, "pendulum inertia"),
        positive("I2", 4.176e-4, "kg m^2", T1, "wheel inertia"),
        positive("g", 9.81, "m/s^2", "Gritli 2017, errata README", "gravity"),
        nonnegative("delta1", 0.0, "N m s", "Gritli 2017, eq. (2)", "passive-joint friction"),
        nonnegative("delta2", 0.0, "N m s", "Gritli 2017, eq. (2)", "active-joint friction"),
    ]


def gain_parameters() -> list[Parameter]:
    """IDA-PBC gains of (7): Appendix 1.2 set, with k4 at the reference-cycle value."""
    return [
        free("gamma", 6.1284, "N m", A12, "IDA-PBC energy-shaping gain (gamma > b g)"),
        free("k1", 1.036692, "N m", A12, "IDA-PBC gain on q1"),
        free("k2", 0.0011, "N m", A12, "IDA-PBC gain on q2"),
        free("k3", 38.4, "1/s", A12, "IDA-PBC damping gain on p1"),
        free("k4", 27.201, "1/s", A12, "IDA-PBC damping gain on p2 (bifurcation parameter)"),
    ]


def design_parameters() -> list[Parameter]:
    """Parameters of the LMI tracking design (Sect. 4-5)."""
    return [
        Parameter("sigma", 10.0, "deg", "Gritli 2017, eq. (1), Sect. 2.1",
                  "unilateral constraint |theta1| <= sigma", lower=0.0, upper=90.0),
        positive("epsilon", 0.1, "-", "Gritli 2017, eq. (22), Table 2",
                 "dead-zone radius of the tracking law"),
        positive("vmax", 10.0, "N m", "Gritli 2017, eq. (73)", "saturation of v"),
    ]


def inertia(p: Mapping[str, Any]) -> tuple:
    """I = m1 l1^2 + m2 l2^2 + I1 and b = m1 l1 + m2 l2 (below (2))."""
    return (p["m1"] * p["l1"] ** 2 + p["m2"] * p["l2"] ** 2 + p["I1"],
            p["m1"] * p["l1"] + p["m2"] * p["l2"])


def _symbols(params: list[Parameter]) -> tuple[ca.SX, dict[str, ca.SX]]:
    p = sym("p", len(params))
    return p, {q.name: p[i] for i, q in enumerate(params)}


def _ida_pbc(x: ca.SX, s: Mapping[str, ca.SX]) -> ca.SX:
    # (7)
    return (s["gamma"] * ca.sin(x[0]) + s["k1"] * x[0] + s["k2"] * x[1]
            + s["k3"] * x[2] + s["k4"] * x[3])


def _hamiltonian_rhs(x: ca.SX, u_total: ca.SX, zeta: ca.SX, s: Mapping[str, ca.SX]) -> ca.SX:
    """(6) with the friction and disturbance terms of (14)/(17) (derived in module doc)."""
    I, b = inertia(s)
    dq1, dq2 = x[2] / I, x[3] / s["I2"]
    dth2 = dq2 - dq1
    return ca.vertcat(
        dq1,
        dq2,
        b * s["g"] * ca.sin(x[0]) - u_total + zeta - s["delta1"] * dq1 + s["delta2"] * dth2,
        u_total - s["delta2"] * dth2,
    )


def _conversions(params: list[Parameter], p: ca.SX, s: Mapping[str, ca.SX]) -> dict:
    th = sym("theta", 4)
    x = sym("x", 4)
    I, _ = inertia(s)
    # (4) and p1 = I q1', p2 = I2 q2'
    to_x = ca.vertcat(th[0], th[0] + th[1], I * th[2], s["I2"] * (th[2] + th[3]))
    dq1, dq2 = x[2] / I, x[3] / s["I2"]
    to_th = ca.vertcat(x[0], x[1] - x[0], dq1, dq2 - dq1)
    return {
        "theta_to_x": ca.Function("theta_to_x", [th, p], [to_x], ["theta", "p"], ["x"]),
        "x_to_theta": ca.Function("x_to_theta", [x, p], [to_th], ["x", "p"], ["theta"]),
    }


STATES_X = ("q1", "q2", "p1", "p2")
UNITS_X = ("rad", "rad", "N m s", "N m s")


def plant() -> Model:
    """Plant (14) in theta coordinates: states (theta1, theta2, theta1', theta2').

    Inputs are (u, v, zeta): motor torque, extra tracking torque and pendulum disturbance.
    """
    params = physical_parameters()
    p, s = _symbols(params)
    th = sym("theta", 4)
    u = sym("u", 3)
    I, b = inertia(s)
    Mm = ca.vertcat(ca.horzcat(I + s["I2"], s["I2"]), ca.horzcat(s["I2"], s["I2"]))
    rhs_f = ca.vertcat(b * s["g"] * ca.sin(th[0]) - s["delta1"] * th[2] + u[2],
                       -s["delta2"] * th[3] + u[0] + u[1])
    acc = ca.solve(Mm, rhs_f)
    rhs = ca.vertcat(th[2], th[3], acc)
    return from_symbols("gritli_plant", th, ("theta1", "theta2", "dtheta1", "dtheta2"), u,
                        ("u", "v", "zeta"), p, params, rhs,
                        units=("rad", "rad", "rad/s", "rad/s"),
                        reference="Gritli 2017, eq. (2)/(14)",
                        functions=_conversions(params, p, s),
                        description="IWIP plant in joint coordinates")


def closed_loop() -> Model:
    """Closed loop (8) under IDA-PBC (7), with the tracking input and disturbance of (17).

    States x = (q1, q2, p1, p2); inputs (v, zeta); parameters: Table 1, frictions, gains.
    The model function ``ida_pbc(x, p)`` returns the control law (7).
    """
    params = physical_parameters() + gain_parameters()
    p, s = _symbols(params)
    x = sym("x", 4)
    u = sym("u", 2)
    ida = _ida_pbc(x, s)
    rhs = _hamiltonian_rhs(x, ida + u[0], u[1], s)
    fns = _conversions(params, p, s)
    fns["ida_pbc"] = ca.Function("ida_pbc", [x, p], [ida], ["x", "p"], ["u"])
    return from_symbols("gritli_closed_loop", x, STATES_X, u, ("v", "zeta"), p, params, rhs,
                        units=UNITS_X, reference="Gritli 2017, eq. (7), (8), (15), (17)",
                        functions=fns, description="IWIP under IDA-PBC with tracking input "
                        "v and disturbance zeta")


def derived(values: Mapping[str, float]) -> dict[str, float]:
    """I and b of (2), and bg."""
    I, b = inertia(values)
    return {"I": float(I), "b": float(b), "bg": float(b * values["g"])}


def matrices(values: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The linear-part matrices of the paper at the given parameter values.

    Returns ``J`` (10), ``D`` and ``B`` of (12)/(15), and the error-model matrices of (21)
    as corrected in the errata: ``A = [[0, 1/I, 0], [bg - gamma - k1, -k3, -k4],
    [gamma + k1, k3, k4]]``, ``Bbar = [0, -1, 1]``, ``Dbar = [0, bg - gamma, gamma]``;
    ``C = [1, 0, 0]`` (a 3-vector, errata for (37)).
    """
    d = derived(values)
    I, bg, I2 = d["I"], d["bg"], values["I2"]
    gam, k1, k2, k3, k4 = (values[k] for k in ("gamma", "k1", "k2", "k3", "k4"))
    J = np.array([[0, 0, 1 / I, 0], [0, 0, 0, 1 / I2],
                  [bg - gam - k1, -k2, -k3, -k4], [gam + k1, k2, k3, k4]], dtype=float)
    A = np.array([[0, 1 / I, 0], [bg - gam - k1, -k3, -k4], [gam + k1, k3, k4]], dtype=float)
    return {
        "J": J,
        "D": np.array([0, 0, bg - gam, gam], dtype=float),
        "B": np.array([0, 0, -1, 1], dtype=float),
        "A": A,
        "Bbar": np.array([0, -1, 1], dtype=float),
        "Dbar": np.array([0, bg - gam, gam], dtype=float),
        "C": np.array([1, 0, 0], dtype=float),
    }


def theta_to_x(theta, values: Mapping[str, float]) -> np.ndarray:
    """Joint coordinates (theta1, theta2, theta1', theta2') to x = (q1, q2, p1, p2), (4)."""
    t = np.asarray(theta, dtype=float)
    I = derived(values)["I"]
    return np.array([t[0], t[0] + t[1], I * t[2], values["I2"] * (t[2] + t[3])])


def x_to_theta(x, values: Mapping[str, float]) -> np.ndarray:
    """Inverse of :func:`theta_to_x`; works on (4,) or (4, N) arrays."""
    x = np.asarray(x, dtype=float)
    I = derived(values)["I"]
    dq1, dq2 = x[2] / I, x[3] / values["I2"]
    return np.array([x[0], x[1] - x[0], dq1, dq2 - dq1])


#: Reference initial condition of Sect. 3, in theta coordinates (deg, rad, rad/s, rad/s).
REFERENCE_IC_THETA = (-8.8579, 23.0117, 0.0066, -0.9831)


def reference_ic(values: Mapping[str, float]) -> np.ndarray:
    """The paper's reference initial condition (Sect. 3) mapped to x (errata: theta coords)."""
    t = REFERENCE_IC_THETA
    return theta_to_x([np.deg2rad(t[0]), t[1], t[2], t[3]], values)


# ------------------------------------------------------------- closed forms (Appendix 1)
def _abc(values: Mapping[str, float]) -> tuple[float, float, float, float]:
    """Appendix 1.1 shorthands: a = 1/I, B = b g (the paper writes b), c = 1/I2, and
    s2 = a (gamma - B + k1) - c k2 (the coefficient of lambda^2 in (74))."""
    d = derived(values)
    a, B, c = 1 / d["I"], d["bg"], 1 / values["I2"]
    s2 = a * (values["gamma"] - B + values["k1"]) - c * values["k2"]
    return a, B, c, s2


def charpoly_74(values: Mapping[str, float]) -> np.ndarray:
    """Characteristic polynomial (74): [1, k3 - k4, a(gamma - b + k1) - c k2, a b k4, a b c k2]."""
    a, B, c, s2 = _abc(values)
    return np.array([1.0, values["k3"] - values["k4"], s2, a * B * values["k4"],
                     a * B * c * values["k2"]])


def frictionless(values: Mapping[str, float]) -> bool:
    """True without joint friction: (74)-(91) are derived for delta1 = delta2 = 0."""
    return values["delta1"] == 0 and values["delta2"] == 0


def routh_hurwitz_77(values: Mapping[str, float]) -> dict[str, float]:
    """Stability conditions (77a) C1 = k3 - k4 > 0 and (77b) C2 > 0 (for k_i > 0)."""
    a, B, c, s2 = _abc(values)
    k2, k3, k4 = values["k2"], values["k3"], values["k4"]
    C1 = k3 - k4
    if C1 == 0 or k4 == 0:  # on the boundary of (77a) / outside k_i > 0: C2 undefined
        return {"C1": C1, "C2": float("-inf")}
    C2 = s2 - a * B * k4 / C1 - c * k2 * C1 / k4
    return {"C1": C1, "C2": C2}


def hopf_closed_form(values: Mapping[str, float]) -> dict[str, float | bool]:
    """Hopf points in k4 from (81)-(86), with condition (83) and the collision case.

    Returns ``exists`` ((83) strict: two Hopf points), ``collision`` ((85) within
    round-off), ``count`` (the number of Hopf points), ``omega1``, ``k4_1`` and
    ``omega2``, ``k4_2`` for those that exist ((81), (84)), ``k4_star``, ``omega_star``
    (86), and ``k1_threshold`` (right-hand side of (83)).

    Notes
    -----
    The paper derives (81)-(86) for k2 > 0.  The same algebra holds for any k2: the
    roots of omega^4 - s2 omega^2 + a b c k2 = 0 (82) that are positive give the Hopf
    frequencies, and (84) k4 = k3 omega^2 / (omega^2 + a b) the points.  For k2 < 0
    only omega2 is real (one Hopf point, on an equilibrium that has a positive real
    eigenvalue since a b c k2 < 0), for k2 = 0 omega1 = 0 is a zero eigenvalue, not a
    Hopf point; (83) and (85)-(86) are then undefined (NaN).
    """
    a, B, c, s2 = _abc(values)
    gam, k1, k2, k3 = (values[k] for k in ("gamma", "k1", "k2", "k3"))
    disc = s2 ** 2 - 4 * a * B * c * k2                                     # (82a)
    out: dict[str, float | bool] = {"disc": float(disc)}
    if k2 > 0:
        thr = B - gam + c / a * k2 + 2 * np.sqrt(B * c / a) * np.sqrt(k2)  # (83)
        w_star = np.sqrt(np.sqrt(a * B * c) * np.sqrt(k2))                  # (85)-(86)
        k4_star = k3 * np.sqrt(c * k2) / (np.sqrt(a * B) + np.sqrt(c * k2))
    else:
        thr = w_star = k4_star = np.nan
    out["k1_threshold"] = float(thr)
    out["collision"] = bool(k2 > 0 and abs(k1 - thr) <= 1e-12 * max(1.0, abs(thr)))
    out["exists"] = bool(k2 > 0 and k1 > thr and disc > 0 and not out["collision"])
    out["omega_star"] = float(w_star)
    out["k4_star"] = float(k4_star)
    count = 0
    if disc > 0 and not out["collision"]:
        r = np.sqrt(disc)
        den = a * (gam + B + k1) - c * k2                                   # "gamma + b", errata
        for i, sgn in ((1, -1.0), (2, 1.0)):
            w2 = (s2 + sgn * r) / 2                                         # (81a)/(81b)
            if w2 > 0:
                out[f"omega{i}"] = float(np.sqrt(w2))
                out[f"k4_{i}"] = float(k3 * (s2 + sgn * r) / (den + sgn * r))   # (84a)/(84b)
                count += 1
    out["count"] = count
    return out


def transversality_88(values: Mapping[str, float], k4: float, omega: float) -> dict[str, float]:
    """Re d lambda / d k4 at lambda = i omega: (88) as printed and with (87) corrected.

    Implicit differentiation of (74) gives d lambda/d k4 = -i w (w^2 + ab) / (ab k4
    - 3 (k3 - k4) w^2 + 2 i w (a(gamma - b + k1) - c k2 - 2 w^2)); the printed (87) lacks
    the leading minus sign, which reverses the signs claimed in (90a)-(90b).
    """
    a, B, c, s2 = _abc(values)
    w, k3 = omega, values["k3"]
    theta = s2 - 2 * w ** 2
    printed = (2 * w ** 2 * (w ** 2 + a * B) * theta /
               ((a * B * k4 - 3 * (k3 - k4) * w ** 2) ** 2 + 4 * w ** 2 * theta ** 2))
    return {"printed": float(printed), "corrected": float(-printed)}


#: Numbers printed in Gritli et al. 2017 (Sect. 2.4, Appendix 1.2-1.3), for comparison
#: only; they correspond to I ~ 0.04373 (see ``docs/papers.md``).
PAPER = {
    "k4_1": 0.87159917, "k4_2": 27.19772529, "omega1": 1.04160466, "omega2": 10.64970853,
    "T2": 0.5899866, "l1_matcont_1": 3.121836e-9, "l1_matcont_2": -1.081602e-5,
    "I_reproducing": 0.04373,
}
