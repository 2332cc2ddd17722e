"""The springs of a device as design variables (issue 21, item 2), from the spring design.

Two elements, each a pair of pushing springs on the joint pulley (radius r):

* ``conical-bank`` (antagonistic, serial): at each of the two places a bank of ``count``
  copies of the paper's Table II conical spring side by side (vsaopt.physics.spring_design:
  table_ii_design, SpringBank). Its law is the consistent quadratic law fitted to that
  spring's force over the compressions its wire allows (fit_quadratic_law; the fit error
  is reported), times ``count``. Allowed compressions: from where the fitted force is
  zero (the spring pushes) to the smaller of the travel to solid less the clash allowance
  and the compression at which the Wahl-corrected wire stress reaches the static
  allowable (Shigley eq. 10-3, Table 10-6). Buckling is checked on the spring's geometry.
  ``count`` is continuous in a relaxed OCP and an integer in the final one.
* ``linear-pair`` (sea): two identical cylindrical helical springs of wire d, mean coil
  diameter D, n active coils and travel to solid s (squared and ground ends, music wire),
  preloaded to x0, chosen by the OCP: rate k = G d^4 / (8 D^3 n) (Shigley eq. 10-9), the
  SEA's stiffness k_s = 2 r^2 k; compressions within [0, (1 - clash) s] and below the
  compression at the allowable stress (Wahl factor, S_ut = A / d^m); spring index
  4 <= D/d <= 12; free length d (n + 2) + s below the absolute-stability limit 2.63 D /
  alpha, alpha = 0.5 (Shigley eq. 10-13); mass 2 rho pi^2 d^2 D (n + 2) / 4.

Everything here is plain arithmetic on floats or CasADi SX (the sizes may be variables).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from vsaopt.physics.spring import SpringLaw
from vsaopt.physics.spring_design import (
    MUSIC_WIRE,
    FittedLaw,
    HelicalSpring,
    Material,
    cylindrical_rate,
    fit_quadratic_law,
    table_ii_design,
    wahl_factor,
)

#: Shigley's fractional overrun to closure (the share of the travel to solid not used).
CLASH_ALLOWANCE = 0.15
#: ends squared and ground against parallel plates (Shigley eq. 10-13: alpha = 0.5).
BUCKLING_ALPHA = 0.5
#: the cylindrical springs' index range (Shigley: 4 <= C <= 12 preferred).
INDEX_RANGE = (4.0, 12.0)


@dataclass(frozen=True)
class SpringElement:
    """What the device OCP needs of its springs: a law per spring (coefficients may be
    SX), allowed compressions [x_lo, x_hi] and constraints that keep a compression x
    allowed (``limits(x)`` -> list of (expr, lb, ub)), the preload of a fixed-preload
    element (else None), the element's mass [kg] and its constraints on the sizes."""

    law: SpringLaw
    x_lo: Any
    x_hi: Any
    preload: Any
    mass: Any
    sizes: dict
    size_constraints: tuple


@lru_cache(maxsize=1)
def conical_unit() -> tuple[HelicalSpring, float, FittedLaw]:
    """The Table II spring, its allowed compression (stress, clash allowance) and its
    fitted law over [0, that compression]."""
    spring = table_ii_design()
    x = np.linspace(0.0, (1.0 - CLASH_ALLOWANCE) * spring.travel_to_solid, 4001)
    tau = spring.shear_stress(spring.force(x))
    over = np.nonzero(tau > spring.allowable_shear_stress)[0]
    x_hi = float(x[over[0] - 1]) if over.size else float(x[-1])
    return spring, x_hi, fit_quadratic_law(spring, 0.0, x_hi)


def conical_bank(count) -> SpringElement:
    """``count`` Table II springs per place, two places (module docstring)."""
    spring, x_hi, fit = conical_unit()
    law = fit.law
    scaled = SpringLaw(
        "conical-bank",
        count * law.a,
        count * law.b,
        count * law.c,
        count * law.k_rate,
        count * law.k_offset,
        law.max_compression,
    )
    x_lo = max(0.0, law.zero_force_compression)
    return SpringElement(scaled, x_lo, x_hi, None, 2.0 * count * spring.mass, {"count": count}, ())


def conical_bank_report(count: int) -> dict:
    """The bank's design as reported (geometry, fit, validity)."""
    spring, x_hi, fit = conical_unit()
    return {
        "element": "conical-bank",
        "springs_per_place": count,
        "places": 2,
        "spring": spring.to_dict(),
        "law_fit": fit.to_dict(),
        "allowed_compression_mm": [max(0.0, fit.law.zero_force_compression) * 1e3, x_hi * 1e3],
        "buckling_safe": bool(spring.buckling_safe),
        "mass_kg": 2.0 * count * spring.mass,
    }


def linear_pair(
    d, mean_d, coils, travel, preload, material: Material = MUSIC_WIRE
) -> SpringElement:
    """Two cylindrical springs of the given sizes (module docstring); sizes SX or floats."""
    rate = cylindrical_rate(material.shear_modulus, d, mean_d, coils)
    index = mean_d / d
    allow = (
        material.allowable_fraction
        * material.strength_A_MPa
        * 1e6
        / (d * 1e3) ** material.strength_m
    )
    # compression at the allowable stress: tau = K_W 8 k x D / (pi d^3)
    x_stress = allow * math.pi * d**3 / (wahl_factor(index) * 8.0 * rate * mean_d)
    free_length = d * (coils + 2.0) + travel
    mass = 2.0 * material.density * math.pi**2 * d * d * mean_d * (coils + 2.0) / 4.0
    law = SpringLaw("linear-pair", 0.0, rate, 0.0, 0.0, rate, travel)
    cons = (
        (index, INDEX_RANGE[0], INDEX_RANGE[1]),
        (free_length - 2.63 * mean_d / BUCKLING_ALPHA, -math.inf, 0.0),
    )
    return SpringElement(
        law,
        0.0,
        (1.0 - CLASH_ALLOWANCE) * travel,
        preload,
        mass,
        {
            "wire_diameter": d,
            "mean_diameter": mean_d,
            "active_coils": coils,
            "travel": travel,
            "preload": preload,
            "x_stress": x_stress,
            "rate": rate,
        },
        cons,
    )


def linear_pair_report(sizes: dict, r: float, material: Material = MUSIC_WIRE) -> dict:
    """The pair's design as reported, from the numeric sizes of an optimum."""
    d, big_d, n = sizes["wire_diameter"], sizes["mean_diameter"], sizes["active_coils"]
    spring = HelicalSpring(
        d, big_d, big_d, n, d * (n + 2.0) + sizes["travel"], "squared-ground", material
    )
    rate = float(sizes["rate"])
    return {
        "element": "linear-pair",
        "springs": 2,
        "spring": spring.to_dict(),
        "rate_N_per_mm": rate * 1e-3,
        "sea_stiffness_Nm_per_rad": 2.0 * r * r * rate,
        "preload_mm": float(sizes["preload"]) * 1e3,
        "allowed_compression_mm": [
            0.0,
            min((1.0 - CLASH_ALLOWANCE) * sizes["travel"], float(sizes["x_stress"])) * 1e3,
        ],
        "buckling_safe": bool(spring.buckling_safe),
        "mass_kg": 2.0 * float(spring.mass),
    }
