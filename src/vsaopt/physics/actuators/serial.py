"""Serial (SEA) setup with adjustable preload, Section III.B: eqs. (10)-(19), (23)-(24).

x [m] is the preload compression of both springs, theta [rad] the output angle. Plain
arithmetic throughout: floats, numpy arrays and CasADi SX alike.
"""

from __future__ import annotations

from vsaopt.physics.spring import SpringLaw


def spring_stiffness_for(k_tors, r: float):
    """Linear spring stiffness k(x) = k_tors / (2 r^2) [N/m], eq. (16)."""
    return k_tors / (2.0 * r * r)


def preload(k_tors, law: SpringLaw, r: float):
    """Spring preload x giving the joint stiffness k_tors [m], eq. (19)."""
    return law.compression_for_stiffness(spring_stiffness_for(k_tors, r))


def torsional_stiffness(x, law: SpringLaw, r: float):
    """k_tors = 2 k(x) r^2 [Nm/rad], eq. (15)."""
    return 2.0 * law.stiffness(x) * r * r


def tuning_force(x, law: SpringLaw):
    """Preload force F_tune = 2 k(x) x [N], eq. (13) (= 2 F(x) for any law)."""
    return 2.0 * law.force(x)


def tuning_energy(x, law: SpringLaw):
    """Integral of F_tune dx from zero compression: the tuning spring's energy [J]."""
    return 2.0 * law.energy(x)


def drive_torque(theta_dd, inertia):
    """Torque of the massless driving pulley T = J theta_dd [Nm], eq. (12)."""
    return inertia * theta_dd


def input_angle(theta_out, torque, k_tors):
    """theta_in = theta_out + T / k_tors [rad], from eq. (10)."""
    return theta_out + torque / k_tors


def tuning_power(x, x_d, law: SpringLaw):
    """P_tune = F_tune * x_d [W], eq. (23)."""
    return tuning_force(x, law) * x_d


def drive_power(torque, theta_d):
    """P_dyn = T * theta_d [W], eq. (24); pass theta_out_d (paper) or theta_in_d."""
    return torque * theta_d


def deflection_energy(torque, k_tors):
    """Energy of the spring deflection T^2 / (2 k_tors) [J] (linearised about the preload)."""
    return torque * torque / (2.0 * k_tors)


def compliance_reaction(torque):
    """Generalised force of the tuning drive on the compliance c = 1/k_tors: -T^2/2 [Nm^2].

    Not in the paper: changing the stiffness of deflected springs (drive form T*theta_in_d)
    costs the tuning drive P = -T^2/2 * dc/dt besides eq. (23); with it the model's energy
    2 U(x) + T^2/(2 k_tors) is conserved.
    """
    return -0.5 * torque * torque


def input_drive_jump_work(t_lo, t_hi, k_lo, k_hi):
    """Exact work of the input drive T*theta_in_d across a jump of (T, k) at fixed theta_out.

    Path: k steps at fixed T, then T moves at fixed k [J].
    """
    c_lo, c_hi = 1.0 / k_lo, 1.0 / k_hi
    return t_lo**2 * (c_hi - c_lo) + 0.5 * c_hi * (t_hi**2 - t_lo**2)
