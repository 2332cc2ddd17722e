"""What the terminal shows: tables that fit 120 characters, a view the user chooses
(``--columns``, ``--all-columns``), headers with units, 4 significant figures, and no
Python object text in a cell. Files keep every column (vsaopt.reports.tables)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any

from vsaopt.core.errors import InputError

_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
#: Widest line a default table prints [characters].
WIDTH = 120
#: Unit suffixes of column keys -> the unit shown in the header.
UNITS = (
    ("_Nm_per_rad_s", "Nm/rad/s"),
    ("_Nm_per_rad", "Nm/rad"),
    ("_rad_per_s", "rad/s"),
    ("_kg_m2", "kg m^2"),
    ("_pct", "%"),
    ("_Nm", "Nm"),
    ("_kg", "kg"),
    ("_mm", "mm"),
    ("_rad", "rad"),
    ("_J", "J"),
    ("_W", "W"),
    ("_N", "N"),
    ("_s", "s"),
    ("_m", "m"),
)


@dataclass(frozen=True)
class TableView:
    """The user's choice of columns for the main table (None: the defaults, fitted)."""

    columns: tuple[str, ...] | None = None
    all_columns: bool = False
    width: int = WIDTH


VIEW: ContextVar[TableView | None] = ContextVar("vsaopt_table_view", default=None)


def header(key: str) -> str:
    """``energy_J`` -> ``energy [J]``; a key without a unit suffix as it is."""
    for suffix, unit in UNITS:
        if key.endswith(suffix) and len(key) > len(suffix):
            return f"{key[: -len(suffix)]} [{unit}]"
    return key


def cell(v: Any) -> str:
    """4 significant figures; None '-'; NaN 'n/a'; a list or table is not a cell ('...')."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "n/a"
        if v != 0.0 and abs(v) < 1e-12:
            return "0"  # round-off of a zero (e.g. -2.7e-52), not a value
        return f"{v:.4g}"
    if isinstance(v, dict | list | tuple):
        return "..."
    if isinstance(v, str) and _NUMBER.fullmatch(v.strip()):  # a number read from a CSV
        return cell(float(v))
    if isinstance(v, str) and v[:1] in "{[":
        return "..."
    return str(v)


def _render(rows: list[dict], cols: list[str]) -> list[str]:
    head = "| " + " | ".join(header(c) for c in cols) + " |"
    rule = "|" + "|".join("---" for _ in cols) + "|"
    body = ["| " + " | ".join(cell(r.get(c)) for c in cols) + " |" for r in rows]
    return [head, rule, *body]


def _all_keys(rows: list[dict]) -> list[str]:
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    return keys


def table(rows: list[dict], preferred: Sequence[str], *, main: bool = True) -> str:
    """A Markdown table for the terminal. The main table follows the user's view (VIEW);
    by default, and for other tables, the ``preferred`` columns present in the rows, the
    last ones dropped until every line fits WIDTH (a note says how to see them)."""
    if not rows:
        return "(no rows)\n"
    view = (VIEW.get() or TableView()) if main else TableView()
    keys = _all_keys(rows)
    if view.all_columns:
        return "\n".join(_render(rows, keys)) + "\n"
    if view.columns:
        unknown = [c for c in view.columns if c not in keys]
        if unknown:
            raise InputError(
                f"--columns: unknown column {unknown[0]!r}; this table has: {', '.join(keys)}"
            )
        return "\n".join(_render(rows, list(view.columns))) + "\n"
    cols = [c for c in preferred if c in keys] or keys[:1]
    while len(cols) > 1 and max(map(len, _render(rows, cols))) > view.width:
        cols.pop()
    lines = _render(rows, cols)
    hidden = len(keys) - len(cols)
    if hidden and main:
        lines.append(f"({hidden} more columns: --all-columns, or --columns a,b,c)")
    return "\n".join(lines) + "\n"


def savings_shown(rows: list[dict], *, degenerate_net: bool, key: str = "saving_pct") -> list[dict]:
    """Rows with ``key`` as a percentage only where it means one: a ``net`` optimum of a
    lossless model is degenerate (its "saving" is an end-state choice), and a saving
    against a baseline that is <= 0 is no percentage of anything."""
    out = []
    for r in rows:
        r = dict(r)
        base = r.get("baseline_energy_J", r.get("tracked_energy_J"))
        if key in r:
            if degenerate_net and r.get("objective") == "net":
                r[key] = "degenerate"
            elif isinstance(base, float) and base <= 0.0:
                r[key] = "n/a (baseline <= 0)"
        out.append(r)
    return out
