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


def test_a_folder_of_other_files_is_refused_and_kept(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    r = _cli(*BASIN, "--out", str(out))
    assert r.returncode == 2 and "other files" in r.stderr
    assert (out / "notes.txt").read_text() == "mine" and len(list(out.iterdir())) == 1
