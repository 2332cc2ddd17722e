"""Realizability on the paper's springs in the optimal-stiffness and free-throw reports:
table columns, sentences written from a row's numbers (none typed in advance) and the
margins figure (issue 13, items 2 and 7; vsaopt.closed_form.validity computes the fields)."""

from __future__ import annotations

from pathlib import Path

from vsaopt.closed_form.realizability import Realizability
from vsaopt.closed_form.validity import PAPER_SPRINGS, PUBLISHED_KEYS
from vsaopt.physics.spring_design import HelicalSpring
from vsaopt.reports.common import new_figure, save_figure

#: Columns added to the optimal-stiffness table: the verdict, the optimum's fields, the
#: baseline's (prefix ``baseline_``).
OPTIMAL_COLUMNS = [
    "saving_on_paper_springs",
    *PUBLISHED_KEYS,
    *(f"baseline_{k}" for k in PUBLISHED_KEYS),
]
#: Columns added to the free-throw table: the free throw's, the tracked optimum's and the
#: Table I baseline's fields.
FREE_COLUMNS = [
    "saving_on_paper_springs",
    *PUBLISHED_KEYS,
    *(f"tracked_{k}" for k in PUBLISHED_KEYS),
    *(f"baseline_{k}" for k in PUBLISHED_KEYS),
]

#: What a verdict (vsaopt.closed_form.validity.saving_verdict) says of the saving, in a sentence.
_VERDICT_TEXT = {
    "achievable": "is achievable with these springs",
    "needs an impossible device": "needs an impossible device: these springs cannot carry "
    "the optimum, so it is not an achievable saving",
    "reference impossible": "is measured against a reference these springs cannot carry; "
    "the optimum itself is realizable",
    "not checked": "was not checked on these springs",
}


def cell(col: str, v) -> str | None:
    """A realizability cell ('yes'/'no' for flags, fixed decimals), None if not ours."""
    key = col.split("_", 1)[1] if col.startswith(("baseline_", "tracked_")) else col
    if key not in PUBLISHED_KEYS and col != "saving_on_paper_springs":
        return None
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3f}" if "fraction" in key else f"{v:.1f}"
    return str(v)


def state_text(d: dict | None, what: str) -> str:
    """One clause on one evaluation's realizability (a ``realizability`` entry of a row:
    vsaopt.closed_form.validity.full_fields), from its numbers."""
    if not d:
        return f"{what} was not checked"
    extremes = (
        f"compression {d['min_compression_mm']:.1f} .. {d['max_compression_mm']:.1f} mm "
        f"against 0 .. {d['max_compression_allowed_mm']:.1f} mm, force down to "
        f"{d['min_spring_force_N']:.0f} N, wire shear stress up to "
        f"{d['max_shear_stress_MPa']:.0f} MPa against {d['allowable_shear_stress_MPa']:.0f} "
        "MPa allowed"
    )
    if d["realizable"]:
        text = f"{what} is realizable ({extremes})"
    else:
        parts = [
            f"{name} {100 * d[f'fraction_of_time_{name}_violated']:.0f} %"
            for name in ("compression", "force", "stress")
            if d[f"{name}_violated"]
        ]
        text = (
            f"{what} is NOT realizable ({extremes}; some limit broken at "
            f"{100 * d['fraction_of_time_violated']:.0f} % of the time: " + ", ".join(parts) + ")"
        )
    if d.get("drive_exchange_J") is not None:
        text += (
            f"; {d['drive_exchange_J']:.1f} J of its positive work "
            f"({100 * d['drive_exchange_fraction_of_positive_work']:.0f} %) is one drive's "
            "work absorbed by the other"
        )
    return text


def row_sentence(row: dict, label: str, saving_pct: float | None, reference: str) -> str:
    """The finding of one row on the paper's springs: the optimum's state, the reference's
    (``reference``: the ``realizability`` key it is compared with) and what the saving
    ``saving_pct`` [%] then means (row['saving_on_paper_springs'])."""
    rz = row.get("realizability") or {}
    optimum = "free" if "free" in rz else "optimal"
    names = {"optimal": "the re-evaluated optimum", "free": "the re-evaluated free throw"}
    names |= {"baseline": "the Table I baseline", "tracked": "the tracked optimum"}
    clauses = [state_text(rz.get(optimum), names[optimum])]
    clauses += [state_text(rz.get(k), names[k]) for k in ("tracked", "baseline") if k in rz]
    verdict = row.get("saving_on_paper_springs", "not checked")
    saving = "the saving" if saving_pct is None else f"the {saving_pct:.1f} % saving"
    return (
        f"{label}, on {PAPER_SPRINGS}: "
        + "; ".join(clauses)
        + f". Against {names[reference]}, {saving} {_VERDICT_TEXT[verdict]}."
    )


def summary_sentence(rows: list[dict], spring: HelicalSpring, kind: str) -> str:
    """The label above a table: on which springs its energies are, and how many of its
    ``kind`` (e.g. 'optima') are realizable, counted from the rows."""
    ok = sum(1 for r in rows if r.get("realizable") is True)
    checked = sum(1 for r in rows if r.get("realizable") is not None)
    bad = sum(1 for r in rows if r.get("saving_on_paper_springs") == "needs an impossible device")
    geo = (
        f"conical, wire {spring.wire_diameter * 1e3:g} mm, mean diameters "
        f"{spring.mean_diameter_small * 1e3:g} .. {spring.mean_diameter_large * 1e3:g} mm, "
        f"{spring.active_coils:g} active coils, maximum compression "
        f"{spring.max_compression * 1e3:g} mm, allowable shear stress "
        f"{spring.allowable_shear_stress * 1e-6:.0f} MPa ({spring.material.name})"
    )
    return (
        f"Every energy here is computed on {PAPER_SPRINGS} ({geo}), with the paper's force "
        "law; the compressions and forces checked are those the motion needs under that law, "
        "the stress is the Wahl-corrected stress at those forces, and the allowable rests on "
        "an assumed wire strength (the paper gives none). "
        f"Realizable on them: {ok} of {checked} {kind} checked; "
        + (
            f"{bad} of the savings need an impossible device (`saving_on_paper_springs`), "
            "so they are not achievable savings."
            if bad
            else "no saving needs an impossible device."
        )
        + " The realizability columns (`realizable`, `spring_range_violated`, "
        "`fraction_of_time_violated`, extremes; `baseline_*`, `tracked_*` for the energies "
        "compared with) are of the independent closed-form re-evaluations."
    )


def margins_figure(panels: list[list[tuple[str, Realizability | None]]], *, fig=None):
    """A grid of vsaopt.closed_form.realizability.plot_margins panels (rows of (title, result)); the
    legend on the first panel only; margins clipped to [-3, 1.5] for legibility."""
    nrows, ncols = len(panels), max(len(p) for p in panels)
    if fig is None:
        fig, axes = new_figure(nrows, ncols, figsize=(3.6 * ncols, 2.8 * nrows), squeeze=False)
    else:
        axes = fig.subplots(nrows, ncols, squeeze=False)
    from vsaopt.closed_form.realizability import plot_margins

    first = True
    for i, row in enumerate(panels):
        for j in range(ncols):
            ax = axes[i][j]
            if j >= len(row) or row[j][1] is None:
                ax.set_axis_off()
                continue
            title, rz = row[j]
            plot_margins(rz, ax, title=title)
            ax.title.set_fontsize(8)
            lo, hi = ax.get_ylim()
            ax.set_ylim(max(lo, -3.0), min(hi, 1.5))
            if not first and ax.get_legend() is not None:
                ax.get_legend().remove()
            first = False
    fig.suptitle(f"Spring margins on {PAPER_SPRINGS}: >= 0 is realizable (clipped to -3 .. 1.5)")
    return fig


def write_margins_figure(panels, out: Path, stem: str = "realizability_margins") -> str:
    """margins_figure saved as stem.png / stem.pdf under out; returns the PNG name."""
    save_figure(margins_figure(panels), out, stem)
    return f"{stem}.png"
