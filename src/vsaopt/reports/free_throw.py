"""results/free-throw: tables, mesh study, figure, JSON and README of the free throw
(vsaopt.studies.free_throw)."""

from __future__ import annotations

from pathlib import Path

from vsaopt.closed_form.validity import paper_spring
from vsaopt.reports import validity
from vsaopt.reports.common import (
    TWO_COLUMNS,
    legend_below,
    new_figure,
    save_figure,
    strip_timings,
    styled,
    to_json,
    write_atomically,
    write_timings,
)
from vsaopt.reports.figures import color_of
from vsaopt.reports.findings import free_throw_notes
from vsaopt.reports.labels import label, objective
from vsaopt.reports.labels import title as title_text
from vsaopt.reports.tables import to_csv, to_markdown
from vsaopt.results import FreeThrowRun
from vsaopt.studies.free_throw import FreeThrowResult

FREE_COLUMNS = [
    "design",
    "objective",
    "baseline_energy_J",
    "tracked_energy_J",
    "free_energy_J",
    "saving_vs_tracked_pct",
    "saving_reevaluated_pct",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "direct_J",
    "continuation_J",
    "accel_bound_fraction",
    "status",
    "iterations",
    "n_intervals",
    *validity.FREE_COLUMNS,  # realizability on the paper's springs, beside the energies
]
MESH_COLUMNS = [
    "design",
    "objective",
    "n_intervals",
    "free_energy_J",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "direct_J",
    "continuation_J",
    "status",
    "iterations",
    "realizable",
    "fraction_of_time_violated",
]


def _cell(col: str, v) -> str:
    text = validity.cell(col, v)
    if text is not None:
        return text
    if isinstance(v, float):
        return f"{v:.4g}" if ("rel_diff" in col or "fraction" in col) else f"{v:.3f}"
    return str(v)


def _write_rows(rows: list[dict], cols: list[str], out: Path, stem: str) -> str:
    """stem.csv and stem.md of rows; returns the Markdown."""
    (out / f"{stem}.csv").write_text(to_csv(rows, cols, lineterminator="\r\n"))
    table = to_markdown(rows, cols, cell=_cell, empty=None)
    (out / f"{stem}.md").write_text(table)
    return table


def summary_text(run: FreeThrowRun) -> str:
    """The printed table of `vsaopt solve` on a free-throw problem."""
    from vsaopt.reports import terminal

    rows = terminal.savings_shown(
        run.document["results"], degenerate_net=False, key="saving_vs_tracked_pct"
    )
    cols = [
        "design",
        "objective",
        "tracked_energy_J",
        "free_energy_J",
        "saving_vs_tracked_pct",
        "reevaluated_energy_J",
        "saving_reevaluated_pct",
        "status",
        "iterations",
    ]
    head = f"problem: {run.problem}\nbaseline: the tracked optimum (same objective, mesh, bounds)"
    return head + "\n\n" + terminal.table(rows, cols)


@styled
def free_throw_figure(results: list[FreeThrowResult], *, fig=None):
    """The free motion (angle, speed) against the human one and the stiffness against the
    tracked optimum's, three panels side by side, into ``fig`` or a new figure."""
    own = fig is None
    if own:
        fig, axes = new_figure(1, 3, figsize=(TWO_COLUMNS, 2.9), sharex=True)
    else:
        axes = fig.subplots(1, 3, sharex=True)
    hu = results[0].human
    axes[0].plot(hu["t"], hu["theta"], "k--", label="human (reconstructed)")
    axes[1].plot(hu["t"], hu["theta_d"], "k--", label="human (reconstructed)")
    for r in results:
        h, c = r.free.histories, color_of(r.design)
        axes[0].plot(h["t"], h["theta"], color=c, label=f"free throw, {r.design}")
        axes[1].plot(h["t"], h["theta_d"], color=c, label=f"free throw, {r.design}")
        axes[2].plot(h["t"], h["k"], color=c, label=f"free throw, {r.design}")
        ht = r.tracked.optimal.histories
        axes[2].plot(ht["t"], ht["k"], ":", color=c, label=f"tracked optimum, {r.design}")
    for ax in axes:
        ax.axvline(hu["release_time"], color="0.7", lw=0.6, label="release")
    axes[0].set_ylabel(label("theta"))
    axes[1].set_ylabel(label("theta_d"))
    axes[2].set_ylabel(label("k"))
    for ax in axes:
        ax.set_xlabel(label("t"))
    text = f"Free throw against the human motion ({objective(results[0].objective)})"
    if own:
        fig.suptitle(title_text(text, fig.get_figwidth()))
        legend_below(fig, *axes, ncol=3)
    else:
        axes[0].set_title(title_text(text, fig.get_figwidth()))
        for ax in axes:
            ax.legend()
    return fig


def validity_notes(results: list[FreeThrowResult], rows: list[dict]) -> list[str]:
    """The table's label and one sentence per free throw on the paper's springs, written
    from the rows' realizability fields (the saving is the re-evaluated one, vs tracked)."""
    notes = [validity.summary_sentence(rows, paper_spring(), "free throws")]
    for r, row in zip(results, rows, strict=True):
        label = f"{r.design} / {r.objective} free throw"
        notes.append(validity.row_sentence(row, label, r.saving_reevaluated_pct, "tracked"))
    return notes


def margins_panels(results: list[FreeThrowResult]) -> list[tuple[str, list[tuple]]]:
    """Per design (its name): the Table I baseline's margins, the tracked optimum's, the
    free throw's, as (name, Realizability or None)."""
    return [
        (
            r.design,
            [
                ("Table I", r.tracked.baseline_realizability),
                (f"tracked optimum, {objective(r.objective)}", r.tracked.realizability),
                (f"free throw, {objective(r.objective)}", r.realizability),
            ],
        )
        for r in results
    ]


def write_free_throw(
    results: list[FreeThrowResult],
    out_dir: str | Path,
    *,
    meta: dict | None = None,
    mesh: list[dict] | None = None,
    figures: bool = True,
) -> None:
    """table.md/.csv, mesh.md/.csv (with a mesh study), results.json, README.md (findings)
    and (with ``figures``) free_throw.png/.pdf under out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in results]
    table = _write_rows(rows, FREE_COLUMNS, out, "table")
    mesh_table = _write_rows(mesh, MESH_COLUMNS, out, "mesh") if mesh else ""
    figs = []
    if results and figures:
        save_figure(free_throw_figure(results), out, "free_throw")
        figs = ["free_throw.png"]
        if any(r.realizability is not None for r in results):
            figs.append(validity.write_margins_figure(margins_panels(results), out))
    notes = free_throw_notes(results, mesh)
    vnotes = validity_notes(results, rows) if rows else []
    doc = {"results": rows, "mesh": mesh or [], "figures": figs, "meta": meta or {}, "notes": notes}
    doc |= {"paper_spring": paper_spring().to_dict(), "validity_notes": vnotes}
    write_timings(out, "results", rows)  # timings differ run to run: not committed
    write_timings(out, "mesh", mesh or [])
    (out / "results.json").write_text(to_json(strip_timings(doc)))
    body = [
        "# Free throw: motion and stiffness optimised together",
        "",
        "Generated by `vsaopt solve free-throw`; numbers in table.md / table.csv / "
        "results.json"
        + (", the mesh study in mesh.md / mesh.csv" if mesh else "")
        + (", figure free_throw.png (motion against the human one, stiffness)" if figs else "")
        + (
            ", realizability_margins.png (each design's smallest spring margin over time on the "
            "paper's springs, >= 0 realizable)"
            if "realizability_margins.png" in figs
            else ""
        )
        + ".",
        "",
        f"## Table: energies on {validity.PAPER_SPRINGS}, realizability beside them",
        "",
        *vnotes[:1],
        "",
        table,
    ]
    if mesh:
        body += ["## Mesh study", "", mesh_table]
    body += ["## Findings", ""] + [f"- {n}" for n in notes]
    body += ["", f"## On {validity.PAPER_SPRINGS}", ""] + [f"- {n}" for n in vnotes[1:]]
    (out / "README.md").write_text("\n".join(body) + "\n")


def write_free(run: FreeThrowRun, out: Path, *, figures: bool = True) -> None:
    """Everything of a free-throw run into out (atomically)."""
    mesh = list(run.mesh) if run.mesh else None
    write_atomically(
        out,
        lambda tmp: write_free_throw(
            list(run.results), tmp, meta=run.meta, mesh=mesh, figures=figures
        ),
    )
