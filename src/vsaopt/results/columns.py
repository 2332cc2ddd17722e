"""One vocabulary of time-history columns: ``run.histories`` and histories_*.csv use the
names of ``Case.histories`` (vsaopt.results.cases) for the columns they share.

The solvers keep their internal names (``t``, ``theta``, ``theta_d``, ``k_tors`` of the
closed form; ``k``, ``torque``, ``pos_*`` of an OCP); ``public`` renames them at the edge:
time ``t_s``, angle ``theta_rad``, speed ``omega_rad_per_s``, acceleration
``alpha_rad_per_s2``, joint torque ``torque_Nm``, stiffness ``stiffness_Nm_per_rad``, the
input work so far ``energy_J``, per drive d ``position_d`` and ``power_W_d``. An OCP's
quadrature points (its own time grid) are ``quadrature_t_s``, ``quadrature_power_W`` and
``quadrature_power_W_d``. Every other column keeps its name. An old name still reads its
column, with a DeprecationWarning, for one release.
"""

from __future__ import annotations

import re
import warnings

#: Internal name -> public name (the Case's where they share a column).
RENAMED = {
    "t": "t_s",
    "theta": "theta_rad",
    "theta_d": "omega_rad_per_s",
    "theta_dd": "alpha_rad_per_s2",
    "k_tors": "stiffness_Nm_per_rad",
    "k": "stiffness_Nm_per_rad",
    "torque": "torque_Nm",
    "work_in_J": "energy_J",
    "power_t": "quadrature_t_s",
    "power_total": "quadrature_power_W",
}
_PATTERNS = (
    (re.compile(r"power_(\w+)_W"), r"power_W_\1"),  # closed form, per drive
    (re.compile(r"pos_(\w+)"), r"position_\1"),  # OCP, per drive
    (re.compile(r"power_(\w+)"), r"quadrature_power_W_\1"),  # OCP, per drive (quadrature)
)


def public_name(name: str) -> str:
    """The public name of an internal history column (itself when not renamed)."""
    if name in RENAMED:
        return RENAMED[name]
    if name.startswith(("power_W", "position_", "quadrature_")):
        return name
    for pattern, repl in _PATTERNS:
        if pattern.fullmatch(name):
            return pattern.sub(repl, name)
    return name


class Columns(dict):
    """Column name -> array under the public names; an old name reads its column with a
    DeprecationWarning (it is not a key: files and iteration show the public names)."""

    def __init__(self, columns: dict, old: dict[str, str]) -> None:
        super().__init__(columns)
        self._old = old

    def __missing__(self, key):
        if key in self._old:
            new = self._old[key]
            warnings.warn(
                f"history column {key!r} is now {new!r} (the names of Case.histories); the "
                "old name goes in the next release",
                DeprecationWarning,
                stacklevel=2,
            )
            return self[new]
        raise KeyError(key)


def public(hist: dict) -> Columns:
    """A history table under the public names (module doc)."""
    out, old = {}, {}
    for name, values in hist.items():
        new = public_name(name)
        if new in out and new != name:  # two internal columns of one name: keep the first
            continue
        out[new] = values
        if new != name:
            old[name] = new
    return Columns(out, old)
