"""
The dynamics of any fixed-base arm from its URDF, computed by Pinocchio (DESIGN.md section 1b).

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

`UrdfModel` answers the same questions as the closed form `closed_form.ArmModel` (the model
interface of docs/DESIGN.md): D by CRBA (symmetrised: Pinocchio fills its upper triangle), C q' + G
by nonLinearEffects, G by computeGeneralizedGravity, the forward dynamics by ABA and the inverse by
RNEA. Friction is the package's: ABA and RNEA ignore the URDF's `<dynamics>`, so F(q') = b q' + fc
sign(q') with b from `damping` and fc from `friction` is added here.

What a URDF may hold: revolute, continuous, prismatic and fixed joints, in a chain or a tree
(a gripper's two fingers), simulated in Pinocchio's joint order (depth first, as the URDF
lists the children); fixed joints are merged into their parent body. A floating or planar joint
is refused, naming it. A mimic joint is followed as the URDF says: q_mimic = multiplier q + offset
of the joint it mimics, so it is not a joint of the model (no q, no torque of its own); its
damping and friction act through the multiplier on the joint it follows (b multiplier^2,
fc |multiplier|) and its position limits bound that joint. Pinocchio's ABA does not take mimic
joints: a model with one solves D q'' = tau - V instead. Meshes and everything else that is not
dynamics (visuals, collisions, `package://` paths, transmissions, gazebo and ros2_control tags)
are never read, so URDFs load as vendors publish them (xacro output included).

q is one angle (or length) per joint everywhere: Pinocchio gives a continuous joint two
configuration coordinates (cos q, sin q), built from the angle at each call. Torque limits come
from `<limit effort>` (a joint without one, effort missing, has none: inf), position limits
from `<limit lower upper>` (none for continuous joints). States are single, shape (n,): batches
of arms run on the closed form.

Not thread-safe: each model keeps one Pinocchio `Data` for its computations. A variant (the
with_ methods: other friction, gravity, torque limits, rotors, masses, payload) is a new model;
the arm's own stays as it was.
"""

import numpy as np
import pinocchio as pin

from .urdf_xml import UrdfError, attribute, joints_of, local_tag, stderr_captured, urdfdom_reason

_FLOAT = np.dtype(float)


class UrdfModel:
    """
    The arm of a URDF, with Pinocchio's dynamics and the package's friction (see the module).

    Parameters
    ----------
    text : str
        The URDF as XML text.
    g : float, optional
        Gravitational acceleration (m/s^2), along the URDF's -z.
    source : str, optional
        How the URDF is named in error messages (a file's path, 'robot_description').

    Attributes
    ----------
    n : int
        Joint count (mimic joints are not joints of the model).
    joint_names : tuple of str
        The joints in Pinocchio's order, the order of every per-joint array.
    joint_types : tuple of str
        'revolute', 'continuous' or 'prismatic' per joint.
    b, fc : ndarray, shape (n,)
        Viscous (N m s/rad) and Coulomb (N m) friction per joint.
    tau_max : ndarray, shape (n,)
        Torque limit per joint (N m, or N for a prismatic joint); inf: none.
    position_limits : tuple of ndarray, shape (n,)
        (lower, upper) (rad, or m); -inf and inf for a continuous joint.
    velocity_limits : ndarray, shape (n,)
        The URDF's <limit velocity> per joint (rad/s, or m/s); inf where it gives none (or 0).
    mimic : tuple of tuple
        (joint, the joint it follows, multiplier, offset) of each mimic joint.

    Raises
    ------
    UrdfError
        A ValueError with one line naming what is wrong.

    Examples
    --------
    The closed-form arm's URDF gives the closed form's dynamics:

    >>> from arm_control.model.closed_form import ArmModel
    >>> closed = ArmModel()
    >>> urdf = UrdfModel(closed.urdf())
    >>> urdf.n, urdf.joint_names
    (2, ('joint1', 'joint2'))
    >>> q = np.array([0.3, -0.4])
    >>> bool(np.allclose(urdf.G(q), closed.G(q)) and np.allclose(urdf.D(q), closed.D(q)))
    True

    """

    batch_shape = ()    # one arm; batches of arms are the closed form's

    def __init__(self, text, g=9.81, source='URDF'):
        if not np.isfinite(g) or g < 0:
            raise UrdfError(f'need a finite g >= 0, got {g}')
        xml_joints = joints_of(text, source)
        mimic = any(local_tag(c.tag) == 'mimic' for j in xml_joints.values() for c in j)
        with stderr_captured() as log:
            try:
                model = pin.buildModelFromXML(text, mimic)
            except (ValueError, RuntimeError) as err:
                reason = urdfdom_reason(log()) or str(err).splitlines()[0]
                raise UrdfError(f'{source}: not a URDF Pinocchio builds ({reason})') from None
        model.gravity.linear = np.array([0.0, 0.0, -float(g)])
        self.name, self.g, self._source = model.name, float(g), source
        ids = sorted((j for j in range(1, model.njoints) if model.joints[j].nv),
                     key=lambda j: model.joints[j].idx_v)
        if not ids:
            raise UrdfError(f'{source}: no moving joint (revolute, continuous or prismatic)')
        self._model, self._data = model, model.createData()
        self.n = len(ids)
        self._shape, self._lower = (self.n,), np.tril_indices(self.n, -1)
        self.joint_names = tuple(model.names[j] for j in ids)
        self.joint_types = tuple(xml_joints[name].get('type') for name in self.joint_names)
        v = [model.joints[j].idx_v for j in ids]
        self.b, self.fc = model.damping[v].copy(), model.friction[v].copy()
        self.tau_max = model.effortLimit[v].copy()
        speed = model.velocityLimit[v].copy()
        self.velocity_limits = np.where(speed > 0, speed, np.inf)
        lower, upper = np.full(self.n, -np.inf), np.full(self.n, np.inf)
        for i, j in enumerate(ids):
            if self.joint_types[i] != 'continuous':
                lower[i] = model.lowerPositionLimit[model.joints[j].idx_q]
                upper[i] = model.upperPositionLimit[model.joints[j].idx_q]
        self.mimic = self._follow_mimics(xml_joints, ids, lower, upper)
        self._tree = self._free_tree(text) if self.mimic else None
        self.position_limits = (lower, upper)
        for i, name in enumerate(self.joint_names):
            if not self.tau_max[i] > 0:
                raise UrdfError(f'{source}: joint {name!r} has effort limit {self.tau_max[i]:g} '
                                f'(<limit effort>): its actuator could apply no torque')
        # continuous joints: the (cos, sin) coordinates Pinocchio takes, built from the angles
        continuous = [i for i, kind in enumerate(self.joint_types) if kind == 'continuous']
        self._angles = None if not continuous else (
            np.array([model.joints[ids[i]].idx_q for i, kind in enumerate(self.joint_types)
                      if kind != 'continuous'], int),
            np.array([i for i, kind in enumerate(self.joint_types) if kind != 'continuous'],
                     int),
            np.array([model.joints[ids[i]].idx_q for i in continuous], int),
            np.array(continuous, int), model.nq)
        self._friction_changed()

    def _follow_mimics(self, xml_joints, ids, lower, upper):
        """Move each mimic joint's friction and limits onto the joint it follows."""
        model, found = self._model, []
        index = {j: i for i, j in enumerate(ids)}
        for mimicking, mimicked in zip(model.mimicking_joints, model.mimicked_joints):
            joint = model.joints[mimicking].extract()
            k, offset, i = joint.scaling, joint.offset, index[mimicked]
            element = xml_joints[model.names[mimicking]]
            self.b[i] += k * k * attribute(element, 'dynamics', 'damping', 0.0)
            self.fc[i] += abs(k) * attribute(element, 'dynamics', 'friction', 0.0)
            if element.get('type') != 'continuous' and k != 0:
                bounds = sorted(((attribute(element, 'limit', 'lower', 0.0) - offset) / k,
                                 (attribute(element, 'limit', 'upper', 0.0) - offset) / k))
                lower[i], upper[i] = max(lower[i], bounds[0]), min(upper[i], bounds[1])
            found.append((model.names[mimicking], model.names[mimicked], k, offset))
        return tuple(found)

    def _free_tree(self, text):
        """
        Build the free tree of an arm with mimic joints, for the regressor.

        Pinocchio's regressor does not take mimic joints: the same URDF without them (each
        mimic joint a joint of its own) and the map from the model's joints to the tree's,
        q_tree = J q + offset (J's row of a mimic joint: its multiplier in the column of the
        joint it follows). Returns (tree, its Data, J, offset, the angles' indices into the
        tree's configuration: plain, and the cos of continuous joints).
        """
        with stderr_captured():
            tree = pin.buildModelFromXML(text, False)
        tree.gravity.linear = self._model.gravity.linear.copy()
        J, offset = np.zeros((tree.nv, self.n)), np.zeros(tree.nv)
        follows = {m[0]: m[1:] for m in self.mimic}
        for j in range(1, tree.njoints):
            name, v = tree.names[j], tree.joints[j].idx_v
            if name in follows:
                followed, k, offset[v] = follows[name]
                J[v, self.joint_names.index(followed)] = k
            else:
                J[v, self.joint_names.index(name)] = 1.0
        joints = [tree.joints[j] for j in range(1, tree.njoints)]
        plain = np.array([[x.idx_q, x.idx_v] for x in joints if x.nq == 1], int).reshape(-1, 2)
        circle = np.array([[x.idx_q, x.idx_v] for x in joints if x.nq == 2], int).reshape(-1, 2)
        return tree, tree.createData(), J, offset, plain, circle

    @classmethod
    def from_file(cls, path, g=9.81):
        """
        Load the model of a URDF file.

        Parameters
        ----------
        path : str or os.PathLike
            The URDF file (UTF-8).
        g : float, optional
            Gravitational acceleration (m/s^2), along the URDF's -z.

        Returns
        -------
        UrdfModel
            The arm.

        Raises
        ------
        UrdfError
            A file that cannot be read or is not a URDF of an arm.

        """
        try:
            with open(path, encoding='utf-8') as f:
                text = f.read()
        except OSError as err:
            raise UrdfError(f'{path}: cannot read the URDF file ({err.strerror})') from None
        except UnicodeDecodeError:
            raise UrdfError(f'{path}: the URDF file is not UTF-8 text') from None
        return cls(text, g, source=str(path))

    def _friction_changed(self):
        """
        Check the per-joint figures and make them read-only.

        A variant is a new model (see the with_ methods); cache what F needs: a sign per call
        only with Coulomb friction.
        """
        if np.any(~(self.b >= 0)) or np.any(~(self.fc >= 0)):
            raise UrdfError(f'{self._source}: damping and friction must be >= 0, got '
                            f'{self.b.tolist()} and {self.fc.tolist()}')
        for x in (self.b, self.fc, self.tau_max, self.velocity_limits, *self.position_limits):
            x.flags.writeable = False
        self._coulomb = bool(np.any(self.fc))

    def _derived(self, model=None, **attributes):
        """Copy this model with another Pinocchio model and other attributes."""
        new = object.__new__(UrdfModel)
        new.__dict__.update(self.__dict__, **attributes)
        if model is not None:
            new._model = model
            if new._tree is not None:       # the tree's regressor depends on its gravity alone
                tree = new._tree[0].copy()
                tree.gravity.linear = model.gravity.linear.copy()
                new._tree = (tree, tree.createData(), *new._tree[2:])
        new._data = new._model.createData()
        new._friction_changed()
        return new

    @property
    def pinocchio(self):
        """Give the Pinocchio model (its tree, for `tree_batch.TreeBatch`), not to be changed."""
        return self._model

    @property
    def torque_limit(self):
        """Bound on torques of shape (n,): tau_max, one per joint (N m, or N)."""
        return self.tau_max

    def _vector(self, x, name):
        """Give x as a float array of shape (n,): one state, one value per joint."""
        if type(x) is np.ndarray and x.dtype is _FLOAT and x.shape == self._shape:
            return x        # the inner loops' case, checked cheaply
        x = np.asarray(x, float)
        if x.shape != self._shape:
            raise ValueError(f'{name} must have shape ({self.n},) for the {self.n} joints of '
                             f'{self.name} (one state; batches run on the closed form), got '
                             f'shape {x.shape}')
        return x

    def _configuration(self, q):
        """
        Give Pinocchio's configuration of the joint angles q (n,).

        (cos, sin) of continuous joints, q itself when there are none.
        """
        if self._angles is None:
            return q
        q_index, joint, cos_index, continuous, nq = self._angles
        x = np.empty(nq)
        x[q_index] = q[joint]
        x[cos_index], x[cos_index + 1] = np.cos(q[continuous]), np.sin(q[continuous])
        return x

    def _friction(self, dq):
        """Give F of a checked dq."""
        return self.b * dq + self.fc * np.sign(dq) if self._coulomb else self.b * dq

    def D(self, q):
        """
        Inertia matrix by CRBA, symmetrised.

        CRBA computes the upper triangle (pin 4.1's Python binding copies it to the lower one
        already).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape (n, n)
            D(q) (kg m^2, kg for a prismatic joint).

        """
        M = pin.crba(self._model, self._data, self._configuration(self._vector(q, 'q')))
        M[self._lower] = M.T[self._lower]
        return M

    def C(self, q, dq):
        """
        Coriolis matrix (Pinocchio's, D' - 2 C skew-symmetric).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n, n)
            C(q, q') (kg m^2/s).

        """
        return pin.computeCoriolisMatrix(self._model, self._data,
                                         self._configuration(self._vector(q, 'q')),
                                         self._vector(dq, 'dq')).copy()

    def Cdq(self, q, dq):
        """
        Coriolis and centripetal torques, nonLinearEffects - G.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            C(q, q') q' (N m, or N for a prismatic joint).

        """
        x = self._configuration(self._vector(q, 'q'))
        return (pin.nonLinearEffects(self._model, self._data, x, self._vector(dq, 'dq'))
                - pin.computeGeneralizedGravity(self._model, self._data, x))

    def G(self, q):
        """
        Gravity torques, dP/dq.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape (n,)
            G(q) (N m, or N for a prismatic joint).

        """
        return pin.computeGeneralizedGravity(self._model, self._data,
                                             self._configuration(self._vector(q, 'q')))

    def F(self, dq):
        """
        Friction torques b q' + fc sign(q').

        Parameters
        ----------
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            F(q') (N m, or N for a prismatic joint).

        """
        return self._friction(self._vector(dq, 'dq'))

    def V(self, q, dq):
        """
        Velocity and gravity torques C(q, q') q' + F(q') + G(q), eq. 41.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            V(q, q') (N m, or N for a prismatic joint).

        """
        dq = self._vector(dq, 'dq')
        return (pin.nonLinearEffects(self._model, self._data,
                                     self._configuration(self._vector(q, 'q')), dq)
                + self._friction(dq))

    def forward_dynamics(self, q, dq, tau):
        """
        Accelerations D(q)^-1 (tau - V(q, q')): ABA on tau - F(q').

        A model with mimic joints solves D q'' = tau - V instead (ABA does not take them).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).
        tau : array_like, shape (n,)
            Joint torques (N m, or N).

        Returns
        -------
        ndarray, shape (n,)
            q'' (rad/s^2, or m/s^2); NaN for a non-finite state.

        """
        return self.checked_forward_dynamics(self._vector(q, 'q'), self._vector(dq, 'dq'),
                                             self._vector(tau, 'tau'))

    def checked_forward_dynamics(self, q, dq, tau):
        """
        Compute `forward_dynamics` of arguments already checked, as an integrator steps them.

        The plant checks its state and its torque once (`arm_plant.Plant`), not at each of the
        four RK4 stages of every step.

        Parameters
        ----------
        q : ndarray of float, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : ndarray of float, shape (n,)
            Joint velocities (rad/s, or m/s).
        tau : ndarray of float, shape (n,)
            Joint torques (N m, or N).

        Returns
        -------
        ndarray, shape (n,)
            q'' (rad/s^2, or m/s^2); NaN for a non-finite state.

        """
        if self.mimic:
            try:
                return np.linalg.solve(self.D(q), tau - self.V(q, dq))
            except np.linalg.LinAlgError:     # D of a non-finite q: NaN, as ABA answers
                return np.full(self.n, np.nan)
        return pin.aba(self._model, self._data, self._configuration(q), dq,
                       tau - self._friction(dq))

    def accelerations(self, *components):
        """
        Compute `forward_dynamics` on joint components, as the two-joint integrator steps them.

        Parameters
        ----------
        *components : float
            q_1..q_n (rad), q_1'..q_n' (rad/s), tau_1..tau_n (N m): 3 n floats.

        Returns
        -------
        tuple of float
            (q_1'', ..., q_n'') (rad/s^2).

        """
        n = self.n
        q, dq, tau = (np.array(components[k * n:(k + 1) * n], float) for k in range(3))
        return tuple(self.forward_dynamics(q, dq, tau).tolist())

    def inverse_dynamics(self, q, dq, ddq):
        """
        Torques D(q) q'' + V(q, q') by RNEA, plus F(q'), eq. 41.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).
        ddq : array_like, shape (n,)
            Joint accelerations (rad/s^2, or m/s^2).

        Returns
        -------
        ndarray, shape (n,)
            tau (N m, or N for a prismatic joint).

        """
        dq = self._vector(dq, 'dq')
        return (pin.rnea(self._model, self._data, self._configuration(self._vector(q, 'q')), dq,
                         self._vector(ddq, 'ddq')) + self._friction(dq))

    @property
    def link_names(self):
        """
        Give the link each joint moves (its child, fixed links merged in), in Pinocchio's order.

        Mimic joints included: their links are bodies of the arm, moved through the joint they
        follow.
        """
        return tuple(links[0] for links in self.moved_links)

    @property
    def moved_links(self):
        """Give per joint (mimic joints included) its child, then the links fixed to it."""
        model = self._model
        return tuple(tuple(f.name for f in model.frames
                           if f.type == pin.FrameType.BODY and f.parentJoint == j)
                     for j in range(1, model.njoints))

    def inertial_parameters(self):
        """
        Give the links' standard inertial parameters, ten per link, as the regressor takes them.

        Per link in joint order (`link_names`, mimic joints' links included): m, m c_x, m c_y,
        m c_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz, the inertia about the origin of its joint's frame
        (Pinocchio's toDynamicParameters); fixed links are merged into the link they hang on.

        Returns
        -------
        ndarray, shape (10 links,)
            The parameters (kg, kg m, kg m^2).

        """
        model = self._model
        return np.concatenate([model.inertias[j].toDynamicParameters()
                               for j in range(1, model.njoints)])

    def torque_regressor(self, q, dq, ddq):
        """
        Pinocchio's joint-torque regressor: D q'' + C q' + G = Y @ `inertial_parameters()`.

        Friction and rotor inertia (armature) are not in it. On an arm with mimic joints, that
        of the free tree (`_free_tree`) at q_tree = J q + offset, q_tree' = J q',
        q_tree'' = J q'' (J constant), projected as the dynamics are: Y = J^T Y_tree, the
        mimic links' columns folded into the joints they follow.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).
        ddq : array_like, shape (n,)
            Joint accelerations (rad/s^2, or m/s^2).

        Returns
        -------
        ndarray, shape (n, 10 links)
            Y (m, m/s^2, ...: torque per unit of each parameter).

        """
        q, dq, ddq = self._vector(q, 'q'), self._vector(dq, 'dq'), self._vector(ddq, 'ddq')
        if self._tree is None:
            return pin.computeJointTorqueRegressor(self._model, self._data,
                                                   self._configuration(q), dq, ddq).copy()
        tree, data, J, offset, plain, circle = self._tree
        angles, x = J @ q + offset, np.empty(tree.nq)
        x[plain[:, 0]] = angles[plain[:, 1]]
        x[circle[:, 0]], x[circle[:, 0] + 1] = np.cos(angles[circle[:, 1]]), \
            np.sin(angles[circle[:, 1]])
        return J.T @ pin.computeJointTorqueRegressor(tree, data, x, J @ dq, J @ ddq)

    def kinetic_energy(self, q, dq):
        """
        Kinetic energy q'^T D(q) q' / 2.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        float
            T (J).

        """
        dq = self._vector(dq, 'dq')
        return 0.5 * dq @ self.D(q) @ dq

    def potential_energy(self, q):
        """
        Potential energy -M g . c, c the centre of mass of the whole arm.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        float
            P (J); G is its gradient.

        """
        com = pin.centerOfMass(self._model, self._data, self._configuration(self._vector(q, 'q')))
        return -self._data.mass[0] * float(self._model.gravity.linear @ com)

    def with_friction(self, b=None, fc=None):
        """
        Give the arm with other friction per joint.

        Parameters
        ----------
        b : array_like, shape (n,), optional
            Viscous friction (N m s/rad); None keeps the arm's.
        fc : array_like, shape (n,), optional
            Coulomb friction (N m); None keeps the arm's.

        Returns
        -------
        UrdfModel
            The variant.

        """
        return self._derived(b=self.b if b is None else self._vector(b, 'b').copy(),
                             fc=self.fc if fc is None else self._vector(fc, 'fc').copy())

    def with_gravity(self, g):
        """
        Give the arm under another gravitational acceleration.

        Parameters
        ----------
        g : float
            Gravitational acceleration (m/s^2), along the URDF's -z, finite and >= 0.

        Returns
        -------
        UrdfModel
            The variant.

        """
        if not (np.isfinite(g) and g >= 0):
            raise UrdfError(f'need a finite g >= 0, got {g}')
        model = self._model.copy()
        model.gravity.linear = np.array([0.0, 0.0, -float(g)])
        return self._derived(model, g=float(g))

    def with_torque_limits(self, tau_max):
        """
        Give the arm with other torque limits.

        Parameters
        ----------
        tau_max : float or array_like, shape (n,)
            One limit for every joint or one per joint (N m, or N), positive.

        Returns
        -------
        UrdfModel
            The variant.

        """
        tau_max = np.broadcast_to(np.asarray(tau_max, float), (self.n,)).copy()
        if not np.all(tau_max > 0):
            raise ValueError(f'torque limits must be positive, got {tau_max.tolist()}')
        return self._derived(tau_max=tau_max)

    def with_rotor(self, Jr, b):
        """
        Give the arm driven through motors behind rigid gears (`motor.Motor.arm`).

        Parameters
        ----------
        Jr : float or array_like, shape (n,)
            Rotor inertia (kg m^2) added to D's diagonal (Pinocchio's armature, which CRBA, ABA
            and RNEA include).
        b : float or array_like, shape (n,)
            Damping added to each joint's (N m s/rad).

        Returns
        -------
        UrdfModel
            The variant.

        """
        model = self._model.copy()
        model.armature = model.armature + np.broadcast_to(np.asarray(Jr, float), (self.n,))
        return self._derived(model, b=self.b + np.broadcast_to(np.asarray(b, float), (self.n,)))

    def with_mass_scale(self, factor):
        """
        Give the arm with every link's mass and rotational inertia scaled.

        Parameters
        ----------
        factor : float
            The scale, positive: a model of the arm with its masses wrong by factor - 1
            (friction and limits unchanged).

        Returns
        -------
        UrdfModel
            The variant.

        """
        if not (np.isfinite(factor) and factor > 0):
            raise ValueError(f'mass scale must be positive and finite, got {factor}')
        model = self._model.copy()
        for j in range(model.njoints):
            body = model.inertias[j]
            model.inertias[j] = pin.Inertia(body.mass * factor, body.lever, body.inertia * factor)
        return self._derived(model)

    def with_payload(self, mass, link=None, xyz=(0.0, 0.0, 0.0)):
        """
        Give the arm carrying a point mass.

        Parameters
        ----------
        mass : float
            The payload (kg), finite and >= 0.
        link : str, optional
            The link that carries it; default the last one Pinocchio lists (the end of the last
            branch: the flange of a serial arm, when the URDF gives it a link).
        xyz : tuple of float, optional
            Where, in the frame of `link` (m).

        Returns
        -------
        UrdfModel
            The variant.

        """
        if not (np.isfinite(mass) and mass >= 0):
            raise ValueError(f'payload mass must be non-negative and finite, got {mass}')
        model = self._model.copy()
        bodies = [f for f in model.frames if f.type == pin.FrameType.BODY]
        frame = bodies[-1] if link is None else next(
            (f for f in bodies if f.name == link), None)
        if frame is None:
            raise ValueError(f'{self.name} has no link {link!r}; its links: '
                             f'{", ".join(f.name for f in bodies)}')
        lever = frame.placement.act(np.asarray(xyz, float))
        model.inertias[frame.parentJoint] = (model.inertias[frame.parentJoint]
                                             + pin.Inertia(mass, lever, np.zeros((3, 3))))
        return self._derived(model)
