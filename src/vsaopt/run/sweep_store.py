"""A sweep's records on disk: points.jsonl (one JSON line per finished point) and tables.

Every finished point is appended at once, in a single write, so an interrupted sweep loses
no finished point; a torn last line (a kill during its write) is ignored and cut before
new records; when the sweep ends the file is rewritten in point order. The tidy table
(one row per point: its index, id, overrides as section.key columns, status, results) is
written as table.md / table.csv / table.tex.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

from vsaopt.core.errors import InputError

if TYPE_CHECKING:
    from vsaopt.config.sweep_spec import Sweep


def append_record(path: Path, record: dict, *, sync: bool = True) -> None:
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


def drop_torn_tail(store: Path) -> None:
    """Cut a torn last line (a kill during its write) so that new records start on a line."""
    if not store.is_file():
        return
    data = store.read_bytes()
    if data and not data.endswith(b"\n"):
        with store.open("r+b") as fh:
            fh.truncate(data.rfind(b"\n") + 1)


def canonical_store(sweep: Sweep, out_dir: Path) -> None:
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
    from vsaopt.reports.tables import to_csv, to_latex, to_markdown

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


def read_result_table(directory) -> list[dict]:
    """The main table of a result directory: a sweep's points or a solve's energy table."""
    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"{d}: not a result directory")
    if (d / "points.jsonl").is_file():
        points = read_points(d)
        if not (d / "table.csv").is_file():
            rows = []
            for rec in points:
                rec.pop("overrides", None)
                rows.append(rec)
            return sorted(rows, key=lambda r: r["index"])
    for name in ("energy.csv", "optimal_stiffness.csv", "table.csv"):
        if (d / name).is_file():
            try:
                with (d / name).open(newline="", encoding="utf-8") as fh:
                    return [dict(r) for r in csv.DictReader(fh)]
            except (OSError, UnicodeDecodeError, csv.Error) as exc:
                raise InputError(
                    f"{d / name}: cannot read the table ({exc.__class__.__name__}); expected "
                    "a CSV file written by vsaopt"
                ) from None
    raise InputError(f"{d}: no points.jsonl or result table found")
