"""Table III: the calibrated serial design and the antagonistic prediction."""

import pytest

from vsaopt.core.params import TABLE_I_STIFFNESS, TABLE_III_ENERGY
from vsaopt.studies.baseline import BaselineSpec, calibrate_release_speed, run_baseline

KR, KO, R = 2.4e7, -4.3e5, 0.05


@pytest.fixture(scope="module")
def result():
    return run_baseline(BaselineSpec(grid_points=2001))


def test_serial_is_calibrated_to_table_iii(result):
    # bisection to 1e-9 relative in the release speed
    assert result.evaluations["serial"].totals["energy_J"] == pytest.approx(
        TABLE_III_ENERGY["serial"], rel=1e-6
    )


def test_antagonistic_prediction_follows_from_end_states(result):
    # rest-to-rest, exact step work: W_ant - W_ser = spring-energy change of the pair
    # minus the serial tuning work, both by hand from eqs. (6), (13), (19): independent
    # of the motion. This is why no reconstruction reaches the paper's +7.5 J.
    def u(x):
        return KR * x**3 / 3 + KO * x**2 / 2

    xs = [(k / (2 * R * R) - KO) / KR for k in (TABLE_I_STIFFNESS[0], TABLE_I_STIFFNESS[2])]
    hand = 2 * (u(xs[1] / 2) - u(xs[0] / 2)) - 2 * (u(xs[1]) - u(xs[0]))
    e = {d: ev.totals["energy_J"] for d, ev in result.evaluations.items()}
    assert e["antagonistic"] - e["serial"] == pytest.approx(hand, abs=2e-3)
    assert hand == pytest.approx(-16.68, abs=0.01)


def test_stored_energy_peaks_at_the_torque_peak(result):
    # paper, Fig. 13: maximum at t = 0.203 s; the grid spacing is 0.12 ms
    t_peak = result.evaluations["antagonistic"].totals["stored_energy_peak_time_s"]
    assert abs(t_peak - 0.203) < 2e-3


def test_calibration_is_monotone_in_target():
    w1 = calibrate_release_speed("serial", 15.0, n=1001)
    w2 = calibrate_release_speed("serial", 25.0, n=1001)
    assert w1 < w2


def test_serial_spring_stays_in_range_antagonistic_does_not(result):
    s = result.evaluations["serial"].spring_range
    a = result.evaluations["antagonistic"].spring_range
    assert s["springs_fraction_negative_force"] == 0.0
    assert s["springs_fraction_outside_compression_range"] == 0.0
    assert a["spring1_fraction_negative_force"] > 0.5
