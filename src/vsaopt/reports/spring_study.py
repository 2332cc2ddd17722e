"""The conical spring of Section VI and the consistent spring law: the study.

``spring_study()`` computes the analytic conical-spring model of Table II
(vsaopt.physics.conical_spring), the eq. (17) regression over the working range next to the
paper's values, the sensitivity to the inferred coil count, and the baseline energies of
both designs with the paper's law and with the consistent law anchored on the model;
vsaopt.reports.spring writes it (README, CSV, JSON, Figs. 9-10 analogues).
``write_spring_report(out_dir)`` does both. Usage: ``python -m vsaopt.reports.spring_study
[OUT_DIR]`` (default results/spring).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from vsaopt.closed_form.evaluate import DESIGNS, Model, evaluate, range_report
from vsaopt.core.params import TABLE_I_STIFFNESS, TABLE_III_ENERGY, ActuatorParams, SpringParams
from vsaopt.physics import conical_spring as cs
from vsaopt.physics.designs import get_design
from vsaopt.physics.spring import consistent_law, paper_law
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.studies.baseline import calibrate_release_speed
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

N_SENSITIVITY = (3.5, 4.0, 4.5, 5.0, 5.5)
GRID = 4001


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
    """The serial energy with the paper's law equal to Table III (19 J), and its source."""
    w = calibrate_release_speed("serial", TABLE_III_ENERGY["serial"], n=GRID)
    return w, "vsaopt.studies.baseline.calibrate_release_speed"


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
            pk = get_design(design).preload_key
            if pk is not None:
                r = ActuatorParams().pulley_radius
                dx = r * h["torque"] / h["k_tors"]
                x = np.concatenate([h[pk] + dx, h[pk] - dx])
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


def spring_study() -> tuple[dict, cs.ConicalSpring, object]:
    """The study as plain data (what README and JSON show), the base spring and the
    consistent law anchored on it."""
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


def write_spring_report(out_dir: Path, *, figures: bool = True) -> dict:
    """Compute the study and write README.md, CSV, JSON and PNG/PDF figures to out_dir."""
    from vsaopt.reports.spring import write_spring

    res, base, law = spring_study()
    return write_spring(res, base, law, out_dir, figures=figures)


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
