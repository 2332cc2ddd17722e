"""The JSON documents of the result objects, computed from their fields (the baseline's
and the studies'): what `vsaopt solve --json` prints and what the reports write as JSON.
No file is written here (vsaopt.reports does)."""

from __future__ import annotations

import dataclasses
import platform

import numpy as np

from vsaopt.closed_form.validity import full_fields, on_paper_springs
from vsaopt.core.jsonable import clean
from vsaopt.core.params import TABLE_I_STIFFNESS, TABLE_III_ENERGY
from vsaopt.core.version import version
from vsaopt.physics.designs import get_design
from vsaopt.studies.baseline import BaselineResult


def stiffness_phases(result: BaselineResult) -> list[dict]:
    """One row per identified phase, with the fitted window and Table I for comparison."""
    prof = result.profile
    rows = []
    for i, ph in enumerate(result.identification.phases):
        rows.append(
            {
                "phase": ph.phase,
                "t_start_s": prof.times[i],
                "t_end_s": prof.times[i + 1],
                "stiffness_Nm_per_rad": ph.stiffness,
                "paper_Nm_per_rad": TABLE_I_STIFFNESS[i],
                "fit_t_start_s": ph.t_start,
                "fit_t_end_s": ph.t_end,
                "signed_slope_Nm_per_rad": ph.signed_slope,
                "fit_r_squared": ph.r_squared,
            }
        )
    return rows


def selected(result: BaselineResult) -> bool:
    """Whether the run's reading is the one its reading map's rule selects (so its energies
    reproduce Table III by selection, not as predictions)."""
    from vsaopt.studies.readings import reading_of, select_reading

    if not result.readings:
        return False
    best = select_reading(list(result.readings))
    if best is None:
        return False
    own = reading_of(result.spec.model, result.spec.throw).as_dict()
    return all(best[k] == v for k, v in own.items())


def fixed_stiffness(design: str, model) -> float | None:
    """The design's own fixed stiffness [Nm/rad] (sea), or None."""
    own = getattr(get_design(design), "stiffness", None)
    return None if own is None else float(own(model))


def design_document(result: BaselineResult) -> dict:
    """Per-design figures for the JSON's ``designs`` entry."""
    out = {}
    for design, ev in result.evaluations.items():
        t = dict(ev.totals)
        d = {
            "energy_J": t.pop("energy_J"),
            "link_work_J": t.pop("link_work_J"),
            "paper_energy_J": TABLE_III_ENERGY.get(design),
        }
        fixed = fixed_stiffness(design, result.spec.model)
        if fixed is not None:
            d["stiffness_Nm_per_rad"] = fixed
        if "tuning_work_J" in t:
            d["tuning_work_J"] = t.pop("tuning_work_J")
        d |= t
        d["stored_end_J"] = ev.totals["stored_energy_end_J"]
        d["spring_range"] = ev.spring_range
        # issue 13: the whole realizability on the paper's springs (range, force, stress)
        # (None for a design without springs: rigid, or sea's torsional spring)
        rz = on_paper_springs(ev, result.spec.model)
        d["realizability_paper_springs"] = full_fields(rz) if rz is not None else None
        d["spring_range_violated"] = any(
            v > 0
            for k, v in ev.spring_range.items()
            if k.endswith("fraction_negative_force")
            or k.endswith("fraction_outside_compression_range")
        )
        out[design] = d
    return out


def settings_document(result: BaselineResult) -> dict:
    """The model, body, actuator, grid, trajectory and calibration of a run, and versions."""
    spec = result.spec
    m = spec.model
    return {
        "law": dataclasses.asdict(m.law),
        "body": dataclasses.asdict(m.body)
        | {
            "j_forearm": m.body.j_forearm,
            "j_hand": m.body.j_hand,
            "j_ball": m.body.j_ball,
            "j_before": m.body.j_before,
            "j_after": m.body.j_after,
        },
        "actuator": dataclasses.asdict(m.actuator),
        "serial_drive": m.serial_drive,
        "grid_points": spec.grid_points,
        "trajectory_source": result.trajectory.source,
        "trajectory_parameters": result.trajectory.parameters,
        "calibration": {
            "calibrated_scalar": "throw.release_speed" if result.calibrated else None,
            "design": spec.calibrate if result.calibrated else None,
            "target_energy_J": spec.calibration_target_J if result.calibrated else None,
            "quantity": spec.calibration_quantity if result.calibrated else None,
            "release_speed_rad_per_s": result.release_speed,
        },
        "versions": {
            "vsaopt": version(),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
    }


def baseline_document(
    result: BaselineResult,
    problem: str,
    *,
    conventions: list[dict],
    sensitivity: list[dict],
    extra: dict | None = None,
) -> dict:
    """The whole JSON document of a baseline run; ``conventions`` and ``sensitivity`` are
    the rows of vsaopt.studies.baseline.convention_table / sensitivity_table (computed by the
    solve step)."""
    from vsaopt.studies.readings import reading_of

    spec = result.spec
    doc = {
        "problem": problem,
        "tuning_work_convention": spec.model.tuning_work_convention,
        "reading": reading_of(spec.model, spec.throw).as_dict(),
        "calibrated": (
            {"release_speed_rad_per_s": result.release_speed} if result.calibrated else {}
        ),
        "stiffness_phases": [
            {k: r[k] for k in ("phase", "t_start_s", "t_end_s", "stiffness_Nm_per_rad")}
            | {"paper_Nm_per_rad": r["paper_Nm_per_rad"]}
            for r in stiffness_phases(result)
        ],
        "designs": design_document(result),
        "events_s": result.identification.events,
        "trajectory_events_s": result.trajectory.events,
        "release_speed_rad_per_s": result.release_speed,
        "settings": settings_document(result),
    }
    doc["conventions"] = list(conventions)
    doc["sensitivity"] = list(sensitivity)
    if result.readings and all(d in result.evaluations for d in ("antagonistic", "serial")):
        from vsaopt.studies.readings import reading_metrics, selection, statements

        rows = list(result.readings)
        doc["reading"]["selection"] = selection(rows) | {"selected": selected(result)}
        throw = dataclasses.replace(spec.throw, release_speed=result.release_speed)
        doc["statements"] = statements(
            reading_metrics(result.evaluations, result.trajectory), throw, rows
        )
    if sensitivity:
        ant = [r["antagonistic_J"] for r in sensitivity]
        doc["reading"]["antagonistic_sensitivity_J"] = {
            "min": min(ant),
            "max": max(ant),
            "parameters": sorted({r["parameter"] for r in sensitivity}),
        }
    return clean(doc | (extra or {}))
