"""Independent reference values of the model zoo (``examples/zoo``), re-runnable.

    .venv/bin/python docs/zoo_refs.py [NAME ...]

For each model this script computes, WITHOUT the workbench's continuation, collocation
or stability code (it uses only the model file's right-hand side through CasADi for
exact derivatives):

* the first Lyapunov coefficient l1 at every Hopf point of the REFERENCE list, from
  Kuznetsov's formula (Elements of Applied Bifurcation Theory, 3rd ed., 2004, (3.20)
  / (10.52))

      l1 = 1/(2 omega) Re[ <p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))>
                           + <p, B(qb, (2 i omega - A)^-1 B(q,q))> ],

  A q = i omega q, A^T p = -i omega p, <q, q> = <p, q> = 1, <a, b> = conj(a) . b
  (l1 < 0 supercritical, the workbench's convention);
* the cycle families from those Hopf points by single shooting: scipy's DOP853 at
  rtol = atol = 1e-12 on the flow and its variational equations, Newton on
  (x0, T, p) with the phase condition f_j(x0) = 0 and pseudo-arclength steps, the
  Floquet multipliers from the monodromy matrix.  Along the family the script watches
  the test functions of cycle bifurcations (tangent p-component for LPC, prod(mu + 1)
  for PD, prod(mu_i mu_j - 1) for NS, prod(mu - 1) away from a fold for BPC) and
  locates every sign change by Brent's method on the arclength;
* at a PD point, the doubled family (orbit traversed twice, kicked along the -1
  eigenvector), watched the same way;
* for a family with no Hopf point to start from (``orbit_family``), the stable cycle
  found by simulating the model (LSODA) at one parameter value, then scanned the same
  way.

The results are printed; docs/zoo.md quotes them.  It takes a few minutes per cycle
model on one core.
"""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parent.parent
RTOL = ATOL = 1e-12
#: integrator of the scans: 'cvodes' (fast), events always refined with DOP853
METHOD = "cvodes"


class Field:
    """f(x, p) of a zoo model with the continued parameter p as a scalar, and its
    derivatives by CasADi's AD.
    """

    def __init__(self, name: str, params: dict | None = None):
        d = runpy.run_path(str(ROOT / "examples" / "zoo" / f"{name}.py"))
        self.file = d
        m = d["model"]()
        self.m = m
        self.par = d["CONTINUE"]["param"]
        vals = m.param_values(params or {})
        k = m.parameters.index(self.par)
        ps = ca.SX.sym("ps")
        pvec = ca.vertcat(*[ps if i == k else ca.DM(vals[n])
                            for i, n in enumerate(m.parameters.names)])
        x = m.x
        f = ca.substitute(m.rhs, ca.vertcat(m.p), pvec)
        if m.nu:
            f = ca.substitute(f, m.u, ca.DM(m.u_vector()))
        n = m.nx
        self.n = n
        J = ca.jacobian(f, x)
        fp = ca.jacobian(f, ps)
        u, v, w = ca.SX.sym("u", n), ca.SX.sym("v", n), ca.SX.sym("w", n)
        Bexpr = ca.jtimes(ca.jtimes(f, x, u), x, v)
        Cexpr = ca.jtimes(Bexpr, x, w)
        self.f = ca.Function("f", [x, ps], [f])
        self.J = ca.Function("J", [x, ps], [J])
        self.fp = ca.Function("fp", [x, ps], [fp])
        self.Bf = ca.Function("B", [x, ps, u, v], [Bexpr])
        self.Cf = ca.Function("C", [x, ps, u, v, w], [Cexpr])
        X = ca.SX.sym("X", n + n * n + n)
        xs = X[:n]
        Phi = ca.reshape(X[n:n + n * n], n, n)
        Pp = X[n + n * n:]
        fx = ca.substitute(f, x, xs)
        Jx = ca.substitute(J, x, xs)
        fpx = ca.substitute(fp, x, xs)
        self.var = ca.Function("var", [X, ps], [ca.vertcat(fx, ca.reshape(Jx @ Phi, n * n, 1),
                                                           Jx @ Pp + fpx)])

    # ------------------------------------------------------------------ equilibria
    def fn(self, x, p):
        return np.asarray(self.f(x, p)).ravel()

    def jac(self, x, p):
        return np.asarray(self.J(x, p))

    def equilibrium(self, x, p):
        x = np.array(x, float)
        for _ in range(50):
            dx = np.linalg.solve(self.jac(x, p), -self.fn(x, p))
            x += dx
            if np.linalg.norm(dx) < 1e-14 * (1 + np.linalg.norm(x)):
                break
        return x

    def B(self, x, p, a, b):
        def r(u, v):
            return np.asarray(self.Bf(x, p, u, v)).ravel()
        return (r(a.real, b.real) - r(a.imag, b.imag)) + 1j * (r(a.real, b.imag) +
                                                               r(a.imag, b.real))

    def C(self, x, p, a, b, c):
        def r(u, v, w):
            return np.asarray(self.Cf(x, p, u, v, w)).ravel()
        out = 0j
        for ca_, sa in ((a.real, 1), (a.imag, 1j)):
            for cb, sb in ((b.real, 1), (b.imag, 1j)):
                for cc, sc in ((c.real, 1), (c.imag, 1j)):
                    out = out + sa * sb * sc * r(ca_, cb, cc)
        return out

    def hopf(self, x, p):
        """Refine a Hopf point (x, p, omega) by Newton on F = 0, det-free condition
        (A - i omega) q = 0 with a fixed normalisation; returns x, p, omega, l1, q.
        """
        A = self.jac(x, p)
        lam, V = np.linalg.eig(A)
        j = int(np.argmin(np.abs(lam.real) + (np.abs(lam.imag) < 1e-9) * 1e9))
        om, q = abs(lam[j].imag), V[:, j] if lam[j].imag > 0 else V[:, j].conj()
        n = self.n
        c = q.conj() / np.vdot(q, q)

        def res(z):
            xx, pp, oo = z[:n], z[n], z[n + 1]
            qq = z[n + 2:2 * n + 2] + 1j * z[2 * n + 2:]
            r1 = self.fn(xx, pp)
            r2 = self.jac(xx, pp) @ qq - 1j * oo * qq
            r3 = c @ qq - 1
            return np.concatenate([r1, r2.real, r2.imag, [r3.real, r3.imag]])

        z = np.concatenate([x, [p, om], q.real, q.imag])
        for _ in range(40):
            r = res(z)
            Jn = np.empty((len(r), len(z)))
            h = 1e-7
            for i in range(len(z)):
                e = np.zeros_like(z)
                e[i] = h * max(1.0, abs(z[i]))
                Jn[:, i] = (res(z + e) - res(z - e)) / (2 * e[i])
            dz = np.linalg.lstsq(Jn, -r, rcond=None)[0]
            z += dz
            if np.linalg.norm(dz) < 1e-14 * (1 + np.linalg.norm(z)):
                break
        x, p, om = z[:n], z[n], z[n + 1]
        return x, p, om, self.l1(x, p, om)

    def l1(self, x, p, om):
        """Kuznetsov (3.20): first Lyapunov coefficient with <q,q> = <p,q> = 1."""
        A = self.jac(x, p)
        lam, V = np.linalg.eig(A)
        j = int(np.argmin(np.abs(lam - 1j * om)))
        q = V[:, j] / np.linalg.norm(V[:, j])
        lamT, W = np.linalg.eig(A.T)
        k = int(np.argmin(np.abs(lamT + 1j * om)))
        pv = W[:, k]
        pv = pv / np.conj(np.vdot(pv, q))        # <p, q> = conj(p) . q = 1
        qb = q.conj()
        n = self.n
        a = np.linalg.solve(A, self.B(x, p, q, qb))
        b = np.linalg.solve(2j * om * np.eye(n) - A, self.B(x, p, q, q))
        val = (np.vdot(pv, self.C(x, p, q, q, qb)) - 2 * np.vdot(pv, self.B(x, p, q, a))
               + np.vdot(pv, self.B(x, p, qb, b)))
        return float(val.real / (2 * om))

    # ------------------------------------------------------------------ shooting
    method = "DOP853"

    def _cvodes(self):
        if getattr(self, "_G", None) is None:
            n = self.n
            X, T, ps = ca.SX.sym("X", n), ca.SX.sym("T"), ca.SX.sym("ps")
            ode = T * ca.substitute(self.f(X, ps), X, X)
            intg = ca.integrator("I", "cvodes", {"x": X, "p": ca.vertcat(T, ps), "ode": ode},
                                 0.0, 1.0, {"abstol": ATOL, "reltol": RTOL,
                                            "max_num_steps": 200000})
            x0, pm = ca.MX.sym("x0", n), ca.MX.sym("pm", 2)
            xf = intg(x0=x0, p=pm)["xf"]
            self._G = ca.Function("G", [x0, pm], [xf, ca.jacobian(xf, x0),
                                                  ca.jacobian(xf, pm)])
        return self._G

    def flow(self, x0, T, p, var=True):
        """phi_T(x0) (and the monodromy M and d phi / d p) by DOP853 at rtol = atol =
        1e-12, or by CVODES at the same tolerances when ``method`` is 'cvodes' (the fast
        scan; every located event is refined again with DOP853).
        """
        n = self.n
        if self.method == "cvodes":
            xf, Jx, Jp = self._cvodes()(x0, [T, p])
            xf = np.asarray(xf).ravel()
            if not var:
                return xf
            return xf, np.asarray(Jx), np.asarray(Jp)[:, 1]
        if var:
            X0 = np.concatenate([x0, np.eye(n).ravel(order="F"), np.zeros(n)])
            fun = lambda t, X: np.asarray(self.var(X, p)).ravel()  # noqa: E731
        else:
            X0 = np.asarray(x0, float)
            fun = lambda t, X: self.fn(X, p)  # noqa: E731
        s = solve_ivp(fun, (0, T), X0, method="DOP853", rtol=RTOL, atol=ATOL)
        X = s.y[:, -1]
        if not var:
            return X
        return X[:n], X[n:n + n * n].reshape((n, n), order="F"), X[n + n * n:]


class Family:
    """Pseudo-arclength shooting continuation of cycles, unknowns z = (x0, T, p).

    Equations: phi_T(x0; p) - x0 = 0, f_j(x0; p) = 0 (x0 at an extremum of state j)
    and the arclength condition.
    """

    def __init__(self, F: Field, j: int = 0):
        self.F, self.j = F, j

    def residual_jac(self, z):
        F, n, j = self.F, self.F.n, self.j
        x0, T, p = z[:n], z[n], z[n + 1]
        xT, M, Pp = F.flow(x0, T, p)
        r = np.concatenate([xT - x0, [F.fn(x0, p)[j]]])
        Jz = np.zeros((n + 1, n + 2))
        Jz[:n, :n] = M - np.eye(n)
        Jz[:n, n] = F.fn(xT, p)
        Jz[:n, n + 1] = Pp
        Jz[n, :n] = F.jac(x0, p)[j]
        Jz[n, n + 1] = np.asarray(F.fp(x0, p)).ravel()[j]
        return r, Jz, M

    @staticmethod
    def tangent(Jz, t_prev):
        _u, _s, vt = np.linalg.svd(Jz)
        t = vt[-1]
        return t if t @ t_prev >= 0 else -t

    def correct(self, z, zp=None, tp=None, ds=0.0, tol=1e-11, maxit=30):
        """Newton; with zp, tp: on the arclength plane (z - zp) . tp = ds."""
        self.iters = 0
        for _ in range(maxit):
            self.iters += 1
            r, Jz, M = self.residual_jac(z)
            if zp is not None:
                r = np.concatenate([r, [(z - zp) @ tp - ds]])
                Jz = np.vstack([Jz, tp])
                dz = np.linalg.solve(Jz, -r)
            else:                       # p fixed: drop the p column
                dz = np.zeros_like(z)
                dz[:-1] = np.linalg.solve(Jz[:, :-1], -r)
            z = z + dz
            if np.linalg.norm(dz) < tol * (1 + np.linalg.norm(z)):
                r, Jz, M = self.residual_jac(z)
                return z, Jz, M
        raise RuntimeError("shooting Newton did not converge")

    def start_from_hopf(self, xe, p, om, q, eps):
        """First orbit near a Hopf point: xe + 2 eps Re(q e^{i th}) with state j maximal."""
        n, j = self.F.n, self.j
        qq = q * np.exp(-1j * np.angle(q[j]))
        x0 = xe + 2 * eps * qq.real
        z = np.concatenate([x0, [2 * np.pi / om, p]])
        # fix the amplitude x0[j] instead of p for the first solve
        for _ in range(30):
            r, Jz, M = self.residual_jac(z)
            A = np.vstack([Jz, np.eye(n + 2)[j]])
            rr = np.concatenate([r, [z[j] - x0[j]]])
            dz = np.linalg.solve(A, -rr)
            z = z + dz
            if np.linalg.norm(dz) < 1e-11 * (1 + np.linalg.norm(z)):
                break
        r, Jz, M = self.residual_jac(z)
        return z, Jz, M


def nontrivial(M):
    mu = np.linalg.eigvals(M)
    k = int(np.argmin(np.abs(mu - 1)))
    return np.delete(mu, k)


def tests(M, t):
    mu = nontrivial(M)
    tl = t[-1]
    pd = float(np.real(np.prod(mu + 1)))
    ns = 1.0
    for a in range(len(mu)):
        for b in range(a + 1, len(mu)):
            ns *= (mu[a] * mu[b] - 1)
    bpc = float(np.real(np.prod(mu - 1)))
    return {"LPC": tl, "PD": pd, "NS": float(np.real(ns)), "BPC": bpc}


def locate(fam, z0, t0, h, kind):
    n = fam.F.n

    def g(sig):
        z, J, M = fam.correct(z0 + sig * t0, z0, t0, sig)
        t = Family.tangent(J, t0)
        return tests(M, t)[kind]

    try:
        s = brentq(g, 0.0, h, xtol=1e-13, rtol=1e-15)
    except ValueError:
        return None
    z, J, M = fam.correct(z0 + s * t0, z0, t0, s)
    return {"kind": kind, "value": float(z[n + 1]), "period": float(z[n]),
            "multipliers": nontrivial(M), "z": z}


# ------------------------------------------------------------------ per model
def hopf_family(name, x_near, p_near, bounds, j=0, eps=1e-3, ds=0.05, direction=1,
                tmax=None, mumax=1e7, params=None, max_steps=400):
    F = Field(name, params)
    F.method = METHOD
    xe = F.equilibrium(np.array(x_near, float), p_near)
    x, p, om, l1 = F.hopf(xe, p_near)
    print(f"{name}: HB at {F.par} = {p:.16g}, omega = {om:.15g}, l1 = {l1:.12g} "
          f"({'supercritical' if l1 < 0 else 'subcritical'})")
    A = F.jac(x, p)
    lam, V = np.linalg.eig(A)
    k = int(np.argmin(np.abs(lam - 1j * om)))
    fam = Family(F, j)
    z, Jz, M = fam.start_from_hopf(x, p, om, V[:, k], eps)
    print(f"  first orbit {F.par} = {z[-1]:.10g} (offset {z[-1] - p:+.3e}: cycles on the "
          f"{'upper' if z[-1] > p else 'lower'} side), max|mu| = "
          f"{np.abs(nontrivial(M)).max():.6g}")
    # orient the scan away from the Hopf point: growing amplitude
    _u, _s, vt = np.linalg.svd(Jz)
    t = vt[-1]
    if (z[:F.n] - x) @ t[:F.n] < 0:
        t = -t
    ev, rows, end, last = _scan_from(fam, z, Jz, M, t, bounds, ds, tmax, mumax, max_steps)
    print(f"  family ends: {end}; {len(rows)} orbits, {F.par} in "
          f"[{min(r[0] for r in rows):.8g}, {max(r[0] for r in rows):.8g}], "
          f"period up to {max(r[1] for r in rows):.6g}")
    return {"hopf": (p, om, l1), "first_side": z[-1] - p, "events": ev, "rows": rows,
            "end": end, "last": last, "fam": fam}


def _scan_from(fam, z, Jz, M, t, bounds, ds, tmax, mumax, max_steps, ds_max=None):
    n = fam.F.n
    ds_max = ds_max or 10 * ds
    events, rows = [], [(z[n + 1], z[n], float(np.abs(nontrivial(M)).max()))]
    xe = fam.F.equilibrium(z[:n], z[n + 1])
    amax = float(np.linalg.norm(z[:n] - xe))
    T0 = tests(M, t)
    prev = (z, t, T0, M)
    end = "max_steps"
    h = ds
    steps = 0
    while steps < max_steps:
        z0, t0, T0, _M0 = prev
        try:
            z1, J1, M1 = fam.correct(z0 + h * t0, z0, t0, h, maxit=8)
        except (RuntimeError, np.linalg.LinAlgError, ValueError):
            h /= 2
            if h < 1e-7:
                end = "step_failed"
                break
            continue
        if np.linalg.norm(z1 - z0) > 2 * abs(h) or z1[n] <= 0  \
                or np.dot(Family.tangent(J1, t0), t0) < 0.9:
            h /= 2
            if h < 1e-7:
                end = "step_failed"
                break
            continue
        steps += 1
        t1 = Family.tangent(J1, t0)
        T1 = tests(M1, t1)
        for kind in ("LPC", "PD", "NS", "BPC"):
            if T0[kind] != 0 and np.sign(T1[kind]) != np.sign(T0[kind]):
                ev = locate(fam, z0, t0, h, kind)
                if ev is not None and fam.F.method != "DOP853":
                    fam.F.method, keep = "DOP853", fam.F.method
                    try:
                        ev = locate(fam, z0, t0, h, kind) or ev
                        ev["integrator"] = "DOP853"
                    except (RuntimeError, np.linalg.LinAlgError, ValueError):
                        ev["integrator"] = "cvodes (DOP853 refinement failed)"
                    finally:
                        fam.F.method = keep
                if ev is not None:
                    events.append(ev)
                    print(f"  {kind} at {fam.F.par} = {ev['value']:.15g}, T = "
                          f"{ev['period']:.12g}, mu = {np.round(ev['multipliers'], 6)}")
        prev = (z1, t1, T1, M1)
        p1 = z1[n + 1]
        mx = float(np.abs(nontrivial(M1)).max())
        rows.append((p1, z1[n], mx))
        if not bounds[0] <= p1 <= bounds[1]:
            end = f"bound ({fam.F.par} = {p1:.6g})"
            break
        if tmax is not None and z1[n] > tmax:
            end = f"period {z1[n]:.6g} > {tmax} at {fam.F.par} = {p1:.10g}"
            break
        if mx > mumax:
            end = f"multiplier {mx:.3g} at {fam.F.par} = {p1:.10g}, T = {z1[n]:.6g}"
            break
        xe = fam.F.equilibrium(xe, p1)
        amp = float(np.linalg.norm(z1[:n] - xe))
        amax = max(amax, amp)
        if amp < 0.05 * amax:
            end = (f"amplitude collapsed at {fam.F.par} = {p1:.10g} (|x0 - xe| = {amp:.3g}: "
                   "another Hopf point)")
            break
        if fam.iters <= 3:
            h = min(h * 1.5, ds_max)
        elif fam.iters >= 6:
            h = h / 1.5
        if steps % 10 == 0:
            print(f"    step {steps}: {fam.F.par} = {p1:.10g}, T = {z1[n]:.8g}, h = {h:.3g}, "
                  f"max|mu| = {mx:.4g}", flush=True)
    lpcs = [e["value"] for e in events if e["kind"] == "LPC"]
    events = [e for e in events if not (e["kind"] == "BPC" and any(
        abs(e["value"] - v) < 1e-5 * (1 + abs(v)) for v in lpcs))]
    events = [e for e in events if not (e["kind"] == "NS" and
                                        np.max(np.abs(np.imag(e["multipliers"]))) < 1e-8)]
    return events, rows, end, prev


def doubled_family(parent, ev, bounds, ds=0.05, tmax=None, mumax=1e7, max_steps=400,
                   kick=1e-3):
    """The period-doubled family at a PD point ev of the family ``parent``."""
    fam = parent["fam"]
    F, n = fam.F, fam.F.n
    z = ev["z"]
    x0, T, p = z[:n], z[n], z[n + 1]
    _xT, M, _ = F.flow(x0, T, p)
    mu, V = np.linalg.eig(M)
    k = int(np.argmin(np.abs(mu + 1)))
    v = np.real(V[:, k])
    z2 = np.concatenate([x0 + kick * v, [2 * T, p]])
    # fix x0 + kick v along v (amplitude of the doubling) for the first solve
    for _ in range(40):
        r, Jz, M2 = fam.residual_jac(z2)
        row = np.concatenate([v, [0, 0]])
        A = np.vstack([Jz, row])
        rr = np.concatenate([r, [v @ (z2[:n] - x0) - kick]])
        dz = np.linalg.lstsq(A, -rr, rcond=None)[0]
        z2 = z2 + dz
        if np.linalg.norm(dz) < 1e-11 * (1 + np.linalg.norm(z2)):
            break
    r, Jz, M2 = fam.residual_jac(z2)
    _u, _s, vt = np.linalg.svd(Jz)
    t = vt[-1]
    if (z2[:n] - x0) @ t[:n] < 0:
        t = -t
    print(f"  doubled family from PD at {F.par} = {p:.12g}: first orbit {F.par} = "
          f"{z2[-1]:.12g}, T = {z2[n]:.10g}")
    ev2, rows, end, last = _scan_from(fam, z2, Jz, M2, t, bounds, ds, tmax, mumax, max_steps)
    print(f"  doubled family ends: {end}")
    return {"events": ev2, "rows": rows, "end": end}


MODELS = {}


def model(fn):
    MODELS[fn.__name__] = fn
    return fn


@model
def bautin():
    return [hopf_family("bautin", [0, 0], 0.0, (-0.5, 0.5), ds=0.05)]


@model
def brusselator():
    return [hopf_family("brusselator", [1.5, 1.0], 3.25, (1.5, 4.5), ds=0.1)]


@model
def bogdanov_takens():
    return [hopf_family("bogdanov_takens", [0, 0], 0.0, (-0.5, 0.5), ds=0.05, tmax=80,
                        mumax=1e9)]


@model
def lorenz():
    x = np.sqrt(8 / 3 * (24.7 - 1))
    return [hopf_family("lorenz", [x, x, 23.7], 24.7368, (0.0, 30.0), ds=0.3, tmax=40,
                        mumax=1e9)]


@model
def pp2():
    F = Field("pp2")
    xe = F.equilibrium([1 / 3, 0.36], 0.6716)
    x, p, om, l1 = F.hopf(xe, 0.6716)
    print(f"pp2: HB at p1 = {p:.16g}, omega = {om:.15g}, l1 = {l1:.12g}")
    return []


@model
def ab():
    k = 2 / 9
    out = []
    for u2, pn in (((11 - np.sqrt(31)) / 4, 0.1111535), ((11 + np.sqrt(31)) / 4, 0.1838346)):
        out.append(hopf_family("ab", [k * u2, u2], pn, (0.0, 0.25), j=1, ds=0.05, tmax=150,
                               mumax=1e9))
    return out


@model
def ab_hb2():
    """The upper Hopf point's family of ab only."""
    k, u2 = 2 / 9, (11 + np.sqrt(31)) / 4
    return [hopf_family("ab", [k * u2, u2], 0.1838346, (0.0, 0.25), j=1, ds=0.05,
                        tmax=150, mumax=1e9)]


@model
def selkov():
    b = np.sqrt(0.12)
    return [hopf_family("selkov", [b, b / (0.08 + b * b)], b, (0.2, 1.2), ds=0.05)]


@model
def fitzhugh_nagumo():
    v = -np.sqrt(1 - 0.064)
    return [hopf_family("fitzhugh_nagumo", [v, (v + 0.7) / 0.8], 0.33128, (0.0, 2.0),
                        ds=0.05)]


@model
def van_der_pol():
    return [hopf_family("van_der_pol", [1.0, 1 - 1 / 3], -1.0, (-1.5, 1.5), ds=0.05,
                        max_steps=800)]


@model
def rossler():
    a = 0.125
    y = (-4 + np.sqrt(16 - 8 * a)) / (2 * a)
    fam = hopf_family("rossler", [-a * y, y, -y], a, (0.05, 0.4), j=0, ds=0.1)
    out = [fam]
    for ev in fam["events"]:
        if ev["kind"] == "PD":
            d = doubled_family(fam, ev, (0.05, 0.4), ds=0.1)
            out.append({"hopf": None, "end": d["end"], "events": d["events"]})
    return out


@model
def lengyel_epstein():
    return [hopf_family("lengyel_epstein", [2.0, 5.0], 3.5, (2.0, 5.0), ds=0.05)]


@model
def rosenzweig_macarthur():
    return [hopf_family("rosenzweig_macarthur", [1.0, 4 / 3], 3.0, (0.5, 6.0), ds=0.05)]


@model
def genesio_tesi():
    fam = hopf_family("genesio_tesi", [0.0, 0.0, 0.0], 1 / 1.1, (0.5, 1.2), j=0, ds=0.05)
    out = [fam]
    for ev in fam["events"]:
        if ev["kind"] == "PD":
            d = doubled_family(fam, ev, (0.5, 1.2), ds=0.05)
            out.append({"hopf": None, "end": d["end"], "events": d["events"]})
    return out


@model
def morris_lecar():
    return [hopf_family("morris_lecar", [-25.27, 0.1397], 93.8576, (60.0, 250.0), ds=0.5,
                        max_steps=1500)]


@model
def langford():
    return [hopf_family("langford", [0.0, 0.0, 0.7], 0.7 ** 3 / 3 - 0.95 * 0.7,
                        (-1.0, 2.5), j=0, ds=0.05)]


@model
def morris_lecar_snic():
    return [hopf_family("morris_lecar_snic", [8.34, 0.4], 97.788, (-20.0, 150.0), ds=0.5,
                        max_steps=60)]


@model
def steinmetz_larter():
    a = (0.7125 - 0.5) / 0.1175
    return [hopf_family("steinmetz_larter", [a, 0.1 * 54.33697104 * 0.851063829787234 / (
        0.1 * a) * 10 / 10, 0.01524586, 0.17761127], 0.7125, (0.6, 2.0), j=0, ds=0.05,
        max_steps=200)]


@model
def catalytic_oscillator():
    F = Field("catalytic_oscillator")
    for xg, pg in (([0.0164, 0.524, 0.328], 1.05156), ([0.0779, 0.233, 0.492], 1.04099)):
        xe = F.equilibrium(np.array(xg), pg)
        x, p, om, l1 = F.hopf(xe, pg)
        print(f"catalytic_oscillator: HB at q2 = {p:.16g}, omega = {om:.15g}, "
              f"l1 = {l1:.12g}")
    return []


@model
def coupled_brusselators():
    F = Field("coupled_brusselators")
    for xg, pg in (([1.5, 3.25 / 1.5, 1.5, 3.25 / 1.5], 3.25),
                   ([1.7652, 2.11527, 1.2348, 2.69872], 3.56862)):
        xe = F.equilibrium(np.array(xg), pg)
        x, p, om, l1 = F.hopf(xe, pg)
        print(f"coupled_brusselators: HB at b = {p:.16g}, omega = {om:.15g}, "
              f"l1 = {l1:.12g}, x = {x}")
    return []


@model
def repressilator():
    x = 0.25 ** 0.1
    return [hopf_family("repressilator", [x, x, x], x * 1.25, (0.5, 5.0), j=0, ds=0.1)]


@model
def reaction_wheel():
    return [hopf_family("reaction_wheel", [0.0, 0.0, 0.0], 1.0, (0.6, 3.0), j=0, ds=0.05)]


@model
def lorenz84():
    def yz(x):
        d = (x - 1) ** 2 + 16 * x * x
        return -0.5 * (x - 1) / d, -2 * x / d
    y, z = yz(1.015)
    return [hopf_family("lorenz84", [1.015, y, z], 1.0758, (0.0, 2.5), j=0, ds=0.05)]


@model
def bazykin():
    out = []
    for x, a in (([1.88, 1.44], 0.2398), ([3.2, 2.2], 0.42698)):
        out.append(hopf_family("bazykin", x, a, (0.0, 0.6), j=0, ds=0.01, tmax=300,
                               mumax=1e9, max_steps=600))
    return out


@model
def chua():
    xe = np.sqrt(8 / 3)
    a = (-3 + np.sqrt(261)) / 2
    fam = hopf_family("chua", [xe, 0.0, -xe], a, (6.0, 9.0), j=0, ds=0.05)
    out = [fam]
    for ev in fam["events"]:
        if ev["kind"] == "PD":
            d = doubled_family(fam, ev, (6.0, 9.0), ds=0.05)
            out.append({"hopf": None, "end": d["end"], "events": d["events"]})
    return out


def orbit_family(name, x_start, p, bounds, j=0, ds=0.05, direction=-1, t_settle=300.0,
                 max_steps=400, tmax=None, mumax=1e9):
    """The family of a stable cycle found by simulation (no Hopf point needed): integrate
    from ``x_start`` at ``p`` for ``t_settle``, take the last maximum of state j as x0
    and the time between the last two as T, correct by shooting and scan in ``direction``
    of the parameter."""
    F = Field(name)
    F.method = METHOD
    s = solve_ivp(lambda t, x: F.fn(x, p), (0, t_settle), np.asarray(x_start, float),
                  method="LSODA", rtol=1e-10, atol=1e-10, dense_output=True)
    tt = np.linspace(0.5 * t_settle, t_settle, 200001)
    xx = s.sol(tt)[j]
    peaks = np.flatnonzero((xx[1:-1] > xx[:-2]) & (xx[1:-1] >= xx[2:])) + 1
    t1, t2 = tt[peaks[-2]], tt[peaks[-1]]
    fam = Family(F, j)
    z = np.concatenate([s.sol(t2), [t2 - t1, p]])
    z, Jz, M = fam.correct(z)
    _u, _s, vt = np.linalg.svd(Jz)
    t = vt[-1] if vt[-1][-1] * direction > 0 else -vt[-1]
    print(f"{name}: orbit at {F.par} = {p}: T = {z[F.n]:.10g}, max|mu| = "
          f"{np.abs(nontrivial(M)).max():.6g}")
    ev, rows, end, last = _scan_from(fam, z, Jz, M, t, bounds, ds, tmax, mumax, max_steps)
    print(f"  family ends: {end}; {len(rows)} orbits")
    return {"hopf": None, "events": ev, "rows": rows, "end": end, "last": last, "fam": fam}


@model
def hodgkin_huxley():
    """The spiking orbit at I = 10 followed down through its folds and period doublings
    towards HB1, and the doubled family at each PD."""
    fam = orbit_family("hodgkin_huxley", [-60.0, 0.1, 0.4, 0.4], 10.0, (0.0, 200.0),
                       ds=0.05, direction=-1, max_steps=300, tmax=60)
    out = [fam]
    for ev in fam["events"]:
        if ev["kind"] == "PD":
            d = doubled_family(fam, ev, (0.0, 200.0), ds=0.02, max_steps=300, tmax=120)
            out.append({"hopf": None, "end": d["end"], "events": d["events"]})
    return out

@model
def wilson_cowan():
    return [hopf_family("wilson_cowan", [0.2202274010842666, 0.47193273754578696],
                        0.8752127496803253, (-1.5, 4.5), j=0, ds=0.02, tmax=60,
                        mumax=1e12, max_steps=800)]


@model
def goodwin():
    s = 2 ** (1 / 12)
    return [hopf_family("goodwin", [0.25 * s, 0.5 * s, s], 3 * 0.125 * s, (0.1, 2.0), j=0,
                        ds=0.05)]


@model
def schnakenberg():
    out = []
    for b in (0.10914884844, 0.77888506629):
        u = 0.1 + b
        out.append(hopf_family("schnakenberg", [u, b / u ** 2], b, (0.05, 1.2), j=0,
                               ds=0.02, tmax=200, mumax=1e9, max_steps=600))
    return out


@model
def holling_tanner():
    x = (-0.1 + (0.01 + 0.4) ** 0.5) / 2
    return [hopf_family("holling_tanner", [x, x], 0.2625157, (0.05, 1.0), j=0, ds=0.02,
                        tmax=400, mumax=1e9, max_steps=600)]


@model
def brusselator_1e4():
    return [hopf_family("brusselator_1e4", [1.5e4, 1e4], 3.25, (1.5, 4.5), ds=0.1)]


@model
def brusselator_micro():
    return [hopf_family("brusselator_micro", [1.5e-6, 1e-6], 3.25, (1.5, 4.5), ds=0.1)]


@model
def abc():
    """The four Hopf points (Newton from AUTO's 6-digit labels; no families: the cycles'
    folds are AUTO-07p's)."""
    F = Field("abc")
    for d in (0.204185, 0.229839, 0.259958, 0.346208):
        x = np.zeros(3)
        for dd in np.linspace(0.0, d, 400)[1:]:      # follow the equilibrium from 0
            x = F.equilibrium(x, dd)
        x, p, om, l1 = F.hopf(x, d)
        print(f"abc: HB at D = {p:.16g}, omega = {om:.15g}, l1 = {l1:.12g} "
              f"({'supercritical' if l1 < 0 else 'subcritical'})")
    return []


@model
def chen():
    c = 20.070387644925646
    x = np.sqrt(3 * (2 * c - 35))
    return [hopf_family("chen", [x, x, 2 * c - 35], c, (10.0, 25.0), j=0, ds=0.1, tmax=40,
                        mumax=1e9)]


@model
def abc_cycles():
    """The two cycle families of abc by shooting, from HB1 and from HB2 (their folds)."""
    F = Field("abc")
    out = []
    for d in (0.2041845357006137, 0.2298390376484667):
        x = np.zeros(3)
        for dd in np.linspace(0.0, d, 400)[1:]:
            x = F.equilibrium(x, dd)
        out.append(hopf_family("abc", x, d, (0.0, 0.4), j=0, ds=0.02, tmax=100,
                               mumax=1e9, max_steps=600))
    return out


def summary(out):
    res = []
    for fam in out:
        res.append({"hopf": fam["hopf"], "end": fam["end"],
                    "events": [{k: (v if k != "multipliers" else
                                    [[float(m.real), float(m.imag)] for m in v])
                                for k, v in e.items() if k != "z"} for e in fam["events"]]})
    return res


if __name__ == "__main__":
    names = sys.argv[1:] or list(MODELS)
    allres = {}
    for nm in names:
        print(f"=== {nm}")
        allres[nm] = summary(MODELS[nm]())
    print(json.dumps(allres, indent=1, default=float))
