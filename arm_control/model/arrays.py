"""The one rule of batches: each part of a loop is single or batched over the same B scenarios."""

import numpy as np


def common_shape(what, limit, **shapes):
    """
    Broadcast the named shapes together, at most `limit` axes long.

    Parameters
    ----------
    what : str
        The start of the error message, naming what the shapes belong to.
    limit : int
        The most axes the broadcast shape may have.
    **shapes : tuple of int
        The shapes, by name.

    Returns
    -------
    tuple of int
        The broadcast shape.

    Raises
    ------
    ValueError
        If the shapes do not broadcast or their broadcast is longer than `limit`, starting
        with `what` and listing the shapes by name.

    Examples
    --------
    >>> common_shape('gains', 1, Kp=(3,), Kd=())
    (3,)

    """
    try:
        shape = np.broadcast_shapes(*shapes.values())
    except ValueError:
        shape = None
    if shape is None or len(shape) > limit:
        listed = ', '.join(f'{name} {s}' for name, s in shapes.items())
        raise ValueError(f'{what}: {listed}')
    return shape


def split_joints(x):
    """
    Split the two joint components of a state of the two-link arm.

    Python floats for a single state (several times faster than numpy scalars in the inner
    loops), views of shape (...,) for a batch.

    Parameters
    ----------
    x : ndarray, shape (2,) or (..., 2)
        Joint angles (rad), velocities (rad/s) or torques (N m), the joint on the last axis.

    Returns
    -------
    x1, x2 : float or ndarray, shape (...,)
        The components of joint 1 and joint 2.

    Examples
    --------
    >>> split_joints(np.array([0.5, -0.25]))
    [0.5, -0.25]

    """
    return x.tolist() if x.ndim == 1 else (x[..., 0], x[..., 1])


def join_joints(x1, x2):
    """
    Join two joint components back into one array, the inverse of `split_joints`.

    Parameters
    ----------
    x1, x2 : float or ndarray, shape (...,)
        The components of joint 1 and joint 2 (in the unit of the quantity).

    Returns
    -------
    ndarray, shape (2,) or (..., 2)
        The joint on the last axis.

    """
    return np.stack([x1, x2], -1) if getattr(x1, 'ndim', 0) else np.array([x1, x2])
