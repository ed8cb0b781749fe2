"""
The armature-controlled DC motor behind a gear that drives each joint (the source's eqs. 33-34).

    (J_m + r^2 d_ii) q_i'' + B q_i' = (r K_m / R_a) v_i - r^2 w_i,    B = B_m + K_m^2 / R_a

The source's convention: the link angle is r times the motor angle (r < 1 for a reduction), so
the motor sees the link inertia scaled by r^2 and the link gets the motor torque divided by r.
The armature inductance is neglected, as in eq. 33 (the current follows the voltage at once),
and K_m is both the torque constant (N m/A) and the back-EMF constant (V s/rad), as in SI units.
Divided by r^2, eq. 33 is the arm's own equation with the rotor inertia J_m / r^2 on D's diagonal,
the damping (B_m + K_m^2 / R_a) / r^2 added to the joint's, and the joint torque `gain` v at
rest: `arm` gives that arm, so the plant and CTC use the arm's integrator and inverse dynamics.
"""

from dataclasses import dataclass

import numpy as np


PER_JOINT = ('Jm', 'Bm', 'Km', 'Ra', 'r')


@dataclass(frozen=True, eq=False)
class Motor:
    """
    The motor and gear of each joint (eq. 33), SI units.

    Each of Jm, Bm, Km, Ra, r is one value per joint, shape (2,), or one for both (eq. 34's
    "same motor type"); the properties and `joint_model` then give one value per joint too.

    Parameters
    ----------
    Jm : float or array_like, shape (2,), optional
        Rotor inertia (kg m^2).
    Bm : float or array_like, shape (2,), optional
        Rotor viscous friction (N m s/rad).
    Km : float or array_like, shape (2,), optional
        Torque constant (N m/A), also the back-EMF constant (V s/rad).
    Ra : float or array_like, shape (2,), optional
        Armature resistance (ohm).
    r : float or array_like, shape (2,), optional
        Gear ratio, link angle / motor angle.
    v_max : float, optional
        The supply's voltage limit, |v_i| <= v_max on every joint (V).

    Examples
    --------
    The default motor's joint torque per volt, K_m / (r R_a):

    >>> float(Motor().gain)
    0.125

    """

    Jm: float = 1e-4
    Bm: float = 1e-4
    Km: float = 0.05
    Ra: float = 2.0
    r: float = 0.2
    v_max: float = 12.0

    def __post_init__(self):
        for name in PER_JOINT:
            object.__setattr__(self, name, np.asarray(getattr(self, name), float))
        if not (np.all(self.Jm >= 0) and np.all(self.Bm >= 0) and np.all(self.Km > 0) and
                np.all(self.Ra > 0) and np.all(self.r > 0) and self.v_max > 0):
            raise ValueError(f'motor: need Jm, Bm >= 0 and Km, Ra, r, v_max > 0, got {self}')

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self.v_max == other.v_max and all(
            np.array_equal(getattr(self, name), getattr(other, name)) for name in PER_JOINT)

    @property
    def gain(self):
        """Joint torque per volt at rest, K_m / (r R_a) (N m/V)."""
        return self.Km / (self.r * self.Ra)

    @property
    def emf(self):
        """Back-EMF damping at the joint, K_m^2 / (r^2 R_a) (N m s/rad)."""
        return self.Km ** 2 / (self.r ** 2 * self.Ra)

    @property
    def Jr(self):
        """Rotor inertia at the joint, J_m / r^2 (kg m^2)."""
        return self.Jm / self.r ** 2

    @property
    def Br(self):
        """Rotor friction at the joint, B_m / r^2 (N m s/rad)."""
        return self.Bm / self.r ** 2

    def arm(self, model):
        """
        Give the arm as the voltage sees it with a rigid gear (eq. 33 divided by r^2).

        Rotor inertia on D's diagonal, rotor friction and back-EMF added to the joints' damping.

        Parameters
        ----------
        model : model.ArmModel or urdf.UrdfModel
            The arm driven in torque.

        Returns
        -------
        model.ArmModel or urdf.UrdfModel
            The arm with its rotors (`with_rotor`).

        """
        return model.with_rotor(self.Jr, self.Br + self.emf)

    def joint_model(self, Jp, B):
        """
        Give (J_p, B, K) of eq. 34 for eq. 38's design.

        J_p = J_m + r^2 Jp, B = B_m + K_m^2 / R_a + r^2 B, K = r K_m / R_a.

        Parameters
        ----------
        Jp : float or array_like, shape (2,)
            The inertia each link presents (kg m^2).
        B : float or array_like, shape (2,)
            The damping each link presents (N m s/rad).

        Returns
        -------
        J_p : ndarray
            Inertia at the motor (kg m^2).
        B : ndarray
            Damping at the motor (N m s/rad).
        K : ndarray
            Input gain (N m/V at the motor).

        """
        r2 = self.r ** 2
        return (self.Jm + r2 * np.asarray(Jp, float), self.Bm + self.Km ** 2 / self.Ra + r2 * B,
                self.r * self.Km / self.Ra * np.ones_like(r2))

    def torque(self, v, dq):
        """
        Compute the joint torque K_m i / r of a voltage, i = (v - K_m q' / r) / R_a.

        Parameters
        ----------
        v : ndarray, shape (2,) or (B, 2)
            The voltage (V).
        dq : ndarray, shape (2,) or (B, 2)
            The joint speed (rad/s).

        Returns
        -------
        ndarray
            The joint torque (N m).

        """
        return self.gain * v - self.emf * dq
