"""Motors and gearheads from their makers' data, and what they mean for one drive.

A drive (antagonistic q1, q2; serial ``tune``; serial output ``drive``) is taken as
``count`` identical motor + gearhead units working on it together through a final
transmission: a capstan of radius rho [m] for the linear drives, a reduction 1/rho for
the rotary output drive. Its lever u = rho / G [m/rad or rad/rad] maps the motor's angle
to the drive coordinate (G the gearhead ratio). Referred to the drive coordinate, with
eta the gearhead's efficiency and each unit carrying 1/count of the force f:

* motor torque tau = f u / (count eta) (the torque a motoring unit holds; braking needs
  only f u eta / count, so the copper loss below is an upper bound while braking);
* reflected inertia m = count J_rotor / u^2 (the gearhead's own inertia is not published
  in the data used here and is left out);
* copper loss c f^2 with c = R u^2 / (count eta^2 k_t^2) (R phase to phase, k_t the torque
  constant: i = tau / k_t per unit, count R i^2 in all);
* Coulomb friction count k_t I_0 / u (the no-load current's friction torque at the motor);
* gearhead loss: vsaopt.physics.losses.shaft_power with eta.

Limits of one unit, as constraints on the motor force f_m and velocity v of the drive
(vsaopt.ocp.works): the supply voltage, |R i + k_t omega| <= V with omega = v / u, taken at
both the motoring (1/eta) and the braking (eta) torque, so that the true torque between
them is inside (the condition is linear in i); the speed, |omega| <= the smaller of the
motor's and the gearhead's permitted speeds; the gearhead's output torque, |f| rho / count
<= its continuous torque (short overloads beyond it are not in the data used here).

The data (``MOTORS``, ``GEARHEADS``) are maxon's published values as transcribed in
public code found with the project's search tool, not read from maxon's PDF here; their
self-consistency (stall torque = k_t V / R, no-load speed = (V - R I_0) / k_t) is tested.

A catalogue of three sizes (``MOTOR_CATALOGUE``: size -> motor key in ``CATALOGUE_MOTORS``,
gearhead family key in ``GEARHEAD_FAMILIES``) adds a small (RE 25, 20 W) and a large (RE 50,
200 W) motor to the RE 40, each with a planetary gearhead family (one series at one number of
stages, over the ratios the sources name; ``GearheadFamily.sheet(ratio)`` gives a GearheadSheet).
Each entry's ``source`` says where its values were transcribed and which were not found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from vsaopt.physics.losses import MotorLosses

RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True)
class MotorSheet:
    """A DC motor's datasheet values (SI units; speeds rad/s)."""

    name: str
    voltage_V: float
    torque_constant_Nm_per_A: float
    resistance_ohm: float
    rotor_inertia_kg_m2: float
    no_load_speed_rad_s: float
    no_load_current_A: float
    stall_torque_Nm: float
    nominal_current_A: float
    max_speed_rad_s: float
    mass_kg: float
    source: str
    speed_constant_rad_s_per_V: float | None = None  # where a source gives it
    mechanical_time_constant_s: float | None = None  # where a source gives it

    @property
    def max_power_W(self) -> float:
        """Largest shaft power on the voltage line, V^2 / (4 R) [W] (at half the stall
        torque, friction left out)."""
        return self.voltage_V**2 / (4.0 * self.resistance_ohm)


@dataclass(frozen=True)
class GearheadSheet:
    """A gearhead's datasheet values."""

    name: str
    ratio: float
    efficiency: float
    continuous_torque_Nm: float
    max_input_speed_rad_s: float
    mass_kg: float
    source: str


MAXON_SOURCE = (
    "maxon catalogue data (maxongroup.com) as transcribed in public code found with the "
    "project's search tool (two independent transcriptions agree); not read from the PDF here"
)

MOTORS: dict[str, MotorSheet] = {
    "maxon-re40-148867": MotorSheet(
        name="maxon RE 40, graphite brushes, 150 W, 24 V winding (order no. 148867)",
        voltage_V=24.0,
        torque_constant_Nm_per_A=30.2e-3,
        resistance_ohm=0.299,
        rotor_inertia_kg_m2=142e-7,
        no_load_speed_rad_s=7580 * RPM,
        no_load_current_A=0.137,
        stall_torque_Nm=2.42,
        nominal_current_A=6.0,
        max_speed_rad_s=12000 * RPM,
        mass_kg=0.48,
        source=MAXON_SOURCE,
    ),
}

GEARHEADS: dict[str, GearheadSheet] = {
    "maxon-gp42c-203115": GearheadSheet(
        name="maxon GP 42 C planetary gearhead, 12:1, 2 stages (order no. 203115)",
        ratio=12.0,
        efficiency=0.81,
        continuous_torque_Nm=7.5,
        max_input_speed_rad_s=8000 * RPM,
        mass_kg=0.36,
        source=MAXON_SOURCE,
    ),
}


# ---------------------------------------------------------------------------------------------
# A catalogue of motors of different sizes with matching planetary gearhead families.
#
# Every value below is as transcribed in public code found with the project's search tool (not
# read from maxon's PDFs here); each entry's ``source`` names the files, and says which values
# were not found and how they were then chosen. Files the index returned without a repository
# are named by what they contain and the index's file id.

_SRC_RE25_A = (
    "Constant_Motor.py, class RE_118752 ('RE 25 Ø25 mm, graphite brushes, 20 Watt, order no. "
    "118752', module copley.scripts.constant_lib, citing maxongroup.com.cn and maxongroup.co.uk "
    "product page 118752; search-index file id 25465484559, repository not resolved)"
)
_SRC_RE25_B = (
    "an Octave motor-model file by Nicolas Schodet (APBTeam), block 'Maxon RE25G 20W 24V 118752' "
    "(search-index file id 24433453932, repository not resolved)"
)
_SRC_RE50 = (
    "CentralLabFacilities/m3meka python/scripts/m3qa/config_torso_t2r3.py (and "
    "config_torso_t2r2.py, same repository, so not independent) at commit 6e5d6b73, motor "
    "'Maxon RE50 200W 24V 370354'"
)

CATALOGUE_MOTORS: dict[str, MotorSheet] = {
    "maxon-re25-118752": MotorSheet(
        name="maxon RE 25, graphite brushes, 20 W, 24 V winding (order no. 118752)",
        voltage_V=24.0,
        torque_constant_Nm_per_A=23.4e-3,
        resistance_ohm=2.32,
        rotor_inertia_kg_m2=10.8e-7,
        no_load_speed_rad_s=9560 * RPM,
        no_load_current_A=36.9e-3,
        stall_torque_Nm=0.243,
        nominal_current_A=1.16,
        max_speed_rad_s=14000 * RPM,
        mass_kg=0.130,
        source=(
            f"All values from {_SRC_RE25_A}. Second transcription: {_SRC_RE25_B} agrees on "
            "R 2.32 ohm and k_t 23.4 mNm/A, gives 407 (not 408) rpm/V and rotor inertia 10.3 "
            "(not 10.8) g cm^2 (an older catalogue edition, presumably); 10.8 g cm^2 is used, "
            "which a third source also gives (notes on RE 25 302005, the same winding: 2.32 ohm, "
            "23.4 mNm/A, 10.8 g cm^2, 130 g, 1.16 A; ids 73914988479, 74042621287, repository not "
            "resolved). No-load current/speed, stall torque, nominal current, max "
            "permissible speed (14000 rpm) and weight (130 g) are from the first file only."
        ),
        speed_constant_rad_s_per_V=408 * RPM,
        mechanical_time_constant_s=4.55e-3,
    ),
    # the entry of MOTORS (unchanged there), with the speed constant the transcriptions give
    "maxon-re40-148867": replace(
        MOTORS["maxon-re40-148867"],
        speed_constant_rad_s_per_V=317 * RPM,
        source=MAXON_SOURCE
        + "; speed constant 317 rpm/V as in the APBTeam Octave file (id 24433453932) and in a "
        "TypeScript motor table for 148867 (id 70657825144)",
    ),
    "maxon-re50-370354": MotorSheet(
        name="maxon RE 50, graphite brushes, 200 W, 24 V winding (order no. 370354)",
        voltage_V=24.0,
        torque_constant_Nm_per_A=39.6e-3,
        resistance_ohm=0.113,
        rotor_inertia_kg_m2=584e-7,
        no_load_speed_rad_s=5778 * RPM,
        no_load_current_A=0.248,
        stall_torque_Nm=8.416,
        nominal_current_A=9.04,
        max_speed_rad_s=5778 * RPM,
        mass_kg=1.10,
        source=(
            f"R, k_t, speed constant, no-load speed and current, stall torque, nominal current, "
            f"rotor inertia and mechanical time constant from {_SRC_RE50}; only this one "
            "transcription was found (its values agree with each other: stall k_t V/R within "
            "0.1 %, no-load (V - R I_0)/k_t within 0.1 %, R J/k_t^2 within 0.3 %). NOT FOUND: the "
            "maximum permissible speed, set here to the no-load speed at 24 V (a conservative "
            "choice: the voltage limit stops a motoring unit there anyway, and the GP 52 C's "
            "6000 rpm input limit is close above it); the weight, 1.10 kg, is this author's "
            "recollection of maxon's sheet, unverified: check it before relying on masses."
        ),
        speed_constant_rad_s_per_V=241 * RPM,
        mechanical_time_constant_s=4.20e-3,
    ),
}


@dataclass(frozen=True)
class GearheadFamily:
    """A planetary gearhead series at one number of stages: the reductions it comes in (the
    ratios named in the sources, ``ratio_min`` to ``ratio_max``) and the values the sheet gives
    for all of them (SI units; speeds rad/s). ``sheet(ratio)`` is one gearhead of the family."""

    name: str
    stages: int
    ratio_min: float
    ratio_max: float
    efficiency: float
    continuous_torque_Nm: float
    intermittent_torque_Nm: float
    max_input_speed_rad_s: float
    mass_kg: float
    source: str
    #: the reductions the sources name as sold in this series and number of stages (the
    #: enumeration's candidates; empty: none found beyond the range's ends)
    ratios: tuple[float, ...] = ()

    def catalogue_ratios(self) -> tuple[float, ...]:
        """The sold reductions: ``ratios``, or the range's two ends where none are listed."""
        return tuple(sorted(self.ratios)) if self.ratios else (self.ratio_min, self.ratio_max)

    def neighbours(self, ratio: float) -> tuple[float, ...]:
        """The sold reductions next to ``ratio``: the largest at or below it and the
        smallest at or above it (one where it is sold or beyond the ends)."""
        r = self.catalogue_ratios()
        lo = [x for x in r if x <= ratio + 1e-9]
        hi = [x for x in r if x >= ratio - 1e-9]
        return tuple(sorted({max(lo) if lo else min(r), min(hi) if hi else max(r)}))

    def sheet(self, ratio: float) -> GearheadSheet:
        """One gearhead of the family at ``ratio`` (inside the family's range) for MotorDrive."""
        if not self.ratio_min <= ratio <= self.ratio_max:
            raise ValueError(
                f"{self.name}: ratio {ratio:g} outside {self.ratio_min:g} to {self.ratio_max:g}"
            )
        return GearheadSheet(
            name=f"{self.name}, {ratio:g}:1",
            ratio=float(ratio),
            efficiency=self.efficiency,
            continuous_torque_Nm=self.continuous_torque_Nm,
            max_input_speed_rad_s=self.max_input_speed_rad_s,
            mass_kg=self.mass_kg,
            source=self.source,
        )


_SRC_GP32_B = (
    "L4_generator.py / L4_scan.py of a pendulum-generator study (RE 25 + GP 32 C; ids 72128073321, "
    "72347481166, repository not resolved): ratios 3.7, 14, 33, 51, 111, 190, 246, 492, maximum "
    "efficiency 80/75/70/60 % for 1/2/3/4 stages, 8000 rpm input limit"
)
_SRC_ROMANIAN = (
    "a MATLAB robot-drive file citing maxon product pages (ids 76495551127, 76695137860, "
    "repository not resolved): GP 42 C 74:1 (203123) efficiency 0.72, 15 Nm, 8000 rpm; GP 52 C "
    "230:1 (223101) efficiency 0.68, 30 Nm, 6000 rpm"
)

GEARHEAD_FAMILIES: dict[str, GearheadFamily] = {
    "maxon-gp32c-2": GearheadFamily(
        name="maxon GP 32 C planetary gearhead (ceramic), 2 stages",
        stages=2,
        ratio_min=14.0,
        ratio_max=33.0,
        efficiency=0.75,
        continuous_torque_Nm=3.0,
        intermittent_torque_Nm=3.75,
        max_input_speed_rad_s=8000 * RPM,
        mass_kg=0.160,
        source=(
            "Constant_Motor.py class GP_166936 (GP 32 C, 23:1, 2 stages: 3.0 Nm continuous, "
            "3.75 Nm intermittent, 75 %, 8000 rpm, 160 g; id 25465484559, repository not "
            f"resolved); {_SRC_GP32_B}, which agrees on 75 % and 8000 rpm and gives the 2-stage "
            "ratios 14 and 33. Torques and weight from the first file only (for its 23:1; taken "
            "for the whole 2-stage range)."
        ),
    ),
    "maxon-gp42c-2": GearheadFamily(
        name="maxon GP 42 C planetary gearhead (ceramic), 2 stages",
        stages=2,
        ratio_min=12.0,
        ratio_max=26.0,
        efficiency=0.81,
        continuous_torque_Nm=7.5,
        intermittent_torque_Nm=7.5,
        max_input_speed_rad_s=8000 * RPM,
        mass_kg=0.36,
        source=(
            "12:1 (203115): 81 %, 7.5 Nm continuous, 360 g, 8000 rpm as in GEARHEADS "
            "['maxon-gp42c-203115'] and a TypeScript gearhead table (id 70657825144); 26:1 as a "
            "2-stage GP 42 C ratio only in two student C++ selection tables (ids 56177227924, "
            "56826239086; weak); 91/6 (15.17:1, order no. 203116, 8000 rpm continuous input) in "
            "a drive-axis configuration note (id 59434743687). NOT FOUND: the intermittent "
            "torque, set equal to the continuous one (no overload credit); the 2-stage ratios "
            "between 91/6 and 26 (maxon sells more; they are not in the sources found)."
        ),
        ratios=(12.0, 91.0 / 6.0, 26.0),
    ),
    "maxon-gp42c-3": GearheadFamily(
        name="maxon GP 42 C planetary gearhead (ceramic), 3 stages",
        stages=3,
        ratio_min=43.0,
        ratio_max=74.0,
        efficiency=0.72,
        continuous_torque_Nm=15.0,
        intermittent_torque_Nm=15.0,
        max_input_speed_rad_s=8000 * RPM,
        mass_kg=0.46,
        source=(
            f"{_SRC_ROMANIAN}; 43:1, 0.72, 460 g in a C++ selection table ('GP 42 C, 3 - 15 Nm, "
            "Ceramic Version', id 53127848482). NOT FOUND: the intermittent torque, set equal to "
            "the continuous one (no overload credit); ratios beyond 43 to 74 not found."
        ),
    ),
    "maxon-gp52c-3": GearheadFamily(
        name="maxon GP 52 C planetary gearhead (ceramic), 3 stages",
        stages=3,
        ratio_min=81.0,
        ratio_max=91.0,
        efficiency=0.75,
        continuous_torque_Nm=30.0,
        intermittent_torque_Nm=45.0,
        max_input_speed_rad_s=6000 * RPM,
        mass_kg=0.77,
        source=(
            "91:1 (223094): 30 Nm continuous, 45 Nm intermittent, up to 75 % in an EC-i 52 "
            "elbow-drive design report (ids 74473841732, 74416291425, repository not resolved); "
            "ratio 81.4 as the third GP 52 C ratio in a sail-drive controller comment (id "
            f"28280413033); 6000 rpm input from {_SRC_ROMANIAN} (for the 4-stage 230:1, taken for "
            "the series). NOT FOUND: the weight, 0.77 kg, is this author's recollection of "
            "maxon's sheet, unverified; the 3-stage ratios below 81 and above 91."
        ),
    ),
}

# Size class -> (motor key in CATALOGUE_MOTORS, gearhead family key in GEARHEAD_FAMILIES).
MOTOR_CATALOGUE: dict[str, tuple[str, str]] = {
    "small": ("maxon-re25-118752", "maxon-gp32c-2"),
    "medium": ("maxon-re40-148867", "maxon-gp42c-2"),
    "large": ("maxon-re50-370354", "maxon-gp52c-3"),
}


@dataclass(frozen=True)
class DriveLimits:
    """One drive's limits on its motor force f [N or Nm] and velocity v [m/s or rad/s]:
    |volt_force[i] f + volt_speed v| <= voltage for both torque estimates i (motoring,
    braking), |v| <= speed_max, |f| <= force_max (module docstring)."""

    volt_force: tuple[float, float]
    volt_speed: float
    voltage: float
    speed_max: float
    force_max: float

    def voltage_rows(self, f, v) -> list:
        """The two supply-voltage expressions (each to lie in [-voltage, voltage])."""
        return [a * f + self.volt_speed * v for a in self.volt_force]

    def margins(self, f: np.ndarray, v: np.ndarray) -> dict:
        """Smallest share of each limit left free along a motion (negative: violated)."""
        f, v = np.asarray(f, float), np.asarray(v, float)
        volt = max(float(np.max(np.abs(r))) for r in self.voltage_rows(f, v))
        return {
            "voltage": 1.0 - volt / self.voltage,
            "speed": 1.0 - float(np.max(np.abs(v))) / self.speed_max,
            "gear_torque": 1.0 - float(np.max(np.abs(f))) / self.force_max,
        }


@dataclass(frozen=True)
class MotorDrive:
    """``count`` motor + gearhead units on one drive through a final transmission
    ``rho`` [m for a capstan, rad/rad for a rotary reduction] (module docstring)."""

    motor: MotorSheet
    gearhead: GearheadSheet
    count: int
    rho: float

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError("a drive needs at least one motor")
        if not self.rho > 0:
            raise ValueError("the final transmission rho must be > 0")

    @property
    def lever(self) -> float:
        """u = rho / G: drive coordinate per motor radian."""
        return self.rho / self.gearhead.ratio

    @property
    def mass_kg(self) -> float:
        return self.count * (self.motor.mass_kg + self.gearhead.mass_kg)

    def losses(self, regen_efficiency: float = 0.0) -> MotorLosses:
        """The drive's MotorLosses referred to its coordinate (module docstring)."""
        m, u, eta, n = self.motor, self.lever, self.gearhead.efficiency, self.count
        kt = m.torque_constant_Nm_per_A
        return MotorLosses(
            coulomb=n * kt * m.no_load_current_A / u,
            coulomb_eps=1e-3 * m.no_load_speed_rad_s * u,
            copper=m.resistance_ohm * u * u / (n * eta * eta * kt * kt),
            regen_efficiency=regen_efficiency,
            inertia=n * m.rotor_inertia_kg_m2 / (u * u),
            gear_efficiency=eta,
        )

    def limits(self, margin: float = 0.0) -> DriveLimits:
        """The drive's DriveLimits (module docstring), each limit reduced by the share
        ``margin`` (kept free by an OCP whose solution is checked between its points)."""
        if not 0.0 <= margin < 1.0:
            raise ValueError("the limits' margin must lie in [0, 1)")
        m, g, u, n = self.motor, self.gearhead, self.lever, self.count
        kt, r, eta = m.torque_constant_Nm_per_A, m.resistance_ohm, g.efficiency
        per_force = r * u / (n * kt)  # R i per unit drive force, before the efficiency
        keep = 1.0 - margin
        return DriveLimits(
            volt_force=(per_force / eta, per_force * eta),
            volt_speed=kt / u,
            voltage=keep * m.voltage_V,
            speed_max=keep * min(m.max_speed_rad_s, g.max_input_speed_rad_s) * u,
            force_max=keep * n * g.continuous_torque_Nm / self.rho,
        )


def unit_output_power(motor: MotorSheet, gearhead: GearheadSheet) -> float:
    """Largest power one unit delivers at the gearhead's output while motoring [W]: on the
    voltage line at the torque min(stall/2, continuous gearhead torque/(G eta)), times eta,
    and no more than that torque at the permitted speed."""
    kt, r, v = motor.torque_constant_Nm_per_A, motor.resistance_ohm, motor.voltage_V
    eta, ratio = gearhead.efficiency, gearhead.ratio
    tau = min(0.5 * kt * v / r, gearhead.continuous_torque_Nm / (ratio * eta))
    omega = min((v - r * tau / kt) / kt, motor.max_speed_rad_s, gearhead.max_input_speed_rad_s)
    return eta * tau * omega


def count_lower_bound(peak_motoring_power_W: float, motor: MotorSheet, gear: GearheadSheet) -> int:
    """Fewest units that can deliver a motion's peak motoring drive power, whatever the
    transmission (the power a unit can give does not depend on it)."""
    return max(1, math.ceil(peak_motoring_power_W / unit_output_power(motor, gear) - 1e-12))


def best_rho(
    f: np.ndarray,
    v: np.ndarray,
    motor: MotorSheet,
    gear: GearheadSheet,
    count: int,
    *,
    rho_range: tuple[float, float],
    samples: int = 2001,
) -> tuple[float, float]:
    """The final transmission rho (log grid over ``rho_range``) with the largest smallest
    margin of a motion (f, v) under ``count`` units, and that margin."""
    best = (float("nan"), -float("inf"))
    for rho in np.geomspace(*rho_range, samples):
        lim = MotorDrive(motor, gear, count, float(rho)).limits()
        m = min(lim.margins(f, v).values())
        if m > best[1]:
            best = (float(rho), m)
    return best
