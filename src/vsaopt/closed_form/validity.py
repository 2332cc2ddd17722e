"""The published optima on the paper's springs (issue 13, items 2 and 7).

The optimal-stiffness and free-throw results are computed with the paper's spring law and
limits (eq. 17, Table II). They stay published as results on "the paper's springs", with
their realizability (vsaopt.closed_form.realizability) beside every energy: each independently
re-evaluated optimum, and the Table I baseline it is compared with, is checked along the
whole motion against the Table II conical spring (vsaopt.physics.spring_design.table_ii_design;
its strength is assumed, see TABLE_II_MATERIAL), with the model's law and pulley radius
(the forces the motion needs). Nothing here changes an energy; it only adds fields.
"""

from __future__ import annotations

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation
from vsaopt.closed_form.realizability import TOL_F, TOL_TAU, TOL_X, Realizability, realizability
from vsaopt.physics.designs import has_springs
from vsaopt.physics.model import Model
from vsaopt.physics.spring_design import HelicalSpring, table_ii_design

#: How every table and text names the springs these results are computed on.
PAPER_SPRINGS = "the paper's springs (Table II)"

#: The realizability fields published beside an energy (vsaopt.closed_form.realizability.to_dict
# keys).
PUBLISHED_KEYS = (
    "spring_range_violated",
    "realizable",
    "fraction_of_time_violated",
    "min_spring_force_N",
    "max_compression_mm",
    "max_compression_allowed_mm",
    "max_shear_stress_MPa",
    "allowable_shear_stress_MPa",
    "drive_exchange_J",
    "drive_exchange_fraction_of_positive_work",
)


def paper_spring() -> HelicalSpring:
    """The Table II conical spring (squared-and-ground ends, 22.5 mm travel to solid)."""
    return table_ii_design()


def on_paper_springs(evaluation: Evaluation, model: Model) -> Realizability | None:
    """Realizability of a closed-form evaluation on the paper's springs, with the model's
    law (eq. 17) and pulley radius (Section VI); None for a design without them (rigid,
    sea)."""
    if not has_springs(evaluation.design):
        return None
    return realizability(
        evaluation,
        paper_spring(),
        law=model.law,
        pulley_radius=model.actuator.pulley_radius,
    )


def condition_fractions(rz: Realizability) -> dict:
    """Fraction of the nodes at which some spring violates each condition on its own:
    compression outside [0, max], force < 0, stress > allowable (the tolerances of
    vsaopt.closed_form.realizability)."""
    n = rz.t.size
    bad = {k: np.zeros(n, dtype=bool) for k in ("compression", "force", "stress")}
    for name, x in rz.compression.items():
        bad["compression"] |= (x < -TOL_X) | (x > rz.max_compression_allowed + TOL_X)
        bad["force"] |= rz.force[name] < -TOL_F
        bad["stress"] |= rz.stress[name] > rz.allowable_shear_stress + TOL_TAU
    return {f"fraction_of_time_{k}_violated": float(np.mean(v)) for k, v in bad.items()}


def full_fields(rz: Realizability) -> dict:
    """Realizability.to_dict() with the per-condition fractions (condition_fractions)."""
    return rz.to_dict() | condition_fractions(rz)


def published_fields(rz: Realizability | None, prefix: str = "") -> dict:
    """The PUBLISHED_KEYS of ``rz`` (None where not computed, or no drive exchange, as
    for the serial design), each key prefixed with ``prefix``."""
    d = rz.to_dict() if rz is not None else {}
    return {f"{prefix}{k}": d.get(k) for k in PUBLISHED_KEYS}


def realizable_or_none(rz: Realizability | None) -> bool | None:
    """rz.realizable, None where not computed."""
    return None if rz is None else rz.realizable


def saving_verdict(optimum_realizable: bool | None, reference_realizable: bool | None) -> str:
    """What a saving (reference -> optimum) means on the paper's springs, from the two
    flags: 'achievable', 'needs an impossible device' (the optimum cannot be carried),
    'reference impossible' (the optimum can, the reference it is compared with cannot) or
    'not checked' (a flag missing)."""
    if optimum_realizable is None or reference_realizable is None:
        return "not checked"
    if not optimum_realizable:
        return "needs an impossible device"
    return "achievable" if reference_realizable else "reference impossible"


def realizability_detail(**named: Realizability | None) -> dict:
    """{name: full to_dict()} of each realizability given (None left out) and the springs'
    label, for the JSON (the spring's geometry: ``paper_spring().to_dict()``)."""
    out: dict = {"springs": PAPER_SPRINGS}
    out |= {k: full_fields(v) for k, v in named.items() if v is not None}
    return out
