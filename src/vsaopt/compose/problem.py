"""A composed problem, loaded and validated as a whole: task x designs x device x terms x decisions.

``load_composed(path)`` reads a problem file of the composed layout (vsaopt.compose.schema),
checks every key, fills the defaults and refuses, in one line naming it, any setting that takes no
effect in the composed problem (a stiffness decision without a spring, a gear ratio of an ideal
drive, a user motor with a catalogue motor, ...). The result is one frozen ComposedProblem.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from vsaopt.compose import (
    paper_designs,  # noqa: F401  (registers antagonistic and serial)
    phases,
)
from vsaopt.compose.designs import get_face
from vsaopt.compose.motion_file import read_motion_csv, read_opensim
from vsaopt.compose.motor import Drivetrain, GearheadData, MotorData, catalogue_train
from vsaopt.compose.schema import ARRAYS, TABLES, TOP, check_table
from vsaopt.compose.task import Body, ImposedMotion
from vsaopt.core.errors import InputError, excerpt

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
class Term:
    """An objective term: weight x where(activation(quantity)); a cost, or a constraint
    value <= bound (Moco's goal modes, Crocoddyl's activation of a residual)."""

    quantity: str
    activation: str = "net"
    where: str = "integral"
    weight: float = 1.0
    mode: str = "cost"
    bound: float | None = None

    @property
    def label(self) -> str:
        return f"{self.where}_{self.activation}_{self.quantity}"


@dataclass(frozen=True)
class Decisions:
    """Which design parameters are decided, and the imposed values of the others."""

    stiffness: str = "data"
    stiffness_Nm_per_rad: float = 250.0
    stiffness_min_Nm_per_rad: float = 1.0
    stiffness_max_Nm_per_rad: float = 1e5
    stiffness_phases_Nm_per_rad: tuple[float, ...] | None = None
    stiffness_steps_s: tuple[float, ...] | None = None
    stiffness_rate_max_Nm_per_rad_s: float | None = None
    #: stiffness = "free": the profile's knots [s] (vsaopt.compose.profile; set on loading)
    stiffness_knots_s: tuple[float, ...] | None = None
    #: an imposed piecewise-linear stiffness (vsaopt.compose.phases): its breakpoints, and
    #: on loading its knot values at stiffness_knots_s
    stiffness_breakpoints_s: tuple[float, ...] | None = None
    stiffness_breakpoints_Nm_per_rad: tuple[float, ...] | None = None
    stiffness_knot_values_Nm_per_rad: tuple[float, ...] | None = None
    rest_angle: bool = False
    rest_angle_rad: float = 0.0
    gear_ratio: bool | str = False
    capstan_radius: bool = False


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
    #: the paper's designs with a motor: each linear drive's capstan radius [m] (data) and the
    #: range a decided one takes (vsaopt.specs.device)
    capstan_radius_m: float = 0.01
    capstan_range_m: tuple[float, float] = (0.004, 0.05)
    #: the paper's designs, decisions.gear_ratio = "catalogue": one candidate's ratio per drive
    drive_ratios: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Mesh:
    intervals: int = 400
    starts: int = 3
    tol: float = 1e-10
    max_iter: int = 3000


@dataclass(frozen=True)
class ComposedProblem:
    """The whole problem (module docstring); ``source`` the file it was read from."""

    name: str
    description: str
    source: str
    task: ImposedMotion
    designs: tuple[str, ...]
    device: Device
    terms: tuple[Term, ...]
    decisions: Decisions
    mesh: Mesh


def _body(b: dict, where: str) -> Body:
    from vsaopt.core.params import BodyParams

    inertia = b["inertia_kg_m2"]
    if inertia is None:
        inertia = BodyParams().j_before
    inertia += b["payload_kg"] * b["payload_distance_m"] ** 2
    weight = b["gravity_m_s2"] * (
        b["mass_kg"] * b["com_m"] + b["payload_kg"] * b["payload_distance_m"]
    )
    return Body(inertia, weight, b["angle_offset_rad"], b["damping_Nm_s_per_rad"])


def _no_effect(raw: dict, key: str, why: str, where: str, table: str) -> None:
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


def _device(raw: dict, where: str, terms: tuple[Term, ...], decided_gear: bool) -> Device:
    raw_dev = raw.get("device", {})
    if not isinstance(raw_dev, dict):
        raise InputError(f"{where}: [device] must be a table")
    flat = {k: v for k, v in raw_dev.items() if k not in ("user_motor", "user_gearhead")}
    dev = check_table(flat, "device", where)
    kind = dev["motor"]
    if kind != "user":
        for tab in ("user_motor", "user_gearhead"):
            _no_effect(raw_dev, tab, f"device.motor is {kind!r}, not 'user'", where, "device")
    if kind == "ideal":
        why = "the drives are ideal (device.motor = 'ideal')"
        for key in ("count", "regen_efficiency", "limits", "capstan_radius_m"):
            _no_effect(raw_dev, key, why, where, "device")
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
        _no_effect(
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


def _terms(raw: dict, where: str) -> tuple[Term, ...]:
    items = raw.get("objective")
    if items is None:
        raise InputError(f"{where}: at least one [[objective]] term is required")
    if not isinstance(items, list) or not items or len(items) > 16:
        raise InputError(f"{where}: [[objective]] must be a list of 1 to 16 tables")
    out = []
    for i, item in enumerate(items):
        v = check_table(item, "objective", f"{where}: objective {i + 1}")
        if v["quantity"] is None:
            raise InputError(f"{where}: objective {i + 1}: quantity is required")
        if v["mode"] == "constraint" and v["bound"] is None:
            raise InputError(f"{where}: objective {i + 1}: a constraint needs a bound")
        if v["mode"] == "cost" and v["bound"] is not None:
            raise InputError(f"{where}: objective {i + 1}: bound has no effect on a cost term")
        out.append(Term(**v))
    if not any(t.mode == "cost" for t in out):
        raise InputError(f"{where}: at least one objective term must be a cost")
    return tuple(out)


def _springs(raw: dict, faces, device: Device, where: str) -> Device:
    """[spring]: the count of the paper's springs on each side (antagonistic, serial only)."""
    from dataclasses import replace

    sp = check_table(raw.get("spring", {}), "spring", where)
    if "spring" in raw and not any(hasattr(f, "drives") for f in faces):
        key = next(iter(raw["spring"]), "count")
        raise InputError(
            f"{where}: spring.{key} has no effect: no design of designs has the paper's springs "
            "(antagonistic, serial)"
        )
    return replace(device, spring_count=sp["count"])


def _pairs_fit(faces, device: Device, terms, raw: dict, dec: Decisions, where: str) -> None:
    """A design of several drives (vsaopt.compose.paper_designs) on an ideal device takes the
    quantities it has, with a motor every quantity; the capstan's keys take effect only on
    such a design with a motor; anything else is refused naming it."""
    raw_dev, raw_dec = raw.get("device", {}), raw.get("decisions", {})
    from vsaopt.compose.paper_designs import is_pair
    from vsaopt.compose.quantities import PAIR_QUANTITIES

    pairs = [f.name for f in faces if is_pair(f)]
    if not pairs:
        for key in ("capstan_radius_m",):
            _no_effect(raw_dev, key, "no design of designs has a linear drive", where, "device")
        _no_effect(
            raw_dec, "capstan_radius", "no design of designs has a linear drive", where, "decisions"
        )
        return
    if device.train is not None:
        if dec.capstan_radius:
            _no_effect(
                raw_dev, "capstan_radius_m", "the capstan radius is decided", where, "device"
            )
        return
    _no_effect(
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


P2P_KEYS = ("theta_start_rad", "theta_end_rad", "duration_s", "basis")
FILE_KEYS = ("csv", "opensim", "coordinate", "moment", "periodic", "release_time_s")
THROW_KEYS = ("release_speed_rad_per_s", "window_end")


def _task(t: dict, raw: dict, where: str, base: Path, body: Body, raw_body: dict | None = None):
    """The task: an ImposedMotion read from its file, or a PointToPoint move."""
    if t["kind"] == "point-to-point":
        from vsaopt.compose.point_to_point import PointToPoint

        for key in (*FILE_KEYS, *THROW_KEYS):
            _no_effect(raw, key, "a point-to-point move has no motion file", where, "task")
        for key in P2P_KEYS[:3]:
            if t[key] is None:
                raise InputError(f"{where}: task.{key} is required with kind = 'point-to-point'")
        if t["theta_start_rad"] == t["theta_end_rad"]:
            raise InputError(f"{where}: task.theta_end_rad must differ from theta_start_rad")
        return PointToPoint(
            t["theta_start_rad"], t["theta_end_rad"], t["duration_s"], body, t["basis"]
        )
    if t["kind"] == "throw":
        from vsaopt.compose.throw_task import ThrowTask

        for key in (*FILE_KEYS, *P2P_KEYS):
            _no_effect(raw, key, "the throw is the paper's reconstruction", where, "task")
        if t["release_speed_rad_per_s"] is None:
            raise InputError(
                f"{where}: task.release_speed_rad_per_s is required with kind = 'throw'"
            )
        return ThrowTask(t["release_speed_rad_per_s"], t["window_end"])
    for key in (*P2P_KEYS, *THROW_KEYS):
        _no_effect(
            raw,
            key,
            f"it sets a {'point-to-point move' if key in P2P_KEYS else 'throw'} (task.kind)",
            where,
            "task",
        )
    samples = _samples(t, where, base)
    if t["release_time_s"] is None:
        return ImposedMotion(samples, body, t["periodic"])
    from vsaopt.compose.task import released

    return released(samples, body, t["release_time_s"], t["periodic"], raw_body or {}, where)


def _samples(t: dict, where: str, base: Path):
    if (t["csv"] is None) == (t["opensim"] is None):
        raise InputError(f"{where}: task: give one of csv or opensim")
    if t["csv"] is not None:
        for key in ("coordinate", "moment"):
            if t[key] is not None:
                raise InputError(f"{where}: task.{key} has no effect on a CSV (opensim files)")
        samples = read_motion_csv(base / t["csv"])
    else:
        if t["coordinate"] is None:
            raise InputError(f"{where}: task.coordinate is required with task.opensim")
        samples = read_opensim(base / t["opensim"], t["coordinate"], t["moment"])
    return samples


def overlay(raw: dict, top: dict) -> dict:
    """raw with top's keys set table by table (a None value removes the key)."""
    out = dict(raw)
    for k, v in top.items():
        if v is None:
            out.pop(k, None)
        elif isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = overlay(out[k], v)
        else:
            out[k] = v
    return out


def load_composed(
    path: str | Path,
    name: str | None = None,
    overrides: dict | None = None,
    *,
    raw: dict | None = None,
    where: str | None = None,
) -> ComposedProblem:
    """Read and validate a composed problem file (module docstring); ``overrides`` (--set,
    --trajectory) are set key by key before the checks. ``raw``: the file's table already read
    (a case of a study, vsaopt.compose.cases), ``where`` how errors name it."""
    from vsaopt.config.problem import read_toml

    p = Path(path)
    where = where or str(p)
    raw = overlay(read_toml(p) if raw is None else raw, overrides or {})
    if "case" in raw or "sweep" in raw:
        raise InputError(f"{where}: a study of cases: load it with vsaopt.compose.cases.load_cases")
    for k in raw:
        if k not in TOP and k not in TABLES and k not in ARRAYS:
            raise InputError(
                f"{where}: unknown key {excerpt(k)} (composed layout: {', '.join([*TOP, *TABLES])})"
            )
    top = check_table({k: raw[k] for k in TOP if k in raw}, "", where)
    designs = tuple(str(d) for d in top["designs"])
    faces = [get_face(d) for d in designs]
    tsk = check_table(raw.get("task", {}), "task", where)
    body = check_table(raw.get("body", {}), "body", where)
    if body["mass_kg"] > 0 and body["com_m"] == 0 or body["com_m"] > 0 and body["mass_kg"] == 0:
        raise InputError(f"{where}: body.mass_kg and body.com_m: give both (gravity) or neither")
    if body["payload_kg"] > 0 and body["payload_distance_m"] == 0:
        raise InputError(f"{where}: body.payload_kg needs body.payload_distance_m > 0")
    dec = Decisions(**check_table(raw.get("decisions", {}), "decisions", where))
    raw_dec = raw.get("decisions", {})
    springs = [f.name for f in faces if "stiffness" in f.parameters]
    if not springs:
        for key in (
            "stiffness",
            "stiffness_Nm_per_rad",
            "stiffness_min_Nm_per_rad",
            "stiffness_max_Nm_per_rad",
        ):
            _no_effect(raw_dec, key, "no design of designs has a spring", where, "decisions")
    elif dec.stiffness == "data":
        for key in ("stiffness_min_Nm_per_rad", "stiffness_max_Nm_per_rad"):
            _no_effect(raw_dec, key, "the stiffness is imposed (data)", where, "decisions")
    elif dec.stiffness == "constant":
        _no_effect(raw_dec, "stiffness_Nm_per_rad", "the stiffness is decided", where, "decisions")
        if not dec.stiffness_min_Nm_per_rad < dec.stiffness_max_Nm_per_rad:
            raise InputError(f"{where}: decisions.stiffness_min_Nm_per_rad must be < max")
    if "pea" not in designs:
        for key in ("rest_angle", "rest_angle_rad"):
            _no_effect(raw_dec, key, "pea is not among the designs", where, "decisions")
    elif dec.rest_angle:
        _no_effect(raw_dec, "rest_angle_rad", "the rest angle is decided", where, "decisions")
    terms = _terms(raw, where)
    device = _device(raw, where, terms, dec.gear_ratio)
    _pairs_fit(faces, device, terms, raw, dec, where)
    device = _springs(raw, faces, device, where)
    mesh = Mesh(**check_table(raw.get("ocp", {}), "ocp", where))
    if tsk["kind"] == "throw" and raw.get("body"):
        key = next(iter(raw["body"]))
        raise InputError(
            f"{where}: body.{key} has no effect: the throw is the paper's forearm, hand and ball "
            "(the inertia drops at the release)"
        )
    task = _task(tsk, raw.get("task", {}), where, p.parent, _body(body, where), raw.get("body"))
    dec, task = phases.check(dec, raw_dec, faces, task, where, mesh.intervals)
    steps = getattr(task, "torque_steps", False)  # a release (vsaopt.compose.task)
    moving = [f.name for f in faces if f.coupling != "joint"] if steps else []
    if device.train is not None and moving:
        raise InputError(
            f"{where}: device.motor: {moving[0]} with task.release_time_s: the torque steps at the "
            "release, so its drive jumps (an impulse no motor supplies); expected 'ideal'"
        )
    if dec.stiffness_steps_s is not None or dec.stiffness == "free" or moving:
        for t in terms:
            if t.quantity == "drive_power" and (t.where == "peak" or t.activation == "square"):
                raise InputError(
                    f"{where}: objective {t.label}: a stiffness step moves the drives at once "
                    "(an impulse of power: no peak, no square; expected an integral)"
                )
    pairs = [f.name for f in faces if hasattr(f, "drives")]
    varying = dec.stiffness in ("phases", "free") or dec.stiffness_phases_Nm_per_rad
    if device.train is not None and pairs and varying:
        raise InputError(
            f"{where}: device.motor: {pairs[0]} with a stiffness that changes along the task: "
            "its drives jump (a step) or change speed at once (a profile's knot), an impulse no "
            "motor supplies; expected decisions.stiffness = 'constant' or 'data' with a motor"
        )
    series = [f.name for f in faces if f.coupling != "joint"]
    if device.train is not None and series and tsk["kind"] == "throw":
        raise InputError(
            f"{where}: device.motor: {series[0]} on the throw: the reconstructed throw's torque "
            "rate jumps at its phase boundaries, so a series spring's motor would jump in speed "
            "(an impulse no motor supplies); expected 'ideal' with it among the designs"
        )
    nm = name or top["name"] or p.stem
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", nm):
        raise InputError(f"{where}: name must be a plain name (letters, digits, - and _)")
    return ComposedProblem(nm, top["description"], where, task, designs, device, terms, dec, mesh)
