"""Small table writers: Markdown, CSV and LaTeX (booktabs) from a list of row dicts."""

from __future__ import annotations

import csv
import io
import math


def _fmt(v, digits: int = 4) -> str:
    if isinstance(v, float):
        if math.isnan(v):
            return "n/a"
        return f"{v:.{digits}g}" if abs(v) < 1e5 else f"{v:.4e}"
    return str(v)


def to_markdown(rows: list[dict], columns: list[str] | None = None, *, digits: int = 4) -> str:
    """A GitHub Markdown table of rows (keys of the first row unless columns are given)."""
    if not rows:
        return "(no rows)\n"
    cols = columns or list(rows[0])
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(_fmt(r.get(c, ""), digits) for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def to_csv(rows: list[dict], columns: list[str] | None = None) -> str:
    """CSV text with a header row; floats at full precision."""
    buf = io.StringIO()
    if not rows:
        return ""
    cols = columns or list(rows[0])
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: (repr(v) if isinstance(v, float) else v) for c, v in r.items()})
    return buf.getvalue()


def _tex(s: str) -> str:
    for a, b in (
        ("\\", r"\textbackslash{}"),
        ("_", r"\_"),
        ("%", r"\%"),
        ("&", r"\&"),
        ("#", r"\#"),
    ):
        s = s.replace(a, b)
    return s


def to_latex(rows: list[dict], columns: list[str] | None = None, *, digits: int = 4) -> str:
    """A booktabs tabular."""
    if not rows:
        return ""
    cols = columns or list(rows[0])
    lines = [
        r"\begin{tabular}{" + "l" * len(cols) + "}",
        r"\toprule",
        " & ".join(_tex(c) for c in cols) + r" \\",
        r"\midrule",
    ]
    lines += [" & ".join(_tex(_fmt(r.get(c, ""), digits)) for c in cols) + r" \\" for r in rows]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def render(rows: list[dict], fmt: str) -> str:
    """rows as md | csv | latex."""
    if fmt == "md":
        return to_markdown(rows)
    if fmt == "csv":
        return to_csv(rows)
    if fmt == "latex":
        return to_latex(rows)
    raise ValueError(f"format must be md, csv or latex, not {fmt!r}")


def read_result_table(directory) -> list[dict]:
    """The main table of a result directory: a sweep's points or a solve's energy table."""
    from pathlib import Path

    from vsaopt.errors import InputError

    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"{d}: not a result directory")
    if (d / "points.jsonl").is_file():
        from vsaopt.sweeps import read_points  # validates every line (file:line on error)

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


#: Wall-clock measurements: never in committed tables (they differ run to run); writers put
#: them in an uncommitted ``timings.json`` (git-ignored) instead.
TIMING_KEYS = ("seconds", "solve_time_s", "build_time_s", "wall_time_s")
_ID_KEYS = ("design", "serial_drive", "objective", "transcription", "n_intervals", "point_id")


def is_timing(key: str) -> bool:
    """True for a wall-clock measurement key (``seconds``, ``*.solve_time_s``, ...)."""
    return isinstance(key, str) and key.rsplit(".", 1)[-1] in TIMING_KEYS


def strip_timings(obj):
    """obj without timing keys, recursively (dicts and lists)."""
    if isinstance(obj, dict):
        return {k: strip_timings(v) for k, v in obj.items() if not is_timing(k)}
    if isinstance(obj, list):
        return [strip_timings(v) for v in obj]
    return obj


def write_timings(out_dir, name: str, rows: list[dict]) -> None:
    """Add the timings of ``rows`` (with their identifying keys) to out_dir/timings.json."""
    import json
    from pathlib import Path

    path = Path(out_dir) / "timings.json"
    kept = [
        {k: v for k, v in r.items() if k in _ID_KEYS or is_timing(k)}
        for r in rows
        if any(is_timing(k) for k in r)
    ]
    if not kept:
        return
    doc = json.loads(path.read_text()) if path.is_file() else {}
    doc[name] = kept
    path.write_text(json.dumps(doc, indent=2, sort_keys=True, default=float) + "\n")
