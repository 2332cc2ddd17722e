"""The NLP's derivatives by structure: one template per block of identical rows (issue 14).

nlpsol's setup differentiates the whole SX NLP (its Jacobian and the Hessian of the
Lagrangian), a large share of a solve. The NLP is many copies of a few small pieces: a
constraint block (one ``Nlp.con``) repeats one expression per point or interval, the
objective is a sum of per-interval terms. Here every constraint row and objective term
is matched to a *template*, a small SX Function of its own variables and data, which is
differentiated once; the templates' Jacobians and Hessians are evaluated with ``map``
over their rows and scattered into the global sparsity by constant sparse matrices.
The result is three Functions, nlpsol's ``grad_f``, ``jac_g`` and ``hess_lag`` options.

The physics is not rewritten: the templates are cut out of a *twin* build of the same
problem (vsaopt.ocp.builders, ``Nlp(structured=True)``) in which every datum that varies
from row to row (an imposed motion's samples, the mesh steps, a fixed stiffness) is a
parameter, so that rows of one block differ only in which variables and parameters they
read. How a template is found: rows with as many variables and parameters are
candidates; the first row's expression,
restricted to its own variables and parameters, is the template; it is evaluated on the
other candidates at two random points near the guess and kept for the rows it
reproduces (to 1e-9 relative); the others get further templates. A row that matches
no other is its own template, so every NLP is covered; irregular blocks (boundary
conditions, jumps, the end-state energies) merely cost one small template each.

The values f and g stay those of the NLP itself (today's expressions); only the
derivatives come from the templates: equal to CasADi's to rounding
(tests/test_ocp_structured.py). Entries of the twin that are structurally non-zero but
not in the NLP (a datum that is exactly zero folds in the NLP) cannot arise for data:
the twin keeps the data's zeros as constants (``Nlp.fold_zeros``); a sparsity that
still differs from the NLP's is refused (``TwinMismatch``) and the solve falls back to
nlpsol's own derivatives.

Rows evaluated together: rows (and objective terms) nonlinear in the same variables form
a *cluster* (the six slack rows of one interval, nonlinear in its three k), whose common
subexpressions are computed once; clusters of one shape share a Function. The NLP itself
comes from the twin with its structure-only parameters replaced by their values (the
same operations on the same numbers: f and g bit for bit), except where the NLP sums
works that are data numerically (then it is built apart, one more build).

Opt-in (``build_problem(..., structured=True)``, or the ``structured_derivatives()``
scope; DEFAULT False): equivalent (tests/test_ocp_structured.py: 134 problems, every
design, transcription, objective, stiffness mode, drive form, with and without losses,
the realizability limits, motor inertia, a free motion, parametric builds; derivatives
to 1e-10 of each matrix's largest entry, in practice 1e-15; Ipopt's iterations equal in
123 of the 128 grid cases, the other 5 reaching the same optimum to 8e-13) but not
faster. Measured (tests/benchmarks/bench_ocp.py, antagonistic Hermite-Simpson N = 400,
this machine): nlpsol's setup 0.28 -> 0.012 s, but build 0.09 -> 0.44 s (the twin build
~0.17 s, splitting the objective ~0.09 s, finding templates and clusters ~0.17 s,
assembling ~0.06 s) and the derivative evaluations cost more than CasADi's (the clusters
share less than the whole-NLP graph: solve 0.83 -> 0.90 s); total 1.23 -> 1.35 s.
Not used with ``jit`` (make_solver then keeps nlpsol's own).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from vsaopt.core.fast_sx import vec

#: Relative agreement of a template with a row at the random points (the same
#: expression on the same numbers agrees exactly; a different one by far more).
MATCH_RTOL = 1e-9
#: Options of the cluster derivative Functions: common subexpressions computed once.
CSE = {"cse": True}
#: Relative size of the random perturbation of the guess at which templates are checked.
PROBE_SCALE = 1e-2


class TwinMismatch(RuntimeError):
    """The twin build is not the NLP with parameters (sizes, values or sparsity differ)."""


@dataclass
class _Template:
    """One template: its Function and the rows (global indices) it stands for."""

    fun: ca.Function  # (x_local[d], p_local[e]) -> value
    rows: np.ndarray  # rows of g (or terms of f)
    xdeps: np.ndarray  # (n, d) global variable indices of each row
    pdeps: np.ndarray  # (n, e) twin parameter indices of each row


def objective_terms(f: ca.SX, p_hashes: set) -> ca.SX:
    """f as a column of scalar terms whose sum it is: sums, differences and negations are
    split, products and quotients by a constant or a parameter distributed (the factors
    multiplied in one vectorised step, not per term)."""
    leaves, facs, stack = [], [], [(f, ())]
    const, param = ca.OP_CONST, ca.OP_PARAMETER
    while stack:
        e, fac = stack.pop()
        op = e.op()
        if op == const:
            continue
        if op in (ca.OP_ADD, ca.OP_SUB):
            stack.append((e.dep(0), fac))
            stack.append((e.dep(1), (*fac, (-1.0, ca.OP_MUL)) if op == ca.OP_SUB else fac))
            continue
        if op == ca.OP_NEG:
            stack.append((e.dep(0), (*fac, (-1.0, ca.OP_MUL))))
            continue
        if op in (ca.OP_MUL, ca.OP_DIV):
            a, b = e.dep(0), e.dep(1)
            if _factor(b, p_hashes, const, param):
                stack.append((a, (*fac, (b, op))))
                continue
            if op == ca.OP_MUL and _factor(a, p_hashes, const, param):
                stack.append((b, (*fac, (a, op))))
                continue
        leaves.append(e)
        facs.append(fac)
    if not leaves:
        return ca.SX(0, 1)
    weight = ca.SX.ones(len(leaves))
    for j in range(max(len(fc) for fc in facs)):
        for kind in (ca.OP_MUL, ca.OP_DIV):
            col = [fc[j][0] if len(fc) > j and fc[j][1] == kind else 1.0 for fc in facs]
            if any(not isinstance(c, float) or c != 1.0 for c in col):
                col = ca.vertcat(*[ca.SX(c) if isinstance(c, float) else c for c in col])
                weight = weight * col if kind == ca.OP_MUL else weight / col
    return weight * ca.vertcat(*leaves)


def _factor(e: ca.SX, p_hashes: set, const: int, param: int) -> bool:
    """A constant or a parameter (no decision variable)."""
    op = e.op()
    return op == const or (op == param and e.element_hash() in p_hashes)


def _rows_deps(sp: ca.Sparsity) -> tuple[np.ndarray, np.ndarray]:
    """Row pointers and sorted column indices of each row of a sparsity."""
    t = sp.T
    return np.asarray(t.colind(), dtype=np.int64), np.asarray(t.row(), dtype=np.int64)


def _deps_matrix(ptr: np.ndarray, cols: np.ndarray, rows: np.ndarray, d: int) -> np.ndarray:
    """(len(rows), d) matrix of the (sorted) dependencies of rows that all have d."""
    if d == 0:
        return np.zeros((rows.size, 0), dtype=np.int64)
    return cols[ptr[rows][:, None] + np.arange(d)[None, :]]


def find_templates(exprs: ca.SX, x: ca.SX, p: ca.SX, probes: list, refs: list) -> list[_Template]:
    """Templates for the rows of ``exprs`` (a column); probes are (x, p) values and refs
    the rows' values there. Candidates of a template: the rows with as many variables
    and parameters (of any block: segments' blocks alike share their templates)."""
    xptr, xcols = _rows_deps(ca.jacobian_sparsity(exprs, x))
    pptr, pcols = _rows_deps(ca.jacobian_sparsity(exprs, p))
    nd, npd = np.diff(xptr), np.diff(pptr)
    key = np.stack([nd, npd], axis=1)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    order = np.argsort(inv, kind="stable")
    bounds = np.flatnonzero(np.diff(inv[order])) + 1
    out = []
    for group in np.split(order, bounds):
        d, e = int(nd[group[0]]), int(npd[group[0]])
        if d == 0:  # no decision variable: no derivative
            continue
        xd = _deps_matrix(xptr, xcols, group, d)
        pd = _deps_matrix(pptr, pcols, group, e)
        rem = np.arange(group.size)
        while rem.size:
            r0 = rem[0]
            row = int(group[r0])
            fun = ca.Function("row", [x[xd[r0].tolist()], p[pd[r0].tolist()]], [exprs[row]])
            ok = np.ones(rem.size, dtype=bool)
            fm = fun.map(int(rem.size))
            for (xv, pv), ref in zip(probes, refs, strict=True):
                val = np.asarray(fm(xv[xd[rem]].T, pv[pd[rem]].T)).ravel()
                r = ref[group[rem]]
                ok &= np.abs(val - r) <= MATCH_RTOL * np.maximum(1.0, np.abs(r))
            ok[0] = True  # the row is its own template (whatever a probe gives)
            out.append(_Template(fun, group[rem[ok]], xd[rem[ok]], pd[rem[ok]]))
            rem = rem[~ok]
    return out


def _nonlinear(t: _Template) -> np.ndarray:
    """Local indices of the variables a template is nonlinear in (its Hessian's)."""
    d, e = t.xdeps.shape[1], t.pdeps.shape[1]
    xs, ps = ca.SX.sym("x", d), ca.SX.sym("p", e)
    hs = ca.hessian(t.fun(xs, ps), xs)[0].sparsity()
    return np.unique(np.asarray(hs.get_triplet()[0], dtype=np.int64))


@dataclass
class _Cluster:
    """Rows (items of g and f) evaluated together: those nonlinear in the same variables
    (their common subexpressions computed once), a linear row alone; ``items`` (n, c),
    ``xu`` (n, u) and ``pv`` (n, v) for the n clusters of one shape."""

    fun: ca.Function  # (x_u[u], p_v[v]) -> values[c]
    items: np.ndarray
    xu: np.ndarray
    pv: np.ndarray


def find_clusters(exprs: ca.SX, temps: list[_Template], x: ca.SX, p: ca.SX) -> list[_Cluster]:
    """Clusters of the items of ``exprs`` from their templates: items nonlinear in the
    same variables form one cluster; clusters of the same shape (the same templates,
    reading the same positions of their union of variables and parameters) share one
    Function, cut from the first one's rows."""
    tid_of, xd_of, pd_of, key_of = {}, {}, {}, {}
    for tid, t in enumerate(temps):
        nl = _nonlinear(t)
        rows, xd, pd = t.rows.tolist(), t.xdeps.tolist(), t.pdeps.tolist()
        keys = t.xdeps[:, nl].tolist() if nl.size else None
        for j, item in enumerate(rows):
            tid_of[item], xd_of[item], pd_of[item] = tid, xd[j], pd[j]
            key_of[item] = tuple(keys[j]) if keys is not None else ("linear", item)
    groups: dict = {}
    for item in sorted(key_of):
        groups.setdefault(key_of[item], []).append(item)
    shapes: dict = {}
    for items in groups.values():
        xu = sorted({v for i in items for v in xd_of[i]})
        pv = sorted({v for i in items for v in pd_of[i]})
        xpos, ppos = {v: k for k, v in enumerate(xu)}, {v: k for k, v in enumerate(pv)}
        sig = (
            tuple(tid_of[i] for i in items),
            len(xu),
            len(pv),
            tuple(xpos[v] for i in items for v in xd_of[i]),
            tuple(ppos[v] for i in items for v in pd_of[i]),
        )
        shapes.setdefault(sig, []).append((items, xu, pv))
    out = []
    for members in shapes.values():
        items, xu, pv = members[0]
        vals = ca.vertcat(*[exprs[i] for i in items])
        fun = ca.Function("cluster", [x[xu], p[pv]], [vals])
        out.append(
            _Cluster(
                fun,
                np.array([m[0] for m in members], dtype=np.int64),
                np.array([m[1] for m in members], dtype=np.int64).reshape(len(members), -1),
                np.array([m[2] for m in members], dtype=np.int64).reshape(len(members), -1),
            )
        )
    return out


def _derivative_funs(c: _Cluster, ng: int) -> tuple:
    """A cluster's Functions of its Jacobian nonzeros of g rows, of f terms, and of its
    lam-weighted triu-Hessian nonzeros, with the local (rows, cols) of each."""
    u, v, nc = c.xu.shape[1], c.pv.shape[1], c.items.shape[1]
    xs, ps, lam = ca.SX.sym("x", u), ca.SX.sym("p", v), ca.SX.sym("lam", nc)
    val = c.fun(xs, ps)
    jac = ca.jacobian(val, xs)
    hes = ca.triu(ca.hessian(ca.dot(lam, val), xs)[0])
    jr, jc = (np.asarray(a, dtype=np.int64) for a in jac.sparsity().get_triplet())
    nz = jac.nonzeros()
    of_g = c.items[0, jr] < ng  # the cluster's shape: its items are rows or terms alike
    parts = []
    for sel in (of_g, ~of_g):
        idx = np.flatnonzero(sel).tolist()
        f = ca.Function("cluster_jac", [xs, ps], [ca.vertcat(*[nz[i] for i in idx])], CSE)
        parts.append((f, jr[sel], jc[sel]))
    fh = ca.Function("cluster_hess", [xs, ps, lam], [ca.vertcat(*hes.nonzeros())], CSE)
    hr, hc = hes.sparsity().get_triplet()
    return parts, (fh, np.asarray(hr, dtype=np.int64), np.asarray(hc, dtype=np.int64))


def _gather(v, idx: np.ndarray):
    """v[idx] as a (d, n) matrix for idx of shape (n, d)."""
    n, d = idx.shape
    if d == 0:
        return ca.DM(0, n) if isinstance(v, ca.DM) else ca.MX(0, n)
    return ca.reshape(v[idx.ravel().tolist()], d, n)


def _scatter(keys: np.ndarray, pos: np.ndarray, values, nrow: int, ncol: int):
    """Sum values[pos] into the entries keys (col * nrow + row): the sparsity and its
    nonzeros (None without entries)."""
    if keys.size == 0:
        return ca.Sparsity(nrow, ncol), None
    uniq, inv = np.unique(keys, return_inverse=True)
    sp = ca.Sparsity.triplet(nrow, ncol, (uniq % nrow).tolist(), (uniq // nrow).tolist())
    a = ca.Sparsity.triplet(uniq.size, values.numel(), inv.ravel().tolist(), pos.tolist())
    return sp, ca.mtimes(ca.DM(a, 1.0), values)


def _arange(a: np.ndarray) -> np.ndarray:
    return np.arange(a.size)


def _out(sp: ca.Sparsity, nz):
    return ca.MX(sp) if nz is None else ca.MX(sp, nz)


def derivative_functions(plain: dict, twin: dict, p_map, twin_p0: np.ndarray, x0) -> dict:
    """nlpsol's grad_f, jac_g and hess_lag for the NLP ``plain`` (x [, p], f, g) from the
    twin build (same x layout and g rows; its parameters p_twin are the plain NLP's
    parameters where ``p_map`` >= 0 (their index) and ``twin_p0`` elsewhere)."""
    xt, pt, gt = twin["x"], twin["p"], twin["g"]
    nx, ng = xt.numel(), gt.numel()
    p_hashes = {e.element_hash() for e in pt.nonzeros()}
    items = ca.vertcat(gt, objective_terms(twin["f"], p_hashes))  # g rows, then f terms
    rng = np.random.default_rng(0)
    x0 = np.asarray(x0, dtype=float)
    probes = [
        (
            x0 * (1 + PROBE_SCALE * rng.standard_normal(nx))
            + PROBE_SCALE * rng.standard_normal(nx),
            twin_p0,
        )
        for _ in range(2)
    ]
    ev = ca.Function("twin", [xt, pt], [items])
    refs = [np.asarray(ev(xv, pv)).ravel() for xv, pv in probes]
    temps = find_templates(items, xt, pt, probes, refs)
    clusters = find_clusters(items, temps, xt, pt)
    return _assemble(plain, clusters, p_map, twin_p0, nx, ng)


def _assemble(plain: dict, clusters: list[_Cluster], p_map, twin_p0, nx: int, ng: int) -> dict:
    """The three MX Functions: gather, mapped cluster derivatives, constant scatter."""
    x = ca.MX.sym("x", nx)
    npl = plain["p"].numel() if "p" in plain else 0
    p = ca.MX.sym("p", npl)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    if npl:
        full = ca.vertcat(p, ca.DM(twin_p0))
        p_tw = full[np.where(p_map >= 0, p_map, npl + np.arange(p_map.size)).tolist()]
    else:
        p_tw = ca.DM(twin_p0)
    lam_all = ca.vertcat(lam_g, lam_f)  # an objective term's multiplier is lam_f
    parts: dict = {"g": ([], [], []), "f": ([], [], []), "h": ([], [], [])}
    for c in clusters:
        jparts, (fh, hr, hc) = _derivative_funs(c, ng)
        n = c.items.shape[0]
        xa, pa = _gather(x, c.xu), _gather(p_tw, c.pv)
        # vec of a (nz, n) map output is column-major: one cluster's entries together,
        # as the keys below, ravelled row by row
        for kind, (fj, jr, jc) in zip("gf", jparts, strict=True):
            if jr.size:
                parts[kind][0].append(vec(fj.map(n)(xa, pa)))
                parts[kind][1].append(c.items[:, jr].ravel())
                parts[kind][2].append(c.xu[:, jc].ravel())
        if hr.size:
            lam = _gather(lam_all, np.minimum(c.items, ng))
            parts["h"][0].append(vec(fh.map(n)(xa, pa, lam)))
            parts["h"][1].append(c.xu[:, hr].ravel())
            parts["h"][2].append(c.xu[:, hc].ravel())
    vals, rows, cols = {}, {}, {}
    for kind, (v, r, cl) in parts.items():
        vals[kind] = ca.vertcat(*v) if v else ca.MX(0, 1)
        rows[kind] = np.concatenate(r) if r else np.zeros(0, np.int64)
        cols[kind] = np.concatenate(cl) if cl else np.zeros(0, np.int64)
    sp_j, nz_j = _scatter(cols["g"] * ng + rows["g"], _arange(rows["g"]), vals["g"], ng, nx)
    sp_g, nz_g = _scatter(cols["f"], _arange(rows["f"]), vals["f"], nx, 1)
    sp_h, nz_h = _scatter(cols["h"] * nx + rows["h"], _arange(rows["h"]), vals["h"], nx, nx)
    ins = [plain["x"]] + ([plain["p"]] if "p" in plain else [])
    # f and g apart: a call computes all of a Function's outputs
    args = [x, p] if npl else [x]
    f_val = ca.Function("plain_f", ins, [plain["f"]])(*args)
    g_val = ca.Function("plain_g", ins, [plain["g"]])(*args)
    io = ["x", "p"]
    return {
        "grad_f": ca.Function(
            "nlp_grad_f", [x, p], [f_val, ca.densify(_out(sp_g, nz_g))], io, ["f", "grad_f_x"]
        ),
        "jac_g": ca.Function("nlp_jac_g", [x, p], [g_val, _out(sp_j, nz_j)], io, ["g", "jac_g_x"]),
        "hess_lag": ca.Function(
            "nlp_hess_l",
            [x, p, lam_f, lam_g],
            [_out(sp_h, nz_h)],
            [*io, "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        ),
    }


_SCOPE: ContextVar[bool | None] = ContextVar("vsaopt_structured", default=None)
#: Whether builds take the structured derivatives when neither asked nor in a scope.
DEFAULT = False


def wanted(structured: bool | None) -> bool:
    """build_problem's ``structured``: as given, else the scope's, else DEFAULT."""
    if structured is not None:
        return structured
    scope = _SCOPE.get()
    return DEFAULT if scope is None else scope


@contextmanager
def structured_derivatives(on: bool = True) -> Iterator[None]:
    """A scope in which build_problem builds (``on``) or does not build the structured
    derivatives unless told otherwise."""
    token = _SCOPE.set(on)
    try:
        yield
    finally:
        _SCOPE.reset(token)


def build(make_twin: Callable, make_plain: Callable):
    """The BuiltProblem with ``derivatives``: the twin ``make_twin()`` builds with its
    structure-only parameters replaced by their values (the NLP of ``make_plain()``, the
    same operations on the same numbers: tests/test_ocp_structured.py checks f and g
    bit for bit; where the NLP sums works that are data numerically, ``make_plain()``
    itself) and the derivatives from the twin. On a TwinMismatch: ``make_plain()``
    without them (nlpsol's own), the reason in ``static['structured']``."""
    twin = make_twin()
    try:
        # a twin that sums data works symbolically is the NLP up to rounding: build it
        built = _plain_of(twin) if twin.static["twin_exact"] else make_plain()
        if twin.layout != built.layout or twin.lbg.size != built.lbg.size:
            raise TwinMismatch("the twin build's layout differs from the NLP's")
        extra = twin.static["twin_p_extra"]
        p0 = np.asarray(twin.p, dtype=float)
        p_map = np.full(extra.size, -1)
        if "p" in built.nlp:  # the NLP's own parameters, in order
            p_map = np.where(extra, -1, np.cumsum(~extra) - 1)
        built.derivatives = derivative_functions(built.nlp, twin.nlp, p_map, p0, built.x0)
        built.static["structured"] = "structured"
    except TwinMismatch as exc:
        built = make_plain()
        built.static["structured"] = f"fallback: {exc}"
    return built


def _plain_of(twin):
    """The NLP of a twin: its structure-only parameters (all, when the NLP is not
    parametric) replaced by their values."""
    extra = twin.static["twin_p_extra"]
    if not twin.static["twin_parametric"]:
        extra = np.ones_like(extra)
    pt, pv = twin.nlp["p"], np.asarray(twin.p, dtype=float)
    ex, keep = np.flatnonzero(extra).tolist(), np.flatnonzero(~extra).tolist()
    sym, val = pt[ex], ca.DM(pv[ex])
    f, g = ca.substitute([twin.nlp["f"], twin.nlp["g"]], [sym], [val])
    nlp = {"x": twin.nlp["x"], "f": f, "g": g}
    if keep:
        nlp["p"] = pt[keep]
    static = dict(twin.static)
    return replace(twin, nlp=nlp, p=pv[keep], static=static, output_subs=(sym, val), _outputs=None)
