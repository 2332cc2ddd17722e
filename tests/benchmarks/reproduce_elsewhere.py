"""Do the committed results reproduce on another machine? A check, not a test.

Run:  .venv/bin/python tests/benchmarks/reproduce_elsewhere.py [--out results/benchmarks]
      [--only NAME ...]

Another machine differs from this one in its CPU: other BLAS kernels (summation order, FMA)
and other SIMD paths of numpy's math functions, so the last bits of sums, factorizations and
hence Ipopt's iterates differ. This check makes this machine such another one: it runs each
named problem (`vsaopt solve NAME --no-figures`, into a temporary directory) with
OpenBLAS's kernels of an old core (OPENBLAS_CORETYPE, read by numpy's and CasADi's OpenBLAS)
and numpy's AVX/FMA paths switched off (NPY_DISABLE_CPU_FEATURES), then compares every
committed JSON, CSV, Markdown and LaTeX file with the fresh one: the same bytes, or else
every number within 1e-6 relative (iteration counts excepted: they may differ). It writes
results/benchmarks/reproduce_elsewhere.md (and .json): per problem, the files that are the
same bytes and the numbers that differ by more than 1e-6, with both values. A problem that
reports the spread of its local optima (its rows' `spread`) is listed with it.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _numpy_dispatch() -> str:
    """Every CPU feature numpy dispatches to at run time (its names differ between numpy
    versions: AVX2 ... in 1.x, X86_V3 ... in 2.4): disabling them leaves numpy's baseline."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__
    return " ".join(__cpu_dispatch__)


#: The emulated machine: OpenBLAS kernels of a Prescott core (SSE3), numpy on its baseline
#: instruction set (no run-time dispatch to AVX2, FMA or AVX-512 loops).
ELSEWHERE = {
    "OPENBLAS_CORETYPE": "Prescott",
    "NPY_DISABLE_CPU_FEATURES": _numpy_dispatch(),
}
REL_TOL = 1e-6
#: A dimensionless diagnostic (a relative difference, error or order: vsaopt.core.jsonable.
#: DIAGNOSTIC, written with 3 significant digits) is itself relative: it reproduces when it
#: agrees to this absolute difference (-6.40e-07 against -6.39e-07 does).
DIAGNOSTIC_ABS_TOL = 1e-6
#: Numbers that may differ between machines (not results), and the list of figures (the
#: emulated runs draw none).
EXEMPT = ("iterations", "ocp_iterations", "solves", "figures")
#: Files not committed (git-ignored wall-clock timings).
NOT_COMMITTED = ("timings.json", "timings.jsonl")
SUFFIXES = (".json", ".csv", ".md", ".tex")


def _numbers(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, f"{path}.{k}" if path else k)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _numbers(v, f"{path}[{i}]")
    else:
        yield path, x


def _table(text: str) -> dict:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    head = rows[0]
    return {
        f"row {i}.{head[j] if j < len(head) else j}": c
        for i, r in enumerate(rows[1:], 1)
        for j, c in enumerate(r)
    }


def _as_number(v):
    if isinstance(v, bool) or v is None:
        return None
    if isinstance(v, int | float):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def _is_diagnostic(key: str) -> bool:
    from vsaopt.core.jsonable import DECIMALS, DIAGNOSTIC

    last = key.rsplit(".", 1)[-1].split("[")[0]
    return bool(DIAGNOSTIC.search(last)) and not any(last.endswith(u) for u in DECIMALS)


def row_spread(numbers: dict, key: str) -> float | None:
    """The spread of the local optima reported by the record that holds ``key`` (its own
    ``spread_J`` or ``spread``, the nearest enclosing record's first), if any."""
    parts = key.split(".")
    for i in range(len(parts) - 1, 0, -1):
        head = ".".join(parts[:i])
        for name in ("spread_J", "spread"):
            v = _as_number(numbers.get(f"{head}.{name}"))
            if v is not None:
                return v
    return None


def _records(x):
    """Every list of records (dicts) in a JSON document."""
    if isinstance(x, dict):
        for v in x.values():
            yield from _records(v)
    elif isinstance(x, list):
        if x and all(isinstance(r, dict) for r in x):
            yield x
        for v in x:
            yield from _records(v)


def _spread_of(record: dict) -> float | None:
    for name in ("spread_J", "spread"):
        v = _as_number(record.get(name))
        if v is not None:
            return v
    return None


def _same_cell(cell: str, value) -> bool:
    """A CSV cell and a JSON value are the same (numbers as numbers, None as empty)."""
    a, b = _as_number(cell), _as_number(value)
    return a == b if a is not None and b is not None else str(value) == (cell or "None")


def csv_spreads(problem_dir: Path) -> dict:
    """{(csv name, row number): spread} from the problem's JSON documents: a CSV whose rows
    are the records of a JSON list (as many, each CSV value equal to the record's field of
    that name) takes each record's spread; a CSV a record names (``histories_csv``) takes
    that record's spread for every row."""
    docs = [json.loads(p.read_text()) for p in problem_dir.glob("*.json")]
    lists = [rs for d in docs for rs in _records(d)]
    out = {}
    for f in problem_dir.glob("*.csv"):
        rows = list(csv.DictReader(io.StringIO(f.read_text())))
        for rs in lists:
            for r in rs:
                if r.get("histories_csv") == f.name and _spread_of(r) is not None:
                    out |= {(f.name, i): _spread_of(r) for i in range(1, len(rows) + 1)}
            if len(rs) != len(rows) or not rows:
                continue
            common = [c for c in rows[0] if all(c in r for r in rs)]
            if "design" not in common:
                continue
            if all(
                _same_cell(row[c], rec[c])
                for row, rec in zip(rows, rs, strict=True)
                for c in common
            ):
                for i, rec in enumerate(rs, 1):
                    if _spread_of(rec) is not None:
                        out[(f.name, i)] = _spread_of(rec)
    return out


def compare_file(committed: Path, fresh: Path, spreads: dict | None = None) -> dict:
    """{'same': bool, 'differ': [(field, committed, fresh, rel, spread)], 'text': bool}:
    ``spread`` the spread of the local optima its record reports (None: none; a CSV row's
    from ``spreads``, csv_spreads)."""
    a, b = committed.read_bytes(), fresh.read_bytes()
    if a == b:
        return {"same": True, "differ": [], "text": False}
    if committed.suffix == ".json":
        da, db = dict(_numbers(json.loads(a))), dict(_numbers(json.loads(b)))
    elif committed.suffix == ".csv":
        da, db = _table(a.decode()), _table(b.decode())
    else:  # Markdown and LaTeX: rendered from the same numbers as the CSV and JSON
        return {"same": False, "differ": [], "text": True}
    out = []
    for k in sorted(set(da) | set(db)):
        x, y = da.get(k), db.get(k)
        if x == y or k.rsplit(".", 1)[-1].split("[")[0] in EXEMPT:
            continue
        sa, sb = row_spread(da, k), row_spread(db, k)
        if committed.suffix == ".csv" and sa is None:
            sa = (spreads or {}).get((committed.name, int(k.split(".")[0].split()[1])))
        spread = None if sa is None and sb is None else max(sa or 0.0, sb or 0.0)
        fx, fy = _as_number(x), _as_number(y)
        if fx is None or fy is None or math.isnan(fx) != math.isnan(fy):
            out.append((k, x, y, math.inf, spread))
            continue
        rel = abs(fx - fy) / max(abs(fx), abs(fy), 1e-300)
        if _is_diagnostic(k) and abs(fx - fy) <= DIAGNOSTIC_ABS_TOL:
            continue
        if rel > REL_TOL:
            out.append((k, x, y, rel, spread))
    return {"same": False, "differ": out, "text": False}


def run_problem(name: str, out: Path) -> float:
    env = os.environ | ELSEWHERE | {"PYTHONWARNINGS": "error::ImportWarning"}
    exe = str(Path(sys.executable).with_name("vsaopt"))
    cmd = [exe, "solve", name, "--no-figures", "-q", "--out", str(out)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def check(names: list[str], results: Path, tmp: Path, *, run: bool = True) -> list[dict]:
    rows = []
    for name in names:
        committed = results / name
        fresh = tmp / name
        seconds = run_problem(name, fresh) if run else None
        files = sorted(
            p for p in committed.rglob("*") if p.suffix in SUFFIXES and p.name not in NOT_COMMITTED
        )
        same, text, differ = 0, [], []
        spreads = csv_spreads(committed)
        for f in files:
            g = fresh / f.relative_to(committed)
            if not g.exists():
                differ.append((str(f.relative_to(committed)), "present", "missing", math.inf, None))
                continue
            c = compare_file(f, g, spreads)
            same += c["same"]
            if c["text"]:
                text.append(str(f.relative_to(committed)))
            differ += [(f"{f.relative_to(committed)}: {k}", *rest) for k, *rest in c["differ"]]
        rows.append(
            {
                "problem": name,
                "files": len(files),
                "same_bytes": same,
                "text_differs": text,
                "numbers_beyond_tol": [list(d) for d in differ],
                "seconds": seconds,
            }
        )
    return rows


def markdown(rows: list[dict]) -> str:
    env = " ".join(f"{k}={v!r}" for k, v in ELSEWHERE.items())
    lines = [
        "# Reproduction on another machine (emulated CPU)",
        "",
        f"Each named problem run with `{env}` (other BLAS kernels, numpy without AVX/FMA) by",
        "`python tests/benchmarks/reproduce_elsewhere.py`, compared with its committed files:",
        f"numbers beyond {REL_TOL:g} relative are listed (iteration counts excepted; a "
        f"dimensionless diagnostic, itself relative, within {DIAGNOSTIC_ABS_TOL:g} absolute "
        "passes). A number of a record that reports the spread of its local optima "
        "(`spread_J` or `spread`, from its multi-start) is listed with that spread: those "
        "records say that they may move within it.",
        "",
        "| problem | files | same bytes | numbers beyond 1e-6 | of them in records with a spread "
        "| Markdown/LaTeX that differ |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        n = len(r["numbers_beyond_tol"])
        with_spread = sum(1 for d in r["numbers_beyond_tol"] if len(d) > 4 and d[4] is not None)
        lines.append(
            f"| `{r['problem']}` | {r['files']} | {r['same_bytes']} | {n} | {with_spread} | "
            f"{', '.join(r['text_differs']) or '-'} |"
        )
    for r in rows:
        if not r["numbers_beyond_tol"]:
            continue
        lines += [
            "",
            f"## {r['problem']}",
            "",
            "| field | committed | fresh | rel | its record's spread |",
            "|---|---|---|---|---|",
        ]
        for k, x, y, rel, *sp in r["numbers_beyond_tol"][:40]:
            spread = f"{sp[0]:.3g}" if sp and sp[0] is not None else "-"
            lines.append(f"| {k} | {x} | {y} | {rel:.3g} | {spread} |")
        if len(r["numbers_beyond_tol"]) > 40:
            lines.append(f"| ... {len(r['numbers_beyond_tol']) - 40} more | | | | |")
    return "\n".join(lines) + "\n"


def main() -> int:
    from vsaopt.config.problem import catalogue

    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/benchmarks")
    ap.add_argument("--results", default="results")
    ap.add_argument("--only", nargs="+", default=None)
    ap.add_argument("--fresh", default=None, help="keep the emulated runs in this directory")
    ap.add_argument(
        "--compare-only", action="store_true", help="compare the runs already in --fresh"
    )
    args = ap.parse_args()
    names = [n for n, kind, _ in catalogue() if kind not in ("sweep", "invalid")]
    names = [n for n in names if (Path(args.results) / n).is_dir()]
    if args.only:
        names = [n for n in names if n in args.only]
    if args.fresh:
        rows = check(names, Path(args.results), Path(args.fresh), run=not args.compare_only)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            rows = check(names, Path(args.results), Path(tmp))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    previous = out / "reproduce_elsewhere.json"
    if args.only and previous.is_file():  # keep the other problems' rows of the last run
        done = {r["problem"] for r in rows}
        kept = [r for r in json.loads(previous.read_text()) if r["problem"] not in done]
        rows = sorted(kept + rows, key=lambda r: r["problem"])
    (out / "reproduce_elsewhere.json").write_text(json.dumps(rows, indent=2, default=str) + "\n")
    (out / "reproduce_elsewhere.md").write_text(markdown(rows))
    bad = [r["problem"] for r in rows if r["numbers_beyond_tol"]]
    print(f"{len(rows)} problems; numbers beyond {REL_TOL:g}: {', '.join(bad) or 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
