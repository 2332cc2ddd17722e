"""Hostile input through the console script: each case of issue 11, and more.

The contract: exit code 2, exactly one line on stderr naming the field and the expected
form, no traceback, nothing on stdout, nothing written (the working directory holds the same
files afterwards), and no echo of long or secret-looking content.
"""

import json
import subprocess

import pytest

from test_cli import EXE, assert_refused, run

SECRET = "API_TOKEN=sk_live_0123456789abcdefABCDEF"
GOOD_CSV = "t_s,theta_deg\n" + "".join(f"{i * 0.01:.2f},{i * 0.5}\n" for i in range(31))
#: Two closed-form points (the sweeps run to completion are about resuming; the baseline's
#: OCP confirmation, most of their time, is tested by test_sweep's DET sweeps).
SWEEP = """kind = "sweep"
description = "small"
[sweep]
problem = "paper-baseline"
[sweep.zip]
"throw.release_speed" = [20.0, 30.0]
[sweep.set]
"evaluation.grid_points" = 501
"ocp.confirm_baseline" = false
"""


def _csv(rows: list[str], header="t_s,theta_deg") -> str:
    return header + "\n" + "\n".join(rows) + "\n"


def _ramp(cell=lambda i: f"{i * 0.5}") -> str:
    return _csv([f"{i * 0.01:.2f},{cell(i)}" for i in range(31)])


def _sweep(body: str) -> str:
    return 'kind = "sweep"\ndescription = "t"\n[sweep]\nproblem = "paper-baseline"\n' + body


def _snapshot(d):
    return sorted((str(p.relative_to(d)), p.stat().st_size) for p in d.rglob("*"))


#: (files to write, command line, needle in the one error line)
CASES = {
    # security: names are slugs, extends stays beside the file or among named problems
    "name-absolute": ({"p.toml": 'name = "/tmp/vsaopt-x"\n'}, ["solve", "p.toml"], "name must be"),
    "name-dotdot": ({"p.toml": 'name = "../../x"\n'}, ["solve", "p.toml"], "name must be a plain"),
    "name-300": ({"p.toml": f'name = "{"a" * 300}"\n'}, ["solve", "p.toml"], "at most 64"),
    "set-name": ({}, ["solve", "paper-baseline", "--set", "name=../../x"], "name must be"),
    "set-name-empty": ({}, ["solve", "paper-baseline", "--set", 'name=""'], "name must be"),
    "file-name-not-slug": ({"a b.toml": ""}, ["solve", "a b.toml"], "not a valid problem name"),
    "extends-abs": (
        {"p.toml": 'extends = "/work/main/problems/paper-baseline"\n'},
        ["solve", "p.toml"],
        "extends must be a problem name",
    ),
    "extends-dotdot": (
        {"p.toml": 'extends = "../paper-baseline"\n'},
        ["solve", "p.toml"],
        "extends must be",
    ),
    "sweep-name": (
        {"s.toml": SWEEP.replace("description", 'name = "../x"\ndescription', 1)},
        ["sweep", "s.toml"],
        "name must",
    ),
    "sweep-problem-path": (
        {"s.toml": SWEEP.replace('"paper-baseline"', '"/etc/passwd"')},
        ["sweep", "s.toml"],
        "sweep.problem must name the base problem",
    ),
    # sizes and physical ranges, checked at load time
    "grid-points": (
        {},
        ["solve", "paper-baseline", "--set", "evaluation.grid_points=4000000000"],
        "evaluation.grid_points must be an integer >= 101 and <= 200001",
    ),
    "intervals": (
        {},
        ["solve", "optimal-stiffness", "--set", "ocp.intervals=100000000"],
        "ocp.intervals must be an integer >= 10 and <= 10000",
    ),
    "sizing-material": (
        {},
        ["solve", "realizable-designs", "--set", "sizing.material=unobtainium"],
        "sizing.material must be one of music-wire, chrome-silicon",
    ),
    "sizing-count": (
        {},
        ["solve", "realizable-designs", "--set", "sizing.max_springs_in_parallel=0"],
        "sizing.max_springs_in_parallel must be an integer >= 1 and <= 16",
    ),
    "sizing-margin": (
        {},
        ["solve", "realizable-designs", "--set", "sizing.limit_margin=0.9"],
        "sizing.limit_margin must be a number in [0, 0.4]",
    ),
    "motors-motor": (
        {},
        ["solve", "motor-limited-designs", "--set", "motors.motor=perpetuum"],
        "motors.motor must be one of none, maxon-re40-148867",
    ),
    "motors-counts": (
        {},
        ["solve", "motor-limited-designs", "--set", "motors.counts=[64, 32]"],
        "motors.counts must be a strictly increasing list of integers in [1, 4096]",
    ),
    "motors-regen": (
        {},
        ["solve", "motor-limited-designs", "--set", "motors.regen_efficiency=1.5"],
        "motors.regen_efficiency must be a number in [0, 1]",
    ),
    "motors-starts": (
        {},
        ["solve", "motor-limited-designs", "--set", "motors.starts=0"],
        "motors.starts must be an integer >= 1 and <= 16",
    ),
    "sweep-num": (
        {
            "s.toml": _sweep(
                '[sweep.grid]\n"body.m_ball" = {start = 0, stop = 1, num = 100000000}\n'
            )
        },
        ["sweep", "s.toml"],
        "num must be an integer in 1..10000",
    ),
    "sweep-points": (
        {
            "s.toml": _sweep(
                '[sweep.grid]\n"body.m_ball" = {start = 0, stop = 1, num = 200}\n'
                '"body.m_hand" = {start = 0.1, stop = 1, num = 200}\n'
            )
        },
        ["sweep", "s.toml"],
        "40000 points, more than 10000",
    ),
    "release-speed": (
        {},
        ["solve", "paper-baseline", "--set", "throw.release_speed=1e300"],
        "throw.release_speed must be a number > 0 and <= 500 [rad/s]",
    ),
    "mass-huge": ({}, ["solve", "paper-baseline", "--set", "body.m_hand=1e300"], "<= 100 [kg]"),
    "csv-angle-huge": (
        {"t.csv": _ramp(lambda i: "1e300")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "outside [-2pi, 2pi] rad",
    ),
    "csv-time-step-tiny": (
        {"t.csv": _csv([f"{i * 1e-9:.12f},{i * 0.1:.1f}" for i in range(31)], "t_s,theta_rad")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "time steps must be >=",
    ),
    # CSV cells: plain numbers only
    "csv-underscore": (
        {"t.csv": _ramp(lambda i: "1_0")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "'1_0' is not a number",
    ),
    "csv-huge-cell": (
        {"t.csv": _csv(["0," + "1" * 1_000_000, "0.1,2"])},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "cannot read trajectory file",
    ),
    "csv-long-cell": (
        {"t.csv": _csv(["0," + "1" * 100, "0.1,2"])},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "a cell of 100 characters",
    ),
    "csv-hex": (
        {"t.csv": _ramp(lambda i: "0x10")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "is not a number",
    ),
    "csv-inf": (
        {"t.csv": _ramp(lambda i: "inf")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "not finite",
    ),
    "csv-two-units": (
        {"t.csv": GOOD_CSV.replace("theta_deg", "theta_rad_from_deg")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "names 2 units (deg, rad)",
    ),
    "csv-two-time-units": (
        {"t.csv": GOOD_CSV.replace("t_s", "t_ms_or_s")},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "time column header 't_ms_or_s' names 2 units",
    ),
    "csv-not-utf8": (
        {"t.csv": b"t_s,theta_deg\n\xff\xfe,1\n0.1,2\n"},
        ["solve", "paper-baseline", "--trajectory", "t.csv"],
        "cannot read trajectory file",
    ),
    # empty strings are not "use the default"
    "toml-csv-empty": ({"p.toml": '[trajectory]\ncsv = ""\n'}, ["solve", "p.toml"], "non-empty"),
    "set-csv-empty": (
        {},
        ["solve", "paper-baseline", "--set", 'trajectory.csv=""'],
        "trajectory.csv must be a non-empty path",
    ),
    "trajectory-empty": ({}, ["solve", "paper-baseline", "--trajectory", ""], "--trajectory:"),
    "out-empty": ({}, ["solve", "paper-baseline", "--out", ""], "--out: expected a path"),
    "sweep-out-empty": ({"s.toml": SWEEP}, ["sweep", "s.toml", "--out", ""], "--out: expected"),
    "out-300": ({}, ["solve", "paper-baseline", "--out", "d" * 300], "component of 300 bytes"),
    "out-long": ({}, ["solve", "paper-baseline", "--out", "d/" * 600], "at most 1024 bytes"),
    "problem-empty": ({}, ["solve", ""], "expected a problem name"),
    "table-empty": ({}, ["table", ""], "dir: expected a path"),
    "root-empty": ({}, ["publish", "--root", ""], "--root: expected a path"),
    # sweep definitions
    "fix-calibration-string": (
        {"s.toml": SWEEP.replace("[sweep.zip]", 'fix_calibration = "false"\n[sweep.zip]')},
        ["sweep", "s.toml"],
        "sweep.fix_calibration must be true or false, got 'false'",
    ),
    "fix-calibration-yes": (
        {"s.toml": SWEEP.replace("[sweep.zip]", 'fix_calibration = "yes"\n[sweep.zip]')},
        ["sweep", "s.toml"],
        "sweep.fix_calibration must be true or false",
    ),
    "grid-duplicates": (
        {"s.toml": _sweep('[sweep.grid]\n"body.m_ball" = [0.1, 0.1]\n')},
        ["sweep", "s.toml"],
        "lists the value 0.1 twice",
    ),
    "grid-duplicates-int-float": (
        {"s.toml": _sweep('[sweep.grid]\n"body.m_ball" = [1, 1.0]\n')},
        ["sweep", "s.toml"],
        "twice",
    ),
    "grid-and-zip": (
        {
            "s.toml": _sweep(
                '[sweep.grid]\n"body.m_ball" = [0.1, 0.2]\n[sweep.zip]\n"body.m_ball" = [0.3]\n'
            )
        },
        ["sweep", "s.toml"],
        "body.m_ball is in both [sweep.grid] and [sweep.zip]",
    ),
    "grid-and-set": (
        {
            "s.toml": _sweep(
                '[sweep.grid]\n"body.m_ball" = [0.1]\n[sweep.set]\n"body.m_ball" = 0.3\n'
            )
        },
        ["sweep", "s.toml"],
        "in both [sweep.grid] and [sweep.set]",
    ),
    "grid-start-string": (
        {"s.toml": _sweep('[sweep.grid]\n"body.m_ball" = {start = "a", stop = 1, num = 3}\n')},
        ["sweep", "s.toml"],
        "sweep.grid.body.m_ball.start must be a number",
    ),
    "grid-num-bool": (
        {"s.toml": _sweep('[sweep.grid]\n"body.m_ball" = {start = 0, stop = 1, num = true}\n')},
        ["sweep", "s.toml"],
        "num must be an integer",
    ),
    "grid-not-table": ({"s.toml": _sweep("grid = 3\n")}, ["sweep", "s.toml"], "sweep.grid must be"),
    "grid-bad-key": (
        {"s.toml": _sweep('[sweep.grid]\n"m_ball" = [0.1]\n')},
        ["sweep", "s.toml"],
        'must be a "section.key" name',
    ),
    "grid-secret-value": (
        {"s.toml": _sweep(f'[sweep.grid]\n"body.m_ball" = ["{SECRET}"]\n')},
        ["sweep", "s.toml"],
        "body.m_ball must be a number",
    ),
    "lanes-zero": (
        {"s.toml": SWEEP.replace("[sweep.zip]", "lanes = 0\n[sweep.zip]")},
        ["sweep", "s.toml"],
        "sweep.lanes must be an integer in 1..2",
    ),
    "scheduler-not-url": (
        {"s.toml": SWEEP},
        ["sweep", "s.toml", "--scheduler", "not a url"],
        "expected a Dask scheduler address",
    ),
    "scheduler-port": (
        {"s.toml": SWEEP},
        ["sweep", "s.toml", "--scheduler", "tcp://localhost:99999"],
        "port must be in 1..65535",
    ),
    "scheduler-and-workers": (
        {"s.toml": SWEEP},
        ["sweep", "s.toml", "--scheduler", "tcp://localhost:8786", "--workers", "2"],
        "--workers: local processes do not apply with --scheduler",
    ),
    "workers-huge": ({"s.toml": SWEEP}, ["sweep", "s.toml", "--workers", "100000"], "1..256"),
    "workers-zero": ({"s.toml": SWEEP}, ["sweep", "s.toml", "--workers", "0"], "1..256"),
    # other hostile values
    "description-newline": (
        {"p.toml": 'description = "a\\nb"\n'},
        ["solve", "p.toml"],
        "description must be a one-line text",
    ),
    "theta-push": (
        {},
        ["solve", "paper-baseline", "--set", "throw.theta_push=1e9"],
        "throw.theta_push must be a number in [-2pi, 2pi] [rad]",
    ),
    "set-no-key": ({}, ["solve", "paper-baseline", "--set", ".=3"], "expected section.key=value"),
    "set-huge": ({}, ["solve", "paper-baseline", "--set", "body.m_ball=" + "1" * 5000], "--set"),
    "toml-deep": (
        {"p.toml": "a = " + "[" * 100000 + "\n"},
        ["solve", "p.toml"],
        "nested too deeply",
    ),
    "toml-deep-table": (
        {"p.toml": "x = " + "{a = " * 5000 + "\n"},
        ["show", "p.toml"],
        "nested too deeply",
    ),
    "sweep-deep": (
        {"s.toml": 'kind = "sweep"\na = ' + "[" * 100000 + "\n"},
        ["sweep", "s.toml"],
        "nested too deeply",
    ),
    "toml-huge": (
        {"p.toml": "# " + "x" * 2_000_000 + "\n"},
        ["solve", "p.toml"],
        "more than 1000000",
    ),
    "set-deep": ({}, ["solve", "paper-baseline", "--set", "body.m_ball=" + "[" * 1000], "m_ball"),
    "toml-int-5000-digits": (
        {"p.toml": "[body]\nm_ball = 1" + "0" * 5000 + "\n"},
        ["solve", "p.toml"],
        "a number too long",
    ),
    "set-int-400-digits": (
        {},
        ["solve", "paper-baseline", "--set", "body.m_ball=1" + "0" * 400],
        "got a number of 401 digits",
    ),
    "sweep-int-400-digits": (
        {"s.toml": _sweep('[sweep.grid]\n"body.m_ball" = [1' + "0" * 400 + "]\n")},
        ["sweep", "s.toml"],
        "body.m_ball must be a number",
    ),
    "unknown-long-key": (
        {"p.toml": f'"{"k" * 500}" = 1\n'},
        ["solve", "p.toml"],
        "unknown key a string of 500 characters",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_hostile_input_is_refused_by_the_contract(tmp_path, case):
    files, args, needle = CASES[case]
    for name, text in files.items():
        p = tmp_path / name
        p.write_bytes(text if isinstance(text, bytes) else text.encode())
    before = _snapshot(tmp_path)
    proc = run(*args, cwd=tmp_path)
    assert_refused(proc, needle)
    assert "Warning" not in proc.stderr
    assert len(proc.stderr) < 400  # a short line: no echo of long content
    assert _snapshot(tmp_path) == before  # nothing written, no empty directory


@pytest.mark.parametrize(
    ("files", "args"),
    [
        ({"p.toml": f'[body]\nm_hand = "{SECRET}"\n'}, ["solve", "p.toml"]),
        ({"p.toml": f'name = "{SECRET}"\n'}, ["solve", "p.toml"]),
        ({"p.toml": f'extends = "{SECRET}"\n'}, ["solve", "p.toml"]),
        ({}, ["solve", "paper-baseline", "--set", f"model.law={SECRET}"]),
        ({}, ["solve", SECRET]),
        (
            {"t.csv": GOOD_CSV.replace("t_s", SECRET)},
            ["solve", "paper-baseline", "--trajectory", "t.csv"],
        ),
        (
            {"t.csv": GOOD_CSV.replace("theta_deg", "API_KEY=abc")},
            ["solve", "paper-baseline", "--trajectory", "t.csv"],
        ),
        ({"t.csv": _ramp(lambda i: SECRET)}, ["solve", "paper-baseline", "--trajectory", "t.csv"]),
        ({"s.toml": _sweep(f'[sweep.grid]\n"body.m_ball" = ["{SECRET}"]\n')}, ["sweep", "s.toml"]),
    ],
)
def test_errors_never_echo_secret_looking_content(tmp_path, files, args):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    proc = run(*args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    for piece in ("API_TOKEN", "API_KEY", "sk_live", "0123456789abcdef"):
        assert piece not in proc.stderr


def test_a_sweep_named_outside_results_writes_nothing_there(tmp_path):
    """A sweep's name decides where it writes: one naming another directory is refused and an
    existing points.jsonl there survives."""
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "points.jsonl").write_text('{"keep": 1}\n')
    (tmp_path / "s.toml").write_text(
        SWEEP.replace("description", f'name = "../{victim.name}"\ndescription', 1)
    )
    proc = run("sweep", "s.toml", cwd=tmp_path)
    assert_refused(proc, "name must be")
    assert (victim / "points.jsonl").read_text() == '{"keep": 1}\n'
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize(
    ("content", "line", "why"),
    [
        ("[1]\n", 1, "a JSON list, not an object"),
        ("null\n", 1, "a JSON null, not an object"),
        ('{"index": 0, "point_id": "a", "status": "ok"}\n"x"\n', 2, "a JSON str"),
        (
            '{"index": 0, "point_id": "a", "status": "ok"}\n'
            '{"index": "1", "point_id": "b", "status": "ok"}\n',
            2,
            "its index is not an integer",
        ),
        ('{"index": 0, "point_id": 7, "status": "ok"}\n', 1, "its point_id is not a string"),
        ('{"index": 0, "point_id": "a", "status": "ok"\n{"index": 1}\n', 1, "not valid JSON"),
        ("[" * 100000 + "\n", 1, "not valid JSON"),
    ],
)
def test_corrupt_points_jsonl_names_file_and_line(tmp_path, content, line, why):
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "o"
    out.mkdir()
    (out / "points.jsonl").write_text(content)
    before = _snapshot(tmp_path)
    for args in (["table", "o"], ["sweep", "s.toml", "--out", "o", "--resume"]):
        proc = run(*args, cwd=tmp_path)
        assert_refused(proc, f"points.jsonl:{line}: not a point record ({why}")
        assert _snapshot(tmp_path) == before


@pytest.mark.slow
def test_torn_last_line_is_ignored_on_resume(tmp_path):
    """A kill during a write leaves a torn last line (no newline): resume recomputes it."""
    (tmp_path / "s.toml").write_text(SWEEP)
    assert run("sweep", "s.toml", "--out", "o", cwd=tmp_path).returncode == 0
    store = tmp_path / "o" / "points.jsonl"
    full = store.read_text()
    first, second = full.splitlines()
    store.write_text(first + "\n" + second[:20])
    proc = run("sweep", "s.toml", "--out", "o", "--resume", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert store.read_text() == full


@pytest.mark.slow
def test_resume_of_a_finished_sweep_does_nothing(tmp_path):
    (tmp_path / "s.toml").write_text(SWEEP)
    assert run("sweep", "s.toml", "--out", "o", cwd=tmp_path).returncode == 0
    points = (tmp_path / "o" / "points.jsonl").read_bytes()
    proc = run("sweep", "s.toml", "--out", "o", "--resume", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "2 points in o/ (0 failed)" in proc.stdout
    assert (tmp_path / "o" / "points.jsonl").read_bytes() == points


def test_list_into_a_closed_pipe_is_quiet(tmp_path):
    proc = subprocess.run(
        f"'{EXE}' list | head -1; echo \"rc=${{PIPESTATUS[0]}}\"",
        shell=True,
        executable="/bin/bash",
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.stderr == ""
    lines = proc.stdout.splitlines()
    assert len(lines) == 2
    assert lines[1] == "rc=0"


@pytest.mark.slow
def test_physical_extremes_inside_the_bounds_give_no_warning_noise(tmp_path):
    """At the edge of the accepted ranges the run succeeds or fails in one line; never a
    flood of numpy/casadi warnings."""
    proc = run(
        "solve",
        "paper-baseline",
        "--set",
        "throw.release_speed=500",
        "--out",
        "o",
        "--no-figures",
        "--json",
        cwd=tmp_path,
    )
    assert "Warning" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) <= 1
    if proc.returncode == 0:
        doc = json.loads(proc.stdout)
        assert doc["release_speed_rad_per_s"] == 500
