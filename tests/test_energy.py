"""Energy identities and hand-computed works (Section IV, eqs. (20)-(25))."""

import dataclasses

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.params import TABLE_I_STIFFNESS
from vsaopt.physics.designs import DESIGN_NAMES
from vsaopt.physics.model import Model
from vsaopt.physics.spring import paper_law

KR, KO, R = 2.4e7, -4.3e5, 0.05


def _u(x):
    """Hand formula: energy of F = x (KR x + KO), U = KR x^3/3 + KO x^2/2."""
    return KR * x**3 / 3 + KO * x**2 / 2


def _x_serial(k):
    return (k / (2 * R * R) - KO) / KR  # eq. (19)


def test_antagonistic_input_work_equals_spring_energy_plus_link_work(throw, profile):
    ev = evaluate("antagonistic", throw, profile, Model(), n=4001)
    t = ev.totals
    # trapezoidal Stieltjes sums are O(h^2): at 4001 nodes the residual is ~1e-4 J on
    # powers of ~1e3 J moved; 1e-3 J bounds it with margin and would catch any O(h) slip
    assert abs(t["energy_identity_residual_J"]) < 1e-3
    assert abs(t["energy_J"] - t["spring_energy_change_J"] - t["link_work_J"]) < 1e-3


def test_identity_residual_converges_at_second_order(throw, profile):
    res = [
        abs(
            evaluate("antagonistic", throw, profile, Model(), n=n).totals[
                "energy_identity_residual_J"
            ]
        )
        for n in (1001, 2001, 4001)
    ]
    orders = np.log2(np.array(res[:-1]) / np.array(res[1:]))
    assert np.all(orders > 1.8), orders  # trapezoid: order 2


def test_serial_output_form_work_is_tuning_plus_link_work(throw, profile):
    t = evaluate("serial", throw, profile, Model(), n=4001).totals
    x1, x3 = _x_serial(TABLE_I_STIFFNESS[0]), _x_serial(TABLE_I_STIFFNESS[2])
    # reference independent of the code's energy formula: Simpson quadrature of eq. (13),
    # F_tune = 2 x k(x), over the preload change (exact for a quadratic integrand)
    xs = np.linspace(x1, x3, 3)
    f = 2 * xs * (KR * xs + KO)
    simpson = (x3 - x1) / 6 * (f[0] + 4 * f[1] + f[2])
    assert t["tuning_work_J"] == pytest.approx(simpson, rel=1e-12)
    assert t["energy_J"] == pytest.approx(simpson + t["link_work_J"], abs=1e-3)


def test_link_work_is_energy_carried_off_by_the_ball(throw, profile):
    # rest-to-rest motion: integral of J theta_dd theta_d = (J_before - J_after) w_r^2 / 2
    t = evaluate("serial", throw, profile, Model(), n=4001).totals
    assert t["link_work_J"] == pytest.approx(t["ball_energy_J"], rel=1e-9)


def test_antagonistic_rest_to_rest_work_by_hand(throw, profile):
    # at rest x1 = x2 = (q1+q2)/2 with q1+q2 from eq. (6): trajectory-independent change
    t = evaluate("antagonistic", throw, profile, Model(), n=4001).totals
    xbar = [((k / (2 * R * R) - KO) / KR) / 2 for k in (TABLE_I_STIFFNESS[0], TABLE_I_STIFFNESS[2])]
    hand = 2 * (_u(xbar[1]) - _u(xbar[0]))
    assert t["spring_energy_change_J"] == pytest.approx(hand, rel=1e-9)
    assert hand < 0  # the paper's law: these springs are in tension (F < 0) below 17.9 mm


@pytest.mark.parametrize("conv", STEP_CONVENTIONS)
def test_conventions_change_only_the_jumps(throw, profile, conv):
    m = Model(tuning_work_convention=conv)
    ev = evaluate("serial", throw, profile, m, n=2001)
    base = evaluate("serial", throw, profile, Model(), n=2001)
    jumps = ev.history["t"][1:] == ev.history["t"][:-1]
    for k in ev.increments:
        np.testing.assert_array_equal(ev.increments[k][~jumps], base.increments[k][~jumps])


def test_zoh_conventions_bracket_exact_for_increasing_force(throw, profile):
    # the serial preload force 2F(x) increases with x on 18.9..22.5 mm: F_before*dx <=
    # integral <= F_after*dx for each upward step
    e = {
        c: evaluate("serial", throw, profile, Model(tuning_work_convention=c), n=2001).totals[
            "tuning_work_J"
        ]
        for c in ("zoh-before", "exact", "zoh-after")
    }
    assert e["zoh-before"] < e["exact"] < e["zoh-after"]


def test_serial_input_drive_conserves_energy_across_jumps(throw, profile):
    # with the deflection form the springs' energy is 2U(x) + T^2/(2k); the identity must
    # hold over the whole motion, the stiffness steps at non-zero torque included
    # (same O(h^2) bound as above)
    m = dataclasses.replace(Model(), serial_drive="input")
    ev = evaluate("serial", throw, profile, m, n=4001)
    assert abs(ev.totals["energy_identity_residual_J"]) < 1e-3
    # rest-to-rest: the deflection energy is zero at both ends, so both forms agree
    out = evaluate("serial", throw, profile, Model(), n=4001).totals["energy_J"]
    assert ev.totals["energy_J"] == pytest.approx(out, abs=1e-3)
    # at rest the stored energy W_in - W_out is the preload's alone (the tuning work)
    x1, x3 = _x_serial(TABLE_I_STIFFNESS[0]), _x_serial(TABLE_I_STIFFNESS[2])
    assert ev.totals["stored_energy_end_J"] == pytest.approx(2 * (_u(x3) - _u(x1)), abs=1e-3)


def test_positive_and_absolute_bound_net(throw, profile):
    for d in DESIGN_NAMES:
        t = evaluate(d, throw, profile, Model(law=paper_law()), n=2001).totals
        assert t["energy_net_J"] <= t["energy_positive_J"] + 1e-12
        assert t["energy_positive_J"] <= t["energy_absolute_J"] + 1e-12
        # identity: positive = (net + absolute) / 2 per interval, hence in total
        assert t["energy_positive_J"] == pytest.approx(
            0.5 * (t["energy_net_J"] + t["energy_absolute_J"]), rel=1e-12
        )
