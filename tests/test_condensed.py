"""The compiled condensed algebra against its numpy/SuperLU implementation and against
the block structure itself (an exact matrix-vector product of the collocation Jacobian)."""

import numpy as np
import pytest
from reference_systems import circle

from workbench import collocation as C
from workbench import condensed

pytestmark = pytest.mark.skipif(not condensed.AVAILABLE, reason="numba is not installed")


def _system_at(model, orbit, k=0):
    sysm = orbit.system
    z = np.concatenate([orbit.w, [orbit.parameters[k]]])
    h = np.diff(orbit.mesh)
    xref, fref = sysm.reference(orbit.w, orbit.parameters, h)
    return sysm, z, h, xref, fref


def _matvec(sysm, J, JT, Jl, pc, a, x):
    """The bordered collocation Jacobian times x, from its blocks (module notes of
    workbench.collocation)."""
    N, d, n = sysm.N, sysm.d, sysm.n
    X = x[:N * (d + 1) * n].reshape(N, d + 1, n)
    rr = np.einsum("ikm,im->ik", J, X.reshape(N, -1)) + JT * x[-2] + Jl * x[-1]
    cont = np.roll(X[:, 0, :], -1, axis=0) - np.einsum("j,ijn->in", sysm.gauss["E"], X)
    return np.concatenate([rr.ravel(), cont.ravel(), [np.sum(pc * X[:, 1:, :].reshape(N, -1)),
                                                       a @ x]])


@pytest.mark.parametrize("a_", [0.1, -0.6])      # fast and slow phases on the circle
def test_compiled_solve_matches_numpy_and_the_block_product(a_):
    m, ref = circle(a=a_)
    t = np.linspace(0, ref["T"], 200)
    o = C.solve_orbit(m, (t, np.c_[np.cos(2 * np.pi * t / ref["T"]),
                                   np.sin(2 * np.pi * t / ref["T"])], ref["T"]), {},
                      options=C.CollocationOptions(ntst=25, degree=4))
    assert o.success
    sysm, z, h, xref, fref = _system_at(m, o)
    rng = np.random.default_rng(3)
    a = np.zeros(z.size)
    a[-2:] = [0.3, 1.0]
    a[:-2] = 1e-2 * rng.standard_normal(z.size - 2)
    b = rng.standard_normal(z.size)
    sols = {}
    for compiled in (True, False):
        sysm.compiled = compiled
        try:
            lin = sysm.linearise(z, o.parameters, h, xref, fref, a, z, 0)
            sols[compiled] = (lin.solve(b), lin.monodromy())
        finally:
            sysm.compiled = condensed.AVAILABLE
    _, J, JT, Jl = sysm.blocks(z, o.parameters, h, 0)
    pc = sysm._phase_weights(h, fref)
    for x, _M in sols.values():
        r = _matvec(sysm, J, JT, Jl, pc, a, x) - b
        assert np.abs(r).max() < 1e-10 * np.abs(b).max() * max(1.0, np.abs(x).max())
    np.testing.assert_allclose(sols[True][0], sols[False][0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sols[True][1], sols[False][1], rtol=1e-12, atol=1e-12)
    mu = np.linalg.eigvals(sols[True][1])
    assert abs(np.sort(np.abs(mu))[0] - ref["mu"]) < 1e-9     # exp(-2 T), closed form


def test_row_update_equals_a_fresh_linearisation_with_the_new_rows():
    """Woodbury on the phase and border rows (a new reference orbit and arclength
    condition) gives the same step as the linearisation built with them."""
    m, ref = circle()
    t = np.linspace(0, ref["T"], 200)
    o = C.solve_orbit(m, (t, np.c_[np.cos(t), np.sin(t)], ref["T"]), {},
                      options=C.CollocationOptions(ntst=20, degree=3))
    sysm, z, h, xref, fref = _system_at(m, o)
    rng = np.random.default_rng(0)
    a1, a2 = (np.r_[1e-2 * rng.standard_normal(z.size - 1), 1.0] for _ in range(2))
    fref2 = fref * (1 + 0.05 * rng.standard_normal(fref.size))
    old = sysm.linearise(z, o.parameters, h, xref, fref, a1, z, 0)
    new = sysm.linearise(z, o.parameters, h, xref, fref2, a2, z, 0)
    upd = old.updated(sysm._phase_weights(h, fref2), a2)
    b = rng.standard_normal(z.size)
    np.testing.assert_allclose(upd.solve(b), new.solve(b), rtol=1e-9, atol=1e-9)


def test_a_branch_is_the_same_with_either_algebra():
    """The cycle branch of the Hopf normal form from one orbit, continued with the
    compiled kernels and with the numpy/SuperLU path: the same points to 1e-9."""
    from reference_systems import hopf_normal_form

    import workbench as wb

    m = hopf_normal_form()
    copts = C.CollocationOptions(ntst=16, degree=3)
    t = np.linspace(0, 2 * np.pi / 1.3, 100)
    o = C.solve_orbit(m, (t, 0.3 * np.c_[np.cos(1.3 * t), np.sin(1.3 * t)], 2 * np.pi / 1.3),
                      {"alpha": 0.09}, options=copts)
    rows = {}
    sysm = o.system
    for compiled in (True, False):
        sysm.compiled = compiled
        try:
            br = wb.continue_cycles(m, "alpha", o, (0.05, 0.5), collocation=copts)
        finally:
            sysm.compiled = condensed.AVAILABLE
        assert br.success, br.message
        rows[compiled] = np.array([[r["alpha"], r["period"], r["x_max"], r["mesh_error"]]
                                   for r in br.rows])
    assert rows[True].shape == rows[False].shape
    np.testing.assert_allclose(rows[True][:, :3], rows[False][:, :3], rtol=1e-9, atol=1e-9)
    # and both on the closed form: r = sqrt(alpha), T = 2 pi / omega; x_max is the
    # collocation polynomial's own maximum (between mesh points), within its estimated
    # error (relative to the range 2 r)
    r = np.sqrt(rows[True][:, 0])
    assert np.all(np.abs(rows[True][:, 2] - r) <= rows[True][:, 3] * 2 * r)


@pytest.mark.parametrize("N,d", [(5, 2), (8, 3)])
def test_the_determinant_sign_is_that_of_the_dense_jacobian(N, d):
    """det_sign() of the condensed factorisation (compiled and numpy) times the sign of
    det of the dense bordered Jacobian (assembled column by column from the block
    product) is one constant for every border row: the sign the BPC test reads is the
    determinant's, up to the ordering."""
    m, ref = circle()
    t = np.linspace(0, ref["T"], 200)
    o = C.solve_orbit(m, (t, np.c_[np.cos(2 * np.pi * t / ref["T"]),
                                   np.sin(2 * np.pi * t / ref["T"])], ref["T"]), {},
                      options=C.CollocationOptions(ntst=N, degree=d))
    assert o.success
    sysm, z, h, xref, fref = _system_at(m, o)
    _, J, JT, Jl = sysm.blocks(z, o.parameters, h, 0)
    pc = sysm._phase_weights(h, fref)
    rng = np.random.default_rng(5)
    products = {True: set(), False: set()}
    for _ in range(6):
        a = rng.standard_normal(z.size)
        A = np.stack([_matvec(sysm, J, JT, Jl, pc, a, e) for e in np.eye(z.size)], axis=1)
        dense = np.linalg.slogdet(A)[0]
        for compiled in (True, False):
            sysm.compiled = compiled
            try:
                lin = sysm.linearise(z, o.parameters, h, xref, fref, a, z, 0)
                products[compiled].add(float(dense * lin.det_sign()))
            finally:
                sysm.compiled = condensed.AVAILABLE
    assert len(products[True]) == 1 and len(products[False]) == 1
    assert products[True] | products[False] <= {1.0, -1.0}


def test_the_kernels_compile_where_no_cache_location_is_writable():
    """A read-only install without a home directory: numba refuses ``cache=True``
    (no cache locator), and the kernels are compiled uncached instead of failing the
    import; they still solve (residual of a random 6x6 system)."""
    import subprocess
    import sys

    code = (
        "import numba.core.caching as c\n"
        "c.CacheImpl._locator_classes = []\n"          # no writable cache location
        "import numpy as np\n"
        "from numba.core.caching import NullCache\n"
        "from workbench import condensed\n"
        "assert isinstance(condensed._lu._cache, NullCache), condensed._lu._cache\n"
        "rng = np.random.default_rng(1)\n"
        "A = rng.standard_normal((6, 6)); b = rng.standard_normal(6)\n"
        "F, piv, x = A.copy(), np.zeros(6, np.int64), b.copy()\n"
        "condensed._lu(F, piv); condensed._lu_solve(F, piv, x)\n"
        "print(np.abs(A @ x - b).max())\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout) < 1e-12
