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
from vsaopt.compose.device_table import Device, device_of, no_effect, pairs_fit, springs_of
from vsaopt.compose.motion_file import read_motion_csv, read_opensim
from vsaopt.compose.readings import Reading, check_reading
from vsaopt.compose.schema import ARRAYS, TABLES, TOP, check_table
from vsaopt.compose.task import Body, ImposedMotion
from vsaopt.core.errors import InputError, excerpt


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

    motion: bool = False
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
    #: the paper's readings (vsaopt.compose.readings; the defaults: the springs' mechanics)
    reading: Reading = Reading()
    #: a calibrated key's record (vsaopt.compose.calibrate), else None
    calibration: dict | None = None
    #: figures by quantity drawn from the histories (vsaopt.compose.figures)
    figures: tuple[dict, ...] = ()
    #: whether the histories are written (histories_<design>.csv)
    write_histories: bool = True
    #: the paper's outputs asked for ([paper]: vsaopt.paper)
    paper: dict | None = None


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


P2P_KEYS = ("theta_start_rad", "theta_end_rad", "duration_s", "basis")
FILE_KEYS = ("csv", "opensim", "coordinate", "moment", "periodic", "release_time_s")
THROW_KEYS = ("release_speed_rad_per_s", "window_end", "ball_mass_kg", "motion_ball_mass_kg")


def _task(
    t: dict,
    raw: dict,
    where: str,
    base: Path,
    body: Body,
    raw_body: dict | None = None,
    motion: bool = False,
):
    """The task: an ImposedMotion read from its file, a PointToPoint move, the paper's throw
    (its motion decided with ``motion``: vsaopt.compose.free_throw_task)."""
    if motion and t["kind"] != "throw":
        raise InputError(
            f"{where}: decisions.motion has no effect: "
            + (
                "a point-to-point move's motion is always decided"
                if t["kind"] == "point-to-point"
                else "the motion is the file's (task.kind = 'motion')"
            )
        )
    if t["kind"] == "point-to-point":
        from vsaopt.compose.point_to_point import PointToPoint

        for key in (*FILE_KEYS, *THROW_KEYS):
            no_effect(raw, key, "a point-to-point move has no motion file", where, "task")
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

        for key in (*FILE_KEYS, *P2P_KEYS[: 3 if motion else 4]):
            no_effect(raw, key, "the throw is the paper's reconstruction", where, "task")
        if t["release_speed_rad_per_s"] is None:
            raise InputError(
                f"{where}: task.release_speed_rad_per_s is required with kind = 'throw'"
            )
        if motion:
            from vsaopt.compose.free_throw_task import FreeThrow

            if t["basis"] < 8:
                raise InputError(
                    f"{where}: task.basis: the free throw needs at least 8 (got {t['basis']})"
                )
            thrown = ThrowTask(
                t["release_speed_rad_per_s"],
                t["window_end"],
                ball_mass=t["ball_mass_kg"],
                motion_ball_mass=t["motion_ball_mass_kg"],
            )
            return FreeThrow(thrown, t["basis"])
        return ThrowTask(
            t["release_speed_rad_per_s"],
            t["window_end"],
            ball_mass=t["ball_mass_kg"],
            motion_ball_mass=t["motion_ball_mass_kg"],
        )
    for key in (*P2P_KEYS, *THROW_KEYS):
        no_effect(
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
    if "calibrate" in raw:
        raise InputError(
            f"{where}: [calibrate] is a study's step: load the file with "
            "vsaopt.compose.cases.load_cases (vsaopt solve does)"
        )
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
            no_effect(raw_dec, key, "no design of designs has a spring", where, "decisions")
    elif dec.stiffness == "data":
        for key in ("stiffness_min_Nm_per_rad", "stiffness_max_Nm_per_rad"):
            no_effect(raw_dec, key, "the stiffness is imposed (data)", where, "decisions")
    elif dec.stiffness == "constant":
        no_effect(raw_dec, "stiffness_Nm_per_rad", "the stiffness is decided", where, "decisions")
        if not dec.stiffness_min_Nm_per_rad < dec.stiffness_max_Nm_per_rad:
            raise InputError(f"{where}: decisions.stiffness_min_Nm_per_rad must be < max")
    if "pea" not in designs:
        for key in ("rest_angle", "rest_angle_rad"):
            no_effect(raw_dec, key, "pea is not among the designs", where, "decisions")
    elif dec.rest_angle:
        no_effect(raw_dec, "rest_angle_rad", "the rest angle is decided", where, "decisions")
    terms = _terms(raw, where)
    device = device_of(raw, where, terms, dec.gear_ratio)
    pairs_fit(faces, device, terms, raw, dec, where)
    device = springs_of(raw, faces, device, where)
    if "hold_range" in raw.get("spring", {}) and dec.stiffness == "data":
        raise InputError(
            f"{where}: spring.hold_range has no effect: the stiffness is imposed "
            "(decisions.stiffness = 'data'), so the springs' range is checked, never held"
        )
    mesh = Mesh(**check_table(raw.get("ocp", {}), "ocp", where))
    reading = Reading(**check_table(raw.get("reading", {}), "reading", where))
    if tsk["kind"] == "throw" and raw.get("body"):
        key = next(iter(raw["body"]))
        raise InputError(
            f"{where}: body.{key} has no effect: the throw is the paper's forearm, hand and ball "
            "(the inertia drops at the release; the ball's mass: task.ball_mass_kg)"
        )
    task = _task(
        tsk, raw.get("task", {}), where, p.parent, _body(body, where), raw.get("body"), dec.motion
    )
    if dec.motion and mesh.intervals < 2 * (task.n_motion + 4):  # vsaopt.compose.free_throw_task
        raise InputError(
            f"{where}: task.basis {task.n_motion}: the decided motion's {task.n_motion + 4} knot "
            f"spans need at least {2 * (task.n_motion + 4)} mesh intervals (ocp.intervals = "
            f"{mesh.intervals}): between coarser points the spline would oscillate unseen"
        )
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
    varying = (
        dec.stiffness in ("phases", "free")
        or dec.stiffness_phases_Nm_per_rad
        or dec.stiffness_breakpoints_Nm_per_rad
    )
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
    check_reading(reading, raw.get("reading", {}), designs, dec, device, task, where)
    from vsaopt.compose import figures

    drawn = figures.check(raw.get("figure"), designs, where)
    return ComposedProblem(
        nm,
        top["description"],
        where,
        task,
        designs,
        device,
        terms,
        dec,
        mesh,
        reading,
        None,
        drawn,
        top["histories"],
        check_table(raw.get("paper", {}), "paper", where),
    )
