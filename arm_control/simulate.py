"""
Run the closed loop offline: a fixed-rate controller, a zero-order hold, RK4 on the arm.

The controller is sampled at a fixed rate, its torque saturated and held over the step
(zero-order hold), the arm integrated by classical RK4 (eq. 30).

`Plant` is the one integrator of the package: the ROS plant node steps the same object, so a
lockstep run over ROS reproduces `simulate` exactly. It takes any model of the model interface
(docs/DESIGN.md): the closed form `model.ArmModel` or the Pinocchio model of a URDF
(`urdf_model.UrdfModel`), with n joints. Two joints are integrated per component (Python floats,
the model's `accelerations`), the innermost loop of the source's arm; more joints on arrays
(the model's `forward_dynamics`). Joint limits (`effects.JointLimits`) take the array path too.

Batches: B scenarios run as one vectorized loop when the plant holds B states (q0 of shape
(B, 2), or a batched `ArmModel`). The law, the model and the reference may each be batched
(parameters of shape (B, ...), see their modules) or single (shared by the B scenarios), and the
`Run` then holds arrays of shape (N, B, 2) (`Run.scenario(i)` takes one out). It is one code
path: the integrator steps the joint components, Python floats for one arm and arrays of shape
(B,) for a batch, so a batch of one gives the single run's numbers (the tests check 1e-12; here
they agree to the last bit). Batches are the closed form's: the Pinocchio model takes one state.
"""

from dataclasses import dataclass

import numpy as np

from . import batch, effects, saturation
from .model import join_joints, split_joints
from .reference import sample_run


def rk4_step(model, q, dq, tau, dt):
    """
    Take one classical Runge-Kutta step of x = (q, q') under a constant torque.

    Parameters
    ----------
    model : model.ArmModel or urdf_model.UrdfModel
        The arm: two joints are stepped per component (`model.accelerations`), n on arrays
        (`model.forward_dynamics`).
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
        return _rk4_n(model.forward_dynamics, q, dq, tau, dt)
    x = _rk4(model, [*split_joints(q), *split_joints(dq)], split_joints(tau), dt)
    return join_joints(x[0], x[1]), join_joints(x[2], x[3])


def _rk4_n(acceleration, q, dq, tau, dt):
    """
    Take one RK4 step of x = (q, q') on arrays of n joints.

    q'' = acceleration(q, q', tau): a model's forward dynamics, or that with joint-limit torques
    added.

    """
    h = 0.5 * dt
    a1 = acceleration(q, dq, tau)
    v2 = dq + h * a1
    a2 = acceleration(q + h * dq, v2, tau)
    v3 = dq + h * a2
    a3 = acceleration(q + h * v2, v3, tau)
    v4 = dq + dt * a3
    a4 = acceleration(q + dt * v3, v4, tau)
    s = dt / 6
    return q + s * (dq + 2 * (v2 + v3) + v4), dq + s * (a1 + 2 * (a2 + a3) + a4)


def _rk4(model, x, tau, dt):
    """
    Take `rk4_step` on the components x = [q1, q2, q1', q2'] and tau = (tau1, tau2).

    The components are Python floats for one arm, arrays of shape (B,) for a batch
    (`model.accelerations` takes both). Written out per component: this is the innermost loop
    of every simulation.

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


class Plant:
    """
    The simulated arm: state (q, q'), the command limited and held over each step.

    Parameters
    ----------
    model : model.ArmModel or urdf_model.UrdfModel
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
        shape = batch.common_shape(what, 2, **shapes)
        if shape[-1] != n:
            batch.common_shape(what, 0, **shapes)       # raises, naming the shapes
        self.q0, self.dq0 = np.broadcast_to(q0, shape).copy(), np.broadcast_to(dq0, shape).copy()
        self.batch_shape = shape[:-1]
        self._per_component = n == 2 and limits is None   # see the module's docstring
        self._acceleration = self.model.forward_dynamics if limits is None else self._stopped
        self.model.forward_dynamics(self.q0, self.dq0, np.zeros(shape))  # takes these states?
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
        return self.model.forward_dynamics(q, dq, tau + self.limits.torque(q, dq))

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
            x = _rk4(self.model, x, tau, h)
        self.q, self.dq = join_joints(x[0], x[1]), join_joints(x[2], x[3])
        return self.tau

    def _step_arrays(self, u, dt):
        """Take `step` on n joints (or with joint limits): RK4 on arrays."""
        h, drive = dt / self.substeps, u if self.motor is None else self.motor.gain * u
        self.tau = u if self.motor is None else self.motor.torque(u, self.dq)
        q, dq = self.q, self.dq
        for _ in range(self.substeps):
            q, dq = _rk4_n(self._acceleration, q, dq, drive, h)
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


SERIES = ('q', 'dq', 'q_d', 'dq_d', 'tau_command', 'tau')     # a Run's arrays besides t


@dataclass
class Run:
    """
    Time series of a closed-loop run, one row per control step.

    The series are arrays of shape (N, n), or (N, B, 2) for a batch of B scenarios.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Time of each control step (s).
    q : ndarray, shape (N, n) or (N, B, 2)
        Joint positions (rad).
    dq : ndarray, shape (N, n) or (N, B, 2)
        Joint velocities (rad/s).
    q_d : ndarray, shape (N, n) or (N, B, 2)
        Reference positions (rad).
    dq_d : ndarray, shape (N, n) or (N, B, 2)
        Reference velocities (rad/s).
    tau_command : ndarray, shape (N, n) or (N, B, 2)
        The law's command before its limit (N m, or V with a motor).
    tau : ndarray, shape (N, n) or (N, B, 2)
        The joint torque applied (N m, `Plant.tau`).
    tau_max : float or ndarray, shape (B,) or (n,)
        The model's torque limit (N m): a float for the closed form (shape (B,) for a batch),
        one limit per joint, shape (n,), for a URDF's arm.

    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    q_d: np.ndarray
    dq_d: np.ndarray
    tau_command: np.ndarray
    tau: np.ndarray
    tau_max: float

    @property
    def e(self):
        """Tracking error e = q_d - q (eq. 43), rad."""
        return self.q_d - self.q

    @property
    def batch_shape(self):
        """Give the batch's shape: () for a single run, (B,) for a batch."""
        return self.q.shape[1:-1]

    def scenario(self, i):
        """
        Take scenario i of a batched run out as a single Run (for `analysis.metrics`, plots).

        Parameters
        ----------
        i : int
            The scenario's index in the batch.

        Returns
        -------
        Run
            Its series, of shape (N, 2), and its tau_max.

        """
        if not self.batch_shape:
            raise ValueError('scenario(i) needs a batched run; this one is single')
        return Run(t=self.t, **{k: getattr(self, k)[:, i] for k in SERIES},
                   tau_max=self.tau_max[i] if np.ndim(self.tau_max) else self.tau_max)

    def last(self, seconds):
        """
        Keep the last `seconds` of the run, where a residual error or a limit cycle shows.

        Parameters
        ----------
        seconds : float
            Length of the window kept, counted back from the last step (s).

        Returns
        -------
        Run
            The rows with t >= t[-1] - seconds.

        """
        keep = self.t >= self.t[-1] - seconds
        return Run(t=self.t[keep], **{k: getattr(self, k)[keep] for k in SERIES},
                   tau_max=self.tau_max)


def _check_batch(plant, law, reference):
    """Check that law and reference are single or of the plant's batch (ValueError names it)."""
    shapes = {'law': getattr(law, 'batch_shape', ()),
              'reference': getattr(reference, 'batch_shape', ())}
    batch = getattr(plant, 'batch_shape', ())
    misfits = {name: s for name, s in shapes.items() if s and s != batch}
    if misfits:
        listed = ', '.join(f'{name} {s}' for name, s in misfits.items())
        raise ValueError(f'batch sizes differ: the plant has batch shape {batch}, '
                         f'{listed} (give q0 of shape (B, 2) for a batch of B)')


def simulate(plant, law, reference, duration, rate=1000.0):
    """
    Run the closed loop for `duration` seconds at `rate` Hz from the plant's current state.

    At step k (t = k / rate) the law sees the state (as `Plant.measure` reports it) and the
    reference sampled at t; its command is saturated and held until t + 1 / rate.

    With a batched plant (B states) the B scenarios advance together, each with its own arm,
    law and reference where those are batched, and the Run's arrays have shape (N, B, 2).

    Parameters
    ----------
    plant : Plant
        The arm, stepped on from its current state.
    law : control_laws.PD, PDG, PID or computed_torque.CTC
        The controller, reset before the first step.
    reference : reference.Step, reference.Sine or reference.Trajectory
        What the arm follows: anything with `sample(t)`.
    duration : float
        Length of the run (s), > 0 and at least one control step.
    rate : float, optional
        Control rate (Hz), > 0.

    Returns
    -------
    Run
        The N = round(duration * rate) steps.

    Examples
    --------
    PD plus gravity compensation (eq. 40) on the source's arm, tuned by eq. 38 (zeta = 1,
    wn = 12 rad/s), for a step of 0.5 rad on each joint: the torque stays within its limit and
    the arm settles on the step.

    >>> from arm_control.control_laws import PDG
    >>> from arm_control.design import joint_inertias, pd_gains
    >>> from arm_control.model import ArmModel
    >>> from arm_control.reference import Step
    >>> arm = ArmModel()
    >>> Kp, Kd = pd_gains(zeta=1.0, wn=12.0, Jp=joint_inertias(arm, np.zeros(2)))
    >>> run = simulate(Plant(arm), PDG(Kp, Kd, model=arm), Step([0.5, -0.5]), 2.0, rate=500.0)
    >>> run.q.shape
    (1000, 2)
    >>> bool(np.all(np.abs(run.tau) <= arm.tau_max)), bool(np.all(np.abs(run.e[-1]) < 1e-3))
    (True, True)

    """
    if not (rate > 0 and duration > 0):
        raise ValueError(f'need rate > 0 and duration > 0, got rate={rate}, duration={duration}')
    n, dt = int(round(duration * rate)), 1.0 / rate
    if n == 0:
        raise ValueError(f'duration {duration} s is less than one control step at {rate} Hz')
    _check_batch(plant, law, reference)
    out = {k: np.empty((n,) + plant.q.shape) for k in ('q', 'dq', 'tau_command', 'tau')}
    q, dq, tau_command, tau = out.values()
    t = np.arange(n) * dt
    samples, q_d, dq_d = sample_run(reference, t, plant.q.shape)
    law.reset()
    # Python floats for t: cheaper than numpy scalars
    for k, (t_k, ref) in enumerate(zip(t.tolist(), samples)):
        q[k] = plant.q
        dq[k] = plant.dq
        q_m, dq_m = plant.measure()
        command = tau_command[k] = law.update(t_k, q_m, dq_m, ref)
        tau[k] = plant.step(command, dt)
    return Run(t=t, q_d=q_d, dq_d=dq_d, tau_max=plant.model.tau_max, **out)
