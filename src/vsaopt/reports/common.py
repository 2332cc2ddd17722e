"""What every report shares: the JSON encoder, the figure saver, atomic output directories
and the timings kept out of committed files."""

from __future__ import annotations

import functools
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
#: Figure widths [in]: one column of a two-column paper, and the full text width.
ONE_COLUMN = 3.5
TWO_COLUMNS = 7.0
#: The one resolution of every PNG [dpi] (the PDFs are vector graphics).
PNG_DPI = 200
#: The one style of every figure (matplotlib rcParams), in force while a figure is drawn
#: and saved (vsaopt.reports.common.style): sizes for a printed column, TrueType fonts in
#: the PDFs (Type 42: publishers reject Type 3 fonts).
STYLE = {
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "figure.titlesize": 9.0,
    "legend.fontsize": 7.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 3.0,
    "ytick.major.size": 3.0,
    "legend.frameon": False,
    "legend.handlelength": 2.2,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "savefig.dpi": PNG_DPI,
}
#: The tick properties of STYLE, set on every axis of a new figure: matplotlib makes ticks
#: only when it draws, so they would otherwise take the rcParams in force at that moment.
_TICKS = {
    "labelsize": STYLE["xtick.labelsize"],
    "width": STYLE["xtick.major.width"],
    "length": STYLE["xtick.major.size"],
}


def style():
    """A context in which matplotlib draws and saves with STYLE."""
    from matplotlib import rc_context

    return rc_context(STYLE)


def styled(draw: Callable) -> Callable:
    """Decorate a figure function: it draws with STYLE (its lines, texts and legends)."""

    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with style():
            return draw(*args, **kwargs)

    return wrapper


def style_ticks(*axes) -> None:
    """Give the ticks of these axes STYLE's sizes (see _TICKS)."""
    for ax in axes:
        ax.tick_params(which="major", **_TICKS)


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(ONE_COLUMN, 2.6), **subplots):
    """A matplotlib Figure and its axes, without pyplot (the global backend is untouched):
    ``figsize`` (width, height) [in], the width ONE_COLUMN or TWO_COLUMNS; STYLE, constrained
    layout (labels, legends and titles are given room, never cut)."""
    from matplotlib.figure import Figure

    with style():
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(nrows, ncols, **subplots)
    style_ticks(*fig.axes)
    return fig, axes


def legend_columns(fig, names, ncol: int) -> int:
    """At most ``ncol`` legend columns, fewer when entries as wide as the widest of
    ``names`` (measured in the legend's font) would not fit side by side in the figure."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    size = STYLE["legend.fontsize"]
    prop = FontProperties(size=size)
    text = max(
        (TextToPath().get_text_width_height_descent(n, prop, False)[0] for n in names), default=0.0
    )
    # a column: handle, gap to the text, the text; columns 2 em apart; 0.4 em border [pt]
    column = (STYLE["legend.handlelength"] + 0.8) * size + text
    room = 0.95 * fig.get_figwidth() * 72.0 - 0.8 * size
    return max(1, min(ncol, int((room + 2.0 * size) // (column + 2.0 * size))))


def legend_below(fig, *axes, ncol: int = 1, extra: tuple = ()):
    """One legend of the entries of ``axes`` (each label once, in order) and the (handle,
    label) pairs ``extra``, below the panels (constrained layout gives it room), in at
    most ``ncol`` columns (legend_columns)."""
    handles, names = [], []
    for ax in axes:
        for h, n in zip(*ax.get_legend_handles_labels(), strict=True):
            if n not in names:
                handles.append(h)
                names.append(n)
    for h, n in extra:
        handles.append(h)
        names.append(n)
    cols = legend_columns(fig, names, ncol)
    return fig.legend(handles, names, loc="outside lower center", ncol=cols)


def save_figure(fig, out: Path, stem: str) -> list[str]:
    """Save fig as out/stem.png (PNG_DPI) and out/stem.pdf (TrueType fonts) with fixed
    metadata; returns the names."""
    with style():
        if fig.get_layout_engine() is None:
            fig.tight_layout()
        fig.savefig(Path(out) / f"{stem}.png", dpi=PNG_DPI, metadata=PNG_METADATA)
        fig.savefig(Path(out) / f"{stem}.pdf", metadata=PDF_METADATA)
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
    doc = json.loads(path.read_text()) if path.is_file() else {}
    doc[name] = kept
    path.write_text(json.dumps(clean(doc), indent=2, sort_keys=True) + "\n")
