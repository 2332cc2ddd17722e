"""Which layout a problem file is written in: the composed one (vsaopt.compose) or the older
kind-based one (vsaopt.config.problem)."""

from __future__ import annotations

from pathlib import Path

#: Top-level keys only the composed layout has (the older layout's ``task`` is a string).
COMPOSED_KEYS = ("decisions", "objective")


def is_composed(raw: dict) -> bool:
    """Whether a problem file's table is of the composed layout: ``[task]`` is a table, or
    it has ``[decisions]`` or ``[[objective]]``."""
    return isinstance(raw.get("task"), dict) or any(k in raw for k in COMPOSED_KEYS)


def composed_path(name_or_path: str) -> Path | None:
    """The file of a problem name or path when it is of the composed layout, else None
    (InputError, one line, when the file cannot be read)."""
    from vsaopt.config.problem import read_toml, resolve_path

    path = resolve_path(name_or_path)
    return path if is_composed(read_toml(path)) else None
