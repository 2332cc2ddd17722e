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
    import json
    from pathlib import Path

    from vsaopt.errors import InputError

    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"{d}: not a result directory")
    if (d / "points.jsonl").is_file() and not (d / "table.csv").is_file():
        rows = []
        for line in (d / "points.jsonl").read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            rec.pop("overrides", None)
            rows.append(rec)
        return sorted(rows, key=lambda r: r.get("index", 0))
    for name in ("energy.csv", "optimal_stiffness.csv", "table.csv"):
        if (d / name).is_file():
            with (d / name).open(newline="") as fh:
                return [dict(r) for r in csv.DictReader(fh)]
    raise InputError(f"{d}: no points.jsonl or result table found")
