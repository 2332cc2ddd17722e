"""Figures of a baseline run, after the paper's Figs. 7, 8, 11, 12 and 13.

Each plot function draws into a given ``ax`` (or ``fig`` for several panels), or a new
figure, and returns the figure; ``write_baseline_figures`` saves them all (PNG and PDF).
matplotlib is imported only when a figure is drawn, and pyplot never.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from vsaopt.core import progress
from vsaopt.core.parallel import ordered_map
from vsaopt.physics.trajectory import inertia_at
from vsaopt.reports.common import (
    ONE_COLUMN,
    figure_files,
    legend_below,
    new_figure,
    preload_matplotlib,
    styled,
    write_figure_files,
)
from vsaopt.reports.labels import label
from vsaopt.reports.labels import title as title_text
from vsaopt.studies.baseline import BaselineResult

COLORS = {"antagonistic": "tab:red", "serial": "tab:blue", "rigid": "0.3", "sea": "tab:green"}
_MORE = ("tab:purple", "tab:brown", "tab:olive", "tab:cyan", "tab:pink")
#: Event labels above the axes: their size [pt], least distance between two [pt] (the
#: height of a rotated line of text) and their gap above the axes [pt].
EVENT_FONTSIZE = 6.5
EVENT_GAP_PT = 1.35 * EVENT_FONTSIZE
EVENT_PAD_PT = 7.0


def color_of(design: str) -> str:
    """A design's colour in every figure (a registered design without one gets a stable one)."""
    return COLORS.get(design) or _MORE[sum(map(ord, design)) % len(_MORE)]


def spread(xs, gap: float, lo: float, hi: float) -> np.ndarray:
    """Positions as near the sorted ``xs`` as the least distance ``gap`` allows, inside
    [lo, hi] when there is room: each run of too-close values is spaced ``gap`` apart,
    centred on where its values are."""
    clusters: list[list[float]] = []
    for x in map(float, xs):
        clusters.append([x])
        while len(clusters) > 1:
            a, b = clusters[-2], clusters[-1]
            if _start(a, gap) + len(a) * gap <= _start(b, gap):
                break
            clusters[-2:] = [a + b]
    out = np.array([_start(c, gap) + j * gap for c in clusters for j in range(len(c))])
    for i in range(len(out)):  # inside [lo, hi]: push right, then left
        out[i] = max(out[i], lo if i == 0 else out[i - 1] + gap)
    for i in reversed(range(len(out))):
        out[i] = min(out[i], hi if i == len(out) - 1 else out[i + 1] - gap)
    return out


def _start(cluster: list[float], gap: float) -> float:
    return float(np.mean([x - j * gap for j, x in enumerate(cluster)]))


class _EventLabels:
    """Where the event names go above an axes: over their times, spread apart at drawing
    time (when the axes' size is known) so that no two touch."""

    def __init__(self, ax, times):
        self.ax, self.times = ax, np.asarray(times, dtype=float)

    def _x(self, renderer) -> np.ndarray:
        xs = self.ax.get_xaxis_transform().transform(
            np.column_stack([self.times, np.ones_like(self.times)])
        )[:, 0]
        gap = renderer.points_to_pixels(EVENT_GAP_PT)
        order = np.argsort(xs, kind="stable")
        out = np.empty_like(xs)
        bb = self.ax.bbox
        out[order] = spread(xs[order], gap, bb.x0 + gap / 2, bb.x1 - gap / 2)
        return out

    def coords(self, i: int):
        """The text coordinates of label i (an Annotation's ``textcoords`` callable)."""
        from matplotlib.transforms import Affine2D

        def place(renderer):
            x = self._x(renderer)[i]
            return Affine2D().translate(
                x, self.ax.bbox.y1 + renderer.points_to_pixels(EVENT_PAD_PT)
            )

        return place


def events(ax, result: BaselineResult, *, labels: bool = True) -> None:
    """The throw's events (vsaopt.tasks.throw) as dotted lines; with ``labels`` their names
    above the axes, spread apart and joined to their lines."""
    ev = result.identification.events
    for t in ev.values():
        ax.axvline(t, color="0.7", lw=0.6, ls=":")
    if not labels:
        return
    place = _EventLabels(ax, list(ev.values()))
    for i, (name, t) in enumerate(ev.items()):
        ax.annotate(
            name.replace("_", " "),
            xy=(t, 1.0),
            xycoords=ax.get_xaxis_transform(),
            xytext=(0.0, 0.0),
            textcoords=place.coords(i),
            rotation=90,
            ha="center",
            va="bottom",
            fontsize=EVENT_FONTSIZE,
            color="0.35",
            arrowprops={
                "arrowstyle": "-",
                "color": "0.6",
                "lw": 0.5,
                "shrinkA": 0.5,
                "shrinkB": 0.0,
                "relpos": (0.5, 0.0),
                # from the label's foot, not clipped to a box around it (no path clipping)
                "patchA": None,
            },
        )


def _ax(ax, figsize=(ONE_COLUMN, 2.6)):
    """(figure, axes, own): a new figure when ``ax`` is None (own True)."""
    if ax is None:
        fig, ax = new_figure(figsize=figsize)
        return fig, ax, True
    return ax.figure, ax, False


def _title(fig, ax, own: bool, text: str, names=()) -> None:
    """The title above the event labels ``names``: the figure's when the figure is ours,
    else the axes' raised over the longest label (a character about 0.6 em long)."""
    if own:
        fig.suptitle(title_text(text, fig.get_figwidth()))
        return
    longest = 0.6 * EVENT_FONTSIZE * max(map(len, names), default=0)
    pad = EVENT_PAD_PT + longest + 4.0 if names else None
    ax.set_title(title_text(text, fig.get_figwidth()), pad=pad)


@styled
def fig7_trajectory(result: BaselineResult, *, fig=None):
    """Elbow angle, velocity and acceleration over the throw (Fig. 7), three panels."""
    traj = result.trajectory
    t = traj.grid(2001)
    th, om, al = traj.sample(t)
    if fig is None:
        fig, axes = new_figure(3, 1, figsize=(ONE_COLUMN, 5.0), sharex=True)
    else:
        axes = fig.subplots(3, 1, sharex=True)
    for i, (ax, y, lab) in enumerate(
        zip(
            axes,
            (np.degrees(th), om, al),
            (label("theta", "deg"), label("theta_d"), label("theta_dd")),
            strict=True,
        )
    ):
        ax.plot(t, y, "k")
        ax.set_ylabel(lab)
        events(ax, result, labels=i == 0)
    axes[-1].set_xlabel(label("t"))
    fig.align_ylabels(axes)
    fig.suptitle(title_text(f"Elbow motion ({traj.source.replace('-', ' ')})", fig.get_figwidth()))
    return fig


@styled
def fig8_torque_angle(result: BaselineResult, *, ax=None):
    """Torque J theta_dd (eq. 12) against the angle, with the identified phases (Fig. 8)."""
    fig, ax, own = _ax(ax, (ONE_COLUMN, 3.0))
    traj, body = result.trajectory, result.spec.model.body
    t = traj.grid(4001)
    th, _, al = traj.sample(t)
    torque = inertia_at(t, "left", traj.release_time, body.j_before, body.j_after) * al
    ax.plot(th, torque, color="0.75", lw=1, label="whole throw")
    for ph, c in zip(
        result.identification.phases, ("tab:green", "tab:orange", "tab:purple"), strict=True
    ):
        m = (t >= ph.t_start) & (t <= ph.t_end)
        ax.plot(
            th[m],
            torque[m],
            color=c,
            lw=2.0,
            label=f"phase {ph.phase}: |slope| {ph.stiffness:.1f} Nm/rad",
        )
        p = np.polyfit(th[m], torque[m], 1)
        ax.plot(th[m], np.polyval(p, th[m]), "k--", lw=0.7)
    ax.set_xlabel(label("theta"))
    ax.set_ylabel(label("torque"))
    ax.set_title(title_text("Torque against angle, eq. (12)", fig.get_figwidth()))
    if own:
        legend_below(fig, ax, ncol=2)
    else:
        ax.legend()
    return fig


@styled
def design_plot(result: BaselineResult, key: str, ylabel: str, title: str, *, ax=None):
    """One history column of both designs over time (Figs. 11-13: work_in, power, stored)."""
    fig, ax, own = _ax(ax, (ONE_COLUMN, 2.9))
    for design, ev in result.evaluations.items():
        h = ev.history
        ax.plot(h["t"], h[key], color=color_of(design), label=design)
    events(ax, result)
    ax.set_xlabel(label("t"))
    ax.set_ylabel(ylabel)
    _title(fig, ax, own, title, list(result.identification.events))
    ax.axhline(0, color="k", lw=0.5)
    if own:
        legend_below(fig, ax, ncol=len(result.evaluations))
    else:
        ax.legend(loc="best")
    return fig


@styled
def spring_range(result: BaselineResult, *, ax=None):
    """Both designs' spring compressions against the valid range 0 .. max_compression."""
    fig, ax, own = _ax(ax, (ONE_COLUMN, 3.0))
    ev_a, ev_s = result.evaluations.get("antagonistic"), result.evaluations.get("serial")
    law = result.spec.model.law
    if ev_a is not None:
        h = ev_a.history
        ax.plot(h["t"], h["x1"] * 1e3, color="tab:red", label="antagonistic: spring 1, x1")
        ax.plot(h["t"], h["x2"] * 1e3, color="tab:orange", label="antagonistic: spring 2, x2")
    if ev_s is not None:
        h = ev_s.history
        ax.plot(h["t"], h["x_tune"] * 1e3, color="tab:blue", label="serial: preload spring, x")
    ax.axhspan(
        0,
        law.max_compression * 1e3,
        color="tab:green",
        alpha=0.1,
        lw=0,
        label="valid range 0 .. x_max",
    )
    x0 = law.zero_force_compression
    if np.isfinite(x0):
        ax.axhline(x0 * 1e3, color="k", ls="--", lw=0.7, label=f"F = 0 at {x0 * 1e3:.1f} mm")
    ax.set_xlabel(label("t"))
    ax.set_ylabel(label("compression", "mm"))
    ax.set_title(title_text("Spring compressions over the throw", fig.get_figwidth()))
    if own:
        legend_below(fig, ax, ncol=2)
    else:
        ax.legend()
    return fig


#: Figs. 11-13: (stem, history key, y label, title).
DESIGN_PLOTS = (
    ("fig11_work", "work_in", label("work_in"), "Input work"),
    ("fig12_power", "power", label("power"), "Input power (preload jumps not shown)"),
    ("fig13_stored", "stored", label("stored"), "Stored energy"),
)


def baseline_figure_jobs(result: BaselineResult) -> tuple[int, Callable[[int], list]]:
    """The baseline figures as jobs: (n, job), job(i) the i-th figure's PNG and PDF as
    [(file name, bytes)]. They draw from the evaluations, the trajectory and the profile
    only (not the reading map)."""
    jobs = [
        (fig7_trajectory, (), "fig7_trajectory"),
        (fig8_torque_angle, (), "fig8_torque_angle"),
    ]
    jobs += [(design_plot, args, stem) for stem, *args in DESIGN_PLOTS]
    if any(d in result.evaluations for d in ("antagonistic", "serial")):
        jobs.append((spring_range, (), "spring_compressions"))

    def render(i: int) -> list[tuple[str, bytes]]:
        draw, args, stem = jobs[i]
        return figure_files(draw(result, *args), stem)

    return len(jobs), render


def render_baseline_figures(
    result: BaselineResult, *, workers: int | None = None
) -> list[tuple[str, bytes]]:
    """All baseline figures (PNG and PDF) as [(file name, bytes)], nothing written. Each
    figure is drawn and saved on its own, on ``workers`` processes (default: the run's,
    ``vsaopt solve --workers``; vsaopt.core.parallel): the same bytes for any number."""
    n_jobs, render = baseline_figure_jobs(result)
    n = progress.WORKERS.get() if workers is None else workers
    preload_matplotlib()  # once here, not once per process
    return [f for files in ordered_map(render, n_jobs, n) for f in files]


def write_baseline_figures(
    result: BaselineResult,
    out: Path,
    *,
    workers: int | None = None,
    rendered: list[tuple[str, bytes]] | None = None,
) -> list[str]:
    """All baseline figures into the directory out (render_baseline_figures, or the files
    ``rendered`` ahead of the write: vsaopt.run.baseline_run); returns the file names."""
    files = rendered if rendered is not None else render_baseline_figures(result, workers=workers)
    return write_figure_files(files, out)
