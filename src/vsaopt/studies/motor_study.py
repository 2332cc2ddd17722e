"""Motors on the sized designs (issue 13, item 5): the ``electrical`` optimum when every
drive is driven by ``count`` units of one datasheet motor and gearhead (vsaopt.physics.motors),
their supply voltage, speed and gearhead torque as path constraints.

Per design (the serial one in the paper's output form, where the drive's torque and speed
are the throw's and the tuning drive's force is the springs' own) and per count:

1. each drive's final transmission rho is the one with the largest smallest limit margin
   along the design's unconstrained sized ``positive`` optimum (vsaopt.physics.motors.best_rho,
   on that optimum's closed-form motion): rho is a design choice made before the solve;
2. the ``electrical`` OCP (stiffness free, springs' window and motor limits as path
   constraints, copper, gearhead and no-load friction losses) is solved, with 1 % of each
   motor limit kept free (vsaopt.studies.realizable.LIMIT_MARGIN, as for the springs' window) so
   that the finer re-evaluation grid stays inside; Ipopt's status is reported for every
   count, a failure as a failure;
3. a solved optimum is re-evaluated by the closed form (vsaopt.closed_form.motor_work) on a grid 8
   times finer, with its limit margins there.

The motors' reflected rotor inertia is left out of the OCP and reported instead as the
energy the re-evaluation adds with it on the optimum's motion, and as the limit margins
with the inertial force m a included. Under ``electrical`` the model keeps a motor with
inertia from jumping its velocity (vsaopt.ocp.works.velocity_continuity: an impulse's
copper loss is unbounded; without that constraint the optimizer held the springs' force
with the rotors' inertia and reset their velocity by impulses counted free of copper
loss), and lifts the motor force into variables for the Hessian's scaling; with the
inertia in, Ipopt still did not converge on the sized designs (restoration failure,
infeasibility or the iteration limit, serial design at 512 units per drive).
Regeneration is off by default (``[motors] regen_efficiency = 0``): the supply gives,
nothing is taken back.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from vsaopt.closed_form.motor_work import drive_motions, motor_totals, velocities
from vsaopt.core.errors import InputError
from vsaopt.ocp.solve import ACCEPTABLE, SUCCESS
from vsaopt.physics.losses import ActuatorLosses, motor_force
from vsaopt.physics.motors import (
    GEARHEADS,
    MOTORS,
    MotorDrive,
    best_rho,
    count_lower_bound,
    unit_output_power,
)
from vsaopt.studies.sizing_spec import LIMIT_MARGIN

#: Statuses that count as solved (with Ipopt's acceptable tolerance, 1e-6).
SOLVED = (*SUCCESS, ACCEPTABLE)

#: Ranges searched for the final transmission rho: capstan radius [m], rotary ratio.
RHO_RANGE = {"linear": (1e-4, 1.0), "rotary": (1e-3, 10.0)}
ROTARY_DRIVES = ("drive",)


@dataclass(frozen=True)
class MotorAttempt:
    """One design x count: the drives chosen, the solve and its re-evaluation."""

    design: str
    count: int
    drives: dict
    reference_margins: dict
    status: str
    iterations: int
    ocp_energy_J: float
    reevaluated_energy_J: float | None = None
    with_rotor_inertia_J: float | None = None
    margins: dict = field(default_factory=dict)
    margins_with_inertia: dict = field(default_factory=dict)
    electrical_minus_mechanical_J: float | None = None
    optimal: object = field(default=None, repr=False)

    @property
    def solved(self) -> bool:
        return self.status in SOLVED

    def row(self) -> dict:
        """Plain JSON values."""
        motor_mass = sum(d.mass_kg for d in self.drives.values())
        out = {
            "design": self.design,
            "count_per_drive": self.count,
            "transmission": {n: d.rho for n, d in self.drives.items()},
            "reference_limit_margin": self.reference_margins,
            "motor_mass_kg": motor_mass,
            "status": self.status,
            "solved": self.solved,
            "iterations": self.iterations,
            "ocp_energy_J": self.ocp_energy_J,
        }
        if self.solved:
            rel = (self.reevaluated_energy_J - self.ocp_energy_J) / max(
                abs(self.reevaluated_energy_J), 1e-12
            )
            out |= {
                "reevaluated_energy_J": self.reevaluated_energy_J,
                "reevaluation_rel_diff": rel,
                "electrical_minus_mechanical_J": self.electrical_minus_mechanical_J,
                "energy_with_rotor_inertia_J": self.with_rotor_inertia_J,
                "limit_margins": self.margins,
                "limit_margins_with_rotor_inertia": self.margins_with_inertia,
            }
        return out


def _kind(drive: str) -> str:
    return "rotary" if drive in ROTARY_DRIVES else "linear"


def _losses(drives: dict, regen: float, *, inertia: bool) -> ActuatorLosses:
    per = []
    for name, d in drives.items():
        ml = d.losses(regen)
        per.append((name, ml if inertia else dataclasses.replace(ml, inertia=0.0)))
    return ActuatorLosses(per_drive=tuple(per))


def _margins(ev, drives: dict, losses: ActuatorLosses) -> dict:
    """Each drive's smallest margin per limit along a closed-form motion, its motor force
    with the losses' friction and inertial force m a (m = 0 when left out)."""
    out = {}
    for name, (f, v) in drive_motions(ev).items():
        ml = losses.for_drive(name)
        fm = motor_force(f, v, ml) + ml.inertia * velocities(ev.history["t"], v)
        out[name] = drives[name].limits().margins(fm, v)
    return out


def attempt(sd, reference, count: int, traj, profile, stiff, settings) -> MotorAttempt:
    """One count on one sized design (module docstring)."""
    from vsaopt.ocp.builders import build_problem
    from vsaopt.ocp.solve import solve
    from vsaopt.studies.optimal import closed_form, reevaluation_profile
    from vsaopt.studies.realizable import optimum_spec

    ms, ocp = settings.motors, settings.ocp
    motor, gear = MOTORS[ms.motor], GEARHEADS[ms.gearhead]
    drives, ref_margin = {}, {}
    for name, (f, v) in drive_motions(reference.optimal_eval).items():
        rho, margin = best_rho(f, v, motor, gear, count, rho_range=RHO_RANGE[_kind(name)])
        drives[name] = MotorDrive(motor, gear, count, rho)
        ref_margin[name] = margin
    losses = _losses(drives, ms.regen_efficiency, inertia=False)
    spec = dataclasses.replace(
        optimum_spec(sd, "electrical", ocp.transcription, ocp.intervals, stiff),
        losses=losses,
        motor_limits=tuple((n, d.limits(margin=LIMIT_MARGIN)) for n, d in drives.items()),
    )
    opt = solve(
        build_problem(spec, traj, sd.model, profile=profile), ipopt_options=ocp.ipopt_options()
    )
    base = MotorAttempt(
        sd.design, count, drives, ref_margin, opt.status, opt.iterations, opt.energy_J
    )
    if opt.status not in SOLVED:
        return base
    prof = reevaluation_profile(opt)
    n_fine = 8 * opt.n + 1
    re_j, ev = closed_form(sd.design, traj, prof, sd.model, "electrical", losses, n=n_fine)
    with_inertia = _losses(drives, ms.regen_efficiency, inertia=True)
    tot = motor_totals(ev, with_inertia)
    no_loss = motor_totals(ev, None)
    return dataclasses.replace(
        base,
        reevaluated_energy_J=re_j,
        with_rotor_inertia_J=tot["energy_electrical_J"],
        margins=_margins(ev, drives, losses),
        margins_with_inertia=_margins(ev, drives, with_inertia),
        electrical_minus_mechanical_J=re_j - no_loss["energy_positive_J"],
        optimal=opt,
    )


def run_motor_study(
    sized: dict, references: dict, traj, profile, stiff, settings
) -> tuple[dict, tuple[MotorAttempt, ...]]:
    """Every count on every sized design: the JSON section ``motors`` and the attempts."""
    ms = settings.motors
    motor, gear = MOTORS[ms.motor], GEARHEADS[ms.gearhead]
    attempts: list[MotorAttempt] = []
    for design, sd in sized.items():
        ref = references.get(design)
        if ref is None:
            raise InputError(
                f"[motors] needs the {design} design's positive optimum on sized springs: "
                'give ocp.objectives including "positive" (and "output" in ocp.serial_drives)'
            )
        for count in ms.counts:
            attempts.append(attempt(sd, ref, count, traj, profile, stiff, settings))
    rows = [a.row() for a in attempts]
    serial_ref = references.get("serial")
    bound = peak = None
    if serial_ref is not None:
        f, v = drive_motions(serial_ref.optimal_eval)["drive"]
        peak = float(np.max(f * v))
        bound = count_lower_bound(peak, motor, gear)
    section = {
        "motor": dataclasses.asdict(motor),
        "gearhead": dataclasses.asdict(gear),
        "unit_output_power_W": unit_output_power(motor, gear),
        "serial_output_drive_peak_power_W": peak,
        "serial_output_drive_count_lower_bound": bound,
        "regen_efficiency": ms.regen_efficiency,
        "attempts": rows,
        "smallest_solved_count": {
            d: min((a.count for a in attempts if a.design == d and a.solved), default=None)
            for d in sized
        },
        "comparison": _comparison(attempts),
    }
    return section, tuple(attempts)


def _comparison(attempts: list[MotorAttempt]) -> list[dict]:
    """Per count where both designs solved: their re-evaluated electrical energies."""
    by = {(a.design, a.count): a for a in attempts if a.solved}
    out = []
    for count in sorted({a.count for a in attempts}):
        a, s = by.get(("antagonistic", count)), by.get(("serial", count))
        if a is None or s is None:
            continue
        out.append(
            {
                "count_per_drive": count,
                "antagonistic_J": a.reevaluated_energy_J,
                "serial_J": s.reevaluated_energy_J,
                "ratio": a.reevaluated_energy_J / s.reevaluated_energy_J,
            }
        )
    return out
