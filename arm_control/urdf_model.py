"""
The dynamics of any fixed-base arm from its URDF, computed by Pinocchio (DESIGN.md section 1b).

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

`UrdfModel` answers the same questions as the closed form `model.ArmModel` (the model interface
of docs/DESIGN.md): D by CRBA (symmetrised: Pinocchio fills its upper triangle), C q' + G by
nonLinearEffects, G by computeGeneralizedGravity, the forward dynamics by ABA and the inverse by
RNEA. Friction is the package's: ABA and RNEA ignore the URDF's `<dynamics>`, so F(q') =
b q' + fc sign(q') with b from `damping` and fc from `friction` is added here.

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

Not thread-safe: each model keeps one Pinocchio `Data` for its computations. The dynamics are
those of its base, `urdf_dynamics.PinocchioDynamics`, the variants (the with_ methods) those of
`urdf_variants.UrdfVariants`; this class reads the URDF and copies itself for the variants.
"""

import numpy as np
import pinocchio as pin

from .urdf_dynamics import PinocchioDynamics
from .urdf_parse import (UrdfError, attribute, joints_of, local_tag, stderr_captured,
                         urdfdom_reason)
from .urdf_variants import UrdfVariants


class UrdfModel(UrdfVariants, PinocchioDynamics):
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

    >>> from arm_control.model import ArmModel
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
        new._data = new._model.createData()
        new._friction_changed()
        return new
