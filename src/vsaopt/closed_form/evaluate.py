"""Closed-form evaluation of both designs along a trajectory (Section IV, Figs. 11-13).

The paper's simulators: given theta(t) and k_tors(t), the antagonistic drives follow
eqs. (8)-(9) and the serial preload eq. (19); the works are eqs. (20)-(25). Here they are
evaluated on a fine grid whose nodes fall on every discontinuity (stiffness steps and the
release), duplicated there so that each side's limit is kept; the work of a jump follows
a named step-work convention (vsaopt.core.energy). Work integrals are trapezoidal Stieltjes
sums of F dq, second-order accurate; kinetic and elastic energies are exact nodal values,
so the energy identities test the integration.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from vsaopt.core.energy import POWER_CONVENTIONS, jump_work, stieltjes_increments
from vsaopt.core.energy import total as total_work
from vsaopt.physics.designs import DESIGN_NAMES, Design, get_design
from vsaopt.physics.designs.base import ClosedForm, Drive
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.physics.spring import SpringLaw
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory

DESIGNS = DESIGN_NAMES
__all__ = ["DESIGNS", "SERIAL_DRIVES", "Evaluation", "Model", "evaluate", "range_report"]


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

    def table(self, model: Model) -> dict[str, np.ndarray]:
        """The histories as a tidy table, column -> array over time (shape (n,) each).

        Columns: t [s], theta [rad], theta_d [rad/s], theta_dd [rad/s^2], torque_Nm
        (J theta_dd, eq. (12)), k_tors [Nm/rad], the design's drive positions, the input
        power and each drive's power [W] (interval work / dt, at the interval's start node),
        work_in / work_out / stored [J], and each spring's compression [m] and force [N].
        """
        h = self.history
        d = get_design(self.design)
        cols = {k: h[k] for k in ("t", "theta", "theta_d", "theta_dd")}
        cols["torque_Nm"] = h["inertia"] * h["theta_dd"]
        cols["k_tors"] = h["k_tors"]
        for name in d.drive_names:
            cols[f"position_{name}"] = h[d.position_keys[name]]
        cols["power_W"] = h["power"]
        dt = np.diff(h["t"])
        for name, inc in self.increments.items():
            p = _interval_power(inc, dt)
            cols[f"power_{name}_W"] = np.concatenate([p, [p[-1]]])
        for k in ("work_in", "work_out", "stored"):
            cols[f"{k}_J"] = h[k]
        tracks = d.spring_tracks(h, model.law, model.actuator.pulley_radius)
        for name, (x, f) in tracks.items():
            cols[f"{name}_compression_m"] = np.asarray(x)
            cols[f"{name}_force_N"] = np.asarray(f)
        return cols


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
    return _segment_nodes(tuple(sorted(cuts)), traj.t_end - traj.t_start, n)


@functools.lru_cache(maxsize=32)
def _segment_nodes(cuts: tuple[float, ...], span: float, n: int) -> tuple[np.ndarray, ...]:
    """The nodes of each segment between consecutive cuts (read-only arrays, kept for the
    windows evaluated again: the reading map's probe speeds share their segments)."""
    segs = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        m = max(4, int(round(n * (b - a) / span)) + 1)
        nodes = np.linspace(a, b, m)
        nodes.flags.writeable = False
        segs.append(nodes)
    return tuple(segs)


def _assemble(traj, profile, model, n):
    """theta, theta_d, theta_dd, J, k on every segment's nodes, each segment's first node at
    its one-sided (right) limit; and the jump intervals. All segments are sampled in one
    call per side (elementwise, the same numbers as one call per segment)."""
    segs = _segments(traj, profile, n)
    t = np.concatenate(segs)
    sizes = np.array([tt.size for tt in segs])
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]])  # each segment's first node
    th, om, al = traj.sample(t, "left")
    th0, om0, al0 = traj.sample(t[first], "right")
    th[first], om[first], al[first] = th0, om0, al0
    k = profile.value(t, "left")
    k[first] = profile.value(t[first], "right")
    mids = np.array([0.5 * (tt[0] + tt[-1]) for tt in segs])
    body = model.body
    j = np.repeat(np.where(mids > traj.release_time, body.j_after, body.j_before), sizes)
    jumps = first[1:] - 1  # interval index j: node j | node j+1 is a jump
    return [t, th, om, al, j, k], jumps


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


def _increments(dr: Drive, conv: str, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """A drive's work per interval, shape (n-1,): Stieltjes sums of F dq, each jump's
    work under the step-work convention ``conv`` (vsaopt.core.energy)."""
    inc = stieltjes_increments(dr.force, dr.position)
    if dr.exact_jump is None:
        inc[lo] = 0.0  # the position cannot jump: no work under any convention
    else:
        f, q = dr.force, dr.position
        inc[lo] = jump_work(conv, f[lo], f[hi], q[hi] - q[lo], dr.exact_jump(lo, hi))
    return inc


def _work_increments(cf: ClosedForm, conv: str, jumps: np.ndarray) -> dict[str, np.ndarray]:
    """Each drive's work per interval (its second work terms added), jumps under ``conv``."""
    lo, hi = jumps, jumps + 1
    inc = {name: _increments(dr, conv, lo, hi) for name, dr in cf.drives.items()}
    for name, dr in cf.extras.items():
        inc[name] = inc[name] + _increments(dr, conv, lo, hi)
    return inc


def net_energies(
    traj: Trajectory, profile: StiffnessProfile, cases: list[tuple[str, Model]], *, n: int = 4001
) -> list[float]:
    """``evaluate(design, traj, profile, model, n=n).totals["energy_J"]`` for each (design,
    model) of ``cases``, the same numbers with less work: the motion is sampled once and a
    closed form computed once per design and model up to its step convention (the models
    share one body). For the reading map's energy curves (vsaopt.studies.reading_fits)."""
    bodies = {m.body for _, m in cases}
    if len(bodies) > 1:
        raise ValueError("net_energies: the cases' models must share one body")
    if not cases:
        return []
    (_t, th, _om, al, j, k), jumps = _assemble(traj, profile, cases[0][1], n)
    forms: dict = {}
    out = []
    for design, model in cases:
        key = (design, dataclasses.replace(model, tuning_work_convention="exact"))
        if key not in forms:
            forms[key] = get_design(design).closed_form(th, al, k, j, model)
        inc = _work_increments(forms[key], model.tuning_work_convention, jumps)
        out.append(sum(total_work(v, "net") for v in inc.values()))
    return out


def evaluate(
    design: str | Design,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    n: int = 4001,
) -> Evaluation:
    """One design along a motion with a stiffness profile (vsaopt.physics.designs: its closed form,
    eqs. (8)-(9), (20)-(22) or (13), (19), (23)-(25)); works, totals and histories."""
    d = get_design(design)
    (t, th, om, al, j, k), jumps = _assemble(traj, profile, model, n)
    cf = d.closed_form(th, al, k, j, model)
    inc = _work_increments(cf, model.tuning_work_convention, jumps)
    link = _link_work_increments(om, j, jumps)
    totals = _totals(inc, link, model.body.j_ball, _release_speed(t, om, traj.release_time))
    e = cf.spring_energy
    derived = {
        "tuning_work_J": float(np.sum(inc["tune"])) if "tune" in inc else None,
        "step_work_J": float(sum(np.sum(v[jumps]) for v in inc.values())),
        "stored_energy_end_J": totals["energy_J"] - totals["link_work_J"],
        "spring_energy_change_J": float(e[-1] - e[0]),
    }
    # identity over the whole motion, jumps included: input work = change of the springs'
    # energy + link work; under a non-exact step convention the residual is its excess
    derived["energy_identity_residual_J"] = totals["energy_J"] - (
        derived["spring_energy_change_J"] + totals["link_work_J"]
    )
    totals |= {key: derived[key] for key in d.total_keys}
    hist = _history(t, th, om, al, j, k, inc, link, jumps) | cf.histories
    totals |= _peaks(hist)
    rng = {}
    for name, (x, f) in cf.springs.items():
        rng |= range_report(name, x, f, model.law)
    return Evaluation(d.name, hist, inc, totals, rng)


def _interval_power(work: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Work per interval over its length [W]; zero on a jump's zero-length interval."""
    return np.where(dt > 0, work / np.where(dt > 0, dt, 1.0), 0.0)


def _history(t, th, om, al, j, k, inc, link, jumps) -> dict:
    """Time histories shared by both designs: work in/out, stored energy, smooth power."""
    w_in = np.concatenate([[0.0], np.cumsum(sum(inc.values()))])
    w_out = np.concatenate([[0.0], np.cumsum(link)])
    dt = np.diff(t)
    smooth = _interval_power(sum(inc.values()), dt)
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
