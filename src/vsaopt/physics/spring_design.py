"""Helical compression springs from their geometry: cylindrical and conical (issue 13, item 1).

Formulas and sources (Shigley's Mechanical Engineering Design, 9th ed., ch. 10, "Shigley";
Wahl, "Mechanical Springs", 2nd ed., 1963; SMI Handbook of Spring Design, 2002):

* spring index C = D / d, D the mean coil diameter, d the wire diameter (Shigley eq. 10-1);
* Wahl factor K_W = (4C - 1)/(4C - 4) + 0.615/C (Shigley eq. 10-4; Wahl ch. 2); the
  Bergstraesser factor K_B = (4C + 2)/(4C - 3) (Shigley eq. 10-5) is offered for
  comparison with Shigley's worked examples, which use it;
* corrected wire shear stress tau = K_W 8 F D / (pi d^3) (Shigley eq. 10-3 with K_W);
* cylindrical rate k = G d^4 / (8 D^3 n) (Shigley eq. 10-9), n the active coils;
* conical spring with uniform pitch: vsaopt.physics.conical_spring (Wahl ch. 10; linear rate
  G d^4 / (16 n (R1 + R2)(R1^2 + R2^2)) until the largest turn bottoms, then rising). Its
  maximum stress at force F is on the largest coil still active, of radius R*(F) =
  min(R2, (g G d^4 / (64 F))^(1/3)) (solid turns keep the smaller stress they closed at);
* end types, total coils and solid length (Shigley Table 10-1): plain: N_t = n,
  L_s = d (N_t + 1); plain and ground: N_t = n + 1, L_s = d N_t; squared (closed):
  N_t = n + 2, L_s = d (N_t + 1); squared and ground: N_t = n + 2, L_s = d N_t. The same
  counts as vsaopt.physics.conical_spring.END_TYPES (inactive diameters in the solid length);
* minimum tensile strength S_ut = A / d^m, d in mm (Shigley eq. 10-14, Table 10-4), and the
  static allowable shear stress as a fraction of S_ut, set not removed (Shigley Table 10-6:
  45 % for music wire and cold-drawn carbon steel, 50 % for hardened and tempered carbon and
  low-alloy steel such as chrome-silicon);
* moduli per material (Shigley Table 10-5); wire length pi D_mean N_t (helix angle
  neglected), mass rho pi d^2 / 4 times that length;
* buckling (Shigley eq. 10-13, absolute stability of a cylindrical spring): L_0 < 2.63 D /
  alpha, alpha = 0.5 for ends squared and ground against parallel flat plates; applied to
  the conical spring with its *small* mean diameter, conservative (a cone is more stable).

Lengths m, forces N, stresses Pa; the cylindrical formulas work on numpy and SX alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from vsaopt.physics.conical_spring import END_TYPES, ConicalSpring, fit_line
from vsaopt.physics.spring import SpringLaw

#: Total coils N_t = n + this, per end type (Shigley Table 10-1).
TOTAL_COIL_EXTRA = {"squared-ground": 2.0, "squared": 2.0, "plain": 0.0, "plain-ground": 1.0}


def wahl_factor(c):
    """K_W = (4C - 1)/(4C - 4) + 0.615/C (Shigley eq. 10-4); plain arithmetic."""
    return (4.0 * c - 1.0) / (4.0 * c - 4.0) + 0.615 / c


def bergstrasser_factor(c):
    """K_B = (4C + 2)/(4C - 3) (Shigley eq. 10-5); within 1 % of K_W for 3 <= C <= 12."""
    return (4.0 * c + 2.0) / (4.0 * c - 3.0)


def wire_shear_stress(force, mean_diameter, wire_diameter, factor=wahl_factor):
    """Corrected wire shear stress tau = K 8 F D / (pi d^3) [Pa] (Shigley eq. 10-3)."""
    c = mean_diameter / wire_diameter
    return factor(c) * 8.0 * force * mean_diameter / (np.pi * wire_diameter**3)


def cylindrical_rate(shear_modulus, wire_diameter, mean_diameter, active_coils):
    """k = G d^4 / (8 D^3 n) [N/m] (Shigley eq. 10-9); plain arithmetic."""
    return shear_modulus * wire_diameter**4 / (8.0 * mean_diameter**3 * active_coils)


@dataclass(frozen=True)
class Material:
    """A spring wire: moduli [Pa], density [kg/m^3], S_ut = A / d_mm^m [MPa], allowable."""

    name: str
    shear_modulus: float
    youngs_modulus: float
    density: float
    strength_A_MPa: float
    strength_m: float
    allowable_fraction: float
    d_min: float
    d_max: float
    source: str = ""

    def tensile_strength(self, wire_diameter):
        """Minimum tensile strength S_ut = A / d^m [Pa], d in mm (Shigley eq. 10-14)."""
        return self.strength_A_MPa * 1e6 / (wire_diameter * 1e3) ** self.strength_m

    def allowable_shear_stress(self, wire_diameter):
        """Static allowable corrected shear stress [Pa], a fraction of S_ut (Table 10-6)."""
        return self.allowable_fraction * self.tensile_strength(wire_diameter)

    @property
    def poisson(self) -> float:
        """nu = E / (2 G) - 1, so that ConicalSpring's G = E / (2 (1 + nu)) is ours."""
        return self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "shear_modulus_GPa": self.shear_modulus / 1e9,
            "youngs_modulus_GPa": self.youngs_modulus / 1e9,
            "density_kg_per_m3": self.density,
            "strength_A_MPa_mm_m": self.strength_A_MPa,
            "strength_m": self.strength_m,
            "allowable_fraction_of_tensile_strength": self.allowable_fraction,
            "wire_diameter_range_mm": [self.d_min * 1e3, self.d_max * 1e3],
            "source": self.source,
        }


#: ASTM A228 music wire, d 0.10-6.5 mm: Shigley Tables 10-4 (A = 2211 MPa mm^m, m = 0.145),
#: 10-5 (G = 81.0 GPa, E = 196.5 GPa for 1.6-3.2 mm), 10-6 (45 %).
MUSIC_WIRE = Material(
    "music wire ASTM A228",
    81.0e9,
    196.5e9,
    7850.0,
    2211.0,
    0.145,
    0.45,
    0.10e-3,
    6.5e-3,
    "Shigley 9th ed. Tables 10-4, 10-5, 10-6",
)
#: ASTM A401 chrome-silicon, d 1.6-9.5 mm: Shigley Tables 10-4 (A = 1974 MPa mm^m,
#: m = 0.108), 10-5 (G = 77.2 GPa, E = 203.4 GPa), 10-6 (hardened and tempered, 50 %).
CHROME_SILICON = Material(
    "chrome-silicon ASTM A401",
    77.2e9,
    203.4e9,
    7850.0,
    1974.0,
    0.108,
    0.50,
    1.6e-3,
    9.5e-3,
    "Shigley 9th ed. Tables 10-4, 10-5, 10-6",
)
#: Table II of the paper: E = 206 GPa, nu = 0.33 (so G = 77.4 GPa). The paper gives no
#: strength; music wire's (A228) is assumed for it.
TABLE_II_MATERIAL = Material(
    "Table II steel (strength of ASTM A228 assumed)",
    206e9 / (2 * 1.33),
    206e9,
    7850.0,
    2211.0,
    0.145,
    0.45,
    0.10e-3,
    6.5e-3,
    "paper Table II; strength: Shigley Table 10-4",
)
MATERIALS = {"music-wire": MUSIC_WIRE, "chrome-silicon": CHROME_SILICON}


@dataclass(frozen=True)
class HelicalSpring:
    """A helical compression spring with uniform pitch; lengths [m].

    ``mean_diameter_small`` == ``mean_diameter_large`` is a cylindrical spring, otherwise a
    conical one (mean coil diameters at the two ends of the active part). ``clash_allowance``
    is the fraction of the travel to solid not used (Shigley's fractional overrun to closure
    xi, Sec. 10-8, recommends 0.15); the maximum compression is (1 - it) times the travel.
    """

    wire_diameter: float
    mean_diameter_small: float
    mean_diameter_large: float
    active_coils: float
    free_length: float
    end_type: str = "squared-ground"
    material: Material = field(default=MUSIC_WIRE)
    clash_allowance: float = 0.0

    def __post_init__(self) -> None:
        if self.end_type not in END_TYPES:
            raise ValueError(f"end_type must be one of {', '.join(END_TYPES)}")
        for name in ("wire_diameter", "mean_diameter_small", "active_coils", "free_length"):
            if not getattr(self, name) > 0:
                raise ValueError(f"helical spring: {name} must be > 0")
        if self.mean_diameter_large < self.mean_diameter_small:
            raise ValueError("helical spring: mean_diameter_large < mean_diameter_small")
        if not self.mean_diameter_small > self.wire_diameter:
            raise ValueError("helical spring: mean diameter must exceed the wire diameter")
        if not self.travel_to_solid > 0:
            raise ValueError("helical spring: free length must exceed the solid length")
        if not 0.0 <= self.clash_allowance < 1.0:
            raise ValueError("helical spring: clash_allowance must be in [0, 1)")

    # geometry ---------------------------------------------------------------------
    @property
    def is_conical(self) -> bool:
        return self.mean_diameter_large > self.mean_diameter_small

    @property
    def total_coils(self) -> float:
        """N_t (Shigley Table 10-1)."""
        return self.active_coils + TOTAL_COIL_EXTRA[self.end_type]

    @property
    def solid_length(self) -> float:
        """L_s = (n + inactive diameters) d (Shigley Table 10-1) [m]; for a conical spring
        valid when its coils nest (radius step per turn < d), see ``coils_nest``."""
        return (self.active_coils + END_TYPES[self.end_type]) * self.wire_diameter

    @property
    def travel_to_solid(self) -> float:
        """Free length minus solid length [m]."""
        return self.free_length - self.solid_length

    @property
    def max_compression(self) -> float:
        """Largest usable compression, (1 - clash_allowance) * travel to solid [m]."""
        return (1.0 - self.clash_allowance) * self.travel_to_solid

    @property
    def pitch(self) -> float:
        """Active-coil pitch d + travel / n [m] (uniform pitch)."""
        return self.wire_diameter + self.travel_to_solid / self.active_coils

    @property
    def coils_nest(self) -> bool:
        """True if a turn bottoms on its neighbour (radius step per turn < d)."""
        step = 0.5 * (self.mean_diameter_large - self.mean_diameter_small) / self.active_coils
        return step < self.wire_diameter

    @property
    def index_small(self) -> float:
        return self.mean_diameter_small / self.wire_diameter

    @property
    def index_large(self) -> float:
        return self.mean_diameter_large / self.wire_diameter

    @property
    def wire_length(self) -> float:
        """pi D_mean N_t [m], D_mean the average of the end diameters (helix angle neglected)."""
        d_avg = 0.5 * (self.mean_diameter_small + self.mean_diameter_large)
        return np.pi * d_avg * self.total_coils

    @property
    def mass(self) -> float:
        """rho pi d^2 / 4 * wire length [kg]."""
        return self.material.density * 0.25 * np.pi * self.wire_diameter**2 * self.wire_length

    @property
    def buckling_safe(self) -> bool:
        """Shigley eq. 10-13 with alpha = 0.5 on the small mean diameter (conservative)."""
        return self.free_length < 2.63 * self.mean_diameter_small / 0.5

    @property
    def allowable_shear_stress(self) -> float:
        """The material's static allowable at this wire diameter [Pa]."""
        return float(self.material.allowable_shear_stress(self.wire_diameter))

    # force law -----------------------------------------------------------------------
    @property
    def conical_model(self) -> ConicalSpring | None:
        """The vsaopt.physics.conical_spring model of this spring (None for a cylinder)."""
        if not self.is_conical:
            return None
        m = self.material
        return ConicalSpring(
            m.youngs_modulus,
            m.poisson,
            self.wire_diameter,
            0.5 * self.mean_diameter_small,
            0.5 * self.mean_diameter_large,
            self.active_coils,
            self.travel_to_solid,
        )

    @property
    def initial_rate(self) -> float:
        """Rate before any turn bottoms [N/m] (Shigley eq. 10-9 for a cylinder)."""
        if self.is_conical:
            return self.conical_model.initial_stiffness
        return float(
            cylindrical_rate(
                self.material.shear_modulus,
                self.wire_diameter,
                self.mean_diameter_small,
                self.active_coils,
            )
        )

    def state(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(F [N], dF/dx [N/m]) at compressions x [m]; NaN outside [0, travel to solid)."""
        if self.is_conical:
            return self.conical_model.state(x)
        x = np.atleast_1d(np.asarray(x, dtype=float))
        ok = (x >= 0) & (x < self.travel_to_solid)
        k = self.initial_rate
        return np.where(ok, k * x, np.nan), np.where(ok, k, np.nan)

    def force(self, x) -> np.ndarray:
        return self.state(x)[0]

    def stiffness(self, x) -> np.ndarray:
        return self.state(x)[1]

    @property
    def force_at_max_compression(self) -> float:
        """F at the usable maximum compression [N] (slightly below it at the very solid
        point of a conical spring, whose rate is unbounded there)."""
        x = min(self.max_compression, self.travel_to_solid * (1.0 - 1e-9))
        return float(self.force(x)[0])

    def active_radius(self, force):
        """Largest active mean coil radius at force F [m]: R2 for a cylinder or before the
        first bottoming; R*(F) = (g G d^4 / (64 F))^(1/3) after it."""
        f = np.asarray(force, dtype=float)
        r2 = 0.5 * self.mean_diameter_large
        if not self.is_conical:
            return np.full_like(f, r2)
        gd4 = self.material.shear_modulus * self.wire_diameter**4
        g = self.travel_to_solid / self.active_coils
        with np.errstate(divide="ignore", invalid="ignore"):
            rs = np.cbrt(g * gd4 / (64.0 * np.maximum(f, 1e-300)))
        return np.clip(rs, 0.5 * self.mean_diameter_small, r2)

    def shear_stress(self, force):
        """Maximum Wahl-corrected wire shear stress at force F [Pa] (numpy); |F| is used,
        so a (non-physical) tensile force reports its stress magnitude too."""
        f = np.abs(np.asarray(force, dtype=float))
        d_star = 2.0 * self.active_radius(f)
        return wire_shear_stress(f, d_star, self.wire_diameter)

    def shear_stress_bound(self, force):
        """Upper bound of shear_stress, linear in F (plain arithmetic, CasADi SX too): the
        stress on the largest coil, K_W(C_large) 8 F D_large / (pi d^3)."""
        return wire_shear_stress(force, self.mean_diameter_large, self.wire_diameter)

    def with_(self, **changes) -> HelicalSpring:
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """Geometry and derived quantities, units in the key names (JSON-ready)."""
        return {
            "kind": "conical" if self.is_conical else "cylindrical",
            "wire_diameter_mm": self.wire_diameter * 1e3,
            "mean_diameter_small_mm": self.mean_diameter_small * 1e3,
            "mean_diameter_large_mm": self.mean_diameter_large * 1e3,
            "outer_diameter_large_mm": (self.mean_diameter_large + self.wire_diameter) * 1e3,
            "active_coils": self.active_coils,
            "total_coils": self.total_coils,
            "end_type": self.end_type,
            "free_length_mm": self.free_length * 1e3,
            "solid_length_mm": self.solid_length * 1e3,
            "travel_to_solid_mm": self.travel_to_solid * 1e3,
            "max_compression_mm": self.max_compression * 1e3,
            "clash_allowance": self.clash_allowance,
            "pitch_mm": self.pitch * 1e3,
            "spring_index_small": self.index_small,
            "spring_index_large": self.index_large,
            "initial_rate_N_per_mm": self.initial_rate * 1e-3,
            "force_at_max_compression_N": self.force_at_max_compression,
            "coils_nest": bool(self.coils_nest),
            "buckling_safe": bool(self.buckling_safe),
            "mass_kg": float(self.mass),
            "material": self.material.name,
            "allowable_shear_stress_MPa": self.allowable_shear_stress * 1e-6,
        }


def table_ii_design(end_type: str = "squared-ground") -> HelicalSpring:
    """The paper's Table II spring (d 3 mm, mean diameters 13.5 and 29.5 mm, L0 42 mm,
    travel to solid 22.5 mm), with the active coils inferred as vsaopt.physics.conical_spring does
    (4.5 for squared-and-ground ends)."""
    d, l0, travel = 3e-3, 42e-3, 22.5e-3
    n = (l0 - travel) / d - END_TYPES[end_type]
    return HelicalSpring(d, 13.5e-3, 29.5e-3, n, l0, end_type, TABLE_II_MATERIAL)


@dataclass(frozen=True)
class FittedLaw:
    """A quadratic SpringLaw of the consistent form fitted to a spring over [x_lo, x_hi].

    The paper's regression (Section VI): dF/dx is fitted by the line k_rate x + k_offset
    (ordinary least squares, uniform samples in x); the force is then F = c + k_offset x +
    k_rate x^2 / 2, so dF/dx is exactly that line, with c the least-squares offset of the
    spring's force. Errors over the range: stiffness (absolute, and relative to the largest
    stiffness there) and force (absolute, and relative to the largest force there).
    """

    law: SpringLaw
    x_lo: float
    x_hi: float
    r_squared: float
    max_stiffness_error: float
    max_stiffness_error_rel: float
    max_force_error: float
    max_force_error_rel: float

    def to_dict(self) -> dict:
        return {
            "k_rate_N_per_m2": self.law.k_rate,
            "k_offset_N_per_m": self.law.k_offset,
            "force_offset_N": self.law.c,
            "fit_range_mm": [self.x_lo * 1e3, self.x_hi * 1e3],
            "stiffness_fit_r_squared": self.r_squared,
            "max_stiffness_fit_error_N_per_mm": self.max_stiffness_error * 1e-3,
            "max_stiffness_fit_error_rel": self.max_stiffness_error_rel,
            "max_force_fit_error_N": self.max_force_error,
            "max_force_fit_error_rel": self.max_force_error_rel,
        }


def fit_quadratic_law(
    spring: HelicalSpring, x_lo: float, x_hi: float, *, n: int = 401
) -> FittedLaw:
    """The consistent quadratic law (dF/dx = k_rate x + k_offset) fitted over [x_lo, x_hi].

    The range is clipped to [0, 0.999 * travel to solid) (a conical spring's rate is
    unbounded at solid). The law's max_compression is the spring's.
    """
    top = 0.999 * spring.travel_to_solid
    lo, hi = max(0.0, x_lo), min(x_hi, top)
    if not hi > lo:
        raise ValueError("fit_quadratic_law: empty compression range")
    x = np.linspace(lo, hi, n)
    f, k = spring.state(x)
    line = fit_line(x, k)
    a, b = 0.5 * line.k_rate, line.k_offset
    c = float(np.mean(f - (a * x + b) * x))
    law = SpringLaw("fitted", a, b, c, line.k_rate, line.k_offset, spring.max_compression)
    f_err = np.abs(law.force(x) - f)
    k_err = np.abs(law.tangent_stiffness(x) - k)
    return FittedLaw(
        law,
        lo,
        hi,
        line.r_squared,
        float(k_err.max()),
        float(k_err.max() / np.max(np.abs(k))),
        float(f_err.max()),
        float(f_err.max() / max(np.max(np.abs(f)), 1e-300)),
    )


@dataclass(frozen=True)
class SpringBank:
    """``count`` identical springs side by side, sharing one compression (parallel springs,
    Shigley Sec. 10-4: rates add): force and rate are ``count`` times the spring's, each
    wire carries F / count. The interface of HelicalSpring that the law fit, the
    realizability check and the sizing use; ``count = 1`` is the spring itself."""

    spring: HelicalSpring
    count: int = 1

    def __post_init__(self) -> None:
        if not (isinstance(self.count, int) and self.count >= 1):
            raise ValueError("spring bank: count must be an integer >= 1")

    @property
    def max_compression(self) -> float:
        return self.spring.max_compression

    @property
    def travel_to_solid(self) -> float:
        return self.spring.travel_to_solid

    @property
    def allowable_shear_stress(self) -> float:
        return self.spring.allowable_shear_stress

    @property
    def initial_rate(self) -> float:
        return self.count * self.spring.initial_rate

    @property
    def mass(self) -> float:
        return self.count * self.spring.mass

    def state(self, x) -> tuple[np.ndarray, np.ndarray]:
        f, k = self.spring.state(x)
        return self.count * f, self.count * k

    def force(self, x) -> np.ndarray:
        return self.state(x)[0]

    def stiffness(self, x) -> np.ndarray:
        return self.state(x)[1]

    def active_radius(self, force):
        return self.spring.active_radius(np.asarray(force, dtype=float) / self.count)

    def shear_stress(self, force):
        """Each wire's stress at the bank's force F [Pa]."""
        return self.spring.shear_stress(np.asarray(force, dtype=float) / self.count)

    def shear_stress_bound(self, force):
        """Linear upper bound of shear_stress (plain arithmetic, CasADi SX too)."""
        return self.spring.shear_stress_bound(force / self.count)

    def to_dict(self) -> dict:
        """The single spring's geometry plus the count and the bank's totals."""
        return self.spring.to_dict() | {
            "springs_in_parallel": self.count,
            "bank_initial_rate_N_per_mm": self.initial_rate * 1e-3,
            "bank_mass_kg": float(self.mass),
        }
