"""Faults the loop survives, with the nodes started from their installed executables."""

import random
import signal
import subprocess
import time

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from arm_control.studies import analysis, offline, scenarios
from arm_control.configure import builders, validation
from arm_control.params import declarations, schema
from arm_control import robots
from arm_control.nodes import convert
from conftest import CONFIG, start, subprocess_env
from support import mcap_messages, outputs, signal_once_held


def overlay(tmp_path, text):
    path = tmp_path / 'overlay.yaml'
    path.write_text(text)
    return ('--params-file', str(path))


REALTIME = 'plant:\n  ros__parameters:\n    mode: realtime\n    rate_hz: 500.0\n'
BOTH = 'plant:\n  ros__parameters:\n    lockstep_listeners: 2\n'     # a probe and a controller


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def stop(procs):
    """
    SIGINT each process and return its output; one still running after 20 s is ended.

    So no node outlives its test to talk into the next test's domain.
    """
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    return outputs(procs, 20, 'SIGINT')


@pytest.mark.parametrize('count, gap', [(2, 0.0), (2, 0.05), (2, 0.2), (2, 0.5), (3, 0.1)])
def test_every_node_absorbs_the_signals_of_a_ctrl_c_on_ros2_launch(
        colcon_install, tmp_path, count, gap):
    """
    Absorb the two SIGINTs of Ctrl-C on `ros2 launch` (the terminal's, then launch's).

    Every executable exits 0 whatever the gap, and the recorder's bag is complete. (One the
    middleware held in its destruction, as it rarely does, ends 5 s later: test_spin.)
    """
    from conftest import new_domain_id, release_domain_id
    domain = new_domain_id()
    more = overlay(tmp_path, f'recorder:\n  ros__parameters:\n    output_dir: {tmp_path}\n'
                             f'    bag_name: run\n')
    procs = [start(colcon_install, name, domain, *more)
             for name in ('plant', 'controller', 'reference', 'recorder')]
    try:
        for p in procs:
            p.stdout.readline()                  # its first log line: it spins
        time.sleep(0.5)
        for _ in range(count):
            for p in procs:
                p.send_signal(signal.SIGINT)
            time.sleep(gap)
        logs = outputs(procs, 30, 'the signals')
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
        release_domain_id(domain)
    assert [p.returncode for p in procs] == [0] * 4, "\n".join(logs)
    written = int(logs[3].split(' with ')[-1].split()[0])   # "closed <bag> with N messages"
    assert (tmp_path / 'run' / 'metadata.yaml').exists()
    assert len(mcap_messages(tmp_path / 'run')) == written   # closed, nothing lost


# Every node executable, the signal it gets and when (s after exec): both signals early and late.
STOPS_DURING_START_UP = (('plant', signal.SIGINT, 0.05), ('controller', signal.SIGTERM, 0.1),
                         ('pd_controller', signal.SIGINT, 0.2),
                         ('pid_controller', signal.SIGTERM, 0.3),
                         ('pdg_controller', signal.SIGINT, 0.5),
                         ('ctc_controller', signal.SIGTERM, 0.8),
                         ('reference', signal.SIGINT, 1.2), ('recorder', signal.SIGTERM, 2.0))


def test_every_node_stopped_during_its_start_up_exits_0_quietly(colcon_install, tmp_path):
    """
    SIGINT or SIGTERM at any moment of a node's start-up ends it with 0, without a traceback.

    Each executable, as `ros2 run` starts it, gets one of the signals twice from its own delay
    after exec, all in parallel so the run is short: during Python's start-up, the import of
    rclpy and the node, rclpy.init, the node's start or its first spins, as the load makes them
    fall.
    """
    from conftest import new_domain_id, release_domain_id
    domain = new_domain_id()
    more = overlay(tmp_path, f'recorder:\n  ros__parameters:\n    output_dir: {tmp_path}\n')
    procs = []
    try:
        for name, _, delay in STOPS_DURING_START_UP:
            procs.append((start(colcon_install, name, domain, *more), time.monotonic() + delay))
        sends = sorted((due + gap, k) for k, (_, due) in enumerate(procs) for gap in (0.0, 0.1))
        for due, k in sends:        # twice, 0.1 s apart, as Ctrl-C on ros2 launch does
            signal_once_held(procs[k][0], STOPS_DURING_START_UP[k][1], due)
        logs = [p.communicate(timeout=60)[0] for p, _ in procs]
    finally:
        for p, _ in procs:
            if p.poll() is None:
                p.kill()
        release_domain_id(domain)
    for case, (p, _), log in zip(STOPS_DURING_START_UP, procs, logs):
        assert p.returncode == 0, (case, log)
        assert 'Traceback' not in log and 'KeyboardInterrupt' not in log, (case, log)


@pytest.mark.realtime
def test_controller_killed_then_replaced(ros, colcon_install, tmp_path):
    """Controller SIGKILLed: zero torque within command_timeout; a new one picks the loop up."""
    more = overlay(tmp_path, REALTIME)
    states = []
    ros.node('probe').create_subscription(JointState, 'joint_states',
                                          lambda m: states.append((time.monotonic(), m)),
                                          QoSProfile(depth=1000))
    procs = [start(colcon_install, n, ros.domain_id, *more) for n in ('reference', 'plant')]
    procs.append(start(colcon_install, 'pdg_controller', ros.domain_id, *more))
    try:
        ros.spin_until(lambda: states and np.max(np.abs(np.array(states[-1][1].position) - 1))
                       < 1e-3, timeout=60)                 # PD+G holds the 1 rad step
        procs[2].kill()
        killed = time.monotonic()
        ros.spin_until(lambda: states[-1][1].effort.tolist() == [0.0, 0.0]
                       if hasattr(states[-1][1].effort, 'tolist') else
                       list(states[-1][1].effort) == [0.0, 0.0], timeout=10)
        zero_after = states[-1][0] - killed
        assert zero_after < 0.1 + 0.15                     # command_timeout, plus delivery
        ros.spin_until(lambda: time.monotonic() > killed + 1.0)
        sagged = np.max(np.abs(np.array(states[-1][1].position) - 1))
        assert sagged > 0.05                               # the arm fell without a controller
        procs.append(start(colcon_install, 'pdg_controller', ros.domain_id, *more))
        ros.spin_until(lambda: np.max(np.abs(np.array(states[-1][1].position) - 1)) < 1e-3,
                       timeout=60)
    finally:
        logs = stop(procs)
    assert not any('Traceback' in log for log in logs), "\n".join(logs)


@pytest.mark.slow
def test_controller_resumes_after_the_plant_restarts(ros, colcon_install, tmp_path):
    """A lockstep plant restarted (its stamps start again at 0): the controller carries on."""
    states = []
    ros.node('probe').create_subscription(JointState, 'joint_states', states.append,
                                          QoSProfile(depth=10000))
    both = overlay(tmp_path, BOTH)
    procs = [start(colcon_install, n, ros.domain_id) for n in ('reference', 'pdg_controller')]
    procs.append(start(colcon_install, 'plant', ros.domain_id, *both))   # probe and controller
    logs = []
    try:
        ros.spin_until(lambda: states and states[-1].header.stamp.sec >= 2, timeout=60)
        logs += stop(procs[2:])
        first_run = len(states)
        procs[2] = start(colcon_install, 'plant', ros.domain_id, *both)
        ros.spin_until(lambda: len(states) > first_run and states[-1].header.stamp.sec >= 2 and
                       any(m.header.stamp.sec == 0 for m in states[first_run:]), timeout=60)
    finally:
        logs += stop(procs)
        print(*logs, sep='\n')                            # shown by pytest on a failure
    t = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in states]
    back = [k for k in range(1, len(t)) if t[k] < t[k - 1]]
    assert len(back) == 1 and t[back[0]] == 0.0          # time went back to 0, once
    restarted = states[back[0]:]
    assert restarted[-1].header.stamp.sec >= 2           # the new plant was answered for 2 s
    assert np.max(np.abs(np.array(restarted[-1].position) - 1)) < 0.01   # and it tracks again
    assert not any('Traceback' in log for log in logs), "\n".join(logs)
    assert 'sent again' not in logs[-1]                 # the new plant was answered at once


def lockstep_run(ros, colcon_install, tmp_path, fault, done):
    """
    Run pdg_controller and a lockstep plant as processes, the reference's step from here.

    The step goes to the controller before the plant starts, so that it follows it from the
    first state; fault(procs, states, step) at a stamp of 0.5 s (step: the publisher of the
    step, `trajectory` its message), and the run goes on until done(states) (60 s at most).
    The states the probe got, and the nodes' logs.
    """
    states = []
    probe = ros.node('probe')
    probe.create_subscription(JointState, 'joint_states', states.append, QoSProfile(depth=10000))
    step = probe.create_publisher(JointTrajectory, 'joint_trajectory', QoSProfile(depth=1))
    ref_p = validation.load(CONFIG, 'reference')
    times, q, dq, ddq, effort = builders.trajectory_points(ref_p)
    procs = [start(colcon_install, 'pdg_controller', ros.domain_id)]
    try:
        ros.spin_until(lambda: step.get_subscription_count() > 0, timeout=60)
        step.trajectory = convert.trajectory(ref_p.joints, times, q, dq, ddq, 0, effort)
        step.publish(step.trajectory)
        procs.append(start(colcon_install, 'plant', ros.domain_id, *overlay(tmp_path, BOTH)))
        ros.spin_until(lambda: states and stamp(states[-1]) >= 0.5, timeout=60)
        fault(procs, states, step)
        ros.spin_until(lambda: done(states), timeout=60)
    finally:
        logs = stop(procs)
        print(*logs, sep='\n')                            # shown by pytest on a failure
    assert not any('Traceback' in log for log in logs), "\n".join(logs)
    return states, logs


def test_lockstep_controller_stopped_longer_than_a_second_changes_nothing(
        ros, colcon_install, tmp_path):
    """
    SIGSTOP the controller for 1.5 s mid-run: the plant waits, and the run is the offline one.

    Every state, velocity and torque equals the offline simulation to 1e-9, as without the
    stop (a plant that stepped on without the command, after the 1 s the old lockstep_timeout
    gave it, was 1.2e-4 rad off).
    """
    def pause(procs, states, step):
        procs[0].send_signal(signal.SIGSTOP)
        try:
            ros.spin_for(0.3)                   # the states in flight come
            at = len(states)
            ros.spin_for(1.2)
            assert len(states) == at            # and then none: the plant waits
        finally:
            procs[0].send_signal(signal.SIGCONT)
    states, logs = lockstep_run(ros, colcon_install, tmp_path, pause,
                                lambda states: stamp(states[-1]) >= 1.5)
    assert 'waiting' in logs[1] and 'zero torque' not in logs[1]    # it said it waited
    t = np.array([stamp(m) for m in states])
    assert np.array_equal(np.round(t * 1e3), np.arange(len(t)))    # every step, once
    p = {node: validation.load(CONFIG, node) for node in ('plant', 'controller', 'reference')}
    run = offline.run(p['plant'], p['controller'].replace({'type': 'pdg'}), p['reference'],
                      duration=(len(states) - 1) * 1e-3)
    n = len(run.q)
    assert n >= 1400
    for got, want in ((np.array([m.position for m in states[:n]]), run.q),
                      (np.array([m.velocity for m in states[:n]]), run.dq),
                      (np.array([m.effort for m in states[1:n + 1]]), run.tau)):
        assert np.max(np.abs(got - want)) < 1e-9


def test_lockstep_controller_killed_then_replaced(ros, colcon_install, tmp_path):
    """
    SIGKILL the controller mid-run, start another 1 s later: the plant waits, then goes on.

    The graph still lists the killed controller (DDS forgets it only after its lease, 20 s
    here), so the plant cannot tell it is gone; the new one never got the state that waits,
    and the plant sends it again when the new one joins. No step is taken without a command.
    """
    def replace(procs, states, step):
        matched = step.get_subscription_count()     # the killed one's included
        procs[0].kill()
        procs[0].communicate()
        ros.spin_for(1.0)
        procs[0] = start(colcon_install, 'pdg_controller', ros.domain_id)
        ros.spin_until(lambda: step.get_subscription_count() > matched, timeout=60)
        step.publish(step.trajectory)                # the new one's step

    def back_on_the_step(states):
        """
        Past a stamp of 1.5 s, and the arm within 0.01 rad of the step again.

        The new controller holds the arm where it finds it until the step reaches it, which on a
        loaded machine took as long as 2 s of the loop's time: it steps the plant meanwhile.
        """
        return stamp(states[-1]) >= 1.5 and np.max(np.abs(np.array(
            states[-1].position) - 1)) < 0.01
    states, logs = lockstep_run(ros, colcon_install, tmp_path, replace, back_on_the_step)
    t = np.array([stamp(m) for m in states])
    assert np.all(np.diff(t) >= 0) and np.max(np.diff(t)) < 0.0015    # no step skipped
    assert 'sent again' in logs[1] and 'zero torque' not in logs[1]
    assert not any(list(m.effort) == [0.0, 0.0] for m in states[1:])   # every step commanded


@pytest.mark.parametrize('robot, placed', [
    ('source_2dof', [-4.0, -5.0, -9.0, -10.0]),
    ('ur5_like', [-8.0 - 0.2 * i for i in range(6)] + [-16.0 - 0.2 * i for i in range(6)])])
@pytest.mark.realtime
def test_a_burst_of_gain_changes_keeps_the_loop_going(ros, colcon_install, tmp_path, robot,
                                                      placed):
    """
    Command on through a burst of ctc.poles changes, each designed off the loop.

    A realtime plant at 500 Hz and ctc_controller as processes; six SetParameters requests, sent
    one after the other as `ros2 param set` sends them, alternate poles that need control.place
    with the arm's default ones. The longest gap between two commands stays under the
    controller's state_timeout (0.5 s): designing on the loop stopped it for the 3 to 12 s of
    python-control's first import, and for place()'s 0.1 s and more on the 6-DOF arm, while
    this VM pauses for up to 0.1 s with nothing changed.
    """
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    got = []
    node = ros.node('probe')
    node.create_subscription(Float64MultiArray, 'effort_controller/commands',
                             lambda raw: got.append(time.monotonic()), QoSProfile(depth=1000),
                             raw=True)
    client = node.create_client(SetParameters, '/controller/set_parameters')
    params = tmp_path / 'params.yaml'
    params.write_text(f'{REALTIME}/**:\n  ros__parameters:\n    robot: {robot}\n')
    files = ['--params-file', str(params)] if robot != 'source_2dof' else \
        ['--params-file', CONFIG, '--params-file', str(params)]     # as the nodes are run
    procs = [subprocess.Popen([str(colcon_install / 'lib' / 'arm_control' / exe), '--ros-args',
                               *files], env=subprocess_env(ros.domain_id),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for exe in ('ctc_controller', 'plant')]
    default = robots.default_design(robot)['ctc.poles']
    try:
        ros.spin_until(lambda: client.service_is_ready() and len(got) > 200, timeout=60)
        started = time.monotonic()
        for k in range(6):
            future = client.call_async(SetParameters.Request(parameters=[Parameter(
                'ctc.poles', value=placed if k % 2 == 0 else default).to_parameter_msg()]))
            ros.spin_until(future.done, timeout=60)
            result, = future.result().results
            assert result.successful, result.reason
        ended = time.monotonic()
        ros.spin_for(0.1)
    finally:
        logs = stop(procs)
    assert not any('Traceback' in log for log in logs), "\n".join(logs)
    t = np.array([started] + [x for x in got if started < x < ended] + [ended])
    assert np.max(np.diff(t)) < 0.5, (np.max(np.diff(t)), ended - started)


@pytest.mark.realtime
def test_loop_with_ten_percent_of_messages_dropped(ros, colcon_install, tmp_path):
    """
    10 % of states and commands dropped by a relay: stable, within 3x the loss-free error.

    The loss-free error is the larger of the offline run's and the same loop's own before the
    relay starts dropping: on a machine that pauses the loop, the realtime loop tracks worse
    than offline with no loss at all, and that is the machine's, not the loss's.
    """
    more = overlay(tmp_path, REALTIME + 'reference:\n  ros__parameters:\n    kind: sine\n')
    relay = ros.node('relay')
    rng = random.Random(7)
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    to_controller = relay.create_publisher(JointState, 'joint_states', 10)
    to_plant = relay.create_publisher(Float64MultiArray, 'plant_in/commands', 10)
    dropped, errors, drop = [0], [], [0.0]

    def forward(pub):
        def cb(msg):
            if rng.random() < drop[0]:
                dropped[0] += 1
            else:
                pub.publish(msg)
        return cb
    relay.create_subscription(JointState, 'plant_out/joint_states', forward(to_controller),
                              best_effort)
    relay.create_subscription(Float64MultiArray, 'effort_controller/commands', forward(to_plant),
                              best_effort)
    relay.create_subscription(JointState, '/controller/error', errors.append,
                              QoSProfile(depth=1000))
    procs = [start(colcon_install, 'reference', ros.domain_id, *more),
             start(colcon_install, 'pdg_controller', ros.domain_id, *more),
             start(colcon_install, 'plant', ros.domain_id, *more,
                   '-r', 'joint_states:=plant_out/joint_states',
                   '-r', 'effort_controller/commands:=plant_in/commands')]
    try:
        ros.spin_until(lambda: len(errors) > 2000, timeout=60)   # ~4.5 s of 500 Hz states
        clean, drop[0] = len(errors), 0.1
        ros.spin_until(lambda: len(errors) > clean + 2000, timeout=60)
    finally:
        logs = stop(procs)
    assert not any('Traceback' in log for log in logs), "\n".join(logs)
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in errors])
    e = np.abs(np.array([m.position for m in errors]))
    own = np.max(e[:clean][stamps[:clean] >= stamps[0] + 2.0])    # past the start-up
    lossy = np.max(e[clean:][stamps[clean:] >= stamps[clean] + 0.5])
    base = [schema.defaults(s)
            for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)]
    scenario = next(s for s in scenarios.SECTION_7 if s.name == 'pdg_sine')
    run = offline.run(*scenarios.parameters(scenario, *base), rate=500.0, duration=8.0)
    loss_free = max(max(analysis.metrics(run, start=2.0)['max_abs_error']), own)
    assert dropped[0] > 0.15 * (len(errors) - clean)    # both directions really lost messages
    assert lossy < 3 * loss_free, (lossy, own, loss_free)


@pytest.mark.realtime
def test_realtime_plant_restarted_after_a_kill_is_commanded_from_its_first_step(
        ros, colcon_install, tmp_path):
    """
    Command a realtime plant SIGKILLed and started again from its first step.

    Under a running controller, DDS delivers the controller's commands to the new plant only
    after a while (1-2 s here); the plant holds the arm until the first one comes, and from its
    first step on every step is commanded.
    """
    more = overlay(tmp_path, REALTIME)
    states = []
    ros.node('probe').create_subscription(JointState, 'joint_states', states.append,
                                          QoSProfile(depth=1000))
    procs = [start(colcon_install, n, ros.domain_id, *more)
             for n in ('reference', 'pdg_controller', 'plant')]
    try:
        ros.spin_until(lambda: states and np.max(np.abs(np.array(states[-1].position) - 1))
                       < 1e-2, timeout=60)
        procs[2].kill()
        procs[2].communicate()
        ros.spin_for(0.2)                                  # its last states arrive
        before = len(states)
        procs[2] = start(colcon_install, 'plant', ros.domain_id, *more)
        ros.spin_until(lambda: len(states) > before + 1500, timeout=60)   # 3 s at 500 Hz
    finally:
        logs = stop(procs)
    new = states[before:]
    moving = next(k for k, m in enumerate(new) if any(m.effort))      # the first commanded step
    assert all(list(m.position) == [0.0, 0.0] for m in new[:moving])  # held at q0 until then
    # and commanded from then on, but where this loaded VM held a command back past the
    # plant's command_timeout (0.1 s), which the plant logs
    commanded = np.mean([any(m.effort) for m in new[moving:]])
    assert commanded > 0.9 and (commanded == 1 or 'old: zero torque' in logs[2]), \
        "\n".join(logs)
