"""The device-limited throw OCP (vsaopt.ocp.device) on a small mesh (16 + 12 intervals,
one start): every design solves, its optimum keeps the budget and the joint range, its
energy survives the exact re-evaluation, the rigid optimum stays under a closed-form
bound, and the min-energy frontier and energy identities hold."""

import numpy as np
import pytest

from vsaopt.core.params import BodyParams
from vsaopt.ocp.device import DeviceOcp
from vsaopt.ocp.device_solve import node_energy, solve_continued
from vsaopt.physics.designs import get_design
from vsaopt.specs.device import DeviceParams
from vsaopt.studies.device_check import fine_histories, reevaluate
from vsaopt.studies.device_throw import _numeric_springs, template

#: one worker (tests/conftest.py): the fastest and frugal solves are computed once
pytestmark = pytest.mark.xdist_group("test_device_ocp")

PARAMS = DeviceParams(nodes_push=16, nodes_brake=12, starts=1)
BODY = BodyParams()
PULLEY = 0.05
DESIGNS = ("rigid", "sea", "antagonistic", "serial")
#: Ipopt's default bound_relax_factor (1e-8) lets bounded variables sit that far
#: outside; 1e-6 absolute covers it with room and is far below any physical scale here
BOUND_TOL = 1e-6
#: node_energy (composite Simpson on each interval's halves) against the re-evaluation
#: (trapezoid on the same interpolants, 8x finer). The electrical power V i has no
#: smoothing in it, and on each interval it is a quartic (i linear, omega cubic), which
#: Simpson on the halves integrates to O(h^5) per interval; the difference is that, the
#: fine trapezoid's O((h/8)^2) error and the intervals where the power changes sign
#: (max(P, 0) is not a polynomial there). On this coarse mesh that is below 0.1 % (sea:
#: 72.62 against 72.67 J); 2 % leaves room without hiding a modelling difference.
ENERGY_TOL = 0.02


def _template():
    return template(PARAMS, BODY, PULLEY)


def _solve(design_name, objective="max_speed", target=None):
    unit, _, _, _, base = _template()
    design = get_design(design_name)
    ocp = DeviceOcp(
        design=design,
        objective=objective,
        target_speed=target,
        counts=None,
        spring_count=None,
        **base,
    )
    sol, ocp, _ = solve_continued(ocp)
    springs = _numeric_springs(design, sol["values"]) if sol["success"] else None
    check = None
    if sol["success"]:
        check = reevaluate(
            sol,
            design,
            unit,
            springs,
            pulley_radius=PULLEY,
            j_before=BODY.j_before,
            j_after=BODY.j_after,
            theta_range=ocp.theta_range,
            regen_efficiency=ocp.regen_efficiency,
            smooth=ocp.smoothing,
            rms_cycle_s=ocp.rms_cycle_s,
        )
    return {"ocp": ocp, "design": design, "sol": sol, "check": check, "unit": unit}


@pytest.fixture(scope="module")
def fastest():
    return {name: _solve(name) for name in DESIGNS}


@pytest.mark.parametrize("name", DESIGNS)
def test_max_speed_solves(fastest, name):
    r = fastest[name]
    sol, ocp, design = r["sol"], r["ocp"], r["design"]
    assert sol["success"], sol["status"]
    v = sol["values"]
    assert float(v["release"][0]) > 0.0
    # re-evaluated energy against the OCP's (ENERGY_TOL above)
    energy = node_energy(v, list(design.device_drives), ocp.regen_efficiency)
    assert energy > 0.0
    assert r["check"]["electrical_energy_J"] == pytest.approx(energy, rel=ENERGY_TOL)
    # the joint range at the nodes (where the OCP imposes it; between them see
    # test_joint_range_between_nodes)
    lo, hi = ocp.theta_range
    for k in range(2):
        th = v[f"th{k}"]
        assert th.min() >= lo - BOUND_TOL
        assert th.max() <= hi + BOUND_TOL
    # the budget: units and spring mass
    counts = v["count"]
    assert np.all(counts >= 1.0 - BOUND_TOL)
    assert float(np.sum(counts)) <= ocp.unit_budget * (1.0 + 1e-6)
    if design.device_springs is not None:
        assert float(v["spring_mass"][0]) <= ocp.spring_mass_budget * (1.0 + 1e-6)
    # the limits as the datasheets state them, on the exact re-evaluation (signs exact,
    # 8x the nodes): the OCP keeps limit_margin (5 %) free at the nodes and midpoints, and
    # between them the interpolants differ from those points by O(h^2), far less
    m = r["check"]["margins"]
    for name in ("gear_torque", "gear_torque_rms", "current", "current_rms", "voltage"):
        assert m[name] >= 0.0, (name, m[name])
    # the gear ratio inside the family's range
    g_lo, g_hi = ocp.ratio_range
    assert np.all(v["ratio"] >= g_lo - BOUND_TOL)
    assert np.all(v["ratio"] <= g_hi + BOUND_TOL)


# The joint range holds between the nodes too: the OCP bounds the interpolant's midpoints
# (it bounded the nodes only, and the rigid push bounced off the range's end between them).
@pytest.mark.parametrize("name", DESIGNS)
def test_joint_range_between_nodes(fastest, name):
    """The joint angle on the fine interpolants (8x the nodes) stays in the range, to the
    nodes' own tolerance: the physical motion must not leave the joint's range."""
    r = fastest[name]
    lo, hi = r["ocp"].theta_range
    fine = fine_histories(r["sol"], r["design"])
    assert fine["theta"].min() >= lo - BOUND_TOL
    assert fine["theta"].max() <= hi + BOUND_TOL


def _rigid_bound(ocp: DeviceOcp, j_before: float) -> tuple[float, float]:
    """An upper bound of the rigid design's release speed, maximised over G, and its G.

    n = the unit budget (the acceleration n G eta tau / (J + n J_r G^2) rises with n),
    joint inertia J = j_before + n J_rotor G^2 (the push phase). Each unit's shaft torque
    tau = k_t (i - I_0 sgn) is at most k_t m i_max (friction dropped) and, by the OCP's
    gearhead constraint on the motoring output G eta tau <= m T_max, at most
    m T_max / (eta G); the drive passes eta G tau while motoring. So
    alpha <= n G eta tau_max / J. The speed at the release is at most the voltage's
    (omega_m <= m V / k_t with i >= 0, so V - R i drops), the motor speed limit's
    m omega_max / G, and sqrt(2 alpha_max (theta_max - theta_start)) (the
    push from rest covers at most the range). m = 1 - limit_margin, as in the OCP.

    Caveat, stated: the OCP's smoothed efficiency factor exceeds eta where |tau omega_m|
    is below a few Smoothing.power_W (0.2 W after the continuation): at the very start of
    the push, well under a ms. The
    bound ignores that; the test would show it if it mattered (it does not: see the ratio).
    """
    u, m = ocp.unit, 1.0 - ocp.limit_margin
    n = ocp.unit_budget
    g = np.linspace(*ocp.ratio_range, 200001)
    kt, eta = u.torque_constant_Nm_per_A, u.efficiency
    j = j_before + n * u.rotor_inertia_kg_m2 * g**2
    tau = np.minimum(kt * m * u.max_current_A, m * u.max_output_torque_Nm / (eta * g))
    alpha = n * g * eta * tau / j
    span = ocp.theta_range[1] - ocp.theta_start
    w = np.minimum.reduce(
        [m * u.supply_voltage_V / (kt * g), m * u.max_speed_rad_s / g, np.sqrt(2 * alpha * span)]
    )
    k = int(np.argmax(w))
    return float(w[k]), float(g[k])


def test_rigid_release_below_closed_form_bound(fastest):
    """optimum <= bound (1 + 1e-6): a violation would be a bug in the OCP's physics.
    optimum >= 0.5 bound: the bound gives the whole range to the push at the largest
    acceleration; the OCP must also brake the forearm to rest within the range, the
    voltage V - R i and the friction reduce the torque at speed, and the motor inertia is
    spun up too; a factor 2 below would mean the OCP found a poor local optimum or wastes
    the drive. (On this mesh the ratio is about 0.8.)"""
    r = fastest["rigid"]
    bound, _ = _rigid_bound(r["ocp"], BODY.j_before)
    release = float(r["sol"]["values"]["release"][0])
    assert release <= bound * (1.0 + 1e-6)
    assert release >= 0.5 * bound


@pytest.fixture(scope="module")
def frugal(fastest):
    top = float(fastest["rigid"]["sol"]["values"]["release"][0])
    return {f: (f * top, _solve("rigid", "min_energy", f * top)) for f in (0.4, 0.7)}


def test_min_energy_frontier_rises(frugal):
    energies = {}
    for f, (target, r) in frugal.items():
        sol = r["sol"]
        assert sol["success"], sol["status"]
        v = sol["values"]
        assert float(v["release"][0]) >= target * (1.0 - 1e-6)
        energies[f] = node_energy(v, list(r["design"].device_drives), r["ocp"].regen_efficiency)
        assert energies[f] > 0.0
    assert energies[0.7] > energies[0.4]


@pytest.mark.parametrize("share", [0.4, 0.7])
def test_energy_identities_rigid(frugal, share):
    """With regen_efficiency = 0 the supply's energy int max(P, 0) is at least:
    * the positive mechanical work at the drive: pointwise, while the drive delivers power
      (tau omega_m > 0), f v = n eta tau omega_m <= n k_t i omega_m <= n V i (R i^2 >= 0,
      friction only lowers tau omega_m), so the inequality holds at each fine-grid point
      and so for the trapezoid sums, without tolerance;
    * the copper loss: int V i = int R i^2 + int k_t omega_m i, and over a rest-to-rest
      throw the second term is the kinetic energy carried off by the ball plus the gearhead
      and friction losses, all >= 0; and int max(P, 0) >= int P. This is a balance over
      the throw, not pointwise, so it holds up to the quadrature: it is checked with no
      slack because the margin is large (the ball's energy is not small)."""
    _, r = frugal[share]
    assert r["ocp"].regen_efficiency == 0.0
    c = r["check"]
    assert c["electrical_energy_J"] >= c["mechanical_positive_work_J"]
    assert c["electrical_energy_J"] >= c["copper_loss_J"]
    assert c["mechanical_positive_work_J"] > 0.0
    assert c["copper_loss_J"] > 0.0


def test_solve_case_rigid_max_speed(rigid_device_case):
    """The study's whole chain for one case (relaxed, integer rounding, restarts,
    re-evaluation) on the small mesh with two starts (conftest's rigid_device_case:
    DeviceParams(nodes_push=16, nodes_brake=12, starts=2), its default one refinement)."""
    params, out = rigid_device_case
    assert params == DeviceParams(nodes_push=16, nodes_brake=12, starts=2)
    row = out["row"]
    assert row["success"], row["status"]
    counts = row["motor"]["count_per_drive"]
    _, _, _, units, _ = template(params, BODY, PULLEY)
    assert all(isinstance(c, int) and c >= 1 for c in counts.values())
    assert sum(counts.values()) <= units
    assert row["motor_mass_kg"] <= params.motor_mass_kg + 1e-9
    assert row["spread"] >= 0.0
    assert isinstance(row["realizable"], bool)
    assert row["release_speed_rad_per_s"] > 0.0
    # the study's own criterion (REEVALUATION_TOL = 1 %) holds on this mesh too
    e, e_re = row["electrical_energy_J"], row["reevaluated_energy_J"]
    assert abs(e_re - e) <= 0.01 * abs(e)
    assert row["reevaluation_agrees"] is True
    assert out["histories"] is not None
