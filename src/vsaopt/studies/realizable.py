"""Designs that can carry the throw: sized springs, realizability in the OCP (issue 13, item 4).

For each design:

1. **Sizing** (vsaopt.studies.sizing): the lightest bank of identical conical chrome-silicon
   springs per side and the pulley radius that make the Table I profile realizable along
   the reconstructed throw (calibrated on the paper's springs, so the motion is the one
   of the paper's baseline). The design's model takes the bank's fitted consistent law
   (dF/dx = k_rate x + k_offset) and the sized pulley radius.
2. **Limits as compressions** (``compression_window``): with a force law increasing over
   the window, "compression in [0, x_max], force >= 0, Wahl stress <= allowable" is one
   interval of compression [lo, hi]: lo the largest of 0, the law's zero-force compression
   and the law's vertex (below it the fitted law's rate is negative, no image of a spring,
   whose rate is at least its initial rate: an artefact of the fit), hi the smallest of
   x_max and the compressions at which the law's force and the spring's own force reach
   the force whose stress is the allowable (the stress rises with the force: before
   bottoming linearly, after it as K_W(C*) F D*(F) with D* ~ F^(-1/3)). A relative margin
   is kept inside it, so that the collocation's nodes bound the motion between them too
   (checked on a finer grid).
3. **The comparison**: per objective (``net``, ``positive``, ``absolute``) the Table I
   baseline (closed form, confirmed by its OCP) and the optimal stiffness with the limits
   as path constraints (vsaopt.ocp.specs.OcpSpec.spring_limits: x1, x2 for the
   antagonistic design, x -/+ r T / k_tors for the serial one), each optimum re-evaluated
   by the closed form on a finer grid, and the realizability of both (vsaopt.
   realizability) on that grid, with the energy the antagonistic drives exchange.

Returned as RealizableRun; vsaopt.reports.realizable writes it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.closed_form.realizability import Realizability, realizability
from vsaopt.closed_form.validity import published_fields
from vsaopt.core.errors import SolverFailed
from vsaopt.core.params import ActuatorParams
from vsaopt.ocp.objectives import get_objective
from vsaopt.physics.designs import get_design
from vsaopt.physics.model import Model
from vsaopt.physics.spring import SpringLaw
from vsaopt.studies.sizing import DesignSizing, SizingSettings, size_design
from vsaopt.studies.stiffness_starts import Starts, solve_from_starts

#: A re-evaluated optimum must agree with the OCP within this (relative) to count (issue 13).
REEVALUATION_TOL = 0.01


def _bisect(below, lo: float, hi: float, rel_tol: float) -> float:
    """The largest x in [lo, hi] (to ``rel_tol`` of hi) with ``below(x)`` true, for a
    predicate true below a threshold and false above it."""
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        if below(mid):
            lo = mid
        else:
            hi = mid
    return lo


def force_allowed(spring, *, rel_tol: float = 1e-12) -> float:
    """The force [N] at which the spring's (or bank's) Wahl stress reaches the allowable:
    the stress is increasing in the force (module doc), so bisection on [0, F_hi]."""
    allow = spring.allowable_shear_stress

    def below(f: float) -> bool:
        return float(np.max(spring.shear_stress(f))) < allow

    hi = 1.0
    while below(hi):
        hi *= 2.0
    return _bisect(below, 0.0, hi, rel_tol)


def own_force_compression(spring, force: float, *, rel_tol: float = 1e-12) -> float:
    """The compression [m] at which the spring's own force reaches ``force`` (its force is
    increasing in the compression; the travel to solid if it never does)."""
    hi = spring.travel_to_solid * (1.0 - 1e-9)

    def below(x: float) -> bool:
        return float(spring.force(x)[0]) < force

    if float(spring.force(hi)[0]) <= force:
        return hi
    return _bisect(below, 0.0, hi, rel_tol)


def compression_window(spring, law: SpringLaw, *, margin: float = 0.0) -> tuple[float, float]:
    """[lo, hi] [m] of compressions with x in [0, x_max], F(x) >= 0 and stress <= allowable
    under ``law`` and under the spring's own force, shrunk by ``margin`` of its width at
    both ends (module doc)."""
    vertex = -law.b / (2.0 * law.a) if law.a > 0 else -np.inf  # dF/dx = 0 there
    lo = max(0.0, law.zero_force_compression, vertex)
    f_allow = force_allowed(spring)
    a, b, c = law.a, law.b, law.c - f_allow
    x_f = (-b + (b * b - 4.0 * a * c) ** 0.5) / (2.0 * a) if a else -c / b
    hi = min(spring.max_compression, x_f, own_force_compression(spring, f_allow))
    if not (hi > lo and law.tangent_stiffness(hi) > 0):  # increasing on [vertex, inf)
        raise ValueError("compression window: the law is not increasing over a non-empty window")
    w = hi - lo
    return lo + margin * w, hi - margin * w


@dataclass(frozen=True)
class SizedDesign:
    """One design with its sized springs: the model, the compression window [m]."""

    design: str
    sizing: DesignSizing
    model: Model
    limits: tuple[float, float]
    force_allowed_N: float
    window_lower: str = "x = 0"

    @property
    def spring(self):
        return self.sizing.spring

    def check(self, ev) -> Realizability:
        """Realizability of a closed-form evaluation of this design on its sized springs."""
        return realizability(
            ev, self.spring, law=self.model.law, pulley_radius=self.model.actuator.pulley_radius
        )


def sized_design(
    design: str, base, settings: SizingSettings, *, margin: float
) -> SizedDesign | DesignSizing:
    """The SizedDesign of ``design`` on the baseline ``base``, or its DesignSizing when no
    spring of the search is realizable (a finding, not an error)."""
    sizing, _ = size_design(design, settings, base)
    if not sizing.found:
        return sizing
    law = sizing.fit.law
    model = dataclasses.replace(
        base.spec.model, actuator=ActuatorParams(sizing.pulley_radius), law=law
    )
    window = compression_window(sizing.spring, law, margin=margin)
    return SizedDesign(
        design, sizing, model, window, force_allowed(sizing.spring), window_lower_bound(law)
    )


def window_lower_bound(law: SpringLaw) -> str:
    """What sets the compression window's lower end: "x = 0", "zero force" or "law vertex"."""
    vertex = -law.b / (2.0 * law.a) if law.a > 0 else -np.inf
    ends = {"x = 0": 0.0, "zero force": law.zero_force_compression, "law vertex": vertex}
    return max(ends, key=ends.get)


def step_share(ev) -> float:
    """Share of an evaluation's positive drive work done at its stiffness steps (zero-
    length intervals: a Table I step is instantaneous, its work is an impulse)."""
    jump = np.diff(np.asarray(ev.history["t"])) == 0
    pos = [np.maximum(np.asarray(v), 0.0) for v in ev.increments.values()]
    total = float(sum(np.sum(p) for p in pos))
    return float(sum(np.sum(p[jump]) for p in pos)) / total if total else 0.0


def limitations(sd: SizedDesign, ev) -> dict:
    """What the quasi-static, massless spring model leaves out, computed for a sized
    design on an evaluation ``ev`` of its throw: the springs' translating mass as joint
    inertia (a third of each bank's mass at the pulley radius, both sides; Rayleigh's
    estimate) against the link's, and one spring's first surge frequency
    f = 1/2 sqrt(k / m) (Shigley eq. 10-25, both ends against flat plates; k its initial
    rate, m its mass) against the throw's duration."""
    bank, r = sd.spring, sd.model.actuator.pulley_radius
    one = bank.spring
    t = np.asarray(ev.history["t"])
    surge = 0.5 * float(np.sqrt(one.initial_rate / one.mass))
    return {
        "spring_inertia_kg_m2": 2.0 * bank.mass / 3.0 * r * r,
        "link_inertia_max_kg_m2": float(np.max(ev.history["inertia"])),
        "surge_frequency_Hz": surge,
        "throw_duration_s": float(t[-1] - t[0]),
        "surge_periods_per_throw": surge * float(t[-1] - t[0]),
    }


@dataclass(frozen=True)
class RealizableResult:
    """Baseline and optimum of one sized design x objective, both checked."""

    design: str
    objective: str
    serial_drive: str | None
    baseline_energy_J: float
    baseline_ocp_energy_J: float
    optimal_energy_J: float
    reevaluated_energy_J: float
    reevaluation_rel_diff: float
    success: bool
    status: str
    iterations: int
    baseline_check: Realizability = field(repr=False)
    optimal_check: Realizability = field(repr=False)
    baseline_eval: object = field(repr=False)
    optimal_eval: object = field(repr=False)
    optimal: object = field(repr=False)
    #: the optimum's starts (vsaopt.studies.stiffness_starts; None: one start) and the
    #: re-evaluations of Starts.same_energy_as_kept: other minimisers of the same energy
    starts: Starts | None = None
    equal_energy_evals: tuple = field(default=(), repr=False)

    @property
    def saving_pct(self) -> float:
        b = self.baseline_energy_J
        return 100.0 * (b - self.reevaluated_energy_J) / abs(b) if b else float("nan")


def _spring_keys(sd: SizedDesign) -> dict:
    return {
        "spring": sd.spring.to_dict(),
        "spring_mass_kg": 2.0 * float(sd.spring.mass),
        "pulley_radius_m": sd.model.actuator.pulley_radius,
    }


def _check_keys(rz: Realizability, prefix: str = "") -> dict:
    """vsaopt.closed_form.validity's published realizability fields (those the design has: no drive
    exchange for the serial one), the least compression and the node count."""
    d = rz.to_dict()
    fields = {k: v for k, v in published_fields(rz, prefix).items() if v is not None}
    return fields | {f"{prefix}{k}": d[k] for k in ("min_compression_mm", "nodes")}


def peak_drive_power(ev, model: Model) -> dict:
    """Largest |power| [W] of each drive along an evaluation (what its motor must deliver
    or absorb; a stiffness step of Table I is instantaneous, its impulse is not a power)."""
    table = ev.table(model)
    return {
        k[len("power_") : -len("_W")]: float(np.max(np.abs(v)))
        for k, v in table.items()
        if k.startswith("power_") and k != "power_W"
    }


def result_row(sd: SizedDesign, res: RealizableResult) -> dict:
    """The issue's record of one design x objective (units in the key names)."""
    row = {
        "design": res.design,
        "serial_drive": res.serial_drive,
        "objective": res.objective,
        "baseline_energy_J": res.baseline_energy_J,
        "baseline_ocp_energy_J": res.baseline_ocp_energy_J,
        "optimal_energy_J": res.optimal_energy_J,
        "reevaluated_energy_J": res.reevaluated_energy_J,
        "reevaluation_rel_diff": res.reevaluation_rel_diff,
        "reevaluation_within_tol": abs(res.reevaluation_rel_diff) <= REEVALUATION_TOL,
        "saving_pct": res.saving_pct,
        "status": res.status,
        "success": res.success,
        "iterations": res.iterations,
    } | _spring_keys(sd)
    row |= _check_keys(res.optimal_check)
    row |= _check_keys(res.baseline_check, "baseline_")
    k = res.optimal.histories["k"]
    row |= {
        "baseline_spring_energy_change_J": float(
            res.baseline_eval.totals["spring_energy_change_J"]
        ),
        "optimal_spring_energy_change_J": float(res.optimal_eval.totals["spring_energy_change_J"]),
        "peak_drive_power_W": peak_drive_power(res.optimal_eval, sd.model),
        "baseline_peak_drive_power_W": peak_drive_power(res.baseline_eval, sd.model),
    }
    if res.starts is not None:
        peaks = [
            peak_drive_power(ev, sd.model) for ev in (res.optimal_eval, *res.equal_energy_evals)
        ]
        row |= res.starts.to_dict() | {
            "equal_energy_starts": len(peaks),
            "peak_drive_power_range_W": {
                d: [min(p[d] for p in peaks), max(p[d] for p in peaks)] for d in peaks[0]
            },
        }
    row |= {
        "k_start_Nm_per_rad": float(k[0]),
        "k_end_Nm_per_rad": float(k[-1]),
        "k_min_used_Nm_per_rad": float(np.min(k)),
        "k_max_used_Nm_per_rad": float(np.max(k)),
        "compression_window_mm": [1e3 * sd.limits[0], 1e3 * sd.limits[1]],
        "compression_window_lower_bound": sd.window_lower,
        "baseline_step_share_of_positive_work": step_share(res.baseline_eval),
        "force_allowed_N": sd.force_allowed_N,
    }
    return row


@dataclass(frozen=True)
class SizedBaseline:
    """The Table I closed form of a sized design (every objective's energy is read from it)
    and its realizability: computed once per design and model, shared by the objectives."""

    evaluation: object
    check: Realizability


def sized_baseline(sd: SizedDesign, traj, profile, *, grid_points: int = 16001) -> SizedBaseline:
    """The Table I closed form of ``sd`` on ``grid_points`` nodes, and its check."""
    ev = evaluate(sd.design, traj, profile, sd.model, n=grid_points)
    return SizedBaseline(ev, sd.check(ev))


def optimum_spec(sd: SizedDesign, objective: str, transcription: str, n: int, stiffness):
    """The OCP of a sized design's optimum: stiffness free, drives eliminated, the net
    objective in its end-state form, the springs' compression window as path constraints."""
    from vsaopt.ocp.specs import OcpSpec

    return OcpSpec(
        sd.design,
        objective,
        transcription,
        n,
        stiffness=dataclasses.replace(stiffness, mode="free"),
        net_form="end-state" if get_objective(objective).end_state else "quadrature",
        drives="eliminated",
        spring_limits=sd.limits,
    )


def solve_sized(
    sd: SizedDesign,
    objective: str,
    traj,
    profile,
    stiffness,
    baseline: SizedBaseline,
    *,
    n: int,
    transcription: str,
    ipopt_options: dict | None,
    reevaluate_factor: int = 8,
    starts: int = 1,
) -> RealizableResult:
    """Baseline OCP and the limit-constrained optimum of one objective, the optimum
    re-evaluated by the closed form (vsaopt.studies.optimal.closed_form); ``starts`` > 1:
    the optimum from that many initial guesses (vsaopt.studies.stiffness_starts), the
    other converged starts of the same energy re-evaluated too."""
    from vsaopt.closed_form.motor_work import motor_totals
    from vsaopt.ocp.builders import OcpSpec, build_problem
    from vsaopt.ocp.solve import solve
    from vsaopt.studies.optimal import closed_form, reevaluation_profile

    design, model = sd.design, sd.model
    base_j = float(motor_totals(baseline.evaluation, None)[f"energy_{objective}_J"])
    base_spec = OcpSpec(design, objective, transcription, n, drives="constraints")
    base = solve(build_problem(base_spec, traj, model, profile=profile))
    if not base.success:
        raise SolverFailed(f"{design}/{objective} sized baseline OCP: Ipopt returned {base.status}")
    spec = optimum_spec(sd, objective, transcription, n, stiffness)
    opt, tried, every = solve_from_starts(
        spec, traj, model, profile, starts, ipopt_options=ipopt_options
    )
    others = [every[i] for i in tried.same_energy_as_kept()] if tried is not None else []

    def reevaluated(res):
        return closed_form(
            design,
            traj,
            reevaluation_profile(res),
            model,
            objective,
            None,
            n=reevaluate_factor * res.n + 1,
        )

    re_j, opt_ev = reevaluated(opt)
    return RealizableResult(
        design,
        objective,
        model.serial_drive if get_design(design).has_drive_forms else None,
        base_j,
        base.energy_J,
        opt.energy_J,
        re_j,
        (re_j - opt.energy_J) / max(abs(re_j), 1e-12),
        opt.success,
        opt.status,
        opt.iterations,
        baseline.check,
        sd.check(opt_ev),
        baseline.evaluation,
        opt_ev,
        opt,
        tried,
        tuple(reevaluated(r)[1] for r in others),
    )


def comparison(results: list[RealizableResult], objectives) -> list[dict]:
    """Per objective and serial drive form, antagonistic vs serial energy (baseline and
    re-evaluated optimum): the ratio the paper's 26.5 / 19 J is compared with."""
    ant = {r.objective: r for r in results if r.serial_drive is None}
    out = []
    for o in objectives:
        for s in (r for r in results if r.serial_drive is not None and r.objective == o):
            a = ant.get(o)
            if a is None:
                continue
            row = {"objective": o, "serial_drive": s.serial_drive}
            for stage, attr in (
                ("baseline", "baseline_energy_J"),
                ("optimal", "reevaluated_energy_J"),
            ):
                ea, es = getattr(a, attr), getattr(s, attr)
                row[f"{stage}_antagonistic_J"] = ea
                row[f"{stage}_serial_J"] = es
                row[f"{stage}_ratio"] = ea / es if es else float("nan")
            for stage in ("baseline", "optimal"):
                ca_, cs_ = getattr(a, f"{stage}_check"), getattr(s, f"{stage}_check")
                row[f"{stage}_both_realizable"] = ca_.realizable and cs_.realizable
            out.append(row)
    return out
