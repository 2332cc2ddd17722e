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
point; ``resume`` skips the points already there. When the sweep ends, ``points.jsonl`` is
rewritten in point order, so that a finished sweep's files do not depend on how it ran;
wall-clock timings go to ``timings.jsonl`` beside it (not committed). A failing point is
recorded with its status and does not stop the sweep.

Limits (checked at load time): at most ``POINTS_MAX`` points; grid and zip lists without
duplicate values; a key in at most one of [sweep.grid], [sweep.zip] and [sweep.set].
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import hashlib
import itertools
import json
import math
import os
import re
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from vsaopt.build import calibrated
from vsaopt.errors import InputError, SolverFailed, SweepInterrupted, VsaoptError, excerpt
from vsaopt.problem import (
    SLUG_FORM,
    default_name,
    is_slug,
    is_text,
    key_text,
    load,
    merge,
    named_or_sibling,
    problem_of,
    read_toml,
    resolve_path,
    validate,
)
from vsaopt.settings import Settings
from vsaopt.tables import is_timing

SWEEP_KEYS = ("problem", "fix_calibration", "warm_start", "grid", "zip", "set", "lanes", "report")
#: Most points a sweep may have (grid x zip), and the default warm-start chain length.
POINTS_MAX = 10000
CHAIN = 8
#: Seconds without any Dask worker (or without the scheduler) before a sweep stops.
DASK_LOST_TIMEOUT_S = 60.0


@dataclass(frozen=True)
class SweepPoint:
    """One point: its id (hash of its overrides), overrides and resolved settings."""

    index: int
    point_id: str
    overrides: dict
    settings: Settings


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: its name and points, in neighbour order."""

    name: str
    base: str
    points: tuple[SweepPoint, ...]
    warm_start: bool
    lanes: int | None
    report: dict | None = None


def _finite(v) -> bool:
    if isinstance(v, bool) or not isinstance(v, int | float):
        return False
    return abs(v) <= 2**53 if isinstance(v, int) else math.isfinite(v)


def _values(where: str, key: str, v) -> list:
    if isinstance(v, dict):
        if set(v) != {"start", "stop", "num"}:
            raise InputError(f"{where}: {key} must be a list or {{start, stop, num}}")
        num = v["num"]
        if not (isinstance(num, int) and not isinstance(num, bool) and 1 <= num <= POINTS_MAX):
            raise InputError(
                f"{where}: {key}.num must be an integer in 1..{POINTS_MAX}, got {excerpt(num)}"
            )
        for end in ("start", "stop"):
            if not _finite(v[end]) or abs(v[end]) > 1e12:
                raise InputError(
                    f"{where}: {key}.{end} must be a number (|x| <= 1e12), got {excerpt(v[end])}"
                )
        if num > 1 and v["start"] == v["stop"]:
            raise InputError(f"{where}: {key}: start = stop with num > 1 gives duplicate values")
        a, b = float(v["start"]), float(v["stop"])
        return [a + (b - a) * i / (num - 1) if num > 1 else a for i in range(num)]
    if not isinstance(v, list) or not v:
        raise InputError(
            f"{where}: {key} must be a non-empty list of values or {{start, stop, num}}"
        )
    if len(v) > POINTS_MAX:
        raise InputError(f"{where}: {key} has {len(v)} values, more than {POINTS_MAX}")
    seen = set()
    for x in v:
        canon = json.dumps(float(x) if _finite(x) else x, sort_keys=True, default=str)
        if canon in seen:
            raise InputError(f"{where}: {key} lists the value {excerpt(x)} twice")
        seen.add(canon)
    return v


def _table(where: str, sw: dict, key: str) -> dict:
    v = sw.get(key, {})
    if not isinstance(v, dict):
        raise InputError(f'{where}: sweep.{key} must be a table of "section.key" = values')
    for k in v:
        if len(k.split(".")) != 2 or not all(k.split(".")):
            raise InputError(
                f'{where}: sweep.{key}: {key_text(k)} must be a "section.key" name, e.g. '
                '"body.m_ball"'
            )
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
    path = resolve_path(name_or_path)
    raw = read_toml(path, "sweep file")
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
    name = raw.get("name") or default_name(path)
    if not is_slug(name):
        raise InputError(f"{where}: name must be {SLUG_FORM}, got {excerpt(name)}")
    if not is_text(raw.get("description", "")):
        raise InputError(f"{where}: description must be a one-line text of at most 200 characters")
    base = sw.get("problem")
    base_path = named_or_sibling(base, path) if is_slug(base) else None
    if base_path is None:
        raise InputError(
            f"{where}: sweep.problem must name the base problem (a file beside this one or a "
            f"named problem: {SLUG_FORM}), got {excerpt(base)}"
        )
    base_ref = str(base_path)
    grid = {k: _values(where, f"sweep.grid.{k}", v) for k, v in _table(where, sw, "grid").items()}
    zipped = {k: _values(where, f"sweep.zip.{k}", v) for k, v in _table(where, sw, "zip").items()}
    dotted_set = _table(where, sw, "set")
    for a, b in (("grid", grid), ("zip", zipped)):
        for other, keys in (("zip", zipped), ("set", dotted_set)):
            both = sorted(set(b) & set(keys)) if a != other else []
            if both:
                raise InputError(
                    f"{where}: {key_text(both[0])} is in both [sweep.{a}] and [sweep.{other}]; "
                    "a key may be in one of them only"
                )
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        raise InputError(f"{where}: the lists of [sweep.zip] must have equal lengths")
    if not grid and not zipped:
        raise InputError(f"{where}: a sweep needs [sweep.grid] or [sweep.zip] values")
    n_points = math.prod(len(v) for v in grid.values()) * (next(iter(lengths)) if lengths else 1)
    if n_points > POINTS_MAX:
        raise InputError(f"{where}: the sweep has {n_points} points, more than {POINTS_MAX}")
    fixed = _nested(dotted_set)
    validate(fixed, f"{where}: sweep.set")
    warm = sw.get("warm_start", True)
    lanes = sw.get("lanes")
    fix_cal = sw.get("fix_calibration", False)
    for key, v in (("warm_start", warm), ("fix_calibration", fix_cal)):
        if not isinstance(v, bool):
            raise InputError(f"{where}: sweep.{key} must be true or false, got {excerpt(v)}")
    if lanes is not None and not (
        isinstance(lanes, int) and not isinstance(lanes, bool) and 1 <= lanes <= n_points
    ):
        raise InputError(
            f"{where}: sweep.lanes must be an integer in 1..{n_points} (the number of points), "
            f"got {excerpt(lanes)}"
        )
    base_problem = load(base_ref, fixed, source="sweep.set")
    if fix_cal:
        # the base problem's calibrated speed, held for every point (and named by them)
        speed = calibrated(base_problem.settings).throw.release_speed
        if speed is not base_problem.settings.throw.release_speed:
            fixed = merge(fixed, {"throw": {"release_speed": speed}})
    combos = [dict(zip(grid, c, strict=True)) for c in itertools.product(*grid.values())]
    zrows = [dict(zip(zipped, c, strict=True)) for c in zip(*zipped.values(), strict=True)]
    points = []
    for i, (g, z) in enumerate(itertools.product(combos or [{}], zrows or [{}])):
        dotted = g | z
        ov = merge(fixed, _nested(dotted))
        try:
            prob = load(base_ref, ov, source="sweep point")
        except InputError as exc:
            shown = ", ".join(f"{key_text(k)} = {excerpt(v)}" for k, v in dotted.items())
            raise InputError(f"{where}: point {i} ({shown}): {exc}") from None
        points.append(SweepPoint(i, point_id(ov), ov, prob.settings))
    report = sw.get("report")
    if report is not None:
        from vsaopt.sweep_report import check_report

        if not isinstance(report, dict):
            raise InputError(f"{where}: sweep.report must be a table")
        check_report(report, where)
    return Sweep(name, base, tuple(points), warm, lanes, report)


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


def solve_point(name: str, settings: Settings, warm: dict | None = None) -> dict:
    """Solve one point from plain data; returns {'row', 'status', 'warm', 'seconds'}.

    Runs in a worker process: the point's settings were validated when the sweep loaded
    (a frozen Settings carries valid values only).
    """
    import warnings

    from vsaopt.runner import solve_problem_full

    warnings.simplefilter("ignore")  # numerical warnings never reach the user as noise
    t0 = time.perf_counter()
    try:
        prob = problem_of(settings, name)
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


def _append(path: Path, record: dict, *, sync: bool = True) -> None:
    """Append one JSON line in a single write (atomic for O_APPEND), then fsync."""
    line = (json.dumps(record, sort_keys=True) + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
        if sync:
            os.fsync(fd)
    finally:
        os.close(fd)


def _bad_record(rec) -> str | None:
    """Why a points.jsonl record is not a point record, or None."""
    if not isinstance(rec, dict):
        return f"a JSON {type(rec).__name__ if rec is not None else 'null'}, not an object"
    if not (isinstance(rec.get("index"), int) and not isinstance(rec.get("index"), bool)):
        return "its index is not an integer"
    if not isinstance(rec.get("point_id"), str):
        return "its point_id is not a string"
    if not isinstance(rec.get("status"), str):
        return "its status is not a string"
    return None


def read_points(out_dir: Path) -> list[dict]:
    """Finished points of a sweep directory, in file order.

    A torn last line (a kill during its write: no final newline) is ignored; any other line
    that is not a point record is an InputError naming the file and the line.
    """
    p = Path(out_dir) / "points.jsonl"
    if not p.is_file():
        return []
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read ({exc.__class__.__name__})") from None
    lines = text.split("\n")
    out = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        torn = n == len(lines)  # the last piece, without a newline after it
        try:
            rec = json.loads(line)
        except (json.JSONDecodeError, RecursionError):
            if torn:
                continue
            why = "not valid JSON"
        else:
            why = _bad_record(rec)
        if why is not None:
            raise InputError(
                f"{p}:{n}: not a point record ({why}); expected one JSON object per line with "
                "an integer index, a point_id and a status; delete the line to recompute "
                "that point"
            )
        out.append(rec)
    return out


def _drop_torn_tail(store: Path) -> None:
    """Cut a torn last line (a kill during its write) so that new records start on a line."""
    if not store.is_file():
        return
    data = store.read_bytes()
    if data and not data.endswith(b"\n"):
        with store.open("r+b") as fh:
            fh.truncate(data.rfind(b"\n") + 1)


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


def _canonical_store(sweep: Sweep, out_dir: Path) -> None:
    """Rewrite points.jsonl in point order, one record per point of the sweep (atomic)."""
    store = Path(out_dir) / "points.jsonl"
    if not store.exists():
        return
    order = {p.point_id: p.index for p in sweep.points}
    by_id: dict[str, dict] = {}
    for r in read_points(out_dir):
        if r["point_id"] in order:
            by_id.setdefault(r["point_id"], r)
    recs = sorted(by_id.values(), key=lambda r: order[r["point_id"]])
    tmp = store.with_name(".points.jsonl.tmp")
    tmp.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in recs))
    os.replace(tmp, store)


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
    store = out_dir / "points.jsonl"
    done = {r["point_id"] for r in read_points(out_dir)} if resume else set()
    client = _connect(scheduler) if scheduler else None  # before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        _drop_torn_tail(store)
    else:
        for old in (store, out_dir / "timings.jsonl"):
            if old.exists():
                old.unlink()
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
            _append(store, rec)
            _append(out_dir / "timings.jsonl", times, sync=False)
        if prog:
            prog.step(pt.point_id, res["status"])

    if client is not None:
        _run_dask(client, sweep.name, jobs, warm, record)
    elif workers <= 1:
        for job in jobs:
            prev = None
            for pt, rec in job:
                res = solve_point(sweep.name, pt.settings, prev if warm else None)
                if rec:
                    record(pt, res)
                prev = res["warm"]
    else:
        _run_local(workers, sweep.name, jobs, warm, record)
    _canonical_store(sweep, out_dir)
    return tidy_table(sweep, out_dir)


def _orphan_guard(parent: int) -> None:
    """In a worker process: exit once the sweep's process is gone (killed with SIGKILL, the
    pool cannot tell its workers), so that no orphan keeps solving."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _run_local(workers, name, jobs, warm, record) -> None:
    """Chains on local worker processes; Ctrl-C or a dead worker stops after finished points."""
    import multiprocessing as mp
    from concurrent.futures.process import BrokenProcessPool

    ctx = mp.get_context("spawn")
    stop = threading.Event()
    with cf.ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_orphan_guard, initargs=(os.getpid(),)
    ) as pool:

        def lane_runner(job):
            prev = None
            for pt, rec in job:
                if stop.is_set():
                    return
                res = pool.submit(solve_point, name, pt.settings, prev if warm else None).result()
                if rec:
                    record(pt, res)
                prev = res["warm"]

        with cf.ThreadPoolExecutor(max_workers=max(1, min(workers, len(jobs)))) as threads:
            futures = [threads.submit(lane_runner, job) for job in jobs]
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


_ADDRESS = re.compile(
    r"(?:(?:tcp|tls|ucx|ws|wss)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9._-]{0,252})|\[[0-9A-Fa-f:.]+\])"
    r"(?::[0-9]{1,5})?"
)


def check_scheduler_address(address: str) -> None:
    """Refuse, before any work, a --scheduler value that is not a Dask address."""
    if len(address) > 300 or _ADDRESS.fullmatch(address) is None:
        raise InputError(
            f"--scheduler {excerpt(address)}: expected a Dask scheduler address such as "
            "tcp://HOST:8786 (protocol tcp, tls, ucx, ws or wss; host; optional port)"
        )
    port = re.search(r":([0-9]+)$", address)
    if port and not 0 < int(port.group(1)) < 65536:
        raise InputError(f"--scheduler {excerpt(address)}: port must be in 1..65535")


def _quiet_dask() -> None:
    """Dask's own logging (reconnect attempts, tracebacks of lost connections) stays off the
    terminal: vsaopt reports what happened in one line."""
    import logging

    import distributed  # noqa: F401 - its logging configuration first, then switched off

    logging.disable(logging.CRITICAL)  # vsaopt itself does not log


def _connect(address: str):
    """A Dask distributed Client for the scheduler at ``address``."""
    check_scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs dask distributed: pip install 'vsaopt[dask]'") from None
    _quiet_dask()
    try:
        return Client(address, timeout="10s")
    except Exception as exc:  # noqa: BLE001 - any failure to connect is one line
        reason = " ".join(str(exc).split())[:120] or exc.__class__.__name__
        raise InputError(f"--scheduler {address}: cannot connect ({reason})") from None


def _lost(what: str) -> SweepInterrupted:
    return SweepInterrupted(f"{what}; finished points are kept, resume with --resume")


def _workers_alive(client) -> int | None:
    """The number of workers the scheduler knows, or None if the scheduler cannot be asked."""
    try:
        return len(client.scheduler_info(n_workers=-1).get("workers", {}))
    except Exception:  # noqa: BLE001 - a lost scheduler shows as any of many errors
        return None


def _run_dask(client, name, jobs, warm, record, *, lost_after: float | None = None) -> None:
    """Chains on a Dask cluster (each point depends on its chain's previous one); closes the
    client. A lost scheduler, or no worker for ``lost_after`` seconds (default
    DASK_LOST_TIMEOUT_S, or $VSAOPT_DASK_TIMEOUT), stops the sweep: SweepInterrupted."""
    import uuid

    from distributed import wait

    limit = lost_after
    if limit is None:
        try:
            limit = float(os.environ.get("VSAOPT_DASK_TIMEOUT", DASK_LOST_TIMEOUT_S))
        except ValueError:
            limit = DASK_LOST_TIMEOUT_S
    tag = uuid.uuid4().hex[:8]
    try:
        keep, futures = [], {}
        for job in jobs:
            prev = None
            for pt, rec in job:
                fut = client.submit(
                    _dask_point,
                    name,
                    pt.settings,
                    prev if warm else None,
                    pure=False,
                    key=f"vsaopt-{pt.point_id}-{tag}-{len(keep)}",
                )
                keep.append(fut)
                if rec:
                    futures[fut] = pt
                prev = fut
        pending = set(futures)
        bad_since = None
        while pending:
            try:
                done, pending = wait(list(pending), timeout=1.0, return_when="FIRST_COMPLETED")
                pending = set(pending)
            except TimeoutError:
                done = set()
            except Exception:  # noqa: BLE001
                raise _lost("lost the Dask scheduler") from None
            for fut in done:
                if fut.status == "finished":
                    try:
                        res = fut.result(timeout=30)
                    except Exception:  # noqa: BLE001
                        raise _lost("lost the Dask scheduler") from None
                    record(futures[fut], res)
                elif fut.status == "error":  # the task raised outside solve_point's catch
                    exc = fut.exception()
                    reason = " ".join(str(exc).split())[:120] or type(exc).__name__
                    record(
                        futures[fut],
                        {"row": {}, "status": f"error: {reason}", "warm": None, "seconds": 0.0},
                    )
                else:  # cancelled or lost: the scheduler is gone
                    raise _lost("lost the Dask scheduler")
            n = _workers_alive(client) if pending else 1
            if n:
                bad_since = None
                continue
            bad_since = bad_since or time.monotonic()
            if time.monotonic() - bad_since > limit:
                what = "lost the Dask scheduler" if n is None else "no Dask worker left"
                raise _lost(f"{what} (for {limit:g} s)")
    finally:
        with contextlib.suppress(Exception):  # closing a lost connection
            client.close(timeout=5)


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


def write_throughput(sweep: Sweep, rows: list[dict], out_dir: Path) -> str:
    """throughput.md / throughput.csv of measure_throughput's rows; returns the table."""
    from vsaopt.tables import to_csv, to_markdown

    out_dir = Path(out_dir)
    (out_dir / "throughput.md").write_text(
        f"# Throughput of `vsaopt sweep {sweep.name}`\n\n"
        f"{len(sweep.points)} points; measured on {os.cpu_count()} cores by "
        f"`vsaopt sweep {sweep.name} --measure-throughput`.\n\n" + to_markdown(rows)
    )
    (out_dir / "throughput.csv").write_text(to_csv(rows))
    return to_markdown(rows)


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
