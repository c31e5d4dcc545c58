"""Small CasADi helpers shared by the numerical modules."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    import scipy.sparse as sp


class FastFunction:
    """Evaluate a ``casadi.Function`` into preallocated numpy buffers.

    ``casadi.Function.buffer`` avoids creating DM objects on every call (about 10x less
    overhead than ``f(*args)`` plus conversions for a 400-unknown collocation system).
    Dense outputs come back as flat arrays (column-major), sparse ones as their
    non-zeros; :meth:`csc` rebuilds a scipy matrix with the cached sparsity.
    """

    #: the shape of an output a caller reshapes to (e.g. a dense Jacobian), if any
    shape: Any = None

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._buf, self._eval = fn.buffer()
        self._in = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._out = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self._in):
            # casadi's stub asks (i, buffer, size); the binding takes the memoryview alone
            self._buf.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))  # type: ignore[call-arg, arg-type]
        self._ccs = {}
        for i in range(fn.n_out()):
            s = fn.sparsity_out(i)
            colind, row = s.get_ccs()
            self._ccs[i] = (np.array(row), np.array(colind), (s.size1(), s.size2()))

    def __call__(self, *args) -> list[np.ndarray]:
        for dst, a in zip(self._in, args, strict=False):
            dst[:] = np.ravel(np.asarray(a, dtype=float), order="F")
        self._eval()
        return [o.copy() for o in self._out]

    def csc(self, i: int, data: np.ndarray) -> sp.csc_matrix:
        import scipy.sparse as sp  # on first use: an equilibrium run never loads it

        row, colind, shape = self._ccs[i]
        return sp.csc_matrix((data, row, colind), shape=shape)


def rk4_step(f: ca.Function, substeps: int = 1) -> ca.Function:
    """``step(x, u, p, h)``: ``substeps`` classical RK4 steps of x' = f(x, u, p) over h,
    with u and p held (the one integrator of the fixed-step simulations, the
    output-error fits and the OCP transcriptions)."""
    return _fixed_step(f, substeps, "rk4", lambda g, x, dt: rk4_stages(g, x, dt)[1])


def _fixed_step(f: ca.Function, substeps: int, name: str, advance) -> ca.Function:
    """``step(x, u, p, h)``: ``substeps`` steps ``advance(g, x, dt)`` of x' = g(x) =
    f(x, u, p) over h, with u and p held."""
    x, u, p = (ca.SX.sym(n, f.sparsity_in(i)) for i, n in enumerate("xup"))
    h = ca.SX.sym("h")
    xs, dt = x, h / substeps
    for _ in range(substeps):
        xs = advance(lambda z: f(z, u, p), xs, dt)
    return ca.Function(name, [x, u, p, h], [xs], ["x", "u", "p", "h"], ["xf"])


#: weights of the classical RK4 stages (times dt / 6): also the quadrature of a running
#: cost carried along, as the OCPs do
RK4_WEIGHTS = (1.0, 2.0, 2.0, 1.0)


def rk4_stages(f, x, dt):
    """One classical RK4 step of x' = f(x): the four stage points (x, x + dt/2 k1,
    x + dt/2 k2, x + dt k3) and the new state."""
    k1 = f(x)
    x2 = x + dt / 2 * k1
    k2 = f(x2)
    x3 = x + dt / 2 * k2
    k3 = f(x3)
    x4 = x + dt * k3
    k4 = f(x4)
    return (x, x2, x3, x4), x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


#: The 12-stage, 8th-order Dormand-Prince formula of DOP853 (the propagating method;
#: E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I*,
#: 2nd ed., Springer 1993, Sect. II.10, and the coefficients of their Fortran code
#: dop853.f, the same decimals as scipy's copy): row i of the Runge-Kutta matrix as
#: {j: a_ij} (zeros left out), stage i >= 1.
DOP853_A: tuple[dict[int, float], ...] = (
    {},
    {0: 5.26001519587677318785587544488e-2},
    {0: 1.97250569845378994544595329183e-2, 1: 5.91751709536136983633785987549e-2},
    {0: 2.95875854768068491816892993775e-2, 2: 8.87627564304205475450678981324e-2},
    {0: 2.41365134159266685502369798665e-1, 2: -8.84549479328286085344864962717e-1,
     3: 9.24834003261792003115737966543e-1},
    {0: 3.7037037037037037037037037037e-2, 3: 1.70828608729473871279604482173e-1,
     4: 1.25467687566822425016691814123e-1},
    {0: 3.7109375e-2, 3: 1.70252211019544039314978060272e-1,
     4: 6.02165389804559606850219397283e-2, 5: -1.7578125e-2},
    {0: 3.70920001185047927108779319836e-2, 3: 1.70383925712239993810214054705e-1,
     4: 1.07262030446373284651809199168e-1, 5: -1.53194377486244017527936158236e-2,
     6: 8.27378916381402288758473766002e-3},
    {0: 6.24110958716075717114429577812e-1, 3: -3.36089262944694129406857109825,
     4: -8.68219346841726006818189891453e-1, 5: 2.75920996994467083049415600797e1,
     6: 2.01540675504778934086186788979e1, 7: -4.34898841810699588477366255144e1},
    {0: 4.77662536438264365890433908527e-1, 3: -2.48811461997166764192642586468,
     4: -5.90290826836842996371446475743e-1, 5: 2.12300514481811942347288949897e1,
     6: 1.52792336328824235832596922938e1, 7: -3.32882109689848629194453265587e1,
     8: -2.03312017085086261358222928593e-2},
    {0: -9.3714243008598732571704021658e-1, 3: 5.18637242884406370830023853209,
     4: 1.09143734899672957818500254654, 5: -8.14978701074692612513997267357,
     6: -1.85200656599969598641566180701e1, 7: 2.27394870993505042818970056734e1,
     8: 2.49360555267965238987089396762, 9: -3.0467644718982195003823669022},
    {0: 2.27331014751653820792359768449, 3: -1.05344954667372501984066689879e1,
     4: -2.00087205822486249909675718444, 5: -1.79589318631187989172765950534e1,
     6: 2.79488845294199600508499808837e1, 7: -2.85899827713502369474065508674,
     8: -8.87285693353062954433549289258, 9: 1.23605671757943030647266201528e1,
     10: 6.43392746015763530355970484046e-1},
)
#: The weights b_j of the 8th-order solution (the 13th row of the extended tableau).
DOP853_B: dict[int, float] = {0: 5.42937341165687622380535766363e-2,
    5: 4.45031289275240888144113950566, 6: 1.89151789931450038304281599044,
    7: -5.8012039600105847814672114227, 8: 3.1116436695781989440891606237e-1,
    9: -1.52160949662516078556178806805e-1, 10: 2.01365400804030348374776537501e-1,
    11: 4.47106157277725905176885569043e-2}


def rk8_step(f: ca.Function, substeps: int = 1) -> ca.Function:
    """``step(x, u, p, h)`` like :func:`rk4_step` with the 12-stage, 8th-order
    Dormand-Prince formula (the propagating method of DOP853, Hairer, Norsett & Wanner,
    *Solving ODEs I*, Sect. II.10; :data:`DOP853_A`, :data:`DOP853_B`), used at a fixed
    step: no error estimate, so its accuracy is measured, not controlled."""

    def advance(g, xs, dt):
        K: list = [g(xs)]
        for row in DOP853_A[1:]:
            K.append(g(xs + dt * sum(a * K[j] for j, a in row.items())))
        return xs + dt * sum(b * K[j] for j, b in DOP853_B.items())

    return _fixed_step(f, substeps, "rk8", advance)
