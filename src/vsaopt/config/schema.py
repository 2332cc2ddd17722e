"""The schema of problem files, generated from the typed settings model.

``SCHEMA`` views vsaopt.config.settings.Settings as tables of entries (form, check, default as a
TOML value, doc); ``validate`` checks a (partial) table of settings key by key, with one
line naming the key and the expected form, the closest valid key suggested for an unknown
one; ``settings_of`` makes the typed Settings of a fully defaulted table, naming its source
in a cross-field error; ``schema_markdown`` is the table of problems/README.md.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any

from vsaopt.config.settings import SECTIONS, Settings
from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.fields import Spec, default_of, specs


@dataclass(frozen=True)
class Field:
    """One schema entry (a view of a Spec with its default as a TOML value)."""

    form: str
    check: Any
    default: Any
    doc: str


def _entry(cls: type, name: str, spec: Spec) -> Field:
    return Field(spec.form, spec.check, spec.to_toml(default_of(cls, name)), spec.doc)


#: The schema: top-level key -> Field, section name -> {key: Field}.
SCHEMA: dict[str, dict[str, Field] | Field] = {
    **{k: _entry(Settings, k, s) for k, s in specs(Settings).items()},
    **{sec: {k: _entry(cls, k, s) for k, s in specs(cls).items()} for sec, cls in SECTIONS.items()},
}


def defaults() -> dict:
    """The fully defaulted settings (the paper's values) as plain TOML values."""
    return Settings().to_dict()


def suggest(key: Any, valid: list[str]) -> str:
    """' (did you mean 'x'?)' for the closest valid key, else ''."""
    if not isinstance(key, str) or len(key) > 100:
        return ""
    close = difflib.get_close_matches(key, valid, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _elsewhere(key: str, section: str) -> str:
    """' (key belongs in [other])' when another section has that key, else ''."""
    homes = [
        name
        for name, entry in SCHEMA.items()
        if isinstance(entry, dict) and key in entry and name != section
    ]
    return f" ({key} belongs in [{homes[0]}])" if homes else ""


def key_text(key: Any) -> str:
    """A key as quoted in a message: itself when plain and short, else a sanitised excerpt."""
    if isinstance(key, str) and re.fullmatch(r"[A-Za-z0-9_.\-]{1,40}", key):
        return key
    return excerpt(key)


def validate(raw: dict, where: str) -> None:
    """Check a (partial) table of settings key by key; InputError naming key and form."""
    for key, value in raw.items():
        if key not in SCHEMA:
            hint = _elsewhere(key, "") or suggest(key, list(SCHEMA))
            raise InputError(f"{where}: unknown key {key_text(key)}{hint}")
        entry = SCHEMA[key]
        if isinstance(entry, dict):
            if not isinstance(value, dict):
                raise InputError(f"{where}: [{key}] must be a table of settings")
            for sub, v in value.items():
                if sub not in entry:
                    hint = _elsewhere(sub, key) or suggest(sub, list(entry))
                    raise InputError(f"{where}: unknown key {key}.{key_text(sub)}{hint}")
                if not entry[sub].check(v):
                    raise InputError(
                        f"{where}: {key}.{sub} must be {entry[sub].form}, got {excerpt(v)}"
                    )
        elif not entry.check(value):
            raise InputError(f"{where}: {key} must be {entry.form}, got {excerpt(value)}")


def settings_of(data: dict, where: str) -> Settings:
    """Settings of a validated, fully defaulted dict; a cross-field error names ``where``."""
    try:
        return Settings.from_dict(data)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def schema_markdown() -> str:
    """The schema as Markdown tables (problems/README.md embeds this text verbatim)."""
    lines = ["| key | expected form | default | meaning |", "|---|---|---|---|"]
    for key, entry in SCHEMA.items():
        items = entry.items() if isinstance(entry, dict) else [(None, entry)]
        for sub, f in items:
            name = f"{key}.{sub}" if sub else key
            lines.append(f"| `{name}` | {f.form} | `{f.default!r}` | {f.doc} |")
    return "\n".join(lines) + "\n"
