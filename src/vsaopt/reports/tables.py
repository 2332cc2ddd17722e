"""The one table renderer: Markdown, CSV and LaTeX (booktabs) from a list of row dicts.

Every table of results/ is written here. A table names its columns (keys, or ``Column``
with a header text and a format) and, where it has its own number style, a ``cell``
function (key, value) -> text; by default floats get ``digits`` significant digits and
NaN reads ``n/a``. A key missing from a row gives an empty cell.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vsaopt.core.jsonable import file_float

Cell = Callable[[str, Any], str]


@dataclass(frozen=True)
class Column:
    """A column: the row key, its header (default the key) and a format for its values
    (a format spec such as ``".2f"`` or a function value -> text; default: the table's)."""

    key: str
    label: str = ""
    fmt: str | Callable[[Any], str] | None = None

    @property
    def header(self) -> str:
        return self.label or self.key


def _columns(rows: list[dict], columns: Sequence[str | Column] | None) -> list[Column]:
    cols = list(rows[0]) if columns is None else columns
    return [c if isinstance(c, Column) else Column(c) for c in cols]


def number(v: Any, digits: int = 4) -> str:
    """The default cell: floats to ``digits`` significant digits (NaN: n/a), else str."""
    if isinstance(v, float):
        if math.isnan(v):
            return "n/a"
        return f"{v:.{digits}g}" if abs(v) < 1e5 else f"{v:.4e}"
    return str(v)


def fixed(digits: int) -> Callable[[Any], str]:
    """Floats with ``digits`` decimals, None as '-', anything else as str."""

    def cell(v: Any) -> str:
        if v is None:
            return "-"
        return f"{v:.{digits}f}" if isinstance(v, float) else str(v)

    return cell


def _text(col: Column, row: dict, cell: Cell) -> str:
    if col.key not in row:
        return ""
    v = row[col.key]
    if col.fmt is None:
        return cell(col.key, v)
    return col.fmt(v) if callable(col.fmt) else format(v, col.fmt)


def to_markdown(
    rows: list[dict],
    columns: Sequence[str | Column] | None = None,
    *,
    digits: int = 4,
    cell: Cell | None = None,
    empty: str | None = "(no rows)\n",
) -> str:
    """A GitHub Markdown table of rows (the first row's keys unless columns are given);
    no rows give ``empty`` (None: the header alone, which needs columns)."""
    if not rows and empty is not None:
        return empty
    cols = _columns(rows, columns)
    cell = cell or (lambda key, v: number(_as_written(key, v), digits))
    lines = ["| " + " | ".join(c.header for c in cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_text(c, r, cell) for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _as_written(key: str, v: Any) -> Any:
    """A float as the files hold it (vsaopt.core.jsonable.file_float: no round-off digits),
    anything else as it is."""
    return file_float(v, key) if isinstance(v, float) else v


def _csv_value(key: str, v: Any) -> Any:
    return repr(file_float(v, key)) if isinstance(v, float) else v


def to_csv(
    rows: list[dict], columns: Sequence[str] | None = None, *, lineterminator: str = "\n"
) -> str:
    """CSV text with a header row; floats at FILE_DIGITS significant digits
    (vsaopt.core.jsonable: the same bytes on any machine), None empty."""
    if not rows:
        return ""
    buf = io.StringIO()
    cols = list(rows[0]) if columns is None else list(columns)
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator=lineterminator)
    w.writeheader()
    for r in rows:
        w.writerow({c: _csv_value(c, v) for c, v in r.items()})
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


def to_latex(
    rows: list[dict], columns: Sequence[str | Column] | None = None, *, digits: int = 4
) -> str:
    """A booktabs tabular."""
    if not rows:
        return ""
    cols = _columns(rows, columns)
    cell = lambda key, v: number(_as_written(key, v), digits)  # noqa: E731
    lines = [
        r"\begin{tabular}{" + "l" * len(cols) + "}",
        r"\toprule",
        " & ".join(_tex(c.header) for c in cols) + r" \\",
        r"\midrule",
    ]
    lines += [" & ".join(_tex(_text(c, r, cell)) for c in cols) + r" \\" for r in rows]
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


def write_tables(out: Path, stem: str, rows: list[dict], digits: int = 5) -> None:
    """out/stem.md, .csv and .tex of rows."""
    (out / f"{stem}.md").write_text(to_markdown(rows, digits=digits))
    (out / f"{stem}.csv").write_text(to_csv(rows))
    (out / f"{stem}.tex").write_text(to_latex(rows, digits=digits))
