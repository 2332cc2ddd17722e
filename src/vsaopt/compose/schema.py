"""The composed layout's keys: each key's form, check, default and meaning, in one table.

The same table validates a problem file (vsaopt.compose.load), fills its defaults, and writes the
reference page docs/problem-keys.md (``reference_page``; a test checks the page is current).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from vsaopt.compose.readings import SERIAL_POWERS, SERIAL_PRELOADS
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.errors import InputError, excerpt


@dataclass(frozen=True)
class Key:
    """One key: the expected form (error messages, the reference page), its check, default
    (None: unset) and meaning."""

    form: str
    check: Callable[[Any], bool]
    default: Any
    doc: str


def _num(lo: float | None = None, hi: float | None = None, strict: bool = False):
    def check(v: Any) -> bool:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            return False
        if isinstance(v, int) and abs(v) > 2**53:
            return False
        if lo is not None and (v <= lo if strict else v < lo):
            return False
        return hi is None or v <= hi

    return check


def num(lo, hi, default, doc, unit="", strict=False) -> Key:
    op = ">" if strict else ">="
    form = f"a number {op} {lo:g} and <= {hi:g}" + (f" [{unit}]" if unit else "")
    return Key(form, _num(lo, hi, strict), default, doc)


def integer(lo: int, hi: int, default, doc) -> Key:
    def check(v):
        return isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi

    return Key(f"an integer in [{lo}, {hi}]", check, default, doc)


def choice(options: tuple[str, ...], default, doc) -> Key:
    return Key(f"one of {', '.join(options)}", lambda v: v in options, default, doc)


def flag(default: bool, doc: str) -> Key:
    return Key("true or false", lambda v: isinstance(v, bool), default, doc)


def text(max_len: int, default, doc) -> Key:
    def check(v):
        return isinstance(v, str) and 0 < len(v) <= max_len and v.isprintable()

    return Key(f"a text of 1 to {max_len} printable characters", check, default, doc)


QUANTITIES = (
    "drive_power",
    "joint_power",
    "electrical_power",
    "copper_loss",
    "motor_current",
    "motor_torque",
    "motor_speed",
    "voltage",
    "output_torque",
    "spring_energy",
)
ACTIVATIONS = ("net", "positive", "negative", "absolute", "square")
WHERE = ("integral", "peak")
MOTORS = ("ideal", "small", "medium", "large", "catalogue", "user")
BIG = 1e9

TOP = {
    "name": text(64, None, "names the output directory (default: the file's name)"),
    "description": text(200, "", "one-line description shown by `vsaopt list`"),
    "histories": flag(
        True,
        "write each design's histories_<design>.csv (a [[case]] may set it: a study's figures "
        "are drawn from the histories either way)",
    ),
    "designs": Key(
        "a list of distinct design names (rigid, sea, pea, antagonistic, serial)",
        lambda v: isinstance(v, list) and 0 < len(v) == len(set(map(str, v))),
        ["rigid", "sea", "pea"],
        "the designs solved, each its own NLP, in this order",
    ),
}
TABLES: dict[str, dict[str, Key]] = {
    "task": {
        "kind": choice(
            ("motion", "point-to-point", "throw"),
            "motion",
            "the task: an imposed joint motion (a file), a move from rest to rest with the "
            "motion decided, or the paper's reconstructed throw (the ball released at 0.225 s)",
        ),
        "release_speed_rad_per_s": num(
            0,
            200,
            None,
            "throw: the elbow's speed at release (the amplitude)",
            "rad/s",
            strict=True,
        ),
        "window_end": choice(
            ("rest", "stop"),
            "rest",
            "throw: the window ends with the forearm at rest and the torque relaxed, or at the "
            "forearm's stop with the braking law acting (vsaopt.tasks.throw)",
        ),
        "ball_mass_kg": num(
            0,
            100,
            None,
            "throw: the ball's mass (default the paper's 0.15 kg, Section IV): the inertia "
            "before the release is J_arm + m_ball (l_forearm + l_COG_hand)^2",
            "kg",
        ),
        "motion_ball_mass_kg": num(
            0,
            100,
            None,
            "throw: the ball the motion is reconstructed with and then held, whatever ball is "
            "thrown (default: ball_mass_kg; a sweep over the ball holds the motion this way)",
            "kg",
        ),
        "theta_start_rad": num(-2 * math.pi, 2 * math.pi, None, "point-to-point: start", "rad"),
        "theta_end_rad": num(-2 * math.pi, 2 * math.pi, None, "point-to-point: end", "rad"),
        "duration_s": num(0, 100, None, "point-to-point: the move's duration", "s", strict=True),
        "basis": integer(
            1,
            200,
            6,
            "point-to-point, a throw with decisions.motion: coefficients of the motion (the "
            "throw's: at least 8, its knot spans basis + 4 each resolved by 2 mesh intervals)",
        ),
        "csv": text(
            1024,
            None,
            "motion CSV (t_s, theta_rad|theta_deg, optional torque_Nm), "
            "relative to the problem file",
        ),
        "opensim": text(1024, None, "an OpenSim .mot/.sto file instead of csv"),
        "coordinate": text(100, None, "opensim: the coordinate's column (e.g. ankle_angle_r)"),
        "moment": text(100, None, "opensim: the inverse-dynamics moment column [Nm]"),
        "periodic": flag(
            False, "the motion is one cycle: its last sample closes it; energies are per cycle"
        ),
        "release_time_s": num(
            -100,
            100,
            None,
            "motion: the time the ball leaves the hand, inside the window: the inertia drops by "
            "the ball's (body.payload_kg at payload_distance_m, its weight too; with the default "
            "body, the paper's ball J_ball = m_ball (l_forearm + l_COG_hand)^2, Section IV), so "
            "the torque drops by J_ball theta_dd (eq. (12))",
            "s",
        ),
    },
    "body": {
        "inertia_kg_m2": num(
            0,
            1e3,
            None,
            "inertia about the joint (default: the paper's "
            "forearm and hand holding the ball, 0.0920 kg m^2)",
            "kg m^2",
        ),
        "mass_kg": num(0, 1e3, 0.0, "mass whose weight acts at com_m (gravity)", "kg"),
        "com_m": num(0, 10, 0.0, "distance of that mass's centre from the joint", "m"),
        "payload_kg": num(0, 1e3, 0.0, "a point payload (inertia and weight)", "kg"),
        "payload_distance_m": num(0, 10, 0.0, "its distance from the joint", "m"),
        "gravity_m_s2": num(0, 100, 9.81, "gravitational acceleration", "m/s^2"),
        "angle_offset_rad": num(
            -2 * math.pi,
            2 * math.pi,
            0.0,
            "phi: theta + phi = 0 with the mass straight below",
            "rad",
        ),
        "damping_Nm_s_per_rad": num(0, 1e4, 0.0, "viscous joint damping", "Nm s/rad"),
    },
    "device": {
        "motor": choice(
            MOTORS,
            "ideal",
            "ideal drives (mechanical power), a catalogue size, catalogue (every size "
            "solved, the best valid one kept per design) "
            "(maxon motor + gearhead family), or user ([device.user_motor])",
        ),
        "count": integer(1, 64, 1, "identical motor + gearhead units on each drive"),
        "regen_efficiency": num(0, 1, 0.0, "share of negative electrical power returned"),
        "limits": flag(True, "hold the motor and gearhead limits as constraints"),
        "max_mass_kg": num(
            0, 1e3, None, "catalogue: budget of motor + gearhead mass per drive", "kg", strict=True
        ),
        "capstan_radius_m": num(
            0,
            1.0,
            None,
            "antagonistic, serial: the radius of the capstan a linear drive's gearhead turns "
            "(output angle q / rho, torque F rho; default 0.01 m, selected)",
            "m",
            strict=True,
        ),
    },
    "device.user_motor": {
        "terminal_resistance_ohm": num(0, 1e3, None, "R", "ohm", strict=True),
        "torque_constant_Nm_per_A": num(0, 10, None, "k_t", "Nm/A", strict=True),
        "rotor_inertia_kg_m2": num(0, 1, 0.0, "J_r", "kg m^2"),
        "viscous_friction_Nm_s_per_rad": num(0, 10, 0.0, "b", "Nm s/rad"),
        "no_load_current_A": num(0, 100, 0.0, "I_0 (its Coulomb torque k_t I_0)", "A"),
        "supply_voltage_V": num(0, 1e4, None, "supply voltage", "V", strict=True),
        "max_current_A": num(0, 1e4, None, "peak current", "A", strict=True),
        "continuous_current_A": num(
            0, 1e4, None, "continuous (RMS) current (default: peak)", "A", strict=True
        ),
        "max_speed_rad_per_s": num(0, 1e5, None, "largest speed", "rad/s", strict=True),
        "mass_kg": num(0, 100, 0.0, "mass", "kg"),
    },
    "device.user_gearhead": {
        "ratio": num(0, 1e4, None, "reduction G (output turns 1/G per motor turn)", strict=True),
        "ratio_min": num(0, 1e4, None, "smallest ratio a decided gear ratio may take", strict=True),
        "ratio_max": num(0, 1e4, None, "largest ratio a decided gear ratio may take", strict=True),
        "ratios": Key(
            "a list of 1 to 32 numbers > 0",
            lambda v: (
                isinstance(v, list) and 0 < len(v) <= 32 and all(_num(0, 1e4, True)(x) for x in v)
            ),
            None,
            "the ratios the gearhead is sold in (decisions.gear_ratio = catalogue)",
        ),
        "efficiency": num(0, 1, 1.0, "efficiency (1/eta motoring, eta braking)", strict=True),
        "inertia_kg_m2": num(0, 1, 0.0, "inertia at its input", "kg m^2"),
        "continuous_torque_Nm": num(
            0, 1e5, None, "output torque limit on the RMS", "Nm", strict=True
        ),
        "intermittent_torque_Nm": num(
            0, 1e5, None, "output torque limit on the peak", "Nm", strict=True
        ),
        "max_input_speed_rad_per_s": num(0, 1e5, None, "input speed limit", "rad/s", strict=True),
        "mass_kg": num(0, 100, 0.0, "mass", "kg"),
    },
    "decisions": {
        "motion": flag(
            False,
            "throw: the motion decided (vsaopt.compose.free_throw_task: from rest to rest, the "
            "human release speed at the release, the human range of motion, |theta_dd| <= 2x "
            "the human peak; task.basis coefficients, at least 8)",
        ),
        "stiffness": choice(
            ("constant", "phases", "free", "data"),
            "data",
            "constant: one stiffness decided per design with a spring; phases: one decided per "
            "phase between stiffness_steps_s; free: a continuous profile k(t), piecewise linear "
            "on a knot every two mesh intervals (phases and free: antagonistic, serial); data: "
            "stiffness_Nm_per_rad or stiffness_phases_Nm_per_rad imposed",
        ),
        "stiffness_rate_max_Nm_per_rad_s": num(
            0, 1e9, None, "free: the largest |dk/dt| (unset: unbounded)", "Nm/rad/s", strict=True
        ),
        "stiffness_phases_Nm_per_rad": Key(
            "a list of 2 to 20 numbers > 0 and <= 1e6 [Nm/rad]",
            lambda v: (
                isinstance(v, list) and 2 <= len(v) <= 20 and all(_num(0, 1e6, True)(x) for x in v)
            ),
            None,
            "data: the imposed stiffness of each phase (the paper's Table I on the throw: "
            "[124, 252, 549]); antagonistic and serial only",
        ),
        "stiffness_steps_s": Key(
            "an increasing list of 1 to 19 times [s] inside the window",
            lambda v: (
                isinstance(v, list)
                and 1 <= len(v) <= 19
                and all(_num(-1e3, 1e3)(x) for x in v)
                and all(b > a for a, b in zip(v, v[1:], strict=False))
            ),
            None,
            "the times the stiffness steps at, one fewer than the phases (default on the throw: "
            "its torque peak and torque zero, Section V.A)",
        ),
        "stiffness_Nm_per_rad": num(
            0, 1e6, 250.0, "the imposed stiffness (data)", "Nm/rad", strict=True
        ),
        "stiffness_breakpoints_s": Key(
            "an increasing list of 2 to 100 times [s]",
            lambda v: (
                isinstance(v, list)
                and 2 <= len(v) <= 100
                and all(_num(-1e3, 1e3)(x) for x in v)
                and all(b > a for a, b in zip(v, v[1:], strict=False))
            ),
            None,
            "data: the times of an imposed piecewise-linear stiffness k(t) (with "
            "stiffness_breakpoints_Nm_per_rad; held at the first and last value outside them); "
            "antagonistic and serial only",
        ),
        "stiffness_breakpoints_Nm_per_rad": Key(
            "a list of 2 to 100 numbers > 0 and <= 1e6 [Nm/rad]",
            lambda v: (
                isinstance(v, list) and 2 <= len(v) <= 100 and all(_num(0, 1e6, True)(x) for x in v)
            ),
            None,
            "data: the stiffness at each of stiffness_breakpoints_s (linear between them)",
        ),
        "stiffness_min_Nm_per_rad": num(0, 1e6, 1.0, "smallest decided stiffness", "Nm/rad"),
        "stiffness_max_Nm_per_rad": num(
            0, 1e7, 1e5, "largest decided stiffness", "Nm/rad", strict=True
        ),
        "rest_angle": flag(False, "pea: its spring's rest angle decided"),
        "rest_angle_rad": num(-2 * math.pi, 2 * math.pi, 0.0, "pea: the imposed rest angle", "rad"),
        "gear_ratio": Key(
            'true, false or "catalogue"',
            lambda v: v is True or v is False or v == "catalogue",
            False,
            "true: the gear ratio decided within the gearhead's ratio range; catalogue: each "
            "ratio the gearhead is sold in solved, the best kept (antagonistic, serial: one "
            "ratio per drive; catalogue: every combination)",
        ),
        "capstan_radius": flag(
            False,
            "antagonistic, serial with a motor: each linear drive's capstan radius decided "
            "within 4..50 mm (vsaopt.specs.device's range)",
        ),
    },
    "spring": {
        "count": integer(
            1,
            20,
            1,
            "antagonistic, serial: identical springs of the paper's law in parallel on each "
            "side (force, energy and stiffness times the count, the same compression range)",
        ),
        "hold_range": flag(
            True,
            "antagonistic, serial with a decided stiffness: every spring pushes and stays in "
            "its range as a constraint (true), or is only checked (false: the paper's idealised "
            "question, an optimum leaving the range labelled INVALID, what it saves needing an "
            "impossible device)",
        ),
    },
    "paper": {
        "table_iii": flag(
            False,
            "write table_iii.md/csv: each case's designs' input work beside the paper's Table "
            "III and the role of each number: calibrated, a prediction, a reference "
            "(vsaopt.paper.table_iii)",
        ),
    },
    "reading": {
        "serial_preload": choice(
            SERIAL_PRELOADS,
            "tangent",
            "serial: the preload of a stiffness k from the springs' tangent F'(x) (their "
            "mechanics), or eq. (19)'s secant F(x)/x (the paper as published; on ideal "
            "drives only; vsaopt.compose.readings)",
        ),
        "serial_power": choice(
            SERIAL_POWERS,
            "input",
            "serial: the output drive charged tau theta_in_d (the motor side's), or "
            "tau theta_out_d (eq. (24) as printed; with serial_preload = secant)",
        ),
        "step_work": choice(
            STEP_CONVENTIONS,
            "exact",
            "a drive's work where it jumps (a stiffness step, a release): along the jump, "
            "or the force before / after the jump times its travel, their mean, or none",
        ),
    },
    "objective": {
        "quantity": choice(QUANTITIES, None, "the quantity the term takes"),
        "activation": choice(
            ACTIVATIONS,
            "net",
            "net x (electrical power: P+ - regen P-), "
            "positive max(x,0), negative max(-x,0), absolute |x|, square x^2",
        ),
        "where": choice(
            WHERE, "integral", "integral over the window (per cycle), or peak (the largest value)"
        ),
        "weight": num(0, BIG, 1.0, "weight of a cost term", strict=True),
        "mode": choice(("cost", "constraint"), "cost", "cost, or constraint (value <= bound)"),
        "bound": num(-BIG, BIG, None, "the bound of a constraint term"),
    },
    "ocp": {
        "intervals": integer(20, 20000, 400, "mesh intervals (Simpson: nodes and midpoints)"),
        "starts": integer(
            1,
            16,
            3,
            "starts of each design's NLP (log-spaced stiffness, the "
            "convex optimum first where it exists)",
        ),
        "tol": num(0, 1e-2, 1e-10, "Ipopt tol", strict=True),
        "max_iter": integer(1, 100000, 3000, "Ipopt max_iter"),
    },
}
#: tables that are lists of tables
ARRAYS = ("objective", "figure")


def suggest(key: str, valid) -> str:
    close = difflib.get_close_matches(key, list(valid), n=1) if len(key) < 100 else []
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_table(raw: Any, table: str, where: str) -> dict:
    """The table's values with defaults filled in; InputError naming the first bad key."""
    keys = TOP if table == "" else TABLES[table]
    if not isinstance(raw, dict):
        raise InputError(f"{where}: [{table}] must be a table")
    out = {}
    for k in raw:
        if k not in keys:
            name = f"{table}.{k}" if table else k
            raise InputError(f"{where}: unknown key {excerpt(name)}{suggest(str(k), keys)}")
    for k, spec in keys.items():
        name = f"{table}.{k}" if table else k
        if k in raw:
            if not spec.check(raw[k]):
                raise InputError(f"{where}: {name} must be {spec.form}, got {excerpt(raw[k])}")
            out[k] = raw[k]
        else:
            out[k] = spec.default
    return out


def reference_page() -> str:
    """docs/problem-keys.md: every key of the composed layout."""
    lines = [
        "# Problem keys (composed layout)",
        "",
        "Generated from `vsaopt.compose.schema` (a test checks it is current). A problem file of",
        "this layout has a `[task]` table; `vsaopt solve FILE` solves each design's NLP, its",
        "independent re-evaluation and re-simulation, and writes `results/NAME/`. A key that",
        "takes no effect in the composed problem is refused in one line naming it.",
        "",
        "| key | expected form | default | meaning |",
        "|---|---|---|---|",
    ]
    for table, keys in [("", TOP), *TABLES.items()]:
        for k, spec in keys.items():
            name = f"{table}.{k}" if table else k
            if table in ARRAYS:
                name = f"[[{table}]] {k}"
            default = "unset" if spec.default is None else f"`{spec.default!r}`"
            lines.append(f"| `{name}` | {spec.form} | {default} | {spec.doc} |")
    lines += [
        "",
        "## A study of one file",
        "",
        "- `[[case]]` tables (`name` and any keys above, dotted keys allowed): the same problem",
        "  with other settings, each solved (a zip); `[sweep]` with `key` and `values`: every",
        "  case at each value (a product) (vsaopt.compose.cases).",
        "- `[sweep] report` with `y` (curves `design.metric`, `case.design.metric` in a study",
        "  of cases; the metrics of vsaopt.compose.sweep_report.METRICS), optionally `ratio =",
        "  [num, den]`, `title`, `yscale`, `histories` (false: the values' directories without",
        "  their histories and figures): sweep.csv / sweep.md (one row per value), sweep.png /",
        "  .pdf and finding.md, its sentences computed from the numbers, each design's validity",
        "  over the values (vsaopt.compose.sweep_report).",
        "- `[calibrate]` with `key` (a numeric key above, not set elsewhere), `design` (one with",
        "  nothing decided), `target` and `bracket = [low, high]`: the key is found so that the",
        "  design's objective, evaluated exactly, equals the target, and is written as calibrated",
        "  (vsaopt.compose.calibrate); each case is calibrated on its own settings, or with",
        "  `hold = true` once, on the file's problem without its cases' and sweep's settings",
        "  (or on `case`'s), and held in every case (a case's `calibrate.scale` holds a",
        "  multiple of it: a sensitivity); `metric` matches another scalar of the exact",
        "  evaluation than the objective (vsaopt.compose.evaluate.SCALARS).",
        "",
        "## Outputs",
        "",
        "- `[[figure]]` tables (`name`, `y` = history columns or patterns such as",
        "  `*_compression_m`, optionally `x` (default `t_s`), `designs`, `cases`, `title`): any",
        "  history columns against another, one curve per design, one axis per unit",
        "  (vsaopt.compose.figures). The histories hold t_s, theta_rad, omega_rad_per_s,",
        "  alpha_rad_per_s2, every quantity, total_drive_power_W and the running works",
        "  drive_work_J (each jump's work added at it), link_work_J and stored_energy_J.",
        "- `[paper] table_iii = true`: table_iii.md/csv, the input work beside the paper's",
        "  Table III and each number's role (vsaopt.paper.table_iii).",
    ]
    return "\n".join(lines) + "\n"
