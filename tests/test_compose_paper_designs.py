"""The paper's antagonistic and serial designs as composed faces (vsaopt.compose.paper_designs)
against hand-derived mechanics, the paper's printed eq. (9), and the kind-based closed form.

The motion is a sinusoid written by the test (tests/test_compose_physics.py's helpers), the body
pure inertia, so tau = J theta_dd and every expected value follows from the formulas here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from test_compose_physics import PERIOD, A, J, W, problem_file, sinusoid_csv
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import metrics
from vsaopt.compose.problem import load_composed
from vsaopt.compose.solve import solve_design
from vsaopt.core.errors import InputError
from vsaopt.physics.actuators import antagonistic as ant
from vsaopt.physics.spring import paper_law

LAW, R = paper_law(), 0.05


def _kin(problem, n: int = 301):
    t = np.linspace(*problem.task.window, n)
    kin = problem.task.kinematics(t)
    return kin, problem.task.joint_torque(kin)


def _problem(tmp_path, designs: str, decisions: str, periodic: bool = True):
    sinusoid_csv(tmp_path / "m.csv")
    body = f"[body]\ninertia_kg_m2 = {J}\n[decisions]\n{decisions}\n"
    body += '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    body += "[ocp]\nintervals = 100\nstarts = 3\n"
    return load_composed(problem_file(tmp_path, designs, body, periodic))


def test_antagonistic_drives_are_the_papers_eq_9(tmp_path):
    """q1, q2 of the face equal eq. (8) with eq. (9) as printed (the paper's law, tau = J
    theta_dd): two independent writings. Tolerance 1e-12 m: round-off of ~1e-2 m values."""
    prob = _problem(tmp_path, '["antagonistic"]', "stiffness_Nm_per_rad = 2300.0")
    kin, jt = _kin(prob)
    m = get_face("antagonistic").drives(kin, jt, {"k": 2300.0})
    q2 = ant.q2_eq9_verbatim(kin.theta, kin.alpha, 2300.0, J, LAW.k_rate, LAW.k_offset, R)
    q1 = ant.q1_from_q2(q2, 2300.0, LAW, R)
    assert np.max(np.abs(m.drives["q2"].q - q2)) < 1e-12
    assert np.max(np.abs(m.drives["q1"].q - q1)) < 1e-12
    # the drives' rates are the derivatives of their positions (central differences, h^2 error)
    h = 1e-6
    plus = prob.task.kinematics(kin.t + h)
    minus = prob.task.kinematics(kin.t - h)
    face = get_face("antagonistic")
    dq = (
        face.drives(plus, prob.task.joint_torque(plus), {"k": 2300.0}).drives["q1"].q
        - face.drives(minus, prob.task.joint_torque(minus), {"k": 2300.0}).drives["q1"].q
    ) / (2 * h)
    assert np.max(np.abs(dq - m.drives["q1"].q_d)) < 1e-6 * np.max(np.abs(dq))


@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_springs_give_the_joint_its_torque_and_stiffness(tmp_path, design):
    """From the face's compressions, the springs' forces give the joint the task's torque, and
    moving the joint at fixed drives changes it at the rate k (the torsional stiffness): the
    antagonistic T = r (F(x2) - F(x1)) with x1 = r theta + q1, x2 = q2 - r theta (eqs. (1)-(3));
    the serial r (F(x + d) - F(x - d)) with d = r (theta_in - theta) (Fig. 4). Tolerances: 1e-9
    of the peak torque (round-off), 1e-6 of k (a central difference of a quadratic is exact up
    to round-off of the 1e-7 rad step)."""
    k = 2500.0
    prob = _problem(tmp_path, f'["{design}"]', f"stiffness_Nm_per_rad = {k}")
    kin, jt = _kin(prob)
    m = get_face(design).drives(kin, jt, {"k": k})
    peak = np.max(np.abs(jt.tau))
    dth = 1e-7
    if design == "antagonistic":
        q1, q2 = m.drives["q1"].q, m.drives["q2"].q

        def torque(th):
            return R * (LAW.force(q2 - R * th) - LAW.force(R * th + q1))
    else:
        x, th_in = m.drives["tune"].q, m.drives["drive"].q

        def torque(th):
            d = R * (th_in - th)
            return R * (LAW.force(x + d) - LAW.force(x - d))

    assert np.max(np.abs(torque(kin.theta) - jt.tau)) < 1e-9 * peak
    stiff = -(torque(kin.theta + dth) - torque(kin.theta - dth)) / (2 * dth)
    assert np.max(np.abs(stiff - k)) < 1e-6 * k


@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_energy_identity_on_a_one_way_move(tmp_path, design):
    """A quarter period (not a cycle): the drives' net work equals the link's work plus the
    springs' energy change (the drives are the only sources). The link's work is
    J (omega_end^2 - omega_start^2) / 2 = -J (A W)^2 / 2 over a quarter period of A sin(W t).
    Tolerances: 1e-6 J for the identity (Simpson on 400 points of smooth integrands), 1e-3
    relative for the link work (the spline of 101 samples of a quarter period)."""
    t = np.linspace(0.0, PERIOD / 4, 101)
    with open(tmp_path / "m.csv", "w") as f:
        f.write("t_s,theta_rad\n")
        for a, b in zip(t, A * np.sin(W * t), strict=True):
            f.write(f"{a:.17g},{b:.17g}\n")
    body = f"[body]\ninertia_kg_m2 = {J}\n[decisions]\nstiffness_Nm_per_rad = 2500.0\n"
    body += '[[objective]]\nquantity = "drive_power"\n[ocp]\nintervals = 100\n'
    prob = load_composed(problem_file(tmp_path, f'["{design}"]', body))
    face = get_face(design)
    m = metrics(prob, face, {"k": 2500.0, "c": 1 / 2500.0}, 400)
    assert abs(m["link_work_J"] + J * (A * W) ** 2 / 2) < 1e-3 * J * (A * W) ** 2 / 2
    assert abs(m["energy_identity_residual_J"]) < 1e-6
    assert abs(m["spring_energy_change_J"]) > 1e-3  # the identity involves the springs


def test_decided_stiffness_is_optimal_among_springs_in_range(tmp_path):
    """The antagonistic pair's least positive drive work over a constant stiffness, its springs
    held within the law's pushing range: the optimum's springs are in range, and no stiffness
    on a fine grid whose springs are in range does better (the exact re-evaluation, not the
    NLP). Tolerance 1e-6 relative: Ipopt's tol 1e-10 on a smooth one-dimensional problem."""
    prob = _problem(tmp_path, '["antagonistic"]', 'stiffness = "constant"')
    res = solve_design(prob, "antagonistic")
    assert res.success, res.status
    best = res.metrics["objective"]
    for lim in ("spring_pushing_m", "spring_range_m"):
        assert res.metrics["limits"][lim]["margin"] >= -1e-6
    face = get_face("antagonistic")
    feasible = 0
    for k in np.linspace(1500.0, 4000.0, 120):
        m = metrics(prob, face, {"k": k, "c": 1 / k}, 400)
        if min(v["margin"] for v in m["limits"].values()) >= 0:
            feasible += 1
            assert best <= m["objective"] * (1 + 1e-6), k
    assert feasible >= 10  # the grid crosses the range (else the check proves nothing)


def test_agrees_with_the_kind_based_closed_form(tmp_path):
    """The composed antagonistic face and the kind-based closed form (vsaopt.closed_form, its
    own differentiation of the samples by local fits) on the example flexion at 500 Nm/rad:
    the positive drive work agrees to 5e-4 relative (their rigid positive works, the same
    integrand without springs, differ by 7e-4 from the two differentiations of the samples)."""
    from pathlib import Path

    from vsaopt.closed_form.evaluate import evaluate
    from vsaopt.physics.model import Model
    from vsaopt.physics.stiffness import StiffnessProfile
    from vsaopt.physics.trajectory import from_samples

    csv = Path(__file__).resolve().parents[1] / "problems" / "flexion.csv"
    samples = np.loadtxt(csv, delimiter=",", skiprows=1)
    traj = from_samples(samples[:, 0], samples[:, 1], release_time=math.inf)
    profile = StiffnessProfile(times=(0.0, 0.5), values=(500.0,))
    kind = evaluate("antagonistic", traj, profile, Model()).totals["energy_positive_J"]
    p = tmp_path / "c.toml"
    p.write_text(
        f'designs = ["antagonistic"]\n[task]\nkind = "motion"\ncsv = "{csv}"\n'
        "[decisions]\nstiffness_Nm_per_rad = 500.0\n"
        '[[objective]]\nquantity = "drive_power"\nactivation = "positive"\n'
    )
    prob = load_composed(p)
    m = metrics(prob, get_face("antagonistic"), {"k": 500.0, "c": 1 / 500.0}, 1600)
    assert math.isclose(m["positive_drive_work_J"], kind, rel_tol=5e-4)
    assert not m["valid"]  # at 500 Nm/rad the paper's law pulls (below 17.9 mm): said


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            "[decisions]\ncapstan_radius = true\n",
            "capstan_radius has no effect: the drives are ideal",
        ),
        ('[[objective]]\nquantity = "motor_current"\n', "objective quantity 'motor_current'"),
        (
            "[decisions]\nstiffness_max_Nm_per_rad = 5.0\n",
            "stiffness_max_Nm_per_rad has no effect: the stiffness is imposed",
        ),
    ],
)
def test_refusals_of_a_two_drive_design(tmp_path, extra, message):
    sinusoid_csv(tmp_path / "m.csv")
    body = '[[objective]]\nquantity = "drive_power"\n' + extra
    with pytest.raises(InputError, match=message):
        load_composed(problem_file(tmp_path, '["antagonistic", "serial"]', body))


@pytest.mark.parametrize("peak", [20.0, 60.0, 100.0, 140.0])
def test_range_screen_interval_is_exact(peak):
    """The closed-form interval of stiffnesses that keep both springs in range at |tau| <= peak
    (vsaopt.compose.pair_screen) against a brute-force scan of k: inside it the compressions
    m(k) -+ r peak / k (the face's own, at tau = +-peak) stay within [x_push, x_max], outside it
    (beyond 1e-6 relative of its ends) they do not; None exactly when the scan finds no k."""
    from vsaopt.compose.pair_screen import feasible_interval

    face = get_face("antagonistic")
    lo, hi = face.spring_range_m
    ks = np.geomspace(100.0, 20000.0, 4001)
    ok = []
    for k in ks:
        kin = type("K", (), {"theta": np.zeros(2), "omega": np.zeros(2), "alpha": np.zeros(2)})
        jt = type(
            "T", (), {"tau": np.array([peak, -peak]), "tau_d": np.zeros(2), "tau_dd": np.zeros(2)}
        )
        x = np.concatenate(list(face.drives(kin, jt, {"k": k}).compressions.values()))
        ok.append(bool(np.all(x >= lo) and np.all(x <= hi)))
    ok = np.asarray(ok)
    iv = feasible_interval(face, peak)
    if iv is None:
        assert not ok.any()
        return
    inside = (ks >= iv[0] * (1 + 1e-6)) & (ks <= iv[1] * (1 - 1e-6))
    outside = (ks <= iv[0] * (1 - 1e-6)) | (ks >= iv[1] * (1 + 1e-6))
    assert ok[inside].all()
    assert not ok[outside].any()
    assert inside.any()


@pytest.mark.parametrize("n", [2, 3])
def test_spring_count_scales_the_feasible_stiffnesses_exactly(n):
    """n identical springs on each side scale the law's force by n and keep its compression
    range, so the stiffnesses that keep them in range at n times the torque are n times those
    of one spring at the torque (module docstring of vsaopt.compose.pair_screen: the quadratics
    in k scale by n). Tolerance 1e-12 relative (round-off of the roots)."""
    from vsaopt.compose.pair_screen import feasible_interval

    face = get_face("serial")
    for peak in (20.0, 60.0, 100.0):
        one, many = feasible_interval(face, peak), feasible_interval(face, n * peak, n)
        assert many[0] == pytest.approx(n * one[0], rel=1e-12)
        assert many[1] == pytest.approx(n * one[1], rel=1e-12)


def test_spring_count_refused_without_the_papers_designs(tmp_path):
    sinusoid_csv(tmp_path / "m.csv")
    body = '[spring]\ncount = 2\n[[objective]]\nquantity = "drive_power"\n'
    with pytest.raises(InputError, match="spring.count has no effect"):
        load_composed(problem_file(tmp_path, '["sea"]', body))
