"""The antagonistic design (Section III.A) as a design object: eqs. (1)-(9), (20)-(22)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vsaopt.physics.actuators import antagonistic as ant
from vsaopt.physics.designs.base import ClosedForm, Drive, SegmentDrives, at
from vsaopt.physics.model import Model


class Antagonistic:
    """Two drives q1, q2 [m] pulling on a pair of nonlinear springs (Fig. 1)."""

    name = "antagonistic"
    drive_names = ("q1", "q2")
    total_keys = (
        "step_work_J",
        "spring_energy_change_J",
        "stored_energy_end_J",
        "energy_identity_residual_J",
    )
    #: history key of each drive's position
    position_keys = {"q1": "q1", "q2": "q2"}
    #: history key of each drive's force
    force_keys = {"q1": "F1", "q2": "F2"}
    #: history key of the preload when the design has one (the serial x)
    preload_key = None
    compression_keys = ("x1", "x2")
    has_drive_forms = False
    ocp_scales = (1e4, 1e2)
    #: drives whose works can cancel (one does what the other absorbs)
    opposed_drives = ("q1", "q2")

    def closed_form(self, th, al, k, j, model: Model) -> ClosedForm:
        """Drives from eqs. (8)-(9), forces (2)-(5), springs' energy U(x1) + U(x2)."""
        law, r = model.law, model.actuator.pulley_radius
        q1, q2 = ant.drive_positions(th, al, k, j, law, r)
        x1, x2 = ant.compressions(th, q1, q2, r)
        f1, f2 = law.force(x1), law.force(x2)
        torque = ant.joint_torque(th, q1, q2, law, r)
        e_spring = ant.spring_energy(th, q1, q2, law, r)

        def exact(x):
            return lambda lo, hi: law.energy(x[hi]) - law.energy(x[lo])

        return ClosedForm(
            drives={"q1": Drive(q1, f1, exact(x1)), "q2": Drive(q2, f2, exact(x2))},
            extras={},
            histories={
                "q1": q1,
                "q2": q2,
                "x1": x1,
                "x2": x2,
                "F1": f1,
                "F2": f2,
                "torque": torque,
                "spring_energy": e_spring,
            },
            spring_energy=e_spring,
            springs={"spring1": (x1, f1), "spring2": (x2, f2)},
        )

    def spring_tracks(self, history: dict, law, pulley_radius: float) -> dict:
        """{spring: (compression [m], force [N])} along an evaluation's histories."""
        h = history
        return {"spring1": (h["x1"], h["F1"]), "spring2": (h["x2"], h["F2"])}

    def torque_moves_drives(self, model: Model) -> bool:
        """A jump of the joint torque (at fixed k) moves q1, q2 (eq. (9))."""
        return True

    def ocp_drives(
        self, nlp: Any, sd: dict, si: int, th, al, k, kg, spec: Any, model: Model, out: Callable
    ) -> SegmentDrives:
        """Drives q1, q2 with forces F1, F2 (eqs. (6)-(9), (20), (21)) on one segment;
        compressions bounded by ``spec.compression_bounds`` and ``spec.spring_limits``
        when given."""
        law, r, jj = model.law, model.actuator.pulley_radius, sd["J"]
        npt = sd["pts"].size
        if spec.drives == "eliminated":
            q1, q2 = ant.drive_positions(th, al, k, jj, law, r)  # eqs. (8), (9)
        else:
            q1g, q2g = ant.drive_positions(sd["theta"], sd["theta_dd"], kg, jj, law, r)
            q1 = nlp.var(f"q1_{si}", npt, scale=1e-3, x0=q1g)
            q2 = nlp.var(f"q2_{si}", npt, scale=1e-3, x0=q2g)
            nlp.con(ant.link_residual(th, al, q1, q2, jj, law, r), scale=100.0)  # eq. (7)
            nlp.con(ant.torsional_stiffness(q1, q2, law, r) - k, scale=100.0)  # eq. (6)
        f1, f2 = ant.forces(th, q1, q2, law, r)
        x1, x2 = ant.compressions(th, q1, q2, r)
        if spec.compression_bounds is not None:
            lo, hi = spec.compression_bounds
            nlp.con(x1, scale=1e-3, lb=lo, ub=hi)
            nlp.con(x2, scale=1e-3, lb=lo, ub=hi)
        if spec.spring_limits is not None:  # realizability (vsaopt.studies.realizable)
            lo, hi = spec.spring_limits
            nlp.con(x1, scale=1e-3, lb=lo, ub=hi)
            nlp.con(x2, scale=1e-3, lb=lo, ub=hi)
        out("x1", x1)
        out("x2", x2)
        out("torque", ant.joint_torque(th, q1, q2, law, r))
        return SegmentDrives({"q1": (q1, f1), "q2": (q2, f2)})

    def ocp_exact_jump(self, name: str, left: dict, right: dict, model: Model):
        """The exact work U(x+) - U(x-) of drive ``name`` across a duplicated node [J]."""
        law, r = model.law, model.actuator.pulley_radius
        idx = {"q1": 0, "q2": 1}[name]

        def compression(sx, i):
            dr = sx["drives"]
            return ant.compressions(at(sx["th"], i), at(dr["q1"][0], i), at(dr["q2"][0], i), r)

        xl, xr = compression(left, -1)[idx], compression(right, 0)[idx]
        return law.energy(xr) - law.energy(xl)

    # the device OCP (vsaopt.ocp.device): drives, springs' compressions, potential ------
    #: each drive's kind: "linear" (a capstan of radius rho pulls it) or "rotary"
    device_drives = {"q1": "linear", "q2": "linear"}
    #: the spring element the device needs (vsaopt.physics.device_springs)
    device_springs = "conical-bank"

    def device_compressions(self, p: dict, theta, springs: Any, r: float) -> tuple:
        """x1 = r theta + q1, x2 = q2 - r theta [m], eqs. (2), (3)."""
        return ant.compressions(theta, p["q1"], p["q2"], r)

    def device_positions(self, theta, compression, springs: Any, r: float) -> dict:
        """Drive positions that give both springs the compression ``compression`` at
        the joint angle theta (the balanced rest of eq. (7))."""
        return {"q1": compression - r * theta, "q2": compression + r * theta}

    def ocp_spring_energy(self, sx: dict, i: int, model: Model):
        """U(x1) + U(x2) at point i (0 or -1) of a segment [J]."""
        law, r = model.law, model.actuator.pulley_radius
        dr = sx["drives"]
        return ant.spring_energy(at(sx["th"], i), at(dr["q1"][0], i), at(dr["q2"][0], i), law, r)
