"""The [device] and [spring] tables of a composed problem (vsaopt.compose.problem): each drive's
motor + gearhead train (ideal, a catalogue size, every size, or a user's), the capstans of the
paper's two-drive designs, their springs' count; any setting that takes no effect is refused in
one line naming it.
"""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.compose.motor import Drivetrain, GearheadData, MotorData, catalogue_train
from vsaopt.compose.schema import check_table
from vsaopt.core.errors import InputError

#: quantities that need a motor model (not an ideal drive)
MOTOR_QUANTITIES = (
    "electrical_power",
    "copper_loss",
    "motor_current",
    "motor_torque",
    "motor_speed",
    "voltage",
)


@dataclass(frozen=True)
class Device:
    """Each drive's device: ideal (train None), or a motor + gearhead train; the regeneration
    efficiency and whether the limits are held."""

    train: Drivetrain | None
    motor: str
    regen_efficiency: float = 0.0
    limits: bool = True
    #: device.motor = "catalogue": the sizes to enumerate (within the mass budget)
    candidates: tuple[str, ...] = ()
    max_mass_kg: float | None = None
    #: the paper's designs: identical springs in parallel on each side ([spring] count)
    spring_count: int = 1
    #: a decided stiffness keeps the paper's springs in range as a constraint (else: checked)
    hold_spring_range: bool = True
    #: the paper's designs with a motor: each linear drive's capstan radius [m] (data) and the
    #: range a decided one takes (vsaopt.specs.device)
    capstan_radius_m: float = 0.01
    capstan_range_m: tuple[float, float] = (0.004, 0.05)
    #: the paper's designs, decisions.gear_ratio = "catalogue": one candidate's ratio per drive
    drive_ratios: tuple[float, ...] | None = None


def no_effect(raw: dict, key: str, why: str, where: str, table: str) -> None:
    """Refuse table.key of raw (a setting that takes no effect), naming it and why."""
    if key in raw:
        raise InputError(f"{where}: {table}.{key} has no effect: {why}")


#: the keys of a user's motor and gearhead without which the device is not defined
REQUIRED = (
    "terminal_resistance_ohm",
    "torque_constant_Nm_per_A",
    "supply_voltage_V",
    "max_current_A",
    "max_speed_rad_per_s",
    "ratio",
)


def _user_train(dev: dict, raw_dev: dict, where: str) -> Drivetrain:
    for tab in ("user_motor", "user_gearhead"):
        if tab not in raw_dev:
            raise InputError(f"{where}: device.motor = 'user' needs a [device.{tab}] table")
    m = check_table(raw_dev["user_motor"], "device.user_motor", where)
    g = check_table(raw_dev["user_gearhead"], "device.user_gearhead", where)
    for tab, vals in (("user_motor", m), ("user_gearhead", g)):
        for k, v in vals.items():
            if k in REQUIRED and v is None:
                raise InputError(f"{where}: device.{tab}.{k} is required")
    inf = float("inf")
    motor = MotorData(
        name="user motor",
        terminal_resistance_ohm=m["terminal_resistance_ohm"],
        torque_constant_Nm_per_A=m["torque_constant_Nm_per_A"],
        rotor_inertia_kg_m2=m["rotor_inertia_kg_m2"],
        viscous_friction_Nm_s_per_rad=m["viscous_friction_Nm_s_per_rad"],
        no_load_current_A=m["no_load_current_A"],
        supply_voltage_V=m["supply_voltage_V"],
        max_current_A=m["max_current_A"],
        continuous_current_A=m["continuous_current_A"] or m["max_current_A"],
        max_speed_rad_per_s=m["max_speed_rad_per_s"],
        mass_kg=m["mass_kg"],
    )
    lo = g["ratio_min"] if g["ratio_min"] is not None else None
    hi = g["ratio_max"] if g["ratio_max"] is not None else None
    if (lo is None) != (hi is None) or (lo is not None and not lo <= g["ratio"] <= hi):
        raise InputError(
            f"{where}: device.user_gearhead.ratio_min and ratio_max: give both, with "
            "ratio_min <= ratio <= ratio_max"
        )
    gear = GearheadData(
        name="user gearhead",
        ratio=g["ratio"],
        efficiency=g["efficiency"],
        inertia_kg_m2=g["inertia_kg_m2"],
        continuous_torque_Nm=g["continuous_torque_Nm"] or inf,
        intermittent_torque_Nm=g["intermittent_torque_Nm"] or inf,
        max_input_speed_rad_per_s=g["max_input_speed_rad_per_s"] or inf,
        mass_kg=g["mass_kg"],
        ratio_min=lo,
        ratio_max=hi,
        ratios=tuple(float(r) for r in g["ratios"] or ()),
    )
    return Drivetrain(motor, gear, dev["count"])


def device_of(raw: dict, where: str, terms: tuple, decided_gear: bool) -> Device:
    raw_dev = raw.get("device", {})
    if not isinstance(raw_dev, dict):
        raise InputError(f"{where}: [device] must be a table")
    flat = {k: v for k, v in raw_dev.items() if k not in ("user_motor", "user_gearhead")}
    dev = check_table(flat, "device", where)
    kind = dev["motor"]
    if kind != "user":
        for tab in ("user_motor", "user_gearhead"):
            no_effect(raw_dev, tab, f"device.motor is {kind!r}, not 'user'", where, "device")
    if kind == "ideal":
        why = "the drives are ideal (device.motor = 'ideal')"
        for key in ("count", "regen_efficiency", "limits", "capstan_radius_m"):
            no_effect(raw_dev, key, why, where, "device")
        for t in terms:
            if t.quantity in MOTOR_QUANTITIES:
                raise InputError(
                    f"{where}: objective quantity {t.quantity!r} needs a motor "
                    "(device.motor = ideal)"
                )
        if decided_gear:
            raise InputError(f"{where}: decisions.gear_ratio has no effect: {why}")
        return Device(None, kind)
    if kind != "catalogue":
        no_effect(
            raw_dev, "max_mass_kg", "it budgets device.motor = 'catalogue' only", where, "device"
        )
    candidates: tuple[str, ...] = ()
    if kind == "catalogue":
        from vsaopt.physics.motors import MOTOR_CATALOGUE

        budget = dev["max_mass_kg"]
        candidates = tuple(
            size
            for size in MOTOR_CATALOGUE
            if budget is None or catalogue_train(size, dev["count"]).mass_kg <= budget
        )
        if not candidates:
            raise InputError(
                f"{where}: device.max_mass_kg = {budget:g} kg buys no catalogue motor with "
                f"device.count = {dev['count']} (the lightest unit weighs "
                f"{min(catalogue_train(z, 1).mass_kg for z in MOTOR_CATALOGUE):g} kg)"
            )
        train = catalogue_train(candidates[0], dev["count"])
    elif kind == "user":
        train = _user_train(dev, raw_dev, where)
    else:
        train = catalogue_train(kind, dev["count"])
    lo, hi = train.gearhead.ratio_range
    if decided_gear == "catalogue" and not train.gearhead.ratios:
        raise InputError(
            f"{where}: decisions.gear_ratio = 'catalogue' needs the ratios the gearhead is sold "
            "in (device.user_gearhead.ratios)"
        )
    if decided_gear is True and lo == hi and not candidates:
        raise InputError(
            f"{where}: decisions.gear_ratio has no effect: the gearhead has one ratio "
            "(give device.user_gearhead.ratio_min and ratio_max)"
        )
    from vsaopt.specs.device import DeviceParams

    spec = DeviceParams()
    return Device(
        train,
        kind,
        dev["regen_efficiency"],
        dev["limits"],
        candidates,
        dev["max_mass_kg"],
        capstan_radius_m=dev["capstan_radius_m"] or 0.01,
        capstan_range_m=(spec.capstan_min_m, spec.capstan_max_m),
    )


def springs_of(raw: dict, faces, device: Device, where: str) -> Device:
    """[spring]: the count of the paper's springs on each side (antagonistic, serial only)."""
    from dataclasses import replace

    sp = check_table(raw.get("spring", {}), "spring", where)
    if "spring" in raw and not any(hasattr(f, "drives") for f in faces):
        key = next(iter(raw["spring"]), "count")
        raise InputError(
            f"{where}: spring.{key} has no effect: no design of designs has the paper's springs "
            "(antagonistic, serial)"
        )
    return replace(device, spring_count=sp["count"], hold_spring_range=sp["hold_range"])


def pairs_fit(faces, device: Device, terms, raw: dict, dec, where: str) -> None:
    """A design of several drives (vsaopt.compose.paper_designs) on an ideal device takes the
    quantities it has, with a motor every quantity; the capstan's keys take effect only on
    such a design with a motor; anything else is refused naming it."""
    raw_dev, raw_dec = raw.get("device", {}), raw.get("decisions", {})
    from vsaopt.compose.paper_designs import is_pair
    from vsaopt.compose.quantities import PAIR_QUANTITIES

    pairs = [f.name for f in faces if is_pair(f)]
    if not pairs:
        for key in ("capstan_radius_m",):
            no_effect(raw_dev, key, "no design of designs has a linear drive", where, "device")
        no_effect(
            raw_dec, "capstan_radius", "no design of designs has a linear drive", where, "decisions"
        )
        return
    if device.train is not None:
        if dec.capstan_radius:
            no_effect(raw_dev, "capstan_radius_m", "the capstan radius is decided", where, "device")
        return
    no_effect(
        raw_dec,
        "capstan_radius",
        "the drives are ideal (device.motor = 'ideal')",
        where,
        "decisions",
    )
    for t in terms:
        if t.quantity not in PAIR_QUANTITIES:
            raise InputError(
                f"{where}: objective quantity {t.quantity!r}: {pairs[0]} has several drives "
                f"(expected one of {', '.join(PAIR_QUANTITIES)})"
            )
