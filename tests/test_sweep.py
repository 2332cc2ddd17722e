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

from vsaopt.errors import InputError
from vsaopt.sweeps import load_sweep, read_points, run_sweep

EXE = shutil.which("vsaopt", path=str(Path(sys.executable).parent)) or shutil.which("vsaopt")


def _sweep_file(tmp_path, body, name="s.toml"):
    p = tmp_path / name
    p.write_text('kind = "sweep"\ndescription = "test"\n' + body)
    return p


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
    """A baseline sweep slow enough (fine grid) for a kill to land mid-way."""
    body = f"""
[sweep]
problem = "paper-baseline"
fix_calibration = true
[sweep.grid]
"body.m_ball" = {{start = 0.0, stop = 0.5, num = {num}}}
[sweep.set]
"evaluation.grid_points" = 20001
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


def test_killed_sweep_resumes_each_point_once(tmp_path):
    f = _slow_sweep(tmp_path, 12)
    out = tmp_path / "out"
    proc = _start(f, out)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = [r["point_id"] for r in read_points(out)]
    partial = len(before)
    assert 2 <= partial < 12, "the kill must land mid-sweep for this test to mean anything"
    res = _resume(f, out)
    assert res.returncode == 0, res.stderr
    ids = [r["point_id"] for r in read_points(out)]
    assert len(ids) == 12
    assert len(set(ids)) == 12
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
    f = _slow_sweep(tmp_path, 16)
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
    assert partial < 16, "the kill must land mid-sweep for this test to mean anything"
    assert proc.returncode == 1
    assert "rerun with --resume" in err
    assert "Traceback" not in err
    res = _resume(f, out)
    assert res.returncode == 0, res.stderr
    ids = [r["point_id"] for r in read_points(out)]
    assert sorted(ids) == sorted({p.point_id for p in load_sweep(str(f)).points})
    assert len(ids) == len(set(ids)) == 16
