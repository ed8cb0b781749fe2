"""
Identify an arm from the nodes' parameters and its bags: excitation file, estimate, URDF.

The steps of `arm-control excite` and `arm-control identify`, which the loop study
(`identify_loop`) takes too: the arm's model as the plant's parameters name it, an excitation
series written as a trajectory file, the base parameters estimated from bags of the plant's
joint_states and checked on a held-out one, and the URDF of the consistent parameters closest
to them (docs/identification.md). Pinocchio and scipy are imported where they are used.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import robots
from ..configure import builders

POINT_STEP = 0.01       # s between the trajectory file's points (quintic between them)


def identification_model(plant_p):
    """
    Build the Pinocchio model of the arm the plant's parameters name, friction and limits theirs.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters.

    Returns
    -------
    urdf.UrdfModel
        The arm, with arm.b, arm.fc, arm.tau_max and arm.g of the parameters.

    """
    from ..model.urdf import UrdfModel
    model = UrdfModel(builders.robot_urdf(plant_p), g=plant_p.arm.g)
    return model.with_friction(plant_p.arm.b, plant_p.arm.fc).with_torque_limits(
        plant_p.arm.tau_max)


@dataclass
class Excitation:
    """
    An excitation trajectory file, written.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    points : int
        Its points.
    duration : float
        Its length (s).
    base_count : int
        The arm's base parameters.
    condition : float
        The condition number of their regressor over the series.
    top_frequency : float
        The series' highest frequency (Hz).

    """

    path: object
    points: int
    duration: float
    base_count: int
    condition: float
    top_frequency: float


def write_excitation(plant_p, path, robot, seed=0, period=10.0, periods=1, harmonics=5,
                     iterations=10):
    """
    Design an excitation series for the arm (`excitation.design`) and write it as a file.

    The series starts and ends at rest at the plant's initial position; the file has a point
    every POINT_STEP with positions, velocities and accelerations, and says in its comment how
    it was made and how to follow it.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters: the arm, its limits and its initial position.
    path : str or pathlib.Path
        The trajectory file, replaced if it exists.
    robot : str
        The arm's name as the comment gives it (`--robot`).
    seed : int, optional
        The optimiser's start.
    period : float, optional
        The series' period (s).
    periods : int, optional
        Periods in the file.
    harmonics : int, optional
        Harmonics per joint, at least 2.
    iterations : int, optional
        The optimiser's iterations at most.

    Returns
    -------
    Excitation
        What was written.

    Raises
    ------
    ValueError
        Fewer than 2 harmonics, a period not above 0 or fewer than one period.

    """
    from ..identify import base as bases
    from ..identify import excitation
    from ..messages.trajectory_file import write_trajectory_file
    if harmonics < 2 or not period > 0 or periods < 1:
        raise ValueError(f'need --harmonics >= 2, --period > 0 and --periods >= 1, got '
                         f'{harmonics}, {period:g}, {periods}')
    model = identification_model(plant_p)
    base = bases.base_parameters(model)
    q0 = np.array(plant_p.initial_position, float)
    series, cond = excitation.design(model, base, q0, *robots.inner_limits(model),
                                     period=period, harmonics=harmonics, seed=seed,
                                     iterations=iterations)
    duration = period * periods
    times = np.arange(1, int(round(duration / POINT_STEP)) + 1) * POINT_STEP
    q, dq, ddq = series.sample(times)
    comment = (f'arm-control excite --robot {robot} --seed {seed}: a Fourier series of\n'
               f'{harmonics} harmonics, period {period:g} s, {periods} '
               f'period(s), from and back to rest at\n{q0.tolist()}; condition number of the '
               f'base regressor {cond:.4g}, top frequency {series.top_frequency:.3g} Hz.\n'
               f'Follow it with arm-control simulate --trajectory FILE, or\n'
               f'ros2 topic pub --once /joint_trajectory trajectory_msgs/msg/JointTrajectory '
               f'"$(cat FILE)"')
    write_trajectory_file(path, plant_p.joints, times, q, dq, ddq, comment)
    return Excitation(path, len(times), duration, base.count, cond, series.top_frequency)


@dataclass
class Identified:
    """
    The base parameters estimated from bags, and their check on a held-out one.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm identified (`identification_model`).
    estimate : estimate.Estimate
        The estimate.
    check : estimate.Samples or None
        The held-out bag's samples, None without one.
    validation : ndarray, shape (n,) or None
        The held-out torque's prediction error, RMS per joint (N m).
    torque_rms : ndarray, shape (n,) or None
        The held-out torque's own RMS per joint (N m).

    """

    model: object
    estimate: object
    check: object
    validation: np.ndarray
    torque_rms: np.ndarray


def samples_of(model, plant_p, path, cutoff=None):
    """
    Read a bag's joint_states and prepare them for least squares (`estimate.samples`).

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    plant_p : schema.Params
        The plant's parameters (its joints, in the arrays' order).
    path : str or pathlib.Path
        The bag.
    cutoff : float, optional
        The zero-phase filter's cut-off (Hz); default from the positions' bandwidth.

    Returns
    -------
    estimate.Samples
        The samples kept.

    Raises
    ------
    estimate.IdentifyError
        A bag without effort, too short, or not evenly spaced, naming it.

    """
    from ..bags import bag_reader
    from ..identify import estimate
    t, q, _, effort = bag_reader.read_joint_states(path, plant_p.joints)
    return estimate.samples(model, t, q, effort, cutoff, name=str(path))


def identify(plant_p, bags, validate=None, cutoff=None):
    """
    Estimate the arm's base parameters from bags; check them on a held-out bag if one is given.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters: the arm, its friction and its joints.
    bags : sequence of str or pathlib.Path
        Bags of the plant's joint_states, with position and effort.
    validate : str or pathlib.Path, optional
        A held-out bag.
    cutoff : float, optional
        The zero-phase filter's cut-off (Hz); default from the positions' bandwidth.

    Returns
    -------
    Identified
        The estimate and its check.

    Raises
    ------
    estimate.IdentifyError
        A bag without effort or too short, or runs that do not excite every base parameter.

    """
    from ..identify import base as bases
    from ..identify import estimate
    model = identification_model(plant_p)
    base = bases.base_parameters(model)
    result = estimate.identify(model, [samples_of(model, plant_p, b, cutoff) for b in bags],
                               base)
    if validate is None:
        return Identified(model, result, None, None, None)
    check = samples_of(model, plant_p, validate, cutoff)
    return Identified(model, result, check, check.rms(result.predict(check) - check.tau),
                      check.rms(check.tau))


def write_urdf(path, plant_p, identified):
    """
    Write the URDF of the consistent standard parameters closest to the estimate.

    Parameters
    ----------
    path : str or pathlib.Path
        The URDF file, replaced if it exists.
    plant_p : schema.Params
        The plant's parameters the estimate was made with (its URDF is the one rewritten).
    identified : Identified
        The estimate (`identify`).

    Returns
    -------
    float
        The RMS of the torque between the consistent set's prediction and the estimate's over
        the fit's samples, each joint's relative to its own torque (`Estimate.information`).

    Raises
    ------
    ValueError
        A set that breaks a physical condition (the parametrisation cannot leave the set: a
        bug if it ever does).

    """
    from ..identify import consistent, regressor, urdf_out
    model, result = identified.model, identified.estimate
    theta = consistent.consistent(result, regressor.standard_parameters(model), model.n)
    broken = consistent.conditions(theta, model.link_names)
    if broken:
        raise ValueError(f'the consistent set is not: {"; ".join(broken)}')
    Path(path).write_text(urdf_out.identified_urdf(builders.robot_urdf(plant_p), model, theta),
                          encoding='utf-8')
    beta = result.base.of(theta)
    difference = np.sqrt((result.information @ (beta - result.beta)) @ (beta - result.beta)) \
        / np.sqrt((result.information @ result.beta) @ result.beta)
    return float(difference)
