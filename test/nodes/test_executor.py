"""The executables' executor: one wait set per message, and every wake-up it still owes."""

import threading
import time

import pytest
import rclpy
import rclpy.executors
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64

from arm_control.nodes.executor import LoopExecutor


class _CountedWaitSets:
    """rclpy's C extension with WaitSet counted: one per build of an executor's wait set."""

    def __init__(self, real):
        self.real, self.built = real, 0

    def WaitSet(self, *args):       # noqa: N802 (rclpy's name)
        self.built += 1
        return self.real.WaitSet(*args)

    def __getattr__(self, name):
        return getattr(self.real, name)


@pytest.fixture
def wait_sets(monkeypatch):
    counted = _CountedWaitSets(rclpy.executors._rclpy)
    monkeypatch.setattr(rclpy.executors, '_rclpy', counted)
    return counted


@pytest.mark.parametrize('executor_type, idle_builds',
                         [(LoopExecutor, 1), (SingleThreadedExecutor, 2)])
def test_after_a_message_one_wait_set_waits_where_rclpy_builds_two(ros, wait_sets, executor_type,
                                                                   idle_builds):
    """
    After a message's callback, the next wait set built is the one that waits for the next.

    rclpy's own executor wakes itself after the callback (its guard condition), so its first
    wait returns at once and the wait set is built again: shown beside, as what this executor
    leaves out. Counted in a spin with nothing to do after each message, which the callback's
    self-wake is the only thing that can end early.
    """
    executor = executor_type(context=ros.context)
    node = rclpy.create_node('waited', context=ros.context, start_parameter_services=False)
    talker = ros.node('talker')
    got = []
    node.create_subscription(Float64, 'x', lambda msg: got.append(msg.data), QoSProfile(depth=10))
    pub = talker.create_publisher(Float64, 'x', QoSProfile(depth=10))
    executor.add_node(node)
    idle = []
    try:
        ros.spin_until(lambda: pub.get_subscription_count() == 1)
        for k in range(10):
            pub.publish(Float64(data=float(k)))
            while len(got) <= k:
                executor.spin_once(timeout_sec=5.0)
            built = wait_sets.built
            executor.spin_once(timeout_sec=0.1)         # nothing comes: it waits out 0.1 s
            idle.append(wait_sets.built - built)
        assert got == [float(k) for k in range(10)]
        assert idle == [idle_builds] * 10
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
