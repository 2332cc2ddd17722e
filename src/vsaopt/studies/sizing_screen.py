"""The spring search's screens (vsaopt.studies.sizing): the duty of a throw, the check of one
spring and pulley on it, the normalised shapes that keep the springs in range, and the
vectorised filter, mass and stress estimate of sized candidates (formulas: vsaopt.
spring_design; the search's steps: vsaopt.studies.sizing's module doc)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.closed_form.realizability import own_force_stress
from vsaopt.physics.spring_design import END_TYPES, HelicalSpring, Material, fit_quadratic_law

#: Preferred wire diameters [mm] (ISO/SMI preferred series, as tabulated in spring texts).
PREFERRED_WIRE_MM = (
    1.6,
    1.8,
    2.0,
    2.2,
    2.5,
    2.8,
    3.0,
    3.5,
    4.0,
    4.5,
    5.0,
    5.5,
    6.0,
    6.5,
    7.0,
    8.0,
    9.0,
    10.0,
    11.0,
    12.0,
)


@dataclass(frozen=True)
class Duty:
    """What the throw asks of the springs, independent of the spring law: times [s],
    joint stiffness k_tors [Nm/rad] and torque |T| = |J theta_dd| [Nm] at the nodes."""

    t: np.ndarray
    k_tors: np.ndarray
    torque: np.ndarray

    def compressions(self, law, r: float) -> np.ndarray:
        """Both springs' compressions x0 +/- r T / k_tors [m], x0 where law's rate is
        k_tors / (2 r^2), shape (2, n)."""
        x0 = law.compression_for_stiffness(self.k_tors / (2.0 * r * r))
        d = r * self.torque / self.k_tors
        return np.stack([x0 + d, x0 - d])


def duty_from(evaluation) -> Duty:
    """The duty of an Evaluation (either design): t, k_tors and T = J theta_dd."""
    h = evaluation.history
    torque = h["inertia"] * h["theta_dd"]
    return Duty(np.asarray(h["t"]), np.asarray(h["k_tors"]), np.asarray(torque))


@dataclass(frozen=True)
class Screen:
    """Outcome of checking one (spring, r) on a duty with the law-fit iteration."""

    feasible_range: bool
    feasible: bool
    fit: object
    x_min: float
    x_max: float
    f_min: float
    tau_max: float


def screen(
    spring: HelicalSpring,
    r: float,
    duty: Duty,
    *,
    max_fit_error: float,
    check_stress: bool = True,
    iterations: int = 8,
) -> Screen:
    """Fit the consistent law on the compressions used (fixed-point iteration from the
    whole usable range, then once more over the union of the fit range and the
    compressions the last law gives, so that the fit covers the motion), then check range,
    force, fit error and (optionally) stress, at the law's force and at the spring's own
    force (vsaopt.closed_form.realizability.own_force_stress)."""
    lo, hi = 0.0, spring.max_compression
    fit = None
    for _ in range(iterations):
        fit = fit_quadratic_law(spring, lo, hi, n=201)
        if not fit.law.k_rate > 0:
            return Screen(False, False, fit, np.nan, np.nan, np.nan, np.nan)
        xs = duty.compressions(fit.law, r)
        lo_new = max(0.0, float(xs.min()))
        hi_new = min(spring.max_compression, float(xs.max()))
        if not hi_new > lo_new:
            break
        if abs(lo_new - lo) + abs(hi_new - hi) < 1e-6 * spring.max_compression:
            break
        lo, hi = lo_new, hi_new
    xs = duty.compressions(fit.law, r)
    lo_u = max(0.0, min(fit.x_lo, float(xs.min())))
    hi_u = min(spring.max_compression, max(fit.x_hi, float(xs.max())))
    if hi_u > lo_u and (lo_u < fit.x_lo or hi_u > fit.x_hi):
        fit = fit_quadratic_law(spring, lo_u, hi_u, n=201)
        if not fit.law.k_rate > 0:
            return Screen(False, False, fit, np.nan, np.nan, np.nan, np.nan)
        xs = duty.compressions(fit.law, r)
    f = fit.law.force(xs)
    ok = (
        xs.min() >= 0.0
        and xs.max() <= spring.max_compression
        and f.min() >= 0.0
        and fit.law.tangent_stiffness(xs.min()) > 0.0  # a spring's rate is positive
        and fit.max_force_error_rel <= max_fit_error
    )
    tau = float(np.max(own_force_stress(spring, xs, f))) if check_stress else np.nan
    ok_all = bool(ok and (not check_stress or tau <= spring.allowable_shear_stress))
    return Screen(bool(ok), ok_all, fit, float(xs.min()), float(xs.max()), float(f.min()), tau)


def conical_spring_for(
    r: float,
    beta: float,
    s: float,
    rho: float,
    d: float,
    c_large: float,
    k_min_tors: float,
    material: Material,
    end_type: str,
    clash_allowance: float,
    count: int = 1,
) -> tuple[float, float, float]:
    """(active coils n, travel to solid [m], free length [m]) of each conical spring of a
    bank of ``count`` with initial rate k0 = s k_min_tors / (2 r^2 count), D_large = c_large
    d, D_small = beta D_large, travel r / rho."""
    k0 = s * k_min_tors / (2.0 * r * r * count)
    r2 = 0.5 * c_large * d
    r1 = beta * r2
    n = material.shear_modulus * d**4 / (16.0 * k0 * (r1 + r2) * (r1 * r1 + r2 * r2))
    travel = r / rho
    free = (n + END_TYPES[end_type]) * d + travel
    return n, travel, free


@dataclass(frozen=True)
class Shape:
    """A feasible normalised shape: (beta, s, rho) with its normalised load extremes."""

    beta: float
    s: float
    rho: float
    phi_max: float  # largest law force / (k0 * travel)
    rstar_ratio: float  # largest active coil radius / R_large at that force
    fit_error: float


def reference_spring(beta, s, rho, st, k_min: float, r=0.05, d=4e-3, c=10.0):
    n, _, free = conical_spring_for(
        r, beta, s, rho, d, c, k_min, st.material, st.end_type, st.clash_allowance
    )
    return HelicalSpring(
        d, beta * c * d, c * d, n, free, st.end_type, st.material, st.clash_allowance
    ), r


#: feasible_shapes' results by their inputs (a pure function of them, deterministic): the
#: searches of one throw share its screens (both designs have one duty; the one-spring
#: search of realizable-designs screens the shapes the bank's search did). Bounded: the
#: oldest entry goes first.
_SHAPES_CACHE: dict = {}
_SHAPES_CACHE_SIZE = 16


def feasible_shapes(duty: Duty, st, betas, s_values, rhos, k_min: float) -> tuple[list[Shape], int]:
    """Every (beta, s, rho) of the grid whose compressions stay in range with F >= 0 and
    whose law fit is within st.max_fit_error (independent of the spring's size). Cached
    on everything it reads: the duty's arrays, the settings the screens use, the grids."""
    arrays = tuple(np.asarray(a, dtype=float) for a in (duty.t, duty.k_tors, duty.torque))
    key = (
        tuple((a.shape, a.tobytes()) for a in arrays),
        st.material,
        st.end_type,
        float(st.clash_allowance),
        float(st.max_fit_error),
        tuple(float(v) for v in betas),
        tuple(float(v) for v in s_values),
        tuple(float(v) for v in rhos),
        float(k_min),
    )
    hit = _SHAPES_CACHE.get(key)
    if hit is None:
        hit = _feasible_shapes(duty, st, betas, s_values, rhos, k_min)
        hit = (tuple(hit[0]), hit[1])
        while len(_SHAPES_CACHE) >= _SHAPES_CACHE_SIZE:
            del _SHAPES_CACHE[next(iter(_SHAPES_CACHE))]
        _SHAPES_CACHE[key] = hit
    return list(hit[0]), hit[1]


def _feasible_shapes(duty: Duty, st, betas, s_values, rhos, k_min: float):
    out, count = [], 0
    for beta in betas:
        for s in s_values:
            for rho in rhos:
                sp, r = reference_spring(beta, s, rho, st, k_min)
                sc = screen(sp, r, duty, max_fit_error=st.max_fit_error, check_stress=False)
                count += 1
                if not sc.feasible_range:
                    continue
                f = sc.fit.law.force(duty.compressions(sc.fit.law, r))
                f_max = float(f.max())
                ratio = float(sp.active_radius(f_max)) / (0.5 * sp.mean_diameter_large)
                out.append(
                    Shape(
                        beta,
                        s,
                        rho,
                        f_max / (sp.initial_rate * sp.travel_to_solid),
                        ratio,
                        sc.fit.max_force_error_rel,
                    )
                )
    return out, count


def candidates(shapes, st, radii, wires, c_grid, k_min: float):
    """Vectorised geometric filter, mass and stress estimate of every sized candidate
    (each spring of a bank of ``count`` carries 1/count of the rate and the force)."""
    rows = []
    closest = {"stress_ratio": np.inf}
    for sh in shapes:
        for count in st.parallel_counts:
            rows += shape_candidates(sh, count, st, radii, wires, c_grid, k_min, closest)
    rows.sort(key=lambda row: row[0])
    return rows, closest


def shape_candidates(sh, count, st, radii, wires, c_grid, k_min, closest) -> list:
    m = st.material
    r, d, c = np.meshgrid(np.asarray(radii), np.asarray(wires), np.asarray(c_grid))
    r, d, c = r.ravel(), d.ravel(), c.ravel()
    k0 = sh.s * k_min / (2.0 * r * r * count)
    r2 = 0.5 * c * d
    r1 = sh.beta * r2
    n = m.shear_modulus * d**4 / (16.0 * k0 * (r1 + r2) * (r1 * r1 + r2 * r2))
    travel = r / sh.rho
    free = (n + END_TYPES[st.end_type]) * d + travel
    nest = 0.5 * (r2 - r1) * 2.0 / n < d
    d_avg = r1 + r2
    ok = (n >= st.n_min) & (n <= st.n_max) & (sh.beta * c >= st.c_small_min) & nest
    if st.buckling != "guided":  # Shigley eq. 10-13, alpha = 0.5 (squared-ground ends)
        d_buckle = 2.0 * r1 if st.buckling == "small" else d_avg
        ok &= free < 2.63 * d_buckle / 0.5
    f_max = sh.phi_max * k0 * travel
    d_star = 2.0 * r2 * sh.rstar_ratio
    cs = d_star / d
    tau = ((4 * cs - 1) / (4 * cs - 4) + 0.615 / cs) * 8 * f_max * d_star / (np.pi * d**3)
    ratio = tau / m.allowable_shear_stress(d)
    if ok.any():
        j = int(np.argmin(np.where(ok, ratio, np.inf)))
        if ratio[j] < closest["stress_ratio"]:
            closest.clear()
            closest |= {
                "stress_ratio": float(ratio[j]),
                "beta": sh.beta,
                "s": sh.s,
                "rho": sh.rho,
                "springs_in_parallel": count,
                "pulley_radius_m": float(r[j]),
                "wire_diameter_mm": float(d[j] * 1e3),
                "mean_diameter_large_mm": float(2e3 * r2[j]),
                "active_coils": float(n[j]),
                "free_length_mm": float(free[j] * 1e3),
                "max_force_per_spring_N": float(f_max[j]),
                "max_shear_stress_MPa": float(tau[j] * 1e-6),
                "allowable_shear_stress_MPa": float(m.allowable_shear_stress(d[j]) * 1e-6),
                "law_fit_error_rel": sh.fit_error,
            }
    ok &= ratio <= 1.0
    n_t = n + (2.0 if st.end_type.startswith("squared") else 0.0)
    mass = count * m.density * 0.25 * np.pi * d**2 * np.pi * d_avg * n_t
    return [
        (float(mass[i]), sh, float(r[i]), float(d[i]), float(c[i]), float(n[i]), count)
        for i in np.nonzero(ok)[0]
    ]
