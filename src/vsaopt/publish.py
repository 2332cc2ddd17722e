"""`vsaopt publish`: regenerate every table and figure of results/ from problems/.

Also rewrites the generated block of the top-level README (between the markers
``<!-- BEGIN generated -->`` and ``<!-- END generated -->``) so that every number shown
there comes from this command.
"""

from __future__ import annotations

import importlib.util
import platform
from pathlib import Path

import numpy as np

from vsaopt import __version__
from vsaopt.problem import load_problem
from vsaopt.runner import solve_problem
from vsaopt.tables import to_markdown

BEGIN, END = "<!-- BEGIN generated -->", "<!-- END generated -->"


def _baseline_block(doc: dict) -> str:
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


def _readings_block(results: Path) -> str:
    """The reading map's reproducing rows (results/paper-baseline/readings.csv)."""
    path = results / "paper-baseline" / "readings.csv"
    if not path.is_file():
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
    rows = _csv_table(path, cols)
    one = [r for r in rows if r["fitted"] == "release_speed"]
    rep = [r for r in rows if r["reproduces"] == "True"]
    rep1 = [r for r in rep if r["fitted"] == "release_speed"]
    rest = [
        r
        for r in one
        if (r["antagonistic step"], r["serial step"], r["window end"]) == ("exact", "exact", "rest")
    ]
    from vsaopt.readings import STATEMENTS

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


def _exact_block(doc: dict) -> str:
    """Both designs under exact step work on the rest-to-rest window (paper-baseline-exact)."""
    cal = doc["settings"]["calibration"]
    rows = [
        {
            "design": d,
            "energy [J]": v["energy_J"],
            "paper [J]": v["paper_energy_J"],
            "link work [J]": v["link_work_J"],
            "stored at end [J]": v["stored_energy_end_J"],
            "final torque [Nm]": v["final_torque_Nm"],
        }
        for d, v in doc["designs"].items()
    ]
    diff = doc["designs"]["antagonistic"]["energy_J"] - doc["designs"]["serial"]["energy_J"]
    return "\n".join(
        [
            "",
            "The cleanest accounting (`paper-baseline-exact`): exact step work, the massless "
            "serial drive, a rest-to-rest window, release speed "
            f"{cal['release_speed_rad_per_s']:.3f} rad/s; W_ant - W_ser = {diff:.3f} J, the "
            "end stiffnesses' D(k0, kf) alone (vsaopt.readings):",
            "",
            to_markdown(rows),
        ]
    )


def _alt_block(doc: dict) -> str:
    """Both designs under the alternative calibration (serial link work = 19 J)."""
    cal = doc["settings"]["calibration"]
    rows = [
        {
            "design": d,
            "energy [J]": v["energy_J"],
            "paper [J]": v["paper_energy_J"],
            "link work [J]": v["link_work_J"],
            "stored at end [J]": v["stored_energy_end_J"],
        }
        for d, v in doc["designs"].items()
    ]
    return "\n".join(
        [
            "",
            f"Alternative reading (`paper-baseline-link-work`): the serial *link work* W_out is "
            f"matched to {cal['target_energy_J']:g} J, release speed "
            f"{cal['release_speed_rad_per_s']:.3f} rad/s; both energies are then predictions:",
            "",
            to_markdown(rows),
        ]
    )


def _csv_table(path: Path, columns: dict[str, str]) -> list[dict]:
    """Rows of a CSV file with renamed columns (shown name -> CSV column); numbers as floats."""
    import csv

    def value(v: str):
        try:
            return float(v)
        except ValueError:
            return v

    with path.open(newline="") as fh:
        return [{k: value(r[c]) for k, c in columns.items()} for r in csv.DictReader(fh)]


def _json_table(path: Path, columns: dict[str, str]) -> list[dict]:
    """Rows of a results.json's ``results`` list with renamed columns (shown name -> key);
    a missing or null value shows as '-'."""
    import json

    rows = json.loads(path.read_text())["results"]
    return [{k: "-" if r.get(c) is None else r[c] for k, c in columns.items()} for r in rows]


def _block(caption: str, rows: list[dict]) -> list[str]:
    """A captioned Markdown table for the README block."""
    return ["", caption, "", to_markdown(rows)]


#: README tables read back from results/: (file, caption, shown name -> column).
_TABLES = (
    (
        "spring/energies.csv",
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
        "optimal-stiffness/results.json",
        "Optimal stiffness, throw imposed "
        "([results/optimal-stiffness/](results/optimal-stiffness/README.md)):",
        {
            "design": "design",
            "serial drive": "serial_drive",
            "objective": "objective",
            "Table I [J]": "baseline_energy_J",
            "optimal [J]": "optimal_energy_J",
            "saving [%]": "saving_pct",
            "re-evaluated [J]": "reevaluated_energy_J",
            "status": "status",
            "iterations": "iterations",
            "intervals": "n_intervals",
        },
    ),
    (
        "free-throw/results.json",
        "Free throw, motion and stiffness optimised together "
        "([results/free-throw/](results/free-throw/README.md)):",
        {
            "design": "design",
            "objective": "objective",
            "tracked optimum [J]": "tracked_energy_J",
            "free throw [J]": "free_energy_J",
            "saving, OCP energies [%]": "saving_vs_tracked_pct",
            "re-evaluated [J]": "reevaluated_energy_J",
            "saving, re-evaluated [%]": "saving_reevaluated_pct",
            "status": "status",
            "intervals": "n_intervals",
        },
    ),
    (
        "sweeps/sweep-throughput/throughput.csv",
        "Sweep throughput, 50 optimal-stiffness points (measured by "
        "`vsaopt sweep sweep-throughput --measure-throughput`):",
        {
            "workers": "workers",
            "warm start": "warm_start",
            "points/s": "points_per_s",
            "speed-up": "speedup_vs_1_worker_cold",
            "Ipopt iterations / point": "iterations_per_point",
            "iterations vs cold": "iterations_vs_cold",
        },
    ),
)


def _extra_blocks(results: Path) -> str:
    """Spring-law comparison, optimal stiffness, free throw, throughput and sweep findings,
    read back from the files just written."""
    parts = []
    for name, caption, columns in _TABLES:
        path = results / name
        if path.is_file():
            read = _json_table if path.suffix == ".json" else _csv_table
            parts += _block(caption, read(path, columns))
    for f in sorted((results / "sweeps").glob("*/finding.md")):
        text = f.read_text().split("\n", 2)
        title = text[0].lstrip("# ").strip()
        parts += [
            "",
            f"**{title}** ([{f.parent.name}](results/sweeps/{f.parent.name}/)):",
            "",
            text[2].strip() if len(text) > 2 else "",
        ]
    return "\n".join(parts)


def _replace_block(readme: Path, block: str) -> None:
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        return
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(f"{head}{BEGIN}\n{block}\n{END}{tail}")


def _schema_block(path: Path) -> None:
    from vsaopt.problem import schema_markdown

    begin, end = "<!-- BEGIN schema", "<!-- END schema -->"
    text = path.read_text()
    if begin not in text or end not in text:
        return
    head, rest = text.split(begin, 1)
    marker, _ = rest.split("\n", 1)
    _, tail = rest.split(end, 1)
    path.write_text(f"{head}{begin}{marker}\n{schema_markdown()}{end}{tail}")


def _casadi_version() -> str:
    import casadi

    return casadi.__version__


def _sweeps(root: Path, *, heavy: bool = True) -> list[tuple[str, str]]:
    """Run every sweep file of problems/ into results/sweeps/NAME with its report."""
    import tomllib

    from vsaopt.problem import list_problems, problems_dir
    from vsaopt.sweep_report import write_report
    from vsaopt.sweeps import load_sweep, run_sweep, write_sweep_tables

    done = []
    for name in list_problems():
        raw = tomllib.loads((problems_dir() / f"{name}.toml").read_text())
        if raw.get("kind") != "sweep":
            continue
        base = raw.get("sweep", {}).get("problem", "")
        if not heavy and base not in ("paper-baseline", "paper-baseline-exact"):
            continue
        sw = load_sweep(name)
        out = root / "results" / "sweeps" / sw.name
        rows = run_sweep(sw, out, workers=2, progress=False)
        write_sweep_tables(rows, out)
        if sw.report:
            write_report(rows, sw.report, out)
        done.append((sw.name, raw.get("description", "")))
    return done


def publish(root: Path, *, figures: bool = True, heavy: bool = True) -> list[str]:
    """Solve every problem of root/problems into root/results; returns the written dirs."""
    import os

    root = Path(root).resolve()
    old = os.environ.get("VSAOPT_PROBLEMS")
    if (root / "problems").is_dir():
        os.environ["VSAOPT_PROBLEMS"] = str(root / "problems")
    try:
        return _publish(root, figures=figures, heavy=heavy)
    finally:
        if old is None:
            os.environ.pop("VSAOPT_PROBLEMS", None)
        else:
            os.environ["VSAOPT_PROBLEMS"] = old


#: Problems solved by `vsaopt publish`, in order: (name, what the directory holds, heavy).
#: Heavy ones (OCPs) are skipped by publish(..., heavy=False), used by the determinism test.
PUBLISHED = (
    (
        "paper-baseline",
        "Table III reproduced: energy.*, stiffness.*, conventions.*, readings.* (the reading "
        "map), sensitivity.*, baseline.json, trajectory.csv, Figs. 7, 8, 11, 12, 13 analogues, "
        "spring compressions",
        False,
    ),
    (
        "paper-baseline-exact",
        "Table III under exact step work on a rest-to-rest window (the cleanest accounting)",
        False,
    ),
    (
        "paper-baseline-link-work",
        "Table III under the alternative reading W_out = 19 J (serial link work calibrated)",
        False,
    ),
    (
        "optimal-stiffness",
        "optimal stiffness per design x objective, baseline-OCP agreement "
        "(baseline_ocp.*), mesh convergence (convergence.*), figures",
        True,
    ),
    ("optimal-stiffness-losses", "optimal stiffness with motor losses, electrical objective", True),
    (
        "free-throw",
        "motion and stiffness optimised together vs the tracked optimum, re-evaluated "
        "independently, on three meshes",
        True,
    ),
)


def _publish(root: Path, *, figures: bool, heavy: bool = True) -> list[str]:
    if (root / "problems" / "README.md").is_file():
        _schema_block(root / "problems" / "README.md")
    results = root / "results"
    written = []
    index = [
        "# Results",
        "",
        "Every file here is written by `vsaopt publish` (run from the "
        "repository root); do not edit by hand, except results/benchmarks/, written by "
        "`python tests/benchmarks/bench_ocp.py --out results/benchmarks` (timings), and "
        "results/sweeps/sweep-throughput/throughput.*, written by "
        "`vsaopt sweep sweep-throughput --measure-throughput`.",
        "",
        f"vsaopt {__version__}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"casadi {_casadi_version()} (Ipopt, MUMPS). Solver settings of each run are in its "
        "JSON (`settings`, `meta` or `ipopt`).",
        "",
        "| directory | made by | content |",
        "|---|---|---|",
    ]
    docs = {}
    for name, what, is_heavy in PUBLISHED:
        if is_heavy and not heavy:
            continue
        docs[name], _ = solve_problem(load_problem(name), results / name, figures=figures)
        written.append(name)
        index.append(f"| {name}/ | `vsaopt solve {name}` | {what} |")
    doc, alt = docs["paper-baseline"], docs["paper-baseline-link-work"]
    exact = docs["paper-baseline-exact"]
    if importlib.util.find_spec("vsaopt.spring_report") is not None:
        from vsaopt.spring_report import write_spring_report

        write_spring_report(results / "spring")
        written.append("spring")
        index.append(
            "| spring/ | `vsaopt publish` (vsaopt.spring_report) | conical spring "
            "model, Figs. 9-10 analogues, regression, consistent law |"
        )
    for name, sw_text in _sweeps(root, heavy=heavy):
        written.append(f"sweeps/{name}")
        index.append(f"| sweeps/{name}/ | `vsaopt sweep {name}` | {sw_text} |")
    (results / "README.md").write_text("\n".join(index) + "\n")
    readme = root / "README.md"
    if readme.is_file():
        _replace_block(
            readme,
            _baseline_block(doc)
            + _readings_block(results)
            + _exact_block(exact)
            + _alt_block(alt)
            + _extra_blocks(results),
        )
    return written
