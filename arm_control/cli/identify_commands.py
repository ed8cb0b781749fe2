"""
Run the subcommands of `arm-control` that identify the arm: excite, identify.

`command_line` parses the command line and calls one of these functions with the options; the
parameters load as `commands` loads them. The arm's model is Pinocchio's of its URDF (the
source's arm through the URDF its closed form prints), whichever arm the parameters name.
"""

import numpy as np

from .. import robots
from ..configure import builders
from ..identify import base as bases
from ..identify import excitation
from ..messages.trajectory_file import write_trajectory_file
from ..model.urdf import UrdfModel
from .commands import load_all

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
    model = UrdfModel(builders.robot_urdf(plant_p), g=plant_p.arm.g)
    return model.with_friction(plant_p.arm.b, plant_p.arm.fc).with_torque_limits(
        plant_p.arm.tau_max)


def excite(args):
    """
    Design an excitation trajectory for the arm and write it as a trajectory file.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control excite` (`command_line.parser`).

    """
    plant_p = load_all(args.config, args.robot)[0]
    model = identification_model(plant_p)
    if args.harmonics < 2 or not args.period > 0 or args.periods < 1:
        raise ValueError(f'need --harmonics >= 2, --period > 0 and --periods >= 1, got '
                         f'{args.harmonics}, {args.period:g}, {args.periods}')
    base = bases.base_parameters(model)
    q0 = np.array(plant_p.initial_position, float)
    series, cond = excitation.design(model, base, q0, *robots.inner_limits(model),
                                     period=args.period, harmonics=args.harmonics,
                                     seed=args.seed, iterations=args.iterations)
    duration = args.period * args.periods
    times = np.arange(1, int(round(duration / POINT_STEP)) + 1) * POINT_STEP
    q, dq, ddq = series.sample(times)
    robot = args.robot or plant_p.robot
    comment = (f'arm-control excite --robot {robot} --seed {args.seed}: a Fourier series of\n'
               f'{args.harmonics} harmonics, period {args.period:g} s, {args.periods} '
               f'period(s), from and back to rest at\n{q0.tolist()}; condition number of the '
               f'base regressor {cond:.4g}, top frequency {series.top_frequency:.3g} Hz.\n'
               f'Follow it with arm-control simulate --trajectory FILE, or\n'
               f'ros2 topic pub --once /joint_trajectory trajectory_msgs/msg/JointTrajectory '
               f'"$(cat FILE)"')
    write_trajectory_file(args.out, plant_p.joints, times, q, dq, ddq, comment)
    print(f'wrote {args.out}: {len(times)} points over {duration:g} s, {base.count} base '
          f'parameters, condition number {cond:.4g}, top frequency '
          f'{series.top_frequency:.3g} Hz')
