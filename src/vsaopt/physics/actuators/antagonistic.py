"""Antagonistic setup, Section III.A: eqs. (1)-(9), powers (20)-(21).

q1, q2 [m] are the positions of the two drives, theta [rad] the joint angle, r [m] the
pulley radius. Every function is plain arithmetic: it works on floats, numpy arrays and
CasADi SX. Sign convention of eq. (7): J*theta_dd + r*(F1 - F2) = 0, so T of eq. (1) is
the torque the link applies to the springs and the springs drive the link with -T.
"""

from __future__ import annotations

from vsaopt.physics.spring import SpringLaw


def compressions(theta, q1, q2, r: float):
    """Spring compressions x1 = theta*r + q1, x2 = -theta*r + q2 [m], eqs. (2), (3)."""
    return theta * r + q1, q2 - theta * r


def forces(theta, q1, q2, law: SpringLaw, r: float):
    """Spring forces F1, F2 [N], eqs. (2)-(5)."""
    x1, x2 = compressions(theta, q1, q2, r)
    return law.force(x1), law.force(x2)


def joint_torque(theta, q1, q2, law: SpringLaw, r: float):
    """T = r*(F1 - F2) [Nm], eq. (1)."""
    f1, f2 = forces(theta, q1, q2, law, r)
    return r * (f1 - f2)


def torsional_stiffness(q1, q2, law: SpringLaw, r: float):
    """k_tors = dT/dtheta [Nm/rad], eq. (6); for the paper's law 2 r^2 (k_rate(q1+q2)+k_offset)."""
    return r * r * (2.0 * law.a * (q1 + q2) + 2.0 * law.b)


def q_sum(k_tors, law: SpringLaw, r: float):
    """q1 + q2 [m] that sets the stiffness k_tors, eq. (6) solved (eq. (8))."""
    return (k_tors / (2.0 * r * r) - law.b) / law.a


def q1_from_q2(q2, k_tors, law: SpringLaw, r: float):
    """q1 as a function of q2 and k_tors [m], eq. (8)."""
    return q_sum(k_tors, law, r) - q2


def q2_from_motion(theta, theta_dd, k_tors, inertia, law: SpringLaw, r: float):
    """q2 [m] from theta, theta_dd and k_tors, eq. (9).

    For the paper's law this is eq. (9) verbatim; written as q_sum/2 + theta*r +
    r*J*theta_dd/k_tors it holds for any quadratic law.
    """
    return 0.5 * q_sum(k_tors, law, r) + theta * r + r * inertia * theta_dd / k_tors


def q2_eq9_verbatim(theta, theta_dd, k_tors, inertia, k_rate: float, k_offset: float, r: float):
    """Eq. (9) exactly as printed (paper's law only); kept to test the rewritten form."""
    num = (
        4 * theta * r**3 * k_rate * k_tors
        + k_tors**2
        + 4 * theta_dd * inertia * r**3 * k_rate
        - 2 * k_tors * r**2 * k_offset
    )
    return num / (4 * k_rate * k_tors * r**2)


def drive_positions(theta, theta_dd, k_tors, inertia, law: SpringLaw, r: float):
    """(q1, q2) [m] for a motion and a stiffness, eqs. (8) and (9) (Fig. 2)."""
    q2 = q2_from_motion(theta, theta_dd, k_tors, inertia, law, r)
    return q1_from_q2(q2, k_tors, law, r), q2


def link_residual(theta, theta_dd, q1, q2, inertia, law: SpringLaw, r: float):
    """J*theta_dd + (F1 - F2)*r, eq. (7): zero on a consistent motion [Nm]."""
    return inertia * theta_dd + joint_torque(theta, q1, q2, law, r)


def powers(theta, q1, q2, q1_d, q2_d, law: SpringLaw, r: float):
    """Drive powers P_q1 = F1*q1_d, P_q2 = F2*q2_d [W], eqs. (20), (21)."""
    f1, f2 = forces(theta, q1, q2, law, r)
    return f1 * q1_d, f2 * q2_d


def spring_energy(theta, q1, q2, law: SpringLaw, r: float):
    """Elastic energy U(x1) + U(x2) stored in both springs [J]."""
    x1, x2 = compressions(theta, q1, q2, r)
    return law.energy(x1) + law.energy(x2)
