"""Benchmark of the optimal-stiffness OCP (issues 3 and 14); not a test.

Run:  .venv/bin/python tests/benchmarks/bench_ocp.py [--out results/benchmarks]
      [--ns 200 400 800 1600] [--designs antagonistic serial]
      [--transcriptions hermite-simpson trapezoidal] [--repeat 3] [--jit-n 40] [--no-jit]
      [--detail-n 400] [--multistart-n 200] [--warm-n 200] [--starts 10] [--cases-only]

For each design and transcription, the ``positive`` optimal-stiffness OCP (stiffness
free, trajectory imposed, drives eliminated) is built and solved at each N, timed apart
(build = the symbolic NLP, setup = nlpsol's derivative generation, solve = Ipopt); the
hand-written CasADi script (handwritten_ocp.py) solves the same discrete problem in the
same run with the same Ipopt options and nlpsol's no_nlp_grad, as the library. Each case
is also solved with Ipopt's defaults of mumps_permuting_scaling, mumps_scaling and
fast_step_computation and with the candidate "safe" values (SAFE_STEP). One JSON line is
printed per case (``kind`` "case": design, transcription, N, build_s, setup_s, solve_s,
iterations, objective_J, ...), and one per row of the other sections. Also measured:
JIT (compile + solve vs plain) at a small N, warm start (a sweep step: ball mass, rate
bound or k_max changed, re-solved cold and warm), where the time of one N = 400 solve goes
(build, nlpsol setup, function evaluations, Ipopt's own work), how the iterations depend
on Ipopt's tol, and a multi-start check (the antagonistic optimum from deterministic
perturbed starts: the spread of the local optima). Writes results/benchmarks/bench_ocp.md
(generated; the issue's targets marked met / NOT met from the measurements) and .json.
Timings are wall-clock on this (shared, noisy) machine, each the minimum of ``--repeat``
runs for N <= 400.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from handwritten_ocp import build_and_solve  # noqa: E402

from vsaopt.config.build import stiffness_spec  # noqa: E402
from vsaopt.config.problem import load_problem, to_baseline_spec  # noqa: E402
from vsaopt.core import fast_sx  # noqa: E402
from vsaopt.ocp import OcpSpec, StiffnessSpec, build_problem, solve  # noqa: E402
from vsaopt.ocp.cache import SolverCache  # noqa: E402
from vsaopt.ocp.solve import DEFAULT_IPOPT, make_solver  # noqa: E402
from vsaopt.physics.model import Model  # noqa: E402
from vsaopt.run.sweep_workers import solve_point  # noqa: E402
from vsaopt.studies.baseline import run_baseline  # noqa: E402


@dataclass(frozen=True)
class Setup:
    """What `vsaopt solve optimal-stiffness` uses: its throw, Table I profile, model,
    free-stiffness bounds and Ipopt options (problems/optimal-stiffness.toml)."""

    traj: object
    prof: object
    model: Model
    stiffness: StiffnessSpec
    ipopt: dict
    release_speed: float


def _setup(problem: str = "optimal-stiffness") -> Setup:
    prob = load_problem(problem)
    base = run_baseline(to_baseline_spec(prob))
    return Setup(
        base.trajectory,
        base.profile,
        base.spec.model,
        stiffness_spec(prob.settings, base.profile),
        prob.settings.ocp.ipopt_options(),
        base.release_speed,
    )


def _spec(design: str, n: int, su: Setup, tr: str = "hermite-simpson") -> OcpSpec:
    """The benchmarked problem: positive work, stiffness free, drives eliminated."""
    return OcpSpec(design, "positive", tr, n, stiffness=su.stiffness, drives="eliminated")


IPOPT_DEFAULT_STEP = {
    "mumps_permuting_scaling": 7,
    "mumps_scaling": 77,
    "fast_step_computation": "no",
}
"""Ipopt's own defaults of the three options measured against SAFE_STEP."""
SAFE_STEP = {"mumps_permuting_scaling": 0, "mumps_scaling": 0, "fast_step_computation": "yes"}
"""The candidate options (issue 14): MUMPS without its permuting and scaling, Ipopt's
fast step computation (no residual check of the linear solves)."""
SAFE_STEP_VERDICT = (
    "Not adopted by the library (issue 14, item 3, measured on branch issue-14b): on this "
    "OCP the serial design confirmed them in 8 of 8 cases of two runs, the antagonistic one "
    "not at N >= 800 (Hermite-Simpson) nor, in one run of two, at N = 1600 (trapezoidal); "
    "adopted for the serial design, `vsaopt publish` moved the serial electrical optimum "
    "with losses (optimal-stiffness-losses) by 9e-5 J (1.8e-6 relative, 109 -> 108 "
    "iterations) and the iterations of two serial baseline OCPs (31 -> 32, 30 -> 31), for "
    "0.8-1.0x the time of solves of 0.02-0.5 s."
)
SAFE_OBJECTIVE_TOL_J = 1e-5
TIMED = ("build_s", "setup_s", "solve_s", "total_s")


def _best(runs: list[dict]) -> dict:
    """The min over repeats of every timing (the machine is shared: the minimum is the
    least disturbed run); iterations and objective from the first run (deterministic)."""
    row = dict(runs[0])
    for k in TIMED:
        row[k] = min(r[k] for r in runs)
    row["repeats"] = len(runs)
    row["deterministic"] = all(
        r["iterations"] == runs[0]["iterations"] and r["objective_J"] == runs[0]["objective_J"]
        for r in runs
    )
    return row


def _ours(design, su, n, tr, repeat, ipopt=None, structured=False):
    """The library: build_problem, nlpsol setup (make_solver) and Ipopt, timed apart;
    ``structured``: with the derivatives by structure (vsaopt.ocp.structured)."""
    runs = []
    for _ in range(repeat):
        spec = _spec(design, n, su, tr)
        built = build_problem(spec, su.traj, su.model, profile=su.prof, structured=structured)
        res = solve(built, ipopt_options=su.ipopt if ipopt is None else ipopt)
        build = built.build_time_s
        setup = res.build_time_s - build  # solve() adds its nlpsol setup to build_time_s
        runs.append(
            {
                "build_s": build,
                "setup_s": setup,
                "solve_s": res.solve_time_s,
                "total_s": build + setup + res.solve_time_s,
                "iterations": res.iterations,
                "objective_J": res.energy_J,
                "status": res.status,
                "n_intervals": res.n,
                "nx": int(built.x0.size),
            }
        )
    return _best(runs)


def _hand(design, su, n, tr, repeat):
    """The hand-written script with the library's effective Ipopt options, built with
    CasADi's own SX operators (as a script written without vsaopt runs; the library
    builds with vsaopt.core.fast_sx)."""
    runs = []
    for _ in range(repeat):
        with plain_casadi_operators():
            r = _hand_once(design, su, n, tr)
        runs.append(r | {"total_s": r["build_s"] + r["setup_s"] + r["solve_s"]})
    return _best(runs)


@contextmanager
def plain_casadi_operators():
    """CasADi's own SX operators inside (vsaopt.core.fast_sx uninstalled), the direct calls
    after."""
    fast_sx.uninstall()
    try:
        yield
    finally:
        fast_sx.install()


def _hand_once(design, su, n, tr) -> dict:
    return build_and_solve(
        design,
        su.traj,
        su.prof,
        su.model,
        n,
        transcription=tr,
        k_min=su.stiffness.k_min,
        k_max=su.stiffness.k_max,
        rate_max=su.stiffness.rate_max,
        rate_penalty=su.stiffness.rate_penalty,
        k_start=su.stiffness.k_start,
        ipopt=library_ipopt(su),
    )


def library_ipopt(su: Setup, extra: dict | None = None) -> dict:
    """The Ipopt options a library solve runs with: DEFAULT_IPOPT, the problem file's."""
    return DEFAULT_IPOPT | su.ipopt | dict(extra or {})


def _options(design, su, n, tr, repeat, ours):
    """The library solve with Ipopt's defaults of the three step options and with
    SAFE_STEP; a variant the library already runs with reuses ``ours``."""
    out = {}
    for name, extra in (("ipopt_default", IPOPT_DEFAULT_STEP), ("safe", SAFE_STEP)):
        if library_ipopt(su, extra) == library_ipopt(su):
            out[name] = ours
        else:
            out[name] = _ours(design, su, n, tr, repeat, su.ipopt | extra)
    d, s = out["ipopt_default"], out["safe"]
    out["objective_diff_J"] = s["objective_J"] - d["objective_J"]
    out["same_iterations"] = s["iterations"] == d["iterations"]
    out["confirmed"] = bool(
        out["same_iterations"]
        and abs(out["objective_diff_J"]) < SAFE_OBJECTIVE_TOL_J
        and d["status"] == s["status"] == "Solve_Succeeded"
    )
    return out


def _multistart(su, n, starts, amps=(0.1, 0.3, 1.0)):
    """The antagonistic ``positive`` optimum (Hermite-Simpson) from the builder's guess
    and from ``starts - 1`` deterministic perturbations of it: x0 + amp * N(0, 1) in the
    NLP's scaled variables (order one), seeds 1, 2, ..., amp cycling through ``amps``,
    clipped to the bounds."""
    built = build_problem(_spec("antagonistic", n, su), su.traj, su.model, profile=su.prof)
    rows = []
    for seed in range(starts):
        amp = 0.0 if seed == 0 else amps[(seed - 1) % len(amps)]
        rng = np.random.default_rng(seed)
        x0 = np.clip(built.x0 + amp * rng.standard_normal(built.x0.size), built.lbx, built.ubx)
        res = solve(replace(built, x0=x0, _outputs=None), ipopt_options=su.ipopt)
        rows.append(
            {
                "kind": "multistart",
                "design": "antagonistic",
                "transcription": "hermite-simpson",
                "N": n,
                "seed": seed,
                "amplitude": amp,
                "iterations": res.iterations,
                "objective_J": res.energy_J,
                "status": res.status,
                "solve_s": res.solve_time_s,
            }
        )
    return rows


SWEEP_MODES = ("cold", "warm", "reused", "reused+warm")


def _sweep(design, su, n, values, repeat):
    """A sweep over the ball mass (Hermite-Simpson): each point built and solved from the
    builder's guess (cold), warm-started from the previous point (warm), built with its
    data as parameters and solved by the solver of the first point (reused: one nlpsol
    setup per structure, vsaopt.ocp.cache), or both. Each mode's wall time is the min of
    ``repeat`` sweeps, each from an empty cache; objectives are compared with cold's."""
    spec = _spec(design, n, su)
    models = [replace(su.model, body=replace(su.model.body, m_ball=m)) for m in values]
    rows, cold = [], None
    for mode in SWEEP_MODES:
        best = None
        for _ in range(repeat):
            cache = SolverCache() if mode.startswith("reused") else None
            prev, res = None, []
            t0 = time.perf_counter()
            for model in models:
                built = build_problem(
                    spec, su.traj, model, profile=su.prof, parametric=cache is not None
                )
                warm = prev if mode.endswith("warm") else None
                prev = solve(built, ipopt_options=su.ipopt, cache=cache, warm_start=warm)
                res.append(prev)
            wall = time.perf_counter() - t0
            if best is None or wall < best[0]:
                best = (wall, res, cache)
        wall, res, cache = best
        if mode == "cold":
            cold = res
        rows.append(
            {
                "design": design,
                "transcription": spec.transcription,
                "N": n,
                "mode": mode,
                "points": len(res),
                "wall_s": wall,
                "points_per_s": len(res) / wall,
                "iterations": [r.iterations for r in res],
                "all_succeeded": all(r.success for r in res),
                "max_objective_diff_J": max(
                    abs(r.energy_J - c.energy_J) for r, c in zip(res, cold, strict=True)
                ),
                "same_iterations_as_cold": [r.iterations for r in res]
                == [c.iterations for c in cold],
                "cache_hits": cache.hits if cache else 0,
                "cache_misses": cache.misses if cache else 0,
                "repeats": repeat,
            }
        )
    return rows


#: Issue 14, item 6: wall-time targets of whole commands [s].
TARGET_PAPER_BASELINE_S = 0.7
TARGET_OPTIMAL_STIFFNESS_S = 8.0
#: ... and sweep-throughput's points/s on 2 workers against "today's": 3.777 (cold) and
#: 5.023 (warm start), results/sweeps/sweep-throughput/throughput.md at commit 4a9a33b,
#: when the issue was taken up (the reference of the target, not an expected output).
TODAY_POINTS_PER_S = {"cold": 3.777, "warm": 5.023}
TARGET_THROUGHPUT_FACTOR = 3.0
#: (name, vsaopt arguments, runs): the commands timed; the variants switch parts off to
#: show what each costs.
COMMANDS = (
    ("startup", ["list"], 3),
    ("paper-baseline", ["solve", "paper-baseline", "--no-figures"], 3),
    (
        "paper-baseline, no reading map",
        ["solve", "paper-baseline", "--no-figures", "--set", "evaluation.readings=false"],
        3,
    ),
    (
        "paper-baseline, no reading map, no OCP confirmation",
        [
            "solve",
            "paper-baseline",
            "--no-figures",
            "--set",
            "evaluation.readings=false",
            "--set",
            "ocp.confirm_baseline=false",
        ],
        3,
    ),
    ("optimal-stiffness", ["solve", "optimal-stiffness"], 1),
    (
        "optimal-stiffness, no studies",
        ["solve", "optimal-stiffness", "--set", "ocp.studies=false"],
        1,
    ),
)
#: (workers, warm start, reused solvers) of the sweep-throughput measurement.
THROUGHPUT_CONFIGS = ((2, False, False), (2, True, False), (2, False, True), (2, True, True))


def time_command(args: list[str], runs: int, out: Path) -> float:
    """Min wall time [s] of ``vsaopt ARGS --out OUT`` (solve) or ``vsaopt ARGS`` over runs."""
    import shutil
    import subprocess

    exe = shutil.which("vsaopt", path=str(Path(sys.executable).parent)) or "vsaopt"
    argv = [exe, *args] + (["--out", str(out)] if args[0] == "solve" else [])
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    return best


def _commands() -> dict:
    """Wall times of COMMANDS and sweep-throughput's points/s (THROUGHPUT_CONFIGS)."""
    import tempfile

    from vsaopt.run.sweeps import load_sweep, measure_throughput

    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, args, n in COMMANDS:
            wall = time_command(args, n, Path(tmp) / "out")
            runs.append(
                {"name": name, "command": "vsaopt " + " ".join(args), "runs": n, "wall_s": wall}
            )
        sw = load_sweep("sweep-throughput")
        tp = measure_throughput(sw, Path(tmp), configs=THROUGHPUT_CONFIGS)
    return {"runs": runs, "throughput": tp}


def _mode(r: dict) -> str:
    return "warm" if r["warm_start"] else "cold"


def _command_targets(commands: dict) -> list[str]:
    """The command targets of item 6, met or not, and what limits each (measured)."""
    if not commands:
        return ["- Command targets not measured in this run (--no-commands)."]
    t = {r["name"]: r["wall_s"] for r in commands["runs"]}
    pb, full = t["paper-baseline"], t["optimal-stiffness"]
    no_map = t["paper-baseline, no reading map"]
    bare = t["paper-baseline, no reading map, no OCP confirmation"]
    no_studies = t["optimal-stiffness, no studies"]
    pb_ok = "met" if pb <= TARGET_PAPER_BASELINE_S else "NOT met"
    os_ok = "met" if full <= TARGET_OPTIMAL_STIFFNESS_S else "NOT met"
    lines = [
        f"- `vsaopt solve paper-baseline --no-figures`: {pb:.2f} s (min of 3; target <= "
        f"{TARGET_PAPER_BASELINE_S} s: {pb_ok}). What it is made of: the reading map "
        f"{pb - no_map:.2f} s (the run without it, `--set evaluation.readings=false`, "
        f"{no_map:.2f} s), the two baseline OCPs {no_map - bare:.2f} s (without them too, "
        f"`ocp.confirm_baseline=false`, {bare:.2f} s), of which starting Python and "
        f"importing vsaopt (`vsaopt list`) {t['startup']:.2f} s.",
        f"- `vsaopt solve optimal-stiffness` (full): {full:.1f} s (one run; target <= "
        f"{TARGET_OPTIMAL_STIFFNESS_S:g} s: {os_ok}); without the studies "
        f"(`ocp.studies=false`) {no_studies:.1f} s: the baseline-agreement and convergence "
        f"studies cost {full - no_studies:.1f} s.",
    ]
    cen = commands.get("census")
    if cen:
        lines.append(
            f"- Its OCPs, studies included (in one process, no files written, "
            f"{cen['wall_s']:.1f} s): {cen['solves']} solves of "
            f"{cen['structures']} distinct structures, so reused solvers could save at most "
            f"{cen['solves'] - cen['structures']} setups; nlpsol setups {cen['setup_s']:.1f} s, "
            f"Ipopt {cen['solve_s']:.1f} s, builds {cen['build_s']:.1f} s."
        )
    for r in commands["throughput"]:
        ref = TODAY_POINTS_PER_S[_mode(r)]
        ratio = r["points_per_s"] / ref
        ok = "met" if ratio >= TARGET_THROUGHPUT_FACTOR else "NOT met"
        reuse = ", reused solvers" if r["reuse_solvers"] else ""
        lines.append(
            f"- `sweep-throughput`, {r['workers']} workers, {_mode(r)}{reuse}: "
            f"{r['points_per_s']:.2f} points/s, x{ratio:.2f} today's {ref} {_mode(r)} "
            f"(target >= {TARGET_THROUGHPUT_FACTOR:g}x: {ok}; "
            f"{r['iterations_per_point']:.0f} Ipopt iterations per point)."
        )
    by = {(_mode(r), r["reuse_solvers"]): r for r in commands["throughput"]}
    if {("cold", False), ("warm", False)} <= by.keys():
        c, w = by[("cold", False)], by[("warm", False)]
        line = (
            f"- Warm start cuts Ipopt's iterations "
            f"x{w['ipopt_iterations'] / c['ipopt_iterations']:.2f} but raises points/s only "
            f"x{w['points_per_s'] / c['points_per_s']:.2f}."
        )
        if {("cold", True), ("warm", True)} <= by.keys():
            line += (
                " Reused solvers: "
                f"x{by[('cold', True)]['points_per_s'] / c['points_per_s']:.2f} cold, "
                f"x{by[('warm', True)]['points_per_s'] / w['points_per_s']:.2f} warm."
            )
        lines.append(line)
    sp = {r["reuse_solvers"]: r for r in commands.get("sweep_point", [])}
    if False in sp:
        p = sp[False]
        build, setup, ipopt = (p[f"{k}_per_point"] for k in ("build_s", "setup_s", "solve_s"))
        floor = p["point_s"] - build - setup
        rest = floor - ipopt
        lines.append(
            f"- What limits the sweep (a point of sweep-throughput in one process, warm "
            f"start, {p['points']} points): {p['point_s']:.3f} s per point, of which "
            f"{p['solves_per_point']:.0f} OCP builds {build:.3f} s, their nlpsol setups "
            f"{setup:.3f} s and Ipopt {ipopt:.3f} s; the rest, {rest:.3f} s, "
            "is the closed forms, re-evaluations and validity checks. With no build and no "
            f"setup at all a point would still take {floor:.3f} s: points/s could rise "
            f"x{p['point_s'] / floor:.2f} at most on the same work."
        )
    if True in sp and False in sp:
        q, p = sp[True], sp[False]
        lines.append(
            f"- With reused solvers ({q['structures']} structures serve all "
            f"{q['points']} points): nlpsol setups {q['setup_s_per_point']:.3f} s per point "
            f"(against {p['setup_s_per_point']:.3f}), builds {q['build_s_per_point']:.3f} s "
            f"(parametric; against {p['build_s_per_point']:.3f}), "
            f"{q['point_s']:.3f} s per point (x{p['point_s'] / q['point_s']:.2f} points/s). "
            "A hit saves the setup, not the build: the build is also the pass that computes "
            "the point's numbers (parameters, guess, bounds)."
        )
    return lines


MULTISTART_CLUSTER_J = 1e-4
"""Two local optima closer than this [J] count as the same."""


def _clusters(rows: list[dict]) -> list[dict]:
    """Distinct optima among the successful starts: (objective, count, seeds)."""
    ok = sorted(
        (r for r in rows if r["status"] == "Solve_Succeeded"), key=lambda r: r["objective_J"]
    )
    out: list[dict] = []
    for r in ok:
        if out and r["objective_J"] - out[-1]["objective_J"] < MULTISTART_CLUSTER_J:
            out[-1]["count"] += 1
            out[-1]["seeds"].append(r["seed"])
        else:
            out.append({"objective_J": r["objective_J"], "count": 1, "seeds": [r["seed"]]})
    for c in out:
        c["seeds"].sort()
    return out


def _fast_sx(design, su, n, repeat):
    """The library's build with CasADi's own SX operators and with vsaopt.core.fast_sx (the
    same NLP, bit for bit: tests/test_fast_sx.py), min of ``repeat`` builds each."""
    spec = _spec(design, n, su)

    def best() -> float:
        return min(
            build_problem(spec, su.traj, su.model, profile=su.prof).build_time_s
            for _ in range(repeat)
        )

    with plain_casadi_operators():
        plain = best()
    return {"design": design, "n": n, "plain_build_s": plain, "fast_build_s": best()}


@contextmanager
def census():
    """Every OCP solve inside, recorded by vsaopt.ocp.solve (its build, nlpsol setup and
    Ipopt times, and its structure key): yields the list of records."""
    import importlib

    from vsaopt.ocp.cache import structure_key

    solve_mod = importlib.import_module("vsaopt.ocp.solve")  # the module, not vsaopt.ocp.solve()

    runs: list[dict] = []
    read, make = solve_mod.read_result, solve_mod.make_solver

    def make_solver(built, **kw):
        opts = solve_mod.solver_options(
            ipopt_options=kw.get("ipopt_options"), warm=kw.get("warm", False)
        )
        t0 = time.perf_counter()
        key = structure_key(built.nlp, opts)
        runs.append({"key": key, "n": built.spec.n, "key_s": time.perf_counter() - t0})
        return make(built, **kw)

    def read_result(built, x, sol=None, **kw):
        if runs and "solve_s" not in runs[-1] and "solve_time" in kw:
            # solve() times make_solver as its setup: the census's own key is not the run's
            setup = kw["build_time"] - built.build_time_s - runs[-1]["key_s"]
            runs[-1] |= {"build_s": built.build_time_s, "setup_s": setup}
            runs[-1]["solve_s"] = kw["solve_time"]
        return read(built, x, sol, **kw)

    solve_mod.read_result, solve_mod.make_solver = read_result, make_solver
    try:
        yield runs
    finally:
        solve_mod.read_result, solve_mod.make_solver = read, make


def _sums(runs: list[dict]) -> dict:
    keys = [r["key"] for r in runs]
    return {
        "solves": len(runs),
        "structures": len(set(keys)),
        "build_s": sum(r["build_s"] for r in runs),
        "setup_s": sum(r["setup_s"] for r in runs),
        "solve_s": sum(r["solve_s"] for r in runs),
    }


def _problem_census(name: str = "optimal-stiffness") -> dict:
    """`vsaopt solve NAME` in this process, its studies included (no files written): its
    OCP solves, how many distinct structures they have (what reused solvers could share)
    and where the time goes."""
    from vsaopt.run.runner import run_problem

    prob = load_problem(name)
    t0 = time.perf_counter()
    with census() as runs:
        run_problem(prob, studies=True)
    return {"problem": name, "wall_s": time.perf_counter() - t0} | _sums(runs)


def _sweep_point_census(points: int = 10, reuse: bool = False) -> dict:
    """Points of sweep-throughput solved in this process as a worker solves them (warm
    start along the chain): per point, its builds, nlpsol setups and Ipopt solves, and
    the rest (closed forms, re-evaluations, validity). The first two points are not
    counted (the solvers of a reused cache are made there)."""
    from vsaopt.run.sweeps import load_sweep, with_reuse

    sw = with_reuse(load_sweep("sweep-throughput"), reuse)
    warm, wall = None, 0.0
    with census() as runs:
        for i, pt in enumerate(sw.points[: points + 2]):
            if i == 2:
                runs.clear()
            t0 = time.perf_counter()
            warm = solve_point(sw.name, pt.settings, warm)["warm"]
            wall += time.perf_counter() - t0 if i >= 2 else 0.0
    s = _sums(runs)
    per = {k: s[k] / points for k in ("build_s", "setup_s", "solve_s")}
    return (
        {"points": points, "reuse_solvers": reuse, "point_s": wall / points}
        | {f"{k}_per_point": v for k, v in per.items()}
        | {"solves_per_point": s["solves"] / points, "structures": s["structures"]}
    )


def _jit(design, su, n):
    spec = _spec(design, n, su)
    built = build_problem(spec, su.traj, su.model, profile=su.prof)
    plain = solve(built, ipopt_options=su.ipopt)
    jit = solve(built, ipopt_options=su.ipopt, jit=True, jit_flags=("-O1",))
    return {
        "design": design,
        "n": n,
        "plain_build_s": plain.build_time_s,
        "plain_solve_s": plain.solve_time_s,
        "jit_build_s": jit.build_time_s,
        "jit_solve_s": jit.solve_time_s,
        "iterations": jit.iterations,
        "same_objective": abs(jit.energy_J - plain.energy_J) < 1e-9 * abs(plain.energy_J),
    }


def _breakdown(design, su, n, tr):
    """Where one build + solve spends its time: build_problem, nlpsol's setup (derivative
    functions), the NLP function evaluations (CasADi's timers) and Ipopt's own work
    (the KKT factorisations and solves), per iteration."""
    t0 = time.perf_counter()
    built = build_problem(_spec(design, n, su, tr), su.traj, su.model, profile=su.prof)
    t1 = time.perf_counter()
    solver = make_solver(built, ipopt_options=su.ipopt)
    t2 = time.perf_counter()
    solver(x0=built.x0, lbx=built.lbx, ubx=built.ubx, lbg=built.lbg, ubg=built.ubg)
    t3 = time.perf_counter()
    st = solver.stats()
    t_fun = sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))
    return {
        "design": design,
        "transcription": tr,
        "n": n,
        "build_s": t1 - t0,
        "setup_s": t2 - t1,
        "solve_s": t3 - t2,
        "functions_s": t_fun,
        "ipopt_s": t3 - t2 - t_fun,
        "iterations": int(st["iter_count"]),
        "status": str(st["return_status"]),
    }


def _tolerance(design, su, n, tols):
    """Iterations and objective against Ipopt's tol (Hermite-Simpson): how much of the
    solve is the final polishing."""
    built = build_problem(_spec(design, n, su), su.traj, su.model, profile=su.prof)
    rows = []
    for tol in tols:
        res = solve(built, ipopt_options=su.ipopt | {"tol": tol})
        rows.append(
            {
                "design": design,
                "n": n,
                "tol": tol,
                "iterations": res.iterations,
                "solve_s": res.solve_time_s,
                "objective_J": res.energy_J,
                "status": res.status,
            }
        )
    return rows


def _warm(design, su, n, change):
    """Solve, change one setting (a sweep step), re-solve cold and warm."""
    spec = _spec(design, n, su)
    first = solve(build_problem(spec, su.traj, su.model, profile=su.prof), ipopt_options=su.ipopt)
    if change == "m_ball 0.15 -> 0.16 kg":
        new_spec, model = spec, replace(su.model, body=replace(su.model.body, m_ball=0.16))
    elif change == "rate_max 5e4 -> 4.5e4 Nm/rad/s":
        new_spec, model = replace(spec, stiffness=replace(su.stiffness, rate_max=4.5e4)), su.model
    else:
        new_spec, model = replace(spec, stiffness=replace(su.stiffness, k_max=540.0)), su.model
    built = build_problem(new_spec, su.traj, model, profile=su.prof)
    cold = solve(built, ipopt_options=su.ipopt)
    warm = solve(built, ipopt_options=su.ipopt, warm_start=first)
    return {
        "design": design,
        "change": change,
        "n": n,
        "cold_iterations": cold.iterations,
        "warm_iterations": warm.iterations,
        "cold_solve_s": cold.solve_time_s,
        "warm_solve_s": warm.solve_time_s,
        "warm_status": warm.status,
        "objective_diff_J": warm.energy_J - cold.energy_J,
    }


def _case_line(tr, design, n, ours, hand, opts, structured=None) -> dict:
    """The machine-readable line of one case (printed as JSON)."""
    keys = ("build_s", "setup_s", "solve_s", "total_s", "iterations", "objective_J", "status")
    extra = {"structured": {k: structured[k] for k in keys}} if structured else {}
    return {
        **extra,
        "kind": "case",
        "design": design,
        "transcription": tr,
        "N": n,
        "n_intervals": ours["n_intervals"],
        **{k: ours[k] for k in keys},
        "hand": {k: hand[k] for k in keys},
        "ipopt_default": {k: opts["ipopt_default"][k] for k in keys},
        "safe": {k: opts["safe"][k] for k in keys},
        "safe_confirmed": opts["confirmed"],
    }


def _emit(kind: str, row: dict) -> None:
    print(json.dumps({"kind": kind, **row}), flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/benchmarks")
    ap.add_argument("--ns", type=int, nargs="+", default=[200, 400, 800, 1600])
    ap.add_argument("--designs", nargs="+", default=["antagonistic", "serial"])
    ap.add_argument("--transcriptions", nargs="+", default=["hermite-simpson", "trapezoidal"])
    ap.add_argument("--repeat", type=int, default=3, help="timings: min of this many runs")
    ap.add_argument("--jit-n", type=int, default=40)
    ap.add_argument("--no-jit", action="store_true")
    ap.add_argument("--detail-n", type=int, default=400, help="N of the time breakdown")
    ap.add_argument("--multistart-n", type=int, default=200)
    ap.add_argument("--warm-n", type=int, default=200, help="N of the warm-start section")
    ap.add_argument("--sweep-n", type=int, default=400, help="N of the sweep throughput")
    ap.add_argument(
        "--sweep-masses",
        type=float,
        nargs="+",
        default=[0.10, 0.12, 0.14, 0.16, 0.18, 0.20],
        help="ball masses [kg] of the sweep (0: no sweep)",
    )
    ap.add_argument("--starts", type=int, default=10, help="multi-start: starts (0: none)")
    ap.add_argument(
        "--cases-only", action="store_true", help="only the cases (no warm/JIT/... sections)"
    )
    ap.add_argument(
        "--no-commands",
        action="store_true",
        help="skip the command targets (vsaopt solve paper-baseline / optimal-stiffness, the "
        "sweep-throughput sweep on 2 workers; about 3 min)",
    )
    args = ap.parse_args(argv)
    su = _setup()
    rows = []
    for tr in args.transcriptions:
        for design in args.designs:
            for n in args.ns:
                rep = args.repeat if n <= 400 else 1
                ours = _ours(design, su, n, tr, rep)
                hand = _hand(design, su, n, tr, rep)
                opts = _options(design, su, n, tr, rep, ours)
                struct = _ours(design, su, n, tr, rep, structured=True)
                rows.append(
                    {
                        "transcription": tr,
                        "design": design,
                        "n": n,
                        "ours": ours,
                        "hand": hand,
                        "options": opts,
                        "structured": struct,
                    }
                )
                line = _case_line(tr, design, n, ours, hand, opts, struct)
                print(json.dumps(line), flush=True)
    warm, jit, breakdown, tols, multi, sweep, fastsx = [], [], [], [], [], [], []
    if not args.cases_only:
        changes = (
            "m_ball 0.15 -> 0.16 kg",
            "rate_max 5e4 -> 4.5e4 Nm/rad/s",
            "k_max 549 -> 540 Nm/rad",
        )
        warm = [_warm(d, su, args.warm_n, c) for d in args.designs for c in changes]
        for w in warm:
            _emit("warm_start", w)
        if not args.no_jit:
            jit = [_jit(d, su, args.jit_n) for d in args.designs]
        for j in jit:
            _emit("jit", j)
        breakdown = [
            _breakdown(d, su, args.detail_n, tr) for tr in args.transcriptions for d in args.designs
        ]
        for b in breakdown:
            _emit("breakdown", b)
        fastsx = [_fast_sx(d, su, args.detail_n, args.repeat) for d in args.designs]
        for r in fastsx:
            _emit("fast_sx", r)
        tols = [r for d in args.designs for r in _tolerance(d, su, args.detail_n, TOLS)]
        for r in tols:
            _emit("tolerance", r)
        if args.starts > 0 and "antagonistic" in args.designs:
            multi = _multistart(su, args.multistart_n, args.starts)
        for m in multi:
            print(json.dumps(m), flush=True)
        if any(args.sweep_masses):
            sweep = [
                r
                for d in args.designs
                for r in _sweep(d, su, args.sweep_n, args.sweep_masses, args.repeat)
            ]
        for r in sweep:
            _emit("sweep", r)
    commands: dict = {}
    if not args.cases_only and not args.no_commands:
        commands = _commands()
        commands["census"] = _problem_census("optimal-stiffness")
        _emit("census", commands["census"])
        commands["sweep_point"] = [_sweep_point_census(reuse=r) for r in (False, True)]
        for r in commands["sweep_point"]:
            _emit("sweep_point", r)
        for r in commands["runs"]:
            _emit("command", r)
        for r in commands["throughput"]:
            _emit("sweep_throughput", r)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {
        "machine": platform.platform(),
        "python": platform.python_version(),
        "processor": platform.processor(),
        "cpus": os.cpu_count(),
        "load_average": os.getloadavg(),
        "release_speed_rad_s": su.release_speed,
        "problem": "optimal-stiffness",
        "ipopt": su.ipopt,
        "library_ipopt": library_ipopt(su),
        "repeat": args.repeat,
    }
    multistart = {"rows": multi, "optima": _clusters(multi)} if multi else {}
    (out / "bench_ocp.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "warm_start": warm,
                "jit": jit,
                "breakdown": breakdown,
                "fast_sx": fastsx,
                "tolerance": tols,
                "multistart": multistart,
                "sweep": sweep,
                "commands": commands,
                "meta": meta,
            },
            indent=2,
        )
        + "\n"
    )
    (out / "bench_ocp.md").write_text(
        _markdown(rows, warm, jit, breakdown, tols, multistart, sweep, meta, commands, fastsx)
    )
    return 0


TOLS = (1e-9, 1e-8, 1e-7, 1e-6)
LINEAR_EXPONENT = 1.2


TARGET_ANTAGONISTIC_S = 0.35
"""Issue 14, item 6: antagonistic Hermite-Simpson N = 400, build + setup + solve [s]."""
HAND_NOISE = 1.05
"""'no slower than hand-written' allows 5 % of timing noise."""


def _time_exponent(sel: dict) -> float:
    """Least-squares slope of log(build + setup + solve time) against log(N)."""
    ns = sorted(sel)
    x = np.log(np.array(ns, float))
    y = np.log([sel[n]["ours"]["total_s"] for n in ns])
    return float(np.polyfit(x, y, 1)[0])


def _markdown(
    rows, warm, jit, breakdown, tols, multistart, sweep, meta, commands=None, fastsx=()
) -> str:
    lines = [
        "# Optimal-stiffness OCP benchmark (`positive`, stiffness free, throw imposed)",
        "",
        f"Machine: {meta['machine']}, {meta['cpus']} CPUs (shared; load average "
        f"{meta['load_average'][0]:.2f} at the end), Python {meta['python']}. Every timing "
        f"is the minimum of {meta['repeat']} runs for N <= 400, one run above; timings on a "
        "shared machine are noisy (a few tens of %). Generated by tests/benchmarks/bench_ocp.py "
        f"with the settings of problems/{meta['problem']}.toml (its throw, release speed "
        f"{meta['release_speed_rad_s']:.6g} rad/s, stiffness bounds, Ipopt tol "
        f"{meta['ipopt']['tol']:g}). Library and hand-written script run with the same Ipopt "
        f"options ({_fmt_opts(meta['library_ipopt'])}) and nlpsol's no_nlp_grad. build = the "
        "symbolic NLP, setup = nlpsol (derivative generation), solve = Ipopt.",
        "",
        "| transcription | design | N | build [s] | setup [s] | solve [s] | total [s] | "
        "iterations | objective [J] | hand build [s] | hand setup [s] | hand solve [s] | "
        "hand total [s] | hand iterations | hand objective [J] |",
        "|" + "---|" * 15,
    ]
    for r in rows:
        o, h = r["ours"], r["hand"]
        lines.append(
            f"| {r['transcription']} | {r['design']} | {o['n_intervals']} | {o['build_s']:.3f} "
            f"| {o['setup_s']:.3f} | {o['solve_s']:.3f} | {o['total_s']:.3f} | "
            f"{o['iterations']} | {o['objective_J']:.4f} | {h['build_s']:.3f} | "
            f"{h['setup_s']:.3f} | {h['solve_s']:.3f} | {h['total_s']:.3f} | "
            f"{h['iterations']} | {h['objective_J']:.4f} |"
        )
    lines += _structured_section(rows)
    lines += ["", "## Targets (issue 14, item 6; measured above)", ""]
    for tr in dict.fromkeys(r["transcription"] for r in rows):
        for design in dict.fromkeys(r["design"] for r in rows):
            sel = {r["n"]: r for r in rows if r["transcription"] == tr and r["design"] == design}
            if 400 in sel and tr == "hermite-simpson" and design == "antagonistic":
                o = sel[400]["ours"]
                tot = o["total_s"]
                ok = "met" if tot <= TARGET_ANTAGONISTIC_S else "NOT met"
                lines.append(
                    f"- {tr}, {design}, N = 400: build + setup + solve {tot:.3f} s "
                    f"(target <= {TARGET_ANTAGONISTIC_S} s: {ok}): build {o['build_s']:.3f}, "
                    f"setup {o['setup_s']:.3f}, solve {o['solve_s']:.3f} s for "
                    f"{o['iterations']} iterations ({1e3 * o['solve_s'] / o['iterations']:.1f} "
                    "ms each); the solve alone is "
                    f"{'within' if o['solve_s'] <= TARGET_ANTAGONISTIC_S else 'beyond'} the "
                    "target (Ipopt's own share: 'Where the time goes')."
                )
            for n, r in sorted(sel.items()):
                o, h = r["ours"], r["hand"]
                ok = "met" if o["total_s"] <= HAND_NOISE * h["total_s"] else "NOT met"
                ratio = o["total_s"] / h["total_s"]
                lines.append(
                    f"- {tr}, {design}, N = {n}: {o['total_s']:.3f} s against the fair "
                    f"hand-written script's {h['total_s']:.3f} s (x{ratio:.2f}; "
                    f"target no slower, 5 % noise allowed: {ok})."
                )
            if 200 in sel and 1600 in sel:
                i0, i1 = sel[200]["ours"]["iterations"], sel[1600]["ours"]["iterations"]
                ok = "met" if i1 <= 2 * i0 else "NOT met"
                lines.append(
                    f"- {tr}, {design}: iterations N=200 -> 1600: {i0} -> {i1} "
                    f"(x{i1 / i0:.2f}; target <= 2x: {ok})."
                )
            if len(sel) >= 3:
                p = _time_exponent(sel)
                lines.append(
                    f"- {tr}, {design}: build+solve time ~ N^{p:.2f} over N = "
                    f"{min(sel)} .. {max(sel)} (build + setup + solve, least squares in "
                    f"log-log; 'close to linear' taken as an exponent <= {LINEAR_EXPONENT}: "
                    f"{'met' if p <= LINEAR_EXPONENT else 'NOT met'})."
                )
    lines += _command_targets(commands or {})
    lines += _options_section(rows, meta)
    lines += _multistart_section(multistart)
    lines += _sweep_section(sweep)
    lines += [
        "",
        "## Warm start (a sweep step: one setting changed, re-solved cold and warm "
        f"from the previous optimum, Hermite-Simpson, N = {warm[0]['n'] if warm else 200})",
        "",
        "| design | change | cold iterations | warm iterations | cold solve [s] | "
        "warm solve [s] | objective difference [J] |",
        "|---|---|---|---|---|---|---|",
    ]
    for w in warm:
        lines.append(
            f"| {w['design']} | {w['change']} | {w['cold_iterations']} | "
            f"{w['warm_iterations']} | "
            f"{w['cold_solve_s']:.3f} | {w['warm_solve_s']:.3f} | "
            f"{w['objective_diff_J']:.2e} |"
        )
    if jit:
        lines += [
            "",
            "## JIT (CasADi jit, shell compiler, gcc -O1)",
            "",
            "| design | N | plain build [s] | plain solve [s] | "
            "JIT build (incl. compile) [s] | JIT solve [s] | same objective |",
            "|---|---|---|---|---|---|---|",
        ]
        for j in jit:
            lines.append(
                f"| {j['design']} | {j['n']} | {j['plain_build_s']:.3f} | "
                f"{j['plain_solve_s']:.3f} | {j['jit_build_s']:.2f} | "
                f"{j['jit_solve_s']:.3f} | {j['same_objective']} |"
            )
    lines += [
        "",
        f"## Where the time goes (N = {breakdown[0]['n'] if breakdown else '-'}, one run)",
        "",
        "| transcription | design | build [s] | nlpsol setup [s] | solve [s] | "
        "function evaluations [s] | Ipopt's own [s] | iterations | per iteration [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for b in breakdown:
        lines.append(
            f"| {b['transcription']} | {b['design']} | {b['build_s']:.3f} | {b['setup_s']:.3f} "
            f"| {b['solve_s']:.3f} | {b['functions_s']:.3f} "
            f"({100 * b['functions_s'] / b['solve_s']:.0f} %) | {b['ipopt_s']:.3f} | "
            f"{b['iterations']} | {1e3 * b['solve_s'] / max(b['iterations'], 1):.2f} |"
        )
    hs = [b for b in breakdown if b["transcription"] == "hermite-simpson"]
    if hs:
        share = max(b["functions_s"] / b["solve_s"] for b in hs)
        lines += [
            "",
            f"Function evaluations are at most {100 * share:.0f} % of a Hermite-Simpson "
            "solve: that bounds what JIT-compiled functions could save. Ipopt's own work "
            "(MUMPS factorisations of the KKT system, more than one per iteration when "
            "the Hessian needs regularisation) is the rest.",
        ]
    lines += _fast_sx_section(fastsx)
    lines += [
        "",
        f"## Ipopt tolerance (Hermite-Simpson, N = {tols[0]['n'] if tols else '-'})",
        "",
        f"The problem files use tol = {meta['ipopt']['tol']:g} (`ocp.ipopt_tol`), the library "
        f"default (vsaopt.ocp.solve.DEFAULT_IPOPT) is {DEFAULT_IPOPT['tol']:g}; differences "
        f"are from the tightest, {TOLS[0]:g}.",
        "",
        "| design | tol | iterations | solve [s] | objective [J] | difference [J] |",
        "|---|---|---|---|---|---|",
    ]
    for r in tols:
        ref = next(q for q in tols if q["design"] == r["design"] and q["tol"] == TOLS[0])
        lines.append(
            f"| {r['design']} | {r['tol']:.0e} | {r['iterations']} | {r['solve_s']:.3f} | "
            f"{r['objective_J']:.6f} | {r['objective_J'] - ref['objective_J']:.2e} |"
        )
    return "\n".join(lines) + "\n"


def _fast_sx_section(fastsx) -> list[str]:
    """The build with CasADi's own SX operators against vsaopt.core.fast_sx's direct calls."""
    if not fastsx:
        return []
    lines = [
        "",
        f"## SX arithmetic (vsaopt.core.fast_sx; Hermite-Simpson, N = {fastsx[0]['n']})",
        "",
        "build_problem with CasADi's own SX operators (SWIG's overload resolution on every "
        "+ - * /) and with the direct SX.binary calls the library installs; the NLPs are the "
        "same bit for bit (tests/test_fast_sx.py). The hand-written script above is built "
        "with CasADi's own operators.",
        "",
        "| design | build, CasADi's operators [s] | build, direct calls [s] | ratio |",
        "|---|---|---|---|",
    ]
    for r in fastsx:
        lines.append(
            f"| {r['design']} | {r['plain_build_s']:.3f} | {r['fast_build_s']:.3f} | "
            f"{r['fast_build_s'] / r['plain_build_s']:.2f} |"
        )
    return lines


def _structured_section(rows) -> list[str]:
    """The library with its derivatives by structure (vsaopt.ocp.structured, opt-in)
    against its default (nlpsol's own), the same cases."""
    sel = [r for r in rows if r.get("structured")]
    if not sel:
        return []
    lines = [
        "",
        "## Derivatives by structure (`build_problem(..., structured=True)`, opt-in)",
        "",
        "The same cases with nlpsol's grad_f / jac_g / hess_lag from vsaopt.ocp.structured "
        "(one template per cluster of rows, mapped and scattered) instead of CasADi's "
        "derivative generation: build includes the twin build and the templates.",
        "",
        "| transcription | design | N | build [s] | setup [s] | solve [s] | total [s] | "
        "iterations | objective [J] | default total [s] | same iterations |",
        "|" + "---|" * 11,
    ]
    for r in sel:
        o, d = r["structured"], r["ours"]
        lines.append(
            f"| {r['transcription']} | {r['design']} | {d['n_intervals']} | {o['build_s']:.3f} "
            f"| {o['setup_s']:.3f} | {o['solve_s']:.3f} | {o['total_s']:.3f} | "
            f"{o['iterations']} | {o['objective_J']:.4f} | {d['total_s']:.3f} | "
            f"{'yes' if o['iterations'] == d['iterations'] else 'no'} |"
        )
    return lines


def _fmt_opts(ip: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in ip.items() if k not in ("print_level", "sb"))


def _options_section(rows, meta) -> list[str]:
    """Ipopt's defaults of the step options against SAFE_STEP, per case."""
    if not rows:
        return []
    lines = [
        "",
        "## Safe Ipopt options",
        "",
        f"Ipopt's defaults ({_fmt_opts(IPOPT_DEFAULT_STEP)}) against the candidates "
        f"({_fmt_opts(SAFE_STEP)}), everything else as above. Confirmed on a case: same "
        f"iterations, both Solve_Succeeded, |objective difference| < {SAFE_OBJECTIVE_TOL_J:g} J. "
        f"The library runs with: {_fmt_opts(meta['library_ipopt'])} (Ipopt's defaults of the "
        f"three). {SAFE_STEP_VERDICT}",
        "",
        "| transcription | design | N | iterations default / safe | objective default [J] | "
        "difference [J] | solve default [s] | solve safe [s] | solve ratio | confirmed |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        o = r["options"]
        d, s = o["ipopt_default"], o["safe"]
        lines.append(
            f"| {r['transcription']} | {r['design']} | {d['n_intervals']} | {d['iterations']} / "
            f"{s['iterations']} | {d['objective_J']:.6f} | {o['objective_diff_J']:.1e} | "
            f"{d['solve_s']:.3f} | {s['solve_s']:.3f} | {s['solve_s'] / d['solve_s']:.2f} | "
            f"{'yes' if o['confirmed'] else 'NO'} |"
        )
    n_ok = sum(r["options"]["confirmed"] for r in rows)
    lines += [
        "",
        f"Confirmed on {n_ok} of {len(rows)} cases"
        + (": the options are safe on every case benchmarked." if n_ok == len(rows) else "."),
    ]
    return lines


def _sweep_section(sweep: list[dict]) -> list[str]:
    """Sweep points/s cold, warm and with a reused solver."""
    if not sweep:
        return []
    r0 = sweep[0]
    lines = [
        "",
        f"## Sweep throughput (ball mass, {r0['points']} points, {r0['transcription']}, "
        f"N = {r0['N']}, one process)",
        "",
        "cold: every point built and solved from the builder's guess; warm: warm-started "
        "from the previous point; reused: built with its data as NLP parameters "
        "(`build_problem(parametric=True)`) and solved by the cached solver of its structure "
        "(`solve(cache=SolverCache())`, one nlpsol setup per structure and option set, the "
        f"cache empty at the start of each sweep). Wall time: min of {r0['repeats']} sweeps.",
        "",
        "| design | mode | wall [s] | points/s | x cold | iterations | same iterations as "
        "cold | max objective difference to cold [J] | cache hits / misses |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sweep:
        c = next(q for q in sweep if q["design"] == r["design"] and q["mode"] == "cold")
        lines.append(
            f"| {r['design']} | {r['mode']} | {r['wall_s']:.3f} | {r['points_per_s']:.2f} | "
            f"{r['points_per_s'] / c['points_per_s']:.2f} | "
            f"{' '.join(map(str, r['iterations']))} | {r['same_iterations_as_cold']} | "
            f"{r['max_objective_diff_J']:.1e} | {r['cache_hits']} / {r['cache_misses']} |"
        )
    return lines


def _multistart_section(ms: dict) -> list[str]:
    """The spread of the local optima reached from perturbed starts."""
    if not ms:
        return []
    rows, optima = ms["rows"], ms["optima"]
    r0 = rows[0]
    lines = [
        "",
        f"## Multi-start (antagonistic, positive, {r0['transcription']}, N = {r0['N']})",
        "",
        f"{len(rows)} starts: the builder's guess (seed 0) and x0 + amplitude * N(0, 1) in "
        "the scaled NLP variables (numpy default_rng(seed), clipped to the bounds). Optima "
        f"closer than {MULTISTART_CLUSTER_J:g} J are counted as one.",
        "",
        "| seed | amplitude | status | iterations | objective [J] |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['seed']} | {r['amplitude']:g} | {r['status']} | {r['iterations']} | "
            f"{r['objective_J']:.6f} |"
        )
    lines += ["", "| local optimum [J] | starts | seeds |", "|---|---|---|"]
    for c in optima:
        lines.append(
            f"| {c['objective_J']:.6f} | {c['count']} | {', '.join(map(str, c['seeds']))} |"
        )
    ok = [r["objective_J"] for r in rows if r["status"] == "Solve_Succeeded"]
    if ok:
        lo, hi = min(ok), max(ok)
        lines += [
            "",
            f"Spread: min {lo:.6f} J, max {hi:.6f} J ({hi - lo:.4f} J, "
            f"{100 * (hi - lo) / lo:.4f} %), {len(optima)} distinct optima from {len(ok)} "
            f"converged starts of {len(rows)}; the guess reaches {r0['objective_J']:.6f} J.",
        ]
    return lines


if __name__ == "__main__":
    raise SystemExit(main())
