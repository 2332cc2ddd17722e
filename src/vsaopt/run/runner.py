"""Solve a loaded problem: dispatch on its kind into a result object (vsaopt.results);
vsaopt.reports writes it."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vsaopt.config.build import actuator_losses, baseline_spec, model_variants, stiffness_spec
from vsaopt.config.problem import Problem
from vsaopt.core import progress
from vsaopt.core.errors import InputError, SolverFailed
from vsaopt.core.fields import to_toml
from vsaopt.physics.designs import get_design
from vsaopt.physics.stiffness import ramped
from vsaopt.results import FreeThrowRun, OptimalRun, RealizableRun, Run
from vsaopt.run.baseline_run import FIGURES_AHEAD, confirm_by_ocp, solve_baseline

__all__ = ["FIGURES_AHEAD", "confirm_by_ocp", "run_problem", "solve_baseline", "solve_problem"]


@dataclass(frozen=True)
class WarmVector:
    """A finished NLP's primal and dual solution: plain arrays, safe to send to a worker."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray


def solve_optimal(problem: Problem, *, studies: bool, warm_start) -> OptimalRun:
    """Optimal stiffness per design x objective (trajectory imposed), vs the Table I baseline;
    with ``studies`` (and the problem's ``ocp.studies``) the baseline-OCP agreement and mesh
    convergence too. ``warm`` of the run: {"design/drive/objective": WarmVector}.
    """
    from vsaopt.studies.baseline import run_baseline
    from vsaopt.studies.ocp_checks import baseline_agreement, convergence_study
    from vsaopt.studies.optimal import run_one

    s = problem.settings
    ocp = s.ocp
    base = run_baseline(baseline_spec(s))
    losses = actuator_losses(s)
    profile = ramped(base.profile, s.stiffness.ramp_time)
    stiff = stiffness_spec(s, profile)
    results, warm_out = [], {}
    cases = [
        (design, model, objective)
        for design in s.designs
        for model in model_variants(base.spec.model, design, s)
        for objective in ocp.objectives
    ]
    progress.begin(len(cases), "optimal stiffness ")
    for design, model, objective in cases:
        key = f"{design}/{model.serial_drive}/{objective}"
        res = run_one(
            design,
            objective,
            base.trajectory,
            profile,
            model,
            n=ocp.intervals,
            transcription=ocp.transcription,
            stiffness=stiff,
            losses=losses,
            ipopt_options=ocp.ipopt_options(),
            warm_start=(warm_start or {}).get(key),
            starts=ocp.starts,
        )
        if not res.success:
            raise SolverFailed(
                f"{key}: Ipopt returned {res.status} after {res.iterations} iterations"
            )
        results.append(res)
        o = res.optimal
        warm_out[key] = WarmVector(o.x, o.lam_x, o.lam_g)
        progress.step(key)
    meta = {
        "problem": problem.name,
        "tuning_work_convention": base.spec.model.tuning_work_convention,
        "release_speed_rad_per_s": base.release_speed,
        "calibrated": base.calibrated,
        "transcription": ocp.transcription,
        "intervals": ocp.intervals,
        "stiffness_bounds_Nm_per_rad": [stiff.k_min, stiff.k_max],
        "stiffness_rate_max_Nm_per_rad_s": stiff.rate_max,
        "stiffness_start_Nm_per_rad": stiff.k_start,
        "stiffness_ramp_time_s": s.stiffness.ramp_time,
        "losses": to_toml(s.losses),
        "ipopt": ocp.ipopt_options(),
    }
    agree = conv = None
    if ocp.studies and studies:
        agree = []
        for design in s.designs:
            for model in model_variants(base.spec.model, design, s):
                agree += baseline_agreement(base.trajectory, base.profile, model, designs=(design,))
        conv = convergence_study(base.trajectory, base.profile, base.spec.model)
    return OptimalRun(
        problem.name,
        tuple(results),
        profile,
        meta,
        base.spec.model.law.max_compression,
        tuple(agree) if agree is not None else None,
        tuple(conv) if conv is not None else None,
        warm_out,
    )


def solve_free(problem: Problem) -> FreeThrowRun:
    """Motion and stiffness optimised together (the free throw), against the tracked optimum."""
    from vsaopt.studies.baseline import run_baseline
    from vsaopt.studies.free_throw import motion_spec, run_free_throw

    s = problem.settings
    ocp = s.ocp
    base = run_baseline(baseline_spec(s))
    results = []
    progress.begin(len(ocp.objectives), "free throw ")
    for objective in ocp.objectives:
        res = run_free_throw(
            base.trajectory,
            base.profile,
            base.spec.model,
            designs=s.designs,
            objective=objective,
            n=ocp.intervals,
            transcription=ocp.transcription,
            stiffness=stiffness_spec(s, base.profile),
            ipopt_options=ocp.ipopt_options(),
            starts=ocp.starts,
        )
        for r in res:
            if not r.success:
                raise SolverFailed(
                    f"free throw {r.design}/{objective}: Ipopt returned "
                    f"{r.status} after {r.iterations} iterations"
                )
        results += res
        progress.step(f"{'+'.join(s.designs)}/{objective}")
    mo = motion_spec(base.trajectory)
    meta = {
        "problem": problem.name,
        "release_speed_rad_per_s": base.release_speed,
        "intervals": ocp.intervals,
        "transcription": ocp.transcription,
        "motion_bounds": dataclasses.asdict(mo),
    }
    mesh = None
    if ocp.studies:  # the free throw on half and twice the mesh too
        from vsaopt.studies.free_throw import mesh_study

        n = ocp.intervals
        mesh = []
        for objective in ocp.objectives:
            known = {(r.design, n): r.solved for r in results if r.objective == objective}
            mesh += mesh_study(
                base.trajectory,
                base.profile,
                base.spec.model,
                designs=s.designs,
                objective=objective,
                ns=(n // 2, n, 2 * n),
                transcription=ocp.transcription,
                stiffness=stiffness_spec(s, base.profile),
                ipopt_options=ocp.ipopt_options(),
                known=known,
            )
    return FreeThrowRun(problem.name, tuple(results), meta, tuple(mesh) if mesh else None)


def solve_realizable(problem: Problem) -> RealizableRun:
    """Both designs on sized springs (vsaopt.studies.realizable): the lightest realizable spring
    bank and pulley per design for the Table I throw, then per objective the baseline and
    the optimal stiffness with the springs' limits as path constraints, re-evaluated."""
    from vsaopt.config.build import sizing_settings
    from vsaopt.studies.baseline import run_baseline
    from vsaopt.studies.realizable import (
        REEVALUATION_TOL,
        SizedDesign,
        sized_baseline,
        sized_design,
        solve_sized,
    )
    from vsaopt.studies.sizing import size_design

    s = problem.settings
    ocp = s.ocp
    base = run_baseline(baseline_spec(s))
    profile = base.profile
    stiff = stiffness_spec(s, profile)
    search = sizing_settings(s)
    sized, results, single = {}, [], {}
    progress.begin(len(s.designs), "realizable designs ")
    for design in s.designs:
        sd = sized_design(design, base, search, margin=s.sizing.limit_margin)
        sized[design] = sd
        progress.step(f"{design}: springs sized")
        if isinstance(sd, SizedDesign) and sd.spring.count > 1:
            # the same search with one spring per side: does a bank need to be a bank?
            one = size_design(design, dataclasses.replace(search, parallel_counts=(1,)), base)
            single[design] = {"found": one[0].found, "binding": one[0].binding}
        if not isinstance(sd, SizedDesign):  # reported by the document's "unsized"
            continue
        for model in model_variants(sd.model, design, s):
            sdv = dataclasses.replace(sd, model=model)
            table_i = sized_baseline(
                sdv, base.trajectory, profile, grid_points=s.evaluation.grid_points
            )
            for objective in ocp.objectives:
                res = solve_sized(
                    sdv,
                    objective,
                    base.trajectory,
                    profile,
                    stiff,
                    table_i,
                    n=ocp.intervals,
                    transcription=ocp.transcription,
                    ipopt_options=ocp.ipopt_options(),
                    starts=ocp.starts,
                )
                if not res.success:
                    raise SolverFailed(
                        f"{design}/{model.serial_drive}/{objective} on sized springs: Ipopt "
                        f"returned {res.status} after {res.iterations} iterations"
                    )
                results.append(res)
    meta = {
        "problem": problem.name,
        "release_speed_rad_per_s": base.release_speed,
        "calibrated": base.calibrated,
        "tuning_work_convention": base.spec.model.tuning_work_convention,
        "window_end": base.spec.throw.window_end,
        "transcription": ocp.transcription,
        "intervals": ocp.intervals,
        "stiffness_bounds_Nm_per_rad": [stiff.k_min, stiff.k_max],
        "stiffness_start_Nm_per_rad": stiff.k_start,
        "reevaluation_tolerance_rel": REEVALUATION_TOL,
    }
    motors_doc = motors = None
    if s.motors.motor != "none":
        motors_doc, motors = _motor_study(s, sized, results, base, profile, stiff)
    return RealizableRun(
        problem.name,
        sized,
        tuple(results),
        profile,
        base.trajectory,
        meta,
        to_toml(s.sizing),
        single,
        tuple(ocp.objectives),
        motors_doc,
        motors,
    )


def _motor_study(s, sized: dict, results: list, base, profile, stiff) -> tuple:
    """vsaopt.studies.motor_study on the sized designs (the serial one in its output form), each
    referred to its positive optimum, its solves on ``progress.WORKERS`` processes."""
    from vsaopt.studies.motor_study import run_motor_study
    from vsaopt.studies.realizable import SizedDesign

    designs, refs = {}, {}
    for design, sd in sized.items():
        if not isinstance(sd, SizedDesign):
            continue
        for model in model_variants(sd.model, design, s):
            if get_design(design).has_drive_forms and model.serial_drive != "output":
                continue
            designs[design] = dataclasses.replace(sd, model=model)
        ref = [
            r
            for r in results
            if r.design == design and r.objective == "positive" and r.serial_drive != "input"
        ]
        if ref:
            refs[design] = ref[0]
    return run_motor_study(
        designs, refs, base.trajectory, profile, stiff, s, workers=progress.WORKERS.get()
    )


def solve_device(problem: Problem) -> Run:
    """The device-limited throw (vsaopt.studies.device_throw) on the problem's designs,
    its OCPs on ``progress.WORKERS`` processes."""
    from dataclasses import asdict

    from vsaopt.core.fields import to_toml
    from vsaopt.results import DeviceRun
    from vsaopt.studies.device_findings import findings
    from vsaopt.studies.device_throw import REEVALUATION_TOL, run_study

    s = problem.settings
    dev = s.device
    res = run_study(
        tuple(s.designs),
        dev,
        s.body,
        s.actuator.pulley_radius,
        workers=progress.WORKERS.get(),
    )
    for o in res["outputs"]:
        if not o["row"]["success"]:
            r = o["row"]
            raise SolverFailed(
                f"device-limited throw {r['design']}/{r['objective']}: Ipopt returned "
                f"{r['status']} on every start"
            )
    rows = tuple(o["row"] for o in res["outputs"])
    meta = {
        "problem": problem.name,
        "kind": problem.kind,
        "budget": {"motor_mass_kg": dev.motor_mass_kg, "spring_mass_kg": dev.spring_mass_kg},
        "regen_efficiency": dev.regen_efficiency,
        "units_within_budget": res["units"],
        "motor_catalogue_entry": res["about"],
        "slowest_max_speed_rad_per_s": res["slowest_max_speed"],
        "target_release_speeds_rad_per_s": res["targets"],
        "body": asdict(s.body),
        "pulley_radius_m": s.actuator.pulley_radius,
        "device_settings": to_toml(dev),
        "reevaluation_tolerance_rel": REEVALUATION_TOL,
    }
    return DeviceRun(
        problem.name,
        rows,
        tuple(o["histories"] for o in res["outputs"]),
        meta,
        res["frontier"],
        tuple(findings(list(rows), res["targets"])),
    )


#: The kind of a sweep file (`vsaopt sweep`, vsaopt.run.sweeps), not solved here.
SWEEP_KIND = "sweep"

#: The problem kinds: name -> its solver (problem, studies, warm start) -> result object.
KIND_SOLVERS: dict[str, Callable[[Problem, bool, dict | None], Run]] = {
    "baseline": lambda p, studies, warm: solve_baseline(p, studies=studies),
    "optimal-stiffness": lambda p, studies, warm: solve_optimal(
        p, studies=studies, warm_start=warm
    ),
    "free-throw": lambda p, studies, warm: solve_free(p),
    "realizable-designs": lambda p, studies, warm: solve_realizable(p),
    "device-limited-throw": lambda p, studies, warm: solve_device(p),
}


def run_problem(problem: Problem, *, studies: bool = True, warm_start: dict | None = None) -> Run:
    """Solve any problem kind into its result object (vsaopt.results); nothing written.
    ``studies``: also the optimal stiffness's baseline-OCP and convergence studies and the
    baseline's reading map."""
    if problem.kind == SWEEP_KIND:
        raise InputError(f"{problem.name} is a sweep: run it with `vsaopt sweep`")
    solver = KIND_SOLVERS.get(problem.kind)
    if solver is None:
        raise InputError(f"problem kind {problem.kind!r} is not available yet")
    return solver(problem, studies, warm_start)


def inputs_of(problem: Problem) -> tuple[Path, ...]:
    """The files a problem reads (its problem file, its trajectory CSV): no output of its
    run may replace them."""
    files = [problem.path, problem.settings.trajectory.csv]
    return tuple(Path(f) for f in files if f)


def write_run(
    run: Run,
    out: Path,
    *,
    figures: bool = True,
    histories: bool = False,
    protect: tuple[Path, ...] = (),
) -> None:
    """Write a solved problem's files into out (vsaopt.reports) as one output session
    (vsaopt.reports.outdir): an earlier run's files this one does not write are removed,
    and no file of ``protect`` (the run's inputs) is replaced."""
    from vsaopt.reports import write
    from vsaopt.reports.outdir import output_session

    with output_session(out, protect):
        write(run, out, figures=figures, histories=histories)


def solve_problem_full(
    problem: Problem,
    out: Path | None,
    *,
    figures: bool = True,
    warm_start: dict | None = None,
    histories: bool = False,
):
    """Solve any problem kind, write it to out if given; returns (document, printable
    summary, warm-start data or None). The studies run only when writing; the document is
    then the written one, read back from its file (vsaopt.reports.written_document)."""
    from vsaopt.reports import summary, written_document

    token = FIGURES_AHEAD.set(out is not None and figures)
    try:
        run = run_problem(problem, studies=out is not None, warm_start=warm_start)
    finally:
        FIGURES_AHEAD.reset(token)
    if out is not None:
        write_run(run, out, figures=figures, histories=histories, protect=inputs_of(problem))
        return written_document(run, out), summary(run), getattr(run, "warm", None)
    return run.document, summary(run), getattr(run, "warm", None)


def solve_problem(
    problem: Problem,
    out: Path | None,
    *,
    figures: bool = True,
    warm_start: dict | None = None,
    histories: bool = False,
):
    """Solve any problem kind; returns (JSON document, printable summary)."""
    doc, text, _ = solve_problem_full(
        problem, out, figures=figures, warm_start=warm_start, histories=histories
    )
    return doc, text
