"""The motor study's table and findings (vsaopt.studies.motor_study), computed from its numbers."""

from __future__ import annotations

from vsaopt.reports.tables import to_csv, to_markdown

COLUMNS = [
    "design",
    "count_per_drive",
    "motor_mass_kg",
    "status",
    "iterations",
    "ocp_energy_J",
    "reevaluated_energy_J",
    "reevaluation_rel_diff",
    "electrical_minus_mechanical_J",
    "min_limit_margin",
    "energy_with_rotor_inertia_J",
    "min_limit_margin_with_rotor_inertia",
    "transmission",
]


def _min_margin(m: dict) -> float | None:
    vals = [v for per in m.values() for v in per.values()]
    return min(vals) if vals else None


def rows(motors: dict) -> list[dict]:
    """One flat row per attempt."""
    out = []
    for a in motors["attempts"]:
        r = dict(a)
        r["min_limit_margin"] = _min_margin(a.get("limit_margins", {}))
        r["min_limit_margin_with_rotor_inertia"] = _min_margin(
            a.get("limit_margins_with_rotor_inertia", {})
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


def findings(motors: dict, results: list[dict]) -> list[str]:
    """Sentences from the study's numbers; ``results``: the positive optima's rows."""
    m, g = motors["motor"], motors["gearhead"]
    att = motors["attempts"]
    out = [
        f"Every drive carries `count` units of the {m['name']} with the {g['name']} "
        f"({m['source']}). One unit gives at most {motors['unit_output_power_W']:.0f} W at "
        "the gearhead's output (supply voltage and the gearhead's continuous torque).",
        "Premises: the serial design in the paper's output form; each drive's final "
        "transmission chosen before the solve, from the design's unconstrained positive "
        "optimum (vsaopt.physics.motors.best_rho), so a count not solved here might be solved with "
        "another transmission; the rotors' inertia left out of the OCP; regeneration "
        f"{motors['regen_efficiency']:g}; counts tried "
        + ", ".join(str(c) for c in sorted({a["count_per_drive"] for a in motors["attempts"]}))
        + ".",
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
        failed = [f"{a['count_per_drive']} ({a['status']})" for a in mine if not a["solved"]]
        if smallest is None:
            out.append(
                f"{design}: Ipopt solved none of the counts tried ("
                + "; ".join(failed)
                + "), with each drive's transmission chosen from the unconstrained optimum."
            )
            continue
        a = next(x for x in mine if x["count_per_drive"] == smallest)
        ref = next(
            (r for r in results if r["design"] == design and r["objective"] == "positive"), None
        )
        text = (
            f"{design}: of the counts tried, the smallest with a solved motor-limited optimum "
            f"is {smallest} units per drive ({a['motor_mass_kg']:.0f} kg of motors and "
            f"gearheads; status {a['status']}); it spends "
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
            text += " Not solved: " + "; ".join(failed) + "."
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
        out.append(
            f"{design}: with the rotors' inertia added to that optimum's motion the energy is "
            f"{a['energy_with_rotor_inertia_J']:.0f} J and the limits' smallest margin "
            f"{mi:.3g}"
            + (" (violated: the rotors could not follow this motion)" if mi < 0 else "")
            + "; the OCP leaves the inertia out (vsaopt.studies.motor_study)."
        )
        tried = max(x["count_per_drive"] for x in mine)
        if all(
            not x["solved"] or _min_margin(x["limit_margins_with_rotor_inertia"]) < 0 for x in mine
        ):
            out.append(
                f"{design}: no device within {tried} units per drive: every count tried is "
                "unsolved or violates the limits once the rotors' inertia is added, so these "
                "counts measure how infeasible the imposed throw is, not a design "
                "(device-limited-throw models the inertia and frees the motion)."
            )
    for c in motors["comparison"]:
        more = c["ratio"] > 1
        pair = [a for a in att if a["count_per_drive"] == c["count_per_drive"] and a["solved"]]
        unfollowable = all(_min_margin(a["limit_margins_with_rotor_inertia"]) < 0 for a in pair)
        head = (
            f"At {c['count_per_drive']} units per drive the antagonistic design spends "
            f"{c['antagonistic_J']:.0f} J of electrical energy and the serial "
            f"{c['serial_J']:.0f} J ({c['ratio']:.2f} times)"
        )
        if unfollowable:  # neither is a device: no ranking is drawn from them
            out.append(
                head + ", on motions neither set of rotors could follow (limits violated once "
                "their inertia is added): neither is a device, so no ranking is drawn (both "
                "serial drives also get the same count, though the tuning drive carries both "
                "preloads)."
            )
        else:
            out.append(
                head
                + ": under these premises the paper's ranking (antagonistic more) "
                + ("holds" if more else "is reversed")
                + " for the energy the motors draw (both serial drives get the same count)."
            )
    solved = [a for a in att if a["solved"]]
    if solved:
        worst = max(abs(a["reevaluation_rel_diff"]) for a in solved)
        out.append(
            f"Each solved optimum re-evaluated by the closed form on an 8 times finer grid "
            f"agrees within {worst:.2g} relative."
        )
    return out
