"""
The demo: the scenarios (the source's section 7, the 6-DOF arm's) over ROS in one process.

Each scenario is recorded to a bag.

Reference, controller, recorder and plant nodes share one executor; the plant starts once the
controller has its trajectory and the recorder listens, so every step is recorded. Lockstep by
default (deterministic, faster than real time); `realtime` runs on the wall clock.
"""

import os
import sys
import time

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from .controller import ControllerNode
from .plant import PlantNode
from .recorder import RecorderNode
from .reference import ReferenceNode


def _overrides(values):
    return [Parameter(k, value=v) for k, v in values.items()]


def run_scenario(scenario, plant_p, ctrl_p, ref_p, out_dir, realtime=False, timeout=120.0):
    """
    Run one scenario over ROS, recording it to out_dir/<name>.

    Lockstep unless `realtime`; the domain is ARM_CONTROL_DEMO_DOMAIN, or one from the process
    id, and discovery stays on localhost.

    Parameters
    ----------
    scenario : scenarios.Scenario
        The scenario: its name and duration (s).
    plant_p, ctrl_p, ref_p : schema.Params
        The plant's, the controller's and the reference's parameters.
    out_dir : str or pathlib.Path
        Where the bag goes.
    realtime : bool, optional
        Run the plant on the wall clock instead of in lockstep.
    timeout : float, optional
        The longest wait for the nodes to connect, and between two steps of the run (s, wall
        time): a loaded machine takes longer over the run, and only a loop that stops fails.

    Returns
    -------
    pathlib.Path
        The bag's path.

    Raises
    ------
    TimeoutError
        When the nodes do not connect, or the run takes no step, within `timeout`.

    """
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'   # in-process: no traffic out
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get('ARM_CONTROL_DEMO_DOMAIN',
                                                         100 + os.getpid() % 100)))
    executor = EventsExecutor(context=ctx)   # C++ executor: several times the steps per second
    nodes = []

    def add(node, spin=True):
        nodes.append(node)
        if spin:
            executor.add_node(node)
        return node

    def spin_until(done, what):
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                raise TimeoutError(f'{scenario.name}: {what} within {timeout} s')
            executor.spin_once(timeout_sec=0.01)

    try:
        add(ReferenceNode(context=ctx, parameter_overrides=_overrides(ref_p.to_dict())))
        ctl = add(ControllerNode(ctrl_p.type, events_executor=True, context=ctx,
                                 parameter_overrides=_overrides(
                                     {k: v for k, v in ctrl_p.to_dict().items()
                                      if k != 'joints'})))
        rec = add(RecorderNode(message_info=False, context=ctx, parameter_overrides=_overrides(
            {'output_dir': str(out_dir), 'bag_name': scenario.name})))
        plant = add(PlantNode(context=ctx, parameter_overrides=_overrides(
            {**{k: v for k, v in plant_p.to_dict().items() if k != 'joints'},
             'mode': 'realtime' if realtime else 'lockstep'})), spin=False)
        spin_until(lambda: ctl.tracker.pending is not None and len(rec.bag.connections) == 5 and
                   plant.state_pub.get_subscription_count() >= 2, 'nodes not connected')
        executor.add_node(plant)
        steps, shown = int(round(scenario.duration * plant_p.rate_hz)), -1
        start = stepped = time.monotonic()
        k = plant.stepper.k
        while plant.stepper.k < steps:
            executor.spin_once(timeout_sec=0.01)
            now = time.monotonic()
            if plant.stepper.k != k:
                k, stepped = plant.stepper.k, now
            elif now - stepped > timeout:
                raise TimeoutError(f'{scenario.name}: no step for {timeout} s, at step {k}')
            done = 10 * k // steps
            if done != shown:
                shown = done
                print(f'\r  {scenario.name}: {10 * done:3d} % of {scenario.duration:g} s '
                      f'({now - start:.1f} s wall)', end='', file=sys.stderr)
        print(file=sys.stderr)
        return rec.bag.path
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.shutdown(context=ctx)
