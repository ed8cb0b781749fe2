"""
How long the controller's joint_trajectory callback takes, against rclpy's own deserialization.

    python benchmarks/bench_trajectory.py [--repeats 5]

For sine trajectories of 1,000 to `signals.MAX_POINTS` points (positions, velocities and
accelerations on two joints, as the reference node publishes them) the serialized message is
given to `ControllerNode.on_trajectory` (the subscription is raw: it reads the bytes with
`cdr`, checks and takes the trajectory) and, for comparison, to rclpy's
`deserialize_message`, which is what a typed subscription does before any callback. Each is
timed `--repeats` times, the best counting. The callback holds the control loop for that long;
the plant's `command_timeout` (0.1 s) is the bound that matters.
"""

import argparse
import os
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'   # before rclpy: loopback only


def best(f, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=5)
    args = parser.parse_args()
    import rclpy
    from rclpy.serialization import deserialize_message, serialize_message
    from trajectory_msgs.msg import JointTrajectory
    from arm_control.reference import signals
    from arm_control.reference.sample import MAX_POINTS
    from arm_control.nodes import convert
    from arm_control.nodes.controller import ControllerNode
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get('ROS_DOMAIN_ID', 231)))
    node = ControllerNode('pd', context=ctx)
    print(f'{"points":>7} {"callback (ms)":>14} {"rclpy deserialize (ms)":>23} {"ratio":>6}')
    try:
        for m in (1000, 5000, 10000, MAX_POINTS):
            times, q, dq, ddq = signals.sine_points([1.0, 1.0], [1.0, 1.0],
                                                    duration=0.01 * (m - 1))
            data = serialize_message(convert.trajectory(['joint1', 'joint2'], times, q, dq, ddq))

            def take():
                node.tracker.pending = None         # a new trajectory each time, not a repeat
                node.on_trajectory(data)
            ours = best(take, args.repeats)
            assert node.tracker.pending[1][0].size == m
            theirs = best(lambda: deserialize_message(data, JointTrajectory), args.repeats)
            print(f'{m:7d} {ours * 1e3:14.2f} {theirs * 1e3:23.1f} {theirs / ours:6.0f}x')
    finally:
        node.destroy_node()
        rclpy.shutdown(context=ctx)


if __name__ == '__main__':
    main()
