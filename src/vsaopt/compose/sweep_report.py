"""A composed study's sweep as curves: one row per swept value, a figure and a finding.

A ``[sweep]`` (vsaopt.compose.cases) may carry a ``report`` table naming the curves::

    [sweep]
    key = "task.release_speed_rad_per_s"
    values = [10.0, 12.0, 14.0]
    report.title = "Baseline energy vs release speed"
    report.y = ["antagonistic.net_drive_work_J", "serial.net_drive_work_J"]
    report.ratio = ["antagonistic.net_drive_work_J", "serial.net_drive_work_J"]
    report.histories = false   # each value's directory without its histories and figures

A curve is ``design.metric`` (``case.design.metric`` in a study of ``[[case]]`` tables): a
scalar of the design's exact re-evaluation (vsaopt.compose.evaluate.metrics; ``METRICS``) at
each swept value. The study then writes ``sweep.csv`` / ``sweep.md`` (one row per value, every
such scalar of every design), ``sweep.png`` / ``.pdf`` and ``finding.md``, whose sentences are
computed from the numbers (vsaopt.reports.sweep: ranges, slopes, a constant difference, the
ratio's excess), with each design's validity over the values (the limits it breaks). Where a
design's NLP failed its curve has no value (its status column says why).
"""

from __future__ import annotations

import math
from pathlib import Path

from vsaopt.compose.evaluate import SCALARS as METRICS
from vsaopt.core.errors import InputError
from vsaopt.core.text import known_keys

REPORT_KEYS = ("title", "y", "ratio", "yscale", "histories")


def check(spec, key: str, cases: list[tuple[str, dict]], designs, where: str) -> dict:
    """The validated ``[sweep] report`` table of a sweep over ``key`` (``designs(case)``: the
    designs a case solves); one line naming the bad entry otherwise."""
    known_keys(spec, REPORT_KEYS, "sweep.report", where)
    y = spec.get("y")
    if not (isinstance(y, list) and 1 <= len(y) <= 12 and all(isinstance(v, str) for v in y)):
        raise InputError(f'{where}: sweep.report.y must be a list of 1 to 12 "design.metric"')
    ratio = spec.get("ratio")
    if ratio is not None and not (
        isinstance(ratio, list) and len(ratio) == 2 and all(isinstance(v, str) for v in ratio)
    ):
        raise InputError(f"{where}: sweep.report.ratio must be [numerator, denominator]")
    named = [n for n, _ in cases if n]
    for col in [*y, *(ratio or [])]:
        parts = col.split(".") if named else ["", *col.split(".")]
        form = '"case.design.metric"' if named else '"design.metric"'
        if len(parts) != 3 or (named and parts[0] not in named):
            raise InputError(
                f"{where}: sweep.report column {col!r} must be {form}"
                + (f" with a case of {named}" if named else "")
            )
        case, design, metric = parts
        if design not in designs(case):
            raise InputError(
                f"{where}: sweep.report column {col!r}: {design!r} is not a design solved "
                f"({', '.join(designs(case))})"
            )
        if metric not in METRICS:
            raise InputError(
                f"{where}: sweep.report column {col!r}: metric {metric!r} is not one of "
                f"{', '.join(METRICS)}"
            )
    if spec.get("yscale", "linear") not in ("linear", "log"):
        raise InputError(f'{where}: sweep.report.yscale must be "linear" or "log"')
    if not isinstance(spec.get("histories", True), bool):
        raise InputError(f"{where}: sweep.report.histories must be true or false")
    title = spec.get("title", "")
    if not isinstance(title, str) or len(title) > 200 or "\n" in title:
        raise InputError(f"{where}: sweep.report.title must be a one-line text (<= 200 chars)")
    return {"x": key, "y": list(y), **({"ratio": list(ratio)} if ratio else {})} | {
        k: spec[k] for k in ("title", "yscale", "histories") if k in spec
    }


def rows(cases, results: list[list]) -> list[dict]:
    """One row per swept value: the value, its status (ok when some NLP at it succeeded: a
    curve of a failed one has no value there), each [case.]design.status, and every METRICS
    scalar of every successful design, as [case.]design.metric columns."""
    key = cases[0].swept[0]
    by_value: dict = {}
    for c, res in zip(cases, results, strict=True):
        row = by_value.setdefault(repr(c.swept[1]), {key: c.swept[1], "status": "failed"})
        prefix = f"{c.group}." if c.group else ""
        for r in res:
            status = "ok" if r.success else "infeasible" if r.infeasible else "failed"
            row[f"{prefix}{r.design}.status"] = status  # as the cases' table says it
            if r.success:
                row["status"] = "ok"
                for m in METRICS:
                    v = r.metrics.get(m)
                    if isinstance(v, int | float) and not isinstance(v, bool):
                        row[f"{prefix}{r.design}.{m}"] = float(v)
    return list(by_value.values())


def held_line(cases) -> str:
    """The calibrated key held over the sweep, if any (vsaopt.compose.calibrate hold)."""
    cal = cases[0].problem.calibration
    if not cal or not cal.get("held"):
        return ""
    on = f" in case {cal['case']}" if cal.get("case") else ""
    return (
        f"- Held at every value: {cal['key']} = {cal['value']:.10g}, calibrated once so that "
        f"{cal['design']}'s {cal.get('metric', 'objective')} is {cal['target']:g}{on} "
        "(vsaopt.compose.calibrate).\n"
    )


def validity_lines(cases, results: list[list]) -> str:
    """Per [case.]design: at how many swept values it is valid, and the limits it breaks."""
    seen: dict[str, list] = {}
    for c, res in zip(cases, results, strict=True):
        for r in res:
            key = f"{c.group}.{r.design}" if c.group else r.design
            ok = r.success and bool(r.metrics.get("valid"))
            broken = list(r.metrics.get("violations", ())) if r.success else []
            seen.setdefault(key, []).append((ok, broken))
    out = []
    for key, marks in seen.items():
        names = sorted({n for _, b in marks for n in b})
        valid = sum(ok for ok, _ in marks)
        why = f" (broken: {', '.join(names)})" if names else ""
        not_device = (
            "; where invalid it is not a device (a saving there needs an impossible one)"
            if names
            else ""
        )
        out.append(f"- {key}: valid at {valid} of {len(marks)} values{why}{not_device}.\n")
    return "".join(out)


def write(cases, results: list[list], out_tmp: Path, *, figures: bool) -> None:
    """sweep.csv, sweep.md, finding.md and (with ``figures``) sweep.png/.pdf into out_tmp."""
    from vsaopt.reports.common import save_figure
    from vsaopt.reports.sweep import finding, plot
    from vsaopt.reports.tables import to_csv, to_markdown

    spec = cases[0].report
    table = rows(cases, results)
    ok = [r for r in table if r["status"] == "ok"]
    for col in spec["y"] + spec.get("ratio", []):
        if ok and not any(isinstance(r.get(col), float) and math.isfinite(r[col]) for r in ok):
            raise InputError(
                f"sweep.report column {col!r}: the design has no such metric in this problem "
                "(e.g. an electrical metric of ideal drives)"
            )
    title = spec.get("title") or f"Sweep of {spec['x']}"
    text = finding(table, spec) + held_line(cases) + validity_lines(cases, results)
    (out_tmp / "sweep.csv").write_text(to_csv(table))
    (out_tmp / "sweep.md").write_text(f"# {title}\n\n" + to_markdown(table))
    (out_tmp / "finding.md").write_text(f"# {title}\n\n{text}")
    if figures and len(ok) >= 1:
        save_figure(plot(table, spec), out_tmp, "sweep")
