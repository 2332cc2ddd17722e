"""Motors and gearheads (vsaopt.physics.motors), the gearhead in the losses, and motor limits in the
OCP: datasheet consistency, hand-computed referred constants, limit boundaries, and a
motor-limited optimum against its closed-form re-evaluation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nlp_checks import ACCEPTABLE_FACTOR, FEAS_TOL, SAME_TOL, assert_kkt
from nlp_checks import evaluate as evaluate_nlp
from vsaopt.closed_form.motor_work import drive_motions, motor_totals
from vsaopt.physics.losses import (
    GEAR_POWER_EPS,
    ActuatorLosses,
    MotorLosses,
    shaft_power,
    shaft_work,
)
from vsaopt.physics.motors import (
    GEARHEADS,
    MOTORS,
    MotorDrive,
    best_rho,
    count_lower_bound,
    unit_output_power,
)

RE40 = MOTORS["maxon-re40-148867"]
GP42 = GEARHEADS["maxon-gp42c-203115"]


def test_datasheet_is_self_consistent():
    """Stall torque k_t V / R and no-load speed (V - R I_0) / k_t from the sheet's own
    constants; 1 %: the maker rounds its values to three significant figures."""
    kt, r, v = RE40.torque_constant_Nm_per_A, RE40.resistance_ohm, RE40.voltage_V
    assert kt * v / r == pytest.approx(RE40.stall_torque_Nm, rel=0.01)
    assert (v - r * RE40.no_load_current_A) / kt == pytest.approx(
        RE40.no_load_speed_rad_s, rel=0.01
    )


def test_referred_constants_by_hand():
    """count 2, capstan 50 mm: u = 0.05 / 12 m/rad."""
    d = MotorDrive(RE40, GP42, 2, 0.05)
    u = 0.05 / 12.0
    ml = d.losses()
    assert ml.inertia == pytest.approx(2 * 142e-7 / u**2, rel=1e-12)
    assert ml.copper == pytest.approx(0.299 * u**2 / (2 * 0.81**2 * 0.0302**2), rel=1e-12)
    assert ml.coulomb == pytest.approx(2 * 0.0302 * 0.137 / u, rel=1e-12)
    assert ml.gear_efficiency == 0.81
    assert d.mass_kg == pytest.approx(2 * (0.48 + 0.36))


def test_limit_boundaries():
    """The voltage limit passes through stall (v = 0) and no-load (f = 0) points; the speed
    and gearhead-torque limits through their sheet values."""
    n, rho = 4, 0.03
    d = MotorDrive(RE40, GP42, n, rho)
    lim, u = d.limits(), d.lever
    kt, r, v_s, eta = 0.0302, 0.299, 24.0, 0.81
    f_stall = n * eta * kt * v_s / (r * u)  # the motoring torque estimate at V / R
    assert lim.margins(np.array([f_stall]), np.array([0.0]))["voltage"] == pytest.approx(
        0.0, abs=1e-12
    )
    v_free = v_s / kt * u
    assert lim.margins(np.array([0.0]), np.array([v_free]))["voltage"] == pytest.approx(
        0.0, abs=1e-12
    )
    assert lim.speed_max == pytest.approx(8000 * 2 * np.pi / 60 * u)  # gearhead's input limit
    assert lim.force_max == pytest.approx(n * 7.5 / rho)
    kept = d.limits(margin=0.01)  # what an OCP keeps free: every limit 1 % lower
    assert kept.voltage == pytest.approx(0.99 * lim.voltage, rel=1e-15)
    assert kept.speed_max == pytest.approx(0.99 * lim.speed_max, rel=1e-15)
    assert kept.force_max == pytest.approx(0.99 * lim.force_max, rel=1e-15)
    assert kept.volt_force == lim.volt_force
    assert kept.volt_speed == lim.volt_speed


def test_unit_power_against_a_brute_force_grid():
    """The largest output power over a fine grid of motor torques and speeds that meet the
    voltage, speed and gearhead limits (0.2 %: the grid's resolution)."""
    kt, r, v = 0.0302, 0.299, 24.0
    tau = np.linspace(0, 2.5, 2001)[:, None]
    om = np.linspace(0, 1300, 2001)[None, :]
    ok = (r * tau / kt + kt * om <= v) & (om <= 8000 * 2 * np.pi / 60)
    ok &= tau * 12 * 0.81 <= 7.5
    best = float(np.max(np.where(ok, 0.81 * tau * om, 0.0)))
    assert unit_output_power(RE40, GP42) == pytest.approx(best, rel=2e-3)
    p = unit_output_power(RE40, GP42)
    assert count_lower_bound(3 * p, RE40, GP42) == 3
    assert count_lower_bound(3.01 * p, RE40, GP42) == 4


def test_shaft_power_and_work():
    """Through the gearhead: p / eta driving, eta p braking; the smoothed form within its
    eps of the exact one; no gearhead leaves p alone."""
    m = MotorLosses(gear_efficiency=0.8)
    p = np.array([-1000.0, -10.0, 10.0, 1000.0])
    exact = shaft_work(p, m)
    assert exact == pytest.approx([-800.0, -8.0, 12.5, 1250.0])
    smooth = shaft_power(p, m)
    assert np.max(np.abs(smooth - exact)) <= (1 / 0.8 - 0.8) * GEAR_POWER_EPS
    assert shaft_power(p, MotorLosses()) is p


@pytest.fixture(scope="module")
def serial_setup(optimal_base):
    from vsaopt.config.problem import load_problem
    from vsaopt.run.runner import stiffness_spec

    prob = load_problem("optimal-stiffness")
    return optimal_base, stiffness_spec(prob.settings, optimal_base.profile)


def _solve(base, stiff, drives, limits: bool, n: int = 40):
    from vsaopt.ocp import OcpSpec, build_problem, solve

    losses = ActuatorLosses(
        per_drive=tuple(
            (k, dataclasses.replace(d.losses(), inertia=0.0)) for k, d in drives.items()
        )
    )
    spec = OcpSpec(
        "serial",
        "electrical",
        "hermite-simpson",
        n,
        stiffness=stiff,
        losses=losses,
        drives="eliminated",
        motor_limits=tuple((k, d.limits()) for k, d in drives.items()) if limits else None,
    )
    model = base.spec.model
    built = build_problem(spec, base.trajectory, model, profile=base.profile)
    return solve(built), losses, built


def test_motor_limited_optimum(serial_setup):
    """Serial design (paper's springs, output form): the output drive gets the fewest units
    that fit its motion (data), the tuning drive 1 unit whose speed limit the
    unconstrained electrical optimum exceeds. Both optima are KKT points of their NLPs; the
    limited optimum keeps every limit on a grid 8 times finer (to 2 %: between collocation
    points), is a point of the unlimited NLP with the same objective there (the limits
    only add constraints), and its electrical energy agrees with the closed form
    (motor_work) within 1 %.

    Not asserted: that the limited optimum costs at least as much as the unlimited one.
    True of global optima, but the limit costs less than the spread of this NLP's local
    optima (measured: the limited optimum 7e-6 relative *below* the unlimited one, and the
    unlimited problem started at the limited optimum ends 1e-6 above it)."""
    from vsaopt.closed_form.evaluate import evaluate
    from vsaopt.physics.losses import motor_force
    from vsaopt.studies.optimal import closed_form, reevaluation_profile

    base, stiff = serial_setup
    model = base.spec.model
    ev0 = evaluate("serial", base.trajectory, base.profile, model, n=4001)
    f, v = drive_motions(ev0)["drive"]
    count = count_lower_bound(float(np.max(f * v)), RE40, GP42)
    while best_rho(f, v, RE40, GP42, count, rho_range=(1e-3, 10.0), samples=401)[1] <= 0:
        count += 1
    rho = best_rho(f, v, RE40, GP42, count, rho_range=(1e-3, 10.0), samples=401)[0]
    drives = {"drive": MotorDrive(RE40, GP42, count, rho), "tune": MotorDrive(RE40, GP42, 1, 0.001)}

    def tune_margins(res, losses):
        re_j, ev = closed_form(
            "serial",
            base.trajectory,
            reevaluation_profile(res),
            model,
            "electrical",
            losses,
            n=8 * res.n + 1,
        )
        ft, vt = drive_motions(ev)["tune"]
        ml = losses.for_drive("tune")
        return re_j, ev, drives["tune"].limits().margins(motor_force(ft, vt, ml), vt)

    free, free_losses, free_nlp = _solve(base, stiff, drives, limits=False)
    assert_kkt(free_nlp, free, "unlimited")
    assert tune_margins(free, free_losses)[2]["speed"] < -0.05  # the limit matters
    lim, losses, lim_nlp = _solve(base, stiff, drives, limits=True)
    assert_kkt(lim_nlp, lim, "limited", acceptable=True)
    # the limited optimum in the unlimited NLP: same variables, feasible there (to the
    # tolerance it was solved to), the same objective value (one objective built twice)
    feas = FEAS_TOL * (1.0 if lim.success else ACCEPTABLE_FACTOR)
    assert [v[:3] for v in free_nlp.layout] == [v[:3] for v in lim_nlp.layout]
    f_free, g_free = evaluate_nlp(free_nlp, lim.x)
    f_lim, _ = evaluate_nlp(lim_nlp, lim.x)
    assert abs(f_free.item() - f_lim.item()) <= SAME_TOL * max(1.0, abs(f_lim.item()))
    g_free = g_free.ravel()
    assert np.all(g_free >= free_nlp.lbg - feas)
    assert np.all(g_free <= free_nlp.ubg + feas)
    re_j, ev, margins = tune_margins(lim, losses)
    assert min(margins.values()) > -0.02
    assert re_j == pytest.approx(lim.energy_J, rel=0.01)
    assert motor_totals(ev, losses)["energy_electrical_J"] == pytest.approx(re_j, rel=1e-12)


def test_electrical_with_inertia_keeps_velocities_continuous(serial_setup, monkeypatch):
    """Under ``electrical`` a motor with inertia and copper loss cannot jump its velocity
    (the copper loss of an impulse m dv in a time tau, c (m dv / tau)^2 tau, is unbounded as
    tau -> 0): the tuning drive's interpolated velocity is continuous at every node, so its
    impulses vanish (to Ipopt's tolerance). Without that constraint the optimizer uses the
    impulses, counted free of copper loss, to hold the spring's force with the rotor's
    inertia instead of current, and the energy drops: the loophole the constraint closes."""
    import vsaopt.ocp.builders as builders
    from vsaopt.ocp import OcpSpec, build_problem, solve

    base, stiff = serial_setup
    losses = ActuatorLosses(per_drive=(("tune", MotorLosses(copper=1e-3, inertia=20.0)),))
    spec = OcpSpec(
        "serial",
        "electrical",
        "hermite-simpson",
        30,
        stiffness=stiff,
        losses=losses,
        drives="eliminated",
    )

    def run():
        res = solve(build_problem(spec, base.trajectory, base.spec.model, profile=base.profile))
        assert res.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level"), res.status
        return res

    closed = run()
    assert closed.totals["impulse_positive_tune_J"] < 1e-6
    monkeypatch.setattr(builders, "velocity_continuity", lambda *a: None)
    loophole = run()
    assert loophole.totals["impulse_positive_tune_J"] > 0.1
    # dropping a constraint lowers the optimum: measured 273.5 J against 294.9 J (7 %),
    # far beyond the spread of the NLP's local optima (< 1e-4 relative)
    assert loophole.energy_J < closed.energy_J


def test_gearhead_on_the_table_i_steps(serial_setup):
    """The Table I profile (its steps are jumps of the tuning drive) with a gearhead of
    efficiency 0.8 and copper loss, serial design: the OCP's electrical energy (jumps through
    the gearhead, vsaopt.ocp.nlp) agrees with the closed form (vsaopt.closed_form.motor_work) within
    1 % (quadrature of the copper loss on 200 intervals against 8000), its energy balance
    closes to 1e-6 of it, and the gearhead costs more than the same motor without it."""
    from vsaopt.closed_form.evaluate import evaluate
    from vsaopt.ocp import OcpSpec, build_problem, solve

    base, _ = serial_setup
    model = base.spec.model
    ev = evaluate("serial", base.trajectory, base.profile, model, n=8001)
    out = {}
    for eta in (0.8, 1.0):
        losses = ActuatorLosses(MotorLosses(copper=1e-5, gear_efficiency=eta))
        spec = OcpSpec("serial", "electrical", "hermite-simpson", 200, losses=losses)
        res = solve(build_problem(spec, base.trajectory, model, profile=base.profile))
        assert res.success, res.status
        closed = motor_totals(ev, losses)["energy_electrical_J"]
        assert res.energy_J == pytest.approx(closed, rel=0.01)
        assert abs(res.totals["balance"]["residual_J"]) <= 1e-6 * abs(res.energy_J)
        out[eta] = res.energy_J
    assert out[0.8] > out[1.0]
