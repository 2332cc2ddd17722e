"""The reports layer: the only place that writes files and prose.

Solvers (vsaopt.run.runner, vsaopt.ocp, vsaopt.studies.baseline) return result objects
(vsaopt.results); these modules turn them into results/NAME/:

``common``     the JSON encoder, the figure style and saver, atomic directories, timings
``labels``     the display names with units of every plotted key, figure titles
``tables``     the one table renderer (Markdown, CSV, LaTeX)
``baseline``   the baseline's JSON document, tables and summary; ``figures`` its figures
``readings``   readings.md (the reading map)
``optimal``    results/optimal-stiffness; ``free_throw`` results/free-throw
``findings``   the findings of both, written from their numbers
``realizable`` results/realizable-designs (sized springs)
``device``     results/device-limited-throw (motors and springs in the OCP)
``spring``     results/spring (the conical spring, vsaopt.reports.spring_study computes it)
``sweep``      a sweep's finding and figure; ``readme`` the generated README blocks

Nothing here imports matplotlib until a figure is drawn, and pyplot never.
"""

from __future__ import annotations

from pathlib import Path

from vsaopt.results import BaselineRun, DeviceRun, FreeThrowRun, OptimalRun, RealizableRun, Run


def _kind(run: Run):
    """The report module of a result object: (writer, summary, its JSON document's name)."""
    if isinstance(run, BaselineRun):
        from vsaopt.reports import baseline

        return baseline.write_baseline, baseline.summary_text, "baseline.json"
    if isinstance(run, OptimalRun):
        from vsaopt.reports import optimal

        return optimal.write_optimal, optimal.summary_text, "results.json"
    if isinstance(run, FreeThrowRun):
        from vsaopt.reports import free_throw

        return free_throw.write_free, free_throw.summary_text, "results.json"
    if isinstance(run, RealizableRun):
        from vsaopt.reports import realizable

        return realizable.write_realizable, realizable.summary_text, "results.json"
    if isinstance(run, DeviceRun):
        from vsaopt.reports import device

        return device.write_device, device.summary_text, "device-limited-throw.json"
    raise TypeError(f"no report for {type(run).__name__}")


def document_name(run: Run) -> str:
    """The file name of the JSON document that ``write`` writes for ``run``."""
    return _kind(run)[2]


def written_document(run: Run, out: Path) -> dict:
    """The JSON document ``write`` wrote for ``run`` into out, read back from its file: the
    one document `vsaopt solve --json` prints (the written file's keys, histories_csv and
    figures included, timings stripped)."""
    import json

    return json.loads((Path(out) / document_name(run)).read_text())


def write(run: Run, out: Path, *, figures: bool = True, histories: bool = False) -> None:
    """Write a solved problem's files (tables, JSON, README, figures) into out; with
    ``histories`` also its time histories, histories_*.csv (vsaopt.reports.histories)."""
    _kind(run)[0](run, Path(out), figures=figures)
    if histories:
        from vsaopt.reports.common import write_atomically
        from vsaopt.reports.histories import write_histories

        write_atomically(Path(out), lambda tmp: write_histories(run, tmp))


def summary(run: Run) -> str:
    """The printable summary of a solved problem (what `vsaopt solve` prints)."""
    return _kind(run)[1](run)
