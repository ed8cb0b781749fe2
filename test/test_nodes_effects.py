"""The plant's effects (issue 7) over ROS in lockstep: the offline simulator's numbers."""

import numpy as np
import pytest

from arm_control import config, scenarios, simulate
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


@pytest.mark.parametrize('name', list(CASES))
def test_effects_over_ros_reproduce_offline(ros, name):
    """Each effect over ROS in lockstep: every published state and effort is the offline run's."""
    law, plant_extra, ctrl_extra = CASES[name]
    plant_p, ctrl_p, ref_p = ({**config.defaults(s), **extra} for s, extra in (
        (config.PLANT, plant_extra), (config.CONTROLLER, {**ctrl_extra, 'type': law}),
        (config.REFERENCE, {'step.target': scenarios.UPRIGHT})))
    n = 1500
    _, _, plant, states = start_loop(ros, law, {'step.target': scenarios.UPRIGHT}, plant_extra,
                                     controller_p=ctrl_extra)
    ros.spin_until(lambda: len(states) > n, timeout=60)
    assert plant.misses == 0

    offline = config.build_plant(plant_p)
    run = simulate.simulate(offline, config.build_law(ctrl_p, config.build_model(ctrl_p)),
                            config.build_trajectory(ref_p), n / 1000.0)
    tau = np.array([s.effort for s in states[1:n + 1]])    # effort: the joint torque before it
    assert np.max(np.abs(tau - run.tau)) < 1e-9
    q = np.array([s.position for s in states[:n]])
    if name.startswith('sensor'):                          # published: what the encoders read
        assert np.allclose(q, run.q, atol=0.001 / 2 + 5 * 0.0005)
        assert np.max(np.abs(q - run.q)) > 0.001 / 4       # and not the exact state
    else:
        assert np.max(np.abs(q - run.q)) < 1e-9
    assert np.max(np.abs(run.q[-1] - run.q[0])) > 0.5     # the arm did move
