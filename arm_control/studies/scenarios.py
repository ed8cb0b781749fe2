"""
Name the runs: the source's section 7, the 6-DOF arm's demo runs, the non-ideal effects' runs.

The source's section 7 is for the offline comparison and the ROS demo; the runs that show the
plant's non-ideal effects are `arm-control effects`'. Each is a `Scenario`; `parameters` gives
the three nodes' parameters of one, which `offline.run` simulates and the demo runs over ROS.
"""

import math
from dataclasses import dataclass

import numpy as np

from .. import robots
from . import tune


@dataclass(frozen=True)
class Scenario:
    """
    A controller, a reference and an initial state on an arm.

    Parameters
    ----------
    name : str
        The run's name (its figure's and its table column's).
    controller : str
        The controller's type: 'pd', 'pdg', 'pid' or 'ctc'.
    reference : str
        'step' or 'sine', with the reference parameters of the config, or 'trajectory', the
        shipped file `trajectory`.
    duration : float
        Length of the run (s).
    figures : str, optional
        The source's figures the run stands for; None: the package's own.
    initial_position : tuple of float or None, optional
        Initial joint positions (rad); None: the arm's default (its home).
    initial_velocity : tuple of float or None, optional
        Initial joint velocities (rad/s); None: the arm's default (at rest).
    metrics_from : float, optional
        Time the metrics are taken from (s).
    robot : str, optional
        The arm (`robots`), the source's by default.
    trajectory : str, optional
        The shipped trajectory file (`robots.path`) of a 'trajectory' reference.

    """

    name: str
    controller: str
    reference: str          # 'step' or 'sine', with the reference parameters of the config,
    duration: float         # or 'trajectory', the shipped file `trajectory`
    figures: str = None     # the source's figures the run stands for; None: the package's own
    initial_position: tuple = (0.0, 0.0)
    initial_velocity: tuple = (0.0, 0.0)
    metrics_from: float = 0.0
    robot: str = robots.SOURCE
    trajectory: str = None


SECTION_7 = (
    Scenario('pd_step', 'pd', 'step', 10.0, 'Figures 6, 7'),
    Scenario('pdg_step', 'pdg', 'step', 10.0, 'Figure 8'),
    Scenario('pdg_sine', 'pdg', 'sine', 20.0, 'Figures 9, 10', metrics_from=2.0),
    Scenario('ctc_sine', 'ctc', 'sine', 20.0, 'Figure 11', initial_velocity=(1.0, 1.0),
             metrics_from=2.0),
)


# The 6-DOF arm in the demo: PD+G and CTC from home through three poses and back (2 s a quintic
# move, then 2 s held), the README's table of the two on that arm.
SIX_DOF = tuple(Scenario(f'ur5_like_{law}', law, 'trajectory', 10.0, initial_position=None,
                         initial_velocity=None, robot='ur5_like', trajectory='ur5_like_poses.yaml')
                for law in ('pdg', 'ctc'))


UPRIGHT = [math.pi / 2, 0.0]   # both links up: gravity holds no gear closed, backlash shows
EFFECTS = {   # name: the plant's parameters with that effect on (the controller does not know)
    'ideal': {},
    'deadzone': {'deadzone': [0.1, 0.1]},
    'backlash': {'backlash.gap': [0.05, 0.05]},
    'stiction': {'arm.coulomb': 'stiction', 'arm.fc': [0.05, 0.05], 'arm.fs': [0.1, 0.1]},
}
EFFECT_LAWS = ('pdg', 'pid', 'ctc')


def effect(name, n):
    """
    Give the plant's parameters of EFFECTS[name] on an arm of n joints.

    Each per-joint value is the source's arm's first, on every joint.

    Parameters
    ----------
    name : str
        A key of EFFECTS: 'ideal', 'deadzone', 'backlash' or 'stiction'.
    n : int
        The arm's joint count.

    Returns
    -------
    dict
        Dotted parameter name to value, for `schema.Params.replace`.

    Examples
    --------
    >>> effect('deadzone', 3)
    {'deadzone': [0.1, 0.1, 0.1]}

    """
    return {k: [v[0]] * n if isinstance(v, list) else v for k, v in EFFECTS[name].items()}


def effect_runs(plant_p, controller_p, reference_p, duration=40.0, tune_ki=False):
    """
    Give the runs of each effect and law of EFFECTS and EFFECT_LAWS: a step from rest to UPRIGHT.

    With `tune_ki` also CTC with the Ki that `tune.sweep_ki` picks on that effect (from 0.5 to
    40 in steps of 0.5).

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters, each effect's set on top.
    controller_p : schema.Params
        The controller's parameters (it does not know the effect).
    reference_p : schema.Params
        The reference's parameters; its step's target becomes UPRIGHT.
    duration : float, optional
        Length of each run (s).
    tune_ki : bool, optional
        Also run CTC with the Ki `tune.sweep_ki` picks (a sweep per effect: slow).

    Yields
    ------
    effect : str
        The effect's name, a key of EFFECTS.
    label : str
        The law's label in the tables.
    scenario : Scenario
        The run, named '<effect>_<law>'.
    params : tuple of schema.Params
        Its plant, controller and reference parameters (`parameters`).

    """
    reference_p = reference_p.replace({'step.target': UPRIGHT})
    for effect, overrides in EFFECTS.items():
        plant = plant_p.replace(overrides)
        laws = [(law, law, {}) for law in EFFECT_LAWS]
        if tune_ki:
            ki = tune.sweep_ki(plant, controller_p, reference_p, np.arange(0.5, 40.1, 0.5),
                               duration).value
            laws.append(('ctc_tuned', f'ctc, Ki = {ki:g} (tune ki)', {'ctc.ki': [ki, ki]}))
        for key, label, more in laws:
            s = Scenario(f'{effect}_{key}', key.split('_')[0], 'step', duration)
            yield effect, label, s, parameters(s, plant, controller_p.replace(more), reference_p)


def parameters(scenario, plant_p, controller_p, reference_p):
    """
    Set the scenario's controller, reference and start in the three nodes' parameters.

    Parameters
    ----------
    scenario : Scenario
        The run.
    plant_p : schema.Params
        The plant's parameters (of the scenario's arm).
    controller_p : schema.Params
        The controller's parameters.
    reference_p : schema.Params
        The reference's parameters.

    Returns
    -------
    tuple of schema.Params
        The plant's, the controller's and the reference's, changed.

    """
    start = {k: list(v) for k, v in (('initial_position', scenario.initial_position),
                                     ('initial_velocity', scenario.initial_velocity))
             if v is not None}
    trajectory = {} if scenario.trajectory is None else {
        'trajectory.file': robots.path(scenario.trajectory)}
    return (plant_p.replace(start), controller_p.replace({'type': scenario.controller}),
            reference_p.replace({'kind': scenario.reference, **trajectory}))
