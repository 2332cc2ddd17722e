"""The device-limited throw's findings, computed from its rows (never written in advance).

Each finding is {name, statement, values}; a statement about a row that is not
realizable (a motor limit, a spring or the budget violated, or no successful solve) says so.
The fastest-throw and least-energy findings also carry the spread of the starts of the
rows they compare (``spreads`` per design, ``spread`` the largest) and say where the
winner's lead is within the runner-up's spread (another start could reverse it).
"""

from __future__ import annotations

#: The claims of the previous publication (commit 09385ad, before issue 31), so that the
#: findings can say which survive: the fastest design, the least-energy design at each
#: common speed (in order) and at how many of them serial was below antagonistic.
EARLIER = {"fastest": "sea", "least_energy": ("sea", "sea", "sea"), "paper_ranking_held": 3}


def _holds(row: dict) -> bool:
    """Whether the row re-simulates (vsaopt.studies.device_resim; True where not reported)."""
    return bool(row.get("resimulation", {}).get("holds", True))


def _ok(row: dict) -> bool:
    return bool(row.get("success")) and bool(row.get("realizable")) and _holds(row)


def _label(row: dict) -> str:
    notes = []
    if not row.get("realizable"):
        notes.append("not realizable")
    if not _holds(row):
        notes.append("does not re-simulate")
    return row["design"] + (f" ({', '.join(notes)})" if notes else "")


def _spreads(at: dict) -> dict:
    """The spread of each compared row's starts, and the largest (None: none reported)."""
    spreads = {d: r.get("spread") for d, r in at.items()}
    known = [v for v in spreads.values() if v is not None]
    return {"spreads": spreads, "spread": max(known) if known else None}


def _close_call(at: dict, best: str, key: str) -> str:
    """ " (... within its spread ...)" when the runner-up by ``key`` is behind the best by
    less than the runner-up's own spread over its starts; else ""."""
    others = sorted(
        (r for d, r in at.items() if d != best),
        key=lambda r: abs(r[key] - at[best][key]),
    )
    if not others:
        return ""
    nxt = others[0]
    lead = abs(nxt[key] - at[best][key])
    if nxt.get("spread") is not None and lead < nxt["spread"]:
        return (
            f" (its lead over {nxt['design']}, {lead:.3g}, is within {nxt['design']}'s "
            f"spread over its starts, {nxt['spread']:.3g}: another start could reverse it)"
        )
    return ""


def findings(rows: list[dict], targets: list[float]) -> list[dict]:
    """Fastest design and its margin over rigid; energies at the common speeds against
    rigid; whether the paper's ranking (serial below antagonistic, Table III) holds."""
    out: list[dict] = []
    fast = {r["design"]: r for r in rows if r["objective"] == "max_speed" and r.get("success")}
    if fast:
        best = max(fast.values(), key=lambda r: r["release_speed_rad_per_s"])
        values = {d: r["release_speed_rad_per_s"] for d, r in fast.items()}
        text = (
            f"Fastest throw under the budget: {_label(best)}, "
            f"{best['release_speed_rad_per_s']:.4g} rad/s at the release"
        )
        if "rigid" in fast and best["design"] != "rigid":
            rigid = fast["rigid"]["release_speed_rad_per_s"]
            gain = best["release_speed_rad_per_s"] / rigid - 1.0
            text += f", {100 * gain:+.3g} % against rigid ({rigid:.4g} rad/s)"
            values["gain_over_rigid"] = gain
        text += _close_call(fast, best["design"], "release_speed_rad_per_s")
        out.append({"name": "fastest", "statement": text + ".", "values": values} | _spreads(fast))
    for t in targets:
        at = {
            r["design"]: r
            for r in rows
            if r["objective"] == "min_energy"
            and r["target_release_speed_rad_per_s"] == t
            and r.get("success")
        }
        if not at:
            continue
        least = min(at.values(), key=lambda r: r["electrical_energy_J"])
        values = {d: r["electrical_energy_J"] for d, r in at.items()}
        text = (
            f"At {t:.4g} rad/s the least electrical energy is {_label(least)}'s "
            f"{least['electrical_energy_J']:.4g} J"
        )
        if "rigid" in at and at["rigid"]["electrical_energy_J"] > 0:
            e0 = at["rigid"]["electrical_energy_J"]
            ratios = {d: r["electrical_energy_J"] / e0 for d, r in at.items() if d != "rigid"}
            values["ratio_to_rigid"] = ratios
            text += (
                "; against rigid ("
                + f"{e0:.4g} J): "
                + ", ".join(f"{d} x{q:.3g}" for d, q in ratios.items())
            )
        text += _close_call(at, least["design"], "electrical_energy_J")
        out.append(
            {"name": f"energy_at_{t:.4g}", "statement": text + ".", "values": values} | _spreads(at)
        )
    pairs = []
    for t in targets:
        e = {
            r["design"]: r["electrical_energy_J"]
            for r in rows
            if r["objective"] == "min_energy"
            and r["target_release_speed_rad_per_s"] == t
            and r.get("success")
        }
        if "serial" in e and "antagonistic" in e:
            pairs.append((t, e["serial"] < e["antagonistic"]))
    if pairs:
        held = sum(1 for _, ok in pairs if ok)
        text = (
            f"The paper's ranking (serial below antagonistic, Table III) holds on these devices "
            f"at {held} of {len(pairs)} common speeds"
        )
        out.append(
            {
                "name": "paper_ranking",
                "statement": text + ".",
                "values": {f"{t:.4g}": ok for t, ok in pairs},
            }
        )
    out += _resimulation(rows)
    out += _survival(out, targets, rows)
    bad = [r for r in rows if not _ok(r)]
    if bad:
        names = ", ".join(
            f"{r['design']}/{r['objective']}"
            + (
                ""
                if r["target_release_speed_rad_per_s"] is None
                else f"@{r['target_release_speed_rad_per_s']:.4g}"
            )
            for r in bad
        )
        out.append(
            {
                "name": "not_realizable",
                "statement": (
                    f"Not realizable as solved or not re-simulating (see each row's margins "
                    f"and resimulation): {names}."
                ),
                "values": {"count": len(bad)},
            }
        )
    return out


def _name(r: dict) -> str:
    t = r["target_release_speed_rad_per_s"]
    return f"{r['design']}/{r['objective']}" + ("" if t is None else f"@{t:.4g}")


def _resimulation(rows: list[dict]) -> list[dict]:
    """How many rows re-simulate within the tolerances, and the largest errors."""
    rep = [r for r in rows if "resimulation" in r]
    if not rep:
        return []
    held = [r for r in rep if _holds(r)]

    def worst(key):
        vals = [
            abs(r["resimulation"].get(key)) for r in rep if r["resimulation"].get(key) is not None
        ]
        return max(vals) if vals else None

    w_s, w_e = worst("speed_error_rel"), worst("energy_error_rel")
    text = (
        f"Re-simulation (the optimal currents forward through the model, exact signs): "
        f"{len(held)} of {len(rep)} rows hold (release speed within 1 %, energy within 2 %, "
        f"smoothing residual within 1 %)"
    )
    if w_s is not None:
        text += f"; the largest errors {100 * w_s:.3g} % in speed, {100 * w_e:.3g} % in energy"
    missing = [_name(r) for r in rep if not _holds(r)]
    if missing:
        text += "; not holding: " + ", ".join(missing)
    return [
        {
            "name": "resimulation",
            "statement": text + ".",
            "values": {
                "held": len(held),
                "rows": len(rep),
                "max_speed_error_rel": w_s,
                "max_energy_error_rel": w_e,
                "not_holding": missing,
            },
        }
    ]


def _survival(found: list[dict], targets: list[float], rows: list[dict]) -> list[dict]:
    """Which of the previous publication's claims (EARLIER) the new rows repeat: a claim
    survives where the same design wins and its row holds (realizable, re-simulating)."""
    by = {f["name"]: f for f in found}
    said = []
    fast = [r for r in rows if r["objective"] == "max_speed" and r.get("success")]
    if fast:
        best = max(fast, key=lambda r: r["release_speed_rad_per_s"])
        said.append(("fastest design", EARLIER["fastest"], best))
    for t, old in zip(targets, EARLIER["least_energy"], strict=False):
        at = [
            r
            for r in rows
            if r["objective"] == "min_energy"
            and r["target_release_speed_rad_per_s"] == t
            and r.get("success")
        ]
        if at:
            least = min(at, key=lambda r: r["electrical_energy_J"])
            said.append((f"least energy at {t:.4g} rad/s", old, least))
    parts, values = [], {}
    for what, old, row in said:
        new = row["design"]
        if new != old:
            verdict = "does not survive"
        elif _ok(row):
            verdict = "survives"
        else:
            verdict = "the same design, not established: its row " + (
                "does not re-simulate" if not _holds(row) else "is not realizable"
            )
        parts.append(f"{what}: {old} before, {new} now ({verdict})")
        values[what] = {"before": old, "now": new, "verdict": verdict}
    if "paper_ranking" in by:
        held = sum(1 for ok in by["paper_ranking"]["values"].values() if ok)
        old = EARLIER["paper_ranking_held"]
        verdict = "survives" if held == old else "does not survive"
        parts.append(f"paper ranking's count: {old} before, {held} now ({verdict})")
        values["paper ranking's count"] = {"before": old, "now": held, "verdict": verdict}
    if not parts:
        return []
    return [
        {
            "name": "earlier_claims",
            "statement": "Earlier claims (before issue 31's changes): " + "; ".join(parts) + ".",
            "values": values,
        }
    ]
