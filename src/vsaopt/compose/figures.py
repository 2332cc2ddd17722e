"""Figures by quantity: any history columns against any other, each design a curve.

A problem file may carry ``[[figure]]`` tables, each drawn from the designs' histories
(vsaopt.compose.evaluate.histories) into every case's directory::

    [[figure]]
    name = "fig12_power"                  # the file's stem: fig12_power.png / .pdf
    y = ["total_drive_power_W"]           # history columns, or patterns ("*_compression_m")
    x = "t_s"                             # default: time
    designs = ["antagonistic", "serial"]  # default: every design the case solves
    title = "Input power (Fig. 12)"
    cases = ["exact"]                     # a study of [[case]]s: only these cases' (default all)

The curves are grouped by unit, one axis each (vsaopt.reports.labels: a power and an energy
never share a scale). A column or pattern that no design's histories hold is refused in one
line, before anything is written. The paper's Figs. 7, 8, 11, 12 and 13 are such tables
(problems/paper-baseline-exact.toml): nothing here knows the paper.
"""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path

from vsaopt.core.errors import InputError
from vsaopt.core.text import known_keys

KEYS = ("name", "x", "y", "designs", "title", "cases")
FIGURES_MAX = 12
_COLUMN = re.compile(r"[A-Za-z0-9_*]{1,64}")
_STEM = re.compile(r"[A-Za-z0-9_.-]{1,64}")


def check(items, designs, where: str) -> tuple[dict, ...]:
    """The validated [[figure]] tables (module docstring); one line naming the bad entry."""
    if items is None:
        return ()
    if not isinstance(items, list) or not 1 <= len(items) <= FIGURES_MAX:
        raise InputError(f"{where}: [[figure]] must be a list of 1 to {FIGURES_MAX} tables")
    out, names = [], set()
    for i, f in enumerate(items):
        at = f"{where}: figure {i + 1}"
        known_keys(f, KEYS, "figure", at)
        name = f.get("name")
        if not isinstance(name, str) or not _STEM.fullmatch(name) or name in names:
            raise InputError(f"{at}: name must be a distinct file stem (letters, digits, _ . -)")
        names.add(name)
        y = f.get("y")
        if not (isinstance(y, list) and 1 <= len(y) <= 12 and all(_is_column(v) for v in y)):
            raise InputError(f"{at}: y must be a list of 1 to 12 history columns or patterns")
        x = f.get("x", "t_s")
        if not _is_column(x) or "*" in x:
            raise InputError(f"{at}: x must be one history column (e.g. t_s, theta_rad)")
        chosen = f.get("designs")  # None: every design the case solves
        scoped = f.get("cases") is not None  # its designs are checked against those cases'
        if chosen is not None and not (
            isinstance(chosen, list) and chosen and all(isinstance(d, str) for d in chosen)
        ):
            raise InputError(f"{at}: designs must be a list of designs solved ({designs})")
        if chosen is not None and not scoped and any(d not in designs for d in chosen):
            raise InputError(f"{at}: designs must be a list of designs solved ({designs})")
        title = f.get("title", "")
        if not isinstance(title, str) or len(title) > 200 or "\n" in title:
            raise InputError(f"{at}: title must be a one-line text (<= 200 characters)")
        cases = f.get("cases")
        if cases is not None and not (
            isinstance(cases, list) and cases and all(isinstance(c, str) for c in cases)
        ):
            raise InputError(f"{at}: cases must be a list of the file's case names")
        drawn = None if chosen is None else list(chosen)
        spec = {"name": name, "x": x, "y": list(y), "designs": drawn, "title": title}
        out.append(spec | ({"cases": list(cases)} if cases is not None else {}))
    return tuple(out)


def _is_column(v) -> bool:
    return isinstance(v, str) and bool(_COLUMN.fullmatch(v))


def columns(spec: dict, histories: dict) -> dict[str, list[str]]:
    """Per design of the figure, the columns its y entries match (in the entries' order); an
    entry or an x that no drawn design's histories hold is refused."""
    out: dict[str, list[str]] = {}
    for d in spec["designs"] or list(histories):
        h = histories.get(d)
        if h is None:
            continue
        cols = [c for pat in spec["y"] for c in h if fnmatch.fnmatchcase(c, pat)]
        out[d] = list(dict.fromkeys(cols))
    for pat in spec["y"]:
        if not any(fnmatch.fnmatchcase(c, pat) for d in out for c in histories[d]):
            held = sorted({c for d in out for c in histories[d]})
            raise InputError(
                f"figure {spec['name']}: y {pat!r} is no history column of "
                f"{', '.join(out) or 'the designs drawn'} (they hold {', '.join(held)})"
            )
    if out and not all(spec["x"] in histories[d] for d in out):
        raise InputError(f"figure {spec['name']}: x {spec['x']!r} is not a history column")
    return out


def draw(spec: dict, histories: dict, out: Path, events: dict | None = None) -> list[str]:
    """One figure (module docstring) into out; its files' names. Against time, the task's
    ``events`` (e.g. the throw's push start, torque peak, torque zero, release) are marked."""
    from vsaopt.reports.common import ONE_COLUMN, legend_below, new_figure, save_figure
    from vsaopt.reports.labels import label, unit
    from vsaopt.reports.labels import title as title_text
    from vsaopt.reports.sweep import axis_label

    per_design = columns(spec, histories)
    if not per_design:
        return []
    keys = list(dict.fromkeys(c for cols in per_design.values() for c in cols))
    groups: dict = {}
    for c in keys:
        groups.setdefault(unit(c), []).append(c)
    n = len(groups)
    marked = spec["x"] == "t_s" and bool(events)  # the events' names need room on top
    height = 1.2 + 1.9 * n + (0.8 if marked else 0.0)
    fig, axes = new_figure(n, 1, figsize=(ONE_COLUMN, height), sharex=True, squeeze=False)
    colours = {d: f"C{i}" for i, d in enumerate(per_design)}
    styles = ("-", "--", ":", "-.")
    for ax, cols in zip(axes[:, 0], groups.values(), strict=True):
        for d, mine in per_design.items():
            h = histories[d]
            for j, c in enumerate(x for x in cols if x in mine):
                ax.plot(
                    h[spec["x"]],
                    h[c],
                    styles[j % len(styles)],
                    color=colours[d],
                    lw=1.0,
                    label=d if len(keys) == 1 else f"{d}: {label(c)}",  # one column: its axis
                )
        ax.set_ylabel(axis_label(cols))
    if marked:
        marks = sorted(events.items(), key=lambda e: e[1])
        for ax in axes[:, 0]:
            for _, t in marks:
                ax.axvline(t, color="0.6", ls=":", lw=0.7)
        top = axes[0, 0].secondary_xaxis("top")
        top.set_xticks([t for _, t in marks], [n.replace("_", " ") for n, _ in marks])
        top.tick_params(labelsize=6, labelrotation=90)
    axes[-1, 0].set_xlabel(label(spec["x"]))
    fig.suptitle(title_text(spec["title"] or spec["name"], fig.get_figwidth(), fontsize=11.0))
    legend_below(fig, *axes[:, 0])
    return save_figure(fig, out, spec["name"])


def check_cases(study, where: str) -> None:
    """A figure's ``cases`` must name cases of the study (vsaopt.compose.cases), each of which
    solves the figure's designs."""
    groups = {c.group: c.problem.designs for c in study}
    names = [g for g in groups if g]
    for spec in study[0].problem.figures:
        for c in spec.get("cases", ()):
            if c not in names:
                raise InputError(
                    f"{where}: figure {spec['name']}: cases: {c!r} is not a case of the file "
                    f"({', '.join(names) or 'it has none'})"
                )
            missing = [d for d in spec["designs"] or () if d not in groups[c]]
            if missing:
                raise InputError(
                    f"{where}: figure {spec['name']}: designs: {missing[0]!r} is not solved in "
                    f"case {c} ({', '.join(groups[c])})"
                )


def for_case(figures: tuple[dict, ...], case: str) -> tuple[dict, ...]:
    """The figures drawn for a case (its own name, without the sweep's part)."""
    return tuple(f for f in figures if "cases" not in f or case in f["cases"])
