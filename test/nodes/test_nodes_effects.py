"""The plant's non-ideal effects over ROS in lockstep: the offline simulator's numbers."""

import numpy as np
import pytest

from arm_control.configure import builders
from arm_control.params import declarations, schema
from arm_control.studies import scenarios
from arm_control.sim import simulate
from conftest import start_loop

VOLTAGE = {'command_interface': 'voltage'}
SENSOR = {'sensor.resolution': 0.001, 'sensor.position_noise': 0.0005,
          'sensor.velocity_noise': 0.01, 'sensor.seed': 3}
CASES = {   # name: (law, plant's parameters, controller's)
    'backlash_pdg': ('pdg', scenarios.EFFECTS['backlash'], {}),
    'deadzone_pid': ('pid', scenarios.EFFECTS['deadzone'], {}),
    'stiction_ctc': ('ctc', scenarios.EFFECTS['stiction'], {}),
    'voltage_pd': ('pd', VOLTAGE, VOLTAGE),
    'voltage_ctc_backlash': ('ctc', {**VOLTAGE, **scenarios.EFFECTS['backlash']}, VOLTAGE),
    'sensor_pdg': ('pdg', SENSOR, {}),
}


@pytest.mark.events
@pytest.mark.slow
@pytest.mark.parametrize('name', list(CASES))
def test_effects_over_ros_reproduce_offline(ros, name):
    """Each effect over ROS in lockstep: every published state and effort is the offline run's."""
    law, plant_extra, ctrl_extra = CASES[name]
    plant_p, ctrl_p, ref_p = (schema.defaults(s).replace(extra) for s, extra in (
        (declarations.PLANT, plant_extra), (declarations.CONTROLLER, {**ctrl_extra, 'type': law}),
        (declarations.REFERENCE, {'step.target': scenarios.UPRIGHT})))
    n = 1500
    _, _, plant, states = start_loop(ros, law, {'step.target': scenarios.UPRIGHT}, plant_extra,
                                     controller_p=ctrl_extra)
    ros.spin_until(lambda: len(states) > n, timeout=60)
    assert plant.stepper.misses == 0

    offline = builders.build_plant(plant_p)
    run = simulate.simulate(offline, builders.build_law(ctrl_p, builders.build_model(ctrl_p)),
                            builders.build_trajectory(ref_p), n / 1000.0)
    tau = np.array([s.effort for s in states[1:n + 1]])    # effort: the joint torque before it
    assert np.max(np.abs(tau - run.tau)) < 1e-9
    q = np.array([s.position for s in states[:n]])
    if name.startswith('sensor'):                          # published: what the encoders read
        assert np.allclose(q, run.q, atol=0.001 / 2 + 5 * 0.0005)
        assert np.max(np.abs(q - run.q)) > 0.001 / 4       # and not the exact state
    else:
        assert np.max(np.abs(q - run.q)) < 1e-9
    assert np.max(np.abs(run.q[-1] - run.q[0])) > 0.5     # the arm did move


@pytest.mark.events
@pytest.mark.slow
def test_effects_set_while_the_plant_runs(ros):
    """
    Set a dead-zone on the running plant, then backlash; refuse a bad value.

    The arm carries on from its state and PD+G's error grows to about the dead-zone over Kp.
    """
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    _, _, plant, states = start_loop(ros, 'pdg', {'kind': 'step'})
    client = ros.node('param_client').create_client(SetParameters, '/plant/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)

    def set_plant(**values):
        future = client.call_async(SetParameters.Request(parameters=[
            Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]))
        ros.spin_until(future.done)
        return future.result().results[0]

    ros.spin_until(lambda: plant.stepper.k >= 3000, timeout=240)
    assert np.max(np.abs(1.0 - np.array(states[-1].position))) < 1e-6   # PD+G: no error
    assert not set_plant(deadzone=[-0.1, 0.1]).successful                # refused, kept
    before = np.array(states[-1].position)
    assert set_plant(deadzone=[0.1, 0.1]).successful
    assert plant.plant.deadzone is not None
    k = plant.stepper.k
    ros.spin_until(lambda: plant.stepper.k >= k + 3000, timeout=240)
    first = np.array(states[k + 1].position)
    assert np.max(np.abs(first - before)) < 1e-3                         # no jump at the change
    error = np.abs(1.0 - np.array(states[-1].position))
    assert np.all(error > 0.01) and np.all(error < 0.05)                 # ~ 0.1 / Kp
    k = plant.stepper.k
    assert set_plant(**{'backlash.gap': [0.05, 0.05]}).successful
    ros.spin_until(lambda: plant.stepper.k >= k + 500, timeout=240)
    moved = np.abs(np.array([s.position for s in states[k:k + 500]]) - states[k].position)
    assert plant.stepper.misses == 0 and np.max(moved) < 0.01    # the actuator started at the link
