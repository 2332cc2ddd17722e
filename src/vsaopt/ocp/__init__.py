"""Direct-collocation optimal control of both actuators, in CasADi/Ipopt (issue 3).

Layers: ``mesh`` (nodes on every discontinuity, duplicated), ``collocation``
(trapezoidal / Hermite-Simpson, physics-free), ``builders`` (the paper's physics from
vsaopt.physics.actuators placed on the mesh: variables, constraints, objectives; NLP layout in
its docstring) with ``drives`` (each design's drive positions and forces on a segment)
and ``works`` (powers, works, jumps, impulses and their objective terms), ``nlp`` (the
variable/constraint collector and the slack formulations), ``solve`` (Ipopt, status,
warm start, JIT). The studies built on it (optimal stiffness, free motion, the
baseline-OCP agreement and mesh convergence) live in vsaopt.studies. Nothing here writes a
file: vsaopt.reports does.

API for the CLI
---------------
``solve_baseline_ocp(design, traj, profile, model, *, objective='net',
transcription='hermite-simpson', n=200, ipopt_options=None, raise_on_failure=False)``
    -> OcpResult: the stiffness fixed to ``profile`` (Table I), the trajectory imposed;
    ``energy_J`` under ``objective``, ``status``, ``iterations``, ``success``,
    ``solve_time_s``, ``build_time_s``, ``totals`` (energies under every convention,
    energy ``balance``), ``histories`` (numpy arrays: t, k, theta..., power_t, power_*).

``vsaopt.studies.optimal.run_optimal_stiffness(traj, profile, model, *, designs, objectives, n,
losses=None,
transcription='hermite-simpson', stiffness=None, ipopt_options=None, jit=False)``
    -> list[OptimalResult] (baseline_energy_J, optimal_energy_J, saving_pct, status,
    iterations, solve_time_s, reevaluated_energy_J, balance, baseline/optimal OcpResult);
    vsaopt.reports.optimal.write_optimal_stiffness(results, out_dir) writes them.

``vsaopt.studies.free_throw.run_free_throw(traj, profile, model, *, designs, objective='positive',
n=200, ...)``
    -> list[FreeThrowResult] (tracked_energy_J, free_energy_J, saving_vs_tracked_pct,
    status, iterations, free/tracked results): motion and stiffness optimised together
    (vsaopt.studies.free_throw); vsaopt.reports.free_throw.write_free_throw writes them.

Publishing: ``vsaopt solve optimal-stiffness``, ``vsaopt solve free-throw`` (or
``vsaopt publish``) and ``python tests/benchmarks/bench_ocp.py --out results/benchmarks``.

A result with ``success=False`` is a failed solve: the caller must turn it into exit
code 1 (or pass raise_on_failure=True to get vsaopt.core.errors.SolverFailed).
"""

from __future__ import annotations

from vsaopt.ocp.builders import FreeMotionSpec, OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.physics.losses import ActuatorLosses, MotorLosses
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory

__all__ = [
    "ActuatorLosses",
    "FreeMotionSpec",
    "MotorLosses",
    "OcpResult",
    "OcpSpec",
    "StiffnessSpec",
    "build_problem",
    "solve",
    "solve_baseline_ocp",
]


def solve_baseline_ocp(
    design: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    objective: str = "net",
    transcription: str = "hermite-simpson",
    n: int = 200,
    ipopt_options: dict | None = None,
    losses: ActuatorLosses | None = None,
    raise_on_failure: bool = False,
) -> OcpResult:
    """The baseline as an OCP: stiffness fixed to ``profile``, trajectory imposed.

    With the motion and the stiffness imposed, the NLP is square (BuiltProblem.square:
    the drives follow from the constraints): Ipopt's Newton steps on g = 0 then do not
    depend on the Lagrangian's Hessian, and a quasi-Newton one (``limited-memory``) spares
    the setup its symbolic second derivatives (most of a check's time)."""
    spec = OcpSpec(design, objective, transcription, n, losses=losses)
    built = build_problem(spec, traj, model, profile=profile)
    if built.square:
        ipopt_options = {"hessian_approximation": "limited-memory"} | dict(ipopt_options or {})
    return solve(built, ipopt_options=ipopt_options, raise_on_failure=raise_on_failure)
