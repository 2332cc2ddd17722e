"""A problem's settings: one typed, nested model that is the schema.

``Settings`` is a frozen dataclass of sections; the physics sections are the physics
parameter classes themselves (vsaopt.core.params' SpringParams, BodyParams, ActuatorParams and
vsaopt.tasks.throw.ThrowParams), the others are defined in
vsaopt.config.sections. Every setting's type, default,
range or choices, unit and doc live in its field (vsaopt.core.fields); the checks that span
fields live in the ``__post_init__`` of the section (or of Settings, across sections).
From this model come the schema, the validation of problem files and the schema table of
problems/README.md (vsaopt.config.schema), and the plain-data form (``to_dict``);
vsaopt.config.build makes the physics and OCP objects of a Settings.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from vsaopt.config.effect import check_effect
from vsaopt.config.sections import (
    GRID_MAX,
    INTERVALS_MAX,
    KINDS,
    MAX_MOTORS_PER_DRIVE,
    PATH_MAX,
    SLUG,
    SLUG_FORM,
    TASKS,
    CalibrationSettings,
    EvaluationSettings,
    LossesSettings,
    ModelSettings,
    MotorsSection,
    OcpSettings,
    SizingSection,
    StiffnessSettings,
    TrajectorySettings,
    is_slug,
    is_text,
)
from vsaopt.core.errors import InputError
from vsaopt.core.fields import (
    check_section,
    choice,
    custom,
    from_toml,
    to_toml,
)
from vsaopt.core.params import (
    ActuatorParams,
    BodyParams,
    SeaParams,
    SpringParams,
)
from vsaopt.core.solver_options import TRANSCRIPTION_MIDPOINTS
from vsaopt.core.text import outside
from vsaopt.physics.designs import PAPER_DESIGNS, design_names, has_device, has_springs
from vsaopt.specs.device import DeviceParams
from vsaopt.tasks.throw import CALIBRATE, ThrowParams


def _is_design_list(v: Any) -> bool:
    """A non-empty list of distinct names of registered designs (checked when loaded, so a
    design registered at run time is accepted)."""
    known = design_names()
    return (
        isinstance(v, list | tuple)
        and len(v) > 0
        and all(isinstance(x, str) and x in known for x in v)
        and len(set(v)) == len(v)
    )


def _section(cls: type) -> Any:
    return field(default_factory=cls, metadata={"section": cls})


def _preload_mm(k: float, spring: SpringParams, r: float) -> float:
    """The serial preload [mm] giving torsional stiffness k (eq. 19)."""
    return (k / (2 * r * r) - spring.k_offset) / spring.k_rate * 1e3


@dataclass(frozen=True)
class Settings:
    """A problem's fully resolved settings (SI), checked across sections at construction."""

    name: str = custom(
        "", SLUG_FORM, is_slug, "problem name, names results/NAME (defaults to the file name)"
    )
    description: str = custom(
        "",
        "a one-line text of at most 200 characters",
        is_text,
        "one-line description shown by `vsaopt list`",
    )
    kind: str = custom(
        "baseline",
        f"one of {', '.join(KINDS)}",
        lambda v: isinstance(v, str) and v in KINDS,
        "what to solve (sweep files: see vsaopt.run.sweeps)",
    )
    extends: str | None = custom(
        None,
        f"a problem name: {SLUG_FORM}",
        is_slug,
        "problem whose settings this one extends (a file beside this one, or a named problem)",
    )
    task: str = choice(
        "throw",
        TASKS,
        "the motion solved: the paper's reconstructed throw (a user's motion is a composed "
        'problem: a [task] table with kind = "motion", docs/problem-keys.md)',
    )
    designs: tuple[str, ...] = custom(
        PAPER_DESIGNS,
        "a list of distinct registered design names (rigid, sea, antagonistic, serial, or "
        "one registered with vsaopt.physics.designs.register)",
        _is_design_list,
        "designs solved, in this order, by every problem kind",
        to_toml=list,
        from_toml=tuple,
    )
    model: ModelSettings = _section(ModelSettings)
    spring: SpringParams = _section(SpringParams)
    body: BodyParams = _section(BodyParams)
    actuator: ActuatorParams = _section(ActuatorParams)
    sea: SeaParams = _section(SeaParams)
    throw: ThrowParams = _section(ThrowParams)
    trajectory: TrajectorySettings = _section(TrajectorySettings)
    calibration: CalibrationSettings = _section(CalibrationSettings)
    evaluation: EvaluationSettings = _section(EvaluationSettings)
    stiffness: StiffnessSettings = _section(StiffnessSettings)
    losses: LossesSettings = _section(LossesSettings)
    ocp: OcpSettings = _section(OcpSettings)
    sizing: SizingSection = _section(SizingSection)
    motors: MotorsSection = _section(MotorsSection)
    device: DeviceParams = _section(DeviceParams)

    def __post_init__(self) -> None:
        check_section(self, "")
        for k in self.throw.stiffness:
            self._check_preload(f"throw.stiffness {k:g}", k)
        for name in ("k_min", "k_max"):
            k = getattr(self.stiffness, name)
            self._check_preload(f"stiffness.{name} = {k:g}", k)
        ls = self.losses
        if ls.inertia_linear > 0 or ls.inertia_rotary > 0:
            if self.stiffness.ramp_time <= 0:
                raise InputError(
                    "losses.inertia_* > 0 needs stiffness.ramp_time > 0 [s]: a stiffness step "
                    "would need an infinite motor force"
                )
            if not TRANSCRIPTION_MIDPOINTS[self.ocp.transcription]:
                raise InputError('losses.inertia_* > 0 needs ocp.transcription = "hermite-simpson"')
        self._check_task()
        if self.kind == "realizable-designs":  # it sizes springs: a design must have some
            bare = [d for d in self.designs if not has_springs(d)]
            if bare:
                raise InputError(
                    f"designs: realizable-designs sizes the springs of each design; "
                    f"{', '.join(bare)} has none (choose among "
                    f"{', '.join(d for d in design_names() if has_springs(d))})"
                )
        if self.kind == "device-limited-throw":  # each design needs a device model
            bare = [d for d in self.designs if not has_device(d)]
            if bare:
                raise InputError(
                    f"designs: device-limited-throw needs a device model (device_drives) for "
                    f"each design; {', '.join(bare)} has none"
                )
        elif self.device != DeviceParams():
            raise InputError('device.* applies to kind = "device-limited-throw" only')
        if self.throw.release_speed is CALIBRATE and self.calibration.design == "none":
            raise InputError(
                'throw.release_speed is "calibrate" but calibration.design is "none"; give a '
                "number [rad/s]"
            )
        check_effect(self)  # a setting the problem does not read is refused, not ignored

    def _check_task(self) -> None:
        """A setting that does not apply to the task is refused, never ignored."""
        if self.trajectory.csv and self.throw.stiffness != ThrowParams().stiffness:
            raise InputError(
                "throw.stiffness shapes the reconstructed throw; with a trajectory CSV the "
                "phases are identified on it (impose a stiffness along your motion: a composed "
                'problem, [task] kind = "motion" with decisions.stiffness_Nm_per_rad)'
            )

    def _check_preload(self, what: str, k: float) -> None:
        """A joint stiffness the serial springs can hold: its preload (eq. 19) in 0..max."""
        sp = self.spring
        top = sp.max_compression * 1e3
        x = _preload_mm(k, sp, self.actuator.pulley_radius)
        if not 0 < x <= top * (1 + 1e-9):
            raise InputError(
                f"{what} Nm/rad needs a spring preload of {outside(x, 0.0, top)} mm (eq. 19), "
                f"outside the spring's range 0..{top:g} mm"
            )

    def to_dict(self) -> dict:
        """The settings as plain TOML values (the document `vsaopt show` prints)."""
        return {k: to_toml(v) if k in SECTIONS else v for k, v in _items(self)}

    @classmethod
    def from_dict(cls, data: dict) -> Settings:
        """Settings of a validated, fully defaulted dict (InputError if they disagree)."""
        kw = {k: from_toml(SECTIONS[k], v) if k in SECTIONS else v for k, v in data.items()}
        return cls(**kw)


def _items(s: Settings):
    return ((f.name, getattr(s, f.name)) for f in dataclasses.fields(s))


#: Section name -> its class, in the schema's order.
SECTIONS: dict[str, type] = {
    f.name: f.metadata["section"] for f in dataclasses.fields(Settings) if "section" in f.metadata
}


__all__ = [
    "SECTIONS",
    "SLUG",
    "SLUG_FORM",
    "PATH_MAX",
    "TASKS",
    "KINDS",
    "GRID_MAX",
    "INTERVALS_MAX",
    "MAX_MOTORS_PER_DRIVE",
    "is_slug",
    "is_text",
    "CalibrationSettings",
    "EvaluationSettings",
    "LossesSettings",
    "ModelSettings",
    "OcpSettings",
    "Settings",
    "MotorsSection",
    "SizingSection",
    "StiffnessSettings",
    "TrajectorySettings",
]
