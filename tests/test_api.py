"""The Python API mirrors the CLI."""

import sys
from pathlib import Path

import pytest

import vsaopt


def test_api_solve_matches_calibration():
    prob = vsaopt.load_problem("paper-baseline", {"evaluation": {"grid_points": 1001}})
    run = vsaopt.solve(prob)
    doc = run.to_dict()
    assert doc["designs"]["serial"]["energy_J"] == pytest.approx(19.0, rel=1e-6)
    # the histories: design -> column -> array, the link work from them by hand
    h = run.histories["serial"]  # the Case's column names (vsaopt.results.columns)
    assert {"t_s", "theta_rad", "omega_rad_per_s", "alpha_rad_per_s2"} <= set(h)
    assert {"torque_Nm", "stiffness_Nm_per_rad", "power_W", "energy_J"} <= set(h)
    assert {"position_tune", "power_W_tune", "spring1_compression_m", "spring1_force_N"} <= set(h)
    n = h["t_s"].size
    assert all(v.shape == (n,) for v in h.values())
    w = h["work_out_J"][-1]
    assert w == pytest.approx(doc["designs"]["serial"]["link_work_J"], rel=1e-12)


def test_import_leaves_matplotlib_and_version():
    import importlib.metadata
    import subprocess
    import sys

    code = "import sys, vsaopt; assert 'matplotlib' not in sys.modules; print(vsaopt.__version__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == importlib.metadata.version("vsaopt")


@pytest.mark.slow
def test_api_sweep_returns_tidy_rows():
    """A composed study's sweep: one row per value, in the file's order; at the paper's ball
    the serial design's net energy is the 19 J its release speed was calibrated on (held)."""
    rows = vsaopt.sweep("sweep-ball-mass", workers=2)
    assert [r["task.ball_mass_kg"] for r in rows] == pytest.approx([0.05 * i for i in range(11)])
    assert {"status", "serial.net_drive_work_J", "serial.link_work_J"} <= set(rows[0])
    assert rows[3]["serial.net_drive_work_J"] == pytest.approx(19.0, rel=1e-9)


def test_cli_histories_csv(tmp_path):
    """`vsaopt solve ... --histories` writes one tidy CSV per design whose last work_out_J
    is the document's link work (rel 1e-12: the same numbers, printed by repr)."""
    import csv
    import json
    import os
    import subprocess

    exe = str(Path(sys.executable).with_name("vsaopt"))  # this venv's, whatever PATH is
    cmd = [exe, "solve", "paper-baseline", "--out", "out", "--no-figures", "--histories"]
    cmd += ["--set", "evaluation.grid_points=501", "--set", "ocp.confirm_baseline=false"]
    cmd += ["--set", "model.tuning_work_convention=exact", "--set", "throw.window_end=rest"]
    cmd += ["--set", "evaluation.readings=false"]  # the kind-based exact accounting
    env = os.environ | {"MPLBACKEND": "Agg"}
    subprocess.run(cmd, cwd=tmp_path, check=True, capture_output=True, env=env)
    doc = json.loads((tmp_path / "out" / "baseline.json").read_text())
    for design in ("antagonistic", "serial"):
        with (tmp_path / "out" / f"histories_{design}.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        assert {"t_s", "theta_rad", "torque_Nm", "stiffness_Nm_per_rad", "power_W"} <= set(rows[0])
        link = doc["designs"][design]["link_work_J"]
        assert float(rows[-1]["work_out_J"]) == pytest.approx(link, rel=1e-12)
