"""The paper's two designs as faces of the composed problem, at a constant joint stiffness k.

Both carry a pair of the paper's nonlinear springs F(x) = a x^2 + b x (eq. (17) integrated,
vsaopt.physics.spring.paper_law; its regression's range: 0 <= x <= 22.5 mm, Table II) on a
pulley of radius r = 0.05 m (Section VI), and must give the joint the task's torque tau
(vsaopt.compose.task; the paper's T = J theta_dd of eq. (12) when the body has only inertia).

* ``antagonistic`` (Section III.A, Fig. 1): drives q1, q2 [m] with x1 = r theta + q1,
  x2 = q2 - r theta (eqs. (2), (3)). For a quadratic law the joint stiffness is
  k = 2 r^2 (a (q1 + q2) + b) (eq. (6)), so q1 + q2 = S(k) (eq. (8)), and the torque balance
  tau = r (F2 - F1) (eq. (7)) gives q2 = S/2 + r theta + r tau / k (eq. (9) with the task's
  torque): x1 = S/2 - r tau/k, x2 = S/2 + r tau/k. Powers F1 q1_d and F2 q2_d (eqs. (20), (21)).
* ``serial`` (Section III.B, Figs. 3, 4): a tuning drive sets both springs' preload x; the
  output drive turns the input pulley theta_in = theta + tau / k (eq. (10)), each spring at
  x +- r (theta_in - theta). For a quadratic law the torque r (F(x + d) - F(x - d)) =
  2 r^2 F'(x) (theta_in - theta) is exact, so the joint stiffness is k = 2 r^2 F'(x) with the
  tangent F'(x) = 2 a x + b, and the preload x = (k / (2 r^2) - b) / (2 a). The paper's
  eqs. (15)-(19) take the secant k(x) = F(x) / x = k_rate x + k_offset instead (x =
  (k / (2 r^2) - k_offset) / k_rate, a preload with another stiffness than k for its own law:
  the paper is inconsistent here; its reading stays with the paper's problems, this face is the
  springs' mechanics). The energy 2 U(x) + tau^2 / (2 k) is exact too. At a constant k the
  tuning drive does not move
  (its work is zero). The drive's power is tau theta_in_d, the motor side's: the paper's
  eq. (24) takes tau theta_out_d instead (its reading lives with the paper's problems,
  vsaopt.studies.baseline); the two differ by d/dt of tau^2 / (2k), zero over a cycle or a
  rest-to-rest move.

With a stiffness that changes in time (a free profile, vsaopt.compose.profile) the drives' rates
carry the terms of dk/dt (``_compliance``), and the serial tuning drive pulls against both springs,
F(x + d) + F(x - d); the drives' powers then sum to the springs' energy rate plus the link's.

A face of this module gives its drives (``drives``) and its springs' compressions
(``compressions``), not the single drive of vsaopt.compose.designs: its drives are linear
(q1, q2, x [m], forces [N]) and rotary (theta_in [rad], tau [Nm]). With a motor each drive has
its own motor + gearhead train (vsaopt.compose.quantities); a linear drive turns the gearhead's
output through a capstan of radius rho (output angle q / rho, output torque F rho).
Each spring must push and stay within its range: x_push <= x <= x_max with x_push the
largest root of F (the paper's law pulls below 17.9 mm).
"""

from __future__ import annotations

from dataclasses import dataclass

from vsaopt.compose.designs import DriveMotion, register
from vsaopt.core.params import ActuatorParams
from vsaopt.physics.actuators import antagonistic as ant
from vsaopt.physics.actuators import serial as ser
from vsaopt.physics.spring import SpringLaw, paper_law


@dataclass(frozen=True)
class PairMotion:
    """A two-drive design along the task: its drives by name, each spring's compression [m]
    by name, and the springs' total energy [J]."""

    drives: dict[str, DriveMotion]
    compressions: dict[str, object]
    spring_energy: object
    #: "output": the serial output drive charged tau theta_out_d (eq. (24), the paper's reading)
    form: str = ""


class _PairFace:
    """What both faces share: the spring law, the pulley, the range a spring may take."""

    parameters: tuple[str, ...] = ("stiffness",)
    drive_names: tuple[str, ...] = ()
    #: the drives that are linear (a capstan turns their gearhead's output)
    linear_drives: tuple[str, ...] = ()

    def __init__(self, law: SpringLaw | None = None, r: float | None = None) -> None:
        self.law = law or paper_law()
        self.r = ActuatorParams().pulley_radius if r is None else r

    def law_of(self, p: dict) -> SpringLaw:
        """The law of one side's springs: ``p["springs"]`` identical springs in parallel
        (force, energy and stiffness times the count; the same compression range)."""
        n = p.get("springs", 1)
        if n == 1:
            return self.law
        la = self.law
        return SpringLaw(
            f"{la.name} x{n}",
            n * la.a,
            n * la.b,
            n * la.c,
            n * la.k_rate,
            n * la.k_offset,
            la.max_compression,
        )

    def mid_line(self, springs: int = 1, reading=None) -> tuple[float, float]:
        """(alpha, beta) of the springs' mid compression m(k) = alpha k + beta at a joint
        stiffness k: from the tangent k = 2 r^2 F'(m), the springs' mechanics
        (vsaopt.compose.pair_screen)."""
        law, r = self.law_of({"springs": springs}), self.r
        return 1.0 / (4.0 * law.a * r * r), -law.b / (2.0 * law.a)

    @property
    def spring_range_m(self) -> tuple[float, float]:
        """[x_push, x_max]: where a spring pushes and its law's regression holds [m]."""
        return max(0.0, self.law.zero_force_compression), self.law.max_compression

    def drive(self, kin, jt, p: dict):
        raise TypeError(f"{self.name} has {len(self.drive_names)} drives: use drives()")


class Antagonistic(_PairFace):
    name = "antagonistic"
    coupling = "pair"
    drive_names = ("q1", "q2")
    linear_drives = ("q1", "q2")

    def drives(self, kin, jt, p: dict, reading=None) -> PairMotion:
        """Drives q1, q2 and compressions x1, x2 at stiffness p["k"] (module docstring; eq. (6)
        is both the mechanics and the paper, so no reading changes them)."""
        law, r, k = self.law_of(p), self.r, p["k"]
        c, c_d, c_dd, half_d = _compliance(self, p)
        half = 0.5 * ant.q_sum(k, law, r)  # eq. (8)
        q2 = half + r * kin.theta + r * c * jt.tau  # eq. (9)
        tr_d = c * jt.tau_d + c_d * jt.tau  # d/dt of c tau
        tr_dd = c * jt.tau_dd + 2.0 * c_d * jt.tau_d + c_dd * jt.tau
        q2_d = half_d + r * kin.omega + r * tr_d
        q2_dd = r * kin.alpha + r * tr_dd
        q1 = 2.0 * half - q2
        x1, x2 = ant.compressions(kin.theta, q1, q2, r)  # eqs. (2), (3)
        f1, f2 = law.force(x1), law.force(x2)
        zero = 0.0 * kin.theta
        return PairMotion(
            {
                "q1": DriveMotion(q1, 2.0 * half_d - q2_d, -q2_dd, f1, zero, zero),
                "q2": DriveMotion(q2, q2_d, q2_dd, f2, zero, zero),
            },
            {"x1": x1, "x2": x2},
            law.energy(x1) + law.energy(x2),
        )

    def loads(self, theta, pos: dict, p: dict) -> tuple:
        """The springs' torque on the joint [Nm] and each drive's load [N] at the joint angle
        and the drives' positions (eqs. (2), (3), (7)): the forward dynamics' forces
        (vsaopt.compose.pair_resim), with no stiffness in them (the springs' law alone)."""
        law, r = self.law_of(p), self.r
        f1 = law.force(r * theta + pos["q1"])
        f2 = law.force(pos["q2"] - r * theta)
        return r * (f2 - f1), {"q1": f1, "q2": f2}

    def jumps(self, m: PairMotion, jt, p: dict, left, right) -> list:
        """Each drive's exact work where the stiffness steps (left -> right points): drive i
        changes only its own spring, U(x_i+) - U(x_i-) (vsaopt.compose.phases)."""
        law = self.law_of(p)
        return [law.energy(x[right]) - law.energy(x[left]) for x in m.compressions.values()]


class Serial(_PairFace):
    name = "serial"
    coupling = "series"
    drive_names = ("tune", "drive")
    linear_drives = ("tune",)

    def drives(self, kin, jt, p: dict, reading=None) -> PairMotion:
        """The tuning drive (at rest at a constant k) and the input pulley (module docstring);
        with the paper's reading (vsaopt.compose.readings) its eqs. (13), (19), (24)."""
        if reading is not None and reading.papers_serial:
            return self._papers(kin, jt, p, reading.serial_power)
        law, r, k = self.law_of(p), self.r, p["k"]
        c, c_d, c_dd, x_d = _compliance(self, p)
        x = (k / (2.0 * r * r) - law.b) / (2.0 * law.a) + 0.0 * kin.theta  # k = 2 r^2 F'(x)
        d = r * c * jt.tau  # each spring's deflection r (theta_in - theta)
        zero = 0.0 * kin.theta
        tune_force = law.force(x + d) + law.force(x - d)  # both springs on the tuning drive
        return PairMotion(
            {
                "tune": DriveMotion(x, x_d + zero, zero, tune_force, zero, zero),
                "drive": DriveMotion(
                    kin.theta + c * jt.tau,  # eq. (10)
                    kin.omega + c * jt.tau_d + c_d * jt.tau,
                    kin.alpha + c * jt.tau_dd + 2.0 * c_d * jt.tau_d + c_dd * jt.tau,
                    jt.tau,
                    zero,
                    c * jt.tau,
                ),
            },
            {"x_a": x + d, "x_b": x - d},
            ser.tuning_energy(x, law) + 0.5 * c * jt.tau * jt.tau,
        )

    def mid_line(self, springs: int = 1, reading=None) -> tuple[float, float]:
        """The tangent's line, or under the paper's reading (vsaopt.compose.readings:
        serial_preload = "secant") eq. (19)'s k = 2 r^2 F(m) / m = 2 r^2 (k_rate m + k_offset)."""
        if reading is not None and reading.papers_serial:
            law, r = self.law_of({"springs": springs}), self.r
            return 1.0 / (2.0 * r * r * law.k_rate), -law.k_offset / law.k_rate
        return super().mid_line(springs, reading)

    def _papers(self, kin, jt, p: dict, power: str) -> PairMotion:
        """The serial design as the paper writes it (vsaopt.compose.readings): the preload of
        eq. (19) (the secant k / 2r^2 = F(x) / x), the tuning drive against F_tune = 2 F(x)
        (eq. (13)), the springs' energy 2 U(x); the output drive tau theta_out_d (eq. (24),
        ``output``) or tau theta_in_d with theta_in = theta + tau / k (eq. (10), ``input``:
        the tuning drive then also pays the compliance's reaction -tau^2/2 dc/dt and the
        springs hold tau^2 / 2k more; vsaopt.physics.actuators.serial)."""
        law, r, k = self.law_of(p), self.r, p["k"]
        c, c_d, c_dd, _ = _compliance(self, p)
        zero = 0.0 * kin.theta
        x = (k / (2.0 * r * r) - law.k_offset) / law.k_rate + zero  # eq. (19), the secant
        k_d = p.get("k_dot", 0.0)
        x_d = k_d / (2.0 * r * r * law.k_rate) + zero  # d/dt of eq. (19): linear in k
        tune = DriveMotion(x, x_d, zero, ser.tuning_force(x, law), zero, zero)  # eq. (13)
        energy = ser.tuning_energy(x, law)
        if power == "output":
            drive = DriveMotion(kin.theta, kin.omega, kin.alpha, jt.tau, zero, c * jt.tau)
        else:
            drive = DriveMotion(
                kin.theta + c * jt.tau,
                kin.omega + c * jt.tau_d + c_d * jt.tau,
                kin.alpha + c * jt.tau_dd + 2.0 * c_d * jt.tau_d + c_dd * jt.tau,
                jt.tau,
                zero,
                c * jt.tau,
            )
            # the compliance's reaction -tau^2/2 dc/dt as a tuning force: dc/dt = -k_d / k^2
            # and x_d = k_d / (2 r^2 k_rate), so it is tau^2 r^2 k_rate / k^2 along x_d
            react = jt.tau * jt.tau * r * r * law.k_rate / (k * k)
            tune = DriveMotion(x, x_d, zero, tune.tau_o + react, zero, zero)
            energy = energy + 0.5 * c * jt.tau * jt.tau
        d = r * c * jt.tau  # each spring's deflection (Fig. 4)
        return PairMotion(
            {"tune": tune, "drive": drive}, {"x_a": x + d, "x_b": x - d}, energy, power
        )

    def loads(self, theta, pos: dict, p: dict) -> tuple:
        """The springs' torque on the joint [Nm] and the drives' loads at the joint angle and
        the drives' positions: the tuning drive holds F(x + d) + F(x - d) [N], the input pulley
        r (F(x + d) - F(x - d)) [Nm], d = r (theta_in - theta) (module docstring)."""
        law, r = self.law_of(p), self.r
        d = r * (pos["drive"] - theta)
        fa, fb = law.force(pos["tune"] + d), law.force(pos["tune"] - d)
        tau = r * (fa - fb)
        return tau, {"tune": fa + fb, "drive": tau}

    def jumps(self, m: PairMotion, jt, p: dict, left, right) -> list:
        """The serial drives' exact works at a step, along the path that holds the torque T: the
        tuning drive 2 U(x+) - 2 U(x-) - T^2/2 (c+ - c-), the input pulley T^2 (c+ - c-)
        (vsaopt.compose.phases; their sum is the springs' energy change)."""
        law = self.law_of(p)
        x = m.drives["tune"].q
        if m.form == "output":  # eq. (24): the output angle is continuous, the drive does not jump
            return [2.0 * (law.energy(x[right]) - law.energy(x[left])), 0.0 * x[left]]
        c = p["c"]
        column = max(getattr(c, "shape", ()) or (1,)) > 1  # a stiffness in phases or a profile
        c_l, c_r = (c[left], c[right]) if column else (c, c)
        dc = c_r - c_l
        tau, tau_r = jt.tau[left], jt.tau[right]
        tune = 2.0 * (law.energy(x[right]) - law.energy(x[left])) - 0.5 * tau * tau * dc
        # where the torque steps too (a release, vsaopt.compose.task), the input pulley then
        # moves the deflection at c+: c+ (tau+^2 - tau-^2) / 2
        return [tune, tau * tau * dc + 0.5 * c_r * (tau_r * tau_r - tau * tau)]


def _compliance(face, p: dict) -> tuple:
    """c = 1/k and its rates c_d, c_dd, and the rate of the mid compression m = k / (4 a r^2)
    + const, for a stiffness with rate p["k_dot"] (a free profile, vsaopt.compose.profile:
    piecewise linear, d2k/dt2 = 0 within its intervals; absent: a constant k)."""
    k = p["k"]
    c = 1.0 / k
    k_d = p.get("k_dot", 0.0)
    a = face.law_of(p).a
    return c, -k_d * c * c, 2.0 * k_d * k_d * c * c * c, k_d / (4.0 * a * face.r**2)


def is_pair(face) -> bool:
    """Whether a face has several drives (this module) rather than one."""
    return hasattr(face, "drives")


for _f in (Antagonistic(), Serial()):
    register(_f)
