"""Motor losses in the OCP: the loss integral against an independent quadrature, and the
energy balance with losses."""

import numpy as np
import pytest

from vsaopt.ocp import ActuatorLosses, MotorLosses, solve_baseline_ocp
from vsaopt.physics.model import Model

B_ROT = 2.0  # Nm s/rad on the serial output drive; no loss on the preload drive


@pytest.fixture(scope="module")
def lossy(throw, profile):
    losses = ActuatorLosses(
        default=MotorLosses(), per_drive=(("drive", MotorLosses(viscous=B_ROT)),)
    )
    return solve_baseline_ocp(
        "serial", throw, profile, Model(), objective="positive", n=200, losses=losses
    )


def test_viscous_loss_matches_an_independent_quadrature(lossy, throw):
    # serial output drive along the imposed motion: its speed is theta_d, so the loss is
    # B * integral theta_d^2 dt; Simpson on 20001 points of the closed-form throw is exact
    # to ~1e-8 relative; the OCP's Hermite-Simpson quadrature at 200 intervals to ~1e-5
    t = np.linspace(throw.t_start, throw.t_end, 20001)
    _, om, _ = throw.sample(t)
    h = t[1] - t[0]
    simpson = (
        h
        / 3
        * (om[0] ** 2 + 4 * np.sum(om[1:-1:2] ** 2) + 2 * np.sum(om[2:-1:2] ** 2) + om[-1] ** 2)
    )
    assert lossy.totals["mechanical_losses_J"] == pytest.approx(B_ROT * simpson, rel=1e-4)


def test_losses_raise_positive_work_and_the_balance_closes(lossy, throw, profile):
    clean = solve_baseline_ocp("serial", throw, profile, Model(), objective="positive", n=200)
    assert lossy.success
    assert lossy.energy_J > clean.energy_J + 0.5 * lossy.totals["mechanical_losses_J"]
    bal = lossy.totals["balance"]
    # input = link KE change + ball + springs + losses + not recovered, to the quadrature's
    # accuracy (1e-6 of the input work)
    assert abs(bal["residual_J"]) < 1e-6 * abs(bal["input_work_J"]) + 1e-6
    assert bal["losses_J"] == pytest.approx(lossy.totals["mechanical_losses_J"])
