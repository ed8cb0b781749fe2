"""
Offline closed loop: the controller sampled at a fixed rate, its torque saturated and held over
the step (zero-order hold), the arm integrated by classical RK4.

`Plant` is the one integrator of the package: the ROS plant node steps the same object, so a
lockstep run over ROS reproduces `simulate` exactly.
"""

from dataclasses import dataclass

import numpy as np


def rk4_step(model, q, dq, tau, dt):
    """One classical Runge-Kutta step of x = (q, q') under a constant torque."""
    def f(q, dq):
        return dq, model.forward_dynamics(q, dq, tau)
    k1q, k1v = f(q, dq)
    k2q, k2v = f(q + 0.5 * dt * k1q, dq + 0.5 * dt * k1v)
    k3q, k3v = f(q + 0.5 * dt * k2q, dq + 0.5 * dt * k2v)
    k4q, k4v = f(q + dt * k3q, dq + dt * k3v)
    return (q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q),
            dq + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))


class Plant:
    """
    The simulated arm: state (q, q'), torque saturated to +-tau_max and held over each step.

    Parameters
    ----------
    model : ArmModel
    q0, dq0 : initial joint positions (rad) and velocities (rad/s)
    substeps : RK4 steps per control step (1 = one RK4 step per zero-order-hold interval)
    """

    def __init__(self, model, q0=(0.0, 0.0), dq0=(0.0, 0.0), substeps=1):
        if int(substeps) < 1:
            raise ValueError(f'substeps must be at least 1, got {substeps}')
        self.model, self.substeps = model, int(substeps)
        self.q0, self.dq0 = np.array(q0, float), np.array(dq0, float)
        self.reset()

    def reset(self):
        """Put the arm back to its initial state."""
        self.q, self.dq = self.q0.copy(), self.dq0.copy()
        self.tau = np.zeros_like(self.q)

    def step(self, tau_command, dt):
        """Apply the saturated command for dt seconds; return the torque applied."""
        self.tau = np.clip(tau_command, -self.model.tau_max, self.model.tau_max)
        h = dt / self.substeps
        for _ in range(self.substeps):
            self.q, self.dq = rk4_step(self.model, self.q, self.dq, self.tau, h)
        return self.tau


@dataclass
class Run:
    """Time series of a closed-loop run, one row per control step (arrays of shape (N, 2))."""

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
        """Tracking error e = q_d - q (eq. 43)."""
        return self.q_d - self.q


def simulate(plant, law, reference, duration, rate=1000.0):
    """
    Run the closed loop for `duration` seconds at `rate` Hz from the plant's current state.

    At step k (t = k / rate) the law sees the state and the reference sampled at t; its command is
    saturated and held until t + 1 / rate. Returns a `Run` of the N = round(duration * rate)
    steps.
    """
    if not (rate > 0 and duration > 0):
        raise ValueError(f'need rate > 0 and duration > 0, got rate={rate}, duration={duration}')
    n, dt = int(round(duration * rate)), 1.0 / rate
    if n == 0:
        raise ValueError(f'duration {duration} s is less than one control step at {rate} Hz')
    out = {k: np.empty((n, 2)) for k in ('q', 'dq', 'q_d', 'dq_d', 'tau_command', 'tau')}
    t = np.arange(n) * dt
    law.reset()
    for k in range(n):
        ref = reference.sample(t[k])
        out['q'][k], out['dq'][k], out['q_d'][k], out['dq_d'][k] = plant.q, plant.dq, ref.q, ref.dq
        out['tau_command'][k] = law.update(t[k], plant.q, plant.dq, ref)
        out['tau'][k] = plant.step(out['tau_command'][k], dt)
    return Run(t=t, tau_max=plant.model.tau_max, **out)
