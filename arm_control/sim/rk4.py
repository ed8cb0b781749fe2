"""
Take classical Runge-Kutta steps (eq. 30) of the arm's state x = (q, q') under a held torque.

Two joints are integrated per component (Python floats, the model's `accelerations`), the
innermost loop of the source's arm; more joints on arrays (the model's `forward_dynamics`). The
components are Python floats for one arm and arrays of shape (B,) for a batch, so a batch of one
gives the single run's numbers to the last bit.
"""

from functools import lru_cache

import numpy as np

from ..model.arrays import join_joints, split_joints


@lru_cache(maxsize=16)
def _array_constants(dt):
    """
    Give dt / 2, dt, dt / 6 and 2 as read-only 0-d arrays, for `rk4_arrays`.

    numpy multiplies an array by a 0-d array faster than by a Python number (which it converts
    at every call), with the same products.
    """
    constants = tuple(np.array(x) for x in (0.5 * dt, dt, dt / 6, 2.0))
    for x in constants:
        x.flags.writeable = False
    return constants


def rk4_step(model, q, dq, tau, dt):
    """
    Take one classical Runge-Kutta step of x = (q, q') under a constant torque.

    Parameters
    ----------
    model : model.ArmModel or urdf.UrdfModel
        The arm: two joints are stepped per component (`closed_form.accelerations`), n on arrays
        (`closed_form.forward_dynamics`).
    q : array_like, shape (n,) or (B, 2)
        Joint positions at the step's start (rad).
    dq : array_like, shape (n,) or (B, 2)
        Joint velocities at the step's start (rad/s).
    tau : array_like, shape (n,) or (B, 2)
        Joint torque held over the step (N m).
    dt : float
        Step length (s).

    Returns
    -------
    q : ndarray, shape of q
        Joint positions after dt (rad).
    dq : ndarray, shape of dq
        Joint velocities after dt (rad/s).

    """
    if model.n != 2:
        return rk4_arrays(model.forward_dynamics, q, dq, tau, dt)
    x = rk4_components(model, [*split_joints(q), *split_joints(dq)], split_joints(tau), dt)
    return join_joints(x[0], x[1]), join_joints(x[2], x[3])


def rk4_arrays(acceleration, q, dq, tau, dt):
    """
    Take one RK4 step of x = (q, q') on arrays of n joints.

    Parameters
    ----------
    acceleration : callable
        q'' = acceleration(q, q', tau): a model's forward dynamics, or that with joint-limit
        torques added.
    q, dq : ndarray, shape (n,) or (B, 2)
        Joint positions (rad) and velocities (rad/s) at the step's start.
    tau : ndarray, shape of q
        Joint torque held over the step (N m).
    dt : float
        Step length (s).

    Returns
    -------
    q, dq : ndarray, shape of q
        Joint positions (rad) and velocities (rad/s) after dt.

    """
    h, dt, s, two = _array_constants(dt)
    a1 = acceleration(q, dq, tau)
    v2 = dq + h * a1
    a2 = acceleration(q + h * dq, v2, tau)
    v3 = dq + h * a2
    a3 = acceleration(q + h * v2, v3, tau)
    v4 = dq + dt * a3
    a4 = acceleration(q + dt * v3, v4, tau)
    return q + s * (dq + two * (v2 + v3) + v4), dq + s * (a1 + two * (a2 + a3) + a4)


def rk4_components(model, x, tau, dt):
    """
    Take `rk4_step` on the components x = [q1, q2, q1', q2'] and tau = (tau1, tau2).

    The components are Python floats for one arm, arrays of shape (B,) for a batch
    (`closed_form.accelerations` takes both). Written out per component: this is the innermost loop
    of every simulation.

    Parameters
    ----------
    model : model.ArmModel
        The two-joint arm (`closed_form.accelerations`).
    x : list of float or of ndarray, shape (B,)
        [q1, q2, q1', q2'] at the step's start (rad, rad/s).
    tau : tuple of float or of ndarray, shape (B,)
        (tau1, tau2), held over the step (N m).
    dt : float
        Step length (s).

    Returns
    -------
    list of float or of ndarray, shape (B,)
        [q1, q2, q1', q2'] after dt.

    """
    acc, (tau1, tau2), h = model.accelerations, tau, 0.5 * dt
    q1, q2, v1, v2 = x
    # stage i: k_i = (velocity, acceleration) at the stage's state
    a11, a12 = acc(q1, q2, v1, v2, tau1, tau2)
    v21, v22 = v1 + h * a11, v2 + h * a12
    a21, a22 = acc(q1 + h * v1, q2 + h * v2, v21, v22, tau1, tau2)
    v31, v32 = v1 + h * a21, v2 + h * a22
    a31, a32 = acc(q1 + h * v21, q2 + h * v22, v31, v32, tau1, tau2)
    v41, v42 = v1 + dt * a31, v2 + dt * a32
    a41, a42 = acc(q1 + dt * v31, q2 + dt * v32, v41, v42, tau1, tau2)
    s = dt / 6
    return [q1 + s * (v1 + 2 * v21 + 2 * v31 + v41), q2 + s * (v2 + 2 * v22 + 2 * v32 + v42),
            v1 + s * (a11 + 2 * a21 + 2 * a31 + a41), v2 + s * (a12 + 2 * a22 + 2 * a32 + a42)]
