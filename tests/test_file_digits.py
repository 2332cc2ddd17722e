"""How floats are written (vsaopt.core.jsonable.file_float): the rules that keep files the
same on another machine, each on hand-picked values."""

from __future__ import annotations

import math

from vsaopt.core.jsonable import FILE_DIGITS, file_float, rounded
from vsaopt.reports.tables import to_csv, to_markdown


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
