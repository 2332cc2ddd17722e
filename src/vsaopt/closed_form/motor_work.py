"""Motor losses and reflected inertia on the closed-form histories (vsaopt.closed_form.evaluate).

An evaluation independent of the OCP's collocation: the drive positions of the closed
form (eqs. (8)-(9), (19)) on its fine grid are differentiated by finite differences
(numpy.gradient, second order, segment by segment), and each interval's motor work is

    dW_m = dW_spring + 1/2 m (v1^2 - v0^2) + P_loss(v_mid) dt,

dW_spring being the closed form's own increment (eqs. (20)-(25), jumps by its step-work
convention), m the reflected inertia, P_loss = b v^2 + smoothed Coulomb (vsaopt.physics.losses);
the electrical work adds the copper loss c f_m^2 dt with the interval's motor force
f_m = F + m a + friction, and takes each interval's work through the gearhead
(vsaopt.physics.losses.shaft_work). Where two segments meet (duplicated nodes) the velocity may
jump:
its impulse 1/2 m (v+^2 - v-^2) is counted there, as are the start from rest and the
stop at rest (the OCP's convention, vsaopt.physics.losses). A drive *position* jump with
inertia would need infinite energy and is refused.
"""

from __future__ import annotations

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation
from vsaopt.physics.designs import get_design
from vsaopt.physics.losses import (
    ActuatorLosses,
    MotorLosses,
    impulse_works,
    loss_power,
    motor_force,
    shaft_work,
)


def drive_histories(design: str) -> tuple[tuple[str, str, str], ...]:
    """(drive name, position history key, force history key) of each of a design's drives
    in an Evaluation (the design's own position_keys and force_keys)."""
    d = get_design(design)
    return tuple((n, d.position_keys[n], d.force_keys[n]) for n in d.drive_names)


def velocities(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """dq/dt on a grid with duplicated nodes at jumps: numpy.gradient (second order)
    segment by segment."""
    jumps = np.nonzero(np.diff(t) == 0)[0]
    v = np.empty_like(q)
    starts = np.concatenate([[0], jumps + 1])
    ends = np.concatenate([jumps, [t.size - 1]])
    for a, b in zip(starts, ends, strict=True):
        v[a : b + 1] = np.gradient(q[a : b + 1], t[a : b + 1], edge_order=2)
    return v


def drive_motions(ev: Evaluation) -> dict:
    """{drive: (force [N or Nm], velocity [m/s or rad/s])} along an Evaluation."""
    h = ev.history
    return {
        name: (h[force], velocities(h["t"], h[pos]))
        for name, pos, force in drive_histories(ev.design)
    }


def drive_increments(
    t: np.ndarray,
    q: np.ndarray,
    force: np.ndarray,
    spring_inc: np.ndarray,
    motor: MotorLosses,
) -> tuple[np.ndarray, np.ndarray]:
    """Mechanical and electrical motor work per interval [J], followed by the negative-
    velocity parts of the joints' impulses and the start and stop impulses (split at
    v = 0, four entries). Nodes duplicated at jumps (dt = 0)."""
    dt = np.diff(t)
    jumps = np.nonzero(dt == 0)[0]
    m = motor.inertia
    v = velocities(t, q)
    if m > 0:
        dq = np.abs(q[jumps + 1] - q[jumps])
        if dq.size and float(dq.max()) > 1e-12:
            raise ValueError(
                "motor inertia needs continuous drive positions: a jump (a stiffness step, "
                "or a torque jump at the release) would need infinite energy"
            )
    safe = np.where(dt > 0, dt, 1.0)
    v_mid = np.diff(q) / safe
    acc = np.diff(v) / safe
    inertial = 0.5 * m * (v[1:] ** 2 - v[:-1] ** 2)
    loss = np.where(dt > 0, loss_power(v_mid, motor) * dt, 0.0)
    f_m = motor_force(0.5 * (force[1:] + force[:-1]) + m * acc, v_mid, motor)
    copper = np.where(dt > 0, motor.copper * f_m * f_m * dt, 0.0)
    # at a joint the velocity changes instantly: split the impulse at v = 0 (vsaopt.ocp.
    # losses.impulse_works) so that a reversal counts its braking and driving parts apart
    split = impulse_works(v[jumps], v[jumps + 1], m)
    inertial[jumps] = split[: jumps.size]
    mech = spring_inc + inertial + loss
    extra = np.concatenate(
        [
            split[jumps.size :],
            impulse_works(np.zeros(1), v[:1], m),
            impulse_works(v[-1:], np.zeros(1), m),
        ]
    )
    # a gearhead: the shaft gives w / eta_g for a positive work, gets eta_g w back for a
    # negative one (each interval's work taken as of one sign; vsaopt.physics.losses)
    elec = np.concatenate([shaft_work(mech, motor) + copper, shaft_work(extra, motor)])
    return np.concatenate([mech, extra]), elec


def motor_totals(ev: Evaluation, losses: ActuatorLosses | None) -> dict:
    """Energies [J] of an Evaluation's motors under every objective (vsaopt.core.energy names)."""
    losses = losses or ActuatorLosses()
    h = ev.history
    mech, elec = [], 0.0
    for name, pos, force in drive_histories(ev.design):
        motor = losses.for_drive(name)
        pm, pe = drive_increments(h["t"], h[pos], h[force], ev.increments[name], motor)
        mech.append(pm)
        elec += float(
            np.sum(np.maximum(pe, 0.0)) - motor.regen_efficiency * np.sum(np.maximum(-pe, 0.0))
        )
    pm = np.concatenate(mech)
    return {
        "energy_net_J": float(np.sum(pm)),
        "energy_positive_J": float(np.sum(np.maximum(pm, 0.0))),
        "energy_absolute_J": float(np.sum(np.abs(pm))),
        "energy_electrical_J": elec,
    }
