"""Forward re-simulation of an optimum: its motor current, fed to the forward dynamics.

The NLP decides parameters; the motor current i(t) of the optimum is its input as the
implementation applies it (the closed form at any time, vsaopt.compose.quantities). Here the
forward dynamics are written again, as an initial-value problem, with exact signs (gearhead
efficiency by the power's direction, the no-load current's friction by the speed's sign) and
integrated by scipy's Radau (``METHOD``) from the optimum's initial state:

* joint-coupled designs (rigid, pea): (J + e G^2 n J_m) theta_dd = e G A - L - k (theta - theta0)
  with A = n k_t i - n b omega_m - n k_t I_0 sgn(omega_m) and e = eta (motoring) or 1/eta;
* sea with J > 0: the joint J theta_dd = (q - theta)/c - L and the motor side
  n J_m G q_dd = A - tau_s / (G e); with J = 0 the joint is algebraic (the task's torque is the
  whole joint moment): its angle is imposed and the motor side is integrated alone, checking
  the spring torque it delivers against the required one.

L(t, theta, omega) is the task's load (vsaopt.compose.task.ImposedMotion.load_torque). Reported:
the largest angle error over the motion's range, the speed error over the peak speed, the
delivered torque's error over the peak torque, and the supply's energy recomputed from the
simulated speeds, relative to the claimed.
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.compose.evaluate import grid_values
from vsaopt.compose.terms import activate, simpson

#: the integrator (implicit: it steps through the switches of the exact signs)
METHOD = "Radau"


#: the most sign switches one re-simulation follows (beyond: a sliding mode, reported)
MAX_SWITCHES = 400


def _hybrid(rhs, switches, y0, t0: float, t1: float, modes, t_eval, max_step: float):
    """Integrate y' = rhs(t, y, modes) with each mode the sign of a switch function, restarting
    at each zero crossing with that sign flipped (exact signs, no smoothing). Returns (y at t_eval
    (shape (len(y0), len(t_eval))), the switches followed, the time integration stopped)."""
    from scipy.integrate import solve_ivp

    modes = list(modes)
    t, y = t0, np.asarray(y0, float)
    pieces = []
    count = 0
    while t < t1 and count <= MAX_SWITCHES:
        events = []
        for j, fn in enumerate(switches):

            def ev(tt, yy, j=j, fn=fn):
                return fn(tt, yy, modes)

            ev.terminal = True
            ev.direction = -modes[j]  # leaving the side the mode holds
            events.append(ev)
        sol = solve_ivp(
            lambda tt, yy: rhs(tt, yy, modes),
            (t, t1),
            y,
            method=METHOD,
            events=events,
            dense_output=True,
            rtol=1e-9,
            atol=1e-11,
            max_step=max_step,
        )
        if sol.status == -1:
            break
        pieces.append((t, sol.t[-1], sol.sol))
        if sol.status != 1:
            t = t1
            break
        j = next(i for i, te in enumerate(sol.t_events) if te.size)
        t, y = float(sol.t_events[j][0]), sol.y_events[j][0]
        modes[j] = -modes[j]
        count += 1
        if pieces and t - pieces[-1][0] <= 1e-12 * (t1 - t0):  # no progress: stuck on a switch
            t = t + 1e-9 * (t1 - t0)
            y = pieces[-1][2](min(t, pieces[-1][1]))
    out = np.full((len(y0), len(t_eval)), np.nan)
    for a, b, f in pieces:
        m = (t_eval >= a) & (t_eval <= b)
        if m.any():
            out[:, m] = f(t_eval[m])
    return out, count, t


def resimulate(problem, face, p: dict, intervals: int) -> dict | None:
    """The re-simulation's errors (module docstring), or None without a motor."""
    from scipy.interpolate import CubicSpline

    train = problem.device.train
    if train is None:
        return None
    task = problem.task
    mo, ge, n = train.motor, train.gearhead, train.count
    G, eta = p["ratio"], ge.efficiency
    jm = n * (mo.rotor_inertia_kg_m2 + ge.inertia_kg_m2)
    kt = mo.torque_constant_Nm_per_A
    J = task.body.inertia_kg_m2
    t0, t1 = task.window

    # the input as applied: the closed-form current on the re-evaluation's points, a cubic
    # spline between them
    tc, _, qc = grid_values(problem, face, p, 4 * intervals)
    current = CubicSpline(tc, qc["current_A"])

    def drive_a(t: float, omega_m: float, s_speed: int) -> float:
        """n k_t i - n b omega_m - n k_t I_0 sgn(omega_m), the sign held by the mode."""
        return (
            n * kt * float(current(t))
            - n * mo.viscous_friction_Nm_s_per_rad * omega_m
            - n * kt * mo.no_load_current_A * s_speed
        )

    def e_of(modes) -> float:
        """The gearhead's factor: eta motoring (torque and speed of one sign), else 1/eta."""
        return eta if modes[0] == modes[1] else 1.0 / eta

    tg, _, ref = grid_values(problem, face, p, intervals)
    kin0 = task.kinematics(np.array([t0]))
    probe = min(t0 + 1e-6 * (t1 - t0), t1)
    kp = task.kinematics(np.array([t0, probe]))
    if face.coupling == "joint":
        if J + G * G * jm <= 0:
            return {"skipped": "no inertia to integrate (J = 0 and a massless rotor)"}
        k, th0 = p.get("k", 0.0), p.get("theta0", 0.0)

        def accel(t, y, modes):
            th, om = y
            a = drive_a(t, G * om, modes[0])
            load = float(task.load_torque(t, th, om)) + k * (th - th0)
            e = e_of(modes)
            return (e * G * a - load) / (J + e * G * G * jm), a

        def rhs(t, y, modes):
            return [y[1], accel(t, y, modes)[0]]

        def speed(t, y, modes):
            return y[1]

        def torque(t, y, modes):
            al, a = accel(t, y, modes)
            return a - jm * G * al

        y0 = [float(kin0.theta[0]), float(kin0.omega[0])]
        s0 = np.sign(kp.omega[1]) or 1.0
        tau0 = np.sign(ref["output_torque_Nm"][1]) or 1.0
    else:
        c = p["c"]
        if jm <= 0:
            return {"skipped": "a massless rotor: the sea's motor side is algebraic"}
        imposed = J <= 0

        def joint(t, y):
            if imposed:
                return float(task.kinematics(np.array([t])).theta[0]), None
            return y[0], y[1]

        def rhs(t, y, modes):
            q, v = y[-2], y[-1]
            th, om = joint(t, y)
            tau_s = (q - th) / c
            qdd = (drive_a(t, G * v, modes[0]) - tau_s / (G * e_of(modes))) / (jm * G)
            if imposed:
                return [v, qdd]
            return [om, (tau_s - float(task.load_torque(t, th, om))) / J, v, qdd]

        def speed(t, y, modes):
            return y[-1]

        def torque(t, y, modes):
            return (y[-2] - joint(t, y)[0]) / c

        q0 = [float(ref["drive_angle_rad"][0]), float(ref["drive_speed_rad_per_s"][0])]
        y0 = q0 if imposed else [float(kin0.theta[0]), float(kin0.omega[0]), *q0]
        s0 = np.sign(ref["drive_speed_rad_per_s"][1]) or 1.0
        tau0 = np.sign(ref["output_torque_Nm"][1]) or 1.0
    y, switches, t_end = _hybrid(
        rhs, [speed, torque], y0, t0, t1, [int(s0), int(tau0)], tg, (t1 - t0) / intervals
    )
    out = {"switches": switches}
    if np.isnan(y).any():
        out["failed"] = (
            f"the integration stopped at t = {t_end:.6g} s after {switches} sign "
            "switches (a sliding mode of the exact signs)"
        )
        return out
    return out | _errors(problem, face, p, tg, y, ref, intervals)


def _errors(problem, face, p, tg, y, ref, intervals) -> dict:
    train = problem.device.train
    mo, n = train.motor, train.count
    G = p["ratio"]
    i = np.asarray(ref["current_A"], float)
    if face.coupling == "series" and y.shape[0] == 2:  # drive side only
        q, v = y
        theta = ref["theta_rad"]
        tau_sim = (q - theta) / p["c"]
        omega_m = G * v
        out = {"integrated": "the sea's motor side along the imposed joint angle (J = 0)"}
        out["torque_error"] = float(
            np.max(np.abs(tau_sim - ref["joint_torque_Nm"]))
            / max(np.max(np.abs(ref["joint_torque_Nm"])), 1e-12)
        )
    else:
        th, om = y[0], y[1]
        out = {"integrated": "the joint and its drive from the optimum's initial state"}
        rng = max(float(np.ptp(ref["theta_rad"])), 1e-12)
        out["angle_error"] = float(np.max(np.abs(th - ref["theta_rad"])) / rng)
        kin = problem.task.kinematics(tg)
        out["speed_error"] = float(
            np.max(np.abs(om - kin.omega)) / max(np.max(np.abs(kin.omega)), 1e-12)
        )
        omega_m = G * (y[3] if y.shape[0] == 4 else om)
    pe = n * (mo.terminal_resistance_ohm * i + mo.torque_constant_Nm_per_A * omega_m) * i
    _, w = simpson(tg[0], tg[-1], intervals)
    e_sim = float(w @ activate(pe, "net", problem.device.regen_efficiency))
    e_ref = float(w @ activate(ref["electrical_power_W"], "net", problem.device.regen_efficiency))
    scale = max(abs(e_ref), float(w @ np.abs(ref["electrical_power_W"])), 1e-12)
    out["energy_J"] = e_sim
    out["energy_error"] = abs(e_sim - e_ref) / scale if math.isfinite(e_sim) else math.inf
    return out
