"""A device-limited optimum re-simulated: its inputs forward through the model (issue 31).

The device OCP (vsaopt.ocp.device) takes the winding currents as its controls, at the
nodes, and its trapezoidal rule reads them linearly between the nodes (as the
re-evaluation does, vsaopt.studies.device_check). This module applies exactly those
inputs, the currents piecewise linear in time over each phase's nodes, with the
optimum's static design (gear ratios, capstans, unit counts, springs, phase durations),
to the model's differential equations from the optimum's initial state, and integrates
them with an independent integrator (scipy.integrate.solve_ivp, Radau, interval by
interval so that the inputs' kinks fall on its step ends): the push with the ball
(J_before) for the push's duration, then the braking (J_after).

Two simulations: with the OCP's own smoothed signs (``smooth`` = its Smoothing), whose
difference from the optimum is the transcription's error alone, and with the exact signs
of friction and efficiency (``smooth=None``), the model itself. Each reports the release
speed omega(T_push), the electrical energy sum_d n_d int [(1 - eta_r) max(P_d, 0) +
eta_r P_d] dt (an extra state, so integrated to the solver's tolerance), the joint's and
the springs' ranges and the motor limits on the simulated motion (a grid 8 times the
nodes), and the relative errors of the speed and energy against the optimum's.
"""

from __future__ import annotations

import bisect
import functools
import math

import numpy as np

from vsaopt.physics.motor_unit import Unit

#: The re-simulation must reach the optimum's release speed within this share (issue 31).
SPEED_TOL = 0.01
#: ... and its electrical energy within this share.
ENERGY_TOL = 0.02
#: The smoothing's residual (exact-sign against smoothed re-simulation) allowed, in both.
SMOOTHING_TOL = 0.01
#: The integrator's tolerances: relative, and absolute per state scale (rad, rad/s, m or
#: rad, m/s or rad/s, J). Far below the 1 % the errors are judged by.
RTOL = 1e-8
#: Points per interval at which the simulated motion's limits are read.
SAMPLES = 8
#: The integrator's budget of evaluations of the dynamics over the whole motion: a
#: simulation that needs more (a sliding mode of the exact signs chattering, or a motion
#: that diverges) is reported as failed, never as a result.
MAX_CALLS = 200_000
#: ... with the exact signs, whose sliding modes stall it at once (``resimulate``).
EXACT_CALLS = 30_000
#: The tanh width (rad/s of motor speed, W of shaft power) standing for the exact signs
#: where those stall the integrator (``resimulate``): 2000 times below the OCP's last.
STIFF_WIDTH = 1e-4


class _Stalled(RuntimeError):
    pass


@functools.cache
def radau():
    """scipy's Radau (solve_ivp's ``method="Radau"``: the same steps, the same numbers)
    with its dense LU factorisations and solves calling LAPACK's getrf and getrs directly,
    as scipy.linalg.lu_factor and lu_solve do (overwriting, inputs checked finite), without
    their per-call array dispatch, which costs more than these 7 x 7 systems."""
    import warnings

    from scipy.integrate import Radau
    from scipy.linalg import LinAlgWarning
    from scipy.linalg.lapack import get_lapack_funcs

    funcs: dict = {}

    def lapack(name: str, *arrays):
        key = (name, *(a.dtype.char for a in arrays))
        if key not in funcs:
            funcs[key] = get_lapack_funcs((name,), arrays)[0]
        return funcs[key]

    def finite(a):
        a = np.asarray(a)
        if not np.isfinite(a).all():
            raise ValueError("array must not contain infs or NaNs")
        return a

    def solve_lu(lu_piv, b):
        (lu, piv), b = lu_piv, finite(b)
        x, info = lapack("getrs", lu, b)(lu, piv, b, trans=0, overwrite_b=True)
        if info:
            raise ValueError(f"illegal value in {-info}th argument of internal gesv|posv")
        return x

    class LapackRadau(Radau):
        def __init__(self, *args, **kw):
            super().__init__(*args, **kw)
            if isinstance(self.J, np.ndarray):  # dense (no jac_sparsity)
                self.lu, self.solve_lu = self._lu, solve_lu

        def _lu(self, a):
            self.nlu += 1
            a = finite(a)
            lu, piv, info = lapack("getrf", a)(a, overwrite_a=True)
            if info < 0:
                raise ValueError(f"illegal value in {-info}th argument of internal getrf")
            if info > 0:
                msg = f"Diagonal number {info} is exactly zero. Singular matrix."
                warnings.warn(msg, LinAlgWarning, stacklevel=2)
            return lu, piv

    return LapackRadau


def _slopes(design, drives, r):
    from vsaopt.ocp.device_colloc import slopes

    return slopes(design, drives, r)


def resimulate(sol: dict, design, unit: Unit, springs, *, smooth=None, **kw) -> dict:
    """The forward simulation of the module docstring, with ``smooth`` (None: exact signs).

    Where the exact signs stall the integrator (a sliding mode: a motor held at zero speed
    inside its friction band makes sgn chatter, which the model's exact form leaves
    undefined), the simulation is repeated with tanh signs of width ``STIFF_WIDTH``, far
    narrower than any speed or power the model resolves, which Radau integrates as the
    sliding mode; ``signs`` says which was used and ``exact_message`` why."""
    import warnings

    with warnings.catch_warnings():  # Radau's finite-difference Jacobian at a sign's jump
        warnings.simplefilter("ignore", RuntimeWarning)
        return _resimulate(sol, design, unit, springs, smooth=smooth, **kw)


def _resimulate(sol: dict, design, unit: Unit, springs, *, smooth=None, **kw) -> dict:
    out = _simulate(sol, design, unit, springs, smooth=smooth, **kw)
    if smooth is not None or out["success"]:
        return out | {"signs": "exact" if smooth is None else f"tanh {smooth.power_W:g}"}
    from vsaopt.physics.motor_unit import Smoothing

    stiff = Smoothing(STIFF_WIDTH, STIFF_WIDTH)
    again = _simulate(sol, design, unit, springs, smooth=stiff, **kw)
    return again | {
        "exact_signs": False,
        "signs": f"tanh {STIFF_WIDTH:g} (the exact signs' sliding mode)",
        "exact_message": out["message"],
    }


def _simulate(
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
    smooth=None,
    energy: float | None = None,
    rms_cycle_s: float | None = None,
) -> dict:
    """One forward simulation (``resimulate``). ``energy``: the optimum's energy to compare
    with (default: from the values' nodes)."""
    from scipy.integrate import solve_ivp

    from vsaopt.ocp.device_solve import node_energy

    dyn = _dynamics(sol, design, unit, springs, pulley_radius, regen_efficiency, smooth)
    rhs, y, atol = dyn["rhs"], dyn["y0"], dyn["atol"]
    v, all_drives, drives, joint = sol["values"], dyn["all"], dyn["drives"], dyn["joint"]
    ratio, rho, count, nd, r = (
        dyn["ratio"],
        dyn["rho"],
        dyn["count"],
        len(dyn["drives"]),
        pulley_radius,
    )
    eta_r = regen_efficiency
    t0, samples, release, ok, message = 0.0, [], math.nan, True, ""
    for k, jj in enumerate((j_before, j_after)):
        n = v[f"th{k}"].size - 1
        dur = float(v["T"][k])
        tk = np.linspace(0.0, dur, n + 1)
        cur = {d: np.asarray(v[f"i_{d}{k}"], float) for d in all_drives}
        for j in range(n):
            ts = np.linspace(tk[j], tk[j + 1], SAMPLES + 1)
            try:
                res = solve_ivp(
                    rhs,
                    (tk[j], tk[j + 1]),
                    y,
                    method=radau(),
                    t_eval=ts,
                    rtol=RTOL,
                    atol=atol,
                    args=(tk, cur, jj),
                )
            except _Stalled as exc:
                ok, message = False, f"phase {k}, interval {j}: {exc}"
                break
            if not res.success or not np.all(np.isfinite(res.y)):
                ok, message = False, f"phase {k}, interval {j}: {res.message}"
                break
            first = 0 if (k == 0 and j == 0) else 1
            for q in range(first, ts.size):
                i_q = {d: float(np.interp(ts[q], tk, cur[d])) for d in all_drives}
                samples.append((t0 + ts[q], res.y[:, q].copy(), i_q))
            y = res.y[:, -1].copy()
        if not ok:
            break
        if k == 0:
            release = float(y[1])
        t0 += dur
    out: dict = {"success": ok, "message": message, "exact_signs": smooth is None}
    if not ok:
        return out | {"release_speed_rad_per_s": None, "electrical_energy_J": None}
    e_opt = energy if energy is not None else node_energy(v, all_drives, eta_r)
    e_sim = float(y[-1])
    w_opt = float(v["release"][0])
    out |= {
        "release_speed_rad_per_s": release,
        "electrical_energy_J": e_sim,
        "speed_error_rel": (release - w_opt) / abs(w_opt),
        "energy_error_rel": (e_sim - e_opt) / abs(e_opt) if e_opt else None,
        "end_speed_rad_per_s": float(y[1]),
    }
    out |= _margins(
        samples,
        design,
        unit,
        springs,
        drives,
        joint,
        all_drives,
        ratio,
        rho,
        count,
        r,
        theta_range,
        nd,
        rms_cycle_s,
    )
    return out


def _sign(x):
    """np.sign of one number, without a ufunc call: 0 for either zero, NaN kept."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 if x == 0.0 else x


def _tanh_sign(width: float):
    """The smoothed sign tanh(x / width) of vsaopt.physics.motor_unit (numpy's tanh)."""
    return lambda x: np.tanh(x / width)


def _interp_all(x, xs: list, ys: list) -> list:
    """[numpy.interp(x, xs, y) for y in ys] for one x and strictly increasing ``xs`` (lists):
    numpy's own steps (its search, its end values and the slope form with its fallback
    where that is not a number), the same numbers without an array call per drive."""
    if x != x:
        return [x for _ in ys]
    last = len(xs) - 1
    if x > xs[last]:
        return [y[last] for y in ys]
    if x < xs[0]:
        return [y[0] for y in ys]
    j = bisect.bisect_right(xs, x) - 1
    if j == last or xs[j] == x:
        return [y[j] for y in ys]
    x_j, x_k = xs[j], xs[j + 1]
    out = []
    for y in ys:
        slope = (y[j + 1] - y[j]) / (x_k - x_j)
        v = slope * (x - x_j) + y[j]
        if v != v:
            v = slope * (x - x_k) + y[j + 1]
            if v != v and y[j] == y[j + 1]:
                v = y[j]
        out.append(v)
    return out


def _pscale(design, d) -> float:
    return 1e-2 if design.device_drives[d] == "linear" else 1.0


def _margins(
    samples,
    design,
    unit,
    springs,
    drives,
    joint,
    all_drives,
    ratio,
    rho,
    count,
    r,
    theta_range,
    nd,
    rms_cycle_s,
) -> dict:
    """The joint's and the springs' ranges and the motor limits on the simulated motion."""
    t = np.array([s[0] for s in samples])
    states = np.array([s[1] for s in samples])
    th = states[:, 0]
    lo_t, hi_t = theta_range
    joint_margin = min(float(th.min()) - lo_t, hi_t - float(th.max())) / (hi_t - lo_t)
    margins: dict[str, float] = {}
    for d in all_drives:
        vel = states[:, 1] if d == joint else states[:, 2 + nd + drives.index(d)]
        i = np.array([s[2][d] for s in samples])
        w_m = unit.motor_speed(vel, ratio[d], rho[d])
        t_out = unit.gear_output_torque(i, w_m, ratio[d], None)
        for name, val, lim in (
            ("voltage", unit.voltage(i, w_m), unit.supply_voltage_V),
            ("current", i, unit.max_current_A),
            ("motor_speed", w_m, unit.max_speed_rad_s),
            ("gear_torque", t_out, unit.max_output_torque_Nm),
        ):
            m = 1.0 - float(np.max(np.abs(val))) / lim
            margins[name] = min(margins.get(name, np.inf), m)
        span = float(t[-1] - t[0]) if rms_cycle_s is None else rms_cycle_s
        for name, val, lim in (
            ("current_rms", i, unit.continuous_current_A),
            ("gear_torque_rms", t_out, unit.continuous_output_torque_Nm),
        ):
            if np.isfinite(lim):
                sq = np.asarray(val, float) ** 2
                rms = math.sqrt(float(np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(t))) / span)
                margins[name] = min(margins.get(name, np.inf), 1.0 - rms / lim)
    spring_margin = None
    if springs is not None and nd:
        pos = {d: states[:, 2 + a] for a, d in enumerate(drives)}
        xs = design.device_compressions(pos, th, springs, r)
        lo, hi = float(springs.x_lo), float(springs.x_hi)
        if "x_stress" in springs.sizes:
            hi = min(hi, float(springs.sizes["x_stress"]))
        spring_margin = min(
            min(float(np.min(x)) - lo, hi - float(np.max(x))) / (hi - lo) for x in xs
        )
    return {
        "joint_range_margin": joint_margin,
        "spring_margin": spring_margin,
        "motor_margins": margins,
        "min_motor_margin": min(margins.values()),
    }


def _dynamics(sol, design, unit: Unit, springs, pulley_radius, regen_efficiency, smooth) -> dict:
    """The model's right-hand side rhs(t, y, node times, node currents, J) for the state
    y = (theta, omega, p_d.., v_d.., energy), its initial state and tolerances."""
    v = sol["values"]
    r = pulley_radius
    all_drives = list(design.device_drives)
    drives = [d for d in all_drives if design.device_drives[d] != "joint"]
    joint = next((d for d in all_drives if design.device_drives[d] == "joint"), None)
    ratio = {d: float(x) for d, x in zip(all_drives, v["ratio"], strict=True)}
    rho = {d: float(x) for d, x in zip(all_drives, v["rho"], strict=True)}
    count = {d: float(x) for d, x in zip(all_drives, v["count"], strict=True)}
    d_th, d_p = _slopes(design, tuple(drives), r)
    nd = len(drives)
    mass = {d: unit.reflected_inertia(ratio[d], rho[d], count[d]) for d in drives}
    eta_r = regen_efficiency

    calls = [0]
    budget = MAX_CALLS if smooth is not None else EXACT_CALLS
    # the compressions are affine in (theta, p): x = x_0 + d_th theta + d_p p
    sprung = springs is not None and nd > 0
    if sprung:
        x_0 = np.array(
            [
                float(x)
                for x in design.device_compressions(dict.fromkeys(drives, 0.0), 0.0, springs, r)
            ]
        )
        law = springs.law
        la, lb, lc = float(law.a), float(law.b), float(law.c)
        dpm = np.asarray(d_p, float)
        dpm_t = dpm.T
    zeros = np.zeros(nd)
    mj = {d: drives.index(d) for d in drives}
    jt_drive = 0.0 if joint is None else unit.reflected_inertia(ratio[joint], 1.0, count[joint])
    # Unit.drive_force and Unit.electrical_power written out, the same operations in the
    # same order (so the same numbers to the last bit), without their calls: per drive, in
    # order, its index among the moving drives (-1: the joint), G, rho, n / rho, n, mass
    kt, i0, res = unit.torque_constant_Nm_per_A, unit.no_load_current_A, unit.resistance_ohm
    eta = unit.efficiency
    mean, half = 0.5 * (eta + 1.0 / eta), 0.5 * (1.0 / eta - eta)
    per = [
        (-1 if d == joint else mj[d], ratio[d], rho[d], count[d] / rho[d], count[d], mass.get(d))
        for d in all_drives
    ]
    sgn_w = _sign if smooth is None else _tanh_sign(smooth.speed_rad_s)
    sgn_p = _sign if smooth is None else _tanh_sign(smooth.power_W)
    keep = 1.0 - eta_r
    memo: list = []

    def tables(tk, cur):
        """The node times and each drive's node currents as lists, read once per phase."""
        if not memo or memo[0] is not tk or memo[1] is not cur:
            xs = np.asarray(tk, float)
            ys = [np.asarray(cur[d], float).tolist() for d in all_drives]
            memo[:] = [tk, cur, xs.tolist(), ys, xs.size > 1 and bool(np.all(np.diff(xs) > 0))]
        return memo[2:]

    def rhs(t, y, tk, cur, jj):
        calls[0] += 1
        if calls[0] > budget:
            raise _Stalled(f"more than {budget} evaluations of the dynamics")
        xs, ys, ok = tables(tk, cur)
        if ok:
            currents = _interp_all(t, xs, ys)
        else:  # not strictly increasing: numpy's own interpolation
            currents = [float(np.interp(t, tk, cur[d])) for d in all_drives]
        om = y[1]
        acc = np.empty_like(y)
        acc[0] = om
        g_th, g_p = 0.0, zeros
        if sprung:
            xs_ = x_0 + d_th * y[0] + dpm @ y[2 : 2 + nd]
            fs = (la * xs_ + lb) * xs_ + lc
            g_th = float(d_th @ fs)
            g_p = dpm_t @ fs
        power = 0.0
        for k, (q, g_d, rho_d, c_d, n_d, m_d) in enumerate(per):
            i = currents[k]
            vd = om if q < 0 else y[2 + nd + q]
            w_m = g_d * vd / rho_d
            tau = kt * (i - i0 * sgn_w(w_m))
            f = c_d * (g_d * (mean - half * sgn_p(tau * w_m)) * tau)
            pe = n_d * ((res * i + kt * w_m) * i)
            power += keep * max(pe, 0.0) + eta_r * pe
            if q < 0:
                g_th = g_th - f
            else:
                acc[2 + nd + q] = (f - g_p[q]) / m_d
        acc[1] = -g_th / (jj + jt_drive)
        acc[2 : 2 + nd] = y[2 + nd : 2 + 2 * nd]
        acc[-1] = power
        return acc

    y = np.concatenate(
        [
            [v["th0"][0], v["om0"][0]],
            [v[f"p_{d}0"][0] for d in drives],
            [v[f"v_{d}0"][0] for d in drives],
            [0.0],
        ]
    ).astype(float)
    scale = np.concatenate([[1.0, 10.0], [_pscale(design, d) for d in drives]])
    scale = np.concatenate([scale, [10.0 * _pscale(design, d) for d in drives], [1.0]])
    atol = RTOL * scale
    return {
        "rhs": rhs,
        "y0": y,
        "atol": atol,
        "all": all_drives,
        "drives": drives,
        "joint": joint,
        "ratio": ratio,
        "rho": rho,
        "count": count,
    }


def node_accelerations(
    sol, design, unit: Unit, springs, *, pulley_radius, smooth, phase: int, inertia: float
):
    """The re-simulation's right-hand side at each node of ``phase`` (the optimum's node
    states and currents, the joint's inertia ``inertia`` of that phase): rows
    (omega', v_d'...) per node, to compare with the OCP's."""
    dyn = _dynamics(sol, design, unit, springs, pulley_radius, 0.0, smooth)
    v, drives = sol["values"], dyn["drives"]
    n = v[f"th{phase}"].size - 1
    tk = np.linspace(0.0, float(v["T"][phase]), n + 1)
    cur = {d: np.asarray(v[f"i_{d}{phase}"], float) for d in dyn["all"]}
    jj = inertia
    rows = []
    nd = len(drives)
    for j in range(n + 1):
        y = np.concatenate(
            [
                [v[f"th{phase}"][j], v[f"om{phase}"][j]],
                [v[f"p_{d}{phase}"][j] for d in drives],
                [v[f"v_{d}{phase}"][j] for d in drives],
                [0.0],
            ]
        )
        acc = dyn["rhs"](tk[j], y, tk, cur, jj)
        rows.append(np.concatenate([[acc[1]], acc[2 + nd : 2 + 2 * nd]]))
    return np.array(rows)
