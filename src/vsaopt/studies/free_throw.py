"""The free throw (issue 3, item 5): motion and stiffness optimised together.

Beyond the paper: the elbow motion is no longer imposed. theta, theta_d are differential
states and the acceleration a an algebraic variable (builders, ``OcpSpec.motion``), the
stiffness a state with rate control as in vsaopt.studies.optimal. Boundary conditions:

* rest in the loading posture at t_start: theta = theta_human(t_start), theta_d = 0 and
  theta_dd = 0 (no net torque: the springs do not start wound up);
* the human release speed at the release (0.225 s): theta_d = theta_d_human(release),
  so the ball carries off the same energy; the inertia drops there, theta and theta_d
  stay continuous;
* rest at t_end (the human window's end): theta_d = 0, theta_dd = 0;
* joint limits: the human throw's own range of motion [min, max] of theta_human, and
  |a| <= 2 x the human's peak |theta_dd| (motion_spec(accel_factor=2)).

The energy is compared with the tracked-trajectory optimum (motion imposed, stiffness
free) under the same objective. Each free optimum is re-evaluated independently: its
motion becomes a Trajectory through the collocation's own interpolants
(``collocated_motion``) and its k(t) the cubic Hermite profile of vsaopt.studies.optimal, and
the closed form (vsaopt.closed_form.evaluate) computes the energy on a grid 64x finer than the mesh.
That re-evaluation, the tracked optimum's and the Table I baseline's closed forms are
checked on the paper's springs (vsaopt.closed_form.validity, issue 13 item 7): realizability beside
every energy of a row.

Results are returned, not written: vsaopt.reports.free_throw writes results/free-throw.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vsaopt.closed_form.realizability import Realizability
from vsaopt.closed_form.validity import (
    PAPER_SPRINGS,
    on_paper_springs,
    published_fields,
    realizability_detail,
    realizable_or_none,
    saving_verdict,
)
from vsaopt.core.solver_options import IPOPT_MAX_ITER
from vsaopt.ocp.builders import (
    FreeMotionSpec,
    OcpSpec,
    StiffnessSpec,
    build_problem,
    default_mesh,
)
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.physics.designs import get_design
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory
from vsaopt.studies.multistart import spread
from vsaopt.studies.optimal import (
    OptimalResult,
    closed_form,
    hermite_profile,
    run_one,
)


@dataclass(frozen=True)
class FreeThrowResult:
    """Free-throw optimum vs the tracked-trajectory optimum for one design."""

    design: str
    objective: str
    tracked_energy_J: float
    free_energy_J: float
    saving_vs_tracked_pct: float
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    balance: dict
    free: OcpResult = field(repr=False)
    tracked: OptimalResult = field(repr=False)
    human: dict = field(repr=False, default_factory=dict)
    reevaluated_energy_J: float | None = None
    accel_max: float = float("inf")
    # serial 'output' form: 1/2 J_before w_release^2, the link's energy at release, a lower
    # bound of positive work from rest (None for the other designs and forms)
    kinetic_bound_J: float | None = None
    starts_J: dict = field(default_factory=dict)  # energy per start, and the one kept
    #: the re-evaluated free optimum on the paper's springs (None: not re-evaluated)
    realizability: Realizability | None = field(default=None, repr=False)

    @property
    def reevaluation_rel_diff(self) -> float | None:
        return _rel_diff(self.reevaluated_energy_J, self.free_energy_J)

    @property
    def spread_J(self) -> float | None:
        """max - min of the converged starts' energies [J] (starts_spread)."""
        return starts_spread(self.starts_J)

    @property
    def saving_reevaluated_pct(self) -> float | None:
        """Saving against the tracked optimum, both re-evaluated independently [%].

        The OCP's own energies undercount the positive part where a drive's power changes
        sign inside an interval, which a free motion can arrange; the re-evaluation does not.
        """
        a, b = self.tracked.reevaluated_energy_J, self.reevaluated_energy_J
        if a is None or b is None or not a:
            return None
        return 100.0 * (a - b) / abs(a)

    @property
    def solved(self) -> FreeSolve:
        """The free solve behind this result (reusable by mesh_study)."""
        return FreeSolve(self.free, self.reevaluated_energy_J, self.starts_J, self.realizability)

    @property
    def accel_bound_fraction(self) -> float:
        """Share of the collocation points where |theta_dd| is at its bound (within 1 %)."""
        a = np.abs(self.free.histories["theta_dd"])
        return float(np.mean(a >= 0.99 * self.accel_max))

    @property
    def saving_on_paper_springs(self) -> str:
        """vsaopt.closed_form.validity.saving_verdict of the free throw against the tracked
        optimum."""
        return saving_verdict(
            realizable_or_none(self.realizability), realizable_or_none(self.tracked.realizability)
        )

    def validity_fields(self) -> dict:
        """Realizability on the paper's springs beside each energy: the re-evaluated free
        throw's fields unprefixed, the tracked optimum's with ``tracked_`` and the Table I
        baseline's with ``baseline_``."""
        tr = self.tracked
        return (
            {"springs": PAPER_SPRINGS, "saving_on_paper_springs": self.saving_on_paper_springs}
            | published_fields(self.realizability)
            | published_fields(tr.realizability, "tracked_")
            | published_fields(tr.baseline_realizability, "baseline_")
            | {
                "realizability": realizability_detail(
                    free=self.realizability,
                    tracked=tr.realizability,
                    baseline=tr.baseline_realizability,
                )
            }
        )

    def row(self) -> dict:
        """The JSON/CSV record (scalars, the energy balance, the realizability)."""
        return self._energy_row() | self.validity_fields()

    def _energy_row(self) -> dict:
        h = self.free.histories
        return {
            "design": self.design,
            "objective": self.objective,
            "tracked_energy_J": self.tracked_energy_J,
            "free_energy_J": self.free_energy_J,
            "baseline_energy_J": self.tracked.baseline_energy_J,
            "saving_vs_tracked_pct": self.saving_vs_tracked_pct,
            "saving_reevaluated_pct": self.saving_reevaluated_pct,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "n_intervals": self.free.n,
            "reevaluated_energy_J": self.reevaluated_energy_J,
            "reevaluation_rel_diff": self.reevaluation_rel_diff,
            "accel_bound_fraction": self.accel_bound_fraction,
            "kinetic_bound_J": self.kinetic_bound_J,
            "direct_J": self.starts_J.get("direct"),
            "continuation_J": self.starts_J.get("continuation"),
            "spread_J": self.spread_J,
            "tracked_status": self.tracked.status,
            **(
                {"tracked_spread_J": self.tracked.starts.spread_J}
                if self.tracked.starts is not None
                else {}
            ),
            "theta_range_rad": [float(np.min(h["theta"])), float(np.max(h["theta"]))],
            "energy_balance": self.balance,
        }


def motion_spec(traj: Trajectory, *, accel_factor: float = 2.0) -> FreeMotionSpec:
    """Boundary conditions and limits from the human (reconstructed) throw; |a| is
    bounded by accel_factor times the human's peak |theta_dd|."""
    t = traj.grid(4001)
    th, _om, al = traj.sample(t)
    accel_max = accel_factor * float(np.max(np.abs(al)))
    th0 = traj.sample(np.array([traj.t_start]))[0][0]
    om_r = traj.sample(np.array([traj.release_time]), "left")[1][0]
    return FreeMotionSpec(float(th0), float(om_r), float(th.min()), float(th.max()), accel_max)


CONTINUATION_MIN_N = 20


def _rel_diff(reevaluated: float | None, energy: float) -> float | None:
    """reevaluated / energy - 1 (None when not re-evaluated)."""
    return None if reevaluated is None else reevaluated / energy - 1.0


#: Re-evaluation grid / mesh: the free motion's bang-bang turns need a finer grid than the
#: tracked optima's 8x (at 8x the serial free throw's closed form was still 0.6 % off).
REEVALUATION_FACTOR = 64


def _hermite(s, h, y0, d0, y1, d1):
    """Cubic Hermite on [0, 1] (s), interval length h, values y and slopes d."""
    s2, s3 = s * s, s * s * s
    return (
        (2 * s3 - 3 * s2 + 1) * y0
        + (s3 - 2 * s2 + s) * h * d0
        + (-2 * s3 + 3 * s2) * y1
        + (s3 - s2) * h * d1
    )


def _hermite_integral(s, h, y0, d0, y1, d1):
    """Integral over [0, s] (times h) of the cubic Hermite of ``_hermite``."""
    s2, s3, s4 = s * s, s**3, s**4
    return h * (
        (s4 / 2 - s3 + s) * y0
        + (s4 / 4 - 2 * s3 / 3 + s2 / 2) * h * d0
        + (-s4 / 2 + s3) * y1
        + (s4 / 4 - s3 / 3) * h * d1
    )


def collocated_motion(res: OcpResult, release_time: float) -> Trajectory:
    """The Hermite-Simpson free motion as a Trajectory, interval by interval: theta_d the
    cubic Hermite with slopes a, theta_dd = a the quadratic through node, midpoint and node
    (the derivative of theta_d's cubic, by the collocation defect) and theta the integral
    of theta_d (a quartic through the theta nodes, by the defect of theta), so that the
    three are one consistent motion. Segments meet at duplicated nodes (the release):
    ``side`` picks the left or right one there."""
    if not Transcription(res.transcription).hs:
        raise ValueError("collocated_motion needs a hermite-simpson result")
    h = res.histories
    t = h["t"]
    cuts = np.nonzero(np.diff(t) == 0)[0] + 1
    segs = [
        tuple(np.split(h[k], cuts)[i] for k in ("t", "theta", "theta_d", "theta_dd"))
        for i in range(cuts.size + 1)
    ]
    starts = np.array([sg[0][0] for sg in segs])
    ends = np.array([sg[0][-1] for sg in segs])

    def sampler(tq: np.ndarray, side: str):
        if side == "left":
            which = np.clip(np.searchsorted(ends, tq, side="left"), 0, len(segs) - 1)
        else:
            which = np.clip(np.searchsorted(starts, tq, side="right") - 1, 0, len(segs) - 1)
        out = [np.empty_like(tq) for _ in range(3)]
        for i, (ts, th, om, al) in enumerate(segs):
            sel = which == i
            nodes = ts[0::2]
            j = np.clip(np.searchsorted(nodes, tq[sel], side="right") - 1, 0, nodes.size - 2)
            hj = nodes[j + 1] - nodes[j]
            s = (tq[sel] - nodes[j]) / hj
            th0 = th[2 * j]
            om0, om1 = om[2 * j], om[2 * j + 2]
            a0, am, a1 = al[2 * j], al[2 * j + 1], al[2 * j + 2]
            out[0][sel] = th0 + _hermite_integral(s, hj, om0, a0, om1, a1)
            out[1][sel] = _hermite(s, hj, om0, a0, om1, a1)
            out[2][sel] = (
                2 * (s - 0.5) * (s - 1) * a0 - 4 * s * (s - 1) * am + 2 * s * (s - 0.5) * a1
            )
        return tuple(out)

    return Trajectory(
        float(starts[0]), float(ends[-1]), release_time, sampler, source="free throw (collocated)"
    )


@dataclass(frozen=True)
class FreeSolve:
    """The free-throw optimum kept (the lowest of the starts tried), its re-evaluation
    [J] and the energy every start reached [J] (None: that start failed)."""

    result: OcpResult
    reevaluated_energy_J: float | None
    starts_J: dict
    realizability: Realizability | None = None


def _solve_chain(design, objective, traj, profile, model, n, transcription, st, mo, opts, levels):
    """Solve on each mesh size of ``levels`` then on n, each from the previous optimum's
    motion and k(t) (the human motion and Table I seed the first); returns the last
    result and its collocated motion (None for trapezoidal or on failure)."""
    hs = Transcription(transcription).hs
    guess_traj, guess_profile, motion = traj, profile, None
    for m in [*levels, n]:
        spec = OcpSpec(
            design, objective, transcription, m, stiffness=st, motion=mo, drives="eliminated"
        )
        mesh = default_mesh(spec, traj, profile)  # the mesh a direct solve would use
        free = solve(
            build_problem(spec, guess_traj, model, profile=guess_profile, mesh=mesh),
            ipopt_options=opts,
        )
        if not free.success:
            return free, None
        if hs:
            motion = guess_traj = collocated_motion(free, traj.release_time)
            guess_profile = hermite_profile(free)
    return free, motion


def solve_free(
    design: str,
    objective: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    n: int,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    ipopt_options: dict | None = None,
    continuation: bool = True,
) -> FreeSolve:
    """The free-throw OCP of one design, solved from two starts, and the independent
    re-evaluation of the optimum kept (the closed form on the collocated motion and k(t),
    64x finer; None for trapezoidal, whose motion has no acceleration inside intervals).

    The problem is nonconvex: different starts and meshes reach different local optima.
    Starts: ``direct`` (from the human motion and Table I) and, with ``continuation``
    (Hermite-Simpson), ``continuation`` (solved on n/4 and n/2 intervals first, each from
    the coarser optimum). The lowest successful one is kept; its iterations and solve
    time are those of its last solve."""
    st = stiffness or StiffnessSpec(mode="free")
    mo = motion_spec(traj)
    opts = {"max_iter": IPOPT_MAX_ITER} | dict(ipopt_options or {})
    hs = Transcription(transcription).hs
    chains = {"direct": []}
    if continuation and hs:
        levels = [m for m in (n // 4, n // 2) if m >= CONTINUATION_MIN_N]
        if levels:
            chains["continuation"] = levels
    runs = {
        name: _solve_chain(
            design, objective, traj, profile, model, n, transcription, st, mo, opts, lv
        )
        for name, lv in chains.items()
    }
    starts = {k: (r.energy_J if r.success else None) for k, (r, _m) in runs.items()}
    ok = [k for k, (r, _m) in runs.items() if r.success]
    best = min(ok, key=lambda k: runs[k][0].energy_J) if ok else "direct"
    free, motion = runs[best]
    reeval = rz = None
    if free.success and motion is not None:
        reeval, ev = closed_form(
            design,
            motion,
            hermite_profile(free),
            model,
            objective,
            None,
            n=REEVALUATION_FACTOR * free.n + 1,
        )
        rz = on_paper_springs(ev, model)
    return FreeSolve(free, reeval, starts | {"kept": best}, rz)


def starts_spread(starts_J: dict) -> float | None:
    """max - min [J] of the free solve's converged starts (direct, continuation): the
    spread of the local optima they reach (None: none converged)."""
    return spread([v for k, v in starts_J.items() if k != "kept" and v is not None])


def _mesh_row(design: str, objective: str, fs: FreeSolve) -> dict:
    free, reeval = fs.result, fs.reevaluated_energy_J
    return {
        "design": design,
        "objective": objective,
        "n_intervals": free.n,
        "status": free.status,
        "iterations": free.iterations,
        "free_energy_J": free.energy_J,
        "reevaluated_energy_J": reeval,
        "reevaluation_rel_diff": _rel_diff(reeval, free.energy_J),
        "direct_J": fs.starts_J.get("direct"),
        "continuation_J": fs.starts_J.get("continuation"),
        "spread_J": starts_spread(fs.starts_J),
        "springs": PAPER_SPRINGS,
        "realizable": realizable_or_none(fs.realizability),
        "fraction_of_time_violated": (
            None if fs.realizability is None else fs.realizability.fraction_violated()
        ),
    }


def mesh_study(
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    designs=("antagonistic", "serial"),
    objective: str = "positive",
    ns=(100, 200, 400),
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    ipopt_options: dict | None = None,
    known: dict | None = None,
) -> list[dict]:
    """The free-throw optimum and its re-evaluation on several meshes (rows); ``known``
    maps (design, n) to a FreeSolve already computed with the same settings, reused."""
    rows = []
    for d in designs:
        for n in ns:
            fs = (known or {}).get((d, n)) or solve_free(
                d,
                objective,
                traj,
                profile,
                model,
                n=n,
                transcription=transcription,
                stiffness=stiffness,
                ipopt_options=ipopt_options,
            )
            rows.append(_mesh_row(d, objective, fs))
    return rows


def run_free_throw(
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    designs=("antagonistic", "serial"),
    objective: str = "positive",
    n: int = 200,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    ipopt_options: dict | None = None,
    starts: int = 1,
) -> list[FreeThrowResult]:
    """One FreeThrowResult per design (the tracked optimum is solved alongside, from
    ``starts`` initial guesses of k(t): vsaopt.studies.stiffness_starts)."""
    st = stiffness or StiffnessSpec(mode="free")
    mo = motion_spec(traj)
    out = []
    tt = traj.grid(1001)
    th, om, _al = traj.sample(tt)
    # the tracked and the free optimum are solved with the same mesh, bounds and options
    same = {"n": n, "transcription": transcription, "stiffness": st, "ipopt_options": ipopt_options}
    for d in designs:
        tracked = run_one(d, objective, traj, profile, model, starts=starts, **same)
        fs = solve_free(d, objective, traj, profile, model, **same)
        free, reeval = fs.result, fs.reevaluated_energy_J
        save = 100.0 * (tracked.optimal_energy_J - free.energy_J) / abs(tracked.optimal_energy_J)
        out.append(
            FreeThrowResult(
                d,
                objective,
                tracked.optimal_energy_J,
                free.energy_J,
                save,
                free.success and tracked.success,
                free.status,
                free.iterations,
                free.solve_time_s,
                free.totals["balance"],
                free,
                tracked,
                {"t": tt, "theta": th, "theta_d": om, "release_time": traj.release_time},
                reeval,
                mo.accel_max,
                0.5 * model.body.j_before * mo.release_speed**2
                if get_design(d).has_drive_forms and model.serial_drive == "output"
                else None,
                fs.starts_J,
                fs.realizability,
            )
        )
    return out
