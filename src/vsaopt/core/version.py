"""The installed package's version (``vsaopt --version``, the provenance of written files)."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("vsaopt")
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"
