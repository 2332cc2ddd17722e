"""The device study's refinement (vsaopt.studies.device_throw): the re-simulations of an
optimum and whether they hold, the gear ratios by enumeration, an optimum's springs."""

from __future__ import annotations

import itertools
from dataclasses import replace

from vsaopt.physics.designs import get_design
from vsaopt.physics.device_springs import conical_bank, linear_pair
from vsaopt.studies.device_resim import ENERGY_TOL, SMOOTHING_TOL, SPEED_TOL, resimulate
from vsaopt.studies.multistart import better

RESIM_KEYS = (
    "speed_error_rel",
    "energy_error_rel",
    "smoothing_residual_speed_rel",
    "smoothing_residual_energy_rel",
    "signs",
)


def resimulations(sol, ocp, case, params, body, r) -> dict:
    """The optimum re-simulated with the OCP's smoothing and with exact signs
    (vsaopt.studies.device_resim): the errors of the model itself (exact signs, or the
    smoothed model's where the exact-sign simulation fails), the smoothing's residual
    (exact against smoothed) and whether all are within their tolerances."""
    design = get_design(case.design)
    springs = numeric_springs(design, sol["values"])
    kw = {
        "pulley_radius": r,
        "j_before": body.j_before,
        "j_after": body.j_after,
        "theta_range": (params.theta_start_rad, params.theta_max_rad),
        "regen_efficiency": params.regen_efficiency,
        "rms_cycle_s": params.rms_cycle_s,
    }
    smooth = resimulate(sol, design, ocp.unit, springs, smooth=ocp.smoothing, **kw)
    exact = resimulate(sol, design, ocp.unit, springs, smooth=None, **kw)
    out = {"smoothed": smooth, "exact": exact}
    if not smooth["success"]:
        return out | {"holds": False} | dict.fromkeys(RESIM_KEYS)
    use = exact if exact["success"] else smooth
    res_w = res_e = None
    if exact["success"]:
        res_w = _rel(exact["release_speed_rad_per_s"], smooth["release_speed_rad_per_s"])
        res_e = _rel(exact["electrical_energy_J"], smooth["electrical_energy_J"])
    holds = (
        exact["success"]
        and abs(use["speed_error_rel"]) <= SPEED_TOL
        and abs(use["energy_error_rel"]) <= ENERGY_TOL
        and abs(res_w) <= SMOOTHING_TOL
        and abs(res_e) <= SMOOTHING_TOL
    )
    return out | {
        "holds": bool(holds),
        "speed_error_rel": use["speed_error_rel"],
        "energy_error_rel": use["energy_error_rel"],
        "smoothing_residual_speed_rel": res_w,
        "smoothing_residual_energy_rel": res_e,
        "signs": exact.get("signs") if exact["success"] else None,
    }


def _rel(a: float, b: float) -> float:
    return (a - b) / abs(b) if b else float("inf")


def transcription_holds(resim: dict | None) -> bool:
    """Whether a re-simulation with the OCP's own smoothing agrees (SPEED_TOL, ENERGY_TOL):
    then what misses is the smoothing's residual, and narrowing the signs, not the mesh,
    is the refinement."""
    if resim is None or not resim["smoothed"]["success"]:
        return False
    sm = resim["smoothed"]
    return abs(sm["speed_error_rel"]) <= SPEED_TOL and abs(sm["energy_error_rel"]) <= ENERGY_TOL


def ratio_candidates(relaxed_ratios: dict, family) -> list[dict]:
    """Every combination of each drive's sold reductions next to its relaxed ratio
    (GearheadFamily.neighbours): the catalogue's candidates, solved one by one."""
    drives = list(relaxed_ratios)
    per = [family.neighbours(float(relaxed_ratios[d])) for d in drives]
    return [dict(zip(drives, c, strict=True)) for c in itertools.product(*per)]


def enumerate_ratios(best: dict, ocp, about: dict, solve):
    """The device ``ocp`` (its counts fixed) at each catalogue candidate of gear ratios
    around its continuous optimum ``best``, each solved from it by ``solve(ocp, x0)``: (the
    best solve, its OCP,
    the enumeration's record, the solves made). None where no candidate solved."""
    from vsaopt.physics.motors import GEARHEAD_FAMILIES

    family = GEARHEAD_FAMILIES[about["gearhead_key"]]
    drives = list(ocp.design.device_drives)
    relaxed = dict(zip(drives, map(float, best["values"]["ratio"]), strict=True))
    kept, kept_ocp, tried = None, None, []
    for ratios in ratio_candidates(relaxed, family):
        o = replace(ocp, ratios=ratios)
        sol = solve(o, best["x"])
        tried.append({"ratios": ratios, "status": sol["status"], "f": sol["f"]})
        if better(kept, sol):
            kept, kept_ocp = sol, o
    record = {
        "family_ratios": list(family.catalogue_ratios()),
        "relaxed": relaxed,
        "relaxed_f": best["f"],
        "candidates": tried,
        "chosen": None if kept_ocp is None else kept_ocp.ratios,
    }
    return kept, kept_ocp, record, len(tried)


def numeric_springs(design, v: dict):
    """The optimum's spring element with numbers (for the re-evaluation)."""
    if design.device_springs == "conical-bank":
        return conical_bank(float(v["spring_count"][0]))
    if design.device_springs == "linear-pair":
        g = {
            k: float(v[f"spring_{k}"][0])
            for k in ("wire_diameter", "mean_diameter", "active_coils", "travel", "preload")
        }
        return linear_pair(
            g["wire_diameter"], g["mean_diameter"], g["active_coils"], g["travel"], g["preload"]
        )
    return None
