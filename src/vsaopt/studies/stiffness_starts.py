"""Deterministic starts of an optimal-stiffness OCP (issue 22, item 2).

With the motion imposed the optimal stiffness is still a nonconvex NLP (the positive part
of the power, the electrical objective's regeneration and friction): from one initial
guess Ipopt reaches one local optimum, and which one can change with the last bits of
the arithmetic (another machine's BLAS and SIMD paths). ``ocp.starts`` > 1 solves each
OCP from that many initial guesses of k(t), all on the mesh of the first guess, keeps the
earliest start whose converged energy is the lowest to SAME_ENERGY_REL, and reports the
energies of all of them: their spread is part of the result. (Starts that reach the same
energy may still differ where the energy hardly depends on a variable, e.g. how fast a
drive ramps: which of them is kept must not hang on the last bits of their energies.)

The guesses, in order: the given profile (Table I; the single start when ``starts`` = 1),
and that profile moved halfway toward the constant stiffness at its start value (less
modulation), halfway toward the constant at its largest value (stiffer), then a quarter
of the way toward each. No random numbers: the same starts on every machine. Measured on
optimal-stiffness-losses (antagonistic, electrical): twelve such blends reach local
optima spread over 0.03 J (2e-4 relative) on each machine, and which one a start
reaches changes with the machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.core.solver_options import MAX_STIFFNESS_STARTS
from vsaopt.ocp.builders import OcpSpec, build_problem, default_mesh
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory
from vsaopt.studies.multistart import spread, status_summary

#: Converged starts whose energies agree to this (relative) reach the same energy (Ipopt's
#: tolerance leaves about 1e-9): the earliest of them is kept.
SAME_ENERGY_REL = 1e-6

#: The guesses of ``guess_profiles`` in order: (name, toward which constant, how far).
BLENDS = (
    ("given profile", "start", 0.0),
    ("halfway to constant at its start", "start", 0.5),
    ("halfway to constant at its largest", "largest", 0.5),
    ("a quarter to constant at its start", "start", 0.25),
    ("a quarter to constant at its largest", "largest", 0.25),
)
GUESSES = tuple(name for name, _k, _w in BLENDS)


def blended(profile: StiffnessProfile, k: float, w: float) -> StiffnessProfile:
    """(1 - w) * profile + w * k, exactly: the same times and kind, the values blended
    and a cubic Hermite's slopes scaled by 1 - w."""
    return StiffnessProfile(
        profile.times,
        tuple((1.0 - w) * v + w * k for v in profile.values),
        kind=profile.kind,
        slopes=tuple((1.0 - w) * d for d in profile.slopes),
    )


def guess_profiles(profile: StiffnessProfile, starts: int) -> tuple[StiffnessProfile, ...]:
    """The first ``starts`` initial guesses of k(t) (module doc) over the profile's span."""
    if not 1 <= starts <= MAX_STIFFNESS_STARTS:
        raise ValueError(f"starts must be an integer in [1, {MAX_STIFFNESS_STARTS}]")
    t0, t1 = profile.times[0], profile.times[-1]
    first = float(profile.value(np.array([t0]), "right")[0])
    top = max(float(np.max(profile.value(np.linspace(t0, t1, 4001)))), max(profile.values))
    target = {"start": first, "largest": top}
    return tuple(blended(profile, target[k], w) if w else profile for _n, k, w in BLENDS[:starts])


@dataclass(frozen=True)
class StartOutcome:
    """One start's solve: which guess, Ipopt's status, its energy [J] if it converged."""

    guess: str
    success: bool
    status: str
    energy_J: float | None
    iterations: int


@dataclass(frozen=True)
class Starts:
    """Every start of one OCP and the one kept (its index; the first if none converged)."""

    outcomes: tuple[StartOutcome, ...]
    kept: int

    @property
    def converged(self) -> list[float]:
        return [o.energy_J for o in self.outcomes if o.energy_J is not None]

    def same_energy_as_kept(self) -> list[int]:
        """The other converged starts whose energy equals the kept one's (to
        SAME_ENERGY_REL): other minimisers of the same energy, if they differ."""
        kept = self.outcomes[self.kept].energy_J
        return [
            i
            for i, o in enumerate(self.outcomes)
            if i != self.kept
            and o.energy_J is not None
            and kept is not None
            and abs(o.energy_J - kept) <= SAME_ENERGY_REL * abs(kept)
        ]

    @property
    def spread_J(self) -> float | None:
        """max - min of the converged starts' energies [J] (None: none converged)."""
        return spread(self.converged)

    def to_dict(self) -> dict:
        """The record's multi-start fields."""
        return {
            "starts": len(self.outcomes),
            "converged_starts": len(self.converged),
            "kept_start": self.outcomes[self.kept].guess,
            "start_energies_J": [o.energy_J for o in self.outcomes],
            "start_statuses": status_summary(o.status for o in self.outcomes),
            "spread_J": self.spread_J,
        }


def kept_start(energies: list[float | None]) -> int:
    """The index of the earliest start whose energy is the lowest to SAME_ENERGY_REL (None:
    that start did not converge); 0 when none converged."""
    ok = [e for e in energies if e is not None]
    if not ok:
        return 0
    low = min(ok)
    return next(
        i for i, e in enumerate(energies) if e is not None and e - low <= SAME_ENERGY_REL * abs(low)
    )


def solve_from_starts(
    spec: OcpSpec,
    traj: Trajectory,
    model: Model,
    profile: StiffnessProfile,
    starts: int,
    *,
    ipopt_options: dict | None = None,
    jit: bool = False,
    warm_start: OcpResult | None = None,
) -> tuple[OcpResult, Starts, tuple[OcpResult, ...]]:
    """The free-stiffness OCP ``spec`` solved from each guess of ``guess_profiles`` on the
    given profile's mesh (``warm_start`` for the first only): the kept result, the
    outcomes (None for a single start: the solve of old, nothing to report), and every
    start's result (in the order of the guesses)."""
    mesh = default_mesh(spec, traj, profile)
    results = tuple(
        solve(
            build_problem(spec, traj, model, profile=guess, mesh=mesh),
            ipopt_options=ipopt_options,
            jit=jit,
            warm_start=warm_start if i == 0 else None,
        )
        for i, guess in enumerate(guess_profiles(profile, starts))
    )
    kept = kept_start([r.energy_J if r.success else None for r in results])
    outcomes = tuple(
        StartOutcome(name, r.success, r.status, r.energy_J if r.success else None, r.iterations)
        for name, r in zip(GUESSES, results, strict=False)
    )
    return results[kept], (Starts(outcomes, kept) if starts > 1 else None), results
