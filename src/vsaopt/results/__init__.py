"""What a solved problem hands to vsaopt.reports: result objects, no file and no prose.

Every result object has ``.cases``: one Case (vsaopt.results.cases) per design x objective
x drive form solved, with its status, energy and histories under the same column names in
every problem kind, and ``to_pandas()`` (the optional pandas extra).

``vsaopt.run.runner`` builds them (the solve step), ``vsaopt.reports`` writes them. Each holds
``document``, the JSON document of ``vsaopt solve --json`` (today's keys, timings
included; the written files leave the timings out).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

from vsaopt.results.cases import Case, cases_to_pandas, from_closed_form, from_ocp
from vsaopt.results.columns import public

if TYPE_CHECKING:
    from vsaopt.physics.stiffness import StiffnessProfile
    from vsaopt.studies.baseline import BaselineResult
    from vsaopt.studies.free_throw import FreeThrowResult
    from vsaopt.studies.optimal import OptimalResult
    from vsaopt.studies.realizable import RealizableResult


class _Cases:
    """``to_pandas`` of every result object (its ``cases`` in one long table)."""

    def to_pandas(self):
        """Every case's histories in one DataFrame with design, objective and drive columns
        (``pip install 'vsaopt[pandas]'``)."""
        return cases_to_pandas(self.cases)


def _drive_names(design: str) -> tuple[str, ...]:
    from vsaopt.physics.designs import get_design

    return get_design(design).drive_names


def _form(design: str, drive: str | None) -> str | None:
    from vsaopt.physics.designs import get_design

    return drive if get_design(design).has_drive_forms else None


def _ocp_cases(results, attr: str, energy: str) -> tuple[Case, ...]:
    return tuple(
        Case(
            r.design,
            r.objective,
            _form(r.design, getattr(r, "serial_drive", None)),
            r.status,
            float(getattr(r, energy)),
            from_ocp(getattr(r, attr).histories, _drive_names(r.design)),
        )
        for r in results
    )


@dataclass(frozen=True)
class BaselineRun(_Cases):
    """A solved baseline problem: the closed form of both designs (Table III) and its JSON
    document (conventions, sensitivity and the OCP confirmation already in it)."""

    problem: str
    result: BaselineResult
    #: the rows of vsaopt.studies.baseline.convention_table / sensitivity_table
    conventions: tuple[dict, ...] = ()
    sensitivity: tuple[dict, ...] = ()
    #: design -> the baseline OCP's confirmation (ocp_energy_J, ocp_status, ...)
    ocp_checks: dict = field(default_factory=dict)
    #: the figures being rendered ahead of the write (vsaopt.core.parallel.SharedMap), or None
    figures: object = field(default=None, compare=False, repr=False)

    @cached_property
    def document(self) -> dict:
        """The JSON document, from the fields (vsaopt.results.documents): the throw's
        baseline document with each design's OCP confirmation."""
        from vsaopt.results.documents import baseline_document

        doc = baseline_document(
            self.result,
            self.problem,
            conventions=list(self.conventions),
            sensitivity=list(self.sensitivity),
        )
        for design, extra in self.ocp_checks.items():
            doc["designs"][design] |= extra
        return doc

    def to_dict(self) -> dict:
        """The JSON document of ``vsaopt solve --json``."""
        return self.document

    @property
    def histories(self) -> dict[str, dict]:
        """design -> column -> array over time (vsaopt.closed_form.evaluate.Evaluation.table)."""
        model = self.result.spec.model
        return {d: public(ev.table(model)) for d, ev in self.result.evaluations.items()}

    @property
    def cases(self) -> tuple[Case, ...]:
        """One closed-form case per design (objective "net": the paper's signed work)."""
        from vsaopt.physics.designs import get_design

        model = self.result.spec.model
        out = []
        for design, ev in self.result.evaluations.items():
            d = get_design(design)
            forces = {n: ev.history[d.force_keys[n]] for n in d.drive_names}
            out.append(
                Case(
                    design,
                    "net",
                    _form(design, model.serial_drive),
                    "closed-form",
                    float(ev.totals["energy_J"]),
                    from_closed_form(ev.table(model), d.drive_names, forces),
                )
            )
        return tuple(out)


@dataclass(frozen=True)
class OptimalRun(_Cases):
    """Optimal stiffness per design x drive form x objective, trajectory imposed.

    ``profile``: the (ramped) Table I profile the optima start from; ``max_compression``
    [m]: the spring's valid range; ``baseline_ocp`` / ``convergence``: the study rows
    (None when the studies were not run); ``warm``: "design/drive/objective" ->
    runner.WarmVector of each optimum.
    """

    problem: str
    results: tuple[OptimalResult, ...]
    profile: StiffnessProfile
    meta: dict
    max_compression: float
    baseline_ocp: tuple[dict, ...] | None = None
    convergence: tuple[dict, ...] | None = None
    warm: dict = field(default_factory=dict, repr=False)

    @cached_property
    def document(self) -> dict:
        """The JSON document, from the fields: the meta, one row per optimum and the study
        rows (where run)."""
        doc = dict(self.meta) | {"results": [r.row() for r in self.results]}
        if self.baseline_ocp is not None:
            doc["baseline_ocp"] = list(self.baseline_ocp)
        if self.convergence is not None:
            doc["convergence"] = list(self.convergence)
        return doc

    def to_dict(self) -> dict:
        """The JSON document of ``vsaopt solve --json``."""
        return self.document

    @property
    def histories(self) -> dict[str, dict]:
        """ "design/drive/objective" (drive "-" where the design has no drive forms) ->
        column -> array over the optimum's collocation points (OcpResult.histories)."""
        return {
            _key(r.design, r.serial_drive, r.objective): public(r.optimal.histories)
            for r in self.results
        }

    @property
    def cases(self) -> tuple[Case, ...]:
        """One case per design x drive form x objective: the optimum."""
        return _ocp_cases(self.results, "optimal", "optimal_energy_J")


@dataclass(frozen=True)
class FreeThrowRun(_Cases):
    """Motion and stiffness optimised together, one result per design x objective, and the
    mesh study's rows (None when not run)."""

    problem: str
    results: tuple[FreeThrowResult, ...]
    meta: dict
    mesh: tuple[dict, ...] | None = None

    @cached_property
    def document(self) -> dict:
        """The JSON document, from the fields: the meta, one row per result, the mesh study."""
        doc = dict(self.meta) | {"results": [r.row() for r in self.results]}
        return doc | ({"mesh": list(self.mesh)} if self.mesh else {})

    def to_dict(self) -> dict:
        """The JSON document of ``vsaopt solve --json``."""
        return self.document

    @property
    def histories(self) -> dict[str, dict]:
        """ "design/objective" -> column -> array over the free throw's collocation points."""
        return {f"{r.design}/{r.objective}": public(r.free.histories) for r in self.results}

    @property
    def cases(self) -> tuple[Case, ...]:
        """One case per design x objective: the free throw's optimum."""
        return _ocp_cases(self.results, "free", "free_energy_J")


@dataclass(frozen=True)
class RealizableRun(_Cases):
    """Both designs on springs that can carry the throw (vsaopt.studies.realizable): per design
    its SizedDesign (or its DesignSizing when the search found none), per design x
    objective a RealizableResult, the stiffness profile, and the JSON document."""

    problem: str
    sized: dict
    results: tuple[RealizableResult, ...]
    profile: StiffnessProfile
    trajectory: object
    #: the run's scalars (release speed, mesh, bounds, ...), in the document's order
    meta: dict
    #: the [sizing] settings (plain data) and the one-spring searches' outcomes
    sizing_settings: dict
    single: dict
    objectives: tuple[str, ...]
    motors_doc: dict | None = None
    motors: tuple | None = None  # vsaopt.studies.motor_study.MotorAttempt per design x count

    @cached_property
    def document(self) -> dict:
        """The JSON document, from the fields: the meta, the sizing, one row per optimum,
        the designs not sized, the comparison re-judged, the limitations, the motors."""
        from vsaopt.studies.realizable import SizedDesign, comparison, limitations, result_row

        first = {}
        for r in self.results:
            first.setdefault(r.design, r)
        doc = dict(self.meta) | {
            "sizing": {
                "settings": self.sizing_settings,
                "designs": {
                    d: (v.sizing if isinstance(v, SizedDesign) else v).to_dict()
                    for d, v in self.sized.items()
                },
                "single_spring": self.single,
            },
            "results": [result_row(self.sized[r.design], r) for r in self.results],
            "unsized": [
                {"design": d} | v.to_dict()
                for d, v in self.sized.items()
                if not isinstance(v, SizedDesign)
            ],
            "comparison": comparison(list(self.results), self.objectives),
            "limitations": {
                d: limitations(self.sized[d], r.baseline_eval) for d, r in first.items()
            },
        }
        if self.motors_doc is not None:
            doc["motors"] = self.motors_doc
        return doc

    def to_dict(self) -> dict:
        """The JSON document of ``vsaopt solve --json``."""
        return self.document

    @property
    def histories(self) -> dict[str, dict]:
        """ "design/drive/objective" -> column -> array over the optimum's collocation
        points."""
        return {
            _key(r.design, r.serial_drive, r.objective): public(r.optimal.histories)
            for r in self.results
        }

    @property
    def cases(self) -> tuple[Case, ...]:
        """One case per design x objective: the optimum on the sized springs."""
        return _ocp_cases(self.results, "optimal", "optimal_energy_J")


def _key(design: str, drive: str | None, objective: str) -> str:
    from vsaopt.physics.designs import get_design

    form = drive if get_design(design).has_drive_forms else "-"
    return f"{design}/{form}/{objective}"


@dataclass(frozen=True)
class DeviceRun(_Cases):
    """The device-limited throw (vsaopt.studies.device_throw): per design x objective x
    target its row and fine histories, the frontier, the findings and the settings."""

    problem: str
    rows: tuple[dict, ...]
    fine: tuple[dict | None, ...]
    meta: dict
    frontier: dict
    findings: tuple[dict, ...]

    @cached_property
    def document(self) -> dict:
        """The JSON document: the meta (budget, motor, settings), one row per case, the
        speed-energy frontier per design, the findings."""
        return dict(self.meta) | {
            "results": [dict(r) for r in self.rows],
            "frontier": self.frontier,
            "findings": list(self.findings),
        }

    def to_dict(self) -> dict:
        """The JSON document of ``vsaopt solve --json``."""
        return self.document

    @property
    def histories(self) -> dict[str, dict]:
        """ "design/objective[/target]" -> column -> array on the re-evaluation grid."""
        return {  # already under the public names (vsaopt.results.columns)
            device_key(r): h for r, h in zip(self.rows, self.fine, strict=True) if h is not None
        }

    @property
    def cases(self) -> tuple[Case, ...]:
        """One case per row with its re-evaluated histories (energy: electrical)."""
        out = []
        for r, h in zip(self.rows, self.fine, strict=True):
            if h is None:
                continue
            out.append(
                Case(
                    r["design"],
                    device_key(r).split("/", 1)[1],
                    None,
                    r["status"],
                    r["electrical_energy_J"],
                    h,
                )
            )
        return tuple(out)


def device_key(row: dict) -> str:
    """design/objective, with the target speed for min_energy (e.g. rigid/min_energy@12.7)."""
    t = row["target_release_speed_rad_per_s"]
    return f"{row['design']}/{row['objective']}" + ("" if t is None else f"@{t:.4g}")


Run = BaselineRun | OptimalRun | FreeThrowRun | RealizableRun | DeviceRun
