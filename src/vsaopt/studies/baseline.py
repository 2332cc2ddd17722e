"""The paper's baseline: both designs along the throw with the Table I stiffness (Table III).

The reconstructed throw's amplitude (its release speed) is the one scalar calibrated
against Table III: it is set so that one design (the serial one by default) matches its
Table III energy; the other design's energy is then computed under the reading (a prediction
only where the reading was fixed before the numbers, a selected number where the reading map
picked it).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from vsaopt.closed_form.evaluate import Evaluation, evaluate
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.errors import InputError
from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.physics.designs import PAPER_DESIGNS
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import Identification, StiffnessProfile, identify_stiffness
from vsaopt.physics.trajectory import Trajectory, load_csv
from vsaopt.specs.baseline import BaselineSpec, identification_body
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw


@dataclass(frozen=True)
class BaselineResult:
    """Trajectory, identified stiffness and both designs' evaluations."""

    spec: BaselineSpec
    trajectory: Trajectory
    identification: Identification | None
    profile: StiffnessProfile
    evaluations: dict[str, Evaluation]
    release_speed: float | None
    calibrated: bool
    readings: tuple[dict, ...] = ()


def _throw_energy(
    design: str, throw: ThrowParams, model: Model, n: int, quantity: str = "energy_J"
) -> float:
    traj = reconstruct_throw(throw, model.body)
    prof = identify_stiffness(traj, identification_body(throw, model)).profile(
        traj.t_start, traj.t_end
    )
    return evaluate(design, traj, prof, model, n=n).totals[quantity]


def calibrate_release_speed(
    design: str = "serial",
    target_J: float = TABLE_III_ENERGY["serial"],
    *,
    throw: ThrowParams | None = None,
    model: Model | None = None,
    n: int = 2001,
    bracket: tuple[float, float] = (5.0, 120.0),
    quantity: str = "energy_J",
) -> float:
    """Release speed [rad/s] at which ``design``'s ``quantity`` equals ``target_J``.

    ``quantity`` is ``energy_J`` (the input work, Table III as printed) or ``link_work_J``
    (the reading of Section VII where the serial input work is spent entirely on the
    link's motion, W_out = 19 J). Bisection to 1e-9 relative.
    """
    from vsaopt.core.roots import brentq

    p, m = throw or ThrowParams(), model or Model()

    def gap(w: float) -> float:
        thr = dataclasses.replace(p, release_speed=w)
        return _throw_energy(design, thr, m, n, quantity) - target_J

    lo, hi = bracket
    g_lo, g_hi = gap(lo), gap(hi)
    if g_lo * g_hi > 0:
        raise InputError(
            f"calibration: {design} energy cannot reach {target_J} J for release speeds in "
            f"[{lo}, {hi}] rad/s (it spans {g_lo + target_J:.3g} .. {g_hi + target_J:.3g} J)"
        )
    if g_lo == 0:
        return lo
    return float(brentq(gap, lo, hi, xtol=1e-12, rtol=1e-12))


def run_baseline(spec: BaselineSpec, *, workers: int = 1) -> BaselineResult:
    """Evaluate the designs with the stiffness identified on the (given or rebuilt) throw;
    the reading map on ``workers`` processes (the same rows for any number)."""
    model = spec.model
    release = spec.throw.t_release
    if spec.trajectory_csv is not None:
        traj = load_csv(spec.trajectory_csv, release_time=release, half_window=spec.csv_half_window)
        speed, calibrated = float("nan"), False
    else:
        throw = spec.throw
        calibrated = spec.calibrate is not None
        if calibrated:
            w = calibrate_release_speed(
                spec.calibrate,
                spec.calibration_target_J,
                throw=throw,
                model=model,
                n=spec.grid_points,
                quantity=spec.calibration_quantity,
            )
            throw = dataclasses.replace(throw, release_speed=w)
        traj = reconstruct_throw(throw, model.body)
        speed = throw.release_speed
    ident = identify_stiffness(traj, identification_body(spec.throw, model))
    prof = ident.profile(traj.t_start, traj.t_end)
    evals = {d: evaluate(d, traj, prof, model, n=spec.grid_points) for d in spec.designs}
    if spec.trajectory_csv is not None:
        th, om, _ = traj.sample([release])
        speed = float(om[0])
    result = BaselineResult(
        dataclasses.replace(spec, readings=False), traj, ident, prof, evals, speed, calibrated, ()
    )
    return with_reading_map(result, spec, workers=workers)


def with_reading_map(result: BaselineResult, spec: BaselineSpec, *, workers: int = 1):
    """``result`` of ``spec`` (computed without its readings) with the reading map of
    ``spec`` when it asks for one (the paper's throw; not a CSV trajectory)."""
    rows: tuple[dict, ...] = ()
    if spec.readings and spec.trajectory_csv is None:
        from vsaopt.studies.reading_map import reading_map

        rows = tuple(reading_map(spec.throw, spec.model, n=spec.grid_points, workers=workers))
    return dataclasses.replace(result, spec=spec, readings=rows)


def _has_paper_designs(spec: BaselineSpec) -> bool:
    """The paper's throw with both of its designs: the paper's own tables apply."""
    return all(d in spec.designs for d in PAPER_DESIGNS)


def convention_table(result: BaselineResult) -> list[dict]:
    """The paper's two energies under every step-work convention and serial drive form (same
    throw); empty when the run does not evaluate both of the paper's designs."""
    rows = []
    if not _has_paper_designs(result.spec):
        return rows
    for conv in STEP_CONVENTIONS:
        for drive in ("output", "input"):
            m = dataclasses.replace(
                result.spec.model, tuning_work_convention=conv, serial_drive=drive
            )
            e = {
                d: evaluate(
                    d, result.trajectory, result.profile, m, n=result.spec.grid_points
                ).totals["energy_J"]
                for d in PAPER_DESIGNS
            }
            rows.append(
                {
                    "tuning_work_convention": conv,
                    "serial_drive": drive,
                    "antagonistic_J": e["antagonistic"],
                    "serial_J": e["serial"],
                }
            )
    return rows


def sensitivity_table(result: BaselineResult, *, rel_step: float = 0.1) -> list[dict]:
    """The paper's two energies when one reconstruction parameter moves, the others held;
    empty for a CSV trajectory or a run without both of the paper's designs."""
    spec = result.spec
    if spec.trajectory_csv is not None or not _has_paper_designs(spec):
        return []
    base = dataclasses.replace(spec.throw, release_speed=result.release_speed)
    cases = [
        ("release_speed_rad_per_s", base.release_speed * f) for f in (1 - rel_step, 1 + rel_step)
    ]
    cases += [("t_torque_min_s", base.t_torque_min + d) for d in (-0.002, 0.002)]
    cases += [("t_peak_s", base.t_peak + d) for d in (-0.002, 0.002)]
    rows = []
    for name, value in cases:
        key = {
            "release_speed_rad_per_s": "release_speed",
            "t_torque_min_s": "t_torque_min",
            "t_peak_s": "t_peak",
        }[name]
        throw = dataclasses.replace(base, **{key: value})
        e = {d: _throw_energy(d, throw, spec.model, spec.grid_points) for d in PAPER_DESIGNS}
        rows.append(
            {
                "parameter": name,
                "value": value,
                "antagonistic_J": e["antagonistic"],
                "serial_J": e["serial"],
            }
        )
    return rows
