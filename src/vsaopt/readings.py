"""Readings of Table III: which accounting and which data window reproduce 26.5 J / 19 J.

The paper's pipeline is not fully stated: how the work of a stiffness step is counted
(vsaopt.energy's step-work conventions), the serial drive's power form (T*theta_out_d of
eq. (24), or T*theta_in_d), and where the data window of the throw ends
(vsaopt.throw's ``window_end``). A *reading* fixes those four choices; this module fits the
throw's amplitude (its release speed, the one calibrated scalar) so that the serial design
spends Table III's 19 J under each reading, predicts the antagonistic energy, and records
what each reading implies for the paper's other statements (Section VII, Figs. 11-13).

Why the window's end matters: the full relation. Take the paper's spring law (any quadratic
law U(x) cubic), exact step work and the massless serial drive (eq. (24), output form).
For the antagonistic pair, with S = q1 + q2 (eq. (8)) and compressions x1,2 = S/2 -+ d
(eqs. (2), (3)), U(x1) + U(x2) = 2 U(S/2) + U''(S/2) d^2 exactly (U is cubic), and eq. (6)
gives U''(S/2) = k_tors / (2 r^2) while eq. (1) gives T = -(k_tors / r) d. So the
antagonistic springs hold E_ant = 2 U(S(k)/2) + T^2 / (2 k_tors). The serial springs hold
E_ser = 2 U(x(k)) at the preload x(k) of eq. (19) (plus T^2 / (2 k_tors) in the input form).
Both designs do the same link work, so with exact step work (every jump costs the change
of stored energy) the input works differ by the change of stored energies only:

    W_ant - W_ser = D(k0, kf) + Tf^2 / (2 kf) - T0^2 / (2 k0)          (output form)
    W_ant - W_ser = D(k0, kf)                                          (input form)
    D(k0, kf) = 2 [U(S(kf)/2) - U(S(k0)/2)] - 2 [U(x(kf)) - U(x(k0))]

for any motion, k0, kf and T0, Tf being the stiffness and the joint torque J*theta_dd at
the two ends of the window. D depends on the end stiffnesses only (-16.69 J for Table I's
124 -> 549 Nm/rad): on a rest-to-rest window (T0 = Tf = 0) no motion can give the paper's
+7.5 J. A window that ends while the braking torque still acts leaves Tf^2/(2 kf) in the
antagonistic springs' deflection, which is where Section VII puts its 7.5 J ("retained ...
in the springs of the antagonistic setup"). Under the other step conventions the
difference is path-dependent; the reading map evaluates it.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from vsaopt.designs import DESIGN_NAMES, get_design
from vsaopt.energy import STEP_CONVENTIONS
from vsaopt.errors import InputError
from vsaopt.evaluate import Evaluation, evaluate
from vsaopt.model import SERIAL_DRIVES, Model
from vsaopt.params import TABLE_III_ENERGY, BodyParams
from vsaopt.spring import SpringLaw
from vsaopt.stiffness import identify_stiffness
from vsaopt.throw import WINDOW_ENDS, ThrowParams, reconstruct_throw, unit_throw

#: Relative agreement with both Table III numbers that marks a reading as reproducing it.
AGREEMENT = 0.05
#: Statements of Section VII a reading is checked against: (column, paper's value, tolerance).
#: Tolerances: 2 ms for event times (the paper gives 0.203 s to the millisecond and "about
#: 0.01 s before the release"); 1 J for stored energies (about 5 % of 19 J, Fig. 13 read by eye).
STATEMENTS = (
    ("stored_difference_end_J", 7.5, 1.0),
    ("serial_stored_end_J", 0.0, 1.0),
    ("stored_peak_antagonistic_s", 0.203, 2e-3),
    ("stored_peak_serial_s", 0.203, 2e-3),
    ("power_positive_until_s", 0.215, 2e-3),
)
#: Conventions a sampled simulator produces: a preload step differentiated numerically and
#: multiplied by the force of one sample (zoh-*) or by the mean of two (trapezoid).
SAMPLED_CONVENTIONS = ("zoh-before", "zoh-after", "trapezoid")
#: Release-speed bracket searched by the fits [rad/s].
SPEED_BRACKET = (2.0, 200.0)


@dataclass(frozen=True)
class Reading:
    """The four choices of one reading of the paper's pipeline."""

    antagonistic_convention: str = "exact"
    serial_convention: str = "exact"
    serial_drive: str = "output"
    window_end: str = "rest"

    def __post_init__(self) -> None:
        for name in ("antagonistic_convention", "serial_convention"):
            if getattr(self, name) not in STEP_CONVENTIONS:
                raise InputError(f"{name} must be one of {', '.join(STEP_CONVENTIONS)}")
        if self.serial_drive not in SERIAL_DRIVES:
            raise InputError(f"serial_drive must be one of {', '.join(SERIAL_DRIVES)}")
        if self.window_end not in WINDOW_ENDS:
            raise InputError(f"window_end must be one of {', '.join(WINDOW_ENDS)}")

    def model(self, design: str, base: Model) -> Model:
        """The Model that evaluates ``design`` under this reading."""
        conv = {"antagonistic": self.antagonistic_convention, "serial": self.serial_convention}[
            get_design(design).name
        ]
        return dataclasses.replace(
            base, tuning_work_convention=conv, serial_drive=self.serial_drive
        )

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def reading_of(model: Model, throw: ThrowParams) -> Reading:
    """The reading a baseline run uses (one step convention for both designs)."""
    c = model.tuning_work_convention
    return Reading(c, c, model.serial_drive, throw.window_end)


def stiffening_difference(k0: float, kf: float, law: SpringLaw, r: float) -> float:
    """D(k0, kf) [J]: W_ant - W_ser for a window from (k0, T=0) to (kf, T=0), exact steps.

    D = 2 [U(S(kf)/2) - U(S(k0)/2)] - 2 [U(x(kf)) - U(x(k0))] with S(k) of eq. (8) and x(k)
    of eq. (19), U the spring energy (module docstring).
    """
    from vsaopt.actuators import antagonistic as ant
    from vsaopt.actuators import serial as ser

    def e_ant(k):
        return 2.0 * law.energy(0.5 * ant.q_sum(k, law, r))

    def e_ser(k):
        return ser.tuning_energy(ser.preload(k, law, r), law)

    return float(e_ant(kf) - e_ant(k0) - (e_ser(kf) - e_ser(k0)))


def energy_difference(
    k0: float, kf: float, t0: float, tf: float, law: SpringLaw, r: float, serial_drive: str
) -> float:
    """W_ant - W_ser [J] for any motion, exact step work (module docstring's relation).

    k0, kf [Nm/rad] and t0, tf [Nm] (J*theta_dd) at the window's ends.
    """
    d = stiffening_difference(k0, kf, law, r)
    if serial_drive == "input":
        return d
    return d + tf * tf / (2.0 * kf) - t0 * t0 / (2.0 * k0)


def windowed(throw: ThrowParams, window_end: str) -> ThrowParams:
    """``throw`` with the given window ending (the cut time kept only for ``cut``)."""
    t_cut = throw.t_window_end if window_end == "cut" else None
    return dataclasses.replace(throw, window_end=window_end, t_window_end=t_cut)


def evaluate_reading(
    reading: Reading, throw: ThrowParams, model: Model, *, n: int = 4001
) -> tuple[dict[str, Evaluation], object]:
    """Both designs along the throw under ``reading``: ({design: Evaluation}, trajectory)."""
    thr = windowed(throw, reading.window_end)
    traj = reconstruct_throw(thr, model.body)
    prof = identify_stiffness(traj, _identification_body(thr, model)).profile(
        traj.t_start, traj.t_end
    )
    evals = {d: evaluate(d, traj, prof, reading.model(d, model), n=n) for d in DESIGN_NAMES}
    return evals, traj


def _identification_body(throw: ThrowParams, model: Model) -> BodyParams:
    if throw.reference_ball_mass is None:
        return model.body
    return dataclasses.replace(model.body, m_ball=throw.reference_ball_mass)


#: Every (step convention, serial drive) pair of the serial design.
SERIAL_KEYS = tuple(itertools.product(STEP_CONVENTIONS, SERIAL_DRIVES))
#: Release speeds [rad/s] at which the energies are probed to build their cubic curves.
PROBE_SPEEDS = (10.0, 25.0, 50.0, 100.0)


@dataclass(frozen=True)
class EnergyCurves:
    """Net input energies [J] on one window as cubic polynomials of the release speed.

    On a fixed window every history of the reconstruction is affine in its amplitude (the
    phase laws are linear; the event times, hence the grid and the identified profile, do
    not move), the spring forces are quadratic in it and the work increments F*dq cubic:
    so the discrete net energy is exactly a cubic of the release speed, and four probes
    determine it. ``antagonistic`` maps a step convention, ``serial`` a (convention,
    drive) pair to numpy.polynomial coefficients (lowest degree first). Every fitted speed
    is then checked by a direct evaluation (fit_release_speed).
    """

    antagonistic: dict
    serial: dict


def _memoised(traj):
    """The same trajectory, its samples computed once per (times, side): the evaluations of
    one window under several conventions sample it on the same grid."""
    cache: dict = {}
    sampler = traj.sampler

    def sample(t: np.ndarray, side: str):
        key = (t.tobytes(), side)
        if key not in cache:
            cache[key] = sampler(t, side)
        return tuple(a.copy() for a in cache[key])

    return dataclasses.replace(traj, sampler=sample)


def energy_curves(
    throw: ThrowParams,
    model: Model,
    *,
    n: int,
    ant_conventions=STEP_CONVENTIONS,
    serial_keys=SERIAL_KEYS,
) -> EnergyCurves:
    """The cubic energy curves of ``throw``'s window (its release speed is ignored)."""
    prof = None
    ant = {c: [] for c in ant_conventions}
    ser = {k: [] for k in serial_keys}
    for w in PROBE_SPEEDS:
        traj = _memoised(reconstruct_throw(dataclasses.replace(throw, release_speed=w), model.body))
        if prof is None:  # amplitude-invariant (class docstring); identified once per window
            prof = identify_stiffness(traj, _identification_body(throw, model)).profile(
                traj.t_start, traj.t_end
            )
        for c in ant_conventions:
            m = dataclasses.replace(model, tuning_work_convention=c)
            ant[c].append(evaluate("antagonistic", traj, prof, m, n=n).totals["energy_J"])
        for c, drive in serial_keys:
            m = dataclasses.replace(model, tuning_work_convention=c, serial_drive=drive)
            ser[(c, drive)].append(evaluate("serial", traj, prof, m, n=n).totals["energy_J"])

    def fit(v):
        return np.polynomial.polynomial.polyfit(PROBE_SPEEDS, v, 3)

    return EnergyCurves({c: fit(v) for c, v in ant.items()}, {k: fit(v) for k, v in ser.items()})


def lowest_root(coef: np.ndarray, target: float) -> float | None:
    """Smallest speed in SPEED_BRACKET where the cubic ``coef`` equals ``target``; None if none.

    The lowest is kept where several speeds give the target (the gentlest throw).
    """
    c = np.array(coef, dtype=float)
    c[0] -= target
    roots = np.polynomial.polynomial.polyroots(c)
    lo, hi = SPEED_BRACKET
    real = sorted(
        float(r.real)
        for r in roots
        if abs(r.imag) <= 1e-9 * max(1.0, abs(r.real)) and lo <= r.real <= hi
    )
    return real[0] if real else None


def _energy(design, reading, throw, model, n) -> float:
    thr = windowed(throw, reading.window_end)
    traj = reconstruct_throw(thr, model.body)
    prof = identify_stiffness(traj, _identification_body(thr, model)).profile(
        traj.t_start, traj.t_end
    )
    return evaluate(design, traj, prof, reading.model(design, model), n=n).totals["energy_J"]


def fit_release_speed(
    reading: Reading,
    throw: ThrowParams,
    model: Model,
    *,
    target_J: float = TABLE_III_ENERGY["serial"],
    n: int = 4001,
    curves: EnergyCurves | None = None,
) -> float | None:
    """Release speed [rad/s] at which the serial design spends ``target_J``; None if none.

    The lowest root of the serial energy's cubic curve (EnergyCurves), checked by a direct
    evaluation and, if that misses the target by more than 1e-9 J, polished by Brent's
    method (scipy.optimize.brentq) on the surrounding 10 % of speed.
    """
    thr = windowed(throw, reading.window_end)
    key = (reading.serial_convention, reading.serial_drive)
    if curves is None:
        curves = energy_curves(thr, model, n=n, ant_conventions=(), serial_keys=(key,))
    w = lowest_root(curves.serial[key], target_J)
    if w is None:
        return None

    def gap(v: float) -> float:
        return _energy("serial", reading, dataclasses.replace(thr, release_speed=v), model, n) - (
            target_J
        )

    if abs(gap(w)) <= 1e-9:
        return w
    a, b = 0.95 * w, 1.05 * w
    if gap(a) * gap(b) > 0:
        return None
    return float(brentq(gap, a, b, xtol=1e-12, rtol=1e-14))


def braking_window(throw: ThrowParams, body: BodyParams) -> tuple[float, float]:
    """(torque zero, rest) [s] of the rest reconstruction: where a cut may end the window."""
    b = body
    if throw.reference_ball_mass is not None:
        b = dataclasses.replace(body, m_ball=throw.reference_ball_mass)
    u = unit_throw(windowed(throw, "rest"), b.j_before, b.j_after)
    return u["t_zero"], u["t_rest"]


def _cut_gap(curves: EnergyCurves, ac: str, key: tuple, targets: dict) -> float:
    """Antagonistic energy minus its target once the serial energy is fitted (cubic curves)."""
    w = lowest_root(curves.serial[key], targets["serial"])
    if w is None:
        return math.nan
    return (
        float(np.polynomial.polynomial.polyval(w, curves.antagonistic[ac]))
        - (targets["antagonistic"])
    )


def cut_scan(throw: ThrowParams, model: Model, *, n: int, scan: int = 13):
    """Cut times [s] over the braking phase and the energy curves of each window."""
    t_zero, t_rest = braking_window(throw, model.body)
    # the window must hold the phase-3 fit: start a little after the torque zero
    ts = np.linspace(t_zero + 0.05 * (t_rest - t_zero), t_rest, scan)
    return ts, [
        energy_curves(
            dataclasses.replace(throw, window_end="cut", t_window_end=float(tc)), model, n=n
        )
        for tc in ts
    ]


def fit_cut(
    reading: Reading,
    throw: ThrowParams,
    model: Model,
    *,
    targets: dict[str, float] = TABLE_III_ENERGY,
    n: int = 4001,
    scan=None,
) -> tuple[float, float] | None:
    """Two scalars: (release speed [rad/s], cut time [s]) giving both Table III energies.

    The window is the rest reconstruction cut inside its braking phase (``window_end =
    "cut"``); for each cut time the release speed is fitted to the serial energy, and the cut
    time is solved for the antagonistic one. A scan of cut times (cut_scan, shared by all
    readings) brackets the roots; the latest root is kept (the window ending closest to the
    forearm's rest), refined by Brent's method to 1e-9 s. None if there is no root.
    """
    reading = dataclasses.replace(reading, window_end="cut")
    ac, key = reading.antagonistic_convention, (reading.serial_convention, reading.serial_drive)
    ts, curves = scan if scan is not None else cut_scan(throw, model, n=n)
    gs = np.array([_cut_gap(c, ac, key, targets) for c in curves])
    brackets = [
        i
        for i in range(len(ts) - 1)
        if np.isfinite(gs[i]) and np.isfinite(gs[i + 1]) and gs[i] * gs[i + 1] <= 0
    ]

    def gap(tc: float) -> float:
        thr = dataclasses.replace(throw, window_end="cut", t_window_end=tc)
        c = energy_curves(thr, model, n=n, ant_conventions=(ac,), serial_keys=(key,))
        return _cut_gap(c, ac, key, targets)

    for i in reversed(brackets):
        a, b = float(ts[i]), float(ts[i + 1])
        ga, gb = gs[i], gs[i + 1]
        tc = (a if ga == 0 else b) if ga * gb == 0 else float(brentq(gap, a, b, xtol=1e-9))
        thr = dataclasses.replace(throw, window_end="cut", t_window_end=tc)
        w = fit_release_speed(reading, thr, model, target_J=targets["serial"], n=n)
        if w is not None:
            return w, tc
    return None


def _first_negative_after(t: np.ndarray, p: np.ndarray, t_from: float) -> float:
    """First time after t_from at which the power p turns negative [s] (nan if never)."""
    idx = np.nonzero((t > t_from) & (p < 0))[0]
    if not idx.size:
        return math.nan
    i = int(idx[0])
    if i == 0 or p[i - 1] <= 0 or t[i] == t[i - 1]:
        return float(t[i])
    return float(t[i - 1] - p[i - 1] * (t[i] - t[i - 1]) / (p[i] - p[i - 1]))


def reading_metrics(evals: dict[str, Evaluation], traj) -> dict:
    """The motion and the statements of Section VII under one reading (row columns)."""
    ant, ser = evals["antagonistic"], evals["serial"]
    h = ser.history
    torque = h["inertia"] * h["theta_dd"]
    push = traj.events.get("push_start", traj.t_start)
    return {
        "antagonistic_J": ant.totals["energy_J"],
        "serial_J": ser.totals["energy_J"],
        "peak_speed_deg_s": float(np.degrees(np.max(h["theta_d"]))),
        "range_of_motion_deg": float(np.degrees(np.ptp(h["theta"]))),
        "peak_braking_torque_Nm": float(np.min(torque)),
        "final_torque_Nm": float(torque[-1]),
        "stored_difference_end_J": ant.totals["stored_energy_end_J"]
        - ser.totals["stored_energy_end_J"],
        "serial_stored_end_J": ser.totals["stored_energy_end_J"],
        "stored_peak_antagonistic_s": ant.totals["stored_energy_peak_time_s"],
        "stored_peak_serial_s": ser.totals["stored_energy_peak_time_s"],
        "power_positive_until_s": _first_negative_after(h["t"], h["power"], push),
        "t_end_s": float(traj.t_end),
    }


def statements_met(row: dict) -> list[str]:
    """Names of the Section VII statements a row meets within STATEMENTS' tolerances."""
    return [
        col
        for col, value, tol in STATEMENTS
        if np.isfinite(row.get(col, math.nan)) and abs(row[col] - value) <= tol
    ]


def reproduces(row: dict, targets: dict[str, float] = TABLE_III_ENERGY) -> bool:
    """True if a row is within AGREEMENT of both Table III energies."""
    return all(
        np.isfinite(row[f"{d}_J"]) and abs(row[f"{d}_J"] / targets[d] - 1.0) <= AGREEMENT
        for d in DESIGN_NAMES
    )


def _row(reading: Reading, fitted: tuple[str, ...], speed, t_cut, metrics, targets) -> dict:
    row = reading.as_dict() | {
        "fitted": "+".join(fitted),
        "release_speed_rad_per_s": math.nan if speed is None else speed,
        "t_window_end_s": math.nan if t_cut is None else t_cut,
    }
    row |= metrics
    row["reproduces_table_iii"] = reproduces(row, targets)
    row["statements_met"] = ";".join(statements_met(row))
    return row


_EMPTY = (
    "antagonistic_J",
    "serial_J",
    "peak_speed_deg_s",
    "range_of_motion_deg",
    "peak_braking_torque_Nm",
    "final_torque_Nm",
    "stored_difference_end_J",
    "serial_stored_end_J",
    "stored_peak_antagonistic_s",
    "stored_peak_serial_s",
    "power_positive_until_s",
    "t_end_s",
)


def reading_map(
    throw: ThrowParams,
    model: Model,
    *,
    targets: dict[str, float] = TABLE_III_ENERGY,
    n: int = 4001,
) -> list[dict]:
    """One row per antagonistic x serial step convention x serial drive x window end.

    Rows ``rest`` and ``stop`` fit the release speed (one scalar) to the serial energy; when
    neither reproduces both Table III numbers, a ``cut`` row fits the release speed and the
    cut time (two scalars). A fit that does not exist leaves the row's numbers NaN.
    """
    rows = []
    fits: dict[tuple, float | None] = {}
    curves = {w: energy_curves(windowed(throw, w), model, n=n) for w in ("rest", "stop")}
    scan = None
    for ac, sc, drive in itertools.product(STEP_CONVENTIONS, STEP_CONVENTIONS, SERIAL_DRIVES):
        one = []
        for window in ("rest", "stop"):
            r = Reading(ac, sc, drive, window)
            key = (sc, drive, window)  # the serial fit does not depend on the antagonistic choice
            if key not in fits:
                fits[key] = fit_release_speed(
                    r, throw, model, target_J=targets["serial"], n=n, curves=curves[window]
                )
            w = fits[key]
            if w is None:
                metrics = dict.fromkeys(_EMPTY, math.nan)
            else:
                ev, traj = evaluate_reading(
                    r, dataclasses.replace(throw, release_speed=w), model, n=n
                )
                metrics = reading_metrics(ev, traj)
            one.append(_row(r, ("release_speed",), w, None, metrics, targets))
        rows += one
        if not any(row["reproduces_table_iii"] for row in one):
            r = Reading(ac, sc, drive, "cut")
            scan = scan or cut_scan(throw, model, n=n)
            fit = fit_cut(r, throw, model, targets=targets, n=n, scan=scan)
            if fit is None:
                metrics, w, tc = dict.fromkeys(_EMPTY, math.nan), None, None
            else:
                w, tc = fit
                thr = dataclasses.replace(throw, release_speed=w, window_end="cut", t_window_end=tc)
                ev, traj = evaluate_reading(r, thr, model, n=n)
                metrics = reading_metrics(ev, traj)
            rows.append(_row(r, ("release_speed", "t_window_end"), w, tc, metrics, targets))
    return rows


def selection_key(row: dict) -> tuple:
    """Order of preference among reproducing one-scalar rows (smaller is better).

    1. one step convention for both designs (the paper ran one simulator pipeline);
    2. more Section VII statements met (STATEMENTS);
    3. a sampled-data convention (the paper differentiates sampled data and a
       piecewise-constant preload) before exact or ignore;
    4. the smaller largest relative error to Table III.
    """
    same = row["antagonistic_convention"] == row["serial_convention"]
    met = len([s for s in row["statements_met"].split(";") if s])
    sampled = row["serial_convention"] in SAMPLED_CONVENTIONS
    err = max(
        abs(row["antagonistic_J"] / TABLE_III_ENERGY["antagonistic"] - 1.0),
        abs(row["serial_J"] / TABLE_III_ENERGY["serial"] - 1.0),
    )
    return (not same, -met, not sampled, err)


def select_reading(rows: list[dict]) -> dict | None:
    """The reproducing row with one fitted scalar that selection_key prefers; None if none."""
    cands = [r for r in rows if r["reproduces_table_iii"] and r["fitted"] == "release_speed"]
    return min(cands, key=selection_key) if cands else None
