"""
The simulated arm: its state, its command limited and held over a step, integrated by RK4.

`Plant` is the one integrator of the package: the ROS plant node steps the same object, so a
lockstep run over ROS reproduces `simulate` exactly. It takes any model of the model interface
(docs/DESIGN.md): the closed form `closed_form.ArmModel` or the Pinocchio model of a URDF
(`urdf.UrdfModel`), with n joints. Two joints are integrated per component
(`rk4.rk4_components`), the innermost loop of the source's arm; more joints on arrays
(`rk4.rk4_arrays`). Joint limits (`effects.JointLimits`) take the array path too.

Batches: the plant holds B states when q0 has shape (B, 2) or the `ArmModel` is batched, and
steps them together, each arm saturated to its own limit. Batches are the closed form's: the
Pinocchio model takes one state.
"""

import numpy as np

from ..model import arrays
from . import effects
from ..control import saturation
from ..model.arrays import join_joints, split_joints
from .rk4 import rk4_arrays, rk4_components


class Plant:
    """
    The simulated arm: state (q, q'), the command limited and held over each step.

    Parameters
    ----------
    model : model.ArmModel or urdf.UrdfModel
        A model of n joints (an `ArmModel` single or a batch of B arms, each saturated to its
        own tau_max): the commands are limited to its `torque_limit`.
    q0, dq0 : array_like, shape (n,) or (B, 2), optional
        Initial joint positions (rad) and velocities (rad/s); (B, 2) for a batch of B
        scenarios (a single q0 is shared by a batched model's arms). Default 0.
    substeps : int, optional
        RK4 steps per control step (1 = one RK4 step per zero-order-hold interval), >= 1.
    motor : motor.Motor, optional
        With a motor the commands are voltages, limited to +-v_max (eqs. 33-34); without
        (None), torques limited to +-tau_max.
    deadzone : float or array_like, shape (n,), optional
        The actuator's dead-zone width per joint, in the commands' unit (`effects`).
    backlash : effects.Backlash, optional
        Backlash in the gear; the actuator side is then a body of its own.
    sensor : effects.Sensor, optional
        What `measure` reports (the integration stays exact).
    limits : effects.JointLimits, optional
        A stiff, damped stop at each joint's position limits.

    Attributes
    ----------
    batch_shape : tuple
        () for one arm, (B,) for a batch.
    tau : ndarray, shape of q
        The joint torque of the last step (N m): the command after its limit and the
        dead-zone, or the motor's torque through the gear (joint_states' effort); a stop's
        torque is not in it.
    at_limit : ndarray of bool, shape of q
        Per joint, True where the joint was at or past a position limit after the last step
        (all False without `limits`).

    """

    def __init__(self, model, q0=None, dq0=None, substeps=1, motor=None, deadzone=None,
                 backlash=None, sensor=None, limits=None):
        if int(substeps) < 1:
            raise ValueError(f'substeps must be at least 1, got {substeps}')
        self.model, self.substeps = model, int(substeps)
        self.motor, self.deadzone, self.backlash, self.sensor = motor, deadzone, backlash, sensor
        self.limits, n = limits, model.n
        self.limit = model.torque_limit if motor is None else motor.v_max
        # the bounds as arrays: a ufunc given a Python float converts it at every call
        self._bounds = -np.asarray(self.limit, float), np.asarray(self.limit, float)
        if motor is not None and backlash is None:
            self.model = motor.arm(model)               # rotor and gear move with the link
        if backlash is not None:    # the actuator side: its inertia and damping at the joint
            self._actuator = (backlash.inertia, 0.0) if motor is None else (
                backlash.inertia + motor.Jr, motor.Br + motor.emf)
        q0, dq0 = (np.zeros(n) if x is None else np.array(x, float) for x in (q0, dq0))
        shapes = {'q0': q0.shape, 'dq0': dq0.shape, 'model': model.batch_shape + (n,)}
        what = f'the plant needs q0, dq0 and the model of shape ({n},) or one (B, {n}), got'
        shape = arrays.common_shape(what, 2, **shapes)
        if shape[-1] != n:
            arrays.common_shape(what, 0, **shapes)       # raises, naming the shapes
        self.q0, self.dq0 = np.broadcast_to(q0, shape).copy(), np.broadcast_to(dq0, shape).copy()
        self.batch_shape = shape[:-1]
        self._per_component = n == 2 and limits is None   # see the module's docstring
        # the states and torques are checked here, once: the steps call the model unchecked
        self.model.forward_dynamics(self.q0, self.dq0, np.zeros(shape))  # takes these states?
        self._acceleration = (self.model.checked_forward_dynamics if limits is None else
                              self._stopped)
        self.reset()

    def reset(self):
        """Put the arm back to its initial state (the actuator centred in any backlash)."""
        self.q, self.dq = self.q0.copy(), self.dq0.copy()
        self.motor_q, self.motor_dq = self.q0.copy(), self.dq0.copy()   # used with backlash
        self.tau = np.zeros_like(self.q)
        self._update_at_limit()
        if self.sensor is not None:
            self.sensor.reset()

    def _update_at_limit(self):
        self.at_limit = (np.zeros(self.q.shape, bool) if self.limits is None else
                         self.limits.at_limit(self.q))

    def _stopped(self, q, dq, tau):
        """Give the forward dynamics with the joint limits' stop torques added to tau."""
        return self.model.checked_forward_dynamics(q, dq, tau + self.limits.torque(q, dq))

    def take_state(self, other):
        """
        Go on from another plant's state (new parameters, same arm).

        A gear that gains backlash starts with the actuator where the link is.

        Parameters
        ----------
        other : Plant
            The plant whose state (q, q', tau, the actuator's angle and rate) this one takes.

        """
        self.q, self.dq, self.tau = other.q, other.dq, other.tau
        self.motor_q, self.motor_dq = ((other.motor_q, other.motor_dq) if other.backlash
                                       is not None else (other.q, other.dq))
        self._update_at_limit()

    def measure(self):
        """
        Read (q, q') as the encoders report them: the state itself without a sensor.

        Returns
        -------
        q : ndarray, shape of q
            Measured joint positions (rad).
        dq : ndarray, shape of q
            Measured joint velocities (rad/s).

        """
        return (self.q, self.dq) if self.sensor is None else self.sensor.measure(self.q, self.dq)

    def step(self, command, dt):
        """
        Apply the limited command for dt seconds.

        Parameters
        ----------
        command : array_like, shape of q
            The controller's command (N m, or V with a motor), limited to +-`limit` and held
            over the step.
        dt : float
            Step length (s), divided into `substeps` RK4 steps.

        Returns
        -------
        ndarray, shape of q
            The joint torque of the step (`tau`, N m).

        """
        u = saturation.clip(command, *self._bounds)
        if self.deadzone is not None:
            u = effects.dead_zone(u, self.deadzone)
        if self.backlash is not None:
            return self._step_backlash(u, dt)
        if not self._per_component:
            return self._step_arrays(u, dt)
        h, tau = dt / self.substeps, split_joints(u if self.motor is None else self.motor.gain * u)
        x = [*split_joints(self.q), *split_joints(self.dq)]
        self.tau = u if self.motor is None else self.motor.torque(u, self.dq)
        for _ in range(self.substeps):
            x = rk4_components(self.model, x, tau, h)
        self.q, self.dq = join_joints(x[0], x[1]), join_joints(x[2], x[3])
        return self.tau

    def _step_arrays(self, u, dt):
        """Take `step` on n joints (or with joint limits): RK4 on arrays."""
        h, drive = dt / self.substeps, u if self.motor is None else self.motor.gain * u
        if drive.shape != self.q.shape:     # a command shared by a batch, or not of the arm
            drive = np.broadcast_to(drive, self.q.shape)
        self.tau = u if self.motor is None else self.motor.torque(u, self.dq)
        q, dq = self.q, self.dq
        for _ in range(self.substeps):
            q, dq = rk4_arrays(self._acceleration, q, dq, drive, h)
        self.q, self.dq = q, dq
        if self.limits is not None:
            self._update_at_limit()
        return self.tau

    def _step_backlash(self, u, dt):
        """
        Take `step` with backlash: the arm and the actuator side as two bodies.

        They are joined by `backlash.torque`: x = (q, q', actuator angle, its rate), RK4 on
        arrays. With a motor the actuator side carries the rotor's inertia, friction and
        back-EMF (`motor.Motor`), the arm its links alone.

        """
        motor, bl = self.motor, self.backlash
        (inertia, damping), drive = self._actuator, u if motor is None else motor.gain * u

        def f(x):
            q, dq, th, dth = x
            through = bl.torque(th - q, dth - dq)
            return np.stack([dq, self._acceleration(q, dq, through), dth,
                             (drive - damping * dth - through) / inertia])
        self.tau = u if motor is None else motor.torque(u, self.motor_dq)
        x, h = np.stack([self.q, self.dq, self.motor_q, self.motor_dq]), dt / self.substeps
        for _ in range(self.substeps):
            k1 = f(x)
            k2 = f(x + 0.5 * h * k1)
            k3 = f(x + 0.5 * h * k2)
            k4 = f(x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.q, self.dq, self.motor_q, self.motor_dq = x
        if self.limits is not None:
            self._update_at_limit()
        return self.tau
