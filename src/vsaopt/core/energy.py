"""Named energy conventions: how a discontinuity's work is counted, and how power is summed.

Step-work conventions (``tuning_work_convention``). A piecewise-constant stiffness makes
the preloads jump; so does the inertia drop at the release in the antagonistic drives.
Across a jump at fixed joint angle a drive moves by dq against a spring force F(q) that
changes along the way. The work of the jump is counted as:

* ``exact`` (default): the integral of F dq along the jump, U(x_after) - U(x_before) for a
  spring of energy U; what a continuous-time simulation gives as the step becomes sharp;
* ``zoh-before`` / ``zoh-after``: F held at its value before / after the jump, times dq
  (what a sampled simulator that differentiates the preload gives);
* ``trapezoid``: the mean of both forces times dq (a trapezoidal rule on the duplicated node);
* ``ignore``: jumps do no work (the derivative of a step taken as zero almost everywhere).

Power conventions (``objective``): ``net`` is the paper's signed work, sum of the integral
of P_i; ``positive`` counts only the positive part of each drive's power (motors that
cannot recover energy); ``absolute`` the integral of |P_i|.
"""

from __future__ import annotations

import numpy as np

STEP_CONVENTIONS = ("exact", "zoh-before", "zoh-after", "trapezoid", "ignore")
POWER_CONVENTIONS = ("net", "positive", "absolute")
#: Objectives the OCP can minimise: the power conventions plus the electrical energy.
OBJECTIVES_ALL = (*POWER_CONVENTIONS, "electrical")


def check_step_convention(name: str) -> str:
    """Return name if it is a known step-work convention, else raise ValueError."""
    if name not in STEP_CONVENTIONS:
        raise ValueError(f"tuning_work_convention must be one of {', '.join(STEP_CONVENTIONS)}")
    return name


def jump_work(convention: str, f_before, f_after, dq, exact):
    """Work of a jump of a drive by dq [m] against a force going f_before -> f_after [N].

    ``exact`` is the path integral, supplied by the caller (it needs the spring's energy).
    """
    if convention == "exact":
        return exact
    if convention == "zoh-before":
        return f_before * dq
    if convention == "zoh-after":
        return f_after * dq
    if convention == "trapezoid":
        return 0.5 * (f_before + f_after) * dq
    if convention == "ignore":
        return 0.0 * dq
    raise ValueError(f"unknown tuning_work_convention {convention!r}")


def stieltjes_increments(force: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Trapezoidal increments of the work integral of F dq on consecutive nodes, shape (n-1,)."""
    return 0.5 * (force[1:] + force[:-1]) * np.diff(position)


def total(increments: np.ndarray, power_convention: str) -> float:
    """Sum work increments [J] under a power convention (net, positive, absolute)."""
    if power_convention == "net":
        return float(np.sum(increments))
    if power_convention == "positive":
        return float(np.sum(np.maximum(increments, 0.0)))
    if power_convention == "absolute":
        return float(np.sum(np.abs(increments)))
    raise ValueError(f"objective must be one of {', '.join(POWER_CONVENTIONS)}")
