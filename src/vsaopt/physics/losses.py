"""Actuator losses (the paper's future work, Section VIII), all zero by default.

Each drive (antagonistic q1, q2; serial ``tune`` and ``drive``) may carry a motor with

* viscous damping ``viscous`` b: force b*v [N s/m for linear drives, Nm s/rad for the
  serial output/input drive];
* Coulomb friction ``coulomb`` f_c, smoothed as f_c * v / sqrt(v^2 + eps^2) with
  ``coulomb_eps`` [m/s or rad/s] (no sign() in the NLP);
* copper loss ``copper`` c = R / (k_t * G)^2 referred to the drive coordinate
  [W/N^2 or W/(Nm)^2]: P_cu = c * f_motor^2;
* ``regen_efficiency`` eta in [0, 1]: the share of negative electrical power recovered;
* ``gear_efficiency`` eta_g in (0, 1]: a gearhead between motor and drive (vsaopt.physics.motors).
  The motor's shaft delivers P_m / eta_g where the drive's power P_m is positive and
  receives eta_g P_m where it is negative; in the NLP with a smoothed positive part,
  P_shaft = eta_g P_m + (1/eta_g - eta_g) pos(P_m), pos(P) = (P + sqrt(P^2 + e^2)) / 2,
  e = ``GEAR_POWER_EPS`` (1 W: over the 0.3 s throw at most 0.3 mJ per drive). The
  gearhead's loss is paid by the motor, so it enters the electrical power only, like the
  copper loss; ``copper`` is then the coefficient of the motor's torque referred through
  the gearhead (vsaopt.physics.motors).

The motor force is f_m = F_spring + b v + f_c * smooth_sign(v); its mechanical power
P_m = f_m v, its electrical power P_e = P_shaft + c f_m^2 (P_shaft = P_m without a
gearhead). The ``electrical`` objective is
integral of [max(P_e, 0) - eta * max(-P_e, 0)] dt, in the NLP (1 - eta) s + eta P_e with
a slack s >= P_e, s >= 0.

``inertia`` m is the motor's reflected inertia on the drive coordinate [kg for linear
drives, kg m^2 for the serial output/input drive]: the motor force gains m a, its power
m a v. The drive positions are algebraic functions of the stiffness and the motion, so a
drive's velocity jumps wherever the motion's torque has a kink (the throw's phase events)
or dk/dt jumps; a motor with inertia then needs an impulse, whose work is the change of
its kinetic energy 1/2 m (v+^2 - v-^2) (the limit of an ever stronger motor; counted with
its own sign under ``positive``/``absolute``, and free of copper loss). An impulse that
reverses the velocity first brakes the motor (work -1/2 m v-^2, not recoverable) and then
drives it (+1/2 m v+^2): impulse_works splits every impulse into the parts at positive and
at negative velocity, each of one sign, so the positive part is right in every case. The
motors are at rest at both ends of the motion (on the reconstructed throw the antagonistic
drives still move at its end, where the jerk is not zero: their stop impulse is lost work,
which counts under ``absolute`` and is partly recovered under ``electrical``). A *position*
jump (a stiffness step, a torque jump at the release) would need infinite energy: with
inertia, fixed profiles must be continuous (vsaopt.physics.stiffness.ramped) and the torque is
continuous at duplicated nodes (refused for data, constrained for a free motion).

Under the ``electrical`` objective a motor with inertia and copper loss may not jump its
velocity at all: an impulse m dv in a time tau costs c (m dv / tau)^2 tau of copper loss,
unbounded as tau goes to 0, so the OCP keeps its velocity continuous at every node and
zero at both ends (vsaopt.ocp.works.velocity_continuity) where it is not data.

The impulsive limit is that of an ever stronger motor. A motor of finite bandwidth spreads
each velocity change over a time tau, during which part of the braking energy flows into
the spring instead of being lost; an independent review smoothed kinked references with a
critically damped filter and found the positive work approaching this limit from below,
like O(tau) with a spring force: the limit is an upper bound on the positive work.

No default motor data are shipped: the paper gives none, and every value here is a
user's choice (defaults reproduce the paper: no losses).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Default Coulomb smoothing speeds: linear drives [m/s], the serial output drive [rad/s].
COULOMB_EPS_LINEAR = 1e-3
COULOMB_EPS_ROTARY = 1e-2
#: Smoothing power of the gearhead's positive part [W] (module docstring).
GEAR_POWER_EPS = 1.0


@dataclass(frozen=True)
class MotorLosses:
    """Loss parameters of one drive (units in the module docstring)."""

    viscous: float = 0.0
    coulomb: float = 0.0
    coulomb_eps: float = COULOMB_EPS_LINEAR
    copper: float = 0.0
    regen_efficiency: float = 0.0
    inertia: float = 0.0
    gear_efficiency: float = 1.0

    def __post_init__(self) -> None:
        for name in ("viscous", "coulomb", "copper", "inertia"):
            if getattr(self, name) < 0:
                raise ValueError(f"losses.{name} must be >= 0")
        if not self.coulomb_eps > 0:
            raise ValueError("losses.coulomb_eps must be > 0")
        if not 0.0 <= self.regen_efficiency <= 1.0:
            raise ValueError("losses.regen_efficiency must lie in [0, 1]")
        if not 0.0 < self.gear_efficiency <= 1.0:
            raise ValueError("losses.gear_efficiency must lie in (0, 1]")

    @property
    def is_zero(self) -> bool:
        return (
            self.viscous == 0
            and self.coulomb == 0
            and self.copper == 0
            and self.inertia == 0
            and self.gear_efficiency == 1.0
        )


@dataclass(frozen=True)
class ActuatorLosses:
    """Losses per drive name; drives not listed use ``default``."""

    default: MotorLosses = field(default_factory=MotorLosses)
    per_drive: tuple[tuple[str, MotorLosses], ...] = ()

    def for_drive(self, name: str) -> MotorLosses:
        return dict(self.per_drive).get(name, self.default)

    @property
    def motors(self) -> tuple[MotorLosses, ...]:
        return (self.default, *(m for _name, m in self.per_drive))

    @property
    def is_zero(self) -> bool:
        return all(m.is_zero for m in self.motors)

    @property
    def has_inertia(self) -> bool:
        return any(m.inertia > 0 for m in self.motors)


def motor_force(spring_force, v, m: MotorLosses):
    """f_m = F + b v + f_c v / sqrt(v^2 + eps^2) [N or Nm] (SX or numpy)."""
    out = spring_force + m.viscous * v
    if m.coulomb:
        out = out + m.coulomb * v / (v * v + m.coulomb_eps**2) ** 0.5
    return out


def loss_power(v, m: MotorLosses):
    """Mechanical loss power b v^2 + f_c v smooth_sign(v) >= 0 [W]."""
    out = m.viscous * v * v
    if m.coulomb:
        out = out + m.coulomb * v * v / (v * v + m.coulomb_eps**2) ** 0.5
    return out


def _casadi_of(x):
    """CasADi's module when ``x`` is a CasADi matrix (SX, MX, DM), else None: CasADi is
    loaded only where CasADi values arrive (settings and the closed form run without it)."""
    if type(x).__module__.partition(".")[0] != "casadi":
        return None
    import casadi

    return casadi


def shaft_power(p, m: MotorLosses):
    """The motor shaft's power for a drive power p through the gearhead [W]: p / eta_g
    where p > 0, eta_g p where p < 0 (smoothed positive part, module docstring); p itself
    without a gearhead."""
    eta = m.gear_efficiency
    if eta == 1.0:
        return p
    if (ca := _casadi_of(p)) is not None:
        pos = 0.5 * (p + ca.sqrt(p * p + GEAR_POWER_EPS**2))
    else:
        pos = 0.5 * (p + np.sqrt(p * p + GEAR_POWER_EPS**2))
    return eta * p + (1.0 / eta - eta) * pos


def shaft_work(w, m: MotorLosses):
    """The motor shaft's work for drive works w of one sign each (intervals, impulses):
    w / eta_g where w > 0, eta_g w where w < 0 [J] (exact, no smoothing)."""
    eta = m.gear_efficiency
    if eta == 1.0:
        return w
    if (ca := _casadi_of(w)) is not None:
        return eta * w + (1.0 / eta - eta) * ca.fmax(w, 0)
    return eta * w + (1.0 / eta - eta) * np.maximum(w, 0.0)


def electrical_power(spring_force, v, m: MotorLosses):
    """P_e = P_shaft(f_m v) + copper * f_m^2 [W]."""
    fm = motor_force(spring_force, v, m)
    return shaft_power(fm * v, m) + m.copper * fm * fm


def _pos(x):
    """max(x, 0) for numpy and CasADi."""
    if (ca := _casadi_of(x)) is not None:
        return ca.fmax(x, 0)
    return np.maximum(x, 0.0)


def impulse_works(v_before, v_after, inertia: float):
    """Work of instantaneous velocity changes v_before -> v_after of a motor of inertia m:
    the parts done at positive and at negative velocity, stacked [J]. Each part has one
    sign along the monotone change, so max(part, 0) summed is the positive work; their sum
    is 1/2 m (v_after^2 - v_before^2). (max(v, 0)^2 is C1: fine for Ipopt.)"""
    half = 0.5 * inertia
    at_pos = half * (_pos(v_after) ** 2 - _pos(v_before) ** 2)
    at_neg = half * (_pos(-v_after) ** 2 - _pos(-v_before) ** 2)
    if (ca := _casadi_of(at_pos)) is not None:
        return ca.vertcat(at_pos, at_neg)
    return np.concatenate([np.atleast_1d(at_pos), np.atleast_1d(at_neg)])
