"""
Linearize the plant's arm into the modes its RK4 step is checked on (`step_check`).

At rest (q' = 0, where C q' vanishes, being quadratic in q') the arm of DESIGN.md section 1
linearizes to

    x = (q, q'),   x' = [[0, I], [-D^-1 dG/dq, -D^-1 b]] x

(b with the motor's friction and back-EMF, D with its rotor, when the plant has them). A gear
with backlash adds the actuator side, held against the link by the contact's stiffness and
damping: its stiffest mode is in contact. So do the stops at the joints' position limits
(`effects.JointLimits`, `joint_limits`): a spring and a damper on each joint with a limit, all
in contact, where they act (each of those joints at the limit nearest the pose). Coulomb
friction and stiction are left out: their
torque is bounded by fc and fs, so a step too long for their slope near q' = 0 makes the
velocity chatter within a band, it cannot grow. The modes are those of a grid of
configurations, since D and dG/dq depend on q: on an arm of two joints every joint at each angle
of GRID; on an arm of more (a URDF's), whose grid would be too large to check at every change of
a parameter, the initial pose and POSES poses drawn (seeded) within its position limits.

C q' grows with the speed: the arm is linearized again (by differences of its forward dynamics)
at the speed its torque limit holds against its viscous friction, tau_max / b per joint, in
each direction (or its initial speed, if faster). A joint without viscous friction has no such
speed: under a constant torque it speeds up without end, so it is checked at the speed it
reaches in SPIN_UP seconds, and a plant that can no longer follow it later holds its state and
says so. A URDF gives each joint's top speed itself (<limit velocity>): the step is checked up
to it, and beyond it too the plant holds once it can no longer follow. At speed, an arm of two
joints is checked in every direction, one of more in four (all joints forward, all back, and
alternating both ways).
"""

import itertools

import numpy as np

GRID = (0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi)    # each joint's angles of the configurations
SPIN_UP = 10.0  # s: a joint with no viscous friction is checked at the speed it reaches in this
POSES = 16      # the poses drawn on an arm of more than two joints, besides its initial one


def _gravity_jacobian(model, q, dq=1e-6):
    """Compute dG/dq at q by central differences (G is smooth); column j is dG/dq_j."""
    steps = dq * np.eye(q.size)
    return np.stack([(model.G(q + s) - model.G(q - s)) / (2 * dq) for s in steps], -1)


def top_speed(plant, inertia):
    """
    Give per joint the top speed the arm is checked at.

    The speed at which the torque limit equals the viscous friction, or the speed the limit
    gives the smallest `inertia` in SPIN_UP seconds if that is less (a joint with no or little
    friction), or the URDF's velocity limit if that is less still; the initial speed if that is
    higher.

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant: its model, motor, backlash, joint limits, torque limit and substeps.
    inertia : float
        The smallest eigenvalue of D over the poses (kg m^2).

    Returns
    -------
    ndarray, shape (n,)
        The speeds (rad/s).

    """
    model, torque = plant.model, drive_torque(plant)
    b = np.asarray(model.b, float) + (plant._actuator[1] if plant.backlash is not None else 0)
    with np.errstate(divide='ignore', over='ignore'):
        held = np.where(b > 0, torque / np.maximum(b, 1e-300), np.inf)
    speed = np.minimum(np.minimum(held, torque / inertia * SPIN_UP),
                       getattr(model, 'velocity_limits', np.inf))
    return np.maximum(speed, np.max(np.abs(plant.dq0), axis=0))


def _moving_modes(model, q, dq, step=1e-6):
    """
    Compute the eigenvalues of the arm linearized at (q, dq) under zero torque.

    By central differences of its forward dynamics; steps relative to the state's size. The
    states are checked already (`checked_forward_dynamics`): 24 calls a pose on six joints.
    """
    x, n = np.concatenate([q, dq]), q.size
    h, zero = step * np.maximum(1.0, np.abs(x)), np.zeros(n)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)                   # q' = q'
    for j in range(2 * n):
        plus, minus = x.copy(), x.copy()
        plus[j] += h[j]
        minus[j] -= h[j]
        A[n:, j] = (model.checked_forward_dynamics(plus[:n], plus[n:], zero) -
                    model.checked_forward_dynamics(minus[:n], minus[n:], zero)) / (2 * h[j])
    return np.linalg.eigvals(A)


def poses(plant):
    """
    Give the configurations `modes` linearizes the arm at (module docstring).

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant: its model, motor, backlash, joint limits, torque limit and substeps.

    Returns
    -------
    ndarray, shape (m, n)
        The poses (rad).

    """
    n = len(plant.model.b)
    if n <= 2:
        return np.array(list(itertools.product(GRID, repeat=n)))
    lower, upper = (np.clip(x, -np.pi, np.pi) for x in plant.model.position_limits)
    drawn = np.random.default_rng(0).uniform(lower, upper, (POSES, n))
    return np.vstack([np.reshape(plant.q0, (-1, n))[:1], drawn])


def _stopped_modes(plant, model, q, stop, damping):
    """
    Linearize the arm at rest with every stop in contact: (the pose, q' = 0, the modes).

    At the limits nearest q (where the stops act; q itself for a joint without limits).
    """
    lower, upper = plant.limits.lower, plant.limits.upper
    at = np.where(np.abs(q - lower) <= np.abs(q - upper), lower, upper)
    at = np.where(np.isfinite(at), at, q)
    n, D_inv = q.size, np.linalg.inv(model.D(at))
    Z, I = np.zeros((n, n)), np.eye(n)      # noqa: E741 (I: the identity matrix)
    A = np.block([[Z, I], [-D_inv @ (_gravity_jacobian(model, at) + np.diag(stop[0])),
                           -D_inv @ (damping + np.diag(stop[1]))]])
    return at, np.zeros(n), np.linalg.eigvals(A)


def directions(n):
    """
    Give the signs of the joint speeds `modes` checks the arm at.

    Every direction of two joints, four of more.

    Parameters
    ----------
    n : int
        The joint count.

    Returns
    -------
    list of ndarray, shape (n,)
        The signs, +1 or -1 per joint.

    """
    if n <= 2:
        return [np.array(s) for s in itertools.product((1.0, -1.0), repeat=n)]
    alternate = np.where(np.arange(n) % 2, -1.0, 1.0)
    return [np.ones(n), -np.ones(n), alternate, -alternate]


def modes(plant):
    """
    Compute the modes of the plant's arm linearized at rest and at speed, at each of its poses.

    At rest, and at its `top_speed` in each of `directions`, at each of its `poses`.

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant: its model, motor, backlash, joint limits, torque limit and substeps.

    Returns
    -------
    lambdas : ndarray, shape (m,)
        The eigenvalues (1/s).
    states : ndarray, shape (m, 2, n)
        The (q, q') (rad, rad/s) each mode is of.

    """
    model, backlash = plant.model, plant.backlash
    n = len(model.b)
    Z, I = np.zeros((n, n)), np.eye(n)      # noqa: E741 (I: the identity matrix)
    damping, stop = np.diag(np.asarray(model.b, float)), None
    if plant.limits is not None:    # the stops' stiffness and damping where a joint has a limit
        bounded = np.isfinite(plant.limits.lower) | np.isfinite(plant.limits.upper)
        stop = np.where(bounded, np.broadcast_to([plant.limits.stiffness,
                                                  plant.limits.damping], (2, n)), 0.0)
    qs = poses(plant)
    speed = top_speed(plant, min(np.linalg.eigvalsh(model.D(q))[0] for q in qs))
    lambdas, states = [], []
    for q in qs:
        D_inv = np.linalg.inv(model.D(q))
        Gq = _gravity_jacobian(model, q)
        if backlash is None:
            A = np.block([[Z, I], [-D_inv @ Gq, -D_inv @ damping]])
        else:   # x = (q, q', actuator angle, its rate), the gear in contact
            Ja, Da = (np.broadcast_to(x, n) for x in plant._actuator)
            k, c, Ja_inv = backlash.stiffness * I, backlash.damping * I, np.diag(1.0 / Ja)
            A = np.block([[Z, I, Z, Z],
                          [-D_inv @ (Gq + k), -D_inv @ (damping + c), D_inv @ k, D_inv @ c],
                          [Z, Z, Z, I],
                          [Ja_inv @ k, Ja_inv @ c, -Ja_inv @ k, -Ja_inv @ (c + np.diag(Da))]])
        at = [(q, np.zeros(n), np.linalg.eigvals(A))]
        if plant.limits is not None:
            at.append(_stopped_modes(plant, model, q, stop, damping))
        # D and C q' do not depend on q1 (G does: it is in A above): on the grid of two
        # joints the arm at speed is linearized at one angle of joint 1
        if speed.any() and (n > 2 or q[0] == GRID[0]):
            for signs in directions(n):
                dq = speed * signs
                at.append((q, dq, _moving_modes(model, q, dq)))
        for pose, dq, found in at:
            lambdas.extend(found)
            states.extend([(pose, dq)] * len(found))
    return np.array(lambdas), np.array(states)


def drive_torque(plant):
    """
    Give the largest torque the plant's drive applies at each joint.

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant: its command limit and, with voltage commands, its motor.

    Returns
    -------
    ndarray or float
        The torque limit (N m): the command limit, times the motor's torque per volt with a
        motor.

    """
    return plant.limit * (1.0 if plant.motor is None else plant.motor.gain)
