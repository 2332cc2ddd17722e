"""Report on the conical spring of Section VI and on the consistent spring law.

``write_spring_report(out_dir)`` computes the analytic conical-spring model of Table II
(vsaopt.conical_spring), its Figs. 9-10 analogues, the eq. (17) regression over the
working range next to the paper's values, the sensitivity to the inferred coil count, and
the baseline energies of both designs with the paper's law and with the consistent law
anchored on the model. Usage: ``python -m vsaopt.spring_report [OUT_DIR]``
(default results/spring).
"""

from __future__ import annotations

import csv
import json
import sys
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsaopt import conical_spring as cs  # noqa: E402
from vsaopt.evaluate import DESIGNS, Model, evaluate, range_report  # noqa: E402
from vsaopt.params import TABLE_I_STIFFNESS, TABLE_III_ENERGY, ActuatorParams, SpringParams  # noqa: E402
from vsaopt.spring import consistent_law, paper_law  # noqa: E402
from vsaopt.stiffness import identify_stiffness  # noqa: E402
from vsaopt.throw import ThrowParams, reconstruct_throw  # noqa: E402

N_SENSITIVITY = (3.5, 4.0, 4.5, 5.0, 5.5)
GRID = 4001
CSV_FILES = ("fit_comparison", "sensitivity_n", "energies", "anchor_sensitivity")


def _rel(a: float, b: float) -> float:
    return (a - b) / abs(b)


def _fit_row(label: str, spring: cs.ConicalSpring, p: SpringParams) -> dict:
    fit = cs.working_range_fit(spring)
    k_lo, k_hi = cs.working_stiffness_range()
    f_lo, f_hi = spring.force_at_stiffness([k_lo, k_hi])
    x1, f1 = spring.first_bottoming
    return {
        "case": label,
        "active_coils": spring.active_coils,
        "r_small_mm": spring.r_small * 1e3,
        "r_large_mm": spring.r_large * 1e3,
        "k0_N_per_m": spring.initial_stiffness,
        "first_bottoming_mm": x1 * 1e3,
        "first_bottoming_N": f1,
        "solid_force_N": spring.solid_force,
        "x_lo_mm": fit.x_lo * 1e3,
        "x_hi_mm": fit.x_hi * 1e3,
        "F_at_k_lo_N": float(f_lo),
        "F_at_k_hi_N": float(f_hi),
        "k_rate_N_per_m2": fit.k_rate,
        "k_offset_N_per_m": fit.k_offset,
        "k_rate_rel_diff": _rel(fit.k_rate, p.k_rate),
        "k_offset_rel_diff": _rel(fit.k_offset, p.k_offset),
        "fit_r_squared": fit.r_squared,
        "fit_max_abs_residual_N_per_m": fit.max_abs_residual,
        "coils_nest": spring.coils_nest,
    }


def _paper_row(p: SpringParams) -> dict:
    k_lo, k_hi = cs.working_stiffness_range()
    x_lo, x_hi = ((k - p.k_offset) / p.k_rate for k in (k_lo, k_hi))
    law = paper_law(p)
    return {
        "case": "paper (FEM fit, Section VI)",
        "x_lo_mm": x_lo * 1e3,
        "x_hi_mm": x_hi * 1e3,
        "F_at_k_lo_N": float(law.force(x_lo)),
        "F_at_k_hi_N": float(law.force(x_hi)),
        "k_rate_N_per_m2": p.k_rate,
        "k_offset_N_per_m": p.k_offset,
    }


def matching_coil_count(lo: float = 1.0, hi: float = 200.0) -> dict:
    """Active coils at which the model's working range has the paper's width ratio
    x_hi/x_lo (eq. (18) on the paper's line), and the travel that then puts it at the
    paper's compressions: the geometry the model would need to reproduce eq. (17)."""
    p = SpringParams()
    k_lo, k_hi = cs.working_stiffness_range()
    x_lo_p, x_hi_p = ((k - p.k_offset) / p.k_rate for k in (k_lo, k_hi))
    target = x_hi_p / x_lo_p

    def ratio(n: float) -> float:
        a, b = cs.table_ii_spring(n).compression_for_stiffness([k_lo, k_hi])
        return b / a

    for _ in range(100):  # ratio(n) decreases with n
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ratio(mid) > target else (lo, mid)
    n = 0.5 * (lo + hi)
    x_lo = cs.table_ii_spring(n).compression_for_stiffness(k_lo)[0]
    travel = cs.TABLE_II["max_compression_m"] * x_lo_p / x_lo
    d = cs.TABLE_II["wire_diameter_m"]
    return {
        "active_coils": n,
        "travel_mm": travel * 1e3,
        "free_length_needed_mm": (travel + (n + 2.0) * d) * 1e3,
        "free_length_table_ii_mm": cs.TABLE_II["free_length_m"] * 1e3,
    }


def _release_speed() -> tuple[float, str]:
    try:
        from vsaopt.baseline import calibrate_release_speed
    except ImportError:
        return _bisect_release_speed(), "vsaopt.spring_report bisection"
    return calibrate_release_speed("serial", TABLE_III_ENERGY["serial"], n=GRID), (
        "vsaopt.baseline.calibrate_release_speed"
    )


def _bisect_release_speed(lo: float = 5.0, hi: float = 120.0) -> float:
    """Fallback: serial energy with the paper's law equal to Table III (19 J)."""

    def gap(w: float) -> float:
        return _evaluations(w, Model())["serial"].totals["energy_J"] - TABLE_III_ENERGY["serial"]

    g_lo = gap(lo)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = gap(mid)
        lo, hi, g_lo = (mid, hi, g) if (g < 0) == (g_lo < 0) else (lo, mid, g_lo)
    return 0.5 * (lo + hi)


def _evaluations(w: float, model: Model) -> dict:
    traj = reconstruct_throw(ThrowParams(release_speed=w))
    prof = identify_stiffness(traj).profile(traj.t_start, traj.t_end)
    return {d: evaluate(d, traj, prof, model, n=GRID) for d in DESIGNS}


TOTAL_KEYS = (
    "energy_J",
    "energy_positive_J",
    "energy_absolute_J",
    "link_work_J",
    "stored_energy_end_J",
    "step_work_J",
    "energy_identity_residual_J",
)


def _energy_rows(w: float, laws: dict) -> list[dict]:
    rows = []
    for name, law in laws.items():
        for design, ev in _evaluations(w, Model(law=law)).items():
            row = {"law": name, "design": design}
            row |= {k: ev.totals[k] for k in TOTAL_KEYS}
            row |= {k: v for k, v in ev.totals.items() if k.startswith("work_")}
            row |= ev.spring_range
            h = ev.history
            if design == "serial":
                r = ActuatorParams().pulley_radius
                dx = r * h["torque"] / h["k_tors"]
                x = np.concatenate([h["x_tune"] + dx, h["x_tune"] - dx])
                row |= _range("springs_deflected", x, law)
                row |= _range("springs", h["x_tune"], law, stiffness_only=True)
            else:
                row |= _range("spring1", h["x1"], law, stiffness_only=True)
                row |= _range("spring2", h["x2"], law, stiffness_only=True)
            rows.append(row)
    return rows


def _range(name: str, x: np.ndarray, law, *, stiffness_only: bool = False) -> dict:
    """Compression, force and tangent-stiffness range of one spring (evaluate.range_report)."""
    out = range_report(name, x, law.force(x), law)
    if stiffness_only:
        return {k: v for k, v in out.items() if k.endswith("negative_stiffness")}
    return out


def model_line_law(spring: cs.ConicalSpring) -> object:
    """Consistent law on the model's own eq. (17) regression, anchored on the model."""
    fit = cs.working_range_fit(spring)
    p = SpringParams(fit.k_rate, fit.k_offset, spring.travel)
    k_a = cs.default_anchor_stiffness()
    x_a = float(spring.compression_for_stiffness(k_a)[0])
    return consistent_law(p, anchor_compression=x_a, anchor_force=float(spring.force(x_a)[0]))


def _anchor_rows(w: float) -> list[dict]:
    """Energies with the consistent law anchored at each Table I stiffness, and with the
    anchor taken from the n = 3.5 and 5.5 models."""
    r, p = ActuatorParams().pulley_radius, SpringParams()
    cases = [
        (f"k_tors {kt:g} Nm/rad, n=4.5", cs.table_ii_spring(), kt / (2 * r * r))
        for kt in TABLE_I_STIFFNESS
    ]
    cases += [
        (
            f"k_tors {TABLE_I_STIFFNESS[1]:g} Nm/rad, n={n:g}",
            cs.table_ii_spring(n),
            cs.default_anchor_stiffness(),
        )
        for n in (3.5, 5.5)
    ]
    rows = []
    for label, spring, k_a in cases:
        law = cs.consistent_law_from_model(spring, anchor_stiffness=k_a)
        ev = _evaluations(w, Model(law=law))
        rows.append(
            {
                "anchor": label,
                "anchor_compression_mm": (k_a - p.k_offset) / p.k_rate * 1e3,
                "anchor_force_N": float(law.force((k_a - p.k_offset) / p.k_rate)),
                "antagonistic_J": ev["antagonistic"].totals["energy_J"],
                "serial_J": ev["serial"].totals["energy_J"],
            }
        )
    return rows


def _write_csv(path: Path, rows: list[dict]) -> None:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    with path.open("w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)


def _save(fig, out_dir: Path, stem: str) -> list[str]:
    names = []
    for ext, meta in (("png", {"Software": None}), ("pdf", {"CreationDate": None})):
        fig.savefig(out_dir / f"{stem}.{ext}", dpi=150, metadata=meta)
        names.append(f"{stem}.{ext}")
    plt.close(fig)
    return names


def _figures(out_dir: Path, base: cs.ConicalSpring, p: SpringParams, law) -> list[str]:
    k_lo, k_hi = cs.working_stiffness_range()
    xp = np.array([(k - p.k_offset) / p.k_rate for k in (k_lo, k_hi)])
    xs = np.linspace(xp[0], xp[1], 100)
    fit = cs.working_range_fit(base)
    fig9, ax9 = plt.subplots(figsize=(6.4, 4.2))
    fig10, ax10 = plt.subplots(figsize=(6.4, 4.2))
    for n, style in ((3.5, ":"), (4.5, "-"), (5.5, "--")):
        s = cs.table_ii_spring(n)
        x = np.linspace(0.0, s.travel * 0.9995, 1500)
        f, k = s.state(x)
        ax9.plot(x * 1e3, f, style, color="C0", label=f"analytic model, n = {n:g}")
        ax10.plot(x * 1e3, k * 1e-3, style, color="C0", label=f"analytic model, n = {n:g}")
    xf = np.linspace(fit.x_lo, fit.x_hi, 50)
    ax10.plot(
        xf * 1e3,
        (fit.k_rate * xf + fit.k_offset) * 1e-3,
        color="C3",
        lw=2,
        label=f"model fit, n = {base.active_coils:g}",
    )
    ax10.plot(
        xs * 1e3, (p.k_rate * xs + p.k_offset) * 1e-3, color="k", lw=2, label="paper eq. (17)"
    )
    ax9.plot(xs * 1e3, paper_law(p).force(xs), color="k", lw=2, label="paper law F = x k(x)")
    ax9.plot(xs * 1e3, law.force(xs), color="C2", lw=2, label="consistent law (model anchor)")
    for k in (k_lo, k_hi):
        ax10.axhline(k * 1e-3, color="0.6", lw=0.8, ls="--")
    ax9.set(
        xlabel="compression [mm]",
        ylabel="force [N]",
        ylim=(0, 2600),
        title="Conical spring, Table II: force (cf. Fig. 9)",
    )
    ax10.set(
        xlabel="compression [mm]",
        ylabel="stiffness dF/dx [kN/m]",
        ylim=(0, 250),
        title="Conical spring, Table II: stiffness (cf. Fig. 10)",
    )
    for ax in (ax9, ax10):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    return _save(fig9, out_dir, "fig09_force") + _save(fig10, out_dir, "fig10_stiffness")


def _md_table(rows: list[dict], cols: list[tuple[str, str, str]]) -> str:
    head = "| " + " | ".join(c[1] for c in cols) + " |"
    sep = "|" + "|".join("---" for _ in cols) + "|"
    body = [
        "| " + " | ".join(format(r.get(c[0], ""), c[2]) if c[0] in r else "" for c in cols) + " |"
        for r in rows
    ]
    return "\n".join([head, sep, *body])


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
        "Generated by `python -m vsaopt.spring_report` (vsaopt.spring_report); do not edit.",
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


def _compute() -> tuple[dict, cs.ConicalSpring, object]:
    """Everything the report shows as plain data, the base spring and the consistent law."""
    p = SpringParams()
    base = cs.table_ii_spring()
    sens = [_fit_row(f"n = {n:g}", cs.table_ii_spring(n), p) for n in N_SENSITIVITY]
    sens.append(_fit_row("outer diameters, n = 4.5", cs.table_ii_spring(diameters="outer"), p))
    law = cs.consistent_law_from_model(base, p)
    k_a = cs.default_anchor_stiffness()
    x_a = (k_a - p.k_offset) / p.k_rate
    w, source = _release_speed()
    laws = {"paper": paper_law(p), "consistent": law, "model-line": model_line_law(base)}
    return (
        {
            "G_Pa": base.shear_modulus,
            "gap_mm": base.gap_per_coil * 1e3,
            "k_range_N_per_m": list(cs.working_stiffness_range()),
            "fit": {"paper": _paper_row(p), "model": _fit_row("analytic model", base, p)},
            "sensitivity": sens,
            "matching_coils": matching_coil_count(),
            "anchor": {
                "stiffness_N_per_m": k_a,
                "compression_mm": x_a * 1e3,
                "force_N": float(law.force(x_a)),
                "paper_force_N": float(paper_law(p).force(x_a)),
                "law": {"a": law.a, "b": law.b, "c": law.c},
            },
            "release_speed_rad_per_s": w,
            "release_speed_source": source,
            "laws": list(laws),
            "energies": _energy_rows(w, laws),
            "anchor_sensitivity": _anchor_rows(w),
            "paper_table_iii_J": TABLE_III_ENERGY,
        },
        base,
        law,
    )


def write_spring_report(out_dir: Path) -> dict:
    """Compute the report and write README.md, CSV, JSON and PNG/PDF figures to out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    res, base, law = _compute()
    res["figures"] = _figures(out_dir, base, SpringParams(), law)
    res["files"] = [
        "README.md",
        *(f"{n}.csv" for n in CSV_FILES),
        "curve.csv",
        "spring_report.json",
        *res["figures"],
    ]
    _write_csv(out_dir / "fit_comparison.csv", [res["fit"]["paper"], res["fit"]["model"]])
    _write_csv(out_dir / "sensitivity_n.csv", res["sensitivity"])
    _write_csv(out_dir / "energies.csv", res["energies"])
    _write_csv(out_dir / "anchor_sensitivity.csv", res["anchor_sensitivity"])
    x = np.linspace(0.0, base.travel * 0.9995, 400)
    f, k = base.state(x)
    _write_csv(
        out_dir / "curve.csv",
        [{"x_mm": a * 1e3, "F_N": b, "k_N_per_m": c} for a, b, c in zip(x, f, k, strict=True)],
    )
    (out_dir / "spring_report.json").write_text(json.dumps(res, indent=2) + "\n")
    (out_dir / "README.md").write_text(_readme(res))
    return res


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else Path("results/spring")
    res = write_spring_report(out)
    m, p = res["fit"]["model"], res["fit"]["paper"]
    print(
        f"wrote {out}: k_rate {m['k_rate_N_per_m2']:.3e} (paper {p['k_rate_N_per_m2']:.1e}), "
        f"k_offset {m['k_offset_N_per_m']:.3e} (paper {p['k_offset_N_per_m']:.1e})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
