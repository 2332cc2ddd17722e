"""The composed problem's documents: one JSON, a table by design, histories, a summary, a figure.

Generic over the composition: the table's columns are the decided values and the re-evaluated
metrics every design has; validity (limits with their margins, constraint terms, active bounds,
a design that degenerates to another) is stated on the terminal and in every file, never only
inside the JSON. Only this module (and vsaopt.compose.cli, which calls it) writes.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from vsaopt.core.jsonable import clean, rounded

#: the table's columns, in order (present where the design has them)
COLUMNS = (
    "case",
    "design",
    "status",
    "motor",
    "stiffness_Nm_per_rad",
    "stiffness_phases_Nm_per_rad",
    "stiffness_range_Nm_per_rad",
    "rest_angle_rad",
    "gear_ratio",
    "objective",
    "energy_J",
    "copper_loss_J",
    "rms_current_A",
    "peak_output_torque_Nm",
    "peak_drive_power_W",
    "max_spring_deflection_rad",
    "valid",
)


def _verb(limit: str) -> str:
    """How a value misses its limit: a spring's least compression is below where it pushes."""
    return "is below" if limit == "spring_pushing_m" else "exceeds"


def notes(problem, res) -> list[str]:
    """One line per validity fact of a design (module docstring)."""
    if res.infeasible:
        out = [f"{res.design}: INFEASIBLE under its limits: {res.status}"]
        for v in res.metrics["violations"]:
            lim = res.metrics["limits"].get(v)
            if lim:
                out.append(
                    f"{res.design}:   at the closest point found, {v} {lim['value']:.4g} "
                    f"{_verb(v)} the limit {lim['limit']:.4g}"
                )
        return out
    if not res.success:
        return [f"{res.design}: FAILED ({res.status}): no start converged; no result"]
    out = []
    m = res.metrics
    for v in m["violations"]:
        lim = m["limits"].get(v)
        if lim:
            out.append(
                f"{res.design}: INVALID: {v} {lim['value']:.4g} {_verb(v)} the limit "
                f"{lim['limit']:.4g} (margin {100 * lim['margin']:.2f} %)"
            )
        else:
            out.append(f"{res.design}: INVALID: constraint {v} not held")
    rest = res.metrics.get("drive_speed_at_ends_rad_per_s")
    if rest is not None and max(rest) > 1e-3 and res.metrics.get("joint_at_rest_at_ends"):
        out.append(
            f"{res.design}: the drive is not at rest at the ends although the joint is (its "
            f"motor turns at {max(rest):.4g} rad/s there: the motion's jerk at its ends needs a "
            "moving drive)"
        )
    for b in res.active:
        out.append(f"{res.design}: {b} (the optimum may lie beyond it)")
    for name in ("spring_pushing_m", "spring_range_m"):  # a spring at its range's edge
        lim = m["limits"].get(name)
        if lim and -1e-3 <= lim["margin"] < 1e-4:  # within MARGIN_TOL: held, at the edge
            out.append(
                f"{res.design}: a spring at the edge of its range ({name} {lim['value']:.4g} m, "
                f"the limit {lim['limit']:.4g} m): the optimum rests on the spring law's range"
            )
    sz = m.get("spring_sizing")
    if sz and sz["realizable"]:
        out.append(
            f"{res.design}: its spring as a device: two music-wire springs, wire "
            f"{sz['wire_diameter_mm']:.3g} mm, coil {sz['mean_diameter_mm']:.3g} mm, "
            f"{sz['active_coils']:.3g} coils, on a {sz['pulley_radius_mm']:.3g} mm pulley, "
            f"{sz['mass_kg']:.3g} kg (the lightest of vsaopt.compose.spring_sizing's grid"
            + (f"; at its edge: {', '.join(sz['at_grid_edge'])}" if sz["at_grid_edge"] else "")
            + ")"
        )
    elif sz:
        out.append(
            f"{res.design}: its ideal spring ({res.params['k']:.4g} Nm/rad over "
            f"+-{m['max_spring_deflection_rad']:.3g} rad) is NOT realizable as {sz['premise']}: "
            "what it saves needs an impossible device"
        )
    rs = res.resim or {}
    if "failed" in rs:
        out.append(f"{res.design}: re-simulation FAILED: {rs['failed']}")
    if res.smoothing_residual > 1e-3 and res.decided:  # nothing decided: no smoothed NLP
        out.append(
            f"{res.design}: the smoothed signs' value differs from the exact by "
            f"{100 * res.smoothing_residual:.3f} %"
        )
    cv = res.convex or {}
    if cv.get("applies") and abs(cv["nlp_gap"]) > 1e-3:
        out.append(
            f"{res.design}: the NLP's optimum is {100 * cv['nlp_gap']:.3f} % from the convex "
            "global optimum"
        )
    return out


def row(res) -> dict:
    """The table row of a design."""
    r = {
        "design": res.design,
        "status": "ok" if res.success else "infeasible" if res.infeasible else "failed",
    }
    if res.motor:
        r["motor"] = res.motor
    if res.success:
        r |= res.decided
        m = res.metrics
        for k in COLUMNS[5:]:
            if k in m:
                r[k] = m[k]
    return r


def document(problem, results, curves) -> dict:
    """The JSON document of a composed run."""
    task = problem.task
    train = problem.device.train
    doc = {
        "problem": problem.name,
        "description": problem.description,
        **({"calibration": problem.calibration} if problem.calibration else {}),
        "task": problem.task.describe()
        | {
            "inertia_kg_m2": task.body.inertia_kg_m2,
            "gravity_moment_Nm": task.body.gravity_moment_Nm,
            "damping_Nm_s_per_rad": task.body.damping_Nm_s_per_rad,
        },
        "device": {
            "motor": problem.device.motor,
            "regen_efficiency": problem.device.regen_efficiency if train else None,
            "limits": problem.device.limits if train else None,
            "train": None
            if train is None
            else {
                "motor": train.motor.name,
                "gearhead": train.gearhead.name,
                "count": train.count,
                "ratio_range": list(train.gearhead.ratio_range),
                "efficiency": train.gearhead.efficiency,
                "source": train.motor.source + " | " + train.gearhead.source,
            },
        },
        **(
            {"spring_count": problem.device.spring_count}
            if any(d in ("antagonistic", "serial") for d in problem.designs)
            else {}
        ),
        "objective": [vars(t) | {"label": t.label} for t in problem.terms],
        "decisions": {  # the phases' keys only where the stiffness is in phases, the motion
            k: v  # only where it is decided
            for k, v in vars(problem.decisions).items()
            if (k != "motion" or v)
            and (
                v is not None
                or k
                not in (
                    "stiffness_phases_Nm_per_rad",
                    "stiffness_steps_s",
                    "stiffness_rate_max_Nm_per_rad_s",
                    "stiffness_knots_s",
                )
            )
        },
        "mesh": vars(problem.mesh),
        "designs": {},
    }
    for res in results:
        d = {
            "success": res.success,
            "status": res.status,
            "decided": res.decided,
            "parameters": res.params,
            "objective_nlp": res.objective_nlp,
            "smoothing_residual": res.smoothing_residual,
            "active_bounds": res.active,
            "starts": [{k: v for k, v in s.items() if k != "values"} for s in res.starts],
            "metrics": res.metrics,
            "convex": res.convex,
            "resimulation": res.resim,
            "notes": notes(problem, res),
            "infeasible": res.infeasible,
            "motor": res.motor,
            "candidates": res.candidates,
            "motion_coefficients": list(res.motion),
            "valid": bool(res.success and res.metrics["valid"]),
        }
        doc["designs"][res.design] = d
    ok = [r for r in results if r.success]
    doc["best"] = {
        "objective": min(ok, key=lambda r: r.metrics["objective"]).design if ok else None,
        "objective_valid_only": (
            min([r for r in ok if r.metrics["valid"]], key=lambda r: r.metrics["objective"]).design
            if any(r.metrics["valid"] for r in ok)
            else None
        ),
    }
    doc["stiffness_curves"] = curves
    return rounded(clean(doc))


def columns(rows: list[dict]) -> list[str]:
    """The table's columns present in rows: COLUMNS' order, each drive's gear ratio and capstan
    (a design of several drives) before the objective."""
    per_drive = sorted(
        {k for r in rows for k in r if k.startswith(("gear_ratio_", "capstan_radius_"))}
    )
    cols = [c for c in COLUMNS if any(c in r for r in rows)]
    at = cols.index("objective") if "objective" in cols else len(cols)
    return cols[:at] + per_drive + cols[at:]


def table_text(rows: list[dict], sep: str = " | ") -> str:
    """A plain text table of rows (4 significant figures)."""
    cols = columns(rows)

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        if isinstance(v, list):
            return " ".join(cell(x) for x in v)
        return "" if v is None else str(v)

    body = [[cell(r.get(c)) for c in cols] for r in rows]
    widths = [max(len(c), *(len(b[i]) for b in body)) for i, c in enumerate(cols)]
    lines = [sep.join(c.ljust(widths[i]) for i, c in enumerate(cols))]
    lines.append(sep.join("-" * w for w in widths))
    lines += [sep.join(b[i].ljust(widths[i]) for i in range(len(cols))) for b in body]
    return "\n".join(lines) + "\n"


def csv_text(rows: list[dict]) -> str:
    cols = columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([f"{r[c]:.10g}" if isinstance(r.get(c), float) else r.get(c, "") for c in cols])
    return buf.getvalue()


def histories_csv(h: dict) -> str:
    keys = list(h)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(keys)
    for i in range(len(h["t_s"])):
        w.writerow([f"{float(h[k][i]):.10g}" for k in keys])
    return buf.getvalue()


def calibration_line(cal: dict) -> str:
    """The sentence that states a calibrated key (vsaopt.compose.calibrate)."""
    return (
        f"Calibrated: {cal['key']} = {cal['value']:.10g}, so that {cal['design']}'s "
        f"{cal.get('metric', 'objective')} is {cal['target']:g}"
        + (f" in case {cal['case']}" if cal.get("case") else "")
        + (" (held in every case)" if cal.get("held") else "")
        + (f"; this case holds {cal['scale']:g} x it" if "scale" in cal else "")
        + f" ({cal['achieved']:.10g} achieved; {cal['evaluations']} "
        "evaluations, vsaopt.compose.calibrate); the other designs' values at it are predictions."
    )


def summary_md(problem, doc: dict, rows: list[dict]) -> str:
    lines = [f"# {problem.name}", "", problem.description or "", ""]
    lines += ["Written by `vsaopt solve` (vsaopt.compose); every number below is computed.", ""]
    if problem.calibration:
        lines += [calibration_line(problem.calibration), ""]
    lines += ["```", table_text(rows).rstrip(), "```", ""]
    lines += ["Validity and checks:", ""]
    for name, d in doc["designs"].items():
        for n in d["notes"]:
            lines.append(f"- {n}")
        rs = d["resimulation"] or {}
        if "energy_error" in rs:
            err = {k: rs[k] for k in ("angle_error", "speed_error", "torque_error") if k in rs}
            errs = ", ".join(f"{k} {v:.2g}" for k, v in err.items())
            lines.append(
                f"- {name}: re-simulated ({rs['integrated']}): {errs}, "
                f"energy error {rs['energy_error']:.2g}"
            )
        exact = [x["objective_exact"] for x in d["starts"] if x["success"]]
        if len(exact) > 1:
            spread = (max(exact) - min(exact)) / max(abs(min(exact)), 1e-12)
            lines.append(
                f"- {name}: {len(exact)} of {len(d['starts'])} starts converged; their "
                f"exact objectives spread by {spread:.2g} (relative)"
            )
        cv = d["convex"] or {}
        if cv.get("applies"):
            lines.append(
                f"- {name}: convex global optimum {cv['objective']:.6g} at "
                f"{cv['stiffness_Nm_per_rad']:.6g} Nm/rad; NLP gap {cv['nlp_gap']:.2g}"
            )
        elif cv:
            lines.append(f"- {name}: no convex check ({cv.get('why_not')})")
            if "lower_bound" in cv:
                lines.append(
                    f"- {name}: its full-regeneration convex optimum, "
                    f"{cv['lower_bound']:.6g} at {cv['lower_bound_stiffness_Nm_per_rad']:.6g} "
                    "Nm/rad, bounds the objective from below"
                )
    b = doc["best"]
    lines += [
        "",
        f"Lowest objective: {b['objective']}; among valid designs: {b['objective_valid_only']}.",
        "",
    ]
    return "\n".join(lines)


def figure(problem, doc: dict, out: Path) -> list[str]:
    """Objective against stiffness per design with a spring, its optimum marked."""
    from vsaopt.reports.common import new_figure, save_figure

    curves = {k: v for k, v in doc["stiffness_curves"].items() if v}
    if not curves:
        return []
    fig, ax = new_figure()
    for name, c in curves.items():
        (line,) = ax.plot(c["stiffness_Nm_per_rad"], c["objective"], label=name)
        d = doc["designs"][name]
        ax.plot(
            [d["decided"].get("stiffness_Nm_per_rad", d["parameters"].get("k"))],
            [d["metrics"]["objective"]],
            "o",
            color=line.get_color(),
        )
    for name, d in doc["designs"].items():
        if name not in curves and d["success"]:
            ax.axhline(d["metrics"]["objective"], ls="--", lw=0.8, label=f"{name} (no spring)")
    ax.set_xscale("log")
    ax.set_xlabel("stiffness [Nm/rad]")
    ax.set_ylabel("objective")
    ax.legend(fontsize=7)
    return save_figure(fig, out, "objective_vs_stiffness")


def profile_figure(histories: dict, out: Path) -> list[str]:
    """The stiffness k(t) of each design whose stiffness changes along the task (in phases or a
    free profile), from its histories."""
    from vsaopt.reports.common import new_figure, save_figure

    varying = {
        d: h
        for d, h in histories.items()
        if "stiffness_Nm_per_rad" in h
        and np.ptp(h["stiffness_Nm_per_rad"]) > 1e-6 * np.max(h["stiffness_Nm_per_rad"])
    }
    if not varying:
        return []
    fig, ax = new_figure()
    for name, h in varying.items():
        ax.plot(h["t_s"], h["stiffness_Nm_per_rad"], label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("stiffness [Nm/rad]")
    ax.legend(fontsize=7)
    return save_figure(fig, out, "stiffness_profile")


def write(
    problem, results, curves, histories: dict, out_tmp: Path, figures: bool, drawn=None
) -> dict:
    """Write every file into the (temporary) directory out_tmp; returns the document.
    ``drawn``: the [[figure]]s of this case (vsaopt.compose.figures.for_case; default all)."""
    drawn = problem.figures if drawn is None else drawn
    doc = document(problem, results, curves)
    rows = [row(r) for r in results]
    files = {
        "result.json": json.dumps(doc, indent=2) + "\n",
        "designs.csv": csv_text(rows),
        "summary.md": summary_md(problem, doc, rows),
    }
    for name, h in histories.items() if problem.write_histories else ():
        files[f"histories_{name}.csv"] = histories_csv(h)
    if histories:  # every [[figure]]'s columns exist (refused before a file is written)
        from vsaopt.compose import figures as by_quantity

        for spec in drawn:
            by_quantity.columns(spec, histories)
    for fn, text in files.items():
        (out_tmp / fn).write_text(text)
    if figures:
        figure(problem, doc, out_tmp)
        profile_figure(histories, out_tmp)
        events = getattr(problem.task, "events", None)
        for spec in drawn if histories else ():
            by_quantity.draw(spec, histories, out_tmp, events)
    return doc


def study_rows(cases, results: list[list]) -> list[dict]:
    """Every case's table rows, each with its case's name first."""
    return [{"case": c.name} | row(r) for c, res in zip(cases, results, strict=True) for r in res]


def study_notes(cases, results: list[list]) -> list[str]:
    """Every case's validity lines, each with its case's name first."""
    return [
        f"[{c.name}] {line}"
        for c, res in zip(cases, results, strict=True)
        for r in res
        for line in notes(c.problem, r)
    ]


def study_files(cases, results: list[list], docs: dict, out_tmp: Path) -> dict:
    """The top of a study's directory: study.json (every case's document), cases.csv and
    summary.md (one table, a case column; each case's validity). Returns the document."""
    first = cases[0].problem
    doc = {
        "problem": first.name,
        "description": first.description,
        "cases": docs,
        "best_per_case": {c: d["best"] for c, d in docs.items()},
    }
    rows = study_rows(cases, results)
    lines = [f"# {first.name}", "", first.description or "", ""]
    lines += [
        "Written by `vsaopt solve` (vsaopt.compose, a study of cases); every number below "
        "is computed. Each case's files are in its directory.",
        "",
    ]
    lines += [
        f"[{c.name}] {calibration_line(c.problem.calibration)}"
        for c in cases
        if c.problem.calibration
    ]
    lines += ["```", table_text(rows).rstrip(), "```", "", "Validity and checks:", ""]
    lines += [f"- {n}" for n in study_notes(cases, results)]
    for c, d in docs.items():
        b = d["best"]
        lines.append(
            f"- [{c}] lowest objective: {b['objective']}; among valid designs: "
            f"{b['objective_valid_only']}"
        )
    (out_tmp / "study.json").write_text(json.dumps(clean(doc), indent=2) + "\n")
    (out_tmp / "cases.csv").write_text(csv_text(rows))
    (out_tmp / "summary.md").write_text("\n".join(lines) + "\n")
    return doc


__all__ = ["write", "row", "notes", "table_text", "study_files", "study_rows", "study_notes"]
