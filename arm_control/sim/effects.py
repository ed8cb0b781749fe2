"""
Non-ideal parts of the plant, each off unless given to `arm_plant.Plant`.

An actuator dead-zone, backlash in the gear, the encoder's quantization and noise, and end stops
at the joints' position limits. Each is off unless given
to `arm_plant.Plant`; Coulomb friction and stiction are the arm's own (`closed_form.ArmModel`), the
motor drive is `motor.Motor`.
"""

from dataclasses import dataclass

import numpy as np


def dead_zone(u, width):
    """
    Apply the actuator's dead-zone: no output for |u| <= width, u - width sign(u) beyond.

    Parameters
    ----------
    u : ndarray, shape (n,) or (B, n)
        The command (N m, or V).
    width : float or ndarray, shape (n,)
        Half the dead band, >= 0 (in the unit of u).

    Returns
    -------
    ndarray
        The actuator's output (in the unit of u).

    Examples
    --------
    >>> dead_zone(np.array([0.05, -0.3, 1.0]), 0.1)
    array([ 0. , -0.2,  0.9])

    """
    return u - np.clip(u, -width, width)


@dataclass(frozen=True)
class Backlash:
    """
    A gap between the actuator and the link, per joint (the dead-zone model of backlash).

    The actuator side (inertia `inertia` at the joint, plus the rotor's J_m / r^2 with a motor)
    turns freely within +-gap/2 of the link and pushes it through a stiff, damped contact
    beyond.

    Parameters
    ----------
    gap : tuple of float, optional
        Total play of each joint (rad).
    stiffness : float, optional
        Contact stiffness (N m/rad).
    damping : float, optional
        Contact damping (N m s/rad); a contact only pushes, never pulls.
    inertia : float, optional
        Inertia of the actuator side at the joint (kg m^2).

    """

    gap: tuple = (0.0, 0.0)
    stiffness: float = 100.0
    damping: float = 0.3
    inertia: float = 1e-3

    def __post_init__(self):
        if not (np.all(np.asarray(self.gap) >= 0) and self.stiffness > 0 and self.damping >= 0
                and self.inertia > 0):
            raise ValueError(f'backlash: need gap, damping >= 0 and stiffness, inertia > 0, '
                             f'got {self}')

    def torque(self, delta, ddelta):
        """
        Compute the torque through the gear.

        Parameters
        ----------
        delta : ndarray, shape (n,)
            Actuator-minus-link angle (rad).
        ddelta : ndarray, shape (n,)
            Its rate (rad/s).

        Returns
        -------
        ndarray, shape (n,)
            The torque on the link (N m), zero within the gap.

        """
        half = 0.5 * np.asarray(self.gap)
        spring = self.stiffness * dead_zone(delta, half)
        tau = spring + self.damping * ddelta * (spring != 0)
        return np.where(tau * spring > 0, tau, 0.0)


@dataclass(frozen=True, eq=False)
class JointLimits:
    """
    An end stop at each joint's position limits.

    A stiff, damped contact beyond them that pushes the joint back (and, like the backlash
    contact, never pulls), so the plant keeps a joint near its range however it is driven.
    Within the limits it does nothing.

    Parameters
    ----------
    lower, upper : array_like, shape (n,)
        The limits of each joint (rad, or m for a prismatic joint); -inf, inf: none.
    stiffness : float or array_like, shape (n,), optional
        Of each stop (N m/rad).
    damping : float or array_like, shape (n,), optional
        Of each stop (N m s/rad).

    Notes
    -----
    A stop is a fast mode of the arm: sqrt(stiffness / J) for a joint of inertia J, which the
    integrator must resolve (RK4 at step h: well below 2.8 / h; `substeps` shortens h). A torque
    tau holds the joint tau / stiffness past its limit. `for_model` picks the stiffness from the
    inertia each joint moves.

    """

    lower: np.ndarray
    upper: np.ndarray
    stiffness: np.ndarray = 1e4
    damping: np.ndarray = 100.0

    def __post_init__(self):
        for name in ('lower', 'upper', 'stiffness', 'damping'):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float))
        if not (np.all(self.lower < self.upper) and np.all(np.isfinite(self.stiffness))
                and np.all(self.stiffness > 0) and np.all(np.isfinite(self.damping))
                and np.all(self.damping >= 0)):
            raise ValueError(f'joint limits: need lower < upper on every joint, stiffness > 0 '
                             f'and damping >= 0 (finite), got lower {self.lower.tolist()}, upper '
                             f'{self.upper.tolist()}, stiffness {self.stiffness.tolist()}, '
                             f'damping {self.damping.tolist()}')

    @classmethod
    def for_model(cls, model, q, frequency=300.0, zeta=1.0):
        """
        Give the model's position limits with stops tuned on the inertia each joint moves.

        At q with the other joints free, J_i = 1 / (D(q)^-1)_ii: stiffness J_i frequency^2,
        damping 2 zeta J_i frequency.

        The other joints free, not held (d_ii): a distal joint of a coupled arm moves much less
        than d_ii when the joints before it give way (a third of d22 on planar_3dof), and its
        stop tuned on d_ii rang at 6900 /s there, which RK4 at 1 kHz cannot follow. With J_i,
        D^-1 K has trace n frequency^2, so no stop mode exceeds sqrt(n) frequency (D^-1 C:
        n 2 zeta frequency). 300 rad/s suits RK4 at 1 kHz; the plant's step check includes the
        stops (`step_check`).

        Parameters
        ----------
        model : model.ArmModel or urdf.UrdfModel
            The arm, with its `position_limits`.
        q : array_like, shape (n,) or (B, n)
            The pose the inertias are taken at (rad); of B arms for a batched model.
        frequency : float, optional
            The stops' natural frequency (rad/s).
        zeta : float, optional
            Their damping ratio.

        Returns
        -------
        JointLimits
            The stops.

        """
        inertia = 1.0 / np.diagonal(np.linalg.inv(model.D(np.asarray(q, float))), 0, -2, -1)
        return cls(*model.position_limits, inertia * frequency ** 2,
                   2 * zeta * inertia * frequency)

    def torque(self, q, dq):
        """
        Compute the stops' torques, zero within the limits.

        Parameters
        ----------
        q : ndarray, shape (n,) or (B, n)
            Joint positions (rad).
        dq : ndarray, shape (n,) or (B, n)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray
            The torques (N m), pushing back only.

        """
        past = np.maximum(q - self.upper, 0.0) + np.minimum(q - self.lower, 0.0)
        spring = -self.stiffness * past
        tau = spring - self.damping * dq * (past != 0)
        return np.where(tau * spring > 0, tau, 0.0)

    def at_limit(self, q):
        """
        Tell per joint whether it is at or past a limit.

        Parameters
        ----------
        q : ndarray, shape (n,) or (B, n)
            Joint positions (rad).

        Returns
        -------
        ndarray of bool
            True at or past a limit.

        """
        return (q <= self.lower) | (q >= self.upper)


class Sensor:
    """
    What the encoders report: q rounded to a resolution, plus Gaussian noise.

    The noise is drawn from a generator seeded with `seed` (the same seed gives the same noise;
    `reset` starts it again).

    Parameters
    ----------
    resolution : float, optional
        The encoder's step (rad); 0: exact.
    position_noise : float, optional
        Standard deviation of the noise on q (rad).
    velocity_noise : float, optional
        Standard deviation of the noise on q' (rad/s).
    seed : int, optional
        The generator's seed.

    """

    def __init__(self, resolution=0.0, position_noise=0.0, velocity_noise=0.0, seed=0):
        if not (resolution >= 0 and position_noise >= 0 and velocity_noise >= 0):
            raise ValueError(f'sensor: resolution and noise must be >= 0, got {resolution}, '
                             f'{position_noise}, {velocity_noise}')
        self.resolution, self.seed = resolution, seed
        self.position_noise, self.velocity_noise = position_noise, velocity_noise
        self.reset()

    def reset(self):
        """Start the noise again from the seed."""
        self.rng = np.random.default_rng(self.seed)

    def measure(self, q, dq):
        """
        Read the state.

        A reading that is not finite (a resolution or noise beyond the parameters' ranges) is
        not given out: the state itself is, so what the plant publishes stays finite.

        Parameters
        ----------
        q : ndarray, shape (n,) or (B, n)
            Joint positions (rad).
        dq : ndarray, shape (n,) or (B, n)
            Joint velocities (rad/s).

        Returns
        -------
        q, dq : ndarray
            The reading (rad, rad/s).

        """
        q_read, dq_read = q, dq
        if self.resolution:
            q_read = np.round(q / self.resolution) * self.resolution
        if self.position_noise:
            q_read = q_read + self.rng.normal(0.0, self.position_noise, np.shape(q))
        if self.velocity_noise:
            dq_read = dq + self.rng.normal(0.0, self.velocity_noise, np.shape(dq))
        if not (np.isfinite(q_read).all() and np.isfinite(dq_read).all()):
            return q, dq
        return q_read, dq_read


class Sensors:
    """
    The encoders of B scenarios, each a `Sensor` of its own figures and seed, read together.

    Scenario i reads as `Sensor(resolution[i], position_noise[i], velocity_noise[i], seed[i])`
    would, to the last bit: its generator draws the same normals in the same order (its q
    noise, then its q' noise, at each reading), drawn here for `block` readings at a time.

    Parameters
    ----------
    resolution, position_noise, velocity_noise : array_like, shape (B,)
        Each scenario's, as `Sensor` takes them (rad, rad, rad/s), >= 0.
    seed : array_like of int, shape (B,)
        Each scenario's generator seed.
    n : int
        Joint count.
    block : int, optional
        Readings drawn per refill of the noise.

    """

    def __init__(self, resolution, position_noise, velocity_noise, seed, n, block=256):
        self.resolution, self.position_noise, self.velocity_noise = (
            np.asarray(x, float)[:, None] for x in (resolution, position_noise, velocity_noise))
        if not (np.all(self.resolution >= 0) and np.all(self.position_noise >= 0)
                and np.all(self.velocity_noise >= 0)):
            raise ValueError('sensors: resolution and noise must be >= 0')
        self.seed, self.n, self.block = [int(s) for s in seed], n, block
        self._draws = ((self.position_noise[:, 0] > 0).astype(int)
                       + (self.velocity_noise[:, 0] > 0)) * n
        self._rounded = self.resolution[:, 0] > 0
        self._step = np.where(self.resolution > 0, self.resolution, 1.0)
        self.reset()

    def reset(self):
        """Start every scenario's noise again from its seed."""
        self.rngs = [np.random.default_rng(s) for s in self.seed]
        self._noise, self._next = None, self.block

    def _refill(self):
        """Draw the next `block` readings' normals of each scenario: (block, B, 2 n)."""
        noise = np.zeros((self.block, len(self.rngs), 2 * self.n))
        for i, (rng, k) in enumerate(zip(self.rngs, self._draws)):
            if k:
                z = rng.standard_normal((self.block, k))
                if self.position_noise[i, 0] > 0:
                    noise[:, i, :self.n] = z[:, :self.n] * self.position_noise[i, 0]
                    z = z[:, self.n:]
                if self.velocity_noise[i, 0] > 0:
                    noise[:, i, self.n:] = z * self.velocity_noise[i, 0]
        self._noise, self._next = noise, 0

    def measure(self, q, dq):
        """
        Read the B states, each as its `Sensor` would (a reading not finite gives the state).

        Parameters
        ----------
        q : ndarray, shape (B, n)
            Joint positions (rad).
        dq : ndarray, shape (B, n)
            Joint velocities (rad/s).

        Returns
        -------
        q, dq : ndarray, shape (B, n)
            The readings (rad, rad/s).

        """
        if self._next == self.block:
            self._refill()
        noise, self._next = self._noise[self._next], self._next + 1
        q_read = np.where(self._rounded[:, None], np.round(q / self._step) * self._step, q)
        q_read, dq_read = q_read + noise[:, :self.n], dq + noise[:, self.n:]
        bad = ~(np.isfinite(q_read).all(-1) & np.isfinite(dq_read).all(-1))[:, None]
        return np.where(bad, q, q_read), np.where(bad, dq, dq_read)
