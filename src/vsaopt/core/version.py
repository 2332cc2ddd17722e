"""The installed package's version (``vsaopt --version``, the provenance of written files).

Read from the installed metadata when first asked (``version()``, and ``vsaopt.__version__``):
importing importlib.metadata costs ~50 ms, which every command would
otherwise pay at its start, before any work can run in parallel.
"""

from __future__ import annotations

import functools


@functools.cache
def version() -> str:
    """The installed version of vsaopt; ``0+unknown`` in a source tree never installed."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("vsaopt")
    except PackageNotFoundError:
        return "0+unknown"
