"""The batched simulation of B scenarios against the package's single runs, one by one."""

import numpy as np
import pytest

from arm_control import robots
from arm_control.cli import commands
from arm_control.configure import validation
from arm_control.params import declarations
from arm_control.reference.trajectory import Trajectory
from arm_control.sim import simulate
from arm_control.studies import batches, offline
from support import GRIPPER

SCENARIOS = (   # mass scale, payload, viscous friction factor, Coulomb, dead-zone, start
    (1.0, 0.0, 1.0, 0.0, 0.0, 0.0),
    (1.3, 0.8, 0.5, 0.4, 0.02, 0.01),
    (0.7, 0.2, 2.0, 1.0, 0.0, -0.02),
)


def _cases(robot, laws, sensor=False, reference=None):
    """Give each scenario's plant parameters, the controllers' and the reference's."""
    plant_p, ctrl_p, ref_p = commands.read_all(None, robot)
    n = len(plant_p.joints)
    plants = []
    for i, (scale, payload, b, fc, deadzone, dq0) in enumerate(SCENARIOS):
        changes = {'arm.mass_scale': scale, 'arm.payload': payload,
                   'arm.b': [b * x for x in plant_p.arm.b],
                   'arm.fc': [fc * (0.1 + 0.02 * j) * (j < 3) for j in range(n)],
                   'deadzone': [deadzone] * n, 'initial_velocity': [dq0] * n}
        if sensor:      # and the stops at the joints' limits
            changes.update({'joint_limits': True, 'sensor.resolution': 1e-4 * i,
                            'sensor.position_noise': 1e-4 * i,
                            'sensor.velocity_noise': 1e-3 * (i % 2), 'sensor.seed': 7 + i})
        plants.append(validation.build(declarations.PLANT, plant_p.replace(changes)).p)
    ref_p = ref_p.replace(reference or {'kind': 'step', 'step.target': [0.3] * n})
    controllers = [validation.build(declarations.CONTROLLER, ctrl_p.replace({'type': law}))
                   for law in laws]
    return plants, controllers, validation.build(declarations.REFERENCE, ref_p)


def _check(plants, controllers, reference, duration):
    for controller in controllers:
        run = simulate.simulate(batches.batch_plant(plants), batches.batch_law(controller),
                                batches.batch_reference(plants, controller.p, reference),
                                duration, plants[0].rate_hz)
        assert run.q.shape[1] == len(plants)
        for i, p in enumerate(plants):
            controller.law.reset()
            single = offline.run(p, controller, reference, duration=duration)
            for k in simulate.SERIES:
                np.testing.assert_allclose(getattr(run, k)[:, i], getattr(single, k),
                                           rtol=0, atol=1e-9, err_msg=f'{k} of scenario {i}')
            assert np.ptp(single.q[-1]) > 0 or i == 0    # the scenarios moved apart


def test_batch_equals_single_runs_on_the_6dof_arm_each_following_a_trajectory_from_its_start():
    trajectory = {'kind': 'trajectory', 'trajectory.file': robots.path('ur5_like_poses.yaml')}
    plants, controllers, reference = _cases('ur5_like', ('ctc',), reference=trajectory)
    assert isinstance(batches.batch_reference(plants, controllers[0].p, reference),
                      batches.Stacked)          # the scenarios start apart
    _check(plants, controllers, reference, duration=0.1)


def test_batch_equals_single_runs_on_a_tree_with_a_sensor_and_stops(tmp_path):
    path = tmp_path / 'gripper.urdf'
    path.write_text(GRIPPER.replace('MIMIC', ''))
    _check(*_cases(str(path), ('pdg',), sensor=True), duration=0.1)


def test_batch_equals_single_runs_on_the_source_arm():
    _check(*_cases('source_2dof', ('pid',), sensor=True), duration=0.1)


def test_a_batch_refuses_scenarios_that_differ_in_a_shared_parameter():
    plants, _, _ = _cases('ur5_like', ())
    plants[1] = plants[1].replace({'substeps': 2})
    with pytest.raises(ValueError, match='substeps'):
        batches.batch_plant(plants)


def test_stacked_references_sampled_at_many_times_at_once_give_each_time_alone():
    """Stacked at (m, 1, 1) times: (m, B, n), bit for bit each time's, the effort zero-filled."""
    with_effort = Trajectory([0.0, 0.4, 1.0], [[0.0, 0.1], [0.5, 0.2], [0.3, -0.4]],
                             effort=[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    plain = Trajectory([0.2, 0.9], [[0.1, 0.1], [-0.2, 0.3]], [[0.0, 0.0], [1.0, -1.0]])
    stacked = batches.Stacked([with_effort, plain, with_effort])
    assert stacked.times_at_once and not batches.Stacked([with_effort, object()]).times_at_once
    t = np.linspace(-0.2, 1.3, 97)
    at_once = stacked.sample(t[:, None, None])
    assert at_once.q.shape == (97, 3, 2)
    for k, t_k in enumerate(t.tolist()):
        for got, want in zip(at_once, stacked.sample(t_k)):
            np.testing.assert_array_equal(got[k], want)
