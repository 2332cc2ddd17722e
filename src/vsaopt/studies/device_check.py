"""A device-limited optimum re-evaluated between its nodes, with the exact motor model.

Hermite-Simpson collocation makes each state a cubic between two nodes (the Hermite
interpolant of its node values and derivatives) and each current linear; on a grid
``refine`` times finer than the nodes this
module rebuilds the motion that way and evaluates, without the OCP's smoothing
(vsaopt.physics.motor_unit with ``smooth=None``):

* the electrical energy sum_d n_d int [(1 - eta_r) max(P_d, 0) + eta_r P_d] dt and the
  copper loss sum_d n_d int R i_d^2 dt (trapezoid on the fine grid);
* every limit's smallest share left free (voltage, peak current, motor speed, the
  gearhead's output torque G eta tau motoring, G tau / eta braking; the RMS over the duty
  cycle ``rms_cycle_s`` (default: the motion) of the current and of the output torque
  against the continuous limits; negative where violated), the springs' (compressions
  inside their allowed range) and the joint range's;
* how far the OCP's smoothed drive forces are from the exact ones, relative to the largest.

It returns the fine histories as well (t, theta, omega, and per drive one unit's voltage,
current and motor speed) for the histories CSV.
"""

from __future__ import annotations

import numpy as np

from vsaopt.physics.motor_unit import Unit

REFINE = 8


def _cubic(x: np.ndarray, xd: np.ndarray, t: np.ndarray, refine: int, derivative=False):
    """x between nodes from its node values and node derivatives: the cubic Hermite
    interpolant (Hermite-Simpson collocation's solution), or its time derivative."""
    h = np.diff(t)[:, None]
    s = np.linspace(0.0, 1.0, refine + 1)[:-1][None, :]
    x0, x1, d0, d1 = x[:-1, None], x[1:, None], xd[:-1, None], xd[1:, None]
    if derivative:
        out = (
            (6 * s**2 - 6 * s) * x0 / h
            + (3 * s**2 - 4 * s + 1) * d0
            + (-6 * s**2 + 6 * s) * x1 / h
            + (3 * s**2 - 2 * s) * d1
        )
        return np.append(out.ravel(), xd[-1])
    out = (
        (2 * s**3 - 3 * s**2 + 1) * x0
        + (s**3 - 2 * s**2 + s) * h * d0
        + (-2 * s**3 + 3 * s**2) * x1
        + (s**3 - s**2) * h * d1
    )
    return np.append(out.ravel(), x[-1])


def _linear(x: np.ndarray, refine: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, refine + 1)[:-1]
    out = x[:-1, None] + s[None, :] * np.diff(x)[:, None]
    return np.append(out.ravel(), x[-1])


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def fine_histories(sol: dict, design, refine: int = REFINE) -> dict:
    """The solution's phases on the fine grid, joined at the release (times from 0)."""
    v = sol["values"]
    drives = [d for d, kind in design.device_drives.items() if kind != "joint"]
    all_drives = list(design.device_drives)
    parts = []
    t0 = 0.0
    for k in range(2):
        n = v[f"th{k}"].size - 1
        t = t0 + np.linspace(0.0, float(v["T"][k]), n + 1)
        ph = {
            "t": _linear(t, refine),
            "theta": _cubic(v[f"th{k}"], v[f"om{k}"], t, refine),
            "omega": _cubic(v[f"om{k}"], v[f"a_th{k}"], t, refine),
            "alpha": _cubic(v[f"om{k}"], v[f"a_th{k}"], t, refine, derivative=True),
            "phase": np.full(n * refine + 1, k),
        }
        for d in drives:
            ph[f"p_{d}"] = _cubic(v[f"p_{d}{k}"], v[f"v_{d}{k}"], t, refine)
            ph[f"v_{d}"] = _cubic(v[f"v_{d}{k}"], v[f"a_{d}{k}"], t, refine)
        for d in all_drives:
            ph[f"i_{d}"] = _linear(v[f"i_{d}{k}"], refine)
        parts.append(ph)
        t0 = float(t[-1])
    # the release node appears in both phases: keep it once (the push's last)
    return {key: np.concatenate([parts[0][key], parts[1][key][1:]]) for key in parts[0]}


def reevaluate(
    sol: dict,
    design,
    unit: Unit,
    springs,
    *,
    pulley_radius: float,
    j_before: float,
    j_after: float,
    theta_range: tuple[float, float],
    regen_efficiency: float,
    refine: int = REFINE,
    smooth=None,
    rms_cycle_s: float | None = None,
) -> dict:
    """The exact re-evaluation (module docstring) of a solved device OCP."""
    v = sol["values"]
    h = fine_histories(sol, design, refine)
    all_drives = list(design.device_drives)
    ratio = dict(zip(all_drives, v["ratio"], strict=True))
    rho = dict(zip(all_drives, v["rho"], strict=True))
    count = dict(zip(all_drives, v["count"], strict=True))
    t = h["t"]
    margins: dict[str, float] = {}
    energy = copper = mech = 0.0
    force_err, force_max = 0.0, 0.0
    hist = {"t_s": t, "theta_rad": h["theta"], "omega_rad_per_s": h["omega"]}
    for d in all_drives:
        kind = design.device_drives[d]
        vel = h["omega"] if kind == "joint" else h[f"v_{d}"]
        i = h[f"i_{d}"]
        w_m = unit.motor_speed(vel, ratio[d], rho[d])
        volt = unit.voltage(i, w_m)
        p_e = count[d] * volt * i
        energy += _trapz((1 - regen_efficiency) * np.maximum(p_e, 0.0) + regen_efficiency * p_e, t)
        copper += count[d] * _trapz(unit.copper_loss(i), t)
        f = unit.drive_force(i, vel, ratio[d], rho[d], count[d], None)
        if smooth is not None:
            fs = unit.drive_force(i, vel, ratio[d], rho[d], count[d], smooth)
            force_err = max(force_err, float(np.max(np.abs(fs - f))))
        force_max = max(force_max, float(np.max(np.abs(f))))
        mech += _trapz(np.maximum(f * vel, 0.0), t)
        # the gearhead's output torque: G tau eta motoring, G tau / eta braking
        t_out = unit.output_torque(f, rho[d], count[d])
        for name, val, lim in (
            ("voltage", volt, unit.supply_voltage_V),
            ("current", i, unit.max_current_A),
            ("motor_speed", w_m, unit.max_speed_rad_s),
            ("gear_torque", t_out, unit.max_output_torque_Nm),
        ):
            m = 1.0 - float(np.max(np.abs(val))) / lim
            margins[name] = min(margins.get(name, np.inf), m)
        for name, val, lim in (
            ("current_rms", i, unit.continuous_current_A),
            ("gear_torque_rms", t_out, unit.continuous_output_torque_Nm),
        ):
            if np.isfinite(lim):
                span = float(t[-1] - t[0]) if rms_cycle_s is None else rms_cycle_s
                rms = np.sqrt(_trapz(np.asarray(val, float) ** 2, t) / span)
                margins[name] = min(margins.get(name, np.inf), 1.0 - float(rms) / lim)
        hist[f"voltage_V_{d}"] = volt
        hist[f"current_A_{d}"] = i
        hist[f"motor_speed_rad_per_s_{d}"] = w_m
        hist[f"force_{d}"] = f
    spring_margin = None
    if springs is not None:
        pos = {d: h[f"p_{d}"] for d in all_drives if design.device_drives[d] != "joint"}
        xs = design.device_compressions(pos, h["theta"], springs, pulley_radius)
        lo, hi = float(springs.x_lo), float(springs.x_hi)
        if "x_stress" in springs.sizes:
            hi = min(hi, float(springs.sizes["x_stress"]))
        span = hi - lo
        spring_margin = min(min(float(np.min(x)) - lo, hi - float(np.max(x))) / span for x in xs)
        for q, x in enumerate(xs):
            hist[f"compression_m_{q + 1}"] = np.asarray(x, float)
    lo_t, hi_t = theta_range
    joint_margin = min(float(np.min(h["theta"])) - lo_t, hi_t - float(np.max(h["theta"])))
    joint_margin /= hi_t - lo_t
    torque = np.where(h["phase"] == 0, j_before, j_after) * h["alpha"]  # on the link
    return {
        "electrical_energy_J": energy,
        "copper_loss_J": copper,
        "mechanical_positive_work_J": mech,
        "margins": margins,
        "min_motor_margin": min(margins.values()),
        "spring_margin": spring_margin,
        "joint_range_margin": joint_margin,
        "smoothing_force_error_rel": force_err / force_max if force_max > 0 else 0.0,
        "peak_joint_torque_Nm": float(np.max(np.abs(torque))),
        "histories": hist,
    }
