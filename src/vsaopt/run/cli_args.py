"""The checks of `vsaopt solve` / `sweep` options made before any work (vsaopt.cli): flags
that take no effect together, the --trajectory CSV, the output directory."""

from __future__ import annotations

from pathlib import Path

from vsaopt.core.errors import InputError


def check_json_flags(args) -> None:
    """With --json, stdout is one JSON document: a flag of the printed table, or Ipopt's
    log on stdout (-v), would be ignored or break it, so it is refused."""
    if not args.json:
        return
    flags = {
        "--columns": args.columns is not None,
        "--all-columns": args.all_columns,
        "-v": args.verbose,
    }
    given = [f for f, on in flags.items() if on]
    if given:
        why = "Ipopt's log would break it" if given[0] == "-v" else "it prints no table"
        raise InputError(
            f"{given[0]} has no effect with --json (stdout is one JSON document; {why}); "
            "give one of them"
        )


def trajectory_override(trajectory: str | None, ov: dict) -> dict:
    """``ov`` with --trajectory's CSV (read and checked first) as trajectory.csv."""
    if trajectory is None:
        return ov
    from vsaopt.physics.trajectory import read_csv

    p = Path(trajectory).resolve()
    try:
        read_csv(p)
    except InputError as exc:
        raise InputError(f"--trajectory: {exc}") from None
    return ov | {"trajectory": ov.get("trajectory", {}) | {"csv": str(p)}}


def solve_out(args, prob) -> Path:
    """The checked output directory of a solve (vsaopt.run.outputs), before any work."""
    from vsaopt.reports.common import check_out_dir
    from vsaopt.run import outputs
    from vsaopt.run.runner import inputs_of

    changed = outputs.changes(
        prob.path, prob.name, sets=bool(args.set), trajectory=args.trajectory is not None
    )
    out = Path(args.out) if args.out else outputs.default_out(prob.name, changed)
    check_out_dir(out)
    outputs.check_replace(out, prob.name, changed, force=args.force)
    outputs.check_inputs(out, inputs_of(prob), ("trajectory.csv",))
    return out
