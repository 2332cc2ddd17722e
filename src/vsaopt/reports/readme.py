"""The generated blocks of the top-level README (between ``<!-- BEGIN generated -->`` and
``<!-- END generated -->``) and of problems/README.md (the schema), from the results in
hand: every number shown there comes from `vsaopt publish`."""

from __future__ import annotations

import csv
from pathlib import Path

from vsaopt.reports.tables import to_markdown

BEGIN, END = "<!-- BEGIN generated -->", "<!-- END generated -->"


def baseline_block(doc: dict) -> str:
    """Table III, the phases, the events and the conventions of paper-baseline."""
    rows = []
    for design, d in doc["designs"].items():
        rel = (d["energy_J"] - d["paper_energy_J"]) / d["paper_energy_J"]
        rows.append(
            {
                "design": design,
                "energy [J]": d["energy_J"],
                "paper [J]": d["paper_energy_J"],
                "difference": f"{100 * rel:+.1f} %",
                "link work [J]": d["link_work_J"],
                "stored at end [J]": d["stored_energy_end_J"],
            }
        )
    cal = doc["settings"]["calibration"]
    phases = [
        {
            "phase": p["phase"],
            "from [s]": p["t_start_s"],
            "to [s]": p["t_end_s"],
            "identified [Nm/rad]": p["stiffness_Nm_per_rad"],
            "Table I": p["paper_Nm_per_rad"],
        }
        for p in doc["stiffness_phases"]
    ]
    conv = [
        {
            "convention": r["tuning_work_convention"],
            "serial drive": r["serial_drive"],
            "antagonistic [J]": r["antagonistic_J"],
            "serial [J]": r["serial_J"],
        }
        for r in doc.get("conventions", [])
    ]
    ev = doc["events_s"]
    rd = doc["reading"]
    lines = [
        f"Reading: step work `{rd['antagonistic_convention']}` (antagonistic) and "
        f"`{rd['serial_convention']}` (serial), serial drive `{rd['serial_drive']}`, window "
        f"end `{rd['window_end']}`. "
        f"Calibrated scalar: `throw.release_speed` = {cal['release_speed_rad_per_s']:.3f} rad/s, "
        f"so that the {cal['design']} design's `{cal['quantity']}` is "
        f"{cal['target_energy_J']:g} J. "
        f"Step-work convention: `{doc['tuning_work_convention']}`.",
        "",
        to_markdown(phases),
        f"Identified events: push start {ev['push_start']:.4f} s, torque peak "
        f"{ev['torque_peak']:.4f} s, power turns negative {ev['torque_zero']:.4f} s, release "
        f"{ev['release']:.4f} s.",
        "",
        to_markdown(rows),
        "The same throw under every step-work convention and serial drive form:",
        "",
        to_markdown(conv),
    ]
    return "\n".join(lines)


def readings_block(rows: list[dict]) -> str:
    """The reading map's reproducing rows (the rows of results/paper-baseline/readings.csv)."""
    if not rows:
        return ""
    cols = {
        "antagonistic step": "antagonistic_convention",
        "serial step": "serial_convention",
        "serial drive": "serial_drive",
        "window end": "window_end",
        "fitted": "fitted",
        "antagonistic [J]": "antagonistic_J",
        "serial [J]": "serial_J",
        "final torque [Nm]": "final_torque_Nm",
        "stored difference at end [J]": "stored_difference_end_J",
        "reproduces": "reproduces_table_iii",
        "statements met": "statements_met",
    }
    rows = renamed(rows, cols)
    one = [r for r in rows if r["fitted"] == "release_speed"]
    rep = [r for r in rows if r["reproduces"]]
    rep1 = [r for r in rep if r["fitted"] == "release_speed"]
    rest = [
        r
        for r in one
        if (r["antagonistic step"], r["serial step"], r["window end"]) == ("exact", "exact", "rest")
    ]
    from vsaopt.studies.readings import STATEMENTS

    every = [r for r in rows if len(str(r["statements met"]).split(";")) == len(STATEMENTS)]
    return "\n".join(
        [
            "",
            f"Reading map (`results/paper-baseline/readings.md`): {len(rows)} readings, "
            f"{len(every)} meeting all {len(STATEMENTS)} statements of Section VII checked; "
            f"{len(rep1)} of the {len(one)} with one fitted scalar and "
            f"{len(rep) - len(rep1)} of the {len(rows) - len(one)} with two reproduce both "
            "Table III numbers within 5 %. The one-scalar ones, and exact step work on the "
            "rest-to-rest window:",
            "",
            to_markdown(rep1 + rest),
        ]
    )


def _design_rows(doc: dict, extra: dict[str, str] | None = None) -> list[dict]:
    """One row per design of a baseline document: energy, paper, link work, stored at the
    end, and ``extra`` (shown name -> document key)."""
    cols = {
        "energy [J]": "energy_J",
        "paper [J]": "paper_energy_J",
        "link work [J]": "link_work_J",
        "stored at end [J]": "stored_energy_end_J",
    } | (extra or {})
    return [
        {"design": d} | {name: v[key] for name, key in cols.items()}
        for d, v in doc["designs"].items()
    ]


def _table_iii_rows(rows: list[dict]) -> list[dict]:
    """The designs' rows of a composed Table III (vsaopt.paper.table_iii) as the block shows
    them: input work, the paper's, link work, stored at the end, and the role."""
    return [
        {
            "design": r["design"],
            "energy [J]": r["W_in_J"],
            "paper [J]": r["paper_J"],
            "link work [J]": r["W_out_J"],
            "stored at end [J]": r["stored_at_end_J"],
            "role": r["role"],
        }
        for r in rows
    ]


def exact_block(rows: list[dict], calibration: dict) -> str:
    """Both designs under exact step work on the rest-to-rest window (paper-baseline-exact,
    its case exact-output: the rows of its table_iii.csv, the calibration of its study)."""
    w = {r["design"]: r["W_in_J"] for r in rows}
    diff = w["antagonistic"] - w["serial"]
    return "\n".join(
        [
            "",
            "The cleanest accounting (`paper-baseline-exact`, case exact-output): exact step "
            "work, the output drive of eq. (24), a rest-to-rest window, release speed "
            f"{calibration['value']:.3f} rad/s (calibrated); W_ant - W_ser = {diff:.3f} J, the "
            "end stiffnesses' D(k0, kf) alone (vsaopt.studies.readings); its other cases are "
            "the paper's other step-work accountings at that speed and the exact one at 0.9 "
            "and 1.1 times it (table_iii.md):",
            "",
            to_markdown(_table_iii_rows(rows)),
        ]
    )


def alt_block(rows: list[dict], calibration: dict) -> str:
    """Both designs under the alternative calibration (serial link work = 19 J;
    paper-baseline-link-work's table_iii.csv and calibration)."""
    return "\n".join(
        [
            "",
            f"Alternative reading (`paper-baseline-link-work`): the serial *link work* W_out is "
            f"matched to {calibration['target']:g} J, release speed "
            f"{calibration['value']:.3f} rad/s; both energies are then computed "
            "under that reading:",
            "",
            to_markdown(_table_iii_rows(rows)),
        ]
    )


def renamed(rows: list[dict], columns: dict[str, str], missing: str | None = None) -> list[dict]:
    """rows with renamed columns (shown name -> row key); with ``missing``, a None or
    absent value shows as that text."""
    if missing is None:
        return [{k: r[c] for k, c in columns.items()} for r in rows]
    return [{k: missing if r.get(c) is None else r[c] for k, c in columns.items()} for r in rows]


def read_csv_rows(path: Path) -> list[dict]:
    """Rows of a CSV file, numbers as floats (a table written by another command)."""

    def value(v: str):
        try:
            return float(v)
        except ValueError:
            return v

    with path.open(newline="") as fh:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(fh)]


def _block(caption: str, rows: list[dict]) -> list[str]:
    """A captioned Markdown table for the README block."""
    return ["", caption, "", to_markdown(rows)]


#: README tables: (source, caption, shown name -> column); sources named by what
#: extra_blocks receives.
TABLES = (
    (
        "spring",
        "Paper's spring law vs the consistent law (dF/dx = k(x), "
        "[results/spring/](results/spring/README.md)), same throw:",
        {
            "spring law": "law",
            "design": "design",
            "energy [J]": "energy_J",
            "stored at end [J]": "stored_energy_end_J",
        },
    ),
    (
        "optimal-stiffness",
        "Optimal stiffness, throw imposed, on the paper's springs (Table II): `realizable` "
        "says whether the optimum's springs stay in range, pushing and within their stress "
        "([results/optimal-stiffness/](results/optimal-stiffness/README.md)):",
        {
            "design": "design",
            "serial drive": "serial_drive",
            "objective": "objective",
            "Table I [J]": "baseline_energy_J",
            "optimal [J]": "optimal_energy_J",
            "saving [%]": "saving_pct",
            "re-evaluated [J]": "reevaluated_energy_J",
            "realizable": "realizable",
            "status": "status",
            "iterations": "iterations",
            "intervals": "n_intervals",
        },
    ),
    (
        "free-throw",
        "Free throw, motion and stiffness optimised together, on the paper's springs "
        "(Table II; `realizable` as above) "
        "([results/free-throw/](results/free-throw/README.md)):",
        {
            "design": "design",
            "objective": "objective",
            "tracked optimum [J]": "tracked_energy_J",
            "free throw [J]": "free_energy_J",
            "saving, OCP energies [%]": "saving_vs_tracked_pct",
            "re-evaluated [J]": "reevaluated_energy_J",
            "saving, re-evaluated [%]": "saving_reevaluated_pct",
            "realizable": "realizable",
            "status": "status",
            "intervals": "n_intervals",
        },
    ),
    (
        "throughput",
        "Sweep throughput, 50 optimal-stiffness points (measured by "
        "`vsaopt sweep sweep-throughput --measure-throughput`):",
        {
            "workers": "workers",
            "warm start": "warm_start",
            "reused solvers": "reuse_solvers",
            "points/s": "points_per_s",
            "speed-up": "speedup_vs_1_worker_cold",
            "Ipopt iterations / point": "iterations_per_point",
            "iterations vs cold": "iterations_vs_cold",
        },
    ),
)


#: Sources whose missing values show as '-' (the OCP results, some None by design).
_DASHED = ("optimal-stiffness", "free-throw")


def extra_blocks(sources: dict[str, list[dict]], findings: list[tuple[str, str, str, str]]) -> str:
    """Spring-law comparison, optimal stiffness, free throw, throughput (``sources``: rows
    by TABLES' source name, absent ones skipped) and the sweeps' findings (name, title,
    text, directory under results/), in name order."""
    parts = []
    for source, caption, columns in TABLES:
        if sources.get(source):
            dash = "-" if source in _DASHED else None
            parts += _block(caption, renamed(sources[source], columns, dash))
    for name, title, text, where in sorted(findings):
        parts += ["", finding_block(name, title, text, where)]
    return "\n".join(parts)


def finding_block(name: str, title: str, text: str, where: str) -> str:
    """A sweep's finding as docs/results.md shows it: its title, a link to results/where."""
    return f"**{title.lstrip('# ').strip()}** ([{name}](results/{where}/)):\n\n{text.strip()}"


def realizable_block(doc: dict, findings: list[str]) -> str:
    """The realizable-designs table (both designs on sized springs) and its findings."""
    columns = {
        "design": "design",
        "serial drive": "serial_drive",
        "objective": "objective",
        "Table I [J]": "baseline_energy_J",
        "Table I realizable": "baseline_realizable",
        "optimal, re-evaluated [J]": "reevaluated_energy_J",
        "optimum realizable": "realizable",
        "springs per side": "springs_per_side",
        "spring mass [kg]": "spring_mass_kg",
        "pulley [mm]": "pulley_radius_mm",
    }
    rows = [
        r
        | {
            "springs_per_side": r["spring"]["springs_in_parallel"],
            "pulley_radius_mm": 1e3 * r["pulley_radius_m"],
        }
        for r in doc["results"]
    ]
    caption = (
        "Both designs on springs that carry the throw (sized banks of conical "
        f"{doc['sizing']['settings']['material']} springs; optimum with the springs' limits "
        "as path constraints; "
        "[results/realizable-designs/](results/realizable-designs/README.md)):"
    )
    parts = _block(caption, renamed(rows, columns, "-")) if rows else []
    return "\n".join(parts + [""] + [f"- {f}" for f in findings])


def motor_block(motors: dict, findings: list[str]) -> str:
    """The motor study's attempts (those with a converged start with their energies and
    spread) and its findings."""
    columns = {
        "design": "design",
        "units per drive": "count_per_drive",
        "motor mass [kg]": "motor_mass_kg",
        "starts": "starts",
        "converged": "converged",
        "status (best start)": "status",
        "spread [J]": "spread_J",
        "electrical, re-evaluated [J]": "reevaluated_energy_J",
        "with rotor inertia [J]": "energy_with_rotor_inertia_J",
    }
    caption = (
        "The sized designs driven by datasheet motors (electrical optimum, the motors' "
        "limits as path constraints; "
        "[results/motor-limited-designs/](results/motor-limited-designs/README.md)):"
    )
    parts = _block(caption, renamed(motors["attempts"], columns, "-"))
    return "\n".join(parts + [""] + [f"- {f}" for f in findings])


def replace_block(readme: Path, block: str, begin: str = BEGIN, end: str = END) -> bool:
    """Rewrite the block of readme between the markers ``begin`` and ``end`` (the generated
    block by default); False, and nothing written, without both markers."""
    text = readme.read_text()
    if begin not in text or end not in text:
        return False
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(f"{head}{begin}\n{block}\n{end}{tail}")
    return True


def schema_block(path: Path) -> None:
    """Rewrite the schema block of problems/README.md from vsaopt.config.problem."""
    from vsaopt.config.problem import schema_markdown

    begin, end = "<!-- BEGIN schema", "<!-- END schema -->"
    text = path.read_text()
    if begin not in text or end not in text:
        return
    head, rest = text.split(begin, 1)
    marker, _ = rest.split("\n", 1)
    _, tail = rest.split(end, 1)
    path.write_text(f"{head}{begin}{marker}\n{schema_markdown()}{end}{tail}")
