"""The motor study's table and findings (vsaopt.studies.motor_study), computed from its numbers."""

from __future__ import annotations

from vsaopt.reports.tables import to_csv, to_markdown

COLUMNS = [
    "design",
    "count_per_drive",
    "motor_mass_kg",
    "starts",
    "converged",
    "spread_J",
    "status",
    "start_statuses",
    "iterations",
    "ocp_energy_J",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "electrical_minus_mechanical_J",
    "min_limit_margin",
    "energy_with_rotor_inertia_J",
    "energy_with_rotor_inertia_range_J",
    "min_limit_margin_with_rotor_inertia",
    "transmission",
]


def _min_margin(m: dict) -> float | None:
    vals = [v for per in m.values() for v in per.values()]
    return min(vals) if vals else None


def rows(motors: dict) -> list[dict]:
    """One flat row per attempt (a row without a converged start has no energy)."""
    out = []
    for a in motors["attempts"]:
        r = {k: v for k, v in a.items() if k != "start_solves"}
        r["min_limit_margin"] = _min_margin(a.get("limit_margins", {}))
        r["min_limit_margin_with_rotor_inertia"] = _min_margin(
            a.get("limit_margins_with_rotor_inertia", {})
        )
        span = a.get("energy_with_rotor_inertia_range_J")
        r["energy_with_rotor_inertia_range_J"] = (
            None if span is None else f"{span[0]:.1f} .. {span[1]:.1f}"
        )
        r["transmission"] = ", ".join(f"{k} {v:.4g}" for k, v in a["transmission"].items())
        out.append(r)
    return out


def _cell(col: str, v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        if col.endswith(("rel_diff", "margin", "margin_with_rotor_inertia")):
            return f"{v:.3g}"
        return f"{v:.1f}"
    return str(v)


def table(motors: dict) -> str:
    return to_markdown(rows(motors), COLUMNS, cell=_cell, empty=None)


def csv(motors: dict) -> str:
    return to_csv(rows(motors), COLUMNS, lineterminator="\r\n")


def _unfollowable(a: dict) -> bool:
    """Whether every converged start's motion violates a limit once the rotors' inertia is
    added (False without a converged start: nothing was shown)."""
    m = a.get("best_min_limit_margin_with_rotor_inertia_over_starts")
    return m is not None and m < 0


def _unconverged(a: dict) -> str:
    return f"{a['count_per_drive']} ({a['start_statuses']})"


def _starts_text(a: dict) -> str:
    """ "best of 2 converged starts of 3, spread 12 J" for a solved row."""
    return (
        f"the best of {a['converged']} converged starts of {a['starts']}, their OCP energies "
        f"spanning {a['spread_J']:.0f} J"
        if a["converged"] > 1
        else f"the only converged start of {a['starts']}"
    )


def findings(motors: dict, results: list[dict]) -> list[str]:
    """Sentences from the study's numbers; ``results``: the positive optima's rows."""
    m, g = motors["motor"], motors["gearhead"]
    att = motors["attempts"]
    starts = sorted({a["starts"] for a in att})
    out = [
        f"Every drive carries `count` units of the {m['name']} with the {g['name']} "
        f"({m['source']}). One unit gives at most {motors['unit_output_power_W']:.0f} W at "
        "the gearhead's output (supply voltage and the gearhead's continuous torque).",
        "Premises: the serial design in the paper's output form; each drive's final "
        "transmission chosen before the solve, from the design's unconstrained positive "
        "optimum (vsaopt.physics.motors.best_rho), so a count not solved here might be solved with "
        "another transmission; the rotors' inertia left out of the OCP; regeneration "
        f"{motors['regen_efficiency']:g}; counts tried "
        + ", ".join(str(c) for c in sorted({a["count_per_drive"] for a in att}))
        + "; each from "
        + "/".join(str(s) for s in starts)
        + " deterministic starts (stiffness guesses from the Table I profile to the "
        "unconstrained optimum, vsaopt.studies.motor_study), the converged start of least "
        "energy kept.",
    ]
    if motors["serial_output_drive_count_lower_bound"] is not None:
        out.append(
            "The serial output drive's power is the throw's own (output form): its peak "
            f"motoring power, {motors['serial_output_drive_peak_power_W']:.0f} W, needs at "
            f"least {motors['serial_output_drive_count_lower_bound']} units whatever the "
            "transmission."
        )
    for design, smallest in motors["smallest_solved_count"].items():
        mine = [a for a in att if a["design"] == design]
        failed = [_unconverged(a) for a in mine if not a["solved"]]
        if smallest is None:
            out.append(
                f"{design}: no start converged at any count tried, with each drive's "
                "transmission chosen from the unconstrained optimum: "
                + "; ".join(failed)
                + " (Ipopt's statuses, no proof that these counts have no solution)."
            )
            continue
        a = next(x for x in mine if x["count_per_drive"] == smallest)
        ref = next(
            (r for r in results if r["design"] == design and r["objective"] == "positive"), None
        )
        text = (
            f"{design}: of the counts tried, the smallest with a converged start is "
            f"{smallest} units per drive ({a['motor_mass_kg']:.0f} kg of motors and "
            f"gearheads; {_starts_text(a)}; status {a['status']}); it spends "
            f"{a['reevaluated_energy_J']:.0f} J of electrical energy"
        )
        if ref is not None:
            text += (
                f", {a['reevaluated_energy_J'] / ref['reevaluated_energy_J']:.1f} times the "
                f"mechanical positive work of its unconstrained optimum "
                f"({ref['reevaluated_energy_J']:.0f} J)"
            )
        share = a["electrical_minus_mechanical_J"] / a["reevaluated_energy_J"]
        text += (
            f"; {100 * share:.0f} % of it is spent beyond the drives' mechanical positive work "
            "(copper loss, gearhead and friction)."
        )
        if failed:
            text += (
                " No start converged at "
                + "; ".join(failed)
                + ": Ipopt's statuses, no proof that these counts have no solution."
            )
        out.append(text)
        drive, limit, val = min(
            ((d, k, v) for d, per in a["limit_margins"].items() for k, v in per.items()),
            key=lambda t: t[2],
        )
        out.append(
            f"{design}: at that count the tightest limit is the {drive} drive's {limit} "
            f"(margin {val:.2g} on the re-evaluation grid)."
        )
        mi = _min_margin(a["limit_margins_with_rotor_inertia"])
        lo, hi = a["energy_with_rotor_inertia_range_J"]
        out.append(
            f"{design}: with the rotors' inertia added to that optimum's motion the energy is "
            f"{a['energy_with_rotor_inertia_J']:.0f} J"
            + (f" ({lo:.0f} to {hi:.0f} J over the converged starts)" if a["converged"] > 1 else "")
            + f" and the limits' smallest margin {mi:.3g}"
            + (
                " (violated: the rotors could not follow this motion"
                + (
                    ", nor that of any other converged start"
                    if _unfollowable(a) and a["converged"] > 1
                    else ""
                )
                + ")"
                if mi < 0
                else ""
            )
            + "; the OCP leaves the inertia out (vsaopt.studies.motor_study)."
        )
        tried = max(x["count_per_drive"] for x in mine)
        if all(not x["solved"] or _unfollowable(x) for x in mine):
            out.append(
                f"{design}: no device found within {tried} units per drive: at every count "
                "tried either no start converged or every converged start's motion violates "
                "the limits once the rotors' inertia is added, so these rows are no design "
                "(device-limited-throw models the inertia and frees the motion)."
            )
    for c in motors["comparison"]:
        pair = {
            a["design"]: a
            for a in att
            if a["count_per_drive"] == c["count_per_drive"] and a["solved"]
        }
        head = (
            f"At {c['count_per_drive']} units per drive the antagonistic design spends "
            f"{c['antagonistic_J']:.0f} J of electrical energy and the serial "
            f"{c['serial_J']:.0f} J ({c['ratio']:.2f} times; their converged starts' OCP "
            f"energies span {pair['antagonistic']['spread_J']:.0f} J and "
            f"{pair['serial']['spread_J']:.0f} J)"
        )
        widest = max(pair["antagonistic"]["spread_J"], pair["serial"]["spread_J"])
        if all(_unfollowable(a) for a in pair.values()):  # neither is a device: no ranking
            out.append(
                head + ", on motions neither set of rotors could follow at any converged "
                "start (limits violated once their inertia is added): neither is a device, "
                "so no ranking is drawn (both serial drives also get the same count, though "
                "the tuning drive carries both preloads)."
            )
        elif abs(c["antagonistic_J"] - c["serial_J"]) <= widest:
            out.append(
                head + ": the difference is within the starts' spread (local optima), so no "
                "ranking is drawn."
            )
        else:
            out.append(
                head
                + ": under these premises the paper's ranking (antagonistic more) "
                + ("holds" if c["ratio"] > 1 else "is reversed")
                + " for the energy the motors draw (both serial drives get the same count)."
            )
    solved = [a for a in att if a["solved"]]
    multi = [a for a in solved if a["converged"] > 1]
    if multi:
        w = max(multi, key=lambda a: a["spread_J"] / abs(a["ocp_energy_J"]))
        out.append(
            "Local optima: where more than one start converged, their OCP energies differ by "
            f"up to {w['spread_J']:.0f} J ({100 * w['spread_J'] / abs(w['ocp_energy_J']):.1f} % "
            f"of the best; {w['design']} at {w['count_per_drive']} units per drive). Each row's "
            "energy is the best of its starts, not a proven optimum; which starts converge, "
            "their statuses and iteration counts can change with the last bit of the "
            "arithmetic (another machine, library build), so the iteration counts are not "
            "reproducible and the spread is part of the result."
        )
    elif solved:
        out.append(
            "No row has more than one converged start, so no spread of local optima is "
            "measured; which start converges, its status and its iteration count can change "
            "with the last bit of the arithmetic (another machine, library build)."
        )
    if solved:
        worst = max(abs(a["reevaluation_rel_diff"]) for a in solved)
        out.append(
            f"Each row's best optimum re-evaluated by the closed form on an 8 times finer grid "
            f"agrees within {worst:.2g} relative."
        )
    return out
