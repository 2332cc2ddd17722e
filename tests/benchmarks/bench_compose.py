"""Benchmark of the composed problems (issue 33's speed targets), outside the default test run.

    python tests/benchmarks/bench_compose.py [--out results/benchmarks] [--repeat 3]

Times, on this machine: the whole command `vsaopt solve gait` (every design on one gait cycle
with stiffness, gear ratio and catalogue motor decided; target <= 60 s on 2 cores) and the
convex path alone (vsaopt.compose.convex.solve_convex for the gait's sea and pea at a fixed
gear with full regeneration, efficiency 1 and no no-load current; target <= 1 s), best and
median of --repeat runs. Writes bench_compose.md and bench_compose.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def time_command(args: list[str], repeat: int) -> list[float]:
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "vsaopt.cli", *args, "-q", "--no-figures", "--out", tmp],
                check=True,
                cwd=ROOT,
                capture_output=True,
            )
            out.append(time.perf_counter() - t0)
    return out


def time_convex(repeat: int) -> list[float]:
    """The convex path for sea and pea on the gait (gear at the large family's 81, efficiency 1,
    full regeneration, no no-load current: the premises under which it applies)."""
    from vsaopt.compose import convex
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.problem import load_composed
    from vsaopt.compose.study import with_motor

    prob = with_motor(load_composed(ROOT / "problems" / "gait.toml"), "large")
    train = prob.device.train
    prob = replace(
        prob,
        device=replace(
            prob.device,
            regen_efficiency=1.0,
            train=replace(
                train,
                gearhead=replace(train.gearhead, efficiency=1.0),
                motor=replace(train.motor, no_load_current_A=0.0),
            ),
        ),
        decisions=replace(prob.decisions, gear_ratio=False),
    )
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for d in ("sea", "pea"):
            face = get_face(d)
            assert convex.applies(prob, face) is None, convex.applies(prob, face)
            convex.solve_convex(prob, face, prob.mesh.intervals)
        out.append(time.perf_counter() - t0)
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/benchmarks")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = {
        "vsaopt solve gait": (time_command(["solve", "gait"], args.repeat), 60.0),
        "convex path, gait, sea + pea": (time_convex(args.repeat), 1.0),
    }
    doc = {
        "cpus": os.cpu_count(),
        "repeat": args.repeat,
        "rows": {k: {"runs_s": v, "target_s": t} for k, (v, t) in rows.items()},
    }
    lines = [
        "# Composed problems: timings",
        "",
        f"Written by `python tests/benchmarks/bench_compose.py` on {os.cpu_count()} CPUs "
        f"({args.repeat} runs each; a shared machine's timings vary by tens of per cent).",
        "",
        "| what | best [s] | median [s] | target [s] | met (best) |",
        "|---|---|---|---|---|",
    ]
    for k, (v, t) in rows.items():
        best, med = min(v), statistics.median(v)
        lines.append(f"| {k} | {best:.3g} | {med:.3g} | {t:g} | {'yes' if best <= t else 'NO'} |")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_compose.json").write_text(json.dumps(doc, indent=2) + "\n")
    (out / "bench_compose.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
