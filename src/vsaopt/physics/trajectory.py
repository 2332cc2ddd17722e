"""Joint trajectories: the Trajectory type, the CSV loader and robust derivatives.

A Trajectory gives theta [rad], theta_d [rad/s] and theta_dd [rad/s^2] at any time of its
window. ``side`` selects the left or right limit where theta_dd jumps (at the release in
the reconstructed throw, where the inertia steps and the torque is continuous).

CSV format (documented in README): a header row, then two numeric columns, time and
angle. The header names the units: time in ``s`` or ``ms``, angle in ``rad`` or ``deg``,
written as ``t_s,theta_deg``, ``time [ms],angle [rad]`` or alike. Further columns are
ignored. Time must increase strictly.

Limits (checked before any work, each failure one InputError line): at most
``CSV_MAX_BYTES`` bytes and ``CSV_MAX_ROWS`` data rows; every cell of the two columns a plain
decimal number (``1.5``, ``-2e-3``; not ``1_0``, ``0x1``, ``inf``) of at most ``CELL_MAX``
characters; each header names exactly one unit; |angle| <= 2 pi rad, |time| <= ``T_MAX`` s,
time steps >= ``DT_MIN`` s.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.files import read_text
from vsaopt.core.text import outside

Sampler = Callable[[np.ndarray, str], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Trajectory:
    """A joint motion on [t_start, t_end] with the ball released at release_time [s].

    ``events`` maps names (e.g. ``push_start``) to times [s]; ``parameters`` lists the
    generator's settings for the record.
    """

    t_start: float
    t_end: float
    release_time: float
    sampler: Sampler = field(repr=False)
    source: str = "samples"
    events: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)

    def sample(self, t, side: str = "left"):
        """(theta, theta_d, theta_dd) at times t (array, shape (n,)); side: 'left'|'right'."""
        if side not in ("left", "right"):
            raise ValueError("side must be 'left' or 'right'")
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self.sampler(t, side)

    def grid(self, n: int) -> np.ndarray:
        """n uniformly spaced times on the window, shape (n,)."""
        return np.linspace(self.t_start, self.t_end, n)


def inertia_at(t, side: str, release_time: float, j_before: float, j_after: float):
    """Moment of inertia schedule of Section IV: J_before until the release, J_after after."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    after = (t > release_time) | ((t == release_time) & (side == "right"))
    return np.where(after, j_after, j_before)


def local_polynomial_derivatives(
    t: np.ndarray, y: np.ndarray, *, half_window: int = 3, degree: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smoothed y, dy/dt, d2y/dt2 by a moving least-squares polynomial fit.

    A Savitzky-Golay filter generalised to non-uniform time: around each sample a
    polynomial of ``degree`` is fitted to 2*half_window+1 neighbours (shifted at the ends)
    and differentiated at the sample. Shapes (n,).
    """
    n = t.size
    width = min(2 * half_window + 1, n)
    deg = min(degree, width - 1)
    out = np.empty((3, n))
    for i in range(n):
        lo = min(max(i - half_window, 0), n - width)
        tt = t[lo : lo + width] - t[i]
        scale = max(float(np.max(np.abs(tt))), 1e-12)
        coef = np.polynomial.polynomial.polyfit(tt / scale, y[lo : lo + width], deg)
        c = np.zeros(3)
        c[: min(3, coef.size)] = coef[:3]
        out[0, i] = c[0]
        out[1, i] = c[1] / scale
        out[2, i] = 2.0 * c[2] / scale**2
    return out[0], out[1], out[2]


def from_samples(
    t: np.ndarray,
    theta: np.ndarray,
    *,
    release_time: float,
    half_window: int = 3,
    source: str = "samples",
) -> Trajectory:
    """A Trajectory through sampled angles, derivatives by local polynomial fits;
    ``release_time`` +inf for a motion without a release (the ball held, or none)."""
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if release_time != math.inf and not t[0] < release_time < t[-1]:
        raise InputError(
            f"{source}: release time {release_time} s must lie inside the trajectory "
            f"[{t[0]:g}, {t[-1]:g}] s"
        )
    th, om, al = local_polynomial_derivatives(t, theta, half_window=half_window)

    def sampler(tq: np.ndarray, side: str):
        return np.interp(tq, t, th), np.interp(tq, t, om), np.interp(tq, t, al)

    return Trajectory(
        float(t[0]),
        float(t[-1]),
        float(release_time),
        sampler,
        source=source,
        parameters={"half_window": half_window, "samples": int(t.size)},
    )


_TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}


CSV_MAX_BYTES = 16 * 1024 * 1024
CSV_MAX_ROWS = 200_000
CELL_MAX = 64
T_MAX = 100.0  # s
DT_MIN = 1e-6  # s
ANGLE_MAX = 2 * math.pi  # rad
_PLAIN_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")


def _unit(header: str, units: dict, what: str, path: Path) -> float:
    tokens = [tok for tok in re.split(r"[^A-Za-z]+", header.lower()) if tok]
    found = sorted({tok for tok in tokens if tok in units})
    names = "|".join(units)
    if len(header) > CELL_MAX:
        raise InputError(
            f"{path}: {what} column header is {len(header)} characters long; expected a short "
            f"name with its unit ({names}), e.g. 't_s,theta_deg'"
        )
    if not found:
        raise InputError(
            f"{path}: {what} column header {excerpt(header)} must state its unit ({names}), "
            f"e.g. 't_s,theta_deg'"
        )
    if len(found) > 1:
        raise InputError(
            f"{path}: {what} column header {excerpt(header)} names {len(found)} units "
            f"({', '.join(found)}); it must name exactly one ({names}), e.g. 't_s,theta_deg'"
        )
    return units[found[0]]


def _cell(p: Path, text: str, row: int, col: int) -> float:
    """A plain decimal number, else InputError naming the file, row and column."""
    cell = text.strip()
    where = f"{p}: row {row}, column {col}"
    if len(cell) > CELL_MAX:
        raise InputError(f"{where}: a cell of {len(cell)} characters is not a plain number")
    if _PLAIN_NUMBER.fullmatch(cell) is None:
        if cell.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise InputError(f"{where}: value is not finite")
        raise InputError(f"{where}: {excerpt(cell)} is not a number (expected e.g. 1.5 or -2e-3)")
    v = float(cell)
    if not math.isfinite(v):
        raise InputError(f"{where}: value is not finite")
    return v


def read_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read (t [s], theta [rad]) from a CSV file; InputError naming the file and fault."""
    if not str(path).strip():
        raise InputError("trajectory: expected a path to a CSV file, got an empty string")
    p = Path(path)
    text = read_text(p, CSV_MAX_BYTES, "trajectory file")
    header, body, lines = _rows(p, text)
    if len(header) < 2:  # further named columns (the tool's own trajectory.csv) not read
        raise InputError(f"{p}: expected two columns (time, angle), found {len(header)}")
    t_scale = _unit(header[0], _TIME_UNITS, "time", p)
    a_scale = _unit(header[1], _ANGLE_UNITS, "angle", p)
    if len(body) < 2:
        raise InputError(f"{p}: need at least 2 data rows, found {len(body)}")
    if len(body) > CSV_MAX_ROWS:
        raise InputError(f"{p}: {len(body)} data rows, more than the limit of {CSV_MAX_ROWS}")
    data = np.empty((len(body), 2))
    for i, row in enumerate(body):
        if len(row) != len(header):  # a ragged row: a cell too many or too few
            raise InputError(
                f"{p}: row {lines[i]} has {len(row)} column(s), the header {len(header)}"
            )
        for j in range(2):
            data[i, j] = _cell(p, row[j], lines[i], j + 1)
    t, theta = data[:, 0] * t_scale, data[:, 1] * a_scale
    for k in range(len(body)):
        # the value shown outside the range the message states (never rounded into it)
        if abs(t[k]) > T_MAX:
            raise InputError(
                f"{p}: row {lines[k]}: time {outside(t[k], -T_MAX, T_MAX)} s is outside "
                f"[-{T_MAX:g}, {T_MAX:g}] s"
            )
        if abs(theta[k]) > ANGLE_MAX:
            raise InputError(
                f"{p}: row {lines[k]}: angle {outside(theta[k], -ANGLE_MAX, ANGLE_MAX)} rad is "
                "outside [-2pi, 2pi] rad"
            )
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        raise InputError(f"{p}: time must increase strictly (row {lines[bad[0] + 1]})")
    small = np.nonzero(np.diff(t) < DT_MIN)[0]
    if small.size:
        raise InputError(f"{p}: time steps must be >= {DT_MIN:g} s (row {lines[small[0] + 1]})")
    return t, theta


def _rows(p: Path, text: str) -> tuple[list[str], list[list[str]], list[int]]:
    """(header, data rows, each data row's line in the file): blank rows skipped; a cell
    with a control character or a file csv cannot parse is an InputError (one line)."""
    reader = csv.reader(io.StringIO(text, newline=""))
    rows, lines = [], []
    try:
        for row in reader:
            if any(c.strip() for c in row):
                rows.append(row)
                lines.append(reader.line_num)
    except csv.Error as exc:
        raise InputError(
            f"{p}: line {reader.line_num}: cannot read trajectory file "
            f"({exc.__class__.__name__}; expected a plain CSV of numbers, cells of at most "
            f"{CELL_MAX} characters)"
        ) from None
    if not rows:
        raise InputError(f"{p}: trajectory file is empty")
    for col, name in enumerate(rows[0], 1):
        if not name.isprintable():
            raise InputError(
                f"{p}: row {lines[0]}, column {col}: the header holds a control or invisible "
                "character; expected a name with its unit, e.g. 't_s,theta_deg'"
            )
    return rows[0], rows[1:], lines[1:]


def load_csv(path: str | Path, *, release_time: float, half_window: int = 3) -> Trajectory:
    """A Trajectory from a user's CSV file (format in the module docstring)."""
    t, theta = read_csv(path)
    if t.size < 2 * half_window + 1:
        raise InputError(
            f"{path}: need at least {2 * half_window + 1} rows for derivatives, found {t.size}"
        )
    return from_samples(
        t, theta, release_time=release_time, half_window=half_window, source=str(path)
    )


#: Significant digits of each column's largest magnitude kept by write_csv.
CSV_DIGITS = 9


def column_resolution(col: np.ndarray, digits: int = CSV_DIGITS) -> np.ndarray:
    """col rounded to ``digits`` significant digits of its largest magnitude (one absolute
    step per column): a value that is zero up to round-off (an acceleration at rest,
    ~1e-11 against hundreds of rad/s^2) is written 0 on any machine, not its noise."""
    top = float(np.max(np.abs(col))) if col.size else 0.0
    if top == 0.0 or not np.isfinite(top):
        return col
    step = 10.0 ** (np.floor(np.log10(top)) - (digits - 1))
    return np.round(col / step) * step + 0.0


def write_csv(traj: Trajectory, path: str | Path, n: int = 1001) -> None:
    """Export t [s], theta [rad], theta_d [rad/s], theta_dd [rad/s^2] on n points, each
    column at CSV_DIGITS significant digits of its largest magnitude (column_resolution)."""
    t = traj.grid(n)
    th, om, al = traj.sample(t)
    arr = np.column_stack([column_resolution(c) for c in (t, th, om, al)])
    np.savetxt(
        path,
        arr,
        delimiter=",",
        header="t_s,theta_rad,theta_d_rad_per_s,theta_dd_rad_per_s2",
        comments="",
        fmt="%.9g",
    )
