"""The device-limited throw's findings, computed from its rows (never written in advance).

Each finding is {name, statement, values}; a statement about a row that is not
realizable (a motor limit, a spring or the budget violated, or no successful solve) says so.
The fastest-throw and least-energy findings also carry the spread of the starts of the
rows they compare (``spreads`` per design, ``spread`` the largest) and say where the
winner's lead is within the runner-up's spread (another start could reverse it).
"""

from __future__ import annotations


def _ok(row: dict) -> bool:
    return bool(row.get("success")) and bool(row.get("realizable"))


def _label(row: dict) -> str:
    return row["design"] + ("" if _ok(row) else " (not realizable)")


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
                "statement": f"Not realizable as solved (see each row's margins): {names}.",
                "values": {"count": len(bad)},
            }
        )
    return out
