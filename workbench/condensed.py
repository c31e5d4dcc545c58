"""Compiled (numba) linear algebra of the condensed collocation system.

The Newton matrix of the bordered collocation system (:mod:`workbench.collocation`) is
condensed interval by interval, dXc_i = aa_i + B_i dX_i0 + Gam_i dG with
B_i = -Cc_i^-1 C0_i and Gam_i = -Cc_i^-1 [g_T g_lambda], which leaves the cyclic system

    y_{i+1} - Phi_i y_i - Psi_i g = c_i            i = 0..N-1,   y_N = y_0
    sum_i P_i y_i + P_g g = c_b                    (phase and border rows)

in y_i = dX_{i,0} and g = (dT, dlambda) (Doedel, Keller & Kernevez 1991; AUTO).  It is
solved by eliminating y_1, ..., y_{N-1} in turn: the relation A y_0 + B y_i + C g = r
carried from the previous intervals and the equation of interval i are stacked (2n
rows) and y_i is eliminated by Gaussian elimination with partial pivoting over those 2n
rows, which leaves n pivot rows (kept for the back-substitution) and the relation for
y_{i+1}; the phase and border rows lose their y_i term through the pivot rows.  This is
the alternate-row elimination of almost block diagonal solvers (Diaz, Fairweather &
Keast 1983) closed cyclically, O(N n^3), with no fill from the full rows; the
(n + 2)-square system in (y_0, g) that remains is solved by LU.  Plain transition
products Phi_{N-1}...Phi_0 never appear, so unstable orbits do not lose accuracy.

``factor`` builds the factorisation from the interval Jacobian blocks, ``solve`` applies
it to one right-hand side; a numpy/SuperLU implementation of the same algebra is the
fallback (and the test reference) in :class:`workbench.collocation.Linearisation`.
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit
    AVAILABLE = True
except ImportError:  # pragma: no cover - numba is a dependency; this is the fallback
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]  # the fallback of the import
        """Return the function itself (no compilation)."""
        return (lambda f: f) if not args or not callable(args[0]) else args[0]


def _compiled(f):
    """Compile ``f`` with ``njit(cache=True)``, or without the cache where none is possible.

    The machine code is kept on disk (``__pycache__`` next to this file, else numba's
    user-wide cache or ``NUMBA_CACHE_DIR``), so only the first run ever compiles (about
    1 s); later runs load it (about 0.1 s).  Where no cache location is writable (a
    read-only install without a home directory) numba refuses ``cache=True`` with a
    RuntimeError: the kernel is then compiled in each process.
    """
    try:
        return njit(cache=True)(f)
    except RuntimeError:
        return njit(f)


@_compiled
def _eliminate(A, piv, rows, cols):
    """Eliminate the first ``cols`` columns of A in place, with partial pivoting.

    The pivots are sought over the first ``rows`` rows and the whole rows are carried
    along (swaps in ``piv``, multipliers stored below the diagonal): the LU of a square A
    with rows = cols = m, or the elimination of a panel with more rows than pivots.
    """
    w = A.shape[1]
    for k in range(cols):
        p = k
        big = abs(A[k, k])
        for r in range(k + 1, rows):
            if abs(A[r, k]) > big:
                big, p = abs(A[r, k]), r
        piv[k] = p
        if p != k:
            for c in range(w):
                A[k, c], A[p, c] = A[p, c], A[k, c]
        if A[k, k] == 0.0:
            continue
        inv = 1.0 / A[k, k]
        for r in range(k + 1, rows):
            A[r, k] *= inv
            lrk = A[r, k]
            if lrk != 0.0:
                for c in range(k + 1, w):
                    A[r, c] -= lrk * A[k, c]


@_compiled
def _lu(A, piv):
    """In-place LU with partial pivoting of the square A; row swaps in piv."""
    _eliminate(A, piv, A.shape[0], A.shape[0])


@_compiled
def _lu_solve(A, piv, b):
    """Solve in place with the factors of :func:`_lu` (b: vector)."""
    m = A.shape[0]
    for k in range(m):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for r in range(m):
        s = b[r]
        for c in range(r):
            s -= A[r, c] * b[c]
        b[r] = s
    for r in range(m - 1, -1, -1):
        s = b[r]
        for c in range(r + 1, m):
            s -= A[r, c] * b[c]
        b[r] = s / A[r, r]


@_compiled
def interval_jacobians(A, f, fl, h, T, D):
    """Return the collocation Jacobian blocks J, JT and Jl.

    J_i = D (x) I - h_i T blockdiag(f_x) (interior nodes), JT = -h f and
    Jl = -h T f_lambda, from the point data A (N, d, n, n) = f_x and f, fl (N, d, n) =
    f, f_lambda at the collocation points.
    """
    N, d, n, _ = A.shape
    J = np.zeros((N, d * n, (d + 1) * n))
    JT = np.empty((N, d * n))
    Jl = np.empty((N, d * n))
    for i in range(N):
        hT = h[i] * T
        for k in range(d):
            for s in range(n):
                row = k * n + s
                for j in range(d + 1):
                    J[i, row, j * n + s] = D[k, j]
                for c in range(n):
                    J[i, row, (k + 1) * n + c] -= hT * A[i, k, s, c]
                JT[i, row] = -h[i] * f[i, k, s]
                Jl[i, row] = -hT * fl[i, k, s]
    return J, JT, Jl


@_compiled
def factor(J, JT, Jl, pc, a0, ac, aG, E):
    """Factorise the condensed system.

    J (N, dn, (d+1)n), JT, Jl, pc, ac (N, dn), a0 (N, n), aG (2,), E (d+1,) the end
    weights.  Returns the arrays that :func:`solve` needs, Phi (N, n, n), Psi and the
    monodromy matrix M = Phi_{N-1} ... Phi_0.
    """
    N, dn, m = J.shape
    n = m - dn
    d = dn // n
    LUc = np.empty((N, dn, dn))
    pivc = np.empty((N, dn), dtype=np.int64)
    BG = np.empty((N, dn, n + 2))
    Phi = np.empty((N, n, n))
    Psi = np.empty((N, n, 2))
    P = np.zeros((N, 2, n))
    Pg = np.zeros((2, 2))
    Pg[1, 0], Pg[1, 1] = aG[0], aG[1]
    wa = dn + n + 2
    aug = np.empty((dn, wa))             # [Cc | -C0 | -JT | -Jl], eliminated in place
    for i in range(N):
        for r in range(dn):
            for c in range(dn):
                aug[r, c] = J[i, r, n + c]
            for c in range(n):
                aug[r, dn + c] = -J[i, r, c]
            aug[r, dn + n] = -JT[i, r]
            aug[r, dn + n + 1] = -Jl[i, r]
        _eliminate(aug, pivc[i], dn, dn)     # LU of Cc, the right-hand sides carried along
        for r in range(dn - 1, -1, -1):  # back-substitution: BG = -Cc^-1 [C0 JT Jl]
            inv = 1.0 / aug[r, r]
            for c in range(n + 2):
                s = aug[r, dn + c]
                for q in range(r + 1, dn):
                    s -= aug[r, q] * BG[i, q, c]
                BG[i, r, c] = s * inv
        LUc[i] = aug[:, :dn]
        for r in range(n):
            for c in range(n + 2):
                s = 0.0
                for j in range(d):
                    s += E[j + 1] * BG[i, j * n + r, c]
                if c < n:
                    Phi[i, r, c] = s + (E[0] if r == c else 0.0)
                else:
                    Psi[i, r, c - n] = s
        for c in range(n + 2):
            sp = 0.0
            sb = 0.0
            for k in range(dn):
                sp += pc[i, k] * BG[i, k, c]
                sb += ac[i, k] * BG[i, k, c]
            if c < n:
                P[i, 0, c] = sp
                P[i, 1, c] = sb + a0[i, c]
            else:
                Pg[0, c - n] += sp
                Pg[1, c - n] += sb
    # cyclic elimination; columns of the stacked rows: y_i | y_0 | y_{i+1} | g
    w = 3 * n + 2
    S = np.zeros((N, 2 * n, w))          # per step: eliminated stack (pivot rows on top)
    pivs = np.zeros((N, n), dtype=np.int64)
    Wb = np.zeros((N, 2, n))             # border coefficients on y_i times U_i^-1
    A = -Phi[0].copy()
    B = np.eye(n)
    C = -Psi[0].copy()
    Q0 = P[0].copy()
    Qc = P[1].copy() if N > 1 else np.zeros((2, n))
    Qg = Pg.copy()
    for i in range(1, N):
        St = S[i]
        St[:n, :n] = B
        St[:n, n:2 * n] = A
        St[:n, 3 * n:] = C
        St[n:, :n] = -Phi[i]
        for r in range(n):
            St[n + r, 2 * n + r] = 1.0
        St[n:, 3 * n:] = -Psi[i]
        _eliminate(St, pivs[i], 2 * n, n)    # y_i eliminated over the 2n stacked rows
        A = St[n:, n:2 * n].copy()
        B = St[n:, 2 * n:3 * n].copy()
        C = St[n:, 3 * n:].copy()
        # border rows: W = Qc U^-1 (forward substitution with the upper factor U)
        for q in range(2):
            for c in range(n):
                s = Qc[q, c]
                for k in range(c):
                    s -= Wb[i, q, k] * St[k, c]
                Wb[i, q, c] = s / St[c, c]
        Qn = P[i + 1].copy() if i + 1 < N else np.zeros((2, n))
        for q in range(2):
            for c in range(n):
                s0 = 0.0
                s1 = 0.0
                for k in range(n):
                    s0 += Wb[i, q, k] * St[k, n + c]
                    s1 += Wb[i, q, k] * St[k, 2 * n + c]
                Q0[q, c] -= s0
                Qn[q, c] -= s1
            for c in range(2):
                s = 0.0
                for k in range(n):
                    s += Wb[i, q, k] * St[k, 3 * n + c]
                Qg[q, c] -= s
        Qc = Qn
    # y_N = y_0: fold the last relation's and border rows' y_N terms into y_0
    F = np.empty((n + 2, n + 2))
    F[:n, :n] = A + B
    F[:n, n:] = C
    F[n:, :n] = Q0 + Qc
    F[n:, n:] = Qg
    pivf = np.empty(n + 2, dtype=np.int64)
    _lu(F, pivf)
    M = np.eye(n)                        # monodromy matrix Phi_{N-1} ... Phi_0
    for i in range(N):
        M = Phi[i] @ M
    return LUc, pivc, BG, Phi, Psi, S, pivs, Wb, F, pivf, M


@_compiled
def solve(LUc, pivc, BG, S, pivs, Wb, F, pivf, pc, ac, E, b):
    """Solve the bordered collocation system for one right-hand side.

    b is ordered like the residual: collocation N d n, continuity N n, phase, border.
    """
    N, dn, _ = BG.shape
    n = BG.shape[2] - 2
    d = dn // n
    aa = np.empty((N, dn))
    c = np.empty((N, n))
    rb = np.empty(2)
    rb[0] = b[N * (d + 1) * n]
    rb[1] = b[N * (d + 1) * n + 1]
    for i in range(N):
        col = b[i * dn:(i + 1) * dn].copy()
        _lu_solve(LUc[i], pivc[i], col)
        aa[i] = col
        for m in range(n):
            s = b[N * dn + i * n + m]
            for j in range(d):
                s += E[j + 1] * col[j * n + m]
            c[i, m] = s
        for k in range(dn):
            rb[0] -= pc[i, k] * col[k]
            rb[1] -= ac[i, k] * col[k]
    # forward pass over the stacked right-hand sides
    rp = np.zeros((N, n))
    r = c[0].copy()
    st = np.empty(2 * n)
    for i in range(1, N):
        st[:n] = r
        st[n:] = c[i]
        for k in range(n):               # the row swaps (whole rows were swapped) ...
            p = pivs[i, k]
            if p != k:
                st[k], st[p] = st[p], st[k]
        for k in range(n):               # ... then the unit lower trapezoid
            for q in range(k + 1, 2 * n):
                st[q] -= S[i, q, k] * st[k]
        rp[i] = st[:n]
        r = st[n:].copy()
        for q in range(2):
            s = 0.0
            for k in range(n):
                s += Wb[i, q, k] * rp[i, k]
            rb[q] -= s
    x = np.empty(n + 2)
    x[:n] = r
    x[n:] = rb
    _lu_solve(F, pivf, x)
    y = np.empty((N + 1, n))
    y[0] = x[:n]
    y[N] = x[:n]
    g = x[n:]
    for i in range(N - 1, 0, -1):       # back-substitution through the pivot rows
        for k in range(n - 1, -1, -1):
            s = rp[i, k]
            for cc in range(k + 1, n):
                s -= S[i, k, cc] * y[i, cc]
            for cc in range(n):
                s -= S[i, k, n + cc] * y[0, cc] + S[i, k, 2 * n + cc] * y[i + 1, cc]
            for cc in range(2):
                s -= S[i, k, 3 * n + cc] * g[cc]
            y[i, k] = s / S[i, k, k]
    out = np.empty(b.size)
    for i in range(N):
        base = i * (d + 1) * n
        for k in range(n):
            out[base + k] = y[i, k]
        for k in range(dn):
            s = aa[i, k] + BG[i, k, n] * g[0] + BG[i, k, n + 1] * g[1]
            for cc in range(n):
                s += BG[i, k, cc] * y[i, cc]
            out[base + n + k] = s
    out[N * (d + 1) * n] = g[0]
    out[N * (d + 1) * n + 1] = g[1]
    return out
