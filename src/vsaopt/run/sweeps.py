"""Parameter sweeps: many independent solves of one problem, locally or on a Dask cluster.

A sweep file is a problem file of ``kind = "sweep"`` with a ``[sweep]`` table:

    [sweep]
    problem = "paper-baseline"      # the base problem (name or path)
    fix_calibration = true          # calibrate the release speed once, on the base problem
                                    # with the [sweep.set] overrides (grid included)
    warm_start = true               # warm-start each point from its chain predecessor
    lanes = 4                       # optional: the number of warm-start chains
    [sweep.grid]                    # cartesian product of these lists
    "body.m_ball" = [0.0, 0.1, 0.2]
    [sweep.zip]                     # lists of equal length, taken together
    "throw.release_speed" = {start = 20.0, stop = 40.0, num = 5}
    [sweep.set]                     # fixed overrides for every point
    "evaluation.grid_points" = 2001

Each point is the base problem's settings with its overrides, validated up front. With
warm start the points form ``lanes`` (warm-start chains: contiguous runs of neighbouring
points, ``CHAIN`` points each unless ``lanes`` is given): the first point of a chain is
solved cold, every other one warm-started from its chain predecessor. The chains are a
property of the sweep definition, never of workers, kills or resumes, so a point's numbers
(iteration counts included) are the same however the sweep is run: on resume, a chain with
missing points is solved again from its start, recording only the missing points. Without
warm start every point is solved cold, on its own. Chains run in parallel on local
processes or on Dask workers. Workers receive plain data (the resolved settings), never
paths or live objects. Every finished point is appended at once, as one line of JSON, to
``points.jsonl`` in the output directory, so an interrupted sweep loses no finished
point; ``resume`` skips the points already there. A point's id is the hash of its fully
resolved settings and of the record schema (vsaopt.config.sweep_spec.point_id), so a
``resume`` that finds records of another sweep, or of this one before its settings (or its
base problem's) changed, refuses in one line instead of mixing them. When the sweep
ends, ``points.jsonl`` is rewritten in point order, so that a finished sweep's files do
not depend on how it ran; wall-clock timings go to ``timings.jsonl`` beside it (not
committed). A failing point is recorded with its status and does not stop the sweep.

Storage: vsaopt.run.sweep_store; solving the points, locally or on Dask: vsaopt.run.sweep_workers.

Limits (checked at load time): at most ``POINTS_MAX`` points; grid and zip lists without
duplicate values; a key in at most one of [sweep.grid], [sweep.zip] and [sweep.set].
"""

from __future__ import annotations

import math
import os
import stat
import threading
import time
from pathlib import Path

from vsaopt.config.sweep_spec import (  # noqa: F401 (the sweep API's names, re-exported)
    CHAIN,
    POINTS_MAX,
    SWEEP_KEYS,
    Sweep,
    SweepPoint,
    point_id,
)
from vsaopt.config.sweep_spec import load_sweep as _load_sweep
from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.files import kind_of, remove_entry, write_file
from vsaopt.reports.common import is_timing
from vsaopt.run import check_workers
from vsaopt.run.baseline_run import calibrated
from vsaopt.run.sweep_store import (
    append_record,
    canonical_store,
    drop_torn_tail,
    read_points,
    tidy_table,
    write_sweep_tables,
)
from vsaopt.run.sweep_workers import (
    DASK_LOST_TIMEOUT_S,
    Progress,
    check_scheduler_address,
    connect,
    dask_timeout,
    run_dask,
    run_local,
    solve_point,
)


def load_sweep(name_or_path: str, overrides: dict | None = None, source: str = "--set") -> Sweep:
    """A sweep file loaded and checked (vsaopt.config.sweep_spec.load_sweep), the paper's
    calibration at hand for ``sweep.fix_calibration``."""
    return _load_sweep(name_or_path, overrides, source, calibrate=calibrated)


def _chains(sweep: Sweep, warm: bool) -> list[list[SweepPoint]]:
    """The warm-start chains of a sweep: a property of its definition only."""
    pts = list(sweep.points)
    if not warm:
        return [[p] for p in pts]
    n = sweep.lanes or max(1, math.ceil(len(pts) / CHAIN))
    size = math.ceil(len(pts) / n)
    return [pts[i : i + size] for i in range(0, len(pts), size)]


def _jobs(chains: list[list[SweepPoint]], done: set[str]) -> list[list[tuple[SweepPoint, bool]]]:
    """(point, record?) runs to solve: each chain with a missing point, from its start to its
    last missing point (the finished ones before are solved again, for their warm start,
    and not recorded)."""
    jobs = []
    for chain in chains:
        missing = [i for i, p in enumerate(chain) if p.point_id not in done]
        if missing:
            jobs.append([(p, p.point_id not in done) for p in chain[: missing[-1] + 1]])
    return jobs


def _check_resumable(sweep: Sweep, store: Path, records: list[dict]) -> None:
    """Refuse to resume into a store holding points that are not this sweep's."""
    known = {p.point_id for p in sweep.points}
    foreign = [r for r in records if r["point_id"] not in known]
    if foreign:
        raise InputError(
            f"{store}: {len(foreign)} of its {len(records)} record(s) are not points of sweep "
            f"{sweep.name} as now defined (e.g. point_id {excerpt(foreign[0]['point_id'])}: "
            "another sweep, or changed settings); --resume continues the same sweep only: "
            "give another --out, or run without --resume to recompute every point"
        )


def _check_replaceable(path: Path) -> None:
    """Refuse a sweep record file that is a directory, a FIFO or a device (a regular file
    or a symbolic link is fine: it is read without following or replaced)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        raise InputError(f"{path}: is {kind_of(mode)}; expected a sweep record file (regular)")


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
    """Solve every missing point; returns the tidy table (one dict per point, in order).

    Before any work: ``workers`` is checked (TypeError, InputError), and with ``resume`` a
    points.jsonl holding records of another sweep (or of this one with other settings:
    their point ids differ) is refused, as is a symbolic link there; without ``resume`` the
    old records are removed (a link is removed itself, never followed)."""
    check_workers(workers)
    out_dir = Path(out_dir)
    store = out_dir / "points.jsonl"
    records = read_points(out_dir) if resume else []
    _check_resumable(sweep, store, records)
    done = {r["point_id"] for r in records}
    for name in ("points.jsonl", "timings.jsonl"):
        _check_replaceable(out_dir / name)
    if scheduler:
        dask_timeout()  # a bad $VSAOPT_DASK_TIMEOUT is refused before connecting
    client = connect(scheduler) if scheduler else None  # before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        drop_torn_tail(store)
        if os.path.islink(out_dir / "timings.jsonl"):
            remove_entry(out_dir / "timings.jsonl")  # the link itself (timings are not kept)
    else:
        for old in (store, out_dir / "timings.jsonl"):
            remove_entry(old)
    warm = sweep.warm_start if warm_start is None else warm_start
    jobs = _jobs(_chains(sweep, warm), done)
    prog = Progress(sum(rec for job in jobs for _, rec in job)) if progress else None
    lock = threading.Lock()

    def record(pt: SweepPoint, res: dict) -> None:
        rec = {
            "index": pt.index,
            "point_id": pt.point_id,
            "overrides": pt.overrides,
            "status": res["status"],
        } | {k: v for k, v in res["row"].items() if not is_timing(k)}
        times = {"point_id": pt.point_id, "seconds": res["seconds"]} | {
            k: v for k, v in res["row"].items() if is_timing(k)
        }
        with lock:
            append_record(store, rec)
            append_record(out_dir / "timings.jsonl", times, sync=False)
        if prog:
            prog.step(pt.point_id, res["status"])

    if client is not None:
        run_dask(client, sweep.name, jobs, warm, record)
    elif workers <= 1:
        for job in jobs:
            prev = None
            for pt, rec in job:
                res = solve_point(sweep.name, pt.settings, prev if warm else None)
                if rec:
                    record(pt, res)
                prev = res["warm"]
    else:
        run_local(workers, sweep.name, jobs, warm, record)
    canonical_store(sweep, out_dir)
    return tidy_table(sweep, out_dir)


def write_throughput(sweep: Sweep, rows: list[dict], out_dir: Path) -> str:
    """throughput.md / throughput.csv of measure_throughput's rows; returns the table."""
    from vsaopt.reports.tables import to_csv, to_markdown

    out_dir = Path(out_dir)
    write_file(
        out_dir / "throughput.md",
        f"# Throughput of `vsaopt sweep {sweep.name}`\n\n"
        f"{len(sweep.points)} points; measured on {os.cpu_count()} cores by "
        f"`vsaopt sweep {sweep.name} --measure-throughput`.\n\n" + to_markdown(rows),
    )
    write_file(out_dir / "throughput.csv", to_csv(rows))
    return to_markdown(rows)


def with_reuse(sweep: Sweep, reuse: bool) -> Sweep:
    """The sweep with every point's ``ocp.reuse_solvers`` set to ``reuse`` (point ids kept:
    for measurements in scratch directories)."""
    from dataclasses import replace

    pts = tuple(
        replace(p, settings=replace(p.settings, ocp=replace(p.settings.ocp, reuse_solvers=reuse)))
        for p in sweep.points
    )
    return replace(sweep, points=pts)


#: (workers, warm start, reused solvers) of ``measure_throughput``.
THROUGHPUT_CONFIGS = (
    (1, False, False),
    (1, True, False),
    (2, False, False),
    (2, True, False),
    (2, False, True),
    (2, True, True),
)


def measure_throughput(
    sweep: Sweep,
    out_dir: Path,
    *,
    configs: tuple[tuple[int, bool, bool], ...] = THROUGHPUT_CONFIGS,
) -> list[dict]:
    """Points per second and Ipopt iterations for (workers, warm start, reused solvers)
    configurations.

    Each configuration solves the whole sweep afresh in a scratch directory under out_dir
    (reused solvers: every point's ``ocp.reuse_solvers`` set, a fresh process cache per
    worker; in this process, the cache it holds); iterations are summed over every
    ``*.iterations`` column of the points.
    """
    rows = []
    for workers, warm, reuse in configs:
        scratch = Path(out_dir) / f".throughput-{workers}-{int(warm)}-{int(reuse)}"
        remove_entry(scratch)  # a link planted there is removed itself, never followed
        t0 = time.perf_counter()
        table = run_sweep(
            with_reuse(sweep, reuse), scratch, workers=workers, warm_start=warm, progress=False
        )
        wall = time.perf_counter() - t0
        ok = [r for r in table if r["status"] == "ok"]
        iters = sum(
            int(v) for r in ok for k, v in r.items() if k.endswith(".iterations") and v is not None
        )
        rows.append(
            {
                "workers": workers,
                "warm_start": warm,
                "reuse_solvers": reuse,
                "points": len(table),
                "solved": len(ok),
                "wall_time_s": wall,
                "points_per_s": len(table) / wall,
                "ipopt_iterations": iters,
                "iterations_per_point": iters / max(len(ok), 1),
            }
        )
        remove_entry(scratch)
    base = rows[0]
    for r in rows:
        r["speedup_vs_1_worker_cold"] = r["points_per_s"] / base["points_per_s"]
        r["iterations_vs_cold"] = r["ipopt_iterations"] / max(base["ipopt_iterations"], 1)
    return rows


__all__ = [
    "CHAIN",
    "DASK_LOST_TIMEOUT_S",
    "POINTS_MAX",
    "THROUGHPUT_CONFIGS",
    "Sweep",
    "SweepPoint",
    "check_scheduler_address",
    "load_sweep",
    "measure_throughput",
    "point_id",
    "read_points",
    "run_sweep",
    "solve_point",
    "tidy_table",
    "with_reuse",
    "write_sweep_tables",
    "write_throughput",
]
