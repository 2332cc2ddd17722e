"""A study of cases: one problem file, several composed problems (a product or zip over settings).

A problem file of the composed layout may carry

* ``[[case]]`` tables, each a ``name`` and any keys of the layout (``designs``, ``[decisions]``,
  ``[task]``, ...; dotted keys such as ``decisions.stiffness = "phases"``) set over the file's own:
  the explicit list is a zip (baseline against optimum is the same problem with other decisions);
* ``[sweep]`` with ``key = "table.key"`` (or a top-level key) and ``values = [...]``: every case
  (or the file's problem) at each value, a product.

Each case is loaded and validated as a whole (vsaopt.compose.problem.load_composed): a case's bad
key is refused naming the case. A file with neither is one problem, case name "". The cases' NLPs
are independent (vsaopt.compose.study solves them on one worker pool).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path

from vsaopt.compose.calibrate import calibrated, with_key
from vsaopt.compose.problem import ComposedProblem, load_composed, overlay
from vsaopt.core.errors import InputError

#: most cases a study may have (cases x sweep values)
CASES_MAX = 50
NAME = re.compile(r"[A-Za-z0-9_.=+-]{1,64}")


@dataclass(frozen=True)
class StudyCase:
    """One problem of a study: its name ("" for a file without cases) and the problem."""

    name: str
    problem: ComposedProblem
    #: the case's own name (without the sweep's part), the swept (key, value) or None, and
    #: the sweep's report table (vsaopt.compose.sweep_report) or None
    group: str = ""
    swept: tuple[str, object] | None = None
    report: dict | None = None


def _case_overlays(raw_cases, where: str) -> list[tuple[str, dict]]:
    if raw_cases is None:
        return [("", {})]
    if not isinstance(raw_cases, list) or not raw_cases:
        raise InputError(f"{where}: [[case]] must be a list of tables")
    out, seen = [], set()
    for i, c in enumerate(raw_cases):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str):
            raise InputError(f"{where}: case {i + 1}: name is required (a plain name)")
        name = c["name"]
        if not NAME.fullmatch(name) or name in seen:
            raise InputError(
                f"{where}: case {i + 1}: name must be a distinct plain name (letters, digits, "
                f"_ . = + -), got {name!r}"
            )
        seen.add(name)
        if "case" in c or "sweep" in c:
            raise InputError(f"{where}: case {name}: a case cannot hold cases or a sweep")
        out.append((name, {k: v for k, v in c.items() if k != "name"}))
    return out


def _sweep_overlays(sweep, where: str) -> list[tuple[str, dict]]:
    if sweep is None:
        return [("", {}, None)]
    if not isinstance(sweep, dict) or not {"key", "values"} <= set(sweep) <= {
        "key",
        "values",
        "report",
    }:
        raise InputError(
            f'{where}: [sweep] takes key = "table.key", values = [...] and optionally a report '
            "table (vsaopt.compose.sweep_report)"
        )
    key, values = sweep["key"], sweep["values"]
    if not isinstance(key, str) or not re.fullmatch(r"[A-Za-z_]+(\.[A-Za-z_]+)?", key):
        raise InputError(f'{where}: sweep.key must be "table.key" or a top-level key')
    if not isinstance(values, list) or not 1 <= len(values) <= CASES_MAX:
        raise InputError(f"{where}: sweep.values must be a list of 1 to {CASES_MAX} values")
    parts = key.split(".")
    out = []
    for v in values:
        ov = {parts[0]: v} if len(parts) == 1 else {parts[0]: {parts[1]: v}}
        out.append((re.sub(r"[^A-Za-z0-9_.=+-]", "-", f"{parts[-1]}={v}")[:64], ov, v))
    return out


def load_cases(path: str | Path, overrides: dict | None = None) -> tuple[StudyCase, ...]:
    """The cases of a problem file (module docstring), each a validated ComposedProblem."""
    from vsaopt.config.problem import read_toml

    p = Path(path)
    raw = overlay(read_toml(p), overrides or {})
    cases = _case_overlays(raw.pop("case", None), str(p))
    sweep = raw.pop("sweep", None)
    sweeps = _sweep_overlays(sweep, str(p))
    for key in _dotted(overrides or {}):  # a --set that every case or the sweep sets again
        if all(key in _dotted(ov) for _, ov in cases) or all(
            key in _dotted(ov) for _, ov, _ in sweeps
        ):
            raise InputError(
                f"{p}: --set {key} has no effect: the study's [[case]] tables or [sweep] set it"
            )
    if len(cases) * len(sweeps) > CASES_MAX:
        raise InputError(f"{p}: at most {CASES_MAX} cases (cases x sweep values)")
    held = _held(p, raw, cases, sweeps)
    out = []
    for cname, cov in cases:
        for sname, sov, value in sweeps:
            name = "_".join(n for n in (cname, sname) if n)
            case_raw = overlay(overlay(raw, cov), sov)
            where = f"{p}: case {name}" if name else str(p)
            if held is not None:  # calibrated once on the file's problem, held here
                key, record = held
                scale = _scale(cov, where)  # a case may hold a multiple of it (sensitivity)
                case_raw = {k: v for k, v in case_raw.items() if k != "calibrate"}
                case_raw = with_key(case_raw, key, record["value"] * scale)
                rec = record if scale == 1.0 else record | {"scale": scale}
                prob = replace(load_composed(p, raw=case_raw, where=where), calibration=rec)
            elif "calibrate" in case_raw:  # a key calibrated on a target (vsaopt.compose.calibrate)
                prob, record = calibrated(
                    p, case_raw, where, lambda r, w=where: load_composed(p, raw=r, where=w)
                )
                prob = replace(prob, calibration=record)
            else:
                prob = load_composed(p, raw=case_raw, where=where)
            swept = (sweep["key"], value) if sweep is not None else None
            out.append(StudyCase(name, prob, cname, swept))
    from vsaopt.compose.figures import check_cases

    check_cases(out, str(p))
    if isinstance(sweep, dict) and "report" in sweep:
        from vsaopt.compose.sweep_report import check

        groups = {c.group: c.problem.designs for c in out}
        spec = check(sweep["report"], sweep["key"], cases, groups.__getitem__, str(p))
        out = [replace(c, report=spec) for c in out]
    return tuple(out)


def _scale(cov: dict, where: str) -> float:
    """A case's ``calibrate.scale``: the held calibrated value times this in the case (a
    sensitivity to the calibrated key); 1 without one."""
    cal = cov.get("calibrate")
    if cal is None:
        return 1.0
    v = cal.get("scale") if isinstance(cal, dict) and set(cal) == {"scale"} else None
    if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v <= 100:
        raise InputError(
            f"{where}: a case's [calibrate] takes only scale = a number > 0 and <= 100 (the "
            "held value times it)"
        )
    return float(v)


def _held(p: Path, raw: dict, cases: list, sweeps: list) -> tuple[str, dict] | None:
    """(key, record) of a calibration made once on the file's problem and held in every case
    (vsaopt.compose.calibrate ``hold``); None without one. A case or the sweep setting the
    key is refused (it would take no effect)."""
    from vsaopt.compose.calibrate import holds

    if not holds(raw):
        for name, ov in cases:
            if isinstance(ov.get("calibrate"), dict) and "scale" in ov["calibrate"]:
                raise InputError(
                    f"{p}: case {name}: calibrate.scale has no effect without [calibrate] "
                    "hold = true (it multiplies the held value)"
                )
        return None
    key = raw["calibrate"].get("key")
    setters = [f"case {n}" for n, ov in cases if key in _dotted(ov)]
    setters += ["[sweep]" for _, ov, _ in sweeps[:1] if key in _dotted(ov)]
    if setters:
        raise InputError(
            f"{p}: {setters[0]}: {key} has no effect: [calibrate] with hold = true sets it in "
            "every case"
        )
    on = raw["calibrate"].get("case")
    base = raw
    if on is not None:  # calibrated on that case's settings (without the sweep's)
        named = dict(cases)
        if on not in named:
            raise InputError(f"{p}: calibrate.case {on!r} is not a case of the file")
        base = overlay(raw, named[on])
    where = f"{p}: case {on}" if on else str(p)
    prob, record = calibrated(p, base, where, lambda r: load_composed(p, raw=r, where=where))
    return key, record


def _dotted(ov: dict, prefix: str = "") -> set[str]:
    """The keys an overlay sets, as table.key paths."""
    out: set[str] = set()
    for k, v in ov.items():
        if isinstance(v, dict):
            out |= _dotted(v, f"{prefix}{k}.")
        else:
            out.add(f"{prefix}{k}")
    return out
