"""
Set up the tests: DDS stays on loopback, and each test that starts rclpy has a domain of its own.

ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set here, before any test imports rclpy.
"""

import fcntl
import os
import signal
import tempfile
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 200))

import pytest  # noqa: E402
from hypothesis import Phase, settings  # noqa: E402

# Hypothesis draws the same examples at every run: a test's result is the code's, never a run's
# luck (as a lockstep run's is never the machine's); a failure is reported as drawn, unshrunk,
# as shrinking a slow example can outlast any timeout. HYPOTHESIS_PROFILE=explore draws new
# ones and shrinks what fails.
settings.register_profile('repeatable', derandomize=True,
                          phases=(Phase.explicit, Phase.generate, Phase.target))
settings.register_profile('explore', derandomize=False)
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'repeatable'))


def pytest_collection_modifyitems(items):
    """Run the tests marked slow first: spread over the processes, none is left to run alone."""
    items.sort(key=lambda item: item.get_closest_marker('slow') is None)


_DOMAIN_LOCKS = os.path.join(tempfile.gettempdir(), 'arm_control_ros_domains')
_held = {}


def new_domain_id():
    """
    Take a domain id for one test that no other test on this machine holds.

    Each id is a lock file held until `release_domain_id` (or the end of the process), so test
    runs of several checkouts at once never share a domain.
    """
    os.makedirs(_DOMAIN_LOCKS, exist_ok=True)
    for k in range(200):
        domain = 1 + (os.getpid() * 13 + k) % 200
        if domain in _held:
            continue
        f = open(os.path.join(_DOMAIN_LOCKS, str(domain)), 'w')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            continue
        _held[domain] = f
        return domain
    raise RuntimeError(f'every ROS domain of {_DOMAIN_LOCKS} is held by another test')


def release_domain_id(domain):
    _held.pop(domain).close()


# SIGINT as Python's default, whatever pytest was started with: a background job of a script
# starts with SIGINT ignored, which every process a test starts would inherit (and keep, as the
# nodes do: `nodes.stop`), so that the tests of Ctrl-C could not pass there.
_HANDLERS = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: signal.SIG_DFL}


@pytest.fixture(autouse=True)
def _signal_handlers():
    """
    Run each test with Python's default SIGINT and SIGTERM handlers, and restore them after it.

    A node's spin run in-process (`nodes.spin.main`) ends by ignoring both signals, as a node
    shutting down must; left so, every later test of the same process would ignore Ctrl-C, and
    so would each process it starts (an ignored signal stays ignored across exec).
    """
    for sig, handler in _HANDLERS.items():
        signal.signal(sig, handler)
    yield
    for sig, handler in _HANDLERS.items():
        signal.signal(sig, handler)


class Ros:
    """
    A fresh rclpy context and executor; nodes added to it are destroyed by `close`.

    The executor is the executables' (`LoopExecutor`), or with `events` rclpy's
    EventsExecutor (the demo's), which runs a lockstep loop 3 to 5 times faster: `start_loop`
    then makes the controller as the demo does (`ControllerNode`'s events_executor).
    """

    def __init__(self, events=False):
        import rclpy
        from rclpy.experimental import EventsExecutor
        from arm_control.nodes.executor import LoopExecutor
        self.events, self.domain_id = events, new_domain_id()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.executor = (EventsExecutor if events else LoopExecutor)(
            context=self.context)
        self.nodes = []

    def add(self, node):
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def node(self, name):
        """
        Add a helper node, a probe or a client, without parameter services.

        Its six services would be in every wait of the executor, built in Python each time.
        """
        import rclpy
        return self.add(rclpy.create_node(name, context=self.context,
                                          start_parameter_services=False))

    def spin_for(self, seconds):
        """Spin for `seconds` of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, done, timeout=30.0):
        """
        Spin until done() is true; fail the test after `timeout` seconds of wall time.

        A guard against a hang, not a bound on speed: a loaded machine takes longer (the tests
        that wait for lockstep steps give it 240 s, within pytest-timeout's 300 s a test).
        """
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                raise TimeoutError(f'condition not met within {timeout} s')
            self.executor.spin_once(timeout_sec=0.01)

    def close(self):
        """Shut the executor down, destroy the nodes and the context, free the domain."""
        import rclpy
        self.executor.shutdown()
        for n in self.nodes:
            n.destroy_node()
        rclpy.shutdown(context=self.context)
        release_domain_id(self.domain_id)


@pytest.fixture
def ros(request):
    """
    Give a fresh rclpy context and executor; nodes added to it are destroyed afterwards.

    A test marked `events` gets the EventsExecutor: a test of a loop's numbers, not of what
    only the executables' executor gives (the controller's parameter worker, the
    states' age).
    """
    r = Ros(events=request.node.get_closest_marker('events') is not None)
    yield r
    r.close()


CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config',
                      'arm.yaml')


_STARTED = []     # the processes `start` made, killed after their test if still running


@pytest.fixture(autouse=True)
def _started_processes_end_with_their_test():
    """Kill what `start` started and a test left running: it would talk into later tests."""
    yield
    while _STARTED:
        p = _STARTED.pop()
        if p.poll() is None:
            p.kill()
            p.communicate()


def start(colcon_install, name, domain_id, *ros_args):
    """Start an installed executable with config/arm.yaml and more ROS arguments."""
    import subprocess
    exe = colcon_install / 'lib' / 'arm_control' / name
    p = subprocess.Popen([str(exe), '--ros-args', '--params-file', str(CONFIG), *ros_args],
                         env=subprocess_env(domain_id), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    _STARTED.append(p)
    return p


def subprocess_env(domain_id):
    """
    Build the environment for a node started as a process: loopback DDS in its own domain.

    With Python's faulthandler on: a process that hangs and is ended by SIGABRT
    (`support.outputs`) prints where each of its threads was.
    """
    return {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'ROS_DOMAIN_ID': str(domain_id), 'PYTHONUNBUFFERED': '1', 'PYTHONFAULTHANDLER': '1'}


def overrides(values):
    from rclpy.parameter import Parameter
    return [Parameter(k, value=v) for k, v in values.items()]


def start_loop(ros, law_type, reference_p, plant_p=None, listeners=2, ready=lambda: True,
               controller_p=None):
    """
    Start reference, controller, a probe on joint_states, then the plant.

    The plant starts stepping once it is spun: that is done when `listeners` (controller, probe,
    any other) subscribe to joint_states and `ready()` holds.
    """
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState
    from arm_control.nodes.controller import ControllerNode
    from arm_control.nodes.plant import PlantNode
    from arm_control.nodes.reference import ReferenceNode
    ref = ros.add(ReferenceNode(context=ros.context, parameter_overrides=overrides(reference_p)))
    ctl = ros.add(ControllerNode(law_type, events_executor=ros.events, context=ros.context,
                                 parameter_overrides=overrides(controller_p or {})))
    ros.spin_until(lambda: ctl.tracker.pending is not None)
    states = []
    ros.node('probe').create_subscription(JointState, 'joint_states', states.append,
                                          QoSProfile(depth=10000))
    plant = PlantNode(context=ros.context, parameter_overrides=overrides(plant_p or {}))
    ros.nodes.append(plant)
    ros.spin_until(lambda: plant.state_pub.get_subscription_count() >= listeners and ready())
    ros.executor.add_node(plant)
    return ref, ctl, plant, states


def copy_package(dest):
    """Copy what a build of this package reads (no build or test output) to `dest`."""
    import shutil
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    dest.mkdir(parents=True, exist_ok=True)
    for item in PACKAGE_FILES:
        if (root / item).is_dir():
            shutil.copytree(root / item, dest / item,
                            ignore=shutil.ignore_patterns('__pycache__'))
        elif (root / item).exists():
            shutil.copy(root / item, dest / item)


PACKAGE_FILES = ('package.xml', 'setup.py', 'setup.cfg', 'resource', 'arm_control', 'config',
                 'launch')


def package_digest():
    """Digest what a build of this package reads: the same files give the same build."""
    import hashlib
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for item in PACKAGE_FILES:
        paths = sorted(p for p in (root / item).rglob('*') if p.is_file()) \
            if (root / item).is_dir() else [root / item]
        for path in paths:
            if '__pycache__' not in path.parts and path.exists():
                digest.update(str(path.relative_to(root)).encode() + b'\0' + path.read_bytes())
    return digest.hexdigest()[:16]


@pytest.fixture(scope='session')
def colcon_install():
    """
    `colcon build` of this package in a fresh workspace; returns install/arm_control.

    One build for each content of the package's files, made by the first test process that
    asks and shared by the others of the run (the xdist workers, then the realtime session)
    under a lock: each had built its own, about 10 s apiece. The tests only read it.
    """
    import shutil
    import subprocess
    import sys
    from pathlib import Path
    root = Path(tempfile.gettempdir()) / 'arm_control_colcon'
    root.mkdir(exist_ok=True)
    key = package_digest()
    ws = root / key
    with open(root / f'{key}.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (ws / 'built').exists():
            shutil.rmtree(ws, ignore_errors=True)       # a build that did not finish
            copy_package(ws / 'src' / 'arm_control')
            colcon = Path(sys.executable).with_name('colcon')
            done = subprocess.run([str(colcon), 'build', '--base-paths', 'src'], cwd=ws,
                                  capture_output=True, text=True, timeout=300)
            assert done.returncode == 0, done.stdout + done.stderr
            (ws / 'built').touch()
    return ws / 'install' / 'arm_control'


def write_bag(path, messages):
    """
    Write a closed MCAP bag at `path`, as the recorder writes them.

    `messages` are (topic, ROS type, log time in ns, rosbags message), in that order.
    """
    from arm_control.bags import bag_writer
    from arm_control.messages.typestore import TYPESTORE
    writer = bag_writer.BagWriter(path)
    for topic, msgtype, t_ns, msg in messages:
        if topic not in writer.connections:
            writer.add_topic(topic, msgtype)
        writer.write(topic, t_ns, TYPESTORE.serialize_cdr(msg, msgtype))
    writer.close()


def bag_header(t_ns):
    from arm_control.messages.typestore import TYPESTORE
    return TYPESTORE.types['std_msgs/msg/Header'](stamp=TYPESTORE.types[
        'builtin_interfaces/msg/Time'](sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id='')


def bag_joint_state(t_ns, names, q, dq, effort):
    """Build a sensor_msgs/JointState for `write_bag`."""
    import numpy as np
    from arm_control.messages.typestore import TYPESTORE
    return TYPESTORE.types['sensor_msgs/msg/JointState'](
        header=bag_header(t_ns), name=list(names), position=np.asarray(q, float),
        velocity=np.asarray(dq, float), effort=np.asarray(effort, float))


def bag_trajectory(t_ns, names, times, positions, velocities=None, accelerations=None):
    """Build a trajectory_msgs/JointTrajectory for `write_bag`: point k at times[k] (s)."""
    import numpy as np
    from arm_control.messages.typestore import TYPESTORE
    types, none = TYPESTORE.types, np.zeros(0)
    points = [types['trajectory_msgs/msg/JointTrajectoryPoint'](
        positions=np.asarray(positions[k], float),
        velocities=none if velocities is None else np.asarray(velocities[k], float),
        accelerations=none if accelerations is None else np.asarray(accelerations[k], float),
        effort=none, time_from_start=types['builtin_interfaces/msg/Duration'](
            sec=int(round(t * 1e9)) // 10**9, nanosec=int(round(t * 1e9)) % 10**9))
        for k, t in enumerate(times)]
    return types['trajectory_msgs/msg/JointTrajectory'](header=bag_header(t_ns),
                                                        joint_names=list(names), points=points)
