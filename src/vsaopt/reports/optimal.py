"""results/optimal-stiffness: the tables, figures, JSON and README of the optimal stiffness
(vsaopt.studies.optimal) and of its studies (vsaopt.studies.ocp_checks)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vsaopt.closed_form.validity import paper_spring
from vsaopt.physics.designs import get_design
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.reports import validity
from vsaopt.reports.common import (
    TWO_COLUMNS,
    is_timing,
    legend_below,
    new_figure,
    save_figure,
    strip_timings,
    styled,
    to_json,
    write_atomically,
    write_timings,
)
from vsaopt.reports.findings import optimal_notes
from vsaopt.reports.labels import label, objective
from vsaopt.reports.labels import name as name_of
from vsaopt.reports.labels import title as title_text
from vsaopt.reports.tables import fixed, to_csv, to_markdown
from vsaopt.results import OptimalRun
from vsaopt.studies.optimal import OptimalResult, linear_profile

TABLE_COLUMNS = [
    "design",
    "serial_drive",
    "objective",
    "baseline_closed_form_J",
    "baseline_energy_J",
    "optimal_energy_J",
    "saving_pct",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "status",
    "iterations",
    "k_start_Nm_per_rad",
    "k_end_Nm_per_rad",
    *validity.OPTIMAL_COLUMNS,  # realizability on the paper's springs, beside the energies
]
#: The printed summary of `vsaopt solve` (timings shown there, never written).
SUMMARY_COLUMNS = [
    "design",
    "serial_drive",
    "objective",
    "baseline_energy_J",
    "optimal_energy_J",
    "saving_pct",
    "reevaluated_energy_J",
    "status",
    "iterations",
    "solve_time_s",
    "realizable",  # on the paper's springs (vsaopt.closed_form.validity)
    "saving_on_paper_springs",
]


def _table_cell(col: str, v) -> str:
    text = validity.cell(col, v)
    if text is not None:
        return text
    if col == "reevaluation_rel_diff":
        return "-" if v is None else f"{v:.2e}"
    return fixed(2 if col.endswith("_pct") else 3)(v)


def _study_cell(col: str, v) -> str:
    if isinstance(v, float):
        if col.startswith(("rel", "error", "balance")):
            return f"{v:.3e}"
        return f"{v:.2f}" if "order" in col else f"{v:.6g}"
    return "-" if v is None else str(v)


def table_markdown(rows: list[dict]) -> str:
    """table.md: the scalar columns of the optima."""
    return to_markdown(rows, TABLE_COLUMNS, cell=_table_cell, empty=None)


def summary_text(run: OptimalRun) -> str:
    """The printed table of `vsaopt solve` on an optimal-stiffness problem."""
    from vsaopt.reports import terminal

    losses = run.meta.get("losses") or {}
    # lossless: no damping, friction, copper loss or inertia (smoothing widths and the
    # regeneration share are not losses); then the net optimum is an end-state choice
    kinds = ("viscous", "coulomb_linear", "coulomb_rotary", "copper", "inertia")
    lossless = not any(v for k, v in losses.items() if k.startswith(kinds))
    rows = terminal.savings_shown(run.document["results"], degenerate_net=lossless)
    cols = [c for c in SUMMARY_COLUMNS if c != "solve_time_s"]
    return f"problem: {run.problem}\n{baseline_line(run.meta)}\n\n" + terminal.table(rows, cols)


def baseline_line(meta: dict) -> str:
    """What the baseline of every row is: the task, its release speed and the stiffness."""
    speed = meta.get("release_speed_rad_per_s")
    speed_text = f"{speed:.5g} rad/s" if isinstance(speed, float) else "-"
    return (
        f"baseline: the Table I stiffness on this problem's throw (release speed {speed_text}, "
        f"step work {meta.get('tuning_work_convention')})"
    )


def _group(r: OptimalResult) -> tuple[str, str]:
    return r.design, r.serial_drive if get_design(r.design).has_drive_forms else ""


#: Line styles of the springs of a design (compression_keys): spring 1, spring 2.
SPRING_STYLES = ("-", ":")


def _plot_preloads(ax, design: str, rs: list, x_max: float | None) -> None:
    """Spring compressions [mm] of the Table I baseline (black) and of each optimum: x1, x2
    of the antagonistic pair (their sum sets the co-contraction, eq. (8)) or the serial
    preload x (eq. (19)), against the spring's valid range 0 .. max_compression (Table II)."""
    keys = get_design(design).compression_keys
    hb = rs[0].baseline.histories
    for j, key in enumerate(keys):
        ax.plot(hb["t"], 1e3 * hb[key], color="k", ls=SPRING_STYLES[j], lw=0.9)
    for i, r in enumerate(rs):
        h = r.optimal.histories
        for j, key in enumerate(keys):
            ax.plot(h["t"], 1e3 * h[key], color=f"C{i}", ls=SPRING_STYLES[j], lw=0.9)
    if x_max:
        ax.axhspan(
            0.0, 1e3 * x_max, color="tab:green", alpha=0.08, lw=0, label="valid range 0 .. x_max"
        )
    pk = get_design(design).preload_key
    if pk is not None:  # the preload stays near the top of the range: zoom on it
        lo = min(float(np.min(r.optimal.histories[pk])) for r in rs)
        lo = min(lo, float(np.min(hb[pk])))
        ax.set_ylim(bottom=1e3 * lo - 1.0)
    ax.set_ylabel(label(keys[0] if len(keys) == 1 else "compression", "mm"))


@styled
def optimal_figure(
    rs: list[OptimalResult],
    profile: StiffnessProfile,
    max_compression: float | None = None,
    *,
    fig=None,
):
    """Stiffness, spring compressions and total drive power of the optima of one design
    and drive form (``rs``), Table I black; three panels side by side, into ``fig`` or a
    new figure."""
    from matplotlib.lines import Line2D

    own = fig is None
    if own:
        fig, (ax1, axp, ax2) = new_figure(1, 3, figsize=(TWO_COLUMNS, 2.9), sharex=True)
    else:
        ax1, axp, ax2 = fig.subplots(1, 3, sharex=True)
    design, drive = _group(rs[0])
    tt = np.linspace(profile.times[0], profile.times[-1], 2001)
    ax1.plot(tt, profile.value(tt), "k--", lw=1.2, label="Table I (3 phases)")
    for s in profile.steps:
        for ax in (ax1, axp, ax2):
            ax.axvline(s, color="0.8", lw=0.6)
    for i, r in enumerate(rs):
        h = r.optimal.histories
        name = f"optimum, {objective(r.objective)}"
        ax1.plot(h["t"], h["k"], color=f"C{i}", label=name)
        ax2.plot(h["power_t"], h["power_total"] / 1e3, color=f"C{i}", lw=0.9, label=name)
    _plot_preloads(axp, design, rs, max_compression)
    hb = rs[0].baseline.histories
    ax2.plot(hb["power_t"], hb["power_total"] / 1e3, "k--", lw=0.9, label="Table I (3 phases)")
    ax1.set_ylabel(label("k"))
    ax2.set_ylabel(label("power_total", "kW"))
    for ax in (ax1, axp, ax2):
        ax.set_xlabel(label("t"))
    head = f"{design} ({drive} drive power)" if drive else design
    keys = get_design(design).compression_keys
    springs = [
        (Line2D([], [], color="0.4", ls=SPRING_STYLES[j], lw=0.9), name_of(key))
        for j, key in enumerate(keys)
        if len(keys) > 1
    ]
    text = title_text(f"{head}: optimal stiffness, trajectory imposed", fig.get_figwidth())
    if own:
        fig.suptitle(text)
        legend_below(fig, ax1, axp, ax2, ncol=4, extra=tuple(springs))
    else:
        ax1.set_title(text)
        for ax in (ax1, axp, ax2):
            ax.legend()
    return fig


def _label(r: OptimalResult) -> str:
    design, drive = _group(r)
    return f"{design}{' (' + drive + ' drive)' if drive else ''} / {r.objective}"


def validity_notes(results: list[OptimalResult], rows: list[dict]) -> list[str]:
    """The table's label and one sentence per optimum on the paper's springs, written from
    the rows' realizability fields."""
    notes = [validity.summary_sentence(rows, paper_spring(), "optima")]
    for r, row in zip(results, rows, strict=True):
        notes.append(validity.row_sentence(row, _label(r), r.saving_pct, "baseline"))
    return notes


def margins_panels(results: list[OptimalResult]) -> list[tuple[str, list[tuple]]]:
    """Per design and drive form (its name): the Table I baseline's margins, then each
    optimum's, as (name, Realizability or None)."""
    panels = []
    for group in sorted({_group(r) for r in results}):
        rs = [r for r in results if _group(r) == group]
        head = f"{group[0]} ({group[1]} drive power)" if group[1] else group[0]
        row = [("Table I", rs[0].baseline_realizability)]
        row += [(f"optimum, {objective(r.objective)}", r.realizability) for r in rs]
        panels.append((head, row))
    return panels


def write_figures(
    results: list[OptimalResult],
    profile: StiffnessProfile,
    out_dir: Path,
    max_compression: float | None = None,
) -> list[str]:
    """One figure per design and drive form (PNG and PDF); returns the PNG names."""
    files = []
    for design, drive in sorted({_group(r) for r in results}):
        rs = [r for r in results if _group(r) == (design, drive)]
        stem = f"optimal_stiffness_{design}{'_input' if drive == 'input' else ''}"
        save_figure(optimal_figure(rs, profile, max_compression), out_dir, stem)
        files.append(f"{stem}.png")
    return files


def write_optimal_stiffness(
    results: list[OptimalResult],
    out_dir: str | Path,
    *,
    profile: StiffnessProfile | None = None,
    meta: dict | None = None,
    command: str = "vsaopt solve optimal-stiffness",
    max_compression: float | None = None,
    figures: bool = True,
) -> None:
    """table.md, table.csv, results.json, README.md and (with ``figures``) the figures
    under out_dir; ``command`` is named as the generator, ``max_compression`` [m] is the
    spring's valid range drawn in the compression panel."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in results]
    table = table_markdown(rows)
    (out / "table.csv").write_text(to_csv(rows, TABLE_COLUMNS, lineterminator="\r\n"))
    (out / "table.md").write_text(table)
    figs = []
    if results and figures:
        prof = profile or linear_profile(results[0].baseline)
        figs = write_figures(results, prof, out, max_compression)
        if any(r.realizability is not None for r in results):
            figs.append(validity.write_margins_figure(margins_panels(results), out))
    notes = optimal_notes(results, (meta or {}).get("stiffness_start_Nm_per_rad"))
    vnotes = validity_notes(results, rows) if rows else []
    doc = {"results": rows, "figures": figs, "meta": meta or {}, "notes": notes}
    doc |= {"paper_spring": paper_spring().to_dict(), "validity_notes": vnotes}
    write_timings(out, "results", rows)  # timings differ run to run: not committed
    (out / "results.json").write_text(to_json(strip_timings(doc)))
    shown = (
        ", figures optimal_stiffness_*.png (stiffness, spring compressions against the valid "
        "range 0 .. max_compression, total drive power; Table I dashed)"
        if figs
        else ""
    )
    if "realizability_margins.png" in figs:
        shown += (
            ", realizability_margins.png (each design's smallest spring margin over time on the "
            "paper's springs, >= 0 realizable; Table I and each optimum)"
        )
    body = [
        "# Optimal stiffness (trajectory imposed)",
        "",
        f"Generated by `{command}`; numbers in table.md / table.csv / results.json{shown}.",
        "",
        f"## Table: energies on {validity.PAPER_SPRINGS}, realizability beside them",
        "",
        *vnotes[:1],
        "",
        table,
        "## Findings",
        "",
    ]
    body += [f"- {n}" for n in notes]
    body += ["", f"## On {validity.PAPER_SPRINGS}", ""] + [f"- {n}" for n in vnotes[1:]]
    (out / "README.md").write_text("\n".join(body) + "\n")


def write_rows(rows: list[dict], out: Path, name: str, title: str, notes: str = "") -> None:
    """A study's rows as name.csv and name.md (title and notes above the table)."""
    cols = [c for c in rows[0] if not is_timing(c)]  # timings: timings.json, not committed
    write_timings(out, name, rows)
    (out / f"{name}.csv").write_text(to_csv(rows, cols, lineterminator="\r\n"))
    table = to_markdown(rows, cols, cell=_study_cell)
    (out / f"{name}.md").write_text(f"# {title}\n\n{notes}\n\n" + table)


#: The studies of an optimal-stiffness run: (attribute, file stem, title, notes).
STUDIES = (
    (
        "baseline_ocp",
        "baseline_ocp",
        "Baseline as an OCP: Ipopt vs the closed form",
        "Stiffness fixed to Table I, trajectory imposed; closed form at 64001 "
        "nodes. The issue's acceptance: |rel_diff| <= 1e-3.",
    ),
    (
        "convergence",
        "convergence",
        "Mesh convergence of the baseline OCP",
        "Every interval halved per level; observed orders computed from the "
        "energies (self-convergence and against the closed form).",
    ),
)


def write_optimal(run: OptimalRun, out: Path, *, figures: bool = True) -> None:
    """Everything of an optimal-stiffness run into out (atomically)."""

    def writer(tmp: Path) -> None:
        write_optimal_stiffness(
            list(run.results),
            tmp,
            profile=run.profile,
            meta=run.meta,
            command=f"vsaopt solve {run.problem}",
            max_compression=run.max_compression,
            figures=figures,
        )
        for attr, name, title, notes in STUDIES:
            rows = getattr(run, attr)
            if rows is not None:
                write_rows(list(rows), tmp, name, title, notes)

    write_atomically(out, writer)
