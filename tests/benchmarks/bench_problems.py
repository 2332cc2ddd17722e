"""Benchmark of every named problem's whole command, and of the main job (issue 23, item 6:
`vsaopt solve paper-baseline` in <= 3 s on 2 cores); not a test.

Run:  .venv/bin/python tests/benchmarks/bench_problems.py [--out results/benchmarks]
      [--readme README.md] [--only NAME ...] [--repeat 3]

Times (wall clock, the whole command as a user runs it, into a temporary --out) each named
problem of `vsaopt list` once: `vsaopt solve NAME` or `vsaopt sweep NAME` (sweeps with
--workers 2), or, with --times results/timings.json, takes each problem's time from the
last `vsaopt publish` (which solved and wrote every one); and the main job `repeat` times
with and without figures and with 1 and 2 workers, its best run kept. Writes
results/benchmarks/bench_problems.md and .json and, with --readme, the README's table of
named problems (between `<!-- BEGIN problems -->` and `<!-- END problems -->`; the
descriptions are the problem files' own). Timings are this machine's (its CPUs stated), not
the CI's; nothing else committed in results/ holds a timing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_MAIN_S = 3.0
BEGIN, END = "<!-- BEGIN problems -->", "<!-- END problems -->"
#: The main job's variants: (name, extra arguments).
MAIN_VARIANTS = (
    ("paper-baseline", []),
    ("paper-baseline --no-figures", ["--no-figures"]),
    ("paper-baseline --workers 1", ["--workers", "1"]),
    ("paper-baseline --no-figures --workers 1", ["--no-figures", "--workers", "1"]),
)


def vsaopt() -> str:
    return str(Path(sys.executable).with_name("vsaopt"))


def timed(args: list[str]) -> float:
    """Wall time [s] of one `vsaopt ARGS` (its output discarded; a failure stops the run)."""
    t0 = time.perf_counter()
    subprocess.run([vsaopt(), *args], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def catalogue() -> list[tuple[str, str, str]]:
    from vsaopt.config.problem import catalogue as cat

    return [row for row in cat() if row[1] != "invalid"]


def publish_times(path: Path) -> dict[str, float]:
    """{problem: wall time [s]} of the last `vsaopt publish` (its results/timings.json)."""
    doc = json.loads(path.read_text())
    return {r["problem"]: r["wall_time_s"] for r in doc.get("publish", [])}


def measure(names: list[str] | None, repeat: int, tmp: Path, times: dict | None) -> dict:
    rows = []
    for name, kind, desc in catalogue():
        if names and name not in names:
            continue
        if times is not None:  # publish's own measurement of this problem
            if name not in times:
                continue
            wall, how = times[name], "vsaopt publish"
        else:
            out = tmp / name
            if kind == "sweep":
                args = ["sweep", name, "--workers", "2", "--out", str(out)]
            else:
                args = ["solve", name, "-q", "--out", str(out)]
            wall, how = timed(args), "vsaopt " + " ".join(args[:2])
        rows.append(
            {"problem": name, "kind": kind, "description": desc, "wall_s": wall, "timed_by": how}
        )
    main = []
    if not names or "paper-baseline" in names:
        # the variants in turn, round after round: a drift of the machine's load reaches
        # each alike (a variant's runs back to back would each catch a different moment)
        walls: dict[str, list[float]] = {label: [] for label, _ in MAIN_VARIANTS}
        for _ in range(repeat):
            for label, extra in MAIN_VARIANTS:
                args = ["solve", "paper-baseline", "-q", *extra, "--out", str(tmp / "main")]
                walls[label].append(timed(args))
        for label, _ in MAIN_VARIANTS:
            main.append(
                {
                    "command": f"vsaopt solve {label}",
                    "best_of": repeat,
                    "wall_s": min(walls[label]),
                    "median_s": statistics.median(walls[label]),
                    "runs_s": walls[label],
                }
            )
        # the main job's row: its own command's best run, not the time publish measured
        # of its work inside a longer process
        for r in rows:
            if r["problem"] == "paper-baseline":
                r["wall_s"] = main[0]["wall_s"]
                r["timed_by"] = f"vsaopt solve paper-baseline (best of {repeat})"
    return {"problems": rows, "main_job": main}


def environment() -> dict:
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:
        cpus = os.cpu_count()
    return {
        "cpus": cpus,
        "python": platform.python_version(),
        "machine": platform.machine(),
        # set (as on this sandbox), every run compiles the package's modules afresh
        "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE", ""),
    }


def _runtime(s: float) -> str:
    return f"{s:.1f} s" if s < 60 else f"{s / 60:.1f} min"


def problems_table(data: dict) -> str:
    """The README's table: each named problem, what it answers (its file's description) and
    how long its command took here."""
    env = data["environment"]
    lines = [
        f"| problem | what it answers | runtime ({env['cpus']} CPUs) |",
        "|---|---|---|",
    ]
    for r in data["problems"]:
        lines.append(f"| `{r['problem']}` | {r['description']} | {_runtime(r['wall_s'])} |")
    return "\n".join(lines)


def main_job_lines(data: dict) -> list[str]:
    main = {r["command"]: r["wall_s"] for r in data["main_job"]}
    median = {r["command"]: r.get("median_s", r["wall_s"]) for r in data["main_job"]}
    if not main:
        return ["- The main job was not timed in this run (--only)."]
    full = main["vsaopt solve paper-baseline"]
    bare = main["vsaopt solve paper-baseline --no-figures"]
    verdict = "met" if full <= TARGET_MAIN_S else "NOT met"
    verdict_bare = "met" if bare <= TARGET_MAIN_S else "NOT met"
    verdict_median = "met" if median["vsaopt solve paper-baseline"] <= TARGET_MAIN_S else "NOT met"
    lines = [
        f"- `vsaopt solve paper-baseline` (figures included): best {full:.2f} s, target <= "
        f"{TARGET_MAIN_S:g} s on 2 cores: {verdict}; median "
        f"{median['vsaopt solve paper-baseline']:.2f} s: {verdict_median}.",
        f"- without figures (`--no-figures`): best {bare:.2f} s: {verdict_bare}.",
    ]
    one = main.get("vsaopt solve paper-baseline --workers 1")
    one_bare = main.get("vsaopt solve paper-baseline --no-figures --workers 1")
    if one and one_bare:
        lines.append(
            f"- on one process (`--workers 1`): {one:.2f} s, without figures {one_bare:.2f} s: "
            f"the figures cost {one - one_bare:.2f} s of one core, the rest {one_bare:.2f} s."
        )
    return lines


def markdown(data: dict) -> str:
    env = data["environment"]
    lines = [
        "# Named problems: wall time of each command",
        "",
        f"Measured by `python tests/benchmarks/bench_problems.py` on {env['cpus']} CPUs "
        f"({env['machine']}, Python {env['python']}); one run each (the main job: "
        f"{data['repeat']} runs of each variant, the variants in turn), each problem's work "
        "timed by "
        f"{data['problems'][0]['timed_by'] if data['problems'] else 'nothing'}. "
        "A shared machine's timings vary by tens of per cent. PYTHONDONTWRITEBYTECODE "
        f"was {env.get('PYTHONDONTWRITEBYTECODE') or 'unset'} (set, every run compiles "
        "the package's modules afresh).",
        "",
        "## The main job",
        "",
        *main_job_lines(data),
        "",
        "| command | best wall time [s] | median [s] |",
        "|---|---|---|",
        *[
            f"| `{r['command']}` | {r['wall_s']:.2f} | {r.get('median_s', r['wall_s']):.2f} |"
            for r in data["main_job"]
        ],
        "",
        "## Every named problem",
        "",
        problems_table(data),
        "",
    ]
    return "\n".join(lines)


def merged_table(readme: Path, measured: str) -> str:
    """The README's problems table with the rows of ``measured`` put in (by problem name), in
    the catalogue's order; the header is the measured table's."""
    text = readme.read_text()
    block = text.split(BEGIN, 1)[1].split(END, 1)[0] if BEGIN in text else ""
    rows = {}
    for line in block.strip().splitlines()[2:] + measured.splitlines()[2:]:
        rows[line.split("|")[1].strip().strip("`")] = line
    names = [name for name, _, _ in catalogue() if name in rows]
    return "\n".join(measured.splitlines()[:2] + [rows[n] for n in names])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/benchmarks")
    ap.add_argument("--readme", default=None, help="update this README's problems table")
    ap.add_argument("--only", nargs="+", default=None, help="only these problems")
    ap.add_argument(
        "--repeat", type=int, default=5, help="runs of each main-job variant (best and median)"
    )
    ap.add_argument(
        "--times",
        default=None,
        help="take each problem's time from this timings.json of `vsaopt publish` "
        "(results/timings.json) instead of running it again",
    )
    args = ap.parse_args()
    times = publish_times(Path(args.times)) if args.times else None
    with tempfile.TemporaryDirectory() as tmp:
        data = measure(args.only, args.repeat, Path(tmp), times)
    data |= {"environment": environment(), "repeat": args.repeat}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_problems.json").write_text(json.dumps(data, indent=2) + "\n")
    (out / "bench_problems.md").write_text(markdown(data))
    if args.readme:
        from vsaopt.reports.readme import replace_block

        table = problems_table(data)
        if args.only:  # the measured rows replace theirs; every other row is kept as it was
            table = merged_table(Path(args.readme), table)
        if not replace_block(Path(args.readme), table, BEGIN, END):
            raise SystemExit(f"{args.readme}: no {BEGIN} ... {END} block")
    print("\n".join(main_job_lines(data)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
