"""
The variants of a URDF's arm: other friction, gravity, torque limits, rotors, masses, payload.

The with_ methods of `urdf_model.UrdfModel`, its base: each gives a new model and leaves the
arm's own as it was.
"""

import numpy as np
import pinocchio as pin

from .urdf_parse import UrdfError


class UrdfVariants:
    """
    The variants of the arm, base of `UrdfModel`: copies made by `UrdfModel._derived`.

    Reads the Pinocchio model `_model` (copied before a change), the joint count `n` and the
    friction `b`, `fc`.
    """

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
