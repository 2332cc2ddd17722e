"""Which stiffnesses keep the paper's springs in range along a task: closed form, a proof.

For both two-drive designs (vsaopt.compose.paper_designs) at a stiffness k the springs sit at
m(k) -+ r tau / k, with the mid compression m(k) = S/2 = x = (k / (2 r^2) - b) / (2 a) = alpha k +
beta (alpha = 1 / (4 a r^2) > 0, beta = -b / (2 a); under the paper's secant reading of the serial
preload, eq. (19), alpha = 1 / (2 r^2 k_rate), beta = -k_offset / k_rate: ``mid_line``). With T
the largest |tau| over a phase's points and [lo, hi] the range where a spring pushes and its law
holds, every spring stays in range iff

    alpha k^2 + (beta - lo) k - r T >= 0   and   alpha k^2 + (beta - hi) k + r T <= 0   (k > 0),

(the first: the least compression m - r T / k >= lo; the second: the largest m + r T / k <= hi).
The first holds for k >= k_lo, its positive root; the second between the roots of the second
quadratic, none when its discriminant is negative. The feasible stiffnesses of a phase are that
interval within the decided bounds; when it is empty for some phase no decision keeps the springs
in range: the design is infeasible, a proof (on the re-evaluation's points).
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.compose.evaluate import REFINE
from vsaopt.compose.nlp import K_REF, motion_start
from vsaopt.compose.phases import phase_of
from vsaopt.compose.task import quadrature


def mid_line(face, springs: int = 1, reading=None) -> tuple[float, float]:
    """(alpha, beta) of the springs' mid compression m(k) = alpha k + beta: the face's own
    (vsaopt.compose.paper_designs: the tangent k = 2 r^2 F'(m), or the serial design under the
    paper's secant reading of eq. (19))."""
    return face.mid_line(springs, reading)


def feasible_interval(
    face, peak_torque: float, springs: int = 1, reading=None
) -> tuple[float, float] | None:
    """[k_min, k_max] of the stiffnesses that keep the springs in range at |tau| <= peak_torque
    (module docstring; ``springs`` in parallel on each side; the mid compression of
    ``mid_line`` under the ``reading``), or None when there is none."""
    r = face.r
    lo, hi = face.spring_range_m
    alpha, beta = mid_line(face, springs, reading)
    rt = r * peak_torque
    b1 = beta - lo
    k_lo = (-b1 + math.sqrt(b1 * b1 + 4.0 * alpha * rt)) / (2.0 * alpha)
    b2 = beta - hi
    disc = b2 * b2 - 4.0 * alpha * rt
    if disc < 0:
        return None
    k1, k2 = (-b2 - math.sqrt(disc)) / (2.0 * alpha), (-b2 + math.sqrt(disc)) / (2.0 * alpha)
    a, b = max(k_lo, k1), k2
    return (a, b) if a <= b else None


def phase_peaks(problem, t: np.ndarray, tau: np.ndarray) -> list[float]:
    """The largest |tau| of each stiffness phase (one phase without steps) on the points t."""
    steps = problem.decisions.stiffness_steps_s
    idx = phase_of(t, steps) if steps else np.zeros(t.size, int)
    n = len(steps) + 1 if steps else 1
    return [float(np.max(np.abs(tau[idx == j]), initial=0.0)) for j in range(n)]


def infeasible_phase(problem, face, peaks: list[float]) -> str | None:
    """Why no decided stiffness keeps the springs in range at each phase's peak |tau| (a
    sentence), or None."""
    d = problem.decisions
    for j, peak in enumerate(peaks):
        iv = feasible_interval(face, peak, problem.device.spring_count, problem.reading)
        what = (
            f"phase {j + 1}"
            if d.stiffness_steps_s
            else "the instant of the largest |torque|"
            if d.stiffness == "free"
            else "the motion"
        )
        if iv is None:
            return (
                f"no stiffness keeps every spring in range along {what} (peak |torque| "
                f"{peak:.4g} Nm)"
            )
        a, b = max(iv[0], d.stiffness_min_Nm_per_rad), min(iv[1], d.stiffness_max_Nm_per_rad)
        if a > b:
            return (
                f"the stiffnesses that keep every spring in range along {what}, "
                f"[{iv[0]:.4g}, {iv[1]:.4g}] Nm/rad, miss the decided bounds"
            )
    return None


def _peaks(problem) -> list[float]:
    """Each phase's largest |tau| on the re-evaluation's points (vsaopt.compose.evaluate)."""
    t, _ = quadrature(problem.task, REFINE * problem.mesh.intervals)
    tau = problem.task.joint_torque(problem.task.kinematics(t)).tau
    return phase_peaks(problem, t, tau)


def range_infeasible(problem, face) -> str | None:
    """Why a design of several drives with a decided stiffness cannot keep its springs in
    range (``infeasible_phase`` on the re-evaluation's points), or None (also for the others)."""
    if not hasattr(face, "drives") or problem.decisions.stiffness not in (
        "constant",
        "phases",
        "free",
    ):
        return None  # a free profile: at the instant of the largest |tau| (one phase) too
    if not problem.device.hold_spring_range:
        return None  # the range is checked, not held (spring.hold_range = false)
    if problem.task.n_motion and problem.task.coefficients is None:
        return None  # a decided motion: its torque is not known before the NLP
    return infeasible_phase(problem, face, _peaks(problem))


def pair_starts(problem, face, dv) -> list[dict]:
    """Starts of a design of several drives: in each phase, log-spaced within the stiffnesses
    that keep its springs in range (vsaopt.compose.pair_screen; the screen ran before, so each
    interval meets the decided bounds), the phases at the same fraction of their intervals."""
    d, n = problem.decisions, problem.mesh.starts
    spans = []
    for peak in _peaks(problem):
        iv = feasible_interval(face, peak, problem.device.spring_count, problem.reading)
        if not problem.device.hold_spring_range:  # the range not held: the decided bounds
            iv = (d.stiffness_min_Nm_per_rad, d.stiffness_max_Nm_per_rad)
        lo, hi = iv
        spans.append((max(lo, d.stiffness_min_Nm_per_rad), min(hi, d.stiffness_max_Nm_per_rad)))
    start = motion_start(problem)
    out = []
    for f in (np.arange(n) + 1.0) / (n + 1.0):
        ks = [a * (b / a) ** f for a, b in spans]
        v = {}
        for var in dv:
            if var.name == "compliance":
                v["compliance"] = K_REF / ks[0]
            elif var.name == "stiffness":
                v["stiffness"] = ks[0] / K_REF
            elif var.name.startswith("knot_"):  # a free profile: constant at the start
                v[var.name] = ks[0] / K_REF
            elif var.name.startswith(("ratio_", "capstan_")):  # the middle of their ranges
                v[var.name] = 0.5 * (var.lb + var.ub)
            elif var.name.startswith("motion_"):  # a decided motion: its task's start
                v[var.name] = start[int(var.name.split("_")[1])]
            else:  # stiffness_j of phase j
                v[var.name] = ks[int(var.name.split("_")[1])] / K_REF
        out.append(
            {
                nm: float(np.clip(x, var.lb, var.ub))
                for var in dv
                for nm, x in [(var.name, v[var.name])]
            }
        )
    return out
