"""Physical parameters of the paper, with units and sources.

All values are SI. Section IV gives the inertias, Section VI and Table II the spring and
the pulley radius.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SpringParams:
    """The conical spring's linearised stiffness law, eq. (17): k(x) = k_rate*x + k_offset.

    k_rate [N/m^2] and k_offset [N/m] are the paper's regression (Section VI); the maximum
    compression [m] is Table II.
    """

    k_rate: float = 2.4e7
    k_offset: float = -4.3e5
    max_compression: float = 22.5e-3

    def __post_init__(self) -> None:
        if not self.k_rate > 0:
            raise ValueError("spring.k_rate must be > 0 [N/m^2]")
        if not self.max_compression > 0:
            raise ValueError("spring.max_compression must be > 0 [m]")


@dataclass(frozen=True)
class BodyParams:
    """Point-mass segments of Section IV: masses [kg] and lengths [m] (refs. [11], [12])."""

    m_forearm: float = 1.254
    l_cog_forearm: float = 0.11
    m_hand: float = 0.47
    l_forearm: float = 0.257
    l_cog_hand: float = 0.095
    m_ball: float = 0.15

    def __post_init__(self) -> None:
        for name in ("m_forearm", "l_cog_forearm", "m_hand", "l_forearm", "l_cog_hand"):
            if not getattr(self, name) > 0:
                raise ValueError(f"body.{name} must be > 0")
        if not self.m_ball >= 0:
            raise ValueError("body.m_ball must be >= 0 [kg]")

    @property
    def j_forearm(self) -> float:
        """J_forearm = m_forearm * l_COG_forearm^2 [kg m^2] (Section IV)."""
        return self.m_forearm * self.l_cog_forearm**2

    @property
    def j_hand(self) -> float:
        """J_hand = m_hand * (l_forearm + l_COG_hand)^2 [kg m^2] (Section IV)."""
        return self.m_hand * (self.l_forearm + self.l_cog_hand) ** 2

    @property
    def j_ball(self) -> float:
        """J_ball = m_ball * (l_forearm + l_COG_hand)^2 [kg m^2] (Section IV)."""
        return self.m_ball * (self.l_forearm + self.l_cog_hand) ** 2

    @property
    def j_before(self) -> float:
        """J_total_before = J_forearm + J_hand + J_ball: ball held [kg m^2]."""
        return self.j_forearm + self.j_hand + self.j_ball

    @property
    def j_after(self) -> float:
        """J_total_after = J_forearm + J_hand: after release [kg m^2]."""
        return self.j_forearm + self.j_hand


@dataclass(frozen=True)
class ActuatorParams:
    """Geometry shared by both designs: the driven pulley radius r [m] (Section VI)."""

    pulley_radius: float = 0.05

    def __post_init__(self) -> None:
        if not self.pulley_radius > 0:
            raise ValueError("actuator.pulley_radius must be > 0 [m]")


#: Table I of the paper, fast throw [Nm/rad], phases 1..3.
TABLE_I_STIFFNESS = (124.0, 252.0, 549.0)
#: Table III of the paper [J].
TABLE_III_ENERGY = {"antagonistic": 26.5, "serial": 19.0}
#: Section V: the ball leaves the hand at 0.225 s.
RELEASE_TIME = 0.225
