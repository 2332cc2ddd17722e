"""Forward re-simulation of a design of several drives with motors (vsaopt.compose.paper_designs).

The optimum's motor currents i_j(t) (each drive's, the closed form at the re-evaluation's points,
a cubic spline between them) drive the joint and every drive as free states, with exact signs,
integrated by vsaopt.compose.hybrid's Radau from the optimum's initial state:

* the joint: J theta_dd = tau_s(theta, q) - L(t, theta, omega), tau_s the springs' torque on it
  (eqs. (2), (3), (7) for the antagonistic pair; r (F(x + d) - F(x - d)) for the serial one,
  ``face.loads``) and L the task's load;
* drive j at position q_j [m or rad] with N_j = G_j / rho_j motor radians per unit of q_j
  (rho_j its capstan, 1 on a rotary drive): n J_m N_j q_j_dd = A_j - s_j F - f_j / (N_j e_j),
  A_j = n k_t i_j - n b N_j q_j_d, F = n k_t I_0 the no-load current's Coulomb friction, f_j
  the springs' load on the drive and e_j = eta while motoring, 1 / eta while the load drives it.

Each drive sticks and slips on its own (vsaopt.compose.resim._Drive's rule: held at a stop while
the torque its friction must supply stays within F); every switch is an event. Reported: the
joint's angle and speed errors, each drive's position error over its travel, and the supply's
energy from the simulated motor speeds (summed over the drives) against the optimum's.
"""

from __future__ import annotations

import math

import numpy as np

from vsaopt.compose.evaluate import grid_values
from vsaopt.compose.hybrid import inertia_at, integrate
from vsaopt.compose.quantities import drive_capstan, drive_ratio
from vsaopt.compose.task import segment_slices
from vsaopt.compose.terms import activate, integral


class PairDrives:
    """The hybrid model (module docstring): y = [theta, omega, q_1, v_1, q_2, v_2, ...]; modes
    a tuple (s_1, d_1, s_2, d_2, ...) with s_j the drive's speed mode (+1, -1 sliding, 0 held)
    and d_j the sign of its gearhead's input torque."""

    def __init__(self, problem, face, p: dict, currents: dict):
        train = problem.device.train
        mo, ge, n = train.motor, train.gearhead, train.count
        self.task, self.face, self.p, self.currents = problem.task, face, p, currents
        self.names = face.drive_names
        self.N = [drive_ratio(p, d) / drive_capstan(face, p, d) for d in self.names]
        self.eta = ge.efficiency
        self.jm = n * (mo.rotor_inertia_kg_m2 + ge.inertia_kg_m2)
        self.n, self.kt, self.b = n, mo.torque_constant_Nm_per_A, mo.viscous_friction_Nm_s_per_rad
        self.F = n * self.kt * mo.no_load_current_A
        self.J = problem.task.body.inertia_kg_m2

    def _pos(self, y) -> dict:
        return {d: y[2 + 2 * j] for j, d in enumerate(self.names)}

    def _e(self, s: int, d: int) -> float:
        return self.eta if s * d >= 0 else 1.0 / self.eta

    def _loads(self, y) -> tuple:
        return self.face.loads(y[0], self._pos(y), self.p)

    def _drive(self, t, y, j: int) -> float:
        """n k_t i_j - n b omega_m (the motors' torque before their Coulomb friction)."""
        v = y[3 + 2 * j]
        i = float(self.currents[self.names[j]](t))
        return self.n * self.kt * i - self.n * self.b * self.N[j] * v

    def excess(self, t, y, j: int, s: int, d: int) -> float:
        """Drive j held: the torque its friction must supply."""
        f = self._loads(y)[1][self.names[j]]
        return self._drive(t, y, j) - f / (self.N[j] * self._e(s, d))

    def gear_torque(self, t, y, j: int, s: int, d: int) -> float:
        """The gearhead's input torque of drive j while sliding."""
        f = self._loads(y)[1][self.names[j]]
        return f / (self.N[j] * self._e(s, d))

    def rhs(self, t, y, modes):
        tau, loads = self._loads(y)
        th, om = y[0], y[1]
        out = [om, (tau - float(self.task.load_torque(t, th, om))) / self.J]
        for j, name in enumerate(self.names):
            s, d = modes[2 * j], modes[2 * j + 1]
            v = y[3 + 2 * j]
            if s == 0:
                out += [0.0, 0.0]
                continue
            a = self._drive(t, y, j) - self.F * s - loads[name] / (self.N[j] * self._e(s, d))
            out += [v, a / (self.jm * self.N[j])]
        return out

    def resolve(self, t, y, j: int, d: int) -> int:
        """Drive j's speed mode at a stop: held while the excess stays within F."""
        for s in (1, -1):
            if s * self.excess(t, y, j, s, d) > self.F:
                return s
        return 0

    def events(self, modes):
        out = []
        for j in range(len(self.names)):
            s, d = modes[2 * j], modes[2 * j + 1]

            def put(new_s=None, new_d=None, j=j):
                def transition(t, y, m=tuple(modes)):
                    m = list(m)
                    dd = m[2 * j + 1] if new_d is None else new_d
                    m[2 * j + 1] = dd
                    m[2 * j] = self.resolve(t, y, j, dd) if new_s == "resolve" else new_s
                    return tuple(m)

                return transition

            if s == 0:
                out.append((lambda t, y, j=j, d=d: self.excess(t, y, j, 1, d) - self.F, 1, put(1)))
                out.append(
                    (lambda t, y, j=j, d=d: self.excess(t, y, j, -1, d) + self.F, -1, put(-1))
                )
            else:
                out.append((lambda t, y, j=j: y[3 + 2 * j], -s, put("resolve")))
                out.append(
                    (
                        lambda t, y, j=j, s=s, d=d: self.gear_torque(t, y, j, s, d),
                        -d,
                        put(s, -d),
                    )
                )
        return out


def resimulate(problem, face, p: dict, intervals: int) -> dict:
    """The re-simulation's errors (module docstring)."""
    from scipy.interpolate import CubicSpline

    task = problem.task
    if (
        problem.device.train.motor.rotor_inertia_kg_m2 + problem.device.train.gearhead.inertia_kg_m2
        <= 0
    ):
        return {"skipped": "a massless rotor: the drives' motor sides are algebraic"}
    if task.body.inertia_kg_m2 <= 0:
        return {"skipped": "no joint inertia to integrate (J = 0)"}
    t0, t1 = task.window
    tc, _, qc = grid_values(problem, face, p, 4 * intervals)
    fine, coarse = segment_slices(task, 4 * intervals), segment_slices(task, intervals)
    tg, wg, ref = grid_values(problem, face, p, intervals)
    names = face.drive_names

    def splines(sl):
        return {d: CubicSpline(tc[sl], qc[f"{d}_current_A"][sl]) for d in names}

    model = PairDrives(problem, face, p, splines(fine[0]))
    kin0 = task.kinematics(np.array([t0]))
    y_start = [float(kin0.theta[0]), float(kin0.omega[0])]
    for d in names:
        y_start += [float(ref[f"{d}_position"][0]), float(ref[f"{d}_rate"][0])]
    y = np.full((len(y_start), tg.size), np.nan)
    switches, t_end = 0, t0
    for sf, sg in zip(fine, coarse, strict=True):
        a, b = float(tg[sg][0]), float(tg[sg][-1])
        model.currents = splines(sf)
        model.J = inertia_at(task, 0.5 * (a + b))
        modes = []
        for j, d in enumerate(names):
            dj = int(np.sign(ref[f"{d}_force"][sg][1]) or 1)
            sj = int(np.sign(y_start[3 + 2 * j]))
            modes += [sj if sj else model.resolve(a, np.asarray(y_start), j, dj), dj]
        ys, n_sw, t_end = integrate(model, y_start, a, b, modes, tg[sg], (t1 - t0) / intervals)
        y[:, sg], switches = ys, switches + n_sw
        if np.isnan(ys).any():
            break
        y_start = list(ys[:, -1])
    out: dict = {"switches": switches}
    if np.isnan(y).any():
        out["failed"] = (
            f"the integration stopped at t = {t_end:.6g} s after {switches} mode switches"
        )
        return out
    return out | _errors(problem, model, tg, y, ref, wg)


def _errors(problem, model: PairDrives, tg, y, ref, w) -> dict:
    mo, n = problem.device.train.motor, problem.device.train.count
    out = {"integrated": "the joint and each drive from the optimum's initial state"}
    rng = max(float(np.ptp(ref["theta_rad"])), 1e-12)
    out["angle_error"] = float(np.max(np.abs(y[0] - ref["theta_rad"])) / rng)
    kin = problem.task.kinematics(tg)
    out["speed_error"] = float(
        np.max(np.abs(y[1] - kin.omega)) / max(np.max(np.abs(kin.omega)), 1e-12)
    )
    pe = []
    for j, d in enumerate(model.names):
        q_ref = np.asarray(ref[f"{d}_position"], float)
        travel = max(float(np.ptp(q_ref)), 1e-12)
        out[f"{d}_position_error"] = float(np.max(np.abs(y[2 + 2 * j] - q_ref)) / travel)
        i = np.asarray(ref[f"{d}_current_A"], float)
        omega_m = model.N[j] * y[3 + 2 * j]
        pe.append(n * (mo.terminal_resistance_ohm * i + mo.torque_constant_Nm_per_A * omega_m) * i)
    pe = np.vstack(pe)
    r = problem.device.regen_efficiency
    e_sim = integral(w, activate(pe, "net", r))
    e_ref = integral(w, activate(np.asarray(ref["electrical_power_W"], float), "net", r))
    scale = max(abs(e_ref), integral(w, np.abs(ref["electrical_power_W"])), 1e-12)
    out["energy_J"] = e_sim
    out["energy_error"] = abs(e_sim - e_ref) / scale if math.isfinite(e_sim) else math.inf
    return out
