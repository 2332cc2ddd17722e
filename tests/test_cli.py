"""The console script end to end, from a temporary directory."""

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

#: one worker (tests/conftest.py): baseline_run is the main job, solved once
pytestmark = pytest.mark.xdist_group("test_cli")

ROOT = Path(__file__).resolve().parents[1]
EXE = shutil.which("vsaopt", path=str(Path(sys.executable).parent)) or shutil.which("vsaopt")


def assert_refused(proc, needle, code=2):
    """The error rule: exit ``code``, one stderr line naming ``needle``, no traceback,
    nothing on stdout."""
    assert proc.returncode == code, proc.stderr
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr
    assert proc.stdout == ""


def run(*args, cwd):
    env = os.environ | {"MPLBACKEND": "Agg"}
    return subprocess.run(
        [EXE, *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=300
    )


@pytest.fixture(scope="module")
def baseline_run(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("cli")
    proc = run("solve", "paper-baseline", "--json", cwd=cwd)
    return cwd, proc


def test_the_main_reading_is_reported_as_selected_with_its_statements(baseline_run):
    """Issue 23: the reading is selected (its map's counts and rule), each Section VII
    statement says whether it is independent evidence; no energy is called a prediction."""
    cwd, proc = baseline_run
    doc = json.loads(proc.stdout)
    sel = doc["reading"]["selection"]
    assert sel["selected"] is True
    assert 1 <= sel["reproducing"] <= sel["candidates"]
    assert "rule" in sel
    by = {s["name"]: s for s in doc["statements"]}
    assert set(by) >= {"stored_peak_antagonistic_s", "stored_difference_end_J"}
    for s in by.values():
        assert s["met"] == (abs(s["value"] - s["paper"]) <= s["tolerance"])
    # the peak sits on the reconstruction's own t_peak; the end difference is W_ant - W_ser
    assert by["stored_peak_antagonistic_s"]["independent"] is False
    assert by["stored_difference_end_J"]["independent"] is False
    d = doc["designs"]
    diff = d["antagonistic"]["energy_J"] - d["serial"]["energy_J"]
    assert by["stored_difference_end_J"]["value"] == pytest.approx(diff, rel=1e-9)
    spread = doc["reading"]["antagonistic_sensitivity_J"]
    assert spread["min"] < d["antagonistic"]["energy_J"] < spread["max"]
    energy = (cwd / "results" / "paper-baseline" / "energy.md").read_text()
    assert "prediction" not in energy
    assert "not independent" in (cwd / "results" / "paper-baseline" / "readings.md").read_text()


def test_solve_writes_results_and_prints_json(baseline_run):
    cwd, proc = baseline_run
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["problem"] == "paper-baseline"
    # the main job's reading (issue 10): one convention for both designs, named in the JSON
    reading = doc["reading"]
    assert set(reading) >= {
        "antagonistic_convention",
        "serial_convention",
        "serial_drive",
        "window_end",
    }
    assert doc["tuning_work_convention"] == reading["serial_convention"]
    assert list(doc["calibrated"]) == ["release_speed_rad_per_s"]
    # both Table III numbers within 5 % with that one scalar: the serial one is the
    # calibration (to the root finder's 1e-9 J), the antagonistic one a prediction
    assert doc["designs"]["serial"]["energy_J"] == pytest.approx(19.0, abs=1e-8)
    assert doc["designs"]["antagonistic"]["energy_J"] == pytest.approx(26.5, rel=0.05)
    for d in ("antagonistic", "serial"):
        assert {"final_torque_Nm", "stored_end_J"} <= set(doc["designs"][d])
    assert [p["phase"] for p in doc["stiffness_phases"]] == [1, 2, 3]
    for p in doc["stiffness_phases"]:
        assert set(p) >= {"t_start_s", "t_end_s", "stiffness_Nm_per_rad"}
    for d in ("antagonistic", "serial"):
        assert {"energy_J", "link_work_J"} <= set(doc["designs"][d])
    assert "tuning_work_J" in doc["designs"]["serial"]
    for d in ("antagonistic", "serial"):
        des = doc["designs"][d]
        assert des["ocp_status"] == "Solve_Succeeded"
        assert isinstance(des["ocp_iterations"], int)
        # the Ipopt baseline (Hermite-Simpson, 400 intervals) reproduces the closed form
        # within 0.1 % (the target); measured ~1e-4 relative, the closed form's own
        # trapezoidal error at 4001 nodes
        assert des["ocp_energy_J"] == pytest.approx(des["energy_J"], rel=1e-3)
    out = cwd / "results" / "paper-baseline"
    for f in (
        "energy.md",
        "energy.csv",
        "stiffness.csv",
        "baseline.json",
        "trajectory.csv",
        "fig7_trajectory.png",
        "fig8_torque_angle.png",
        "fig11_work.png",
        "fig12_power.png",
        "fig13_stored.png",
        "readings.csv",
        "readings.md",
    ):
        assert (out / f).is_file(), f
    on_disk = json.loads((out / "baseline.json").read_text())
    # the file holds 10 significant digits (vsaopt.core.jsonable.FILE_DIGITS), --json all
    assert on_disk["designs"]["serial"]["energy_J"] == pytest.approx(
        doc["designs"]["serial"]["energy_J"], rel=1e-9
    )


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _same_text(a: str, b: str, rel: float) -> bool:
    """Equal text, numbers equal to ``rel`` (another machine's last digits may differ)."""
    if _NUMBER.split(a) != _NUMBER.split(b):
        return False
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    return len(na) == len(nb) and all(
        math.isclose(float(x), float(y), rel_tol=rel, abs_tol=1e-9)
        for x, y in zip(na, nb, strict=True)
    )


#: Fields that record Ipopt's path, not a result: another machine's Ipopt may take another
#: number of iterations to the same (unique) baseline optimum.
PATH_FIELDS = ("ocp_iterations",)


def _without_path_fields(name: str, text: str) -> str:
    """``text`` with the values of PATH_FIELDS replaced by '#': JSON keys, and the column
    of that name in a CSV, Markdown or LaTeX table (``name``'s suffix says which)."""
    for field in PATH_FIELDS:
        text = re.sub(rf'("{field}": )-?\d+', r"\1#", text)
        sep = {".csv": ",", ".md": "|", ".tex": "&"}.get(Path(name).suffix)
        if sep is None:
            continue
        lines, col, width = text.split("\n"), None, 0
        for i, line in enumerate(lines):
            cells = line.split(sep)
            heads = [c.strip().replace("\\_", "_").rstrip(" \\") for c in cells]
            if field in heads:
                col, width = heads.index(field), len(cells)
            elif col is not None and len(cells) == width:
                cells[col] = re.sub(r"-?\d+", "#", cells[col])
                lines[i] = sep.join(cells)
        text = "\n".join(lines)
    return text


def test_main_job_reproduces_the_committed_results(baseline_run):
    """README's main job writes what results/paper-baseline/ holds: a newcomer's run leaves
    the checkout unchanged (numbers to 1e-6 relative, the rest exactly; figures excluded,
    their pixels depend on the matplotlib version; Ipopt's iteration counts excluded, they
    are its path on the machine that wrote the results, not a result)."""
    cwd, proc = baseline_run
    assert proc.returncode == 0, proc.stderr
    committed = ROOT / "results" / "paper-baseline"
    written = cwd / "results" / "paper-baseline"
    names = sorted(
        p.name for p in committed.iterdir() if p.suffix in (".json", ".csv", ".md", ".tex")
    )
    assert len(names) >= 10
    for name in names:
        ours, theirs = ((d / name).read_text() for d in (written, committed))
        a, b = (_without_path_fields(name, t) for t in (ours, theirs))
        assert _same_text(a, b, 1e-6), name


def test_user_trajectory_replaces_the_throw(tmp_path):
    traj = reconstruct_throw(ThrowParams(release_speed=25.0))
    t = np.arange(0.0, traj.t_end, 1e-3)
    th, _, _ = traj.sample(t)
    p = tmp_path / "throw.csv"
    np.savetxt(
        p,
        np.column_stack([t * 1e3, np.degrees(th)]),
        delimiter=",",
        header="t_ms,theta_deg",
        comments="",
    )
    proc = run(
        "solve",
        "paper-baseline",
        "--trajectory",
        str(p),
        "--out",
        "o",
        "--json",
        "--no-figures",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    ks = [ph["stiffness_Nm_per_rad"] for ph in doc["stiffness_phases"]]
    # identified on 1 kHz samples: within 5 % of Table I (see test_throw)
    assert ks == pytest.approx([124, 252, 549], rel=0.05)
    assert doc["release_speed_rad_per_s"] == pytest.approx(25.0, rel=0.01)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["solve", "no-such-problem"], "unknown problem"),
        (["solve", "paper-baseline", "--set", "throw.release_sped=3"], "did you mean"),
        (["solve", "paper-baseline", "--set", "throw.release_speed=-3"], "release_speed"),
        (["solve", "paper-baseline", "--set", "model.tuning_work_convention=foo"], "one of"),
        (["solve", "paper-baseline", "--trajectory", "missing.csv"], "not found"),
        (["solve", "optimal-stiffness", "--set", "losses.inertia_linear=5"], "ramp_time"),
        (["solve", "paper-baseline", "--set", "kind=sweep"], "--set kind: cannot be overridden"),
        (["solve", "paper-baseline", "--set", "extends=free-throw"], "cannot be overridden"),
        (["solve", "paper-baseline", "--set", "throw.m_ball=0.2"], "m_ball belongs in [body]"),
        (
            ["solve", "optimal-stiffness", "--set", "stiffness.k_min=600"],
            "with --set stiffness.k_min: stiffness.k_min must be < stiffness.k_max [Nm/rad], "
            "got 600 and 549",
        ),
        (
            ["solve", "optimal-stiffness", "--set", "stiffness.k_min=200"],
            'stiffness.start = "baseline": the baseline starts at 124 Nm/rad',
        ),
        (["solve"], "error"),
    ],
)
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, needle):
    proc = (
        run(*args, "--out", "out", cwd=tmp_path) if args != ["solve"] else run(*args, cwd=tmp_path)
    )
    assert_refused(proc, needle)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["solve paper-baseline", "sweep sweep-ball-mass"])
def test_unwritable_out_is_refused_before_any_work(tmp_path, command):
    (tmp_path / "a_file").write_text("x")
    for out, needle in (("a_file", "exists and is not a directory"), ("/proc/vsaopt/o", "/proc")):
        proc = run(*command.split(), "--out", out, cwd=tmp_path)
        assert_refused(proc, needle)
        assert proc.stderr.startswith(f"vsaopt: error: --out {out}: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["show", "sweep-damping", "--set", "body.m_ball=1"], "is a sweep file"),
        (["publish", "--root", "."], "no problems/ directory"),
    ],
)
def test_misused_commands_are_refused(tmp_path, args, needle):
    proc = run(*args, cwd=tmp_path)
    assert_refused(proc, needle)
    assert list(tmp_path.iterdir()) == []


def test_list_resolves_the_kind_of_extended_problems(tmp_path):
    proc = run("list", cwd=tmp_path)
    assert proc.returncode == 0
    kinds = {line.split()[0]: line.split()[1] for line in proc.stdout.splitlines()}
    # optimal-stiffness-losses.toml has no kind of its own: it extends optimal-stiffness
    assert kinds["optimal-stiffness-losses"] == "optimal-stiffness"
    assert kinds["sweep-damping"] == "sweep"
    assert kinds["sweep-ball-mass"] == "composed"  # a composed study with a [sweep]
    assert kinds["paper-baseline"] == "baseline"


def test_bad_csv_through_the_cli(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t_s,theta_deg\n0,1\n0.1,nan\n")
    proc = run("solve", "paper-baseline", "--trajectory", str(p), "--out", "out", cwd=tmp_path)
    assert proc.returncode == 2
    assert str(p) in proc.stderr
    assert "not finite" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_list_and_show(tmp_path):
    proc = run("list", cwd=tmp_path)
    assert proc.returncode == 0
    assert "paper-baseline" in proc.stdout
    proc = run("show", "paper-baseline", cwd=tmp_path)
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["model"]["tuning_work_convention"] == "zoh-after"


def test_optimal_stiffness_json_contract(tmp_path, optimal_result_keys):
    proc = run(
        "solve",
        "optimal-stiffness",
        "--set",
        "ocp.intervals=40",
        "--set",
        "ocp.studies=false",
        "--json",
        "--no-figures",  # the JSON is the subject (figures: test_ocp_optimal's writer test)
        "--out",
        "o",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    # 2 designs x 3 objectives, the serial design in both drive forms
    assert len(doc["results"]) == 9
    assert {r["serial_drive"] for r in doc["results"] if r["design"] == "serial"} == {
        "output",
        "input",
    }
    # --json prints the written document (vsaopt.reports.written_document), whose timings are
    # stripped so that results reproduce byte for byte (as test_ocp_optimal's writer test)
    keys = optimal_result_keys - {"solve_time_s"}
    for r in doc["results"]:
        assert keys <= set(r)
        assert "solve_time_s" not in r
        assert r["status"] == "Solve_Succeeded"
        # a free stiffness can always reproduce the Table I one up to the rate bound:
        # optimal <= baseline up to the two OCPs' discretisation (0.1 % here)
        assert r["optimal_energy_J"] <= r["baseline_energy_J"] + 1e-3 * abs(r["baseline_energy_J"])
    assert (tmp_path / "o" / "results.json").is_file()


def test_solver_failure_exit_1_nothing_written(tmp_path):
    proc = run(
        "solve",
        "optimal-stiffness",
        "--set",
        "ocp.intervals=40",
        "--set",
        "ocp.ipopt_max_iter=3",
        "--out",
        "o",
        cwd=tmp_path,
    )
    assert proc.returncode == 1
    assert "Maximum_Iterations_Exceeded" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
