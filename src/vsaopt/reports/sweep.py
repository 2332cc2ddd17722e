"""Plots and written findings of a finished sweep, from its tidy table.

A sweep file's ``[sweep.report]`` table names the abscissa ``x`` (a swept key), the curves
``y`` (result columns) and optionally ``ratio = [num, den]`` for the relative excess
num/den - 1 (the paper's "40 % more" conclusion). The finding is composed from the numbers
only: ranges, linear slopes, whether the difference of the first two curves is constant,
how far each curve is from its independent evaluation, and the settings held fixed.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from vsaopt.config.sweep_spec import REPORT_KEYS, check_report  # noqa: F401 (re-export)
from vsaopt.core.errors import InputError
from vsaopt.core.files import write_file
from vsaopt.core.params import TABLE_III_ENERGY
from vsaopt.reports.common import ONE_COLUMN, legend_below, new_figure, save_figure, styled
from vsaopt.reports.labels import label, name, unit
from vsaopt.reports.labels import title as title_text
from vsaopt.reports.tables import to_csv, to_markdown

PAPER_EXCESS_PCT = 100.0 * (TABLE_III_ENERGY["antagonistic"] / TABLE_III_ENERGY["serial"] - 1.0)


def _column(rows: list[dict], key: str) -> np.ndarray:
    """A column as floats: NaN where a row has no number (missing, text, a list)."""

    def num(v) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            return np.nan
        return float(v)

    return np.array([num(r.get(key)) for r in rows])


def _same_unit(keys: list[str]) -> bool:
    """Whether result columns measure one quantity (their difference or ratio means
    something: never a power subtracted from an energy)."""
    return len({unit(k) for k in keys}) == 1


def unit_groups(keys: list[str]) -> list[list[str]]:
    """The curves grouped by unit, in order of first appearance: one axis each, so that
    joules and watts are never drawn on one scale."""
    groups: dict[str | None, list[str]] = {}
    for k in keys:
        groups.setdefault(unit(k), []).append(k)
    return list(groups.values())


_CHECKS = {  # a result column -> its independent evaluation in the same row
    "baseline_energy_J": "baseline_closed_form_J",
    "optimal_energy_J": "reevaluated_energy_J",
}


def _agreement(ok: list[dict], spec: dict, x: np.ndarray) -> list[str]:
    """For each curve with an independent evaluation beside it (the closed form of the
    baseline, the re-evaluation of an optimum), the largest relative difference."""
    out = []
    for key in spec["y"]:
        stem, _, leaf = key.rpartition(".")
        ref = f"{stem}.{_CHECKS[leaf]}" if leaf in _CHECKS else None
        if ref is None or ref not in ok[0]:
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = _column(ok, key) / _column(ok, ref) - 1.0
        if not np.isfinite(rel).any():
            continue
        i = int(np.nanargmax(np.abs(rel)))
        out.append(
            f"- {key} against the independent {_CHECKS[leaf]}: within "
            f"{100 * abs(rel[i]):.2g} % (largest at {spec['x']} = {x[i]:.4g})."
        )
    return out


def _held_fixed(ok: list[dict], x_key: str) -> str:
    """The settings columns (section.key) that are the same at every point."""
    from vsaopt.config.problem import SCHEMA

    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    def setting(k: str) -> bool:  # a settings column, not a design's result ("sea.*")
        sec, _, leaf = k.partition(".")
        return isinstance(SCHEMA.get(sec), dict) and leaf in SCHEMA[sec]

    keys = [k for k in ok[0] if setting(k) and k != x_key]
    fixed = [k for k in keys if all(r.get(k) == ok[0][k] for r in ok)]
    return ", ".join(f"{k} = {fmt(ok[0][k])}" for k in fixed)


def finding(rows: list[dict], spec: dict) -> str:
    """A few sentences describing the curves, written from the numbers."""
    ok = [r for r in rows if r.get("status") == "ok"]
    if len(ok) < 2:
        return "Fewer than two successful points: no finding.\n"
    x = _column(ok, spec["x"])
    lines = [
        f"Over {spec['x']} = {np.nanmin(x):.4g} .. {np.nanmax(x):.4g} "
        f"({len(ok)} of {len(rows)} points solved):"
    ]
    curves = {}
    for key in spec["y"]:
        y = _column(ok, key)
        curves[key] = y
        good = np.isfinite(y)
        if good.sum() < 2:
            lines.append(f"- {key}: no finite values.")
            continue
        slope = np.polyfit(x[good], y[good], 1)[0]
        first, last = y[good][0], y[good][-1]
        factor = f", x{last / first:.3g}" if first != 0 and np.sign(first) == np.sign(last) else ""
        lines.append(
            f"- {key} goes from {first:.4g} to {last:.4g}{factor} "
            f"(range {np.nanmin(y):.4g} .. {np.nanmax(y):.4g}; least-squares slope "
            f"{slope:.4g} per unit of {spec['x']})."
        )
    keys = list(curves)
    if len(keys) >= 2 and _same_unit(keys[:2]):
        d = curves[keys[0]] - curves[keys[1]]
        spread = float(np.nanmax(d) - np.nanmin(d))
        scale = float(np.nanmax(np.abs(np.concatenate([curves[keys[0]], curves[keys[1]]]))))
        const = spread <= 1e-3 * max(scale, 1e-12)
        lines.append(
            f"- {keys[0]} - {keys[1]} is {np.nanmin(d):.4g} .. {np.nanmax(d):.4g}"
            + (
                " : constant to 0.1 % of the energies, independent of the swept parameter."
                if const
                else "."
            )
        )
    lines += _agreement(ok, spec, x)
    held = _held_fixed(ok, spec["x"])
    if held:
        lines.append(f"- Held fixed: {held}.")
    if float(ok[0].get("stiffness.ramp_time") or 0.0) > 0:
        lines.append(
            f"- Table I's steps are {1e3 * float(ok[0]['stiffness.ramp_time']):.4g} ms linear "
            "ramps here (stiffness.ramp_time), so its baseline is not the stepped Table I of "
            "the other studies."
        )
    if spec.get("ratio") and _same_unit(list(spec["ratio"])):
        num, den = (_column(ok, k) for k in spec["ratio"])
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = 100.0 * (num / den - 1.0)
        finite = rel[np.isfinite(rel)]
        if finite.size:
            lines.append(
                f"- {spec['ratio'][0]} exceeds {spec['ratio'][1]} by "
                f"{finite.min():.3g} % .. {finite.max():.3g} % (the paper, Table III: "
                f"{PAPER_EXCESS_PCT:+.1f} %)."
            )
    return "\n".join(lines) + "\n"


def check_abscissa(rows: list[dict], spec: dict) -> None:
    """Refuse an abscissa column with non-numeric values (nothing to plot or fit against)."""
    x = _column([r for r in rows if r.get("status") == "ok"], spec["x"])
    if not all(math.isfinite(v) for v in x):
        raise InputError(f"sweep report: column {spec['x']} has non-numeric values")


#: The quantity a y axis shows, by the unit its curves share.
_QUANTITY_OF_UNIT = {
    "J": "energy",
    "W": "power",
    "Nm": "torque",
    "Nm/rad": "stiffness",
    "s": "time",
}


def axis_label(keys: list[str]) -> str:
    """The y axis of a sweep's curves: the one curve's label, or the quantity their
    common unit measures ('energy [J]')."""
    if len(keys) == 1:
        return label(keys[0])
    units = {unit(k) for k in keys}
    u = units.pop() if len(units) == 1 else None
    if u is None:
        return "value (units in the legend)"
    return f"{_QUANTITY_OF_UNIT.get(u, 'value')} [{u}]"


def _ratio_label(num: str, den: str) -> str:
    """The y axis of num / den - 1 [%]: 'antagonistic excess over serial [%]' when both
    are the same column of two designs."""
    (a, _, leaf_a), (b, _, leaf_b) = num.partition("."), den.partition(".")
    if leaf_a and leaf_a == leaf_b:
        return f"{a} excess over {b} [%]"
    return f"{name(num)} / {name(den)} − 1 [%]"


@styled
def plot(rows: list[dict], spec: dict, *, fig=None):
    """Curves y(x) (and the relative excess when a ratio is asked) into ``fig`` or a new
    figure; returns the figure."""
    ok = [r for r in rows if r.get("status") == "ok"]
    x = _column(ok, spec["x"])
    groups = unit_groups(list(spec["y"]))  # one axis per unit (J and W never share one)
    ratio = spec.get("ratio") if spec.get("ratio") and _same_unit(list(spec["ratio"])) else None
    n = len(groups) + (1 if ratio else 0)
    own = fig is None
    if own:
        size = (ONE_COLUMN, 1.4 + 1.9 * n + 0.14 * len(spec["y"]))
        fig, axes = new_figure(n, 1, figsize=size, sharex=True, squeeze=False)
    else:
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    colours = iter(f"C{i}" for i in range(len(spec["y"])))  # one colour per curve, all axes
    for ax, keys in zip(axes[:, 0], groups, strict=False):
        for key in keys:
            ax.plot(x, _column(ok, key), "o-", ms=3, color=next(colours), label=label(key))
        ax.set_ylabel(axis_label(keys))
        if spec.get("yscale", "linear") == "log":
            ax.set_yscale("log")
        else:
            ax.axhline(0, color="k", lw=0.5)
    text = title_text(spec.get("title") or f"Sweep of {name(spec['x'])}", fig.get_figwidth())
    if ratio:
        num, den = (_column(ok, k) for k in ratio)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = 100.0 * (num / den - 1.0)
        axes[-1, 0].plot(x, rel, "o-", ms=3, color="k", label=_ratio_label(*ratio))
        axes[-1, 0].axhline(
            PAPER_EXCESS_PCT,
            color="tab:red",
            ls="--",
            lw=0.8,
            label=f"paper (Table III): {PAPER_EXCESS_PCT:+.1f} %",
        )
        axes[-1, 0].set_ylabel(_ratio_label(*ratio))
    axes[-1, 0].set_xlabel(label(spec["x"]))
    fig.align_ylabels(axes[:, 0])
    if own:
        fig.suptitle(text)
        legend_below(fig, *axes[:, 0])
    else:
        ax.set_title(text)
        for a in axes[:, 0]:
            a.legend()
    return fig


def write_report(rows: list[dict], spec: dict, out: Path, *, figures: bool = True) -> str:
    """finding.md and (with ``figures``) sweep.png/.pdf into out; returns the finding text."""
    text = finding(rows, spec)
    check_abscissa(rows, spec)
    if figures:
        save_figure(plot(rows, spec), out, "sweep")
    write_file(Path(out) / "finding.md", f"# {spec.get('title', 'Sweep')}\n\n{text}")
    return text


def write_throughput(rows: list[dict], sweep: str, points: int, out: Path) -> str:
    """throughput.md and throughput.csv of `vsaopt sweep NAME --measure-throughput`;
    returns the Markdown table."""
    table = to_markdown(rows)
    write_file(
        Path(out) / "throughput.md",
        f"# Throughput of `vsaopt sweep {sweep}`\n\n"
        f"{points} points; measured on {os.cpu_count()} cores by "
        f"`vsaopt sweep {sweep} --measure-throughput`.\n\n" + table,
    )
    write_file(Path(out) / "throughput.csv", to_csv(rows))
    return table
