"""Read a user's motion: a CSV (t_s, theta_rad or theta_deg, optional torque_Nm) or an OpenSim
``.mot`` / ``.sto`` file (inverse-kinematics angles, inverse-dynamics moments, ``inDegrees``
honoured, a coordinate chosen by name).

Every failure is one InputError line naming the file (and row); the limits of a trajectory CSV
(vsaopt.physics.trajectory: size, rows, plain decimal cells, |angle| <= 2 pi, |time| <= 100 s,
steps >= 1 us) hold for both formats. ``write_minimum_jerk_csv`` writes the example motion,
problems/flexion.csv (``python -m vsaopt.compose.motion_file PATH``).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.fields import got, is_number
from vsaopt.core.files import read_text
from vsaopt.physics import trajectory as tr

#: The angle column's names a CSV may use, with their scale to rad.
ANGLE_COLUMNS = {"theta_rad": 1.0, "theta_deg": math.pi / 180.0}
TORQUE_COLUMNS = ("torque_Nm",)


@dataclass(frozen=True)
class MotionSamples:
    """A motion as read: times t [s], angles theta [rad], and the external torque [Nm] the
    actuator must supply beyond the body model (zeros when the file has none), shape (n,)."""

    path: str
    t: np.ndarray
    theta: np.ndarray
    torque: np.ndarray
    has_torque: bool


def _check_rows(p: Path, t: np.ndarray, theta: np.ndarray) -> None:
    if len(t) < 7:
        raise InputError(f"{p}: need at least 7 data rows, found {len(t)}")
    if len(t) > tr.CSV_MAX_ROWS:
        raise InputError(f"{p}: {len(t)} data rows, more than the limit of {tr.CSV_MAX_ROWS}")
    for k in range(len(t)):
        if abs(t[k]) > tr.T_MAX:
            raise InputError(f"{p}: data row {k + 1}: time {t[k]!r} s is outside +-{tr.T_MAX:g} s")
        if abs(theta[k]) > tr.ANGLE_MAX:
            raise InputError(f"{p}: data row {k + 1}: angle {theta[k]!r} rad is outside +-2pi")
    bad = np.nonzero(np.diff(t) < tr.DT_MIN)[0]
    if bad.size:
        raise InputError(
            f"{p}: time must increase by at least {tr.DT_MIN:g} s per row (data row {bad[0] + 2})"
        )


def _rows(p: Path, text: str, delimiter: str) -> list[list[str]]:
    try:
        rows = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter)
        return [row for row in rows if any(c.strip() for c in row)]
    except csv.Error as exc:
        raise InputError(
            f"{p}: cannot read ({exc.__class__.__name__}; expected plain numbers)"
        ) from None


def _column(p: Path, header: list[str], names, what: str) -> int | None:
    found = [i for i, h in enumerate(header) if h.strip() in names]
    if len(found) > 1:
        raise InputError(f"{p}: more than one {what} column ({', '.join(names)})")
    return found[0] if found else None


def _numbers(p: Path, body: list[list[str]], cols: list[int], first_row: int) -> np.ndarray:
    out = np.empty((len(body), len(cols)))
    for i, row in enumerate(body):
        for j, c in enumerate(cols):
            if c >= len(row):
                raise InputError(f"{p}: row {i + first_row} has {len(row)} column(s)")
            out[i, j] = tr._cell(p, row[c], i + first_row, c + 1)
    return out


def read_motion_csv(path: str | Path) -> MotionSamples:
    """A CSV with the header ``t_s`` (or ``t_ms``), ``theta_rad`` or ``theta_deg``, and an
    optional ``torque_Nm``; further columns are refused (a column must act or be refused)."""
    p = Path(path)
    rows = _rows(p, read_text(p, tr.CSV_MAX_BYTES, "motion file"), ",")
    if not rows:
        raise InputError(f"{p}: motion file is empty")
    header, body = [h.strip() for h in rows[0]], rows[1:]
    known = {"t_s": 1.0, "t_ms": 1e-3}
    it = _column(p, header, tuple(known), "time")
    ia = _column(p, header, tuple(ANGLE_COLUMNS), "angle")
    iq = _column(p, header, TORQUE_COLUMNS, "torque")
    if it is None or ia is None:
        raise InputError(
            f"{p}: the header must name a time column (t_s or t_ms) and an angle column "
            f"(theta_rad or theta_deg), optionally torque_Nm; got {excerpt(','.join(header))}"
        )
    used = {it, ia} | ({iq} if iq is not None else set())
    extra = [h for i, h in enumerate(header) if i not in used]
    if extra:
        raise InputError(
            f"{p}: column {excerpt(extra[0])} has no meaning here (expected t_s, theta_rad or "
            "theta_deg, torque_Nm)"
        )
    cols = [it, ia] + ([iq] if iq is not None else [])
    data = _numbers(p, body, cols, 2)
    t = data[:, 0] * known[header[it]]
    theta = data[:, 1] * ANGLE_COLUMNS[header[ia]]
    _check_rows(p, t, theta)
    torque = data[:, 2] if iq is not None else np.zeros_like(t)
    return MotionSamples(str(p), t, theta, torque, iq is not None)


def read_opensim(path: str | Path, coordinate: str, moment: str | None) -> MotionSamples:
    """An OpenSim ``.mot``/``.sto`` file (a header ending in ``endheader``, then tab-separated
    columns with ``time``): the angle of ``coordinate`` (degrees when ``inDegrees=yes``) and the
    moment column ``moment`` [Nm] if given (an inverse-dynamics result, e.g.
    ``knee_angle_r_moment``)."""
    p = Path(path)
    text = read_text(p, tr.CSV_MAX_BYTES, "OpenSim file")
    lines = text.splitlines()
    try:
        end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    except StopIteration:
        raise InputError(f"{p}: no 'endheader' line (expected an OpenSim .mot/.sto file)") from None
    degrees = any(ln.strip().lower().replace(" ", "") == "indegrees=yes" for ln in lines[:end])
    rows = _rows(p, "\n".join(lines[end + 1 :]), "\t")
    if not rows:
        raise InputError(f"{p}: no column labels after 'endheader'")
    header, body = [h.strip() for h in rows[0]], rows[1:]
    for label in ("time", coordinate) + ((moment,) if moment else ()):
        if label not in header:
            raise InputError(f"{p}: no column {excerpt(label)} (task.coordinate / task.moment)")
    cols = [header.index("time"), header.index(coordinate)]
    if moment:
        cols.append(header.index(moment))
    data = _numbers(p, body, cols, end + 3)
    t = data[:, 0]
    theta = data[:, 1] * (math.pi / 180.0 if degrees else 1.0)
    _check_rows(p, t, theta)
    torque = data[:, 2] if moment else np.zeros_like(t)
    return MotionSamples(str(p), t, theta, torque, moment is not None)


#: the largest duration [s] and most samples of an example CSV
TIME_MAX = 100.0
SAMPLES_MAX = 1_000_000


def minimum_jerk(t, amplitude: float, duration: float):
    """theta(t) = A (10 s^3 - 15 s^4 + 6 s^5), s = t / T clipped to [0, 1] [rad]: a smooth
    rest-to-rest motion (Flash & Hogan 1985), peak speed 15 A / (8 T) at t = T / 2."""
    s = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return amplitude * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def write_minimum_jerk_csv(
    path: str | Path, *, amplitude: float = 1.5, duration: float = 0.5, samples: int = 201
) -> Path:
    """A minimum-jerk flexion as a trajectory CSV (t_s, theta_rad): the example motion of
    problems/motion.toml (``python -m vsaopt.compose.motion_file PATH`` writes it). InputError
    naming the argument of a bad value, before anything is written."""
    if not isinstance(path, str | os.PathLike) or not os.fspath(path):
        raise InputError(f"write_minimum_jerk_csv path must be a non-empty path, got {got(path)}")
    if not is_number(amplitude, -1e3, 1e3, strict=False):
        raise InputError(
            f"write_minimum_jerk_csv amplitude must be a number in [-1000, 1000] [rad], "
            f"got {got(amplitude)}"
        )
    if not is_number(duration, 0.0, TIME_MAX):
        raise InputError(
            f"write_minimum_jerk_csv duration must be a number > 0 and <= {TIME_MAX:g} [s], "
            f"got {got(duration)}"
        )
    if isinstance(samples, bool) or not isinstance(samples, int) or not 7 <= samples <= SAMPLES_MAX:
        raise InputError(
            f"write_minimum_jerk_csv samples must be an integer in 7..{SAMPLES_MAX} (a "
            f"trajectory needs at least 7 rows), got {got(samples)}"
        )
    t = np.linspace(0.0, duration, samples)
    rows = "\n".join(
        f"{a:.10g},{b:.10g}" for a, b in zip(t, minimum_jerk(t, amplitude, duration), strict=True)
    )
    path = Path(path)
    path.write_text("t_s,theta_rad\n" + rows + "\n")
    return path


if __name__ == "__main__":
    import sys

    write_minimum_jerk_csv(sys.argv[1] if len(sys.argv) > 1 else "flexion.csv")
