"""The Python API mirrors the CLI."""

import pytest

import vsaopt


def test_api_solve_matches_calibration():
    prob = vsaopt.load_problem("paper-baseline", {"evaluation": {"grid_points": 1001}})
    doc = vsaopt.solve(prob)
    assert doc["designs"]["serial"]["energy_J"] == pytest.approx(19.0, rel=1e-6)


def test_api_sweep_returns_tidy_rows():
    rows = vsaopt.sweep("sweep-ball-mass")
    assert [r["index"] for r in rows] == list(range(11))
    assert {"body.m_ball", "status", "serial.energy_J"} <= set(rows[0])
