"""The reading map's shortcuts (vsaopt.studies.reading_fits) give the numbers of the long way
exactly: memoised windows and evaluations (RunMemo), and the scan's gaps reused at the ends
of Brent's brackets. Compared bit for bit (==), as a memoised value must be the value."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vsaopt.config.problem import load_problem, to_baseline_spec
from vsaopt.studies.reading_fits import (
    RunMemo,
    _cut_gap,
    cut_scan,
    energy_curves,
    fit_release_speed,
)
from vsaopt.studies.readings import Reading, evaluate_reading

N = 801  # a coarse grid: the identities hold on any grid


@pytest.fixture(scope="module")
def spec():
    return to_baseline_spec(load_problem("paper-baseline"))


def _same_evaluation(a, b) -> None:
    assert a.totals == b.totals
    assert a.history.keys() == b.history.keys()
    for k, v in a.history.items():
        assert np.array_equal(v, b.history[k]), k


@pytest.mark.parametrize(
    "reading",
    [
        Reading("zoh-after", "zoh-after", "output", "stop"),
        Reading("exact", "ignore", "input", "rest"),
    ],
)
def test_memoised_reading_equals_evaluate_reading(spec, reading):
    thr = dataclasses.replace(spec.throw, release_speed=31.0)
    memo = RunMemo()
    ev, traj = memo.evaluate_reading(reading, thr, spec.model, n=N)
    ref, ref_traj = evaluate_reading(reading, thr, spec.model, n=N)
    for d, e in ev.items():
        _same_evaluation(e, ref[d])
    assert traj.t_end == ref_traj.t_end
    assert traj.events == ref_traj.events
    # other readings of the same window and serial model: the serial evaluation is kept
    # from its second request on, and the same numbers
    other = dataclasses.replace(reading, antagonistic_convention="ignore")
    ev2, _ = memo.evaluate_reading(other, thr, spec.model, n=N)
    third = dataclasses.replace(reading, antagonistic_convention="trapezoid")
    ev3, _ = memo.evaluate_reading(third, thr, spec.model, n=N)
    assert ev3["serial"] is ev2["serial"]
    _same_evaluation(ev2["serial"], ev["serial"])
    ref2 = evaluate_reading(other, thr, spec.model, n=N)[0]["antagonistic"]
    _same_evaluation(ev2["antagonistic"], ref2)


def test_memoised_fit_equals_plain_fit(spec):
    r = Reading("zoh-after", "zoh-after", "output", "stop")
    memo = RunMemo()
    w = fit_release_speed(r, spec.throw, spec.model, n=N, memo=memo)
    assert w is not None
    assert w == fit_release_speed(r, spec.throw, spec.model, n=N)


def test_scan_gaps_equal_a_fresh_restricted_curve(spec):
    """fit_cut takes the gap at a bracket's end from the scan's all-convention curves; a
    fresh one-convention curve there (what Brent's method would compute) is the same."""
    ts, curves = cut_scan(spec.throw, spec.model, n=N, scan=3)
    ac, key = "zoh-after", ("zoh-after", "output")
    targets = {"antagonistic": 26.5, "serial": 19.0}
    for tc, full in zip(ts, curves, strict=True):
        thr = dataclasses.replace(spec.throw, window_end="cut", t_window_end=float(tc))
        one = energy_curves(thr, spec.model, n=N, ant_conventions=(ac,), serial_keys=(key,))
        assert np.array_equal(one.antagonistic[ac], full.antagonistic[ac])
        assert np.array_equal(one.serial[key], full.serial[key])
        g1, g2 = _cut_gap(one, ac, key, targets), _cut_gap(full, ac, key, targets)
        assert g1 == g2 or (np.isnan(g1) and np.isnan(g2))
