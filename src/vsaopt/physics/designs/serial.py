"""The serial design (Section III.B) as a design object: eqs. (10)-(19), (23)-(25)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from vsaopt.physics.actuators import serial as ser
from vsaopt.physics.designs.base import ClosedForm, Drive, SegmentDrives, at
from vsaopt.physics.model import Model


class Serial:
    """A tuning drive x [m] preloading the springs and an output drive (Figs. 3, 4)."""

    name = "serial"
    drive_names = ("tune", "drive")
    total_keys = (
        "tuning_work_J",
        "step_work_J",
        "stored_energy_end_J",
        "spring_energy_change_J",
        "energy_identity_residual_J",
    )
    #: history key of each drive's position
    position_keys = {"tune": "x_tune", "drive": "theta_drive"}
    #: history key of each drive's force
    force_keys = {"tune": "F_tune", "drive": "torque"}
    #: history key of the preload when the design has one (the serial x)
    preload_key = "x_tune"
    compression_keys = ("x_tune",)
    has_drive_forms = True
    ocp_scales = (1e3, 1e1)
    opposed_drives = None

    def closed_form(self, th, al, k, j, model: Model) -> ClosedForm:
        """Preload eq. (19), force (13), torque (12); drive power T*theta_out_d (eq. (24)) or
        T*theta_in_d with the compliance reaction -T^2/2 d(1/k) on the tuning drive."""
        law, r = model.law, model.actuator.pulley_radius
        x = ser.preload(k, law, r)
        f_tune = ser.tuning_force(x, law)
        torque = ser.drive_torque(al, j)
        tune = Drive(
            x, f_tune, lambda lo, hi: ser.tuning_energy(x[hi], law) - ser.tuning_energy(x[lo], law)
        )
        extras = {}
        e_springs = ser.tuning_energy(x, law)
        if model.serial_drive == "output":
            th_drive = th
            drive = Drive(th, torque, None)
        else:
            th_drive = ser.input_angle(th, torque, k)
            drive = Drive(
                th_drive,
                torque,
                lambda lo, hi: ser.input_drive_jump_work(torque[lo], torque[hi], k[lo], k[hi]),
            )
            # changing the stiffness of deflected springs works against them too (see
            # ser.compliance_reaction); without it a step at fixed T would hand the drive
            # twice the deflection energy it releases
            c, g = 1.0 / k, ser.compliance_reaction(torque)
            extras["tune"] = Drive(c, g, lambda lo, hi: g[lo] * (c[hi] - c[lo]))
            e_springs = e_springs + ser.deflection_energy(torque, k)
        # each spring's compression is the preload plus/minus the deflection r*T/k (Fig. 4)
        defl = r * torque / k
        xd = np.concatenate([x + defl, x - defl])
        return ClosedForm(
            drives={"tune": tune, "drive": drive},
            extras=extras,
            histories={"x_tune": x, "F_tune": f_tune, "torque": torque, "theta_drive": th_drive},
            spring_energy=e_springs,
            springs={"springs": (x, 0.5 * f_tune), "springs_deflected": (xd, law.force(xd))},
        )

    def spring_tracks(self, history: dict, law, pulley_radius: float | None) -> dict:
        """{spring: (compression [m], force [N])}: each spring at the preload plus/minus
        the deflection r*T/k (Fig. 4), along an evaluation's histories."""
        if law is None or pulley_radius is None:
            raise ValueError("realizability of a serial evaluation needs its law and pulley radius")
        h = history
        defl = pulley_radius * h["torque"] / h["k_tors"]
        xa, xb = h["x_tune"] + defl, h["x_tune"] - defl
        return {"spring1": (xa, law.force(xa)), "spring2": (xb, law.force(xb))}

    def torque_moves_drives(self, model: Model) -> bool:
        """A torque jump moves the input drive only (theta_in = theta_out + T/k)."""
        return model.serial_drive == "input"

    def ocp_drives(
        self, nlp: Any, sd: dict, si: int, th, al, k, kg, spec: Any, model: Model, out: Callable
    ) -> SegmentDrives:
        """Tuning drive x (eqs. (13), (15), (19), (23)) and output drive (eqs. (10), (12),
        (24)) in the form ``model.serial_drive``, on one segment."""
        law, r, jj = model.law, model.actuator.pulley_radius, sd["J"]
        npt = sd["pts"].size
        elim = spec.drives == "eliminated"
        lo, hi = spec.compression_bounds or (0.0, law.max_compression)
        if elim:
            x = ser.preload(k, law, r)  # eq. (19)
            st = spec.stiffness
            implied = (
                lo <= ser.preload(st.k_min, law, r) and ser.preload(st.k_max, law, r) <= hi
            )  # eq. (19) is monotone in k
            if st.mode == "free" and not implied:
                nlp.con(x, scale=1e-3, lb=lo, ub=hi)
        else:
            x = nlp.var(f"x{si}", npt, scale=1e-3, lb=lo, ub=hi, x0=ser.preload(kg, law, r))
            nlp.con(ser.torsional_stiffness(x, law, r) - k, scale=100.0)  # eq. (15)
        torque = ser.drive_torque(al, jj)  # eq. (12)
        drives = {"tune": (x, ser.tuning_force(x, law))}  # eqs. (13), (23)
        extras = {}
        if model.serial_drive == "input" and elim:
            drives["drive"] = (ser.input_angle(th, torque, k), torque)
        elif model.serial_drive == "input":
            torque_guess = jj * sd["theta_dd"]
            th_in = nlp.var(
                f"theta_in{si}", npt, scale=1.0, x0=ser.input_angle(sd["theta"], torque_guess, kg)
            )
            nlp.con(k * (th_in - th) - torque, scale=100.0)  # eq. (10)
            drives["drive"] = (th_in, torque)
        else:
            drives["drive"] = (th, torque)  # eq. (24) with eq. (12)
        if model.serial_drive == "input":
            # changing the stiffness of the deflected springs works against them: the tuning
            # drive's share -T^2/2 d(1/k), which eq. (13) omits (as in closed_form):
            # without it the input form is not conservative
            extras["tune"] = (1.0 / k, ser.compliance_reaction(torque))
        if spec.spring_limits is not None:  # realizability: both springs deflected (Fig. 4)
            lo_s, hi_s = spec.spring_limits
            defl = r * torque / k
            nlp.con(x + defl, scale=1e-3, lb=lo_s, ub=hi_s)
            nlp.con(x - defl, scale=1e-3, lb=lo_s, ub=hi_s)
        out("x_tune", x)
        out("torque", torque)
        return SegmentDrives(drives, extras)

    def ocp_exact_jump(self, name: str, left: dict, right: dict, model: Model):
        """The exact work of drive ``name`` across a duplicated node [J]."""
        law = model.law
        if name == "tune":
            xl, xr = at(left["drives"]["tune"][0], -1), at(right["drives"]["tune"][0], 0)
            return ser.tuning_energy(xr, law) - ser.tuning_energy(xl, law)
        if model.serial_drive == "output":
            return 0.0 * at(left["th"], -1)
        t_lo, t_hi = at(left["drives"]["drive"][1], -1), at(right["drives"]["drive"][1], 0)
        return ser.input_drive_jump_work(t_lo, t_hi, at(left["k"], -1), at(right["k"], 0))

    # the device OCP (vsaopt.ocp.device) ----------------------------------------------
    #: the tuning drive x is linear (a capstan), the output drive theta_in rotary
    device_drives = {"tune": "linear", "drive": "rotary"}
    device_springs = "conical-bank"

    def device_compressions(self, p: dict, theta, springs: Any, r: float) -> tuple:
        """Both springs at the preload x plus/minus the deflection r (theta_in - theta)
        (Fig. 4): for a quadratic law the torque is exactly 2 r^2 F'(x) (theta_in -
        theta), eq. (15) without linearisation."""
        d = r * (p["drive"] - theta)
        return p["tune"] + d, p["tune"] - d

    def device_positions(self, theta, compression, springs: Any, r: float) -> dict:
        """Preload ``compression``, no deflection."""
        return {"tune": compression, "drive": theta}

    def ocp_spring_energy(self, sx: dict, i: int, model: Model):
        """2 U(x) (+ T^2/(2k) in the input form) at point i (0 or -1) of a segment [J]."""
        law, k = model.law, at(sx["k"], i)
        dr = sx["drives"]
        e = ser.tuning_energy(at(dr["tune"][0], i), law)
        if model.serial_drive == "input":
            e = e + ser.deflection_energy(at(dr["drive"][1], i), k)
        return e
