"""Findings of the optimal stiffness and of the free throw: sentences written from the
result objects' numbers (vsaopt.studies.optimal, vsaopt.studies.free_throw), none typed."""

from __future__ import annotations

from vsaopt.physics.designs import get_design, uses_stiffness
from vsaopt.studies.free_throw import REEVALUATION_FACTOR, FreeThrowResult
from vsaopt.studies.optimal import OptimalResult
from vsaopt.studies.stiffness_starts import SAME_ENERGY_REL

#: Which of the stiffness starts is kept, in words (vsaopt.studies.stiffness_starts).
STIFFNESS_KEPT = f"the earliest start of the lowest energy (to {SAME_ENERGY_REL:g}) kept"


def _label_of(r: OptimalResult) -> str:
    drive = f" ({r.serial_drive} drive)" if get_design(r.design).has_drive_forms else ""
    return f"{r.design}{drive} / {r.objective}"


def optimal_notes(results: list[OptimalResult], k_start: float | None = None) -> list[str]:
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
    if any(get_design(r.design).has_drive_forms for r in results):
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
        "Every optimum is re-evaluated by vsaopt.closed_form.evaluate on a grid 8x finer with the "
        "collocation's own k(t) (cubic Hermite through the nodes, the rate control as "
        "slopes), motor losses and inertia by finite differences (vsaopt.closed_form.motor_work): "
        "reevaluated_energy_J.",
    ]
    multi = [r for r in results if r.starts is not None]
    if multi:
        notes.append(
            starts_note(
                [(_label_of(r), r.starts.spread_J, r.optimal_energy_J) for r in multi],
                f"Each optimum from {len(multi[0].starts.outcomes)} initial guesses of k(t) "
                "(vsaopt.studies.stiffness_starts: the baseline profile, and it moved toward "
                "constant stiffness)",
                STIFFNESS_KEPT,
            )
        )
    for r in results:
        if r.objective == "net":
            notes += _NET_NOTES.get(get_design(r.design).name, _net_other)(r)
        if r.objective != "net":
            notes.append(
                f"{r.design}{' (' + r.serial_drive + ' drive)' if _forms(r) else ''}"
                f" / {r.objective}: {r.baseline_energy_J:.2f} J -> {r.optimal_energy_J:.2f} J "
                f"({r.saving_pct:.1f} % saving); "
                + f"re-evaluated in closed form {r.reevaluated_energy_J:.2f} J "
                f"({100 * r.reevaluation_rel_diff:+.2f} %); "
                + f"k from {r.optimal.histories['k'][0]:.0f} to "
                f"{r.optimal.histories['k'][-1]:.0f} Nm/rad; Table I step work "
                f"{r.baseline.totals['step_work_J']:.2f} J (net)."
            )
    return notes


def starts_note(
    spreads: list[tuple[str, float | None, float]],
    how: str,
    kept: str = "the lowest energy kept",
) -> str | None:
    """One sentence on the local optima of multi-start solves, from (label, spread [J] of
    the converged starts, kept energy [J]) per solve; ``how``: the starts, ``kept``: which
    one is kept, in words. None without any spread."""
    known = [
        (label, sp, e, sp / abs(e) if e else 0.0) for label, sp, e in spreads if sp is not None
    ]
    if not known:
        return None
    label, sp, e, rel = max(known, key=lambda x: x[3])
    head = f"{how}, {kept}. "
    apart = [k for k in known if k[3] > SAME_ENERGY_REL]
    if not apart:
        return head + (
            f"In every solve the converged starts reached the same energy to "
            f"{SAME_ENERGY_REL:g} relative (spread_J per row: Ipopt's tolerance)."
        )
    return head + (
        f"In {len(apart)} of {len(known)} solves they reached different local optima, whose "
        f"energies differ by up to {sp:.3g} J ({100 * rel:.2g} % of the best; {label}; "
        "spread_J per row). Each kept energy is the best found, not a proven optimum; which "
        "start reaches which optimum can change with the last bits of the arithmetic, so on "
        "another machine the kept energy, the kept start, the quantities of that optimum and "
        "the iteration counts can move within about that spread."
    )


def free_throw_notes(results: list[FreeThrowResult], mesh: list[dict] | None) -> list[str]:
    """Findings written from the numbers."""
    notes = []
    for r in results:
        rel = r.reevaluation_rel_diff
        check = (
            f"re-evaluated {r.reevaluated_energy_J:.2f} J ({100 * rel:+.2f} %)"
            if rel is not None
            else "not re-evaluated"
        )
        notes.append(
            f"{r.design} / {r.objective}: tracked optimum {r.tracked_energy_J:.2f} J -> free "
            f"throw {r.free_energy_J:.2f} J ({r.saving_vs_tracked_pct:.1f} % less by the OCP's "
            "energies"
            + (
                f", {r.saving_reevaluated_pct:.1f} % less by both re-evaluated"
                if r.saving_reevaluated_pct is not None
                else ""
            )
            + f"); {check}; "
            f"|theta_dd| at its bound (2x the human peak) at {100 * r.accel_bound_fraction:.1f} "
            "% of the points."
        )
        if r.kinetic_bound_J is not None and r.objective == "positive":
            notes.append(
                f"serial: every throw from rest must give the link its kinetic energy at "
                f"release, 1/2 J_before w_r^2 = {r.kinetic_bound_J:.4f} J, which positive work "
                f"cannot recover; the free throw's OCP energy is "
                f"{r.free_energy_J - r.kinetic_bound_J:+.2e} J from that bound."
            )
    spreads = [(f"{r.design} / {r.objective}", r.spread_J, r.free_energy_J) for r in results]
    spreads += [
        (
            f"{m['design']} / {m['objective']}, n = {m['n_intervals']}",
            m["spread_J"],
            m["free_energy_J"],
        )
        for m in mesh or []
    ]
    notes.append(
        starts_note(
            spreads,
            "Two starts per free solve (direct_J / continuation_J): directly from the human "
            "motion and Table I, and by mesh continuation (n/4 and n/2 intervals first, each "
            "from the coarser optimum's motion and k(t))",
        )
        or "Two starts per free solve (direct_J / continuation_J), neither converged."
    )
    rels = [r.reevaluation_rel_diff for r in results if r.reevaluation_rel_diff is not None]
    rels += [
        m["reevaluation_rel_diff"] for m in mesh or [] if m["reevaluation_rel_diff"] is not None
    ]
    if rels:
        worst = max(rels, key=abs)
        notes.append(
            f"The independent re-evaluation (closed form on the collocated motion, "
            f"{REEVALUATION_FACTOR}x finer) "
            f"differs by up to {100 * worst:+.2f} % "
            f"({'within' if abs(worst) <= 0.01 else 'NOT within'} the 1 % that every "
            "tracked optimum meets). The objective counts max(P, 0) at node, midpoint and "
            "node of each interval; where a drive's power changes sign inside an interval "
            "this undercounts, and with the motion free too the optimiser can arrange such "
            "sign changes where they pay: a drive may stand still at the three points while "
            "its closed-form position, a nonlinear function of theta, theta_dd and k, moves "
            "between them, or the link may turn with a bang-bang acceleration inside an "
            "interval. The free-throw energies are therefore the discrete problem's, "
            "optimistic by about that gap; the re-evaluated ones are the physical estimate."
        )
    for d in sorted({m["design"] for m in mesh or []}):
        rows = [m for m in mesh if m["design"] == d]
        parts = ", ".join(
            f"n = {m['n_intervals']}: {m['free_energy_J']:.2f} J"
            + (
                f" (re-evaluated {100 * m['reevaluation_rel_diff']:+.2f} %)"
                if m["reevaluation_rel_diff"] is not None
                else ""
            )
            for m in rows
        )
        e = [m["free_energy_J"] for m in rows]
        spread = (max(e) - min(e)) / min(e)
        gaps = [abs(m["reevaluation_rel_diff"] or 0.0) for m in rows]
        kind = (
            " - more than the re-evaluation gaps: part of it is the meshes reaching "
            "different local optima of this nonconvex problem"
            if spread > max(gaps)
            else ", within the re-evaluation gaps"
        )
        notes.append(
            f"{d}, mesh study (mesh.md): {parts}; the energies spread by "
            f"{100 * spread:.1f} %{kind}."
        )
    return notes


def _forms(r) -> bool:
    return get_design(r.design).has_drive_forms


def _net_antagonistic(r) -> list[str]:
    out: list[str] = []
    k_opt, k_base = r.optimal.histories["k"], r.baseline.histories["k"]
    same_ends = (
        abs(k_opt[0] - k_base[0]) <= 1e-3 * k_base[0]
        and abs(k_opt[-1] - k_base[-1]) <= 1e-3 * k_base[-1]
    )
    gap = r.optimal_energy_J - r.baseline_energy_J
    out.append(
        f"antagonistic / net: optimum {r.optimal_energy_J:.3f} J vs baseline "
        f"{r.baseline_energy_J:.3f} J ({gap:+.3g} J), k from {k_opt[0]:.0f} to "
        f"{k_opt[-1]:.0f} Nm/rad against Table I's {k_base[0]:.0f} to "
        f"{k_base[-1]:.0f}: "
        + (
            "the optimum ends at Table I's end values, so the end-state net work cannot differ."
            if same_ends
            else "the optimum ends at other stiffnesses than Table I, and the net "
            "work follows the springs' end-state energy."
        )
    )
    return out


def _net_serial(r) -> list[str]:
    out: list[str] = []
    if r.serial_drive == "output":
        k_opt, k_base = r.optimal.histories["k"], r.baseline.histories["k"]
        out.append(
            f"serial / net: {r.optimal_energy_J:.3f} J vs {r.baseline_energy_J:.3f} J, k "
            f"from {k_opt[0]:.0f} to {k_opt[-1]:.0f} Nm/rad against Table I's "
            f"{k_base[0]:.0f} to {k_base[-1]:.0f}: the net work is the ball's and link's "
            "energy plus the change of the tuning springs' energy, so the optimum ends "
            "where they hold the least (a 'saving' that is only an end-state choice)."
        )
    if r.serial_drive == "input":
        out.append(
            f"serial (input drive) / net: {r.optimal_energy_J:.3f} J vs "
            f"{r.baseline_energy_J:.3f} J, the same end-state optimum as the output form: "
            "conservative because the tuning drive carries the reaction -T^2/2 d(1/k) of "
            "the deflected springs (eq. (13) alone omits it; without it the form creates "
            "energy)."
        )
    return out


def _net_other(r) -> list[str]:
    """A design without a finding of its own (rigid, sea, a registered one)."""
    gap = r.optimal_energy_J - r.baseline_energy_J
    why = (
        "the stiffness profile does not act on this design, so nothing can be saved"
        if not uses_stiffness(r.design)
        else "the net work of a lossless design follows its end states"
    )
    return [
        f"{r.design} / net: optimum {r.optimal_energy_J:.3f} J vs baseline "
        f"{r.baseline_energy_J:.3f} J ({gap:+.3g} J): {why}."
    ]


#: The net objective's finding per design (the physics of its end-state optimum).
_NET_NOTES = {"antagonistic": _net_antagonistic, "serial": _net_serial}
