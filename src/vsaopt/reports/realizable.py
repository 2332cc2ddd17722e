"""results/realizable-designs: the sized springs, the baseline and the optimum of each design
on them, their realizability, the comparison re-judged, figures and findings
(vsaopt.studies.realizable)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.physics.spring_design import table_ii_design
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
from vsaopt.reports.findings import STIFFNESS_KEPT, starts_note
from vsaopt.reports.labels import label as axis_label
from vsaopt.reports.labels import objective
from vsaopt.reports.labels import title as title_text
from vsaopt.reports.tables import to_csv, to_markdown
from vsaopt.results import RealizableRun
from vsaopt.studies.stiffness_starts import SAME_ENERGY_REL

COLUMNS = [
    "design",
    "serial_drive",
    "objective",
    "baseline_energy_J",
    "optimal_energy_J",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "saving_pct",
    "status",
    "iterations",
    "baseline_realizable",
    "realizable",
    "min_compression_mm",
    "max_compression_mm",
    "max_compression_allowed_mm",
    "min_spring_force_N",
    "max_shear_stress_MPa",
    "allowable_shear_stress_MPa",
    "baseline_drive_exchange_J",
    "drive_exchange_J",
    "k_end_Nm_per_rad",
]
SPRING_KEYS = [
    ("springs_in_parallel", "springs per side"),
    ("wire_diameter_mm", "wire diameter [mm]"),
    ("mean_diameter_small_mm", "mean diameter, small end [mm]"),
    ("mean_diameter_large_mm", "mean diameter, large end [mm]"),
    ("active_coils", "active coils"),
    ("free_length_mm", "free length [mm]"),
    ("solid_length_mm", "solid length [mm]"),
    ("max_compression_mm", "usable compression [mm]"),
    ("bank_initial_rate_N_per_mm", "initial rate of the bank [N/mm]"),
    ("mass_kg", "mass of one spring [kg]"),
    ("bank_mass_kg", "mass of one side's bank [kg]"),
    ("buckling_safe", "buckling-safe by the small-diameter rule"),
    ("material", "material"),
    ("allowable_shear_stress_MPa", "allowable shear stress [MPa]"),
]
PAPER_RATIO = TABLE_III_ENERGY["antagonistic"] / TABLE_III_ENERGY["serial"]


def _row_label(r: dict) -> str:
    drive = f" ({r['serial_drive']} form)" if r.get("serial_drive") else ""
    return f"{r['design']}{drive} / {r['objective']}"


def _cell(col: str, v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3g}" if ("rel_diff" in col or "fraction" in col) else f"{v:.4g}"
    return "" if v is None else str(v)


def _pair(v) -> str:
    return f"{v[0]:.4g} .. {v[1]:.4g}"


def springs_table(doc: dict) -> str:
    """One column per sized design: geometry, mass, law fit, pulley, margins."""
    designs = {d: v for d, v in doc["sizing"]["designs"].items() if v.get("found")}
    if not designs:
        return "No design has a realizable spring in the search.\n"
    rows = []
    for key, label in SPRING_KEYS:
        rows.append({"quantity": label} | {d: v["spring"].get(key) for d, v in designs.items()})
    extra = [
        ("pulley radius [mm]", lambda v: 1e3 * v["pulley_radius_m"]),
        ("spring mass, both sides [kg]", lambda v: v["spring_mass_kg"]),
        ("law: k_rate [N/m^2]", lambda v: v["law"]["k_rate_N_per_m2"]),
        ("law: k_offset [N/m]", lambda v: v["law"]["k_offset_N_per_m"]),
        ("law: force offset [N]", lambda v: v["law"]["force_offset_N"]),
        ("law fit: max force error (rel.)", lambda v: v["law"]["max_force_fit_error_rel"]),
        ("law fit: max rate error (rel.)", lambda v: v["law"]["max_stiffness_fit_error_rel"]),
        (
            "bank rate dF/dx over the compressions used [N/mm]",
            lambda v: _pair(v["spring_rate_range_N_per_mm"]),
        ),
        (
            "profile's stiffness range [Nm/rad]",
            lambda v: _pair(v["shape"]["profile_stiffness_range_Nm_per_rad"]),
        ),
        ("least margin to x >= 0 [mm]", lambda v: v["min_lower_margin_mm"]),
        ("least margin to x_max [mm]", lambda v: v["min_upper_margin_mm"]),
        ("least stress margin [MPa]", lambda v: v["min_stress_margin_MPa"]),
        ("binding condition of the sizing", lambda v: v["binding"]),
    ]
    for label, get in extra:
        rows.append({"quantity": label} | {d: get(v) for d, v in designs.items()})
    return to_markdown(rows, ["quantity", *designs], cell=_cell, empty=None)


def comparison_table(doc: dict) -> str:
    cols = [
        "objective",
        "serial_drive",
        "baseline_antagonistic_J",
        "baseline_serial_J",
        "baseline_ratio",
        "baseline_both_realizable",
        "optimal_antagonistic_J",
        "optimal_serial_J",
        "optimal_ratio",
        "optimal_both_realizable",
    ]
    return to_markdown(doc["comparison"], cols, cell=_cell, empty=None)


def findings(doc: dict) -> list[str]:
    """Sentences computed from the document's numbers; two energies within the
    re-evaluation tolerance count as equal."""
    tol = doc["reevaluation_tolerance_rel"]
    out = []
    paper_kg = 2.0 * float(table_ii_design().mass)
    for d, v in doc["sizing"]["designs"].items():
        if not v.get("found"):
            out.append(f"{d}: no spring of the search carries the throw ({v['binding']}).")
            continue
        sp = v["spring"]
        out.append(
            f"{d}: the lightest realizable design of the search is {sp['springs_in_parallel']} "
            f"conical springs per side ({sp['wire_diameter_mm']:.3g} mm wire, "
            f"{sp['mean_diameter_small_mm']:.3g}-{sp['mean_diameter_large_mm']:.3g} mm mean "
            f"diameters, {sp['free_length_mm']:.3g} mm free length) on a "
            f"{1e3 * v['pulley_radius_m']:.3g} mm pulley: {v['spring_mass_kg']:.3g} kg of "
            f"spring for both sides (the paper's Table II pair: {paper_kg:.2g} kg); binding: "
            f"{v['binding']}; the models' quadratic law matches the bank's force within "
            f"{100 * v['law']['max_force_fit_error_rel']:.2g} % and its rate within "
            f"{100 * v['law']['max_stiffness_fit_error_rel']:.2g} % of their largest values "
            "over the fit range"
            + (
                "; buckling-safe by the conservative small-diameter rule"
                if sp["buckling_safe"]
                else "; NOT buckling-safe by the conservative small-diameter rule (only by the "
                "search's mean-diameter estimate): the springs need a guide (rod or sleeve)"
            )
            + (
                f"; the large-end spring index {sp['spring_index_large']:.3g} is beyond the "
                "4-12 Shigley recommends (harder to coil, wider tolerances)"
                if sp["spring_index_large"] > 12
                else ""
            )
            + (
                "; the count is the largest the search allows (sizing.max_springs_in_parallel)"
                if sp["springs_in_parallel"] == doc["sizing"]["settings"]["max_springs_in_parallel"]
                else ""
            )
            + "."
        )
    for d, one in doc["sizing"].get("single_spring", {}).items():
        out.append(
            f"{d}: with one spring per side the same search finds "
            + ("a realizable spring." if one["found"] else f"none ({one['binding']}).")
        )
    rows = {(r["design"], r["objective"]): r for r in doc["results"]}
    for r in doc["results"]:
        if r["realizable"] and r["reevaluation_within_tol"]:
            state = "realizable on the re-evaluation grid"
        elif not r["realizable"]:
            share = 100 * r["fraction_of_time_violated"]
            state = (
                f"NOT realizable on the re-evaluation grid ({share:.2g} % of the nodes out of "
                "the limits): no achievable saving"
            )
        else:
            state = f"re-evaluation off by {100 * r['reevaluation_rel_diff']:.2g} %"
        who = r["design"] + (f" ({r['serial_drive']} form)" if r.get("serial_drive") else "")
        out.append(
            f"{who} / {r['objective']}: Table I {r['baseline_energy_J']:.4g} J "
            f"({'realizable' if r['baseline_realizable'] else 'NOT realizable'}), optimum "
            f"{r['reevaluated_energy_J']:.4g} J re-evaluated ({r['saving_pct']:.3g} % less), "
            f"{state}."
        )
    for d, lim in doc.get("limitations", {}).items():
        out.append(
            f"{d}: not in the model: the springs' translating mass adds about "
            f"{lim['spring_inertia_kg_m2']:.2g} kg m^2 of joint inertia (a third of the banks' "
            f"mass at the pulley) against the link's {lim['link_inertia_max_kg_m2']:.2g}; one "
            f"spring's first surge frequency is {lim['surge_frequency_Hz']:.3g} Hz, "
            f"{lim['surge_periods_per_throw']:.2g} periods over the {lim['throw_duration_s']:.3g}"
            " s throw, so the quasi-static spring model is an approximation."
        )
    touching = [
        f"{r['design']}"
        + (f" ({r['serial_drive']} form)" if r.get("serial_drive") else "")
        + f" / {r['objective']}"
        for r in doc["results"]
        if r["compression_window_lower_bound"] == "law vertex"
        and r["min_compression_mm"]
        <= r["compression_window_mm"][0]
        + 1e-3 * (r["compression_window_mm"][1] - r["compression_window_mm"][0])
    ]
    if touching:
        out.append(
            "The compression window's lower end is the fitted law's vertex (dF/dx = 0), an "
            "artefact of the quadratic fit (the bank's own rate there is its initial rate); "
            "the optima that sit on it: " + ", ".join(touching) + "."
        )
    for r in doc["results"]:
        if r["objective"] != doc["results"][0]["objective"]:
            continue
        out.append(
            f"{r['design']}"
            + (f" ({r['serial_drive']} form)" if r.get("serial_drive") else "")
            + f": {100 * r['baseline_step_share_of_positive_work']:.3g} % of the Table I "
            "baseline's positive drive work is done at its instantaneous stiffness steps "
            "(impulses: no motor delivers them as modelled)."
        )
    peaks = [
        (r, max(r["peak_drive_power_W"].values()), max(r["baseline_peak_drive_power_W"].values()))
        for r in doc["results"]
        if r.get("peak_drive_power_W")
    ]
    if peaks:
        lo = min(p[1] for p in peaks)
        hi = max(p[1] for p in peaks)
        head = (
            "These optima have no motors (the motor study below drives the designs with "
            "datasheet motors)"
            if "motors" in doc
            else "Motors are not modelled"
        )
        out.append(
            f"{head}: the optima need each a drive "
            f"delivering or absorbing {1e-3 * lo:.3g} to {1e-3 * hi:.3g} kW at its peak "
            "(peak_drive_power_W per drive in results.json); a motor with lower torque or "
            "speed limits could not follow these optima."
        )
    multi = [r for r in doc["results"] if r.get("starts")]
    if multi:
        out.append(
            starts_note(
                [(_row_label(r), r["spread_J"], r["optimal_energy_J"]) for r in multi],
                f"Each optimum from {multi[0]['starts']} initial guesses of k(t) "
                "(vsaopt.studies.stiffness_starts)",
                STIFFNESS_KEPT,
            )
        )
        loose = [
            (r, d, hi - lo, hi)
            for r in multi
            for d, (lo, hi) in r["peak_drive_power_range_W"].items()
            if hi - lo > 1e-6 * hi
        ]
        if loose:
            r, d, width, _hi = max(loose, key=lambda x: x[2] / x[3])
            out.append(
                f"Not fixed by the optimum: in {len(loose)} row(s) starts of the same energy "
                f"(within {SAME_ENERGY_REL:g}) need different peak drive powers, by up to "
                f"{1e-3 * width:.3g} kW ({d} drive, {_row_label(r)}; "
                "peak_drive_power_range_W): the energy hardly depends on how fast that drive "
                "moves, so its peak power is one optimum's, not a requirement of the throw."
            )
    for r in doc["results"]:
        if r["objective"] == "net" and r.get("serial_drive") != "input":
            out.append(
                f"{r['design']} / net: of the Table I {r['baseline_energy_J']:.4g} J, "
                f"{r['baseline_spring_energy_change_J']:.4g} J is the springs' energy gained "
                "between start and window end (preload for the final stiffness, kept at rest), "
                f"against {r['optimal_spring_energy_change_J']:.3g} J at the optimum."
            )
    for c in doc["comparison"]:
        o = f"{c['objective']}, serial {c['serial_drive']} form"
        parts = []
        for stage in ("baseline", "optimal"):
            ratio = c[f"{stage}_ratio"]
            more = 100.0 * (ratio - 1.0)
            word = "more" if more > 100 * tol else ("less" if more < -100 * tol else "(equal)")
            size = f"{abs(more):.3g}" if abs(more) >= 0.01 else "< 0.01"
            parts.append(
                f"{'Table I' if stage == 'baseline' else 'optimal stiffness'}: antagonistic "
                f"{c[f'{stage}_antagonistic_J']:.4g} J vs serial {c[f'{stage}_serial_J']:.4g} J, "
                f"{size} % {word}"
            )
        out.append(f"{o}: " + "; ".join(parts) + f" (paper: {100 * (PAPER_RATIO - 1):.3g} % more).")
    verdicts: dict[str, list[str]] = {"holds": [], "equal": [], "reversed": []}
    for c in doc["comparison"]:
        if not (c["optimal_both_realizable"] and c["baseline_both_realizable"]):
            continue
        ratios = (c["baseline_ratio"], c["optimal_ratio"])
        case = f"{c['objective']} ({c['serial_drive']} form)"
        if all(r > 1.0 + tol for r in ratios):
            verdicts["holds"].append(case)
        elif all(abs(r - 1.0) <= tol for r in ratios):
            verdicts["equal"].append(case)
        else:
            verdicts["reversed"].append(case)
    words = {
        "holds": "holds under",
        "equal": "is neither confirmed nor reversed (equal energies within "
        f"{100 * tol:.2g} %) under",
        "reversed": "does not hold (less, or mixed between baseline and optimum) under",
    }
    parts = [f"{words[k]} {', '.join(v)}" for k, v in verdicts.items() if v]
    if parts:
        out.append(
            "On springs that carry the throw (baseline and optimum both realizable), the "
            "paper's conclusion that the antagonistic design spends more " + "; ".join(parts) + "."
        )
    ant = [r for r in doc["results"] if "drive_exchange_J" in r]
    for r in ant:
        out.append(
            f"antagonistic / {r['objective']}: the drives exchange "
            f"{r['baseline_drive_exchange_J']:.4g} J on the Table I baseline, "
            f"{r['drive_exchange_J']:.4g} J at the optimum (work one drive does while the other "
            "absorbs it)."
        )
    if rows and not doc["results"]:
        out.append("No design could be solved.")
    return out


#: Line styles of a design's springs in the realizable figures: spring 1, spring 2.
SPRING_STYLES = ("-", "--")


@styled
def realizable_figure(run: RealizableRun, design: str, *, fig=None):
    """Stiffness, compressions and forces over time against their limits, baseline and each
    optimum of one design (three panels side by side; spring 1 solid, spring 2 dashed)."""
    from matplotlib.lines import Line2D

    own = fig is None
    if own:
        fig, axes = new_figure(1, 3, figsize=(TWO_COLUMNS, 2.9), sharex=True)
    else:
        axes = fig.subplots(1, 3, sharex=True)
    sd = run.sized[design]
    lo, hi = sd.limits
    res = [r for r in run.results if r.design == design]
    curves = [("Table I", res[0].baseline_eval, res[0].baseline_check, "k")] if res else []
    curves += [
        (
            f"optimum, {objective(r.objective)}"
            + (f", {r.serial_drive} drive power" if r.serial_drive else ""),
            r.optimal_eval,
            r.optimal_check,
            f"C{i}",
        )
        for i, r in enumerate(res)
    ]
    n_springs = 0
    for name, ev, chk, color in curves:
        t = np.asarray(ev.history["t"])
        axes[0].plot(t, ev.history["k_tors"], color=color, lw=0.9, label=name)
        n_springs = max(n_springs, len(chk.compression))
        for i, (spring, x) in enumerate(chk.compression.items()):
            ls = SPRING_STYLES[i % 2]
            axes[1].plot(t, 1e3 * x, color=color, ls=ls, lw=0.9)
            axes[2].plot(t, 1e-3 * chk.force[spring], color=color, ls=ls, lw=0.9)
    x_max = 1e3 * sd.spring.max_compression
    axes[1].axhline(x_max, color="r", lw=0.7, ls="--", label="maximum compression x_max")
    axes[1].axhspan(1e3 * lo, 1e3 * hi, color="0.9", lw=0, zorder=0, label="OCP compression window")
    f_allow = 1e-3 * sd.force_allowed_N
    axes[2].axhline(f_allow, color="r", lw=0.7, ls="-.", label="force at the allowable stress")
    axes[2].axhline(0.0, color="r", lw=0.7, ls=":", label="zero force")
    axes[0].set_ylabel(axis_label("k_tors"))
    axes[1].set_ylabel(axis_label("compression", "mm"))
    axes[2].set_ylabel(axis_label("force", "kN"))
    for ax in axes:
        ax.set_xlabel(axis_label("t"))
    springs = tuple(
        (Line2D([], [], color="0.4", ls=SPRING_STYLES[i], lw=0.9), f"spring {i + 1}")
        for i in range(min(n_springs, 2))
        if n_springs > 1
    )
    text = title_text(f"{design} on its sized springs", fig.get_figwidth())
    if own:
        fig.suptitle(text)
        legend_below(fig, *axes, ncol=3, extra=springs)
    else:
        axes[0].set_title(text)
        for ax in axes:
            ax.legend()
    return fig


def summary_text(run: RealizableRun) -> str:
    """The printed summary of `vsaopt solve realizable-designs`."""
    doc = run.document
    from vsaopt.reports import terminal

    rows = terminal.savings_shown(doc["results"], degenerate_net=True)
    text = f"problem: {run.problem}\n\n" + terminal.table(rows, COLUMNS[:10] + ["realizable"])
    return text + "\n" + "\n".join(f"- {f}" for f in findings(doc)) + "\n"


def _write(run: RealizableRun, out: Path, *, figures: bool) -> None:
    doc = run.document
    rows = doc["results"]
    (out / "table.csv").write_text(to_csv(rows, COLUMNS, lineterminator="\r\n"))
    table = to_markdown(rows, COLUMNS, cell=_cell, empty=None) if rows else "(no rows)\n"
    (out / "table.md").write_text(table)
    springs = springs_table(doc)
    (out / "springs.md").write_text(springs)
    comp = comparison_table(doc) if doc["comparison"] else "(no comparison)\n"
    figs = []
    if figures:
        for design in {r.design for r in run.results}:
            figs += save_figure(realizable_figure(run, design), out, f"realizable_{design}")
    notes = findings(doc)
    write_timings(out, "results", rows)
    extra = {"findings": notes, "figures": sorted(figs)}
    if "motors" in doc:
        from vsaopt.reports.motors import findings as motor_findings

        refs = [r for r in rows if r.get("serial_drive") != "input"]
        extra["motor_findings"] = motor_findings(doc["motors"], refs)
    (out / "results.json").write_text(to_json(strip_timings(doc | extra)))
    body = [
        "# Designs that can carry the throw (issue 13)",
        "",
        f"Generated by `vsaopt solve {run.problem}`; numbers in table.md / table.csv / "
        "springs.md / results.json"
        + (
            ", figures realizable_<design>.png (stiffness, compressions and forces against "
            "their limits)"
            if figs
            else ""
        )
        + f". Spring sizing by vsaopt.studies.sizing (Shigley's formulas, "
        f"{doc['sizing']['settings']['material']} wire), realizability by "
        "vsaopt.closed_form.realizability on the re-evaluation grid.",
        "",
        "## Sized springs",
        "",
        springs,
        "## Baseline and optimum per design and objective",
        "",
        table,
        "## The comparison re-judged",
        "",
        comp,
        "## Findings",
        "",
    ] + [f"- {n}" for n in notes]
    if "motors" in doc:
        body += _motor_section(doc, out)
    (out / "README.md").write_text("\n".join(body) + "\n")


def _motor_section(doc: dict, out: Path) -> list[str]:
    """motors.md / motors.csv and the README's section of the motor study."""
    from vsaopt.reports import motors as mr

    m = doc["motors"]
    (out / "motors.csv").write_text(mr.csv(m))
    tab = mr.table(m)
    (out / "motors.md").write_text(tab)
    refs = [r for r in doc["results"] if r.get("serial_drive") != "input"]
    return [  # the same findings as results.json's motor_findings
        "",
        "## Driven by datasheet motors (vsaopt.studies.motor_study)",
        "",
        tab,
        "### Findings of the motor study",
        "",
        *(f"- {n}" for n in mr.findings(m, refs)),
    ]


def write_realizable(run: RealizableRun, out: Path, *, figures: bool = True) -> None:
    """Everything of a realizable-designs run into out (atomically)."""
    write_atomically(Path(out), lambda tmp: _write(run, tmp, figures=figures))
