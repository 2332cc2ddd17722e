"""Named problems: TOML files in problems/, validated once at load time.

The public problem API: ``load`` (a name or path, its ``extends`` chain and overrides, to a
Problem), ``merge`` (deep merge of settings tables, the top one wins) and ``validate`` (a
table of settings, key by key). The schema is the typed settings model of vsaopt.config.settings
(documented in problems/README.md): unknown keys are errors with the closest valid key
suggested; a file may ``extends = "other-problem"`` (deep merge, the extending file wins); a
CSV path is relative to the problem file. Files are data only.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

from vsaopt.config.schema import (
    SCHEMA,
    defaults,
    key_text,
    schema_markdown,
    settings_of,
    suggest,
    validate,
)
from vsaopt.config.settings import PATH_MAX, SLUG_FORM, Settings, is_slug, is_text
from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.fields import got
from vsaopt.core.files import kind_of, read_text

__all__ = [
    "PATH_MAX",
    "SCHEMA",
    "SLUG_FORM",
    "Problem",
    "catalogue",
    "defaults",
    "file_kind",
    "is_slug",
    "is_text",
    "key_text",
    "list_problems",
    "load",
    "load_problem",
    "merge",
    "parse_override",
    "problem_of",
    "read_toml",
    "resolve_path",
    "schema_markdown",
    "to_baseline_spec",
    "validate",
]


def shipped_problems() -> Path:
    """The named problems installed with the package (package data vsaopt.problems)."""
    import importlib.resources

    return Path(str(importlib.resources.files("vsaopt.problems")))


def problems_dir() -> Path:
    """Where named problems live: $VSAOPT_PROBLEMS, else ./problems, else the shipped ones;
    InputError (one line) if $VSAOPT_PROBLEMS is set but names no directory."""
    env = os.environ.get("VSAOPT_PROBLEMS")
    if env:
        if len(env) > PATH_MAX or not Path(env).is_dir():
            raise InputError(
                f"VSAOPT_PROBLEMS={excerpt(env)}: expected the path of a directory of problem "
                f"files (*.toml, at most {PATH_MAX} characters), or unset"
            )
        return Path(env)
    local = Path.cwd() / "problems"
    if local.is_dir() and any(local.glob("*.toml")):
        return local
    return shipped_problems()


@dataclass(frozen=True)
class Problem:
    """A validated problem: its name, source file and fully resolved, typed settings (SI)."""

    name: str
    path: Path | None
    settings: Settings

    @property
    def kind(self) -> str:
        return self.settings.kind

    @property
    def description(self) -> str:
        return self.settings.description


def merge(base: dict, top: dict) -> dict:
    """``base`` deep-merged with ``top`` (tables key by key; ``top`` wins); new dicts."""
    out = dict(base)
    for k, v in top.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


#: The largest problem or sweep file read [bytes].
TOML_MAX_BYTES = 1_000_000


def read_toml(path: Path, what: str = "problem file") -> dict:
    """A TOML file's table; InputError (one line) if it is not a regular file (a FIFO, a
    device: never opened), has more than TOML_MAX_BYTES bytes (as read), is unreadable or
    invalid."""
    text = read_text(path, TOML_MAX_BYTES, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({' '.join(str(exc).split())[:100]})") from None
    except (RecursionError, MemoryError):
        raise InputError(f"{path}: not valid TOML (nested too deeply)") from None
    except ValueError:  # an integer of thousands of digits
        raise InputError(f"{path}: not valid TOML (a number too long)") from None


def _read(path: Path) -> dict:
    raw = read_toml(path)
    if raw.get("kind") == "sweep":
        raise InputError(f"{path}: a sweep file; run it with `vsaopt sweep {path.stem}`")
    if is_composed(raw):  # defined below in this module
        raise InputError(
            f"{path}: a problem of the composed layout ([task] table); solve it with "
            f"`vsaopt solve {path.stem}` or vsaopt.compose.problem.load_composed"
        )
    if raw.get("task") == "motion":
        raise InputError(
            f'{path}: task = "motion" is a problem of the composed layout now: a [task] table '
            'with kind = "motion" and csv (problems/motion.toml, docs/problem-keys.md)'
        )
    validate(raw, str(path))
    return raw


def name_arg(value: object, param: str = "name_or_path") -> str:
    """A problem name or path given to the Python API as a str (an os.PathLike is turned
    into its str); TypeError naming ``param`` for anything else."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if not isinstance(value, str):
        raise TypeError(
            f"{param}: expected a problem name (str) or a path (str or os.PathLike), got "
            f"{got(value)}"
        )
    return value


def resolve_path(name_or_path: str | os.PathLike) -> Path:
    """A problem name in problems/ or a path to a TOML file (a regular file)."""
    name_or_path = name_arg(name_or_path)
    if not name_or_path.strip() or len(name_or_path) > PATH_MAX or "\x00" in name_or_path:
        raise InputError(
            f"problem {excerpt(name_or_path)}: expected a problem name or a path to a .toml "
            f"file (at most {PATH_MAX} characters)"
        )
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise InputError(f"{p}: problem file not found")
        if not p.is_file():
            raise InputError(f"{p}: problem file is {kind_of(p.stat().st_mode)}; expected a file")
        return p
    cand = problems_dir() / f"{name_or_path}.toml"
    if not cand.is_file():
        names = list_problems()
        raise InputError(
            f"unknown problem {excerpt(name_or_path)}{suggest(name_or_path, names)}; "
            "`vsaopt list` shows the named problems"
        )
    return cand


#: The most ``extends`` links followed from a problem file to its last base.
EXTENDS_MAX = 16


def _chain_text(chain: list[Path]) -> str:
    """An extends chain in a message: its problems' names (the middle elided if long)."""
    names = [p.stem if is_slug(p.stem) else excerpt(p.stem) for p in chain]
    return " -> ".join(names if len(names) <= 6 else [*names[:3], "...", *names[-2:]])


def _load_raw(path: Path, seen: tuple[Path, ...], chain: tuple[Path, ...] = ()) -> dict:
    chain = (*chain, path)
    if path.resolve() in seen:
        raise InputError(f"{path}: extends forms a cycle ({_chain_text(list(chain))})")
    if len(seen) > EXTENDS_MAX:
        raise InputError(
            f"{chain[0]}: extends chain {_chain_text(list(chain))} is more than "
            f"{EXTENDS_MAX} levels deep; at most {EXTENDS_MAX} allowed"
        )
    raw = _read(path)
    if raw.get("trajectory", {}).get("csv"):
        raw["trajectory"]["csv"] = str((path.parent / raw["trajectory"]["csv"]).resolve())
    parent = raw.pop("extends", None)
    if parent is None:
        return merge(defaults(), raw)
    base_path = named_or_sibling(parent, path)
    if base_path is None:
        raise InputError(f"{path}: extends {parent!r}, which is not a known problem")
    base = _load_raw(base_path, (*seen, path.resolve()), chain)
    base.pop("name", None)
    return merge(base, raw)


def named_or_sibling(name: str, beside: Path) -> Path | None:
    """The file of problem ``name`` (a slug): beside ``beside``, else a named problem."""
    if not is_slug(name):
        return None
    for cand in (beside.parent / f"{name}.toml", problems_dir() / f"{name}.toml"):
        if cand.is_file():
            return cand
    return None


def default_name(path: Path) -> str:
    """A problem's name when its file gives none: the file name, if it is a plain slug."""
    if not is_slug(path.stem):
        raise InputError(
            f"{path}: the file name {excerpt(path.stem)} is not a valid problem name; give "
            f"name = {SLUG_FORM}"
        )
    return path.stem


def load(
    name_or_path: str | os.PathLike,
    overrides: dict | None = None,
    *,
    source: str = "overrides",
) -> Problem:
    """Load, merge (extends, overrides) and validate a problem; ``source`` names where
    the overrides come from in error messages (``overrides`` of the Python API, the CLI's
    ``--set``, a sweep's point). TypeError naming the argument for a name that is not a str
    or os.PathLike, or overrides that are not a dict."""
    name_or_path = name_arg(name_or_path)
    if overrides is not None and not isinstance(overrides, dict):
        raise TypeError(
            "overrides: expected a dict of settings ({section: {key: value}}) or None, got "
            f"{got(overrides)}"
        )
    path = resolve_path(name_or_path)
    settings = _load_raw(path, ())
    where = str(path)
    if overrides:
        for fixed in ("kind", "extends"):
            if fixed in overrides:
                raise InputError(
                    f"{source} {fixed}: cannot be overridden; it is part of the problem file "
                    "(write a problem file that extends this one instead)"
                )
        validate(overrides, source)
        settings = merge(settings, overrides)
        where = f"{path} with {source} {', '.join(_flat_keys(overrides))}"
    settings["name"] = settings.get("name") or default_name(path)
    typed = settings_of(settings, where)
    _check_csv(typed, where)
    return Problem(typed.name, path, typed)


#: The name ``load`` had before the public API (kept: scripts and notebooks use it).
load_problem = load


def problem_of(settings: Settings, name: str | None = None) -> Problem:
    """A Problem of already validated settings (a sweep point), with no source file;
    ``name`` (default: the settings' name) names it in its documents."""
    return Problem(name or settings.name, None, settings)


def _check_csv(s: Settings, where: str) -> None:
    """A user trajectory must be readable, long enough and span the release."""
    csv = s.trajectory.csv
    if not csv:
        return
    from vsaopt.physics.trajectory import read_csv

    try:
        t, _ = read_csv(csv)
    except InputError as exc:
        raise InputError(f"{where}: trajectory.csv: {exc}") from None
    t_release = s.throw.t_release
    if t_release is not None and not t[0] < t_release < t[-1]:
        raise InputError(
            f"{csv}: release time {t_release} s must lie inside the trajectory "
            f"[{t[0]:g}, {t[-1]:g}] s"
        )
    need = 2 * s.trajectory.half_window + 1
    if t.size < need:
        raise InputError(f"{csv}: need at least {need} rows for derivatives, found {t.size}")


def _flat_keys(tree: dict, prefix: str = "") -> list[str]:
    """'section.key' of every leaf of an overrides tree."""
    out = []
    for k, v in tree.items():
        out += _flat_keys(v, f"{prefix}{k}.") if isinstance(v, dict) else [f"{prefix}{k}"]
    return out


def parse_override(text: str) -> dict:
    """--set section.key=value (value in TOML syntax; bare words are taken as strings)."""
    if "=" not in text:
        raise InputError(f"--set {excerpt(text)}: expected section.key=value")
    key, value = text.split("=", 1)
    parts = key.strip().split(".")
    if len(text) > PATH_MAX + 100 or not all(parts):
        raise InputError(
            f"--set {key_text(key.strip())}: expected section.key=value (at most "
            f"{PATH_MAX + 100} characters)"
        )
    try:
        v = tomllib.loads(f"v = {value.strip()}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        v = value.strip()
    out: dict = {}
    node = out
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = v
    return out


def list_problems() -> list[str]:
    """Names of the problems shipped in problems/."""
    if not problems_dir().is_dir():
        return []
    return sorted(p.stem for p in problems_dir().glob("*.toml"))


def file_kind(path: Path) -> str | None:
    """The ``kind`` a problem or sweep file states itself (None: inherited or default)."""
    kind = read_toml(path).get("kind")
    return kind if isinstance(kind, str) else None


#: Top-level keys only the composed layout has (the older layout's ``task`` is a string).
COMPOSED_KEYS = ("decisions", "objective")


def is_composed(raw: dict) -> bool:
    """Whether a problem file's table is of the composed layout (vsaopt.compose): ``[task]``
    is a table, or it has ``[decisions]`` or ``[[objective]]``."""
    return isinstance(raw.get("task"), dict) or any(k in raw for k in COMPOSED_KEYS)


def catalogue() -> list[tuple[str, str, str]]:
    """(name, kind, description) of every named problem; kind "invalid" when it does not
    load (`vsaopt show NAME` tells why)."""
    out = []
    for name in list_problems():
        try:
            raw = read_toml(problems_dir() / f"{name}.toml")
            if is_composed(raw):
                kind, desc = "composed", raw.get("description", "")
            elif raw.get("kind") == "sweep":
                kind, desc = "sweep", raw.get("description", "")
            else:  # a problem's kind may come from the problem it extends: resolve it
                prob = load(name)
                kind, desc = prob.kind, prob.description
        except InputError:
            kind, desc = "invalid", "(`vsaopt show` tells why)"
        out.append((name, kind, desc))
    return out


def to_baseline_spec(problem: Problem):
    """The BaselineSpec of a problem's settings (vsaopt.config.build.baseline_spec)."""
    from vsaopt.config.build import baseline_spec

    return baseline_spec(problem.settings)
