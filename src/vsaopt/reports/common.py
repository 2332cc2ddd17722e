"""What every report shares: the JSON encoder, the figure saver, atomic output directories
and the timings kept out of committed files."""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vsaopt.core.files import read_text, write_file

# --- JSON ------------------------------------------------------------------------------
from vsaopt.core.jsonable import FILE_DIGITS, clean, rounded  # noqa: E402 (clean re-exported)


def to_json(doc: Any) -> str:
    """The one JSON text of every written document: clean(doc), floats at FILE_DIGITS
    significant digits (vsaopt.core.jsonable), indent 2, a final newline."""
    return json.dumps(rounded(clean(doc)), indent=2) + "\n"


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


def preload_matplotlib() -> None:
    """Import what drawing and saving a figure needs (the figure, the PNG and PDF backends,
    the font subsetter), so that processes forked afterwards have it."""
    import fontTools.subset  # noqa: F401
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.backends.backend_pdf  # noqa: F401
    import matplotlib.figure  # noqa: F401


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


#: OpenType layout tables left out of the fonts a PDF embeds: matplotlib places every glyph
#: itself (kerning included), so the PDF needs only the outlines and metrics, and reading
#: these tables was most of the time of writing a PDF (fontTools' subsetter).
LAYOUT_TABLES = ("GSUB", "GPOS", "GDEF", "kern")


@contextlib.contextmanager
def lean_font_subsets():
    """A context in which fontTools' subsetter (used by matplotlib for Type 42 fonts) drops
    LAYOUT_TABLES by default, and the fonts it loads lose them before it reads them (the
    subsetter of fontTools 4.69 decompiles the layout tables before it drops them);
    restored on exit."""
    from fontTools import subset

    default = getattr(subset.Options, "_drop_tables_default", None)
    load_font = getattr(subset, "load_font", None)
    if not isinstance(default, list) or not callable(load_font):  # another fontTools: its
        yield  # own defaults, slower PDFs
        return

    def lean_load_font(*args, **kwargs):
        font = load_font(*args, **kwargs)
        for tag in LAYOUT_TABLES:
            if tag in font:
                del font[tag]  # not decompiled: a lazy font only forgets where it lies
        return font

    subset.Options._drop_tables_default = list(default) + [
        t for t in LAYOUT_TABLES if t not in default
    ]
    subset.load_font = lean_load_font
    try:
        yield
    finally:
        subset.Options._drop_tables_default = default
        subset.load_font = load_font


def as_written(values) -> np.ndarray:
    """Numbers at the resolution of FILE_DIGITS significant digits of the largest of them
    (vsaopt.core.jsonable), as a float array of the same shape: a curve's round-off, also
    where it is near zero, is left out."""
    a = np.asarray(values, dtype=float)
    finite = np.abs(a[np.isfinite(a)])
    top = float(finite.max()) if finite.size else 0.0
    if top == 0.0:
        return a + 0.0
    step = 10.0 ** (math.floor(math.log10(top)) - (FILE_DIGITS - 1))
    return np.round(a / step) * step + 0.0


def _plotted_as_written(fig) -> None:
    """Every line and marker of fig drawn from its data at FILE_DIGITS significant digits:
    another machine's round-off in the last bits of the data (its BLAS kernels, numpy's
    SIMD paths) would otherwise move vertices the path simplifier keeps and pixels at the
    antialiasing's edges, and with them the bytes of the PNG and PDF."""
    for ax in fig.axes:
        for line in ax.lines:
            x, y = line.get_xdata(orig=True), line.get_ydata(orig=True)
            if np.asarray(x).dtype.kind in "fiu" and np.asarray(y).dtype.kind in "fiu":
                line.set_data(as_written(x), as_written(y))
        for coll in ax.collections:
            offsets = coll.get_offsets()
            if len(offsets):
                coll.set_offsets(as_written(offsets))
        ax.relim()  # the limits from the data as drawn (a limit set by hand stays)
        for coll in ax.collections:  # relim leaves collections out: add them back
            box = coll.get_datalim(ax.transData)
            if np.all(np.isfinite(box.get_points())):
                ax.update_datalim(box.get_points())
        ax.autoscale_view()


def figure_files(fig, stem: str) -> list[tuple[str, bytes]]:
    """fig as stem.png (PNG_DPI) and stem.pdf (TrueType fonts without their layout tables,
    LAYOUT_TABLES) with fixed metadata: [(file name, bytes)], nothing written."""
    import io

    files = []
    with style(), lean_font_subsets():
        _plotted_as_written(fig)
        if fig.get_layout_engine() is None:
            fig.tight_layout()
        else:  # the layout made once, at the PNG's resolution, as savefig would make it
            dpi = fig.dpi
            fig.set_dpi(PNG_DPI)
            fig.get_layout_engine().execute(fig)
            fig.set_dpi(dpi)
        # without a layout engine, savefig prints at once (an engine, even the
        # placeholder "none", makes it draw the figure once more before printing)
        fig.set_layout_engine(None)
        for ext, kw in (
            ("png", {"dpi": PNG_DPI, "metadata": PNG_METADATA}),
            ("pdf", {"metadata": PDF_METADATA}),
        ):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext, **kw)
            files.append((f"{stem}.{ext}", buf.getvalue()))
    return files


def write_figure_files(files: list[tuple[str, bytes]], out: Path) -> list[str]:
    """Write figure_files' files into out (a link there is replaced); returns the names."""
    for name, data in files:
        write_file(Path(out) / name, data)
    return [name for name, _ in files]


def save_figure(fig, out: Path, stem: str) -> list[str]:
    """Save fig as out/stem.png and out/stem.pdf (figure_files); returns the names."""
    return write_figure_files(figure_files(fig, stem), out)


# --- output directories (vsaopt.reports.outdir; re-exported) ----------------------------
from vsaopt.reports.outdir import (  # noqa: E402, F401
    check_out_dir,
    output_session,
    remove_temporaries,
    write_atomically,
)

# --- timings ---------------------------------------------------------------------------

#: Wall-clock measurements: never in committed tables (they differ run to run); writers put
#: them in an uncommitted ``timings.json`` (git-ignored) instead.
TIMING_KEYS = ("seconds", "solve_time_s", "build_time_s", "wall_time_s")
_ID_KEYS = (
    "problem",
    "design",
    "serial_drive",
    "objective",
    "transcription",
    "n_intervals",
    "point_id",
)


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
