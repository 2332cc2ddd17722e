"""Hostile files and inputs: planted symbolic links, FIFOs, devices, huge sparse files,
deep extends chains, bad environment variables, wrong API types, sweeps that must not mix,
and SIGTERM during a write.

Each test is fast: sweeps run in this process with a stand-in solver (the points' numbers
are not what is tested), problems are the shipped ones.
"""

import contextlib
import os
import resource
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import vsaopt
from test_cli import EXE, assert_refused
from vsaopt import cli
from vsaopt.config.problem import EXTENDS_MAX, load, read_toml
from vsaopt.core.errors import InputError
from vsaopt.run import sweeps
from vsaopt.run.sweep_store import read_points
from vsaopt.run.sweeps import load_sweep, run_sweep

SWEEP = """kind = "sweep"
description = "small"
[sweep]
problem = "paper-baseline"
[sweep.zip]
"throw.release_speed" = [20.0, 30.0]
[sweep.set]
"evaluation.grid_points" = 501
"""


@pytest.fixture(autouse=True)
def _cli_state_restored():
    """cli.main run in this process sets np.seterr(all="ignore") and PYTHONWARNINGS=ignore
    (for the worker processes it spawns) for the rest of the process: both are restored
    after each test, so that no later test of this process (which ones follow depends on
    the xdist worker and the order) runs with numpy's warnings silenced."""
    import numpy as np

    err, env = np.geterr(), os.environ.get("PYTHONWARNINGS")
    yield
    np.seterr(**err)
    if env is None:
        os.environ.pop("PYTHONWARNINGS", None)
    else:
        os.environ["PYTHONWARNINGS"] = env


@pytest.fixture
def fake_solver(monkeypatch):
    """Sweep points solved by a stand-in (no OCP); returns the list of solved speeds."""
    calls = []

    def solve_point(name, settings, warm=None):
        calls.append(settings.throw.release_speed)
        row = {"serial.energy_J": 2.0 * settings.throw.release_speed}
        return {"row": row, "status": "ok", "warm": None, "seconds": 0.0}

    monkeypatch.setattr(sweeps, "solve_point", solve_point)
    return calls


def _main(capsys, *args) -> tuple[int, str, str]:
    code = cli.main([*map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err: str, needle: str) -> None:
    assert needle in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err


def _limited(gib: int = 3):
    """preexec_fn: an address-space limit, so that an unbounded read fails fast."""

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (gib << 30, gib << 30))

    return limit


# --- 1. no symbolic link followed inside an output or sweep directory ----------------------


@pytest.mark.parametrize("name", ["table.md", "table.csv", ".points.jsonl.tmp", "points.jsonl"])
def test_sweep_never_writes_through_a_planted_link(tmp_path, capsys, fake_solver, name):
    """A link planted in --out, to a file outside (existing or not yet), is replaced or
    refused, its target never written."""
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "o"
    out.mkdir()
    victim, absent = tmp_path / "victim.txt", tmp_path / "absent.txt"
    victim.write_text("precious\n")
    (out / name).symlink_to(victim)
    (out / "timings.jsonl").symlink_to(absent)  # dangling: writing would create it
    code, _, err = _main(capsys, "sweep", tmp_path / "s.toml", "--out", out)
    assert code == 0, err
    assert victim.read_text() == "precious\n"
    assert not absent.exists()
    assert len(read_points(out)) == 2


def test_resume_refuses_a_linked_points_jsonl(tmp_path, capsys, fake_solver):
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "o"
    out.mkdir()
    victim = tmp_path / "victim.jsonl"
    victim.write_text("")
    (out / "points.jsonl").symlink_to(victim)
    code, _, err = _main(capsys, "sweep", tmp_path / "s.toml", "--out", out, "--resume")
    assert code == 2
    _one_line(err, "is a symbolic link")
    assert victim.read_text() == ""
    assert fake_solver == []


def test_table_does_not_print_a_linked_table_csv(tmp_path, capsys):
    secret = tmp_path / "secret.csv"
    secret.write_text("user,password\nroot,hunter2\n")
    d = tmp_path / "d"
    d.mkdir()
    (d / "table.csv").symlink_to(secret)
    code, out, err = _main(capsys, "table", d)
    assert code == 2
    assert out == ""
    _one_line(err, "table.csv: result table is a symbolic link")
    assert "hunter2" not in err


# --- 2. bounded reads of regular files only ------------------------------------------------


def test_list_survives_a_fifo_and_dev_zero_among_problems(tmp_path):
    probs = tmp_path / "probs"
    probs.mkdir()
    (probs / "good.toml").write_text('description = "fine"\n')
    os.mkfifo(probs / "fifo.toml")
    (probs / "zero.toml").symlink_to("/dev/zero")
    env = os.environ | {"VSAOPT_PROBLEMS": str(probs)}
    proc = subprocess.run(
        [EXE, "list"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        timeout=20,
        preexec_fn=_limited(),
    )
    assert proc.returncode == 0, proc.stderr
    kinds = {line.split()[0]: line.split()[1] for line in proc.stdout.splitlines()}
    assert kinds == {"fifo": "invalid", "good": "baseline", "zero": "invalid"}


@pytest.fixture
def deadline():
    """Fail, rather than hang or exhaust memory, a read that never ends: a FIFO opened for
    reading (an alarm), /dev/zero read whole (an address-space limit 1 GiB above now)."""

    def expired(signum, frame):
        raise TimeoutError("blocked on a read")

    previous = signal.signal(signal.SIGALRM, expired)
    limits = resource.getrlimit(resource.RLIMIT_AS)
    vsize = int(Path("/proc/self/statm").read_text().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    soft = vsize + (1 << 30)
    if limits[1] == resource.RLIM_INFINITY or soft < limits[1]:
        resource.setrlimit(resource.RLIMIT_AS, (soft, limits[1]))
    signal.alarm(10)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        resource.setrlimit(resource.RLIMIT_AS, limits)


@pytest.mark.parametrize("make", ["fifo", "dev-zero", "directory"])
def test_read_toml_and_read_csv_refuse_non_regular_files(tmp_path, deadline, make):
    from vsaopt.physics.trajectory import read_csv

    for name in ("p.toml", "t.csv"):
        p = tmp_path / name
        if make == "fifo":
            os.mkfifo(p)
        elif make == "dev-zero":
            p.symlink_to("/dev/zero")
        else:
            p.mkdir()
    with pytest.raises(InputError, match="expected a regular file"):
        read_toml(tmp_path / "p.toml")
    with pytest.raises(InputError, match="expected a regular file"):
        read_csv(tmp_path / "t.csv")


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="needs /proc")
def test_size_caps_count_the_bytes_read_not_st_size(monkeypatch):
    """/proc files report st_size 0 and hold more: the cap holds by what is read."""
    from vsaopt.config import problem
    from vsaopt.physics import trajectory

    assert os.stat("/proc/self/maps").st_size == 0
    monkeypatch.setattr(problem, "TOML_MAX_BYTES", 100)
    monkeypatch.setattr(trajectory, "CSV_MAX_BYTES", 100)
    with pytest.raises(InputError, match="more than 100 bytes"):
        read_toml(Path("/proc/self/maps"))
    with pytest.raises(InputError, match="more than 100 bytes"):
        trajectory.read_csv("/proc/self/maps")


def test_a_4_gib_sparse_points_jsonl_is_refused_not_read(tmp_path):
    d = tmp_path / "o"
    d.mkdir()
    with (d / "points.jsonl").open("wb") as fh:
        fh.truncate(4 << 30)
    proc = subprocess.run(
        [EXE, "table", "o"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=30,
        preexec_fn=_limited(),
    )
    assert_refused(proc, "points.jsonl: sweep record file of 4294967296 bytes, more than")


# --- 3. extends chains ---------------------------------------------------------------------


def test_extends_chain_depth_is_limited(tmp_path):
    n = 1200  # deeper than Python's recursion limit
    for i in range(n):
        body = f'extends = "p{i + 1}"\n' if i < n - 1 else 'extends = "paper-baseline"\n'
        (tmp_path / f"p{i}.toml").write_text(body)
    with pytest.raises(InputError) as exc:
        load(str(tmp_path / "p0.toml"))
    msg = str(exc.value)
    assert f"more than {EXTENDS_MAX} levels deep" in msg
    assert "p0 -> p1 -> p2 -> ..." in msg
    assert "\n" not in msg
    # a chain within the limit loads
    (tmp_path / f"p{EXTENDS_MAX - 1}.toml").write_text('extends = "paper-baseline"\n')
    assert load(str(tmp_path / "p0.toml")).name == "p0"


# --- 4. environment variables --------------------------------------------------------------


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "0", "abc"])
def test_bad_dask_timeout_is_refused_before_connecting(tmp_path, capsys, monkeypatch, value):
    monkeypatch.setenv("VSAOPT_DASK_TIMEOUT", value)
    (tmp_path / "s.toml").write_text(SWEEP)
    args = ("sweep", tmp_path / "s.toml", "--scheduler", "tcp://127.0.0.1:9", "--out", tmp_path)
    code, _, err = _main(capsys, *args)
    assert code == 2
    _one_line(err, f"VSAOPT_DASK_TIMEOUT={value!r}: expected a finite, positive number of seconds")


def test_dask_timeout_reads_a_good_value(monkeypatch):
    from vsaopt.run.sweep_workers import DASK_LOST_TIMEOUT_S, dask_timeout

    monkeypatch.setenv("VSAOPT_DASK_TIMEOUT", "5")
    assert dask_timeout() == 5.0
    monkeypatch.delenv("VSAOPT_DASK_TIMEOUT")
    assert dask_timeout() == DASK_LOST_TIMEOUT_S


def test_vsaopt_problems_must_be_a_directory(tmp_path, capsys, monkeypatch):
    (tmp_path / "f").write_text("")
    monkeypatch.setenv("VSAOPT_PROBLEMS", str(tmp_path / "f"))
    code, out, err = _main(capsys, "list")
    assert code == 2
    assert out == ""
    _one_line(err, "VSAOPT_PROBLEMS=")


# --- 5. the Python API ---------------------------------------------------------------------


def test_api_load_problem_takes_a_path():
    from vsaopt.config.problem import shipped_problems

    prob = vsaopt.load_problem(shipped_problems() / "paper-baseline.toml")
    assert prob.name == "paper-baseline"


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: vsaopt.load_problem(None), "name_or_path"),
        (lambda: vsaopt.load_problem(123), "name_or_path"),
        (lambda: vsaopt.load_problem("paper-baseline", [("throw", 1)]), "overrides"),
        (lambda: vsaopt.solve(123), "problem"),
        (lambda: vsaopt.sweep("sweep-ball-mass", workers="2"), "workers"),
        (lambda: vsaopt.sweep(None), "name_or_path"),
    ],
)
def test_api_wrong_types_are_type_errors_naming_the_argument(call, needle):
    with pytest.raises(TypeError, match=f"^{needle}: expected"):
        call()


def test_api_bad_values_are_input_errors(tmp_path, monkeypatch):
    def no_solve(*a, **k):
        raise AssertionError("solved before the arguments were checked")

    monkeypatch.setattr("vsaopt.run.runner.run_problem", no_solve)
    monkeypatch.setattr(sweeps, "run_sweep", no_solve)
    with pytest.raises(InputError, match=r"^workers must be an integer in 1\.\.256"):
        vsaopt.sweep("sweep-ball-mass", workers=0)
    with pytest.raises(InputError, match="^overrides: unknown key throw.release_sped"):
        vsaopt.load_problem("paper-baseline", {"throw": {"release_sped": 1.0}})
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "out"
    with pytest.raises(InputError, match=f"^out {bad}: "):
        vsaopt.solve("paper-baseline", out=bad)
    with pytest.raises(InputError, match=f"^out {bad}: "):
        vsaopt.sweep("sweep-ball-mass", out=bad)


# --- 6. sweeps that cannot mix -------------------------------------------------------------


def test_point_id_hashes_the_resolved_settings(tmp_path):
    """Two sweeps with the same overrides on base problems that differ: other point ids."""
    ids = []
    for base, grid in (("b1", 501), ("b2", 601)):
        (tmp_path / f"{base}.toml").write_text(
            f'extends = "paper-baseline"\n[evaluation]\ngrid_points = {grid}\n'
        )
        body = SWEEP.replace('"paper-baseline"', f'"{base}"').split("[sweep.set]")[0]
        (tmp_path / f"s{base}.toml").write_text(body)
        ids.append([p.point_id for p in load_sweep(str(tmp_path / f"s{base}.toml")).points])
    assert ids[0][0] != ids[1][0]
    assert ids[0][1] != ids[1][1]


def test_resume_refuses_points_of_another_sweep(tmp_path, capsys, fake_solver):
    (tmp_path / "a.toml").write_text(SWEEP)
    (tmp_path / "b.toml").write_text(SWEEP.replace("= 501", "= 601"))
    out = tmp_path / "o"
    assert _main(capsys, "sweep", tmp_path / "a.toml", "--out", out)[0] == 0
    before = (out / "points.jsonl").read_bytes()
    code, _, err = _main(capsys, "sweep", tmp_path / "b.toml", "--out", out, "--resume")
    assert code == 2
    _one_line(err, "2 of its 2 record(s) are not points of sweep b as now defined")
    assert (out / "points.jsonl").read_bytes() == before
    assert fake_solver == [20.0, 30.0]


def test_complete_last_record_without_newline_is_kept(tmp_path, fake_solver):
    (tmp_path / "s.toml").write_text(SWEEP)
    sw, out = load_sweep(str(tmp_path / "s.toml")), tmp_path / "o"
    rows = run_sweep(sw, out, progress=False)
    store = out / "points.jsonl"
    full = store.read_bytes()
    store.write_bytes(full.rstrip(b"\n"))
    again = run_sweep(sw, out, resume=True, progress=False)
    assert fake_solver == [20.0, 30.0]  # nothing solved again
    assert again == rows
    assert store.read_bytes() == full


def test_torn_last_record_is_still_recomputed(tmp_path, fake_solver):
    (tmp_path / "s.toml").write_text(SWEEP)
    sw, out = load_sweep(str(tmp_path / "s.toml")), tmp_path / "o"
    rows = run_sweep(sw, out, progress=False)
    store = out / "points.jsonl"
    full = store.read_bytes()
    store.write_bytes(full[: len(full) - 10])
    assert run_sweep(sw, out, resume=True, progress=False) == rows
    assert store.read_bytes() == full


@pytest.mark.parametrize(
    ("report", "needle"),
    [
        ('x = "body.m_ball"\ny = ["serial.energy_J"]\n', "sweep.report.x must name a swept key"),
        ('x = "throw.release_speed"\ny = "serial.energy_J"\n', "sweep.report.y must be a list"),
        ('x = "throw.release_speed"\ny = ["a"]\nyscale = "cubic"\n', "yscale must be"),
        ('x = "throw.release_speed"\ny = ["a"]\nratio = [1, 2]\n', "ratio must be"),
    ],
)
def test_bad_report_fails_before_anything_is_solved(tmp_path, capsys, monkeypatch, report, needle):
    def no_calibration(*a, **k):
        raise AssertionError("calibrated before the report was checked")

    monkeypatch.setattr("vsaopt.run.sweeps.calibrated", no_calibration)  # injected by run.sweeps
    monkeypatch.setattr(sweeps, "solve_point", no_calibration)
    body = SWEEP.replace("[sweep]\n", "[sweep]\nfix_calibration = true\n")
    (tmp_path / "s.toml").write_text(body + "[sweep.report]\n" + report)
    code, _, err = _main(capsys, "sweep", tmp_path / "s.toml", "--out", tmp_path / "o")
    assert code == 2
    _one_line(err, needle)
    assert not (tmp_path / "o").exists()


# --- 7. faults -----------------------------------------------------------------------------

_KILLED_WRITE = """
import os, signal, sys, time
import vsaopt.reports.baseline as baseline
from vsaopt import cli

real = baseline.write_atomically

def write_atomically(out_dir, writer):
    def killed(tmp):
        writer(tmp)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(10)
    real(out_dir, killed)

baseline.write_atomically = write_atomically
sys.exit(cli.main(sys.argv[1:]))
"""


def test_sigterm_during_solve_out_leaves_no_temporary_directory(tmp_path):
    out = tmp_path / "D"
    out.mkdir()
    (out / "old.txt").write_text("old\n")
    args = ["solve", "paper-baseline", "--no-figures", "--out", str(out)]
    args += ["--set", "evaluation.grid_points=501", "--set", "ocp.confirm_baseline=false"]
    args += ["--set", "evaluation.readings=false"]
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_KILLED_WRITE), *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
        env=os.environ | {"MPLBACKEND": "Agg"},
    )
    assert proc.returncode == 143, proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == "vsaopt: terminated"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]


class Killed(Exception):
    """A kill, simulated."""


def test_write_atomically_swaps_the_whole_directory(tmp_path, monkeypatch):
    """Killed while the new files go in, the output directory is the old one or the new
    one, never a mix; the files a user keeps there survive; no temporary is left."""
    from vsaopt.reports.common import write_atomically

    out = tmp_path / "D"
    out.mkdir()
    for name in ("a.txt", "b.txt", "c.txt"):
        (out / name).write_text("old\n")
    (out / "mine.txt").write_text("the user's\n")
    old = {p.name: p.read_text() for p in out.iterdir()}
    new = {"a.txt": "new\n", "b.txt": "new\n", "c.txt": "new\n", "mine.txt": "the user's\n"}

    def writer(tmp):
        for name in ("a.txt", "b.txt", "c.txt"):
            (tmp / name).write_text("new\n")

    real_replace = os.replace

    def replace_then_die(src, dst):
        real_replace(src, dst)
        if Path(dst).parent == out:
            raise Killed  # after the first file moved in

    monkeypatch.setattr(os, "replace", replace_then_die)
    with contextlib.suppress(Killed):
        write_atomically(out, writer)
    assert {p.name: p.read_text() for p in out.iterdir()} in (old, new)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]
