"""A sweep file's definition, validated up front: its points (each the base problem's
settings with the point's overrides), warm-start choices and [sweep.report] table. Running
it: vsaopt.run.sweeps."""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass

from vsaopt.config.problem import (
    SLUG_FORM,
    default_name,
    is_slug,
    is_text,
    key_text,
    load,
    merge,
    named_or_sibling,
    read_toml,
    resolve_path,
    validate,
)
from vsaopt.config.settings import Settings
from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.files import read_regular

REPORT_KEYS = ("x", "y", "ratio", "title", "group", "yscale")


def check_report(spec: dict, where: str, swept: list[str] | None = None) -> dict:
    """Validate a [sweep.report] table (``swept``: the keys of [sweep.grid] and
    [sweep.zip], one of which ``x`` must name)."""
    for k in spec:
        if k not in REPORT_KEYS:
            raise InputError(f"{where}: unknown key sweep.report.{key_text(k)}")
    x = spec.get("x")
    if not isinstance(x, str) or (swept is not None and x not in swept):
        shown = ", ".join(key_text(k) for k in swept or []) or "none"
        raise InputError(
            f"{where}: sweep.report.x must name a swept key ({shown}), got {excerpt(x)}"
        )
    y = spec.get("y")
    if not (isinstance(y, list) and y and all(isinstance(v, str) for v in y)):
        raise InputError(f"{where}: sweep.report.y must be a list of result columns")
    if spec.get("yscale", "linear") not in ("linear", "log"):
        raise InputError(f'{where}: sweep.report.yscale must be "linear" or "log"')
    r = spec.get("ratio")
    if r is not None and not (
        isinstance(r, list) and len(r) == 2 and all(isinstance(v, str) for v in r)
    ):
        raise InputError(
            f"{where}: sweep.report.ratio must be [numerator, denominator] (two result columns)"
        )
    for k in ("title", "group"):
        if k in spec and not is_text(spec[k]):
            raise InputError(
                f"{where}: sweep.report.{k} must be a one-line text of at most 200 characters"
            )
    return spec


SWEEP_KEYS = ("problem", "fix_calibration", "warm_start", "grid", "zip", "set", "lanes", "report")
#: Most points a sweep may have (grid x zip), and the default warm-start chain length.
POINTS_MAX = 10000
CHAIN = 8


@dataclass(frozen=True)
class SweepPoint:
    """One point: its id (hash of its resolved settings), overrides and settings."""

    index: int
    point_id: str
    overrides: dict
    settings: Settings


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: its name and points, in neighbour order."""

    name: str
    base: str
    points: tuple[SweepPoint, ...]
    warm_start: bool
    lanes: int | None
    report: dict | None = None


def _finite(v) -> bool:
    if isinstance(v, bool) or not isinstance(v, int | float):
        return False
    return abs(v) <= 2**53 if isinstance(v, int) else math.isfinite(v)


def _values(where: str, key: str, v) -> list:
    if isinstance(v, dict):
        if set(v) != {"start", "stop", "num"}:
            raise InputError(f"{where}: {key} must be a list or {{start, stop, num}}")
        num = v["num"]
        if not (isinstance(num, int) and not isinstance(num, bool) and 1 <= num <= POINTS_MAX):
            raise InputError(
                f"{where}: {key}.num must be an integer in 1..{POINTS_MAX}, got {excerpt(num)}"
            )
        for end in ("start", "stop"):
            if not _finite(v[end]) or abs(v[end]) > 1e12:
                raise InputError(
                    f"{where}: {key}.{end} must be a number (|x| <= 1e12), got {excerpt(v[end])}"
                )
        if num > 1 and v["start"] == v["stop"]:
            raise InputError(f"{where}: {key}: start = stop with num > 1 gives duplicate values")
        a, b = float(v["start"]), float(v["stop"])
        return [a + (b - a) * i / (num - 1) if num > 1 else a for i in range(num)]
    if not isinstance(v, list) or not v:
        raise InputError(
            f"{where}: {key} must be a non-empty list of values or {{start, stop, num}}"
        )
    if len(v) > POINTS_MAX:
        raise InputError(f"{where}: {key} has {len(v)} values, more than {POINTS_MAX}")
    seen = set()
    for x in v:
        canon = json.dumps(float(x) if _finite(x) else x, sort_keys=True, default=str)
        if canon in seen:
            raise InputError(f"{where}: {key} lists the value {excerpt(x)} twice")
        seen.add(canon)
    return v


def _table(where: str, sw: dict, key: str) -> dict:
    v = sw.get(key, {})
    if not isinstance(v, dict):
        raise InputError(f'{where}: sweep.{key} must be a table of "section.key" = values')
    for k in v:
        if len(k.split(".")) != 2 or not all(k.split(".")):
            raise InputError(
                f'{where}: sweep.{key}: {key_text(k)} must be a "section.key" name, e.g. '
                '"body.m_ball"'
            )
    return v


def _nested(dotted: dict) -> dict:
    out: dict = {}
    for key, v in dotted.items():
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out


#: The version of a sweep record's content (its result columns and their meaning); part of
#: every point id, so that records of an older vsaopt are never resumed as current ones.
RESULT_SCHEMA = 1


@functools.lru_cache(maxsize=64)
def _file_digest(path: str, stamp: tuple[int, int]) -> str:
    """SHA-256 of a trajectory file (``stamp``: its size and mtime, the cache key)."""
    from vsaopt.physics.trajectory import CSV_MAX_BYTES

    return hashlib.sha256(read_regular(path, CSV_MAX_BYTES, "trajectory file")).hexdigest()


def point_id(settings: Settings) -> str:
    """Stable id of a point: the hash of its fully resolved settings (the base problem's
    included; a trajectory file by its content, not its path) and RESULT_SCHEMA. Its name
    and description, which change no number, are left out."""
    doc = settings.to_dict()
    for cosmetic in ("name", "description"):
        doc.pop(cosmetic, None)
    csv = settings.trajectory.csv
    if csv:
        st = os.stat(csv)
        doc["trajectory"] = doc["trajectory"] | {
            "csv": _file_digest(csv, (st.st_size, st.st_mtime_ns))
        }
    text = json.dumps({"schema": RESULT_SCHEMA, "settings": doc}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def load_sweep(
    name_or_path: str,
    overrides: dict | None = None,
    source: str = "--set",
    *,
    calibrate=None,
) -> Sweep:
    """Read and validate a sweep file; every point is validated before any work.
    ``overrides`` (a settings tree, named ``source`` in messages, e.g. the CLI's
    ``--trajectory``) apply to every point, over [sweep.set]."""
    path = resolve_path(name_or_path)
    raw = read_toml(path, "sweep file")
    where = str(path)
    if raw.get("kind") != "sweep":
        raise InputError(f'{where}: kind must be "sweep" for `vsaopt sweep`')
    for key in raw:
        if key not in ("kind", "description", "name", "sweep"):
            raise InputError(f"{where}: unknown key {key!r} in a sweep file")
    sw = raw.get("sweep")
    if not isinstance(sw, dict):
        raise InputError(f"{where}: missing [sweep] table")
    for key in sw:
        if key not in SWEEP_KEYS:
            import difflib

            close = difflib.get_close_matches(key, SWEEP_KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise InputError(f"{where}: unknown key sweep.{key!r}{hint}")
    name = raw.get("name") or default_name(path)
    if not is_slug(name):
        raise InputError(f"{where}: name must be {SLUG_FORM}, got {excerpt(name)}")
    if not is_text(raw.get("description", "")):
        raise InputError(f"{where}: description must be a one-line text of at most 200 characters")
    base = sw.get("problem")
    base_path = named_or_sibling(base, path) if is_slug(base) else None
    if base_path is None:
        raise InputError(
            f"{where}: sweep.problem must name the base problem (a file beside this one or a "
            f"named problem: {SLUG_FORM}), got {excerpt(base)}"
        )
    base_ref = str(base_path)
    grid = {k: _values(where, f"sweep.grid.{k}", v) for k, v in _table(where, sw, "grid").items()}
    zipped = {k: _values(where, f"sweep.zip.{k}", v) for k, v in _table(where, sw, "zip").items()}
    dotted_set = _table(where, sw, "set")
    for a, b in (("grid", grid), ("zip", zipped)):
        for other, keys in (("zip", zipped), ("set", dotted_set)):
            both = sorted(set(b) & set(keys)) if a != other else []
            if both:
                raise InputError(
                    f"{where}: {key_text(both[0])} is in both [sweep.{a}] and [sweep.{other}]; "
                    "a key may be in one of them only"
                )
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        raise InputError(f"{where}: the lists of [sweep.zip] must have equal lengths")
    if not grid and not zipped:
        raise InputError(f"{where}: a sweep needs [sweep.grid] or [sweep.zip] values")
    n_points = math.prod(len(v) for v in grid.values()) * (next(iter(lengths)) if lengths else 1)
    if n_points > POINTS_MAX:
        raise InputError(f"{where}: the sweep has {n_points} points, more than {POINTS_MAX}")
    report = sw.get("report")  # checked before any problem is loaded or calibrated
    if report is not None:
        if not isinstance(report, dict):
            raise InputError(f"{where}: sweep.report must be a table")
        check_report(report, where, swept=[*grid, *zipped])
        xs = (grid | zipped)[report["x"]]
        if not all(_finite(v) for v in xs):
            raise InputError(
                f"{where}: sweep.report.x = {key_text(report['x'])} takes values that are not "
                f"single numbers ({excerpt(next(v for v in xs if not _finite(v)))}); the "
                "report's abscissa must be a swept key of numbers (leave [sweep.report] out "
                "to sweep it without a report)"
            )
    fixed = _nested(dotted_set)
    validate(fixed, f"{where}: sweep.set")
    if overrides:
        validate(overrides, source)
        swept = sorted(k for k in (*grid, *zipped) if k.split(".")[0] in overrides)
        if swept:
            raise InputError(f"{source}: {key_text(swept[0])} is swept by {where}")
        fixed = merge(fixed, overrides)
    warm = sw.get("warm_start", True)
    lanes = sw.get("lanes")
    fix_cal = sw.get("fix_calibration", False)
    for key, v in (("warm_start", warm), ("fix_calibration", fix_cal)):
        if not isinstance(v, bool):
            raise InputError(f"{where}: sweep.{key} must be true or false, got {excerpt(v)}")
    if lanes is not None and not (
        isinstance(lanes, int) and not isinstance(lanes, bool) and 1 <= lanes <= n_points
    ):
        raise InputError(
            f"{where}: sweep.lanes must be an integer in 1..{n_points} (the number of points), "
            f"got {excerpt(lanes)}"
        )
    base_problem = load(base_ref, fixed, source="sweep.set")
    if fix_cal:
        # the base problem's calibrated speed, held for every point (and named by them)
        if calibrate is None:  # the run layer passes the paper's calibration (run.sweeps)
            raise InputError(f"{where}: sweep.fix_calibration needs the calibration (run.sweeps)")
        speed = calibrate(base_problem.settings).throw.release_speed
        if speed is not base_problem.settings.throw.release_speed:
            fixed = merge(fixed, {"throw": {"release_speed": speed}})
    combos = [dict(zip(grid, c, strict=True)) for c in itertools.product(*grid.values())]
    zrows = [dict(zip(zipped, c, strict=True)) for c in zip(*zipped.values(), strict=True)]
    points = []
    for i, (g, z) in enumerate(itertools.product(combos or [{}], zrows or [{}])):
        dotted = g | z
        ov = merge(fixed, _nested(dotted))
        try:
            prob = load(base_ref, ov, source="sweep point")
        except InputError as exc:
            shown = ", ".join(f"{key_text(k)} = {excerpt(v)}" for k, v in dotted.items())
            raise InputError(f"{where}: point {i} ({shown}): {exc}") from None
        points.append(SweepPoint(i, point_id(prob.settings), ov, prob.settings))
    seen: dict[str, int] = {}
    for pt in points:
        if pt.point_id in seen:
            raise InputError(
                f"{where}: points {seen[pt.point_id]} and {pt.index} have the same settings"
            )
        seen[pt.point_id] = pt.index
    return Sweep(name, base, tuple(points), warm, lanes, report)
