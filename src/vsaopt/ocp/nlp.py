"""The NLP under construction and the objectives' slack formulations (vsaopt.core.energy names).

``Nlp`` collects scaled decision variables (physical = scale * NLP variable) and scaled
constraints; ``objective_terms`` and ``jump_objective`` turn a drive's power at the
quadrature points, or its jump and impulse works, into the objective: ``net`` the signed
sum, ``positive`` slacks s >= P, s >= 0, ``absolute`` P = s+ - s-, ``electrical``
(1 - eta) s + eta P_e with s >= P_e, s >= 0 (no max() inside the NLP). Works that are
data (nothing free) are summed numerically.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from vsaopt.core import fast_sx
from vsaopt.core.fast_sx import vec
from vsaopt.ocp.cache import active_cache
from vsaopt.ocp.collocation import Transcription
from vsaopt.ocp.objectives import get_objective, numeric_jump_parts

INF = float("inf")

fast_sx.install()  # SX arithmetic without the overload resolution (vsaopt.core.fast_sx)


class Nlp:
    """Collects scaled variables and constraints, and (``parametric``) the NLP's
    parameters: data that enter f and g as symbols with values, so that problems that
    differ only in them share one structure (vsaopt.ocp.cache). Inside a
    ``vsaopt.ocp.cache.reusing`` scope every Nlp is parametric.

    ``structured``: the twin of a build from which vsaopt.ocp.structured takes one
    template per block of identical rows: the mesh steps and a fixed stiffness
    (``data``) are parameters too, marked ``extra`` (not parameters of the NLP itself),
    and, when the NLP itself is not parametric, the data's exact zeros stay constants
    (as they fold in the NLP), so that both have the same sparsity."""

    def __init__(self, parametric: bool = False, structured: bool = False) -> None:
        parametric = parametric or active_cache() is not None
        self.fold_zeros = structured and not parametric
        self.structured = structured
        self.p_extra: list[bool] = []  # per parameter block: a structure-only parameter
        # a work that is data, summed symbolically here but numerically in the NLP itself
        # (the two then differ by rounding): vsaopt.ocp.structured builds the NLP apart
        self.data_terms = False
        parametric = parametric or structured
        self.x, self.lbx, self.ubx, self.x0, self.layout = [], [], [], [], []
        self.g, self.lbg, self.ubg = [], [], []
        self.p, self.p0 = [], []
        self._p_nodes: set[int] = set()  # the parameters' symbols (element hashes), for is_data
        self.size = 0
        self.parametric = parametric

    def par(self, name, value, *, extra: bool = False):
        """A parameter column with the given value (or the value itself, as a DM column,
        when the NLP is not parametric)."""
        v = np.asarray(value, dtype=float).reshape(-1)
        if not self.parametric:
            return ca.DM(v.reshape(-1, 1))
        s = ca.SX.sym(f"p_{name}", v.size)
        self.p.append(s)
        self._p_nodes.update(s[i].element_hash() for i in range(v.size))
        self.p0.append(v)
        self.p_extra.append(extra or self.fold_zeros)
        if self.fold_zeros and not v.all():  # zeros fold in the NLP: here as well
            return ca.vertcat(*[s[i] if v[i] != 0 else ca.SX(0) for i in range(v.size)])
        return s

    def data(self, name, value):
        """Mesh data (steps; a fixed stiffness, which a parametric NLP takes as a
        parameter instead, vsaopt.ocp.builders) as a DM column, or in a structured twin a
        structure-only parameter (``par(..., extra=True)``)."""
        if self.structured:
            return self.par(name, value, extra=True)
        return ca.DM(np.asarray(value, dtype=float).reshape(-1, 1))

    def is_data(self, expr) -> bool:
        """True when expr depends on no decision variable (numbers, DM, parameters).
        (Setting the parameters to zero and asking whether expr folds to a constant, as
        before, took J theta_dd for data when the parameter J is zero there.) The symbols
        of an NLP are its variables and its parameters: without parameters a non-constant
        expression depends on a variable; with them, expr is data when every symbol it
        holds is a parameter (a set lookup per symbol, 5x cheaper than casadi.depends_on
        on all variables)."""
        if not isinstance(expr, ca.SX):
            return True
        if expr.is_constant():
            return True
        if not self.x:
            return True
        if not self._p_nodes:
            return False
        return all(s.element_hash() in self._p_nodes for s in ca.symvar(expr))

    def var(self, name, n, *, scale=1.0, lb=-INF, ub=INF, x0=0.0):
        s = ca.SX.sym(name, n)
        self.x.append(s)
        self.lbx.append(np.broadcast_to(np.asarray(lb, dtype=float) / scale, (n,)))
        self.ubx.append(np.broadcast_to(np.asarray(ub, dtype=float) / scale, (n,)))
        self.x0.append(np.broadcast_to(np.asarray(x0, dtype=float) / scale, (n,)))
        self.layout.append((name, self.size, n, scale))
        self.size += n
        return scale * s

    def slack_ge(self, name, w, scale):
        """s >= w, s >= 0 (s and w of the same size and scale); returns s."""
        sv = self.var(name, w.numel(), scale=scale, lb=0.0)
        self.con(sv - w, scale=scale, lb=0.0, ub=INF)
        return sv

    def slack_split(self, name, w, scale):
        """w = s+ - s-, s+- >= 0; returns (s+, s-)."""
        n = w.numel()
        sp = self.var(f"{name}_p", n, scale=scale, lb=0.0)
        sn = self.var(f"{name}_n", n, scale=scale, lb=0.0)
        self.con(sp - sn - w, scale=scale)
        return sp, sn

    def con(self, expr, *, scale=1.0, lb=0.0, ub=0.0):
        expr = vec(expr)
        n = expr.numel()
        if n == 0:
            return
        self.g.append(expr / scale)
        self.lbg.append(np.full(n, lb / scale))
        self.ubg.append(np.full(n, ub / scale))


def rate_integral(tr: Transcription, ur, h):
    """Exact integral of ur(t)^2 dt: ur piecewise constant (trapezoidal) or linear (H-S)."""
    if tr.hs:
        n = ur.numel()
        u0, u1 = ur[0 : n - 1], ur[1:n]
        return ca.sum1(h / 3 * (u0 * u0 + u0 * u1 + u1 * u1))
    return ca.sum1(h * ur * ur)


def objective_terms(nlp: Nlp, objective, p_mech, pe, ml, h, tr, p_scale, tag):
    """The objective's integral over one segment and drive, with its slacks
    (vsaopt.ocp.objectives).

    A power that is data (the serial 'output' drive along an imposed motion) needs no
    slack: its positive part is computed numerically.
    """
    obj = get_objective(objective)
    if obj.name == "net":  # signed: no slack, data or not
        return obj.interval(nlp, p_mech, pe, ml, h, tr, p_scale, tag)
    if all(isinstance(p, ca.DM) for p in [*p_mech, *pe]) or (
        nlp.p and all(nlp.is_data(p) for p in [*p_mech, *pe])
    ):
        nlp.data_terms = nlp.data_terms or nlp.fold_zeros
        return ca.sum1(tr.weighted(obj.data_interval(p_mech, pe, ml), h))
    return obj.interval(nlp, p_mech, pe, ml, h, tr, p_scale, tag)


def jump_objective(nlp: Nlp, objective, w, ml, e_scale, tag):
    """Jump works (a scalar or a column) under the objective: instantaneous, so free of
    friction and copper loss; one slack per jump (two for ``absolute``)."""
    obj = get_objective(objective)
    if obj.name == "net":
        return obj.jump(nlp, w, ml, e_scale, tag)
    if isinstance(w, ca.SX) and w.is_constant():
        w = ca.DM(w)
    if isinstance(w, ca.SX) and nlp.p and nlp.is_data(w):  # parameters only: no slack
        nlp.data_terms = nlp.data_terms or nlp.fold_zeros
        pos, neg = ca.sum1(ca.fmax(vec(w), 0.0)), ca.sum1(ca.fmax(-vec(w), 0.0))
        return obj.data_jump(pos, neg, ml)
    if isinstance(w, (ca.DM, float, int)):
        return obj.data_jump(*numeric_jump_parts(w), ml)
    return obj.jump(nlp, w, ml, e_scale, tag)
