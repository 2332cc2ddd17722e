"""Figures analogous to the paper's Figs. 7, 8, 11, 12 and 13 (PNG and PDF)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsaopt.baseline import BaselineResult  # noqa: E402
from vsaopt.trajectory import inertia_at  # noqa: E402

COLORS = {"antagonistic": "tab:red", "serial": "tab:blue"}


def save(fig, out: Path, stem: str) -> None:
    """Save a figure as PNG and PDF with fixed metadata (deterministic files)."""
    fig.tight_layout()
    fig.savefig(out / f"{stem}.png", dpi=120, metadata={"Software": None})
    fig.savefig(
        out / f"{stem}.pdf", metadata={"Creator": None, "Producer": None, "CreationDate": None}
    )
    plt.close(fig)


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


def fig7_trajectory(result: BaselineResult, out: Path) -> None:
    traj = result.trajectory
    t = traj.grid(2001)
    th, om, al = traj.sample(t)
    fig, axes = plt.subplots(3, 1, figsize=(6, 6), sharex=True)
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
    save(fig, out, "fig7_trajectory")


def fig8_torque_angle(result: BaselineResult, out: Path) -> None:
    traj, body = result.trajectory, result.spec.model.body
    t = traj.grid(4001)
    th, _, al = traj.sample(t)
    torque = inertia_at(t, "left", traj.release_time, body.j_before, body.j_after) * al
    fig, ax = plt.subplots(figsize=(6, 4.5))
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
    save(fig, out, "fig8_torque_angle")


def _design_plot(
    result: BaselineResult, out: Path, key: str, ylabel: str, title: str, stem: str
) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    for design, ev in result.evaluations.items():
        h = ev.history
        ax.plot(h["t"], h[key], color=COLORS[design], label=design)
    _events(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.axhline(0, color="k", lw=0.5)
    ax.legend()
    save(fig, out, stem)


def fig_spring_range(result: BaselineResult, out: Path) -> None:
    ev_a, ev_s = result.evaluations["antagonistic"], result.evaluations["serial"]
    law = result.spec.model.law
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ev_a.history["t"], ev_a.history["x1"] * 1e3, color="tab:red", label="antag. spring 1")
    ax.plot(
        ev_a.history["t"], ev_a.history["x2"] * 1e3, color="tab:orange", label="antag. spring 2"
    )
    ax.plot(
        ev_s.history["t"], ev_s.history["x_tune"] * 1e3, color="tab:blue", label="serial preload"
    )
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
    save(fig, out, "spring_compressions")


def baseline_figures(result: BaselineResult, out: Path) -> None:
    """All baseline figures into the directory out."""
    fig7_trajectory(result, out)
    fig8_torque_angle(result, out)
    _design_plot(
        result, out, "work_in", "input work [J]", "Fig. 11 analogue: input work", "fig11_work"
    )
    _design_plot(
        result,
        out,
        "power",
        "input power [W] (jumps not shown)",
        "Fig. 12 analogue: power",
        "fig12_power",
    )
    _design_plot(
        result, out, "stored", "W_in - W_out [J]", "Fig. 13 analogue: stored energy", "fig13_stored"
    )
    fig_spring_range(result, out)
