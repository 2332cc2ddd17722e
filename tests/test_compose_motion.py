"""A user's motion through the composed layout (problems/motion.toml): hand-computed physics
of the minimum-jerk flexion, no paper marker in its result, the imposed stiffness on every
spring, and the settings that take no effect refused (the kind-based task = "motion", whose
assertions these are, is gone: issue 30)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vsaopt.compose.motion_file import minimum_jerk, write_minimum_jerk_csv

EXE = str(Path(sys.executable).with_name("vsaopt"))
ROOT = Path(__file__).resolve().parents[1]
AMPLITUDE, DURATION = 1.2, 0.4
#: the paper's forearm and hand holding the ball (the default body, Section IV) [kg m^2]
J_HELD = 0.09199388


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([EXE, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def motion_run(tmp_path_factory):
    """problems/motion.toml on the user's own CSV (--trajectory), 401 samples."""
    cwd = tmp_path_factory.mktemp("motion")
    csv = write_minimum_jerk_csv(
        cwd / "flexion.csv", amplitude=AMPLITUDE, duration=DURATION, samples=401
    )
    proc = run("solve", "motion", "--trajectory", str(csv), "--out", "out", "--json", cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return cwd / "out", json.loads(proc.stdout)


def test_minimum_jerk_is_rest_to_rest():
    t = np.linspace(0, DURATION, 1001)
    th = minimum_jerk(t, AMPLITUDE, DURATION)
    assert th[0] == 0.0
    assert th[-1] == pytest.approx(AMPLITUDE, rel=1e-15)
    om = np.gradient(th, t)
    assert om.max() == pytest.approx(15 * AMPLITUDE / (8 * DURATION), rel=1e-4)


def test_the_example_csv_is_the_minimum_jerk_writer_s(tmp_path):
    """problems/flexion.csv is what `python -m vsaopt.compose.motion_file` writes."""
    out = write_minimum_jerk_csv(tmp_path / "f.csv")
    assert out.read_bytes() == (ROOT / "problems" / "flexion.csv").read_bytes()


def test_rigid_positive_work_is_the_peak_kinetic_energy(motion_run):
    """Positive work = J w_max^2 / 2, w_max = 15 A / (8 T) (accelerating to the peak speed, then
    braking); net work zero (rest to rest). The quintic spline of 401 samples gives it to 1e-6
    (the kind-based path's local cubic fits gave 7e-4 below, issue 20 allowed 1 %); the peak
    torque to 1e-4 (the spline's second derivative)."""
    _, doc = motion_run
    assert doc["task"]["kind"] == "motion"
    assert doc["task"]["inertia_kg_m2"] == pytest.approx(J_HELD, rel=1e-12)
    assert doc["task"]["window_s"] == [0.0, DURATION]
    om_max = 15 * AMPLITUDE / (8 * DURATION)
    for design in ("rigid", "sea", "serial"):  # the sea's spring returns its energy: same work
        m = doc["designs"][design]["metrics"]
        assert m["positive_drive_work_J"] == pytest.approx(0.5 * J_HELD * om_max**2, rel=1e-6)
        assert abs(m["net_drive_work_J"]) < 1e-9
        assert abs(m["energy_identity_residual_J"]) < 1e-9
    # the peak torque J theta_dd_max, theta_dd_max = 10 A / (sqrt(3) T^2)
    peak = J_HELD * 10 * AMPLITUDE / (np.sqrt(3) * DURATION**2)
    assert doc["designs"]["rigid"]["metrics"]["peak_joint_torque_Nm"] == pytest.approx(
        peak, rel=1e-4
    )


def test_the_imposed_stiffness_is_every_spring_s(motion_run):
    """decisions.stiffness_Nm_per_rad acts on every design with a spring (the kind-based sea
    took its own [sea] stiffness, 252 Nm/rad, whatever [motion] stiffness said); the sea's
    peak spring energy is tau_max^2 / (2 k)."""
    _, doc = motion_run
    for design in ("sea", "antagonistic", "serial"):
        assert doc["designs"][design]["parameters"]["k"] == 250.0
    peak = J_HELD * 10 * AMPLITUDE / (np.sqrt(3) * DURATION**2)
    sea = doc["designs"]["sea"]["metrics"]
    assert sea["peak_spring_energy_J"] == pytest.approx(peak**2 / 500.0, rel=2e-4)


def test_motion_carries_no_paper_number_release_or_throw_marker(motion_run):
    out, _ = motion_run
    doc = json.loads((out / "result.json").read_text())
    text = json.dumps({k: v for k, v in doc.items() if k != "description"})  # the user's words
    for word in ("release", "Table", "paper_energy", "throw", "push_start", "torque_peak"):
        assert word not in text, word
    for md in out.glob("*.md"):
        assert "table iii" not in md.read_text().lower()


@pytest.mark.parametrize(
    ("setting", "needle"),
    [
        ("task.release_speed_rad_per_s=20.0", "task.release_speed_rad_per_s has no effect"),
        ("decisions.stiffness_min_Nm_per_rad=10.0", "decisions.stiffness_min_Nm_per_rad"),
        ("motion.stiffness=[300.0]", "unknown key 'motion'"),
        ("trajectory.csv='x.csv'", "unknown key 'trajectory'"),
    ],
)
def test_a_setting_without_effect_on_the_motion_is_refused(tmp_path, setting, needle):
    proc = run("solve", "motion", "--set", setting, "--out", "o", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
