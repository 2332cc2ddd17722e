"""Spring force laws of the paper's nonlinear springs (Section III, eqs. (2)-(5), (13), (17)).

A law is a quadratic F(x) = a*x^2 + b*x + c of the compression x [m]. Its methods work
on numpy arrays and on CasADi SX alike (plain arithmetic only).

Two laws are offered:

* ``paper``: F = x * k(x) with k(x) = k_rate*x + k_offset, exactly eqs. (2)-(5) and (13).
  Its derivative is dF/dx = 2*k_rate*x + k_offset, *not* k(x): the paper calls k(x) the
  stiffness (eq. (17), a fit of dF/dx from FEM, Fig. 10) yet builds the force as x*k(x).
  F is negative below x = -k_offset/k_rate (17.9 mm).
* ``consistent``: F = F0 + integral of k(x) dx, so that dF/dx = k(x) (issue "conical spring").
"""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.core.params import SpringParams


@dataclass(frozen=True)
class SpringLaw:
    """F(x) = a x^2 + b x + c [N], with the paper's k(x) = k_rate x + k_offset [N/m]."""

    name: str
    a: float
    b: float
    c: float
    k_rate: float
    k_offset: float
    max_compression: float

    def force(self, x):
        """Spring force F(x) [N] at compression x [m] (eqs. (2), (3), (13))."""
        return (self.a * x + self.b) * x + self.c

    def tangent_stiffness(self, x):
        """dF/dx [N/m]."""
        return 2.0 * self.a * x + self.b

    def energy(self, x):
        """Stored energy U(x) = integral_0^x F dx [J]."""
        return ((self.a / 3.0 * x + self.b / 2.0) * x + self.c) * x

    def stiffness(self, x):
        """The paper's stiffness law k(x) = k_rate x + k_offset, eq. (17) [N/m]."""
        return self.k_rate * x + self.k_offset

    def compression_for_stiffness(self, k):
        """Compression giving the stiffness k [N/m], eq. (18) [m]."""
        return (k - self.k_offset) / self.k_rate

    @property
    def zero_force_compression(self) -> float:
        """Largest root of F(x) = 0 [m]; below it the 'compression' spring pulls."""
        disc = self.b * self.b - 4.0 * self.a * self.c
        if disc < 0:
            return float("-inf")
        return (-self.b + disc**0.5) / (2.0 * self.a)


def paper_law(spring: SpringParams | None = None) -> SpringLaw:
    """The paper's law F = x*(k_rate*x + k_offset), eqs. (2)-(5) and (13)."""
    s = spring or SpringParams()
    return SpringLaw("paper", s.k_rate, s.k_offset, 0.0, s.k_rate, s.k_offset, s.max_compression)


def consistent_law(
    spring: SpringParams | None = None, *, anchor_compression: float, anchor_force: float
) -> SpringLaw:
    """F(x) = F(x_a) + integral_{x_a}^{x} k(s) ds, so that dF/dx equals eq. (17) exactly."""
    s = spring or SpringParams()
    a, b = 0.5 * s.k_rate, s.k_offset
    c = anchor_force - (a * anchor_compression + b) * anchor_compression
    return SpringLaw("consistent", a, b, c, s.k_rate, s.k_offset, s.max_compression)
