"""The reading map of Table III (vsaopt.studies.readings): one row per antagonistic x serial step
convention x serial drive form x window end, each fitted (vsaopt.studies.reading_fits)."""

from __future__ import annotations

import dataclasses
import itertools
import math

from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.parallel import ordered_map
from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.studies.reading_fits import RunMemo, cut_scan, energy_curves, fit_cut, fit_release_speed
from vsaopt.studies.readings import (
    Reading,
    reading_metrics,
    reproduces,
    statements_met,
    windowed,
)
from vsaopt.tasks.throw import ThrowParams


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
    workers: int = 1,
) -> list[dict]:
    """One row per antagonistic x serial step convention x serial drive x window end.

    Rows ``rest`` and ``stop`` fit the release speed (one scalar) to the serial energy; when
    neither reproduces both Table III numbers, a ``cut`` row fits the release speed and the
    cut time (two scalars). A fit that does not exist leaves the row's numbers NaN. The cut
    rows are independent of each other and run on ``workers`` processes
    (vsaopt.core.parallel): the rows do not depend on ``workers``.
    """
    memo = RunMemo()  # windows and evaluations shared by the rows (the same numbers)
    fits: dict[tuple, float | None] = {}
    curves = {w: energy_curves(windowed(throw, w), model, n=n) for w in ("rest", "stop")}
    groups: list[list] = []  # per (ac, sc, drive): its rows, then the reading of its cut row
    for ac, sc, drive in itertools.product(STEP_CONVENTIONS, STEP_CONVENTIONS, SERIAL_DRIVES):
        one = []
        for window in ("rest", "stop"):
            r = Reading(ac, sc, drive, window)
            key = (sc, drive, window)  # the serial fit does not depend on the antagonistic choice
            if key not in fits:
                fits[key] = fit_release_speed(
                    r,
                    throw,
                    model,
                    target_J=targets["serial"],
                    n=n,
                    curves=curves[window],
                    memo=memo,
                )
            w = fits[key]
            if w is None:
                metrics = dict.fromkeys(_EMPTY, math.nan)
            else:
                ev, traj = memo.evaluate_reading(
                    r, dataclasses.replace(throw, release_speed=w), model, n=n
                )
                metrics = reading_metrics(ev, traj)
            one.append(_row(r, ("release_speed",), w, None, metrics, targets))
        cut = None
        if not any(row["reproduces_table_iii"] for row in one):
            cut = Reading(ac, sc, drive, "cut")
        groups.append([one, cut])
    cuts = [cut for _, cut in groups if cut is not None]
    scan = cut_scan(throw, model, n=n) if cuts else None

    def cut_row(i: int) -> dict:
        r = cuts[i]
        fit = fit_cut(r, throw, model, targets=targets, n=n, scan=scan, memo=memo)
        if fit is None:
            metrics, w, tc = dict.fromkeys(_EMPTY, math.nan), None, None
        else:
            w, tc = fit
            thr = dataclasses.replace(throw, release_speed=w, window_end="cut", t_window_end=tc)
            ev, traj = memo.evaluate_reading(r, thr, model, n=n)
            metrics = reading_metrics(ev, traj)
        return _row(r, ("release_speed", "t_window_end"), w, tc, metrics, targets)

    cut_rows = iter(ordered_map(cut_row, len(cuts), workers))
    rows = []
    for one, cut in groups:
        rows += one
        if cut is not None:
            rows.append(next(cut_rows))
    return rows
