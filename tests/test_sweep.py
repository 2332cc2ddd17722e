"""Sweeps: tidy tables, failure recording, kill-and-resume, Dask equals local."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vsaopt.core.errors import InputError
from vsaopt.run.sweeps import load_sweep, read_points, run_sweep

#: one worker (tests/conftest.py): det_one is solved once; end-to-end sweeps, run first
pytestmark = [pytest.mark.xdist_group("test_sweep"), pytest.mark.slow]

EXE = shutil.which("vsaopt", path=str(Path(sys.executable).parent)) or shutil.which("vsaopt")


def _sweep_file(tmp_path, body, name="s.toml"):
    p = tmp_path / name
    p.write_text('kind = "sweep"\ndescription = "test"\n' + body)
    return p


#: Six closed-form points. Without the baseline's OCP confirmation (400 intervals a point,
#: 85 % of these sweeps' time): the tests that run SMALL are of the sweep's mechanics
#: (tidy table, CLI, Dask equals local); the OCP's numbers across processes, kills,
#: resumes and Dask are those of DET below (test_warm_sweep_..., test_dask_lost_workers_...).
SMALL = """
[sweep]
problem = "paper-baseline"
fix_calibration = true
[sweep.grid]
"body.m_ball" = [0.0, 0.15, 0.3]
[sweep.zip]
"actuator.pulley_radius" = [0.05, 0.06]
[sweep.set]
"evaluation.grid_points" = 501
"ocp.confirm_baseline" = false
"""


def test_grid_times_zip_points_and_tidy_table(tmp_path):
    sw = load_sweep(str(_sweep_file(tmp_path, SMALL)))
    assert len(sw.points) == 6
    rows = run_sweep(sw, tmp_path / "out", progress=False)
    assert [r["index"] for r in rows] == list(range(6))
    assert all(r["status"] == "ok" for r in rows)
    # the release speed is held at the base problem's calibration for every point
    assert len({r["throw.release_speed"] for r in rows}) == 1
    # physics across points: link work = ball energy = m_ball * l^2 * w^2 / 2, linear in m
    e = [r["serial.link_work_J"] for r in rows if r["actuator.pulley_radius"] == 0.05]
    assert e[0] == pytest.approx(0.0, abs=1e-9)
    assert e[2] == pytest.approx(2 * e[1], rel=1e-9)


def test_failing_point_is_recorded_and_sweep_goes_on(tmp_path):
    body = """
[sweep]
problem = "paper-baseline"
[sweep.zip]
"calibration.target_energy_J" = [19.0, 1.0e6, 20.0]
[sweep.set]
"evaluation.grid_points" = 501
"""
    sw = load_sweep(str(_sweep_file(tmp_path, body)))
    rows = run_sweep(sw, tmp_path / "out", progress=False)
    assert [r["status"] == "ok" for r in rows] == [True, False, True]
    assert "calibration" in rows[1]["status"]


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        (
            '[sweep]\nproblem = "paper-baseline"\n[sweep.grid]\n"body.m_bal" = [0.1]\n',
            "did you mean",
        ),
        (  # the error names the sweep's point, not a command-line --set
            '[sweep]\nproblem = "paper-baseline"\n[sweep.grid]\n"body.m_bal" = [0.1]\n',
            r"point 0 \(body.m_bal = 0.1\): sweep point: unknown key body.m_bal",
        ),
        (
            '[sweep]\nproblem = "paper-baseline"\n[sweep.set]\n"throw.t_peak" = 0.3\n'
            '[sweep.grid]\n"body.m_ball" = [0.1]\n',
            r"with sweep.set throw.t_peak: throw times must satisfy",
        ),
        ('[sweep]\nproblem = "paper-baseline"\n[sweep.grid]\n"body.m_ball" = [-1.0]\n', "m_ball"),
        (
            '[sweep]\nproblem = "paper-baseline"\n[sweep.zip]\n"body.m_ball" = [0.1]\n'
            '"body.m_hand" = [0.4, 0.5]\n',
            "equal lengths",
        ),
        ('[sweep]\nproblem = "paper-baseline"\n', "needs"),
        ('[sweep]\nproblm = "paper-baseline"\n', "did you mean"),
        (
            '[sweep]\nproblem = "paper-baseline"\n[sweep.grid]\n"body.m_ball" = [0.1]\n'
            '[sweep.report]\nx = "body.m_ball"\ny = ["serial.energy_J"]\nyscale = "ln"\n',
            "yscale must be",
        ),
    ],
)
def test_bad_sweep_files(tmp_path, body, needle):
    with pytest.raises(InputError, match=needle):
        load_sweep(str(_sweep_file(tmp_path, body)))


def _slow_sweep(tmp_path, num):
    """A baseline sweep slow enough (fine grid: about 0.75 s a point) for a kill to land
    mid-way: the kill follows the second point within the 0.05 s poll (was 20001 points,
    1.2 s a point: only the resume got longer)."""
    body = f"""
[sweep]
problem = "paper-baseline"
fix_calibration = true
[sweep.grid]
"body.m_ball" = {{start = 0.0, stop = 0.5, num = {num}}}
[sweep.set]
"evaluation.grid_points" = 10001
"""
    return _sweep_file(tmp_path, body)


def _start(f, out, *extra, stderr=subprocess.DEVNULL):
    """Start `vsaopt sweep` and return once two points are on disk."""
    proc = subprocess.Popen(
        [EXE, "sweep", str(f), "--out", str(out), *extra],
        cwd=f.parent,
        stdout=subprocess.DEVNULL,
        stderr=stderr,
        text=True,
    )
    deadline = time.time() + 120
    while time.time() < deadline and len(read_points(out)) < 2:
        time.sleep(0.05)
    return proc


def _resume(f, out):
    return subprocess.run(
        [EXE, "sweep", str(f), "--out", str(out), "--resume"],
        cwd=f.parent,
        capture_output=True,
        text=True,
        timeout=300,
    )


#: Points of the slow sweeps that are killed: the kill lands once two points are on disk
#: (a point takes about a second, more on a loaded machine), so a few more than two leave
#: the remainder to resume; every further point only lengthens the resume (were 12 and 16,
#: then 8).
KILLED_POINTS = 6


def test_killed_sweep_resumes_each_point_once(tmp_path):
    f = _slow_sweep(tmp_path, KILLED_POINTS)
    out = tmp_path / "out"
    proc = _start(f, out)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = [r["point_id"] for r in read_points(out)]
    partial = len(before)
    assert 2 <= partial < KILLED_POINTS, (
        "the kill must land mid-sweep for this test to mean anything"
    )
    res = _resume(f, out)
    assert res.returncode == 0, res.stderr
    ids = [r["point_id"] for r in read_points(out)]
    assert len(ids) == KILLED_POINTS
    assert len(set(ids)) == KILLED_POINTS
    assert ids[:partial] == before  # finished points are kept, not recomputed


def test_unreachable_scheduler_writes_nothing(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")

    def refuse(address, timeout=None):
        raise OSError(f"Timed out trying to connect to {address}")

    monkeypatch.setattr(distributed, "Client", refuse)
    sw = load_sweep(str(_sweep_file(tmp_path, SMALL)))
    with pytest.raises(InputError, match="--scheduler tcp://nowhere:1: cannot connect"):
        run_sweep(sw, tmp_path / "out", scheduler="tcp://nowhere:1", progress=False)
    assert not (tmp_path / "out").exists()


def test_dask_local_cluster_equals_local(tmp_path):
    distributed = pytest.importorskip("distributed")
    sw = load_sweep(str(_sweep_file(tmp_path, SMALL)))
    local = run_sweep(sw, tmp_path / "local", workers=2, progress=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        dask = run_sweep(sw, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)

    def strip(rows):
        # wall-clock timings are the only fields allowed to differ
        return [
            {k: v for k, v in r.items() if k != "seconds" and not k.endswith("time_s")}
            for r in rows
        ]

    assert strip(dask) == strip(local)


def test_cli_sweep_and_table(tmp_path):
    f = _sweep_file(tmp_path, SMALL)
    res = subprocess.run(
        [EXE, "sweep", str(f), "--out", "o", "--workers", "2"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "[6/6]" in res.stderr  # plain progress lines when not a terminal
    for fmt, needle in (("md", "|---|"), ("csv", "index,point_id"), ("latex", r"\toprule")):
        t = subprocess.run(
            [EXE, "table", "o", "--format", fmt],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert t.returncode == 0
        assert needle in t.stdout
    rows = [json.loads(x) for x in (tmp_path / "o" / "points.jsonl").read_text().splitlines()]
    assert len(rows) == 6


def test_killed_worker_then_resume(tmp_path):
    psutil = pytest.importorskip("psutil")
    f = _slow_sweep(tmp_path, KILLED_POINTS)
    out = tmp_path / "out"
    proc = _start(f, out, "--workers", "2", stderr=subprocess.PIPE)
    kids = [
        c
        for c in psutil.Process(proc.pid).children(recursive=True)
        if "resource_tracker" not in " ".join(c.cmdline())
    ]
    assert kids, "the sweep must run worker processes"
    kids[-1].kill()
    _, err = proc.communicate(timeout=300)
    partial = len(read_points(out))
    assert partial < KILLED_POINTS, "the kill must land mid-sweep for this test to mean anything"
    assert proc.returncode == 1
    assert "rerun with --resume" in err
    assert "Traceback" not in err
    res = _resume(f, out)
    assert res.returncode == 0, res.stderr
    ids = [r["point_id"] for r in read_points(out)]
    assert sorted(ids) == sorted({p.point_id for p in load_sweep(str(f)).points})
    assert len(ids) == len(set(ids)) == KILLED_POINTS


# --- the numbers of a warm-started sweep do not depend on how it is run ------------------

#: A warm-started OCP sweep of 8 points; 16 intervals (the mesh is not the subject: the same
#: numbers however the sweep is run), where 30 cost a quarter more per point.

DET = """
[sweep]
problem = "optimal-stiffness"
warm_start = true
lanes = 2
[sweep.zip]
"throw.release_speed" = {start = 28.0, stop = 32.0, num = 8}
[sweep.set]
"ocp.objectives" = ["positive"]
"ocp.intervals" = 16
"ocp.serial_drives" = ["output"]
"ocp.studies" = false
"ocp.confirm_baseline" = false
"""


def _assert_same_points(a: Path, b: Path) -> None:
    """Same points, same numbers to 1e-9 relative, iteration counts and statuses equal."""
    pa = {r["point_id"]: r for r in read_points(a)}
    pb = {r["point_id"]: r for r in read_points(b)}
    assert pa.keys() == pb.keys()
    for pid, ra in pa.items():
        rb = pb[pid]
        assert ra.keys() == rb.keys(), pid
        for k, v in ra.items():
            if isinstance(v, float):
                assert v == pytest.approx(rb[k], rel=1e-9, abs=1e-12), (pid, k)
            else:
                assert v == rb[k], (pid, k)


def test_chains_are_fixed_by_the_definition():
    from vsaopt.run.sweeps import CHAIN, _chains, _jobs

    sw = load_sweep(str(Path(__file__).resolve().parents[1] / "problems" / "sweep-throughput.toml"))
    chains = _chains(sw, True)
    assert [p for c in chains for p in c] == list(sw.points)
    assert len(chains) == -(-len(sw.points) // CHAIN)
    # resume: a chain with a missing point is solved from its start, the finished points
    # before it are not recorded again; complete chains are not solved at all
    first = chains[0]
    done = {p.point_id for c in chains for p in c} - {first[3].point_id}
    jobs = _jobs(chains, done)
    assert len(jobs) == 1
    assert [p.index for p, _ in jobs[0]] == [p.index for p in first[:4]]
    assert [rec for _, rec in jobs[0]] == [False, False, False, True]
    assert _jobs(chains, {p.point_id for p in sw.points}) == []  # finished: nothing to do
    assert all(len(c) == 1 for c in _chains(sw, False))


@pytest.fixture(scope="module")
def det_one(tmp_path_factory):
    """DET run once, in this process on one worker: the reference every other way of
    running it (two workers, killed and resumed, Dask) must reproduce."""
    d = tmp_path_factory.mktemp("det")
    run_sweep(load_sweep(str(_sweep_file(d, DET))), d / "one", workers=1, progress=False)
    return d / "one"


def test_warm_sweep_same_numbers_for_workers_kills_and_resumes(tmp_path, det_one):
    f = _sweep_file(tmp_path, DET)
    sw = load_sweep(str(f))
    one, two = det_one, tmp_path / "two"
    run_sweep(sw, two, workers=2, progress=False)
    _assert_same_points(one, two)
    assert (one / "points.jsonl").read_bytes() == (two / "points.jsonl").read_bytes()
    # warm start is in use (else this test would mean nothing): a cold run iterates otherwise
    cold = tmp_path / "cold"
    run_sweep(sw, cold, warm_start=False, progress=False)
    it = "serial.positive.iterations"
    assert [r[it] for r in read_points(cold)] != [r[it] for r in read_points(one)]
    # killed twice, resumed each time (once with two workers): the same numbers
    out = tmp_path / "killed"
    psutil = pytest.importorskip("psutil")
    for extra in ((), ("--workers", "2")):
        proc = _start(f, out, *extra, "--resume")
        kids = psutil.Process(proc.pid).children(recursive=True)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        # no orphan worker keeps solving once the sweep's process is gone
        _, alive = psutil.wait_procs(kids, timeout=15)
        assert not alive
    partial = len(read_points(out))
    assert 2 <= partial < 8, "the kills must land mid-sweep for this test to mean anything"
    res = _resume(f, out)
    assert res.returncode == 0, res.stderr
    _assert_same_points(one, out)
    assert (one / "points.jsonl").read_bytes() == (out / "points.jsonl").read_bytes()


# --- Dask: a lost scheduler or lost workers stop the sweep in one line ------------------


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args):
    dask = shutil.which("dask", path=str(Path(sys.executable).parent))
    return subprocess.Popen(
        [dask, *args, "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


def _cluster():
    """A scheduler and one worker (no nanny) as separate processes; returns (addr, sched,
    worker) once the worker is registered."""
    distributed = pytest.importorskip("distributed")
    addr = f"tcp://127.0.0.1:{_free_port()}"
    sched = _dask("scheduler", "--host", "127.0.0.1", "--port", addr.rsplit(":", 1)[1])
    worker = _worker(addr)
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            with distributed.Client(addr, timeout="2s") as c:
                if c.scheduler_info()["workers"]:
                    return addr, sched, worker
        except OSError:
            pass
        time.sleep(0.5)
    _stop(sched, worker)
    pytest.fail("the Dask cluster did not start")


def _stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=30)


def _worker(addr):
    return _dask("worker", addr, "--no-nanny", "--nthreads", "1")


def _interrupted(proc, t_kill, what):
    _, err = proc.communicate(timeout=120)
    lines = [x for x in err.splitlines() if not x.startswith("[")]  # progress lines aside
    assert proc.returncode == 1, err
    assert len(lines) == 1, err
    assert what in lines[0]
    assert "finished points are kept, resume with --resume" in lines[0]
    assert "Traceback" not in err
    return time.time() - t_kill


def test_dask_lost_workers_stop_within_the_timeout_then_resume(tmp_path, det_one):
    addr, sched, worker = _cluster()
    env = os.environ | {"VSAOPT_DASK_TIMEOUT": "5"}
    try:
        f = _sweep_file(tmp_path, DET)
        out = tmp_path / "od"
        proc = subprocess.Popen(
            [EXE, "sweep", str(f), "--out", str(out), "--scheduler", addr],
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        deadline = time.time() + 120
        while time.time() < deadline and len(read_points(out)) < 2:
            time.sleep(0.05)
        _stop(worker)
        took = _interrupted(proc, time.time(), "no Dask worker left (for 5 s)")
        assert took < 5 + 30
        kept = len(read_points(out))
        assert 2 <= kept < 8, "the kill must land mid-sweep for this test to mean anything"
        worker = _worker(addr)
        res = subprocess.run(
            [EXE, "sweep", str(f), "--out", str(out), "--scheduler", addr, "--resume"],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=300,
            env=env,
        )
        assert res.returncode == 0, res.stderr
        _assert_same_points(det_one, out)
    finally:
        _stop(worker, sched)


def test_dask_lost_scheduler_is_one_line_and_keeps_points(tmp_path):
    addr, sched, worker = _cluster()
    try:
        f = _sweep_file(tmp_path, DET)
        out = tmp_path / "od"
        proc = subprocess.Popen(
            [EXE, "sweep", str(f), "--out", str(out), "--scheduler", addr],
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            env=os.environ | {"VSAOPT_DASK_TIMEOUT": "5"},
        )
        deadline = time.time() + 120
        while time.time() < deadline and len(read_points(out)) < 2:
            time.sleep(0.05)
        _stop(sched)
        took = _interrupted(proc, time.time(), "lost the Dask scheduler")
        assert took < 5 + 30
        assert len(read_points(out)) >= 2
    finally:
        _stop(worker, sched)


# --- solvers reused across points (ocp.reuse_solvers, vsaopt.ocp.cache) ------------------

#: Reuse builds the NLP with its data as parameters: the same discrete problem as the
#: plain build up to rounding (tests/test_ocp_cache.py checks that at the same points),
#: which moves Ipopt's path and, where the NLP has several local optima (the optimal
#: stiffness), may move it to another one: the two runs' optima are not compared. The
#: baseline OCP (Table I stiffness fixed, drives as constraints) has one optimum: its
#: energies agree to 1e-7 relative, 10x Ipopt's tol 1e-8 on the scaled problem.
REUSE_BASELINE_REL = 1e-7


def test_reused_solvers_same_numbers_for_workers_and_valid_against_plain(tmp_path):
    from vsaopt.ocp.cache import process_cache

    # four of DET's eight points: the reuse starts at the second
    body = DET.replace("warm_start = true", "warm_start = false").replace("num = 8", "num = 4")
    body += '"ocp.reuse_solvers" = true\n'
    sw = load_sweep(str(_sweep_file(tmp_path, body)))
    assert len(sw.points) == 4
    assert all(p.settings.ocp.reuse_solvers for p in sw.points)
    hits = process_cache().hits
    one, two = tmp_path / "one", tmp_path / "two"
    run_sweep(sw, one, workers=1, progress=False)
    assert process_cache().hits - hits >= 2 * (len(sw.points) - 1)  # an optimum per design
    run_sweep(sw, two, workers=2, progress=False)
    # the same points in the same order solved by the same functions: exactly the same
    assert (one / "points.jsonl").read_bytes() == (two / "points.jsonl").read_bytes()
    plain_body = body.replace('"ocp.reuse_solvers" = true', '"ocp.reuse_solvers" = false')
    plain_sw = load_sweep(str(_sweep_file(tmp_path, plain_body, "plain.toml")))
    plain = tmp_path / "plain"
    run_sweep(plain_sw, plain, workers=1, progress=False)
    compared = 0
    for ra, rb in zip(read_points(one), read_points(plain), strict=True):
        assert ra["status"] == rb["status"] == "ok"
        for d in ("antagonistic", "serial"):
            key = f"{d}.positive"
            # the closed form has no solver in it: bit for bit
            assert ra[f"{key}.baseline_closed_form_J"] == rb[f"{key}.baseline_closed_form_J"]
            base_a, base_b = ra[f"{key}.baseline_energy_J"], rb[f"{key}.baseline_energy_J"]
            assert base_a == pytest.approx(base_b, rel=REUSE_BASELINE_REL), key
            for r in (ra, rb):  # each optimum on its own: converged, and saves energy
                assert r[f"{key}.success"], (key, r[f"{key}.status"])
                assert r[f"{key}.optimal_energy_J"] < r[f"{key}.baseline_energy_J"], key
            compared += 1
    assert compared == 2 * len(sw.points)
