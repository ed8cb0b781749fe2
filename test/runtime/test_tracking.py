"""tracking.Tracker: the controller's stream and trajectory rules, without ROS."""

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from builtin_interfaces.msg import Duration
from rclpy.serialization import serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.sim import arm_plant, simulate
from arm_control.configure import builders
from arm_control.messages import cdr
from arm_control.control import independent_joint
from arm_control.params import declarations, schema
from arm_control.reference import signals
from arm_control.runtime import tracking
from arm_control.reference.sample import MAX_POINTS
from arm_control.reference.trajectory import Trajectory

JOINTS = ['joint1', 'joint2']
MS = 1_000_000


def law(kind='pid'):
    p = schema.defaults(declarations.CONTROLLER).replace({'type': kind})
    return builders.build_law(p, builders.build_model(p))


def traj(*points, stamp_ns=0, names=JOINTS, **fields):
    """Make a JointTrajectory as the controller gets it: (time_from_start, positions) points."""
    msg = JointTrajectory(joint_names=names, points=[
        JointTrajectoryPoint(positions=p, time_from_start=Duration(
            sec=int(t), nanosec=int(round((t - int(t)) * 1e9))),
            **{f: v[k] for f, v in fields.items()}) for k, (t, p) in enumerate(points)])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return cdr.read_joint_trajectory(serialize_message(msg))


def run(tracker, stamps, q=lambda k: np.array([0.01 * k, -0.02 * k])):
    """Give the tracker's step at each stamp, the arm moving as q(k)."""
    return [tracker.state(t_ns, q(k), np.zeros(2)) for k, t_ns in enumerate(stamps)]


def commands(steps):
    return [None if s is None else s.command for s in steps]


def test_a_trajectory_refused_at_its_start_leaves_no_trace():
    """
    Refuse a trajectory that ends before the state it would start at.

    After a restart the controller follows the current trajectory, not the refused one.
    """
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    tracker.trajectory(traj((1.0, [0.5, 0.5])))
    run(tracker, [0, MS])
    tracker.trajectory(traj((1.0, [-0.7, -0.7]), stamp_ns=1))   # ends at 1 s + 1 ns - epoch
    tracker.state(2 * 10**9, np.zeros(2), np.zeros(2))             # after it: refused
    assert tracker.counts['refused trajectory'] == 1
    for t_ns in (0, MS, 2 * MS):                                     # a restarted plant
        tracker.state(t_ns, np.zeros(2), np.zeros(2))
    assert tracker.counts['restart'] == 1
    assert np.allclose(tracker.reference.sample(5.0).q, [0.5, 0.5])


def test_a_trajectory_refused_when_it_arrives_changes_nothing():
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    tracker.trajectory(traj((1.0, [0.5, 0.5])))
    held = tracker.pending
    for bad in (traj((1.0, [0.5, 0.5]), names=['joint1', 'elbow']),
                traj((2.0, [0.5, 0.5]), (1.0, [0.0, 0.0])),
                traj((1.0, [float('nan'), 0.5])), traj()):
        with pytest.raises(ValueError):
            tracker.trajectory(bad)
        assert tracker.pending is held


@pytest.mark.parametrize('outlier_ns', [1000 * 10**9, 0, 5 * MS - 1, 10**18])
def test_a_single_stray_stamp_does_not_take_the_stream(outlier_ns):
    """
    Answer a stray stamp provisionally: far ahead, back at 0, or just behind.

    The next state goes on from the stream as if the stray one had never come (PID's integral
    too).
    """
    start = 1_700_000_000 * 10**9     # a realtime stream: wall-clock stamps
    stamps = [start + k * 2 * MS for k in range(10)]
    clean = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    clean.trajectory(traj((0.5, [0.3, 0.3]), (1.0, [0.6, 0.6])))
    attacked = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    attacked.trajectory(traj((0.5, [0.3, 0.3]), (1.0, [0.6, 0.6])))
    want = commands(run(clean, stamps))
    run(attacked, stamps[:5])
    assert attacked.state(start + outlier_ns, np.full(2, 3.0), np.zeros(2)) is not None
    got = commands(run(attacked, stamps[5:], q=lambda k: np.array([0.01 * (k + 5),
                                                                   -0.02 * (k + 5)])))
    assert attacked.counts['outlier'] == 1
    assert all(np.array_equal(a, b) for a, b in zip(got, want[5:]))


def test_a_restarted_plant_is_answered_from_its_first_state():
    """
    Follow a lockstep plant restarted (stamps from 0 again) as a new stream.

    Its first state is answered as the first state of a new stream, the law reset and the
    trajectory started again.
    """
    tracker = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    fresh = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    for t in (tracker, fresh):
        t.trajectory(traj((1.0, [0.5, -0.5])))
    run(tracker, [k * MS for k in range(2000)])
    restarted = run(tracker, [k * MS for k in range(3)], q=lambda k: np.array([0.0, 0.1 * k]))
    new = run(fresh, [k * MS for k in range(3)], q=lambda k: np.array([0.0, 0.1 * k]))
    assert all(np.array_equal(a, b) for a, b in zip(commands(restarted), commands(new)))
    assert tracker.counts['restart'] == 1 and tracker.counts['outlier'] == 0


def test_a_jump_ahead_that_goes_on_is_taken_and_a_repeated_stamp_skipped():
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    steps = run(tracker, [0, MS, MS, 5 * 10**9, 5 * 10**9 + MS])
    assert steps[2] is None and tracker.counts['duplicate'] == 1
    assert steps[4].t == pytest.approx(5.001) and tracker.counts['jump'] == 1


@pytest.mark.parametrize('again', [0, 1, 2000])
def test_a_state_sent_again_is_answered_again_and_changes_nothing(again):
    """
    Answer a state sent again (a lockstep plant's) with the step it had.

    The law goes on as if the state had come once, PID's integral too; on the first state of
    a restarted plant (provisional: `again` 0) as on any other.
    """
    def states(tracker, repeat):
        steps = run(tracker, [k * MS for k in range(again + 1)])
        if repeat:
            q = np.array([0.01 * again, -0.02 * again])     # the last state's, as `spin` has it
            steps.append(tracker.state(again * MS, q, np.zeros(2)))
        return steps + run(tracker, [k * MS for k in range(again + 1, again + 50)],
                           q=lambda k: np.array([0.01 * k, 0.0]))
    trackers = []
    for repeat in (True, False):
        trackers.append(tracking.Tracker(JOINTS, law('pid'), limit=1.18))
        trackers[-1].trajectory(traj((1.0, [0.5, -0.5])))
        run(trackers[-1], [k * MS for k in range(3000)])    # then a restarted plant's stream
    sent, once = (states(t, repeat) for t, repeat in zip(trackers, (True, False)))
    assert sent[again + 1].again and sent[again + 1].command is sent[again].command
    del sent[again + 1]
    assert all(np.array_equal(a, b) for a, b in zip(commands(sent), commands(once)))
    assert trackers[0].counts['sent again'] == 1 and trackers[0].counts['duplicate'] == 0
    assert trackers[0].counts['states'] == trackers[1].counts['states']


def test_the_same_trajectory_again_keeps_it_running():
    """A latched topic's repeat (the reference node sends it again to a new subscriber)."""
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    tracker.trajectory(traj((1.0, [0.5, 0.5])))
    run(tracker, [k * MS for k in range(500)])
    followed = tracker.reference
    tracker.trajectory(traj((1.0, [0.5, 0.5])))
    tracker.state(500 * MS, np.zeros(2), np.zeros(2))
    assert tracker.reference is followed and tracker.counts['repeated trajectory'] == 1
    tracker.trajectory(traj((1.0, [0.5, 0.4])))         # another one replaces it
    tracker.state(501 * MS, np.zeros(2), np.zeros(2))
    assert tracker.reference is not followed


def test_each_accepted_trajectory_is_reported_and_a_repeat_only_counted():
    """
    Report each trajectory accepted at info: its points, joints and duration, and its start.

    A repeat of the one in hand is counted, not reported; a refused one is not reported as
    accepted; the same trajectory after another is accepted again (A, B, A gives A).
    """
    said = []
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18,
                               report=lambda *event: said.append(event))
    a, b = traj((0.5, [0.1, 0.1]), (1.5, [0.5, 0.5])), traj((2.0, [0.3, 0.0]), stamp_ns=3 * MS)
    tracker.trajectory(a)
    assert said == [('info', 'accepted trajectory', "trajectory accepted: 2 point(s) for "
                     "['joint1', 'joint2'], ending 1.5 s after its start, starting at the "
                     "next state")]
    tracker.trajectory(a)                                       # the latched repeat
    with pytest.raises(ValueError):
        tracker.trajectory(traj((1.0, [0.5, 0.5]), names=['joint1', 'elbow']))
    assert len(said) == 1 and tracker.counts['repeated trajectory'] == 1
    for msg in (b, a):
        tracker.trajectory(msg)
    assert [text for _, _, text in said[1:]] == [
        "trajectory accepted: 1 point(s) for ['joint1', 'joint2'], ending 2 s after its start, "
        "starting at its stamp 0.003000000 s", said[0][2]]
    assert tracker.pending[0] is a and tracker.counts['accepted trajectory'] == 3


MIMIC = (('right', 'left', -0.5, 0.01),)        # right = -0.5 left + 0.01


def test_a_mimic_joint_in_a_trajectory_follows_its_joint_and_other_joints_are_refused():
    """
    Take a trajectory that names a mimic joint too, without its values: it follows its joint.

    A value that disagrees with the mimic's multiplier and offset is warned of, naming it; a
    joint the controller does not control is refused naming it, as
    joint_trajectory_controller refuses one, and so is a joint named twice or missing.
    """
    joints, names, said = ['shoulder', 'left'], ['right', 'left', 'shoulder'], []
    tracker = tracking.Tracker(joints, report=lambda *event: said.append(event), mimic=MIMIC)
    plain = tracking.Tracker(joints)
    plain.trajectory(traj((1.0, [0.5, 0.02]), names=joints))
    for right in (-0.5 * 0.02 + 0.01, 0.7):                    # as the mimic says, and not
        tracker.trajectory(traj((1.0, [right, 0.02, 0.5]), names=names))
        assert np.array_equal(tracker.pending[1][1], plain.pending[1][1])   # [[0.5, 0.02]]
    assert [kind for _, kind, _ in said] == ['accepted trajectory', 'accepted trajectory',
                                             'mimic']
    assert said[-1][0] == 'warning' and said[-1][2].startswith('right follows left')
    for bad, why in ((['shoulder', 'left', 'gripper'], r"names \['gripper'\], not among"),
                     (names + ['right'], r"\['right'\] twice"),
                     (['shoulder', 'right'], r"\['left'\] missing")):
        with pytest.raises(ValueError, match=why):
            tracker.trajectory(traj((1.0, [0.0] * len(bad)), names=bad))
    with pytest.raises(ValueError, match=r"names \['right'\]"):     # no mimic on this arm
        plain.trajectory(traj((1.0, [0.0, 0.02, 0.5]), names=names))


def test_effort_is_fed_forward_linearly_between_points():
    """
    Add the trajectory's effort to the law's command, interpolated linearly.

    As joint_trajectory_controller does, ramped from zero at the trajectory's start.
    """
    with_ff, without = (tracking.Tracker(JOINTS, law('pd'), limit=100.0) for _ in range(2))
    points = ((1.0, [0.5, 0.5]), (2.0, [0.2, 0.3]))
    with_ff.trajectory(traj(*points, effort=[[0.2, -0.1], [0.4, 0.3]]))
    without.trajectory(traj(*points))
    stamps = [k * 100 * MS for k in range(30)]
    a, b = run(with_ff, stamps), run(without, stamps)
    t = np.array([s.t for s in a])
    effort = np.column_stack([np.interp(t, [0, 1, 2], [0, 0.2, 0.4]),
                              np.interp(t, [0, 1, 2], [0, -0.1, 0.3])])
    assert np.allclose([s.tau for s in a], [s.tau for s in b] + effort, atol=1e-12)


def test_gravity_fed_forward_removes_pd_steady_state_error():
    """PD with G(q_d) as the trajectory's effort holds q_d; without it, Kp e = G(q) remains."""
    p = schema.defaults(declarations.CONTROLLER).replace({'type': 'pd'})
    model = builders.build_model(p)
    target = np.array([0.6, 0.4])
    G = model.G(target)
    errors = {}
    for name, effort in (('feed-forward', G), ('none', None)):
        ref = Trajectory([0.0], [target], effort=None if effort is None else [effort])
        plant = arm_plant.Plant(model, q0=target)
        run_ = simulate.simulate(plant, builders.build_law(p, model), ref, 10.0)
        errors[name] = np.abs(run_.e[-1])
    assert np.all(errors['feed-forward'] < 1e-6) and np.all(errors['none'] > 1e-2)


@pytest.mark.parametrize('old, new', [('pd', 'pid'), ('pdg', 'pid'), ('ctc', 'pid'),
                                      ('pd', 'ctc'), ('pdg', 'ctc'), ('pid', 'ctc')])
def test_a_bumpless_switch_keeps_the_command(old, new):
    """With bumpless, the new law's first command equals the old law's at that state."""
    tracker = tracking.Tracker(JOINTS, law(old), limit=1.18)
    reference_ = traj(*[(0.01 * k, [np.sin(0.01 * k), np.sin(0.01 * k)]) for k in range(1, 400)])
    tracker.trajectory(reference_)
    q = lambda k: np.array([0.9 * np.sin(1e-3 * k), 0.8 * np.sin(1e-3 * k)])   # noqa: E731
    run(tracker, [k * MS for k in range(1500)], q=q)
    shadow = tracking.Tracker(JOINTS, law(old), limit=1.18)      # the old law goes on
    shadow.trajectory(reference_)
    run(shadow, [k * MS for k in range(1500)], q=q)
    tracker.switch(law(new), bumpless=True)
    state = (1500 * MS, q(1500), np.array([0.9, 0.8]) * 1e-3 * np.cos(1.5))
    first, kept = tracker.state(*state), shadow.state(*state)
    assert isinstance(tracker.law, type(law(new)))
    assert np.max(np.abs(first.command - kept.command)) < 1e-9
    tracker.switch(law(old), bumpless=False)


def test_a_switch_without_bumpless_starts_the_integrator_at_zero():
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    run(tracker, [k * MS for k in range(100)])
    tracker.switch(law('pid'))
    tracker.state(100 * MS, np.full(2, 0.5), np.zeros(2))
    assert np.array_equal(tracker.law.integral.value, np.zeros(2))
    assert isinstance(tracker.law, independent_joint.PID)


def test_switch_runs_measure_the_jump_and_bumpless_removes_it():
    """
    Switch laws on the sine run, with and without bumpless transfer.

    PID with a zero integral is PD (no jump); PD+G to CTC jumps, and with bumpless transfer
    does not.
    """
    from arm_control.studies import switching
    p, c, r = (schema.defaults(s)
               for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE))
    r = r.replace({'kind': 'sine'})
    jump, e = switching.switch_run(p, c, r, 'pd', 'pid', at=2.0, after=0.2)
    assert np.max(np.abs(jump)) < 1e-12 and e.shape == (200, 2)
    jump, _ = switching.switch_run(p, c, r, 'pdg', 'ctc', at=2.0, after=0.2)
    assert np.max(np.abs(jump)) > 0.01
    jump, _ = switching.switch_run(p, c, r, 'pdg', 'ctc', at=2.0, after=0.2, bumpless=True)
    assert np.max(np.abs(jump)) < 1e-9


def test_taking_trajectories_retains_nothing_but_the_one_in_hand():
    """
    Hold no more memory after many large, malformed and refused trajectories.

    And the states between them: the memory Python and numpy hold (tracemalloc) does not grow
    from round to round.
    """
    import random
    import tracemalloc
    rng = random.Random(3)
    messages = []
    for m in (10, 1000, 5000, MAX_POINTS):
        times, q, dq, ddq = signals.sine_points([1.0, 1.0], [1.0, 1.0],
                                                duration=0.01 * (m - 1))
        msg = JointTrajectory(joint_names=JOINTS)
        msg.points = [JointTrajectoryPoint(positions=q[k].tolist(), velocities=dq[k].tolist(),
                                           accelerations=ddq[k].tolist(),
                                           time_from_start=Duration(sec=int(t), nanosec=int(
                                               round((t % 1) * 1e9)) % 10**9))
                      for k, t in enumerate(times)]
        messages.append(serialize_message(msg))
    tracker = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    k, held = 0, []
    tracemalloc.start()
    try:
        for round_ in range(6):
            for i in range(8):
                data = bytearray(rng.choice(messages))
                if i % 2:                                   # overwritten: refused or odd
                    at = rng.randrange(len(data))
                    data[at:at + 4] = rng.randbytes(4)
                try:
                    tracker.trajectory(cdr.read_joint_trajectory(bytes(data)))
                except ValueError:
                    pass
                del data                                    # the test's own copy
                for _ in range(3):
                    tracker.state(k * MS, np.array([0.1, 0.2]), np.zeros(2))
                    k += 1
            tracker.trajectory(cdr.read_joint_trajectory(messages[0]))   # a small one
            tracker.state(k * MS, np.array([0.1, 0.2]), np.zeros(2))       # replaces the rest
            k += 1
            held.append(tracemalloc.get_traced_memory()[0])
    finally:
        tracemalloc.stop()
    assert max(held[2:]) - min(held[2:]) < 1e5, held


events = st.lists(st.one_of(
    st.tuples(st.just('state'), st.sampled_from([1, 2, 0, -1, -1500, 900, 10**6]),
              st.floats(-1.0, 1.0)),
    st.tuples(st.just('trajectory'), st.sampled_from(['good', 'late', 'joints', 'nan',
                                                      'times', 'stamped']),
              st.floats(-1.0, 1.0))), min_size=1, max_size=40)


@settings(max_examples=300, deadline=None)
@given(sequence=events)
@example(sequence=[('state', 900, 0.0), ('state', 900, 0.0), ('trajectory', 'good', 0.3),
                   ('trajectory', 'late', 0.1), ('state', 1, 0.0), ('state', 2, 0.0)])
def test_a_refused_trajectory_leaves_no_trace(sequence):
    """
    Leave no trace of refused trajectories, whatever the sequence of states.

    Any sequence of states (on, repeated, back in time as a restart, far ahead) and of
    trajectories (good, stamped, refused for their joints, values, times or for ending in the
    past): a controller that saw the refused ones answers every state exactly as one that never
    did.
    """
    seen, clean = (tracking.Tracker(JOINTS, law('pid'), limit=1.18) for _ in range(2))
    t_ns, got, want = 0, [], []
    for kind, what, x in sequence:
        if kind == 'state':
            t_ns = max(0, t_ns + what * MS)
            q = np.array([x, -x])
            got.append(commands([seen.state(t_ns, q, np.zeros(2))]))
            want.append(commands([clean.state(t_ns, q, np.zeros(2))]))
            continue
        msg = {'good': traj((0.5, [x, x])), 'stamped': traj((0.5, [x, 0.0]), stamp_ns=t_ns),
               'late': traj((0.5, [x, x]), stamp_ns=max(1, t_ns - 10**9)),
               'joints': traj((0.5, [x, x]), names=['joint1', 'elbow']),
               'nan': traj((0.5, [float('nan'), x])),
               'times': traj((0.5, [x, x]), (0.2, [0.0, 0.0]))}[what]
        try:
            seen.trajectory(msg)
        except ValueError:
            continue
        assert not (what == 'late' and seen.last_ns is not None and t_ns > 1.5e9)   # ends before
        clean.trajectory(msg)
    assert all(a[0] is b[0] is None or np.array_equal(a[0], b[0]) for a, b in zip(got, want))


def test_saturated_commands_are_counted():
    """A command counts as saturated when the limit clipped one of its joints."""
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=0.5)
    tracker.trajectory(traj((1.0, [0.5, -0.05])))
    steps = run(tracker, [k * 10 * MS for k in range(200)], q=lambda k: np.zeros(2))
    clipped = [np.any(np.abs(s.tau) > 0.5) for s in steps]
    assert 0 < sum(clipped) < len(steps)            # some are, some are not
    assert tracker.counts['saturated'] == sum(clipped)


def test_the_state_timeout_pauses_once_and_the_next_state_ends_it():
    """
    Time out when no state is answered for longer than the timeout of wall time.

    Nothing before the first state, nothing while within the timeout; past it, True once (the
    integrators as they were), then False until a state is heard again.
    """
    tracker = tracking.Tracker(JOINTS, law('pid'), limit=1.18)
    assert not tracker.timed_out(10**12, 0.2)            # no state yet
    run(tracker, [0, MS], q=lambda k: np.full(2, 0.1 * k))
    tracker.heard(5 * 10**9)
    integral = tracker.law.integral.value.copy()
    assert np.any(integral != 0)
    assert not tracker.timed_out(5 * 10**9 + 200 * MS, 0.2)     # at the timeout, not past it
    assert tracker.timed_out(5 * 10**9 + 201 * MS, 0.2)
    assert np.array_equal(tracker.law.integral.value, integral)
    assert not tracker.timed_out(9 * 10**9, 0.2)          # once per pause
    tracker.heard(9 * 10**9)
    assert not tracker.timed_out(9 * 10**9 + 100 * MS, 0.2)
    assert tracker.timed_out(9 * 10**9 + 300 * MS, 0.2)   # a new pause


@pytest.mark.parametrize('gap_ms', [1, 200, 201, 900])
def test_a_pause_resets_the_integrators_only_if_the_stamps_show_it(gap_ms):
    """
    Reset the integrators at a stamp more than max_pause after the last; go on below it.

    A lockstep stream's stamps go on by one step however long its states took in wall time:
    its integral is the one of a stream without the pause. A realtime stream's stamps show the
    pause, and nothing is integrated over it.
    """
    trackers = [tracking.Tracker(JOINTS, law('pid'), limit=1.18, max_pause=p)
                for p in (0.2, None)]
    for tracker in trackers:
        run(tracker, [k * MS for k in range(50)], q=lambda k: np.full(2, 0.01 * k))
        tracker.state((49 + gap_ms) * MS, np.full(2, 0.5), np.zeros(2))
    paused, going_on = (t.law.integral.value for t in trackers)
    if gap_ms <= 200:
        assert np.array_equal(paused, going_on)
    else:
        assert np.all(paused == 0) and np.all(going_on != 0)


def test_the_latest_of_several_switches_takes_over():
    """Two switches before a state: the latest law takes over; a restart lets it at once."""
    tracker = tracking.Tracker(JOINTS, law('pd'), limit=1.18)
    run(tracker, [0, MS])
    pid, pdg = law('pid'), law('pdg')
    tracker.switch(pid)
    tracker.switch(pdg)
    run(tracker, [2 * MS])
    assert tracker.law is pdg
    tracker.switch(pid)             # pending when the stream starts again
    tracker.restart()
    tracker.switch(law('pd'))       # no state since: it takes over now, the pending one dropped
    pd = tracker.law
    run(tracker, [0, MS])
    assert tracker.law is pd and isinstance(pd, independent_joint.PD)
