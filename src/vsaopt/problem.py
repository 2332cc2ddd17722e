"""Named problems: TOML files in problems/, validated once at load time.

The schema (documented in problems/README.md) is the table SCHEMA below: every key has
a type, a check and a one-line description with its unit. Unknown keys are errors with the
closest valid key suggested; a file may ``extends = "other-problem"`` (deep merge, the
extending file wins); a CSV path is relative to the problem file. Files are data only.
"""

from __future__ import annotations

import difflib
import itertools
import math
import os
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vsaopt.energy import OBJECTIVES_ALL, STEP_CONVENTIONS
from vsaopt.errors import InputError, excerpt

_REPO_PROBLEMS = Path(__file__).resolve().parents[2] / "problems"


def problems_dir() -> Path:
    """Where named problems live: $VSAOPT_PROBLEMS, else ./problems, else the repository's."""
    env = os.environ.get("VSAOPT_PROBLEMS")
    if env:
        return Path(env)
    local = Path.cwd() / "problems"
    if local.is_dir() and any(local.glob("*.toml")):
        return local
    return _REPO_PROBLEMS


@dataclass(frozen=True)
class Field:
    """One schema entry: the expected form (for messages), a check, the SI default."""

    form: str
    check: Callable[[Any], bool]
    default: Any
    doc: str


def _num(lo: float | None = None, hi: float | None = None, *, strict: bool = True):
    def check(v: Any) -> bool:
        if isinstance(v, bool) or not isinstance(v, int | float):
            return False
        if isinstance(v, int) and abs(v) > 2**53:  # beyond exact floats: no setting is this large
            return False
        if not math.isfinite(v):
            return False
        if lo is not None and (v <= lo if strict else v < lo):
            return False
        return hi is None or v <= hi

    return check


def _one_of(*names: str):
    return lambda v: isinstance(v, str) and v in names


def _int(lo: int, hi: int):
    return lambda v: isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi


#: A problem name: a plain slug (it names the results directory).
SLUG = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
SLUG_FORM = "a plain name (letters, digits, - and _, at most 64 characters)"
#: The longest path (trajectory.csv) a problem file may give [characters].
PATH_MAX = 1024


def is_slug(v: Any) -> bool:
    """True for a plain name: letters, digits, '-' and '_', 1..64 characters."""
    return isinstance(v, str) and SLUG.fullmatch(v) is not None


def _text(v: Any) -> bool:
    """A one-line printable text of at most 200 characters."""
    return isinstance(v, str) and len(v) <= 200 and v.isprintable()


def _path(v: Any) -> bool:
    return isinstance(v, str) and len(v.strip()) > 0 and len(v) <= PATH_MAX and v.isprintable()


#: Physical bounds of the throw (checked at load time).
SPEED_MAX = 500.0  # rad/s: far above any human elbow (~50 rad/s)
ANGLE_MAX = 2 * math.pi  # rad: one turn either way
TIME_MAX = 10.0  # s


def _stiffness3(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 3 and all(_num(0.0, 1e5)(x) for x in v)


def _speed(v: Any) -> bool:
    return v == "calibrate" or _num(0.0, SPEED_MAX)(v)


def _list_of(names: tuple[str, ...]):
    """A non-empty list of distinct names from ``names``."""
    return lambda v: (
        isinstance(v, list)
        and len(v) > 0
        and all(isinstance(x, str) and x in names for x in v)
        and len(set(v)) == len(v)
    )


POS = "a number > 0"
NONNEG = "a number >= 0"
LOSS_MAX = 1e9


def _pos(hi: float, unit: str, default: Any, doc: str) -> Field:
    """A number in (0, hi] [unit]."""
    return Field(f"{POS} and <= {hi:g} [{unit}]", _num(0.0, hi), default, doc)


def _zero_default(unit: str, meaning: str, hi: float = LOSS_MAX) -> Field:
    """A non-negative setting [unit] that is off (0) by default (losses, ramps)."""
    return Field(f"{NONNEG} and <= {hi:g} [{unit}]", _num(0.0, hi, strict=False), 0.0, meaning)


DESIGN_NAMES = ("antagonistic", "serial")
GRID_MAX = 200001  # closed-form grid points: ~0.1 s per evaluation, a few MB
INTERVALS_MAX = 10000  # OCP mesh intervals: minutes of Ipopt, a few hundred MB
SCHEMA: dict[str, dict[str, Field] | Field] = {
    "name": Field(
        SLUG_FORM, is_slug, "", "problem name, names results/NAME (defaults to the file name)"
    ),
    "description": Field(
        "a one-line text of at most 200 characters",
        _text,
        "",
        "one-line description shown by `vsaopt list`",
    ),
    "kind": Field(
        "one of baseline, optimal-stiffness, free-throw, sweep",
        _one_of("baseline", "optimal-stiffness", "free-throw", "sweep"),
        "baseline",
        "what to solve (sweep files: see vsaopt.sweeps)",
    ),
    "extends": Field(
        f"a problem name: {SLUG_FORM}",
        is_slug,
        None,
        "problem whose settings this one extends (a file beside this one, or a named problem)",
    ),
    "model": {
        "law": Field(
            "one of paper, consistent",
            _one_of("paper", "consistent"),
            "paper",
            "spring force law (vsaopt.spring)",
        ),
        "tuning_work_convention": Field(
            f"one of {', '.join(STEP_CONVENTIONS)}",
            _one_of(*STEP_CONVENTIONS),
            "exact",
            "work of a preload jump (vsaopt.energy)",
        ),
        "serial_drive": Field(
            "one of output, input",
            _one_of("output", "input"),
            "output",
            "serial drive power T*theta_out_d (paper) or T*theta_in_d",
        ),
    },
    "spring": {
        "k_rate": _pos(1e10, "N/m^2", 2.4e7, "eq. (17) slope"),
        "k_offset": Field(
            "a number in [-1e+09, 1e+09] [N/m]",
            _num(-1e9, 1e9, strict=False),
            -4.3e5,
            "eq. (17) offset",
        ),
        "max_compression": _pos(1.0, "m", 22.5e-3, "Table II"),
    },
    "body": {
        "m_forearm": _pos(100.0, "kg", 1.254, "Section IV"),
        "l_cog_forearm": _pos(10.0, "m", 0.11, "Section IV"),
        "m_hand": _pos(100.0, "kg", 0.47, "Section IV"),
        "l_forearm": _pos(10.0, "m", 0.257, "Section IV"),
        "l_cog_hand": _pos(10.0, "m", 0.095, "Section IV"),
        "m_ball": Field(
            "a number >= 0 and <= 100 [kg]", _num(0.0, 100.0, strict=False), 0.15, "Section IV"
        ),
    },
    "actuator": {
        "pulley_radius": _pos(1.0, "m", 0.05, "Section VI, r"),
    },
    "throw": {
        "t_push": _pos(TIME_MAX, "s", 0.16, "end of the loading motion"),
        "t_peak": _pos(TIME_MAX, "s", 0.203, "torque peak (stored energy peak)"),
        "t_release": _pos(TIME_MAX, "s", 0.225, "ball release"),
        "t_torque_min": _pos(TIME_MAX, "s", 0.230, "braking torque peak (assumed)"),
        "stiffness": Field(
            "a list of three numbers > 0 and <= 1e+05 [Nm/rad]",
            _stiffness3,
            [124.0, 252.0, 549.0],
            "Table I torque-angle slopes",
        ),
        "release_speed": Field(
            f'a number > 0 and <= {SPEED_MAX:g} [rad/s] or "calibrate"',
            _speed,
            "calibrate",
            "elbow speed at release: the amplitude anchor",
        ),
        "reference_ball_mass": Field(
            'a number >= 0 and <= 100 [kg] or "body"',
            lambda v: v == "body" or _num(0.0, 100.0, strict=False)(v),
            "body",
            "ball mass the motion is reconstructed with (then held); body: body.m_ball",
        ),
        "theta_push": Field(
            "a number in [-2pi, 2pi] [rad]",
            _num(-ANGLE_MAX, ANGLE_MAX, strict=False),
            0.0,
            "angle at the push start",
        ),
        "window_end": Field(
            "one of rest, stop, cut",
            _one_of("rest", "stop", "cut"),
            "rest",
            "where the window ends: forearm at rest with the torque relaxed to zero; at the "
            "forearm's stop with the phase-3 law acting; or cut at t_window_end (vsaopt.throw)",
        ),
        "t_window_end": Field(
            f"{POS} and <= 10 [s]",
            _num(0.0, 10.0),
            None,
            'end of the window with window_end = "cut" (in the braking phase)',
        ),
    },
    "trajectory": {
        "csv": Field(
            f"a non-empty path to a CSV file (at most {PATH_MAX} characters)",
            _path,
            None,
            "user trajectory replacing the throw (relative to the problem file)",
        ),
        "half_window": Field(
            "an integer >= 1 and <= 100", _int(1, 100), 3, "derivative fit half-width [samples]"
        ),
    },
    "calibration": {
        "design": Field(
            "one of serial, antagonistic, none",
            _one_of("serial", "antagonistic", "none"),
            "serial",
            "design whose Table III energy fixes the release speed",
        ),
        "quantity": Field(
            "one of energy_J, link_work_J",
            _one_of("energy_J", "link_work_J"),
            "energy_J",
            "what is matched: the input work, or the link work (W_out, Section VII)",
        ),
        "target_energy_J": Field(
            f"{POS} and <= 1e+06 [J]",
            _num(0.0, 1e6),
            None,
            "energy matched (default: the design's Table III value)",
        ),
    },
    "evaluation": {
        "grid_points": Field(
            f"an integer >= 101 and <= {GRID_MAX}",
            _int(101, GRID_MAX),
            4001,
            "closed-form grid size",
        ),
        "readings": Field(
            "true or false",
            lambda v: isinstance(v, bool),
            False,
            "baseline: also write the reading map (readings.csv/md, vsaopt.readings)",
        ),
    },
    "stiffness": {
        "k_min": _pos(1e5, "Nm/rad", 124.0, "lower bound of the free stiffness"),
        "k_max": _pos(1e5, "Nm/rad", 549.0, "upper bound of the free stiffness"),
        "rate_max": _pos(1e8, "Nm/rad/s", 5e4, "bound on |dk/dt|"),
        "start": Field(
            "one of baseline, free",
            lambda v: v in ("baseline", "free"),
            "baseline",
            "free stiffness at t_start: the baseline's (Table I's first value: the optimum "
            "starts with the baseline's stored energy) or free",
        ),
        "ramp_time": _zero_default(
            "s",
            "OCP problems: replace each Table I step by a linear ramp this long (needed "
            "with motor inertia)",
            hi=1.0,
        ),
    },
    "losses": {
        "viscous_linear": _zero_default(
            "N s/m", "viscous damping of linear drives (q1, q2, serial preload)"
        ),
        "viscous_rotary": _zero_default("Nm s/rad", "viscous damping of the serial output drive"),
        "coulomb_linear": _zero_default("N", "Coulomb friction of linear drives (smoothed)"),
        "coulomb_rotary": _zero_default(
            "Nm", "Coulomb friction of the serial output drive (smoothed)"
        ),
        "coulomb_eps_linear": _pos(1e3, "m/s", 1e-3, "friction smoothing"),
        "coulomb_eps_rotary": _pos(1e3, "rad/s", 1e-2, "friction smoothing"),
        "copper_linear": _zero_default(
            "W/N^2", "copper loss coefficient R/(k_t G)^2 of linear drives"
        ),
        "copper_rotary": _zero_default(
            "W/(Nm)^2", "copper loss coefficient of the serial output drive"
        ),
        "inertia_linear": _zero_default(
            "kg", "reflected motor inertia of linear drives (q1, q2, serial preload)"
        ),
        "inertia_rotary": _zero_default(
            "kg m^2", "reflected motor inertia of the serial output drive"
        ),
        "regen_efficiency": Field(
            "a number in [0, 1]",
            _num(0.0, 1.0, strict=False),
            0.0,
            "share of negative electrical power recovered",
        ),
    },
    "ocp": {
        "transcription": Field(
            "one of trapezoidal, hermite-simpson",
            _one_of("trapezoidal", "hermite-simpson"),
            "hermite-simpson",
            "collocation scheme",
        ),
        "intervals": Field(
            f"an integer >= 10 and <= {INTERVALS_MAX}",
            _int(10, INTERVALS_MAX),
            400,
            "mesh intervals",
        ),
        "designs": Field(
            "a list of distinct antagonistic, serial",
            _list_of(DESIGN_NAMES),
            ["antagonistic", "serial"],
            "designs solved",
        ),
        "objectives": Field(
            f"a list of distinct {', '.join(OBJECTIVES_ALL)}",
            _list_of(OBJECTIVES_ALL),
            ["net", "positive", "absolute"],
            "energy conventions optimised",
        ),
        "serial_drives": Field(
            "a list of distinct output, input",
            _list_of(("output", "input")),
            ["output"],
            "serial drive power forms solved (optimal-stiffness problems)",
        ),
        "studies": Field(
            "true or false",
            lambda v: isinstance(v, bool),
            False,
            "also publish the baseline-OCP agreement and mesh-convergence tables (free "
            "throw: its optimum on half and twice the mesh)",
        ),
        "ipopt_max_iter": Field(
            "an integer >= 0 and <= 100000", _int(0, 100000), 3000, "Ipopt max_iter"
        ),
        "ipopt_tol": Field("a number > 0 and <= 1", _num(0.0, 1.0), 1e-8, "Ipopt tol"),
        "confirm_baseline": Field(
            "true or false",
            lambda v: isinstance(v, bool),
            True,
            "also solve the baseline as an OCP (ocp_energy_J, ocp_status, ocp_iterations)",
        ),
    },
}


@dataclass(frozen=True)
class Problem:
    """A validated problem: its name, source file and fully resolved settings (SI)."""

    name: str
    path: Path | None
    settings: dict

    @property
    def kind(self) -> str:
        return self.settings["kind"]

    @property
    def description(self) -> str:
        return self.settings["description"]


def _suggest(key: str, valid: list[str]) -> str:
    if not isinstance(key, str) or len(key) > 100:
        return ""
    close = difflib.get_close_matches(key, valid, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _elsewhere(key: str, section: str) -> str:
    """' (key belongs in [other])' when another section has that key, else ''."""
    homes = [
        name
        for name, entry in SCHEMA.items()
        if isinstance(entry, dict) and key in entry and name != section
    ]
    return f" ({key} belongs in [{homes[0]}])" if homes else ""


def key_text(key: str) -> str:
    """A key as quoted in a message: itself when plain and short, else a sanitised excerpt."""
    if isinstance(key, str) and re.fullmatch(r"[A-Za-z0-9_.\-]{1,40}", key):
        return key
    return excerpt(key)


def _validate(raw: dict, where: str) -> None:
    for key, value in raw.items():
        if key not in SCHEMA:
            hint = _elsewhere(key, "") or _suggest(key, list(SCHEMA))
            raise InputError(f"{where}: unknown key {key_text(key)}{hint}")
        entry = SCHEMA[key]
        if isinstance(entry, dict):
            if not isinstance(value, dict):
                raise InputError(f"{where}: [{key}] must be a table of settings")
            for sub, v in value.items():
                if sub not in entry:
                    hint = _elsewhere(sub, key) or _suggest(sub, list(entry))
                    raise InputError(f"{where}: unknown key {key}.{key_text(sub)}{hint}")
                if not entry[sub].check(v):
                    raise InputError(
                        f"{where}: {key}.{sub} must be {entry[sub].form}, got {excerpt(v)}"
                    )
        elif not entry.check(value):
            raise InputError(f"{where}: {key} must be {entry.form}, got {excerpt(value)}")


def _merge(base: dict, top: dict) -> dict:
    out = dict(base)
    for k, v in top.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def defaults() -> dict:
    """The fully defaulted settings (the paper's values)."""
    out: dict = {}
    for key, entry in SCHEMA.items():
        if isinstance(entry, dict):
            out[key] = {k: f.default for k, f in entry.items()}
        else:
            out[key] = entry.default
    return out


#: The largest problem or sweep file read [bytes].
TOML_MAX_BYTES = 1_000_000


def read_toml(path: Path, what: str = "problem file") -> dict:
    """A TOML file's table; InputError (one line) if it is too large, unreadable or invalid."""
    try:
        size = path.stat().st_size
        if size > TOML_MAX_BYTES:
            raise InputError(f"{path}: {what} of {size} bytes, more than {TOML_MAX_BYTES}")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read {what} ({exc.__class__.__name__})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({' '.join(str(exc).split())[:100]})") from None
    except (RecursionError, MemoryError):
        raise InputError(f"{path}: not valid TOML (nested too deeply)") from None
    except ValueError:  # an integer of thousands of digits
        raise InputError(f"{path}: not valid TOML (a number too long)") from None


def _read(path: Path) -> dict:
    raw = read_toml(path)
    if raw.get("kind") == "sweep":
        raise InputError(f"{path}: a sweep file; run it with `vsaopt sweep {path.stem}`")
    _validate(raw, str(path))
    return raw


def resolve_path(name_or_path: str) -> Path:
    """A problem name in problems/ or a path to a TOML file."""
    if not name_or_path.strip() or len(name_or_path) > PATH_MAX or "\x00" in name_or_path:
        raise InputError(
            f"problem {excerpt(name_or_path)}: expected a problem name or a path to a .toml "
            f"file (at most {PATH_MAX} characters)"
        )
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise InputError(f"{p}: problem file not found")
        return p
    cand = problems_dir() / f"{name_or_path}.toml"
    if not cand.is_file():
        names = list_problems()
        raise InputError(
            f"unknown problem {excerpt(name_or_path)}{_suggest(name_or_path, names)}; "
            "`vsaopt list` shows the named problems"
        )
    return cand


def _load_raw(path: Path, seen: tuple[Path, ...]) -> dict:
    if path.resolve() in seen:
        raise InputError(f"{path}: extends forms a cycle")
    raw = _read(path)
    if raw.get("trajectory", {}).get("csv"):
        raw["trajectory"]["csv"] = str((path.parent / raw["trajectory"]["csv"]).resolve())
    parent = raw.pop("extends", None)
    if parent is None:
        return _merge(defaults(), raw)
    base_path = named_or_sibling(parent, path)
    if base_path is None:
        raise InputError(f"{path}: extends {parent!r}, which is not a known problem")
    base = _load_raw(base_path, (*seen, path.resolve()))
    base.pop("name", None)
    return _merge(base, raw)


def named_or_sibling(name: str, beside: Path) -> Path | None:
    """The file of problem ``name`` (a slug): beside ``beside``, else a named problem."""
    if not is_slug(name):
        return None
    for cand in (beside.parent / f"{name}.toml", problems_dir() / f"{name}.toml"):
        if cand.is_file():
            return cand
    return None


def default_name(path: Path) -> str:
    """A problem's name when its file gives none: the file name, if it is a plain slug."""
    if not is_slug(path.stem):
        raise InputError(
            f"{path}: the file name {excerpt(path.stem)} is not a valid problem name; give "
            f"name = {SLUG_FORM}"
        )
    return path.stem


def load_problem(
    name_or_path: str, overrides: dict | None = None, *, source: str = "--set"
) -> Problem:
    """Load, merge (extends, overrides) and validate a problem; ``source`` names where
    the overrides come from in error messages (``--set``, a sweep's point)."""
    path = resolve_path(name_or_path)
    settings = _load_raw(path, ())
    where = str(path)
    if overrides:
        for fixed in ("kind", "extends"):
            if fixed in overrides:
                raise InputError(
                    f"{source} {fixed}: cannot be overridden; it is part of the problem file "
                    "(write a problem file that extends this one instead)"
                )
        _validate(overrides, source)
        settings = _merge(settings, overrides)
        where = f"{path} with {source} {', '.join(_flat_keys(overrides))}"
    settings["name"] = settings.get("name") or default_name(path)
    _check_consistency(settings, where)
    return Problem(settings["name"], path, settings)


def _flat_keys(tree: dict, prefix: str = "") -> list[str]:
    """'section.key' of every leaf of an overrides tree."""
    out = []
    for k, v in tree.items():
        out += _flat_keys(v, f"{prefix}{k}.") if isinstance(v, dict) else [f"{prefix}{k}"]
    return out


def _check_consistency(s: dict, where: str) -> None:
    th = s["throw"]
    times = ("t_push", "t_peak", "t_release", "t_torque_min")
    if not all(th[a] < th[b] for a, b in itertools.pairwise(times)):
        got = ", ".join(f"throw.{t} = {th[t]:g}" for t in times)
        raise InputError(
            f"{where}: throw times must satisfy t_push < t_peak < t_release < t_torque_min "
            f"[s], got {got}"
        )
    if (th["window_end"] == "cut") != (th["t_window_end"] is not None):
        raise InputError(
            f'{where}: throw.t_window_end [s] is required with throw.window_end = "cut" and '
            f"only then; got window_end = {th['window_end']!r}, t_window_end = "
            f"{th['t_window_end']!r}"
        )
    sp, r = s["spring"], s["actuator"]["pulley_radius"]
    for k in th["stiffness"]:
        x = (k / (2 * r * r) - sp["k_offset"]) / sp["k_rate"]
        if not 0 < x <= sp["max_compression"] * (1 + 1e-9):
            raise InputError(
                f"{where}: throw.stiffness {k:g} Nm/rad needs a spring preload of {x * 1e3:.2f} mm "
                f"(eq. 19), outside the spring's range 0..{sp['max_compression'] * 1e3:g} mm"
            )
    csv = s["trajectory"]["csv"]
    if csv:
        from vsaopt.trajectory import read_csv

        try:
            t, _ = read_csv(csv)
        except InputError as exc:
            raise InputError(f"{where}: trajectory.csv: {exc}") from None
        if not t[0] < th["t_release"] < t[-1]:
            raise InputError(
                f"{csv}: release time {th['t_release']} s must lie inside the trajectory "
                f"[{t[0]:g}, {t[-1]:g}] s"
            )
        need = 2 * s["trajectory"]["half_window"] + 1
        if t.size < need:
            raise InputError(f"{csv}: need at least {need} rows for derivatives, found {t.size}")
    st = s["stiffness"]
    if not st["k_min"] < st["k_max"]:
        raise InputError(
            f"{where}: stiffness.k_min must be < stiffness.k_max [Nm/rad], got "
            f"{st['k_min']:g} and {st['k_max']:g}"
        )
    for name in ("k_min", "k_max"):
        x = (st[name] / (2 * r * r) - sp["k_offset"]) / sp["k_rate"]
        if not 0 < x <= sp["max_compression"] * (1 + 1e-9):
            raise InputError(
                f"{where}: stiffness.{name} = {st[name]:g} Nm/rad needs a preload of "
                f"{x * 1e3:.2f} mm (eq. 19), outside 0..{sp['max_compression'] * 1e3:g} mm"
            )
    ls = s["losses"]
    if ls["inertia_linear"] > 0 or ls["inertia_rotary"] > 0:
        if st["ramp_time"] <= 0:
            raise InputError(
                f"{where}: losses.inertia_* > 0 needs stiffness.ramp_time > 0 [s]: a "
                "stiffness step would need an infinite motor force"
            )
        if s["ocp"]["transcription"] != "hermite-simpson":
            raise InputError(
                f'{where}: losses.inertia_* > 0 needs ocp.transcription = "hermite-simpson"'
            )
    if th["release_speed"] == "calibrate" and s["calibration"]["design"] == "none":
        raise InputError(
            f'{where}: throw.release_speed is "calibrate" but calibration.design '
            'is "none"; give a number [rad/s]'
        )


def parse_override(text: str) -> dict:
    """--set section.key=value (value in TOML syntax; bare words are taken as strings)."""
    if "=" not in text:
        raise InputError(f"--set {excerpt(text)}: expected section.key=value")
    key, value = text.split("=", 1)
    parts = key.strip().split(".")
    if len(text) > PATH_MAX + 100 or not all(parts):
        raise InputError(
            f"--set {key_text(key.strip())}: expected section.key=value (at most "
            f"{PATH_MAX + 100} characters)"
        )
    try:
        v = tomllib.loads(f"v = {value.strip()}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        v = value.strip()
    out: dict = {}
    node = out
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = v
    return out


def list_problems() -> list[str]:
    """Names of the problems shipped in problems/."""
    if not problems_dir().is_dir():
        return []
    return sorted(p.stem for p in problems_dir().glob("*.toml"))


def to_baseline_spec(problem: Problem):
    """The BaselineSpec of a problem's settings."""
    from vsaopt.baseline import BaselineSpec
    from vsaopt.evaluate import Model
    from vsaopt.params import TABLE_III_ENERGY, ActuatorParams, BodyParams, SpringParams
    from vsaopt.spring import paper_law
    from vsaopt.throw import ThrowParams

    s = problem.settings
    spring = SpringParams(**s["spring"])
    if s["model"]["law"] == "paper":
        law = paper_law(spring)
    else:
        from vsaopt.conical_spring import consistent_law_from_model

        law = consistent_law_from_model(params=spring)
    model = Model(
        body=BodyParams(**s["body"]),
        actuator=ActuatorParams(**s["actuator"]),
        law=law,
        tuning_work_convention=s["model"]["tuning_work_convention"],
        serial_drive=s["model"]["serial_drive"],
    )
    th = dict(s["throw"])
    speed = th.pop("release_speed")
    ref = th.pop("reference_ball_mass")
    calib = s["calibration"]["design"]
    throw = ThrowParams(
        **{k: v for k, v in th.items() if k != "stiffness"},
        stiffness=tuple(float(x) for x in th["stiffness"]),
        release_speed=40.0 if speed == "calibrate" else float(speed),
        reference_ball_mass=None if ref == "body" else float(ref),
    )
    csv = s["trajectory"]["csv"]
    return BaselineSpec(
        model=model,
        throw=throw,
        calibrate=calib if speed == "calibrate" and calib != "none" else None,
        calibration_quantity=s["calibration"]["quantity"],
        calibration_target_J=s["calibration"]["target_energy_J"]
        or TABLE_III_ENERGY.get(calib, 0.0),
        trajectory_csv=Path(csv) if csv else None,
        csv_half_window=s["trajectory"]["half_window"],
        grid_points=s["evaluation"]["grid_points"],
        readings=s["evaluation"]["readings"],
    )


def schema_markdown() -> str:
    """The schema as Markdown tables (problems/README.md embeds this text verbatim)."""
    lines = ["| key | expected form | default | meaning |", "|---|---|---|---|"]
    for key, entry in SCHEMA.items():
        items = entry.items() if isinstance(entry, dict) else [(None, entry)]
        for sub, f in items:
            name = f"{key}.{sub}" if sub else key
            lines.append(f"| `{name}` | {f.form} | `{f.default!r}` | {f.doc} |")
    return "\n".join(lines) + "\n"
