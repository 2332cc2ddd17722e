"""Typed settings fields: each setting's default, form, range, unit and doc in one place.

A settings section is a frozen dataclass whose fields are made by the constructors below
(``number``, ``integer``, ``choice``, ``flag``, ``names``, ``custom``). Each puts a
:class:`Spec` in the field's metadata: the expected form (the text of error messages and
of the schema table in problems/README.md), the check of a TOML value, the one-line doc,
and the conversion between the TOML value and the typed one (a list and a tuple, a
keyword and a marker). The dataclass default is the only default. ``check_section`` runs
the field checks in a section's ``__post_init__``; vsaopt.config.settings builds the schema, the
validation of problem files and the documentation from the same metadata.

Dataclasses with metadata rather than pydantic: no new dependency, and frozen dataclasses
are already the house style of every physics object, so the physics parameters
(vsaopt.core.params, vsaopt.tasks.throw.ThrowParams) are themselves the sections of the settings.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from vsaopt.core.errors import InputError, excerpt

POS = "a number > 0"
NONNEG = "a number >= 0"


@dataclass(frozen=True)
class Spec:
    """One setting's metadata: expected form, check of a TOML value, doc, conversions."""

    form: str
    check: Callable[[Any], bool]
    doc: str
    to_toml: Callable[[Any], Any] = lambda v: v
    from_toml: Callable[[Any], Any] = lambda v: v


def is_number(v: Any, lo: float | None = None, hi: float | None = None, strict=True) -> bool:
    """A finite int or float (not bool, |int| <= 2^53) in (lo, hi] ([lo, hi] if not strict)."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return False
    if isinstance(v, int) and abs(v) > 2**53:  # beyond exact floats: no setting is this large
        return False
    if not math.isfinite(v):
        return False
    if lo is not None and (v <= lo if strict else v < lo):
        return False
    return hi is None or v <= hi


def _field(default: Any, spec: Spec) -> Any:
    if isinstance(default, list | dict):
        raise TypeError("settings defaults are immutable: use a tuple")
    return dataclasses.field(default=default, metadata={"spec": spec})


def custom(default: Any, form: str, check: Callable[[Any], bool], doc: str, **conv) -> Any:
    """A field with its own form and check (``conv``: to_toml / from_toml)."""
    return _field(default, Spec(form, check, doc, **conv))


def number(
    default: float | None,
    doc: str,
    *,
    hi: float,
    lo: float = 0.0,
    unit: str = "",
    strict: bool = True,
    interval: bool = False,
    form: str | None = None,
) -> Any:
    """A number in (lo, hi] ([lo, hi] if not ``strict``) [unit]; ``interval`` words the
    form as 'in [lo, hi]'; None as default means unset."""
    if form is None:
        if interval:
            form = f"a number in [{lo:g}, {hi:g}]"
        else:
            form = f"a number {'>' if strict else '>='} {lo:g} and <= {hi:g}"
        form += f" [{unit}]" if unit else ""
    return custom(default, form, lambda v: is_number(v, lo, hi, strict), doc, from_toml=float)


def off_by_default(unit: str, doc: str, hi: float = 1e9) -> Any:
    """A non-negative setting [unit] that is off (0) by default (losses, ramps)."""
    return number(0.0, doc, hi=hi, unit=unit, strict=False)


def integer(default: int, lo: int, hi: int, doc: str) -> Any:
    """An integer in [lo, hi]."""

    def check(v: Any) -> bool:
        return isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi

    return custom(default, f"an integer >= {lo} and <= {hi}", check, doc)


def choice(default: str, options: tuple[str, ...], doc: str) -> Any:
    """One name of ``options``."""
    return custom(
        default,
        f"one of {', '.join(options)}",
        lambda v: isinstance(v, str) and v in options,
        doc,
    )


def flag(default: bool, doc: str) -> Any:
    """true or false."""
    return custom(default, "true or false", lambda v: isinstance(v, bool), doc)


def names(default: tuple[str, ...], options: tuple[str, ...], doc: str) -> Any:
    """A non-empty list of distinct names from ``options`` (a tuple once loaded)."""

    def check(v: Any) -> bool:
        return (
            isinstance(v, list | tuple)
            and len(v) > 0
            and all(isinstance(x, str) and x in options for x in v)
            and len(set(v)) == len(v)
        )

    return custom(
        default,
        f"a list of distinct {', '.join(options)}",
        check,
        doc,
        to_toml=list,
        from_toml=tuple,
    )


def specs(cls: type) -> dict[str, Spec]:
    """The Spec of every setting of a section class, in its schema order.

    A section may list its keys in a ``SCHEMA_ORDER`` class attribute when the schema's
    order differs from the fields' (ThrowParams: the dataclass order is that of its
    documents).
    """
    return dict(_specs(cls))


@functools.cache
def _specs(cls: type) -> tuple[tuple[str, Spec], ...]:
    """specs(cls) as pairs, found once per class (a section instance is checked each time
    it is made: the reading map makes some thousand throws)."""
    by_name = {f.name: f.metadata["spec"] for f in dataclasses.fields(cls) if "spec" in f.metadata}
    order = getattr(cls, "SCHEMA_ORDER", tuple(by_name))
    return tuple((name, by_name[name]) for name in order)


@functools.cache
def default_of(cls: type, name: str) -> Any:
    """The dataclass default of a field (found once per class and field)."""
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def check_section(obj: Any, section: str) -> None:
    """Check every setting of a section instance against its Spec (defaults are valid)."""
    cls = type(obj)
    for name, spec in _specs(cls):
        v = getattr(obj, name)
        if v is default_of(cls, name) or v == default_of(cls, name):
            continue
        try:
            ok = spec.check(spec.to_toml(v))
        except (TypeError, ValueError):  # a value of another type (None for a list, ...)
            ok = False
        if not ok:
            key = f"{section}.{name}" if section else name
            raise InputError(f"{key} must be {spec.form}, got {got(v)}")


def got(value: Any) -> str:
    """A refused value for a message: its sanitised excerpt and its type, e.g.
    ``None (NoneType)``, ``0 (int)``, ``'abc' (str)``."""
    text = "None" if value is None else excerpt(value)
    return f"{text} ({type(value).__name__})"


def to_toml(obj: Any) -> dict:
    """A section instance as its TOML table (schema order, TOML values)."""
    return {name: spec.to_toml(getattr(obj, name)) for name, spec in specs(type(obj)).items()}


def from_toml(cls: type, table: dict) -> Any:
    """A section instance from a validated TOML table (missing keys take the defaults)."""
    sp = specs(cls)
    return cls(**{k: sp[k].from_toml(v) if v is not None else None for k, v in table.items()})
