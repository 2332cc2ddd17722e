"""A device run re-simulated from its WRITTEN files alone (issue 31, "an independent
re-simulation from the written histories agrees").

vsaopt.studies.device_resim re-simulates an optimum from the solver's memory (its node
values). This module reads only what a run wrote: the row of its JSON document (the
static design: gear ratios, capstans, unit counts, the springs' report, the release time,
the claimed release speed and energy), the document's settings (the catalogue motor, the
body, the pulley radius, the regeneration efficiency) and the row's histories CSV. From
the CSV it takes:

* the inputs as the implementation applies them: one unit's winding current per drive
  (``current_A_d``), piecewise linear in time between the OCP's nodes; the written grid
  holds every node (it is ``REFINE`` times finer), so linear interpolation of the written
  currents is the applied input (to the CSV's 10 digits);
* the initial state: theta and omega from the first row, each drive's position from the
  written spring compressions (affine in the positions and of full column rank for every
  design: least squares), each drive's velocity from its motor speed (v = rho w_m / G).

It integrates the model's differential equations (the physics' own laws:
vsaopt.physics.motor_unit for the drive forces and the electrical power,
SpringLaw.force, Design.device_compressions; no OCP code) forward with scipy's Radau on
each step of the written grid (the inputs' kinks on step ends), with the exact signs of
friction and efficiency (np.sign). Where the exact signs stall the integrator (a motor
held at zero speed inside its friction band: a sliding mode, which the exact form leaves
undefined), the whole motion is integrated again with the signs replaced by a saturated
linear ramp of width ``BAND`` (1e-4 rad/s, 1e-4 W), the sliding mode's Filippov limit to
that width (``signs`` says which); the in-memory check uses a tanh instead. The energy
sum_d n_d int [(1 - eta_r) max(P_d, 0) + eta_r P_d] dt is an extra state.

It reports the simulated release speed (omega at the written grid's release time) and
energy against the row's claimed ``release_speed_rad_per_s`` and ``electrical_energy_J``,
and whether they agree within SPEED_TOL (1 %) and ENERGY_TOL (2 %).
"""

from __future__ import annotations

import csv
import json
import math
import warnings
from pathlib import Path

import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.studies.device_resim import ENERGY_TOL, SPEED_TOL, radau

#: The integrator's relative tolerance; the absolute one per state's scale.
RTOL = 1e-8
#: Evaluations of the dynamics allowed with exact signs before they count as stalled.
EXACT_BUDGET = 40_000
#: ... and with the saturated signs (a motion that needs more is reported as failed).
BAND_BUDGET = 400_000
#: The saturated sign's half-width (rad/s of motor speed, W of shaft power).
BAND = 1e-4


class _Stalled(RuntimeError):
    pass


def read_histories(path: str | Path) -> dict[str, np.ndarray]:
    """A histories CSV as column -> float array; a missing file or a bad value refused in
    one line naming it."""
    p = Path(path)
    try:
        with open(p, newline="") as fh:
            reader = csv.reader(fh)
            head = next(reader)
            rows = list(reader)
    except (OSError, StopIteration) as exc:
        raise InputError(f"histories {p}: cannot be read ({exc})") from None
    try:
        data = np.array([[float(x) for x in r] for r in rows], float)
    except ValueError as exc:
        raise InputError(f"histories {p}: {exc}") from None
    if data.ndim != 2 or data.shape[1] != len(head):
        raise InputError(f"histories {p}: rows do not match its {len(head)} columns")
    return {k: data[:, j] for j, k in enumerate(head)}


def _springs(row: dict):
    """The row's spring element rebuilt from its written report."""
    from vsaopt.physics.device_springs import conical_bank, linear_pair

    rep = row.get("spring")
    if rep is None:
        return None
    if rep["element"] == "conical-bank":
        return conical_bank(float(rep["springs_per_place"]))
    if rep["element"] == "linear-pair":
        s = rep["spring"]
        d, big, n = (
            s["wire_diameter_mm"] * 1e-3,
            s["mean_diameter_small_mm"] * 1e-3,
            s["active_coils"],
        )
        travel = s["free_length_mm"] * 1e-3 - d * (n + 2.0)
        return linear_pair(d, big, n, travel, rep["preload_mm"] * 1e-3)
    raise InputError(f"spring.element: unknown {rep['element']!r}")


def _model(row: dict, meta: dict) -> dict:
    """The row's device as the model needs it, from the written document only."""
    from dataclasses import replace

    from vsaopt.core.params import BodyParams
    from vsaopt.physics.designs import get_design
    from vsaopt.physics.motor_unit import catalogue_unit

    dev = meta["device_settings"]
    unit, _, _ = catalogue_unit(dev["motor"], current_factor=float(dev["current_factor"]))
    m = row["motor"]
    # the constants the row states are the ones simulated (the catalogue's otherwise)
    unit = replace(
        unit,
        resistance_ohm=float(m["terminal_resistance_ohm"]),
        torque_constant_Nm_per_A=float(m["torque_constant_Nm_per_A"]),
        rotor_inertia_kg_m2=float(m["rotor_inertia_kg_m2"]),
    )
    body = BodyParams(**meta["body"])
    design = get_design(row["design"])
    drives = list(row["drives"])
    return {
        "design": design,
        "unit": unit,
        "springs": _springs(row),
        "r": float(meta["pulley_radius_m"]),
        "J": (body.j_before, body.j_after),
        "eta_r": float(meta["regen_efficiency"]),
        "drives": drives,
        "moving": [d for d in drives if design.device_drives[d] != "joint"],
        "joint": next((d for d in drives if design.device_drives[d] == "joint"), None),
        "G": {d: float(m["gear_ratio"][d]) for d in drives},
        "rho": {d: float(m["final_transmission"][d]) for d in drives},
        "n": {d: float(m["count_per_drive"][d]) for d in drives},
    }


def _affine(md: dict):
    """The compressions x = x0 + a theta + B p (exact: they are affine), by evaluation."""
    design, springs, r, moving = md["design"], md["springs"], md["r"], md["moving"]

    def x(theta, p):
        pos = dict(zip(moving, p, strict=True))
        return np.array([float(v) for v in design.device_compressions(pos, theta, springs, r)])

    zero = np.zeros(len(moving))
    x0 = x(0.0, zero)
    a = x(1.0, zero) - x0
    b = np.column_stack([x(0.0, np.eye(len(moving))[k]) - x0 for k in range(len(moving))])
    return x0, a, b


def _sign(x):
    """np.sign of one number, without a ufunc call: 0 for either zero, NaN kept."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 if x == 0.0 else x


def _sat(x, width):
    if width is None:
        return _sign(x)
    return min(1.0, max(-1.0, x / width))


def _rhs_factory(md: dict, band: float | None, budget: int):
    """The right-hand side rhs(t, y, t0, t1, i_a, i_b, J) on one step of the written grid,
    the currents ``i_a`` at t0 and ``i_b`` at t1 (lists, in ``md["drives"]`` order).

    Written for speed (it is called some 10^5 times per row) and evaluated in the same
    order of the same floating-point operations as the plain form (one drive's force
    n / rho G eta_eff tau and its units' power n (R i + k_t omega_m) i, summed over the
    drives in order), so that the integration is the same to the last bit."""
    unit, springs = md["unit"], md["springs"]
    moving, joint, drives = md["moving"], md["joint"], md["drives"]
    G, rho, n = md["G"], md["rho"], md["n"]
    nd = len(moving)
    kt, i0, eta = unit.torque_constant_Nm_per_A, unit.no_load_current_A, unit.efficiency
    res = unit.resistance_ohm
    hi, lo = 0.5 * (eta + 1.0 / eta), 0.5 * (1.0 / eta - eta)
    mass = [unit.reflected_inertia(G[d], rho[d], n[d]) for d in moving]
    j_drive = 0.0 if joint is None else unit.reflected_inertia(G[joint], 1.0, n[joint])
    sprung = springs is not None and nd > 0
    if sprung:
        x0, a, b = _affine(md)
        bt = b.T
        law = springs.law
    zeros = np.zeros(nd)
    eta_r = md["eta_r"]
    keep = 1.0 - eta_r
    # per drive, in order: its index among the moving drives (-1: the joint's), G, rho,
    # n and the force's constant factor n / rho G
    per = [
        (-1 if d == joint else moving.index(d), G[d], rho[d], n[d], n[d] / rho[d] * G[d])
        for d in drives
    ]
    if band is None:
        sat = _sign
    else:

        def sat(x):
            return min(1.0, max(-1.0, x / band))

    calls = [0]

    def rhs(t, y, t0, t1, i_a, i_b, jj):
        calls[0] += 1
        if calls[0] > budget:
            raise _Stalled(f"more than {budget} evaluations of the dynamics")
        s = (t - t0) / (t1 - t0)
        om = y[1]
        out = np.empty_like(y)
        g_th, g_p = 0.0, zeros
        if sprung:
            fs = law.force(x0 + a * y[0] + b @ y[2 : 2 + nd])
            g_th, g_p = float(a @ fs), bt @ fs
        power = 0.0
        torque = -g_th
        for k, (q, g_d, rho_d, n_d, c_d) in enumerate(per):
            ia = i_a[k]
            i = ia + s * (i_b[k] - ia)
            vel = om if q < 0 else y[2 + nd + q]
            w_m = g_d * vel / rho_d
            tau = kt * (i - i0 * sat(w_m))
            f = c_d * (hi - lo * sat(tau * w_m)) * tau
            p = n_d * ((res * i + kt * w_m) * i)
            power += keep * max(p, 0.0) + eta_r * p
            if q < 0:
                torque += f
            else:
                out[2 + nd + q] = (f - g_p[q]) / mass[q]
        out[0], out[1] = om, torque / (jj + j_drive)
        out[2 : 2 + nd] = y[2 + nd : 2 + 2 * nd]
        out[-1] = power
        return out

    return rhs


def _initial(md: dict, h: dict) -> np.ndarray:
    moving = md["moving"]
    p0 = np.zeros(len(moving))
    if moving:
        if md["springs"] is None:
            raise InputError("spring: a design with moving drives needs its springs")
        x0, a, b = _affine(md)
        xs = np.array([h[f"compression_m_{q + 1}"][0] for q in range(x0.size)])
        p0 = np.linalg.lstsq(b, xs - x0 - a * h["theta_rad"][0], rcond=None)[0]
    v0 = [md["rho"][d] * h[f"motor_speed_rad_per_s_{d}"][0] / md["G"][d] for d in moving]
    return np.concatenate([[h["theta_rad"][0], h["omega_rad_per_s"][0]], p0, v0, [0.0]])


def _integrate(md: dict, h: dict, release_index: int, band: float | None) -> dict:
    from scipy.integrate import solve_ivp

    budget = EXACT_BUDGET if band is None else BAND_BUDGET
    rhs = _rhs_factory(md, band, budget)
    y = _initial(md, h)
    nd = len(md["moving"])
    scale = [1.0, 10.0]
    scale += [1e-2 if md["design"].device_drives[d] == "linear" else 1.0 for d in md["moving"]]
    scale += [10.0 * s for s in scale[2 : 2 + nd]] + [1.0]
    atol = RTOL * np.asarray(scale)
    t = h["t_s"]
    cur = np.column_stack([h[f"current_A_{d}"] for d in md["drives"]])
    cur_rows = cur.tolist()  # the same numbers, read faster
    release = math.nan
    for j in range(t.size - 1):
        if j == release_index:
            release = float(y[1])
        jj = md["J"][0] if j < release_index else md["J"][1]
        if t[j + 1] <= t[j]:
            continue
        args = (t[j], t[j + 1], cur_rows[j], cur_rows[j + 1], jj)
        res = solve_ivp(rhs, (t[j], t[j + 1]), y, method=radau(), rtol=RTOL, atol=atol, args=args)
        if not res.success or not np.all(np.isfinite(res.y[:, -1])):
            return {"success": False, "message": f"step {j}: {res.message}"}
        y = res.y[:, -1]
    if release_index == t.size - 1:
        release = float(y[1])
    return {
        "success": True,
        "release_speed_rad_per_s": release,
        "electrical_energy_J": float(y[-1]),
        "end_speed_rad_per_s": float(y[1]),
    }


def replay(row: dict, meta: dict, histories: dict[str, np.ndarray]) -> dict:
    """The row re-simulated from its written histories (module docstring): the simulated
    release speed and energy, their errors against the row's claims, whether both hold."""
    md = _model(row, meta)
    t = histories["t_s"]
    release_index = int(np.argmin(np.abs(t - float(row["release_time_s"]))))
    with warnings.catch_warnings():  # Radau's finite-difference Jacobian at a sign's jump
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            out = _integrate(md, histories, release_index, None)
        except _Stalled as exc:
            out = {"success": False, "message": str(exc)}
        signs = "exact"
        if not out["success"]:  # stalled, or Radau's step below the spacing of floats
            stalled = out["message"]
            try:
                out = _integrate(md, histories, release_index, BAND)
            except _Stalled as again:
                out = {"success": False, "message": str(again)}
            signs = f"saturated {BAND:g} (the exact signs' sliding mode: {stalled})"
    out["signs"] = signs
    if not out["success"]:
        return out | {"holds": False, "speed_error_rel": None, "energy_error_rel": None}
    w, e = float(row["release_speed_rad_per_s"]), float(row["electrical_energy_J"])
    dw = (out["release_speed_rad_per_s"] - w) / abs(w)
    de = (out["electrical_energy_J"] - e) / abs(e) if e else math.inf
    return out | {
        "speed_error_rel": dw,
        "energy_error_rel": de,
        "holds": bool(abs(dw) <= SPEED_TOL and abs(de) <= ENERGY_TOL),
        "speed_tol_rel": SPEED_TOL,
        "energy_tol_rel": ENERGY_TOL,
    }


def replay_row(row: dict, meta: dict, out_dir: str | Path) -> dict:
    """``replay`` of one row of a written document, its CSV read from ``out_dir``."""
    name = row.get("histories_csv")
    if not name:
        raise InputError(f"{row['design']}/{row['objective']}: histories_csv: not given")
    return replay(row, meta, read_histories(Path(out_dir) / name))


def replay_run(out_dir: str | Path, document: str = "device-limited-throw.json") -> list[dict]:
    """Every row of a written device run re-simulated from its files (``replay_row``)."""
    out = Path(out_dir)
    try:
        doc = json.loads((out / document).read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"{out / document}: cannot be read ({exc})") from None
    return [replay_row(r, doc, out) for r in doc["results"]]
