"""The device-limited throw study (issue 21): each design's best device under one budget.

For every design of the registry with a device model and each objective:

1. the relaxed OCP (vsaopt.ocp.device: unit counts and, for the conical banks, springs
   per place continuous) from the first RELAXED_STARTS (2) of the starts; the best kept;
2. integer rounding: every combination of the floor and ceiling of each relaxed count
   (at least 1, within the budget) is solved from the relaxed optimum, and the best
   integer device is kept (a heuristic for the mixed-integer problem, stated);
2b. the gear ratios by enumeration (``gear_ratios = "catalogue"``): every combination of
   each drive's sold reductions next to its continuous optimum
   (vsaopt.physics.motors.GearheadFamily.neighbours), each solved from that optimum with
   the ratios fixed, the best kept (``gear_ratio_enumeration`` records every candidate);
3. that device again from the ``starts`` cold starts (start 0 the nominal guess, the
   others drawn from a seeded generator: vsaopt.ocp.device_colloc.start_guess): the
   reported optimum is the best of all its solves, ``spread`` the range of the
   successful ones' objective values (local optima; 0 when all agree) and
   ``start_spread`` each start's value with the best, median and worst of the converged;
4. the smoothing continuation (vsaopt.ocp.device_solve.solve_continued: the tanh widths of
   friction and efficiency 20, then 2, then 0.2, each from the last) and the
   re-simulation (vsaopt.studies.device_resim: the optimum's inputs forward through the
   model with Radau, with the OCP's smoothing and with exact signs); where the release
   speed misses by more than 1 % or the energy by more than 2 %, or the smoothing's
   residual (exact against smoothed) exceeds 1 %, the chosen device again, up to
   ``refinements`` times: with the signs 10 times narrower on the same mesh where the
   smoothed model itself re-simulates (only the residual misses), else on twice the
   intervals (started from its optimum interpolated); a row that still misses is
   reported as not holding (``resimulation.holds``), never hidden;
5. the exact re-evaluation on an 8x finer grid (vsaopt.studies.device_check) of the
   reported (last) solution.

Steps 1-3 run on the problem's mesh at the first width (the screening); the reported
row is the last step of 4. ``coarse`` keeps the screening's objective value.

``max_speed`` runs first for every design; ``min_energy`` then runs at the release speeds
``target_fractions`` times the slowest design's largest, so that every design can reach
them. The cases of each stage are independent: they run on ``workers`` processes, in a
fixed order, each deterministic, so the numbers do not depend on the worker count.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

from vsaopt.core.params import BodyParams
from vsaopt.ocp.device import DeviceOcp, build
from vsaopt.ocp.device_solve import (
    CONTINUATION,
    interpolated_start,
    node_energy,
    solve_continued,
    solve_nlp,
)
from vsaopt.physics.designs import get_design
from vsaopt.physics.device_springs import (
    conical_bank,
    conical_bank_report,
    linear_pair_report,
)
from vsaopt.physics.motor_unit import Unit, catalogue_unit
from vsaopt.specs.device import DeviceParams
from vsaopt.studies.device_check import reevaluate
from vsaopt.studies.device_refine import (
    RESIM_KEYS,
    enumerate_ratios,
    numeric_springs,
    resimulations,
    transcription_holds,
)
from vsaopt.studies.device_resim import ENERGY_TOL, SMOOTHING_TOL, SPEED_TOL
from vsaopt.studies.multistart import better, local_pool, run_cases, spread

#: The relaxed OCP's starts (step 1): its optimum only seeds the integer candidates, so
#: the first two of ``starts``; the chosen device is solved from all ``starts`` (step 3).
RELAXED_STARTS = 2
#: The re-evaluated energy must agree with the OCP's within this share (issue 21).
REEVALUATION_TOL = 0.01
#: The joint range's margin (share of the range) allowed below 0: Ipopt keeps bounds to
#: about 1e-8 relative (bound_relax_factor), far below this.
JOINT_TOL = 1e-6


@dataclass(frozen=True)
class Case:
    """One (design, objective, target) of the study."""

    design: str
    objective: str
    target: float | None


def template(params: DeviceParams, body: BodyParams, pulley_radius: float) -> tuple:
    """(Unit, ratio range, motor description, unit budget, base DeviceOcp kwargs)."""
    unit, ratios, about = catalogue_unit(params.motor, current_factor=params.current_factor)
    units = math.floor(params.motor_mass_kg / unit.mass_kg + 1e-9)
    base = {
        "unit": unit,
        "unit_budget": float(units),
        "ratio_range": ratios,
        "capstan_radius": (params.capstan_min_m, params.capstan_max_m),
        "pulley_radius": pulley_radius,
        "spring_mass_budget": params.spring_mass_kg,
        "j_before": body.j_before,
        "j_after": body.j_after,
        "theta_start": params.theta_start_rad,
        "theta_range": (params.theta_start_rad, params.theta_max_rad),
        "regen_efficiency": params.regen_efficiency,
        "nodes": (params.nodes_push, params.nodes_brake),
        "limit_margin": params.limit_margin,
        "rms_cycle_s": params.rms_cycle_s,
    }
    return unit, ratios, about, units, base


def _solve(ocp: DeviceOcp, x0=None, solvers: dict | None = None) -> dict:
    built = build(ocp)
    sol = solve_nlp(built, x0=x0, solvers=solvers)
    sol["springs"] = built.springs
    sol["layout"] = built.nlp.layout
    return sol


def _candidates(sol: dict, design, units: int, spring_top: int) -> list[tuple]:
    """Integer (counts, spring count) around a relaxed optimum (module docstring)."""
    drives = list(design.device_drives)
    relaxed = sol["values"]["count"]
    per = [sorted({max(1, math.floor(c + 1e-9)), max(1, math.ceil(c - 1e-9))}) for c in relaxed]
    counts = [dict(zip(drives, map(float, c), strict=True)) for c in itertools.product(*per)]
    counts = [c for c in counts if sum(c.values()) <= units]
    springs: list = [None]
    if design.device_springs == "conical-bank":
        c = float(sol["values"]["spring_count"][0])
        springs = sorted(
            {max(1, math.floor(c + 1e-9)), min(spring_top, max(1, math.ceil(c - 1e-9)))}
        )
        springs = [float(s) for s in springs]
    return [(c, s) for c in counts for s in springs]


def solve_case(case: Case, params: DeviceParams, body: BodyParams, pulley_radius: float) -> dict:
    """Steps 1-4 of the module docstring for one case; a plain dict (row + histories)."""
    unit, ratios, about, units, base = template(params, body, pulley_radius)
    design = get_design(case.design)
    ocp0 = DeviceOcp(
        design=design,
        objective=case.objective,
        target_speed=case.target,
        counts=None,
        spring_count=None,
        **base,
    )
    solves = 0
    relaxed = None
    solvers: dict = {}  # one nlpsol per layout (vsaopt.ocp.device_solve.solve_nlp)
    for s in range(min(params.starts, RELAXED_STARTS)):
        sol = _solve(replace(ocp0, start=s), solvers=solvers)
        solves += 1
        if better(relaxed, sol):
            relaxed = sol
    if relaxed is None or not relaxed["success"]:
        return _failed(case, relaxed, solves, about, units)
    spring_top = max(1, math.floor(params.spring_mass_kg / conical_bank(1.0).mass + 1e-9))
    best, best_ocp = None, None
    for counts, spring_count in _candidates(relaxed, design, units, spring_top):
        ocp = replace(ocp0, counts=counts, spring_count=spring_count)
        sol = _solve(ocp, x0=relaxed["x"], solvers=solvers)
        solves += 1
        if better(best, sol):
            best, best_ocp = sol, ocp
    if best is None:
        return _failed(case, relaxed, solves, about, units)
    enumeration = None
    if params.gear_ratios == "catalogue":
        best, best_ocp, enumeration, n = enumerate_ratios(
            best, best_ocp, about, lambda o, x0: _solve(o, x0=x0, solvers=solvers)
        )
        solves += n
        if best is None:
            return _failed(case, None, solves, about, units)
    values, best_start, per_start = [], 0, []
    for s in range(params.starts):
        sol = _solve(replace(best_ocp, start=s), solvers=solvers)
        solves += 1
        per_start.append(sol)
        if sol["success"]:
            values.append(_physical(case, sol, params))
        if better(best, sol):
            best, best_start = sol, s
    values.append(_physical(case, best, params))
    start_record = start_spread(case, per_start, best, params)
    # the smoothing continuation and the re-simulation, refining the mesh until it holds
    final, final_ocp, resim, steps = best, best_ocp, None, []
    x0, layout, ocp_k = best["x"], best["layout"], replace(best_ocp, start=best_start)
    widths = CONTINUATION[1:]  # the first width is the screening's
    for level in range(params.refinements + 1):
        if level and transcription_holds(resim):
            # only the smoothing's residual misses: narrow the signs on the same mesh
            widths = (widths[-1] / 10.0,)
        elif level:
            n1, n2 = ocp_k.nodes
            ocp_k = replace(ocp_k, nodes=(2 * n1, 2 * n2))
            x0 = interpolated_start(x0, layout, build(ocp_k).nlp.layout)
            widths = CONTINUATION[1:] if len(widths) > 1 else (2.0, *widths)
        sol, o, built = solve_continued(ocp_k, x0=x0, widths=widths)
        solves += len(widths)
        if not sol["success"]:
            steps.append(
                {"nodes": list(ocp_k.nodes), "status": sol["status"], "width": sol["width"]}
            )
            break
        sol["springs"], sol["layout"] = built.springs, built.nlp.layout
        resim = resimulations(sol, o, case, params, body, pulley_radius)
        steps.append({"nodes": list(o.nodes), "status": sol["status"]} | resim)
        final, final_ocp, x0, layout = sol, o, sol["x"], built.nlp.layout
        if resim["holds"]:
            break
    out = _row(
        case, final, final_ocp, unit, about, units, solves, values, params, body, pulley_radius
    )
    row = out["row"]
    row["gear_ratio_enumeration"] = enumeration
    row["start_spread"] = start_record
    for key in ("converged", "best", "median", "worst"):
        row[f"starts_{key}"] = start_record[key]
    row["coarse"] = {
        "nodes": list(best_ocp.nodes),
        "smoothing_width": best_ocp.smoothing.power_W,
        "value": _physical(case, best, params),
    }
    row["resimulation"] = {
        "holds": bool(resim is not None and resim["holds"]),
        "speed_tol_rel": SPEED_TOL,
        "energy_tol_rel": ENERGY_TOL,
        "smoothing_tol_rel": SMOOTHING_TOL,
        "steps": steps,
    }
    if resim is not None:
        row["resimulation"] |= {k: resim[k] for k in RESIM_KEYS}
    row["nodes"] = list(final_ocp.nodes)
    row["smoothing_width"] = final_ocp.smoothing.power_W
    row["resim_holds"] = row["resimulation"]["holds"]
    for key in RESIM_KEYS[:4]:
        row[f"resim_{key}"] = row["resimulation"].get(key)
    return out


def start_spread(case: Case, sols: list[dict], kept: dict, params: DeviceParams) -> dict:
    """The chosen device's cold starts (step 3; start 0 the nominal guess, the others drawn
    by vsaopt.ocp.device_colloc.start_guess from its seed): each one's physical value
    (release speed or energy; None where Ipopt did not converge) and NLP objective, how
    many converged, the best, median and worst value over those, and the kept screening
    solve (the best NLP objective of the starts and the enumerated device: never above a
    converged start's)."""
    import numpy as np

    from vsaopt.ocp.device_colloc import START_SEED

    vals = [_physical(case, s, params) if s["success"] else None for s in sols]
    ok = sorted(v for v in vals if v is not None)
    if case.objective == "max_speed":
        ok = ok[::-1]  # best first: the fastest
    return {
        "seed": START_SEED,
        "starts": len(sols),
        "converged": len(ok),
        "value": "release_speed_rad_per_s" if case.objective == "max_speed" else "energy_J",
        "best": ok[0] if ok else None,
        "median": float(np.median(ok)) if ok else None,
        "worst": ok[-1] if ok else None,
        "values": vals,
        "nlp_objectives": [float(s["f"]) if s["success"] else None for s in sols],
        "kept_value": _physical(case, kept, params),
        "kept_nlp_objective": float(kept["f"]),
    }


def _physical(case: Case, sol: dict, params: DeviceParams) -> float:
    """A solve's objective in physical terms: release speed [rad/s] or energy [J]."""
    v = sol["values"]
    if case.objective == "max_speed":
        return float(v["release"][0])
    drives = list(get_design(case.design).device_drives)
    return node_energy(v, drives, params.regen_efficiency)


def _failed(case: Case, sol: dict | None, solves: int, about: dict, units: int) -> dict:
    return {
        "row": {
            "design": case.design,
            "objective": case.objective,
            "target_release_speed_rad_per_s": case.target,
            "status": "no solve" if sol is None else sol["status"],
            "success": False,
            "starts": None,
            "solves": solves,
            "motor": {"name": about["motor_name"]},
        },
        "histories": None,
    }


def _row(case, best, ocp, unit: Unit, about, units, solves, values, params, body, r) -> dict:
    design = get_design(case.design)
    v = best["values"]
    drives = list(design.device_drives)
    springs = numeric_springs(design, v)
    check = reevaluate(
        best,
        design,
        unit,
        springs,
        pulley_radius=r,
        j_before=body.j_before,
        j_after=body.j_after,
        theta_range=(params.theta_start_rad, params.theta_max_rad),
        regen_efficiency=params.regen_efficiency,
        smooth=ocp.smoothing,
        rms_cycle_s=params.rms_cycle_s,
    )
    energy = node_energy(v, drives, params.regen_efficiency)
    obj = values
    spring_doc = None
    spring_mass = 0.0
    if design.device_springs == "conical-bank":
        spring_doc = conical_bank_report(int(round(float(v["spring_count"][0]))))
    elif design.device_springs == "linear-pair":
        sizes = {k[len("spring_") :]: float(v[k][0]) for k in v if k.startswith("spring_")}
        spring_doc = linear_pair_report(sizes, r)
    if spring_doc is not None:
        spring_mass = float(spring_doc["mass_kg"])
    count = {d: int(round(float(c))) for d, c in zip(drives, v["count"], strict=True)}
    motor_mass = sum(count.values()) * unit.mass_kg
    reeval_ok = abs(check["electrical_energy_J"] - energy) <= REEVALUATION_TOL * max(
        abs(energy), 1e-9
    )
    springs_ok = spring_doc is None or (
        check["spring_margin"] >= 0.0 and spring_doc["buckling_safe"]
    )
    within = (
        motor_mass <= params.motor_mass_kg + 1e-9
        and spring_mass <= params.spring_mass_kg * (1 + 1e-6) + 1e-9
    )
    row = {
        "design": case.design,
        "objective": case.objective,
        "target_release_speed_rad_per_s": case.target,
        "release_speed_rad_per_s": float(v["release"][0]),
        "release_time_s": float(v["T"][0]),
        "stop_time_s": float(v["T"][0] + v["T"][1]),
        "electrical_energy_J": energy,
        "reevaluated_energy_J": check["electrical_energy_J"],
        "mechanical_positive_work_J": check["mechanical_positive_work_J"],
        "copper_loss_J": check["copper_loss_J"],
        "status": best["status"],
        "success": bool(best["success"]),
        "iterations": best["iterations"],
        "starts": params.starts,
        "solves": solves,
        "spread": spread(obj),
        "drives": drives,
        "motor": {
            "name": f"{about['motor_name']} + {about['gearhead_name']}",
            "count_per_drive": count,
            "gear_ratio": {d: float(g) for d, g in zip(drives, v["ratio"], strict=True)},
            "final_transmission": {d: float(x) for d, x in zip(drives, v["rho"], strict=True)},
            "terminal_resistance_ohm": unit.resistance_ohm,
            "torque_constant_Nm_per_A": unit.torque_constant_Nm_per_A,
            "supply_voltage_V": unit.supply_voltage_V,
            "max_current_A": unit.max_current_A,
            "rotor_inertia_kg_m2": unit.rotor_inertia_kg_m2,
            "max_speed_rad_per_s": unit.max_speed_rad_s,
        },
        "motor_mass_kg": motor_mass,
        "spring": spring_doc,
        "spring_mass_kg": spring_mass,
        "realizable": bool(
            best["success"]
            and check["min_motor_margin"] >= 0.0
            and check["joint_range_margin"] >= -JOINT_TOL
            and springs_ok
            and within
        ),
        "min_motor_margin": check["min_motor_margin"],
        "motor_margins": check["margins"],
        "spring_margin": check["spring_margin"],
        "joint_range_margin": check["joint_range_margin"],
        "reevaluation_agrees": bool(reeval_ok),
        "smoothing_force_error_rel": check["smoothing_force_error_rel"],
        "peak_joint_torque_Nm": check["peak_joint_torque_Nm"],
    }
    return {"row": row, "histories": check["histories"]}


def _label(case: Case) -> str:
    t = "" if case.target is None else f" at {case.target:.4g} rad/s"
    return f"{case.design}/{case.objective}{t}"


def _map(cases: list[Case], params, body, r, pool, stage: str) -> list[dict]:
    """solve_case over the cases, in their order, in this process or on ``pool`` (the
    two-drive designs submitted first, so that the pool's tail is short)."""
    return run_cases(
        solve_case,
        [(c, params, body, r) for c in cases],
        pool,
        labels=[_label(c) for c in cases],
        stage=stage,
        cost=[len(get_design(c.design).device_drives) for c in cases],
    )


def run_study(
    designs: tuple[str, ...],
    params: DeviceParams,
    body: BodyParams,
    pulley_radius: float,
    *,
    workers: int = 1,
) -> dict:
    """Both stages of the module docstring: {rows, histories, targets, frontier, about};
    one pool of ``workers`` processes serves both."""
    with local_pool(workers) as pool:
        return _stages(designs, params, body, pulley_radius, pool)


def _stages(designs, params: DeviceParams, body: BodyParams, pulley_radius: float, pool) -> dict:
    unit, ratios, about, units, base = template(params, body, pulley_radius)
    fast = _map(
        [Case(d, "max_speed", None) for d in designs],
        params,
        body,
        pulley_radius,
        pool,
        "fastest throw ",
    )
    speeds = [o["row"].get("release_speed_rad_per_s") for o in fast if o["row"]["success"]]
    targets: list[float] = []
    slow = None
    if len(speeds) == len(designs):
        slow = min(speeds)
        targets = [round(f * slow, 6) for f in params.target_fractions]
    cases = [Case(d, "min_energy", t) for d in designs for t in targets]
    frugal = _map(cases, params, body, pulley_radius, pool, "least energy ")
    outs = fast + frugal
    frontier = {
        d: [
            [o["row"]["release_speed_rad_per_s"], o["row"]["electrical_energy_J"]]
            for o in frugal
            if o["row"]["design"] == d and o["row"]["success"]
        ]
        for d in designs
    }
    return {
        "outputs": outs,
        "targets": targets,
        "slowest_max_speed": slow,
        "frontier": frontier,
        "about": about,
        "units": units,
        "unit": unit,
        "ratios": ratios,
    }


_numeric_springs = numeric_springs  # the tests' name
