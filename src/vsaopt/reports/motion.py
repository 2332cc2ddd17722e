"""A user's motion (task ``motion``): its JSON document, tables, figures and summary.

No paper number, release marker or throw event appears here: the task has none (its
references are empty, vsaopt.tasks.motion). Per design the same keys as the throw's
baseline (energy_J, link_work_J, energy_positive_J, energy_net_J, spring_energy_change_J,
initial_torque_Nm, final_torque_Nm and, where fixed, stiffness_Nm_per_rad).
"""

from __future__ import annotations

from pathlib import Path

from vsaopt.reports import terminal
from vsaopt.reports.common import (
    ONE_COLUMN,
    new_figure,
    save_figure,
    styled,
    to_json,
    write_atomically,
)
from vsaopt.reports.figures import color_of
from vsaopt.reports.labels import label
from vsaopt.reports.tables import write_tables
from vsaopt.results import BaselineRun
from vsaopt.results.documents import motion_document  # noqa: F401 (re-exported)
from vsaopt.studies.baseline import BaselineResult

#: The per-design keys of the energy table, in order.
ENERGY_KEYS = (
    "energy_J",
    "link_work_J",
    "energy_positive_J",
    "spring_energy_change_J",
    "peak_power_W",
)


def energy_rows(result: BaselineResult, doc: dict) -> list[dict]:
    """One row per design: its energies along the motion (and the OCP's where solved)."""
    rows = []
    for design, d in doc["designs"].items():
        row = {"design": design} | {k: d.get(k) for k in ENERGY_KEYS}
        for k in ("ocp_energy_J", "ocp_status"):
            if k in d:
                row[k] = d[k]
        rows.append(row)
    return rows


def write_motion(run: BaselineRun, out_dir: Path, *, figures: bool = True) -> None:
    """Write energy tables (md/csv/tex), motion.json, the trajectory and the figures."""
    from vsaopt.physics.trajectory import write_csv

    result, doc = run.result, run.document

    def writer(tmp: Path) -> None:
        write_tables(tmp, "energy", energy_rows(result, doc))
        (tmp / "motion.json").write_text(to_json(doc))
        write_csv(result.trajectory, tmp / "trajectory.csv")
        if figures:
            write_motion_figures(result, tmp)

    write_atomically(out_dir, writer)


@styled
def motion_figure(result: BaselineResult):
    """The motion: joint angle and velocity over time, two panels."""
    traj = result.trajectory
    t = traj.grid(2001)
    th, om, _ = traj.sample(t)
    fig, axes = new_figure(2, 1, figsize=(ONE_COLUMN, 3.2), sharex=True)
    axes[0].plot(t, th, color="k")
    axes[0].set_ylabel(label("theta"))
    axes[1].plot(t, om, color="k")
    axes[1].set_ylabel(label("theta_d"))
    axes[1].set_xlabel(label("t"))
    fig.align_ylabels(axes)
    fig.suptitle("Imposed motion")
    return fig


@styled
def design_figure(result: BaselineResult, key: str, title: str):
    """One history column (``key``: work_in, power) of every design over time."""
    fig, ax = new_figure()
    for design, ev in result.evaluations.items():
        ax.plot(ev.history["t"], ev.history[key], color=color_of(design), label=design)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(label("t"))
    ax.set_ylabel(label(key))
    ax.set_title(title)
    ax.legend(loc="best")
    return fig


#: The designs' figures of a motion: (stem, history key, title).
DESIGN_FIGURES = (("input_work", "work_in", "Input work"), ("input_power", "power", "Input power"))


def write_motion_figures(result: BaselineResult, out: Path) -> list[str]:
    """The motion (angle, velocity) and each design's input work and power over time."""
    files = save_figure(motion_figure(result), out, "motion")
    for stem, key, title in DESIGN_FIGURES:
        files += save_figure(design_figure(result, key, title), out, stem)
    return files


def summary_text(run: BaselineRun) -> str:
    """The printed table of a motion run."""
    doc = run.document
    task = doc["task"]
    held = task.get("release_time_s") is None
    lines = [
        f"problem: {doc['problem']}   task: motion ({task['source']})",
        f"window {task['window_s'][0]:g} .. {task['window_s'][1]:g} s, inertia "
        f"{task['inertia_kg_m2']:.4g} kg m^2 ({'ball held' if held else 'ball released'})",
        "",
        terminal.table(energy_rows(run.result, doc), ["design", *ENERGY_KEYS, "ocp_status"]),
    ]
    return "\n".join(lines) + "\n"
