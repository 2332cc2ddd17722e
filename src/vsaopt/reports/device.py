"""results/device-limited-throw: the device-limited throw's files and summary.

device-limited-throw.json (the run's document), results.md/.csv/.tex (one row per case),
histories_<design>_<objective>[@target].csv (the re-evaluation grid: t_s, theta, omega and
per drive d one unit's voltage_V_d, current_A_d, motor_speed_rad_per_s_d; each row's
``histories_resimulation`` in the JSON re-simulates from that file alone), README.md
(the findings, computed from the numbers by vsaopt.studies.device_findings) and the
figures frontier.png/.pdf and fastest_throws.png/.pdf.
"""

from __future__ import annotations

from pathlib import Path

from vsaopt.reports.common import (
    ONE_COLUMN,
    TWO_COLUMNS,
    legend_below,
    new_figure,
    save_figure,
    strip_timings,
    styled,
    to_json,
    write_atomically,
)
from vsaopt.reports.figures import color_of
from vsaopt.reports.histories import file_name, history_rows
from vsaopt.reports.tables import to_csv, to_markdown, write_tables
from vsaopt.results import DeviceRun, device_key

#: The table's columns (flat keys of a row).
COLUMNS = (
    "design",
    "objective",
    "target_release_speed_rad_per_s",
    "release_speed_rad_per_s",
    "electrical_energy_J",
    "reevaluated_energy_J",
    "mechanical_positive_work_J",
    "copper_loss_J",
    "units",
    "gear_ratio",
    "motor_mass_kg",
    "spring_mass_kg",
    "min_motor_margin",
    "spring_margin",
    "realizable",
    "resim_holds",
    "resim_speed_error_rel",
    "resim_energy_error_rel",
    "resim_smoothing_residual_speed_rel",
    "resim_smoothing_residual_energy_rel",
    "nodes",
    "peak_joint_torque_Nm",
    "spread",
    "starts",
    "starts_converged",
    "starts_best",
    "starts_median",
    "starts_worst",
    "solves",
    "status",
)
#: What `vsaopt solve` prints by default (the others with --all-columns).
TERMINAL = (
    "design",
    "objective",
    "target_release_speed_rad_per_s",
    "release_speed_rad_per_s",
    "electrical_energy_J",
    "units",
    "realizable",
    "resim_holds",
    "spread",
    "starts_converged",
    "starts_best",
    "starts_median",
    "starts_worst",
)


def flat(row: dict) -> dict:
    """A row for the tables: counts and ratios as d:n text, the rest as is."""
    m = row.get("motor", {})
    units = " ".join(f"{d}:{n}" for d, n in m.get("count_per_drive", {}).items())
    ratios = " ".join(f"{d}:{g:.3g}" for d, g in m.get("gear_ratio", {}).items())
    out = {k: row.get(k) for k in COLUMNS if k not in ("units", "gear_ratio", "nodes")}
    nodes = "+".join(str(n) for n in row.get("nodes") or [])
    return out | {"units": units, "gear_ratio": ratios, "nodes": nodes}


def table_rows(run: DeviceRun) -> list[dict]:
    return [{k: flat(r)[k] for k in COLUMNS} for r in run.rows]


def summary_text(run: DeviceRun) -> str:
    """The printed table of `vsaopt solve device-limited-throw`."""
    from vsaopt.reports import terminal

    b = run.meta["budget"]
    head = (
        f"problem: {run.problem}\n"
        f"budget per design: {b['motor_mass_kg']:g} kg of motors + gearheads "
        f"({run.meta['units_within_budget']} units), {b['spring_mass_kg']:g} kg of springs; "
        f"regeneration {run.meta['regen_efficiency']:g}"
    )
    body = terminal.table(table_rows(run), TERMINAL)
    notes = "\n".join(f"- {f['statement']}" for f in run.findings)
    return head + "\n\n" + body + "\n" + notes + "\n"


@styled
def frontier_figure(run: DeviceRun, *, fig=None):
    """Least electrical energy against the release speed, one line per design, with each
    design's largest speed marked."""
    fig, ax = new_figure(figsize=(ONE_COLUMN, 2.6))
    fastest = {r["design"]: r for r in run.rows if r["objective"] == "max_speed" and r["success"]}
    for d, pts in run.frontier.items():
        if not pts:
            continue
        c = color_of(d)
        x, y = zip(*sorted(pts), strict=True)
        ax.plot(x, y, "o-", color=c, label=d, ms=3)
        if d in fastest:
            ax.axvline(fastest[d]["release_speed_rad_per_s"], color=c, lw=0.6, ls=":")
    ax.set_xlabel("release speed [rad/s]")
    ax.set_ylabel("electrical energy [J]")
    legend_below(fig, ax, ncol=4)
    ax.set_title("Least electrical energy (dotted: fastest)")
    return fig


@styled
def fastest_figure(run: DeviceRun, *, fig=None):
    """The fastest throw of each design: joint speed, and the first drive's motor voltage."""
    fig, (a, b) = new_figure(1, 2, figsize=(TWO_COLUMNS, 2.5))
    for r, h in zip(run.rows, run.fine, strict=True):
        if r["objective"] != "max_speed" or h is None:
            continue
        c = color_of(r["design"])
        a.plot(h["t_s"], h["omega_rad_per_s"], color=c, label=r["design"])
        d = r["drives"][-1]
        b.plot(h["t_s"], h[f"voltage_V_{d}"], color=c, label=r["design"])
    a.set_xlabel("time [s]")
    a.set_ylabel("joint speed [rad/s]")
    b.set_xlabel("time [s]")
    b.set_ylabel("motor voltage, last drive [V]")
    legend_below(fig, a, ncol=4)
    a.set_title("Fastest throw of each design")
    b.set_title("One unit's voltage (q2 / output drive)")
    return fig


def _readme(run: DeviceRun, figures: list[str], table: str) -> str:
    b = run.meta["budget"]
    about = run.meta["motor_catalogue_entry"]
    lines = [
        "# Device-limited throw: each design's best device under one budget",
        "",
        "Generated by `vsaopt solve device-limited-throw`; numbers in results.md / results.csv /"
        " device-limited-throw.json, time histories in histories_*.csv.",
        "",
        f"Budget per design: {b['motor_mass_kg']:g} kg of motors and gearheads "
        f"({run.meta['units_within_budget']} units of {about['motor_name']} with "
        f"{about['gearhead_name']}), {b['spring_mass_kg']:g} kg of springs; "
        f"regeneration efficiency {run.meta['regen_efficiency']:g}. The motion is free: the "
        "paper's forearm and ball from rest, the ball released at a free time, the forearm "
        "stopped inside the joint range; motors, gearheads and springs inside the OCP "
        "(docs/model.md, 'Device-limited throw').",
        "",
        "## Findings (computed from the rows)",
        "",
    ]
    lines += [f"- {f['statement']}" for f in run.findings]
    lines += [
        "",
        "## Results",
        "",
        "`min_motor_margin` is the smallest share of a motor limit (voltage, current, motor "
        "speed, gearhead torque) left free on a grid 8 times finer than the OCP's nodes "
        "(negative: violated); `spring_margin` the same for the springs' allowed "
        "compressions; `spread` the range of the objective over the chosen device's `starts` "
        "(local optima, on the screening mesh and smoothing); `starts_*` those starts (0 the "
        "nominal guess, the others drawn from a seeded generator): how many converged and "
        "the best, median and worst objective value (release speed or energy) among them; "
        "`solves` every Ipopt solve of "
        "the row (relaxed, integer candidates, starts, continuation, refinement). "
        "`resim_*`: the optimum's currents, piecewise linear as the transcription applies "
        "them, integrated forward through the model (scipy Radau) with exact signs: the "
        "relative errors of the release speed and the energy against the optimum's, the "
        "smoothing's residual (exact against the OCP's smoothed signs), and whether all hold "
        "(1 % speed, 2 % energy, 1 % residual); `nodes` the mesh of the reported solution. "
        "Each row's `histories_resimulation` in device-limited-throw.json is the same "
        "check made from the written files alone (its histories CSV's currents and initial "
        "state, the document's design; vsaopt.studies.device_replay).",
        "",
        table,
    ]
    for f in figures:
        lines += [f"![{f}]({f})", ""]
    return "\n".join(lines).rstrip() + "\n"


#: What a row's ``histories_resimulation`` keeps of vsaopt.studies.device_replay.replay.
REPLAY_KEYS = ("holds", "speed_error_rel", "energy_error_rel", "signs")


def histories_check(row: dict, doc: dict, out: Path) -> dict:
    """The row re-simulated from its written histories CSV and the document alone
    (vsaopt.studies.device_replay): whether it reaches the row's release speed within 1 %
    and energy within 2 %, its errors and the signs used."""
    from vsaopt.studies.device_replay import replay_row

    try:
        got = replay_row(row, doc, out)
    except (ArithmeticError, LookupError, ValueError) as exc:  # said, never hidden
        return dict.fromkeys(REPLAY_KEYS) | {"holds": False, "error": f"{exc!r}"}
    return {k: got.get(k) for k in REPLAY_KEYS}


def write_device(run: DeviceRun, out: Path, *, figures: bool = True) -> None:
    """Everything of a device-limited run into out (atomically)."""

    def writer(tmp: Path) -> None:
        rows = table_rows(run)
        write_tables(tmp, "results", rows)
        dashed = [{k: ("-" if v is None else v) for k, v in r.items()} for r in rows]
        (tmp / "results.md").write_text(to_markdown(dashed, digits=5))
        doc = dict(run.document)
        doc["results"] = [
            dict(r) | {"histories_csv": file_name(device_key(r))} for r in doc["results"]
        ]
        for key, cols in run.histories.items():
            (tmp / file_name(key)).write_text(to_csv(history_rows(cols)))
        for r in doc["results"]:  # each row re-simulated from its written files alone
            if (tmp / r["histories_csv"]).is_file():
                r["histories_resimulation"] = histories_check(r, doc, tmp)
        figs = []
        if figures:
            figs += save_figure(frontier_figure(run), tmp, "frontier")[:1]
            figs += save_figure(fastest_figure(run), tmp, "fastest_throws")[:1]
        doc["figures"] = [f for f in figs if f.endswith(".png")]
        (tmp / "device-limited-throw.json").write_text(to_json(strip_timings(doc)))
        table = (tmp / "results.md").read_text()
        (tmp / "README.md").write_text(_readme(run, doc["figures"], table))

    write_atomically(Path(out), writer)
