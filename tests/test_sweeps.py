"""Sweeps on Dask: a real scheduler and worker started as processes, resume after
SIGKILL, the same numbers on 1 and 2 workers, the seed rule, bad input."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from workbench import sweeps as S

BIN = Path(sys.executable).parent
ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def _cli(*args, cwd=None, timeout=300):
    return subprocess.run([str(BIN / "workbench"), "sweep", *args], capture_output=True,
                          text=True, timeout=timeout, env=ENV, cwd=cwd)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


BASIN = ("gritli-basin", "--grid", "theta1_deg=-120:120:5", "--grid", "dtheta1=-3:3:4",
         "--set", "t_final=8", "--chunk", "2", "--quiet")


@pytest.mark.e2e
def test_a_real_cluster_gives_the_local_result(tmp_path):
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    sched = subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"], env=ENV,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([str(BIN / "dask"), "worker", addr, "--nworkers", "1",
                               "--nthreads", "1", "--no-dashboard"], env=ENV,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from dask.distributed import Client

        deadline = time.time() + 60
        while True:                       # the scheduler is up and the worker joined
            try:
                with Client(addr, timeout="2s") as c:
                    c.wait_for_workers(1, timeout=30)
                break
            except (OSError, TimeoutError):
                if time.time() > deadline:
                    raise
                time.sleep(0.5)
        remote = _cli(*BASIN, "--scheduler", addr, "--out", str(tmp_path / "remote"))
        assert remote.returncode == 0, remote.stderr
        local = _cli(*BASIN, "--workers", "2", "--out", str(tmp_path / "local"))
        assert local.returncode == 0, local.stderr
        a = (tmp_path / "remote" / "points.csv").read_bytes()
        assert a == (tmp_path / "local" / "points.csv").read_bytes()
        man = json.loads((tmp_path / "remote" / "manifest.json").read_text())
        assert man["scheduler"] == addr and man["definition"]["name"] == "gritli-basin"
    finally:
        for p in (worker, sched):
            p.send_signal(signal.SIGTERM)
        for p in (worker, sched):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.e2e
def test_a_sweep_killed_part_way_resumes_to_the_same_points(tmp_path):
    args = ("gritli-basin", "--grid", "theta1_deg=-150:150:11", "--grid",
            "dtheta1=-4:4:9", "--set", "t_final=20", "--chunk", "1", "--workers", "1",
            "--quiet")
    ref = _cli(*args, "--out", str(tmp_path / "ref"))
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "killed"
    p = subprocess.Popen([str(BIN / "workbench"), "sweep", *args, "--out", str(out)],
                         env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        if len(list((out / "chunks").glob("chunk-*.parquet"))) >= 5:
            break
        time.sleep(0.02)
    assert p.poll() is None, "the sweep ended before it could be killed"
    os.killpg(p.pid, signal.SIGKILL)        # the command and its worker processes
    p.wait()
    done = len(list((out / "chunks").glob("chunk-*.parquet")))
    assert 5 <= done < 99 and not (out / "points.csv").exists()
    again = _cli(*args, "--out", str(out))                  # without --resume: refused
    assert again.returncode == 2 and "--resume" in again.stderr
    other = _cli(*args[:-5], "--chunk", "1", "--workers", "1", "--set", "t_final=21",
                 "--quiet", "--resume", "--out", str(out))
    assert other.returncode == 2 and "same sweep definition" in other.stderr
    res = _cli(*args, "--resume", "--out", str(out))
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["points_total"] == 99
    assert summary["points_computed"] <= 99 - done
    assert (out / "points.csv").read_bytes() == (tmp_path / "ref" / "points.csv").read_bytes()


@pytest.mark.e2e
def test_monte_carlo_numbers_do_not_depend_on_the_workers(tmp_path):
    args = ("tracking-monte-carlo", "--samples", "4", "--seed", "7", "--set",
            "controllers=lmi,lqr", "--set", "t_final=6", "--chunk", "1", "--quiet")
    runs = {}
    for w in (1, 2):
        r = _cli(*args, "--workers", str(w), "--out", str(tmp_path / f"w{w}"))
        assert r.returncode in (0, 1), r.stderr
        runs[w] = (tmp_path / f"w{w}" / "points.csv").read_bytes()
    assert runs[1] == runs[2]
    man = json.loads((tmp_path / "w1" / "manifest.json").read_text())
    assert man["seeds"]["seed"] == 7
    import pandas as pd

    df = pd.read_csv(tmp_path / "w1" / "points.csv")
    assert len(df) == 4 and df["m1_factor"].between(0.9, 1.1).all()
    assert df["m1_factor"].nunique() == 4                  # one realisation per sample


def test_the_seed_rule_is_seedsequence_spawn():
    children = np.random.SeedSequence(11).spawn(5)
    for i in range(5):
        assert S.sample_rng(11, i).random() == np.random.default_rng(children[i]).random()


def test_points_are_row_major_with_the_samples_inside():
    spec = S.make_spec("gritli-stability-map", [("k3", 1, 2, 2), ("k4", 5, 7, 3)])
    pts = S.points(spec)
    assert [(p["k3"], p["k4"]) for p in pts] == [(1, 5), (1, 6), (1, 7), (2, 5), (2, 6),
                                                 (2, 7)]
    assert spec.chunk == 3                     # one line of the last axis per chunk


@pytest.mark.parametrize("args, match", [
    (("gritli-stability-map", "--grid", "k3=1:2"), "NAME=LO:HI:N"),
    (("gritli-stability-map", "--grid", "nope=1:2:3", "--grid", "k4=1:2:3"), "parameter"),
    (("gritli-stability-map", "--samples", "3"), "grid sweep"),
    (("gritli-basin", "--set", "law=pid"), "ida-pbc, lmi"),
    (("gritli-basin", "--set", "t_final=-1"), "positive"),
    (("tracking-monte-carlo", "--set", "controllers=pid"), "subset"),
    (("nosuch",), "one of gritli-stability-map"),
    (("gritli-basin", "--workers", "0"), "positive integer"),
])
def test_bad_input_is_one_line_and_exit_2(args, match, tmp_path):
    r = _cli(*args, "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and match in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, match", [
    # issue 23: refused up front, before any folder or chunk (in-process: quick)
    (("tracking-monte-carlo", "--samples", "0"), "--samples = 0 is invalid: expected a "
     "positive integer"),
    (("tracking-monte-carlo", "--samples", "2000000"), "--samples = 2000000"),
    (("gritli-stability-map", "--grid", "k3=1:60:1000000000"), "N at most 1000000"),
    (("gritli-stability-map", "--grid", "k3=1:60:2000", "--grid", "k4=1:60:2000"),
     "at most 1000000 points in all (this sweep has 4000000)"),
    (("gritli-stability-map", "--grid", "m1=-1:0.2:3", "--grid", "k4=1:2:3"),
     "--grid m1=-1:0.2:3: parameter m1"),
    (("gritli-stability-map", "--grid", "k3=nan:1:5", "--grid", "k4=1:2:3"), "finite LO"),
    (("gritli-basin", "--set", "m1=-1"), "parameter m1"),
    (("gritli-basin", "--set", "law=lmi", "--set", "epsilon=-1"), "--set epsilon"),
    (("tracking-monte-carlo", "--set", "friction_max=-1e-3"), "--set friction_max"),
    (("gritli-basin", "--chunk", "100000000"), "--chunk = 100000000"),
    (("gritli-basin", "--scheduler", "inproc://x"), "--scheduler"),
    (("gritli-basin", "--scheduler", "tls://127.0.0.1:8786"), "security context"),
    (("gritli-basin", "--scheduler", "http://127.0.0.1:8786"), "not the scheme http://"),
    (("gritli-basin", "--scheduler", "foo"), "tcp://HOST:PORT"),
    (("gritli-stability-map", "--grid", "-1:1:5"), "NAME=LO:HI:N"),    # a value, parsed
])
def test_bad_input_is_refused_before_any_folder(args, match, tmp_path, capsys):
    from workbench.cli import main

    code = main(["sweep", *args, "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_a_folder_of_other_files_is_refused_and_kept(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    r = _cli(*BASIN, "--out", str(out))
    assert r.returncode == 2 and "other files" in r.stderr
    assert (out / "notes.txt").read_text() == "mine" and len(list(out.iterdir())) == 1


# ------------------------------------------------------------------ issue 23 (input side)
def _points_of(x: float) -> dict:
    return {"y": 2.0 * x}


def _failing_evaluate(pts, settings, rngs, fast):
    """y = 2x; x = 0.5 does not converge (a status), x = 1 raises in the definition."""
    if any(p["x"] == 1.0 for p in pts):
        raise ZeroDivisionError("x = 1")
    return [_points_of(p["x"]) if p["x"] != 0.5 else
            {"status": "not_converged", "message": "no convergence at x = 0.5"}
            for p in pts]


def _failing_check(settings, axes):
    from workbench.core import bad

    if axes[0][2] > 10:
        raise bad("--grid x", axes[0][2], "HI <= 10")


FAILING = S.SweepDefinition(name="test-failing", description="a sweep with failing points",
                            axes=(("x", 0.0, 1.0, 5),), columns=("y",),
                            evaluate=_failing_evaluate, parameter_check=_failing_check,
                            chunk=1)


@pytest.fixture(scope="module")
def threads_cluster():
    """A Dask cluster inside the test process (one worker thread): the workers see the
    test's registry and the in-process caches, and it starts in about a second."""
    import logging

    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                      host="127.0.0.1", dashboard_address=None,
                      worker_dashboard_address=None, silence_logs=logging.CRITICAL) as c:
        yield c.scheduler_address


@pytest.fixture
def failing(monkeypatch):
    monkeypatch.setitem(S.REGISTRY, "test-failing", f"{__name__}:FAILING")
    return "test-failing"


def test_failed_points_are_rows_and_the_run_exits_1(threads_cluster, failing, tmp_path,
                                                     capsys):
    import pandas as pd

    from workbench.cli import main

    out = tmp_path / "f"
    code = main(["sweep", failing, "--scheduler", threads_cluster, "--quiet",
                 "--out", str(out)])
    std = capsys.readouterr()
    assert code == 1, std.err
    assert "points_failed" in std.out and "internal error" not in std.err
    df = pd.read_csv(out / "points.csv")
    assert list(df["x"]) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert list(df["status"]) == ["success", "success", "not_converged", "success",
                                  "error"]
    ok = df["status"] == "success"
    np.testing.assert_array_equal(df.loc[ok, "y"], 2 * df.loc[ok, "x"])
    assert "ZeroDivisionError: x = 1" in df["message"].iloc[4]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["points_failed"] == 2 and summary["points_total"] == 5
    man = json.loads((out / "manifest.json").read_text())
    assert man["status"] == "points_failed"


def test_a_refused_definition_leaves_no_folder_and_resume_behaves(threads_cluster, failing,
                                                                   tmp_path, capsys):
    from workbench.cli import main

    out = tmp_path / "r"
    for extra in ([], ["--resume"]):              # refused before any work, both ways
        code = main(["sweep", failing, "--grid", "x=0:11:5", "--scheduler",
                     threads_cluster, "--quiet", "--out", str(out), *extra])
        assert code == 2 and "HI <= 10" in capsys.readouterr().err
        assert not out.exists()
    code = main(["sweep", failing, "--scheduler", threads_cluster, "--quiet", "--resume",
                 "--out", str(out)])
    assert code == 1 and (out / "points.csv").is_file()
    assert json.loads((out / "manifest.json").read_text())["status"] == "points_failed"


def test_a_symlink_out_is_refused_before_any_work(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real)
    t0 = time.perf_counter()
    r = _cli(*BASIN, "--out", str(link))
    assert r.returncode == 2 and "symbolic link" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert list(real.iterdir()) == [] and link.is_symlink()
    assert time.perf_counter() - t0 < 60          # refused up front, no cluster started


def test_points_are_built_per_chunk_in_the_stable_order():
    spec = S.make_spec("tracking-monte-carlo", samples=3)
    assert [p["sample"] for p in S.points(spec)] == [0, 1, 2]
    spec = S.make_spec("gritli-basin", [("theta1_deg", -10, 10, 3), ("dtheta1", 0, 1, 4)])
    every = S.points(spec)
    assert len(every) == S.n_points(spec) == 12 and S.line_length(spec) == 4
    assert S.points(spec, 5, 7) == every[5:7]
    assert every[5] == {"theta1_deg": 0.0, "dtheta1": 1 / 3}


def test_the_grid_size_is_bounded_up_front():
    from workbench.core import InputError

    t0 = time.perf_counter()
    with pytest.raises(InputError, match=f"at most {S.MAX_POINTS}"):
        S.make_spec("gritli-stability-map", [("k3", 1, 60, 10 ** 9), ("k4", 1, 2, 3)])
    with pytest.raises(InputError, match="points in all"):
        S.make_spec("gritli-stability-map", [("k3", 1, 60, 2000), ("k4", 1, 2, 2000)])
    with pytest.raises(InputError, match="--samples"):
        S.make_spec("tracking-monte-carlo", samples=S.MAX_POINTS + 1)
    assert time.perf_counter() - t0 < 5           # nothing was allocated


def test_chunk_sizes_give_the_same_points(threads_cluster, tmp_path):
    """Issue 23: with --chunk 3 the cycle at (k3, k4) = (40, 32) was lost (each chunk
    searched its own three k4 values for the Hopf point); a line is now one unit."""
    grid = [("k3", 30.0, 50.0, 3), ("k4", 20.0, 40.0, 6)]
    csv = {}
    for chunk in (None, 3, 1):
        S._line_results.cache_clear()           # every chunking computes its lines
        spec = S.make_spec("gritli-stability-map", grid, fast=True, chunk=chunk)
        res = S.run_sweep(spec, tmp_path / f"c{chunk}", scheduler=threads_cluster,
                          quiet=True, make_figures=False)
        assert res.success, res.message
        csv[chunk] = (tmp_path / f"c{chunk}" / "points.csv").read_bytes()
    assert csv[3] == csv[None] and csv[1] == csv[None]
    import pandas as pd

    df = pd.read_csv(tmp_path / "cNone" / "points.csv")
    cyc = df[df["cycle"]]
    assert len(cyc) == 3                           # one on each line (the fast map's)
    row = df[(df["k3"] == 40.0) & (df["k4"] == 32.0)].iloc[0]
    # the values the issue reports for the default chunking
    assert row["cycle"] and row["period"] == pytest.approx(1.0887, abs=1e-4)
    assert row["theta1_max_deg"] == pytest.approx(173.5, abs=0.05)


# ------------------------------------------------------------------ --scheduler
@pytest.mark.parametrize("address, needle", [
    ("foo", "tcp://HOST:PORT"), ("http://127.0.0.1:8786", "not the scheme http://"),
    ("inproc://x", "not the scheme inproc://"), ("tls://127.0.0.1:8786", "security context"),
    ("tcp://127.0.0.1:99999", "PORT 1..65535"), ("tcp://:8786", "tcp://HOST:PORT"),
])
def test_malformed_scheduler_addresses_are_refused(address, needle):
    from workbench.core import InputError

    with pytest.raises(InputError, match="--scheduler") as ei:
        S.scheduler_address(address)
    assert needle in str(ei.value) and "\n" not in str(ei.value)


@pytest.fixture
def not_dask():
    """Services on 127.0.0.1 that are not Dask: an HTTP server, a socket that accepts
    and never answers, and a port nobody listens on."""
    import http.server
    import threading

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *a):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(8)
    held = []
    stop = threading.Event()

    def accept():
        silent.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(silent.accept()[0])
            except OSError:
                pass

    threading.Thread(target=accept, daemon=True).start()
    yield {"http": f"tcp://127.0.0.1:{httpd.server_address[1]}",
           "silent": f"127.0.0.1:{silent.getsockname()[1]}",
           "refused": f"tcp://127.0.0.1:{_free_port()}"}
    stop.set()
    httpd.shutdown()
    for s in held + [silent]:
        s.close()


def test_a_service_that_is_not_dask_is_refused_within_seconds(not_dask):
    from workbench.core import InputError

    for kind, addr in not_dask.items():
        t0 = time.perf_counter()
        with pytest.raises(InputError, match="a running Dask scheduler") as ei:
            S.probe_scheduler(addr, timeout=2.0)
        assert time.perf_counter() - t0 < 5, kind
        assert "\n" not in str(ei.value)


def test_a_refused_scheduler_is_one_line_and_leaves_no_folder(not_dask, tmp_path):
    out = tmp_path / "o"
    t0 = time.perf_counter()
    r = _cli(*BASIN, "--scheduler", not_dask["silent"], "--out", str(out), timeout=120)
    assert r.returncode == 2 and "--scheduler" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()                        # the retry without it is not blocked
    assert time.perf_counter() - t0 < 60


def test_the_probe_accepts_a_real_scheduler(threads_cluster):
    assert S.probe_scheduler(threads_cluster) == threads_cluster


def test_a_scheduler_without_workers_is_named(capsys, tmp_path, failing):
    """The chunks wait for workers that may join later; the run says so (one line)."""
    import logging
    import threading

    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=None, worker_dashboard_address=None,
                      silence_logs=logging.CRITICAL) as c:
        box = {}
        th = threading.Thread(target=lambda: box.update(res=S.run_sweep(
            S.make_spec(failing), tmp_path / "w", scheduler=c.scheduler_address,
            make_figures=False)))
        th.start()
        err, deadline = "", time.time() + 30
        while "has no workers yet" not in err and time.time() < deadline:
            time.sleep(0.1)
            err += capsys.readouterr().err
        assert "has no workers yet" in err and "dask worker tcp://127.0.0.1:" in err
        c.scale(1)                                    # a worker joins: the run ends
        th.join(60)
    assert box["res"].status == "points_failed" and len(box["res"].rows) == 5


def test_workers_that_cannot_run_the_workbench_are_one_line(threads_cluster, failing,
                                                           tmp_path, monkeypatch):
    """A worker started from another environment fails the task itself (outside the
    definition, whose failures are rows): simulated by a task that cannot import."""
    from workbench.core import InputError

    def foreign(spec_json, chunk):
        raise ModuleNotFoundError("No module named 'workbench'")

    monkeypatch.setattr(S, "run_chunk", foreign)
    with pytest.raises(InputError, match="start the workers from this environment") as ei:
        S.run_sweep(S.make_spec(failing), tmp_path / "x", scheduler=threads_cluster,
                    quiet=True, make_figures=False)
    assert "No module named 'workbench'" in str(ei.value) and "\n" not in str(ei.value)
    assert not (tmp_path / "x").exists()        # nothing was computed: nothing is left
