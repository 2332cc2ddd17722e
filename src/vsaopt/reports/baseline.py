"""The baseline's machine-readable document, its tables, files and printed summary.

The JSON keys are a contract read by other tools: ``problem``, ``tuning_work_convention``,
``stiffness_phases`` (phase, t_start_s, t_end_s, stiffness_Nm_per_rad) and ``designs``
(antagonistic/serial with energy_J, link_work_J, tuning_work_J, ...). Keep them stable.
Nothing here evaluates the physics: the convention and sensitivity rows come in computed.
"""

from __future__ import annotations

from pathlib import Path

from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.reports.common import to_json, write_atomically
from vsaopt.reports.tables import to_csv, write_tables
from vsaopt.results import BaselineRun
from vsaopt.results.documents import (  # noqa: F401 (re-exported for the writers' callers)
    baseline_document,
    design_document,
    fixed_stiffness,
    selected,
    settings_document,
    stiffness_phases,
)
from vsaopt.studies.baseline import BaselineResult

#: Figures this process leaves to the helper that renders them ahead (SharedMap.results):
#: its own first figure would cost matplotlib's import too (~0.6 s on this machine, about
#: one and a half figures' rendering), so it joins in only while more than two are queued.
LEFT_TO_HELPER = 2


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

            ahead = None
            if run.figures is not None:
                from vsaopt.reports.common import preload_matplotlib

                done = run.figures.results(preload_matplotlib, leave=LEFT_TO_HELPER)
                ahead = [f for files in done for f in files]
            write_baseline_figures(result, tmp, rendered=ahead)
        elif run.figures is not None:
            run.figures.cancel()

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
