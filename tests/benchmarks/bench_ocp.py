"""Benchmark of the optimal-stiffness OCP (issue 3, item 6); not a test.

Run:  /tmp/venv/bin/python tests/benchmarks/bench_ocp.py [--out results/benchmarks]
      [--ns 200 400 800 1600] [--jit-n 40] [--no-jit] [--detail-n 400]

For both designs, the ``positive`` optimal-stiffness OCP (stiffness free, trajectory
imposed, Hermite-Simpson and trapezoidal, drives eliminated) is built and solved at each
N; the hand-written CasADi script (handwritten_ocp.py) solves the same discrete problem
in the same run. Also measured: JIT (compile + solve vs plain) at a small N, warm
start (a sweep step: ball mass, rate bound or k_max changed, re-solved cold and warm),
where the time of one N = 400 solve goes (build, nlpsol setup, function evaluations,
Ipopt's own work) and how the iterations depend on Ipopt's tol. Prints the table and
writes
results/benchmarks/bench_ocp.md and .json. Timings are wall-clock on this machine, each
the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from handwritten_ocp import build_and_solve  # noqa: E402

from vsaopt.baseline import run_baseline  # noqa: E402
from vsaopt.build import stiffness_spec  # noqa: E402
from vsaopt.evaluate import Model  # noqa: E402
from vsaopt.ocp import OcpSpec, StiffnessSpec, build_problem, solve  # noqa: E402
from vsaopt.ocp.solve import DEFAULT_IPOPT, make_solver  # noqa: E402
from vsaopt.problem import load_problem, to_baseline_spec  # noqa: E402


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


def _ours(design, su, n, tr, repeat):
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        spec = _spec(design, n, su, tr)
        built = build_problem(spec, su.traj, su.model, profile=su.prof)
        res = solve(built, ipopt_options=su.ipopt)
        total = time.perf_counter() - t0
        row = {
            "build_s": res.build_time_s,
            "solve_s": res.solve_time_s,
            "total_s": total,
            "iterations": res.iterations,
            "objective_J": res.energy_J,
            "status": res.status,
            "n_intervals": res.n,
            "nx": int(built.x0.size),
        }
        if best is None or row["total_s"] < best["total_s"]:
            best = row
    return best


def _hand(design, su, n, tr, repeat):
    best = None
    for _ in range(repeat):
        f, b, s, it, st = build_and_solve(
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
            tol=su.ipopt["tol"],
        )
        row = {
            "build_s": b,
            "solve_s": s,
            "total_s": b + s,
            "iterations": it,
            "objective_J": f,
            "status": st,
        }
        if best is None or row["total_s"] < best["total_s"]:
            best = row
    return best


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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/benchmarks")
    ap.add_argument("--ns", type=int, nargs="+", default=[200, 400, 800, 1600])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jit-n", type=int, default=40)
    ap.add_argument("--no-jit", action="store_true")
    ap.add_argument("--detail-n", type=int, default=400, help="N of the time breakdown")
    args = ap.parse_args(argv)
    su = _setup()
    rows = []
    for tr in ("hermite-simpson", "trapezoidal"):
        for design in ("antagonistic", "serial"):
            for n in args.ns:
                rep = args.repeat if n <= 400 else 1
                ours, hand = (
                    _ours(design, su, n, tr, rep),
                    _hand(design, su, n, tr, rep),
                )
                rows.append(
                    {"transcription": tr, "design": design, "n": n, "ours": ours, "hand": hand}
                )
                print(
                    f"{tr:16s} {design:12s} N={n:5d} build {ours['build_s']:.3f} s solve "
                    f"{ours['solve_s']:.3f} s iters {ours['iterations']:4d} obj "
                    f"{ours['objective_J']:.4f} | hand build {hand['build_s']:.3f} solve "
                    f"{hand['solve_s']:.3f} iters {hand['iterations']} obj "
                    f"{hand['objective_J']:.4f}",
                    flush=True,
                )
    changes = (
        "m_ball 0.15 -> 0.16 kg",
        "rate_max 5e4 -> 4.5e4 Nm/rad/s",
        "k_max 549 -> 540 Nm/rad",
    )
    warm = [_warm(d, su, 200, c) for d in ("antagonistic", "serial") for c in changes]
    for w in warm:
        print("warm start", w, flush=True)
    jit = [] if args.no_jit else [_jit(d, su, args.jit_n) for d in ("serial", "antagonistic")]
    for j in jit:
        print("jit", j, flush=True)
    breakdown = [
        _breakdown(d, su, args.detail_n, tr)
        for tr in ("hermite-simpson", "trapezoidal")
        for d in ("antagonistic", "serial")
    ]
    for b in breakdown:
        print("breakdown", b, flush=True)
    tols = [r for d in ("antagonistic", "serial") for r in _tolerance(d, su, args.detail_n, TOLS)]
    for r in tols:
        print("tolerance", r, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {
        "machine": platform.platform(),
        "python": platform.python_version(),
        "processor": platform.processor(),
        "release_speed_rad_s": su.release_speed,
        "problem": "optimal-stiffness",
        "ipopt": su.ipopt,
        "repeat": args.repeat,
    }
    (out / "bench_ocp.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "warm_start": warm,
                "jit": jit,
                "breakdown": breakdown,
                "tolerance": tols,
                "meta": meta,
            },
            indent=2,
        )
        + "\n"
    )
    (out / "bench_ocp.md").write_text(_markdown(rows, warm, jit, breakdown, tols, meta))
    return 0


TOLS = (1e-9, 1e-8, 1e-7, 1e-6)
LINEAR_EXPONENT = 1.2


def _time_exponent(sel: dict) -> float:
    """Least-squares slope of log(build + solve time) against log(N)."""
    ns = sorted(sel)
    x = np.log(np.array(ns, float))
    y = np.log([sel[n]["ours"]["build_s"] + sel[n]["ours"]["solve_s"] for n in ns])
    return float(np.polyfit(x, y, 1)[0])


def _markdown(rows, warm, jit, breakdown, tols, meta) -> str:
    lines = [
        "# Optimal-stiffness OCP benchmark (`positive`, stiffness free, throw imposed)",
        "",
        f"Machine: {meta['machine']}, Python {meta['python']}; best of {meta['repeat']} "
        "runs for N <= 400, one run above. Generated by tests/benchmarks/bench_ocp.py with the "
        f"settings of problems/{meta['problem']}.toml (its throw, release speed "
        f"{meta['release_speed_rad_s']:.6g} rad/s, stiffness bounds, Ipopt tol "
        f"{meta['ipopt']['tol']:g}).",
        "",
        "| transcription | design | N | build [s] | solve [s] | build+solve [s] | "
        "iterations | objective [J] | hand build [s] | hand solve [s] | hand total [s] | "
        "hand iterations | hand objective [J] |",
        "|" + "---|" * 13,
    ]
    for r in rows:
        o, h = r["ours"], r["hand"]
        lines.append(
            f"| {r['transcription']} | {r['design']} | {o['n_intervals']} | {o['build_s']:.3f} "
            f"| {o['solve_s']:.3f} | {o['build_s'] + o['solve_s']:.3f} | {o['iterations']} | "
            f"{o['objective_J']:.4f} | {h['build_s']:.3f} | {h['solve_s']:.3f} | "
            f"{h['total_s']:.3f} | {h['iterations']} | {h['objective_J']:.4f} |"
        )
    lines += ["", "## Targets", ""]
    for tr in ("hermite-simpson", "trapezoidal"):
        for design in ("antagonistic", "serial"):
            sel = {r["n"]: r for r in rows if r["transcription"] == tr and r["design"] == design}
            if 400 in sel:
                o, h = sel[400]["ours"], sel[400]["hand"]
                tot = o["build_s"] + o["solve_s"]
                lines.append(
                    f"- {tr}, {design}, N = 400: build+solve {tot:.3f} s "
                    f"(target < 0.3 s: {'met' if tot < 0.3 else 'NOT met'}); "
                    f"hand-written {h['total_s']:.3f} s "
                    f"({'no slower' if tot <= 1.05 * h['total_s'] else 'slower'} "
                    "within 5 % timing noise)."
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
                    f"{min(sel)} .. {max(sel)} (least squares in log-log; 'close to "
                    f"linear' taken as an exponent <= {LINEAR_EXPONENT}: "
                    f"{'met' if p <= LINEAR_EXPONENT else 'NOT met'})."
                )
    lines += [
        "",
        "## Warm start (a sweep step: one setting changed, re-solved cold and warm "
        "from the previous optimum, Hermite-Simpson, N = 200)",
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


if __name__ == "__main__":
    raise SystemExit(main())
