"""The OCP's objectives, registered by name: how each drive's power and each jump's work
enter the objective (vsaopt.core.energy names the conventions).

An Objective gives its interval term from the drives' mechanical powers ``p_mech`` and
electrical powers ``pe`` at the quadrature points (with slack variables where the power
is a variable: no max() in the NLP), the same for a power that is data (no slack), its jump
term (a jump's work is instantaneous: free of friction and copper loss), the share of the
input work it does not recover (the energy balance), and flags:

* ``electrical``: the electrical energy (copper loss, gearhead, regeneration) is counted:
  the motor force is lifted into variables and drive velocities kept continuous;
* ``end_state``: for lossless, conservative models it has an exact end-state form (net).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from vsaopt.core.fast_sx import vec


def _electrical_jump(pos, neg, ml):
    """Electrical work of jump works with positive part pos and negative part neg: the
    shaft gives pos / eta_g and gets eta_g neg back, of which eta recovered."""
    eta, eta_g = ml.regen_efficiency, ml.gear_efficiency
    if eta_g == 1.0:
        return pos - eta * neg
    return pos / eta_g - eta * eta_g * neg


@dataclass(frozen=True)
class Net:
    """The paper's signed work: sum of the integral of every drive's power."""

    name: str = "net"
    electrical: bool = False
    end_state: bool = True

    def interval(self, nlp, p_mech, pe, ml, h, tr, p_scale, tag):
        return ca.sum1(tr.weighted(p_mech, h))

    def data_interval(self, p_mech, pe, ml):  # never reached: net needs no slack
        return p_mech

    def jump(self, nlp, w, ml, e_scale, tag):
        return ca.sum1(vec(w)) if isinstance(w, (ca.SX, ca.DM)) else w

    def data_jump(self, pos, neg, ml):
        return pos - neg

    def unrecovered(self, pos, neg, net, unrec_elec):
        return 0.0


@dataclass(frozen=True)
class Positive:
    """Only the positive part of each drive's power: motors that cannot recover energy."""

    name: str = "positive"
    electrical: bool = False
    end_state: bool = False

    def interval(self, nlp, p_mech, pe, ml, h, tr, p_scale, tag):
        s = [nlp.slack_ge(f"{tag}_{j}", p, p_scale) for j, p in enumerate(p_mech)]
        return ca.sum1(tr.weighted(s, h))

    def data_interval(self, p_mech, pe, ml):
        return [ca.fmax(p, 0) for p in p_mech]

    def jump(self, nlp, w, ml, e_scale, tag):
        return ca.sum1(nlp.slack_ge(tag, w, e_scale))

    def data_jump(self, pos, neg, ml):
        return pos

    def unrecovered(self, pos, neg, net, unrec_elec):
        return pos - net


@dataclass(frozen=True)
class Absolute:
    """The integral of |P| of each drive (braking costs as much as driving)."""

    name: str = "absolute"
    electrical: bool = False
    end_state: bool = False

    def interval(self, nlp, p_mech, pe, ml, h, tr, p_scale, tag):
        terms = [sum(nlp.slack_split(f"{tag}_{j}", p, p_scale)) for j, p in enumerate(p_mech)]
        return ca.sum1(tr.weighted(terms, h))

    def data_interval(self, p_mech, pe, ml):
        return [ca.fabs(p) for p in p_mech]

    def jump(self, nlp, w, ml, e_scale, tag):
        return ca.sum1(sum(nlp.slack_split(tag, w, e_scale)))

    def data_jump(self, pos, neg, ml):
        return pos + neg

    def unrecovered(self, pos, neg, net, unrec_elec):
        return pos + neg - net


@dataclass(frozen=True)
class Electrical:
    """The electrical energy: positive electrical power, the negative part recovered at the
    regeneration efficiency (copper loss and gearhead in pe, vsaopt.physics.losses)."""

    name: str = "electrical"
    electrical: bool = True
    end_state: bool = False

    def interval(self, nlp, p_mech, pe, ml, h, tr, p_scale, tag):
        eta = ml.regen_efficiency
        s = [nlp.slack_ge(f"{tag}_{j}", p, p_scale) for j, p in enumerate(pe)]
        terms = [(1 - eta) * sj + eta * p for sj, p in zip(s, pe, strict=True)]
        return ca.sum1(tr.weighted(terms, h))

    def data_interval(self, p_mech, pe, ml):
        eta = ml.regen_efficiency
        return [(1 - eta) * ca.fmax(p, 0) + eta * p for p in pe]

    def jump(self, nlp, w, ml, e_scale, tag):
        sv = nlp.slack_ge(tag, w, e_scale)
        eta, eta_g = ml.regen_efficiency, ml.gear_efficiency
        if eta_g == 1.0:
            return ca.sum1((1 - eta) * sv + eta * w)
        # the shaft's work eta_g w + (1/eta_g - eta_g) max(w, 0), its positive part
        # max(w, 0) / eta_g (vsaopt.physics.losses.shaft_work); sv = max(w, 0) at the optimum
        shaft = eta_g * w + (1.0 / eta_g - eta_g) * sv
        return ca.sum1((1 - eta) * sv / eta_g + eta * shaft)

    def data_jump(self, pos, neg, ml):
        return _electrical_jump(pos, neg, ml)

    def unrecovered(self, pos, neg, net, unrec_elec):
        return unrec_elec


#: Every objective, by name (the names of vsaopt.core.energy.OBJECTIVES_ALL).
OBJECTIVES = {o.name: o for o in (Net(), Positive(), Absolute(), Electrical())}


def get_objective(name: str):
    """The objective registered as ``name`` (ValueError naming the choices otherwise)."""
    try:
        return OBJECTIVES[name]
    except KeyError:
        raise ValueError(
            f"objective must be one of {', '.join(OBJECTIVES)}, got {name!r}"
        ) from None


def numeric_jump_parts(w) -> tuple[float, float]:
    """(positive part, negative part) of constant jump works."""
    w = np.asarray(ca.DM(w)).ravel()
    return float(np.sum(np.maximum(w, 0.0))), float(np.sum(np.maximum(-w, 0.0)))
