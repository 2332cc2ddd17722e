"""The physics and OCP objects of a problem's Settings, built in one place.

Settings (vsaopt.config.settings) hold values; this module turns them into what the solvers take:
the Model (body, actuator, spring law, conventions), the BaselineSpec (the throw, the
calibration, the grid), the calibrated settings, the free StiffnessSpec, the
ActuatorLosses and the model variants of the serial drive forms. Ipopt's options are
``settings.ocp.ipopt_options()``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from vsaopt.config.settings import Settings
from vsaopt.core.errors import InputError
from vsaopt.physics.designs import get_design
from vsaopt.tasks.throw import CALIBRATE


def model(settings: Settings):
    """The evaluation Model: body, actuator, spring law (eq. 17 or the consistent law)."""
    from vsaopt.physics.model import Model
    from vsaopt.physics.spring import paper_law

    if settings.model.law == "paper":
        law = paper_law(settings.spring)
    else:
        from vsaopt.physics.conical_spring import consistent_law_from_model

        law = consistent_law_from_model(params=settings.spring)
    return Model(
        body=settings.body,
        actuator=settings.actuator,
        law=law,
        tuning_work_convention=settings.model.tuning_work_convention,
        serial_drive=settings.model.serial_drive,
        sea=settings.sea,
    )


def calibration_design(settings: Settings) -> str | None:
    """The design calibrated against Table III, or None when the speed is given."""
    if settings.task != "throw" or settings.throw.release_speed is not CALIBRATE:
        return None
    return settings.calibration.design  # "none" is refused with "calibrate" (Settings)


def baseline_spec(settings: Settings):
    """The BaselineSpec of a problem; an uncalibrated throw stays CALIBRATE until run."""
    from vsaopt.core.params import TABLE_III_ENERGY
    from vsaopt.specs.baseline import BaselineSpec

    cal = settings.calibration
    csv = settings.trajectory.csv
    return BaselineSpec(
        model=model(settings),
        designs=settings.designs,
        throw=settings.throw,
        calibrate=calibration_design(settings),
        calibration_quantity=cal.quantity,
        calibration_target_J=cal.target_energy_J or TABLE_III_ENERGY.get(cal.design, 0.0),
        trajectory_csv=Path(csv) if csv else None,
        csv_half_window=settings.trajectory.half_window,
        grid_points=settings.evaluation.grid_points,
        readings=settings.evaluation.readings,
    )


def actuator_losses(settings: Settings):
    """ActuatorLosses of the [losses] section, or None when every loss is zero.

    Linear drives (antagonistic q1, q2; serial preload ``tune``) take the ``*_linear``
    values, the serial output drive ``drive`` the ``*_rotary`` ones.
    """
    from vsaopt.ocp import ActuatorLosses, MotorLosses

    ls = settings.losses

    def motor(kind: str) -> MotorLosses:
        return MotorLosses(
            viscous=getattr(ls, f"viscous_{kind}"),
            coulomb=getattr(ls, f"coulomb_{kind}"),
            coulomb_eps=getattr(ls, f"coulomb_eps_{kind}"),
            copper=getattr(ls, f"copper_{kind}"),
            regen_efficiency=ls.regen_efficiency,
            inertia=getattr(ls, f"inertia_{kind}"),
        )

    losses = ActuatorLosses(default=motor("linear"), per_drive=(("drive", motor("rotary")),))
    return None if losses.is_zero else losses


def stiffness_spec(settings: Settings, profile=None):
    """The free stiffness of an OCP problem; with ``stiffness.start = "baseline"`` its
    k(t_start) is the baseline profile's first value (``profile``, Table I)."""
    from vsaopt.ocp import StiffnessSpec

    st = settings.stiffness
    k_start = None
    if st.start == "baseline" and profile is not None:
        k0 = float(profile.value(np.array([profile.times[0]]), "right")[0])
        tol = 1e-9 * st.k_max  # a profile's value may miss a bound by rounding
        if not st.k_min - tol <= k0 <= st.k_max + tol:
            raise InputError(
                f'stiffness.start = "baseline": the baseline starts at {k0:g} Nm/rad, outside '
                f"stiffness.k_min .. k_max = {st.k_min:g} .. {st.k_max:g}; widen the "
                'bounds or set stiffness.start = "free"'
            )
        k_start = min(max(k0, st.k_min), st.k_max)  # rounding only
    return StiffnessSpec(
        mode="free", k_min=st.k_min, k_max=st.k_max, rate_max=st.rate_max, k_start=k_start
    )


def model_variants(base_model, design: str, settings: Settings) -> list:
    """The design's model variants: one per serial drive form asked for (serial only)."""
    if not get_design(design).has_drive_forms:
        return [base_model]
    return [dataclasses.replace(base_model, serial_drive=f) for f in settings.ocp.serial_drives]


def sizing_settings(settings: Settings):
    """The spring search's SizingSettings of a problem's [sizing] (vsaopt.studies.sizing)."""
    from vsaopt.physics.spring_design import MATERIALS
    from vsaopt.specs.sizing import SizingSettings

    sz = settings.sizing
    counts = SizingSettings().parallel_counts
    return SizingSettings(
        material=MATERIALS[sz.material],
        buckling=sz.buckling,
        max_fit_error=sz.max_fit_error,
        parallel_counts=tuple(c for c in counts if c <= sz.max_springs_in_parallel),
    )
