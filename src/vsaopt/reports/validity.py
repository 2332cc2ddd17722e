"""Realizability on the paper's springs in the optimal-stiffness and free-throw reports:
table columns, sentences written from a row's numbers (none typed in advance) and the
margins figure (issue 13, items 2 and 7; vsaopt.closed_form.validity computes the fields)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vsaopt.closed_form.realizability import Realizability
from vsaopt.closed_form.validity import PAPER_SPRINGS, PUBLISHED_KEYS
from vsaopt.physics.spring_design import HelicalSpring
from vsaopt.reports.common import (
    TWO_COLUMNS,
    legend_below,
    legend_columns,
    new_figure,
    save_figure,
    styled,
)
from vsaopt.reports.labels import label
from vsaopt.reports.labels import title as title_text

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


#: The panels of the margins figure: (Realizability.margins key, title, scale): each margin
#: divided by the maximum compression, by the largest |force| of the evaluation, or by the
#: allowable stress (vsaopt.closed_form.realizability.plot_margins' normalisation).
MARGIN_KINDS = (
    ("lower_m", "compression above zero: x / x_max", "compression"),
    ("upper_m", "below the maximum: (x_max − x) / x_max", "compression"),
    ("force_N", "force pushing: F / max|F|", "force"),
    ("stress_Pa", "stress: 1 − τ / τ_allow", "stress"),
)
#: The margins figure's view [-]: below it a margin is far out of range.
MARGIN_VIEW = (-3.0, 1.5)
#: Line styles of the evaluations of one design (Table I, then each optimum ...).
EVALUATION_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))


def lowest_margins(rz: Realizability) -> dict[str, object]:
    """Per margin kind (MARGIN_KINDS) the normalised margin over time of the spring that
    is nearest its limit (the lower of a design's springs at each instant)."""
    scale = {
        "compression": rz.max_compression_allowed,
        "force": max(max(float(np.max(np.abs(f))) for f in rz.force.values()), 1e-12),
        "stress": rz.allowable_shear_stress,
    }
    margins = rz.margins.values()
    return {
        key: np.min([np.asarray(m[key], dtype=float) for m in margins], axis=0) / scale[kind]
        for key, _, kind in MARGIN_KINDS
    }


@styled
def margins_figure(panels: list[tuple[str, list[tuple[str, Realizability | None]]]], *, fig=None):
    """One panel per margin kind (MARGIN_KINDS), every evaluation of ``panels`` in each:
    per design (name, [(evaluation, result)]) one colour, per evaluation one line style;
    each curve the lower margin of the design's springs, the view MARGIN_VIEW."""
    from matplotlib.lines import Line2D

    own = fig is None
    kw = {"sharex": True, "sharey": True}
    if own:
        fig, axes = new_figure(2, 2, figsize=(TWO_COLUMNS, 4.8), **kw)
    else:
        axes = fig.subplots(2, 2, **kw)
    flat = list(axes.ravel())
    evaluations = list(dict.fromkeys(e for _, entries in panels for e, _ in entries))
    styles = {e: EVALUATION_STYLES[k % len(EVALUATION_STYLES)] for k, e in enumerate(evaluations)}
    for i, (_, entries) in enumerate(panels):
        for evaluation, rz in entries:
            if rz is None:
                continue
            m = lowest_margins(rz)
            for ax, (key, _, _) in zip(flat, MARGIN_KINDS, strict=True):
                ax.plot(rz.t, m[key], color=f"C{i}", ls=styles[evaluation], lw=0.9)
    for ax, (_, text, _) in zip(flat, MARGIN_KINDS, strict=True):
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(text)
        ax.grid(alpha=0.3)
        ax.set_ylim(*MARGIN_VIEW)
    for ax in axes[:, 0]:
        ax.set_ylabel(label("margin"))
    for ax in axes[-1, :]:
        ax.set_xlabel(label("t"))
    # the key: the designs' colours, then the evaluations' line styles; in two rows when
    # the columns fit the width (the designs in the first, the evaluations in the second)
    designs = [(Line2D([], [], color=f"C{i}", lw=1.2), d) for i, (d, _) in enumerate(panels)]
    evals = [(Line2D([], [], color="0.3", ls=styles[e], lw=0.9), e) for e in evaluations]
    key, wide = designs + evals, max(len(designs), len(evals), 1)
    ncol = legend_columns(fig, [n for _, n in key], wide)
    if ncol == wide:
        blank = (Line2D([], [], alpha=0.0), "")
        rows = [r + [blank] * (wide - len(r)) for r in (designs, evals)]
        key = [entry for col in zip(*rows, strict=True) for entry in col]
    lo, hi = MARGIN_VIEW
    text = (
        f"Spring margins on {PAPER_SPRINGS}, the lower of a design's springs: ≥ 0 is "
        f"realizable (view {lo:g} .. {hi:g})"
    )
    if own:
        fig.suptitle(title_text(text, fig.get_figwidth()))
        legend_below(fig, ncol=ncol, extra=tuple(key))
    else:
        flat[0].legend(*zip(*(designs + evals), strict=True))
    return fig


def write_margins_figure(panels, out: Path, stem: str = "realizability_margins") -> str:
    """margins_figure saved as stem.png / stem.pdf under out; returns the PNG name."""
    save_figure(margins_figure(panels), out, stem)
    return f"{stem}.png"
