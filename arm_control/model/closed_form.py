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

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .arrays import common_shape, join_joints, split_joints
from .stiction import stick_slip

JOINT_PARAMETERS = ('L', 'm', 'I', 'b', 'lc', 'fc', 'fs', 'Jr')   # per joint: (2,) or (B, 2)
SCALAR_PARAMETERS = ('g', 'tau_max', 'coulomb_band')     # shared by the joints: scalar or (B,)
COULOMB = ('sign', 'smooth', 'stiction')


def _sign(x):
    return float((x > 0) - (x < 0))


_FLOAT_FUNCTIONS = (math.cos, math.sin, _sign)     # cos, sin, sign of one state's components
_ARRAY_FUNCTIONS = (np.cos, np.sin, np.sign)      # and of a batch's


def _parameters(arm):
    """
    Check an arm's parameters and compute the constant groups of D, C and G (eq. 41).

    Parameters
    ----------
    arm : ArmModel
        The arm as given (`lc` None: L / 2).

    Returns
    -------
    values : dict
        Each parameter of JOINT_PARAMETERS and SCALAR_PARAMETERS as the arm keeps it: tuples of
        floats and floats for a single arm, read-only arrays of shape (B, 2) and (B,) for a
        batch.
    p : dict
        The constant groups (Python floats for a single arm, arrays of shape (B,) for a batch),
        'tau_limit' and how Coulomb friction behaves ('coulomb' False when there is none).

    Raises
    ------
    ValueError
        A parameter of the wrong shape, a non-positive length, mass or inertia, a negative
        friction, or an unknown `coulomb`, naming the parameter.

    """
    given = {name: np.asarray(np.asarray(arm.L) / 2 if name == 'lc' and arm.lc is None
                              else getattr(arm, name), float)
             for name in JOINT_PARAMETERS + SCALAR_PARAMETERS}
    for name in JOINT_PARAMETERS:
        if given[name].ndim not in (1, 2) or given[name].shape[-1] != 2:
            raise ValueError(f'arm.{name} must have shape (2,) or (B, 2), got shape '
                             f'{given[name].shape}')
    for name in SCALAR_PARAMETERS:
        if given[name].ndim > 1:
            raise ValueError(f'arm.{name} must be a scalar or of shape (B,), got shape '
                             f'{given[name].shape}')
    shapes = {name: x.shape[:-1] if name in JOINT_PARAMETERS else x.shape
              for name, x in given.items()}
    batch = common_shape('arm parameters of different batch sizes', 1,
                         **{name: s for name, s in shapes.items() if s})
    for name in ('L', 'm', 'I', 'lc'):
        if np.any(~(given[name] > 0)):
            raise ValueError(f'arm.{name} must be positive, got {given[name].tolist()}')
    for name in ('b', 'fc', 'fs', 'Jr'):
        if np.any(~(given[name] >= 0)):
            raise ValueError(f'arm.{name} must be non-negative, got '
                             f'{given[name].tolist()}')
    if np.any(~(given['g'] >= 0)) or np.any(~(given['tau_max'] > 0)):
        raise ValueError(f'need g >= 0 and tau_max > 0, got g={arm.g}, '
                         f'tau_max={arm.tau_max}')
    if arm.coulomb not in COULOMB or np.any(~(given['coulomb_band'] > 0)):
        raise ValueError(f'coulomb must be one of {COULOMB} with coulomb_band > 0, got '
                         f'{arm.coulomb!r}, {arm.coulomb_band}')
    values = {}
    for name, x in given.items():
        if batch:   # read-only arrays of the full batch shape
            x = np.broadcast_to(x, batch + x.shape[len(shapes[name]):]).copy()
            x.flags.writeable = False
        else:
            x = tuple(x.tolist()) if x.ndim else float(x)
        values[name] = x
    (L1, _), (m1, m2), (lc1, lc2), (I1, I2), (b1, b2), (fc1, fc2), (fs1, fs2), (j1, j2) = (
        np.moveaxis(given[name], -1, 0) for name in ('L', 'm', 'lc', 'I', 'b', 'fc', 'fs',
                                                     'Jr'))
    g = given['g']
    p = {   # the constant groups of D, C and G, computed once
        'a11': m1 * lc1**2 + m2 * (L1**2 + lc2**2) + I1 + I2,
        'a12': m2 * lc2**2 + I2,
        'a2': m2 * L1 * lc2,
        'g1': (m1 * lc1 + m2 * L1) * g,
        'g2': m2 * lc2 * g,
        'b1': b1, 'b2': b2, 'fc1': fc1, 'fc2': fc2,
        'fs1': np.maximum(fs1, fc1), 'fs2': np.maximum(fs2, fc2),
        'band': given['coulomb_band'],
    }
    p['d11'], p['d22'] = p['a11'] + j1, p['a12'] + j2    # + 0.0 leaves them as they were
    # a single arm computes with Python floats (faster than numpy scalars), a batch with
    # arrays of shape (B,); 'tau_limit' broadcasts against torques of shape (2,) or (B, 2)
    p = ({k: float(v) for k, v in p.items()} if not batch else
         {k: np.broadcast_to(v, batch).copy() for k, v in p.items()})
    tau_max = values['tau_max']
    p['tau_limit'] = tau_max if not batch else tau_max[:, np.newaxis]
    sticks = arm.coulomb == 'stiction' and np.any(given['fs'])
    p['coulomb'] = arm.coulomb if np.any(given['fc']) or sticks else False   # off: no work
    p['stiction'] = p['coulomb'] == 'stiction'
    # _terms' constants at once: -a2 and 2 a2 are exact, so its arithmetic is that of
    # the expressions written with a2
    p['terms'] = (-p['a2'], 2 * p['a2'], *(p[k] for k in (
        'a2', 'a12', 'd11', 'd22', 'b1', 'b2', 'g1', 'g2')))
    return values, p


@dataclass(frozen=True)
class ArmModel:
    """
    Parameters of the two-link arm (SI units), defaults from the source's section 7.1.

    The closed form of the model interface (docs/DESIGN.md), which `urdf.UrdfModel`
    shares: n, joint_names, D, C, Cdq, G, F, V, forward and inverse dynamics, torque and
    position limits. Both joints are continuous (no position limits). D, C, G, F and V are
    written term by term; the forward and inverse dynamics, the inner loops of the integrator
    and of CTC, are written out once on their own (`_terms`; tests check that they agree).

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
        values, p = _parameters(self)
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

    def D(self, q):
        """
        Inertia matrix of eq. 41 at q.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (2, 2) or (..., 2, 2)
            D(q) (kg m^2), symmetric positive definite.

        """
        p, c2 = self._p, np.cos(q[..., 1])
        d11 = p['d11'] + 2 * p['a2'] * c2
        d12 = p['a12'] + p['a2'] * c2
        d22 = p['d22'] + 0 * c2
        return np.stack([np.stack([d11, d12], -1), np.stack([d12, d22], -1)], -2)

    def C(self, q, dq):
        """
        Coriolis and centripetal matrix from the Christoffel symbols.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2, 2) or (..., 2, 2)
            C(q, q') (kg m^2/s); D' - 2 C is skew-symmetric.

        """
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([np.stack([h * dq2, h * (dq1 + dq2)], -1),
                         np.stack([-h * dq1, 0 * h], -1)], -2)

    def Cdq(self, q, dq):
        """
        Coriolis and centripetal torques C(q, q') q'.

        C(q, q') q' = (h (2 q1' q2' + q2'^2), -h q1'^2) with h = -m2 L1 lc2 sin q2.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            The torques (N m).

        """
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([h * (2 * dq1 * dq2 + dq2**2), -h * dq1**2], -1)

    def G(self, q):
        """
        Gravity torques, dP/dq.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            G(q) (N m).

        """
        (q1, q2), p = split_joints(q), self._p
        cos = math.cos if type(q1) is float else np.cos
        try:
            c1, c12 = cos(q1), cos(q1 + q2)
        except ValueError:      # math's answer to an infinite angle; numpy's is NaN
            c1 = c12 = math.nan
        g12 = p['g2'] * c12
        return join_joints(p['g1'] * c1 + g12, g12)

    def F(self, dq):
        """
        Friction torques: viscous b q' plus Coulomb fc sign(q').

        fc tanh(q' / coulomb_band) if 'smooth'; 'stiction' holds a slow joint in
        `forward_dynamics`, this is its sliding friction.

        Parameters
        ----------
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            F(q') (N m).

        """
        shape = np.tanh(dq / self._band()) if self.coulomb == 'smooth' else np.sign(dq)
        return np.asarray(self.b) * dq + np.asarray(self.fc) * shape

    def _band(self):
        """coulomb_band shaped to divide velocities of shape (2,) or (B, 2)."""
        return np.asarray(self.coulomb_band)[..., np.newaxis]

    def V(self, q, dq):
        """
        Velocity and gravity torques C(q, q') q' + F(q') + G(q), eq. 41.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            V(q, q') (N m).

        """
        return self.Cdq(q, dq) + self.F(dq) + self.G(q)

    def kinetic_energy(self, q, dq):
        """
        Kinetic energy T = q'^T D(q) q' / 2.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        float or ndarray, shape (...,)
            T (J).

        """
        return 0.5 * np.einsum('...i,...ij,...j->...', dq, self.D(q), dq)

    def potential_energy(self, q):
        """
        Potential energy P, zero with both links horizontal; G is its gradient.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        float or ndarray, shape (...,)
            P (J).

        """
        return self._p['g1'] * np.sin(q[..., 0]) + self._p['g2'] * np.sin(q[..., 0] + q[..., 1])

    def _terms(self, q1, q2, dq1, dq2, coulomb=True):
        """
        Write out d11, d12, d22 of D(q) and the components of V(q, q') = C q' + F + G.

        Coulomb friction is left out of V with coulomb=False.

        The joint components are Python floats for a single state (see `split_joints`), arrays
        of shape (...,) or (..., B) for a batch of states or of arms.
        """
        p = self._p
        minus_a2, two_a2, a2, a12, d11, d22, b1, b2, g1, g2 = p['terms']
        cos, sin, sign = _FLOAT_FUNCTIONS if type(q1) is float else _ARRAY_FUNCTIONS
        try:
            c1, c2, s2, c12 = cos(q1), cos(q2), sin(q2), cos(q1 + q2)
        except ValueError:      # math's answer to an infinite angle; numpy's is NaN
            c1 = c2 = s2 = c12 = math.nan
        h, g12 = minus_a2 * s2, g2 * c12
        v1 = h * (2 * dq1 * dq2 + dq2 * dq2) + b1 * dq1
        v2 = -h * dq1 * dq1 + b2 * dq2
        if coulomb and p['coulomb']:    # optional: no work for it when fc is zero
            s1, s2 = ((np.tanh(dq1 / p['band']), np.tanh(dq2 / p['band']))
                      if p['coulomb'] == 'smooth' else (sign(dq1), sign(dq2)))
            v1, v2 = v1 + p['fc1'] * s1, v2 + p['fc2'] * s2
        v1, v2 = v1 + g1 * c1 + g12, v2 + g12
        return d11 + two_a2 * c2, a12 + a2 * c2, d22, v1, v2

    def forward_dynamics(self, q, dq, tau):
        """
        Accelerations q'' = D(q)^-1 (tau - V(q, q')), the 2x2 system solved in closed form.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).
        tau : ndarray, shape (2,) or (..., 2)
            Joint torques (N m).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            q'' (rad/s^2).

        Notes
        -----
        This and `inverse_dynamics` are the inner loops of the integrator and of CTC, so their
        terms are written out once in `_terms` rather than built from D, C, F, G (tests check
        that they agree).

        """
        return join_joints(*self.accelerations(*split_joints(q), *split_joints(dq),
                                               *split_joints(tau)))

    checked_forward_dynamics = forward_dynamics   # the URDF model's skips its checks

    def accelerations(self, q1, q2, dq1, dq2, tau1, tau2):
        """
        Compute `forward_dynamics` on joint components (floats, or arrays of a batch).

        Parameters
        ----------
        q1, q2 : float or ndarray, shape (...,)
            Joint angles (rad).
        dq1, dq2 : float or ndarray, shape (...,)
            Joint velocities (rad/s).
        tau1, tau2 : float or ndarray, shape (...,)
            Joint torques (N m).

        Returns
        -------
        ddq1, ddq2 : float or ndarray, shape (...,)
            Joint accelerations (rad/s^2).

        Notes
        -----
        The integrator steps the components, so a single state stays in Python floats and a
        batch in arrays of shape (B,), with no packing into (..., 2) arrays between stages.

        """
        stiction = self._p['stiction']
        d11, d12, d22, v1, v2 = self._terms(q1, q2, dq1, dq2, not stiction)
        r1, r2 = tau1 - v1, tau2 - v2
        if stiction:
            return stick_slip(self._p, d11, d12, d22, r1, r2, dq1, dq2)
        det = d11 * d22 - d12 * d12
        return (d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det

    def inverse_dynamics(self, q, dq, ddq):
        """
        Torques tau = D(q) q'' + V(q, q') that give the accelerations q'', eq. 41.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).
        ddq : ndarray, shape (2,) or (..., 2)
            Joint accelerations (rad/s^2).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            tau (N m).

        """
        d11, d12, d22, v1, v2 = self._terms(*split_joints(q), *split_joints(dq))
        a1, a2 = split_joints(ddq)
        return join_joints(d11 * a1 + d12 * a2 + v1, d12 * a1 + d22 * a2 + v2)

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
            The URDF document.

        Notes
        -----
        The model's plane (x, y) with gravity along -y is the URDF's x-z plane with gravity along
        -z; both joints turn about -y, so a positive angle raises the link as in the model. Link
        lengths, masses, inertias (kg m^2), damping (N m s/rad), Coulomb friction and the torque
        limit (N m) are written with every digit (repr), so the URDF's model is the same arm.

        """
        if self.batch_shape:
            raise ValueError(f'urdf describes one arm, this model is a batch of '
                             f'{self.batch_shape[0]}: take one of unstack()')
        links, joint_tags = ['  <link name="base_link"/>'], []
        parent, origin = 'base_link', 0.0
        for i in range(2):
            m, lc, inertia = float(self.m[i]), float(self.lc[i]), float(self.I[i])
            links.append(
                f'  <link name="link{i + 1}">\n'
                f'    <inertial>\n'
                f'      <origin xyz="{lc!r} 0 0" rpy="0 0 0"/>\n'
                f'      <mass value="{m!r}"/>\n'
                f'      <inertia ixx="{inertia!r}" ixy="0" ixz="0" iyy="{inertia!r}" iyz="0"'
                f' izz="{inertia!r}"/>\n'
                f'    </inertial>\n'
                f'  </link>')
            joint_tags.append(
                f'  <joint name="{joints[i]}" type="continuous">\n'
                f'    <parent link="{parent}"/>\n'
                f'    <child link="link{i + 1}"/>\n'
                f'    <origin xyz="{origin!r} 0 0" rpy="0 0 0"/>\n'
                f'    <axis xyz="0 -1 0"/>\n'
                f'    <limit effort="{float(self.tau_max)!r}" velocity="100.0"/>\n'
                f'    <dynamics damping="{float(self.b[i])!r}"'
                f' friction="{float(self.fc[i])!r}"/>\n'
                f'  </joint>')
            parent, origin = f'link{i + 1}', float(self.L[i])
        body = '\n'.join(links + joint_tags)
        return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}\n</robot>\n'
