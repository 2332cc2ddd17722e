"""The lightest helical springs that realise a one-spring design's ideal linear spring.

The sea and the pea carry an ideal linear spring of torsional stiffness k (vsaopt.compose.
designs). As a device it is a pair of identical cylindrical compression springs of music wire
pushing on a pulley of radius r (chosen with them, within 5..100 mm), both preloaded so that
neither goes slack over the spring's deflection range delta(t) (sea: tau / k; pea: theta -
theta0): the linear rate k_s = k / (2 r^2), the preload x0 = r max|delta|, the largest
compression 2 x0. For each wire diameter d, spring index C = D / d and pulley radius of a grid,
the active coils follow from the rate, n = G d / (8 C^3 k_s) (Shigley eq. 10-9), and the pair
must hold (vsaopt.physics.device_springs' rules, Shigley ch. 10): n >= 2; 4 <= C <= 12; the
Wahl-corrected shear stress at the largest force within the static allowable (eq. 10-3, Tables
10-4, 10-6); the travel to solid 2 x0 / (1 - clash allowance); the free length d (n + 2) +
travel within the absolute-stability limit 2.63 D / alpha (eq. 10-13, ends squared and
ground). The lightest feasible pair of the grid (mass 2 rho pi^2 d^2 D (n + 2) / 4) is
reported, or that none of the grid is feasible (a statement about the grid, not a proof over
every spring).
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.physics.device_springs import BUCKLING_ALPHA, CLASH_ALLOWANCE, INDEX_RANGE
from vsaopt.physics.spring_design import MUSIC_WIRE, wahl_factor

#: the pulley radii the pair may push on [m]
PULLEY_RANGE_M = (0.005, 0.1)
#: the grid searched: wire diameters (log-spaced over the material's range) x spring indices x
#: pulley radii (log-spaced)
WIRES, INDICES, PULLEYS = 200, 41, 41
#: fewest active coils
MIN_COILS = 2.0


def size_pair(k: float, deflection_max: float) -> dict:
    """The lightest pair of the grid for torsional stiffness k [Nm/rad] and the largest
    |deflection| [rad] (module docstring)."""
    mat = MUSIC_WIRE
    premise = (
        "two music-wire springs on a pulley, preloaded to stay pushing; the lightest of a grid "
        f"of {WIRES} wire diameters x {INDICES} spring indices x {PULLEYS} pulley radii of "
        f"{PULLEY_RANGE_M[0] * 1e3:g}..{PULLEY_RANGE_M[1] * 1e3:g} mm "
        "(vsaopt.compose.spring_sizing)"
    )
    if not (k > 0 and math.isfinite(k)):
        return {"realizable": False, "why": "no stiffness", "premise": premise}
    d = np.geomspace(mat.d_min, mat.d_max, WIRES)[:, None, None]
    c = np.linspace(INDEX_RANGE[0], INDEX_RANGE[1], INDICES)[None, :, None]
    r = np.geomspace(*PULLEY_RANGE_M, PULLEYS)[None, None, :]
    rate = k / (2.0 * r * r)
    x0 = r * abs(deflection_max)
    x_max = 2.0 * x0
    big_d = c * d
    coils = mat.shear_modulus * d / (8.0 * c**3 * rate)
    allow = mat.allowable_fraction * mat.strength_A_MPa * 1e6 / (d * 1e3) ** mat.strength_m
    stress = wahl_factor(c) * 8.0 * rate * x_max * big_d / (math.pi * d**3)
    travel = x_max / (1.0 - CLASH_ALLOWANCE)
    free = d * (coils + 2.0) + travel
    mass = 2.0 * mat.density * math.pi**2 * d * d * big_d * (coils + 2.0) / 4.0
    ok = (coils >= MIN_COILS) & (stress <= allow) & (free <= 2.63 * big_d / BUCKLING_ALPHA)
    if not ok.any():
        return {"realizable": False, "why": "no pair of the grid holds", "premise": premise}
    i, j, h = np.unravel_index(np.argmin(np.where(ok, mass, np.inf)), mass.shape)
    at = (i, j, h)
    return {
        "realizable": True,
        "premise": premise,
        "pulley_radius_mm": float(r[0, 0, h] * 1e3),
        # the grid's edges the lightest pair sits on (a finer or wider grid may find lighter)
        "at_grid_edge": [
            name
            for name, idx, size in (
                ("wire", i, WIRES),
                ("index", j, INDICES),
                ("pulley", h, PULLEYS),
            )
            if idx in (0, size - 1)
        ],
        "wire_diameter_mm": float(d[i, 0, 0] * 1e3),
        "mean_diameter_mm": float(np.broadcast_to(big_d, mass.shape)[at] * 1e3),
        "active_coils": float(np.broadcast_to(coils, mass.shape)[at]),
        "rate_N_per_mm": float(rate[0, 0, h] * 1e-3),
        "preload_mm": float(x0[0, 0, h] * 1e3),
        "travel_mm": float(np.broadcast_to(travel, mass.shape)[at] * 1e3),
        "free_length_mm": float(free[at] * 1e3),
        "max_shear_stress_MPa": float(stress[at] * 1e-6),
        "allowable_shear_stress_MPa": float(allow[i, 0, 0] * 1e-6),
        "mass_kg": float(mass[at]),
        "material": mat.name,
    }
