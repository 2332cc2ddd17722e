"""Moved to vsaopt.reports (tables: the renderer; common: the timings).

Kept so that ``vsaopt.cli`` and ``vsaopt.sweeps`` (other branches of issue 12) import as
before; new code imports from vsaopt.reports.
"""

from vsaopt.reports.common import TIMING_KEYS, is_timing, strip_timings, write_timings
from vsaopt.reports.tables import read_result_table, render, to_csv, to_latex, to_markdown

__all__ = [
    "TIMING_KEYS",
    "is_timing",
    "read_result_table",
    "render",
    "strip_timings",
    "to_csv",
    "to_latex",
    "to_markdown",
    "write_timings",
]
