"""Readings of Table III: which accounting and which data window reproduce 26.5 J / 19 J.

The paper's pipeline is not fully stated: how the work of a stiffness step is counted
(vsaopt.core.energy's step-work conventions), the serial drive's power form (T*theta_out_d of
eq. (24), or T*theta_in_d), and where the data window of the throw ends
(vsaopt.tasks.throw's ``window_end``). A *reading* fixes those four choices; this module fits the
throw's amplitude (its release speed, the one calibrated scalar) so that the serial design
spends Table III's 19 J under each reading, computes the antagonistic energy, and records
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
import math
from dataclasses import dataclass

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation, evaluate
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.errors import InputError
from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.physics.designs import DESIGN_NAMES, get_design
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.physics.spring import SpringLaw
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.specs.baseline import identification_body
from vsaopt.tasks.throw import WINDOW_ENDS, ThrowParams, reconstruct_throw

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
#: Relative size of the power's round-off (vsaopt.studies.readings._first_negative_after): well
#: above double precision's 1e-16 times the O(1e2) terms that cancel, well below any power
#: that does work over the grid's intervals.
POWER_ROUNDOFF = 1e-9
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
    from vsaopt.physics.actuators import antagonistic as ant
    from vsaopt.physics.actuators import serial as ser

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
    prof = identify_stiffness(traj, identification_body(thr, model)).profile(
        traj.t_start, traj.t_end
    )
    evals = {d: evaluate(d, traj, prof, reading.model(d, model), n=n) for d in DESIGN_NAMES}
    return evals, traj


def _first_negative_after(t: np.ndarray, p: np.ndarray, t_from: float) -> float:
    """First time after t_from at which the power p turns negative [s] (nan if never).

    Negative means below -POWER_ROUNDOFF * max |p|: where the power is zero in exact
    arithmetic (the drives standing still after the torque peak), its computed value is
    round-off of either sign, and its first "negative" sample would depend on the
    machine's last digits."""
    tol = POWER_ROUNDOFF * float(np.max(np.abs(p))) if p.size else 0.0
    idx = np.nonzero((t > t_from) & (p < -tol))[0]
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


#: The selection rule in words (selection_key), for the documents.
SELECTION_RULE = (
    "among the one-scalar rows (release speed fitted to the serial 19 J) that reproduce both "
    "Table III energies within AGREEMENT: one step convention for both designs, then the most "
    "Section VII statements met, then a sampled-data convention, then the smallest error"
)
#: Statements whose paper value is a time of the reconstruction (ThrowParams): column -> field.
BUILT_IN_TIMES = {"stored_peak_antagonistic_s": "t_peak", "stored_peak_serial_s": "t_peak"}


def selection(rows: list[dict]) -> dict:
    """How the reading was selected: the map's size, the one-scalar rows that reproduce
    Table III, and the rule that picks among them."""
    one = [r for r in rows if r["fitted"] == "release_speed"]
    return {
        "candidates": len(one),
        "reproducing": sum(bool(r["reproduces_table_iii"]) for r in one),
        "rows_in_map": len(rows),
        "rule": SELECTION_RULE,
    }


def statements(metrics: dict, throw: ThrowParams, rows: list[dict]) -> list[dict]:
    """Each Section VII statement under a reading: its value, the paper's, whether it is met
    and whether meeting it is independent evidence. Not independent (computed here):

    * a statement whose value sits on a time the reconstruction is built on, equal to the
      paper's (BUILT_IN_TIMES: a stored-energy peak at throw.t_peak, where phase 1 is made
      to end);
    * a statement that equals W_ant - W_ser on every row of the map (the stored-energy
      difference at the end: the link work is the same for both designs), so that Table III's
      two energies imply it (26.5 - 19 = 7.5 J) once both are matched.
    """
    diff_identity = bool(rows) and all(
        abs(r["stored_difference_end_J"] - (r["antagonistic_J"] - r["serial_J"]))
        <= 1e-9 * max(1.0, abs(r["antagonistic_J"]), abs(r["serial_J"]))
        for r in rows
        if np.isfinite(r.get("stored_difference_end_J", math.nan))
    )
    table_iii_diff = TABLE_III_ENERGY["antagonistic"] - TABLE_III_ENERGY["serial"]
    out = []
    for col, paper, tol in STATEMENTS:
        value = metrics.get(col, math.nan)
        why = None
        field_name = BUILT_IN_TIMES.get(col)
        built = getattr(throw, field_name) if field_name is not None else math.nan
        if abs(built - paper) <= tol and abs(value - built) <= tol:
            # the value sits on a time the reconstruction was built on, equal to the paper's
            why = f"built into the reconstruction (throw.{field_name} = {built:g} s)"
        elif (
            col == "stored_difference_end_J"
            and diff_identity
            and abs(table_iii_diff - paper) <= tol
        ):
            why = "implied by Table III: it equals W_ant - W_ser on every row of the map"
        out.append(
            {
                "name": col,
                "value": value,
                "paper": paper,
                "tolerance": tol,
                "met": bool(np.isfinite(value) and abs(value - paper) <= tol),
                "independent": why is None,
                "why_not_independent": why,
            }
        )
    return out


def select_reading(rows: list[dict]) -> dict | None:
    """The reproducing row with one fitted scalar that selection_key prefers; None if none."""
    cands = [r for r in rows if r["reproduces_table_iii"] and r["fitted"] == "release_speed"]
    return min(cands, key=selection_key) if cands else None
