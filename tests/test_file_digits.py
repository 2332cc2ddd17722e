"""How floats are written (vsaopt.core.jsonable.file_float): the rules that keep files the
same on another machine, each on hand-picked values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsaopt.core.jsonable import FILE_DIGITS, file_float, rounded
from vsaopt.reports.tables import to_csv, to_markdown
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw


def test_plain_values_keep_ten_significant_digits():
    assert FILE_DIGITS == 10
    assert file_float(22.305185674321, "release_speed_rad_per_s") == 22.30518567
    assert file_float(1.23456789012e-5, "rotor_inertia_kg_m2") == 1.23456789e-5  # no floor


def test_diagnostics_keep_three_digits():
    # a residual that moved in its 6th digit on emulated other CPU kernels
    a, b = -6.327847046e-08, -6.327797308e-08
    assert file_float(a, "balance_residual_J") == file_float(b, "balance_residual_J") == -6.3e-8
    assert file_float(a, "fit_error") == file_float(b, "fit_error") == -6.33e-8
    assert file_float(7e-10, "residual_J") == 1e-9  # below the resolution: one unit
    assert file_float(0.1464358123, "order_vs_closed_form") == 0.146
    assert file_float(-2.722030473e-07, "rel_diff") == -2.72e-7
    assert file_float(14.1234, "spread") == 14.1
    # the calibrated design's relative difference: round-off of a zero, either sign
    assert file_float(3.739698609e-16, "relative_difference") == 0.0
    assert file_float(-5.609547914e-16, "relative_difference") == 0.0
    assert file_float(0.025582345, "relative_difference") == 0.0256


def test_one_rounding_only():
    # 38.998175354990 to 10 digits is ...35; first to 9 decimals (...355) then to 10 digits
    # would give ...36
    assert file_float(38.99817535499, "antagonistic_J") == 38.99817535
    assert file_float(-7.908519454, "energy_identity_residual_J") == -7.908519454


def test_energies_keep_nine_decimals_and_no_negative_zero():
    assert file_float(19.00000000049, "energy_J") == 19.0
    assert file_float(2.487e-14, "serial_stored_end_J") == 0.0
    z = file_float(-1e-15, "serial_stored_end_J")
    assert z == 0.0
    assert math.copysign(1.0, z) == 1.0
    assert file_float(-1.927116365e-06, "serial_stored_end_J") == -1.927e-06
    assert file_float(3.30283858e-06, "saving_pct") == 3.3e-06
    assert file_float(52.92345678912, "saving_pct") == 52.92345679


def test_documents_and_tables_use_the_keys():
    doc = rounded({"a": {"residual_J": [1.23456e-3, 2.0e-14], "energy_J": 1.0 / 3.0}})
    assert doc == {"a": {"residual_J": [0.00123456, 0.0], "energy_J": 0.333333333}}
    rows = [{"energy_J": 2.487e-14, "x": 1.0 / 3.0}]
    assert to_csv(rows) == "energy_J,x\n0.0,0.3333333333\n"
    assert to_markdown(rows) == "| energy_J | x |\n|---|---|\n| 0 | 0.3333 |\n"
    assert math.isnan(file_float(math.nan, "energy_J"))


def test_trajectory_columns_keep_digits_of_their_scale(tmp_path):
    """write_csv writes each column at 9 significant digits of its largest magnitude: the
    round-off of a zero (an acceleration at rest) is 0 on every machine, every other value
    keeps its digits down to that step."""
    from vsaopt.physics.trajectory import column_resolution, load_csv, write_csv

    col = np.array([-1.36398829e-11, 312.345678912, -150.0, 2.5e-6])
    out = column_resolution(col)
    assert out[0] == 0.0
    assert not np.signbit(out[0])
    # the step is 1e-6 (9 digits of 312.3...): every value within half of it
    assert np.max(np.abs(out - col)) <= 0.5e-6
    assert np.array_equal(column_resolution(np.zeros(3)), np.zeros(3))
    traj = reconstruct_throw(ThrowParams(release_speed=22.3))
    write_csv(traj, tmp_path / "t.csv")
    back = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    t = traj.grid(1001)
    for got, want in zip(back.T, (t, *traj.sample(t)), strict=True):
        # written to 9 digits of each column's scale (half a step, and %.9g of the value)
        assert np.max(np.abs(got - want)) <= 1e-8 * np.max(np.abs(want))
    back_traj = load_csv(tmp_path / "t.csv", release_time=traj.release_time)
    assert back_traj.t_end == pytest.approx(traj.t_end, abs=1e-9)
