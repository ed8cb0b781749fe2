"""
The arm's torque as a linear function of its parameters: tau = W(q, q', q'') theta.

theta is ten inertial parameters per link (`urdf.UrdfModel.inertial_parameters`: m, the first
moments m c, the inertia about the joint's frame), then a viscous b and a Coulomb fc per joint:
tau_i = (Pinocchio's joint-torque regressor) theta_inertial + b_i q_i' + fc_i sign(q_i'), the
friction `urdf.UrdfModel.F` adds. Any URDF arm, the source's arm through the URDF its closed
form prints: no per-robot code. A mimic joint's link has its ten parameters (its columns folded
into the joint it follows, `urdf.UrdfModel.torque_regressor`) and no friction of its own: the
model's b and fc of the joint it follows hold its share.
"""

import numpy as np

INERTIAL = ('m', 'mx', 'my', 'mz', 'Ixx', 'Ixy', 'Iyy', 'Ixz', 'Iyz', 'Izz')   # Pinocchio's order


def parameter_names(model):
    """
    Name every standard parameter of the arm, in theta's order.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.

    Returns
    -------
    list of str
        '<link>.<m, mx, ..., Izz>' per link (`link_names`), then '<joint>.b' and
        '<joint>.fc' per joint.

    """
    return ([f'{link}.{p}' for link in model.link_names for p in INERTIAL]
            + [f'{joint}.b' for joint in model.joint_names]
            + [f'{joint}.fc' for joint in model.joint_names])


def standard_parameters(model):
    """
    Give the arm's own theta: its URDF's inertials and friction.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.

    Returns
    -------
    ndarray, shape (10 links + 2 n,)
        theta (kg, kg m, kg m^2, N m s/rad, N m).

    """
    return np.concatenate([model.inertial_parameters(), model.b, model.fc])


def regressor(model, q, dq, ddq):
    """
    Stack W of the states (q, q', q''): tau of all of them, flattened, is W theta.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    q, dq, ddq : array_like, shape (N, n)
        Joint positions, velocities and accelerations (rad, rad/s, rad/s^2).

    Returns
    -------
    ndarray, shape (N n, 10 links + 2 n)
        W; row k n + i is joint i's torque at state k.

    """
    q, dq, ddq = (np.atleast_2d(np.asarray(x, float)) for x in (q, dq, ddq))
    count, n = q.shape
    inertial = 10 * len(model.link_names)
    W = np.zeros((count, n, inertial + 2 * n))
    for k in range(count):
        W[k, :, :inertial] = model.torque_regressor(q[k], dq[k], ddq[k])
    joint = np.arange(n)
    W[:, joint, inertial + joint] = dq
    W[:, joint, inertial + n + joint] = np.sign(dq)
    return W.reshape(count * n, -1)
