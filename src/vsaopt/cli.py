"""Command-line entry point: `vsaopt list|show|solve ...`.

Exit codes: 0 success, 1 solver failure, 2 usage or input error. Errors are one line on
stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from vsaopt.errors import InputError, SolverFailed


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit code 2
        self.exit(2, f"vsaopt: error: {message} (see `vsaopt --help`)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="vsaopt",
        description="Energy of antagonistic vs series elastic actuators "
        "(Laffranchi et al.): baseline evaluation and optimal stiffness.",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the named problems")
    s = sub.add_parser("show", help="print a problem's fully resolved settings (TOML-like JSON)")
    s.add_argument("problem", help="problem name (see `vsaopt list`) or path to a .toml file")
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a setting, e.g. --set throw.release_speed=30",
    )
    s = sub.add_parser("solve", help="solve a named problem and write its results")
    s.add_argument("problem", help="problem name (see `vsaopt list`) or path to a .toml file")
    s.add_argument(
        "--trajectory",
        metavar="CSV",
        help="replace the throw by a CSV trajectory (header t_s,theta_deg or alike)",
    )
    s.add_argument("--out", metavar="DIR", help="output directory (default results/NAME)")
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a setting, e.g. --set model.tuning_work_convention=ignore",
    )
    s.add_argument("--json", action="store_true", help="print one JSON document to stdout")
    s.add_argument("--no-figures", action="store_true", help="skip the PNG/PDF figures")
    s = sub.add_parser("publish", help="regenerate every table and figure in results/")
    s.add_argument("--root", default=".", help="repository root (default: current directory)")
    return p


def _overrides(items: list[str]) -> dict:
    from vsaopt.problem import _merge, parse_override

    out: dict = {}
    for item in items:
        out = _merge(out, parse_override(item))
    return out


def _cmd_list() -> int:
    from vsaopt.problem import list_problems, load_problem

    for name in list_problems():
        print(f"{name:28s} {load_problem(name).description}")
    return 0


def _cmd_show(args) -> int:
    from vsaopt.problem import load_problem

    prob = load_problem(args.problem, _overrides(args.set))
    print(json.dumps(prob.settings, indent=2))
    return 0


def _cmd_solve(args) -> int:
    from vsaopt.problem import load_problem
    from vsaopt.solve import solve_problem

    ov = _overrides(args.set)
    if args.trajectory:
        p = Path(args.trajectory).resolve()
        ov = ov | {"trajectory": ov.get("trajectory", {}) | {"csv": str(p)}}
    prob = load_problem(args.problem, ov)
    out = Path(args.out) if args.out else Path("results") / prob.name
    doc, text = solve_problem(prob, out, figures=not args.no_figures)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(text, end="")
        print(f"results written to {out}/")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            return _cmd_list()
        if args.command == "show":
            return _cmd_show(args)
        if args.command == "solve":
            return _cmd_solve(args)
        if args.command == "publish":
            from vsaopt.publish import publish

            for d in publish(Path(args.root)):
                print(f"wrote results/{d}/")
            return 0
    except InputError as exc:
        print(f"vsaopt: error: {exc}", file=sys.stderr)
        return 2
    except SolverFailed as exc:
        print(f"vsaopt: solver failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("vsaopt: interrupted", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
