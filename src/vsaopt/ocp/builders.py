"""NLP builders: the paper's physics on a collocation mesh, as CasADi SX.

The physics is *not* rewritten here: every relation comes from vsaopt.physics.actuators
(eqs. (1)-(19)) and vsaopt.physics.spring; this module only places it on the collocation points
of a transcription (vsaopt.ocp.collocation) and adds variables, constraints and
objectives. Each design's drives are in vsaopt.ocp.drives, the powers, works and their
objective terms in vsaopt.ocp.works; ``build_problem`` strings them together.

Problem (per design; motion imposed or free, stiffness fixed or free)
--------------------------------------------------------------------
Link: theta, theta_d, theta_dd at every collocation point, either data from the
Trajectory (imposed motion) or variables (free throw: theta, theta_d differential states
with theta' = theta_d, theta_d' = a, a algebraic). The inertia is J_before on segments
before the release and J_after after it (Section IV); theta and theta_d are continuous
across the release node.

Stiffness: k_tors at every point, either data (fixed profile; one-sided limits at its
steps, which the mesh places on duplicated nodes) or a differential state with rate
control k' = u, k in [k_min, k_max], |u| <= rate_max, continuous across segments.

Antagonistic (Section III.A): drive positions q1, q2 [mm] are algebraic variables at
every point with the link equation (7), J theta_dd + r (F1 - F2) = 0, and the stiffness
equation (6), k_tors(q1, q2) = k, as equality constraints. Drive powers (20), (21):
P_i = F_i q_i'. Ipopt thus solves eqs. (6)-(7) instead of using their closed-form
inverse (8)-(9), which vsaopt.closed_form.evaluate uses: an independent check.

Serial (Section III.B): the preload x [mm] is an algebraic variable with eq. (15),
2 k(x) r^2 = k; tuning power (23) P_tune = F_tune x' with F_tune from eq. (13). Drive
torque T = J theta_dd (eq. (12)); drive power (24) either T theta_out' (``serial_drive=
'output'``, the paper's massless form, used for Table III) or T theta_in' with theta_in
an algebraic variable satisfying eq. (10), k (theta_in - theta_out) = T (``'input'``).

With ``OcpSpec.drives='eliminated'`` the drive positions are instead the closed-form
expressions of eqs. (8)-(9) (antagonistic) and (19), theta_in = theta_out + T/k (serial)
in the NLP's stiffness variables: a smaller NLP, used by the optimal-stiffness runs.

In the serial 'input' form the tuning drive also works against the deflected springs
when k changes: its power gets the reaction -T^2/2 d(1/k)/dt (vsaopt.closed_form.evaluate does the
same), without which that form is not conservative.

Drive velocities q' are the derivatives of the transcription's interpolant of q
(collocation.Transcription.rates). Work per interval is the transcription's quadrature
of P. At a duplicated node a drive position may jump (a stiffness step, or a jump of
the torque at the release); its work is counted with Model.tuning_work_convention
(vsaopt.core.energy.jump_work), ``exact`` being the spring-energy difference, as in
vsaopt.closed_form.evaluate.

Objectives (vsaopt.core.energy names): ``net`` = sum of the works; ``positive`` = quadrature
of slacks s >= P, s >= 0 per drive and quadrature point; ``absolute`` = quadrature of
s+ + s- with P = s+ - s-, s+-, >= 0; ``electrical`` = quadrature of (1 - eta) s + eta P_e
with s >= P_e, s >= 0 (vsaopt.physics.losses). Jump works get the same treatment with one
slack (two for absolute) per drive and jump.

Decision vector (scaled to order one; physical = scale * NLP variable), in this order,
segment by segment: [theta (rad), theta_d (10 rad/s), a (1000 rad/s^2)] (free motion
only), [k (100 Nm/rad), u (10^4 Nm/rad/s)] (free stiffness only), drive variables
(q1, q2 [mm] | x [mm], theta_in [rad]; not with drives='eliminated'), power slacks
(1e4 W antagonistic, 1e3 W serial; one per drive and quadrature point, two for
``absolute``); then jump slacks (1e2 / 1e1 J). ``BuiltProblem.layout`` lists (name,
offset, size, scale) of every block. Constraints are scaled likewise (Nm by 100, k by
100, slack rows by the power scale). The objective is divided by |f(x0)|.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from vsaopt.core.errors import InputError
from vsaopt.core.fast_sx import vec
from vsaopt.ocp.collocation import Transcription, column
from vsaopt.ocp.drives import torque_jump
from vsaopt.ocp.mesh import Mesh, build_mesh
from vsaopt.ocp.nlp import Nlp, rate_integral
from vsaopt.ocp.objectives import get_objective
from vsaopt.ocp.specs import (
    DESIGNS,
    OBJECTIVES,
    BuiltProblem,
    FreeMotionSpec,
    OcpSpec,
    StiffnessSpec,
)
from vsaopt.ocp.works import impulse_terms, jump_terms, segment_terms, velocity_continuity
from vsaopt.physics.designs import get_design
from vsaopt.physics.losses import ActuatorLosses
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.physics.trajectory import Trajectory

__all__ = [
    "DESIGNS",
    "OBJECTIVES",
    "BuiltProblem",
    "FreeMotionSpec",
    "OcpSpec",
    "StiffnessSpec",
    "build_problem",
    "default_mesh",
]


def _seg_data(traj, mesh, tr: Transcription, model: Model, profile):
    """Per segment: points, h, J, trajectory data and profile k (one-sided at the start)."""
    body = model.body
    out = []
    for nodes in mesh.segments:
        pts = tr.points(nodes)
        th, om, al = traj.sample(pts, "left")
        th0, om0, al0 = traj.sample(pts[:1], "right")
        th[0], om[0], al[0] = th0[0], om0[0], al0[0]
        mid = 0.5 * (nodes[0] + nodes[-1])
        j = body.j_after if mid > traj.release_time else body.j_before
        if profile is not None:
            k = profile.value(pts, "left")
            k[0] = profile.value(pts[:1], "right")[0]
        else:
            k = None
        out.append(
            {
                "nodes": nodes,
                "pts": pts,
                "h": np.diff(nodes),
                "J": j,
                "theta": th,
                "theta_d": om,
                "theta_dd": al,
                "k": k,
            }
        )
    return out


def _power_scale(design: str) -> tuple[float, float]:
    """(power [W], energy [J]) scales of the slacks (the design's; antagonistic ~1e4 W)."""
    return get_design(design).ocp_scales


def _check_inertia(losses: ActuatorLosses, tr: Transcription, profile, fixed: bool) -> None:
    """Motor inertia needs an acceleration inside intervals and no stiffness step."""
    if not losses.has_inertia:
        return
    tr.require_acceleration()
    if fixed and profile.steps:
        raise ValueError(
            "motor inertia needs a continuous stiffness: a step moves the drives "
            "instantly (infinite force); ramp the profile (vsaopt.physics.stiffness.ramped)"
        )


def _steps(nlp: Nlp, sd: dict, si: int):
    """The segment's interval lengths h (one column per segment and NLP)."""
    if "h_col" not in sd or sd["h_col"][0] is not nlp:
        sd["h_col"] = (nlp, nlp.data(f"h{si}", sd["h"]))
    return sd["h_col"][1]


def _link(nlp: Nlp, tr: Transcription, sd: dict, si: int, motion, prev) -> tuple:
    """theta, theta_d, theta_dd at the points: data, or free-throw states and control."""
    if motion is None:
        if nlp.parametric:  # the trajectory's samples as parameters
            return tuple(nlp.par(f"{k}{si}", sd[k]) for k in ("theta", "theta_d", "theta_dd"))
        return tuple(column(sd[k]) for k in ("theta", "theta_d", "theta_dd"))
    npt, h = sd["pts"].size, _steps(nlp, sd, si)
    th = nlp.var(
        f"theta{si}", npt, scale=1.0, lb=motion.theta_min, ub=motion.theta_max, x0=sd["theta"]
    )
    om = nlp.var(f"theta_d{si}", npt, scale=10.0, x0=sd["theta_d"])
    al = nlp.var(
        f"a{si}", npt, scale=1e3, lb=-motion.accel_max, ub=motion.accel_max, x0=sd["theta_dd"]
    )
    for d in tr.defects(th, om, h):
        nlp.con(d, scale=1e-2)
    for d in tr.defects(om, al, h):
        nlp.con(d, scale=1.0)
    if prev is not None:
        nlp.con(th[0] - prev["theta"], scale=1e-2)
        nlp.con(om[0] - prev["theta_d"], scale=1.0)
    return th, om, al


def _stiffness(nlp: Nlp, tr: Transcription, sd: dict, si: int, st: StiffnessSpec, prev, out):
    """k at the points and its rate penalty: data (fixed) or a state with rate control."""
    if st.mode == "fixed":  # data: a parameter of a parametric NLP (vsaopt.ocp.cache)
        if nlp.parametric:
            return nlp.par(f"k_fixed{si}", sd["k"]), 0
        return nlp.data(f"k_fixed{si}", sd["k"]), 0
    npt, h = sd["pts"].size, _steps(nlp, sd, si)
    k = nlp.var(
        f"k{si}",
        npt,
        scale=100.0,
        lb=st.k_min,
        ub=st.k_max,
        x0=np.clip(sd["k"], st.k_min, st.k_max),
    )
    u = nlp.var(
        f"u{si}", tr.n_controls(h.numel()), scale=1e4, lb=-st.rate_max, ub=st.rate_max, x0=0.0
    )
    for d in tr.control_defects(k, u, h):
        nlp.con(d, scale=1.0)
    if nlp.parametric:  # the same operations on parameters (vsaopt.ocp.cache)
        weight, rate_max = (
            nlp.par(f"rate_penalty{si}", st.rate_penalty),
            nlp.par(f"rate_max{si}", st.rate_max),
        )
    else:
        weight, rate_max = st.rate_penalty, st.rate_max
    penalty = weight * rate_integral(tr, u / rate_max, h) if st.rate_penalty else 0
    if prev is not None:
        nlp.con(k[0] - prev["k"], scale=1.0)
    elif st.k_start is not None:
        k_start = nlp.par("k_start", st.k_start) if nlp.parametric else st.k_start
        nlp.con(k[0] - k_start, scale=100.0)
    out("u", u)
    return k, penalty


def _torque_continuity(nlp: Nlp, left: dict, right: dict, spec: OcpSpec) -> None:
    """With motor inertia the drives cannot jump, so neither can the torque they hold
    (antagonistic; serial 'input' form) at a duplicated node such as the release: data
    that jump are refused, a free motion gets J- a- = J+ a+ as a constraint."""
    if spec.motion is not None:
        t_l, t_r = torque_jump(left, right)
        nlp.con(t_r - t_l, scale=100.0)
        return
    # the motion is data (numbers, also when the NLP holds it as parameters)
    t_l = left["J"] * float(left["theta_dd"][-1])
    jump = float(right["J"] * float(right["theta_dd"][0]) - t_l)
    if abs(jump) > 1e-6 * max(1.0, abs(float(t_l))):
        raise InputError(
            f"the joint torque J*theta_dd jumps by {jump:.4g} Nm at t = "
            f"{float(left['nodes'][-1]):.6g} s (release): with motor inertia "
            "(losses.inertia_*) the drives cannot follow; give a motion whose torque is "
            "continuous there"
        )


def _release_index(segs: list, traj: Trajectory) -> list[int]:
    """Indices of the segments starting at the release."""
    return [i for i, s in enumerate(segs) if abs(s["nodes"][0] - traj.release_time) < 1e-12]


def _free_motion_conditions(nlp: Nlp, segs: list, mo: FreeMotionSpec, traj) -> None:
    """Rest in the loading posture at t_start, release speed, rest at t_end. Rest is
    theta_d = 0 and theta_dd = 0 (no net torque): with theta_dd(t_start) free the springs
    could start wound up, holding energy no motor paid for (as the human throw does not:
    its theta_dd is 0 at both ends)."""
    first, last = segs[0]["sx"], segs[-1]["sx"]
    nlp.con(vec(first["th"])[0] - mo.theta_start, scale=1e-2)
    nlp.con(vec(first["om"])[0], scale=1.0)
    nlp.con(vec(last["om"])[-1], scale=1.0)
    if mo.rest_accel:
        nlp.con(vec(first["al"])[0], scale=1e3)
        nlp.con(vec(last["al"])[-1], scale=1e3)
    ir = _release_index(segs, traj)
    nlp.con(vec(segs[ir[0]]["sx"]["om"])[0] - mo.release_speed, scale=1.0)


def _energies(spec: OcpSpec, segs, model: Model, traj) -> dict:
    """Terms of the energy balance as SX scalars [J]: link KE change, ball, springs."""
    first, last = segs[0]["sx"], segs[-1]["sx"]
    om0, om1 = vec(first["om"])[0], vec(last["om"])[-1]
    d_ke = 0.5 * segs[-1]["J"] * om1**2 - 0.5 * segs[0]["J"] * om0**2
    ir = _release_index(segs, traj)
    om_r = vec(segs[ir[0]]["sx"]["om"])[0] if ir else 0.0 * om0
    return {
        "E_link_ke_change": d_ke,
        "E_ball": 0.5 * model.body.j_ball * om_r**2,
        "E_spring_change": get_design(spec.design).ocp_spring_energy(last, -1, model)
        - get_design(spec.design).ocp_spring_energy(first, 0, model),
    }


def default_mesh(spec: OcpSpec, traj: Trajectory, profile: StiffnessProfile) -> Mesh:
    """Nodes on the release (and on the steps of a fixed profile), soft on events/corners."""
    fixed = spec.stiffness.mode == "fixed"
    hard = [traj.release_time, *(profile.steps if fixed else ())]
    soft = [] if spec.motion is not None else list(traj.events.values())
    soft += list(profile.corners if fixed else profile.times[1:-1])
    return build_mesh(traj.t_start, traj.t_end, spec.n, hard=hard, soft=soft, refine=spec.refine)


def build_problem(
    spec: OcpSpec,
    traj: Trajectory,
    model: Model,
    *,
    profile: StiffnessProfile | None = None,
    mesh: Mesh | None = None,
    parametric: bool = False,
    structured: bool | None = None,
) -> BuiltProblem:
    """Build the NLP of ``spec`` (see module docstring for the layout).

    ``profile`` is the fixed stiffness (mode 'fixed') or the initial guess (mode 'free');
    its steps become hard mesh breakpoints when fixed. ``parametric``: the data that do
    not change the NLP's structure enter f and g as NLP parameters (``nlp['p']``, values
    ``BuiltProblem.p``): an imposed motion's samples, the segments' inertias (drives
    eliminated), a fixed stiffness's values, the rate penalty's weight and rate bound,
    k_start and the objective's scale. Problems differing only in them then share one
    solver (vsaopt.ocp.cache); everything else (mesh, model constants, losses, spec)
    stays a constant of the expressions, so a change of it is a different structure.

    ``structured`` (None: vsaopt.ocp.structured's scope or default): also build the
    NLP's derivatives by structure (``BuiltProblem.derivatives``, nlpsol's grad_f,
    jac_g and hess_lag) from a twin build in which the data are parameters.
    """
    t0 = time.perf_counter()
    if profile is None:
        raise ValueError("build_problem needs a stiffness profile (fixed value or guess)")
    mesh = mesh or default_mesh(spec, traj, profile)
    from vsaopt.ocp import structured as structured_mod

    def make(twin: bool) -> BuiltProblem:
        return _build(spec, traj, model, profile, mesh, parametric, twin=twin)

    if structured_mod.wanted(structured):
        built = structured_mod.build(lambda: make(True), lambda: make(False))
    else:
        built = make(False)
    built.build_time_s = time.perf_counter() - t0
    return built


def _build(spec, traj, model, profile, mesh, parametric: bool, twin: bool) -> BuiltProblem:
    """build_problem's NLP (``twin``: the structured twin, vsaopt.ocp.structured)."""
    tr = Transcription(spec.transcription)
    st = spec.stiffness
    fixed = st.mode == "fixed"
    segs = _seg_data(traj, mesh, tr, model, profile)
    p_scale, e_scale = _power_scale(spec.design)
    losses = spec.losses or ActuatorLosses()
    _check_inertia(losses, tr, profile, fixed)
    nlp = Nlp(parametric, structured=twin)
    limits = dict(spec.motor_limits) if spec.motor_limits else None
    obj, penalty = 0, 0
    outs: dict[str, list] = {}

    def out(name, expr):
        outs.setdefault(name, []).append(vec(expr))

    prev = None
    for si, sd in enumerate(segs):
        th, om, al = _link(nlp, tr, sd, si, spec.motion, prev)
        k, pen = _stiffness(nlp, tr, sd, si, st, prev, out)
        penalty = penalty + pen
        kg = sd["k"] if fixed else np.clip(sd["k"], st.k_min, st.k_max)
        sdp = sd
        if nlp.parametric and spec.motion is None and spec.drives == "eliminated":
            # the inertia only enters expressions (not the guess) with eliminated drives
            sdp = {**sd, "J": nlp.par(f"J{si}", sd["J"])}
        sdr = get_design(spec.design).ocp_drives(nlp, sdp, si, th, al, k, kg, spec, model, out)
        h = _steps(nlp, sd, si)
        terms, v_ends = segment_terms(
            nlp, tr, sdr, h, si, spec.objective, losses, p_scale, out, limits
        )
        obj = obj + terms
        out("k", k)
        prev = {"k": vec(k)[-1], "theta": vec(th)[-1], "theta_d": vec(om)[-1]}
        sd["sx"] = {
            "th": th,
            "om": om,
            "al": al,
            "k": k,
            "drives": sdr.drives,
            "extras": sdr.extras,
            "v_ends": v_ends,
        }
    torque_moves_drives = get_design(spec.design).torque_moves_drives(model)
    for b in range(len(segs) - 1):
        if losses.has_inertia and torque_moves_drives:
            _torque_continuity(nlp, segs[b], segs[b + 1], spec)
        obj = obj + jump_terms(nlp, b, segs[b]["sx"], segs[b + 1]["sx"], spec, model, e_scale, out)
    if losses.has_inertia:
        if get_objective(spec.objective).electrical:
            velocity_continuity(nlp, segs, losses)
        obj = obj + impulse_terms(nlp, segs, spec.objective, losses, e_scale, out)
    if spec.motion is not None:
        _free_motion_conditions(nlp, segs, spec.motion, traj)
    out("penalty", penalty + 0 * ca.SX(1))
    obj = obj + penalty
    energies = _energies(spec, segs, model, traj)
    for name, expr in energies.items():
        out(name, expr)
    if get_objective(spec.objective).end_state and spec.net_form == "end-state":
        # lossless and conservative: net work = change of link KE + ball + springs
        obj = (
            penalty
            + energies["E_link_ke_change"]
            + energies["E_ball"]
            + energies["E_spring_change"]
        )
    _histories(segs, out)
    return _assemble(spec, nlp, obj, outs, segs, mesh)


def _histories(segs: list, out) -> None:
    """The link, drive positions and forces over all segments, as outputs."""
    for name, key in (("theta", "th"), ("theta_d", "om"), ("theta_dd", "al")):
        out(name, ca.vertcat(*[vec(s["sx"][key]) for s in segs]))
    for name in segs[0]["sx"]["drives"]:
        out(f"pos_{name}", ca.vertcat(*[vec(s["sx"]["drives"][name][0]) for s in segs]))
        out(f"force_{name}", ca.vertcat(*[vec(s["sx"]["drives"][name][1]) for s in segs]))


def _assemble(spec: OcpSpec, nlp: Nlp, obj, outs: dict, segs: list, mesh: Mesh) -> BuiltProblem:
    """The BuiltProblem: objective divided by |f(x0)| (at least 1), bounds, outputs."""
    if nlp.size == 0:  # nothing free (fixed stiffness, eliminated drives, net): one dummy
        nlp.var("fixed", 1, lb=0.0, ub=0.0)
    x = ca.vertcat(*nlp.x)
    g = ca.vertcat(*nlp.g) if nlp.g else ca.SX(0, 1)
    names = sorted(outs)
    outputs = {nm: ca.SX(ca.vertcat(*outs[nm])) for nm in names}
    x0 = np.concatenate(nlp.x0)
    if nlp.parametric:
        p_sym, p0 = ca.vertcat(*nlp.p), np.concatenate(nlp.p0) if nlp.p else np.zeros(0)
        f0 = float(ca.Function("f0", [x, p_sym], [obj])(x0, p0))
    else:
        f0 = float(ca.Function("f0", [x], [obj])(x0))
    scale = max(1.0, abs(f0))
    static = {
        "points": [s["pts"] for s in segs],
        "nodes": [s["nodes"] for s in segs],
        "inertia": [s["J"] for s in segs],
        "mesh": mesh,
        "f_guess": f0,
        "objective_offset": 0.0,
    }
    if nlp.structured:  # what vsaopt.ocp.structured needs of a twin
        static["twin_p_extra"] = np.concatenate(
            [np.full(v.size, e) for v, e in zip(nlp.p0, nlp.p_extra, strict=True)] + [[False]]
        ).astype(bool)
        static["twin_parametric"] = not nlp.fold_zeros
        static["twin_exact"] = not nlp.data_terms
    nlp_dict = {"x": x, "f": obj / scale, "g": g}
    if nlp.parametric:  # the objective's scale as a parameter, the same division
        s_sym = ca.SX.sym("objective_scale")
        nlp_dict = {"x": x, "p": ca.vertcat(p_sym, s_sym), "f": obj / s_sym, "g": g}
    built = BuiltProblem(
        spec,
        nlp_dict,
        np.concatenate(nlp.lbx),
        np.concatenate(nlp.ubx),
        np.concatenate(nlp.lbg) if nlp.lbg else np.zeros(0),
        np.concatenate(nlp.ubg) if nlp.ubg else np.zeros(0),
        x0,
        outputs,
        static,
        nlp.layout,
        scale,
    )
    if nlp.parametric:
        built.p = np.concatenate([p0, [scale]])
    return built
