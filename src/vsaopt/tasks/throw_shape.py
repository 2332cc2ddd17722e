"""The reconstructed throw's histories split into their amplitude and their shape.

Every phase law of vsaopt.tasks.throw is linear in the torque T0 at the push start (the
amplitude): each history is a few scalars of T0 times arrays that depend only on the sample
times and the throw's shape (event times, Table I slopes, inertias). ThrowShape computes
those arrays once per (times, side) and keeps the last few, so that the same window sampled
at several amplitudes (the reading map's four probe speeds, vsaopt.studies.reading_fits)
evaluates its cosines and powers once. The arithmetic is the phase laws' own, in the same
order: a sample is the same bits, cached or not (tests/test_main_job_parallel.py).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

#: Shapes kept (least recently used dropped), and (times, side) kept per shape.
SHAPES_KEPT = 4
SAMPLES_KEPT = 6
#: The unit-amplitude states of vsaopt.tasks.throw.unit_throw a shape holds.
UNIT_STATES = ("t_k", "om_k", "th_k", "th_z", "om_z", "d_r", "om_r", "d_m", "om_m", "t_min")


@dataclass(frozen=True)
class ThrowShape:
    """The numbers of a throw's shape: event times [s] (push start, torque peak, torque
    zero, release, torque minimum), the settling time [s], Table I slopes [Nm/rad], the
    inertias before and after the release [kg m^2], the phases' angular frequencies
    [rad/s], the unit-amplitude states of vsaopt.tasks.throw.unit_throw (T0 = 1 Nm), and
    whether the window ends at the forearm's stop (no settling piece)."""

    tp: float
    tk: float
    tz: float
    tr: float
    tm: float
    settle: float
    k: tuple[float, float, float]
    jb: float
    ja: float
    w: tuple[float, float, float, float]
    t_k: float
    om_k: float
    th_k: float
    th_z: float
    om_z: float
    d_r: float
    om_r: float
    d_m: float
    om_m: float
    t_min: float
    stop: bool

    def pieces(self, t: np.ndarray, side: str) -> list:
        """Per piece, the index selecting its samples: a slice where t is sorted (the
        samples of each piece are then contiguous), else a boolean mask; the pieces in
        the order they are written (a later one overwrites an earlier one's samples)."""
        tp, tk, tz, tr, tm, stop = self.tp, self.tk, self.tz, self.tr, self.tm, self.stop
        if t.size < 2 or bool(np.all(t[1:] >= t[:-1])):
            i1, i2, i3, i6 = np.searchsorted(t, (tp, tk, tz, tm), side="left")
            i4 = int(np.searchsorted(t, tr, side="right" if side == "left" else "left"))
            i5 = t.size if stop else max(i4, int(i6))
            i4a = max(int(i3), i4)
            return [
                slice(0, i1),
                slice(i1, i2),
                slice(i2, i3),
                slice(int(i3), i4a),
                slice(i4, i5),
                slice(t.size if stop else int(i6), t.size),
            ]
        before = (t < tr) | ((t == tr) & (side == "left"))
        return [
            t < tp,
            (t >= tp) & (t < tk),
            (t >= tk) & (t < tz),
            (t >= tz) & before,
            ~before & ((t < tm) | stop),
            (t >= tm) & (not stop),
        ]

    def factors(self, t: np.ndarray, side: str) -> list:
        """Per piece with samples, (index, its amplitude-free arrays); none for an empty
        piece."""
        k2 = self.k[1]
        w1, w2, w3b, w3a = self.w
        m1, m2, m3, m4, m5, m6 = self.pieces(t, side)
        out: list = [None] * 6
        # loading: theta_dd = a0 (4 s^3 - 3 s^2), s = t / t_push
        if (s := t[m1] / self.tp).size:
            s3, s4 = s**3, s**4
            out[0] = (m1, (4 * s3 - 3 * s**2, s4 - s3, s**5 / 5 - s4 / 4))
        if (tau := t[m2] - self.tp).size:  # phase 1: cosh
            c = np.cosh(w1 * tau)
            out[1] = (m2, (c - 1.0, np.sinh(w1 * tau), c))
        if (tau := t[m3] - self.tk).size:  # phase 2: cos
            cs, sn = np.cos(w2 * tau), np.sin(w2 * tau)
            torque = self.t_k * cs - k2 * self.om_k / w2 * sn
            speed = self.t_k * w2 * sn + k2 * self.om_k * cs
            out[2] = (m3, (torque, speed))
        if (tau := t[m4] - self.tz).size:  # phase 3 before the release
            out[3] = (m4, (np.sin(w3b * tau), np.cos(w3b * tau)))
        if (tau := t[m5] - self.tr).size:  # phase 3 after it
            cs, sn = np.cos(w3a * tau), np.sin(w3a * tau)
            d = self.d_r * cs + self.om_r / w3a * sn
            speed = -self.d_r * w3a * sn + self.om_r * cs
            out[4] = (m5, (d, speed))
        if not self.stop and (tau := np.minimum(t[m6] - self.tm, self.settle)).size:
            sq = tau**2
            out[5] = (
                m6,
                (
                    tau,
                    sq / 2 - tau**3 / (6 * self.settle),
                    tau - sq / (2 * self.settle),
                    1.0 - tau / self.settle,
                ),
            )
        return out


_SHAPES: OrderedDict = OrderedDict()


def _kept(store: OrderedDict, key, make, size: int):
    """store[key], made by make() when missing; the least recently used dropped past size."""
    if key in store:
        store.move_to_end(key)
        return store[key]
    value = store[key] = make()
    while len(store) > size:
        store.popitem(last=False)
    return value


def cached_factors(shape: ThrowShape, t: np.ndarray, side: str) -> list:
    """shape.factors(t, side), computed once while kept (SHAPES_KEPT, SAMPLES_KEPT)."""
    per_shape = _kept(_SHAPES, shape, OrderedDict, SHAPES_KEPT)
    key = (t.dtype.str, t.shape, t.tobytes(), side)
    return _kept(per_shape, key, lambda: shape.factors(t, side), SAMPLES_KEPT)


def sample(
    shape: ThrowShape, t: np.ndarray, side: str, *, t0: float, theta_push: float, th_start: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta, theta_d, theta_dd) at t for the amplitude t0 [Nm] (the phase laws of
    vsaopt.tasks.throw, module doc), theta_push [rad] the angle at the push start and
    th_start [rad] the one at t = 0."""
    k1, k2, k3 = shape.k
    th_k, th_z, d_m, t_min, om_m = shape.th_k, shape.th_z, shape.d_m, shape.t_min, shape.om_m
    w1 = shape.w[0]
    jb, ja, tp = shape.jb, shape.ja, shape.tp
    a0 = t0 / jb
    th = np.zeros_like(t)
    om = np.zeros_like(t)
    al = np.zeros_like(t)
    f1, f2, f3, f4, f5, f6 = cached_factors(shape, t, side)
    if f1 is not None:
        m, (fa, fo, ft) = f1
        al[m] = a0 * fa
        om[m] = a0 * tp * fo
        th[m] = th_start + a0 * tp**2 * ft
    if f2 is not None:
        m, (cm1, sh, c) = f2
        th[m] = theta_push + t0 / k1 * cm1
        om[m] = t0 / k1 * w1 * sh
        al[m] = t0 / jb * c
    if f3 is not None:
        m, (ft, fo) = f3
        torque = t0 * ft
        th[m] = theta_push + t0 * th_k + (t0 * shape.t_k - torque) / k2
        om[m] = t0 * fo / k2
        al[m] = torque / jb
    if f4 is not None:
        m, (sn, cs) = f4
        d = t0 * shape.om_z / shape.w[2] * sn
        th[m] = theta_push + t0 * th_z + d
        om[m] = t0 * shape.om_z * cs
        al[m] = -k3 * d / jb
    if f5 is not None:
        m, (fd, fo) = f5
        d = t0 * fd
        th[m] = theta_push + t0 * th_z + d
        om[m] = t0 * fo
        al[m] = -k3 * d / ja
    if f6 is not None:
        m, (tau, ft, fo, fa) = f6
        a_m = t0 * t_min / ja
        om_mt = t0 * om_m
        th[m] = theta_push + t0 * (th_z + d_m) + om_mt * tau + a_m * ft
        om[m] = om_mt + a_m * fo
        al[m] = a_m * fa
    return th, om, al
