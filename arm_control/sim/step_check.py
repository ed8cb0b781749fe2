"""
Check the plant's RK4 step is stable for its arm.

The arm's modes, linearized at rest and at the speed its torque can drive it to, are checked
against the stability region of classical RK4.

RK4 advances a linear mode x' = lambda x by x <- R(lambda h) x, with

    R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24,

so a mode that the arm damps grows in the simulation once |R(lambda h)| > 1 (on the real axis
beyond lambda h = -2.785, on the imaginary axis beyond 2.828 i).

The modes are those of `linearize.modes`: the arm at rest, and at speed, over its poses.
"""

import numpy as np

from .linearize import drive_torque, modes
from ..model.units import efforts

_R = np.array([1 / 24, 1 / 6, 1 / 2, 1, 1])     # R(z), highest power first (np.polyval)


def growth(lambdas, h):
    """
    Compute how much RK4 of step h amplifies each mode beyond what the arm itself does.

    |R(lambda h)| / max(1, |exp(lambda h)|).

    Parameters
    ----------
    lambdas : ndarray
        The modes (1/s).
    h : float
        The RK4 step (s).

    Returns
    -------
    ndarray
        The growth per step of each mode.

    Examples
    --------
    A mode at -1/s is safe with h = 1 s and grows with h = 3 s (beyond -2.785 on the real
    axis):

    >>> growth(np.array([-1.0]), 1.0) < 1, growth(np.array([-1.0]), 3.0) > 1
    (array([ True]), array([ True]))

    """
    z = lambdas * h
    with np.errstate(over='ignore'):    # a mode the arm itself grows fast: exp is inf, ratio 0
        return np.abs(np.polyval(_R, z)) / np.maximum(1.0, np.exp(np.real(z)))


def stable(lambdas, h):
    """
    Tell whether RK4 of step h amplifies no mode beyond what the arm does.

    A growth above 1 for a mode the arm damps; for one it amplifies itself (an arm spinning
    fast), a growth above 1.001, as RK4's error of order (lambda h)^5 alone makes it exceed 1.

    Parameters
    ----------
    lambdas : ndarray
        The modes (1/s).
    h : float
        The RK4 step (s).

    Returns
    -------
    bool
        True if stable.

    """
    return bool(np.all(growth(lambdas, h) <= np.where(np.real(lambdas) > 0, 1.001, 1 + 1e-9)))


def check_step(plant, dt, most_substeps=1000):
    """
    Raise ValueError when RK4 with the plant's substeps is not stable on its arm.

    The message names the stiffest mode, where it is, and the substeps that would do.

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant: its model, motor, backlash, joint limits, torque limit and substeps.
    dt : float
        The control step (s), which the plant divides into its substeps.
    most_substeps : int, optional
        The most substeps the message looks for.

    Raises
    ------
    ValueError
        The step is not stable.

    """
    fc, torque = np.broadcast_to(plant.model.fc, plant.q.shape), drive_torque(plant)
    if np.any(fc > torque):
        model, torque = plant.model, np.asarray(torque).tolist()
        raise ValueError(f'arm.fc: Coulomb friction {efforts(fc.tolist(), model)} above what '
                         f'the drive can give, {efforts(torque, model)}: no '
                         f'command could move such a joint, and each step\'s friction would '
                         f'reverse its speed by up to fc dt / D')
    lambdas, states = modes(plant)
    if stable(lambdas, dt / plant.substeps):
        return
    worst = growth(lambdas, dt / plant.substeps)
    i = int(np.argmax(worst))
    enough = next((n for n in range(plant.substeps + 1, most_substeps + 1)
                   if stable(lambdas, dt / n)), None)
    fix = f'substeps {enough} would do' if enough else \
        f'not even substeps {most_substeps} would do'
    mode = lambdas[i]
    mode = f'{mode.real:.4g}' if abs(mode.imag) <= 1e-9 * abs(mode) else f'{mode:.4g}'
    q, dq = (f'[{", ".join(f"{v:.4g}" for v in x)}]' for x in states[i])
    raise ValueError(
        f'the plant\'s RK4 step is not stable on this arm at rate_hz {1 / dt:g} with substeps '
        f'{plant.substeps}: its mode {mode} /s (at q = {q}, q\' = {dq}) grows {worst[i]:.3g} '
        f'times per step where the arm does not; {fix}, or change the arm (arm.*, motor.*, '
        f'backlash.*)')
