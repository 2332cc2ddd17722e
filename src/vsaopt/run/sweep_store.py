"""A sweep's records on disk: points.jsonl (one JSON line per finished point) and tables.

Every finished point is appended at once, in a single write, so an interrupted sweep loses
no finished point; a torn last line (a kill during its write) is ignored and cut before
new records, while a complete last record that only lacks its newline is kept (and given
its newline); when the sweep ends the file is rewritten in point order. The tidy table
(one row per point: its index, id, overrides as section.key columns, status, results) is
written as table.md / table.csv / table.tex.

Nothing in a sweep directory is read or written through a symbolic link: points.jsonl and
timings.jsonl are opened with O_NOFOLLOW (a link there is refused), the tables are new
files renamed into place (a link there is replaced). points.jsonl is read up to
``STORE_MAX_BYTES`` bytes, a result table up to ``TABLE_MAX_BYTES``.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

from vsaopt.core.errors import InputError
from vsaopt.core.files import open_append, read_regular, read_text, write_file

if TYPE_CHECKING:
    from vsaopt.config.sweep_spec import Sweep

#: The largest points.jsonl read [bytes] (POINTS_MAX records of a few kB each fit).
STORE_MAX_BYTES = 256 * 1024 * 1024
#: The largest result table (table.csv, energy.csv, ...) `vsaopt table` reads [bytes].
TABLE_MAX_BYTES = 64 * 1024 * 1024


def append_record(path: Path, record: dict, *, sync: bool = True) -> None:
    """Append one JSON line in a single write (atomic for O_APPEND), then fsync; never
    through a symbolic link (InputError, one line)."""
    line = (json.dumps(record, sort_keys=True) + "\n").encode()
    fd = open_append(path, f"sweep record file {Path(path).name}")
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


def _too_big(exc: BaseException) -> str:
    if isinstance(exc, RecursionError):
        return "not valid JSON: nested too deeply"
    return "not valid JSON: a number too long"


def _store_text(p: Path) -> str | None:
    """The text of points.jsonl (None: there is none), bounded, never through a link."""
    if not os.path.lexists(p):
        return None
    return read_text(p, STORE_MAX_BYTES, "sweep record file", follow=False)


def read_points(out_dir: Path) -> list[dict]:
    """Finished points of a sweep directory, in file order.

    A torn last line (a kill during its write: no final newline, not valid JSON) is
    ignored, a complete one kept; any other line that is not a point record is an
    InputError naming the file and the line. A points.jsonl that is a symbolic link, not a
    regular file or larger than STORE_MAX_BYTES is an InputError too.
    """
    p = Path(out_dir) / "points.jsonl"
    text = _store_text(p)
    if text is None:
        return []
    lines = text.split("\n")
    out = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        torn = n == len(lines)  # the last piece, without a newline after it
        try:
            rec = json.loads(line)
        except (ValueError, RecursionError) as exc:  # JSONDecodeError, a 5000-digit integer
            if torn and isinstance(exc, json.JSONDecodeError):
                continue
            why = "not valid JSON" if isinstance(exc, json.JSONDecodeError) else _too_big(exc)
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
    """Make new records start on a line of their own: a torn last line (a kill during its
    write) is cut, a complete last record without its newline is given it."""
    if not os.path.lexists(store):
        return
    data = read_regular(store, STORE_MAX_BYTES, "sweep record file", follow=False)
    if not data or data.endswith(b"\n"):
        return
    cut = data.rfind(b"\n") + 1
    try:
        complete = _bad_record(json.loads(data[cut:])) is None
    except (ValueError, RecursionError):
        complete = False
    fd = open_append(store, "sweep record file")
    try:
        if complete:
            os.write(fd, b"\n")
        else:
            os.ftruncate(fd, cut)
        os.fsync(fd)
    finally:
        os.close(fd)


def canonical_store(sweep: Sweep, out_dir: Path) -> None:
    """Rewrite points.jsonl in point order, one record per point of the sweep (atomic)."""
    store = Path(out_dir) / "points.jsonl"
    if not os.path.lexists(store):
        return
    order = {p.point_id: p.index for p in sweep.points}
    by_id: dict[str, dict] = {}
    for r in read_points(out_dir):
        if r["point_id"] in order:
            by_id.setdefault(r["point_id"], r)
    recs = sorted(by_id.values(), key=lambda r: order[r["point_id"]])
    write_file(store, "".join(json.dumps(r, sort_keys=True) + "\n" for r in recs))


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
    write_file(out_dir / "table.csv", to_csv(rows, cols))  # a link there is replaced
    write_file(out_dir / "table.md", to_markdown(rows, cols))
    write_file(out_dir / "table.tex", to_latex(rows, cols))


def read_result_table(directory) -> list[dict]:
    """The main table of a result directory: a sweep's points, a solve's energy table, or a
    composed run's (read from regular files only, never through a symbolic link)."""
    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"{d}: not a result directory")
    if os.path.lexists(d / "points.jsonl"):
        points = read_points(d)
        if not os.path.lexists(d / "table.csv"):
            rows = []
            for rec in points:
                rec.pop("overrides", None)
                rows.append(rec)
            return sorted(rows, key=lambda r: r["index"])
    # a kind-based solve's table; a composed sweep's curves, Table III, a study's or a
    # problem's designs (vsaopt.compose)
    names = ("energy.csv", "optimal_stiffness.csv", "table.csv", "sweep.csv", "table_iii.csv")
    for name in (*names, "cases.csv", "designs.csv"):
        if os.path.lexists(d / name):
            text = read_text(d / name, TABLE_MAX_BYTES, "result table", follow=False)
            return read_csv_table(d / name, text)
    raise InputError(f"{d}: no points.jsonl or result table found")


def read_csv_table(path: Path, text: str) -> list[dict]:
    """The rows of a result table's CSV text as dicts; a row of another length than the
    header (a ragged row), an empty or duplicate header name is an InputError naming the
    file and the line."""
    reader = csv.reader(io.StringIO(text, newline=""))
    expected = "expected a CSV table written by vsaopt"
    try:
        header = next(reader, None)
        if header is None:
            return []
        if any(not h for h in header) or len(set(header)) != len(header):
            raise InputError(f"{path}:1: the header has an empty or repeated name; {expected}")
        rows = []
        for row in reader:
            if not row:
                continue
            if len(row) != len(header):
                raise InputError(
                    f"{path}:{reader.line_num}: a row of {len(row)} field(s), the header has "
                    f"{len(header)}; {expected}"
                )
            rows.append(dict(zip(header, row, strict=True)))
    except csv.Error as exc:
        raise InputError(
            f"{path}:{reader.line_num}: cannot read the table ({exc.__class__.__name__}); "
            f"{expected}"
        ) from None
    return rows
