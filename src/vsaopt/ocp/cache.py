"""Built and set-up solvers reused across problems of one structure (issue 14, item 2).

nlpsol's setup (CasADi generating the NLP's derivative functions) is a large share of a
solve (results/benchmarks/bench_ocp.md). Problems that differ only in data which are NLP
parameters (``build_problem(..., parametric=True)``: an imposed motion's samples, the
segments' inertias, a fixed stiffness's values, the rate penalty, k_start, the objective's
scale) or in bounds and initial guesses (which nlpsol takes at each call) have the same f
and g as functions of (x, p), so one nlpsol serves them all.

The key is the structure itself: a SHA-256 of the serialized CasADi function (x, p) ->
(f, g), with the solver options. Everything the expressions hold as constants (mesh,
model constants, losses, design, objective, transcription, drive form, ...) is in it, so
two problems share a solver only when nlpsol would see the same NLP: reuse gives the
same iterates as a fresh parametric build by construction (tests/test_ocp_cache.py
checks it). A parametric NLP equals the non-parametric one up to rounding (its data are
evaluated at run time instead of folded into constants): the same optima, but Ipopt's
path may differ by some iterations on the antagonistic problem. Hashing costs part of
the setup it saves (about 0.03 s of 0.13 s at N = 200, 0.06 s of 0.26 s at N = 400,
antagonistic Hermite-Simpson), and a parametric build is slower than a plain one (its
data terms are expressions): see the benchmark's sweep table for the net effect.

Scope: ``reusing(cache)`` makes every build inside it parametric (vsaopt.ocp.nlp.Nlp) and
every solve use ``cache`` (vsaopt.ocp.solve.solve), so that callers which know nothing of
the cache (vsaopt.run.runner, vsaopt.studies.optimal) reuse solvers; a sweep point runs in it when
its ``ocp.reuse_solvers`` is set (vsaopt.run.sweep_workers), with the cache of its process
(``process_cache``), kept from one point to the next. Reuse gives the same iterates as a
fresh parametric build, so a point's numbers do not depend on which points its process
solved before (workers, kills and resumes included); they differ from a non-parametric
build by rounding only (tests/test_sweep.py states and checks the tolerance).

What it pays (issue 14, item 2): a hit saves nlpsol's setup; every solve in the scope
pays the parametric build's extra operations (data no longer folded into constants, also
in each function evaluation) and the key; a point is still built (the build is also the
pass that computes its parameters, guess and bounds). build_problem makes the segments'
inertias parameters only when called with ``parametric=True`` (an Nlp made parametric by
the scope does not change that decision), so in the scope another ball mass is another
structure. Measured on whole sweeps and per sweep point: results/benchmarks/bench_ocp.md.
"""

from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

import casadi as ca


def structure_key(nlp: dict, options: dict) -> str:
    """SHA-256 of the NLP's functions (x, p) -> (f, g) and of the solver options."""
    ins = [nlp["x"]] + ([nlp["p"]] if "p" in nlp else [])
    fun = ca.Function("nlp", ins, [nlp["f"], nlp["g"]])
    h = hashlib.sha256(fun.serialize().encode())
    h.update(json.dumps(options, sort_keys=True, default=str).encode())
    return h.hexdigest()


class SolverCache:
    """nlpsol instances by structure_key, least recently used dropped past ``maxsize``."""

    def __init__(self, maxsize: int = 16) -> None:
        self.maxsize = maxsize
        self._solvers: OrderedDict[str, ca.Function] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._solvers)

    def get(self, nlp: dict, options: dict, make: Callable[[], ca.Function]) -> ca.Function:
        """The solver of this structure; ``make()`` builds it on a miss."""
        key = structure_key(nlp, options)
        if key in self._solvers:
            self.hits += 1
            self._solvers.move_to_end(key)
            return self._solvers[key]
        self.misses += 1
        solver = make()
        self._solvers[key] = solver
        if len(self._solvers) > self.maxsize:
            self._solvers.popitem(last=False)
        return solver

    def clear(self) -> None:
        self._solvers.clear()


_ACTIVE: ContextVar[SolverCache | None] = ContextVar("vsaopt_solver_cache", default=None)
_PROCESS: list[SolverCache] = []


def active_cache() -> SolverCache | None:
    """The cache of the innermost ``reusing`` scope, or None outside any."""
    return _ACTIVE.get()


@contextmanager
def reusing(cache: SolverCache | None = None) -> Iterator[SolverCache]:
    """A scope in which builds are parametric and solves reuse ``cache``'s solvers (a new
    cache when None); yields the cache."""
    cache = SolverCache() if cache is None else cache
    token = _ACTIVE.set(cache)
    try:
        yield cache
    finally:
        _ACTIVE.reset(token)


#: Solvers a process keeps: a sweep point's structures (a baseline and an optimum per
#: design, the optimum cold and warm-started) fit, and an N = 400 solver is tens of MB.
PROCESS_CACHE_SIZE = 8


def process_cache() -> SolverCache:
    """This process's cache (one per sweep worker process, kept across its points)."""
    if not _PROCESS:
        _PROCESS.append(SolverCache(maxsize=PROCESS_CACHE_SIZE))
    return _PROCESS[0]
