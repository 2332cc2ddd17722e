"""Closed-form evaluation of both designs along a trajectory (Section IV, Figs. 11-13).

The paper's simulators: given theta(t) and k_tors(t), the antagonistic drives follow
eqs. (8)-(9) and the serial preload eq. (19); the works are eqs. (20)-(25). Here they are
evaluated on a fine grid whose nodes fall on every discontinuity (stiffness steps and the
release), duplicated there so that each side's limit is kept; the work of a jump follows
a named step-work convention (vsaopt.energy). Work integrals are trapezoidal Stieltjes
sums of F dq, second-order accurate; kinetic and elastic energies are exact nodal values,
so the energy identities test the integration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vsaopt.actuators import antagonistic as ant
from vsaopt.actuators import serial as ser
from vsaopt.energy import POWER_CONVENTIONS, check_step_convention, jump_work, stieltjes_increments
from vsaopt.energy import total as total_work
from vsaopt.params import ActuatorParams, BodyParams
from vsaopt.spring import SpringLaw, paper_law
from vsaopt.stiffness import StiffnessProfile
from vsaopt.trajectory import Trajectory

DESIGNS = ("antagonistic", "serial")
SERIAL_DRIVES = ("output", "input")


@dataclass(frozen=True)
class Model:
    """Everything the evaluation needs besides the motion and the stiffness."""

    body: BodyParams = field(default_factory=BodyParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    law: SpringLaw = field(default_factory=paper_law)
    tuning_work_convention: str = "exact"
    serial_drive: str = "output"

    def __post_init__(self) -> None:
        check_step_convention(self.tuning_work_convention)
        if self.serial_drive not in SERIAL_DRIVES:
            raise ValueError(f"serial_drive must be one of {', '.join(SERIAL_DRIVES)}")


@dataclass(frozen=True)
class Evaluation:
    """Histories (arrays of shape (n,), nodes duplicated at jumps) and totals of one design.

    ``increments`` maps each drive to its work per interval, shape (n-1,) [J].
    """

    design: str
    history: dict
    increments: dict
    totals: dict
    spring_range: dict


def _segments(traj: Trajectory, profile: StiffnessProfile, n: int):
    """Time nodes per segment between discontinuities, and each segment's side flags."""
    cuts = {traj.t_start, traj.t_end}
    if traj.t_start < traj.release_time < traj.t_end:
        cuts.add(traj.release_time)
    cuts |= {s for s in profile.steps if traj.t_start < s < traj.t_end}
    # and its corners (kinks of a piecewise-linear k), where the drive velocities jump
    cuts |= {s for s in profile.corners if traj.t_start < s < traj.t_end}
    # the motion's own events (kinks of theta_dd) too, so each segment is smooth
    cuts |= {float(v) for v in traj.events.values() if traj.t_start < v < traj.t_end}
    cuts = sorted(cuts)
    span = traj.t_end - traj.t_start
    segs = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        m = max(4, int(round(n * (b - a) / span)) + 1)
        segs.append(np.linspace(a, b, m))
    return segs


def _sample_segment(traj, profile, body, tt):
    """theta, theta_d, theta_dd, J, k on one segment, using one-sided limits at its ends."""
    th, om, al = traj.sample(tt, "left")
    th0, om0, al0 = traj.sample(tt[:1], "right")
    th[0], om[0], al[0] = th0[0], om0[0], al0[0]
    mid = 0.5 * (tt[0] + tt[-1])
    j = body.j_after if mid > traj.release_time else body.j_before
    k = profile.value(tt, "left")
    k[0] = profile.value(tt[:1], "right")[0]
    return th, om, al, np.full_like(tt, j), k


def _assemble(traj, profile, model, n):
    segs = _segments(traj, profile, n)
    parts = [(tt, *_sample_segment(traj, profile, model.body, tt)) for tt in segs]
    cols = [np.concatenate([p[i] for p in parts]) for i in range(6)]
    seg_id = np.concatenate([np.full(p[0].size, i) for i, p in enumerate(parts)])
    jumps = np.nonzero(np.diff(seg_id))[0]  # interval index j: node j | node j+1 is a jump
    return cols, jumps


def _link_work_increments(om: np.ndarray, j: np.ndarray, jumps: np.ndarray) -> np.ndarray:
    """Work done on the link, integral of J theta_dd theta_d dt, per interval (exact)."""
    inc = 0.5 * j[:-1] * (om[1:] ** 2 - om[:-1] ** 2)
    inc[jumps] = 0.0
    return inc


def range_report(name: str, x: np.ndarray, f: np.ndarray, law: SpringLaw) -> dict:
    """Where a spring's compression, force and tangent stiffness leave the valid range.

    Valid: 0 <= x <= max compression, F >= 0, dF/dx >= 0 (the paper's line k(x) itself is
    negative below -k_offset/k_rate = 17.9 mm).
    """
    return {
        f"{name}_compression_min_mm": float(x.min() * 1e3),
        f"{name}_compression_max_mm": float(x.max() * 1e3),
        f"{name}_force_min_N": float(f.min()),
        f"{name}_force_max_N": float(f.max()),
        f"{name}_fraction_negative_force": float(np.mean(f < 0)),
        f"{name}_fraction_outside_compression_range": float(
            np.mean((x < 0) | (x > law.max_compression))
        ),
        f"{name}_fraction_negative_stiffness": float(np.mean(law.tangent_stiffness(x) < 0)),
    }


def _release_speed(t: np.ndarray, om: np.ndarray, release_time: float) -> float:
    """theta_d at the release [rad/s]; 0 if the window ends before it (no ball thrown)."""
    if release_time > t[-1]:
        return 0.0
    return float(om[int(np.searchsorted(t, release_time))])


def _totals(increments: dict, link_inc: np.ndarray, ball_j: float, om_r: float) -> dict:
    out = {}
    for conv in POWER_CONVENTIONS:
        out[f"energy_{conv}_J"] = sum(total_work(v, conv) for v in increments.values())
    out["energy_J"] = out["energy_net_J"]
    out["link_work_J"] = float(np.sum(link_inc))
    out["ball_energy_J"] = 0.5 * ball_j * om_r**2
    for name, v in increments.items():
        out[f"work_{name}_J"] = float(np.sum(v))
    return out


def evaluate_antagonistic(
    traj: Trajectory, profile: StiffnessProfile, model: Model, *, n: int = 4001
) -> Evaluation:
    """Antagonistic design: drives from eqs. (8)-(9), works (20)-(22)."""
    (t, th, om, al, j, k), jumps = _assemble(traj, profile, model, n)
    law, r = model.law, model.actuator.pulley_radius
    q1, q2 = ant.drive_positions(th, al, k, j, law, r)
    x1, x2 = ant.compressions(th, q1, q2, r)
    f1, f2 = law.force(x1), law.force(x2)
    torque = ant.joint_torque(th, q1, q2, law, r)
    e_spring = ant.spring_energy(th, q1, q2, law, r)
    inc = {"q1": stieltjes_increments(f1, q1), "q2": stieltjes_increments(f2, q2)}
    conv = model.tuning_work_convention
    for name, f, q, x in (("q1", f1, q1, x1), ("q2", f2, q2, x2)):
        lo, hi = jumps, jumps + 1
        exact = law.energy(x[hi]) - law.energy(x[lo])
        inc[name][jumps] = jump_work(conv, f[lo], f[hi], q[hi] - q[lo], exact)
    link = _link_work_increments(om, j, jumps)
    totals = _totals(inc, link, model.body.j_ball, _release_speed(t, om, traj.release_time))
    totals["step_work_J"] = float(sum(np.sum(v[jumps]) for v in inc.values()))
    totals["spring_energy_change_J"] = float(e_spring[-1] - e_spring[0])
    totals["stored_energy_end_J"] = totals["energy_J"] - totals["link_work_J"]
    totals["energy_identity_residual_J"] = totals["energy_J"] - (
        totals["spring_energy_change_J"] + totals["link_work_J"]
    )
    hist = _history(t, th, om, al, j, k, inc, link, jumps)
    hist |= {
        "q1": q1,
        "q2": q2,
        "x1": x1,
        "x2": x2,
        "F1": f1,
        "F2": f2,
        "torque": torque,
        "spring_energy": e_spring,
    }
    totals |= _peaks(hist)
    rng = range_report("spring1", x1, f1, law) | range_report("spring2", x2, f2, law)
    return Evaluation("antagonistic", hist, inc, totals, rng)


def evaluate_serial(
    traj: Trajectory, profile: StiffnessProfile, model: Model, *, n: int = 4001
) -> Evaluation:
    """Serial design: preload from eq. (19), force (13), works (23)-(25)."""
    (t, th, om, al, j, k), jumps = _assemble(traj, profile, model, n)
    law, r = model.law, model.actuator.pulley_radius
    x = ser.preload(k, law, r)
    f_tune = ser.tuning_force(x, law)
    torque = ser.drive_torque(al, j)
    conv = model.tuning_work_convention
    lo, hi = jumps, jumps + 1
    tune = stieltjes_increments(f_tune, x)
    exact = ser.tuning_energy(x[hi], law) - ser.tuning_energy(x[lo], law)
    tune[jumps] = jump_work(conv, f_tune[lo], f_tune[hi], x[hi] - x[lo], exact)
    if model.serial_drive == "output":
        drive = stieltjes_increments(torque, th)
        drive[jumps] = 0.0
        th_drive = th
    else:
        th_drive = ser.input_angle(th, torque, k)
        drive = stieltjes_increments(torque, th_drive)
        c = 1.0 / k
        c_lo, c_hi = c[lo], c[hi]
        t_lo, t_hi = torque[lo], torque[hi]
        exact = ser.input_drive_jump_work(t_lo, t_hi, k[lo], k[hi])
        drive[jumps] = jump_work(conv, t_lo, t_hi, th_drive[hi] - th_drive[lo], exact)
        # changing the stiffness of deflected springs works against them too (see
        # ser.compliance_reaction); without it a step at fixed T would hand the drive twice
        # the deflection energy it releases
        g = ser.compliance_reaction(torque)
        reaction = stieltjes_increments(g, c)
        reaction[jumps] = jump_work(conv, g[lo], g[hi], c_hi - c_lo, g[lo] * (c_hi - c_lo))
        tune = tune + reaction
    inc = {"tune": tune, "drive": drive}
    link = _link_work_increments(om, j, jumps)
    totals = _totals(inc, link, model.body.j_ball, _release_speed(t, om, traj.release_time))
    totals["tuning_work_J"] = float(np.sum(tune))
    totals["step_work_J"] = float(np.sum(tune[jumps]) + np.sum(drive[jumps]))
    totals["stored_energy_end_J"] = totals["energy_J"] - totals["link_work_J"]
    # identity over the whole motion, jumps included: input work = change of the springs'
    # energy (preload 2U(x), plus the deflection T^2/(2k) in the input form) + link work.
    # Under a non-exact step convention the residual is that convention's excess.
    e_springs = ser.tuning_energy(x, law)
    if model.serial_drive == "input":
        e_springs = e_springs + ser.deflection_energy(torque, k)
    totals["spring_energy_change_J"] = float(e_springs[-1] - e_springs[0])
    totals["energy_identity_residual_J"] = totals["energy_J"] - (
        totals["spring_energy_change_J"] + totals["link_work_J"]
    )
    hist = _history(t, th, om, al, j, k, inc, link, jumps)
    hist |= {"x_tune": x, "F_tune": f_tune, "torque": torque, "theta_drive": th_drive}
    totals |= _peaks(hist)
    # each spring's compression is the preload plus/minus the deflection r*T/k_tors (Fig. 4)
    defl = r * torque / k
    rng = range_report("springs", x, 0.5 * f_tune, law)
    xd = np.concatenate([x + defl, x - defl])
    rng |= range_report("springs_deflected", xd, law.force(xd), law)
    return Evaluation("serial", hist, inc, totals, rng)


def _history(t, th, om, al, j, k, inc, link, jumps) -> dict:
    """Time histories shared by both designs: work in/out, stored energy, smooth power."""
    w_in = np.concatenate([[0.0], np.cumsum(sum(inc.values()))])
    w_out = np.concatenate([[0.0], np.cumsum(link)])
    dt = np.diff(t)
    smooth = np.where(dt > 0, sum(inc.values()) / np.where(dt > 0, dt, 1.0), 0.0)
    power = np.concatenate([smooth, [smooth[-1]]])
    # node j ends a segment (interval j is the jump): it keeps the left interval's power
    power[jumps] = smooth[np.maximum(jumps - 1, 0)]
    return {
        "t": t,
        "theta": th,
        "theta_d": om,
        "theta_dd": al,
        "inertia": j,
        "k_tors": k,
        "work_in": w_in,
        "work_out": w_out,
        "stored": w_in - w_out,
        "power": power,
    }


#: The stored-energy peak's time is the first time within this share of the peak's value
#: (a flat maximum, e.g. the serial preload's plateau, would otherwise place it by rounding).
PEAK_SHARE = 1e-3


def _peaks(hist: dict) -> dict:
    stored = hist["stored"]
    peak = float(np.max(stored))
    i = int(np.argmax(stored >= peak - PEAK_SHARE * max(abs(peak), 1e-12)))
    torque = hist["inertia"] * hist["theta_dd"]
    return {
        "peak_power_W": float(np.max(hist["power"])),
        "min_power_W": float(np.min(hist["power"])),
        "stored_energy_peak_J": peak,
        "stored_energy_peak_time_s": float(hist["t"][i]),
        "final_torque_Nm": float(torque[-1]),
        "initial_torque_Nm": float(torque[0]),
    }


def evaluate(
    design: str, traj: Trajectory, profile: StiffnessProfile, model: Model, *, n: int = 4001
):
    """Dispatch on the design name ('antagonistic' | 'serial')."""
    if design == "antagonistic":
        return evaluate_antagonistic(traj, profile, model, n=n)
    if design == "serial":
        return evaluate_serial(traj, profile, model, n=n)
    raise ValueError(f"design must be one of {', '.join(DESIGNS)}")
