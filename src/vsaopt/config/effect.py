"""The settings that take effect, per problem kind and task: one table, one check.

A setting changed from its default that the problem's kind (or task, or designs) never
reads would be accepted and ignored, giving byte-identical results; ``check_effect``
refuses it instead, in one line naming the key and why. The tables say what each kind's
solver (vsaopt.run.runner, vsaopt.run.baseline_run) reads; a section absent from a kind's
entry is read by none of its code, a section listed with keys is read for those keys only.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from vsaopt.core.errors import InputError
from vsaopt.core.fields import default_of

#: The sections of a throw (or motion) study: the model, the task and its evaluation.
_STUDY = (
    "model",
    "spring",
    "body",
    "actuator",
    "sea",
    "throw",
    "trajectory",
    "calibration",
    "evaluation",
)
#: OCP keys of the baseline's confirmation (vsaopt.run.baseline_run) and of sweeps' workers.
_CONFIRM = ("confirm_baseline", "transcription", "intervals", "reuse_solvers")
#: The stiffness bounds of an optimised stiffness (vsaopt.config.build.stiffness_spec).
_BOUNDS = ("k_min", "k_max", "rate_max", "start")

#: kind -> {section: None (every key) or the keys read}.
READS: dict[str, dict[str, tuple[str, ...] | None]] = {
    "baseline": {**dict.fromkeys(_STUDY), "ocp": _CONFIRM},
    "optimal-stiffness": {**dict.fromkeys(_STUDY), "ocp": None, "stiffness": None, "losses": None},
    "free-throw": {**dict.fromkeys(_STUDY), "ocp": None, "stiffness": _BOUNDS},
    "realizable-designs": {
        **dict.fromkeys(_STUDY),
        "ocp": None,
        "stiffness": _BOUNDS,
        "sizing": None,
        "motors": None,
    },
    "device-limited-throw": {"body": None, "actuator": ("pulley_radius",), "device": None},
}

#: Why a section takes no effect outside the kinds that read it.
WHY = {
    "losses": "motor losses enter the optimal-stiffness OCP only",
    "stiffness": "it bounds an optimised stiffness (optimal-stiffness, free-throw, "
    "realizable-designs)",
    "stiffness.ramp_time": "it ramps the Table I steps of the optimal-stiffness OCP only",
    "sizing": "springs are sized by realizable-designs only",
    "motors": "datasheet motors drive realizable-designs only",
    "ocp": "this kind solves no OCP with it (a baseline reads ocp.confirm_baseline, "
    "transcription, intervals and reuse_solvers)",
}
DEVICE_WHY = (
    "device-limited-throw frees the motion and takes its motors, gearheads and springs "
    "from [device]"
)


def _changed(section: Any) -> list[str]:
    """The keys of a section instance that differ from their defaults."""
    cls = type(section)
    return [
        f.name
        for f in dataclasses.fields(cls)
        if "spec" in f.metadata and getattr(section, f.name) != default_of(cls, f.name)
    ]


def _refuse(kind: str, key: str, why: str) -> InputError:
    return InputError(f'{key} has no effect in kind = "{kind}": {why}; remove it')


def check_effect(s: Any) -> None:
    """Refuse every changed setting the problem (``s``, a Settings) does not read."""
    reads = READS.get(s.kind)
    if reads is None:
        return
    for section in _sections(s):
        changed = _changed(getattr(s, section))
        if section not in reads:
            extra = changed
        else:
            read = reads[section]
            extra = [] if read is None else [k for k in changed if k not in read]
        if extra:
            key = f"{section}.{extra[0]}"
            if s.kind == "device-limited-throw":
                if key == "trajectory.csv":
                    raise InputError(
                        "trajectory.csv (--trajectory) has no effect: device-limited-throw "
                        "frees the motion"
                    )
                raise _refuse(s.kind, key, DEVICE_WHY)
            why = WHY.get(key) or WHY.get(section, "this kind does not read it")
            raise _refuse(s.kind, key, why)
    _check_conditional(s)
    if s.kind == "device-limited-throw":
        check_budget(s)
        check_spring_budget(s)


def check_budget(s: Any) -> None:
    """A motor budget that buys fewer units than a design has drives makes the device OCP
    infeasible before it starts: refused naming device.motor_mass_kg."""
    from vsaopt.physics.designs import get_design
    from vsaopt.physics.motor_unit import catalogue_unit

    dev = s.device
    unit = catalogue_unit(dev.motor, current_factor=dev.current_factor)[0]
    units = math.floor(dev.motor_mass_kg / unit.mass_kg + 1e-9)  # as device_throw counts
    for design in s.designs:
        need = len(get_design(design).device_drives)
        if units < need:
            raise InputError(
                f"device.motor_mass_kg = {dev.motor_mass_kg:g} kg buys {units} unit(s) of the "
                f'"{dev.motor}" motor + gearhead ({unit.mass_kg:.4g} kg each); {design} needs '
                f"at least {need} (one per drive): raise the budget or choose a smaller motor"
            )


def check_spring_budget(s: Any) -> None:
    """A spring budget below one conical spring bank (the least a design with such springs
    can carry) makes the device OCP infeasible: refused naming device.spring_mass_kg.
    (Checked when the budget is not the default, which carries several banks: the bank's
    mass comes from the spring fit, 0.3 s the first time.)"""
    dev = s.device
    if dev.spring_mass_kg == default_of(type(dev), "spring_mass_kg"):
        return
    from vsaopt.physics.designs import get_design

    banked = [d for d in s.designs if get_design(d).device_springs == "conical-bank"]
    if not banked:
        return
    from vsaopt.physics.device_springs import conical_bank

    least = conical_bank(1.0).mass
    if dev.spring_mass_kg < least:
        raise InputError(
            f"device.spring_mass_kg = {dev.spring_mass_kg:g} kg is below one conical spring "
            f"bank ({least:.4g} kg), the least {banked[0]} carries: raise the budget"
        )


def _sections(s: Any) -> list[str]:
    """The section names of a Settings ([device] has its own check in Settings)."""
    fields = dataclasses.fields(s)
    return [f.name for f in fields if "section" in f.metadata and f.name != "device"]


def _check_conditional(s: Any) -> None:
    """Settings that take effect only with another one: a design, a motor."""
    if "sea" not in s.designs and _changed(s.sea):
        key = f"sea.{_changed(s.sea)[0]}"
        raise InputError(f"{key} has no effect: the design sea is not in designs; remove it")
    if s.kind == "realizable-designs" and s.motors.motor == "none":
        extra = [k for k in _changed(s.motors) if k != "motor"]
        if extra:
            raise InputError(
                f'motors.{extra[0]} has no effect with motors.motor = "none" (no motor study); '
                "give a motor or remove it"
            )
