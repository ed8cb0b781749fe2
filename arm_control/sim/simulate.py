"""
Run the closed loop offline: a fixed-rate controller, a zero-order hold, RK4 on the arm.

The controller is sampled at a fixed rate, its torque saturated and held over the step
(zero-order hold), the arm (`arm_plant.Plant`) integrated by classical RK4 (eq. 30, `rk4`).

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

from ..reference.signals import sample_run


SERIES = ('q', 'dq', 'q_d', 'dq_d', 'tau_command', 'tau')     # a Run's arrays besides t
PROGRESS_STEPS = 1000     # steps between two calls of a run's progress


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
        The joint torque applied (N m, `arm_plant.Plant.tau`).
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


def simulate(plant, law, reference, duration, rate=1000.0, progress=None):
    """
    Run the closed loop for `duration` seconds at `rate` Hz from the plant's current state.

    At step k (t = k / rate) the law sees the state (as `arm_plant.Plant.measure` reports it)
    and the reference sampled at t; its command is saturated and held until t + 1 / rate.

    With a batched plant (B states) the B scenarios advance together, each with its own arm,
    law and reference where those are batched, and the Run's arrays have shape (N, B, 2).

    Parameters
    ----------
    plant : arm_plant.Plant
        The arm, stepped on from its current state.
    law : independent_joint.PD, PDG, PID or computed_torque.CTC
        The controller, reset before the first step.
    reference : reference.Step, reference.Sine or reference.Trajectory
        What the arm follows: anything with `sample(t)`.
    duration : float
        Length of the run (s), > 0 and at least one control step.
    rate : float, optional
        Control rate (Hz), > 0.
    progress : callable, optional
        Called as progress(k, N) before step k, every PROGRESS_STEPS steps: how a command
        line shows a long run (`cli.progress`).

    Returns
    -------
    Run
        The N = round(duration * rate) steps.

    Examples
    --------
    PD plus gravity compensation (eq. 40) on the source's arm, tuned by eq. 38 (zeta = 1,
    wn = 12 rad/s), for a step of 0.5 rad on each joint: the torque stays within its limit and
    the arm settles on the step.

    >>> from arm_control.sim.arm_plant import Plant
    >>> from arm_control.control.independent_joint import PDG
    >>> from arm_control.control.design import joint_inertias, pd_gains
    >>> from arm_control.model.closed_form import ArmModel
    >>> from arm_control.reference.signals import Step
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
        if progress is not None and not k % PROGRESS_STEPS:
            progress(k, n)
        q[k] = plant.q
        dq[k] = plant.dq
        q_m, dq_m = plant.measure()
        command = tau_command[k] = law.update(t_k, q_m, dq_m, ref)
        tau[k] = plant.step(command, dt)
    return Run(t=t, q_d=q_d, dq_d=dq_d, tau_max=plant.model.tau_max, **out)
