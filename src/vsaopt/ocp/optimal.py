"""The optimal stiffness (issue 3, item 4): runner and writer for results/optimal-stiffness.

For each design x objective, with the elbow trajectory imposed:

1. the baseline OCP: stiffness fixed to the given (Table I) profile, solved by Ipopt;
2. the optimal OCP: stiffness a free state k in [k_min, k_max] with rate control
   |k'| <= rate_max (builders.StiffnessSpec), initial guess the baseline profile;
3. the independent re-evaluation of the optimum: vsaopt.evaluate on a grid
   ``reevaluate_factor`` times finer, with the collocation's own k(t) (cubic Hermite
   through the nodes with the rate control as slopes; piecewise linear for trapezoidal),
   and the motor losses and inertia by finite differences (vsaopt.motor_work).

Under ``net`` the energy of these lossless models depends only on the end states (the
springs' energy at t_start and t_end, the link's kinetic energy and the ball's): the
optimal stiffness is degenerate, any path between the best end values is optimal, and
the NLP can only gain by exploiting discretisation error (which the re-evaluation shows).
The runner therefore minimises ``net`` in its exact end-state form (builders.OcpSpec.
net_form); the rate penalty then picks the smoothest path. The serial 'input' form is
conservative only with the tuning drive's reaction -T^2/2 d(1/k) (builders, as in
vsaopt.evaluate): eq. (13) alone omits it, and the NLP then extracts energy from nowhere
by stiffening under load (about -200 J under ``net`` on the calibrated throw).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from vsaopt.evaluate import Model, evaluate
from vsaopt.motor_work import motor_totals
from vsaopt.ocp.builders import OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.losses import ActuatorLosses
from vsaopt.ocp.solve import OcpResult, solve
from vsaopt.stiffness import StiffnessProfile
from vsaopt.tables import is_timing, strip_timings, write_timings
from vsaopt.trajectory import Trajectory


@dataclass(frozen=True)
class OptimalResult:
    """Baseline vs optimal stiffness for one design x objective."""

    design: str
    objective: str
    serial_drive: str
    transcription: str
    n: int
    baseline_energy_J: float
    baseline_closed_form_J: float
    optimal_energy_J: float
    saving_pct: float
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    build_time_s: float
    reevaluated_energy_J: float | None
    reevaluation_rel_diff: float | None
    balance: dict
    baseline: OcpResult = field(repr=False)
    optimal: OcpResult = field(repr=False)

    def row(self) -> dict:
        """The JSON/CSV record (scalars and the energy balance)."""
        return {
            "design": self.design,
            "objective": self.objective,
            "serial_drive": self.serial_drive if self.design == "serial" else None,
            "transcription": self.transcription,
            "n_intervals": self.n,
            "net_form": self.optimal.meta.get("net_form") if self.objective == "net" else None,
            "baseline_energy_J": self.baseline_energy_J,
            "baseline_closed_form_J": self.baseline_closed_form_J,
            "optimal_energy_J": self.optimal_energy_J,
            "saving_pct": self.saving_pct,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "reevaluated_energy_J": self.reevaluated_energy_J,
            "reevaluation_rel_diff": self.reevaluation_rel_diff,
            "baseline_status": self.baseline.status,
            "baseline_iterations": self.baseline.iterations,
            "k_start_Nm_per_rad": float(self.optimal.histories["k"][0]),
            "k_end_Nm_per_rad": float(self.optimal.histories["k"][-1]),
            "k_min_used_Nm_per_rad": float(np.min(self.optimal.histories["k"])),
            "k_max_used_Nm_per_rad": float(np.max(self.optimal.histories["k"])),
            "energy_balance": self.balance,
        }


def linear_profile(res: OcpResult) -> StiffnessProfile:
    """Piecewise-linear StiffnessProfile through the OCP's k at its (unique) points."""
    t, k = res.histories["t"], res.histories["k"]
    keep = np.concatenate([np.diff(t) > 0, [True]])
    return StiffnessProfile(tuple(t[keep]), tuple(k[keep]), kind="piecewise_linear")


def hermite_profile(res: OcpResult) -> StiffnessProfile:
    """The Hermite-Simpson solution's own k(t): cubic Hermite through k at the nodes with
    the rate control u as slopes (k' = u, u linear per interval: exact), C1 inside each
    mesh segment. Needs a free-stiffness Hermite-Simpson result."""
    t, k, u = res.histories["t"], res.histories["k"], res.histories["k_rate_control"]
    cuts = np.nonzero(np.diff(t) == 0)[0] + 1
    times, values, slopes = [], [], []
    iu = 0
    for ts, ks in zip(np.split(t, cuts), np.split(k, cuts), strict=True):
        nodes, kn = ts[0::2], ks[0::2]
        us = u[iu : iu + nodes.size]
        iu += nodes.size
        first = 0 if not times else 1
        times += list(nodes[first:])
        values += list(kn[first:])
        slopes += [x for pair in zip(us[:-1], us[1:], strict=True) for x in pair]
    return StiffnessProfile(tuple(times), tuple(values), kind="cubic_hermite", slopes=tuple(slopes))


def reevaluation_profile(res: OcpResult) -> StiffnessProfile:
    """The profile an optimum is re-evaluated with: the collocation's own interpolant
    (cubic Hermite for Hermite-Simpson, linear for trapezoidal)."""
    return hermite_profile(res) if res.transcription == "hermite-simpson" else linear_profile(res)


def closed_form_energy(
    design: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    objective: str,
    losses: ActuatorLosses | None,
    *,
    n: int,
) -> float:
    """Energy [J] of a stiffness profile under an objective by the closed form (vsaopt.
    evaluate), motor losses and inertia by finite differences (vsaopt.motor_work)."""
    ev = evaluate(design, traj, profile, model, n=n)
    return float(motor_totals(ev, losses)[f"energy_{objective}_J"])


def reevaluate(
    design: str,
    traj: Trajectory,
    res: OcpResult,
    model: Model,
    *,
    factor: int = 8,
    losses: ActuatorLosses | None = None,
) -> float:
    """Closed-form energy of the OCP's stiffness, under its objective, on a grid
    ``factor`` times finer than the mesh (not the collocation equations)."""
    return closed_form_energy(
        design,
        traj,
        reevaluation_profile(res),
        model,
        res.objective,
        losses,
        n=factor * res.n + 1,
    )


def run_one(
    design: str,
    objective: str,
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    n: int = 200,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    losses: ActuatorLosses | None = None,
    ipopt_options: dict | None = None,
    jit: bool = False,
    reevaluate_factor: int = 8,
    warm_start: OcpResult | None = None,
    end_state_net: bool = True,
    drives: str = "eliminated",
) -> OptimalResult:
    """Baseline OCP, optimal OCP and re-evaluation for one design x objective.

    The baseline OCP keeps the drive positions as NLP variables with eqs. (6)-(7) (or
    (15), (10)) as constraints; the optimal OCP by default eliminates them with the
    closed-form eqs. (8)-(9) / (19) (``drives='eliminated'``), which halves its size.
    """
    st = stiffness or StiffnessSpec(mode="free")
    st = replace(st, mode="free")
    # with motor inertia the drive positions' second derivatives enter the objective: the
    # baseline then eliminates them too (nothing is left free; Ipopt only confirms), as the
    # constraint form's Ipopt tolerance is hard to reach with hundreds of impulse slacks
    inertia = losses is not None and losses.has_inertia
    base_drives = "eliminated" if inertia else "constraints"
    base_spec = OcpSpec(design, objective, transcription, n, losses=losses, drives=base_drives)
    base = solve(
        build_problem(base_spec, traj, model, profile=profile), ipopt_options=ipopt_options, jit=jit
    )
    net_form = "end-state" if (objective == "net" and end_state_net) else "quadrature"
    spec = replace(base_spec, stiffness=st, net_form=net_form, drives=drives)
    opt = solve(
        build_problem(spec, traj, model, profile=profile),
        ipopt_options=ipopt_options,
        jit=jit,
        warm_start=warm_start,
    )
    closed_j = closed_form_energy(
        design,
        traj,
        profile,
        model,
        objective,
        losses,
        n=max(16001 if inertia else 4001, reevaluate_factor * n + 1),
    )
    # the finite differences of the impulses converge like 1/n (measured: 240.5, 241.0,
    # 241.1, 241.2 J at 1601 ... 64001 points, antagonistic with 10 kg drives): with inertia
    # the re-evaluation grid has at least 16001 points
    factor = max(reevaluate_factor, -(-16000 // opt.n)) if inertia else reevaluate_factor
    re_j = reevaluate(design, traj, opt, model, factor=factor, losses=losses)
    rel = (re_j - opt.energy_J) / max(abs(re_j), 1e-12)
    saving = 100.0 * (base.energy_J - opt.energy_J) / abs(base.energy_J)
    return OptimalResult(
        design,
        objective,
        model.serial_drive,
        transcription,
        opt.n,
        base.energy_J,
        closed_j,
        opt.energy_J,
        saving,
        opt.success and base.success,
        opt.status,
        opt.iterations,
        opt.solve_time_s,
        opt.build_time_s,
        re_j,
        rel,
        opt.totals["balance"],
        base,
        opt,
    )


def run_optimal_stiffness(
    traj: Trajectory,
    profile: StiffnessProfile,
    model: Model,
    *,
    designs=("antagonistic", "serial"),
    objectives=("net", "positive", "absolute"),
    n: int = 200,
    losses: ActuatorLosses | None = None,
    transcription: str = "hermite-simpson",
    stiffness: StiffnessSpec | None = None,
    ipopt_options: dict | None = None,
    jit: bool = False,
    reevaluate_factor: int = 8,
) -> list[OptimalResult]:
    """One OptimalResult per design x objective (the loop of run_one)."""
    return [
        run_one(
            d,
            o,
            traj,
            profile,
            model,
            n=n,
            transcription=transcription,
            stiffness=stiffness,
            losses=losses,
            ipopt_options=ipopt_options,
            jit=jit,
            reevaluate_factor=reevaluate_factor,
        )
        for d in designs
        for o in objectives
    ]


def _fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def write_table(rows: list[dict], out_dir: Path, name: str = "table") -> None:
    """Markdown and CSV tables of the scalar columns."""
    cols = [
        "design",
        "serial_drive",
        "objective",
        "baseline_closed_form_J",
        "baseline_energy_J",
        "optimal_energy_J",
        "saving_pct",
        "reevaluated_energy_J",
        "reevaluation_rel_diff",
        "status",
        "iterations",
        "k_start_Nm_per_rad",
        "k_end_Nm_per_rad",
    ]
    with (out_dir / f"{name}.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([r.get(c) for c in cols])
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c)
            digits = 2 if c.endswith("_pct") else (5 if c == "reevaluation_rel_diff" else 3)
            cells.append(
                f"{v:.2e}" if c == "reevaluation_rel_diff" and v is not None else _fmt(v, digits)
            )
        lines.append("| " + " | ".join(cells) + " |")
    (out_dir / f"{name}.md").write_text("\n".join(lines) + "\n")


def _plot(
    results: list[OptimalResult],
    profile: StiffnessProfile,
    out_dir: Path,
    max_compression: float | None = None,
) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vsaopt.figures import save

    files = []
    groups = sorted({(r.design, r.serial_drive if r.design == "serial" else "") for r in results})
    for design, drive in groups:
        rs = [
            r
            for r in results
            if r.design == design and (r.serial_drive if design == "serial" else "") == drive
        ]
        fig, (ax1, axp, ax2) = plt.subplots(
            3, 1, figsize=(8, 9.5), sharex=True, gridspec_kw={"height_ratios": [3, 2.4, 3]}
        )
        tt = np.linspace(profile.times[0], profile.times[-1], 2001)
        ax1.plot(tt, profile.value(tt), "k--", lw=1.5, label="Table I (3 phases)")
        for s in profile.steps:
            for ax in (ax1, axp, ax2):
                ax.axvline(s, color="0.8", lw=0.8)
        for r in rs:
            h = r.optimal.histories
            ax1.plot(h["t"], h["k"], lw=1.2, label=f"optimal, {r.objective}")
            ax2.plot(h["power_t"], h["power_total"] / 1e3, lw=1.0, label=f"optimal, {r.objective}")
        _plot_preloads(axp, design, rs, max_compression)
        hb = rs[0].baseline.histories
        ax2.plot(hb["power_t"], hb["power_total"] / 1e3, "k--", lw=1.0, label="Table I")
        ax1.set_ylabel("k_tors [Nm/rad]")
        ax2.set_ylabel("total drive power [kW]")
        ax2.set_xlabel("t [s]")
        label = f"{design}, {drive} drive power" if drive else design
        ax1.set_title(f"{label}: optimal stiffness (trajectory imposed)")
        ax1.legend(fontsize=8)
        axp.legend(fontsize=7, ncol=2)
        ax2.legend(fontsize=8)
        stem = f"optimal_stiffness_{design}{'_input' if drive == 'input' else ''}"
        save(fig, out_dir, stem)  # PNG and PDF, deterministic metadata
        files.append(f"{stem}.png")
    return files


def _plot_preloads(ax, design: str, rs: list, x_max: float | None) -> None:
    """Spring compressions [mm] of the Table I baseline and of each optimum: x1, x2 of the
    antagonistic pair (their sum sets the co-contraction, eq. (8)) or the serial preload x
    (eq. (19)), against the spring's valid range 0 .. max_compression (Table II)."""
    keys = ("x1", "x2") if design == "antagonistic" else ("x_tune",)
    hb = rs[0].baseline.histories
    for j, key in enumerate(keys):
        style = ("k--", "k:")[j]
        ax.plot(hb["t"], 1e3 * hb[key], style, lw=1.0, label=f"Table I, {key}")
    for i, r in enumerate(rs):
        h = r.optimal.histories
        for j, key in enumerate(keys):
            ax.plot(
                h["t"],
                1e3 * h[key],
                ("-", "--")[j],
                color=f"C{i}",
                lw=1.0,
                label=f"optimal, {r.objective}, {key}",
            )
    if x_max:
        ax.axhspan(0.0, 1e3 * x_max, color="tab:green", alpha=0.08, lw=0)
    if design == "serial":  # the preload stays near the top of the range: zoom on it
        lo = min(float(np.min(r.optimal.histories["x_tune"])) for r in rs)
        lo = min(lo, float(np.min(hb["x_tune"])))
        ax.set_ylim(bottom=1e3 * lo - 1.0)
    ax.set_ylabel("spring compression [mm]")


def write_optimal_stiffness(
    results: list[OptimalResult],
    out_dir: str | Path,
    *,
    profile: StiffnessProfile | None = None,
    meta: dict | None = None,
    command: str = "vsaopt solve optimal-stiffness",
    max_compression: float | None = None,
) -> None:
    """Publish table.md, table.csv, results.json and PNG figures under out_dir; ``command``
    is the command named as the generator, ``max_compression`` [m] the spring's valid
    range drawn in the compression panel."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in results]
    write_table(rows, out)
    figs = []
    if results:
        prof = profile or _baseline_profile(results[0])
        figs = _plot(results, prof, out, max_compression)
    notes = _notes(results, (meta or {}).get("stiffness_start_Nm_per_rad"))
    doc = {"results": rows, "figures": figs, "meta": meta or {}, "notes": notes}
    doc = strip_timings(doc)  # timings differ run to run: timings.json (not committed)
    write_timings(out, "results", rows)
    (out / "results.json").write_text(json.dumps(doc, indent=2, default=_json_default) + "\n")
    body = [
        "# Optimal stiffness (trajectory imposed)",
        "",
        f"Generated by `{command}`; numbers in table.md / table.csv / "
        "results.json, figures optimal_stiffness_*.png (stiffness, spring compressions "
        "against the valid range 0 .. max_compression, total drive power; Table I dashed).",
        "",
        "## Table",
        "",
        (out / "table.md").read_text(),
        "## Findings",
        "",
    ]
    body += [f"- {n}" for n in notes]
    (out / "README.md").write_text("\n".join(body) + "\n")


def _notes(results: list[OptimalResult], k_start: float | None = None) -> list[str]:
    """Findings written from the numbers (only those about what was solved)."""
    objectives = {r.objective for r in results}
    notes = []
    if "net" in objectives:
        notes.append(
            "`net`: for these lossless, conservative models (antagonistic; serial with either "
            "drive form, the input form with the tuning reaction) the net work depends only on "
            "the end states (springs, link, ball): the optimal stiffness is degenerate under "
            "it, any path between the best end "
            "values is optimal. It is minimised in its exact end-state form; the rate penalty "
            "picks the straight ramp. With the net power as a quadrature instead, the NLP "
            "exploits discretisation error (tests show the path independence of the baseline)."
        )
    if any(r.design == "serial" for r in results):
        notes.append(
            "`serial_drive='output'` (T * theta_out', eq. 24 with eq. 12) is the paper's form "
            "and the default; 'input' (T * theta_in', theta_in = theta_out + T/k) adds the "
            "spring deflection."
        )
    notes += [
        "Bounds: k_tors within [k_min, k_max] and |dk/dt| <= rate_max (values in results.json, "
        "`meta`; by default Table I's range, which for the serial design keeps the preload "
        "inside the spring's maximum compression, eq. (19)); "
        + (
            f"k(t_start) = {k_start:g} Nm/rad, the baseline's (`stiffness.start`): the optimum "
            "starts from the baseline's state, with the same stored energy, so a pre-loaded "
            "start cannot buy a saving; k(t_end) free, as Table I's end is for the baseline "
            "(both may end holding less elastic energy than they started with). The "
            if k_start is not None
            else 'k(t_start) and k(t_end) free (`stiffness.start = "free"`: energy stored '
            "in the springs at t_start is not charged). The "
        )
        + "antagonistic springs cannot be kept in their valid compression range along this "
        "throw at any k in that range: with those bounds the problem is infeasible (Ipopt "
        "reports it; tests/test_ocp_optimal.py).",
        "Every optimum is re-evaluated by vsaopt.evaluate on a grid 8x finer with the "
        "collocation's own k(t) (cubic Hermite through the nodes, the rate control as "
        "slopes), motor losses and inertia by finite differences (vsaopt.motor_work): "
        "reevaluated_energy_J.",
    ]
    for r in results:
        if r.objective == "net" and r.design == "antagonistic":
            k_opt, k_base = r.optimal.histories["k"], r.baseline.histories["k"]
            same_ends = (
                abs(k_opt[0] - k_base[0]) <= 1e-3 * k_base[0]
                and abs(k_opt[-1] - k_base[-1]) <= 1e-3 * k_base[-1]
            )
            gap = r.optimal_energy_J - r.baseline_energy_J
            notes.append(
                f"antagonistic / net: optimum {r.optimal_energy_J:.3f} J vs baseline "
                f"{r.baseline_energy_J:.3f} J ({gap:+.3g} J), k from {k_opt[0]:.0f} to "
                f"{k_opt[-1]:.0f} Nm/rad against Table I's {k_base[0]:.0f} to "
                f"{k_base[-1]:.0f}: "
                + (
                    "the optimum ends at Table I's end values, so the end-state net work "
                    "cannot differ."
                    if same_ends
                    else "the optimum ends at other stiffnesses than Table I, and the net "
                    "work follows the springs' end-state energy."
                )
            )
        if r.objective == "net" and r.design == "serial" and r.serial_drive == "output":
            k_opt, k_base = r.optimal.histories["k"], r.baseline.histories["k"]
            notes.append(
                f"serial / net: {r.optimal_energy_J:.3f} J vs {r.baseline_energy_J:.3f} J, k "
                f"from {k_opt[0]:.0f} to {k_opt[-1]:.0f} Nm/rad against Table I's "
                f"{k_base[0]:.0f} to {k_base[-1]:.0f}: the net work is the ball's and link's "
                "energy plus the change of the tuning springs' energy, so the optimum ends "
                "where they hold the least (a 'saving' that is only an end-state choice)."
            )
        if r.objective == "net" and r.design == "serial" and r.serial_drive == "input":
            notes.append(
                f"serial (input drive) / net: {r.optimal_energy_J:.3f} J vs "
                f"{r.baseline_energy_J:.3f} J, the same end-state optimum as the output form: "
                "conservative because the tuning drive carries the reaction -T^2/2 d(1/k) of "
                "the deflected springs (eq. (13) alone omits it; without it the form creates "
                "energy)."
            )
        if r.objective != "net":
            notes.append(
                f"{r.design}{' (' + r.serial_drive + ' drive)' if r.design == 'serial' else ''}"
                f" / {r.objective}: {r.baseline_energy_J:.2f} J -> {r.optimal_energy_J:.2f} J "
                f"({r.saving_pct:.1f} % saving); "
                + f"re-evaluated in closed form {r.reevaluated_energy_J:.2f} J "
                f"({100 * r.reevaluation_rel_diff:+.2f} %); "
                + f"k from {r.optimal.histories['k'][0]:.0f} to "
                f"{r.optimal.histories['k'][-1]:.0f} Nm/rad; Table I step work "
                f"{r.baseline.totals['step_work_J']:.2f} J (net)."
            )
    return notes


def _baseline_profile(r: OptimalResult) -> StiffnessProfile:
    h = r.baseline.histories
    keep = np.concatenate([np.diff(h["t"]) > 0, [True]])
    return StiffnessProfile(tuple(h["t"][keep]), tuple(h["k"][keep]), kind="piecewise_linear")


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def baseline_agreement(
    traj,
    profile,
    model: Model,
    *,
    n_hs: int = 200,
    n_trap: int = 1600,
    objectives=("net", "positive", "absolute"),
    designs=("antagonistic", "serial"),
) -> list[dict]:
    """Baseline OCP (Ipopt) vs the closed form at n = 64001, per design x objective x
    transcription (issue 3, item 2)."""
    from vsaopt.ocp import solve_baseline_ocp

    rows = []
    for d in designs:
        ref = evaluate(d, traj, profile, model, n=64001).totals
        for o in objectives:
            for tr, n in (("hermite-simpson", n_hs), ("trapezoidal", n_trap)):
                r = solve_baseline_ocp(d, traj, profile, model, objective=o, transcription=tr, n=n)
                e = ref[f"energy_{o}_J"]
                rows.append(
                    {
                        "design": d,
                        "serial_drive": model.serial_drive if d == "serial" else None,
                        "objective": o,
                        "transcription": tr,
                        "n_intervals": r.n,
                        "closed_form_J": e,
                        "ocp_J": r.energy_J,
                        "rel_diff": (r.energy_J - e) / abs(e),
                        "status": r.status,
                        "iterations": r.iterations,
                        "solve_time_s": r.solve_time_s,
                        "balance_residual_J": r.totals["balance"]["residual_J"],
                    }
                )
    return rows


def convergence_study(
    traj,
    profile,
    model: Model,
    *,
    levels: int = 5,
    objectives=("net", "positive"),
    designs=("antagonistic", "serial"),
) -> list[dict]:
    """Energies on meshes halved per level and the observed orders (self-convergence,
    log2 |E_l - E_l+1| / |E_l+1 - E_l+2|, and against the closed form at n = 64001)."""
    rows = []
    for d in designs:
        ref = evaluate(d, traj, profile, model, n=64001).totals
        for o in objectives:
            for tr, n0 in (("trapezoidal", 50), ("hermite-simpson", 25)):
                es, ns = [], []
                for lev in range(levels):
                    spec = OcpSpec(d, o, tr, n0, refine=2**lev)
                    r = solve(build_problem(spec, traj, model, profile=profile))
                    es.append(r.energy_J)
                    ns.append(r.n)
                diffs = np.abs(np.diff(es))
                self_p = [None, None] + [
                    float(np.log2(diffs[i] / diffs[i + 1])) if diffs[i + 1] > 0 else None
                    for i in range(len(diffs) - 1)
                ]
                err = [abs(e - ref[f"energy_{o}_J"]) for e in es]
                ref_p = [None] + [
                    float(np.log2(err[i] / err[i + 1])) if err[i + 1] > 0 else None
                    for i in range(len(err) - 1)
                ]
                for i in range(levels):
                    rows.append(
                        {
                            "design": d,
                            "objective": o,
                            "transcription": tr,
                            "n_intervals": ns[i],
                            "energy_J": es[i],
                            "error_vs_closed_form_J": err[i],
                            "order_vs_closed_form": ref_p[i],
                            "self_convergence_order": self_p[i],
                        }
                    )
    return rows


def _rows_md(rows: list[dict], cols: list[str]) -> str:
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c)
            if isinstance(v, float):
                cells.append(
                    f"{v:.3e}"
                    if (c.startswith(("rel", "error", "balance")))
                    else (f"{v:.2f}" if "order" in c else f"{v:.6g}")
                )
            else:
                cells.append("-" if v is None else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_rows(rows: list[dict], out: Path, name: str, title: str, notes: str = "") -> None:
    cols = [c for c in rows[0] if not is_timing(c)]  # timings: timings.json, not committed
    write_timings(out, name, rows)
    with (out / f"{name}.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    (out / f"{name}.md").write_text(f"# {title}\n\n{notes}\n\n" + _rows_md(rows, cols))
