"""The composed throw's ball, a calibration held over a study, and a sweep's curves
(vsaopt.compose.throw_task, vsaopt.compose.cases, vsaopt.compose.sweep_report).

The physics checked by hand: on a rest-to-rest throw the link work is the ball's kinetic energy
at the release, W = (J_before - J_after) w_r^2 / 2 = m_ball r^2 w_r^2 / 2 with r = l_forearm +
l_COG_hand (Section IV), whatever the motion between (it starts and ends at rest; the inertia
drops by J_ball at the release). The composed quadrature integrates J(t) theta_dd theta_d with
Simpson's rule on each smooth segment of the exact reconstruction: fourth order (the error falls
16x per halving: 1.3e-7, 7.8e-9, 4.9e-10 J at 640, 1280, 2560 intervals for a 0.4 kg ball), so
at 1280 intervals it is within 1e-8 relative (seen 8e-10).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from vsaopt.compose.cases import load_cases
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.nlp import parameters
from vsaopt.compose.problem import load_composed
from vsaopt.compose.study import solve_cases, write_cases
from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams

ROOT_PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
R2 = (BodyParams().l_forearm + BodyParams().l_cog_hand) ** 2
SPEED = 20.0
#: the re-evaluation's intervals for the hand checks (module docstring)
FINE = 1280

RIGID = """designs = ["rigid"]
[task]
kind = "throw"
{task}
[[objective]]
quantity = "drive_power"
activation = "net"
[ocp]
intervals = 320
"""


def _file(tmp_path, task: str, extra: str = ""):
    p = tmp_path / "p.toml"
    p.write_text(RIGID.format(task=task) + extra)
    return p


def _link_work(prob) -> float:
    face = get_face("rigid")
    return metrics(prob, face, parameters(prob, face, {}), FINE)["link_work_J"]


@pytest.mark.parametrize("ball", [0.0, 0.15, 0.4])
def test_link_work_is_the_balls_kinetic_energy(tmp_path, ball):
    task = f"release_speed_rad_per_s = {SPEED}\nball_mass_kg = {ball}\nmotion_ball_mass_kg = 0.15"
    prob = load_composed(_file(tmp_path, task))
    want = 0.5 * ball * R2 * SPEED**2
    assert _link_work(prob) == pytest.approx(want, rel=1e-8, abs=1e-8)


def test_the_motion_is_held_with_its_ball_and_follows_the_ball_without():
    """motion_ball_mass_kg holds the reconstruction (the same theta, bit for bit, for another
    ball thrown); without it the motion is rebuilt for the ball thrown (the key takes effect)."""
    from vsaopt.compose.throw_task import ThrowTask

    t = np.linspace(0.0, 0.2, 41)
    held = [ThrowTask(SPEED, ball_mass=m, motion_ball_mass=0.15) for m in (0.05, 0.45)]
    assert np.array_equal(held[0].kinematics(t).theta, held[1].kinematics(t).theta)
    assert held[1].body.inertia_kg_m2 - held[0].body.inertia_kg_m2 == pytest.approx(0.4 * R2)
    free = ThrowTask(SPEED, ball_mass=0.45)
    assert not np.allclose(free.kinematics(t).theta, held[1].kinematics(t).theta)


HOLD = """
[calibrate]
key = "task.release_speed_rad_per_s"
design = "rigid"
target = 10.0
bracket = [5.0, 60.0]
hold = true

[sweep]
key = "task.ball_mass_kg"
values = [0.1, 0.2]
"""


def test_a_held_calibration_is_made_once_and_held_in_every_case(tmp_path):
    """Calibrated on the file's problem (the paper's 0.15 kg ball): w = sqrt(2 W / J_ball);
    every case of the sweep throws at that w, so its link work scales with its ball."""
    cases = load_cases(_file(tmp_path, "motion_ball_mass_kg = 0.15", HOLD))
    w = math.sqrt(2.0 * 10.0 / (0.15 * R2))
    for c, ball in zip(cases, (0.1, 0.2), strict=True):
        assert c.problem.calibration["held"] is True
        assert c.problem.task.release_speed == pytest.approx(w, rel=1e-9)
        assert c.swept == ("task.ball_mass_kg", ball)
        assert _link_work(c.problem) == pytest.approx(10.0 * ball / 0.15, rel=1e-8)


def test_a_held_key_set_by_the_sweep_or_a_case_is_refused(tmp_path):
    sweep_sets = HOLD.replace('"task.ball_mass_kg"', '"task.release_speed_rad_per_s"')
    with pytest.raises(InputError, match="has no effect: .calibrate. with hold = true"):
        load_cases(_file(tmp_path, "", sweep_sets))
    case_sets = HOLD + '[[case]]\nname = "a"\ntask.release_speed_rad_per_s = 9.0\n'
    with pytest.raises(InputError, match="case a: task.release_speed_rad_per_s has no effect"):
        load_cases(_file(tmp_path, "", case_sets))
    with pytest.raises(InputError, match="calibrate.hold must be true or false"):
        load_cases(_file(tmp_path, "", HOLD.replace("hold = true", 'hold = "yes"')))


REPORT = HOLD + 'report.y = ["rigid.link_work_J", "rigid.net_drive_work_J"]\n'


def test_a_sweep_writes_its_curves_and_their_validity(tmp_path):
    """sweep.csv holds one row per value with the designs' metrics; finding.md states each
    design's validity and the held calibration, from the numbers."""
    cases = load_cases(_file(tmp_path, "motion_ball_mass_kg = 0.15", REPORT))
    results = solve_cases(cases, 1)
    write_cases(cases, results, tmp_path / "out", figures=False)
    with (tmp_path / "out" / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["task.ball_mass_kg"]) for r in rows] == [0.1, 0.2]
    for r in rows:
        assert r["status"] == "ok"
        want = (
            10.0 * float(r["task.ball_mass_kg"]) / 0.15
        )  # the study evaluates on 4 x 320 intervals
        assert float(r["rigid.link_work_J"]) == pytest.approx(want, rel=1e-8)
    text = (tmp_path / "out" / "finding.md").read_text()
    assert "- rigid: valid at 2 of 2 values." in text
    assert "Held at every value: task.release_speed_rad_per_s = " in text
    from vsaopt.run.sweep_store import read_result_table  # `vsaopt table DIR` reads sweep.csv

    table = read_result_table(tmp_path / "out")
    assert [float(r["task.ball_mass_kg"]) for r in table] == [0.1, 0.2]


@pytest.mark.parametrize(
    ("column", "needle"),
    [
        ("sea.link_work_J", "'sea' is not a design solved"),
        ("rigid.link_work", "metric 'link_work' is not one of"),
        ("link_work_J", 'must be "design.metric"'),
    ],
)
def test_a_bad_curve_is_refused_in_one_line(tmp_path, column, needle):
    text = HOLD + f'report.y = ["{column}"]\n'
    with pytest.raises(InputError, match=needle):
        load_cases(_file(tmp_path, "motion_ball_mass_kg = 0.15", text))


def test_body_keys_on_the_throw_point_to_the_ball(tmp_path):
    p = _file(
        tmp_path, f"release_speed_rad_per_s = {SPEED}", "[body]\nmass_kg = 1.0\ncom_m = 0.1\n"
    )
    with pytest.raises(InputError, match="the ball's mass: task.ball_mass_kg"):
        load_composed(p)


def _kind_closed_form(speed: float, ball: float | None = None) -> dict:
    """The kind-based closed form (vsaopt.closed_form.evaluate, its own trapezoidal sums on
    its own sampling of the reconstruction) under the exact reading on a rest-to-rest window:
    per design (input work, its energy identity residual)."""
    from vsaopt.closed_form.evaluate import evaluate
    from vsaopt.config.build import baseline_spec
    from vsaopt.config.problem import load
    from vsaopt.physics.stiffness import identify_stiffness
    from vsaopt.specs.baseline import identification_body
    from vsaopt.tasks.throw import reconstruct_throw

    throw = {"release_speed": speed, "window_end": "rest"}
    if ball is not None:
        throw["reference_ball_mass"] = 0.15
    ov: dict = {"throw": throw, "model": {"tuning_work_convention": "exact"}}
    ov["evaluation"] = {"readings": False}
    if ball is not None:
        ov["body"] = {"m_ball": ball}
    spec = baseline_spec(load("paper-baseline", ov).settings)
    traj = reconstruct_throw(spec.throw, spec.model.body)
    ident = identify_stiffness(traj, identification_body(spec.throw, spec.model))
    prof = ident.profile(traj.t_start, traj.t_end)
    out = {}
    for d in ("antagonistic", "serial"):
        tot = evaluate(d, traj, prof, spec.model, n=4001).totals
        out[d] = (tot["energy_J"], tot["energy_identity_residual_J"])
    return out


def _published(name: str) -> list[dict]:
    path = ROOT_PROBLEMS.parent / "results" / name / "sweep.csv"
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize(
    ("name", "index"),
    [("sweep-throw-speed", 1), ("sweep-throw-speed", 10), ("sweep-ball-mass", 10)],
)
def test_published_baseline_sweeps_agree_with_the_kind_based_closed_form(name, index):
    """The committed curves against the kind-based closed form at the same throw: the closed
    form's trapezoidal sums are second order, and its energy identity residual (net input work
    minus the springs' energy change and the link work: 1e-4..2e-3 J over these sweeps) is
    exactly their error, so the composed value must equal its input work minus that residual
    (1e-6 J asserted; seen 1e-9). The released ball's motion is held at the paper's 0.15 kg."""
    row = _published(name)[index]
    if name == "sweep-throw-speed":
        kind = _kind_closed_form(float(row["task.release_speed_rad_per_s"]))
    else:
        (case,) = [
            c
            for c in load_cases(ROOT_PROBLEMS / "sweep-ball-mass.toml")
            if c.swept[1] == pytest.approx(float(row["task.ball_mass_kg"]))
        ]
        kind = _kind_closed_form(case.problem.task.release_speed, float(row["task.ball_mass_kg"]))
    for design, (energy, residual) in kind.items():
        assert float(row[f"{design}.net_drive_work_J"]) == pytest.approx(
            energy - residual, abs=1e-6
        )


def test_a_calibration_matches_the_named_metric_on_the_named_case(tmp_path):
    """metric = "link_work_J" while the objective is the positive drive work: the speed found
    is the link work's, w = sqrt(2 W / J_ball) (the positive work is larger: it would give a
    lower w); case = "heavy" calibrates with that case's 0.3 kg ball, held in case "paper"."""
    text = (
        RIGID.format(task="motion_ball_mass_kg = 0.15").replace('"net"', '"positive"')
        + HOLD.split("[sweep]")[0].replace("hold = true", 'hold = true\nmetric = "link_work_J"')
        + 'case = "heavy"\n'
        + '[[case]]\nname = "paper"\n[[case]]\nname = "heavy"\ntask.ball_mass_kg = 0.3\n'
    )
    p = tmp_path / "p.toml"
    p.write_text(text)
    cases = {c.name: c.problem for c in load_cases(p)}
    w = math.sqrt(2.0 * 10.0 / (0.3 * R2))
    for prob in cases.values():
        assert prob.task.release_speed == pytest.approx(w, rel=1e-9)
        assert prob.calibration["metric"] == "link_work_J"
    assert _link_work(cases["heavy"]) == pytest.approx(10.0, rel=1e-8)
    assert _link_work(cases["paper"]) == pytest.approx(5.0, rel=1e-8)
    bad = text.replace('case = "heavy"', 'case = "nope"')
    p.write_text(bad)
    with pytest.raises(InputError, match="calibrate.case 'nope' is not a case of the file"):
        load_cases(p)
    p.write_text(text.replace('metric = "link_work_J"', 'metric = "work"'))
    with pytest.raises(InputError, match="calibrate.metric must be one of objective"):
        load_cases(p)


FREE = """designs = ["antagonistic", "serial"]
[task]
kind = "throw"
release_speed_rad_per_s = 31.0
motion_ball_mass_kg = 0.15
[reading]
serial_preload = "secant"
serial_power = "output"
[decisions]
stiffness = "free"
stiffness_min_Nm_per_rad = 124.0
stiffness_max_Nm_per_rad = 549.0
[[objective]]
quantity = "drive_power"
activation = "positive"
[ocp]
intervals = 40
starts = 1
"""


def test_a_range_not_held_is_checked_and_the_optimum_labelled_invalid(tmp_path):
    """Within Table I's range no stiffness keeps the paper's springs in range on this throw:
    held (the default) it is infeasible by the closed-form proof, no NLP run; with
    spring.hold_range = false the NLP solves and its optimum is reported INVALID with the
    broken limits. Under the paper's serial reading (eq. (19)'s secant preload, eq. (24)'s
    output drive) the serial optimum keeps the paper's own energy identity: its net drive work
    is the link work plus the tuning springs' energy change (1e-6 J; Simpson on the same
    points both sides)."""
    p = tmp_path / "f.toml"
    p.write_text(FREE)
    (held,) = load_cases(p)
    res = solve_cases([held], 1)[0]
    assert all(r.infeasible and "a proof" in r.status for r in res)
    p.write_text(FREE + "[spring]\nhold_range = false\n")
    (free,) = load_cases(p)
    res = {r.design: r for r in solve_cases([free], 1)[0]}
    for r in res.values():
        assert r.success
        assert not r.metrics["valid"]
        assert {"spring_pushing_m", "spring_range_m"} & set(r.metrics["violations"])
    assert abs(res["serial"].metrics["energy_identity_residual_J"]) <= 1e-6
    data = FREE.split("[decisions]")[0] + FREE.split("stiffness_max_Nm_per_rad = 549.0\n")[1]
    p.write_text(data + "[spring]\nhold_range = false\n")
    with pytest.raises(InputError, match="spring.hold_range has no effect"):
        load_cases(p)


def test_a_problems_own_error_is_not_blamed_on_the_calibration(tmp_path):
    """A bad key elsewhere in a calibrated file is reported as itself; a bracket end the key
    cannot take names the bracket."""
    p = _file(tmp_path, "motion_ball_mass_kg = 0.15", HOLD + "[spring]\nhold_range = 3\n")
    with pytest.raises(InputError, match=r"^[^:]*p\.toml: spring\.hold_range must be true"):
        load_cases(p)
    p = _file(tmp_path, "", HOLD.replace("[5.0, 60.0]", "[5.0, 600.0]"))
    with pytest.raises(InputError, match="calibrate.bracket end 600: .*release_speed"):
        load_cases(p)


def test_a_case_may_hold_a_multiple_of_the_calibrated_value(tmp_path):
    """calibrate.scale = 0.5 in a case: that case throws at half the calibrated speed, so its
    link work (the ball's kinetic energy) is a quarter of the target (1e-8); without hold the
    key is refused."""
    text = HOLD.split("[sweep]")[0] + '[[case]]\nname = "full"\n'
    text += '[[case]]\nname = "half"\ncalibrate.scale = 0.5\n'
    cases = {c.name: c.problem for c in load_cases(_file(tmp_path, "", text))}
    w = cases["full"].task.release_speed
    assert cases["half"].task.release_speed == pytest.approx(0.5 * w, rel=1e-12)
    assert cases["half"].calibration["scale"] == 0.5
    assert _link_work(cases["half"]) == pytest.approx(2.5, rel=1e-8)
    with pytest.raises(InputError, match="calibrate.scale has no effect without"):
        load_cases(_file(tmp_path, "", text.replace("hold = true\n", "")))
    with pytest.raises(InputError, match="takes only scale = a number > 0"):
        load_cases(_file(tmp_path, "", text.replace("scale = 0.5", "scale = -1")))
