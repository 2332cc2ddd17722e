"""Reflected motor inertia: hand-computed cases of the finite-difference motor model, the
OCP against it (two independent computations), mesh convergence, the inertial identity,
the optimum's re-evaluation, and the refusals (stiffness steps, trapezoidal)."""

import numpy as np
import pytest

from vsaopt.closed_form.motor_work import drive_increments
from vsaopt.core.errors import InputError
from vsaopt.ocp import ActuatorLosses, MotorLosses, OcpSpec, StiffnessSpec, build_problem, solve
from vsaopt.physics.designs import DESIGN_NAMES
from vsaopt.physics.losses import impulse_works
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile, ramped
from vsaopt.physics.trajectory import from_samples
from vsaopt.studies.optimal import closed_form_energy, hermite_profile, run_one

M_LIN = 10.0  # kg on the linear drives
R = 0.05  # pulley radius [m]: the rotary drive gets M_LIN * R^2


def inertia(m=M_LIN):
    return ActuatorLosses(
        default=MotorLosses(inertia=m), per_drive=(("drive", MotorLosses(inertia=m * R * R)),)
    )


@pytest.fixture(scope="module")
def smooth(profile):
    return ramped(profile, 0.005)


def test_a_sine_stroke_costs_three_halves_of_its_peak_kinetic_energy():
    # q = A sin(w t) over one period with no spring: from rest the motor is kicked to
    # v0 = A w (1/2 m v0^2), decelerates (not recovered), accelerates twice to |v0|
    # (2 x 1/2 m v0^2), and is stopped at the end: positive 3/2 m v0^2, net 0. Second-
    # order differences on 20001 points: error ~ (w dt)^2 ~ 1e-7.
    a, w, m = 0.01, 40.0, 3.0
    t = np.linspace(0.0, 2 * np.pi / w, 20001)
    q = a * np.sin(w * t)
    pm, _ = drive_increments(t, q, np.zeros_like(t), np.zeros(t.size - 1), MotorLosses(inertia=m))
    v0 = a * w
    assert np.sum(np.maximum(pm, 0)) == pytest.approx(1.5 * m * v0**2, rel=1e-5)
    assert abs(np.sum(pm)) < 1e-9


def test_viscous_drive_at_constant_speed_by_hand():
    # q = V t for T seconds: loss b V^2 T exactly, plus the start kick 1/2 m V^2 and the
    # stop -1/2 m V^2; the copper loss c (b V)^2 T with the friction force b V
    vv, tt, b, m, c = 0.2, 0.5, 30.0, 2.0, 1e-3
    t = np.linspace(0.0, tt, 101)
    ml = MotorLosses(inertia=m, viscous=b, copper=c)
    pm, pe = drive_increments(t, vv * t, np.zeros_like(t), np.zeros(100), ml)
    assert np.sum(pm) == pytest.approx(b * vv**2 * tt, rel=1e-12)
    assert np.sum(np.maximum(pm, 0)) == pytest.approx(b * vv**2 * tt + 0.5 * m * vv**2, rel=1e-12)
    assert np.sum(pe) - np.sum(pm) == pytest.approx(c * (b * vv) ** 2 * tt, rel=1e-12)


@pytest.mark.parametrize("design", DESIGN_NAMES)
def test_ocp_baseline_with_inertia_matches_the_finite_difference_model(design, throw, smooth):
    # two independent computations of the ramped Table I baseline with 10 kg drives: the
    # OCP's interpolant accelerations and node impulses at 200 intervals, and
    # numpy.gradient on the closed form's 16001 points (converged to 1e-5, measured).
    # Measured: 0.49 % (antagonistic), 0.03 % (serial); the tolerance is 1 %
    ocp = solve(
        build_problem(
            OcpSpec(design, "positive", n=200, losses=inertia(), drives="eliminated"),
            throw,
            Model(),
            profile=smooth,
        )
    )
    closed = closed_form_energy(design, throw, smooth, Model(), "positive", inertia(), n=16001)
    lossless = closed_form_energy(design, throw, smooth, Model(), "positive", None, n=16001)
    assert ocp.success
    # per-design tolerances: 2.5x and 6x the measured differences
    assert ocp.energy_J == pytest.approx(closed, rel=1.2e-2 if design == "antagonistic" else 2e-3)
    assert closed > lossless * 1.05  # inertia costs energy under `positive`
    # the inertial work telescopes exactly: 1/2 m v^2 from rest to rest
    for d in ("q1", "q2") if design == "antagonistic" else ("tune", "drive"):
        inert = ocp.totals[f"inertial_work_{d}_J"] + ocp.totals[f"impulse_work_{d}_J"]
        assert abs(inert) < 1e-9 * ocp.totals[f"impulse_positive_{d}_J"] + 1e-12


def test_inertia_baseline_converges_with_the_mesh(throw, smooth):
    # the impulses at the throw's kinks are read from interpolant slopes, O(h^2): measured
    # errors against the closed form 41.5, 10.7, 2.9 J at 100, 200, 400 intervals (ratio
    # ~3.8 per halving); demand at least 6x over two halvings (order > 1.3)
    closed = closed_form_energy(
        "antagonistic", throw, smooth, Model(), "positive", inertia(), n=16001
    )
    err = []
    for n in (100, 400):
        spec = OcpSpec("antagonistic", "positive", n=n, losses=inertia(), drives="eliminated")
        err.append(
            abs(solve(build_problem(spec, throw, Model(), profile=smooth)).energy_J - closed)
        )
    assert err[1] < err[0] / 6


def test_optimal_stiffness_with_inertia_is_reevaluated_within_one_percent(throw, smooth):
    # measured -0.036 %; 2e-3 leaves 5x
    res = run_one("serial", "positive", throw, smooth, Model(), n=200, losses=inertia())
    assert res.success
    assert res.optimal_energy_J <= res.baseline_energy_J
    assert abs(res.reevaluation_rel_diff) < 2e-3
    assert abs(res.balance["residual_J"]) < 1e-3 * res.optimal_energy_J


def test_hermite_profile_is_the_collocation_stiffness(throw, smooth):
    # Hermite-Simpson's k is quadratic per interval (k' = u linear): the cubic Hermite
    # through the nodes with slopes u reproduces it at the midpoints to rounding
    spec = OcpSpec(
        "serial", "positive", n=60, stiffness=StiffnessSpec(mode="free"), drives="eliminated"
    )
    res = solve(build_problem(spec, throw, Model(), profile=smooth))
    h = res.histories
    k = hermite_profile(res).value(h["t"])
    assert np.max(np.abs(k - h["k"])) < 1e-6 * np.max(h["k"])


def test_ramped_profile_and_its_refusals(throw, profile, smooth):
    s = profile.steps[0]
    assert smooth.value([s - 0.0025])[0] == pytest.approx(profile.value([s - 0.01])[0])
    assert smooth.value([s])[0] == pytest.approx(
        0.5 * (profile.value([s - 0.01])[0] + profile.value([s + 0.01])[0])
    )
    assert ramped(profile, 0.0) is profile
    with pytest.raises(InputError, match="ramp_time"):
        ramped(profile, 1.0)
    with pytest.raises(ValueError, match="continuous stiffness"):
        build_problem(
            OcpSpec("serial", "positive", n=40, losses=inertia()), throw, Model(), profile=profile
        )
    with pytest.raises(ValueError, match="hermite-simpson"):
        build_problem(
            OcpSpec("serial", "positive", "trapezoidal", n=40, losses=inertia()),
            throw,
            Model(),
            profile=smooth,
        )
    step = StiffnessProfile((0.0, 0.1, 0.2), (200.0, 300.0))
    t = np.array([0.0, 0.05, 0.1, 0.1, 0.15, 0.2])
    q = np.array([0.0, 0.0, 0.0, 0.001, 0.001, 0.001])
    with pytest.raises(ValueError, match="infinite energy"):
        drive_increments(t, q, np.zeros(6), np.zeros(5), MotorLosses(inertia=1.0))
    assert step.corners == ()


def test_a_velocity_reversal_costs_the_driving_half_of_its_impulse():
    # q = t then 2 - t (a kink at t = 1, duplicated node): v = +1 -> -1 instantly. From
    # rest the motor is driven to +1 (1/2 m), at the kink braked to 0 (-1/2 m, lost) and
    # driven to -1 (+1/2 m), at the end braked (-1/2 m): positive m, net 0. A single
    # impulse 1/2 m (v+^2 - v-^2) = 0 would miss the driving half
    m = 2.0
    ta, tb = np.linspace(0.0, 1.0, 11), np.linspace(1.0, 2.0, 11)
    t, q = np.concatenate([ta, tb]), np.concatenate([ta, 2.0 - tb])
    pm, _ = drive_increments(t, q, np.zeros_like(t), np.zeros(t.size - 1), MotorLosses(inertia=m))
    assert np.sum(np.maximum(pm, 0)) == pytest.approx(m, rel=1e-12)
    assert np.sum(pm) == pytest.approx(0.0, abs=1e-12)
    assert impulse_works(np.array([1.0]), np.array([-1.0]), m).tolist() == [-1.0, 1.0]
    assert impulse_works(np.array([1.0]), np.array([2.0]), m).tolist() == [3.0, 0.0]


def test_antagonistic_optimum_with_inertia_is_reevaluated_within_one_percent(throw, smooth):
    # measured -0.45 % at 200 intervals against a 16001-point re-evaluation (the OCP's
    # spurious O(h) node impulses put it above the closed form)
    res = run_one("antagonistic", "positive", throw, smooth, Model(), n=200, losses=inertia())
    assert res.success
    assert res.optimal_energy_J < 0.2 * res.baseline_energy_J
    assert abs(res.reevaluation_rel_diff) < 1e-2
    assert abs(res.balance["residual_J"]) < 1e-3 * res.optimal_energy_J


@pytest.mark.parametrize("design", DESIGN_NAMES)
def test_electrical_balance_with_regeneration_and_per_drive_efficiency(design, throw, profile):
    # Table I steps, copper loss, 50 % regeneration (90 % on q2 for the antagonistic
    # design): the objective, energy_electrical_J and the balance agree to the solver
    # tolerance (measured residual 2e-5 J), and the closed form's finite-difference
    # electrical energy to its discretisation error (measured 6e-5 relative)
    losses = ActuatorLosses(
        default=MotorLosses(copper=1e-5, regen_efficiency=0.5),
        per_drive=(("q2", MotorLosses(copper=1e-5, regen_efficiency=0.9)),),
    )
    res = solve(
        build_problem(
            OcpSpec(design, "electrical", n=100, losses=losses), throw, Model(), profile=profile
        )
    )
    closed = closed_form_energy(design, throw, profile, Model(), "electrical", losses, n=16001)
    assert res.success
    assert res.totals["energy_electrical_J"] == pytest.approx(res.energy_J, rel=1e-6)
    assert abs(res.totals["balance"]["residual_J"]) < 1e-6 * res.energy_J + 1e-6
    assert res.energy_J == pytest.approx(closed, rel=1e-3)


def test_a_torque_jump_at_the_release_is_refused_with_inertia(throw, smooth):
    # a sampled motion: theta_dd is continuous across the release but J drops, so J theta_dd
    # (and the antagonistic drives) jump there: infinite motor energy, refused
    t = np.linspace(throw.t_start, throw.t_end, 400)
    sampled = from_samples(t, throw.sample(t)[0], release_time=throw.release_time)
    with pytest.raises(InputError, match="torque J\\*theta_dd jumps"):
        build_problem(
            OcpSpec("antagonistic", "positive", n=100, losses=inertia(), drives="eliminated"),
            sampled,
            Model(),
            profile=smooth,
        )
    # the serial output form moves no drive with the torque: accepted
    spec = OcpSpec("serial", "positive", n=100, losses=inertia(), drives="eliminated")
    assert build_problem(spec, sampled, Model(), profile=smooth).x0.size >= 1


def test_a_free_motion_with_inertia_keeps_the_torque_continuous_at_the_release(throw, smooth):
    # the free throw can choose theta_dd on both sides of the release; with motor inertia
    # the drives cannot jump, so J- a- = J+ a+ is imposed (without it the optimum jumps the
    # antagonistic drives by ~6 mm there, measured)
    from vsaopt.studies.free_throw import motion_spec

    spec = OcpSpec(
        "antagonistic",
        "positive",
        n=60,
        stiffness=StiffnessSpec(mode="fixed"),
        motion=motion_spec(throw),
        drives="eliminated",
        losses=inertia(),
    )
    built = build_problem(spec, throw, Model(), profile=smooth)
    res = solve(built, ipopt_options={"max_iter": 1500})
    assert res.success
    out = {k: np.asarray(v).ravel() for k, v in built.outputs(x=res.x).items()}
    t = np.concatenate(built.static["points"])
    i = np.nonzero((np.diff(t) == 0) & (np.abs(t[:-1] - throw.release_time) < 1e-12))[0]
    for name in ("pos_q1", "pos_q2"):
        assert abs(out[name][i + 1][0] - out[name][i][0]) < 1e-9  # m, to the solver tolerance


def test_cubic_hermite_corners_are_where_the_slopes_differ():
    # a cubic Hermite profile is C1 where the two slopes at a breakpoint agree; where a
    # mesh-segment joint lets dk/dt jump the drive velocities jump, and the closed form
    # must cut its grid there (vsaopt.closed_form.evaluate._segments)
    prof = StiffnessProfile(
        (0.0, 0.1, 0.2, 0.3),
        (200.0, 210.0, 230.0, 240.0),
        kind="cubic_hermite",
        slopes=(100.0, 100.0, 100.0, 300.0, 100.0, 100.0),
    )
    assert prof.corners == (0.2,)
    assert prof.value([0.1, 0.2])[:2].tolist() == pytest.approx([210.0, 230.0])
