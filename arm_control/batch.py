"""The one rule of batches: each part of a loop is single or batched over the same B scenarios."""

import numpy as np


def common_shape(what, limit, **shapes):
    """
    The broadcast of the named shapes, at most `limit` axes long.

    Raises ValueError starting with `what` and listing the shapes by name otherwise.
    """
    try:
        shape = np.broadcast_shapes(*shapes.values())
    except ValueError:
        shape = None
    if shape is None or len(shape) > limit:
        listed = ', '.join(f'{name} {s}' for name, s in shapes.items())
        raise ValueError(f'{what}: {listed}')
    return shape
