"""Where a run writes, decided before it solves: never over published results by surprise.

A named problem run as published (no ``--set``, no ``--trajectory``, its shipped file)
writes ``results/NAME`` by default, its own published directory. A run the user changed
writes ``vsaopt-out/NAME`` by default (in the working directory; git-ignored), and replaces
a published directory (``results/NAME`` of a named problem, ``results/sweeps/NAME`` of a
named sweep) only with ``--force``. An input of the run inside ``--out`` is never replaced.
"""

from __future__ import annotations

import os
from pathlib import Path

from vsaopt.core.errors import InputError

#: The default output root of a run the user changed (relative to the working directory).
USER_OUT = Path("vsaopt-out")


def is_shipped(path: Path | None, name: str) -> bool:
    """Whether a problem file is the named problem ``name`` of the problems directory."""
    from vsaopt.config.problem import problems_dir

    if path is None:
        return False
    try:
        return Path(path).resolve() == (problems_dir() / f"{name}.toml").resolve()
    except OSError:
        return False


def changes(path: Path | None, name: str, *, sets: bool, trajectory: bool) -> list[str]:
    """What makes a run differ from the published one (empty: run as published)."""
    out = []
    if not is_shipped(path, name):
        out.append(f"the problem file {path} is not the named problem's")
    if sets:
        out.append("--set")
    if trajectory:
        out.append("--trajectory")
    return out


def default_out(name: str, changed: list[str], *, sweep: bool = False) -> Path:
    """results/NAME as published, vsaopt-out/NAME for a changed run (sweeps: sweeps/NAME)."""
    root = USER_OUT if changed else Path("results")
    return root / "sweeps" / name if sweep else root / name


def published_name(out: Path) -> str | None:
    """The named problem (or sweep) whose published directory ``out`` is, else None:
    ``results/NAME`` or ``results/sweeps/NAME`` for a NAME of `vsaopt list`."""
    from vsaopt.config.problem import list_problems

    p = Path(os.path.abspath(out))
    if p.parent.name == "results" or (
        p.parent.name == "sweeps" and p.parent.parent.name == "results"
    ):
        return p.name if p.name in list_problems() else None
    return None


def check_replace(out: Path, name: str, changed: list[str], *, force: bool) -> None:
    """Refuse (before solving) to replace a published directory's files by a changed run's,
    or by another problem's, unless ``force``."""
    if force:
        return
    owner = published_name(out)
    if owner is None or not Path(out).is_dir() or not any(Path(out).iterdir()):
        return
    if owner == name and not changed:
        return
    if owner == name:
        raise InputError(
            f"--out {out}: holds the published results of {name}, and this run is changed "
            f"({', '.join(changed)}), so it writes {default_out(name, changed)} by default; "
            "give --force to replace them, or another --out"
        )
    raise InputError(
        f"--out {out}: holds the published results of {owner}, not of {name}; give --force "
        "to replace them, or another --out"
    )


def check_inputs(out: Path, inputs: tuple[Path, ...], written: tuple[str, ...]) -> None:
    """Refuse (before solving) an input file lying in ``out`` under a name the run writes
    (a user's ``trajectory.csv``, which the smoothed copy would replace)."""
    here = Path(os.path.realpath(out))
    for f in inputs:
        real = Path(os.path.realpath(f))
        if real.parent == here and real.name in written:
            raise InputError(
                f"--out {out}: holds this run's input {real.name}, which its output "
                f"{real.name} would replace; give another --out or move the input"
            )
