"""histories_*.csv: a solved problem's time histories as tidy CSV tables (one per key of
``run.histories``: a design, or design/drive/objective), for pandas and alike."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vsaopt.reports.tables import to_csv


def history_rows(columns: dict) -> list[dict]:
    """Column -> array (equal lengths, 1-D) as rows; non-1-D or mismatched entries left out."""
    cols = {k: np.asarray(v) for k, v in columns.items()}
    n = max((v.size for v in cols.values() if v.ndim == 1), default=0)
    keep = {k: v for k, v in cols.items() if v.ndim == 1 and v.size == n}
    return [{k: float(v[i]) for k, v in keep.items()} for i in range(n)]


def file_name(key: str) -> str:
    """histories_<key>.csv with the key's slashes as underscores."""
    return f"histories_{key.replace('/', '_')}.csv"


def write_histories(run, out: Path) -> list[str]:
    """Write one CSV per history key of ``run`` into ``out``; returns the file names."""
    names = []
    for key, columns in run.histories.items():
        name = file_name(key)
        (Path(out) / name).write_text(to_csv(history_rows(columns)))
        names.append(name)
    return names
