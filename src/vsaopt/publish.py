"""`vsaopt publish`: regenerate every table and figure of results/ from problems/.

Also rewrites the generated block of docs/results.md (between the markers
``<!-- BEGIN generated -->`` and ``<!-- END generated -->``) so that every number shown
there comes from this command (vsaopt.reports.readme), from the results in hand.
"""

from __future__ import annotations

import platform
import time
import tomllib
from pathlib import Path

import numpy as np

from vsaopt.config.problem import load_problem, problems_dir
from vsaopt.core.version import version
from vsaopt.reports import readme
from vsaopt.reports.common import write_timings
from vsaopt.run.runner import run_problem, write_run

#: The document whose generated block publish rewrites (the README links to it).
RESULTS_DOC = Path("docs") / "results.md"

#: Problems solved by `vsaopt publish`, in order: (name, what the directory holds, heavy).
#: Heavy ones (OCPs) are skipped by publish(..., heavy=False), used by the determinism test
#: (as are the composed problems that decide something: publish._decides).
PUBLISHED = (
    (
        "paper-baseline",
        "Table III reproduced: energy.*, stiffness.*, conventions.*, readings.* (the reading "
        "map), sensitivity.*, baseline.json, trajectory.csv, Figs. 7, 8, 11, 12, 13 analogues, "
        "spring compressions",
        False,
    ),
    (
        "optimal-stiffness",
        "optimal stiffness per design x objective, baseline-OCP agreement "
        "(baseline_ocp.*), mesh convergence (convergence.*), figures",
        True,
    ),
    ("optimal-stiffness-losses", "optimal stiffness with motor losses, electrical objective", True),
    (
        "free-throw",
        "motion and stiffness optimised together vs the tracked optimum, re-evaluated "
        "independently, on three meshes",
        True,
    ),
    (
        "realizable-designs",
        "both designs on sized spring banks that carry the throw: springs, Table I baseline "
        "and optimum per objective with the springs' limits as constraints, realizability, "
        "the comparison re-judged, figures",
        True,
    ),
    (
        "motor-limited-designs",
        "the sized designs driven by datasheet motors (maxon RE 40 + GP 42 C per unit): the "
        "electrical optimum with supply voltage, speed and gearhead torque as constraints, "
        "per number of units per drive, the best of deterministic starts with their spread",
        True,
    ),
    (
        "device-limited-throw",
        "each design with real motors, gearheads and springs inside the OCP, the motion free, "
        "one budget: the fastest throw and the least electrical energy at common speeds",
        True,
    ),
)


def _casadi_version() -> str:
    import casadi

    return casadi.__version__


def _sweeps(root: Path, problems: Path, *, figures: bool, heavy: bool) -> list[tuple]:
    """Run every sweep file of problems/ into results/sweeps/NAME with its report; returns
    (name, description, finding title, finding text or None, wall time [s]) per sweep."""
    from vsaopt.reports.sweep import write_report
    from vsaopt.run.sweeps import load_sweep, run_sweep, write_sweep_tables

    done = []
    for path in sorted(problems.glob("*.toml"), key=lambda p: p.stem):
        raw = tomllib.loads(path.read_text())
        if raw.get("kind") != "sweep":
            continue
        sw = load_sweep(str(path))
        if not heavy and sw.points[0].settings.kind != "baseline":
            continue  # an OCP sweep (heavy); closed-form sweeps always run
        out = root / "results" / "sweeps" / sw.name
        t0 = time.perf_counter()
        rows = run_sweep(sw, out, workers=2, progress=False)
        write_sweep_tables(rows, out)
        text = None
        if sw.report:
            text = write_report(rows, sw.report, out, figures=figures)
        title = sw.report.get("title", "Sweep") if sw.report else ""
        wall = time.perf_counter() - t0
        done.append((sw.name, raw.get("description", ""), title, text, wall))
    return done


def _table_iii(where: Path, case: str = "") -> tuple[list[dict], dict]:
    """A composed problem's Table III rows (vsaopt.paper.table_iii; of one case of a study)
    and the calibration they were computed at, as `vsaopt solve` wrote them."""
    import json

    rows = readme.read_csv_rows(where / "table_iii.csv")
    if case:
        rows = [r for r in rows if r["case"] == case]
        doc = json.loads((where / "study.json").read_text())["cases"][case]
    else:
        doc = json.loads((where / "result.json").read_text())
    return rows, doc["calibration"]


def _realizable_block(runs: dict) -> str:
    if "realizable-designs" not in runs:
        return ""
    from vsaopt.reports.realizable import findings as realizable_findings

    doc = runs["realizable-designs"].document
    verdicts = [f for f in realizable_findings(doc) if f.startswith("On springs")]
    return "\n" + readme.realizable_block(doc, verdicts)


def _motor_block(runs: dict) -> str:
    if "motor-limited-designs" not in runs:
        return ""
    from vsaopt.reports.motors import findings as motor_findings

    doc = runs["motor-limited-designs"].document
    refs = [r for r in doc["results"] if r.get("serial_drive") != "input"]
    return "\n" + readme.motor_block(doc["motors"], motor_findings(doc["motors"], refs))


def _decides(cases) -> bool:
    """Whether any case's design has a decision (an optimisation: heavy), rather than an
    evaluation of what the file imposes."""
    from vsaopt.compose.designs import get_face
    from vsaopt.compose.nlp import decided_variables

    return any(decided_variables(c.problem, get_face(d)) for c in cases for d in c.problem.designs)


def _contents(cases) -> str:
    """What a composed problem's directory holds, for the results index."""
    prob = cases[0].problem
    if cases[0].report:
        return "composed sweep: sweep.csv, finding.md, sweep.png, cases.csv, a directory per value"
    files = ["result.json", "designs.csv", "summary.md"]
    if prob.write_histories or any(c.problem.write_histories for c in cases):
        files.append("histories")
    if prob.figures:
        files.append(", ".join(f["name"] for f in prob.figures))
    if (prob.paper or {}).get("table_iii"):
        files.append("table_iii.md")
    if len(cases) > 1:
        return f"composed study of {len(cases)} cases: cases.csv, a directory per case with " + (
            ", ".join(files)
        )
    return "composed: " + ", ".join(files)


def _composed(problems: Path, results: Path, *, figures: bool, heavy: bool) -> list[tuple]:
    """Solve every problem file of the composed layout (vsaopt.compose) into results/NAME
    (without ``heavy``, those that decide nothing only): (name, what the directory holds, wall
    time [s]) of each."""
    from vsaopt.compose.cases import load_cases
    from vsaopt.compose.study import solve_cases, write_cases
    from vsaopt.config.layout import is_composed
    from vsaopt.config.problem import read_toml
    from vsaopt.core.parallel import default_workers

    out = []
    for path in sorted(problems.glob("*.toml"), key=lambda p: p.stem):
        if not is_composed(read_toml(path)):
            continue
        t0 = time.perf_counter()
        cases = load_cases(path)
        if not heavy and _decides(cases):
            continue
        prob = cases[0].problem
        write_cases(
            cases, solve_cases(cases, default_workers()), results / prob.name, figures=figures
        )
        what = f"{prob.description} ({_contents(cases)})"
        out.append((prob.name, what, time.perf_counter() - t0))
    return out


def publish(root: Path, *, figures: bool = True, heavy: bool = True) -> list[str]:
    """Solve every problem of root/problems into root/results; returns the written dirs.
    Named problems are read from root/problems (else vsaopt.config.problem.problems_dir())."""
    from vsaopt.reports.spring_study import write_spring_report

    root = Path(root).resolve()
    problems = root / "problems" if (root / "problems").is_dir() else problems_dir()
    if (root / "problems" / "README.md").is_file():
        readme.schema_block(root / "problems" / "README.md")
    results = root / "results"
    written = []
    index = [
        "# Results",
        "",
        "Every file here is written by `vsaopt publish` (run from the "
        "repository root); do not edit by hand, except results/benchmarks/, written by "
        "`python tests/benchmarks/bench_ocp.py --out results/benchmarks` (timings), and "
        "results/sweeps/sweep-throughput/throughput.*, written by "
        "`vsaopt sweep sweep-throughput --measure-throughput`.",
        "",
        f"vsaopt {version()}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"casadi {_casadi_version()} (Ipopt, MUMPS). Solver settings of each run are in its "
        "JSON (`settings`, `meta` or `ipopt`).",
        "",
        "| directory | made by | content |",
        "|---|---|---|",
    ]
    runs = {}
    findings = []  # the sweeps' (name, title, text, directory under results/)
    times = []  # wall times [s] of each command's work, to results/timings.json (git-ignored)
    for name, what, is_heavy in PUBLISHED:
        if is_heavy and not heavy:
            continue
        t0 = time.perf_counter()
        runs[name] = run_problem(load_problem(str(problems / f"{name}.toml")))
        write_run(runs[name], results / name, figures=figures)
        times.append({"problem": name, "wall_time_s": time.perf_counter() - t0})
        written.append(name)
        index.append(f"| {name}/ | `vsaopt solve {name}` | {what} |")
    for name, what, wall in _composed(problems, results, figures=figures, heavy=heavy):
        times.append({"problem": name, "wall_time_s": wall})
        written.append(name)
        index.append(f"| {name}/ | `vsaopt solve {name}` | {what} |")
        found = results / name / "finding.md"  # a composed sweep's (compose.sweep_report)
        if found.is_file():
            title, _, text = found.read_text().partition("\n")
            findings.append((name, title, text, name))
    spring = write_spring_report(results / "spring", figures=figures)
    written.append("spring")
    index.append(
        "| spring/ | `vsaopt publish` (vsaopt.reports.spring_study) | conical spring "
        "model, Figs. 9-10 analogues, regression, consistent law |"
    )
    for name, sw_text, title, text, wall in _sweeps(root, problems, figures=figures, heavy=heavy):
        times.append({"problem": name, "wall_time_s": wall})
        written.append(f"sweeps/{name}")
        index.append(f"| sweeps/{name}/ | `vsaopt sweep {name}` | {sw_text} |")
        if text is not None:
            findings.append((name, title, text, f"sweeps/{name}"))
    (results / "README.md").write_text("\n".join(index) + "\n")
    write_timings(results, "publish", times)
    if (root / RESULTS_DOC).is_file():
        sources = {"spring": spring["energies"]}
        for name in ("optimal-stiffness", "free-throw"):
            if name in runs:
                sources[name] = runs[name].document["results"]
        throughput = results / "sweeps" / "sweep-throughput" / "throughput.csv"
        if throughput.is_file():  # written by `vsaopt sweep ... --measure-throughput`
            sources["throughput"] = readme.read_csv_rows(throughput)
        readme.replace_block(
            root / RESULTS_DOC,
            readme.baseline_block(runs["paper-baseline"].document)
            + readme.readings_block(list(runs["paper-baseline"].result.readings))
            + readme.exact_block(*_table_iii(results / "paper-baseline-exact", "exact-output"))
            + readme.alt_block(*_table_iii(results / "paper-baseline-link-work"))
            + readme.extra_blocks(sources, findings)
            + _realizable_block(runs)
            + _motor_block(runs),
        )
    return written
