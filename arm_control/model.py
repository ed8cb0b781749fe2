"""
Dynamics of the planar two-link arm of the source document (DESIGN.md section 1).

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

Assumptions, as in the source's section 7.1: two revolute joints in a vertical plane, rigid links,
the arm driven directly in torque (motor dynamics neglected, gear ratio r = 1), viscous friction
plus optional Coulomb friction, gravity g along -y. A motor behind a gear adds its rotor inertia
J_m / r^2 to D's diagonal (`Jr`, eq. 33; see `motor`). q1 is link 1's angle from the horizontal, q2
link 2's angle relative to link 1 (the URDF convention), so q = (0, 0) is the arm stretched out
horizontally.

Every function takes q and dq with the joint index on the last axis, so one call serves a single
state of shape (2,) or a batch of shape (..., 2). A model may itself be a batch of B arms (each
parameter of its own, see `ArmModel`), which then answers states of shape (B, 2) or (..., B, 2)
with each arm's own dynamics: `simulate` runs B scenarios in one vectorized loop that way.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from .batch import join_joints, split_joints
from .model_dynamics import ClosedFormDynamics
from .model_params import COULOMB, JOINT_PARAMETERS, SCALAR_PARAMETERS, parameters
from .model_urdf import urdf_text

# the parameters' names are model_params', the joint components' helpers batch's (the
# simulation imports the helpers from here)
__all__ = ['COULOMB', 'JOINT_PARAMETERS', 'SCALAR_PARAMETERS', 'ArmModel', 'join_joints',
           'split_joints']


@dataclass(frozen=True)
class ArmModel(ClosedFormDynamics):
    """
    Parameters of the two-link arm (SI units), defaults from the source's section 7.1.

    The closed form of the model interface (docs/DESIGN.md), which `urdf_model.UrdfModel`
    shares: n, joint_names, D, C, Cdq, G, F, V, forward and inverse dynamics, torque and
    position limits. Both joints are continuous (no position limits). The dynamics are those of
    its base, `model_dynamics.ClosedFormDynamics`; this class holds the parameters.

    Parameters
    ----------
    L : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Link lengths L1, L2 (m).
    m : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Link masses m1, m2 (kg).
    I : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Link inertias about their centres of mass, normal to the plane (kg m^2).
    b : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Viscous friction coefficients b1, b2 (N m s/rad).
    lc : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Distance of each centre of mass from its joint (m); default L / 2.
    fc : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Coulomb friction torques (N m); default 0.
    fs : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Breakaway (static) friction torques of 'stiction' (N m); below fc counts as fc.
    Jr : tuple of float or ndarray, shape (2,) or (B, 2), optional
        Rotor inertia reflected to each joint, J_m / r^2 (kg m^2), added to D's diagonal.
    g : float or ndarray, shape (B,), optional
        Gravitational acceleration (m/s^2).
    tau_max : float or ndarray, shape (B,), optional
        Actuator torque limit, |tau_i| <= tau_max (N m).
    coulomb_band : float or ndarray, shape (B,), optional
        The velocity band of 'smooth' and 'stiction' (rad/s).
    coulomb : {'sign', 'smooth', 'stiction'}, optional
        How Coulomb friction behaves near q' = 0: 'sign' (fc sign(q')), 'smooth'
        (fc tanh(q' / coulomb_band)) or 'stiction' (Karnopp: a joint slower than coulomb_band
        sticks while the torque needed to hold it is within fs, and slides against fc beyond).

    Raises
    ------
    ValueError
        A parameter of the wrong shape, a non-positive length, mass or inertia, a negative
        friction, or an unknown `coulomb`, naming the parameter.

    Notes
    -----
    A batch of B arms: give any per-joint parameter as an array of shape (B, 2) (the joint on
    the last axis, as for q) and `g`, `tau_max` as scalars or arrays of shape (B,); parameters
    given once are shared by the B arms. `ArmModel.stack(models)` builds the same from B single
    models, `unstack()` gives them back. Every method then takes states of shape (B, 2) (or
    (..., B, 2)) and answers for each arm its own dynamics (`urdf` excepted). A single model
    keeps its parameters as tuples of floats; a batched one as read-only arrays of shape (B, 2)
    and (B,). `batch_shape` is () or (B,).

    Examples
    --------
    The source's arm held stretched out horizontally (q = 0) needs the gravity torques G(0)
    (N m), those of the links' weights at their centres of mass; gravity compensation cancels
    them:

    >>> arm = ArmModel()
    >>> (m1, m2), (lc1, lc2), L1, g = arm.m, arm.lc, arm.L[0], arm.g
    >>> q, dq = np.zeros(2), np.zeros(2)
    >>> bool(np.allclose(arm.G(q), [(m1 * lc1 + m2 * L1 + m2 * lc2) * g, m2 * lc2 * g]))
    True
    >>> arm.G(q).round(4)
    array([0.5706, 0.1815])
    >>> arm.forward_dynamics(q, dq, arm.G(q))
    array([0., 0.])

    A batch of two arms, the second carrying 0.1 kg at its tip (L = (0.095, 0.1) m): its
    payload's weight adds 0.1 g (L1 + L2) and 0.1 g L2:

    >>> both = ArmModel.stack([arm, arm.with_payload(0.1)])
    >>> both.batch_shape
    (2,)
    >>> tau = both.G(np.zeros((2, 2)))
    >>> (tau[1] - tau[0]).round(4)
    array([0.1913, 0.0981])

    """

    L: tuple = (0.095, 0.1)
    m: tuple = (0.095, 0.37)
    I: tuple = (2.27e-2, 2.27e-2)
    b: tuple = (0.24, 0.16)
    lc: tuple = None
    fc: tuple = (0.0, 0.0)
    fs: tuple = (0.0, 0.0)
    Jr: tuple = (0.0, 0.0)
    g: float = 9.81
    tau_max: float = 1.18
    coulomb_band: float = 0.01
    coulomb: str = 'sign'
    _p: dict = field(init=False, repr=False, compare=False)
    n = 2                               # joints (class attributes, not parameters)
    joint_names = ('joint1', 'joint2')

    def __post_init__(self):
        values, p = parameters(self)
        for name, x in values.items():
            object.__setattr__(self, name, x)
        object.__setattr__(self, '_p', p)

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self.coulomb == other.coulomb and all(
            np.array_equal(getattr(self, name), getattr(other, name))
            for name in JOINT_PARAMETERS + SCALAR_PARAMETERS)

    @property
    def batch_shape(self):
        """() for a single arm, (B,) for a batch of B arms."""
        return np.shape(self.g)

    @property
    def torque_limit(self):
        """tau_max shaped to bound torques of shape (2,) (a float) or (B, 2) (shape (B, 1))."""
        return self._p['tau_limit']

    @property
    def position_limits(self):
        """(lower, upper) of each joint: none, both joints turn freely (-inf, inf)."""
        return np.full(2, -np.inf), np.full(2, np.inf)

    @classmethod
    def stack(cls, models):
        """
        Stack B single models into one batched model: parameters of shape (B, 2) and (B,).

        Parameters
        ----------
        models : iterable of ArmModel
            Single models of one `coulomb` kind; `models[i]` is scenario i of the batch.

        Returns
        -------
        ArmModel
            The batch; `unstack` gives the models back.

        """
        models = list(models)
        if not models or any(model.batch_shape for model in models):
            raise ValueError('ArmModel.stack takes a non-empty sequence of single ArmModels')
        if len({model.coulomb for model in models}) > 1:
            raise ValueError('ArmModel.stack needs models of one coulomb kind')
        return cls(coulomb=models[0].coulomb,
                   **{name: np.array([getattr(model, name) for model in models])
                      for name in JOINT_PARAMETERS + SCALAR_PARAMETERS})

    def unstack(self):
        """
        Split a batch into its single models, in order.

        Returns
        -------
        list of ArmModel
            The B models of the batch; a single model gives [self].

        """
        if not self.batch_shape:
            return [self]
        names = JOINT_PARAMETERS + SCALAR_PARAMETERS
        return [ArmModel(coulomb=self.coulomb, **{name: getattr(self, name)[i] for name in names})
                for i in range(self.batch_shape[0])]

    def with_payload(self, mass):
        """
        Give the arm carrying a point mass at the tip of link 2.

        Link 2's mass, centre of mass and inertia about it (parallel-axis theorem) change.

        Parameters
        ----------
        mass : float or ndarray, shape (B,)
            The payload (kg), one per arm of a batch; 0 gives the arm itself.

        Returns
        -------
        ArmModel
            The arm with its payload.

        """
        mass = np.asarray(mass, float)
        if np.any(~(mass >= 0)):
            raise ValueError(f'payload mass must be non-negative, got {mass}')
        if not np.any(mass):
            return self
        (m1, m2), (lc1, lc2), (I1, I2), (_, L2) = (
            np.moveaxis(np.asarray(x, float), -1, 0) for x in (self.m, self.lc, self.I, self.L))
        m2p = m2 + mass
        lc2p = (m2 * lc2 + mass * L2) / m2p
        I2p = I2 + m2 * (lc2 - lc2p) ** 2 + mass * (L2 - lc2p) ** 2
        return replace(self, m=join_joints(*np.broadcast_arrays(m1, m2p)),
                       lc=join_joints(*np.broadcast_arrays(lc1, lc2p)),
                       I=join_joints(*np.broadcast_arrays(I1, I2p)))

    def with_rotor(self, Jr, b):
        """
        Give the arm driven through motors behind rigid gears (`motor.Motor.arm`).

        Parameters
        ----------
        Jr : float or array_like, shape (2,) or (B, 2)
            Rotor inertia reflected to each joint, J_m / r^2 (kg m^2), added to D's diagonal.
        b : float or array_like, shape (2,) or (B, 2)
            Viscous damping added to each joint's (N m s/rad).

        Returns
        -------
        ArmModel
            The arm with the rotors.

        """
        return replace(self, Jr=np.add(self.Jr, Jr), b=np.add(self.b, b))

    def urdf(self, joints=('joint1', 'joint2'), name='arm_control_2dof'):
        """
        Write the arm as URDF text, for ROS tools and other rigid-body libraries.

        Parameters
        ----------
        joints : tuple of str, optional
            The names of the two joints.
        name : str, optional
            The robot's name.

        Returns
        -------
        str
            The URDF document (`model_urdf.urdf_text`).

        Notes
        -----
        The model's plane (x, y) with gravity along -y is the URDF's x-z plane with gravity along
        -z; both joints turn about -y, so a positive angle raises the link as in the model.

        """
        if self.batch_shape:
            raise ValueError(f'urdf describes one arm, this model is a batch of '
                             f'{self.batch_shape[0]}: take one of unstack()')
        return urdf_text(self, joints, name)
