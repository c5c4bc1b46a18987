"""Long studies lose nothing: incremental results in SQLite, resume, clean stops on SIGINT and
SIGTERM (a real subprocess, signalled mid-study), a lost Dask worker, and damaged files."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

import quadsmc as q
from quadsmc import scenario_file as sf
from quadsmc import study
from quadsmc.store import read_results

SHORT = q.Scenario.paper().replace(duration=2.0, disturbance=q.Disturbance(t_on=1.0))


def interrupted_after_first_chunk(run_study):
    """Runs `run_study` with the batch runner raising KeyboardInterrupt (what Ctrl-C does) when the
    second chunk starts, and checks that the interruption reached the caller."""
    calls = {"n": 0}
    real = q._core._run_batch

    def flaky(*args, **kw):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(*args, **kw)

    q._core._run_batch = flaky
    try:
        with pytest.raises(KeyboardInterrupt):
            run_study()
    finally:
        q._core._run_batch = real


def test_table_is_the_same_with_a_store_and_after_interruptions(tmp_path):
    plain = study.montecarlo(SHORT, n=12, seed=3, workers=2, progress=False)
    out = tmp_path / "mc.sqlite"
    interrupted_after_first_chunk(lambda: study.montecarlo(SHORT, n=12, seed=3, workers=2, progress=False, out=out,
                                                           chunk_size=16))
    assert len(read_results(out)) == 16  # the first chunk is on disk, nothing of the second
    resumed = study.montecarlo(SHORT, n=12, seed=3, workers=2, progress=False, out=out, resume=True, chunk_size=16)
    pd.testing.assert_frame_equal(plain, resumed)
    again = study.montecarlo(SHORT, n=12, seed=3, workers=2, progress=False, out=out, resume=True)
    pd.testing.assert_frame_equal(plain, again)  # nothing left to run: the table comes from the file


def test_resume_refuses_a_different_study_and_never_overwrites(tmp_path):
    out = tmp_path / "mc.sqlite"
    study.montecarlo(SHORT, n=2, seed=1, progress=False, out=out)
    before = out.read_bytes()
    with pytest.raises(ValueError, match="holds a different study: n, seed differ"):
        study.montecarlo(SHORT, n=3, seed=2, progress=False, out=out, resume=True)
    with pytest.raises(ValueError, match="controllers differ"):
        study.montecarlo(SHORT, n=2, seed=1, controllers=["smc"], progress=False, out=out, resume=True)
    with pytest.raises(ValueError, match="already holds a study; pass resume=True"):
        study.montecarlo(SHORT, n=2, seed=1, progress=False, out=out)
    assert out.read_bytes() == before
    with pytest.raises(ValueError, match="resume=True needs out="):
        study.montecarlo(SHORT, n=2, resume=True, progress=False)


@pytest.mark.parametrize("damage", ["garbage", "truncated"])
def test_a_damaged_results_file_is_a_clear_error_and_is_left_alone(tmp_path, damage):
    out = tmp_path / "mc.sqlite"
    study.montecarlo(SHORT, n=4, seed=1, progress=False, out=out)
    data = out.read_bytes()
    out.write_bytes(b"not a database " * 200 if damage == "garbage" else data[: len(data) // 2])
    broken = out.read_bytes()
    with pytest.raises(ValueError, match=rf"{out.name} (is not a readable quadsmc results file|is damaged)"):
        study.montecarlo(SHORT, n=4, seed=1, progress=False, out=out, resume=True)
    assert out.read_bytes() == broken


def test_sweep_resumes_too(tmp_path):
    grid = {"position.phi": [0.05, 0.1], "dt": [1e-4, 2e-4]}
    plain = study.sweep(SHORT, grid, controllers=["smc"], progress=False)
    out = tmp_path / "sweep.sqlite"
    study.sweep(SHORT, grid, controllers=["smc"], progress=False, out=out)
    resumed = study.sweep(SHORT, grid, controllers=["smc"], progress=False, out=out, resume=True)
    pd.testing.assert_frame_equal(plain, resumed)
    with pytest.raises(ValueError, match="grid differ"):
        study.sweep(SHORT, {"position.phi": [0.05]}, controllers=["smc"], progress=False, out=out, resume=True)


@pytest.mark.parametrize("sig,code,word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "SIGTERM")])
def test_a_signalled_command_stops_cleanly_and_resumes_to_the_same_table(tmp_path, sig, code, word):
    scen = tmp_path / "short.toml"
    scen.write_text(sf.dumps(sf.Study(SHORT, {k: q.default_controller(k) for k in q.PAPER_KINDS}, "short")))
    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "quadsmc", "montecarlo", "--n", "40", "--workers", "1", "--scenario", str(scen),
           "--out", str(out), "--no-figures", "--no-progress"]
    # the child gets the default SIGINT disposition whatever the runner's: a shell script that starts
    # the test suite in the background (nohup ... &) passes SIGINT on as ignored, and Python then
    # never raises KeyboardInterrupt
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    db = out / "montecarlo.sqlite"
    deadline = time.time() + 120
    while time.time() < deadline:  # wait until a chunk is on disk, then signal mid-study
        try:
            if db.exists() and len(read_results(db)) >= 8:
                break
        except Exception:  # the file is being created
            pass
        time.sleep(0.05)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    assert p.returncode == code, err
    kept = len(read_results(db))
    assert 8 <= kept < 160 and f"{word}: {kept} of 160 runs are stored" in err and "--resume" in err
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    resumed = pd.read_csv(out / "montecarlo.csv")
    resumed["status_detail"] = resumed["status_detail"].astype(object).fillna("")  # CSV has no empty string
    direct = study.montecarlo(SHORT, {k: q.default_controller(k) for k in q.PAPER_KINDS}, n=40, progress=False)
    pd.testing.assert_frame_equal(resumed, direct, check_dtype=False)


def test_a_lost_dask_worker_is_rescheduled_and_the_table_is_complete(tmp_path):
    distributed = pytest.importorskip("distributed")
    local = study.montecarlo(SHORT, n=16, seed=5, workers=1, progress=False)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    out = tmp_path / "mc.sqlite"
    killed = {}
    try:
        pids = client.run(os.getpid)

        def kill_one():
            deadline = time.time() + 120
            while time.time() < deadline:
                try:
                    if out.exists() and len(read_results(out)) >= 4:
                        break
                except Exception:
                    pass
                time.sleep(0.05)
            addr, pid = sorted(pids.items())[0]
            os.kill(pid, signal.SIGKILL)
            killed["pid"] = pid

        t = threading.Thread(target=kill_one)
        t.start()
        table = study.montecarlo(SHORT, n=16, seed=5, workers=1, progress=False, executor=client.get_executor(pure=False),
                                 chunk_size=4, out=out)
        t.join()
    finally:
        client.close()
        cluster.close()
    assert killed, "no worker was killed"
    pd.testing.assert_frame_equal(local, table)
    assert len(read_results(out)) == 64  # every run once: rescheduled, not lost or duplicated


def test_each_row_records_the_engine_that_computed_it_across_a_resume(tmp_path):
    out = tmp_path / "mc.sqlite"
    interrupted_after_first_chunk(lambda: study.montecarlo(SHORT, n=8, seed=4, controllers=["smc"], progress=False, out=out,
                                                           chunk_size=3, engine="scalar"))
    assert [r["engine"] for r in read_results(out)] == ["scalar"] * 3
    resumed = study.montecarlo(SHORT, n=8, seed=4, controllers=["smc"], progress=False, out=out, resume=True)
    # the first chunk keeps the engine it ran on; the rest ran on this machine's default
    assert list(resumed["engine"]) == ["scalar"] * 3 + [q.engine()] * 5
    assert list(study.montecarlo(SHORT, n=2, controllers=["smc"], progress=False)["engine"]) == [q.engine()] * 2
