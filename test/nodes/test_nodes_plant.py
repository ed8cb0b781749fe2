"""
Test the plant node with bad or late input: refuse it, say so, keep going.

The stepping itself: test_stepping and test_stepping.
"""

from types import SimpleNamespace

import numpy as np
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray

from arm_control.configure import builders
from arm_control.nodes import plant as plant_node
from arm_control.nodes.plant import PlantNode
from conftest import overrides


def command(**fields):
    """Give a Float64MultiArray as the plant's raw subscription gets it: serialized."""
    return serialize_message(Float64MultiArray(**fields))


def test_plant_refuses_bad_commands_and_keeps_the_last_valid_one(ros):
    """Wrong size and NaN/inf are refused (last valid command kept); all-NaN means no command."""
    plant = ros.add(PlantNode(context=ros.context,
                              parameter_overrides=overrides({'mode': 'realtime'})))
    plant.on_command(command(data=[0.5, -0.5]))
    for bad in ([1.0], [1.0, 2.0, 3.0], [float('nan'), 1.0], [float('inf'), 0.0]):
        plant.on_command(command(data=bad))
        assert plant.stepper.command.tolist() == [0.5, -0.5], bad
    plant.on_command(command(data=[float('nan'), float('nan')]))
    assert plant.stepper.command.tolist() == [0.0, 0.0]


def test_plant_holds_instead_of_publishing_a_diverged_state(ros):
    """
    Hold instead of publishing a diverged state; ~/reset clears the hold and publishes.

    A command whose step would leave a non-finite state publishes nothing (the hold itself:
    test_stepping).
    """
    plant = ros.add(PlantNode(context=ros.context))
    published = []
    plant.state_pub.publish = published.append
    plant.stepper.started, k = True, plant.stepper.k

    def blow_up(tau, dt):
        plant.plant.q = np.array([np.nan, 0.0])
    plant.plant.step = blow_up
    plant.on_command(command(data=[0.0, 0.0]))
    assert plant.stepper.diverged and plant.stepper.k == k and not published
    del plant.plant.step
    plant.on_reset(None, type('R', (), {})())       # the reset state, as the next step's
    assert not plant.stepper.diverged and plant.stepper.k == k + 1 and len(published) == 1
    plant.on_command(command(data=[0.0, 0.0]))
    assert plant.stepper.k == k + 2 and len(published) == 2


def test_realtime_plant_takes_the_steps_of_a_late_tick(ros, monkeypatch):
    """
    Take the 10 steps of a tick 10 periods late, as the offline plant does.

    The command while younger than command_timeout (5 periods here), zero torque after; one state
    is published, and it is the offline plant's after the same steps. After ~/reset the count
    starts again.
    """
    clock = SimpleNamespace(ns=10**12)
    monkeypatch.setattr(plant_node, 'time', SimpleNamespace(monotonic_ns=lambda: clock.ns))
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'mode': 'realtime', 'command_timeout': 0.005})))
    published = []
    plant.state_pub.publish = lambda msg: published.append(np.array(msg.position))
    plant.on_command(command(data=[0.5, -0.5]))
    plant.tick()
    clock.ns += 10 * plant.stepper.dt_ns
    plant.tick()
    assert plant.stepper.k == 11 and len(published) == 2
    offline = builders.build_plant(plant.p)
    for tau in [[0.5, -0.5]] * 6 + [[0.0, 0.0]] * 5:
        offline.step(np.array(tau), plant.stepper.dt_ns * 1e-9)
    assert np.array_equal(published[-1], offline.q)
    plant.on_reset(None, SimpleNamespace())      # ~/reset: the periods count from the next tick
    clock.ns += 50 * plant.stepper.dt_ns
    plant.tick()
    assert plant.stepper.k == 12


def test_plant_names_the_failed_check_of_a_refused_command(ros):
    """
    Refuse a bad command with the failed check named, keep the last valid one and keep running.

    Wrong length, a NaN among numbers, a layout label that claims a stamp but holds none.
    """
    from std_msgs.msg import MultiArrayDimension, MultiArrayLayout
    plant = ros.add(PlantNode(context=ros.context))
    said = []
    plant.log = lambda level, kind, text: said.append(text)
    plant.stepper.started = True
    plant.on_command(command(data=[0.1, 0.2], layout=MultiArrayLayout(
        dim=[MultiArrayDimension(label='answers_stamp_ns=0')])))
    assert plant.stepper.k == 1 and plant.stepper.command.tolist() == [0.1, 0.2]
    for data, label, reason in (
            ([0.1, 0.2, 0.3], '', '3 values for the 2 joints'),
            ([float('nan'), 1.0], '', 'nan for joint1: values must be finite'),
            ([1.0, float('inf')], '', 'inf for joint2'),
            ([0.1, 0.2], 'answers_stamp_ns=abc', "'answers_stamp_ns=abc' does not end in a"),
            ([0.1, 0.2], 'answers_stamp_ns=' + '9' * 40, 'does not end in a stamp')):
        plant.on_command(command(data=data, layout=MultiArrayLayout(
            dim=[MultiArrayDimension(label=label)])))
        assert reason in said[-1], (reason, said[-1])
    assert plant.stepper.k == 1 and plant.stepper.command.tolist() == [0.1, 0.2]
    assert plant.refused == 5


def test_a_realtime_plant_whose_ros_time_stands_still_says_so(ros, monkeypatch):
    """use_sim_time with no /clock: the stamps stand still, and a warning names the cause."""
    from rclpy.parameter import Parameter
    clock = SimpleNamespace(ns=10**12)
    monkeypatch.setattr(plant_node, 'time', SimpleNamespace(monotonic_ns=lambda: clock.ns))
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'mode': 'realtime'}) + [Parameter('use_sim_time', value=True)]))
    lines = []
    plant.log.logger = SimpleNamespace(warning=lines.append, error=lines.append,
                                       info=lines.append)
    for _ in range(3):
        clock.ns += plant.stepper.dt_ns
        plant.tick()
    assert plant.state_msg.header.stamp.sec == plant.state_msg.header.stamp.nanosec == 0
    assert len(lines) == 1 and 'use_sim_time True' in lines[0], lines


def test_a_realtime_plant_on_the_system_clock_stamps_each_state_later(ros, monkeypatch):
    """Without sim time the stamps advance at every tick, and no such warning comes."""
    clock = SimpleNamespace(ns=10**12)
    monkeypatch.setattr(plant_node, 'time', SimpleNamespace(monotonic_ns=lambda: clock.ns))
    plant = ros.add(PlantNode(context=ros.context,
                              parameter_overrides=overrides({'mode': 'realtime'})))
    lines = []
    plant.log.logger = SimpleNamespace(warning=lines.append, error=lines.append,
                                       info=lines.append)
    stamps = []
    for _ in range(3):
        clock.ns += plant.stepper.dt_ns
        plant.tick()
        stamps.append((plant.state_msg.header.stamp.sec, plant.state_msg.header.stamp.nanosec))
    assert stamps == sorted(set(stamps)) and not lines, lines
