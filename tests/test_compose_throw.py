"""The paper's throw as a composed task (vsaopt.compose.throw_task): its torque, its quadrature by
smooth segments, and agreement with the kind-based closed form.

Hand values: over a rest-to-rest window the link's net work is the kinetic energy the ball
carries away, (J_before - J_after) omega_r^2 / 2 (the arm is at rest at both ends; the ball
leaves at the release with the elbow's speed omega_r).
"""

from __future__ import annotations

import numpy as np
import pytest

from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.nlp import parameters
from vsaopt.compose.problem import load_composed
from vsaopt.compose.solve import solve_design
from vsaopt.config.problem import load_problem
from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams
from vsaopt.run.runner import run_problem

SPEED = 22.0  # rad/s, a selected release speed


def throw_file(tmp_path, designs: str, extra: str = "", task: str = "") -> object:
    p = tmp_path / "throw.toml"
    p.write_text(
        f'designs = {designs}\n[task]\nkind = "throw"\nrelease_speed_rad_per_s = {SPEED}\n'
        + task
        + extra
        + '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    )
    return p


def test_net_work_is_the_balls_kinetic_energy_with_fourth_order_convergence(tmp_path):
    """Rigid drive: the net work over the rest-to-rest throw tends to (J_b - J_a) w_r^2 / 2 as
    the mesh is refined, at Simpson's fourth order on each smooth segment (the error falls by
    more than 4^4 / 2 = 128 per factor 4 of intervals; with a mesh across the release or the
    phase boundaries it would fall at first or second order)."""
    prob = load_composed(throw_file(tmp_path, '["rigid"]'))
    b = BodyParams()
    ke = 0.5 * (b.j_before - b.j_after) * SPEED**2
    errs = [
        abs(metrics(prob, get_face("rigid"), {}, n)["net_drive_work_J"] - ke) for n in (100, 400)
    ]
    assert errs[1] < 1e-6 * ke
    assert errs[0] / errs[1] > 128


def test_torque_is_continuous_and_the_acceleration_jumps_at_the_release(tmp_path):
    """At the release (a repeated time: left, then right limit) the torque J theta_dd is
    continuous and theta_dd jumps by J_before / J_after (vsaopt.tasks.throw). Tolerance 1e-9
    relative (the reconstruction's closed form)."""
    task = load_composed(throw_file(tmp_path, '["rigid"]')).task
    tr = task.release_time
    kin = task.kinematics(np.array([tr, tr]))
    tau = task.joint_torque(kin).tau
    b = BodyParams()
    assert tau[1] == pytest.approx(tau[0], rel=1e-9)
    assert kin.alpha[1] / kin.alpha[0] == pytest.approx(b.j_before / b.j_after, rel=1e-9)
    assert kin.omega[1] == pytest.approx(kin.omega[0], rel=1e-12)
    assert kin.omega[0] == pytest.approx(SPEED, rel=1e-9)


def test_agrees_with_the_kind_based_closed_form(tmp_path):
    """The rigid drive's positive work along the same reconstruction (release 22 rad/s, rest
    window): the composed segmented Simpson quadrature and the kind-based closed form on its own
    nodes agree to 1e-6 relative (measured 5e-9 on 1600 intervals)."""
    prob = load_composed(throw_file(tmp_path, '["rigid", "sea"]'))
    kind = load_problem(
        "paper-baseline",  # the kind-based exact accounting on a rest-to-rest window
        {
            "model": {"tuning_work_convention": "exact"},
            "throw": {"release_speed": SPEED, "window_end": "rest"},
            "designs": ["rigid"],
            "evaluation": {"readings": False},
        },
    )
    ref = run_problem(kind, studies=False).to_dict()["designs"]["rigid"]["energy_positive_J"]
    m = metrics(prob, get_face("rigid"), {}, 1600)
    assert m["positive_drive_work_J"] == pytest.approx(ref, rel=1e-6)


def test_energy_identity_of_every_design_on_the_throw(tmp_path):
    """For every design at a constant stiffness the drives' net work is the link's work plus
    the springs' energy change (over the rest-to-rest window: the ball's kinetic energy).
    Tolerance 1e-6 J (Simpson's error on 1600 intervals, measured ~1e-9 J)."""
    prob = load_composed(throw_file(tmp_path, '["rigid", "sea", "pea", "antagonistic", "serial"]'))
    b = BodyParams()
    ke = 0.5 * (b.j_before - b.j_after) * SPEED**2
    for d in prob.designs:
        p = {"k": 3000.0, "c": 1 / 3000.0, "theta0": 0.3}
        m = metrics(prob, get_face(d), p, 1600)
        assert abs(m["energy_identity_residual_J"]) < 1e-6, d
        assert m["link_work_J"] == pytest.approx(ke, abs=1e-6), d


def test_motor_optimum_on_the_throw_re_simulates(tmp_path):
    """A pea with a motor on the throw (limits off: one catalogue motor cannot throw at this
    speed): the optimum's current, fed segment by segment to the forward dynamics with the
    inertia dropping at the release, reproduces the joint's motion within 1e-4 of its speed
    and the energy within 1e-4 (the integrator's rtol 1e-9; the current's cubic spline on a
    mesh four times finer)."""
    extra = (
        '[device]\nmotor = "large"\ncount = 6\nlimits = false\n'
        '[decisions]\nstiffness = "constant"\nrest_angle = true\n'
        "[ocp]\nintervals = 200\nstarts = 2\n"
    )
    p = tmp_path / "t.toml"
    p.write_text(
        'designs = ["pea"]\n[task]\nkind = "throw"\nrelease_speed_rad_per_s = 12.0\n'
        + extra
        + '[[objective]]\nquantity = "electrical_power"\n'
    )
    res = solve_design(load_composed(p), "pea")
    assert res.success, res.status
    rs = res.resim
    assert "failed" not in rs, rs
    assert "skipped" not in rs, rs
    assert rs["speed_error"] < 1e-4
    assert rs["energy_error"] < 1e-4


@pytest.mark.parametrize(
    ("designs", "extra", "task", "message"),
    [
        ('["rigid"]', "[body]\ninertia_kg_m2 = 0.1\n", "", "body.inertia_kg_m2 has no effect"),
        ('["rigid"]', "", 'csv = "m.csv"\n', "task.csv has no effect"),
        ('["sea"]', '[device]\nmotor = "large"\n', "", "device.motor: sea on the throw"),
    ],
)
def test_refusals_on_the_throw(tmp_path, designs, extra, task, message):
    with pytest.raises(InputError, match=message):
        load_composed(throw_file(tmp_path, designs, extra, task))


def test_release_speed_is_required(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text(
        'designs = ["rigid"]\n[task]\nkind = "throw"\n[[objective]]\nquantity = "drive_power"\n'
    )
    with pytest.raises(InputError, match="task.release_speed_rad_per_s is required"):
        load_composed(p)


# --- a stiffness in phases (vsaopt.compose.phases) ------------------------------------------


def _kind_exact(designs: list[str]) -> dict:
    """The kind-based closed form of the exact accounting at this release speed (its phases
    identified on the reconstruction, its step works exact)."""
    prob = load_problem(
        "paper-baseline",  # the kind-based exact accounting on a rest-to-rest window
        {
            "throw": {"release_speed": SPEED, "window_end": "rest"},
            "designs": designs,
            "evaluation": {"readings": False},
            "model": {"serial_drive": "input", "tuning_work_convention": "exact"},
        },
    )
    return run_problem(prob, studies=False).to_dict()


def test_table_i_phases_agree_with_the_kind_based_exact_step_work(tmp_path):
    """The antagonistic pair along the throw with the kind-based run's identified phases (its
    step times and slopes, Table I within 5e-7): the composed positive drive work, with each
    drive's exact jump work U(x+) - U(x-) at the steps, equals the kind-based closed form's
    'exact' step work to 1e-5 relative (measured 3e-7 on 6400 intervals; the positive part of
    a power that changes sign converges at a low order, 2e-5 on 400 intervals), and the energy
    identity (net work = link work + the springs' energy change, jumps included) holds to 1e-8 J."""
    kind = _kind_exact(["antagonistic"])
    phases = kind["stiffness_phases"]
    steps = [phases[0]["t_end_s"], phases[1]["t_end_s"]]
    values = [ph["stiffness_Nm_per_rad"] for ph in phases]
    extra = f"[decisions]\nstiffness_phases_Nm_per_rad = {values}\nstiffness_steps_s = {steps}\n"
    prob = load_composed(throw_file(tmp_path, '["antagonistic"]', extra))
    face = get_face("antagonistic")
    m = metrics(prob, face, parameters(prob, face, {}), 6400)
    ref = kind["designs"]["antagonistic"]["energy_positive_J"]
    assert m["positive_drive_work_J"] == pytest.approx(ref, rel=1e-5)
    assert abs(m["energy_identity_residual_J"]) < 1e-8
    assert abs(m["spring_energy_change_J"]) > 1.0  # the steps change the springs' energy


def test_serial_jump_works_sum_to_the_springs_energy_change(tmp_path):
    """The serial drives' jumps at a step, at a fixed joint state, do the springs' energy change
    2 U(x+) - 2 U(x-) + T^2 (c+ - c-) / 2 between them (vsaopt.compose.phases): the energy
    identity with jumps holds to 1e-8 J on the throw with Table I's slopes; and the serial and
    the antagonistic springs hold the same energy at the same stiffness (both at S/2 = x for the
    springs' tangent law), so their net works agree to 1e-9 J."""
    extra = "[decisions]\nstiffness_phases_Nm_per_rad = [124.0, 252.0, 549.0]\n"
    prob = load_composed(throw_file(tmp_path, '["antagonistic", "serial"]', extra))
    net = {}
    for d in prob.designs:
        face = get_face(d)
        m = metrics(prob, face, parameters(prob, face, {}), 1600)
        assert abs(m["energy_identity_residual_J"]) < 1e-8, d
        net[d] = m["net_drive_work_J"]
    assert net["serial"] == pytest.approx(net["antagonistic"], abs=1e-9)


def test_decided_phases_reach_the_constant_optimum_on_a_flexion(tmp_path):
    """Two decided phases on a rest-to-rest flexion, springs held in range: no pair of phase
    stiffnesses on a 25 x 25 grid of in-range values does better than the optimum (exact
    re-evaluation). Tolerance 1e-6 relative (Ipopt's tol 1e-10)."""
    from pathlib import Path

    csv = Path(__file__).resolve().parents[1] / "problems" / "flexion.csv"
    p = tmp_path / "f.toml"
    p.write_text(
        f'designs = ["antagonistic"]\n[task]\nkind = "motion"\ncsv = "{csv}"\n'
        '[decisions]\nstiffness = "phases"\nstiffness_steps_s = [0.25]\n'
        '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
        "[ocp]\nintervals = 100\nstarts = 3\n"
    )
    prob = load_composed(p)
    res = solve_design(prob, "antagonistic")
    assert res.success, res.status
    assert min(v["margin"] for v in res.metrics["limits"].values()) >= -1e-6
    face = get_face("antagonistic")
    feasible = 0
    for k1 in np.linspace(2100.0, 3300.0, 25):
        for k2 in np.linspace(2100.0, 3300.0, 25):
            m = metrics(prob, face, {"k_phases": (k1, k2)}, 400)
            if min(v["margin"] for v in m["limits"].values()) >= 0:
                feasible += 1
                assert res.metrics["objective"] <= m["objective"] * (1 + 1e-6), (k1, k2)
    assert feasible >= 20


@pytest.mark.parametrize(
    ("designs", "decisions", "message"),
    [
        ('["sea"]', 'stiffness = "phases"', "sea has one spring of one stiffness"),
        (
            '["serial"]',
            "stiffness_phases_Nm_per_rad = [1.0, 2.0]",
            "expected 3 values",
        ),
        ('["serial"]', "stiffness_steps_s = [0.1]", "stiffness_steps_s has no effect"),
    ],
)
def test_phase_refusals(tmp_path, designs, decisions, message):
    with pytest.raises(InputError, match=message):
        load_composed(throw_file(tmp_path, designs, f"[decisions]\n{decisions}\n"))


# --- a free stiffness profile (vsaopt.compose.profile) --------------------------------------


def _free_problem(tmp_path, extra: str = ""):
    dec = '[decisions]\nstiffness = "free"\n' + extra + "[ocp]\nintervals = 100\nstarts = 2\n"
    p = throw_file(tmp_path, '["antagonistic", "serial"]', dec).read_text()
    p = p.replace(f"release_speed_rad_per_s = {SPEED}", "release_speed_rad_per_s = 10.0")
    f = tmp_path / "free.toml"
    f.write_text(p)
    return load_composed(f)


def test_free_profile_energy_identity_converges_at_fourth_order(tmp_path):
    """A stiffness varying along the throw (k = 2500 + 300 sin(7 t / T) Nm/rad on the knots):
    the drives' net work, with the dk/dt terms of their rates, equals the link's work plus the
    springs' energy change; the residual falls at Simpson's fourth order (by more than 64 per
    factor 4 of intervals) and is below 1e-8 J at 1600 intervals. Without the dk/dt terms it
    would not vanish (the springs' energy changes by 1.46 J through the stiffness alone)."""
    prob = _free_problem(tmp_path)
    kn = np.asarray(prob.decisions.stiffness_knots_s)
    vals = tuple(2500.0 + 300.0 * np.sin(7.0 * kn / kn[-1]))
    for d in prob.designs:
        res = [
            abs(metrics(prob, get_face(d), {"k_knots": vals}, n)["energy_identity_residual_J"])
            for n in (100, 400, 1600)
        ]
        assert res[2] < 1e-8, d
        assert res[0] / res[1] > 64, d


def test_free_optimum_is_no_worse_than_the_best_constant(tmp_path):
    """The best constant stiffness is a feasible profile of the free problem (all knots
    equal), so the free NLP's optimum is no larger than the free problem's own quadrature of
    that constant profile (exact slacks; tolerance 1e-7 relative, Ipopt's tol 1e-10); and the
    optimum is valid: every spring in range at the NLP's points and within 0.1 % of the range
    between them (vsaopt.compose.evaluate.MARGIN_TOL, on the mesh four times finer)."""
    prob = _free_problem(tmp_path)
    text = (
        (tmp_path / "free.toml").read_text().replace('stiffness = "free"', 'stiffness = "constant"')
    )
    (tmp_path / "const.toml").write_text(text)
    const = load_composed(tmp_path / "const.toml")
    for d in prob.designs:
        free, best = solve_design(prob, d), solve_design(const, d)
        assert free.success, free.status
        assert best.success, best.status
        assert free.metrics["valid"], free.metrics["violations"]
        k = best.params["k"]
        flat = {"k_knots": (k,) * len(prob.decisions.stiffness_knots_s)}
        at_const = metrics(prob, get_face(d), flat, prob.mesh.intervals)["objective"]
        assert free.objective_nlp <= at_const * (1 + 1e-7), d


def test_free_profile_rate_bound_holds(tmp_path):
    """decisions.stiffness_rate_max_Nm_per_rad_s bounds |dk/dt| on every knot interval of the
    optimum (tolerance 1e-6 relative)."""
    prob = _free_problem(tmp_path, "stiffness_rate_max_Nm_per_rad_s = 2000.0\n")
    res = solve_design(prob, "antagonistic")
    assert res.success, res.status
    kn = np.asarray(prob.decisions.stiffness_knots_s)
    rates = np.diff(np.asarray(res.params["k_knots"])) / np.diff(kn)
    assert np.max(np.abs(rates)) <= 2000.0 * (1 + 1e-6)


def test_free_profile_refusals(tmp_path):
    with pytest.raises(InputError, match="sea has one spring of one stiffness"):
        load_composed(throw_file(tmp_path, '["sea"]', '[decisions]\nstiffness = "free"\n'))
    with pytest.raises(InputError, match="stiffness_rate_max_Nm_per_rad_s has no effect"):
        load_composed(
            throw_file(
                tmp_path,
                '["serial"]',
                '[decisions]\nstiffness = "constant"\nstiffness_rate_max_Nm_per_rad_s = 1.0\n',
            )
        )


def test_release_speed_scales_the_energies_by_its_square_and_keeps_the_optimal_springs(tmp_path):
    """The reconstruction scales the whole motion with the release speed (the Table I slopes
    are invariant, vsaopt.tasks.throw), so with ideal drives every power scales by its square:
    the optimal constant stiffness of the sea and the pea (and the pea's rest angle, by the
    ratio) are the same at 10 and 20 rad/s and the least positive work is 4 times larger.
    Tolerances 1e-6 relative (Ipopt's tol 1e-10 on a smooth problem; the same mesh)."""
    out = {}
    for v in (10.0, 20.0):
        p = tmp_path / f"s{int(v)}.toml"
        p.write_text(
            f'designs = ["sea", "pea"]\n[task]\nkind = "throw"\nrelease_speed_rad_per_s = {v}\n'
            '[decisions]\nstiffness = "constant"\nstiffness_max_Nm_per_rad = 1e4\n'
            "rest_angle = true\n"
            '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
            "[ocp]\nintervals = 100\nstarts = 2\n"
        )
        prob = load_composed(p)
        out[v] = {d: solve_design(prob, d) for d in prob.designs}
    for d in ("sea", "pea"):
        a, b = out[10.0][d], out[20.0][d]
        assert b.params["k"] == pytest.approx(a.params["k"], rel=1e-6), d
        assert b.metrics["objective"] == pytest.approx(4.0 * a.metrics["objective"], rel=1e-6)
    th_a, th_b = out[10.0]["pea"].params["theta0"], out[20.0]["pea"].params["theta0"]
    assert th_b == pytest.approx(2.0 * th_a, rel=1e-6)
