"""The device-limited throw as one NLP: motors in the dynamics, the motion free (issue 21).

Two phases by Hermite-Simpson collocation (separated form: the states at each interval's
midpoint are variables too; fourth order where the dynamics are smooth, against the
trapezoid's second, which left the lightly damped rotor-spring modes' optima 5-20 % from
their re-simulation, issue 31), each with a free duration: the push (ball
held, inertia J_before) until the release, and the braking (J_after) until the forearm is
at rest. Per node the states are the joint angle theta and speed omega and, for each
drive d of the design that is not the joint, its position p_d and velocity v_d; the
controls are the winding currents i_d of one unit at the nodes, linear between them
(lifted currents: the voltage, the torque and the power are then explicit). The
dynamics, with U the springs' energy (SpringElement.law over the design's compressions):

* J omega' = -dU/dtheta, M_d v_d' = f_d - dU/dp_d, with M_d the rotors' reflected inertia
  and f_d the drive's force (vsaopt.physics.motor_unit);
* a rigid design's drive is the joint: (J + M) omega' = f.

Static design variables: each drive's gear ratio (within the gearhead's range), the
units per drive (continuous within the budget in a relaxed build, fixed integers
otherwise), the springs (vsaopt.physics.device_springs). Path constraints at the nodes
(and at the interpolants' midpoints), each reduced by ``limit_margin``: supply voltage,
peak current, motor speed, the gearhead's output torque (G eta tau motoring, G tau / eta
braking: the efficiency in the direction the power flows) below its intermittent limit,
the springs' allowed compressions, the joint range; the RMS of the current below the
nominal current and of the output torque below the gearhead's continuous torque, over a
duty cycle ``rms_cycle_s`` (the throw repeated every cycle, at rest in between; a fixed
cycle, since over a free duration the optimum would idle to dilute the RMS; Simpson's
rule, as the energy). Boundary conditions: at rest
at the start (theta = theta_start, omega = v = 0, no net spring torque) and at the end
(omega = v = 0, no net spring torque), and where the drives set the preload, at least
the springs' energy of the start left in them at the end (no energy is taken from a
preload found in the springs; the same state would over-determine the rest conditions).

Objectives: ``max_speed`` maximises the joint speed at the release; ``min_energy``
minimises the electrical energy sum_d n_d int [(1 - eta_r) s_d + eta_r P_d] dt with
s_d >= P_d = V_d i_d, s_d >= 0 (eta_r the regeneration efficiency; composite Simpson on
each interval's halves: the nodes, the quarter points of the interpolating motion and the
midpoints) at a release speed of
at least ``target_speed``. Both add 1e-6 times the squared current steps (so that the
currents do not ring between nodes); the reported energies leave it out.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from vsaopt.ocp.device_colloc import (
    held_torque,
    hermite,
    hermite_simpson,
    slopes,
    springs_of,
    start_guess,
)
from vsaopt.ocp.nlp import INF, Nlp
from vsaopt.physics.device_springs import SpringElement
from vsaopt.physics.motor_unit import Smoothing, Unit

OBJECTIVES = ("max_speed", "min_energy")
REGULARISATION = 1e-6
SCALES = {"linear": (1e-2, 1.0), "rotary": (1.0, 10.0)}


@dataclass(frozen=True)
class DeviceOcp:
    """One device-limited throw to solve (module docstring); lengths m, times s."""

    design: Any
    unit: Unit
    objective: str
    target_speed: float | None
    #: fixed units per drive, or None: continuous, sum at most ``unit_budget``
    counts: dict | None
    unit_budget: float
    ratio_range: tuple[float, float]
    #: the range of a linear drive's capstan radius [m] (a design variable)
    capstan_radius: tuple[float, float]
    pulley_radius: float
    #: conical-bank springs per place (fixed), or None: continuous within the budget
    spring_count: float | None
    spring_mass_budget: float
    j_before: float
    j_after: float
    theta_start: float
    theta_range: tuple[float, float]
    regen_efficiency: float = 0.0
    nodes: tuple[int, int] = (40, 30)
    durations: tuple[tuple[float, float], tuple[float, float]] = ((0.03, 1.0), (0.02, 1.0))
    smoothing: Smoothing = field(default_factory=Smoothing)
    limit_margin: float = 0.01
    start: int = 0
    #: the duty cycle [s] over which the continuous limits hold on the RMS
    rms_cycle_s: float = 1.0
    #: fixed gear ratios per drive (a catalogue's), or None: continuous within ratio_range
    ratios: dict | None = None

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}")
        if self.objective == "min_energy" and self.target_speed is None:
            raise ValueError("min_energy needs a target release speed")

    def is_linear(self, drive: str) -> bool:
        return self.design.device_drives[drive] == "linear"


@dataclass
class Built:
    """An NLP and what reading its solution needs."""

    nlp: Nlp
    ocp: DeviceOcp
    out: dict  # name -> SX expression (physical values)
    springs: SpringElement | None
    f: Any = None


def build(ocp: DeviceOcp) -> Built:
    """The NLP of ``ocp`` (module docstring)."""
    nlp = Nlp()
    design, unit, m = ocp.design, ocp.unit, 1.0 - ocp.limit_margin
    all_drives = tuple(design.device_drives)
    drives = tuple(d for d in all_drives if design.device_drives[d] != "joint")
    joint_drive = next((d for d in all_drives if design.device_drives[d] == "joint"), None)
    guess0 = start_guess(ocp.start, len(all_drives))
    springs = springs_of(nlp, ocp, guess0)
    r = ocp.pulley_radius
    d_th, d_p = slopes(design, drives, r)
    out: dict = {}
    # static design variables -----------------------------------------------------------
    lo_g, hi_g = ocp.ratio_range
    lo_t, hi_t = ocp.theta_range
    span = hi_t - ocp.theta_start
    t_guess = (guess0["push_s"], guess0["brake_s"])
    w_guess = 0.5 * span / t_guess[0]
    ratio, count, rho = {}, {}, {}
    for i, d in enumerate(all_drives):
        # a transmission whose motor speed limit allows the guessed joint speed
        share = guess0["share"][i]
        g0 = float(np.sqrt(lo_g * hi_g))
        if ocp.is_linear(d):
            lo_c, hi_c = ocp.capstan_radius
            c0 = float(np.clip(g0 * w_guess * r / (share * unit.max_speed_rad_s), lo_c, hi_c))
            rho[d] = nlp.var(f"capstan_{d}", 1, scale=1e-2, lb=lo_c, ub=hi_c, x0=c0)
        else:
            g0 = float(np.clip(share * unit.max_speed_rad_s / w_guess, lo_g, hi_g))
            rho[d] = 1.0
        if ocp.ratios is None:
            ratio[d] = nlp.var(f"ratio_{d}", 1, scale=10.0, lb=lo_g, ub=hi_g, x0=g0)
        else:  # equal bounds: the relaxed build's layout (as the counts)
            g = float(ocp.ratios[d])
            ratio[d] = nlp.var(f"ratio_{d}", 1, scale=10.0, lb=g, ub=g, x0=g)
        # fixed counts are variables with equal bounds: the same layout as a relaxed
        # build, so that its optimum can start the fixed one
        if ocp.counts is None:
            each = max(1.0, ocp.unit_budget / len(all_drives))
            lo_n, hi_n = 1.0, ocp.unit_budget
        else:
            each = lo_n = hi_n = float(ocp.counts[d])
        count[d] = nlp.var(f"count_{d}", 1, scale=1.0, lb=lo_n, ub=hi_n, x0=each)
    nlp.con(sum(count.values()), lb=-INF, ub=ocp.unit_budget)
    # phases -------------------------------------------------------------------------
    phases = []
    x_mid = None
    if springs is not None and springs.preload is None:
        x_mid = 0.5 * (springs.x_lo + springs.x_hi) * guess0["preload_share"]
    for k, (nk, (tlo, thi), jj) in enumerate(
        zip(ocp.nodes, ocp.durations, (ocp.j_before, ocp.j_after), strict=True)
    ):
        dur = nlp.var(f"T{k}", 1, scale=0.1, lb=tlo, ub=thi, x0=t_guess[k])
        tau = np.linspace(0.0, 1.0, nk + 1)
        if k == 0:
            w0 = w_guess * tau
            th0 = ocp.theta_start + 0.5 * w_guess * t_guess[0] * tau**2
        else:
            w0 = w_guess * (1.0 - tau)
            th_r = ocp.theta_start + 0.5 * w_guess * t_guess[0]
            th0 = th_r + w_guess * t_guess[1] * (tau - 0.5 * tau**2)
        th0 = np.clip(th0, lo_t, hi_t)
        th = nlp.var(f"theta{k}", nk + 1, scale=1.0, lb=lo_t, ub=hi_t, x0=th0)
        om = nlp.var(f"omega{k}", nk + 1, scale=10.0, x0=w0)
        pos0 = design.device_positions(th0, x_mid if x_mid is not None else 0.0, springs, r)
        p, v, cur, guess = {}, {}, {}, {}
        for d in drives:
            sp, sv = SCALES[design.device_drives[d]]
            pg = np.broadcast_to(np.asarray(pos0[d], float), th0.shape)
            vg = np.gradient(pg, tau * t_guess[k])
            p[d] = nlp.var(f"p_{d}{k}", nk + 1, scale=sp, x0=pg)
            v[d] = nlp.var(f"v_{d}{k}", nk + 1, scale=sv, x0=vg)
            guess[d] = (pg, vg)
        for d in all_drives:
            cur[d] = nlp.var(f"i_{d}{k}", nk + 1, scale=10.0, x0=0.0)
        # Hermite-Simpson: the states at each interval's midpoint, variables too
        mid = lambda g: 0.5 * (np.asarray(g, float)[:-1] + np.asarray(g, float)[1:])  # noqa: E731
        thc = nlp.var(f"theta_c{k}", nk, scale=1.0, lb=lo_t, ub=hi_t, x0=mid(th0))
        omc = nlp.var(f"omega_c{k}", nk, scale=10.0, x0=mid(w0))
        pc, vc = {}, {}
        for d in drives:
            sp, sv = SCALES[design.device_drives[d]]
            pc[d] = nlp.var(f"p_c_{d}{k}", nk, scale=sp, x0=mid(guess[d][0]))
            vc[d] = nlp.var(f"v_c_{d}{k}", nk, scale=sv, x0=mid(guess[d][1]))
        phases.append(
            {
                "T": dur,
                "n": nk,
                "J": jj,
                "th": th,
                "om": om,
                "p": p,
                "v": v,
                "i": cur,
                "thc": thc,
                "omc": omc,
                "pc": pc,
                "vc": vc,
            }
        )
    # dynamics and path constraints ------------------------------------------------------

    def reactions(theta, pos: dict):
        """(dU/dtheta, [dU/dp_d], compressions) at one point."""
        if springs is None:
            return 0.0, [0.0] * len(drives), ca.SX(0, 1)
        xs = design.device_compressions(pos, theta, springs, r)
        fs = [springs.law.force(x) for x in xs]
        g_th = sum(float(d_th[q]) * fs[q] for q in range(len(fs)))
        g_p = [sum(float(d_p[q, a]) * fs[q] for q in range(len(fs))) for a in range(len(drives))]
        return g_th, g_p, ca.vertcat(*xs)

    energy_terms, reg = [], 0
    rms_terms: dict = {}
    for ph in phases:
        nk, h = ph["n"], ph["T"] / ph["n"]
        th, om = ph["th"], ph["om"]
        acc_th, acc_p, forces, comps = [], {d: [] for d in drives}, {}, []
        for d in all_drives:
            vel = om if d == joint_drive else ph["v"][d]
            forces[d] = unit.drive_force(ph["i"][d], vel, ratio[d], rho[d], count[d], ocp.smoothing)
        for j in range(nk + 1):
            g_th, g_p, xj = reactions(th[j], {d: ph["p"][d][j] for d in drives})
            comps.append(xj)
            if joint_drive is not None:
                mj = ph["J"] + unit.reflected_inertia(ratio[joint_drive], 1.0, count[joint_drive])
                acc_th.append((forces[joint_drive][j] - g_th) / mj)
            else:
                acc_th.append(-g_th / ph["J"])
            for a, d in enumerate(drives):
                md = unit.reflected_inertia(ratio[d], rho[d], count[d])
                acc_p[d].append((forces[d][j] - g_p[a]) / md)
        acc_th = ca.vertcat(*acc_th)
        # the same dynamics at the midpoints (the current linear between the nodes)
        thc, omc = ph["thc"], ph["omc"]
        i_c = {d: 0.5 * (ph["i"][d][:-1] + ph["i"][d][1:]) for d in all_drives}
        forces_c = {}
        for d in all_drives:
            vel_c = omc if d == joint_drive else ph["vc"][d]
            forces_c[d] = unit.drive_force(i_c[d], vel_c, ratio[d], rho[d], count[d], ocp.smoothing)
        acc_th_c, acc_p_c, comps_c = [], {d: [] for d in drives}, []
        for j in range(nk):
            g_th, g_p, xj = reactions(thc[j], {d: ph["pc"][d][j] for d in drives})
            comps_c.append(xj)
            if joint_drive is not None:
                mj = ph["J"] + unit.reflected_inertia(ratio[joint_drive], 1.0, count[joint_drive])
                acc_th_c.append((forces_c[joint_drive][j] - g_th) / mj)
            else:
                acc_th_c.append(-g_th / ph["J"])
            for a, d in enumerate(drives):
                md = unit.reflected_inertia(ratio[d], rho[d], count[d])
                acc_p_c[d].append((forces_c[d][j] - g_p[a]) / md)
        acc_th_c = ca.vertcat(*acc_th_c)
        # the joint range between the nodes too: the cubic Hermite interpolant (the
        # collocation's) at the seven interior points of the re-evaluation grid
        # (vsaopt.studies.device_check)
        for q in range(1, 8):
            th_q = hermite(th, om, h, q / 8.0)
            nlp.con(th_q, scale=1.0, lb=lo_t, ub=hi_t)
        hermite_simpson(nlp, th, om, thc, omc, h, 1.0)
        hermite_simpson(nlp, om, acc_th, omc, acc_th_c, h, 10.0)
        for d in drives:
            sp, sv = SCALES[design.device_drives[d]]
            hermite_simpson(nlp, ph["p"][d], ph["v"][d], ph["pc"][d], ph["vc"][d], h, sp)
            hermite_simpson(
                nlp, ph["v"][d], ca.vertcat(*acc_p[d]), ph["vc"][d], ca.vertcat(*acc_p_c[d]), h, sv
            )
        for d in all_drives:
            i = ph["i"][d]
            vel = om if d == joint_drive else ph["v"][d]
            w_m = unit.motor_speed(vel, ratio[d], rho[d])
            volt = unit.voltage(i, w_m)
            nlp.con(volt, scale=10.0, lb=-m * unit.supply_voltage_V, ub=m * unit.supply_voltage_V)
            nlp.con(i, scale=10.0, lb=-m * unit.max_current_A, ub=m * unit.max_current_A)
            nlp.con(w_m, scale=100.0, lb=-m * unit.max_speed_rad_s, ub=m * unit.max_speed_rad_s)
            # the gearhead's OUTPUT torque, G eta tau motoring and G tau / eta braking (the
            # efficiency in the direction the power flows), its intermittent limit on the peak
            t_out = held_torque(unit, i, w_m, ratio[d], ocp.smoothing)
            t_lim = m * unit.max_output_torque_Nm
            nlp.con(t_out, scale=1.0, lb=-t_lim, ub=t_lim)
            power = count[d] * unit.electrical_power(i, w_m)
            ph.setdefault("power", {})[d] = power
            # Simpson's rule (the collocation's quadrature; current linear between nodes):
            # the power at the midpoints too, each with its slack
            acc = acc_th if d == joint_drive else ca.vertcat(*acc_p[d])
            v_mid = omc if d == joint_drive else ph["vc"][d]
            i_mid = 0.5 * (i[:-1] + i[1:])
            p_mid = count[d] * unit.electrical_power(
                i_mid, unit.motor_speed(v_mid, ratio[d], rho[d])
            )
            ph.setdefault("power_mid", {})[d] = p_mid
            # the limits at the midpoints too (the interpolants between the nodes)
            wm_mid = unit.motor_speed(v_mid, ratio[d], rho[d])
            v_lim = m * unit.supply_voltage_V
            nlp.con(unit.voltage(i_mid, wm_mid), scale=10.0, lb=-v_lim, ub=v_lim)
            w_lim = m * unit.max_speed_rad_s
            nlp.con(wm_mid, scale=100.0, lb=-w_lim, ub=w_lim)
            t_mid = held_torque(unit, i_mid, wm_mid, ratio[d], ocp.smoothing)
            # the output torque at the re-evaluation grid's interior points too: where the
            # motor's speed reverses under load between two nodes, the exact output jumps
            # from G eta tau to G tau / eta, which the node values alone do not bound
            for q in range(1, 8):
                tq = q / 8.0
                if q == 4:
                    nlp.con(t_mid, scale=1.0, lb=-t_lim, ub=t_lim)
                    continue
                v_q = hermite(vel, acc, h, tq)
                i_q = (1.0 - tq) * i[:-1] + tq * i[1:]
                w_q = unit.motor_speed(v_q, ratio[d], rho[d])
                t_q = held_torque(unit, i_q, w_q, ratio[d], ocp.smoothing)
                nlp.con(t_q, scale=1.0, lb=-t_lim, ub=t_lim)
                # the voltage and the motor speed there too (the cubic speed between nodes)
                nlp.con(unit.voltage(i_q, w_q), scale=10.0, lb=-v_lim, ub=v_lim)
                nlp.con(w_q, scale=100.0, lb=-w_lim, ub=w_lim)
            # the continuous limits on the RMS over the motion (Simpson, as the energy)
            t_rms = unit.gear_output_torque(i, w_m, ratio[d], ocp.smoothing)
            t_rms_mid = unit.gear_output_torque(i_mid, wm_mid, ratio[d], ocp.smoothing)
            for key, y, y_mid in (("t_sq", t_rms, t_rms_mid), ("i_sq", i, i_mid)):
                sq = h / 6.0 * (ca.sum1(y[:-1] ** 2 + y[1:] ** 2) + 4.0 * ca.sum1(y_mid**2))
                rms_terms.setdefault((key, d), []).append(sq)
            # the energy by composite Simpson on the interval's halves (the power at the
            # quarter points too, each with its slack): max(P, 0) is read at five points
            # per interval, so that a sign change of the power between them hides less
            p_q = []
            for sq in (0.25, 0.75):
                wq = unit.motor_speed(hermite(vel, acc, h, sq), ratio[d], rho[d])
                iq = (1.0 - sq) * i[:-1] + sq * i[1:]
                p_q.append(count[d] * unit.electrical_power(iq, wq))
            ph.setdefault("power_q", {})[d] = p_q
            eta_r = ocp.regen_efficiency
            e = (1.0 - eta_r) * nlp.slack_ge(f"s_{d}", power, 100.0) + eta_r * power
            e_m = (1.0 - eta_r) * nlp.slack_ge(f"sm_{d}", p_mid, 100.0) + eta_r * p_mid
            e_q = [
                (1.0 - eta_r) * nlp.slack_ge(f"sq{n}_{d}", pq, 100.0) + eta_r * pq
                for n, pq in enumerate(p_q)
            ]
            energy_terms.append(
                h
                / 12.0
                * (
                    ca.sum1(e[:-1] + e[1:])
                    + 2.0 * ca.sum1(e_m)
                    + 4.0 * ca.sum1(e_q[0])
                    + 4.0 * ca.sum1(e_q[1])
                )
            )
            reg = reg + ca.sumsqr(i[1:] - i[:-1])
        if springs is not None and comps[0].numel():
            allc = ca.vertcat(*comps, *comps_c)
            keep = ocp.limit_margin * (springs.x_hi - springs.x_lo)  # free between nodes
            for bound, sign in ((springs.x_lo, -1.0), (springs.x_hi, 1.0)):
                nlp.con(sign * (allc - bound) + keep, scale=1e-2, lb=-INF, ub=0.0)
            if "x_stress" in springs.sizes:
                nlp.con(allc - springs.sizes["x_stress"] + keep, scale=1e-2, lb=-INF, ub=0.0)
        ph.update(forces=forces, comps=comps, acc_th=acc_th)
        ph["acc_p"] = {d: ca.vertcat(*acc_p[d]) for d in drives}
    a, b = phases
    # continuity at the release, rest at both ends ----------------------------------------
    for key in ("th", "om"):
        nlp.con(b[key][0] - a[key][-1], scale=1.0)
    for d in drives:
        nlp.con(b["p"][d][0] - a["p"][d][-1], scale=SCALES[design.device_drives[d]][0])
        nlp.con(b["v"][d][0] - a["v"][d][-1], scale=SCALES[design.device_drives[d]][1])
    for d in all_drives:  # one current at the release node
        nlp.con(b["i"][d][0] - a["i"][d][-1], scale=10.0)
    nlp.con(a["th"][0] - ocp.theta_start)
    nlp.con(a["om"][0], scale=10.0)
    nlp.con(b["om"][-1], scale=10.0)
    for d in drives:
        nlp.con(a["v"][d][0], scale=SCALES[design.device_drives[d]][1])
        nlp.con(b["v"][d][-1], scale=SCALES[design.device_drives[d]][1])
    if springs is not None:
        g0, _, x0 = reactions(a["th"][0], {d: a["p"][d][0] for d in drives})
        g1, _, x1 = reactions(b["th"][-1], {d: b["p"][d][-1] for d in drives})
        nlp.con(g0, scale=10.0)
        nlp.con(g1, scale=10.0)
        if springs.preload is None:  # no energy taken from a preload the drives set
            u0 = sum(springs.law.energy(x0[q]) for q in range(x0.numel()))
            u1 = sum(springs.law.energy(x1[q]) for q in range(x1.numel()))
            nlp.con(u1 - u0, scale=1.0, lb=0.0, ub=INF)
    # the continuous limits on the RMS over the duty cycle: the throw repeated every
    # rms_cycle_s (a fixed cycle, so that idling inside the motion cannot dilute it)
    total = ocp.rms_cycle_s
    nlp.con(a["T"] + b["T"], scale=0.1, lb=-INF, ub=total)
    for d in all_drives:  # mean square <= (m limit)^2, as integral - limit^2 T <= 0
        for key, lim in (
            ("t_sq", unit.continuous_output_torque_Nm),
            ("i_sq", unit.continuous_current_A),
        ):
            if np.isfinite(lim):
                sq = sum(rms_terms[(key, d)])
                nlp.con(sq - (m * lim) ** 2 * total, scale=lim**2 * 0.1, lb=-INF, ub=0.0)
                out[f"rms_{key}_{d}"] = ca.sqrt(sq / total)
    release = a["om"][-1]
    nlp.con(release, scale=10.0, lb=0.0, ub=INF)
    energy = sum(energy_terms)
    if ocp.objective == "max_speed":
        f = -release / 10.0 + 1e-5 * energy / 10.0
    else:
        nlp.con(release - ocp.target_speed, scale=10.0, lb=0.0, ub=INF)
        f = energy / 10.0
    f = f + REGULARISATION * reg
    out.update(
        release=release,
        energy=energy,
        ratio=ca.vertcat(*[ratio[d] for d in all_drives]),
        rho=ca.vertcat(
            *[ca.SX(rho[d]) if isinstance(rho[d], float) else rho[d] for d in all_drives]
        ),
        count=ca.vertcat(*[count[d] for d in all_drives]),
        T=ca.vertcat(a["T"], b["T"]),
    )
    for k, ph in enumerate(phases):
        out[f"th{k}"], out[f"om{k}"], out[f"a_th{k}"] = ph["th"], ph["om"], ph["acc_th"]
        out[f"thc{k}"], out[f"omc{k}"] = ph["thc"], ph["omc"]
        for d in drives:
            out[f"p_{d}{k}"], out[f"v_{d}{k}"] = ph["p"][d], ph["v"][d]
            out[f"a_{d}{k}"] = ph["acc_p"][d]
            out[f"pc_{d}{k}"], out[f"vc_{d}{k}"] = ph["pc"][d], ph["vc"][d]
        for d in all_drives:
            out[f"i_{d}{k}"] = ph["i"][d]
            out[f"P_{d}{k}"] = ph["power"][d]
            out[f"Pm_{d}{k}"] = ph["power_mid"][d]
            out[f"Pq1_{d}{k}"], out[f"Pq3_{d}{k}"] = ph["power_q"][d]
    if springs is not None:
        for key, val in springs.sizes.items():
            out[f"spring_{key}"] = val if isinstance(val, ca.SX) else ca.SX(val)
        out["spring_mass"] = (
            springs.mass if isinstance(springs.mass, ca.SX) else ca.SX(springs.mass)
        )
    return Built(nlp, ocp, out, springs, f=f)
