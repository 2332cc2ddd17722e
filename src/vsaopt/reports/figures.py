"""Figures of a baseline run, analogous to the paper's Figs. 7, 8, 11, 12 and 13.

Each plot function draws into a given ``ax`` (or ``fig`` for several panels), or a new
figure, and returns the figure; ``write_baseline_figures`` saves them all (PNG and PDF).
matplotlib is imported only when a figure is drawn, and pyplot never.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vsaopt.physics.trajectory import inertia_at
from vsaopt.reports.common import new_figure, save_figure
from vsaopt.studies.baseline import BaselineResult

COLORS = {"antagonistic": "tab:red", "serial": "tab:blue", "rigid": "0.3", "sea": "tab:green"}
_MORE = ("tab:purple", "tab:brown", "tab:olive", "tab:cyan", "tab:pink")


def color_of(design: str) -> str:
    """A design's colour in every figure (a registered design without one gets a stable one)."""
    return COLORS.get(design) or _MORE[sum(map(ord, design)) % len(_MORE)]


def _events(ax, result: BaselineResult) -> None:
    for name, t in result.identification.events.items():
        ax.axvline(t, color="0.7", lw=0.8, ls=":")
        ax.text(
            t,
            1.0,
            name.replace("_", " "),
            rotation=90,
            va="top",
            ha="right",
            fontsize=6,
            color="0.4",
            transform=ax.get_xaxis_transform(),
        )


def _ax(ax, figsize=(6, 4)):
    if ax is None:
        fig, ax = new_figure(figsize=figsize)
        return fig, ax
    return ax.figure, ax


def fig7_trajectory(result: BaselineResult, *, fig=None):
    """Elbow angle, velocity and acceleration over the throw (Fig. 7), three panels."""
    traj = result.trajectory
    t = traj.grid(2001)
    th, om, al = traj.sample(t)
    if fig is None:
        fig, axes = new_figure(3, 1, figsize=(6, 6), sharex=True)
    else:
        axes = fig.subplots(3, 1, sharex=True)
    for ax, y, lab in zip(
        axes,
        (np.degrees(th), om, al),
        ("elbow angle [deg]", "velocity [rad/s]", "acceleration [rad/s²]"),
        strict=True,
    ):
        ax.plot(t, y, "k")
        ax.set_ylabel(lab)
        _events(ax, result)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"Fig. 7 analogue: elbow motion ({traj.source})")
    return fig


def fig8_torque_angle(result: BaselineResult, *, ax=None):
    """Torque J theta_dd (eq. 12) against the angle, with the identified phases (Fig. 8)."""
    fig, ax = _ax(ax, (6, 4.5))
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
            lw=2.5,
            label=f"phase {ph.phase}: |slope| {ph.stiffness:.1f} Nm/rad",
        )
        p = np.polyfit(th[m], torque[m], 1)
        ax.plot(th[m], np.polyval(p, th[m]), "k--", lw=0.8)
    ax.set_xlabel("elbow angle [rad]")
    ax.set_ylabel("torque J·θ̈ [Nm] (eq. 12)")
    ax.set_title("Fig. 8 analogue: torque vs angle")
    ax.legend(fontsize=8)
    return fig


def design_plot(result: BaselineResult, key: str, ylabel: str, title: str, *, ax=None):
    """One history column of both designs over time (Figs. 11-13: work_in, power, stored)."""
    fig, ax = _ax(ax)
    for design, ev in result.evaluations.items():
        h = ev.history
        ax.plot(h["t"], h[key], color=color_of(design), label=design)
    _events(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.axhline(0, color="k", lw=0.5)
    ax.legend()
    return fig


def spring_range(result: BaselineResult, *, ax=None):
    """Both designs' spring compressions against the valid range 0 .. max_compression."""
    fig, ax = _ax(ax)
    ev_a, ev_s = result.evaluations.get("antagonistic"), result.evaluations.get("serial")
    law = result.spec.model.law
    if ev_a is not None:
        h = ev_a.history
        ax.plot(h["t"], h["x1"] * 1e3, color="tab:red", label="antag. spring 1")
        ax.plot(h["t"], h["x2"] * 1e3, color="tab:orange", label="antag. spring 2")
    if ev_s is not None:
        h = ev_s.history
        ax.plot(h["t"], h["x_tune"] * 1e3, color="tab:blue", label="serial preload")
    ax.axhspan(
        0, law.max_compression * 1e3, color="tab:green", alpha=0.1, label="0..max compression"
    )
    x0 = law.zero_force_compression
    if np.isfinite(x0):
        ax.axhline(x0 * 1e3, color="k", ls="--", lw=0.8, label=f"F = 0 at {x0 * 1e3:.1f} mm")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("compression [mm]")
    ax.set_title("Spring compressions over the throw")
    ax.legend(fontsize=7)
    return fig


#: Figs. 11-13: (stem, history key, y label, title).
DESIGN_PLOTS = (
    ("fig11_work", "work_in", "input work [J]", "Fig. 11 analogue: input work"),
    ("fig12_power", "power", "input power [W] (jumps not shown)", "Fig. 12 analogue: power"),
    ("fig13_stored", "stored", "W_in - W_out [J]", "Fig. 13 analogue: stored energy"),
)


def write_baseline_figures(result: BaselineResult, out: Path) -> list[str]:
    """All baseline figures into the directory out (PNG and PDF); returns the file names."""
    files = save_figure(fig7_trajectory(result), out, "fig7_trajectory")
    files += save_figure(fig8_torque_angle(result), out, "fig8_torque_angle")
    for stem, key, ylabel, title in DESIGN_PLOTS:
        files += save_figure(design_plot(result, key, ylabel, title), out, stem)
    if any(d in result.evaluations for d in ("antagonistic", "serial")):
        files += save_figure(spring_range(result), out, "spring_compressions")
    return files
