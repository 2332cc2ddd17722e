"""Display names with units of what the figures plot: history columns, result columns and
settings keys, one mapping for every figure (vsaopt.reports).

``label(key)`` is the text of an axis or legend entry, e.g. ``label("body.m_ball")`` is
"ball mass [kg]" and ``label("antagonistic.energy_J")`` "antagonistic: input work [J]"; a key
not listed gets a readable fallback (the unit suffix ``_J``, ``_W``, ``_Nm_per_rad``, ``_s``
... in brackets, underscores as spaces). ``title(text)`` is a figure title without any path
of the machine, wrapped to the figure's width.
"""

from __future__ import annotations

import re
import textwrap

#: History columns (closed form and OCP) and plotted quantities: key -> (name, SI unit).
QUANTITIES: dict[str, tuple[str, str | None]] = {
    "t": ("time", "s"),
    "power_t": ("time", "s"),
    "theta": ("angle θ", "rad"),
    "theta_d": ("velocity θ̇", "rad/s"),
    "theta_dd": ("acceleration θ̈", "rad/s²"),
    "torque": ("joint torque J·θ̈", "Nm"),
    "k": ("joint stiffness k", "Nm/rad"),
    "k_tors": ("joint stiffness k", "Nm/rad"),
    "work_in": ("input work W_in", "J"),
    "power": ("input power", "W"),
    "power_total": ("total drive power", "W"),
    "stored": ("stored energy W_in − W_out", "J"),
    "x1": ("spring 1 compression x1", "m"),
    "x2": ("spring 2 compression x2", "m"),
    "x_tune": ("preload compression x", "m"),
    "compression": ("spring compression", "m"),
    "force": ("spring force", "N"),
    "stiffness": ("spring stiffness dF/dx", "N/m"),
    "margin": ("margin", "-"),
    "excess": ("excess", "%"),
    # the composed histories (vsaopt.compose.evaluate.histories)
    "t_s": ("time", "s"),
    "theta_rad": ("angle θ", "rad"),
    "omega_rad_per_s": ("velocity θ̇", "rad/s"),
    "alpha_rad_per_s2": ("acceleration θ̈", "rad/s²"),
    "joint_torque_Nm": ("joint torque J·θ̈", "Nm"),
    "joint_power_W": ("link power", "W"),
    "total_drive_power_W": ("input power (all drives)", "W"),
    "drive_work_J": ("input work W_in", "J"),
    "stored_energy_J": ("stored energy W_in − W_out", "J"),
    "spring_energy_J": ("spring energy", "J"),
}
#: Result columns (the leaf of "design.column" or "design.objective.column").
COLUMNS: dict[str, tuple[str, str | None]] = {
    "energy_J": ("input work", "J"),
    "energy_net_J": ("net input work", "J"),
    "energy_positive_J": ("positive input work", "J"),
    "energy_absolute_J": ("absolute input work", "J"),
    "link_work_J": ("link work", "J"),
    "ball_energy_J": ("ball energy", "J"),
    "spring_energy_change_J": ("change of spring energy", "J"),
    "peak_power_W": ("peak input power", "W"),
    "min_power_W": ("lowest input power", "W"),
    "initial_torque_Nm": ("initial torque", "Nm"),
    "final_torque_Nm": ("final torque", "Nm"),
    "stiffness_Nm_per_rad": ("stiffness", "Nm/rad"),
    "ocp_energy_J": ("input work, OCP", "J"),
    "baseline_energy_J": ("Table I baseline", "J"),
    "baseline_closed_form_J": ("Table I baseline, closed form", "J"),
    "optimal_energy_J": ("optimum", "J"),
    "reevaluated_energy_J": ("optimum re-evaluated", "J"),
    "tracked_energy_J": ("tracked optimum", "J"),
    "free_energy_J": ("free throw", "J"),
    "saving_pct": ("saving", "%"),
    "net_drive_work_J": ("net drive work", "J"),
    "positive_drive_work_J": ("positive drive work", "J"),
}
#: Settings keys ("section.key") by name; any other settings key takes its description
#: and unit from the problem schema (vsaopt.config.problem.SCHEMA).
SETTINGS: dict[str, tuple[str, str | None]] = {
    "body.m_ball": ("ball mass", "kg"),
    "body.m_forearm": ("forearm mass", "kg"),
    "body.m_hand": ("hand mass", "kg"),
    "body.l_forearm": ("forearm length", "m"),
    "body.l_cog_forearm": ("forearm centre of mass", "m"),
    "body.l_cog_hand": ("hand centre of mass", "m"),
    "throw.release_speed": ("elbow speed at release", "rad/s"),
    "throw.reference_ball_mass": ("ball mass of the reconstruction", "kg"),
    "losses.viscous_linear": ("viscous damping of the linear drives", "N s/m"),
    "losses.coulomb_linear": ("Coulomb friction of the linear drives", "N"),
    "losses.inertia_linear": ("reflected inertia of the linear drives", "kg"),
    "losses.viscous_rotary": ("viscous damping of the output drive", "Nm s/rad"),
    "losses.coulomb_rotary": ("Coulomb friction of the output drive", "Nm"),
    "losses.inertia_rotary": ("reflected inertia of the output drive", "kg m²"),
    "stiffness.ramp_time": ("ramp time of the Table I steps", "s"),
    "ocp.intervals": ("mesh intervals", None),
    "task.release_speed_rad_per_s": ("elbow speed at release", "rad/s"),
    "task.ball_mass_kg": ("ball mass", "kg"),
    "task.motion_ball_mass_kg": ("ball mass of the reconstruction", "kg"),
}
#: The energy conventions (objectives) as the figures name them.
OBJECTIVES = {
    "net": "net work",
    "positive": "positive work",
    "absolute": "absolute work",
    "electrical": "electrical energy",
}
#: Unit suffixes of column keys, longest first: suffix -> the unit shown.
SUFFIXES = (
    ("_Nm_per_rad", "Nm/rad"),
    ("_N_per_mm", "N/mm"),
    ("_N_per_m", "N/m"),
    ("_rad_per_s2", "rad/s²"),
    ("_rad_per_s", "rad/s"),
    ("_kg_m2", "kg m²"),
    ("_MPa", "MPa"),
    ("_pct", "%"),
    ("_mm", "mm"),
    ("_kg", "kg"),
    ("_Nm", "Nm"),
    ("_J", "J"),
    ("_W", "W"),
    ("_N", "N"),
    ("_rad", "rad"),
    ("_m", "m"),
    ("_s", "s"),
)


def _unit_text(u: str) -> str:
    return u.replace("^2", "²").replace("^3", "³")


def _from_schema(key: str) -> tuple[str, str | None] | None:
    """(description, unit) of a settings key of the problem schema, None if not one."""
    section, _, field = key.partition(".")
    if not field or "." in field:
        return None
    from vsaopt.config.problem import SCHEMA

    f = SCHEMA.get(section, {}).get(field) if isinstance(SCHEMA.get(section), dict) else None
    if f is None:
        return None
    doc = re.sub(r"\s*\([^)]*\)\s*$", "", f.doc or "").strip()
    if not doc or doc.lower().startswith(("section", "table", "eq.")):
        doc = field.replace("_", " ")
    m = re.search(r"\[([^\]]+)\]", f.form or "")
    return doc, _unit_text(m.group(1)) if m else None


def _fallback(leaf: str) -> tuple[str, str | None]:
    for suffix, u in SUFFIXES:
        if leaf.endswith(suffix) and len(leaf) > len(suffix):
            return leaf[: -len(suffix)].replace("_", " "), u
    return leaf.replace("_", " "), None


def _lookup(key: str) -> tuple[str, str | None]:
    """(name, unit) of any key."""
    if key in QUANTITIES:
        return QUANTITIES[key]
    if key in SETTINGS:
        return SETTINGS[key]
    if key in COLUMNS:
        return COLUMNS[key]
    schema = _from_schema(key)
    if schema is not None:
        return schema
    *prefix, leaf = key.split(".")
    name, u = COLUMNS.get(leaf) or _fallback(leaf)
    if not prefix:
        return name, u
    head = prefix[0].replace("_", " ")
    rest = [OBJECTIVES.get(p, p.replace("_", " ")) for p in prefix[1:]]
    return f"{', '.join([head, *rest])}: {name}", u


def name(key: str) -> str:
    """The display name of a key, without its unit."""
    return _lookup(key)[0]


def unit(key: str) -> str | None:
    """The SI unit of a key (None for a count or a key without one)."""
    return _lookup(key)[1]


def label(key: str, unit: str | None = None) -> str:
    """'name [unit]' of a key; ``unit`` replaces the SI unit when the figure plots the
    quantity scaled (e.g. "mm" for a compression in m, "kW" for a power in W)."""
    n, u = _lookup(key)
    u = unit or u
    return f"{n} [{u}]" if u else n


def objective(name: str) -> str:
    """The display name of an energy convention ('positive' -> 'positive work')."""
    return OBJECTIVES.get(name, name)


#: A path of the machine inside a text: absolute (/..., ~/..., C:\\...), or relative to a
#: directory and ending in a file's extension (dir/file.csv); "Nm/rad" or "dF/dx" are not.
_PATH = re.compile(
    r"(?<![^\s(\[,;])(?:(?:[A-Za-z]:[\\/]|~?/)[^\s()\[\],;]+"
    r"|[^\s()\[\],;]+[\\/][^\s()\[\],;]*\.[A-Za-z0-9]{1,5}\b)"
)


def strip_paths(text: str) -> str:
    """text with every file path replaced by its last component (the file's name)."""

    def last(m: re.Match) -> str:
        parts = [p for p in re.split(r"[\\/]", m.group(0)) if p]
        return parts[-1] if parts else ""

    return _PATH.sub(last, text)


def title(text: str, width_in: float = 3.5, fontsize: float = 9.0) -> str:
    """A figure title: no path of the machine, wrapped to lines that fit ``width_in``
    inches at ``fontsize`` points (an average character is about 0.55 em wide)."""
    chars = max(20, int(width_in * 72.0 / (0.55 * fontsize)))
    return textwrap.fill(strip_paths(text), chars)
