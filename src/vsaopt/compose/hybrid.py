"""A piecewise-smooth initial-value problem integrated with exact switches (the re-simulations'
integrator, vsaopt.compose.resim and vsaopt.compose.pair_resim): one smooth piece per mode of the
model, restarted at each event with the mode its transition gives, so no sign is ever smoothed.
"""

from __future__ import annotations

import numpy as np

#: the integrator (implicit: it steps through the switches of the exact signs)
METHOD = "Radau"


#: the most mode switches one re-simulation follows (beyond: reported as not re-simulated)
MAX_SWITCHES = 400


def integrate(model, y0, t0: float, t1: float, modes, t_eval, max_step: float):
    """Integrate the piecewise-smooth model from y0, one smooth piece per mode, restarting at
    each event with the mode the model's transition gives (exact signs, no smoothing).

    ``model.rhs(t, y, modes)``; ``model.events(modes)``: a list of (g(t, y), direction,
    transition(t, y) -> new modes). Returns (y at t_eval (nan where not reached), the switches
    followed, the time reached)."""
    from scipy.integrate import solve_ivp

    modes = tuple(modes)
    t, y = t0, np.asarray(y0, float)
    pieces = []
    count = 0
    while t < t1 and count <= MAX_SWITCHES:
        evs = model.events(modes)
        funcs = []
        for g, direction, _ in evs:

            def ev(tt, yy, g=g):
                return g(tt, yy)

            ev.terminal = True
            ev.direction = direction
            funcs.append(ev)
        sol = solve_ivp(
            lambda tt, yy, m=modes: model.rhs(tt, yy, m),
            (t, t1),
            y,
            method=METHOD,
            events=funcs,
            dense_output=True,
            rtol=1e-9,
            atol=1e-11,
            max_step=max_step,
        )
        if sol.status == -1:
            break
        pieces.append((t, sol.t[-1], sol.sol))
        if sol.status != 1:
            t = t1
            break
        j = next(i for i, te in enumerate(sol.t_events) if te.size)
        t, y = float(sol.t_events[j][0]), np.array(sol.y_events[j][0], float)
        modes = evs[j][2](t, y)
        count += 1
    out = np.full((len(y0), len(t_eval)), np.nan)
    for a, b, f in pieces:
        m = (t_eval >= a) & (t_eval <= b)
        if m.any():
            out[:, m] = f(t_eval[m])
    return out, count, t


def inertia_at(task, t: float) -> float:
    """The body's inertia at a time inside a segment (a task with an inertia schedule, or the
    body's)."""
    if hasattr(task, "inertia"):
        return float(task.inertia(np.array([t]))[0])
    return task.body.inertia_kg_m2
