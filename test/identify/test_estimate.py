"""
Identification on noise-free runs of the offline simulation.

Each arm runs a finite Fourier series twice over (two sets of coefficients, each from rest to
rest), CTC tracking it with a model without Coulomb friction (a command that flips with the
sign of q' would chatter); the plant has viscous and Coulomb friction on every joint. The
first series identifies, the second is held out.
"""

import functools

import numpy as np
import pytest

from arm_control.cli import commands
from arm_control.configure import builders, validation
from arm_control.identify import base as bases
from arm_control.identify import estimate, regressor
from arm_control.identify.fourier import Fourier
from arm_control.model.urdf import UrdfModel
from arm_control.params import declarations
from arm_control.reference.signals import Trajectory
from arm_control.studies import offline

RATE, PERIOD, HARMONICS = 1000.0, 3.0, 3


def series(q0, seed, amplitude):
    """Two series of random coefficients (the second held out), rest to rest at q0."""
    rng = np.random.default_rng(seed)
    return [Fourier.from_free(q0, rng.uniform(-amplitude, amplitude,
                                              2 * (HARMONICS - 1) * len(q0)), HARMONICS,
                              PERIOD) for _ in range(2)]


@functools.lru_cache(maxsize=None)
def recorded(robot, amplitude):
    """Simulate the arm through both series: (model of its URDF, theta, the two runs)."""
    plant_p, ctrl_p, _ = commands.read_all(None, robot)
    n = len(plant_p.joints)
    b, fc = [0.05 + 0.02 * i for i in range(n)], [0.02 / (i + 1) for i in range(n)]
    plant_p = plant_p.replace({'arm.b': b, 'arm.fc': fc, 'rate_hz': RATE})
    ctrl_p = ctrl_p.replace({'type': 'ctc', 'arm.b': b, 'arm.fc': [0.0] * n})
    model = UrdfModel(builders.robot_urdf(plant_p)).with_friction(b, fc)
    q0 = np.array(plant_p.initial_position)
    t = np.arange(0.0, 2 * PERIOD + 1e-9, 0.01)
    first, second = series(q0, 7, amplitude)
    points = [f.sample(t[t <= PERIOD]) for f in (first, second)]
    q, dq, ddq = (np.vstack([points[0][i], points[1][i][1:]]) for i in range(3))
    run = offline.run(validation.build(declarations.PLANT, plant_p),
                      validation.build(declarations.CONTROLLER, ctrl_p),
                      validation.build(declarations.REFERENCE, commands.read_all(None, robot)[2]),
                      duration=2 * PERIOD, ref=Trajectory(t, q, dq, ddq))
    # joint_states' effort: the torque over the step before each state (the first: none yet)
    effort = np.vstack([np.zeros(n), run.tau[:-1]])
    half = int(round(PERIOD * RATE))
    runs = [(run.t[:half + 1], run.q[:half + 1], effort[:half + 1]),
            (run.t[half:], run.q[half:], effort[half:])]
    return model, regressor.standard_parameters(model), runs


ARMS = [('source_2dof', 1.0), ('planar_3dof', 0.8)]


@pytest.mark.parametrize('robot, amplitude', ARMS)
def test_noise_free_runs_give_the_base_parameters_and_the_held_out_torque(robot, amplitude):
    """Base parameters within 1e-5 of the truth, held-out torque within 3e-6 N m RMS."""
    model, theta, (fit, held_out) = recorded(robot, amplitude)
    base = bases.base_parameters(model)
    result = estimate.identify(model, [estimate.samples(model, *fit)], base)
    truth = base.of(theta)
    assert np.linalg.norm(result.beta - truth) <= 1e-5 * np.linalg.norm(truth)
    assert np.all(np.abs(result.beta - truth) <= 1e-5 * np.abs(truth).max())
    check = estimate.samples(model, *held_out)
    rms = np.sqrt(((result.predict(check) - check.tau) ** 2).mean(axis=0))
    assert np.all(rms < 3e-6), rms
    assert np.all(result.relative_std[np.abs(truth) > 1e-3] < 1e-3)


def test_a_run_without_effort_too_short_or_with_a_joint_held_is_refused():
    """Each refusal names what is missing: the effort, states, the parameters not excited."""
    model, _, (fit, _) = recorded(*ARMS[0])
    t, q, effort = fit
    with pytest.raises(estimate.IdentifyError, match='no effort'):
        estimate.samples(model, t, q, np.full_like(effort, np.nan))
    with pytest.raises(estimate.IdentifyError, match='too short'):
        estimate.samples(model, t[:150], q[:150], effort[:150])
    still = q.copy()
    still[:, 1] = q[0, 1]       # joint2 never moves: its friction stays unknown
    base = bases.base_parameters(model)
    with pytest.raises(estimate.IdentifyError, match='cannot identify joint2.b; joint2.fc$'):
        estimate.identify(model, [estimate.samples(model, t, still, effort)], base)
