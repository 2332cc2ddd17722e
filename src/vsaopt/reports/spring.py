"""results/spring: README (the prose, every number from the study), CSV, JSON and the
Figs. 9-10 analogues of the conical-spring study (vsaopt.reports.spring_study computes it)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from vsaopt.core.params import SpringParams
from vsaopt.physics import conical_spring as cs
from vsaopt.physics.spring import paper_law
from vsaopt.reports.common import (
    ONE_COLUMN,
    legend_below,
    new_figure,
    save_figure,
    styled,
    to_json,
)
from vsaopt.reports.labels import label
from vsaopt.reports.tables import Column, to_csv, to_markdown

CSV_FILES = ("fit_comparison", "sensitivity_n", "energies", "anchor_sensitivity")


def _md_table(rows: list[dict], cols: list[tuple[str, str, str]]) -> str:
    """A Markdown table of (key, header, format spec) columns, without the final newline."""
    columns = [Column(key, label, spec) for key, label, spec in cols]
    return to_markdown(rows, columns, empty=None)[:-1]


def _csv(rows: list[dict]) -> str:
    """CSV of rows over the union of their keys (first-seen order)."""
    keys = list(dict.fromkeys(k for row in rows for k in row))
    return to_csv(rows, keys, lineterminator="\r\n")


def _para(*parts: str) -> str:
    return textwrap.fill(" ".join(parts), 92)


def _fit_cols() -> list[tuple[str, str, str]]:
    return [
        ("case", "case", "s"),
        ("active_coils", "n", "g"),
        ("x_lo_mm", "x_lo [mm]", ".2f"),
        ("x_hi_mm", "x_hi [mm]", ".2f"),
        ("F_at_k_lo_N", "F(k_lo) [N]", ".0f"),
        ("F_at_k_hi_N", "F(k_hi) [N]", ".0f"),
        ("k_rate_N_per_m2", "k_rate [N/m^2]", ".3e"),
        ("k_rate_rel_diff", "vs paper", "+.0%"),
        ("k_offset_N_per_m", "k_offset [N/m]", ".3e"),
        ("k_offset_rel_diff", "vs paper", "+.0%"),
        ("fit_r_squared", "R^2", ".3f"),
    ]


def _range_rows(energies: list[dict]) -> list[dict]:
    rows = []
    for row in energies:
        for key in ("spring1", "spring2", "springs", "springs_deflected"):
            if f"{key}_compression_min_mm" in row:
                vals = {
                    k.removeprefix(key + "_"): v
                    for k, v in row.items()
                    if k.startswith(key + "_") and not k.startswith(key + "_deflected")
                }
                rows.append({"law": row["law"], "spring": f"{row['design']} {key}"} | vals)
    return rows


def _readme(res: dict) -> str:
    base, paper = res["fit"]["model"], res["fit"]["paper"]
    m, an = res["matching_coils"], res["anchor"]
    fit_cols = _fit_cols()
    sens_cols = (
        fit_cols[:2]
        + [
            ("r_large_mm", "R2 [mm]", ".2f"),
            ("k0_N_per_m", "k0 [N/m]", ".0f"),
            ("first_bottoming_mm", "1st bottoming [mm]", ".2f"),
        ]
        + fit_cols[2:]
    )
    e_cols = [
        ("law", "law", "s"),
        ("design", "design", "s"),
        ("energy_J", "net energy [J]", ".2f"),
        ("energy_positive_J", "positive-power energy [J]", ".2f"),
        ("link_work_J", "link work [J]", ".2f"),
        ("stored_energy_end_J", "stored at end [J]", ".2f"),
        ("energy_identity_residual_J", "identity residual [J]", ".1e"),
    ]
    r_cols = [
        ("law", "law", "s"),
        ("spring", "spring", "s"),
        ("compression_min_mm", "x min [mm]", ".2f"),
        ("compression_max_mm", "x max [mm]", ".2f"),
        ("force_min_N", "F min [N]", ".0f"),
        ("force_max_N", "F max [N]", ".0f"),
        ("fraction_negative_force", "F<0", ".0%"),
        ("fraction_outside_compression_range", "x outside 0..22.5 mm", ".0%"),
        ("fraction_negative_stiffness", "dF/dx<0", ".0%"),
    ]
    a_cols = [
        ("anchor", "anchor", "s"),
        ("anchor_compression_mm", "x_a [mm]", ".2f"),
        ("anchor_force_N", "F_a [N]", ".1f"),
        ("antagonistic_J", "antagonistic [J]", ".2f"),
        ("serial_J", "serial [J]", ".2f"),
    ]
    e = {(r["law"], r["design"]): r["energy_J"] for r in res["energies"]}
    diff = {law: e[(law, "antagonistic")] - e[(law, "serial")] for law in res["laws"]}
    off = max(abs(base["k_rate_rel_diff"]), abs(base["k_offset_rel_diff"])) > 0.1
    verdict = "does **not** reproduce" if off else "reproduces (within 10 %)"
    k_lo, k_hi = res["k_range_N_per_m"]
    e_pos = {(r["law"], r["design"]): r["energy_positive_J"] for r in res["energies"]}
    ant_c, ser_c = e[("consistent", "antagonistic")], e[("consistent", "serial")]
    same = abs(ant_c - ser_c) < 1e-6 * max(abs(ant_c), 1.0)
    f_ratio = [paper[f"F_at_k_{s}_N"] / base[f"F_at_k_{s}_N"] for s in ("lo", "hi")]
    a_j = [r["antagonistic_J"] for r in res["anchor_sensitivity"]]
    rng = {r["spring"] + " " + r["law"]: r for r in _range_rows(res["energies"])}
    out_ant = rng["antagonistic spring1 consistent"]["fraction_outside_compression_range"]
    out_ser = rng["serial springs_deflected consistent"]["fraction_outside_compression_range"]
    lines = [
        "# Conical spring of Section VI, from its Table II geometry",
        "",
        "Generated by `python -m vsaopt.reports.spring_study` (vsaopt.reports.spring_study); "
        "do not edit.",
        "",
        "## Model and assumptions",
        "",
        _para(
            "Classic conical-spring model (Wahl; SMI handbook): mean coil radius linear along",
            "the active coils, elementary-turn compliance 64 R^3 dn / (G d^4),",
            f"G = E/(2(1+nu)) = {res['G_Pa']:.4g} Pa, uniform pitch, turns bottom from the",
            "largest one. Table II diameters read as mean coil diameters",
            f"(R1 = {base['r_small_mm']:.2f} mm, R2 = {base['r_large_mm']:.2f} mm).",
        ),
        "",
        _para(
            f"**Inferred active coils: n = {base['active_coils']:g}** (not in Table II):",
            "solid height = free length - max compression = 42 - 22.5 = 19.5 mm = 6.5 wire",
            "diameters = 6.5 total coils, minus 2 inactive coils (squared-and-ground ends;",
            "squared-unground ends would give 3.5, plain ends 5.5). The 22.5 mm maximum",
            "compression is taken as the travel to solid",
            f"(gap {res['gap_mm']:.2f} mm per active turn). With the travel fixed, n only",
            "scales force and stiffness by 1/n (the first bottoming does not move).",
        ),
        "",
        f"## Eq. (17) regression over the working range, k = {k_lo:.4g} .. {k_hi:.4g} N/m",
        "",
        _para(
            "Working range: eq. (16) on Table I, 124 .. 549 Nm/rad, r = 0.05 m; the",
            "model's dF/dx is sampled uniformly in x between the compressions where it",
            "equals these two stiffnesses, and fitted by least squares.",
        ),
        "",
        _md_table([paper, base], fit_cols),
        "",
        _para(
            f"The analytic model {verdict} the paper's fit: k_rate",
            f"{base['k_rate_rel_diff']:+.0%}, k_offset {base['k_offset_rel_diff']:+.0%}.",
            f"It spans the working range at {base['x_lo_mm']:.1f} .. {base['x_hi_mm']:.1f} mm",
            f"(paper: {paper['x_lo_mm']:.1f} .. {paper['x_hi_mm']:.1f} mm) with forces",
            f"{base['F_at_k_lo_N']:.0f} .. {base['F_at_k_hi_N']:.0f} N (the paper's",
            f"F = x k(x): {paper['F_at_k_lo_N']:.0f} .. {paper['F_at_k_hi_N']:.0f} N, i.e.",
            f"{f_ratio[0]:.1f}x and {f_ratio[1]:.1f}x the model's at equal stiffness). Its",
            f"stiffness is convex, not linear (R^2 = {base['fit_r_squared']:.3f}), and diverges",
            "at solid, where the paper's line stops at 110 kN/m. To get the paper's ratio",
            f"x_hi/x_lo the model needs n = {m['active_coils']:.1f} active coils and a travel",
            f"of {m['travel_mm']:.1f} mm, i.e. a free length of",
            f"{m['free_length_needed_mm']:.0f} mm instead of",
            f"{m['free_length_table_ii_mm']:.0f} mm: within this model no uniform-pitch spring",
            "with the Table II diameters and free length reproduces eq. (17). Possible",
            "reasons: the FEM spring differs from the",
            "table (coil count, pitch distribution, end coils, meaning of D_o/D_i), the FEM",
            "includes effects this model ignores (contact, helix angle, end transition), or",
            "22.5 mm is not the travel to solid.",
        ),
        "",
        "## Sensitivity to the coil count (and to the diameters' reading)",
        "",
        _md_table(res["sensitivity"], sens_cols),
        "",
        "## Baseline energies: paper's law vs consistent law",
        "",
        _para(
            f"Release speed {res['release_speed_rad_per_s']:.4f} rad/s, calibrated so that",
            "the serial design with the paper's law spends 19 J (Table III), by",
            f"`{res['release_speed_source']}`; held fixed for the other laws (same throw, same",
            "Table I stiffness profile, exact step work, output drive).",
        ),
        "",
        _para(
            "`consistent`: F = F_a + integral of eq. (17), so dF/dx = k(x) exactly; anchor",
            f"matched in stiffness: at k = {an['stiffness_N_per_m']:.4g} N/m (Table I phase",
            "2, 252 Nm/rad) the law's compression is eq. (18),",
            f"{an['compression_mm']:.3f} mm, and its force is the model's force at that",
            f"stiffness, {an['force_N']:.1f} N (the paper's law gives",
            f"{an['paper_force_N']:.1f} N there). `model-line`: the same construction on the",
            "model's own regression line, anchored at the model's compression and force for",
            "that stiffness.",
        ),
        "",
        _md_table(res["energies"], e_cols),
        "",
        _para(
            "Antagonistic minus serial (net energy): "
            + ", ".join(f"{diff[law]:+.2f} J ({law} law)" for law in res["laws"])
            + "; paper, Table III: 26.5 - 19 = +7.5 J."
        ),
        "",
        "### What the consistent law changes in the paper's conclusion",
        "",
        _para(
            f"With the consistent law both designs spend {ant_c:.2f} J and {ser_c:.2f} J:",
            "the same net energy" if same else "different net energies",
            "(for every anchor tried below, "
            f"{min(a_j):.2f} .. {max(a_j):.2f} J). The throw starts and ends at rest with",
            "zero torque; there eq. (8) puts both antagonistic springs at the serial preload",
            "x_pre of eq. (18) when dF/dx = k(x), so both designs' net input is the same",
            "spring-energy change 2 [U(x_pre,end) - U(x_pre,start)] plus the same link work.",
            "The paper's 7.5 J, energy left in the antagonistic springs, does not survive a",
            "law whose stiffness is its eq. (17): it is not a property of the antagonistic",
            "arrangement. With the paper's law F = x k(x), eq. (6) (dF/dx = 2 k_rate x +",
            "k_offset) puts each antagonistic spring at rest at x_pre/2,",
            f"{paper['x_lo_mm'] / 2:.1f} .. {paper['x_hi_mm'] / 2:.1f} mm, where",
            "F < 0 and U < 0; this reproduction then gives",
            f"{e[('paper', 'antagonistic')]:.2f} J for the antagonistic design, not 26.5 J.",
            "Positive-power energies (motors that do not recover energy) do differ: "
            + ", ".join(
                f"{e_pos[(law, d)]:.2f} J {d}"
                for law in ("consistent",)
                for d in ("antagonistic", "serial")
            )
            + " with the consistent law.",
        ),
        "",
        _para(
            "Caveat for every law: the deflection r T/k_tors that the throw's torques need",
            "exceeds the spring's travel. With the consistent law the antagonistic spring 1",
            f"is outside 0 .. 22.5 mm {out_ant:.0%} of the time, the serial springs (preload",
            f"plus deflection) {out_ser:.0%}; below 17.9 mm the paper's line gives dF/dx < 0.",
            "The Table II spring cannot carry this throw at the Table I stiffness as modelled;",
            "the energies compare the laws, not a realisable actuator.",
        ),
        "",
        "Spring ranges over the throw (`springs_deflected`: the serial springs at",
        "x_pre +- r T/k_tors, the deflection that the evaluation's `springs` range, preload",
        "only, leaves out):",
        "",
        _md_table(_range_rows(res["energies"]), r_cols),
        "",
        "Energies with other anchors of the consistent law:",
        "",
        _md_table(res["anchor_sensitivity"], a_cols),
        "",
        _para("Files: " + ", ".join(res["files"]) + "."),
        "",
    ]
    return "\n".join(lines)


def _legend(fig, ax, own: bool) -> None:
    if own:
        legend_below(fig, ax, ncol=2)
    else:
        ax.legend(loc="upper left")


@styled
def force_figure(base: cs.ConicalSpring, p: SpringParams, law, *, ax=None):
    """Force against compression (cf. Fig. 9): the analytic model for three coil counts,
    the paper's law F = x k(x) and the consistent law; into ``ax`` or a new figure."""
    own = ax is None
    fig, ax = new_figure(figsize=(ONE_COLUMN, 3.2)) if own else (ax.figure, ax)
    xs = _working_compressions(p)
    for n, style in ((3.5, ":"), (4.5, "-"), (5.5, "--")):
        s = cs.table_ii_spring(n)
        x = np.linspace(0.0, s.travel * 0.9995, 1500)
        f, _k = s.state(x)
        ax.plot(x * 1e3, f, style, color="C0", label=f"analytic model, n = {n:g}")
    ax.plot(xs * 1e3, paper_law(p).force(xs), color="k", lw=2, label="paper law F = x k(x)")
    ax.plot(xs * 1e3, law.force(xs), color="C2", lw=2, label="consistent law (model anchor)")
    ax.set(
        xlabel=label("compression", "mm"),
        ylabel=label("force"),
        ylim=(0, 2600),
        title="Conical spring of Table II: force",
    )
    ax.grid(alpha=0.3)
    _legend(fig, ax, own)
    return fig


@styled
def stiffness_figure(base: cs.ConicalSpring, p: SpringParams, *, ax=None):
    """Stiffness dF/dx against compression (cf. Fig. 10): the analytic model, its eq. (17)
    regression and the paper's line; into ``ax`` or a new figure."""
    own = ax is None
    fig, ax = new_figure(figsize=(ONE_COLUMN, 3.2)) if own else (ax.figure, ax)
    k_lo, k_hi = cs.working_stiffness_range()
    xs = _working_compressions(p)
    fit = cs.working_range_fit(base)
    for n, style in ((3.5, ":"), (4.5, "-"), (5.5, "--")):
        s = cs.table_ii_spring(n)
        x = np.linspace(0.0, s.travel * 0.9995, 1500)
        _f, k = s.state(x)
        ax.plot(x * 1e3, k * 1e-3, style, color="C0", label=f"analytic model, n = {n:g}")
    xf = np.linspace(fit.x_lo, fit.x_hi, 50)
    ax.plot(
        xf * 1e3,
        (fit.k_rate * xf + fit.k_offset) * 1e-3,
        color="C3",
        lw=2,
        label=f"model fit, n = {base.active_coils:g}",
    )
    ax.plot(xs * 1e3, (p.k_rate * xs + p.k_offset) * 1e-3, color="k", lw=2, label="paper eq. (17)")
    for k in (k_lo, k_hi):
        ax.axhline(k * 1e-3, color="0.6", lw=0.8, ls="--")
    ax.set(
        xlabel=label("compression", "mm"),
        ylabel=label("stiffness", "kN/m"),
        ylim=(0, 250),
        title="Conical spring of Table II: stiffness",
    )
    ax.grid(alpha=0.3)
    _legend(fig, ax, own)
    return fig


def _working_compressions(p: SpringParams) -> np.ndarray:
    """100 compressions across the working range on the paper's line (eq. (18))."""
    k_lo, k_hi = cs.working_stiffness_range()
    xp = np.array([(k - p.k_offset) / p.k_rate for k in (k_lo, k_hi)])
    return np.linspace(xp[0], xp[1], 100)


def write_figures(out_dir: Path, base: cs.ConicalSpring, p: SpringParams, law) -> list[str]:
    """fig09_force and fig10_stiffness (PNG and PDF); returns the file names."""
    files = save_figure(force_figure(base, p, law), out_dir, "fig09_force")
    return files + save_figure(stiffness_figure(base, p), out_dir, "fig10_stiffness")


def write_spring(res: dict, base: cs.ConicalSpring, law, out_dir: Path, *, figures=True) -> dict:
    """README.md, the CSV files, spring_report.json and (with ``figures``) the figures of
    the study ``res`` (vsaopt.reports.spring_study.spring_study) into out_dir; returns res with
    its ``figures`` and ``files``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figs = write_figures(out_dir, base, SpringParams(), law) if figures else []
    res = res | {"figures": figs}
    res["files"] = [
        "README.md",
        *(f"{n}.csv" for n in CSV_FILES),
        "curve.csv",
        "spring_report.json",
        *figs,
    ]
    (out_dir / "fit_comparison.csv").write_text(_csv([res["fit"]["paper"], res["fit"]["model"]]))
    (out_dir / "sensitivity_n.csv").write_text(_csv(res["sensitivity"]))
    (out_dir / "energies.csv").write_text(_csv(res["energies"]))
    (out_dir / "anchor_sensitivity.csv").write_text(_csv(res["anchor_sensitivity"]))
    x = np.linspace(0.0, base.travel * 0.9995, 400)
    f, k = base.state(x)
    curve = [{"x_mm": a * 1e3, "F_N": b, "k_N_per_m": c} for a, b, c in zip(x, f, k, strict=True)]
    (out_dir / "curve.csv").write_text(_csv(curve))
    (out_dir / "spring_report.json").write_text(to_json(res))
    (out_dir / "README.md").write_text(_readme(res))
    return res
