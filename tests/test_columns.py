"""One vocabulary of history columns: run.histories and histories_*.csv use the Case's
names (vsaopt.results.columns); the old names read with a DeprecationWarning."""

from __future__ import annotations

import numpy as np
import pytest

import vsaopt
from vsaopt.results.cases import COLUMNS
from vsaopt.results.columns import Columns, public, public_name


@pytest.fixture(scope="module")
def baseline():
    prob = vsaopt.load_problem(
        "paper-baseline", {"evaluation": {"grid_points": 501}, "ocp": {"confirm_baseline": False}}
    )
    return vsaopt.solve(prob)


def test_run_histories_share_the_case_columns(baseline):
    """Every column a case has (but per-drive force) is a run.histories column of the same
    values, for each design (it was t, theta, theta_d, ... beside t_s, theta_rad, ...)."""
    for case in baseline.cases:
        h = baseline.histories[case.design]
        for name in COLUMNS:
            assert name in h, (case.design, name)
            np.testing.assert_array_equal(h[name], case.histories[name])
        for col in case.histories:
            if not col.startswith("force_"):
                assert col in h, (case.design, col)


def test_old_names_warn_and_read_the_column(baseline):
    h = baseline.histories["serial"]
    with pytest.warns(DeprecationWarning, match="'theta_d' is now 'omega_rad_per_s'"):
        omega = h["theta_d"]
    np.testing.assert_array_equal(omega, h["omega_rad_per_s"])
    assert "theta_d" not in h
    with pytest.raises(KeyError):
        h["no_such_column"]


def test_histories_csv_header_uses_the_public_names(baseline, tmp_path):
    from vsaopt.reports.histories import write_histories

    names = write_histories(baseline, tmp_path)
    header = (tmp_path / names[0]).read_text().splitlines()[0].split(",")
    assert header[:4] == ["t_s", "theta_rad", "omega_rad_per_s", "alpha_rad_per_s2"]
    assert not {"t", "theta", "theta_d", "k_tors"} & set(header)


@pytest.mark.parametrize(
    ("internal", "shown"),
    [
        ("t", "t_s"),
        ("k", "stiffness_Nm_per_rad"),
        ("torque", "torque_Nm"),
        ("power_tune_W", "power_W_tune"),
        ("pos_q1", "position_q1"),
        ("power_drive", "quadrature_power_W_drive"),
        ("power_t", "quadrature_t_s"),
        ("power_W", "power_W"),
        ("position_q1", "position_q1"),
        ("spring1_force_N", "spring1_force_N"),
        ("k_rate_control", "k_rate_control"),
    ],
)
def test_public_name(internal, shown):
    assert public_name(internal) == shown


def test_public_keeps_the_first_of_two_columns_of_one_name():
    cols = public({"k": np.ones(2), "k_tors": np.zeros(2)})
    assert isinstance(cols, Columns)
    assert list(cols) == ["stiffness_Nm_per_rad"]
    assert cols["stiffness_Nm_per_rad"][0] == 1.0
