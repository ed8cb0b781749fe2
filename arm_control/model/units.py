"""Give a joint's effort its unit: N m on a revolute or continuous joint, N on a prismatic one."""

import numpy as np


def efforts(values, model=None):
    """
    Write torques and forces (limits, friction) with their units, for messages.

    Parameters
    ----------
    values : float or sequence of float
        One value for every joint, or one per joint.
    model : urdf.UrdfModel or model.ArmModel, optional
        The arm, whose `joint_types` (a URDF arm's) say which joints are prismatic; None or
        the closed form: revolute joints.

    Returns
    -------
    str
        The values and their unit; one unit after the list when the joints share it, else each
        value's own.

    Examples
    --------
    >>> efforts(1.18), efforts([87.0, 12.0])
    ('1.18 N m', '[87.0, 12.0] N m')
    >>> from types import SimpleNamespace
    >>> efforts([87.0, 20.0], SimpleNamespace(joint_types=('revolute', 'prismatic')))
    '[87 N m, 20 N]'

    """
    prismatic = [kind == 'prismatic' for kind in getattr(model, 'joint_types', ())]
    if not any(prismatic) or all(prismatic):
        return f'{values} {"N" if any(prismatic) else "N m"}'
    each = np.broadcast_to(np.asarray(values, float), (len(prismatic),))
    return '[' + ', '.join(f'{v:g} {"N" if p else "N m"}' for v, p in zip(each, prismatic)) + ']'
