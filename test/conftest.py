"""
Shared test set-up. DDS stays on loopback: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set here,
before any test imports rclpy, and every test that starts rclpy gets a domain of its own.
"""

import itertools
import os
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 200))

import pytest  # noqa: E402

_domains = itertools.count()


def new_domain_id():
    """A domain id for one test, distinct within this run and unlikely to clash across runs."""
    return 1 + (os.getpid() * 13 + next(_domains)) % 200


@pytest.fixture
def ros():
    """A fresh rclpy context and executor; nodes added to it are destroyed afterwards."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    class Ros:
        def __init__(self):
            self.domain_id = new_domain_id()
            self.context = rclpy.Context()
            rclpy.init(context=self.context, domain_id=self.domain_id)
            self.executor = SingleThreadedExecutor(context=self.context)
            self.nodes = []

        def add(self, node):
            self.nodes.append(node)
            self.executor.add_node(node)
            return node

        def node(self, name):
            return self.add(rclpy.create_node(name, context=self.context))

        def spin_until(self, done, timeout=10.0):
            """Spin until done() is true; fail the test after `timeout` seconds of wall time."""
            end = time.monotonic() + timeout
            while not done():
                if time.monotonic() > end:
                    raise TimeoutError(f'condition not met within {timeout} s')
                self.executor.spin_once(timeout_sec=0.01)

    r = Ros()
    yield r
    r.executor.shutdown()
    for n in r.nodes:
        n.destroy_node()
    rclpy.shutdown(context=r.context)


def subprocess_env(domain_id):
    """The environment for a node started as a process: loopback DDS in its own domain."""
    return {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'ROS_DOMAIN_ID': str(domain_id), 'PYTHONUNBUFFERED': '1'}


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """`colcon build` of this package in a fresh workspace; returns the install/arm_control path."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    ws = tmp_path_factory.mktemp('ws')
    src = ws / 'src' / 'arm_control'
    for item in ('package.xml', 'setup.py', 'setup.cfg', 'resource', 'arm_control', 'config',
                 'launch'):
        if (root / item).is_dir():
            shutil.copytree(root / item, src / item,
                            ignore=shutil.ignore_patterns('__pycache__'))
        elif (root / item).exists():
            src.mkdir(parents=True, exist_ok=True)
            shutil.copy(root / item, src / item)
    colcon = Path(sys.executable).with_name('colcon')
    done = subprocess.run([str(colcon), 'build', '--base-paths', 'src'], cwd=ws,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return ws / 'install' / 'arm_control'
