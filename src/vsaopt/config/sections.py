"""The sections of a problem's settings other than the physics parameter classes:
[model], [trajectory], [calibration], [evaluation], [stiffness], [losses], [ocp], [sizing]
and [motors] (vsaopt.config.settings assembles them into Settings)."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any

from vsaopt.core.energy import OBJECTIVES_ALL, STEP_CONVENTIONS
from vsaopt.core.errors import InputError
from vsaopt.core.fields import (
    check_section,
    choice,
    custom,
    flag,
    integer,
    names,
    number,
    off_by_default,
)
from vsaopt.core.params import (
    STIFFNESS_RATE_MAX,
    TABLE_I_STIFFNESS,
)
from vsaopt.core.solver_options import IPOPT_MAX_ITER, MAX_STIFFNESS_STARTS
from vsaopt.physics.losses import COULOMB_EPS_LINEAR, COULOMB_EPS_ROTARY
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.physics.motors import GEARHEADS, MOTORS
from vsaopt.physics.spring_design import MATERIALS
from vsaopt.specs.baseline import BaselineSpec
from vsaopt.specs.sizing import BUCKLING_RULES, LIMIT_MARGIN, SizingSettings

#: A problem name: a plain slug (it names the results directory).
SLUG = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
SLUG_FORM = "a plain name (letters, digits, - and _, at most 64 characters)"
#: The longest path (trajectory.csv) a problem file may give [characters].
PATH_MAX = 1024
#: The tasks of the kind-based layout (vsaopt.tasks): the paper's reconstructed throw (a user's
#: motion is a composed problem: a [task] table, vsaopt.compose).
TASKS = ("throw",)
KINDS = (
    "baseline",
    "optimal-stiffness",
    "free-throw",
    "realizable-designs",
    "device-limited-throw",
    "sweep",
)
GRID_MAX = 200001  # closed-form grid points: ~0.1 s per evaluation, a few MB
INTERVALS_MAX = 10000  # OCP mesh intervals: minutes of Ipopt, a few hundred MB


def is_slug(v: Any) -> bool:
    """True for a plain name: letters, digits, '-' and '_', 1..64 characters."""
    return isinstance(v, str) and SLUG.fullmatch(v) is not None


def is_text(v: Any) -> bool:
    """A one-line printable text of at most 200 characters."""
    return isinstance(v, str) and len(v) <= 200 and v.isprintable()


def _is_path(v: Any) -> bool:
    return isinstance(v, str) and len(v.strip()) > 0 and len(v) <= PATH_MAX and v.isprintable()


def _defaults_of(cls) -> dict:
    """A dataclass's own field defaults: the model-layer objects hold them, the settings
    sections take them from there (no default written twice)."""
    return {f.name: f.default for f in dataclasses.fields(cls)}


_MODEL = _defaults_of(Model)
_BASELINE = _defaults_of(BaselineSpec)
_SIZING = _defaults_of(SizingSettings)


@dataclass(frozen=True)
class ModelSettings:
    """[model]: the spring law and the energy conventions of the closed form."""

    law: str = choice("paper", ("paper", "consistent"), "spring force law (vsaopt.physics.spring)")
    tuning_work_convention: str = choice(
        _MODEL["tuning_work_convention"],
        STEP_CONVENTIONS,
        "work of a preload jump (vsaopt.core.energy)",
    )
    serial_drive: str = choice(
        _MODEL["serial_drive"],
        SERIAL_DRIVES,
        "serial drive power T*theta_out_d (paper) or T*theta_in_d",
    )

    def __post_init__(self) -> None:
        check_section(self, "model")


@dataclass(frozen=True)
class TrajectorySettings:
    """[trajectory]: a user's CSV trajectory replacing the throw."""

    csv: str | None = custom(
        None,
        f"a non-empty path to a CSV file (at most {PATH_MAX} characters)",
        _is_path,
        "user trajectory replacing the throw (relative to the problem file)",
    )
    half_window: int = integer(
        _BASELINE["csv_half_window"], 1, 100, "derivative fit half-width [samples]"
    )

    def __post_init__(self) -> None:
        check_section(self, "trajectory")


@dataclass(frozen=True)
class CalibrationSettings:
    """[calibration]: which Table III energy fixes the release speed."""

    design: str = choice(
        _BASELINE["calibrate"],
        ("serial", "antagonistic", "none"),
        "design whose Table III energy fixes the release speed",
    )
    quantity: str = choice(
        "energy_J",
        ("energy_J", "link_work_J"),
        "what is matched: the input work, or the link work (W_out, Section VII)",
    )
    target_energy_J: float | None = number(
        None, "energy matched (default: the design's Table III value)", hi=1e6, unit="J"
    )

    def __post_init__(self) -> None:
        check_section(self, "calibration")


@dataclass(frozen=True)
class EvaluationSettings:
    """[evaluation]: the closed form's grid and extra tables."""

    grid_points: int = integer(_BASELINE["grid_points"], 101, GRID_MAX, "closed-form grid size")
    readings: bool = flag(
        False, "baseline: also write the reading map (readings.csv/md, vsaopt.studies.readings)"
    )

    def __post_init__(self) -> None:
        check_section(self, "evaluation")


@dataclass(frozen=True)
class StiffnessSettings:
    """[stiffness]: the free stiffness of the OCP problems [Nm/rad, Nm/rad/s, s]."""

    # Table I's range: for the serial design also the spring's valid preloads (eq. 19)
    k_min: float = number(
        TABLE_I_STIFFNESS[0], "lower bound of the free stiffness", hi=1e5, unit="Nm/rad"
    )
    k_max: float = number(
        TABLE_I_STIFFNESS[-1], "upper bound of the free stiffness", hi=1e5, unit="Nm/rad"
    )
    rate_max: float = number(STIFFNESS_RATE_MAX, "bound on |dk/dt|", hi=1e8, unit="Nm/rad/s")
    start: str = choice(
        "baseline",
        ("baseline", "free"),
        "free stiffness at t_start: the baseline's (Table I's first value: the optimum "
        "starts with the baseline's stored energy) or free",
    )
    ramp_time: float = off_by_default(
        "s",
        "OCP problems: replace each Table I step by a linear ramp this long (needed "
        "with motor inertia)",
        hi=1.0,
    )

    def __post_init__(self) -> None:
        check_section(self, "stiffness")
        if not self.k_min < self.k_max:
            raise InputError(
                "stiffness.k_min must be < stiffness.k_max [Nm/rad], got "
                f"{self.k_min:g} and {self.k_max:g}"
            )


@dataclass(frozen=True)
class LossesSettings:
    """[losses]: motor losses of the OCP (vsaopt.physics.losses), all off by default."""

    viscous_linear: float = off_by_default(
        "N s/m", "viscous damping of linear drives (q1, q2, serial preload)"
    )
    viscous_rotary: float = off_by_default("Nm s/rad", "viscous damping of the serial output drive")
    coulomb_linear: float = off_by_default("N", "Coulomb friction of linear drives (smoothed)")
    coulomb_rotary: float = off_by_default(
        "Nm", "Coulomb friction of the serial output drive (smoothed)"
    )
    coulomb_eps_linear: float = number(COULOMB_EPS_LINEAR, "friction smoothing", hi=1e3, unit="m/s")
    coulomb_eps_rotary: float = number(
        COULOMB_EPS_ROTARY, "friction smoothing", hi=1e3, unit="rad/s"
    )
    copper_linear: float = off_by_default(
        "W/N^2", "copper loss coefficient R/(k_t G)^2 of linear drives"
    )
    copper_rotary: float = off_by_default(
        "W/(Nm)^2", "copper loss coefficient of the serial output drive"
    )
    inertia_linear: float = off_by_default(
        "kg", "reflected motor inertia of linear drives (q1, q2, serial preload)"
    )
    inertia_rotary: float = off_by_default(
        "kg m^2", "reflected motor inertia of the serial output drive"
    )
    regen_efficiency: float = number(
        0.0,
        "share of negative electrical power recovered",
        hi=1.0,
        strict=False,
        interval=True,
    )

    def __post_init__(self) -> None:
        check_section(self, "losses")


@dataclass(frozen=True)
class OcpSettings:
    """[ocp]: transcription, mesh, what is solved, and Ipopt's options."""

    transcription: str = choice(
        "hermite-simpson", ("trapezoidal", "hermite-simpson"), "collocation scheme"
    )
    intervals: int = integer(400, 10, INTERVALS_MAX, "mesh intervals")
    objectives: tuple[str, ...] = names(
        ("net", "positive", "absolute"), OBJECTIVES_ALL, "energy conventions optimised"
    )
    serial_drives: tuple[str, ...] = names(
        ("output",),
        ("output", "input"),
        "serial drive power forms solved (optimal-stiffness problems)",
    )
    studies: bool = flag(
        False,
        "also publish the baseline-OCP agreement and mesh-convergence tables (free "
        "throw: its optimum on half and twice the mesh)",
    )
    ipopt_max_iter: int = integer(IPOPT_MAX_ITER, 0, 100000, "Ipopt max_iter")
    ipopt_tol: float = number(1e-8, "Ipopt tol", hi=1.0)
    starts: int = integer(
        1,
        1,
        MAX_STIFFNESS_STARTS,
        "initial guesses of k(t) of each optimal-stiffness OCP (the baseline profile, and "
        "it moved toward constant at its start or largest value), the lowest converged energy "
        "kept and the spread of all reported (vsaopt.studies.stiffness_starts)",
    )
    confirm_baseline: bool = flag(
        True, "also solve the baseline as an OCP (ocp_energy_J, ocp_status, ocp_iterations)"
    )
    reuse_solvers: bool = flag(
        False,
        "sweeps: build each OCP with its data as NLP parameters and reuse the solver of "
        "its structure across the points a worker solves (vsaopt.ocp.cache; the same "
        "optima up to rounding; what it saves: results/benchmarks/bench_ocp.md)",
    )

    def __post_init__(self) -> None:
        check_section(self, "ocp")

    def ipopt_options(self) -> dict:
        """Ipopt's options of the problem's OCP solves (over vsaopt.ocp.solve's defaults)."""
        return {"max_iter": self.ipopt_max_iter, "tol": self.ipopt_tol}


@dataclass(frozen=True)
class SizingSection:
    """[sizing]: the spring search of the realizable-designs problem (vsaopt.studies.sizing)."""

    material: str = choice(
        next(k for k, m in MATERIALS.items() if m == _SIZING["material"]),
        tuple(MATERIALS),
        "spring wire (Shigley Tables 10-4 to 10-6)",
    )
    max_springs_in_parallel: int = integer(
        max(_SIZING["parallel_counts"]),
        1,
        max(_SIZING["parallel_counts"]),
        "largest bank of identical springs per side searched (counts "
        + ", ".join(str(c) for c in _SIZING["parallel_counts"])
        + " up to it)",
    )
    buckling: str = choice(
        _SIZING["buckling"], BUCKLING_RULES, "buckling rule of the search (vsaopt.studies.sizing)"
    )
    max_fit_error: float = number(
        _SIZING["max_fit_error"],
        "largest relative force error of the spring's fitted quadratic law",
        hi=1.0,
    )
    limit_margin: float = number(
        LIMIT_MARGIN,
        "share of the compression window kept free at each end by the OCP's path constraints",
        hi=0.4,
        strict=False,
        interval=True,
    )

    def __post_init__(self) -> None:
        check_section(self, "sizing")


#: Largest number of motor units per drive the motor study may try.
MAX_MOTORS_PER_DRIVE = 4096
#: Most starts per design x count of the motor study (each an OCP solve).
MAX_MOTOR_STARTS = 16


def _is_counts(v: Any) -> bool:
    """A non-empty, strictly increasing list of integers in [1, MAX_MOTORS_PER_DRIVE]."""
    return (
        isinstance(v, list | tuple)
        and len(v) > 0
        and all(
            isinstance(c, int) and not isinstance(c, bool) and 1 <= c <= MAX_MOTORS_PER_DRIVE
            for c in v
        )
        and all(a < b for a, b in zip(v, v[1:], strict=False))
    )


@dataclass(frozen=True)
class MotorsSection:
    """[motors]: the motor study of the realizable-designs problem (vsaopt.studies.motor_study):
    every drive of both designs gets ``count`` units of one motor and gearhead."""

    motor: str = choice(
        "none",
        ("none", *MOTORS),
        "motor of every drive (vsaopt.physics.motors; none: no motor study)",
    )
    gearhead: str = choice(
        next(iter(GEARHEADS)), tuple(GEARHEADS), "gearhead of every motor (vsaopt.physics.motors)"
    )
    counts: tuple[int, ...] = custom(
        (16, 32, 64, 128, 256),
        f"a strictly increasing list of integers in [1, {MAX_MOTORS_PER_DRIVE}]",
        _is_counts,
        "motor units per drive tried, in order",
        to_toml=list,
        from_toml=tuple,
    )
    regen_efficiency: float = number(
        0.0,
        "share of the motors' negative electrical power recovered",
        hi=1.0,
        strict=False,
        interval=True,
    )
    starts: int = integer(
        3,
        1,
        MAX_MOTOR_STARTS,
        "deterministic starts of each design x count's OCP, the best converged one kept",
    )

    def __post_init__(self) -> None:
        check_section(self, "motors")
