"""The paper's readings in the composed layout (vsaopt.compose.readings) against the kind-based
paper problems: Table III out of the composed path.

The kind-based baseline (vsaopt.studies.baseline, its own closed form on a trapezoidal grid and
its own Hermite-Simpson OCP) wrote results/paper-baseline*/baseline.json; here the composed throw
(vsaopt.compose.throw_task, Simpson on its segments) with the same reading, at the release speed
that run calibrated and the phase times it identified, must give the same energies. Tolerances:
1e-7 against the kind-based OCP's evaluation (both fourth order on fine meshes: seen 1e-9) and
the kind-based closed form's own error against it (its trapezoidal sums are second order: its
published energy identity residual, 1.3e-4 J, bounds it).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from test_compose_physics import problem_file, sinusoid_csv
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.nlp import parameters
from vsaopt.compose.problem import load_composed
from vsaopt.core.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def _composed(tmp_path, kind_run: dict, step_work: str, window_end: str):
    steps = [ph["t_start_s"] for ph in kind_run["stiffness_phases"][1:]]
    ks = [ph["stiffness_Nm_per_rad"] for ph in kind_run["stiffness_phases"]]
    p = tmp_path / "p.toml"
    p.write_text(
        f"""designs = ["antagonistic", "serial"]
[task]
kind = "throw"
release_speed_rad_per_s = {kind_run["release_speed_rad_per_s"]!r}
window_end = "{window_end}"
[decisions]
stiffness_phases_Nm_per_rad = {ks!r}
stiffness_steps_s = {steps!r}
[reading]
serial_preload = "secant"
serial_power = "output"
step_work = "{step_work}"
[[objective]]
quantity = "drive_power"
activation = "net"
[ocp]
intervals = 500
"""
    )
    return load_composed(p)


@pytest.mark.parametrize(
    ("name", "step_work", "window_end"),
    [("paper-baseline", "zoh-after", "stop"), ("paper-baseline-exact", "exact", "rest")],
)
def test_table_iii_from_the_composed_path(tmp_path, name, step_work, window_end):
    """Table III's reading (zoh-after, eq. (24), eq. (19), the window to the stop) and the exact
    one (rest to rest): each design's net energy, the composed against the kind-based."""
    kind = json.loads((ROOT / "results" / name / "baseline.json").read_text())
    prob = _composed(tmp_path, kind, step_work, window_end)
    for design in ("antagonistic", "serial"):
        face = get_face(design)
        m = metrics(prob, face, parameters(prob, face, {}), 4 * prob.mesh.intervals)
        ref = kind["designs"][design]
        assert math.isclose(m["net_drive_work_J"], ref["ocp_energy_J"], rel_tol=1e-7), design
        assert abs(m["net_drive_work_J"] - ref["energy_J"]) <= 1.5e-4, design
        assert math.isclose(m["link_work_J"], ref["link_work_J"], rel_tol=1e-7)
        if step_work == "exact":  # a conservative reading: net = link + the springs' change,
            # to Simpson's error on 2000 intervals (fourth order: 3e-9 J seen)
            assert abs(m["energy_identity_residual_J"]) <= 1e-7


def test_readings_refused_where_they_take_no_effect(tmp_path):
    sinusoid_csv(tmp_path / "m.csv")
    obj = '[[objective]]\nquantity = "drive_power"\n'
    cases = [
        ('["antagonistic"]', '[reading]\nserial_preload = "secant"\n', "serial is not among"),
        ('["serial"]', '[reading]\nserial_power = "output"\n', "expected reading.serial_preload"),
        (
            '["serial"]',
            '[reading]\nserial_preload = "secant"\n[decisions]\nstiffness = "constant"\n',
            "for an imposed stiffness",
        ),
        ('["serial"]', '[reading]\nstep_work = "zoh-after"\n', "nothing jumps"),
    ]
    for designs, body, message in cases:
        with pytest.raises(InputError, match=message):
            load_composed(problem_file(tmp_path, designs, obj + body))
