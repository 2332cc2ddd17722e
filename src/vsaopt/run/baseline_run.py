"""The baseline kind's solver (vsaopt.run.runner dispatches to it): the closed form of the
designs (Table III), the reading map, the OCP confirmation, and the figures rendered ahead
on a forked process while these run (when the run writes figures)."""

from __future__ import annotations

import dataclasses
from contextvars import ContextVar

from vsaopt.config.build import baseline_spec
from vsaopt.config.problem import Problem
from vsaopt.config.settings import Settings
from vsaopt.core import progress
from vsaopt.core.errors import SolverFailed
from vsaopt.core.jsonable import DECIMALS
from vsaopt.results import BaselineRun
from vsaopt.studies.baseline import calibrate_release_speed

#: Whether the run being solved will write its figures (vsaopt.run.runner.
#: solve_problem_full sets it): a baseline then renders them ahead, beside its other work
#: (vsaopt.core.parallel.SharedMap).
FIGURES_AHEAD: ContextVar[bool] = ContextVar("figures_ahead", default=False)


def calibrated(settings: Settings) -> Settings:
    """``settings`` with the release speed calibrated (unchanged if it is a number): the paper's
    calibration (vsaopt.studies.baseline), run here so that vsaopt.config imports no study."""
    spec = baseline_spec(settings)
    if spec.calibrate is None:
        return settings
    w = calibrate_release_speed(
        spec.calibrate,
        spec.calibration_target_J,
        throw=spec.throw,
        model=spec.model,
        n=spec.grid_points,
        quantity=spec.calibration_quantity,
    )
    return dataclasses.replace(settings, throw=dataclasses.replace(settings.throw, release_speed=w))


def confirm_by_ocp(result, settings: Settings) -> dict:
    """Each design's baseline solved as an OCP (stiffness fixed, motion imposed) by Ipopt,
    the designs on ``progress.WORKERS`` processes (vsaopt.core.parallel: the same solves).

    Returns per design ocp_energy_J, ocp_status, ocp_iterations and the relative
    difference to the closed form; a failed solve raises SolverFailed.
    """
    from vsaopt.core.parallel import ordered_map
    from vsaopt.ocp import solve_baseline_ocp

    ocp = settings.ocp
    designs = list(result.evaluations)

    def solve(i: int) -> tuple[float, str, int, bool]:
        # a check of the closed form: Ipopt at its check tolerance (vsaopt.ocp.solve
        # CHECK_TOL), not the problem's ocp.ipopt_tol of the optimisation solves
        res = solve_baseline_ocp(
            designs[i],
            result.trajectory,
            result.profile,
            result.spec.model,
            transcription=ocp.transcription,
            n=ocp.intervals,
        )
        return res.energy_J, res.status, res.iterations, res.success

    out = {}
    solved = ordered_map(solve, len(designs), progress.WORKERS.get())
    for design, (energy, status, iterations, success) in zip(designs, solved, strict=True):
        if not success:
            raise SolverFailed(
                f"{design} baseline OCP: Ipopt returned {status} after {iterations} iterations"
            )
        progress.step(f"{design} OCP check")
        closed = result.evaluations[design].totals["energy_J"]
        out[design] = {
            "ocp_energy_J": energy,
            "ocp_status": status,
            "ocp_iterations": iterations,
            "ocp_transcription": ocp.transcription,
            "ocp_intervals": ocp.intervals,
            "ocp_rel_diff_to_closed_form": _rel_diff(energy, closed),
        }
    return out


#: Energies below this [J] are zero as the files write them (vsaopt.core.jsonable.DECIMALS:
#: 9 decimals of a joule): a relative difference to such an energy is round-off of a zero.
ZERO_ENERGY_J = 10.0 ** -DECIMALS["_J"]


def _rel_diff(energy: float, closed: float) -> float | None:
    """(energy - closed) / |closed|; None where the closed form's energy is zero (a lossless
    rest-to-rest motion's net energy), whose relative difference is not defined."""
    return None if abs(closed) < ZERO_ENERGY_J else (energy - closed) / abs(closed)


def solve_baseline(problem: Problem, *, studies: bool = True) -> BaselineRun:
    """Closed-form baseline (Table III) for both designs, its convention and sensitivity
    rows, confirmed by the OCP; the reading map (``evaluation.readings``) only with
    ``studies`` (when the run is written: a sweep point or an API call without an output
    directory does not carry it)."""
    from vsaopt.core.parallel import SharedMap
    from vsaopt.studies.baseline import (
        convention_table,
        run_baseline,
        sensitivity_table,
        with_reading_map,
    )

    spec = baseline_spec(problem.settings)
    if not studies:
        spec = dataclasses.replace(spec, readings=False)
    progress.begin(1 + len(spec.designs) * problem.settings.ocp.confirm_baseline, "baseline ")
    workers = progress.WORKERS.get()
    core = run_baseline(dataclasses.replace(spec, readings=False), workers=workers)
    # the figures draw from the closed form only: rendered on a forked helper while this
    # process computes the reading map and the OCP checks, this one taking the figures
    # left when it comes to write them (when the run writes figures)
    figures = None
    if FIGURES_AHEAD.get() and workers > 1:
        from vsaopt.reports.common import preload_matplotlib
        from vsaopt.reports.figures import baseline_figure_jobs

        # matplotlib imported once, by the helper, whose twin then shares the figures
        n, render = baseline_figure_jobs(core)
        figures = SharedMap(render, n, prepare=preload_matplotlib, twins=True)
    try:
        result = with_reading_map(core, spec, workers=workers)
        progress.step("closed form" + (" and reading map" if result.readings else ""))
        checks = (
            confirm_by_ocp(result, problem.settings)
            if problem.settings.ocp.confirm_baseline
            else {}
        )
    except BaseException:  # an interrupt or a failure: the figures' helper stops now
        if figures is not None:
            figures.cancel()
        raise
    return BaselineRun(
        problem.name,
        result,
        tuple(convention_table(result)),
        tuple(sensitivity_table(result)),
        checks,
        figures,
    )
