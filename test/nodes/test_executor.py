"""The executables' executor: one wait per message, on a wait set kept; every wake it owes."""

import threading
import time

import pytest
import rclpy
import rclpy.executors
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rclpy.task import Future
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from arm_control.nodes import executor as executor_module
from arm_control.nodes.executor import LoopExecutor


class _CountedWaitSets:
    """rclpy's C extension with its WaitSet counted: each one built, and each wait of one."""

    def __init__(self, real):
        self.real, self.built, self.waits, self.subscriptions = real, 0, 0, []

    def WaitSet(self, *args):       # noqa: N802 (rclpy's name)
        self.built += 1
        return _CountedWaits(self, self.real.WaitSet(*args))

    def __getattr__(self, name):
        return getattr(self.real, name)


class _CountedWaits:
    """One rcl wait set, its waits counted, the subscriptions of its last fill kept."""

    def __init__(self, counts, real):
        self.counts, self.real = counts, real

    def clear_entities(self):
        self.counts.subscriptions = []
        self.real.clear_entities()

    def add_subscription(self, handle):
        self.counts.subscriptions.append(handle)
        self.real.add_subscription(handle)

    def wait(self, timeout_nsec):
        self.counts.waits += 1
        return self.real.wait(timeout_nsec)

    def __getattr__(self, name):
        return getattr(self.real, name)


@pytest.fixture
def wait_sets(monkeypatch):
    """Count the wait sets that rclpy's executor and this one build, and their waits."""
    counted = _CountedWaitSets(rclpy.executors._rclpy)
    monkeypatch.setattr(rclpy.executors, '_rclpy', counted)
    monkeypatch.setattr(executor_module, '_rclpy', counted)
    return counted


def _talk(ros, executor, topic, got, node=None, group=None):
    """
    Subscribe on `node` (a new node of `executor` if None), into `got`; give a publisher.

    Returns the node, the subscription (of callback group `group`, None for the node's
    default) and a publisher on another node.
    """
    if node is None:
        node = rclpy.create_node(f'listener_{topic}', context=ros.context,
                                 start_parameter_services=False)
        executor.add_node(node)
    sub = node.create_subscription(Float64, topic, lambda msg: got.append((topic, msg.data)),
                                   QoSProfile(depth=10), callback_group=group)
    pub = ros.node(f'talker_{topic}').create_publisher(Float64, topic, QoSProfile(depth=10))
    ros.spin_until(lambda: pub.get_subscription_count() == 1)
    return node, sub, pub


def _spin_until(executor, done, timeout=30.0):
    end = time.monotonic() + timeout
    while not done():
        assert time.monotonic() < end, 'not done in time'
        executor.spin_once(timeout_sec=0.1)


@pytest.mark.parametrize('executor_type, idle_waits, idle_builds',
                         [(LoopExecutor, 1, 0), (SingleThreadedExecutor, 2, 2)])
def test_after_a_message_one_wait_waits_for_the_next_on_the_wait_set_built_once(
        ros, wait_sets, executor_type, idle_waits, idle_builds):
    """
    After a message's callback, the next wait is the one that waits for the next message.

    rclpy's own executor wakes itself after the callback (its guard condition), so its first
    wait returns at once, and it builds its wait set for each wait: shown beside, as what this
    executor leaves out. Counted in a spin with nothing to do after each message, which the
    callback's self-wake is the only thing that can end early.
    """
    executor = executor_type(context=ros.context)
    got = []
    node, _, pub = _talk(ros, executor, 'x', got)
    idle = []
    try:
        for k in range(10):
            pub.publish(Float64(data=float(k)))
            while len(got) <= k:
                executor.spin_once(timeout_sec=5.0)
            built, waits = wait_sets.built, wait_sets.waits
            executor.spin_once(timeout_sec=0.1)         # nothing comes: it waits out 0.1 s
            idle.append((wait_sets.waits - waits, wait_sets.built - built))
        assert got == [('x', float(k)) for k in range(10)]
        assert idle == [(idle_waits, idle_builds)] * 10
    finally:
        executor.shutdown()
        node.destroy_node()


def test_the_wait_set_follows_entities_and_nodes_made_destroyed_added_and_removed(
        ros, wait_sets):
    """
    A subscription made or destroyed, a node added or removed: the next wait waits on it or not.

    Each change wakes the executor (rclpy's nodes call `wake`), which builds its wait set
    again; a destroyed subscription is not waited on, so an idle wait waits, not spins.
    """
    executor = LoopExecutor(context=ros.context)
    got = []
    node, sub_x, pub_x = _talk(ros, executor, 'x', got)
    try:
        pub_x.publish(Float64(data=1.0))
        _spin_until(executor, lambda: got == [('x', 1.0)])
        built = wait_sets.built

        _, _, pub_y = _talk(ros, executor, 'y', got, node)         # made on the same node
        pub_y.publish(Float64(data=2.0))
        _spin_until(executor, lambda: len(got) == 2)
        assert got[1] == ('y', 2.0) and wait_sets.built > built

        node.destroy_subscription(sub_x)
        pub_x.publish(Float64(data=3.0))
        waits = wait_sets.waits
        start = time.monotonic()
        while time.monotonic() - start < 0.5:
            executor.spin_once(timeout_sec=0.1)
        assert len(got) == 2 and wait_sets.waits - waits < 20      # waited, not spun

        other, _, pub_z = _talk(ros, executor, 'z', got)           # a node added
        pub_z.publish(Float64(data=4.0))
        _spin_until(executor, lambda: len(got) == 3)
        assert got[2] == ('z', 4.0)
        executor.remove_node(other)
        pub_z.publish(Float64(data=5.0))
        for _ in range(5):
            executor.spin_once(timeout_sec=0.1)
        assert len(got) == 3
        other.destroy_node()
    finally:
        executor.shutdown()
        node.destroy_node()


def test_while_a_callback_awaits_its_group_waits_and_the_rest_run(ros, wait_sets):
    """
    A coroutine callback holds its callback group until it returns, as under rclpy's executor.

    While the service's callback awaits, a message for a subscription of its group (the node's
    default, mutually exclusive) waits, and is not waited on: the wait blocks, it does not
    return at once for a message it may not take. One for a subscription of another group is
    taken. The held message comes once the callback has returned.
    """
    executor = LoopExecutor(context=ros.context)
    got, release = [], Future()
    node = rclpy.create_node('served', context=ros.context, start_parameter_services=False)
    executor.add_node(node)

    async def serve(request, response):
        got.append('called')
        await release
        got.append('answered')
        return response
    node.create_service(Trigger, 'hold', serve)
    _, same, pub_same = _talk(ros, executor, 'same', got, node)
    _, other, pub_other = _talk(ros, executor, 'other', got, node,
                                MutuallyExclusiveCallbackGroup())
    client = ros.node('caller').create_client(Trigger, 'hold')
    try:
        ros.spin_until(client.service_is_ready)
        answer = client.call_async(Trigger.Request())
        _spin_until(executor, lambda: got == ['called'])
        pub_same.publish(Float64(data=1.0))
        pub_other.publish(Float64(data=2.0))
        _spin_until(executor, lambda: len(got) == 2)
        for _ in range(5):
            executor.spin_once(timeout_sec=0.05)
        assert got == ['called', ('other', 2.0)]
        assert other.handle in wait_sets.subscriptions
        assert same.handle not in wait_sets.subscriptions
        release.set_result(None)
        _spin_until(executor, lambda: len(got) == 4)
        assert got[2:] == ['answered', ('same', 1.0)]
        ros.spin_until(answer.done)
    finally:
        executor.shutdown()
        node.destroy_node()


@pytest.mark.parametrize('executor_type', [LoopExecutor, SingleThreadedExecutor])
def test_what_one_wait_finds_is_handed_out_in_rclpy_s_order(ros, executor_type):
    """A node's timers first, then its subscriptions in the order made, whatever came first."""
    executor = executor_type(context=ros.context)
    got = []
    node, _, pub_a = _talk(ros, executor, 'a', got)
    _, _, pub_b = _talk(ros, executor, 'b', got, node)

    def once():
        got.append('timer')
        timer.cancel()
    timer = node.create_timer(0.001, once)
    try:
        pub_b.publish(Float64(data=1.0))
        pub_a.publish(Float64(data=2.0))
        assert all(p.wait_for_all_acked(Duration(seconds=10)) for p in (pub_b, pub_a))
        time.sleep(0.01)                                    # the timer is due
        _spin_until(executor, lambda: len(got) == 3)
        assert got == ['timer', ('a', 2.0), ('b', 1.0)]
    finally:
        executor.shutdown()
        node.destroy_node()


def test_a_task_made_by_another_thread_wakes_the_wait(ros):
    """The controller's parameter worker ends a service's await so: the wait must end."""
    executor = LoopExecutor(context=ros.context)
    executor.add_node(rclpy.create_node('idle', context=ros.context,
                                        start_parameter_services=False))
    ran = []
    timer = threading.Timer(0.2, lambda: executor.create_task(lambda: ran.append(True)))
    timer.start()
    start = time.monotonic()
    try:
        while not ran and time.monotonic() - start < 30:
            executor.spin_once(timeout_sec=30)
        assert ran and time.monotonic() - start < 15    # woken, not the wait's timeout
    finally:
        timer.cancel()
        executor.shutdown()
        for node in executor.get_nodes():
            node.destroy_node()


def test_a_task_made_in_a_callback_runs_without_another_event(ros):
    """A task that makes a task (an action goal's handling does) is not left for a later wake."""
    executor = LoopExecutor(context=ros.context)
    node = rclpy.create_node('idle', context=ros.context, start_parameter_services=False)
    executor.add_node(node)
    order = []

    def first():
        order.append('first')
        executor.create_task(lambda: order.append('second'))
    executor.create_task(first)
    start = time.monotonic()
    try:
        while len(order) < 2 and time.monotonic() - start < 30:
            executor.spin_once(timeout_sec=30)
        assert order == ['first', 'second'] and time.monotonic() - start < 15
    finally:
        executor.shutdown()
        node.destroy_node()
