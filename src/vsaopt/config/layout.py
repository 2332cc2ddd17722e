"""Which layout a problem file is written in: the composed one (vsaopt.compose) or the older
kind-based one (vsaopt.config.problem)."""

from __future__ import annotations

from pathlib import Path

# is_composed lives with the reader (vsaopt.config.problem's catalogue needs it too), so
# that this module imports problem and not the other way round (no import cycle)
from vsaopt.config.problem import COMPOSED_KEYS, is_composed, read_toml, resolve_path

__all__ = ["COMPOSED_KEYS", "composed_path", "is_composed"]


def composed_path(name_or_path: str) -> Path | None:
    """The file of a problem name or path when it is of the composed layout, else None
    (InputError, one line, when the file cannot be read)."""
    path = resolve_path(name_or_path)
    return path if is_composed(read_toml(path)) else None
