"""Can the springs carry a result? Realizability of any closed-form evaluation (issue 13, item 2).

For every spring of a design, along the whole motion (every node of the Evaluation, nodes
duplicated at jumps, so both sides of each jump are checked):

* compression within [0, max compression] (max compression: the HelicalSpring's usable
  maximum, its travel to solid less the clash allowance);
* force >= 0 (compression springs cannot pull); the force is the model's, i.e. the force
  law the evaluation used, since that is the force the motion needs;
* the Wahl-corrected wire shear stress <= the material's static allowable (vsaopt.
  spring_design.HelicalSpring.shear_stress), at the larger of two forces: the model's and
  the spring's own force at that compression (where the spring's geometry defines it, in
  [0, travel to solid)). A fitted law is only an image of the spring: both must be safe.

The springs' compressions: antagonistic, x1 = theta r + q1 and x2 = q2 - theta r, eqs. (2),
(3), with the model's forces F1, F2 (both in ``Evaluation.history``). Serial (Fig. 4): both
springs at the preload x (eq. 19), deflected by plus and minus r T / k_tors (the linearised
deflection of eq. (14)); their forces are the law's at those compressions, so the law must
be passed for a serial evaluation.

Energy exchanged between the antagonistic drives (``drive_exchange_J``): work that one drive
does while the other absorbs it at the same time. Per interval i of the evaluation grid,
with w1_i, w2_i the work increments of the drives (Evaluation.increments, step work at
jumps included as the model's convention counts it),

    e_i = min(max(w1_i, 0), max(-w2_i, 0)) + min(max(w2_i, 0), max(-w1_i, 0)),

i.e. min(|w1_i|, |w2_i|) where the two have opposite signs, else 0; drive_exchange_J is
the sum of e_i. It is the part of the positive work sum(max(w1_i,0) + max(w2_i,0)) that
returns at once to the other motor instead of going to the springs or the link, so a motor
that cannot recover energy pays it twice over nothing. On a finer grid it converges to the
time integral of min(P1+, P2-) + min(P2+, P1-).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vsaopt.closed_form.evaluate import Evaluation
from vsaopt.physics.designs import get_design
from vsaopt.physics.spring import SpringLaw
from vsaopt.physics.spring_design import HelicalSpring

#: Tolerances of the violation flags: round-off only (lengths [m], forces [N], stress [Pa]).
TOL_X, TOL_F, TOL_TAU = 1e-12, 1e-9, 1e-3


def spring_tracks(
    evaluation: Evaluation, law: SpringLaw | None = None, pulley_radius: float | None = None
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{spring name: (compression [m], force [N])} over the evaluation's nodes."""
    return get_design(evaluation.design).spring_tracks(evaluation.history, law, pulley_radius)


def drive_exchange(increments: dict, drives: tuple[str, str] = ("q1", "q2")) -> float:
    """Energy one antagonistic drive does while the other absorbs it [J] (module doc)."""
    w1, w2 = np.asarray(increments[drives[0]]), np.asarray(increments[drives[1]])
    e = np.minimum(np.maximum(w1, 0), np.maximum(-w2, 0))
    e += np.minimum(np.maximum(w2, 0), np.maximum(-w1, 0))
    return float(np.sum(e))


def path_constraints(x, force, spring: HelicalSpring):
    """Margins that must be >= 0 at every node, as plain arithmetic (CasADi SX too), for
    the OCP: (x [m], x_max - x [m], F [N], allowable - stress bound [Pa]). The stress is
    the linear upper bound HelicalSpring.shear_stress_bound (largest coil), conservative
    for a conical spring whose large coils have bottomed."""
    return (
        x,
        spring.max_compression - x,
        force,
        spring.allowable_shear_stress - spring.shear_stress_bound(force),
    )


@dataclass(frozen=True)
class Realizability:
    """Margins over time (arrays, shape (n,)) per spring, and the summary of extremes.

    ``margins[name]`` holds ``lower_m`` (x - 0), ``upper_m`` (x_max - x), ``force_N`` (F - 0)
    and ``stress_Pa`` (allowable - tau): all must be >= 0.
    """

    design: str
    t: np.ndarray
    compression: dict
    force: dict
    stress: dict
    max_compression_allowed: float
    allowable_shear_stress: float
    drive_exchange_J: float | None
    positive_work_J: float | None

    @property
    def margins(self) -> dict:
        out = {}
        for name, x in self.compression.items():
            out[name] = {
                "lower_m": x,
                "upper_m": self.max_compression_allowed - x,
                "force_N": self.force[name],
                "stress_Pa": self.allowable_shear_stress - self.stress[name],
            }
        return out

    def _all(self, d: dict) -> np.ndarray:
        return np.concatenate([np.asarray(v) for v in d.values()])

    @property
    def compression_violated(self) -> bool:
        x = self._all(self.compression)
        return bool(np.any(x < -TOL_X) or np.any(x > self.max_compression_allowed + TOL_X))

    @property
    def force_violated(self) -> bool:
        return bool(np.any(self._all(self.force) < -TOL_F))

    @property
    def stress_violated(self) -> bool:
        return bool(np.any(self._all(self.stress) > self.allowable_shear_stress + TOL_TAU))

    @property
    def realizable(self) -> bool:
        return not (self.compression_violated or self.force_violated or self.stress_violated)

    def fraction_violated(self) -> float:
        """Fraction of the nodes at which some spring violates some condition."""
        bad = np.zeros(self.t.size, dtype=bool)
        for name, x in self.compression.items():
            bad |= (x < -TOL_X) | (x > self.max_compression_allowed + TOL_X)
            bad |= self.force[name] < -TOL_F
            bad |= self.stress[name] > self.allowable_shear_stress + TOL_TAU
        return float(np.mean(bad))

    def to_dict(self) -> dict:
        """JSON-ready booleans and extremes, units in the key names."""
        x, f, tau = self._all(self.compression), self._all(self.force), self._all(self.stress)
        m = self.margins
        out = {
            "spring_range_violated": self.compression_violated or self.force_violated,
            "realizable": self.realizable,
            "compression_violated": self.compression_violated,
            "force_violated": self.force_violated,
            "stress_violated": self.stress_violated,
            "fraction_of_time_violated": self.fraction_violated(),
            "min_compression_mm": float(x.min() * 1e3),
            "max_compression_mm": float(x.max() * 1e3),
            "max_compression_allowed_mm": self.max_compression_allowed * 1e3,
            "min_spring_force_N": float(f.min()),
            "max_spring_force_N": float(f.max()),
            "max_shear_stress_MPa": float(tau.max() * 1e-6),
            "allowable_shear_stress_MPa": self.allowable_shear_stress * 1e-6,
            "min_lower_margin_mm": float(min(v["lower_m"].min() for v in m.values()) * 1e3),
            "min_upper_margin_mm": float(min(v["upper_m"].min() for v in m.values()) * 1e3),
            "min_stress_margin_MPa": float(min(v["stress_Pa"].min() for v in m.values()) * 1e-6),
            "nodes": int(self.t.size),
        }
        if self.drive_exchange_J is not None:
            out["drive_exchange_J"] = self.drive_exchange_J
            out["positive_work_J"] = self.positive_work_J
            out["drive_exchange_fraction_of_positive_work"] = (
                self.drive_exchange_J / self.positive_work_J if self.positive_work_J else 0.0
            )
        return out


def own_force_stress(spring, x, force) -> np.ndarray:
    """Wire stress [Pa] at the larger of the model's force and the spring's own force at
    compression x (the latter where defined: outside [0, travel) the spring gives NaN and
    only the model's force counts)."""
    model = np.asarray(spring.shear_stress(force), dtype=float)
    with np.errstate(invalid="ignore"):
        own = np.asarray(spring.shear_stress(spring.force(np.asarray(x, dtype=float))), dtype=float)
    return np.fmax(model, own)


def realizability(
    evaluation: Evaluation,
    spring: HelicalSpring,
    *,
    law: SpringLaw | None = None,
    pulley_radius: float | None = None,
) -> Realizability:
    """Check every spring of ``evaluation`` against ``spring``'s limits along the motion.

    ``law`` and ``pulley_radius`` (the Model's) are needed for a serial evaluation.
    """
    tracks = spring_tracks(evaluation, law, pulley_radius)
    comp = {k: np.asarray(v[0], dtype=float) for k, v in tracks.items()}
    force = {k: np.asarray(v[1], dtype=float) for k, v in tracks.items()}
    stress = {k: own_force_stress(spring, comp[k], v) for k, v in force.items()}
    exch = pos = None
    opposed = get_design(evaluation.design).opposed_drives
    if opposed is not None:
        exch = drive_exchange(evaluation.increments, opposed)
        pos = float(sum(np.sum(np.maximum(v, 0.0)) for v in evaluation.increments.values()))
    return Realizability(
        evaluation.design,
        np.asarray(evaluation.history["t"]),
        comp,
        force,
        stress,
        spring.max_compression,
        spring.allowable_shear_stress,
        exch,
        pos,
    )


def plot_margins(result: Realizability, ax=None, *, title: str | None = None):
    """Normalised margins over time (each must stay >= 0); returns the figure.

    Compression margins are divided by the maximum compression, the force by the force
    that the allowable stress permits on the largest coil scale (its largest value
    reached), the stress margin by the allowable.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 4.0))
    else:
        fig = ax.figure
    xm, ta = result.max_compression_allowed, result.allowable_shear_stress
    f_scale = max(float(np.max(np.abs(result._all(result.force)))), 1e-12)
    styles = {"spring1": "-", "spring2": "--"}
    for name, m in result.margins.items():
        ls = styles.get(name, ":")
        ax.plot(result.t, m["lower_m"] / xm, "C0" + ls, lw=1, label=f"{name}: x / x_max")
        lab = f"{name}: (x_max - x) / x_max"
        ax.plot(result.t, m["upper_m"] / xm, "C1" + ls, lw=1, label=lab)
        ax.plot(result.t, m["force_N"] / f_scale, "C2" + ls, lw=1, label=f"{name}: F / max|F|")
        lab = f"{name}: 1 - tau / tau_allow"
        ax.plot(result.t, m["stress_Pa"] / ta, "C3" + ls, lw=1, label=lab)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("margin (>= 0 is realizable)")
    ax.set_title(title or f"{result.design}: spring margins")
    ax.legend(fontsize=6, ncol=2, loc="best")
    ax.grid(alpha=0.3)
    return fig
