"""Moved to vsaopt.reports.sweep.

Kept so that ``vsaopt.cli`` and ``vsaopt.sweeps`` (other branches of issue 12) import as
before; new code imports from vsaopt.reports.sweep.
"""

from vsaopt.reports.sweep import check_report, finding, write_report, write_throughput

__all__ = ["check_report", "finding", "write_report", "write_throughput"]
