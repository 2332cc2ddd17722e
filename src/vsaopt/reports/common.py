"""What every report shares: the JSON encoder, the figure saver, atomic output directories
and the timings kept out of committed files."""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.core.files import read_text, write_file

# --- JSON ------------------------------------------------------------------------------


def clean(v: Any) -> Any:
    """JSON-safe values: NaN/inf -> None, numpy scalars and arrays -> Python, tuples ->
    lists, Paths -> str, mapping keys -> str (recursively)."""
    if isinstance(v, dict):
        return {str(k): clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return [clean(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, Path):
        return str(v)
    return v


def to_json(doc: Any) -> str:
    """The one JSON text of every written document: clean(doc), indent 2, a final newline."""
    return json.dumps(clean(doc), indent=2) + "\n"


# --- figures ---------------------------------------------------------------------------

#: Metadata fixed so that the same figure gives the same bytes run after run.
PNG_METADATA = {"Software": None}
PDF_METADATA = {"Creator": None, "Producer": None, "CreationDate": None}


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(6, 4), **subplots):
    """A matplotlib Figure and its axes, without pyplot (the global backend is untouched)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **subplots)


def save_figure(fig, out: Path, stem: str, *, dpi: int = 120, tight: bool = True) -> list[str]:
    """Save fig as out/stem.png and out/stem.pdf with fixed metadata; returns the names."""
    import io

    if tight:
        fig.tight_layout()
    for ext, kw in (
        ("png", {"dpi": dpi, "metadata": PNG_METADATA}),
        ("pdf", {"metadata": PDF_METADATA}),
    ):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, **kw)
        write_file(Path(out) / f"{stem}.{ext}", buf.getvalue())  # a link there is replaced
    return [f"{stem}.png", f"{stem}.pdf"]


# --- output directories ----------------------------------------------------------------


def check_out_dir(out_dir: Path, option: str = "--out") -> None:
    """Refuse, before any work, an output directory that cannot be made or written: an
    existing non-directory, or a nearest existing ancestor in which no directory can be
    created (probed with a temporary directory, removed at once)."""
    p = Path(out_dir)
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {p}: exists and is not a directory")
    anc = p if p.exists() else next(a for a in p.absolute().parents if a.exists())
    if not anc.is_dir():
        raise InputError(f"{option} {p}: {anc} is not a directory")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".vsaopt-probe-", dir=anc))
    except OSError as exc:
        reason = exc.strerror or exc.__class__.__name__
        raise InputError(f"{option} {p}: cannot create a directory in {anc} ({reason})") from None


def write_atomically(out_dir: Path, writer: Callable[[Path], Any]) -> None:
    """Run writer(tmp_dir) then move every file it made into out_dir (nothing half-written)."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".vsaopt-", dir=out_dir.parent))
    try:
        writer(tmp)
        out_dir.mkdir(parents=True, exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --- timings ---------------------------------------------------------------------------

#: Wall-clock measurements: never in committed tables (they differ run to run); writers put
#: them in an uncommitted ``timings.json`` (git-ignored) instead.
TIMING_KEYS = ("seconds", "solve_time_s", "build_time_s", "wall_time_s")
_ID_KEYS = ("design", "serial_drive", "objective", "transcription", "n_intervals", "point_id")


def is_timing(key: str) -> bool:
    """True for a wall-clock measurement key (``seconds``, ``*.solve_time_s``, ...)."""
    return isinstance(key, str) and key.rsplit(".", 1)[-1] in TIMING_KEYS


def strip_timings(obj: Any) -> Any:
    """obj without timing keys, recursively (dicts and lists)."""
    if isinstance(obj, dict):
        return {k: strip_timings(v) for k, v in obj.items() if not is_timing(k)}
    if isinstance(obj, list):
        return [strip_timings(v) for v in obj]
    return obj


def write_timings(out_dir: Path, name: str, rows: list[dict]) -> None:
    """Add the timings of ``rows`` (with their identifying keys) to out_dir/timings.json."""
    path = Path(out_dir) / "timings.json"
    kept = [
        {k: v for k, v in r.items() if k in _ID_KEYS or is_timing(k)}
        for r in rows
        if any(is_timing(k) for k in r)
    ]
    if not kept:
        return
    doc = {}
    if os.path.lexists(path):  # never read through a link
        doc = json.loads(read_text(path, 64 * 1024 * 1024, "timings file", follow=False))
    doc[name] = kept
    write_file(path, json.dumps(clean(doc), indent=2, sort_keys=True) + "\n")
