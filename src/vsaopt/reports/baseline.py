"""The baseline's machine-readable document, its tables, files and printed summary.

The JSON keys are a contract read by other tools: ``problem``, ``tuning_work_convention``,
``stiffness_phases`` (phase, t_start_s, t_end_s, stiffness_Nm_per_rad) and ``designs``
(antagonistic/serial with energy_J, link_work_J, tuning_work_J, ...). Keep them stable.
Nothing here evaluates the physics: the convention and sensitivity rows come in computed.
"""

from __future__ import annotations

import dataclasses
import platform
from pathlib import Path

import numpy as np

from vsaopt.closed_form.validity import full_fields, on_paper_springs
from vsaopt.core.params import TABLE_I_STIFFNESS, TABLE_III_ENERGY
from vsaopt.core.version import __version__
from vsaopt.physics.designs import get_design
from vsaopt.reports.common import clean, to_json, write_atomically
from vsaopt.reports.tables import to_csv, write_tables
from vsaopt.results import BaselineRun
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


def _role(result: BaselineResult, design: str, paper, calibrated: bool) -> str:
    """How a design's energy was obtained: calibrated, selected, predicted, or a reference."""
    if paper is None:
        return "reference (not in the paper)"
    if calibrated:
        q = result.spec.calibration_quantity
        return "calibrated" if q == "energy_J" else f"computed ({q} calibrated)"
    if selected(result):
        return "selected"
    return "prediction"


def energy_rows(result: BaselineResult, doc: dict | None = None) -> list[dict]:
    """Table III reproduced: energy per design next to the paper's value (and the OCP's)."""
    rows = []
    for design, ev in result.evaluations.items():
        e = ev.totals["energy_J"]
        paper = TABLE_III_ENERGY.get(design)
        calibrated = result.calibrated and result.spec.calibrate == design
        row = {
            "design": design,
            "energy_J": e,
            "paper_J": paper,
            "relative_difference": None if paper is None else (e - paper) / paper,
            "role": _role(result, design, paper, calibrated),
            "link_work_J": ev.totals["link_work_J"],
            "step_work_J": ev.totals["step_work_J"],
            "stored_energy_end_J": ev.totals["stored_energy_end_J"],
        }
        des = (doc or {}).get("designs", {}).get(design, {})
        for k in ("ocp_energy_J", "ocp_status", "ocp_iterations"):
            if k in des:
                row[k] = des[k]
        rows.append(row)
    return rows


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
            "vsaopt": __version__,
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


def write_baseline(run: BaselineRun, out_dir: Path, *, figures: bool = True) -> None:
    """Write tables (md/csv/tex), the JSON and the figures of a baseline run."""
    from vsaopt.physics.trajectory import write_csv

    result, doc = run.result, run.document
    conv_rows, sens_rows = doc.get("conventions", []), doc.get("sensitivity", [])

    def writer(tmp: Path) -> None:
        write_tables(tmp, "energy", energy_rows(result, doc))
        write_tables(tmp, "stiffness", stiffness_phases(result))
        write_tables(tmp, "conventions", conv_rows)
        if result.readings:
            from vsaopt.reports.readings import readings_markdown

            (tmp / "readings.csv").write_text(to_csv(list(result.readings)))
            (tmp / "readings.md").write_text(readings_markdown(result, doc))
        if sens_rows:
            write_tables(tmp, "sensitivity", sens_rows)
        (tmp / "baseline.json").write_text(to_json(doc))
        write_csv(result.trajectory, tmp / "trajectory.csv")
        if figures:
            from vsaopt.reports.figures import write_baseline_figures

            write_baseline_figures(result, tmp)

    write_atomically(out_dir, writer)


def summary_text(run: BaselineRun) -> str:
    """The printed summary of a baseline run: the reading, the calibration, the phases and
    the energies (lines of at most 120 characters by default), a one-line warning per
    design whose springs leave their valid range."""
    from vsaopt.reports import terminal

    result, doc = run.result, run.document
    r = doc["reading"]
    lines = [
        f"problem: {doc['problem']}   task: the paper's throw   release speed "
        f"{result.release_speed:.5g} rad/s",
        f"reading: step work {r['antagonistic_convention']} (antagonistic), "
        f"{r['serial_convention']} (serial); serial drive {r['serial_drive']}; window end "
        f"{r['window_end']}",
    ]
    if selected(result):
        sel = doc["reading"]["selection"]
        lines.append(
            f"selected: the one of {sel['reproducing']} reproducing readings (of "
            f"{sel['candidates']}) the map's rule picks; not a prediction (readings.md)"
        )
    if result.calibrated:
        lines.append(
            f"calibrated: the release speed, so that {result.spec.calibrate} "
            f"{result.spec.calibration_quantity} = {result.spec.calibration_target_J:g} J "
            f"(hold it: --set throw.release_speed={result.release_speed:.10g})"
        )
    lines.append("")
    lines.append(
        terminal.table(
            stiffness_phases(result),
            ["phase", "t_start_s", "t_end_s", "stiffness_Nm_per_rad", "paper_Nm_per_rad"],
            main=False,
        )
    )
    cols = ["design", "energy_J", "paper_J", "relative_difference", "role", "link_work_J"]
    cols += ["ocp_energy_J", "ocp_status"]
    lines.append(terminal.table(energy_rows(result, doc), cols))
    for design, d in doc["designs"].items():
        if d["spring_range_violated"]:
            lines.append(spring_warning(design, d["spring_range"]))
    return "\n".join(lines) + "\n"


def spring_warning(design: str, rng: dict) -> str:
    """One line: which springs leave their range, how far, what it means, where to read more."""
    neg = max((v for k, v in rng.items() if k.endswith("fraction_negative_force")), default=0.0)
    out = max(
        (v for k, v in rng.items() if k.endswith("fraction_outside_compression_range")),
        default=0.0,
    )
    lo = min((v for k, v in rng.items() if k.endswith("compression_min_mm")), default=0.0)
    hi = max((v for k, v in rng.items() if k.endswith("compression_max_mm")), default=0.0)
    return (
        f"warning: {design} springs out of range {100 * out:.0f} % of the time, pull "
        f"{100 * neg:.0f} % ({lo:.1f}..{hi:.1f} mm): not a device (spring_range)"
    )
