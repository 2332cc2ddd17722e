"""Readings of Table III (vsaopt.studies.readings): window endings, the full relation, the fits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.config.problem import load_problem, to_baseline_spec
from vsaopt.core.params import BodyParams
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.studies.reading_fits import energy_curves, fit_cut, fit_release_speed
from vsaopt.studies.reading_map import reading_map
from vsaopt.studies.readings import (
    Reading,
    energy_difference,
    evaluate_reading,
    reading_of,
    select_reading,
    stiffening_difference,
    windowed,
)
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

#: one worker (tests/conftest.py): the reading map of the main job is computed once
pytestmark = pytest.mark.xdist_group("test_readings")

R = 0.05
K_RATE, K_OFFSET = 2.4e7, -4.3e5


def _u(x):
    """U(x) = integral of x (k_rate x + k_offset) dx, the paper's law by hand."""
    return K_RATE * x**3 / 3 + K_OFFSET * x**2 / 2


def test_stiffening_difference_by_hand():
    """D(124, 549) from eqs. (8), (19) and U by hand: 2[U(S/2)] - 2[U(x)] at both ends."""

    def s(k):
        return (k / (2 * R * R) - K_OFFSET) / K_RATE  # eq. (8): q1 + q2; eq. (19): x

    hand = 2 * (_u(s(549) / 2) - _u(s(124) / 2)) - 2 * (_u(s(549)) - _u(s(124)))
    law = Model().law
    assert stiffening_difference(124.0, 549.0, law, R) == pytest.approx(hand, rel=1e-12)
    # the number the issue quotes, to its 4 digits
    assert hand == pytest.approx(-16.69, abs=5e-3)


WINDOWS = [
    ("rest", None, 31.0),
    ("stop", None, 22.0),
    ("cut", 0.2200, 30.0),  # before the release: no ball thrown yet
    ("cut", 0.2290, 25.0),
    ("cut", 0.2327, 28.5),
    ("cut", 0.2360, 40.0),
]


@pytest.mark.parametrize(("window", "t_cut", "speed"), WINDOWS)
@pytest.mark.parametrize("drive", ["output", "input"])
def test_full_relation_on_several_windows(window, t_cut, speed, drive):
    """W_ant - W_ser = D(k0, kf) + Tf^2/2kf - T0^2/2k0 (output form), = D (input form),
    with exact step work, for any window: to 1e-9 J. Both discrete evaluations share the
    link work's quadrature, so the relation holds to rounding (measured ~1e-13 J)."""
    thr = ThrowParams(release_speed=speed, window_end=window, t_window_end=t_cut)
    model = Model(serial_drive=drive)
    ev, traj = evaluate_reading(Reading("exact", "exact", drive, window), thr, model)
    ant, ser = ev["antagonistic"], ev["serial"]
    k = ser.history["k_tors"]
    diff = ant.totals["energy_J"] - ser.totals["energy_J"]
    want = energy_difference(
        k[0],
        k[-1],
        ser.totals["initial_torque_Nm"],
        ser.totals["final_torque_Nm"],
        model.law,
        R,
        drive,
    )
    assert diff == pytest.approx(want, abs=1e-9)
    if window == "rest":
        assert abs(ser.totals["final_torque_Nm"]) < 1e-9


def test_window_endings():
    """rest: at rest, torque zero; stop: velocity zero under the phase-3 law T = -k3 (theta -
    theta_zero); cut: ends at the cut, equal to the rest motion on the common window."""
    b = BodyParams()
    rest = reconstruct_throw(ThrowParams(release_speed=30.0), b)
    stop = reconstruct_throw(ThrowParams(release_speed=30.0, window_end="stop"), b)
    cut = reconstruct_throw(ThrowParams(release_speed=30.0, window_end="cut", t_window_end=0.233))
    th, om, al = rest.sample([rest.t_end])
    assert abs(om[0]) < 1e-9
    assert abs(al[0]) < 1e-6
    th, om, al = stop.sample([stop.t_end])
    assert abs(om[0]) < 1e-9 * 30
    th_z = stop.sample([stop.events["torque_zero"]])[0][0]
    # the phase-3 law holds at the stop (the torque J_after theta_dd) [Nm], to rounding
    assert b.j_after * al[0] == pytest.approx(-549.0 * (th[0] - th_z), rel=1e-9)
    assert stop.t_end < rest.t_end
    assert stop.events["stop"] == stop.t_end
    assert cut.t_end == 0.233
    t = np.linspace(0.0, 0.233, 101)
    for a, c in zip(rest.sample(t), cut.sample(t), strict=True):
        assert np.array_equal(a, c)


def test_cut_out_of_the_braking_phase_is_refused():
    from vsaopt.core.errors import InputError

    with pytest.raises(InputError, match="t_window_end"):
        reconstruct_throw(ThrowParams(window_end="cut", t_window_end=0.21))
    with pytest.raises(InputError, match="t_window_end"):
        ThrowParams(window_end="cut")


def test_window_before_release_is_evaluated_to_its_end():
    """A window ending before the release is evaluated to its end, not to 0.225 s."""
    traj = reconstruct_throw(ThrowParams(release_speed=30.0, window_end="cut", t_window_end=0.22))
    prof = identify_stiffness(traj).profile(traj.t_start, traj.t_end)
    ev = evaluate("serial", traj, prof, Model(), n=1001)
    assert ev.history["t"][-1] == pytest.approx(0.22, abs=1e-15)
    assert ev.totals["ball_energy_J"] == 0.0


def test_identification_does_not_depend_on_the_amplitude():
    """energy_curves identifies the profile once per window: it must not move with speed."""
    a = identify_stiffness(reconstruct_throw(ThrowParams(release_speed=10.0, window_end="stop")))
    b = identify_stiffness(reconstruct_throw(ThrowParams(release_speed=80.0, window_end="stop")))
    pa, pb = a.profile(0, 1), b.profile(0, 1)
    assert np.allclose(pa.times, pb.times, rtol=0, atol=1e-12)
    assert np.allclose(pa.values, pb.values, rtol=1e-9)


@pytest.mark.parametrize("conv", ["exact", "zoh-after", "trapezoid"])
def test_energy_curves_are_the_cubic_the_evaluation_gives(conv):
    """The cubic through four probes predicts a fifth, independent evaluation to 1e-9 J."""
    thr = ThrowParams(window_end="stop")
    c = energy_curves(
        thr, Model(), n=1001, ant_conventions=(conv,), serial_keys=((conv, "output"),)
    )
    for w in (17.3, 63.0):
        r = Reading(conv, conv, "output", "stop")
        ev, _ = evaluate_reading(r, dataclasses.replace(thr, release_speed=w), Model(), n=1001)
        for design, coef in (
            ("antagonistic", c.antagonistic[conv]),
            ("serial", c.serial[(conv, "output")]),
        ):
            pred = np.polynomial.polynomial.polyval(w, coef)
            assert pred == pytest.approx(ev[design].totals["energy_J"], abs=1e-9)


@pytest.mark.parametrize(
    "reading",
    [
        Reading("zoh-after", "zoh-after", "output", "stop"),
        Reading("trapezoid", "zoh-before", "input", "rest"),
    ],
)
def test_fitted_speed_gives_19_J_by_direct_evaluation(reading):
    thr = ThrowParams()
    w = fit_release_speed(reading, thr, Model(), n=2001)
    ev, _ = evaluate_reading(reading, dataclasses.replace(thr, release_speed=w), Model(), n=2001)
    assert ev["serial"].totals["energy_J"] == pytest.approx(19.0, abs=1e-9)


def test_two_scalar_fit_meets_both_numbers_and_the_relation():
    """Exact step work, window cut: both Table III numbers, Tf = -sqrt(2 kf (7.5 - D))."""
    r = Reading("exact", "exact", "output", "cut")
    w, tc = fit_cut(r, ThrowParams(), Model(), n=2001)
    thr = ThrowParams(release_speed=w, window_end="cut", t_window_end=tc)
    ev, _ = evaluate_reading(r, thr, Model(), n=2001)
    assert ev["serial"].totals["energy_J"] == pytest.approx(19.0, abs=1e-6)
    assert ev["antagonistic"].totals["energy_J"] == pytest.approx(26.5, abs=1e-4)
    d = stiffening_difference(124.0, 549.0, Model().law, R)
    tf = -np.sqrt(2 * 549.0 * (7.5 - d))
    assert ev["serial"].totals["final_torque_Nm"] == pytest.approx(tf, rel=1e-4)


def test_windowed_keeps_the_cut_only_for_cut():
    thr = ThrowParams(window_end="cut", t_window_end=0.233)
    assert windowed(thr, "stop").t_window_end is None
    assert windowed(thr, "cut").t_window_end == 0.233


@pytest.fixture(scope="module")
def main_problem_map():
    spec = to_baseline_spec(load_problem("paper-baseline"))
    return spec, reading_map(spec.throw, spec.model, n=spec.grid_points)


def test_main_job_reading_is_the_one_the_rule_picks(main_problem_map):
    """paper-baseline's settings name the reading that selection rule picks from the map:
    if the physics or the map moved, this fails instead of the README going stale."""
    spec, rows = main_problem_map
    pick = select_reading(rows)
    assert pick is not None
    mine = reading_of(spec.model, spec.throw).as_dict()
    assert {k: pick[k] for k in mine} == mine
    assert pick["fitted"] == "release_speed"
    assert pick["antagonistic_J"] == pytest.approx(26.5, rel=0.05)
    assert pick["serial_J"] == pytest.approx(19.0, abs=1e-8)


def test_map_rows_are_complete(main_problem_map):
    _, rows = main_problem_map
    one = [r for r in rows if r["fitted"] == "release_speed"]
    assert len(one) == 5 * 5 * 2 * 2  # conventions x conventions x drives x (rest, stop)
    keys = {
        (r["antagonistic_convention"], r["serial_convention"], r["serial_drive"], r["window_end"])
        for r in one
    }
    assert len(keys) == len(one)
    # a two-scalar row exists exactly where no one-scalar row of its triple reproduces
    for r in rows:
        if r["fitted"] != "release_speed":
            trip = [
                x
                for x in one
                if x["antagonistic_convention"] == r["antagonistic_convention"]
                and x["serial_convention"] == r["serial_convention"]
                and x["serial_drive"] == r["serial_drive"]
            ]
            assert not any(x["reproduces_table_iii"] for x in trip)


def test_power_sign_ignores_round_off():
    """A power zero in exact arithmetic (here +/- 1e-12 of its peak after t = 1) does not
    turn negative by round-off; a real sign change is found by linear interpolation."""
    from vsaopt.studies.readings import _first_negative_after

    t = np.linspace(0.0, 2.0, 2001)
    p = np.where(t < 1.0, 100.0 * np.sin(np.pi * t), 1e-10 * np.cos(500 * t))
    assert np.isnan(_first_negative_after(t, p, 0.1))
    q = 100.0 * np.cos(np.pi * t)  # negative from t = 0.5
    assert _first_negative_after(t, q, 0.1) == pytest.approx(0.5, abs=1e-6)
