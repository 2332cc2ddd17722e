"""The composed histories' running works, figures by quantity and the paper's Table III
(vsaopt.compose.terms.cumulative, vsaopt.compose.evaluate.histories, vsaopt.compose.figures,
vsaopt.paper.table_iii).

Hand values: the running Simpson integral is exact for cubics at the nodes and for quadratics
at the midpoints (rounding only: 1e-13 asserted). Physics: on the paper's throw under exact step
work the drives' running work ends at the net drive work and the energy stored W_in - W_out at
the springs' energy change (the energy identity), the histories on 1000 intervals against the
metrics on 2000: Simpson's error (fourth order, 5e-8 J seen; 1e-6 J asserted).
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from test_compose_sweep import R2
from vsaopt.compose.cases import load_cases
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import histories, metrics
from vsaopt.compose.nlp import parameters
from vsaopt.compose.study import solve_cases, write_cases
from vsaopt.compose.terms import cumulative
from vsaopt.core.errors import InputError


def test_the_running_integral_is_simpsons_with_its_midpoints():
    """Two segments (the second starting at a repeated time, as a break of the quadrature):
    f = 3t^2 - 2t + 1 integrates to t^3 - t^2 + t exactly at every point (a quadratic)."""
    t = np.concatenate([np.linspace(0.0, 1.0, 9), np.linspace(1.0, 1.6, 5)])
    f = 3 * t**2 - 2 * t + 1
    assert np.max(np.abs(cumulative(t, f) - (t**3 - t**2 + t))) <= 1e-13
    cubic = 4 * t**3  # exact at the nodes (Simpson), its midpoints carry h^4 / 64 terms
    nodes = np.r_[np.arange(0, 9, 2), np.arange(9, 14, 2)]
    assert np.max(np.abs(cumulative(t, cubic)[nodes] - t[nodes] ** 4)) <= 1e-13


THROW = """designs = ["rigid", "antagonistic", "serial"]
[task]
kind = "throw"
release_speed_rad_per_s = 31.0
[decisions]
stiffness_phases_Nm_per_rad = [124.0, 252.0, 549.0]
[reading]
serial_preload = "secant"
serial_power = "output"
[[objective]]
quantity = "drive_power"
activation = "net"
[ocp]
intervals = 500
"""


def test_the_running_works_end_at_the_metrics_and_keep_the_energy_identity(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text(THROW)
    (case,) = load_cases(p)
    for design in ("rigid", "antagonistic", "serial"):
        face = get_face(design)
        par = parameters(case.problem, face, {})
        h = histories(case.problem, face, par, 1000)
        m = metrics(case.problem, face, par, 2000)
        assert h["drive_work_J"][-1] == pytest.approx(m["net_drive_work_J"], abs=1e-6)
        assert h["link_work_J"][-1] == pytest.approx(m["link_work_J"], abs=1e-6)
        assert h["stored_energy_J"][-1] == pytest.approx(m["spring_energy_change_J"], abs=1e-6)
    # the rigid drive stores nothing: W_in = W_out at every point
    h = histories(case.problem, get_face("rigid"), {}, 200)
    assert np.max(np.abs(h["stored_energy_J"])) <= 1e-9


FIGURES = (
    THROW.replace('"rigid", ', "")
    + """
[paper]
table_iii = true
[[figure]]
name = "work"
y = ["drive_work_J", "link_work_J"]
[[figure]]
name = "springs"
y = ["*_compression_m"]
designs = ["serial"]
"""
)


def test_figures_are_drawn_from_the_histories_and_table_iii_states_each_role(tmp_path):
    """Each figure's files exist; Table III's rows carry the paper's values and, without a
    calibration, every energy of the paper's designs is a prediction."""
    p = tmp_path / "f.toml"
    p.write_text(FIGURES)
    cases = load_cases(p)
    write_cases(cases, solve_cases(cases, 1), tmp_path / "out")
    for stem in ("work", "springs"):
        assert (tmp_path / "out" / f"{stem}.png").stat().st_size > 1000
    with (tmp_path / "out" / "table_iii.csv").open() as f:
        rows = {r["design"]: r for r in csv.DictReader(f)}
    assert float(rows["antagonistic"]["paper_J"]) == 26.5
    assert float(rows["serial"]["paper_J"]) == 19.0
    assert {r["role"] for r in rows.values()} == {"prediction"}
    w_out = 0.5 * 0.15 * R2 * 31.0**2  # the ball's kinetic energy at the release (rest to rest)
    for r in rows.values():
        assert float(r["W_out_J"]) == pytest.approx(w_out, rel=1e-6)


@pytest.mark.parametrize(
    ("figure", "needle"),
    [
        ('name = "a"\ny = ["nope_J"]\n', "y 'nope_J' is no history column"),
        ('name = "a"\ny = ["theta_rad"]\nx = "t*"\n', "x must be one history column"),
        ('name = "a b"\ny = ["theta_rad"]\n', "name must be a distinct file stem"),
        ('name = "a"\ny = ["theta_rad"]\ncases = ["x"]\n', "cases: 'x' is not a case"),
        ('name = "a"\ny = ["theta_rad"]\ndesigns = ["sea"]\n', "designs must be a list"),
    ],
)
def test_a_bad_figure_is_refused_in_one_line_and_nothing_is_written(tmp_path, figure, needle):
    p = tmp_path / "f.toml"
    p.write_text(THROW + "[[figure]]\n" + figure)
    out = tmp_path / "out"

    def solve_and_write():
        cases = load_cases(p)
        write_cases(cases, solve_cases(cases, 1), out)

    with pytest.raises(InputError, match=needle):
        solve_and_write()
    assert not out.exists()


def test_a_held_calibration_names_its_case_in_table_iii(tmp_path):
    """The calibrated design in the calibration's case is 'calibrated'; in another case, at
    the same held speed, its energy is computed under another reading: a prediction."""
    text = (
        THROW.replace("release_speed_rad_per_s = 31.0\n", "")
        + """
[paper]
table_iii = true
[calibrate]
key = "task.release_speed_rad_per_s"
design = "serial"
target = 19.0
bracket = [5.0, 60.0]
metric = "net_drive_work_J"
hold = true
case = "exact"
[[case]]
name = "exact"
[[case]]
name = "ignore"
reading.step_work = "ignore"
"""
    )
    p = tmp_path / "c.toml"
    p.write_text(text.replace("intervals = 500", "intervals = 100"))
    cases = load_cases(p)
    write_cases(cases, solve_cases(cases, 1), tmp_path / "out", figures=False)
    with (tmp_path / "out" / "table_iii.csv").open() as f:
        roles = {(r["case"], r["design"]): r["role"] for r in csv.DictReader(f)}
    assert roles[("exact", "serial")] == "calibrated"
    assert roles[("ignore", "serial")] == "prediction"
    assert roles[("exact", "rigid")] == "reference (not in the paper)"
