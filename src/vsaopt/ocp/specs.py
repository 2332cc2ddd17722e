"""What an OCP is built from and what building gives (vsaopt.ocp.builders): the stiffness,
free-motion and problem specifications, and the built NLP with its layout."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from vsaopt.core.params import STIFFNESS_RATE_MAX, TABLE_I_STIFFNESS
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.objectives import OBJECTIVES as _OBJECTIVE_REGISTRY
from vsaopt.physics.designs import DESIGN_NAMES, get_design
from vsaopt.physics.losses import ActuatorLosses

OBJECTIVES = tuple(_OBJECTIVE_REGISTRY)
DESIGNS = DESIGN_NAMES


@dataclass(frozen=True)
class StiffnessSpec:
    """Fixed profile (``mode='fixed'``) or free state with bounds [Nm/rad, Nm/rad/s].

    Default bounds: Table I's range [124, 549] Nm/rad, which for the serial design is
    also the spring's valid preload range x in [18.95, 22.49] mm <= max_compression 22.5
    mm (eq. (19)); rate bound 5e4 Nm/rad/s (the whole range in 8.5 ms, shorter than any
    Table I phase). ``rate_penalty`` [J/s] adds rate_penalty * integral of
    (u / rate_max)^2 dt to the objective, a regulariser that picks one smooth solution
    where the objective is degenerate (``net``; serial design); it is reported apart
    (``penalty_J``) and excluded from every energy. ``k_start`` [Nm/rad] fixes k(t_start)
    (None: free): from the baseline's stiffness, the optimum starts with the baseline's
    stored energy and cannot buy a saving with a pre-loaded start.
    """

    mode: str = "fixed"
    k_min: float = TABLE_I_STIFFNESS[0]
    k_max: float = TABLE_I_STIFFNESS[-1]
    rate_max: float = STIFFNESS_RATE_MAX
    rate_penalty: float = 1.0
    k_start: float | None = None

    def __post_init__(self) -> None:
        if self.mode not in ("fixed", "free"):
            raise ValueError("stiffness mode must be 'fixed' or 'free'")
        if not 0 < self.k_min <= self.k_max:
            raise ValueError("stiffness bounds must satisfy 0 < k_min <= k_max")
        if not self.rate_max > 0:
            raise ValueError("stiffness rate_max must be > 0")
        tol = 1e-9 * self.k_max  # a profile's value may miss a bound by rounding
        if self.k_start is not None and not self.k_min - tol <= self.k_start <= self.k_max + tol:
            raise ValueError("stiffness k_start must lie in [k_min, k_max]")


@dataclass(frozen=True)
class FreeMotionSpec:
    """Free throw: rest (theta_d = 0, and theta_dd = 0 with ``rest_accel``) in the loading
    posture at t_start, release speed at release_time, rest at t_end, theta within
    [theta_min, theta_max] [rad]."""

    theta_start: float
    release_speed: float
    theta_min: float
    theta_max: float
    accel_max: float = 2e4
    rest_accel: bool = True  # theta_dd = 0 at t_start and t_end as well (true rest)


@dataclass(frozen=True)
class OcpSpec:
    """What to build: design, objective, transcription, about n intervals, stiffness.

    ``net_form='end-state'`` replaces the quadrature of the net power by its exact value
    for a conservative model, the change of link kinetic energy + ball + spring energy
    (valid for the antagonistic design and the serial 'output' form; the serial 'input'
    form is not conservative when k varies, see vsaopt.studies.optimal).

    ``spring_limits`` (lo, hi) [m]: the realizability path constraints (vsaopt.studies.realizable):
    every spring's compression within [lo, hi] at every collocation point, the serial
    springs deflected by -/+ r T / k_tors included (the limits carry force >= 0 and stress
    <= allowable as compressions, for a law increasing over them).

    ``motor_limits`` ((drive, vsaopt.physics.motors.DriveLimits), ...): the motors' supply voltage,
    speed and gearhead torque as constraints at every quadrature point (vsaopt.ocp.works).
    """

    design: str
    objective: str = "net"
    transcription: str = "hermite-simpson"
    n: int = 100
    stiffness: StiffnessSpec = field(default_factory=StiffnessSpec)
    losses: ActuatorLosses | None = None
    compression_bounds: tuple[float, float] | None = None
    spring_limits: tuple[float, float] | None = None
    motor_limits: tuple | None = None
    motion: FreeMotionSpec | None = None
    net_form: str = "quadrature"
    refine: int = 1
    drives: str = "constraints"

    def __post_init__(self) -> None:
        if self.drives not in ("constraints", "eliminated"):
            raise ValueError("drives must be 'constraints' or 'eliminated'")
        if self.net_form not in ("quadrature", "end-state"):
            raise ValueError("net_form must be 'quadrature' or 'end-state'")
        get_design(self.design)
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}")
        Transcription(self.transcription)
        if self.spring_limits is not None and not self.spring_limits[0] < self.spring_limits[1]:
            raise ValueError("spring_limits must be (lo, hi) with lo < hi [m]")


@dataclass
class BuiltProblem:
    """An NLP ready for nlpsol, its bounds and guess, and how to read its solution."""

    spec: OcpSpec
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    output_exprs: dict
    static: dict
    layout: list
    objective_scale: float
    build_time_s: float = 0.0
    _outputs: ca.Function | None = None
    p: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: nlpsol's grad_f, jac_g and hess_lag by structure (vsaopt.ocp.structured), or None
    derivatives: dict | None = None
    #: (symbols, values) the outputs hold besides the NLP's (a structured build's data)
    output_subs: tuple | None = None

    @property
    def square(self) -> bool:
        """As many unknowns as constraints, all of them equalities: the NLP is a system of
        equations g(x) = c, whose solution the objective does not choose (bounds on x only
        say where it may lie)."""
        return self.x0.size == self.lbg.size and bool(np.all(self.lbg == self.ubg))

    @property
    def outputs(self) -> ca.Function:
        """Function x -> named outputs (histories, works, energies); built on first use,
        after the solve, so that it does not count as build time. A parametric NLP's
        parameters are replaced by their values."""
        if self._outputs is None:
            names = sorted(self.output_exprs)
            exprs = [self.output_exprs[k] for k in names]
            if self.output_subs is not None:
                exprs = ca.substitute(exprs, [self.output_subs[0]], [self.output_subs[1]])
            if "p" in self.nlp:
                exprs = ca.substitute(exprs, [self.nlp["p"]], [ca.DM(self.p)])
            self._outputs = ca.Function("outputs", [self.nlp["x"]], exprs, ["x"], names)
        return self._outputs
