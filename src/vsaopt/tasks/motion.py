"""A user's motion as a task: any CSV joint trajectory, constant inertia, a user's stiffness.

The motion is imposed (samples read and differentiated by vsaopt.physics.trajectory); the
inertia is the body's with the ball held, J = J_forearm + J_hand + J_ball (Section IV's
point masses, eq. (12) T = J theta_dd), unless ``[motion] release_time`` is given, when it
drops to J_forearm + J_hand there. There is no throw: no release unless one is given, no
phase identification, and no published number to compare with. The stiffness profile is
the user's: one value (constant), several with their phase boundaries (piecewise constant,
``stiffness_form = "phases"``) or values at breakpoints (piecewise linear,
``"breakpoints"``, held at the first and last value outside them).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.core.fields import check_section, choice, custom, got, is_number
from vsaopt.core.params import BodyParams
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory, load_csv

#: Longest stiffness list of a motion, and the largest time [s] a motion setting may give.
STIFFNESS_VALUES_MAX = 100
TIME_MAX = 100.0
#: Largest half window of the derivatives' local fits, and most samples of an example CSV.
HALF_WINDOW_MAX = 50
SAMPLES_MAX = 1_000_000


def _values_check(v: Any) -> bool:
    return (
        isinstance(v, list | tuple)
        and 1 <= len(v) <= STIFFNESS_VALUES_MAX
        and all(is_number(x, 0.0, 1e5) for x in v)
    )


def _times_check(v: Any) -> bool:
    return (
        isinstance(v, list | tuple)
        and len(v) <= STIFFNESS_VALUES_MAX
        and all(is_number(x, -TIME_MAX, TIME_MAX, strict=False) for x in v)
        and all(b > a for a, b in zip(v, v[1:], strict=False))
    )


def _floats(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class MotionParams:
    """[motion]: the task of a user's motion (kind ``motion``); times [s], stiffness
    [Nm/rad]."""

    release_time: float | None = custom(
        None,
        f"a number in [-{TIME_MAX:g}, {TIME_MAX:g}] [s]",
        lambda v: is_number(v, -TIME_MAX, TIME_MAX, strict=False),
        "time the ball leaves the hand (unset: the ball is held throughout)",
        from_toml=float,
    )
    stiffness: tuple[float, ...] = custom(
        (250.0,),
        f"a list of 1 to {STIFFNESS_VALUES_MAX} numbers > 0 and <= 1e+05 [Nm/rad]",
        _values_check,
        "joint stiffness the designs follow: one value, or one per phase or breakpoint",
        to_toml=list,
        from_toml=_floats,
    )
    stiffness_times: tuple[float, ...] = custom(
        (),
        f"an increasing list of at most {STIFFNESS_VALUES_MAX} times [s]",
        _times_check,
        "phases: the boundaries between them (one fewer than the values); breakpoints: "
        "the time of each value",
        to_toml=list,
        from_toml=_floats,
    )
    stiffness_form: str = choice(
        "phases", ("phases", "breakpoints"), "piecewise constant phases, or linear breakpoints"
    )

    def __post_init__(self) -> None:
        check_section(self, "motion")
        n, m = len(self.stiffness), len(self.stiffness_times)
        need = n - 1 if self.stiffness_form == "phases" else n
        if m != need:
            what = "one fewer than" if self.stiffness_form == "phases" else "as many as"
            raise InputError(
                f"motion.stiffness_times must hold {what} motion.stiffness ({need} times for "
                f'{n} values, stiffness_form = "{self.stiffness_form}"), got {m}'
            )


@dataclass(frozen=True)
class MotionTask:
    """A user's CSV motion (see the module docstring)."""

    csv: Path
    params: MotionParams
    half_window: int = 3
    kind: str = "motion"

    def __post_init__(self) -> None:
        if not isinstance(self.csv, str | os.PathLike) or not os.fspath(self.csv):
            raise InputError(f"MotionTask csv must be a non-empty path, got {got(self.csv)}")
        object.__setattr__(self, "csv", Path(self.csv))
        if not isinstance(self.params, MotionParams):
            raise InputError(f"MotionTask params must be a MotionParams, got {got(self.params)}")
        hw = self.half_window
        if isinstance(hw, bool) or not isinstance(hw, int) or not 1 <= hw <= HALF_WINDOW_MAX:
            raise InputError(
                f"MotionTask half_window must be an integer in 1..{HALF_WINDOW_MAX}, got {got(hw)}"
            )
        if self.kind != "motion":
            raise InputError(f"MotionTask kind must be 'motion', got {got(self.kind)}")

    @property
    def release_time(self) -> float:
        """The release [s], or +inf: the ball held throughout."""
        r = self.params.release_time
        return math.inf if r is None else r

    def trajectory(self, body: BodyParams) -> Trajectory:
        """The motion read from the CSV (its window: the samples' first and last time)."""
        return load_csv(self.csv, release_time=self.release_time, half_window=self.half_window)

    def inertia(self, body: BodyParams) -> dict[str, float]:
        """J [kg m^2] before and after the release (equal when the ball is held)."""
        held = self.params.release_time is None
        return {"before": body.j_before, "after": body.j_before if held else body.j_after}

    def profile(self, traj: Trajectory) -> StiffnessProfile:
        """The user's stiffness over the motion's window."""
        p = self.params
        t0, t1 = traj.t_start, traj.t_end
        if p.stiffness_form == "phases":
            inner = p.stiffness_times
            if inner and not (t0 < inner[0] and inner[-1] < t1):
                raise InputError(
                    f"motion.stiffness_times must lie inside the motion's window "
                    f"({t0:g} .. {t1:g} s) for phases, got {list(inner)}"
                )
            return StiffnessProfile((t0, *inner, t1), p.stiffness)
        times, values = np.asarray(p.stiffness_times), np.asarray(p.stiffness)
        inside = (times > t0) & (times < t1)
        grid = (t0, *times[inside].tolist(), t1)
        return StiffnessProfile(
            tuple(float(t) for t in grid),
            tuple(float(v) for v in np.interp(grid, times, values)),
            kind="piecewise_linear",
        )

    def references(self) -> dict:
        """No published number judges a user's motion."""
        return {}

    def to_dict(self, body: BodyParams, traj: Trajectory) -> dict:
        """The JSON ``task`` entry."""
        j = self.inertia(body)
        p = self.params
        out = {
            "kind": self.kind,
            "source": self.csv.name,
            "window_s": [traj.t_start, traj.t_end],
            "inertia_kg_m2": j["before"],
            "stiffness_form": p.stiffness_form,
            "stiffness_Nm_per_rad": list(p.stiffness),
            "stiffness_times_s": list(p.stiffness_times),
        }
        if p.release_time is not None:  # only then has the motion a release at all
            out |= {"release_time_s": p.release_time, "inertia_after_release_kg_m2": j["after"]}
        return out


def minimum_jerk(t, amplitude: float, duration: float):
    """theta(t) = A (10 s^3 - 15 s^4 + 6 s^5), s = t / T clipped to [0, 1] [rad]: a smooth
    rest-to-rest motion (Flash & Hogan 1985), peak speed 15 A / (8 T) at t = T / 2."""
    s = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return amplitude * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def write_minimum_jerk_csv(
    path: str | Path, *, amplitude: float = 1.5, duration: float = 0.5, samples: int = 201
) -> Path:
    """A minimum-jerk flexion as a trajectory CSV (t_s, theta_rad): the example motion of
    problems/motion.toml (``python -m vsaopt.tasks.motion PATH`` writes it). InputError
    naming the argument of a bad value, before anything is written."""
    if not isinstance(path, str | os.PathLike) or not os.fspath(path):
        raise InputError(f"write_minimum_jerk_csv path must be a non-empty path, got {got(path)}")
    if not is_number(amplitude, -1e3, 1e3, strict=False):
        raise InputError(
            f"write_minimum_jerk_csv amplitude must be a number in [-1000, 1000] [rad], "
            f"got {got(amplitude)}"
        )
    if not is_number(duration, 0.0, TIME_MAX):
        raise InputError(
            f"write_minimum_jerk_csv duration must be a number > 0 and <= {TIME_MAX:g} [s], "
            f"got {got(duration)}"
        )
    if isinstance(samples, bool) or not isinstance(samples, int) or not 7 <= samples <= SAMPLES_MAX:
        raise InputError(
            f"write_minimum_jerk_csv samples must be an integer in 7..{SAMPLES_MAX} (a "
            f"trajectory needs at least 7 rows), got {got(samples)}"
        )
    t = np.linspace(0.0, duration, samples)
    rows = "\n".join(
        f"{a:.10g},{b:.10g}" for a, b in zip(t, minimum_jerk(t, amplitude, duration), strict=True)
    )
    path = Path(path)
    path.write_text("t_s,theta_rad\n" + rows + "\n")
    return path


if __name__ == "__main__":
    import sys

    write_minimum_jerk_csv(sys.argv[1] if len(sys.argv) > 1 else "flexion.csv")
