"""
Karnopp's stick-slip friction, the 'stiction' Coulomb kind of the two-link arm.

The arm is `closed_form.ArmModel`. A joint slower than coulomb_band is held rather than integrated
through sign(q')'s jump, so a stuck arm stays put under a torque within its breakaway friction fs.
"""

import numpy as np

STICK_TIME = 0.01   # s: a stuck joint's residual velocity (below coulomb_band) decays this fast


def stick_slip(p, d11, d12, d22, r1, r2, dq1, dq2):
    """
    Solve D q'' = r - f for the accelerations under Karnopp's friction model.

    Here r = tau - (C q' + b q' + G). A joint faster than coulomb_band slides: f = fc sign(q').
    A slower one is held: its acceleration is -q' / STICK_TIME (so it does not creep) and f is
    whatever torque that takes, while |f| <= fs; a joint that needs more breaks away and slides
    against fc sign(f). Two passes settle both joints (a joint breaking away changes the torque
    that holds the other).

    Parameters
    ----------
    p : dict
        The model's constant groups (`ArmModel`'s): 'band' (rad/s), 'fc1', 'fc2', 'fs1',
        'fs2' (N m).
    d11, d12, d22 : float or ndarray, shape (...,)
        The entries of the inertia matrix D(q) (kg m^2).
    r1, r2 : float or ndarray, shape (...,)
        The torque left for acceleration and Coulomb friction, tau - (C q' + b q' + G) (N m).
    dq1, dq2 : float or ndarray, shape (...,)
        The joint velocities (rad/s).

    Returns
    -------
    ddq1, ddq2 : float or ndarray, shape (...,)
        The joint accelerations (rad/s^2): floats for a single state.

    """
    dq1, dq2 = np.asarray(dq1, float), np.asarray(dq2, float)
    held1, held2 = np.abs(dq1) < p['band'], np.abs(dq2) < p['band']
    f1, f2 = p['fc1'] * np.sign(dq1), p['fc2'] * np.sign(dq2)
    h1, h2 = -dq1 / STICK_TIME, -dq2 / STICK_TIME      # a held joint's acceleration
    det = d11 * d22 - d12 * d12

    def solve():
        """Solve for the accelerations, held joints' and sliding ones', and the holding torques."""
        a1 = np.where(held1, h1, np.where(held2, (r1 - f1 - d12 * h2) / d11,
                                          (d22 * (r1 - f1) - d12 * (r2 - f2)) / det))
        a2 = np.where(held2, h2, np.where(held1, (r2 - f2 - d12 * h1) / d22,
                                          (d11 * (r2 - f2) - d12 * (r1 - f1)) / det))
        return a1, a2, r1 - d11 * a1 - d12 * a2, r2 - d12 * a1 - d22 * a2

    a1, a2, hold1, hold2 = solve()
    for _ in range(2):
        slip1, slip2 = held1 & (np.abs(hold1) > p['fs1']), held2 & (np.abs(hold2) > p['fs2'])
        if not (slip1.any() or slip2.any()):
            break
        f1 = np.where(slip1, p['fc1'] * np.sign(hold1), f1)
        f2 = np.where(slip2, p['fc2'] * np.sign(hold2), f2)
        held1, held2 = held1 & ~slip1, held2 & ~slip2
        a1, a2, hold1, hold2 = solve()
    return (a1, a2) if a1.ndim else (float(a1), float(a2))
