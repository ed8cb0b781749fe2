"""/diagnostics over ROS: what the plant and the controller report in a lockstep run."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from arm_control.nodes import convert, plant as plant_node
from arm_control.nodes.plant import PlantNode
from conftest import overrides, start_loop

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
FAST = {'diagnostics.period': 0.25}     # s: four reports a second, so that a test is short
# the controller's update time is wall time, which a loaded machine stretches (2.2 ms seen in a
# test run at a load of 4, against 0.02 ms quiet): these tests judge the other checks
STEADY = {**FAST, 'diagnostics.update_time.warn': 1.0, 'diagnostics.update_time.error': 1.0}


def listen(ros):
    """Collect the statuses each node publishes on /diagnostics, by node, as they come."""
    got = {'plant': [], 'controller': []}

    def take(msg):
        for status in msg.status:
            got[status.name.split(':')[0]].append(status)
    ros.node('diagnostics_listener').create_subscription(DiagnosticArray, '/diagnostics', take,
                                                         QoSProfile(depth=10))
    return got


def latest(ros, got, more=2, nodes=('plant', 'controller'), counted=0):
    """
    Give each node's last status once it has sent `more` of them from now.

    The last one's window lies wholly after this call, and it counted at least `counted`
    steps (plant) or states answered (controller): a window is wall time, which a loaded
    machine fills with fewer lockstep steps.
    """
    seen = {name: len(got[name]) for name in nodes}

    def full(name):
        status = got[name][-1]
        key = 'steps' if name == 'plant' else 'states answered'
        return int(values(status)[key].split()[0]) >= counted
    ros.spin_until(lambda: all(len(got[n]) >= seen[n] + more and full(n) for n in nodes),
                   timeout=60)
    return {name: got[name][-1] for name in nodes}


def values(status):
    return {kv.key: kv.value for kv in status.values}


def test_a_clean_run_is_ok_and_a_silent_plant_an_error(ros):
    """
    Say OK on a clean run, with the figures, and ERROR once the plant goes silent.

    PD+G on the sine neither saturates nor refuses anything; once the plant stops, the
    controller's time since the last state makes it ERROR.
    """
    got = listen(ros)
    _, _, plant, _ = start_loop(ros, 'pdg', {'kind': 'sine'}, FAST, controller_p=STEADY)
    ros.spin_until(lambda: plant.stepper.k >= 200, timeout=240)
    last = latest(ros, got)
    assert (last['plant'].level, last['plant'].message) == (OK, 'OK'), last['plant']
    assert (last['controller'].level, last['controller'].message) == (OK, 'OK')
    assert last['plant'].name == 'plant: simulated arm'
    figures = values(last['plant'])
    assert figures['mode'] == 'lockstep' and figures['lockstep misses'].startswith('0 (0 ')
    assert float(figures['rate achieved (Hz)']) > 50
    figures = values(last['controller'])
    assert figures['law'] == 'pdg' and figures['saturated commands'] == '0 %'
    mean, longest = map(float, figures['update time mean, max (us)'].split(', '))
    assert 0 < mean <= longest
    mean, longest = map(float, figures['state age mean, max (ms)'].split(', '))
    assert 0 < mean <= longest

    ros.executor.remove_node(plant)                  # the plant stops publishing
    last = latest(ros, got, 4, ['controller'])        # 0.75 s on, beyond its error (0.5 s)
    assert last['controller'].level == ERROR
    assert 'time since the last state' in last['controller'].message


@pytest.mark.parametrize('error, level', [(0.5, WARN), (0.05, ERROR)], ids=['warn', 'error'])
def test_refused_commands_and_states_raise_the_levels(ros, error, level):
    """
    Raise the levels for refused commands and states.

    A bad command to the plant and a bad state to the controller after every tenth state: a
    share of about 1/11 refused, above warn (0) and below or above error.
    """
    bad = ros.node('bad_input')
    commands = bad.create_publisher(Float64MultiArray, 'effort_controller/commands', 10)
    states = bad.create_publisher(JointState, 'joint_states', 10)
    seen = []

    def inject(msg):
        if not math.isfinite(msg.position[0]):
            return                                  # our own
        seen.append(msg)
        if len(seen) % 10 == 0:
            commands.publish(Float64MultiArray(data=[1.0]))
            states.publish(JointState(name=['joint1', 'joint2'], position=[math.nan, 0.0],
                                      velocity=[0.0, 0.0], header=msg.header))
    bad.create_subscription(JointState, 'joint_states', inject, QoSProfile(depth=100))
    got = listen(ros)
    _, _, plant, _ = start_loop(
        ros, 'pdg', {'kind': 'sine'}, {**FAST, 'diagnostics.refused_commands.error': error,
                                       'diagnostics.period': 1.0},
        listeners=3, controller_p={**STEADY, 'diagnostics.refused_states.error': error,
                                   'diagnostics.period': 1.0})
    ros.spin_until(lambda: plant.stepper.k >= 200, timeout=240)
    last = latest(ros, got, counted=30)      # at least 3 bad ones (fewer, under load, gave 0)
    assert last['plant'].level == level and 'refused commands' in last['plant'].message
    assert last['controller'].level == level
    assert 'refused joint_states' in last['controller'].message


def test_saturated_commands_and_frozen_integrators(ros):
    """
    Report saturated commands (WARN) and frozen integrators (ERROR).

    PID with a limit too small to lift the arm: every command saturates and its integrator stays
    frozen; saturation is WARN under the error threshold 1, the frozen share ERROR. A threshold
    set while it runs takes effect and leaves the law (and its integral) alone.
    """
    got = listen(ros)
    _, ctl, plant, _ = start_loop(ros, 'pid', {'kind': 'step'}, FAST, controller_p={
        **STEADY, 'torque_limit': 0.05, 'diagnostics.saturation.error': 1.0})
    ros.spin_until(lambda: plant.stepper.k >= 200, timeout=240)
    status = latest(ros, got)['controller']
    assert status.level == ERROR
    said = status.message.split('; ')
    assert said == ['saturated commands 100 % > 50 %',
                    'updates with a frozen integrator 100 % > 90 %'], status.message
    assert values(status)['law'] == 'pid, conditional_integration'
    law = ctl.tracker.law
    assert ctl.set_parameters([Parameter('diagnostics.frozen_integrators.error', value=1.0)])[0]
    status = latest(ros, got)['controller']
    assert status.level == WARN and 'frozen integrator 100 % > 50 %' in status.message
    assert ctl.tracker.law is law and law.integral.frozen > 200


def test_realtime_plant_reports_its_late_ticks(ros, monkeypatch):
    """
    Report a realtime plant's late ticks.

    A tick 10 periods late is a late tick that missed 9 periods: 9 of the window's 11 steps, an
    ERROR; its state published at the rate the ticks achieved.
    """
    clock = SimpleNamespace(ns=10**12)
    monkeypatch.setattr(plant_node, 'time', SimpleNamespace(monotonic_ns=lambda: clock.ns))
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'mode': 'realtime', **FAST})))
    reports = []
    plant.reporter.pub.publish = reports.append
    plant.on_command(serialize_message(convert.command(np.array([0.1, 0.1]), 0)))
    plant.tick()
    clock.ns += 10 * plant.stepper.dt_ns
    plant.tick()
    clock.ns = 10**12 + int(0.25e9)
    plant.report()
    status, = reports[-1].status
    assert status.level == ERROR and status.message == 'periods missed 81.8 % > 10 %'
    figures = values(status)
    assert figures['late ticks'] == '1 (1 since start)'
    assert figures['missed periods'] == '9 (9 since start)'
    assert figures['rate achieved (Hz)'] == '8.0'       # 2 states in 0.25 s


def test_a_lockstep_plant_whose_controller_is_gone_waits_and_says_so(ros):
    """
    Wait, WARN on /diagnostics and log it when no controller publishes commands.

    No step is taken meanwhile; a new controller gets the waiting state sent again, and the
    loop goes on.
    """
    from arm_control.nodes.controller import ControllerNode
    got = listen(ros)
    _, ctl, plant, _ = start_loop(ros, 'pdg', {'kind': 'step'}, FAST, controller_p=STEADY)
    ros.spin_until(lambda: plant.stepper.k >= 200, timeout=240)
    ros.executor.remove_node(ctl)
    ros.nodes.remove(ctl)
    ctl.destroy_node()
    # the 200 steps may have taken less than diagnostics.period: no report yet
    ros.spin_until(lambda: got['plant'] and got['plant'][-1].message ==
                   'waiting for a controller: none publishes commands', timeout=30)
    assert got['plant'][-1].level == WARN
    k = plant.stepper.k
    latest(ros, got, 2, ['plant'])
    assert plant.stepper.k == k and plant.stepper.misses == 0
    ros.add(ControllerNode('pdg', context=ros.context))
    ros.spin_until(lambda: plant.stepper.k >= k + 200, timeout=240)
    assert plant.stepper.counts['states sent again'] >= 1 and plant.stepper.misses == 0
