"""The paper's readings in the composed layout (vsaopt.compose.readings) against the kind-based
paper problems: Table III out of the composed path.

The kind-based baseline (vsaopt.studies.baseline, its own closed form on a trapezoidal grid and
its own Hermite-Simpson OCP) wrote results/paper-baseline*/baseline.json; here the composed throw
(vsaopt.compose.throw_task, Simpson on its segments) with the same reading, at the release speed
that run calibrated and the phase times it identified, must give the same energies. Tolerances:
1e-7 against the kind-based OCP's evaluation (both fourth order on fine meshes: seen 1e-9) and
the kind-based closed form's own error against it (its trapezoidal sums are second order: its
published energy identity residual, 1.3e-4 J, bounds it).
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from test_compose_physics import problem_file, sinusoid_csv
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.nlp import parameters
from vsaopt.compose.problem import load_composed
from vsaopt.core.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


#: the kind-based paper-baseline under exact step work on a rest-to-rest window (the kind-based
#: paper-baseline-exact before that problem was composed): its settings over the main job's
EXACT = {
    "model": {"tuning_work_convention": "exact"},
    "throw": {"window_end": "rest"},
    "evaluation": {"readings": False},
}


@functools.cache
def _kind_run(name: str) -> dict:
    """The kind-based baseline's document: results/paper-baseline/baseline.json as published,
    or the exact accounting solved here (vsaopt.run.runner, with its OCP confirmation)."""
    if name == "paper-baseline":
        return json.loads((ROOT / "results" / name / "baseline.json").read_text())
    from vsaopt.config.problem import load_problem
    from vsaopt.run.runner import run_problem

    return run_problem(load_problem("paper-baseline", EXACT)).document


def _composed(tmp_path, kind_run: dict, step_work: str, window_end: str):
    steps = [ph["t_start_s"] for ph in kind_run["stiffness_phases"][1:]]
    ks = [ph["stiffness_Nm_per_rad"] for ph in kind_run["stiffness_phases"]]
    p = tmp_path / "p.toml"
    p.write_text(
        f"""designs = ["antagonistic", "serial"]
[task]
kind = "throw"
release_speed_rad_per_s = {kind_run["release_speed_rad_per_s"]!r}
window_end = "{window_end}"
[decisions]
stiffness_phases_Nm_per_rad = {ks!r}
stiffness_steps_s = {steps!r}
[reading]
serial_preload = "secant"
serial_power = "output"
step_work = "{step_work}"
[[objective]]
quantity = "drive_power"
activation = "net"
[ocp]
intervals = 500
"""
    )
    return load_composed(p)


@pytest.mark.parametrize(
    ("name", "step_work", "window_end"),
    [("paper-baseline", "zoh-after", "stop"), ("exact", "exact", "rest")],
)
def test_table_iii_from_the_composed_path(tmp_path, name, step_work, window_end):
    """Table III's reading (zoh-after, eq. (24), eq. (19), the window to the stop) and the exact
    one (rest to rest): each design's net energy, the composed against the kind-based."""
    kind = _kind_run(name)
    prob = _composed(tmp_path, kind, step_work, window_end)
    for design in ("antagonistic", "serial"):
        face = get_face(design)
        m = metrics(prob, face, parameters(prob, face, {}), 4 * prob.mesh.intervals)
        ref = kind["designs"][design]
        assert math.isclose(m["net_drive_work_J"], ref["ocp_energy_J"], rel_tol=1e-7), design
        assert abs(m["net_drive_work_J"] - ref["energy_J"]) <= 1.5e-4, design
        assert math.isclose(m["link_work_J"], ref["link_work_J"], rel_tol=1e-7)
        if step_work == "exact":  # a conservative reading: net = link + the springs' change,
            # to Simpson's error on 2000 intervals (fourth order: 3e-9 J seen)
            assert abs(m["energy_identity_residual_J"]) <= 1e-7


def test_readings_refused_where_they_take_no_effect(tmp_path):
    sinusoid_csv(tmp_path / "m.csv")
    obj = '[[objective]]\nquantity = "drive_power"\n'
    cases = [
        ('["antagonistic"]', '[reading]\nserial_preload = "secant"\n', "serial is not among"),
        ('["serial"]', '[reading]\nserial_power = "output"\n', "expected reading.serial_preload"),
        ('["serial"]', '[reading]\nstep_work = "zoh-after"\n', "nothing jumps"),
    ]
    for designs, body, message in cases:
        with pytest.raises(InputError, match=message):
            load_composed(problem_file(tmp_path, designs, obj + body))


def _throw_file(tmp_path, extra: str, design: str = "rigid") -> Path:
    p = tmp_path / "c.toml"
    p.write_text(
        f'designs = ["{design}"]\n[task]\nkind = "throw"\n'
        '[[objective]]\nquantity = "drive_power"\nactivation = "net"\n[ocp]\nintervals = 400\n'
        + extra
    )
    return p


CALIBRATE = (
    '[calibrate]\nkey = "task.release_speed_rad_per_s"\ndesign = "rigid"\n'
    "target = 10.0\nbracket = [5.0, 60.0]\n"
)


def test_calibration_finds_the_release_speed_of_a_given_ball_energy(tmp_path):
    """A rigid drive's net work on the throw is the ball's kinetic energy (J_before - J_after)
    w^2 / 2 (the forearm ends at rest), so calibrating it on 10 J must give
    w = sqrt(20 / (J_before - J_after)), the paper's inertias (vsaopt.core.params). Tolerance
    1e-6 relative: Simpson's rule on 1600 intervals gives the kinetic energy to ~1e-7."""
    from vsaopt.compose.cases import load_cases
    from vsaopt.core.params import BodyParams

    (case,) = load_cases(_throw_file(tmp_path, CALIBRATE))
    body = BodyParams()
    expected = math.sqrt(2 * 10.0 / (body.j_before - body.j_after))
    cal = case.problem.calibration
    assert math.isclose(cal["value"], expected, rel_tol=1e-6)
    assert math.isclose(cal["achieved"], 10.0, rel_tol=1e-9)
    assert math.isclose(case.problem.task.describe()["release_speed_rad_per_s"], cal["value"])


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("release_speed_rad_per_s = 20.0\n", "has no effect: \\[calibrate\\] sets it"),
        ("", "does not cross 1e\\+06"),
        ("", "is not among the designs"),
    ],
)
def test_calibration_refusals(tmp_path, extra, message):
    from vsaopt.compose.cases import load_cases

    cal = CALIBRATE
    if "cross" in message:
        cal = cal.replace("target = 10.0", "target = 1e6")
    if "among" in message:
        cal = cal.replace('design = "rigid"', 'design = "sea"')
    text = (
        _throw_file(tmp_path, cal)
        .read_text()
        .replace('kind = "throw"\n', 'kind = "throw"\n' + extra)
    )
    (tmp_path / "c.toml").write_text(text)
    with pytest.raises(InputError, match=message):
        load_cases(tmp_path / "c.toml")
    with pytest.raises(InputError, match="a study's step"):
        load_composed(tmp_path / "c.toml")


@pytest.mark.parametrize(
    ("case", "kind_name", "speed_tol"),
    [("table-iii", "paper-baseline", 1e-6), ("exact", "exact", 1e-5)],
)
def test_published_composed_table_iii_agrees_with_the_kind_based(case, kind_name, speed_tol):
    """results/paper-baseline-composed (vsaopt solve paper-baseline-composed) against the
    kind-based results/paper-baseline and the kind-based exact accounting (EXACT, solved here):
    the serial 19 J as calibrated,
    the calibrated release speed (seen 4e-7 and 7.4e-6: the kind-based run calibrates on its
    trapezoidal closed form, 1.3e-4 J off on the exact case, so its speed carries that error)
    and the predicted antagonistic energy to 1e-4 (seen 3.9e-5 and 1e-9: under zoh-after the
    kind-based run takes the phase times it identifies on its sampled torque, 1.9 us and 1.1 us
    from the reconstruction's events; with the same times the two agree to 1e-7,
    test_table_iii_from_the_composed_path)."""
    comp = json.loads(
        (ROOT / "results" / "paper-baseline-composed" / case / "result.json").read_text()
    )
    kind = _kind_run(kind_name)
    cal = comp["calibration"]
    assert cal["key"] == "task.release_speed_rad_per_s"
    assert math.isclose(cal["value"], kind["release_speed_rad_per_s"], rel_tol=speed_tol)
    got = {d: r["metrics"]["net_drive_work_J"] for d, r in comp["designs"].items()}
    assert math.isclose(got["serial"], 19.0, rel_tol=1e-9)
    assert math.isclose(
        got["antagonistic"], kind["designs"]["antagonistic"]["energy_J"], rel_tol=1e-4
    )
    assert not comp["designs"]["antagonistic"]["valid"]  # the paper's springs leave their range


@pytest.mark.parametrize("preload", ["tangent", "secant"])
def test_the_range_screen_takes_the_readings_preload(tmp_path, preload):
    """The closed-form screen's mid compression m(k) = alpha k + beta (vsaopt.compose.
    pair_screen.mid_line) is the serial face's own tuning-drive position under either reading
    (eq. (19)'s secant or the tangent 2 r^2 F'(x) = k), at any k: two computations, 1e-12."""
    from vsaopt.compose.pair_screen import mid_line
    from vsaopt.compose.readings import Reading

    sinusoid_csv(tmp_path / "m.csv")
    power = "output" if preload == "secant" else "input"
    body = f'[reading]\nserial_preload = "{preload}"\nserial_power = "{power}"\n'
    obj = '[[objective]]\nquantity = "drive_power"\n'
    prob = load_composed(problem_file(tmp_path, '["serial"]', obj + body))
    face = get_face("serial")
    alpha, beta = mid_line(face, 1, Reading(serial_preload=preload, serial_power=power))
    kin = prob.task.kinematics(prob.task.window[0] + 0.0 * np.arange(2))
    jt = prob.task.joint_torque(kin)
    for k in (300.0, 2500.0, 9000.0):
        p = parameters(prob, face, {}) | {"k": k, "c": 1.0 / k}
        q = face.drives(kin, jt, p, prob.reading).drives["tune"].q
        assert float(np.max(np.abs(q - (alpha * k + beta)))) <= 1e-12 * max(1.0, abs(beta))
