"""Forward re-simulation of an optimum: its motor current, fed to the forward dynamics.

The NLP decides parameters; the motor current i(t) of the optimum is its input as the
implementation applies it (the closed form at any time, vsaopt.compose.quantities). Here the
forward dynamics are written again, as an initial-value problem, with exact signs (gearhead
efficiency by the power's direction, the no-load current's friction by the speed's sign) and
integrated by scipy's Radau (vsaopt.compose.hybrid) from the optimum's initial state:

* joint-coupled designs (rigid, pea): (J + e G^2 n J_m) theta_dd = e G A - L - k (theta - theta0)
  with A = n k_t i - n b omega_m - n k_t I_0 sgn(omega_m) and e = eta (motoring) or 1/eta;
* sea with J > 0: the joint J theta_dd = (q - theta)/c - L and the motor side
  n J_m G q_dd = A - tau_s / (G e); with J = 0 the joint is algebraic (the task's torque is the
  whole joint moment): its angle is imposed and the motor side is integrated alone, checking
  the spring torque it delivers against the required one.

The no-load current's Coulomb friction sticks and slips: at a stop the motor is held while the
torque its friction must supply stays within F = n k_t I_0 (a rest-to-rest move starts and ends
so), and slides again when it exceeds it (``_Drive``); every switch is an event of the
integration, so no sign is ever smoothed.

L(t, theta, omega) is the task's load (vsaopt.compose.task.ImposedMotion.load_torque). Reported:
the largest angle error over the motion's range, the speed error over the peak speed, the
delivered torque's error over the peak torque, and the supply's energy recomputed from the
simulated speeds, relative to the larger of the claimed energy and the energy through the
supply (the integral of |P|: a near-zero net energy is not a scale).
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.compose.evaluate import grid_values
from vsaopt.compose.hybrid import inertia_at, integrate
from vsaopt.compose.task import segment_slices
from vsaopt.compose.terms import activate


class _Drive:
    """The drive's exact-sign dynamics with stick and slip of its Coulomb friction.

    modes = (s, d): s the motor's speed mode (+1, -1 sliding; 0 stuck: the friction holds it
    while the torque it must hold stays within the friction F = n k_t I_0), d the sign of the
    gearhead's input torque (the efficiency is eta when s and d agree: motoring, else 1/eta).
    Joint-coupled designs integrate (theta, omega); a sea with J > 0 (theta, omega, q, v); a sea
    with J = 0 (q, v) along the imposed joint angle."""

    def __init__(self, problem, face, p: dict, current):
        train = problem.device.train
        mo, ge, n = train.motor, train.gearhead, train.count
        self.task, self.face, self.p, self.current = problem.task, face, p, current
        self.G, self.eta = p["ratio"], ge.efficiency
        self.jm = n * (mo.rotor_inertia_kg_m2 + ge.inertia_kg_m2)
        self.n, self.kt, self.b = n, mo.torque_constant_Nm_per_A, mo.viscous_friction_Nm_s_per_rad
        self.F = n * self.kt * mo.no_load_current_A
        self.J = problem.task.body.inertia_kg_m2
        self.series = face.coupling == "series"
        self.imposed = self.series and self.J <= 0

    def e(self, modes) -> float:
        return self.eta if modes[0] * modes[1] >= 0 else 1.0 / self.eta

    def _joint(self, t, y):
        if self.imposed:
            return float(self.task.kinematics(np.array([t])).theta[0]), 0.0
        return y[0], y[1]

    def speed(self, t, y) -> float:
        """The motor side's speed coordinate (omega for joint coupling, v for a sea)."""
        return y[-1] if self.series else y[1]

    def _load(self, t, y) -> float:
        th, om = self._joint(t, y)
        if self.series:
            return (y[-2] - th) / self.p["c"]  # the spring torque the drive holds
        k, th0 = self.p.get("k", 0.0), self.p.get("theta0", 0.0)
        return float(self.task.load_torque(t, th, om)) + k * (th - th0)

    def _drive(self, t, y) -> float:
        """n k_t i - n b omega_m (the motors' torque before their Coulomb friction)."""
        return self.n * self.kt * float(self.current(t)) - self.n * self.b * self.G * self.speed(
            t, y
        )

    def excess(self, t, y, modes) -> float:
        """With the motor held: the torque its friction must supply (the drive's torque less
        what the load takes through the gearhead)."""
        return self._drive(t, y) - self._load(t, y) / (self.G * self.e(modes))

    def gear_torque(self, t, y, modes) -> float:
        """The gearhead's input torque while sliding."""
        if self.series:
            return self._load(t, y) / (self.G * self.e(modes))
        a = self._drive(t, y) - self.F * modes[0]
        return a - self.jm * self.G * self._accel(t, y, modes)

    def _accel(self, t, y, modes) -> float:
        e = self.e(modes)
        a = self._drive(t, y) - self.F * modes[0]
        if self.series:
            return (a - self._load(t, y) / (self.G * e)) / (self.jm * self.G)
        return (e * self.G * a - self._load(t, y)) / (self.J + e * self.G**2 * self.jm)

    def rhs(self, t, y, modes):
        held = modes[0] == 0
        if self.series:
            q_dd = 0.0 if held else self._accel(t, y, modes)
            if self.imposed:
                return [y[1], q_dd]
            th, om = y[0], y[1]
            al = ((y[2] - th) / self.p["c"] - float(self.task.load_torque(t, th, om))) / self.J
            return [om, al, y[3], q_dd]
        return [y[1], 0.0 if held else self._accel(t, y, modes)]

    def resolve(self, t, y, d: int):
        """The mode at a stop (speed zero): held while the excess stays within F, else sliding
        its way."""
        for s in (1, -1):
            if s * self.excess(t, y, (s, d)) > self.F:
                return (s, d)
        return (0, d)

    def events(self, modes):
        s, d = modes
        out = []
        if s == 0:
            out.append((lambda t, y: self.excess(t, y, (1, d)) - self.F, 1, lambda t, y: (1, d)))
            out.append((lambda t, y: self.excess(t, y, (-1, d)) + self.F, -1, lambda t, y: (-1, d)))
        else:
            out.append((lambda t, y: self.speed(t, y), -s, lambda t, y: self.resolve(t, y, d)))
            out.append((lambda t, y: self.gear_torque(t, y, modes), -d, lambda t, y: (s, -d)))
        return out


def resimulate(problem, face, p: dict, intervals: int) -> dict | None:
    """The re-simulation's errors (module docstring), or None without a motor."""
    from scipy.interpolate import CubicSpline

    train = problem.device.train
    if train is None:
        return None
    if hasattr(face, "drives"):  # several drives (vsaopt.compose.pair_resim)
        from vsaopt.compose import pair_resim

        return pair_resim.resimulate(problem, face, p, intervals)
    task = problem.task
    t0, t1 = task.window
    # the input as applied: the closed-form current on the re-evaluation's points, a cubic
    # spline between them
    tc, _, qc = grid_values(problem, face, p, 4 * intervals)
    fine, coarse = segment_slices(task, 4 * intervals), segment_slices(task, intervals)
    model = _Drive(problem, face, p, CubicSpline(tc[fine[0]], qc["current_A"][fine[0]]))
    if model.series and model.jm <= 0:
        return {"skipped": "a massless rotor: the sea's motor side is algebraic"}
    if not model.series and model.J + model.G**2 * model.jm <= 0:
        return {"skipped": "no inertia to integrate (J = 0 and a massless rotor)"}
    tg, wg, ref = grid_values(problem, face, p, intervals)
    kin0 = task.kinematics(np.array([t0]))
    q0 = [float(ref["drive_angle_rad"][0]), float(ref["drive_speed_rad_per_s"][0])]
    joint0 = [float(kin0.theta[0]), float(kin0.omega[0])]
    y = np.full((2 if model.imposed else 2 + 2 * model.series, tg.size), np.nan)
    y_start, switches, t_end = q0 if model.imposed else joint0 + (q0 if model.series else []), 0, t0
    # one smooth segment at a time (a task of segments, vsaopt.compose.throw_task: the input and
    # the inertia change at its boundaries; the state carries over)
    for sf, sg in zip(fine, coarse, strict=True):
        a, b = float(tg[sg][0]), float(tg[sg][-1])
        model.current = CubicSpline(tc[sf], qc["current_A"][sf])
        model.J = inertia_at(task, 0.5 * (a + b))
        d0 = int(np.sign(ref["output_torque_Nm"][sg][1]) or 1)
        s0 = int(np.sign(model.speed(a, y_start)))
        modes = (s0, d0) if s0 else model.resolve(a, y_start, d0)
        ys, n_sw, t_end = integrate(model, y_start, a, b, modes, tg[sg], (t1 - t0) / intervals)
        y[:, sg], switches = ys, switches + n_sw
        if np.isnan(ys).any():
            break
        y_start = ys[:, -1]
    out = {"switches": switches}
    if np.isnan(y).any():
        out["failed"] = (
            f"the integration stopped at t = {t_end:.6g} s after {switches} mode switches"
        )
        return out
    return out | _errors(problem, face, p, tg, y, ref, wg)


def _errors(problem, face, p, tg, y, ref, w) -> dict:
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
    e_sim = float(w @ activate(pe, "net", problem.device.regen_efficiency))
    e_ref = float(w @ activate(ref["electrical_power_W"], "net", problem.device.regen_efficiency))
    scale = max(abs(e_ref), float(w @ np.abs(ref["electrical_power_W"])), 1e-12)
    out["energy_J"] = e_sim
    out["energy_error"] = abs(e_sim - e_ref) / scale if math.isfinite(e_sim) else math.inf
    return out
