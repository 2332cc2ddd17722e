"""The spring-sizing search's settings (grids, limits, buckling rule); no solver, so that
vsaopt.config can read the defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

from vsaopt.physics.spring_design import CHROME_SILICON, Material

#: Default share of the compression window kept free at each end in the OCP (the nodes
#: bound the motion between them too; [sizing] limit_margin).
LIMIT_MARGIN = 0.01

#: Buckling rules of the search (SizingSettings.buckling).
BUCKLING_RULES = ("mean", "small", "guided")


@dataclass(frozen=True)
class SizingSettings:
    """The search's grids and limits (defaults: those of the reported run)."""

    material: Material = field(default=CHROME_SILICON)
    end_type: str = "squared-ground"
    clash_allowance: float = 0.15
    max_fit_error: float = 0.10
    rho_margin: float = 0.02
    betas: tuple[float, ...] = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6)
    s_values: tuple[float, ...] = (0.5, 0.6, 0.7, 0.8, 1.0)
    radii: tuple[float, ...] = (0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.10, 0.13, 0.16, 0.2)
    c_large: tuple[float, ...] = (5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0, 17.0, 20.0, 24.0)
    n_min: float = 3.0
    n_max: float = 30.0
    c_small_min: float = 4.0
    #: buckling rule (Shigley eq. 10-13, ends squared and ground): "mean" applies it with
    #: the cone's mean diameter (an estimate: a cone is stiffer against buckling than a
    #: cylinder of its small diameter, less than one of its large), "small" with the small
    #: diameter (conservative, HelicalSpring.buckling_safe, always reported), "guided" not
    #: at all (springs on a rod or in a sleeve)
    buckling: str = "mean"
    #: springs side by side per side of the design (a SpringBank; 1 = a single spring)
    parallel_counts: tuple[int, ...] = (1, 2, 3, 4, 6, 8, 12, 16)
    search_grid_points: int = 801
    verify_grid_points: int = 16001
    refine: bool = True

    def __post_init__(self) -> None:
        if self.buckling not in BUCKLING_RULES:
            raise ValueError(f"buckling must be one of {', '.join(BUCKLING_RULES)}")
