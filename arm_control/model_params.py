"""
The parameters of the two-link arm: their names, their checks and the constant groups of eq. 41.

`model.ArmModel` holds the parameters; `parameters` checks them once, when an arm is made, and
computes the groups its closed-form dynamics (`model_dynamics`) read.
"""

import numpy as np

from .batch import common_shape

JOINT_PARAMETERS = ('L', 'm', 'I', 'b', 'lc', 'fc', 'fs', 'Jr')   # per joint: (2,) or (B, 2)
SCALAR_PARAMETERS = ('g', 'tau_max', 'coulomb_band')     # shared by the joints: scalar or (B,)
COULOMB = ('sign', 'smooth', 'stiction')


def parameters(arm):
    """
    Check an arm's parameters and compute the constant groups of D, C and G (eq. 41).

    Parameters
    ----------
    arm : model.ArmModel
        The arm as given (`lc` None: L / 2).

    Returns
    -------
    values : dict
        Each parameter of JOINT_PARAMETERS and SCALAR_PARAMETERS as the arm keeps it: tuples of
        floats and floats for a single arm, read-only arrays of shape (B, 2) and (B,) for a
        batch.
    p : dict
        The constant groups (Python floats for a single arm, arrays of shape (B,) for a batch),
        'tau_limit' and how Coulomb friction behaves ('coulomb' False when there is none).

    Raises
    ------
    ValueError
        A parameter of the wrong shape, a non-positive length, mass or inertia, a negative
        friction, or an unknown `coulomb`, naming the parameter.

    """
    given = {name: np.asarray(np.asarray(arm.L) / 2 if name == 'lc' and arm.lc is None
                              else getattr(arm, name), float)
             for name in JOINT_PARAMETERS + SCALAR_PARAMETERS}
    for name in JOINT_PARAMETERS:
        if given[name].ndim not in (1, 2) or given[name].shape[-1] != 2:
            raise ValueError(f'arm.{name} must have shape (2,) or (B, 2), got shape '
                             f'{given[name].shape}')
    for name in SCALAR_PARAMETERS:
        if given[name].ndim > 1:
            raise ValueError(f'arm.{name} must be a scalar or of shape (B,), got shape '
                             f'{given[name].shape}')
    shapes = {name: x.shape[:-1] if name in JOINT_PARAMETERS else x.shape
              for name, x in given.items()}
    batch = common_shape('arm parameters of different batch sizes', 1,
                         **{name: s for name, s in shapes.items() if s})
    for name in ('L', 'm', 'I', 'lc'):
        if np.any(~(given[name] > 0)):
            raise ValueError(f'arm.{name} must be positive, got {given[name].tolist()}')
    for name in ('b', 'fc', 'fs', 'Jr'):
        if np.any(~(given[name] >= 0)):
            raise ValueError(f'arm.{name} must be non-negative, got '
                             f'{given[name].tolist()}')
    if np.any(~(given['g'] >= 0)) or np.any(~(given['tau_max'] > 0)):
        raise ValueError(f'need g >= 0 and tau_max > 0, got g={arm.g}, '
                         f'tau_max={arm.tau_max}')
    if arm.coulomb not in COULOMB or np.any(~(given['coulomb_band'] > 0)):
        raise ValueError(f'coulomb must be one of {COULOMB} with coulomb_band > 0, got '
                         f'{arm.coulomb!r}, {arm.coulomb_band}')
    values = {}
    for name, x in given.items():
        if batch:   # read-only arrays of the full batch shape
            x = np.broadcast_to(x, batch + x.shape[len(shapes[name]):]).copy()
            x.flags.writeable = False
        else:
            x = tuple(x.tolist()) if x.ndim else float(x)
        values[name] = x
    (L1, _), (m1, m2), (lc1, lc2), (I1, I2), (b1, b2), (fc1, fc2), (fs1, fs2), (j1, j2) = (
        np.moveaxis(given[name], -1, 0) for name in ('L', 'm', 'lc', 'I', 'b', 'fc', 'fs',
                                                     'Jr'))
    g = given['g']
    p = {   # the constant groups of D, C and G, computed once
        'a11': m1 * lc1**2 + m2 * (L1**2 + lc2**2) + I1 + I2,
        'a12': m2 * lc2**2 + I2,
        'a2': m2 * L1 * lc2,
        'g1': (m1 * lc1 + m2 * L1) * g,
        'g2': m2 * lc2 * g,
        'b1': b1, 'b2': b2, 'fc1': fc1, 'fc2': fc2,
        'fs1': np.maximum(fs1, fc1), 'fs2': np.maximum(fs2, fc2),
        'band': given['coulomb_band'],
    }
    p['d11'], p['d22'] = p['a11'] + j1, p['a12'] + j2    # + 0.0 leaves them as they were
    # a single arm computes with Python floats (faster than numpy scalars), a batch with
    # arrays of shape (B,); 'tau_limit' broadcasts against torques of shape (2,) or (B, 2)
    p = ({k: float(v) for k, v in p.items()} if not batch else
         {k: np.broadcast_to(v, batch).copy() for k, v in p.items()})
    tau_max = values['tau_max']
    p['tau_limit'] = tau_max if not batch else tau_max[:, np.newaxis]
    sticks = arm.coulomb == 'stiction' and np.any(given['fs'])
    p['coulomb'] = arm.coulomb if np.any(given['fc']) or sticks else False   # off: no work
    p['stiction'] = p['coulomb'] == 'stiction'
    # _terms' constants at once: -a2 and 2 a2 are exact, so its arithmetic is that of
    # the expressions written with a2
    p['terms'] = (-p['a2'], 2 * p['a2'], *(p[k] for k in (
        'a2', 'a12', 'd11', 'd22', 'b1', 'b2', 'g1', 'g2')))
    return values, p
