"""
Controller node: any law of `control_laws`, chosen by the parameter `type`, swappable at runtime.

Subscribes `joint_states` and `joint_trajectory` (joint_trajectory_controller semantics), publishes
`effort_controller/commands` and, for plotting and analysis, `~/reference` (the reference sampled
at each state) and `~/error` (e, e' and the torque before saturation).
"""

import sys
import time

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from . import convert, ros_params, run
from .. import config, reference


RESTART_AFTER = 10   # consecutive states older than the last one: the plant was restarted


class ControllerNode(Node):

    def __init__(self, law_type=None, **kwargs):
        super().__init__('controller', **kwargs)
        self.p = ros_params.declare(self, config.CONTROLLER, self.configure,
                                    start={'type': law_type} if law_type else None)
        self.joints = self.p['joints']
        self.configure(self.p)
        self.command_pub = convert.publisher(self, Float64MultiArray, 'effort_controller/commands')
        self.reference_pub = convert.publisher(self, JointTrajectory, '~/reference')
        self.error_pub = convert.publisher(self, JointState, '~/error')
        self.command_msg = self.error_msg = None    # messages filled in again at each state
        self.create_subscription(JointState, 'joint_states', self.on_state, QoSProfile(depth=10))
        self.create_subscription(
            JointTrajectory, 'joint_trajectory', self.on_trajectory,
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.create_timer(0.05, self.watch_states, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.trajectory, self.order = None, (None, None)
        self.restart()
        self.get_logger().info(f'{self.p["type"]} on joints {self.joints}, '
                               f'{self.p["command_interface"]} commands within '
                               f'+-{self.limit}')

    def configure(self, p):
        """Build the law of `type`; the new one takes over at the next state, integrators reset."""
        changed = getattr(self, 'p', p)['type'] != p['type']
        self.p, self.law = p, config.build_law(p, config.build_model(p))
        self.limit = config.command_limit(p)
        if changed:
            self.get_logger().info(f'switched to {p["type"]}')

    def restart(self):
        """Take the next state as the start of a new stream: new time origin, law reset."""
        self.epoch_ns = self.last_ns = self.reference = None
        self.pending, self.behind, self.waiting = self.trajectory, 0, False
        self.law.reset()

    def on_trajectory(self, msg):
        try:
            arrays = convert.trajectory_arrays(msg, self.joints)
            reference.Trajectory(*arrays)       # checks times and values before accepting
        except ValueError as err:
            self.get_logger().error(f'trajectory refused, keeping the current one: {err}',
                                    throttle_duration_sec=1.0)
            return
        self.pending = self.trajectory = (convert.ns(msg.header.stamp), arrays)

    def joint_arrays(self, msg):
        """q and q' in the order of `joints`, whatever order the message lists them in."""
        names, index = self.order
        if names != msg.name:
            if not set(self.joints) <= set(msg.name) or len(set(msg.name)) != len(msg.name):
                raise ValueError(f'names {list(msg.name)} do not list each of {self.joints} once')
            index = [msg.name.index(j) for j in self.joints]
            if index == list(range(len(msg.name))):
                index = None                # the message lists exactly `joints`, in order
            self.order = (list(msg.name), index)
        if len(msg.position) != len(msg.name) or len(msg.velocity) != len(msg.name):
            raise ValueError(f'{len(msg.name)} names, {len(msg.position)} positions, '
                             f'{len(msg.velocity)} velocities')
        q, dq = np.array(msg.position), np.array(msg.velocity)
        if index is not None:
            q, dq = q[index], dq[index]
        if not (convert.finite(q) and convert.finite(dq)):
            raise ValueError(f'non-finite position or velocity {q.tolist()}, {dq.tolist()}')
        return q, dq

    def start_pending(self, t, q, dq):
        """Take the latest trajectory: a zero stamp starts now, from the measured state."""
        stamp_ns, (times, positions, velocities, accelerations) = self.pending
        self.pending = None
        t0 = t if stamp_ns == 0 else (stamp_ns - self.epoch_ns) * 1e-9
        if t0 + times[-1] < t:
            self.get_logger().error('trajectory refused: it ends in the past')
            return
        start = reference.Sample(q, dq, np.zeros_like(q))
        self.reference = reference.Trajectory(times, positions, velocities, accelerations,
                                              t0=t0, start=start)

    def fresh(self, t_ns):
        """
        Whether a state's stamp moves time on. A stamp at or before the stream's first one, or a
        stream that stays behind, is a restarted plant: the controller starts over.
        """
        if self.last_ns is None or t_ns > self.last_ns:
            self.behind = 0
            return True
        self.behind += 1
        if self.behind < RESTART_AFTER and not t_ns <= self.epoch_ns < self.last_ns:
            self.get_logger().warning('state skipped: stamp not after the last one',
                                      throttle_duration_sec=1.0)
            return False
        self.get_logger().warning('joint_states went back in time: plant restarted, starting over')
        self.restart()
        return True

    def on_state(self, msg):
        try:
            q, dq = self.joint_arrays(msg)
        except ValueError as err:
            self.get_logger().warning(f'joint_states skipped: {err}', throttle_duration_sec=1.0)
            return
        t_ns = convert.ns(msg.header.stamp)
        if not self.fresh(t_ns):
            return
        self.last_ns, self.last_state_wall, self.waiting = t_ns, time.monotonic_ns(), False
        if self.epoch_ns is None:
            self.epoch_ns, self.reference = t_ns, reference.Step(q)   # hold the first position
        t = (t_ns - self.epoch_ns) * 1e-9
        if self.pending is not None:
            self.start_pending(t, q, dq)
        ref = self.reference.sample(t)
        try:
            tau = self.law.update(t, q, dq, ref)
        except (ValueError, ArithmeticError) as err:
            tau = np.full_like(q, np.nan)
            self.get_logger().error(f'{self.p["type"]} failed: {err}', throttle_duration_sec=1.0)
        if not convert.finite(tau):
            self.get_logger().error(f'{self.p["type"]} computed {tau.tolist()}: zero torque',
                                    throttle_duration_sec=1.0)
            tau = np.zeros_like(q)
        self.command_msg = convert.command(np.minimum(np.maximum(tau, -self.limit), self.limit),
                                           t_ns, self.command_msg)    # np.clip, but cheaper
        self.command_pub.publish(self.command_msg)
        if self.reference_pub.get_subscription_count():     # built only for a listener
            self.reference_pub.publish(convert.trajectory(self.joints, [0.0], [ref.q], [ref.dq],
                                                          [ref.ddq], t_ns))
        if self.error_pub.get_subscription_count():
            self.error_msg = convert.joint_state(self.joints, t_ns, ref.q - q, ref.dq - dq, tau,
                                                 self.error_msg)
            self.error_pub.publish(self.error_msg)

    def watch_states(self):
        """No state for state_timeout: zero torque once, integrators reset, wait."""
        if self.last_ns is None or self.waiting:
            return
        if (time.monotonic_ns() - self.last_state_wall) * 1e-9 > self.p['state_timeout']:
            self.waiting = True
            self.law.reset()
            self.command_pub.publish(convert.command(np.zeros(len(self.joints)), self.last_ns))
            self.get_logger().warning(f'no joint_states for {self.p["state_timeout"]} s: '
                                      f'zero torque, waiting')


def main(args=None, law_type=None):
    sys.exit(run.main(lambda: ControllerNode(law_type), args))


def pd_main(args=None):
    main(args, 'pd')


def pid_main(args=None):
    main(args, 'pid')


def pdg_main(args=None):
    main(args, 'pdg')


def ctc_main(args=None):
    main(args, 'ctc')
