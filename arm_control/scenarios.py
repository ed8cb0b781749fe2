"""
The named runs: the source's section 7, for the offline comparison and the ROS demo, the 6-DOF
arm's runs of the demo, and the runs that show the plant's non-ideal effects (`arm-control
effects`). Each is a `Scenario`; `parameters` gives the three nodes' parameters of one, which
`offline.run` simulates and the demo runs over ROS.
"""

import math
from dataclasses import dataclass

import numpy as np

from . import robots, tune


@dataclass(frozen=True)
class Scenario:
    """
    A controller, a reference and an initial state on an arm; metrics are taken from
    `metrics_from` s. An initial state of None is the arm's default (its home, at rest).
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
    """The plant's parameters of EFFECTS[name] on an arm of n joints: each per-joint value of
    the source's arm's on every joint."""
    return {k: [v[0]] * n if isinstance(v, list) else v for k, v in EFFECTS[name].items()}


def effect_runs(plant_p, controller_p, reference_p, duration=40.0, tune_ki=False):
    """
    (effect, label, scenario, its three parameter sets) for each effect and law of EFFECTS and
    EFFECT_LAWS, a step from rest to UPRIGHT; with `tune_ki` also CTC with the Ki that
    `tune.sweep_ki` picks on that effect (from 0.5 to 40 in steps of 0.5).
    """
    reference_p = {**reference_p, 'step.target': UPRIGHT}
    for effect, overrides in EFFECTS.items():
        plant = {**plant_p, **overrides}
        laws = [(law, law, {}) for law in EFFECT_LAWS]
        if tune_ki:
            ki = tune.sweep_ki(plant, controller_p, reference_p, np.arange(0.5, 40.1, 0.5),
                               duration).value
            laws.append(('ctc_tuned', f'ctc, Ki = {ki:g} (tune ki)', {'ctc.ki': [ki, ki]}))
        for key, label, more in laws:
            s = Scenario(f'{effect}_{key}', key.split('_')[0], 'step', duration)
            yield effect, label, s, parameters(s, plant, {**controller_p, **more}, reference_p)


def parameters(scenario, plant_p, controller_p, reference_p):
    """The three nodes' parameters (of the scenario's arm) with the scenario's controller,
    reference and start."""
    start = {k: list(v) for k, v in (('initial_position', scenario.initial_position),
                                     ('initial_velocity', scenario.initial_velocity))
             if v is not None}
    trajectory = {} if scenario.trajectory is None else {
        'trajectory.file': robots.path(scenario.trajectory)}
    return ({**plant_p, **start}, {**controller_p, 'type': scenario.controller},
            {**reference_p, 'kind': scenario.reference, **trajectory})
