"""Parameter sweeps: many independent solves of one problem, locally or on a Dask cluster.

A sweep file is a problem file of ``kind = "sweep"`` with a ``[sweep]`` table:

    [sweep]
    problem = "paper-baseline"      # the base problem (name or path)
    fix_calibration = true          # calibrate the release speed once, on the base problem
                                    # with the [sweep.set] overrides (grid included)
    warm_start = true               # warm-start each point from its finished neighbour
    [sweep.grid]                    # cartesian product of these lists
    "body.m_ball" = [0.0, 0.1, 0.2]
    [sweep.zip]                     # lists of equal length, taken together
    "throw.release_speed" = {start = 20.0, stop = 40.0, num = 5}
    [sweep.set]                     # fixed overrides for every point
    "evaluation.grid_points" = 2001

Each point is the base problem's settings with its overrides, validated up front. Points
are solved in ``lanes`` (contiguous runs of neighbouring points): a lane solves its points
in order, each warm-started from the previous one; lanes run in parallel on local
processes or on Dask workers. Workers receive plain data (the resolved settings), never
paths or live objects. Every finished point is appended at once, as one line of JSON, to
``points.jsonl`` in the output directory, so an interrupted sweep loses no finished
point; ``resume`` skips the points already there. A failing point is recorded with its
status and does not stop the sweep.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import json
import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from vsaopt.errors import InputError, SolverFailed, SweepInterrupted, VsaoptError
from vsaopt.problem import Problem, _merge, _validate, load_problem, resolve_path

SWEEP_KEYS = ("problem", "fix_calibration", "warm_start", "grid", "zip", "set", "lanes", "report")


@dataclass(frozen=True)
class SweepPoint:
    """One point: its id (hash of its overrides), overrides and resolved settings."""

    index: int
    point_id: str
    overrides: dict
    settings: dict


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: its name and points, in neighbour order."""

    name: str
    base: str
    points: tuple[SweepPoint, ...]
    warm_start: bool
    lanes: int | None
    report: dict | None = None


def _values(where: str, key: str, v) -> list:
    if isinstance(v, dict):
        if set(v) != {"start", "stop", "num"}:
            raise InputError(f"{where}: {key} must be a list or {{start, stop, num}}")
        num = v["num"]
        if not (isinstance(num, int) and num >= 1):
            raise InputError(f"{where}: {key}.num must be an integer >= 1")
        a, b = float(v["start"]), float(v["stop"])
        return [a + (b - a) * i / (num - 1) if num > 1 else a for i in range(num)]
    if not isinstance(v, list) or not v:
        raise InputError(f"{where}: {key} must be a non-empty list of values")
    return v


def _nested(dotted: dict) -> dict:
    out: dict = {}
    for key, v in dotted.items():
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out


def point_id(overrides: dict) -> str:
    """Stable id of a point: the hash of its canonical overrides."""
    return hashlib.sha1(json.dumps(overrides, sort_keys=True).encode()).hexdigest()[:12]


def load_sweep(name_or_path: str) -> Sweep:
    """Read and validate a sweep file; every point is validated before any work."""
    import tomllib

    path = resolve_path(name_or_path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path}: cannot read sweep file ({exc.__class__.__name__})") from None
    where = str(path)
    if raw.get("kind") != "sweep":
        raise InputError(f'{where}: kind must be "sweep" for `vsaopt sweep`')
    for key in raw:
        if key not in ("kind", "description", "name", "sweep"):
            raise InputError(f"{where}: unknown key {key!r} in a sweep file")
    sw = raw.get("sweep")
    if not isinstance(sw, dict):
        raise InputError(f"{where}: missing [sweep] table")
    for key in sw:
        if key not in SWEEP_KEYS:
            import difflib

            close = difflib.get_close_matches(key, SWEEP_KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise InputError(f"{where}: unknown key sweep.{key!r}{hint}")
    base = sw.get("problem")
    if not isinstance(base, str):
        raise InputError(f"{where}: sweep.problem must name the base problem")
    sibling = path.parent / f"{base}.toml"
    base_ref = str(sibling) if sibling.is_file() else base
    grid = {k: _values(where, f"sweep.grid.{k}", v) for k, v in sw.get("grid", {}).items()}
    zipped = {k: _values(where, f"sweep.zip.{k}", v) for k, v in sw.get("zip", {}).items()}
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        raise InputError(f"{where}: the lists of [sweep.zip] must have equal lengths")
    if not grid and not zipped:
        raise InputError(f"{where}: a sweep needs [sweep.grid] or [sweep.zip] values")
    fixed = _nested(sw.get("set", {}))
    _validate(fixed, f"{where}: sweep.set")
    warm = sw.get("warm_start", True)
    lanes = sw.get("lanes")
    if not isinstance(warm, bool):
        raise InputError(f"{where}: sweep.warm_start must be true or false")
    if lanes is not None and not (isinstance(lanes, int) and lanes >= 1):
        raise InputError(f"{where}: sweep.lanes must be an integer >= 1")
    base_problem = load_problem(base_ref, fixed, source="sweep.set")
    if sw.get("fix_calibration", False):
        fixed = _merge(fixed, _calibrated_speed(base_problem))
    combos = [dict(zip(grid, c, strict=True)) for c in itertools.product(*grid.values())]
    zrows = [dict(zip(zipped, c, strict=True)) for c in zip(*zipped.values(), strict=True)]
    points = []
    for i, (g, z) in enumerate(itertools.product(combos or [{}], zrows or [{}])):
        dotted = g | z
        ov = _merge(fixed, _nested(dotted))
        try:
            prob = load_problem(base_ref, ov, source="sweep point")
        except InputError as exc:
            raise InputError(f"{where}: point {dotted}: {exc}") from None
        points.append(SweepPoint(i, point_id(ov), ov, prob.settings))
    name = raw.get("name") or path.stem
    report = sw.get("report")
    if report is not None:
        from vsaopt.sweep_report import check_report

        if not isinstance(report, dict):
            raise InputError(f"{where}: sweep.report must be a table")
        check_report(report, where)
    return Sweep(name, base_ref, tuple(points), warm, lanes, report)


def _calibrated_speed(problem: Problem) -> dict:
    """Overrides fixing the base problem's calibrated release speed for every point."""
    from vsaopt.baseline import calibrate_release_speed
    from vsaopt.problem import to_baseline_spec

    spec = to_baseline_spec(problem)
    if spec.calibrate is None:
        return {}
    w = calibrate_release_speed(
        spec.calibrate,
        spec.calibration_target_J,
        throw=spec.throw,
        model=spec.model,
        n=spec.grid_points,
        quantity=spec.calibration_quantity,
    )
    return {"throw": {"release_speed": w}}


def _flatten(doc: dict) -> dict:
    """The scalar figures of a solve document, keyed design.key / design.objective.key."""
    row = {}
    for design, d in doc.get("designs", {}).items():
        for k, v in d.items():
            if isinstance(v, int | float | str | bool) or v is None:
                row[f"{design}.{k}"] = v
    for r in doc.get("results", []):
        design = r.get("design")
        if design == "serial" and r.get("serial_drive") == "input":
            design = "serial_input"  # the deflection form, apart from the paper's form
        prefix = f"{design}.{r.get('objective')}"
        for k, v in r.items():
            if k not in ("design", "objective", "serial_drive") and (
                isinstance(v, int | float | str | bool) or v is None
            ):
                row[f"{prefix}.{k}"] = v
    if "release_speed_rad_per_s" in doc:
        row["release_speed_rad_per_s"] = doc["release_speed_rad_per_s"]
    return row


def solve_point(name: str, settings: dict, warm: dict | None = None) -> dict:
    """Solve one point from plain data; returns {'row', 'status', 'warm', 'seconds'}.

    Runs in a worker process: rebuilds the problem from its resolved settings.
    """
    from vsaopt.problem import _check_consistency
    from vsaopt.runner import solve_problem_full

    t0 = time.perf_counter()
    try:
        _check_consistency(settings, name)
        prob = Problem(name, None, settings)
        doc, _, warm_out = solve_problem_full(prob, None, figures=False, warm_start=warm)
        status, row = "ok", _flatten(doc)
    except SolverFailed as exc:
        status, warm_out, row = f"solver-failed: {exc}", None, {}
    except VsaoptError as exc:
        status, warm_out, row = f"error: {exc}", None, {}
    return {"row": row, "status": status, "warm": warm_out, "seconds": time.perf_counter() - t0}


class Progress:
    """A progress bar with ETA on a terminal, one plain line per point otherwise."""

    def __init__(self, total: int, *, stream=None) -> None:
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.lock = threading.Lock()

    def step(self, pid: str, status: str) -> None:
        with self.lock:
            self.done += 1
            el = time.perf_counter() - self.t0
            eta = el / self.done * (self.total - self.done)
            if self.tty:
                n = int(30 * self.done / max(self.total, 1))
                bar = "#" * n + "-" * (30 - n)
                self.stream.write(f"\r[{bar}] {self.done}/{self.total} ETA {eta:5.0f} s")
                if self.done == self.total:
                    self.stream.write("\n")
            else:
                self.stream.write(
                    f"[{self.done}/{self.total}] point {pid} {status} "
                    f"(elapsed {el:.1f} s, ETA {eta:.0f} s)\n"
                )
            self.stream.flush()


def _append(path: Path, record: dict) -> None:
    """Append one JSON line in a single write (atomic for O_APPEND), then fsync."""
    line = (json.dumps(record, sort_keys=True) + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)


def read_points(out_dir: Path) -> list[dict]:
    """Finished points of a sweep directory (a torn last line is ignored)."""
    p = Path(out_dir) / "points.jsonl"
    if not p.is_file():
        return []
    out = []
    for line in p.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return out


def _lanes(points: list[SweepPoint], n_lanes: int) -> list[list[SweepPoint]]:
    size = math.ceil(len(points) / max(n_lanes, 1))
    return [points[i : i + size] for i in range(0, len(points), size)]


def run_sweep(
    sweep: Sweep,
    out_dir: Path,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    warm_start: bool | None = None,
    progress: bool = True,
) -> list[dict]:
    """Solve every missing point; returns the tidy table (one dict per point, in order)."""
    out_dir = Path(out_dir)
    client = _connect(scheduler) if scheduler else None  # before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    store = out_dir / "points.jsonl"
    if not resume and store.exists():
        store.unlink()
    done = {r["point_id"] for r in read_points(out_dir)}
    todo = [p for p in sweep.points if p.point_id not in done]
    warm = sweep.warm_start if warm_start is None else warm_start
    n_lanes = sweep.lanes or max(workers, 1) * (2 if workers > 1 else 1)
    prog = Progress(len(todo)) if progress else None

    def record(pt: SweepPoint, res: dict) -> None:
        rec = {
            "index": pt.index,
            "point_id": pt.point_id,
            "overrides": pt.overrides,
            "status": res["status"],
            "seconds": res["seconds"],
        } | res["row"]
        _append(store, rec)
        if prog:
            prog.step(pt.point_id, res["status"])

    lanes = _lanes(todo, n_lanes)
    if client is not None:
        _run_dask(client, sweep.name, lanes, warm, record)
    elif workers <= 1:
        for lane in lanes:
            prev = None
            for pt in lane:
                res = solve_point(sweep.name, pt.settings, prev if warm else None)
                record(pt, res)
                prev = res["warm"]
    else:
        _run_local(workers, sweep.name, lanes, warm, record)
    return tidy_table(sweep, out_dir)


def _run_local(workers, name, lanes, warm, record) -> None:
    """Lanes on local worker processes; Ctrl-C or a dead worker stops after finished points."""
    import multiprocessing as mp
    from concurrent.futures.process import BrokenProcessPool

    ctx = mp.get_context("spawn")
    stop = threading.Event()
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:

        def lane_runner(lane):
            prev = None
            for pt in lane:
                if stop.is_set():
                    return
                res = pool.submit(solve_point, name, pt.settings, prev if warm else None).result()
                record(pt, res)
                prev = res["warm"]

        with cf.ThreadPoolExecutor(max_workers=len(lanes) or 1) as threads:
            futures = [threads.submit(lane_runner, lane) for lane in lanes]
            try:
                for f in futures:
                    f.result()
            except BrokenProcessPool:
                stop.set()
                raise SweepInterrupted(
                    "a worker process died; finished points are kept, rerun with --resume"
                ) from None
            except KeyboardInterrupt:
                stop.set()
                pool.shutdown(wait=False, cancel_futures=True)
                raise


def _connect(address: str):
    """A Dask distributed Client for the scheduler at ``address``."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs dask distributed: pip install 'vsaopt[dask]'") from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect ({exc})") from None


def _run_dask(client, name, lanes, warm, record) -> None:
    """Lanes on a Dask cluster (each point depends on its lane's previous one); closes the
    client."""
    from distributed import as_completed

    try:
        futures = {}
        for lane in lanes:
            prev = None
            for pt in lane:
                fut = client.submit(
                    _dask_point,
                    name,
                    pt.settings,
                    prev if warm else None,
                    pure=False,
                    key=f"vsaopt-{pt.point_id}-{time.time_ns()}",
                )
                futures[fut] = pt
                prev = fut
        for fut in as_completed(list(futures)):
            record(futures[fut], fut.result())
    finally:
        client.close()


def _dask_point(name: str, settings: dict, prev: dict | None) -> dict:
    """Dask task: the previous point's result (a finished future's value) gives the warm start."""
    return solve_point(name, settings, prev["warm"] if prev else None)


def tidy_table(sweep: Sweep, out_dir: Path) -> list[dict]:
    """One row per finished point, in sweep order: index, id, parameters, status, results."""
    by_id = {r["point_id"]: r for r in read_points(out_dir)}
    rows = []
    for pt in sweep.points:
        r = by_id.get(pt.point_id)
        if r is None:
            continue
        head = {"index": pt.index, "point_id": pt.point_id} | _dotted(pt.overrides)
        head["status"] = r["status"]
        skip = {"index", "point_id", "overrides", "status"}
        rows.append(head | {k: r[k] for k in sorted(r) if k not in skip})
    return rows


def _dotted(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out |= _dotted(v, key + ".")
        else:
            out[key] = v
    return out


def write_sweep_tables(rows: list[dict], out_dir: Path) -> None:
    """The tidy table as table.md / table.csv / table.tex (deterministic column order)."""
    from vsaopt.tables import to_csv, to_latex, to_markdown

    if not rows:
        return
    cols: list[str] = []
    for r in rows:
        # timings stay in points.jsonl; the tables hold only reproducible figures
        cols += [k for k in r if k not in cols and k != "seconds" and not k.endswith("time_s")]
    out_dir = Path(out_dir)
    (out_dir / "table.csv").write_text(to_csv(rows, cols))
    (out_dir / "table.md").write_text(to_markdown(rows, cols))
    (out_dir / "table.tex").write_text(to_latex(rows, cols))


def measure_throughput(
    sweep: Sweep,
    out_dir: Path,
    *,
    configs: tuple[tuple[int, bool], ...] = ((1, False), (1, True), (2, False), (2, True)),
) -> list[dict]:
    """Points per second and Ipopt iterations for (workers, warm start) configurations.

    Each configuration solves the whole sweep afresh in a scratch directory under out_dir;
    iterations are summed over every ``*.iterations`` column of the points.
    """
    import shutil

    rows = []
    for workers, warm in configs:
        scratch = Path(out_dir) / f".throughput-{workers}-{int(warm)}"
        shutil.rmtree(scratch, ignore_errors=True)
        t0 = time.perf_counter()
        table = run_sweep(sweep, scratch, workers=workers, warm_start=warm, progress=False)
        wall = time.perf_counter() - t0
        ok = [r for r in table if r["status"] == "ok"]
        iters = sum(
            int(v) for r in ok for k, v in r.items() if k.endswith(".iterations") and v is not None
        )
        rows.append(
            {
                "workers": workers,
                "warm_start": warm,
                "points": len(table),
                "solved": len(ok),
                "wall_time_s": wall,
                "points_per_s": len(table) / wall,
                "ipopt_iterations": iters,
                "iterations_per_point": iters / max(len(ok), 1),
            }
        )
        shutil.rmtree(scratch, ignore_errors=True)
    base = rows[0]
    for r in rows:
        r["speedup_vs_1_worker_cold"] = r["points_per_s"] / base["points_per_s"]
        r["iterations_vs_cold"] = r["ipopt_iterations"] / max(base["ipopt_iterations"], 1)
    return rows
