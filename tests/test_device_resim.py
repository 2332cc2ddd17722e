"""The device optimum's re-simulation (vsaopt.studies.device_resim, issue 31).

Per design: the re-simulator's dynamics, written apart from the OCP's (numpy, its own
assembly of spring reactions, drive forces and inertias), give at every node of a
solution the accelerations the OCP's transcription holds there (the same model, the same
smoothing): what the forward simulation integrates is the OCP's model, so a difference
between the two is the transcription's error, not a second model's. Then the rigid
design's optimum on a small mesh, after the smoothing continuation, re-simulates within
the issue's tolerances (1 % speed, 2 % energy) with exact signs; and the study's row
reports its errors, the smoothing's residual and whether they hold, consistently.
"""

import numpy as np
import pytest

from vsaopt.core.params import BodyParams
from vsaopt.ocp.device import DeviceOcp, build
from vsaopt.ocp.device_solve import node_energy, solve_continued, solve_nlp
from vsaopt.physics.designs import get_design
from vsaopt.physics.motor_unit import Smoothing
from vsaopt.specs.device import DeviceParams
from vsaopt.studies.device_resim import (
    ENERGY_TOL,
    SMOOTHING_TOL,
    SPEED_TOL,
    node_accelerations,
    resimulate,
)
from vsaopt.studies.device_throw import _numeric_springs, template

#: test_device_ocp's group: the study row below is conftest's rigid_device_case, solved
#: once for both modules in one worker
pytestmark = pytest.mark.xdist_group("test_device_ocp")

PARAMS = DeviceParams(nodes_push=16, nodes_brake=12, starts=1)
BODY = BodyParams()
PULLEY = 0.05
DESIGNS = ("rigid", "sea", "antagonistic", "serial")


def _ocp(name, **kw):
    _, _, _, _, base = template(PARAMS, BODY, PULLEY)
    return DeviceOcp(
        design=get_design(name),
        objective="max_speed",
        target_speed=None,
        counts=None,
        spring_count=None,
        **(base | kw),
    )


@pytest.mark.parametrize("name", DESIGNS)
def test_resimulation_dynamics_are_the_ocps_at_the_nodes(name):
    """At each node of a point of the NLP (a few Ipopt iterations from the first guess:
    the identity holds at any point, optimal or not) the re-simulator's accelerations
    equal the transcription's, to round-off (1e-9 relative to the largest)."""
    smooth = Smoothing(2.0, 2.0)
    ocp = _ocp(name, smoothing=smooth)
    sol = solve_nlp(build(ocp), max_iter=5)
    design = ocp.design
    springs = _numeric_springs(design, sol["values"])
    drives = [d for d in design.device_drives if design.device_drives[d] != "joint"]
    v = sol["values"]
    for k, jj in enumerate((BODY.j_before, BODY.j_after)):
        got = node_accelerations(
            sol,
            design,
            ocp.unit,
            springs,
            pulley_radius=PULLEY,
            smooth=smooth,
            phase=k,
            inertia=jj,
        )
        want = np.column_stack([v[f"a_th{k}"]] + [v[f"a_{d}{k}"] for d in drives])
        for c in range(want.shape[1]):
            top = max(float(np.max(np.abs(want[:, c]))), 1e-12)
            assert np.max(np.abs(got[:, c] - want[:, c])) <= 1e-9 * top, (name, k, c)


def test_rigid_optimum_resimulates():
    """The rigid drive's fastest throw on 32 + 24 intervals after the continuation: its
    currents forward through the model with exact signs reach the release speed within
    SPEED_TOL (1 %) and the energy within ENERGY_TOL (2 %). The rigid joint's dynamics
    are linear in the current apart from the signs (omega' linear in t between nodes, so
    the collocation is exact there), so only the signs' switches inside an interval can
    separate them (on 16 + 12 intervals an optimum missed by 1.2 %, on 32 + 24 by
    0.14 % in speed and 0.11 % in energy; with the trapezoidal transcription before, an
    optimum reversing the motor under load inside a long interval missed by 11 % on
    16 + 12)."""
    ocp = _ocp("rigid", nodes=(32, 24))
    sol, o, _ = solve_continued(ocp)
    assert sol["success"], sol["status"]
    design = o.design
    kw = {
        "pulley_radius": PULLEY,
        "j_before": BODY.j_before,
        "j_after": BODY.j_after,
        "theta_range": o.theta_range,
        "regen_efficiency": 0.0,
        "rms_cycle_s": o.rms_cycle_s,
    }
    exact = resimulate(sol, design, o.unit, None, smooth=None, **kw)
    assert exact["success"], exact["message"]
    assert abs(exact["speed_error_rel"]) <= SPEED_TOL
    assert abs(exact["energy_error_rel"]) <= ENERGY_TOL
    # the errors are what they say: against the optimum's release and node energy
    w = float(sol["values"]["release"][0])
    assert exact["speed_error_rel"] == pytest.approx(
        (exact["release_speed_rad_per_s"] - w) / w, rel=1e-12
    )
    e = node_energy(sol["values"], list(design.device_drives), 0.0)
    assert exact["energy_error_rel"] == pytest.approx(
        (exact["electrical_energy_J"] - e) / e, rel=1e-12
    )


def test_study_row_reports_the_resimulation_consistently(rigid_device_case):
    """solve_case's row: the errors, the residual and ``holds`` agree with the tolerances;
    every step of the refinement names its mesh; the reported mesh is the last solved.
    (The rigid drive's fastest throw on 16 + 12 intervals with one refinement; two starts,
    conftest's rigid_device_case, which test_device_ocp's chain test reads too.)"""
    params, out = rigid_device_case
    assert (params.nodes_push, params.nodes_brake, params.refinements) == (16, 12, 1)
    row = out["row"]
    assert row["success"], row["status"]
    rs = row["resimulation"]
    assert rs["steps"]
    assert all(len(st["nodes"]) == 2 for st in rs["steps"])
    expected = (
        rs["signs"] is not None
        and abs(rs["speed_error_rel"]) <= SPEED_TOL
        and abs(rs["energy_error_rel"]) <= ENERGY_TOL
        and abs(rs["smoothing_residual_speed_rel"]) <= SMOOTHING_TOL
        and abs(rs["smoothing_residual_energy_rel"]) <= SMOOTHING_TOL
    )
    assert rs["holds"] is bool(expected)
    assert row["resim_holds"] is rs["holds"]
    assert row["nodes"] == rs["steps"][-1]["nodes"]
    assert row["smoothing_width"] == 0.2
