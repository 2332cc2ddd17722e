"""Sizing springs and pulley radius so that the Table I profile is realizable (issue 13, item 3).

What is sized: for each design, a bank of ``count`` identical conical helical compression
springs side by side per side of the design (vsaopt.physics.spring_design.SpringBank; both sides
equal) and the pulley radius r, minimising the mass of the springs, such
that along the reconstructed throw with the Table I stiffness (vsaopt.studies.baseline, calibrated
as the paper baseline) every spring stays within [0, max compression], its force >= 0 and
its Wahl-corrected stress <= the static allowable (vsaopt.closed_form.realizability). The model is
the
paper's, with the spring's *consistent* quadratic law (dF/dx = k_rate x + k_offset fitted
to the spring's rate over the compressions actually used, as the paper fits Fig. 10,
vsaopt.physics.spring_design.fit_quadratic_law); the fit's force error is a constraint too
(``max_fit_error``), and the law must be increasing over the compressions used (a spring's
rate is positive), so that the quadratic law the models use stays a fair image of the
spring. A cylindrical spring has a constant rate and cannot tune the stiffness at all (the
preload would not change k_tors), so only conical springs are searched.

Why the duty is the same for both designs: with a quadratic law, eq. (6) gives each
antagonistic spring the rate k_tors / (2 r^2) at the mean compression S/2 and
x1,2 = S/2 -/+ r T / k_tors exactly (T = r (F1 - F2)); the serial springs sit at the
preload of eq. (19), where the law's rate is the same k_tors / (2 r^2), deflected by
-/+ r T / k_tors (eq. 14). With the consistent law S/2 and the serial preload coincide, so
both designs load their springs identically and the sizing gives both the same spring;
they differ in energy (the antagonistic drives exchange work, see
vsaopt.closed_form.realizability.drive_exchange). The search is nevertheless run per design, on that
design's own evaluation, and the sized spring is verified on it.

The search (deterministic; its counts and time are in the result):

1. Shape: the compression conditions depend on the spring only through its rate curve
   normalised by its travel, i.e. on beta = D_small / D_large, s = k0 / k_min (k0 the
   initial rate, k_min = min k_tors / (2 r^2)) and rho = r / travel. For each (beta, s) of
   a grid, every rho of a geometric grid (0.04 .. 0.5, 24 values) that keeps every spring in
   range with F >= 0, the law increasing and the fit within ``max_fit_error`` is kept.
2. Size: for every feasible (beta, s, rho), every pulley radius r, wire diameter d
   (preferred sizes within the material's range), index C = D_large / d and springs per
   side of the grids (each spring of a bank carries 1/count of the rate and the force),
   the active coils follow from k0 (conical rate formula) and the travel from rho;
   candidates that break the geometric rules (n_min <= n <= n_max, C_small >= c_small_min,
   nesting coils, buckling by the rule ``buckling``) are dropped, the rest sorted by mass
   and checked for stress in that order: the first that passes is the lightest of the grid.
3. Refinement: a finer grid around the best (beta, s, rho, r, C), its count held.
4. Verification: the sized spring in the full closed-form evaluation on a finer time grid
   than the search's, with vsaopt.closed_form.realizability.

Not the OCP's decision variables: an outer search is cheaper here (each candidate needs a
law fit and a closed-form check, milliseconds) and the later OCP can take the result as
its fixed spring.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from vsaopt.closed_form.evaluate import DESIGNS, evaluate
from vsaopt.closed_form.realizability import realizability
from vsaopt.core.params import ActuatorParams
from vsaopt.physics.spring_design import HelicalSpring, SpringBank
from vsaopt.specs.sizing import SizingSettings
from vsaopt.studies.baseline import BaselineSpec, run_baseline
from vsaopt.studies.sizing_screen import (
    PREFERRED_WIRE_MM,
    Duty,
    candidates,
    conical_spring_for,
    duty_from,
    feasible_shapes,
    screen,
)

__all__ = [
    "Duty",
    "DesignSizing",
    "SizingResult",
    "SizingSettings",
    "duty_from",
    "size_design",
    "size_springs",
]


@dataclass(frozen=True)
class DesignSizing:
    """The sized spring and pulley of one design, verified."""

    design: str
    found: bool
    spring: HelicalSpring | None
    pulley_radius: float | None
    fit: object
    realizability: dict
    energies: dict
    shape: dict
    binding: str

    def to_dict(self) -> dict:
        out = {"design": self.design, "found": self.found, "binding": self.binding}
        if not self.found:
            out["closest_candidate"] = self.shape.get("closest", {})
        if self.found:
            law = self.fit.law
            rz = self.realizability
            used = (1e-3 * rz["min_compression_mm"], 1e-3 * rz["max_compression_mm"])
            out |= {
                "spring": self.spring.to_dict(),
                "spring_mass_kg": 2.0 * float(self.spring.mass),
                "pulley_radius_m": self.pulley_radius,
                "law": self.fit.to_dict(),
                # the bank's rate dF/dx over the compressions the verified motion uses
                "spring_rate_range_N_per_mm": [
                    float(law.tangent_stiffness(x)) * 1e-3 for x in used
                ],
                "shape": self.shape,
            }
        return out | self.realizability | self.energies


@dataclass(frozen=True)
class SizingResult:
    """Per-design sizing, the search's counts and wall time."""

    designs: dict
    settings: dict
    search: dict

    def to_dict(self) -> dict:
        return {
            "designs": {k: v.to_dict() for k, v in self.designs.items()},
            "settings": self.settings,
            "search": self.search,
        }


def _refined(values, best, factor=0.5):
    v = sorted(values)
    i = v.index(best)
    lo = v[i - 1] if i > 0 else best
    hi = v[i + 1] if i + 1 < len(v) else best
    pts = np.unique(np.concatenate([np.linspace(lo, best, 4), np.linspace(best, hi, 4)]))
    return tuple(float(p) for p in pts)


def _search(duty, st, betas, s_values, rhos, radii, c_grid, k_min, stats):
    shapes, count = feasible_shapes(duty, st, betas, s_values, rhos, k_min)
    stats["shape_screens"] += count
    stats["feasible_shapes"] += len(shapes)
    mat = st.material
    wires = [w * 1e-3 for w in PREFERRED_WIRE_MM if mat.d_min <= w * 1e-3 <= mat.d_max]
    rows, closest = candidates(shapes, st, radii, wires, c_grid, k_min)
    if closest["stress_ratio"] < stats["closest"].get("stress_ratio", np.inf):
        stats["closest"] = closest
    stats["size_candidates"] += (
        len(shapes) * len(radii) * len(wires) * len(c_grid) * len(st.parallel_counts)
    )
    for _mass, sh, r, d, c, n, count in rows:
        _, _, free = conical_spring_for(
            r,
            sh.beta,
            sh.s,
            sh.rho,
            d,
            c,
            k_min,
            st.material,
            st.end_type,
            st.clash_allowance,
            count,
        )
        one = HelicalSpring(
            d, sh.beta * c * d, c * d, n, free, st.end_type, st.material, st.clash_allowance
        )
        sp = SpringBank(one, count)
        sc = screen(sp, r, duty, max_fit_error=st.max_fit_error)
        stats["full_screens"] += 1
        if sc.feasible:
            return sp, r, sh, sc, c
        if stats["full_screens"] > 2000:
            break
    return None


def size_design(design: str, settings: SizingSettings | None = None, baseline=None):
    """Size one design (see the module doc); returns (DesignSizing, search stats)."""
    st = settings or SizingSettings()
    base = baseline or run_baseline(BaselineSpec())
    k_min = float(min(base.profile.values))
    ev = evaluate(design, base.trajectory, base.profile, base.spec.model, n=st.search_grid_points)
    duty = duty_from(ev)
    stats = {
        "shape_screens": 0,
        "feasible_shapes": 0,
        "size_candidates": 0,
        "full_screens": 0,
        "closest": {},
    }
    rhos = tuple(float(v) for v in np.geomspace(0.04, 0.5, 24))
    found = _search(duty, st, st.betas, st.s_values, rhos, st.radii, st.c_large, k_min, stats)
    if found and st.refine:
        sp, r, sh, sc, c = found
        better = _search(
            duty,
            dataclasses.replace(st, parallel_counts=(sp.count,)),
            _refined(st.betas, sh.beta),
            _refined(st.s_values, sh.s),
            tuple(float(v) for v in np.linspace(sh.rho * 0.9, sh.rho * 1.3, 9)),
            _refined(st.radii, r),
            _refined(st.c_large, c),
            k_min,
            stats,
        )
        if better and better[0].mass < sp.mass:
            found = better
    if not found:
        c = stats["closest"]
        if not stats["feasible_shapes"]:
            why = "travel: no (beta, s, rho) keeps the springs in range with F >= 0 and the fit"
        elif not c:
            why = "geometry: no candidate meets the coil-count, index, nesting, buckling rules"
        else:
            why = (
                f"stress: the least-stressed candidate that meets every other condition reaches "
                f"{c['stress_ratio']:.3g} times the allowable"
            )
        return DesignSizing(design, False, None, None, None, {}, {}, {"closest": c}, why), stats
    sp, r, sh, sc, _ = found
    # verification: the full closed-form evaluation on a finer grid, the searched law held
    model = dataclasses.replace(base.spec.model, actuator=ActuatorParams(r), law=sc.fit.law)
    fine = evaluate(design, base.trajectory, base.profile, model, n=st.verify_grid_points)
    rz = realizability(fine, sp, law=sc.fit.law, pulley_radius=r)
    rep = rz.to_dict()
    margins = {
        "lower (x >= 0)": rep["min_lower_margin_mm"] / (sp.max_compression * 1e3),
        "upper (x <= x_max)": rep["min_upper_margin_mm"] / (sp.max_compression * 1e3),
        "stress": rep["min_stress_margin_MPa"] / rep["allowable_shear_stress_MPa"],
    }
    # every condition whose margin is within one percentage point of the least one binds
    least = min(margins.values())
    binding = " and ".join(k for k, v in margins.items() if v <= least + 0.01)
    energies = {
        f"{k}": float(v)
        for k, v in fine.totals.items()
        if k in ("energy_net_J", "energy_positive_J", "energy_absolute_J", "link_work_J")
    }
    shape = dataclasses.asdict(sh) | {
        "relative_margins": margins,
        "profile_stiffness_range_Nm_per_rad": [k_min, float(max(base.profile.values))],
    }
    return DesignSizing(design, True, sp, r, sc.fit, rep, energies, shape, binding), stats


def size_springs(settings: SizingSettings | None = None) -> SizingResult:
    """Size both designs along the paper baseline's throw (vsaopt.studies.baseline defaults)."""
    st = settings or SizingSettings()
    t0 = time.perf_counter()
    base = run_baseline(BaselineSpec())
    out, search = {}, {}
    for design in DESIGNS:
        t1 = time.perf_counter()
        res, stats = size_design(design, st, base)
        out[design] = res
        search[design] = stats | {"wall_time_s": time.perf_counter() - t1}
    search["total_wall_time_s"] = time.perf_counter() - t0
    settings_doc = {
        k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in dataclasses.asdict(st).items()
    }
    settings_doc["material"] = st.material.to_dict()
    return SizingResult(out, settings_doc, search)
