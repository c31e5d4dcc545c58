"""Identification: dead zone, LS (13), IPOPT equation/output-error fits, intervals, CSV.

References are the true parameters of the synthetic experiments (Table 1 of Alonso et
al.) and closed forms (polynomials for the differentiator, the compensation identity).
"""

import json
import time

import numpy as np
import pytest
from scipy.stats import binom

from workbench.core import InputError
from workbench.models import alonso
from workbench.papers.alonso import identification as I

TRUTH = alonso.uncompensated().param_values({})
THETA = alonso.theta_true(TRUTH)
EXACT = I.ExperimentOptions(counts=0, noise_std=0.0)        # noise-free, unquantised
FIXED = ("p2(1+rho)", "p3(1+rho)")


def _chirp_fixed(t):
    return I.chirp(t, 60, 3.2, 1 / 75)


def _chirp_full(t):
    return I.chirp(t, 60, 3.0, 1 / 100)


def _rel(est, ref):
    return {k: abs(est[k] / ref[k] - 1) for k in est}


# ----------------------------------------------------------------- dead zone
def test_compensation_inverts_the_dead_zone():
    """(7)-(8) followed by the dead zone (5) gives back u exactly: v - f(v) = u."""
    u = np.linspace(-80, 80, 321)
    v = alonso.compensation(u, 31.8, 30.4)
    np.testing.assert_allclose(v - alonso.dead_zone_map(v, 31.8, 30.4), u, atol=1e-12)


def test_dead_zone_is_recovered_from_the_static_map():
    sm = I.static_map(TRUTH, np.arange(-100.0, 100.1, 10.0), seed=1)
    dz = I.identify_dead_zone(sm["levels"], sm["speed"])
    # the steady speed is linear beyond the dead zone, so extrapolation is exact up to the
    # encoder resolution over the 2 s window (2 pi / 2000 / 2 s ~ 1.6e-3 rad/s)
    assert abs(dz["vdz_plus"] - TRUTH["vdz_plus"]) < 0.01
    assert abs(dz["vdz_minus"] - TRUTH["vdz_minus"]) < 0.01
    # closed form of the slope: steady q4 = p3 (v - v+) / p2 (from (14))
    assert dz["slope_plus"] == pytest.approx(TRUTH["p3"] / TRUTH["p2"], rel=1e-3)


def test_compensated_static_map_is_odd_and_linear():
    opts = I.ExperimentOptions(compensation="given", comp_plus=TRUTH["vdz_plus"],
                               comp_minus=TRUTH["vdz_minus"])
    u = np.arange(-60.0, 60.1, 10.0)
    sm = I.static_map(TRUTH, u, opts, compensated=True, seed=2)
    np.testing.assert_allclose(sm["speed"], TRUTH["p3"] / TRUTH["p2"] * u, atol=0.01)


def test_dead_zone_needs_points_on_both_sides():
    with pytest.raises(InputError, match="static map"):
        I.identify_dead_zone(np.array([10.0, 20.0]), np.array([0.0, 0.0]))


# ----------------------------------------------------------------- differentiator
def test_savitzky_golay_is_exact_on_cubics():
    t = np.arange(0.0, 2.0, 0.005)
    d1, d2 = I.differentiate(1 + t - 2 * t ** 2 + 0.5 * t ** 3, 0.005)
    np.testing.assert_allclose(d1, 1 - 4 * t + 1.5 * t ** 2, atol=1e-9)
    np.testing.assert_allclose(d2, -4 + 3 * t, atol=1e-7)


def test_differentiator_rejects_even_window():
    with pytest.raises(InputError, match="window = 20"):
        I.differentiate(np.zeros(100), 0.005, window=20)


# ----------------------------------------------------------------- least squares
def test_ls_recovers_noise_free_parameters():
    """On noise-free data the only error left is the differentiator's (about 1e-3 at
    Ts = 5 ms with window 11, 3e-5 at Ts = 1 ms)."""
    opts = EXACT.replace(Ts=0.001)
    ea = I.synthesize("a", "fixed", 60, _chirp_fixed, TRUTH, opts)
    ef = I.synthesize("f", "full", 60, _chirp_full, TRUTH, opts)
    ra = I.least_squares("theta_a", I.signals(ea, window=11))
    assert max(_rel(ra.theta, THETA).values()) < 1e-4
    rf = I.least_squares("theta", I.signals(ef, window=11))
    main = {k: rf.theta[k] for k in ("p1", "p2", "p3", "p2(1+rho)", "p3(1+rho)")}
    assert max(_rel(main, THETA).values()) < 2e-3
    assert rf.derived["rho"] == pytest.approx(TRUTH["rho"], rel=2e-3)


def test_zoh_alignment_removes_the_half_sample_bias():
    """Pairing the central derivative with the held input (u_{k-1} + u_k)/2 matters at
    Ts = 5 ms: without it theta^a is biased by ~5 %."""
    ea = I.synthesize("a", "fixed", 60, _chirp_fixed, TRUTH, EXACT)
    raw = I.least_squares("theta_a", I.signals(ea, window=11, zoh=False))
    aligned = I.least_squares("theta_a", I.signals(ea, window=11))
    assert max(_rel(raw.theta, THETA).values()) > 0.02
    assert max(_rel(aligned.theta, THETA).values()) < 2e-3


def test_theta_d_needs_theta_c_and_unknown_setup_is_rejected():
    ea = I.synthesize("a", "fixed", 5, _chirp_fixed, TRUTH, EXACT)
    with pytest.raises(InputError, match="theta_c"):
        I.least_squares("theta_d", I.signals(ea))
    with pytest.raises(InputError, match="setup = 'theta_z'"):
        I.least_squares("theta_z", I.signals(ea))


def test_equation_error_ipopt_matches_the_linear_ls_on_noise_free_data():
    """The IPOPT EE fit in the physical parameters is the nonlinear reparametrisation of
    the linear set-up theta: its p1, p2, p3 agree with the truth as closely as LS does."""
    ef = I.synthesize("f", "full", 60, _chirp_full, TRUTH, EXACT.replace(Ts=0.001))
    ee = I.fit_equation_error(I.signals(ef, window=11), {k: 1.1 * TRUTH[k]
                                                          for k in I.FULL_PARAMS})
    assert ee.success
    assert max(_rel({k: ee.params[k] for k in ("p1", "p2", "p3", "rho")}, TRUTH).values()) \
        < 2e-3


# ----------------------------------------------------------------- output error
@pytest.mark.parametrize("kind,names,t_end,q0", [
    ("fixed", FIXED, 30, (0, 0, 0, 0)),
    ("free", ("p1", "sigma_a1", "sigma_v1", "sigma_b1"), 20, (-1.422, 0, 0, 0)),
    ("full", ("p1", "p2", "p3", "rho"), 30, (0, 0, 0, 0)),
])
def test_output_error_recovers_noise_free_parameters(kind, names, t_end, q0):
    """Started 20 % off; the fit model's one RK4 step per sample against the truth's eight
    is the only mismatch (relative errors ~1e-7)."""
    fn = {"fixed": _chirp_fixed, "free": lambda t: 0 * t, "full": _chirp_full}[kind]
    e = I.synthesize(kind, kind, t_end, fn, TRUTH, EXACT, q0=q0)
    ref = {**TRUTH, **THETA}
    fit = I.fit_output_error(e, names, {k: 1.2 * ref[k] for k in names}, fixed=TRUTH)
    assert fit.success, fit.message
    assert max(_rel(fit.params, ref).values()) < 1e-4, fit.params


def test_output_error_intervals_have_the_stated_coverage():
    """40 seeded noisy replications: the 95 % intervals cover the truth at a rate
    compatible with 95 % (above the 1 % binomial quantile), and the standardised errors
    have unit RMS (intervals neither too narrow nor too wide)."""
    opts = I.ExperimentOptions(counts=0, noise_std=2e-3)
    rng = np.random.default_rng(2024)
    z, hits = [], 0
    for _ in range(40):
        e = I.synthesize("c", "fixed", 10, _chirp_fixed, TRUTH, opts,
                         seed=int(rng.integers(2 ** 31)))
        fit = I.fit_output_error(e, FIXED, {k: 1.05 * THETA[k] for k in FIXED})
        for k in FIXED:
            lo, hi = fit.ci95[k]
            hits += int(lo <= THETA[k] <= hi)
            z.append((fit.params[k] - THETA[k]) / fit.se[k])
    n = 2 * 40
    assert hits / n >= binom.ppf(0.01, n, 0.95) / n
    assert 0.7 < np.sqrt(np.mean(np.square(z))) < 1.4


def test_failed_fit_is_a_status_not_an_exception():
    e = I.synthesize("a", "fixed", 10, _chirp_fixed, TRUTH, EXACT)
    fit = I.fit_output_error(e, FIXED, {k: 5 * THETA[k] for k in FIXED},
                             options=I.FitOptions(max_iter=1))
    assert fit.status == "not_converged" and "max_iter" in fit.message
    assert set(fit.params) == set(FIXED)          # the best iterate is returned


def test_options_validate_themselves():
    with pytest.raises(InputError, match="compensation = 'maybe'"):
        I.ExperimentOptions(compensation="maybe")
    with pytest.raises(InputError, match="interval"):
        I.FitOptions(interval=0)


# ----------------------------------------------------------------- measured data (CSV)
def _write(path, rows, header="t,q1,q2,u"):
    path.write_text(header + "\n" + "\n".join(",".join(str(x) for x in r) for r in rows)
                    + "\n")
    return path


def _rows(n=200, Ts=0.005):
    return [[i * Ts, 0.0, 0.01 * i, 1.0] for i in range(n)]


def test_csv_round_trip_and_kind(tmp_path):
    e = I.synthesize("a", "full", 5, _chirp_full, TRUTH, I.ExperimentOptions(), seed=3)
    I.write_csv(e, tmp_path / "x.csv")
    back = I.load_csv(tmp_path / "x.csv")
    assert back.kind == "full" and back.Ts == pytest.approx(0.005)
    for a in ("t", "q1", "q2", "u"):
        np.testing.assert_array_equal(getattr(back, a), getattr(e, a))
    assert I.load_csv(_write(tmp_path / "f.csv", _rows())).kind == "fixed"


@pytest.mark.parametrize("edit,needle", [
    (lambda r: (r, "t,q1,u"), "missing column(s) q2"),
    (lambda r: (r[:3] + [[0.015, 0.0, "abc", 1.0]] + r[4:], None), "row 5, column 'q2'"),
    (lambda r: (r[:9] + [[0.045, "nan", 0.0, 1.0]] + r[10:], None), "row 11, column 'q1'"),
    (lambda r: (r[:6] + [[0.02, 0.0, 0.0, 1.0]] + r[7:], None), "row 8, column 't'"),
    (lambda r: ([[x[0] * 1000] + x[1:] for x in r], None), "sample time 5 s"),
    (lambda r: (r[:50] + [[x[0] + 0.002] + x[1:] for x in r[50:]], None), "row 52"),
    (lambda r: (r[:20], None), "20 data rows"),
])
def test_csv_errors_name_row_and_column(tmp_path, edit, needle):
    rows, header = edit(_rows())
    path = _write(tmp_path / "bad.csv", rows, header or "t,q1,q2,u")
    with pytest.raises(InputError) as ei:
        I.load_csv(path)
    assert needle in str(ei.value) and "\n" not in str(ei.value)


@pytest.mark.e2e
def test_identify_cli_on_a_measured_file(cli, tmp_path):
    opts = I.ExperimentOptions(noise_std=2e-3)
    est = I.synthesize("est", "fixed", 20, _chirp_fixed, TRUTH, opts, seed=4)
    val = I.synthesize("val", "fixed", 10, lambda t: 40 * np.sin(5 * t), TRUTH, opts, seed=5)
    I.write_csv(est, tmp_path / "est.csv")
    I.write_csv(val, tmp_path / "val.csv")
    r = cli("identify", str(tmp_path / "est.csv"), "--validate", str(tmp_path / "val.csv"),
            "--out", str(tmp_path / "out"), "--quiet")
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    for k in FIXED:
        lo, hi = s["ci95"][k]
        assert lo - 3 * (hi - lo) <= THETA[k] <= hi + 3 * (hi - lo)   # ~ +-8 sigma
    assert s["validation_fit_percent"]["val"]["q4"] > 99.0
    man = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert man["settings"]["file"].endswith("est.csv") and man["git"]
    assert (tmp_path / "out" / "estimates.tex").exists()


@pytest.mark.parametrize("args,needle", [
    (["identify", "/nonexistent.csv"], "FILE = '/nonexistent.csv'"),
    (["identify", "{bad}", "--model", "gritli"], "--model = 'gritli'"),
])
def test_identify_cli_bad_input(cli, tmp_path, args, needle):
    path = _write(tmp_path / "ok.csv", _rows())
    r = cli(*[str(path) if a == "{bad}" else a for a in args])
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], r.stderr


# ------------------------------------------------------------ files from the real world
def test_a_utf8_bom_and_utf16_are_read(tmp_path):
    text = "t,q1,q2,u\n" + "\n".join(",".join(str(x) for x in r) for r in _rows()) + "\n"
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    (tmp_path / "u16.csv").write_bytes(text.encode("utf-16"))
    for name in ("bom.csv", "u16.csv"):
        e = I.load_csv(tmp_path / name)
        assert e.t.size == 200 and e.Ts == pytest.approx(0.005)


@pytest.mark.parametrize("content,needle", [
    (b"t,q1,q2,u\n0,1\xe9,0,0\n", "not UTF-8 text"),
    (b"\x00\x01\x02" * 4000, "binary file"),
])
def test_undecodable_files_get_one_short_line(cli, tmp_path, content, needle):
    (tmp_path / "bad.csv").write_bytes(content)
    r = cli("identify", str(tmp_path / "bad.csv"), "--quiet")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0] and len(lines[0]) < 200


def test_implausible_magnitudes_are_refused(tmp_path):
    rows = _rows()
    rows[50][2] = 1e300
    with pytest.raises(I.InputError, match="column 'q2'.*implausible"):
        I.load_csv(_write(tmp_path / "big.csv", rows))


def test_a_huge_file_is_refused_within_seconds_with_the_options_to_use(tmp_path):
    assert I.MAX_ROWS >= 1_000_000     # the documented limit (83 min of data at 5 ms)
    path = tmp_path / "huge.csv"
    with path.open("w") as fh:
        fh.write("t,q1,q2,u\n")
        fh.write("".join(f"{i * 0.005},0,0,1\n" for i in range(I.MAX_ROWS + 10)))
    # CPU seconds of this process, not wall: the refusal is computed here, and on a
    # shared machine (load 20, two xdist workers) the wall clock measured 40 s for it
    t0 = time.process_time()
    with pytest.raises(I.InputError, match="--decimate"):
        I.load_csv(path)
    assert time.process_time() - t0 < 30


def test_window_and_decimation(tmp_path):
    path = _write(tmp_path / "w.csv", _rows(1000))
    e = I.load_csv(path, t_start=1.0, t_end=3.0, decimate=2)
    assert e.t[0] == pytest.approx(1.0) and e.t[-1] <= 3.0 and e.Ts == pytest.approx(0.01)


def test_a_non_converged_fit_says_its_intervals_are_not_valid():
    e = I.synthesize("est", "fixed", 20, _chirp_fixed, TRUTH,
                     I.ExperimentOptions(noise_std=2e-3), seed=4)
    res = I.identify(e, options=I.FitOptions(max_iter=1))
    assert not res.oe.success
    warns = I.fit_warnings(res)
    assert warns and "not valid" in warns[0]
    est = I.identify_tables(res)[0]
    assert all(row[4] is None and row[5] is None for row in est.rows)


def test_a_window_of_a_file_longer_than_the_limit_is_fitted(tmp_path, monkeypatch):
    """The limit applies to the rows fitted, so the window the refusal suggests works."""
    monkeypatch.setattr(I.data, "MAX_ROWS", 300)
    path = _write(tmp_path / "long.csv", _rows(1000))
    with pytest.raises(I.InputError, match="more than 300 rows"):
        I.load_csv(path)
    assert I.load_csv(path, t_end=1.0).t.size == 201
    assert I.load_csv(path, decimate=4).t.size == 250


def test_errors_name_the_file_row_inside_a_window(tmp_path):
    rows = _rows(1000)
    rows[600][0] = rows[599][0]                  # file row 602 (header is row 1)
    path = _write(tmp_path / "dup.csv", rows)
    with pytest.raises(I.InputError, match="row 602, column 't'"):
        I.load_csv(path, t_start=2.0)


def test_the_chunked_gradient_and_hessian_equal_a_finite_difference(monkeypatch):
    """J_r' r and J_r' J_r reduced chunk by chunk (CHUNK = 7, a ragged last chunk) agree
    with central differences of the residual vector (a second method)."""
    monkeypatch.setattr(I.fits, "CHUNK", 7)
    e = I.synthesize("g", "full", 1.0, _chirp_full, TRUTH, I.ExperimentOptions(), seed=2)
    names = I.FULL_PARAMS
    th0 = {k: TRUTH[k] * 1.1 for k in names}
    scale = np.array([abs(th0[k]) for k in names])
    P = I.fits._ShootingLS("full", names, TRUTH, e, 20, 1, scale)
    assert P.N % P.chunk and P.N > P.chunk
    rng = np.random.default_rng(0)
    w = np.concatenate([np.ones(len(names)), I.fits._node_guess(e, P.N, P.M, P.nx).T.ravel()])
    w = w + 1e-3 * rng.standard_normal(w.size)
    J = P.jacobians(w)
    h = 1e-6
    cols = [0, 3, len(names) + 1, len(names) + P.nx * 9 + 2, P.nw - 3]
    Jr = np.column_stack([(P.values(w + h * np.eye(P.nw)[c])[0]
                           - P.values(w - h * np.eye(P.nw)[c])[0]) / (2 * h) for c in cols])
    r = P.values(w)[0]
    assert np.allclose(J["grad"][cols], Jr.T @ r, rtol=1e-6, atol=1e-8)
    H = I.fits.ca.DM(P._h["sparsity"], J["h"][P._h["order"]]).full()
    H = np.triu(H) + np.triu(H, 1).T
    assert np.allclose(H[np.ix_(cols, cols)], Jr.T @ Jr, rtol=1e-6, atol=1e-8)


@pytest.mark.slow
def test_a_million_rows_fit_in_under_two_gib(tmp_path):
    """Issue 10: a 1e6-row record (83 min at 5 ms) fits end to end in under 2 GiB."""
    import resource
    import subprocess
    import sys

    e = I.synthesize("big", "full", 4999.99, _chirp_full, TRUTH,
                     I.ExperimentOptions(noise_std=2e-3), seed=1)
    I.write_csv(e, tmp_path / "big.csv")
    assert 999_999 <= e.t.size <= I.MAX_ROWS
    r = subprocess.run([sys.executable, "-m", "workbench", "identify",
                        str(tmp_path / "big.csv"), "--out", str(tmp_path / "o"), "--quiet"],
                       capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, r.stderr
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    assert peak_kib < 2 * 1024 ** 2


# ------------------------------------------------------------ issue 23 (hostile-but-fair)
@pytest.mark.parametrize("row, needle", [
    (lambda i: [0.0, 0.0, 0.0], "no excitation"),                     # all zeros
    (lambda i: [0.1, 0.2, 1.0], "no excitation"),                     # constant q1/q2/u
    (lambda i: [0.0, 0.2, 40 * np.sin(0.05 * i)], "does not excite p2(1+rho)"),  # q2 stuck
])
def test_a_record_without_excitation_is_refused_in_one_line(tmp_path, row, needle):
    """(Phi'Phi) of (13) is singular on such a record: refused, never LinAlgError."""
    path = _write(tmp_path / "flat.csv", [[i * 0.005, *row(i)] for i in range(400)])
    with pytest.raises(InputError) as ei:
        I.identify(I.load_csv(path))
    assert needle in str(ei.value) and "\n" not in str(ei.value)


def test_identify_cli_without_excitation_is_exit_2(cli, tmp_path):
    path = _write(tmp_path / "zeros.csv", [[i * 0.005, 0.0, 0.0, 0.0] for i in range(400)])
    r = cli("identify", str(path), "--out", str(tmp_path / "o"), "--quiet")
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "no excitation" in lines[0], r.stderr
    assert not (tmp_path / "o").exists()


def test_a_very_long_line_is_refused_without_holding_it(tmp_path):
    """A 20 MB line of 10 M fields: refused at MAX_LINE characters; the reader's peak
    (tracemalloc, Python allocations) stays far below the line's size."""
    import tracemalloc

    path = tmp_path / "wide.csv"
    with path.open("w") as fh:
        fh.write("t,q1,q2,u\n0,0,0,0\n")
        for _ in range(100):
            fh.write("1," * 100_000)
        fh.write("1\n")
    assert path.stat().st_size > 20e6
    tracemalloc.start()
    try:
        with pytest.raises(InputError, match=f"line 3 is longer than {I.data.MAX_LINE}"):
            I.load_csv(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5e6


def test_a_line_at_the_limit_is_read(tmp_path, monkeypatch):
    monkeypatch.setattr(I.data, "MAX_LINE", 40)
    rows = [[f"{i * 0.005:.3f}", "0", f"{0.01 * i:.2f}", "1"] for i in range(200)]
    rest = len(f"{rows[10][0]},,{rows[10][2]},{rows[10][3]}")      # all but q1
    rows[10] = [rows[10][0], "0." + "0" * (40 - rest - 2), rows[10][2], rows[10][3]]
    path = _write(tmp_path / "ok.csv", rows)
    assert len(path.read_text().splitlines()[11]) == 40      # exactly at the limit: read
    assert I.load_csv(path).t.size == 200
    path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n"))      # with \r\n ends
    assert I.load_csv(path).t.size == 200
    rows[10][1] += "0"                               # one more character: refused
    with pytest.raises(InputError, match="line 12 is longer than 40"):
        I.load_csv(_write(tmp_path / "long.csv", rows))


@pytest.mark.parametrize("codec", ["utf-32", "utf-32-le", "utf-32-be"])
def test_utf32_is_read_as_utf32(tmp_path, codec):
    text = "t,q1,q2,u\n" + "\n".join(",".join(str(x) for x in r) for r in _rows()) + "\n"
    data = text.encode(codec)
    if codec != "utf-32":                            # the BOM of that byte order
        data = "\ufeff".encode(codec) + data
    (tmp_path / "u32.csv").write_bytes(data)
    e = I.load_csv(tmp_path / "u32.csv")
    ref = I.load_csv(_write(tmp_path / "u8.csv", _rows()))
    for a in ("t", "q1", "q2", "u"):
        np.testing.assert_array_equal(getattr(e, a), getattr(ref, a))


@pytest.mark.parametrize("window, needle", [
    ({"t_start": float("nan")}, "--t-start = nan"),
    ({"t_start": float("inf")}, "--t-start = inf"),
    ({"t_end": float("-inf")}, "--t-end = -inf"),
    ({"t_start": 0.5, "t_end": 0.5}, "before --t-end = 0.5"),
    ({"t_start": 0.6, "t_end": 0.2}, "before --t-end = 0.2"),
])
def test_a_window_that_is_not_finite_or_empty_is_refused(tmp_path, window, needle):
    path = _write(tmp_path / "ok.csv", _rows())
    with pytest.raises(InputError) as ei:
        I.load_csv(path, **window)
    assert needle in str(ei.value)


def test_identify_cli_refuses_t_start_nan_and_reads_negative_times(tmp_path, capsys):
    from workbench.cli import main

    path = _write(tmp_path / "ok.csv", _rows())
    code = main(["identify", str(path), "--t-start", "nan", "--quiet", "--out",
                 str(tmp_path / "o")])
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and "--t-start = nan" in lines[0]
    # a negative time in scientific notation is a value, not an option
    code = main(["identify", str(path), "--t-start", "-1e-3", "--t-end", "-1E-4", "--quiet",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "expected at least 100" in err, err
    assert not (tmp_path / "o").exists()
