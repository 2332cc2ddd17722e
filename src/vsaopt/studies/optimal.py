"""The optimal stiffness (issue 3, item 4): solved and re-evaluated, returned as results.

vsaopt.reports.optimal writes them (results/optimal-stiffness); the studies of the
baseline OCP are in vsaopt.studies.ocp_checks.

For each design x objective, with the elbow trajectory imposed:

1. the baseline OCP: stiffness fixed to the given (Table I) profile, solved by Ipopt;
2. the optimal OCP: stiffness a free state k in [k_min, k_max] with rate control
   |k'| <= rate_max (builders.StiffnessSpec), initial guess the baseline profile;
3. the independent re-evaluation of the optimum: vsaopt.closed_form.evaluate on a grid
   ``reevaluate_factor`` times finer, with the collocation's own k(t) (cubic Hermite
   through the nodes with the rate control as slopes; piecewise linear for trapezoidal),
   and the motor losses and inertia by finite differences (vsaopt.closed_form.motor_work);
4. the realizability of the re-evaluated optimum and of the baseline's closed form on the
   paper's springs (vsaopt.closed_form.validity, issue 13 item 7), published beside the energies.

Under ``net`` the energy of these lossless models depends only on the end states (the
springs' energy at t_start and t_end, the link's kinetic energy and the ball's): the
optimal stiffness is degenerate, any path between the best end values is optimal, and
the NLP can only gain by exploiting discretisation error (which the re-evaluation shows).
The runner therefore minimises ``net`` in its exact end-state form (builders.OcpSpec.
net_form); the rate penalty then picks the smoothest path. The serial 'input' form is
conservative only with the tuning drive's reaction -T^2/2 d(1/k) (builders, as in
vsaopt.closed_form.evaluate): eq. (13) alone omits it, and the NLP then extracts energy from nowhere
by stiffening under load (about -200 J under ``net`` on the calibrated throw).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation, evaluate
from vsaopt.closed_form.motor_work import motor_totals
from vsaopt.closed_form.realizability import Realizability
from vsaopt.closed_form.validity import (
    PAPER_SPRINGS,
    on_paper_springs,
    published_fields,
    realizability_detail,
    realizable_or_none,
    saving_verdict,
)
from vsaopt.ocp.builders import OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.objectives import get_objective
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.physics.designs import get_design
from vsaopt.physics.losses import ActuatorLosses
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory
from vsaopt.studies.stiffness_starts import Starts, solve_from_starts


@dataclass(frozen=True)
class OptimalResult:
    """Baseline vs optimal stiffness for one design x objective."""

    design: str
    objective: str
    serial_drive: str
    transcription: str
    n: int
    baseline_energy_J: float
    baseline_closed_form_J: float
    optimal_energy_J: float
    saving_pct: float
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    build_time_s: float
    reevaluated_energy_J: float | None
    reevaluation_rel_diff: float | None
    balance: dict
    baseline: OcpResult = field(repr=False)
    optimal: OcpResult = field(repr=False)
    #: on the paper's springs: the re-evaluated optimum's and the baseline closed form's
    realizability: Realizability | None = field(default=None, repr=False)
    baseline_realizability: Realizability | None = field(default=None, repr=False)
    #: the optimal OCP's starts (vsaopt.studies.stiffness_starts); None: one start
    starts: Starts | None = None

    @property
    def saving_on_paper_springs(self) -> str:
        """vsaopt.closed_form.validity.saving_verdict of the optimum against the baseline."""
        return saving_verdict(
            realizable_or_none(self.realizability), realizable_or_none(self.baseline_realizability)
        )

    def validity_fields(self) -> dict:
        """Realizability on the paper's springs beside the energies: the re-evaluated
        optimum's fields unprefixed, the baseline's with ``baseline_``."""
        return (
            {"springs": PAPER_SPRINGS, "saving_on_paper_springs": self.saving_on_paper_springs}
            | published_fields(self.realizability)
            | published_fields(self.baseline_realizability, "baseline_")
            | {
                "realizability": realizability_detail(
                    optimal=self.realizability, baseline=self.baseline_realizability
                )
            }
        )

    def row(self) -> dict:
        """The JSON/CSV record (scalars, the energy balance, the realizability; the starts'
        energies and spread where more than one start was solved)."""
        starts = self.starts.to_dict() if self.starts is not None else {}
        return self._energy_row() | starts | self.validity_fields()

    def _energy_row(self) -> dict:
        return {
            "design": self.design,
            "objective": self.objective,
            "serial_drive": self.serial_drive if get_design(self.design).has_drive_forms else None,
            "transcription": self.transcription,
            "n_intervals": self.n,
            "net_form": (
                self.optimal.meta.get("net_form")
                if get_objective(self.objective).end_state
                else None
            ),
            "baseline_energy_J": self.baseline_energy_J,
            "baseline_closed_form_J": self.baseline_closed_form_J,
            "optimal_energy_J": self.optimal_energy_J,
            "saving_pct": self.saving_pct,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "reevaluated_energy_J": self.reevaluated_energy_J,
            "reevaluation_rel_diff": self.reevaluation_rel_diff,
            "baseline_status": self.baseline.status,
            "baseline_iterations": self.baseline.iterations,
            "k_start_Nm_per_rad": float(self.optimal.histories["k"][0]),
            "k_end_Nm_per_rad": float(self.optimal.histories["k"][-1]),
            "k_min_used_Nm_per_rad": float(np.min(self.optimal.histories["k"])),
            "k_max_used_Nm_per_rad": float(np.max(self.optimal.histories["k"])),
            "energy_balance": self.balance,
        }


def linear_profile(res: OcpResult) -> StiffnessProfile:
    """Piecewise-linear StiffnessProfile through the OCP's k at its (unique) points."""
    t, k = res.histories["t"], res.histories["k"]
    keep = np.concatenate([np.diff(t) > 0, [True]])
    return StiffnessProfile(tuple(t[keep]), tuple(k[keep]), kind="piecewise_linear")


def hermite_profile(res: OcpResult) -> StiffnessProfile:
    """The Hermite-Simpson solution's own k(t): cubic Hermite through k at the nodes with
    the rate control u as slopes (k' = u, u linear per interval: exact), C1 inside each
    mesh segment. Needs a free-stiffness Hermite-Simpson result."""
    t, k, u = res.histories["t"], res.histories["k"], res.histories["k_rate_control"]
    cuts = np.nonzero(np.diff(t) == 0)[0] + 1
    times, values, slopes = [], [], []
    iu = 0
    for ts, ks in zip(np.split(t, cuts), np.split(k, cuts), strict=True):
        nodes, kn = ts[0::2], ks[0::2]
        us = u[iu : iu + nodes.size]
        iu += nodes.size
        first = 0 if not times else 1
        times += list(nodes[first:])
        values += list(kn[first:])
        slopes += [x for pair in zip(us[:-1], us[1:], strict=True) for x in pair]
    return StiffnessProfile(tuple(times), tuple(values), kind="cubic_hermite", slopes=tuple(slopes))


def reevaluation_profile(res: OcpResult) -> StiffnessProfile:
    """The profile an optimum is re-evaluated with: the collocation's own interpolant
    (cubic Hermite for Hermite-Simpson, linear for trapezoidal)."""
    return hermite_profile(res) if Transcription(res.transcription).hs else linear_profile(res)


def closed_form_energy(
    design: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    objective: str,
    losses: ActuatorLosses | None,
    *,
    n: int,
) -> float:
    """Energy [J] of a stiffness profile under an objective by the closed form (vsaopt.
    evaluate), motor losses and inertia by finite differences (vsaopt.closed_form.motor_work)."""
    return closed_form(design, traj, profile, model, objective, losses, n=n)[0]


def closed_form(
    design: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    objective: str,
    losses: ActuatorLosses | None,
    *,
    n: int,
) -> tuple[float, Evaluation]:
    """closed_form_energy and the Evaluation it was computed from."""
    ev = evaluate(design, traj, profile, model, n=n)
    return float(motor_totals(ev, losses)[f"energy_{objective}_J"]), ev


def reevaluate(
    design: str,
    traj: Trajectory,
    res: OcpResult,
    model: Model,
    *,
    factor: int = 8,
    losses: ActuatorLosses | None = None,
) -> float:
    """Closed-form energy of the OCP's stiffness, under its objective, on a grid
    ``factor`` times finer than the mesh (not the collocation equations)."""
    return reevaluation(design, traj, res, model, factor=factor, losses=losses)[0]


def reevaluation(
    design: str,
    traj: Trajectory,
    res: OcpResult,
    model: Model,
    *,
    factor: int = 8,
    losses: ActuatorLosses | None = None,
) -> tuple[float, Evaluation]:
    """reevaluate and the Evaluation it was computed from."""
    return closed_form(
        design,
        traj,
        reevaluation_profile(res),
        model,
        res.objective,
        losses,
        n=factor * res.n + 1,
    )


def run_one(
    design: str,
    objective: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    n: int = 200,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    losses: ActuatorLosses | None = None,
    ipopt_options: dict | None = None,
    jit: bool = False,
    reevaluate_factor: int = 8,
    warm_start: OcpResult | None = None,
    end_state_net: bool = True,
    drives: str = "eliminated",
    starts: int = 1,
) -> OptimalResult:
    """Baseline OCP, optimal OCP and re-evaluation for one design x objective.

    The baseline OCP keeps the drive positions as NLP variables with eqs. (6)-(7) (or
    (15), (10)) as constraints; the optimal OCP by default eliminates them with the
    closed-form eqs. (8)-(9) / (19) (``drives='eliminated'``), which halves its size.
    ``starts`` > 1: the optimal OCP from that many initial guesses, the lowest converged
    energy kept (vsaopt.studies.stiffness_starts).
    """
    st = stiffness or StiffnessSpec(mode="free")
    st = replace(st, mode="free")
    # with motor inertia the drive positions' second derivatives enter the objective: the
    # baseline then eliminates them too (nothing is left free; Ipopt only confirms), as the
    # constraint form's Ipopt tolerance is hard to reach with hundreds of impulse slacks
    inertia = losses is not None and losses.has_inertia
    base_drives = "eliminated" if inertia else "constraints"
    base_spec = OcpSpec(design, objective, transcription, n, losses=losses, drives=base_drives)
    base = solve(
        build_problem(base_spec, traj, model, profile=profile), ipopt_options=ipopt_options, jit=jit
    )
    net_form = (
        "end-state" if (get_objective(objective).end_state and end_state_net) else "quadrature"
    )
    spec = replace(base_spec, stiffness=st, net_form=net_form, drives=drives)
    opt, tried, _ = solve_from_starts(
        spec,
        traj,
        model,
        profile,
        starts,
        ipopt_options=ipopt_options,
        jit=jit,
        warm_start=warm_start,
    )
    closed_j, base_ev = closed_form(
        design,
        traj,
        profile,
        model,
        objective,
        losses,
        n=max(16001 if inertia else 4001, reevaluate_factor * n + 1),
    )
    # the finite differences of the impulses converge like 1/n (measured: 240.5, 241.0,
    # 241.1, 241.2 J at 1601 ... 64001 points, antagonistic with 10 kg drives): with inertia
    # the re-evaluation grid has at least 16001 points
    factor = max(reevaluate_factor, -(-16000 // opt.n)) if inertia else reevaluate_factor
    re_j, re_ev = reevaluation(design, traj, opt, model, factor=factor, losses=losses)
    rel = (re_j - opt.energy_J) / max(abs(re_j), 1e-12)
    saving = 100.0 * (base.energy_J - opt.energy_J) / abs(base.energy_J)
    return OptimalResult(
        design,
        objective,
        model.serial_drive,
        transcription,
        opt.n,
        base.energy_J,
        closed_j,
        opt.energy_J,
        saving,
        opt.success and base.success,
        opt.status,
        opt.iterations,
        opt.solve_time_s,
        opt.build_time_s,
        re_j,
        rel,
        opt.totals["balance"],
        base,
        opt,
        on_paper_springs(re_ev, model),
        on_paper_springs(base_ev, model),
        tried,
    )


def run_optimal_stiffness(
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    designs=("antagonistic", "serial"),
    objectives=("net", "positive", "absolute"),
    n: int = 200,
    losses: ActuatorLosses | None = None,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    ipopt_options: dict | None = None,
    jit: bool = False,
    reevaluate_factor: int = 8,
) -> list[OptimalResult]:
    """One OptimalResult per design x objective (the loop of run_one)."""
    return [
        run_one(
            d,
            o,
            traj,
            profile,
            model,
            n=n,
            transcription=transcription,
            stiffness=stiffness,
            losses=losses,
            ipopt_options=ipopt_options,
            jit=jit,
            reevaluate_factor=reevaluate_factor,
        )
        for d in designs
        for o in objectives
    ]
