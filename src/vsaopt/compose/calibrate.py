"""A calibrated setting: one numeric key chosen so that one design's objective hits a target.

A problem file (or one case of a study) may carry

    [calibrate]
    key = "task.release_speed_rad_per_s"   # the key calibrated (not set elsewhere)
    design = "serial"                       # whose objective is matched (nothing decided)
    target = 19.0                           # the value it must take
    bracket = [5.0, 60.0]                   # where the key is sought
    hold = true                             # optional: once, held in every case (below)
    case = "table-i"                        # optional, with hold: calibrated on this case
    metric = "net_drive_work_J"             # optional: the metric matched (default objective)

The key is found by Brent's method (scipy.optimize.brentq) on the design's objective, evaluated
exactly (vsaopt.compose.evaluate.metrics: numpy, exact signs, the mesh four times finer than the
NLP's) with the problem reloaded at each trial value, so every consequence of the key (a throw's
amplitude, its events) follows it. The number found is *calibrated*, and is written as such
beside the results with the target and the design it was matched on: the paper's Table III
calibrates the throw's release speed on the serial design's 19 J (docs/model.md), and the other
design's energy is then a prediction.

In a study (vsaopt.compose.cases) each case is calibrated on its own settings; with
``hold = true`` the key is calibrated once, on the file's problem without its cases' and sweep's
settings (or on the named ``case``'s), and that value is held in every case (a sweep over the
thrown ball at the release speed calibrated with the paper's ball): a case or sweep that sets the
key is then refused. ``metric`` matches another scalar of the design's exact evaluation
(vsaopt.compose.evaluate.SCALARS) than its objective: Table III's net energy while the study
minimises the positive work.
"""

from __future__ import annotations

import math

from vsaopt.core.errors import InputError

KEYS = ("key", "design", "target", "bracket")
OPTIONAL = ("hold", "case", "metric")
#: relative tolerance on the calibrated key
XTOL_REL = 1e-13


def with_key(raw: dict, key: str, value: float) -> dict:
    """raw with key (\"table.key\" or a top-level key) set to value."""
    parts = key.split(".")
    if len(parts) == 1:
        return raw | {key: value}
    table = dict(raw.get(parts[0], {}))
    table[parts[1]] = value
    return raw | {parts[0]: table}


def _has(raw: dict, key: str) -> bool:
    parts = key.split(".")
    if len(parts) == 1:
        return key in raw
    return isinstance(raw.get(parts[0]), dict) and parts[1] in raw[parts[0]]


def _spec(spec, where: str) -> tuple[str, str, float, tuple[float, float]]:
    if not isinstance(spec, dict) or not set(KEYS) <= set(spec) <= set(KEYS + OPTIONAL):
        raise InputError(
            f'{where}: [calibrate] takes key = "table.key", design = "name", target = a number '
            "and bracket = [low, high] (and optionally hold = true or false)"
        )
    if not isinstance(spec.get("hold", False), bool):
        raise InputError(f"{where}: calibrate.hold must be true or false")
    if "case" in spec and (spec.get("hold") is not True or not isinstance(spec["case"], str)):
        raise InputError(f"{where}: calibrate.case names a case of the file, with hold = true")
    from vsaopt.compose.evaluate import SCALARS

    if spec.get("metric", "objective") not in SCALARS:
        raise InputError(f"{where}: calibrate.metric must be one of {', '.join(SCALARS)}")
    key, design, target, bracket = (spec[k] for k in KEYS)
    if not isinstance(key, str) or len(key.split(".")) > 2:
        raise InputError(f'{where}: calibrate.key must be "table.key" or a top-level key')
    if not isinstance(design, str):
        raise InputError(f"{where}: calibrate.design must be a design's name")
    if isinstance(target, bool) or not isinstance(target, int | float) or not math.isfinite(target):
        raise InputError(f"{where}: calibrate.target must be a finite number")
    ok = (
        isinstance(bracket, list)
        and len(bracket) == 2
        and all(isinstance(b, int | float) and not isinstance(b, bool) for b in bracket)
        and bracket[0] < bracket[1]
    )
    if not ok:
        raise InputError(f"{where}: calibrate.bracket must be [low, high] with low < high")
    return key, design, float(target), (float(bracket[0]), float(bracket[1]))


def holds(raw: dict) -> bool:
    """Whether a file's [calibrate] is made once and held in every case (``hold = true``)."""
    spec = raw.get("calibrate")
    return isinstance(spec, dict) and spec.get("hold") is True


def calibrated(path, raw: dict, where: str, load) -> tuple[object, dict]:
    """The problem of ``raw`` (its [calibrate] removed) at the calibrated value of its key, and
    the record of the calibration; ``load(raw)`` loads a composed problem from a raw table."""
    from scipy.optimize import brentq

    from vsaopt.compose.designs import get_face
    from vsaopt.compose.evaluate import REFINE, metrics
    from vsaopt.compose.nlp import decided_variables, parameters

    key, design, target, (lo, hi) = _spec(raw.get("calibrate"), where)
    metric = raw["calibrate"].get("metric", "objective")
    base = {k: v for k, v in raw.items() if k != "calibrate"}
    if _has(base, key):
        raise InputError(f"{where}: {key} has no effect: [calibrate] sets it")
    for end in (lo, hi):  # the bracket's ends must be values the key takes
        try:
            probe = load(with_key(base, key, end))
        except InputError as exc:
            if key.split(".")[-1] not in str(exc):
                raise  # the problem's own error, whatever the key's value
            raise InputError(f"{where}: calibrate.bracket end {end:g}: {exc}") from None
    if design not in probe.designs:
        raise InputError(f"{where}: calibrate.design {design!r} is not among the designs")
    face = get_face(design)
    if decided_variables(probe, face):
        raise InputError(
            f"{where}: calibrate.design {design!r} has decisions: a calibration matches a "
            "design with nothing decided (its objective evaluated, not optimised)"
        )
    count = 0

    def objective(v: float) -> float:
        nonlocal count
        count += 1
        prob = load(with_key(base, key, v))
        m = metrics(prob, face, parameters(prob, face, {}), REFINE * prob.mesh.intervals)
        return m[metric] - target

    f_lo, f_hi = objective(lo), objective(hi)
    if f_lo * f_hi > 0:
        raise InputError(
            f"{where}: calibrate.bracket: {design}'s {metric} does not cross {target:g} within "
            f"[{lo:g}, {hi:g}] ({f_lo + target:.6g} and {f_hi + target:.6g} there)"
        )
    value = float(brentq(objective, lo, hi, xtol=XTOL_REL * max(abs(lo), abs(hi)), rtol=1e-15))
    prob = load(with_key(base, key, value))
    record = {
        "key": key,
        "value": value,
        "design": design,
        "target": target,
        "achieved": objective(value) + target,
        "bracket": [lo, hi],
        "evaluations": count,
        "how": f"Brent's method on the design's {metric}, evaluated exactly (nothing decided)",
        "held": bool(raw["calibrate"].get("hold", False)),
        "metric": metric,
        **({"case": raw["calibrate"]["case"]} if "case" in raw["calibrate"] else {}),
    }
    return prob, record
