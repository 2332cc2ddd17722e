"""The motor study's deterministic multi-start (vsaopt.studies.motor_study): the [motors] starts
setting, the row of a design x count (the best converged start, the spread, no energy
without a converged start), the findings' wording, and numbers independent of the
worker count on a small case."""

from __future__ import annotations

import json

import pytest

from vsaopt.config.problem import load_problem
from vsaopt.core.errors import InputError
from vsaopt.physics.motors import GEARHEADS, MOTORS, MotorDrive
from vsaopt.reports import motors as report
from vsaopt.studies.motor_study import (
    NO_START_CONVERGED,
    MotorAttempt,
    StartSolve,
    guess_weights,
)
from vsaopt.studies.multistart import status_summary

RE40 = MOTORS["maxon-re40-148867"]
GP42 = GEARHEADS["maxon-gp42c-203115"]
MARGINS = {"drive": {"voltage": 0.1, "speed": 0.3}, "tune": {"voltage": 0.2, "gear_torque": 0.05}}
INERTIA = {"drive": {"voltage": -1.0, "speed": 0.3}, "tune": {"voltage": 0.2, "gear_torque": 0.05}}


@pytest.mark.parametrize("bad", [0, 17, "3", 2.0, True])
def test_starts_must_be_an_integer_in_1_to_16(bad):
    with pytest.raises(InputError, match=r"motors\.starts must be an integer >= 1 and <= 16") as e:
        load_problem("motor-limited-designs", {"motors": {"starts": bad}})
    assert "\n" not in str(e.value)


def test_the_problem_asks_for_three_starts():
    assert load_problem("motor-limited-designs").settings.motors.starts == 3


def test_guess_weights_run_from_the_table_i_guess_to_the_optimum():
    assert guess_weights(1) == (0.0,)
    assert guess_weights(3) == (0.0, 0.5, 1.0)
    w = guess_weights(16)
    assert w[0] == 0.0
    assert w[-1] == 1.0
    assert list(w) == sorted(w)


def _solve(start, status, energy=None, inertia_j=None, inertia_margins=INERTIA):
    ok = energy is not None and status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    return StartSolve(
        start,
        guess_weights(4)[start],
        status,
        100 + start,
        ocp_energy_J=energy,
        reevaluated_energy_J=None if not ok else energy * 1.001,
        with_rotor_inertia_J=inertia_j if ok else None,
        margins=MARGINS if ok else {},
        margins_with_inertia=inertia_margins if ok else {},
        electrical_minus_mechanical_J=None if not ok else 0.5 * energy,
    )


def _attempt(solves, design="serial", count=64) -> MotorAttempt:
    drives = {
        "tune": MotorDrive(RE40, GP42, count, 0.05),
        "drive": MotorDrive(RE40, GP42, count, 1.0),
    }
    return MotorAttempt(design, count, drives, {"tune": 0.1, "drive": 0.2}, tuple(solves))


def test_a_row_without_a_converged_start_has_no_energy():
    # a failed start's objective is no result, even if lower than anything (never chosen)
    a = _attempt(
        [
            _solve(0, "Infeasible_Problem_Detected", energy=1.0),
            _solve(1, "Restoration_Failed"),
            _solve(2, "Infeasible_Problem_Detected"),
        ]
    )
    assert a.best is None
    assert not a.solved
    row = a.row()
    assert row["status"] == NO_START_CONVERGED
    assert row["start_statuses"] == "Infeasible_Problem_Detected x2, Restoration_Failed"
    assert (row["starts"], row["converged"]) == (3, 0)
    for key in ("ocp_energy_J", "spread_J", "iterations", "best_start"):
        assert row[key] is None, key
    for key in ("reevaluated_energy_J", "energy_with_rotor_inertia_J", "limit_margins"):
        assert key not in row, key
    # the table and CSV leave every number of the row blank
    flat = report.rows({"attempts": [row]})[0]
    cells = [report._cell(c, flat.get(c)) for c in report.COLUMNS]
    first_number = report.COLUMNS.index("iterations")
    last_number = report.COLUMNS.index("min_limit_margin_with_rotor_inertia")
    assert all(c == "" for c in cells[first_number : last_number + 1])
    assert "1.0" not in report.table({"attempts": [row]})


def test_the_best_is_the_least_energy_of_the_converged_starts_and_spread_is_their_range():
    a = _attempt(
        [
            _solve(0, "Solve_Succeeded", energy=120.0, inertia_j=300.0),
            _solve(1, "Maximum_Iterations_Exceeded", energy=50.0),  # not converged: ignored
            _solve(2, "Solved_To_Acceptable_Level", energy=100.0, inertia_j=400.0),
            _solve(3, "Solve_Succeeded", energy=130.0, inertia_j=200.0),
        ]
    )
    assert a.best.start == 2
    row = a.row()
    assert row["ocp_energy_J"] == 100.0
    assert row["status"] == "Solved_To_Acceptable_Level"
    assert row["iterations"] == 102
    assert row["converged"] == 3
    assert row["spread_J"] == pytest.approx(30.0, abs=1e-12)
    assert row["energy_with_rotor_inertia_J"] == 400.0  # the best start's own
    assert row["energy_with_rotor_inertia_range_J"] == [200.0, 400.0]
    assert row["best_min_limit_margin_with_rotor_inertia_over_starts"] == -1.0
    assert [s["converged"] for s in row["start_solves"]] == [True, False, True, True]
    assert row["start_solves"][1]["ocp_energy_J"] is None  # a failed start has no energy
    # equal energies: the earliest start
    tie = _attempt(
        [
            _solve(0, "Solve_Succeeded", energy=100.0, inertia_j=1.0),
            _solve(1, "Solve_Succeeded", energy=100.0, inertia_j=2.0),
        ]
    )
    assert tie.best.start == 0
    assert tie.row()["spread_J"] == 0.0


def test_status_summary_keeps_the_order_of_first_appearance():
    assert status_summary(["B", "A", "B"]) == "B x2, A"
    assert status_summary([]) == ""


def _motors_doc(attempts: list[MotorAttempt]) -> dict:
    rows = [a.row() for a in attempts]
    designs = sorted({a.design for a in attempts})
    return {
        "motor": {"name": "motor", "source": "a sheet"},
        "gearhead": {"name": "gear"},
        "unit_output_power_W": 339.0,
        "serial_output_drive_peak_power_W": None,
        "serial_output_drive_count_lower_bound": None,
        "regen_efficiency": 0.0,
        "attempts": rows,
        "smallest_solved_count": {
            d: min((a.count for a in attempts if a.design == d and a.solved), default=None)
            for d in designs
        },
        "comparison": [],
    }


def test_findings_say_no_start_converged_not_infeasible():
    failed = [_solve(s, "Infeasible_Problem_Detected") for s in range(3)]
    doc = _motors_doc(
        [
            _attempt(failed, "antagonistic", 16),
            _attempt(failed, "antagonistic", 32),
            _attempt(failed, "serial", 16),
            _attempt(
                [
                    _solve(0, "Solve_Succeeded", energy=120.0, inertia_j=300.0),
                    _solve(1, "Restoration_Failed"),
                    _solve(2, "Solve_Succeeded", energy=100.0, inertia_j=400.0),
                ],
                "serial",
                32,
            ),
        ]
    )
    text = report.findings(doc, [])
    # "infeasible" only inside Ipopt's status names, never as a verdict
    joined = " ".join(text).replace("Infeasible_Problem_Detected", "")
    assert "infeasib" not in joined.lower()
    assert any(
        t.startswith("antagonistic: no start converged at any count tried")
        and "16 (Infeasible_Problem_Detected x3); 32 (Infeasible_Problem_Detected x3)" in t
        for t in text
    )
    serial = next(t for t in text if t.startswith("serial: of the counts tried"))
    assert "32 units per drive" in serial
    assert "best of 2 converged starts of 3" in serial
    assert "spanning 20 J" in serial  # 120 - 100, from the row
    assert "No start converged at 16 (Infeasible_Problem_Detected x3)" in serial
    assert any("no device found within 32 units per drive" in t for t in text)
    assert any(t.startswith("Local optima:") and "up to 20 J (20.0 %" in t for t in text)


@pytest.fixture(scope="module")
def small_case(base_2001, serial_sized):
    """The serial design on the search's springs, its positive optimum on a coarse mesh, and
    the motor-limited-designs settings with that mesh, one count and two starts."""
    from vsaopt.run.runner import stiffness_spec
    from vsaopt.studies.realizable import sized_baseline, solve_sized

    settings = load_problem(
        "motor-limited-designs",
        {"ocp": {"intervals": 16}, "motors": {"counts": [512], "starts": 2}},
    ).settings
    stiff = stiffness_spec(settings, base_2001.profile)
    traj, profile = base_2001.trajectory, base_2001.profile
    ref = solve_sized(
        serial_sized,
        "positive",
        traj,
        profile,
        stiff,
        sized_baseline(serial_sized, traj, profile, grid_points=2001),
        n=settings.ocp.intervals,
        transcription=settings.ocp.transcription,
        ipopt_options=settings.ocp.ipopt_options(),
    )
    assert ref.success, ref.status
    return {"serial": serial_sized}, {"serial": ref}, traj, profile, stiff, settings


#: with the spring searches (tests/conftest.py): small_case's serial_sized is computed once
@pytest.mark.xdist_group("sized-springs")
def test_the_rows_do_not_depend_on_the_worker_count(small_case):
    """Each start is deterministic and the solves are read in a fixed order: 1 and 2 workers
    give the same rows to the last bit (their JSON); the row is the least converged start."""
    from vsaopt.studies.motor_study import run_motor_study

    one, _ = run_motor_study(*small_case, workers=1)
    two, _ = run_motor_study(*small_case, workers=2)
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)
    (row,) = one["attempts"]
    assert row["starts"] == 2
    assert [s["guess_weight"] for s in row["start_solves"]] == [0.0, 1.0]
    done = [s["ocp_energy_J"] for s in row["start_solves"] if s["converged"]]
    assert row["converged"] == len(done)
    if done:
        assert row["ocp_energy_J"] == min(done)
        assert row["spread_J"] == max(done) - min(done)
    else:
        assert row["ocp_energy_J"] is None


def _pair(inertia_margins=INERTIA) -> list[MotorAttempt]:
    """Both designs at 64 units per drive: antagonistic 300 and 200 J, serial one converged
    start of 100 J (OCP energies; re-evaluated 0.1 % more)."""
    ant = _attempt(
        [
            _solve(0, "Solve_Succeeded", 300.0, 1.0, inertia_margins),
            _solve(1, "Solve_Succeeded", 200.0, 1.0, inertia_margins),
        ],
        "antagonistic",
        64,
    )
    ser = _attempt(
        [_solve(0, "Restoration_Failed"), _solve(1, "Solve_Succeeded", 100.0, 2.0, inertia_margins)]
    )
    return [ant, ser]


def _sentence(attempts, comparison) -> str:
    doc = _motors_doc(attempts)
    doc["comparison"] = comparison
    return next(t for t in report.findings(doc, []) if t.startswith("At 64 units per drive"))


def test_the_comparison_takes_each_designs_best_converged_start():
    from vsaopt.studies.motor_study import _comparison

    lone = _attempt([_solve(0, "Solve_Succeeded", energy=1.0)], "antagonistic", 128)
    (c,) = _comparison([*_pair(), lone])  # 128: the serial design has no row
    assert c["count_per_drive"] == 64
    assert c["antagonistic_J"] == pytest.approx(200.0 * 1.001)  # re-evaluated, best start
    assert c["serial_J"] == pytest.approx(100.0 * 1.001)
    assert c["ratio"] == pytest.approx(2.0)
    sentence = _sentence(_pair(), [c])
    assert "span 100 J and 0 J" in sentence  # each design's converged starts
    assert "neither is a device" in sentence  # every converged start violates a limit
    # motions the rotors can follow: a ranking, unless the difference is within a spread
    followable = _pair({"drive": {"voltage": 0.1}, "tune": {"voltage": 0.2}})
    assert "the paper's ranking (antagonistic more) holds" in _sentence(followable, [c])
    wide = _pair({"drive": {"voltage": 0.1}, "tune": {"voltage": 0.2}})
    wide[0] = _attempt(
        [*wide[0].solves, _solve(2, "Solve_Succeeded", 350.0, 1.0, {"drive": {"voltage": 0.1}})],
        "antagonistic",
        64,
    )  # its starts now span 150 J, more than the designs' difference
    assert "within the starts' spread" in _sentence(wide, [c])
