"""Analytic model of the conical helical spring of Section VI (Table II, Figs. 9-10).

The paper characterises its spring by FEM (Figs. 9, 10) and keeps only a linear fit of
the stiffness over the last part of the compression range, eq. (17): k(x) = k_rate*x +
k_offset with k_rate = 2.4e7 N/m^2, k_offset = -4.3e5 N/m. Neither the FEM model nor the
coil count is published. This module rebuilds the force-compression curve from the
Table II geometry with the classic conical-spring model (Wahl, "Mechanical Springs";
SMI / Spring design handbooks):

* the mean coil radius grows linearly along the n active coils, from R1 to R2;
* an elementary turn dn of radius R has the compliance 64 R^3 dn / (G d^4), with
  G = E / (2 (1 + nu));
* the pitch is uniform: every elementary turn has the gap g dn with g = travel / n,
  where the travel to solid is the Table II maximum compression (assumption below);
* a turn bottoms when its deflection F*64 R^3 dn/(G d^4) reaches its gap, i.e. the
  largest turns first; beyond that force the turns of radius above
  R*(F) = (g G d^4 / (64 F))^(1/3) are solid and the deflection is the integral over
  the still-active part plus the closed gaps of the solid part.

Closed forms, with dR = R2 - R1, parametrised by R* in (R1, R2]:

    F(R*) = g G d^4 / (64 R*^3)
    x(R*) = (g n / dR) * ((R*^4 - R1^4) / (4 R*^3) + R2 - R*)
    k(R*) = dF/dx = G d^4 dR / (16 n (R*^4 - R1^4))

and below the first bottoming (R* = R2) the spring is linear with the textbook stiffness
k0 = G d^4 / (16 n (R1 + R2)(R1^2 + R2^2)). The stiffness grows without bound as the
last (smallest) turn closes at x = travel.

Inferred coil count (not in Table II): the solid height is taken as the free length
minus the maximum compression, 42 - 22.5 = 19.5 mm = 6.5 wire diameters, i.e. 6.5 total
coils; with squared-and-ground ends (2 inactive coils, solid height = n_total * d) the
active count is n = 4.5. Other end types give 3.5 (squared, not ground) or 5.5 (plain);
the report shows how the results move with n. The diameters 13.5 and 29.5 mm of Table II
(labelled D_o, D_i there) are read as the mean coil diameters at the two ends; reading
them as outer diameters (mean = D - d) is offered as ``diameters="outer"``.

Not modelled: the transition of the end coils, the helix angle, the radial offset of
the contact point, wire-on-wire contact stiffness and large-deflection effects, all of
which an FEM model includes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.core.params import TABLE_I_STIFFNESS, ActuatorParams, SpringParams
from vsaopt.physics.actuators.serial import spring_stiffness_for
from vsaopt.physics.spring import SpringLaw, consistent_law

#: Table II of the paper, SI units.
TABLE_II = {
    "youngs_modulus_Pa": 206000e6,
    "poisson": 0.33,
    "wire_diameter_m": 3e-3,
    "diameter_small_m": 13.5e-3,
    "diameter_large_m": 29.5e-3,
    "free_length_m": 42e-3,
    "max_compression_m": 22.5e-3,
}

#: Inactive coils that count in the solid height, per end type (solid = (n + this) * d).
END_TYPES = {"squared-ground": 2.0, "squared": 3.0, "plain": 1.0, "plain-ground": 1.0}


@dataclass(frozen=True)
class ConicalSpring:
    """Geometry of a conical helical spring with uniform pitch; lengths [m], moduli [Pa].

    ``r_small`` and ``r_large`` are the mean coil radii at the two ends of the active part;
    ``travel`` is the compression that closes every active gap (travel to solid).
    """

    youngs_modulus: float
    poisson: float
    wire_diameter: float
    r_small: float
    r_large: float
    active_coils: float
    travel: float

    def __post_init__(self) -> None:
        if not 0 < self.r_small < self.r_large:
            raise ValueError("conical spring: need 0 < r_small < r_large [m]")
        for name in ("youngs_modulus", "wire_diameter", "active_coils", "travel"):
            if not getattr(self, name) > 0:
                raise ValueError(f"conical spring: {name} must be > 0")
        if not -1.0 < self.poisson < 0.5:
            raise ValueError("conical spring: poisson must be in (-1, 0.5)")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson))

    @property
    def gap_per_coil(self) -> float:
        """Axial gap of one active turn, g = travel / n [m per turn] (uniform pitch)."""
        return self.travel / self.active_coils

    @property
    def coils_nest(self) -> bool:
        """True if adjacent turns overlap radially (radius step per turn < d), so that a
        turn bottoms on its neighbour instead of telescoping through it."""
        return (self.r_large - self.r_small) / self.active_coils < self.wire_diameter

    @property
    def _gd4(self) -> float:
        return self.shear_modulus * self.wire_diameter**4

    @property
    def initial_stiffness(self) -> float:
        """k0 = G d^4 / (16 n (R1 + R2)(R1^2 + R2^2)) [N/m], before any turn bottoms."""
        r1, r2 = self.r_small, self.r_large
        return self._gd4 / (16.0 * self.active_coils * (r1 + r2) * (r1 * r1 + r2 * r2))

    def _force_at(self, rs):
        return self.gap_per_coil * self._gd4 / (64.0 * rs**3)

    def _x_at(self, rs):
        r1, r2 = self.r_small, self.r_large
        scale = self.gap_per_coil * self.active_coils / (r2 - r1)
        return scale * ((rs**4 - r1**4) / (4.0 * rs**3) + r2 - rs)

    def _k_at(self, rs):
        r1, r2 = self.r_small, self.r_large
        with np.errstate(divide="ignore"):
            return self._gd4 * (r2 - r1) / (16.0 * self.active_coils * (rs**4 - r1**4))

    @property
    def first_bottoming(self) -> tuple[float, float]:
        """(compression [m], force [N]) where the largest turn closes (end of linear part)."""
        f = float(self._force_at(self.r_large))
        return f / self.initial_stiffness, f

    @property
    def solid_force(self) -> float:
        """Force that closes the last (smallest) turn [N]."""
        return float(self._force_at(self.r_small))

    def _radius_for_compression(self, x: np.ndarray) -> np.ndarray:
        """R*(x) on the bottoming branch by vectorised bisection (x(R*) is decreasing)."""
        lo = np.full_like(x, self.r_small)
        hi = np.full_like(x, self.r_large)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            above = self._x_at(mid) > x  # mid too small a radius
            lo = np.where(above, mid, lo)
            hi = np.where(above, hi, mid)
        return 0.5 * (lo + hi)

    def state(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(F [N], dF/dx [N/m]) at compressions x [m]; NaN outside [0, travel)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        f = np.full_like(x, np.nan)
        k = np.full_like(x, np.nan)
        x1, _ = self.first_bottoming
        lin = (x >= 0) & (x <= x1)
        f[lin] = self.initial_stiffness * x[lin]
        k[lin] = self.initial_stiffness
        bot = (x > x1) & (x < self.travel)
        rs = self._radius_for_compression(x[bot])
        f[bot] = self._force_at(rs)
        k[bot] = self._k_at(rs)
        return f, k

    def force(self, x) -> np.ndarray:
        """Spring force F(x) [N] (Fig. 9 analogue)."""
        return self.state(x)[0]

    def stiffness(self, x) -> np.ndarray:
        """Tangent stiffness dF/dx [N/m] (Fig. 10 analogue)."""
        return self.state(x)[1]

    def compression_for_stiffness(self, k) -> np.ndarray:
        """Compression where dF/dx = k [m] (closed form); the first bottoming point for
        k <= k0, where the linear part holds every k0 at once."""
        k = np.atleast_1d(np.asarray(k, dtype=float))
        r1, r2 = self.r_small, self.r_large
        k_eff = np.maximum(k, self.initial_stiffness)
        rs = (r1**4 + self._gd4 * (r2 - r1) / (16.0 * self.active_coils * k_eff)) ** 0.25
        return self._x_at(np.minimum(rs, r2))

    def force_at_stiffness(self, k) -> np.ndarray:
        """Force where the tangent stiffness is k [N] (closed form, see above)."""
        k = np.atleast_1d(np.asarray(k, dtype=float))
        return self.force(self.compression_for_stiffness(k))


def infer_active_coils(
    free_length: float = TABLE_II["free_length_m"],
    max_compression: float = TABLE_II["max_compression_m"],
    wire_diameter: float = TABLE_II["wire_diameter_m"],
    end_type: str = "squared-ground",
) -> float:
    """Active coils n from solid height = free length - max compression = (n + n_end) d.

    n_end is the number of inactive wire diameters in the solid height (END_TYPES); the
    default squared-and-ground ends give n = 19.5/3 - 2 = 4.5 for Table II.
    """
    if end_type not in END_TYPES:
        raise ValueError(f"end_type must be one of {', '.join(END_TYPES)}")
    n = (free_length - max_compression) / wire_diameter - END_TYPES[end_type]
    if not n > 0:
        raise ValueError("conical spring: the geometry leaves no active coil")
    return n


def table_ii_spring(active_coils: float | None = None, diameters: str = "mean") -> ConicalSpring:
    """The Table II spring; n inferred by infer_active_coils() unless given.

    ``diameters``: "mean" reads 13.5/29.5 mm as mean coil diameters, "outer" as outer
    diameters (mean = D - d). The travel to solid is the Table II maximum compression.
    """
    t = TABLE_II
    d = t["wire_diameter_m"]
    if diameters == "mean":
        d_small, d_large = t["diameter_small_m"], t["diameter_large_m"]
    elif diameters == "outer":
        d_small, d_large = t["diameter_small_m"] - d, t["diameter_large_m"] - d
    else:
        raise ValueError("diameters must be 'mean' or 'outer'")
    n = infer_active_coils() if active_coils is None else active_coils
    return ConicalSpring(
        t["youngs_modulus_Pa"],
        t["poisson"],
        d,
        0.5 * d_small,
        0.5 * d_large,
        n,
        t["max_compression_m"],
    )


def working_stiffness_range(actuator: ActuatorParams | None = None) -> tuple[float, float]:
    """Linear stiffness range [N/m] the spring must cover, eq. (16) on Table I (Section VI):
    124 and 549 Nm/rad with r = 0.05 m give 24.8 and 109.8 kN/m."""
    r = (actuator or ActuatorParams()).pulley_radius
    return spring_stiffness_for(min(TABLE_I_STIFFNESS), r), spring_stiffness_for(
        max(TABLE_I_STIFFNESS), r
    )


@dataclass(frozen=True)
class LineFit:
    """Least-squares line k = k_rate x + k_offset over [x_lo, x_hi] (eq. (17) form)."""

    k_rate: float
    k_offset: float
    x_lo: float
    x_hi: float
    r_squared: float
    max_abs_residual: float


def fit_line(x: np.ndarray, k: np.ndarray) -> LineFit:
    """Ordinary least squares of k on x (the paper's 'linear regression', Section VI)."""
    x = np.asarray(x, dtype=float)
    k = np.asarray(k, dtype=float)
    a = np.column_stack([x, np.ones_like(x)])
    (slope, icpt), *_ = np.linalg.lstsq(a, k, rcond=None)
    resid = k - (slope * x + icpt)
    ss = float(np.sum((k - k.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss if ss > 0 else 1.0
    return LineFit(
        float(slope), float(icpt), float(x.min()), float(x.max()), r2, float(np.max(np.abs(resid)))
    )


def working_range_fit(
    spring: ConicalSpring, k_range: tuple[float, float] | None = None, *, n: int = 401
) -> LineFit:
    """Regression of the model's dF/dx over the compressions where it spans k_range
    (default: working_stiffness_range(), 24.8 to 109.8 kN/m), sampled uniformly in x."""
    k_lo, k_hi = k_range or working_stiffness_range()
    x_lo, x_hi = spring.compression_for_stiffness([k_lo, k_hi])
    x = np.linspace(x_lo, x_hi, n)
    return fit_line(x, spring.stiffness(x))


def default_anchor_stiffness(actuator: ActuatorParams | None = None) -> float:
    """The middle Table I stiffness (phase 2, 252 Nm/rad) through eq. (16): 50.4 kN/m."""
    r = (actuator or ActuatorParams()).pulley_radius
    return spring_stiffness_for(sorted(TABLE_I_STIFFNESS)[1], r)


def consistent_law_from_model(
    spring: ConicalSpring | None = None,
    params: SpringParams | None = None,
    *,
    anchor_stiffness: float | None = None,
) -> SpringLaw:
    """The consistent law (dF/dx = eq. (17) exactly) anchored on the conical-spring model.

    The anchor is matched in *stiffness*, the quantity both actuators set: at the linear
    stiffness ``anchor_stiffness`` [N/m] (default: default_anchor_stiffness(), 50.4 kN/m)
    the law's compression is eq. (18) of the paper's line and its force is the model's
    force at the compression where the model has that same stiffness. Matching at equal
    compression instead would compare the two springs at different stiffnesses, since the
    model reaches the working range at other compressions than the FEM (see the report).
    """
    s = spring or table_ii_spring()
    p = params or SpringParams()
    k_a = default_anchor_stiffness() if anchor_stiffness is None else anchor_stiffness
    x_a = (k_a - p.k_offset) / p.k_rate
    f_a = float(s.force_at_stiffness(k_a)[0])
    return consistent_law(p, anchor_compression=x_a, anchor_force=f_a)
