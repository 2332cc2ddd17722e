"""A sweep's report never mixes quantities: curves of different units get their own axes,
their difference or ratio is not written; an abscissa of lists is refused before any work;
a design's result columns (sea.*) are not taken for settings."""

from __future__ import annotations

import pytest

import vsaopt
from vsaopt.reports import sweep as report
from vsaopt.run.sweeps import load_sweep


def _rows():
    return [
        {
            "index": i,
            "status": "ok",
            "body.m_ball": m,
            "serial.energy_J": 10.0 + m,
            "serial.peak_power_W": 100.0 * m,
            "sea.energy_J": 9.0 + m,
            "sea.ocp_status": "Solve_Succeeded",
            "sea.stiffness_Nm_per_rad": 252.0,
        }
        for i, m in enumerate((0.1, 0.2, 0.3))
    ]


def test_finding_never_subtracts_a_power_from_an_energy():
    spec = {"x": "body.m_ball", "y": ["serial.energy_J", "serial.peak_power_W"]}
    text = report.finding(_rows(), spec)
    assert "serial.energy_J - serial.peak_power_W" not in text
    same = {"x": "body.m_ball", "y": ["serial.energy_J", "sea.energy_J"]}
    assert "serial.energy_J - sea.energy_J is 1 .. 1" in report.finding(_rows(), same)


def test_ratio_of_different_units_is_not_written():
    ratio = ["serial.energy_J", "serial.peak_power_W"]
    spec = {"x": "body.m_ball", "y": ["serial.energy_J"], "ratio": ratio}
    assert "exceeds" not in report.finding(_rows(), spec)


def test_results_of_the_sea_design_are_not_settings_held_fixed():
    spec = {"x": "body.m_ball", "y": ["serial.energy_J", "sea.energy_J"]}
    assert "Held fixed" not in report.finding(_rows(), spec)


def test_plot_puts_each_unit_on_its_own_axis():
    spec = {"x": "body.m_ball", "y": ["serial.energy_J", "serial.peak_power_W", "sea.energy_J"]}
    fig = report.plot(_rows(), spec)
    axes = fig.get_axes()
    assert len(axes) == 2
    assert "[J]" in axes[0].get_ylabel()
    assert "[W]" in axes[1].get_ylabel()
    assert len(axes[0].get_lines()) == 3  # two curves and the zero line
    colours = [ln.get_color() for ax in axes for ln in ax.get_lines() if ln.get_label()[0] != "_"]
    assert len(set(colours)) == 3


def test_non_numeric_cells_are_gaps_not_errors():
    rows = _rows()
    rows[1]["serial.energy_J"] = [1.0, 2.0]
    rows[2]["serial.energy_J"] = True
    col = report._column(rows, "serial.energy_J")
    assert col[0] == pytest.approx(10.1)
    assert all(v != v for v in col[1:])  # NaN


def test_an_abscissa_of_lists_is_refused_before_any_work(tmp_path):
    (tmp_path / "s.toml").write_text(
        'kind = "sweep"\n[sweep]\nproblem = "paper-baseline"\n'
        '[sweep.zip]\n"throw.stiffness" = [[100.0, 200.0, 300.0], [200.0, 300.0, 400.0]]\n'
        '[sweep.report]\nx = "throw.stiffness"\ny = ["serial.energy_J"]\n'
    )
    with pytest.raises(vsaopt.InputError, match="sweep.report.x = throw.stiffness takes values"):
        load_sweep(str(tmp_path / "s.toml"))
