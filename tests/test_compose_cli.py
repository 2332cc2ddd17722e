"""The composed layout from the command line: refusals in one line (exit 2, nothing written),
the issue's problem file as written, the documents and their validity, re-simulation."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FLEXION = ROOT / "problems" / "flexion.csv"

ISSUE_30 = """description = "least copper loss along a flexion: \
rigid vs sea vs pea, stiffness and gear optimised"
designs = ["rigid", "sea", "pea"]
[task]
kind = "motion"
csv = "flexion.csv"
[device]
motor = "medium"
[decisions]
stiffness = "constant"
gear_ratio = true
[[objective]]
quantity = "motor_current"
activation = "square"
where = "integral"
"""


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vsaopt.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
    )


def write(tmp: Path, text: str) -> Path:
    shutil.copy(FLEXION, tmp / "flexion.csv")
    p = tmp / "prob.toml"
    p.write_text(text)
    return p


REFUSALS = [
    ("stiffness", 'designs = ["rigid"]\n', "decisions.stiffness has no effect"),
    ("gear", "", "decisions.gear_ratio has no effect"),
    (
        "user_motor",
        "[device.user_motor]\nterminal_resistance_ohm = 1.0\n",
        "user_motor has no effect",
    ),
    ("typo", '[decisions]\nstifness = "constant"\n', "did you mean 'stiffness'"),
    ("quantity", "", "needs a motor"),
    ("rest", 'designs = ["sea"]\n', "rest_angle has no effect"),
]


@pytest.mark.parametrize(("case", "extra", "message"), REFUSALS, ids=[r[0] for r in REFUSALS])
def test_refusals_name_the_key(tmp_path, case, extra, message):
    """Each setting that takes no effect, or is unknown, is refused in one line: exit 2, no
    traceback, nothing written."""
    top = 'designs = ["rigid", "sea"]\n'
    body = '[task]\ncsv = "flexion.csv"\n'
    obj = '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    if case == "stiffness":
        top = extra
        body += '[decisions]\nstiffness = "constant"\n'
    elif case == "gear":
        body += "[decisions]\ngear_ratio = true\n"
    elif case == "user_motor":
        body += '[device]\nmotor = "medium"\n' + extra
    elif case == "typo":
        body += extra
    elif case == "quantity":
        obj = '[[objective]]\nquantity = "electrical_power"\n'
    elif case == "rest":
        top = extra
        body += "[decisions]\nrest_angle = true\n"
    p = write(tmp_path, top + body + obj)
    r = run(["solve", str(p), "--out", str(tmp_path / "out")], tmp_path)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_issue_30_file_solves_as_written(tmp_path):
    """The issue's file: per design the optimal stiffness, gear ratio and copper loss, each
    optimum re-simulated (the forward simulation of its current reproduces the imposed motion
    and the energy: 1e-3 here, the integrator's tolerance is 1e-9 and the current's cubic
    spline on 8x the NLP's points), every limit held, the smoothing residual within 1 %."""
    p = write(tmp_path, ISSUE_30)
    r = run(["solve", str(p), "--out", str(tmp_path / "out"), "--no-figures"], tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "out" / "result.json").read_text())
    for name in ("rigid", "sea", "pea"):
        d = doc["designs"][name]
        assert d["success"]
        assert d["valid"]
        assert "gear_ratio" in d["decided"]
        assert (name == "rigid") != ("stiffness_Nm_per_rad" in d["decided"])
        assert d["metrics"]["copper_loss_J"] > 0
        rs = d["resimulation"]
        assert rs["energy_error"] < 1e-3, rs
        assert rs["speed_error"] < 1e-3, rs
        assert d["smoothing_residual"] < 1e-2
        for lim in d["metrics"]["limits"].values():
            assert lim["margin"] >= -1e-3
    lines = (tmp_path / "out" / "designs.csv").read_text().splitlines()
    assert lines[0].startswith("design,status,motor,stiffness_Nm_per_rad,gear_ratio,")
    assert len(lines) == 4


def test_show_prints_the_resolved_problem(tmp_path):
    p = write(tmp_path, ISSUE_30)
    r = run(["show", str(p)], tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["designs"] == ["rigid", "sea", "pea"]
    assert doc["device"]["train"]["ratio_range"] == [12.0, 26.0]


def test_reference_page_is_current():
    """docs/problem-keys.md is the schema's own page (regenerate it with
    `python -c "from vsaopt.compose.schema import reference_page; print(reference_page(), end='')"
    > docs/problem-keys.md`)."""
    from vsaopt.compose.schema import reference_page

    assert (ROOT / "docs" / "problem-keys.md").read_text() == reference_page()


def test_results_do_not_depend_on_the_workers(tmp_path):
    """The same problem on one and on two worker processes writes the same bytes (each NLP is
    solved alone, in the same order of starts; the pool only schedules them)."""
    p = write(
        tmp_path,
        'designs = ["rigid", "sea", "pea"]\n[task]\ncsv = "flexion.csv"\n'
        '[decisions]\nstiffness = "constant"\n'
        '[[objective]]\nquantity = "drive_power"\nactivation = "absolute"\n'
        "[ocp]\nintervals = 100\nstarts = 2\n",
    )
    docs = []
    for n in ("1", "2"):
        out = tmp_path / f"out{n}"
        r = run(["solve", str(p), "--out", str(out), "--workers", n, "--no-figures"], tmp_path)
        assert r.returncode == 0, r.stderr
        docs.append({f.name: f.read_bytes() for f in sorted(out.iterdir())})
    assert docs[0] == docs[1]


ISSUE_33 = """description = "my knee exoskeleton: the best spring and gear for my gait and my motor"
designs = ["rigid", "sea", "pea"]
[task]
kind = "motion"
csv = "my_gait.csv"              # t_s, theta_rad, torque_Nm over one cycle
periodic = true
[body]
inertia_kg_m2 = 0.0              # the CSV's torque is the whole joint moment
[device]
motor = "user"
regen_efficiency = 1.0
[device.user_motor]
terminal_resistance_ohm = 0.6
torque_constant_Nm_per_A = 0.035
rotor_inertia_kg_m2 = 9.0e-6
viscous_friction_Nm_s_per_rad = 1.0e-5
no_load_current_A = 0.0
supply_voltage_V = 48.0
max_current_A = 30.0
max_speed_rad_per_s = 1500.0
mass_kg = 0.4
[device.user_gearhead]
ratio = 100.0
efficiency = 1.0
[decisions]
stiffness = "constant"
gear_ratio = false
[[objective]]
quantity = "electrical_power"
activation = "net"
where = "integral"
"""


def test_issue_33_file_solves_as_written(tmp_path):
    """The issue's file on the ankle stride (problems/gait.csv as the user's CSV): the rigid
    drive needs more than the motor's 30 A (its torque does not depend on any decision: a
    proof), the sea cannot bring its peak current under it from any start (reported with the
    closest point, not as a proof), the pea's spring can; the pea's NLP optimum is the convex
    global one (efficiency 1, full regeneration, fixed gear) within 0.1 % and re-simulates."""
    shutil.copy(ROOT / "problems" / "gait.csv", tmp_path / "my_gait.csv")
    (tmp_path / "prob.toml").write_text(ISSUE_33)
    r = run(["solve", "prob.toml", "--out", "out", "--no-figures"], tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "out" / "result.json").read_text())
    rigid, pea = doc["designs"]["rigid"], doc["designs"]["pea"]
    assert rigid["infeasible"]
    assert "a proof" in rigid["status"]
    assert "peak_current_A" in rigid["metrics"]["violations"]
    assert "INFEASIBLE" in r.stdout
    assert pea["valid"]
    assert pea["convex"]["applies"]
    assert abs(pea["convex"]["nlp_gap"]) < 1e-3
    assert pea["resimulation"]["energy_error"] < 1e-3
