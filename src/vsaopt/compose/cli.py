"""The CLI's commands on a problem file of the composed layout (vsaopt.config.layout)."""

from __future__ import annotations

from vsaopt.core.errors import InputError


def solve_composed(args) -> int:
    """`vsaopt solve FILE` for a composed problem file."""
    raise InputError(f"{args.problem}: the composed problem layout is not solvable yet")


def show_composed(args) -> int:
    """`vsaopt show FILE` for a composed problem file."""
    raise InputError(f"{args.problem}: the composed problem layout is not solvable yet")
