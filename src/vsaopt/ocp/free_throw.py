"""The free throw (issue 3, item 5): motion and stiffness optimised together.

Beyond the paper: the elbow motion is no longer imposed. theta, theta_d are differential
states and the acceleration a an algebraic variable (builders, ``OcpSpec.motion``), the
stiffness a state with rate control as in vsaopt.ocp.optimal. Boundary conditions:

* rest in the loading posture at t_start: theta = theta_human(t_start), theta_d = 0;
* the human release speed at the release (0.225 s): theta_d = theta_d_human(release),
  so the ball carries off the same energy; the inertia drops there, theta and theta_d
  stay continuous;
* rest at t_end (the human window's end): theta_d = 0;
* joint limits: the human throw's own range of motion [min, max] of theta_human, and
  |a| <= 2 x the human's peak |theta_dd| (motion_spec(accel_factor=2)).

The energy is compared with the tracked-trajectory optimum (motion imposed, stiffness
free) under the same objective. No independent closed-form re-evaluation is made here:
vsaopt.evaluate needs a Trajectory with exact derivatives, which the collocated motion
provides only at its points.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vsaopt.evaluate import Model
from vsaopt.ocp.builders import FreeMotionSpec, OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.optimal import OptimalResult, _json_default, run_one
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.stiffness import StiffnessProfile
from vsaopt.trajectory import Trajectory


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

    def row(self) -> dict:
        h = self.free.histories
        return {
            "design": self.design,
            "objective": self.objective,
            "tracked_energy_J": self.tracked_energy_J,
            "free_energy_J": self.free_energy_J,
            "baseline_energy_J": self.tracked.baseline_energy_J,
            "saving_vs_tracked_pct": self.saving_vs_tracked_pct,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "n_intervals": self.free.n,
            "tracked_status": self.tracked.status,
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
) -> list[FreeThrowResult]:
    """One FreeThrowResult per design (the tracked optimum is solved alongside)."""
    st = stiffness or StiffnessSpec(mode="free")
    mo = motion_spec(traj)
    out = []
    tt = traj.grid(1001)
    th, om, _al = traj.sample(tt)
    for d in designs:
        tracked = run_one(
            d,
            objective,
            traj,
            profile,
            model,
            n=n,
            transcription=transcription,
            stiffness=st,
            ipopt_options=ipopt_options,
        )
        spec = OcpSpec(d, objective, transcription, n, stiffness=st, motion=mo, drives="eliminated")
        built = build_problem(spec, traj, model, profile=profile)
        opts = {"max_iter": 3000} | dict(ipopt_options or {})
        free = solve(built, ipopt_options=opts, warm_start=None)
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
            )
        )
    return out


def write_free_throw(
    results: list[FreeThrowResult], out_dir: str | Path, *, meta: dict | None = None
) -> None:
    """table.md, table.csv, results.json and free_throw.png under out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in results]
    cols = [
        "design",
        "objective",
        "baseline_energy_J",
        "tracked_energy_J",
        "free_energy_J",
        "saving_vs_tracked_pct",
        "status",
        "iterations",
        "solve_time_s",
    ]
    with (out / "table.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([r[c] for c in cols])
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append(
            "| "
            + " | ".join(f"{r[c]:.3f}" if isinstance(r[c], float) else str(r[c]) for c in cols)
            + " |"
        )
    (out / "table.md").write_text("\n".join(lines) + "\n")
    figs = _plot(results, out) if results else []
    doc = {"results": rows, "figures": figs, "meta": meta or {}}
    (out / "results.json").write_text(json.dumps(doc, indent=2, default=_json_default) + "\n")


def _plot(results: list[FreeThrowResult], out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    hu = results[0].human
    axes[0].plot(hu["t"], hu["theta"], "k--", label="human (reconstructed)")
    axes[1].plot(hu["t"], hu["theta_d"], "k--", label="human (reconstructed)")
    for r in results:
        h = r.free.histories
        axes[0].plot(h["t"], h["theta"], label=f"free throw, {r.design}")
        axes[1].plot(h["t"], h["theta_d"], label=f"free throw, {r.design}")
        axes[2].plot(h["t"], h["k"], label=f"free throw, {r.design}")
        ht = r.tracked.optimal.histories
        axes[2].plot(ht["t"], ht["k"], ":", label=f"tracked optimum, {r.design}")
    for ax in axes:
        ax.axvline(hu["release_time"], color="0.7", lw=0.8)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("theta [rad]")
    axes[1].set_ylabel("theta_d [rad/s]")
    axes[2].set_ylabel("k_tors [Nm/rad]")
    axes[2].set_xlabel("t [s]")
    axes[0].set_title(f"free throw vs human motion ({results[0].objective})")
    from vsaopt.figures import save

    save(fig, out, "free_throw")  # PNG and PDF, deterministic metadata
    return ["free_throw.png"]
