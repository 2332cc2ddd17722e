"""Physical parameters of the paper, with units and sources.

All values are SI. Section IV gives the inertias, Section VI and Table II the spring and
the pulley radius. These dataclasses are also the [spring], [body] and [actuator] sections
of a problem's settings (vsaopt.config.settings): each field carries its form, range, unit and doc
(vsaopt.core.fields), and its default is the only one.
"""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.core.fields import check_section, number


@dataclass(frozen=True)
class SpringParams:
    """The conical spring's linearised stiffness law, eq. (17): k(x) = k_rate*x + k_offset.

    k_rate [N/m^2] and k_offset [N/m] are the paper's regression (Section VI); the maximum
    compression [m] is Table II.
    """

    k_rate: float = number(2.4e7, "eq. (17) slope", hi=1e10, unit="N/m^2")
    k_offset: float = number(
        -4.3e5, "eq. (17) offset", lo=-1e9, hi=1e9, unit="N/m", strict=False, interval=True
    )
    max_compression: float = number(22.5e-3, "Table II", hi=1.0, unit="m")

    def __post_init__(self) -> None:
        check_section(self, "spring")


@dataclass(frozen=True)
class BodyParams:
    """Point-mass segments of Section IV: masses [kg] and lengths [m] (refs. [11], [12])."""

    m_forearm: float = number(1.254, "Section IV", hi=100.0, unit="kg")
    l_cog_forearm: float = number(0.11, "Section IV", hi=10.0, unit="m")
    m_hand: float = number(0.47, "Section IV", hi=100.0, unit="kg")
    l_forearm: float = number(0.257, "Section IV", hi=10.0, unit="m")
    l_cog_hand: float = number(0.095, "Section IV", hi=10.0, unit="m")
    m_ball: float = number(0.15, "Section IV", hi=100.0, unit="kg", strict=False)

    def __post_init__(self) -> None:
        check_section(self, "body")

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

    pulley_radius: float = number(0.05, "Section VI, r", hi=1.0, unit="m")

    def __post_init__(self) -> None:
        check_section(self, "actuator")


@dataclass(frozen=True)
class SeaParams:
    """The fixed-stiffness series elastic actuator (design ``sea``, not in the paper): its
    one linear torsional spring [Nm/rad]. The default is Table I's middle phase (a choice,
    not a paper value)."""

    stiffness: float = number(252.0, "k_s of the sea design", hi=1e6, unit="Nm/rad")

    def __post_init__(self) -> None:
        check_section(self, "sea")


#: Table I of the paper, fast throw [Nm/rad], phases 1..3.
TABLE_I_STIFFNESS = (124.0, 252.0, 549.0)
#: Table III of the paper [J].
TABLE_III_ENERGY = {"antagonistic": 26.5, "serial": 19.0}
#: Default bound on the free stiffness's rate |dk/dt| [Nm/rad/s]: the whole Table I range
#: in 8.5 ms, shorter than any Table I phase (vsaopt.ocp.builders.StiffnessSpec).
STIFFNESS_RATE_MAX = 5e4
#: Section V: the ball leaves the hand at 0.225 s.
RELEASE_TIME = 0.225
