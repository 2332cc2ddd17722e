"""Moved to vsaopt.reports (baseline: documents and tables; common: output directories).

Kept so that ``vsaopt.cli`` (another branch of issue 12) imports as before; new code
imports from vsaopt.reports.
"""

from vsaopt.reports.common import check_out_dir, write_atomically

__all__ = ["check_out_dir", "write_atomically"]
