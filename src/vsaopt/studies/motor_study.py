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
   that the finer re-evaluation grid stays inside, from ``[motors] starts`` deterministic
   starts (``guess_weights``): start i's stiffness guess is (1 - w_i) times the Table I
   profile plus w_i times the design's unconstrained positive optimum, w_i = i / (starts - 1)
   (start 0 the Table I guess alone); the starts differ only in the NLP's initial point
   (one mesh, one objective scale). A start converged when Ipopt's status is
   Solve_Succeeded or Solved_To_Acceptable_Level; the row is the converged start of least
   OCP energy (the earliest of equal ones) and ``spread`` the range of the converged starts'
   energies (local optima: 0 when they agree). No converged start: the row has no energy,
   its status says so with every start's status (no proof that the count has no solution);
3. every converged start is re-evaluated by the closed form (vsaopt.closed_form.motor_work) on a
   grid 8 times finer, with its limit margins there; the row gives the best start's, and the
   range over the converged starts of the energy with the rotors' inertia.

The (design, count, start) solves are independent: they run on ``workers`` forked processes
(vsaopt.studies.multistart), each deterministic, the results read in a fixed order, so the
numbers do not depend on the worker count.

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
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.specs.sizing import LIMIT_MARGIN
from vsaopt.studies.multistart import best_index, local_pool, run_cases, spread, status_summary

#: Statuses that count as solved (with Ipopt's acceptable tolerance, 1e-6).
SOLVED = (*SUCCESS, ACCEPTABLE)
#: The status of a row none of whose starts converged.
NO_START_CONVERGED = "no start converged"

#: Ranges searched for the final transmission rho: capstan radius [m], rotary ratio.
RHO_RANGE = {"linear": (1e-4, 1.0), "rotary": (1e-3, 10.0)}
ROTARY_DRIVES = ("drive",)


def guess_weights(starts: int) -> tuple[float, ...]:
    """Each start's weight of the unconstrained optimum in its stiffness guess (module
    docstring): 0 for start 0, then evenly to 1."""
    return tuple(i / (starts - 1) for i in range(starts)) if starts > 1 else (0.0,)


@dataclass(frozen=True)
class StartSolve:
    """One start of one design x count: Ipopt's outcome, and when it converged its energy and
    re-evaluation (a start that did not converge has no energy)."""

    start: int
    guess_weight: float
    status: str
    iterations: int
    ocp_energy_J: float | None = None
    reevaluated_energy_J: float | None = None
    with_rotor_inertia_J: float | None = None
    margins: dict = field(default_factory=dict)
    margins_with_inertia: dict = field(default_factory=dict)
    electrical_minus_mechanical_J: float | None = None
    optimal: object = field(default=None, repr=False)

    @property
    def converged(self) -> bool:
        return self.status in SOLVED

    def doc(self) -> dict:
        """Plain JSON values (no energy unless converged)."""
        ok = self.converged
        return {
            "start": self.start,
            "guess_weight": self.guess_weight,
            "status": self.status,
            "converged": ok,
            "iterations": self.iterations,
            "ocp_energy_J": self.ocp_energy_J if ok else None,
            "reevaluated_energy_J": self.reevaluated_energy_J,
            "energy_with_rotor_inertia_J": self.with_rotor_inertia_J,
            "min_limit_margin_with_rotor_inertia": _min_margin(self.margins_with_inertia),
        }


def _min_margin(m: dict) -> float | None:
    vals = [v for per in m.values() for v in per.values()]
    return min(vals) if vals else None


@dataclass(frozen=True)
class MotorAttempt:
    """One design x count: the drives chosen and every start's solve; the row is the best
    converged start's."""

    design: str
    count: int
    drives: dict
    reference_margins: dict
    solves: tuple[StartSolve, ...]

    @property
    def best(self) -> StartSolve | None:
        """The converged start of least OCP energy (the earliest of equal ones), or None."""
        i = best_index([s.ocp_energy_J if s.converged else None for s in self.solves])
        return None if i is None else self.solves[i]

    @property
    def solved(self) -> bool:
        return self.best is not None

    @property
    def converged(self) -> tuple[StartSolve, ...]:
        return tuple(s for s in self.solves if s.converged)

    @property
    def status(self) -> str:
        b = self.best
        return NO_START_CONVERGED if b is None else b.status

    @property
    def spread_J(self) -> float | None:
        return spread([s.ocp_energy_J for s in self.converged])

    def row(self) -> dict:
        """Plain JSON values; without a converged start no energy and nothing derived."""
        motor_mass = sum(d.mass_kg for d in self.drives.values())
        b = self.best
        out = {
            "design": self.design,
            "count_per_drive": self.count,
            "transmission": {n: d.rho for n, d in self.drives.items()},
            "reference_limit_margin": self.reference_margins,
            "motor_mass_kg": motor_mass,
            "starts": len(self.solves),
            "converged": len(self.converged),
            "spread_J": self.spread_J,
            "status": self.status,
            "start_statuses": status_summary(s.status for s in self.solves),
            "solved": b is not None,
            "best_start": None if b is None else b.start,
            "iterations": None if b is None else b.iterations,
            "ocp_energy_J": None if b is None else b.ocp_energy_J,
        }
        if b is not None:
            rel = (b.reevaluated_energy_J - b.ocp_energy_J) / max(
                abs(b.reevaluated_energy_J), 1e-12
            )
            inertia = [s.with_rotor_inertia_J for s in self.converged]
            followable = [_min_margin(s.margins_with_inertia) for s in self.converged]
            out |= {
                "reevaluated_energy_J": b.reevaluated_energy_J,
                "reevaluation_rel_diff": rel,
                "electrical_minus_mechanical_J": b.electrical_minus_mechanical_J,
                "energy_with_rotor_inertia_J": b.with_rotor_inertia_J,
                "energy_with_rotor_inertia_range_J": [min(inertia), max(inertia)],
                "limit_margins": b.margins,
                "limit_margins_with_rotor_inertia": b.margins_with_inertia,
                "best_min_limit_margin_with_rotor_inertia_over_starts": max(followable),
            }
        out["start_solves"] = [s.doc() for s in self.solves]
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


def choose_drives(reference, count: int, settings) -> tuple[dict, dict]:
    """Each drive's MotorDrive of ``count`` units, its transmission the best-margin one
    along the reference optimum (step 1), and those margins."""
    ms = settings.motors
    motor, gear = MOTORS[ms.motor], GEARHEADS[ms.gearhead]
    drives, ref_margin = {}, {}
    for name, (f, v) in drive_motions(reference.optimal_eval).items():
        rho, margin = best_rho(f, v, motor, gear, count, rho_range=RHO_RANGE[_kind(name)])
        drives[name] = MotorDrive(motor, gear, count, rho)
        ref_margin[name] = margin
    return drives, ref_margin


def blended_guess(profile, optimum, built, weight: float) -> StiffnessProfile:
    """The stiffness guess (1 - weight) profile + weight optimum, piecewise linear through
    the collocation points of ``built`` (the values there are the blend's own)."""
    t = np.unique(np.concatenate(built.static["points"]))
    k = (1.0 - weight) * profile.value(t) + weight * optimum.value(t)
    return StiffnessProfile(tuple(t), tuple(k), kind="piecewise_linear")


#: What the solves of one study share (vsaopt.studies.multistart.local_pool(fork=True): the
#: forked workers inherit it; the trajectory's sampler is a closure, which does not pickle).
_SHARED: dict = {}


def solve_start(case: int, start: int) -> StartSolve:
    """One start of one case of ``_SHARED`` (module docstring, steps 2 and 3)."""
    from vsaopt.ocp.builders import build_problem, default_mesh
    from vsaopt.ocp.solve import solve
    from vsaopt.studies.optimal import closed_form, reevaluation_profile
    from vsaopt.studies.realizable import optimum_spec

    sh = _SHARED
    traj, profile, stiff, settings = sh["traj"], sh["profile"], sh["stiff"], sh["settings"]
    sd, ref, drives = sh["cases"][case]
    ms, ocp = settings.motors, settings.ocp
    weight = guess_weights(ms.starts)[start]
    losses = _losses(drives, ms.regen_efficiency, inertia=False)
    spec = dataclasses.replace(
        optimum_spec(sd, "electrical", ocp.transcription, ocp.intervals, stiff),
        losses=losses,
        motor_limits=tuple((n, d.limits(margin=LIMIT_MARGIN)) for n, d in drives.items()),
    )
    mesh = default_mesh(spec, traj, profile)
    built = build_problem(spec, traj, sd.model, profile=profile, mesh=mesh)
    if weight > 0.0:  # the same NLP (mesh, objective scale), another initial point
        guess = blended_guess(profile, reevaluation_profile(ref.optimal), built, weight)
        other = build_problem(spec, traj, sd.model, profile=guess, mesh=mesh)
        assert other.layout == built.layout
        built = dataclasses.replace(built, x0=other.x0)
    opt = solve(built, ipopt_options=ocp.ipopt_options())
    base = StartSolve(start, weight, opt.status, opt.iterations)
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
        ocp_energy_J=opt.energy_J,
        reevaluated_energy_J=re_j,
        with_rotor_inertia_J=tot["energy_electrical_J"],
        margins=_margins(ev, drives, losses),
        margins_with_inertia=_margins(ev, drives, with_inertia),
        electrical_minus_mechanical_J=re_j - no_loss["energy_positive_J"],
        optimal=opt,
    )


def run_motor_study(
    sized: dict, references: dict, traj, profile, stiff, settings, *, workers: int = 1
) -> tuple[dict, tuple[MotorAttempt, ...]]:
    """Every count on every sized design, every start on ``workers`` processes: the JSON
    section ``motors`` and the attempts (the same for any worker count)."""
    ms = settings.motors
    motor, gear = MOTORS[ms.motor], GEARHEADS[ms.gearhead]
    cases, keys = [], []
    for design, sd in sized.items():
        ref = references.get(design)
        if ref is None:
            raise InputError(
                f"[motors] needs the {design} design's positive optimum on sized springs: "
                'give ocp.objectives including "positive" (and "output" in ocp.serial_drives)'
            )
        for count in ms.counts:
            drives, ref_margin = choose_drives(ref, count, settings)
            cases.append((sd, ref, drives))
            keys.append((design, count, ref_margin))
    tasks = [(c, s) for c in range(len(cases)) for s in range(ms.starts)]
    _SHARED.update(traj=traj, profile=profile, stiff=stiff, settings=settings, cases=cases)
    try:
        with local_pool(workers, fork=True) as pool:
            solves = run_cases(
                solve_start,
                tasks,
                pool,
                labels=[f"{keys[c][0]} x {keys[c][1]}, start {s}" for c, s in tasks],
                stage="motor-limited ",
            )
    finally:
        _SHARED.clear()
    attempts = [
        MotorAttempt(
            design,
            count,
            cases[c][2],
            ref_margin,
            tuple(solves[c * ms.starts : (c + 1) * ms.starts]),
        )
        for c, (design, count, ref_margin) in enumerate(keys)
    ]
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
    """Per count where both designs have a converged start: their best starts' re-evaluated
    electrical energies."""
    by = {(a.design, a.count): a.best for a in attempts if a.solved}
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
