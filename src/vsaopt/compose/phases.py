"""A stiffness in phases: piecewise constant between step times, imposed or decided per phase.

The paper's baseline (Section V.A, Table I) holds one stiffness per phase of the throw: phase 1
from the window's start to the torque peak, phase 2 to the torque's zero, phase 3 to the end (the
paper does not say which stiffness holds before phase 1 or after the torque minimum: phase 1 and
phase 3 are extended, as vsaopt.physics.stiffness does). Only the paper's variable-stiffness designs
can follow it (antagonistic, serial: vsaopt.compose.paper_designs); a sea's or a pea's spring is one
spring.

Each step time is a break of the task's quadrature (vsaopt.compose.task.quadrature), so the points
before and after a step are the left and right limits; within a phase dk/dt = 0 and the faces'
constant-stiffness relations hold. At a step the drives jump at a fixed joint state; the work of
each drive's jump is exact (``jump_works``): the antagonistic drive i changes only its own spring,
U(x_i+) - U(x_i-); the serial drives move along the path that holds the torque T (the tuning drive
2 U(x+) - 2 U(x-) - T^2/2 (c+ - c-), the input pulley T^2 (c+ - c-), c = 1/k; their sum is the
change of the springs' energy, vsaopt.physics.actuators.serial.input_drive_jump_work). An
activation acts on each jump's work as on each drive's power (a positive part per drive).

An imposed piecewise-linear stiffness (``decisions.stiffness_breakpoints_s`` and
``stiffness_breakpoints_Nm_per_rad``, the kind-based motion's ``stiffness_form = "breakpoints"``)
is the free profile's form (vsaopt.compose.profile) with its knot values given: the knots are the
window's ends and the breakpoints inside it, the values there interpolated (held at the first
and last value outside the breakpoints), each knot interval a segment of the quadrature.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vsaopt.compose.profile import knots
from vsaopt.compose.task import right_limits
from vsaopt.core.errors import InputError


def steps_of(task, given) -> tuple[float, ...]:
    """The step times: the given ones, else the throw's torque peak and zero (Section V.A)."""
    if given is not None:
        return tuple(float(x) for x in given)
    events = getattr(task, "events", None)
    if events is None:
        raise InputError(
            "decisions.stiffness_steps_s is required with stiffness phases on a task other "
            "than the throw (an increasing list of times [s])"
        )
    return (events["torque_peak"], events["torque_zero"])


def check(dec, raw_dec: dict, faces, task, where: str, intervals: int):
    """The decisions and the task with its phases' steps (a break of its quadrature), or with a
    free profile's knots (vsaopt.compose.profile), or the problem unchanged; InputError naming
    the key otherwise."""
    if dec.stiffness_rate_max_Nm_per_rad_s is not None and dec.stiffness != "free":
        raise InputError(
            f"{where}: decisions.stiffness_rate_max_Nm_per_rad_s has no effect: the stiffness "
            "is not 'free'"
        )
    if dec.stiffness == "free":
        return _free(dec, raw_dec, faces, task, where, intervals)
    if dec.stiffness_breakpoints_s is not None or dec.stiffness_breakpoints_Nm_per_rad is not None:
        return _breakpoints(dec, raw_dec, faces, task, where)
    phased = dec.stiffness == "phases" or dec.stiffness_phases_Nm_per_rad is not None
    if not phased:
        if dec.stiffness_steps_s is not None:
            raise InputError(f"{where}: decisions.stiffness_steps_s has no effect: no phases")
        return dec, task
    fixed = [f.name for f in faces if "stiffness" in f.parameters and not hasattr(f, "drives")]
    if fixed:
        raise InputError(
            f"{where}: decisions.stiffness: {fixed[0]} has one spring of one stiffness "
            "(phases: antagonistic, serial)"
        )
    if dec.stiffness == "phases" and dec.stiffness_phases_Nm_per_rad is not None:
        raise InputError(
            f"{where}: decisions.stiffness_phases_Nm_per_rad has no effect: the phases are decided"
        )
    if dec.stiffness == "constant":
        raise InputError(
            f"{where}: decisions.stiffness_phases_Nm_per_rad has no effect: stiffness is "
            "'constant' (expected 'data' to impose the phases, or 'phases' to decide them)"
        )
    if "stiffness_Nm_per_rad" in raw_dec:
        raise InputError(f"{where}: decisions.stiffness_Nm_per_rad has no effect: phases")
    try:
        steps = steps_of(task, dec.stiffness_steps_s)
    except InputError as e:
        raise InputError(f"{where}: {e}") from None
    t0, t1 = task.window
    if not all(t0 < s < t1 for s in steps):
        raise InputError(
            f"{where}: decisions.stiffness_steps_s must lie inside the window ({t0:g}, {t1:g}) s"
        )
    values = dec.stiffness_phases_Nm_per_rad
    if values is not None and len(values) != len(steps) + 1:
        raise InputError(
            f"{where}: decisions.stiffness_phases_Nm_per_rad: expected {len(steps) + 1} "
            f"values (one more than the {len(steps)} steps), got {len(values)}"
        )
    if values is not None:
        dec = replace(dec, stiffness_phases_Nm_per_rad=tuple(float(v) for v in values))
    return replace(dec, stiffness_steps_s=steps), replace(task, steps=steps)


def _free(dec, raw_dec: dict, faces, task, where: str, intervals: int):
    fixed = [f.name for f in faces if "stiffness" in f.parameters and not hasattr(f, "drives")]
    if fixed:
        raise InputError(
            f"{where}: decisions.stiffness: {fixed[0]} has one spring of one stiffness "
            "(a free profile: antagonistic, serial)"
        )
    for key in ("stiffness_phases_Nm_per_rad", "stiffness_steps_s", "stiffness_Nm_per_rad"):
        if key in raw_dec:
            raise InputError(f"{where}: decisions.{key} has no effect: the profile is free")
    if not hasattr(task, "steps"):
        raise InputError(f"{where}: decisions.stiffness: a free profile needs an imposed motion")
    kn = knots(task, intervals)
    return replace(dec, stiffness_knots_s=kn), replace(task, steps=kn[1:-1])


def _breakpoints(dec, raw_dec: dict, faces, task, where: str):
    """An imposed piecewise-linear stiffness (module docstring): the decisions with its knots
    and knot values, the task with the knots as breaks; InputError naming the key otherwise."""
    times, values = dec.stiffness_breakpoints_s, dec.stiffness_breakpoints_Nm_per_rad
    if times is None or values is None:
        key = "stiffness_breakpoints_Nm_per_rad" if values is None else "stiffness_breakpoints_s"
        raise InputError(f"{where}: decisions.{key} is required with the other breakpoint key")
    if len(times) != len(values):
        raise InputError(
            f"{where}: decisions.stiffness_breakpoints_Nm_per_rad: expected {len(times)} values "
            f"(one per time of stiffness_breakpoints_s), got {len(values)}"
        )
    if dec.stiffness != "data":
        raise InputError(
            f"{where}: decisions.stiffness_breakpoints_s has no effect: the stiffness is "
            f"{dec.stiffness!r} (expected 'data' to impose the breakpoints)"
        )
    for key in ("stiffness_phases_Nm_per_rad", "stiffness_steps_s", "stiffness_Nm_per_rad"):
        if key in raw_dec:
            raise InputError(
                f"{where}: decisions.{key} has no effect: the stiffness is imposed at breakpoints"
            )
    fixed = [f.name for f in faces if "stiffness" in f.parameters and not hasattr(f, "drives")]
    if fixed:
        raise InputError(
            f"{where}: decisions.stiffness_breakpoints_s: {fixed[0]} has one spring of one "
            "stiffness (a stiffness profile: antagonistic, serial)"
        )
    if not hasattr(task, "steps") or getattr(task, "events", None) is not None:
        raise InputError(
            f"{where}: decisions.stiffness_breakpoints_s: an imposed profile needs an imposed "
            "motion (task.kind = 'motion')"
        )
    t0, t1 = task.window
    inside = [float(s) for s in times if t0 < s < t1]
    if not inside and not (times[0] <= t0 and times[-1] >= t1):
        raise InputError(
            f"{where}: decisions.stiffness_breakpoints_s must reach into the window "
            f"({t0:g}, {t1:g}) s"
        )
    kn = (float(t0), *inside, float(t1))
    kv = tuple(float(v) for v in np.interp(kn, times, values))
    out = replace(
        dec,
        stiffness_knots_s=kn,
        stiffness_knot_values_Nm_per_rad=kv,
        stiffness_breakpoints_s=tuple(float(x) for x in times),
        stiffness_breakpoints_Nm_per_rad=tuple(float(v) for v in values),
    )
    return out, replace(task, steps=tuple(inside))


def phase_of(t: np.ndarray, steps: tuple[float, ...]) -> np.ndarray:
    """The phase index of each point (a step time: left limit, then right)."""
    t = np.asarray(t, float)
    s = np.asarray(steps)
    return np.where(
        right_limits(t), np.searchsorted(s, t, side="right"), np.searchsorted(s, t, side="left")
    )


def stiffness_at(t: np.ndarray, steps, values):
    """k at each point (numpy) or a CasADi column when the values are symbols."""
    idx = phase_of(t, steps)
    if all(isinstance(v, int | float | np.floating) for v in values):
        return np.asarray(values, float)[idx]
    import casadi as ca

    return sum(ca.DM((idx == j).astype(float)) * v for j, v in enumerate(values))


def jump_pairs(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) indices of every repeated time (the task's breaks and the steps)."""
    i = np.nonzero(right_limits(np.asarray(t, float)))[0]
    return i - 1, i


def jump_works(face, m, jt, p: dict, left: np.ndarray, right: np.ndarray) -> list:
    """Each drive's exact work at each repeated time (module docstring), in the face's drive
    order; zero where nothing steps (x, c and the torque are continuous there): a design of
    several drives its own (vsaopt.compose.paper_designs, ``jumps``); a design of one drive
    (vsaopt.compose.designs, ``m`` its DriveMotion) moves its one spring at a fixed joint state
    where the torque steps (a release, vsaopt.compose.task), its work the change of the spring's
    energy: c/2 (tau+^2 - tau-^2) for a sea, zero for a rigid drive or a pea (theta is
    continuous)."""
    if hasattr(face, "jumps"):
        return face.jumps(m, jt, p, left, right)
    e = m.spring_energy
    return [e[right] - e[left]]
