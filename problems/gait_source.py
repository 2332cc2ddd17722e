"""Write problems/gait.csv: the ankle over one stride of normal-cadence level walking (Winter).

Run from anywhere: ``python problems/gait_source.py`` writes ``gait.csv`` beside this file and
prints the summary quoted in gait-SOURCE.md. Standard library only.

Source
------
Publication: D. A. Winter, "Biomechanical Motor Patterns in Normal Walking", J. Motor Behavior
15(4):302-330, 1983 (normal-cadence ensemble averages; the same table values appear in Winter's
books on gait). The cadence of the normal-cadence group, 105 steps/min, is the one the repository
below takes from Winter ("Winter page 12" in its script).

Numbers as found: GitHub repository UM-LoCoLab/Convex_Optimization_for_PEAs, commit
75114f883b4254b56296b67621982982ede81b2f, file
``matlab/Optimal_PEA_Toolbox/1_InputData_BiomechanicDatasets.zip``, member
``1_InputData_BiomechanicDatasets/Datasets/dataset_Winter.mat`` (MATLAB 5.0 file, 2012), struct
``level_walking.normal_cadence.ankle`` with fields ``position`` [deg], ``torque`` [N m/kg] and
``power`` [W/kg], 1001 samples over 0..100 % of the stride. The repository's
``Datasets/References.txt`` cites Winter (1983) for it, and its
``ScriptsToGenerateTrajectories/main_generatePeriodicTrajectories.m`` states the conventions
used here (angle: dorsiflexion positive; torque: plantarflexion positive) and the cadence.

The 1001 samples are an interpolation of Winter's table: exactly the samples 0, 20, ..., 1000
(0, 2, ..., 100 % of the stride) carry three-decimal values, the others do not. Those 51
samples, Winter's table at 2 % steps, are embedded below exactly as the file gives them; the
interpolated samples in between are not used (the interpolation method is not stated).

Conversions (nothing else is done; no smoothing, no resampling)
----------------------------------------------------------------
- time: t = (percent / 100) * T with T = 2 * 60 / 105 s = 1.142857... s (one stride = two steps
  at 105 steps/min). Row 0 is heel strike (0 %), the last row is the next heel strike (100 %,
  t = T), so the CSV spans one full cycle with both ends included.
- angle: theta_rad = deg * pi / 180, sign as in the source (dorsiflexion positive, plantarflexion
  negative; Winter's ankle angle, 0 at his neutral foot-shank position).
- torque: torque_Nm = -M * BODY_MASS_KG, M the source's net ankle moment per kg (inverse
  dynamics, plantarflexor moment positive). The sign flip makes the torque positive in the
  direction of positive theta (dorsiflexion), i.e. the torque an actuator must apply to the joint
  in the angle's own sign convention; torque_Nm * dtheta/dt is then the joint power.
- body mass: Winter's values are per kg of body mass; BODY_MASS_KG = 75 kg is a chosen reference
  mass (not the mean mass of Winter's subjects).

Checks printed (they change nothing): the mismatch between the first and last rows (the table is
not exactly periodic), and the source's power column against -M * dtheta/dt from central
differences of the angle, which confirms the period and the sign conventions.
"""

from __future__ import annotations

import math
from pathlib import Path

BODY_MASS_KG = 75.0
CADENCE_STEPS_PER_MIN = 105.0
PERIOD_S = 2.0 * 60.0 / CADENCE_STEPS_PER_MIN

# Winter (1983) normal cadence, ankle, 0, 2, ..., 100 % of the stride (51 values each), exactly
# as in dataset_Winter.mat (level_walking.normal_cadence.ankle, samples 0, 20, ..., 1000).
ANGLE_DEG = (
    0.020, -2.060, -3.880, -4.600, -3.980, -2.400, -0.450, 1.450, 3.040, 4.270,
    5.130, 5.710, 6.100, 6.430, 6.760, 7.120, 7.540, 7.990, 8.440, 8.860,
    9.230, 9.510, 9.620, 9.430, 8.700, 7.200, 4.690, 1.150, -3.260, -8.170,
    -13.050, -17.130, -19.520, -19.770, -18.120, -15.290, -12.040, -8.850, -5.960, -3.510,
    -1.640, -0.500, -0.070, -0.160, -0.420, -0.520, -0.260, 0.360, 1.000, 1.200,
    0.580,
)  # fmt: skip
MOMENT_NM_PER_KG = (
    -0.009, -0.034, -0.064, -0.051, 0.028, 0.143, 0.260, 0.368, 0.469, 0.545,
    0.601, 0.650, 0.692, 0.736, 0.780, 0.825, 0.881, 0.951, 1.037, 1.144,
    1.260, 1.388, 1.513, 1.608, 1.628, 1.565, 1.388, 1.073, 0.690, 0.335,
    0.102, -0.001, -0.028, -0.023, -0.019, -0.015, -0.012, -0.010, -0.010, -0.010,
    -0.011, -0.012, -0.013, -0.013, -0.011, -0.006, 0.001, 0.007, 0.011, 0.010,
    0.004,
)  # fmt: skip
POWER_W_PER_KG = (
    -0.020, -0.061, -0.090, -0.083, -0.102, -0.224, -0.358, -0.442, -0.436, -0.367,
    -0.275, -0.204, -0.173, -0.184, -0.230, -0.289, -0.338, -0.370, -0.385, -0.382,
    -0.333, -0.200, 0.088, 0.619, 1.441, 2.448, 3.266, 3.331, 2.552, 1.350,
    0.408, 0.010, -0.032, 0.008, 0.033, 0.036, 0.030, 0.023, 0.019, 0.017,
    0.013, 0.008, 0.004, 0.002, 0.000, 0.001, -0.001, -0.004, -0.003, 0.001,
    0.001,
)  # fmt: skip

N = 51
PERCENT = tuple(2.0 * i for i in range(N))


def rows() -> list[tuple[float, float, float]]:
    """(t_s, theta_rad, torque_Nm) for 0, 2, ..., 100 % of the stride."""
    assert len(ANGLE_DEG) == len(MOMENT_NM_PER_KG) == len(POWER_W_PER_KG) == N
    return [
        (p / 100.0 * PERIOD_S, math.radians(a), -m * BODY_MASS_KG)
        for p, a, m in zip(PERCENT, ANGLE_DEG, MOMENT_NM_PER_KG, strict=True)
    ]


def power_check() -> tuple[float, float]:
    """Largest |P_source - P_from_angle| [W/kg] over interior points, and the source's peak."""
    dt = 0.02 * PERIOD_S
    worst = 0.0
    for i in range(1, N - 1):
        omega = math.radians(ANGLE_DEG[i + 1] - ANGLE_DEG[i - 1]) / (2.0 * dt)
        worst = max(worst, abs(POWER_W_PER_KG[i] - (-MOMENT_NM_PER_KG[i] * omega)))
    return worst, max(POWER_W_PER_KG)


def main() -> None:
    data = rows()
    out = Path(__file__).with_name("gait.csv")
    lines = ["t_s,theta_rad,torque_Nm"]
    lines += [f"{t:.12g},{th:.12g},{tq:.12g}" for t, th, tq in data]
    out.write_text("\n".join(lines) + "\n")

    theta = [r[1] for r in data]
    torque = [r[2] for r in data]
    peak = max(range(N), key=lambda i: abs(torque[i]))
    worst, p_peak = power_check()
    print(f"wrote {out} ({N} rows, period {PERIOD_S:.6f} s, body mass {BODY_MASS_KG:g} kg)")
    print(
        f"peak |torque| {abs(torque[peak]):.2f} Nm (torque {torque[peak]:.2f} Nm)"
        f" at {PERCENT[peak]:g} % (t = {data[peak][0]:.4f} s)"
    )
    print(
        f"theta range {min(theta):.4f} .. {max(theta):.4f} rad"
        f" ({min(ANGLE_DEG):g} .. {max(ANGLE_DEG):g} deg)"
    )
    print(
        f"end mismatch (last - first row): theta {theta[-1] - theta[0]:.4f} rad"
        f" ({ANGLE_DEG[-1] - ANGLE_DEG[0]:.2f} deg), torque {torque[-1] - torque[0]:.3f} Nm"
    )
    print(
        f"power check: source peak {p_peak:.3f} W/kg, largest |P - (-M dtheta/dt)|"
        f" {worst:.3f} W/kg (central differences at 2 % steps)"
    )


if __name__ == "__main__":
    main()
