"""Inertia wheel pendulum benchmark with friction and dead zone (Alonso, Robbio, Paolini, Moiola).

Reference: D. M. Alonso, F. I. Robbio, E. E. Paolini, J. L. Moiola, "Modelling an inertia
wheel pendulum benchmark", Mathematical and Computer Modelling of Dynamical Systems.

Equations implemented here
--------------------------
(4)/(6) state-space model, q1 pendulum angle (0 = hanging), q2 disk angle relative to the
arm, q3 = q1', q4 = q2', non-dimensional command v::

    q3' = -p1 sin q1 - tf1 + p2 q4 + tdz - p3 v
    q4' =  p1 sin q1 + tf1 - p2 (1 + rho) q4 - (1 + rho) tdz + p3 (1 + rho) v
    tf1 = sa1 |cos q1| q3 + sv1 q3 + sb1 q3^3       (viscous + rolling friction, Sect. 3.1)
    tdz = p3 f(v) [+ sc2 sgn q4]                      (dead zone (5), optional Coulomb)

with the asymmetric dead-zone map (5) in command units: f(v) = v+ for v > v+, v inside,
-v- for v < -v-.  Hence tdz - p3 v = -p3 dz(v), dz the classic dead zone.
(7)-(8) compensation v = u + v+ (u > 0), u - v- (u < 0); (9) the compensated model.
The anticontrol feedback of Sect. 5.3 is u = k1 q3 + k2 q3^3.

|cos q1| has a kink at q1 = +-pi/2 (the vector field is continuous there, its Jacobian
jumps): collocation of a cycle that crosses it keeps the orbit's accuracy but not its
multipliers' (problems/alonso_anticontrol.py, module notes); the hybrid form
(:mod:`.hybrid_branch`) ends a segment at cos q1 = 0 instead.

Defaults: Table 1 (p1 = 26.0950, p2 = 0.0106, p3 = 0.0286, rho = 247.24, sa1 = 0.0030,
sb1 = 0.0005, sv1 = 0.01).  The dead zone is v+- ~ 31 (Sect. 5.1); the truth used for the
synthetic experiments is asymmetric (``vdz_plus`` = 31.8, ``vdz_minus`` = 30.4).
"""

from __future__ import annotations

from typing import Mapping

import casadi as ca
import numpy as np

from ...models.base import Model, Parameter, free, from_symbols, nonnegative, positive, sym

T1 = "Alonso et al., Table 1"

#: Parameter names of the linear-in-parameters vector theta of (12), in order.
THETA_NAMES = ("p1", "sigma_a1", "sigma_v1", "sigma_b1", "p2", "p3", "p2(1+rho)", "p3(1+rho)")


def parameters() -> list[Parameter]:
    """Table 1 of Alonso et al., the dead zone (5) and the optional Coulomb term."""
    return [
        positive("p1", 26.0950, "1/s^2", T1, "(m1 c + m2 l) g / I1hat"),
        positive("p2", 0.0106, "1/s", T1, "back-emf + disk viscous friction / I1hat"),
        positive("p3", 0.0286, "1/s^2", T1, "input gain beta N kT / (I1hat R)"),
        positive("rho", 247.24, "-", T1, "inertia ratio I1hat / I2"),
        nonnegative("sigma_a1", 0.0030, "1/s", T1, "rolling friction (gravity part)"),
        nonnegative("sigma_b1", 0.0005, "s", T1, "rolling friction (centrifugal part)"),
        nonnegative("sigma_v1", 0.01, "1/s", T1, "pendulum viscous friction"),
        nonnegative("vdz_plus", 31.8, "units", "Alonso et al., eq. (5), Sect. 5.1",
                    "dead zone v+ (command units)"),
        nonnegative("vdz_minus", 30.4, "units", "Alonso et al., eq. (5), Sect. 5.1",
                    "dead zone v- (command units)"),
        nonnegative("sigma_c2", 0.0, "1/s^2", "Alonso et al., Sect. 5.1 (Coulomb analysis)",
                    "Coulomb friction at the disk joint / I1hat"),
    ]


def anticontrol_parameters() -> list[Parameter]:
    """Gains of the Hopf-anticontrol feedback u = k1 q3 + k2 q3^3 (Sect. 5.3)."""
    return [
        free("k1", -10.0, "s", "Alonso et al., Sect. 5.3", "linear anticontrol gain"),
        free("k2", 0.1, "s^3", "Alonso et al., Sect. 5.3", "cubic anticontrol gain"),
    ]


def _s(params: list[Parameter]) -> tuple[ca.SX, dict[str, ca.SX]]:
    p = sym("p", len(params))
    return p, {q.name: p[i] for i, q in enumerate(params)}


def dead_zone_map(v, vplus, vminus):
    """The map f of (5) in command units (works on numbers, arrays and SX)."""
    if isinstance(v, (ca.SX, ca.MX)):
        return ca.if_else(v > vplus, vplus, ca.if_else(v < -vminus, -vminus, v))
    return np.where(v > vplus, vplus, np.where(v < -vminus, -vminus, v))


def compensation(u, vplus, vminus):
    """Feedforward dead-zone compensation (7)-(8): v = u + v+ sgn+(u) - v- sgn-(u)."""
    if isinstance(u, ca.SX):
        return u + ca.if_else(u > 0, vplus, ca.if_else(u < 0, -vminus, 0))
    if isinstance(u, ca.MX):
        return u + ca.if_else(u > 0, vplus, ca.if_else(u < 0, -vminus, 0))
    u = np.asarray(u, dtype=float)
    return u + np.where(u > 0, vplus, np.where(u < 0, -vminus, 0.0))


def _pendulum_friction(x: ca.SX, s) -> ca.SX:
    q1, q3 = x[0], x[2]
    return s["sigma_a1"] * ca.fabs(ca.cos(q1)) * q3 + s["sigma_v1"] * q3 + s["sigma_b1"] * q3 ** 3


def _rhs(x: ca.SX, drive: ca.SX, disk_friction: ca.SX, s) -> ca.SX:
    """(6) with the net disk input ``drive`` = p3 v - tdz (so (9) is drive = p3 u)."""
    q1, q4 = x[0], x[3]
    tf1 = _pendulum_friction(x, s)
    r1 = 1 + s["rho"]
    return ca.vertcat(
        x[2],
        x[3],
        -s["p1"] * ca.sin(q1) - tf1 + s["p2"] * q4 - drive + disk_friction,
        s["p1"] * ca.sin(q1) + tf1 - s["p2"] * r1 * q4 + r1 * drive - r1 * disk_friction,
    )


STATES = ("q1", "q2", "q3", "q4")
UNITS = ("rad", "rad", "rad/s", "rad/s")


def uncompensated() -> Model:
    """Model (6): input the raw command v; dead zone (5) and optional Coulomb term."""
    params = parameters()
    p, s = _s(params)
    x, v = sym("x", 4), sym("v", 1)
    drive = s["p3"] * (v[0] - dead_zone_map(v[0], s["vdz_plus"], s["vdz_minus"]))
    coul = s["sigma_c2"] * ca.sign(x[3])
    return from_symbols("alonso_uncompensated", x, STATES, v, ("v",), p, params,
                        _rhs(x, drive, coul, s), units=UNITS,
                        reference="Alonso et al., eq. (4)-(6)",
                        description="IWP with dead zone and friction")


def compensated() -> Model:
    """Model (9): the dead zone compensated exactly by (7)-(8); input the ideal u."""
    params = parameters()
    p, s = _s(params)
    x, u = sym("x", 4), sym("u", 1)
    coul = s["sigma_c2"] * ca.sign(x[3])
    return from_symbols("alonso_compensated", x, STATES, u, ("u",), p, params,
                        _rhs(x, s["p3"] * u[0], coul, s), units=UNITS,
                        reference="Alonso et al., eq. (9)",
                        description="IWP with the dead zone compensated")


def anticontrol() -> Model:
    """Model (9) under u = k1 q3 + k2 q3^3 (Sect. 5.3).  Input: an additive command w.

    The disk angle q2 is cyclic; use ``.restrict(("q1", "q3", "q4"))`` for equilibria,
    Hopf points and periodic orbits.
    """
    params = parameters() + anticontrol_parameters()
    p, s = _s(params)
    x, w = sym("x", 4), sym("w", 1)
    u = s["k1"] * x[2] + s["k2"] * x[2] ** 3 + w[0]
    coul = s["sigma_c2"] * ca.sign(x[3])
    return from_symbols("alonso_anticontrol", x, STATES, w, ("w",), p, params,
                        _rhs(x, s["p3"] * u, coul, s), units=UNITS,
                        reference="Alonso et al., eq. (9) and Sect. 5.3",
                        description="IWP under Hopf anticontrol")


def belt_parameters() -> list[Parameter]:
    """Flexible-belt model (15), reduced for the pendulum fixed (Sect. 5.1, values there)."""
    src = "Alonso et al., eq. (15), Sect. 5.1"
    return [
        positive("k_I2", 60.0, "1/s^2", src, "belt stiffness / I2"),
        nonnegative("d_belt", 2.0, "rad", src, "belt dead band (hysteresis width, Fig. 5)"),
        positive("N", 13.5, "-", src, "reduction ratio (measured)"),
        nonnegative("b2_I2", 10.0, "1/s", src, "disk viscous friction / I2"),
        positive("k_gamma", 780.0, "1/s", src, "belt stiffness / motor damping gamma"),
        positive("kTbeta_Rgamma", 26.0, "1/s", src, "input gain kT beta / (R gamma)"),
    ]


def belt_fixed_pendulum() -> Model:
    """Reduced flexible-belt model (15) with the pendulum fixed: states (q2, q4, qm).

    The belt force is Psi(delta) = k dz_d(delta), delta = q2 - qm / N, a dead-band spring
    standing in for the hysteresis of Fig. 5 (whose exact shape is not in the text)::

        q4'  = -(b2/I2) q4 - (k/I2) dz_d(delta)
        qm'  = (k/gamma) dz_d(delta) / N + (kT beta / (R gamma)) u
    """
    params = belt_parameters()
    p, s = _s(params)
    x, u = sym("x", 3), sym("u", 1)
    delta = x[0] - x[2] / s["N"]
    d = s["d_belt"]
    dz = ca.if_else(delta > d, delta - d, ca.if_else(delta < -d, delta + d, 0))
    rhs = ca.vertcat(x[1], -s["b2_I2"] * x[1] - s["k_I2"] * dz,
                     s["k_gamma"] * dz / s["N"] + s["kTbeta_Rgamma"] * u[0])
    return from_symbols("alonso_belt", x, ("q2", "q4", "qm"), u, ("u",), p, params, rhs,
                        units=("rad", "rad/s", "rad"), reference="Alonso et al., eq. (15)",
                        description="motor-disk subsystem with a flexible belt, pendulum "
                        "fixed")


def hopf_closed_form(values: Mapping[str, float]) -> dict[str, float]:
    """The Hopf point in k1 of the anticontrol loop :func:`anticontrol` (Sect. 5.3) in
    closed form: the linearisation at the origin of (9) with u = k1 q3 on (q1, q3, q4)
    has the characteristic polynomial s^3 + a1 s^2 + a2 s + a0, and a pair +-i omega
    crosses where the Hurwitz determinant a1 a2 - a0 vanishes; with
    c = sigma_a1 + sigma_v1 this gives omega^2 = a2 = p1 + p2 rho c and
    k1 = (p1 p2 rho / a2 - c - p2 (1 + rho)) / p3 (checked against the general Hopf
    search of :func:`workbench.stability.hopf_points` in alonso-anticontrol).
    """
    c = values["sigma_a1"] + values["sigma_v1"]
    p1, p2, p3, rho = values["p1"], values["p2"], values["p3"], values["rho"]
    a2 = p1 + p2 * rho * c
    k1 = (p1 * p2 * rho / a2 - c - p2 * (1 + rho)) / p3
    return {"k1": float(k1), "omega": float(np.sqrt(a2))}


def theta_true(values: Mapping[str, float]) -> dict[str, float]:
    """The vector theta of (12) implied by physical parameter values."""
    r1 = 1 + values["rho"]
    return {"p1": values["p1"], "sigma_a1": values["sigma_a1"],
            "sigma_v1": values["sigma_v1"], "sigma_b1": values["sigma_b1"],
            "p2": values["p2"], "p3": values["p3"], "p2(1+rho)": values["p2"] * r1,
            "p3(1+rho)": values["p3"] * r1}
