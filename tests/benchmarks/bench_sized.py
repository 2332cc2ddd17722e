"""Benchmark of the sized OCP (issue 13: the realizable-designs optimum); not a test.

Run:  .venv/bin/python tests/benchmarks/bench_sized.py [--ns 400] [--designs antagonistic]
      [--objectives positive] [--repeat 3] [--out results/benchmarks]

For each design, the springs are sized once (vsaopt.studies.realizable.sized_design, timed as
``sizing_s``), then the optimal-stiffness OCP of problems/realizable-designs.toml (stiffness
free, trajectory imposed, drives eliminated, the springs' compression window as path
constraints at every collocation point) is built and solved at each N, timed apart (build
= the symbolic NLP, setup = nlpsol's derivative generation, solve = Ipopt), each the
minimum of ``--repeat`` runs. One JSON line per case (``kind`` "sized": design,
transcription, N, build_s, setup_s, solve_s, iterations, objective_J, status); with
``--out`` also bench_sized.md and bench_sized.json there (timings: this machine, shared).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from vsaopt.config.build import baseline_spec, sizing_settings, stiffness_spec
from vsaopt.config.problem import load_problem
from vsaopt.ocp import build_problem, solve
from vsaopt.reports.tables import to_markdown
from vsaopt.studies.baseline import run_baseline
from vsaopt.studies.realizable import optimum_spec, sized_design


def cases(ns, designs, objectives, repeat: int, problem: str = "realizable-designs") -> list:
    """The timed rows (see the module doc)."""
    prob = load_problem(problem)
    s = prob.settings
    base = run_baseline(baseline_spec(s))
    stiff = stiffness_spec(s, base.profile)
    rows = []
    for design in designs:
        t0 = time.perf_counter()
        sd = sized_design(design, base, sizing_settings(s), margin=s.sizing.limit_margin)
        sizing_s = time.perf_counter() - t0
        for objective in objectives:
            for n in ns:
                spec = optimum_spec(sd, objective, s.ocp.transcription, n, stiff)
                runs = []
                for _ in range(repeat):
                    built = build_problem(spec, base.trajectory, sd.model, profile=base.profile)
                    res = solve(built, ipopt_options=s.ocp.ipopt_options())
                    setup = res.build_time_s - built.build_time_s
                    runs.append((built.build_time_s, setup, res.solve_time_s, res))
                res = runs[0][3]
                rows.append(
                    {
                        "kind": "sized",
                        "design": design,
                        "objective": objective,
                        "transcription": s.ocp.transcription,
                        "N": res.n,
                        "build_s": min(r[0] for r in runs),
                        "setup_s": min(r[1] for r in runs),
                        "solve_s": min(r[2] for r in runs),
                        "total_s": min(r[0] + r[1] + r[2] for r in runs),
                        "iterations": res.iterations,
                        "objective_J": res.energy_J,
                        "status": res.status,
                        "sizing_s": sizing_s,
                        "repeats": repeat,
                    }
                )
                print(json.dumps(rows[-1]), flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ns", type=int, nargs="+", default=[400])
    ap.add_argument("--designs", nargs="+", default=["antagonistic", "serial"])
    ap.add_argument("--objectives", nargs="+", default=["positive"])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    rows = cases(a.ns, a.designs, a.objectives, a.repeat)
    if a.out:
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_sized.json").write_text(json.dumps(rows, indent=1) + "\n")
        (out / "bench_sized.md").write_text(
            "# Sized OCP (realizable-designs), build + setup + solve\n\n"
            "Written by `python tests/benchmarks/bench_sized.py --out results/benchmarks` "
            "(wall-clock on the machine that ran it).\n\n" + to_markdown(rows)
        )
    return 0 if all(r["status"] == "Solve_Succeeded" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
