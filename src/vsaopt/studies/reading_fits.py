"""Fits of the reading map (vsaopt.studies.readings): the release speed (one scalar) that gives
the serial design its Table III energy, and the cut time of the window (a second scalar).

The net energies of a window are exact cubics of the release speed (EnergyCurves), so four
probes give every convention's curve and each fitted speed is checked by a direct
evaluation.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation, evaluate, net_energies
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.params import TABLE_III_ENERGY, BodyParams
from vsaopt.core.roots import brentq
from vsaopt.physics.designs import DESIGN_NAMES
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.studies.readings import SPEED_BRACKET, Reading, identification_body, windowed
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw, unit_throw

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


class RunMemo:
    """One reading map's windows and evaluations, each computed once.

    A window (the reconstruction of a throw and the stiffness identified on it) is a
    deterministic function of (throw, body), an evaluation of (window, design, model, n):
    a memoised value is the value computed again, so the map's numbers do not move
    (tests/test_reading_fits.py checks it against vsaopt.studies.readings.evaluate_reading). The
    readings of one serial fit share its window and serial evaluation (five antagonistic
    conventions), and the fit's own check evaluates that same window.
    """

    def __init__(self) -> None:
        self._windows: dict = {}
        self._evals: dict = {}
        self._asked: set = set()

    def window(self, thr: ThrowParams, model: Model):
        """(trajectory, identified profile) of ``thr`` (its window) with ``model``'s body."""
        key = (thr, model.body)
        if key not in self._windows:
            traj = _memoised(reconstruct_throw(thr, model.body))
            prof = identify_stiffness(traj, identification_body(thr, model)).profile(
                traj.t_start, traj.t_end
            )
            self._windows[key] = (traj, prof)
        return self._windows[key]

    def evaluate(self, design: str, thr: ThrowParams, model: Model, n: int) -> Evaluation:
        """vsaopt.closed_form.evaluate.evaluate of ``design`` along ``thr``'s window. An evaluation
        is
        kept from its second request on (it holds its histories, ~0.5 MB at n = 4001, and
        most are asked for once): a shared one is computed twice, a single one never kept."""
        key = (design, thr, model, n)
        if key in self._evals:
            return self._evals[key]
        traj, prof = self.window(thr, model)
        ev = evaluate(design, traj, prof, model, n=n)
        if key in self._asked:
            self._evals[key] = ev
        self._asked.add(key)
        return ev

    def evaluate_reading(
        self, reading: Reading, throw: ThrowParams, model: Model, *, n: int = 4001
    ) -> tuple[dict[str, Evaluation], object]:
        """vsaopt.studies.readings.evaluate_reading, memoised: ({design: Evaluation}, trajectory).
        The map's rows share a window's evaluation where their reading gives a design the
        same model (the serial one, five rows to a fit: one per antagonistic convention)."""
        thr = windowed(throw, reading.window_end)
        evals = {d: self.evaluate(d, thr, reading.model(d, model), n) for d in DESIGN_NAMES}
        return evals, self.window(thr, model)[0]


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
    cases = [
        ("antagonistic", dataclasses.replace(model, tuning_work_convention=c))
        for c in ant_conventions
    ] + [
        ("serial", dataclasses.replace(model, tuning_work_convention=c, serial_drive=drive))
        for c, drive in serial_keys
    ]
    for w in PROBE_SPEEDS:
        traj = _memoised(reconstruct_throw(dataclasses.replace(throw, release_speed=w), model.body))
        if prof is None:  # amplitude-invariant (class docstring); identified once per window
            prof = identify_stiffness(traj, identification_body(throw, model)).profile(
                traj.t_start, traj.t_end
            )
        energies = iter(net_energies(traj, prof, cases, n=n))
        for c in ant_conventions:
            ant[c].append(next(energies))
        for key in serial_keys:
            ser[key].append(next(energies))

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


def _energy(design, reading, throw, model, n, memo: RunMemo | None = None) -> float:
    thr = windowed(throw, reading.window_end)
    memo = memo or RunMemo()
    return memo.evaluate(design, thr, reading.model(design, model), n).totals["energy_J"]


def fit_release_speed(
    reading: Reading,
    throw: ThrowParams,
    model: Model,
    *,
    target_J: float = TABLE_III_ENERGY["serial"],
    n: int = 4001,
    curves: EnergyCurves | None = None,
    memo: RunMemo | None = None,
) -> float | None:
    """Release speed [rad/s] at which the serial design spends ``target_J``; None if none.

    The lowest root of the serial energy's cubic curve (EnergyCurves), checked by a direct
    evaluation and, if that misses the target by more than 1e-9 J, polished by Brent's
    method (vsaopt.core.roots.brentq) on the surrounding 10 % of speed. ``memo``: the
    reading map's (RunMemo), which then holds the checked window and evaluation (not
    Brent's iterates: they are not evaluated again).
    """
    thr = windowed(throw, reading.window_end)
    key = (reading.serial_convention, reading.serial_drive)
    if curves is None:
        curves = energy_curves(thr, model, n=n, ant_conventions=(), serial_keys=(key,))
    w = lowest_root(curves.serial[key], target_J)
    if w is None:
        return None

    def gap(v: float, keep: RunMemo | None = None) -> float:
        thr_v = dataclasses.replace(thr, release_speed=v)
        return _energy("serial", reading, thr_v, model, n, keep) - target_J

    if abs(gap(w, memo)) <= 1e-9:  # the speed the map then evaluates: kept in its memo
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
    memo: RunMemo | None = None,
) -> tuple[float, float] | None:
    """Two scalars: (release speed [rad/s], cut time [s]) giving both Table III energies.

    The window is the rest reconstruction cut inside its braking phase (``window_end =
    "cut"``); for each cut time the release speed is fitted to the serial energy, and the cut
    time is solved for the antagonistic one. A scan of cut times (cut_scan, shared by all
    readings) brackets the roots; the latest root is kept (the window ending closest to the
    forearm's rest), refined by Brent's method to 1e-9 s. None if there is no root.
    Brent's method starts by evaluating the bracket's ends, scan times whose gaps are in
    hand (the same numbers: one convention's curve does not depend on the others').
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

    known = {float(t): float(g) for t, g in zip(ts, gs, strict=True)}
    evaluated: dict[float, EnergyCurves] = {}  # Brent's iterates' curves: its root is one

    def gap(tc: float) -> float:
        if tc in known:
            return known[tc]
        thr = dataclasses.replace(throw, window_end="cut", t_window_end=tc)
        c = evaluated[tc] = energy_curves(
            thr, model, n=n, ant_conventions=(ac,), serial_keys=(key,)
        )
        return _cut_gap(c, ac, key, targets)

    for i in reversed(brackets):
        a, b = float(ts[i]), float(ts[i + 1])
        ga, gb = gs[i], gs[i + 1]
        tc = (a if ga == 0 else b) if ga * gb == 0 else float(brentq(gap, a, b, xtol=1e-9))
        thr = dataclasses.replace(throw, window_end="cut", t_window_end=tc)
        # the serial curve of tc's window as Brent's iterate computed it (one convention's
        # curve does not depend on the others': the same numbers)
        w = fit_release_speed(
            reading,
            thr,
            model,
            target_J=targets["serial"],
            n=n,
            curves=evaluated.get(tc),
            memo=memo,
        )
        if w is not None:
            return w, tc
    return None
