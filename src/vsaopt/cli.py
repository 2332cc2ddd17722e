"""Command-line entry point: `vsaopt list|show|solve ...`.

Exit codes: 0 success, 1 solver failure, 2 usage or input error. Errors are one line on
stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import threading
from pathlib import Path

from vsaopt.core.errors import InputError, SolverFailed, SweepInterrupted
from vsaopt.core.files import NAME_MAX, PATH_ARG_MAX, check_path_arg  # noqa: F401 (re-exported)
from vsaopt.core.parallel import DEFAULT_WORKERS_MAX, default_workers
from vsaopt.run import WORKERS_MAX, cli_args


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit code 2
        self.exit(2, f"vsaopt: error: {message} (see `vsaopt --help`)\n")


class _Version(argparse.Action):
    """``--version``: the installed version, read only when asked (vsaopt.core.version)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from vsaopt.core.version import version

        print(f"vsaopt {version()}")
        parser.exit()


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="vsaopt",
        description="Energy of antagonistic vs series elastic actuators "
        "(Laffranchi et al.): baseline evaluation and optimal stiffness.",
    )
    p.add_argument("--version", action=_Version, nargs=0, help="print the installed version")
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
        "--scheduler",
        metavar="ADDRESS",
        help="composed problems: solve the study's NLPs on a Dask distributed cluster, e.g. "
        "tcp://HOST:8786 (the numbers do not depend on the pool)",
    )
    s.add_argument(
        "--trajectory",
        metavar="CSV",
        help="replace the throw by a CSV trajectory (header t_s,theta_deg or alike)",
    )
    s.add_argument(
        "--out",
        metavar="DIR",
        help="output directory (default: results/NAME for a named problem as published, "
        "vsaopt-out/NAME for a run changed by --set, --trajectory or a problem file of your own)",
    )
    _force_argument(s)
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a setting, e.g. --set model.tuning_work_convention=ignore",
    )
    s.add_argument("--json", action="store_true", help="print one JSON document to stdout")
    _view_arguments(s)
    s.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    s.add_argument(
        "-v", "--verbose", action="store_true", help="also Ipopt's own iteration log (stdout)"
    )
    s.add_argument("--no-figures", action="store_true", help="skip the PNG/PDF figures")
    s.add_argument(
        "--histories",
        action="store_true",
        help="also write the time histories, histories_<design>.csv (one row per time)",
    )
    s.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes for a problem's independent parts (the reading map, OCP checks and "
        "figures of a baseline, the OCPs of device-limited-throw and motor-limited-designs); "
        f"default: the CPUs available, at most {DEFAULT_WORKERS_MAX}; the numbers do not "
        "depend on N",
    )
    s = sub.add_parser("sweep", help="run a parameter sweep (a problem file of kind sweep)")
    s.add_argument("problem", help="sweep name (see `vsaopt list`) or path to a .toml file")
    s.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help=f"local processes, 1..{WORKERS_MAX} (default 1; with --scheduler the cluster's "
        "workers are used)",
    )
    s.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask distributed cluster, e.g. tcp://HOST:8786, on all its workers; "
        "a lost scheduler, or no worker for 60 s ($VSAOPT_DASK_TIMEOUT), stops the sweep "
        "(exit 1, finished points kept: resume with --resume)",
    )
    s.add_argument(
        "--trajectory",
        metavar="CSV",
        help="every point on this CSV trajectory (header t_s,theta_deg or alike)",
    )
    s.add_argument("--resume", action="store_true", help="compute only the missing points")
    s.add_argument("--no-warm-start", action="store_true", help="solve every point cold")
    s.add_argument(
        "--measure-throughput",
        action="store_true",
        help="also time the sweep with 1 and 2 workers, warm and cold (throughput.md/csv)",
    )
    s.add_argument(
        "--out",
        metavar="DIR",
        help="output directory (default: results/sweeps/NAME for a named sweep, "
        "vsaopt-out/sweeps/NAME for a sweep file of your own)",
    )
    _force_argument(s)
    s = sub.add_parser("table", help="print a result directory's table")
    s.add_argument("dir", help="a sweep directory (points.jsonl) or a solve directory")
    s.add_argument("--format", choices=("md", "csv", "latex"), default="md")
    _view_arguments(s)
    s = sub.add_parser("publish", help="regenerate every table and figure in results/")
    s.add_argument("--root", default=".", help="repository root (default: current directory)")
    return p


def _force_argument(s) -> None:
    s.add_argument(
        "--force",
        action="store_true",
        help="let a changed run replace the published results/NAME it is pointed at",
    )


def _view_arguments(s) -> None:
    s.add_argument(
        "--columns",
        metavar="A,B,...",
        help="the table's columns, comma-separated (default: the main ones, 120 characters)",
    )
    s.add_argument("--all-columns", action="store_true", help="every column of the table")


def _view(args):
    """The table view of --columns / --all-columns (vsaopt.reports.terminal)."""
    from vsaopt.reports.terminal import TableView

    if args.columns is not None and args.all_columns:
        raise InputError("--columns and --all-columns: give one of them")
    cols = None
    if args.columns is not None:
        cols = tuple(c.strip() for c in args.columns.split(",") if c.strip())
        if not cols:
            raise InputError(
                "--columns: expected column names separated by commas, e.g. design,energy_J"
            )
    return TableView(columns=cols, all_columns=args.all_columns)


def _overrides(items: list[str]) -> dict:
    from vsaopt.config.problem import merge, parse_override

    out: dict = {}
    for item in items:
        out = merge(out, parse_override(item))
    return out


def _cmd_list() -> int:
    from vsaopt.config.problem import catalogue

    for name, kind, desc in catalogue():
        print(f"{name:28s} {kind:18s} {desc}")
    return 0


def _cmd_show(args) -> int:
    from vsaopt.config.layout import composed_path
    from vsaopt.config.problem import file_kind, load, resolve_path

    if composed_path(args.problem) is not None:
        from vsaopt.compose.cli import show_composed

        return show_composed(args)
    path = resolve_path(args.problem)
    if file_kind(path) == "sweep":
        from vsaopt.run.sweeps import load_sweep

        if args.set:
            raise InputError(
                f"--set: {path} is a sweep file; its settings are its [sweep.set] table "
                "(--set applies to problems)"
            )

        sw = load_sweep(str(path))
        doc = {
            "name": sw.name,
            "problem": sw.base,
            "warm_start": sw.warm_start,
            "points": [
                {"index": p.index, "point_id": p.point_id, "overrides": p.overrides}
                for p in sw.points
            ],
        }
        print(json.dumps(doc, indent=2))
        return 0
    prob = load(args.problem, _overrides(args.set), source="--set")
    print(json.dumps(prob.settings.to_dict(), indent=2))
    return 0


def _cmd_solve(args) -> int:
    from vsaopt.config.problem import load
    from vsaopt.core import progress
    from vsaopt.reports.terminal import VIEW
    from vsaopt.run.runner import solve_problem

    check_path_arg("--out", args.out)
    check_path_arg("--trajectory", args.trajectory)
    from vsaopt.config.layout import composed_path

    if composed_path(args.problem) is not None:
        from vsaopt.compose.cli import solve_composed

        return solve_composed(args)
    if args.scheduler is not None:
        raise InputError(
            "--scheduler has no effect on a kind-based problem (composed problems and "
            "`vsaopt sweep` run on a cluster)"
        )
    cli_args.check_json_flags(args)
    VIEW.set(_view(args))
    if not args.quiet and not args.json:
        progress.REPORTER.set(progress.Reporter())
    progress.VERBOSE.set(bool(args.verbose))
    if args.workers is None:
        args.workers = default_workers()
    if not 1 <= args.workers <= WORKERS_MAX:
        raise InputError(f"--workers must be an integer in 1..{WORKERS_MAX}")
    progress.WORKERS.set(args.workers)
    ov = cli_args.trajectory_override(args.trajectory, _overrides(args.set))
    prob = load(args.problem, ov, source="--set")
    out = cli_args.solve_out(args, prob)
    doc, text = solve_problem(prob, out, figures=not args.no_figures, histories=args.histories)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(text, end="")
        print(f"results written to {out}/")
    return 0


def _composed_sweep(args) -> int:
    """`vsaopt sweep FILE` of a composed study (its [sweep] table): solved whole, as
    `vsaopt solve FILE` solves it (vsaopt.compose.cli)."""
    from vsaopt.compose.cli import solve_composed

    for flag in ("resume", "no_warm_start", "measure_throughput"):
        if getattr(args, flag):
            raise InputError(
                f"--{flag.replace('_', '-')} has no effect on a composed study (its cases are "
                "solved whole, each NLP from its own starts)"
            )
    solve_args = dict(set=[], json=False, quiet=False, verbose=False, no_figures=False)
    solve_args |= dict(histories=False, columns=None, all_columns=False)
    return solve_composed(argparse.Namespace(**(solve_args | vars(args))))


def _cmd_sweep(args) -> int:
    from vsaopt.config.layout import composed_path
    from vsaopt.run.sweeps import load_sweep, run_sweep, write_sweep_tables

    check_path_arg("--out", args.out)
    check_path_arg("--trajectory", args.trajectory)
    if composed_path(args.problem) is not None:
        return _composed_sweep(args)

    if args.workers is not None and not 1 <= args.workers <= WORKERS_MAX:
        raise InputError(f"--workers must be an integer in 1..{WORKERS_MAX}")
    if args.scheduler is not None:
        from vsaopt.run.sweeps import check_scheduler_address

        check_scheduler_address(args.scheduler)
        if args.workers is not None:
            raise InputError(
                "--workers: local processes do not apply with --scheduler (the cluster's "
                "workers run the sweep); give one of them"
            )
    from vsaopt.config.problem import resolve_path
    from vsaopt.reports.common import check_out_dir
    from vsaopt.run import outputs

    extra = cli_args.trajectory_override(args.trajectory, {})
    sw = load_sweep(args.problem, extra or None, source="--trajectory")
    changed = outputs.changes(
        resolve_path(args.problem), sw.name, sets=False, trajectory=args.trajectory is not None
    )
    out = Path(args.out) if args.out else outputs.default_out(sw.name, changed, sweep=True)
    check_out_dir(out)
    outputs.check_replace(out, sw.name, changed, force=args.force)
    from vsaopt.reports.outdir import output_session

    # one output session: a report or throughput file of an earlier run that this one does
    # not write goes; the point records (appended by worker threads) always stay
    with output_session(out) as written:
        written |= {"points.jsonl", "timings.jsonl"}
        rows = run_sweep(
            sw,
            out,
            workers=args.workers or 1,
            scheduler=args.scheduler,
            resume=args.resume,
            warm_start=False if args.no_warm_start else None,
        )
        write_sweep_tables(rows, out)
        if sw.report and rows:
            from vsaopt.reports.sweep import write_report

            print(write_report(rows, sw.report, out), end="")
        if args.measure_throughput:
            from vsaopt.run.sweeps import measure_throughput, write_throughput

            print(write_throughput(sw, measure_throughput(sw, out), out), end="")
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} points in {out}/ ({len(failed)} failed)")
    return 1 if failed else 0


def _cmd_table(args) -> int:
    from vsaopt.core.text import printable
    from vsaopt.reports.tables import render
    from vsaopt.run.sweep_store import read_result_table

    check_path_arg("dir", args.dir)
    view = _view(args)
    rows = read_result_table(Path(args.dir))
    if args.format == "md":  # the terminal's table: 120 characters unless asked otherwise
        from vsaopt.reports.terminal import VIEW, table

        VIEW.set(view)
        keys = list(dict.fromkeys(k for r in rows for k in r))
        print(printable(table(rows, keys) if rows else "(no rows)\n"), end="")
        return 0
    if view.columns or view.all_columns:
        cols = view.columns or None
        if cols:
            rows = [{c: r.get(c) for c in cols} for r in rows]
    print(printable(render(rows, args.format)), end="")
    return 0


def _quiet_numerics() -> None:
    """Numerical warnings (numpy, casadi, Python) never reach the user as noise: inputs are
    range-checked at load time and results are checked, so a warning adds nothing."""
    import warnings

    warnings.simplefilter("ignore")
    os.environ.setdefault("PYTHONWARNINGS", "ignore")  # spawned worker processes too
    try:
        import numpy as np

        np.seterr(all="ignore")
    except ImportError:  # pragma: no cover
        pass


def _stdout_gone() -> int:
    """stdout closed by the reader (``vsaopt list | head -1``): stop quietly, like a Unix tool."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


class Terminated(KeyboardInterrupt):
    """SIGTERM received: unwinds like Ctrl-C (workers stopped, temporaries removed)."""


def _on_signal(signum: int, frame) -> None:
    """SIGTERM / SIGINT: remove the temporary output directories at once, then unwind."""
    from vsaopt.reports.common import remove_temporaries

    remove_temporaries()
    raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _install_handlers() -> dict:
    """Install _on_signal for SIGTERM and SIGINT (main thread only); the previous ones."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (SIGTERM: 143, SIGINT: 130)."""
    args = _parser().parse_args(argv)
    _quiet_numerics()
    previous = _install_handlers()
    try:
        code = _main(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        return _stdout_gone()
    except Terminated:  # outside _main's own handling (its last moments)
        return 143
    except KeyboardInterrupt:
        return 130
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _error(prefix: str, exc: object) -> None:
    """One line on stderr, its control characters escaped (vsaopt.core.text)."""
    from vsaopt.core.text import printable

    print(printable(f"{prefix}: {exc}".replace("\n", " ")), file=sys.stderr)


def _main(args) -> int:
    try:
        if args.command == "list":
            return _cmd_list()
        if args.command == "show":
            return _cmd_show(args)
        if args.command == "solve":
            return _cmd_solve(args)
        if args.command == "sweep":
            return _cmd_sweep(args)
        if args.command == "table":
            return _cmd_table(args)
        if args.command == "publish":
            from vsaopt.publish import publish
            from vsaopt.reports.common import check_out_dir

            check_path_arg("--root", args.root)
            root = Path(args.root)
            if not (root / "problems").is_dir():
                raise InputError(
                    f"--root {root}: no problems/ directory there (give the repository root)"
                )
            check_out_dir(root / "results", "--root")
            from vsaopt.core import progress

            progress.WORKERS.set(default_workers())  # the numbers do not depend on it
            for d in publish(root):
                print(f"wrote results/{d}/")
            return 0
    except InputError as exc:
        _error("vsaopt: error", exc)
        return 2
    except SolverFailed as exc:
        _error("vsaopt: solver failed", exc)
        return 1
    except SweepInterrupted as exc:
        _error("vsaopt: sweep interrupted", exc)
        return 1
    except BrokenPipeError:
        raise
    except OSError as exc:  # a write that failed after the checks (disk full, permissions)
        where = f" {exc.filename}" if exc.filename else ""
        _error(f"vsaopt: error: cannot write{where}", exc.strerror or exc)
        return 2
    except Terminated:
        print("vsaopt: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("vsaopt: interrupted", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
