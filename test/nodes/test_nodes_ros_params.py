"""
Test the nodes' parameters through the parameter services, as `ros2 param` uses them.

And from the command line.
"""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from arm_control.params.schema import ConfigError
from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.plant import PlantNode
from arm_control.nodes.recorder import RecorderNode
from arm_control.nodes.reference import ReferenceNode
from arm_control.params.declarations import TYPES
from conftest import CONFIG, new_domain_id, release_domain_id, subprocess_env
from support import record_builds


def call(ros, future):
    ros.spin_until(future.done)
    return future.result()


def dump(ros, client, node_name):
    """Give the node's parameters as `ros2 param dump` writes them: nested maps by the dots."""
    names = sorted(call(ros, client.list_parameters()).result.names)
    values = call(ros, client.get_parameters(names)).values
    tree = {}
    for name, value in zip(names, values):
        *groups, leaf = name.split('.')
        branch = tree
        for group in groups:
            branch = branch.setdefault(group, {})
        value = parameter_value_to_python(value)
        branch[leaf] = list(value) if not isinstance(value, (bool, int, float, str)) else value
    return {f'/{node_name}': {'ros__parameters': tree}}


NODES = {
    'plant': lambda ctx, tmp: PlantNode(context=ctx),
    'controller': lambda ctx, tmp: ControllerNode(context=ctx),
    'reference': lambda ctx, tmp: ReferenceNode(context=ctx),
    'recorder': lambda ctx, tmp: RecorderNode(context=ctx, parameter_overrides=[
        Parameter('output_dir', value=str(tmp))]),
}


@pytest.mark.parametrize('name', list(NODES))
def test_a_dump_loads_back_and_use_sim_time_can_be_set(ros, tmp_path, name):
    """
    A node's own dump loads back as `ros2 param load` does, but for its read-only parameters.

    `ros2 param load` calls set_parameters from the YAML file; use_sim_time is set both ways,
    over and over.
    """
    node = ros.add(NODES[name](ros.context, tmp_path))
    client = AsyncParameterClient(ros.node('param_client'), f'/{name}')
    assert client.wait_for_services(timeout_sec=5.0)
    path = tmp_path / 'dump.yaml'
    path.write_text(yaml.dump(dump(ros, client, name), default_flow_style=False))
    names = sorted(call(ros, client.list_parameters()).result.names)
    descriptors = call(ros, client.describe_parameters(names)).descriptors
    read_only = {n for n, d in zip(names, descriptors) if d.read_only}
    assert 'use_sim_time' in names and 'use_sim_time' not in read_only

    results = call(ros, client.load_parameter_file(str(path), use_wildcard=True)).results
    assert len(results) == len(names)
    refused = {n: r.reason for n, r in zip(names, results) if not r.successful}
    assert set(refused) == read_only, refused

    # Toggled 100 times: each creates or destroys the /clock subscription, which, done in the
    # parameter worker, was found destroyed by the executor within a few dozen toggles.
    for value in (True, False) * 50:
        result, = call(ros, client.set_parameters([Parameter('use_sim_time', value=value)])
                       ).results
        assert result.successful, result.reason
        assert node.get_clock().ros_time_is_active is value
    result, = call(ros, client.set_parameters([Parameter('use_sim_time', value='yes')])).results
    assert not result.successful      # rclpy's own check of its type, as in any node


def test_realtime_plant_refuses_substeps_it_cannot_keep_up_with(ros):
    """At 500 Hz realtime, substeps 1000 is refused at runtime and at start; 2 is taken."""
    realtime = [Parameter('mode', value='realtime'), Parameter('rate_hz', value=500.0)]
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=realtime))
    client = AsyncParameterClient(ros.node('param_client'), '/plant')
    assert client.wait_for_services(timeout_sec=5.0)
    result, = call(ros, client.set_parameters([Parameter('substeps', value=1000)])).results
    assert not result.successful and result.reason.startswith('substeps'), result.reason
    assert plant.plant.substeps == 1
    result, = call(ros, client.set_parameters([Parameter('substeps', value=2)])).results
    assert result.successful and plant.plant.substeps == 2
    with pytest.raises(ConfigError, match='substeps'):
        PlantNode(context=ros.context, parameter_overrides=realtime + [
            Parameter('substeps', value=1000)])


def test_a_start_and_a_change_validate_once_and_the_node_runs_what_was_checked(
        ros, monkeypatch):
    """
    A controller's start, and a change of its gains, validate once and build one model.

    Each builds one law of each type, all checked, and the tracker takes the one of `type`. A
    realtime plant's start builds one plant: the one whose step is checked and timed, and
    stepped.
    """
    made = record_builds(monkeypatch)
    robot = [Parameter('robot', value='ur5_like')]
    ctl = ros.add(ControllerNode('ctc', context=ros.context, parameter_overrides=robot))
    assert made['validated'] == ['controller'] and len(made['model']) == 1
    assert sorted(kind for kind, _ in made['law']) == sorted(TYPES)
    assert ctl.tracker.law is dict(made['law'])['ctc']
    made.clear()
    assert ctl.set_parameters([Parameter('pd.wn', value=[10.0] * 6)])[0].successful
    assert made['validated'] == ['controller'] and len(made['model']) == 1
    assert sorted(kind for kind, _ in made['law']) == sorted(TYPES)
    assert ctl.tracker.law is dict(made['law'])['ctc']
    made.clear()
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=robot + [
        Parameter('mode', value='realtime')]))
    assert made['validated'] == ['plant'] and len(made['model']) == 1
    assert made['plant'] == made['step checked'] == [plant.plant]


def start_fails(name, *ros_args):
    """Start the installed executable `name`; it must end within 20 s: (exit code, stderr)."""
    domain = new_domain_id()
    proc = subprocess.Popen([str(Path(sys.executable).with_name(name)), '--ros-args',
                             '--params-file', CONFIG, *ros_args], env=subprocess_env(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f'{name} {ros_args} started instead of stopping')
    finally:
        release_domain_id(domain)
    return proc.returncode, err


SECOND_FILES = {
    'list': 'controller:\n  ros__parameters:\n    torque_limit: [1.0, 2.0]\n',
    'string': 'controller:\n  ros__parameters:\n    torque_limit: abc\n',
    'wildcard': '/**:\n  ros__parameters:\n    arm:\n      g: abc\n',
}


@pytest.mark.parametrize('case', list(SECOND_FILES))
def test_a_bad_value_in_a_second_params_file_stops_the_node(tmp_path, case):
    """
    A bad value in a second params file stops the node, naming the file and the parameter.

    rcl's merge keeps arm.yaml's double when a later file gives another type; the node reads
    every file itself and stops with one line.
    """
    second = tmp_path / 'second.yaml'
    second.write_text(SECOND_FILES[case])
    code, err = start_fails('controller', '--params-file', str(second))
    line, = err.strip().splitlines()
    assert code == 2 and 'second.yaml' in line and ('torque_limit' in line or 'arm.g' in line)


def test_a_bad_p_value_stops_the_node():
    """-p arm.g:=abc is a /** value rcl's merge hides behind arm.yaml's: checked as well."""
    code, err = start_fails('plant', '-p', 'arm.g:=abc')
    assert code == 2 and err.strip() == \
        "plant: error: -p arm.g:=abc: arm.g: expected float, got 'abc'", err


ATTACKS = [   # what a hostile peer set through the parameter services, and what must be named
    ('reference', {'kind': 'sine', 'sine.duration': 1e9}, 'sine.duration'),
    ('reference', {'kind': 'sine', 'sine.duration': 1e308}, 'sine.duration'),
    ('plant', {'sensor.resolution': 5e-324}, 'sensor.resolution'),
    ('plant', {'sensor.position_noise': 1e308}, 'sensor.position_noise'),
    ('plant', {'arm.L': [1e308, 1e308]}, 'arm.L'),
    ('plant', {'arm.I': [1e-12, 1e-12]}, 'arm.I'),
    ('controller', {'torque_limit': 5.0}, 'torque_limit'),
    ('controller', {'torque_limit': 1e308}, 'torque_limit'),
    ('controller', {'pd.K': 1e-12}, 'pd.K'),
    ('controller', {'pd.wn': [1e200, 1e200]}, 'pd.wn'),
]


@pytest.mark.parametrize('name, values, named', ATTACKS,
                         ids=[f'{n}-{next(iter(v))}-{list(v.values())[-1]}'
                              for n, v, _ in ATTACKS])
def test_values_that_broke_a_node_are_refused_by_name_and_it_goes_on(
        ros, tmp_path, name, values, named):
    """
    Values sent by SetParametersAtomically (as the attack used it) are refused by name.

    The node keeps its values and still takes a good change.
    """
    node = ros.add(NODES[name](ros.context, tmp_path))
    client = AsyncParameterClient(ros.node('param_client'), f'/{name}')
    assert client.wait_for_services(timeout_sec=5.0)
    before = {n: node.get_parameter(n).value for n in values}
    params = [Parameter(n, value=v) for n, v in values.items()]
    result = call(ros, client.set_parameters_atomically(params)).result
    assert not result.successful and named in result.reason, result.reason
    assert {n: node.get_parameter(n).value for n in values} == before
    good = {'reference': ('kind', 'sine'), 'plant': ('substeps', 2),
            'controller': ('torque_limit', 1.0)}[name]
    result = call(ros, client.set_parameters_atomically([Parameter(good[0], value=good[1])])
                  ).result
    assert result.successful, result.reason


@pytest.mark.parametrize('atomically', [False, True], ids=['set', 'set_atomically'])
@pytest.mark.parametrize('name', ['controller', 'recorder'])
def test_a_name_the_node_does_not_declare_is_refused_empty_included(
        ros, tmp_path, name, atomically):
    """
    '' passes rclpy's own check (it tests the names for truth): the node refuses it.

    With rclpy's reason, which names the parameter (rclpy's own lists none: its generator of
    names is spent by the test).
    """
    ros.add(NODES[name](ros.context, tmp_path))
    client = AsyncParameterClient(ros.node('param_client'), f'/{name}')
    assert client.wait_for_services(timeout_sec=5.0)
    for bad in ('', 'no_such_parameter'):
        params = [Parameter(bad, value=1.0)]
        if atomically:
            results = [call(ros, client.set_parameters_atomically(params)).result]
        else:
            results = call(ros, client.set_parameters(params)).results
        assert [r.successful for r in results] == [False], bad
        assert results[0].reason == f'Invalid access to undeclared parameter(s): [{bad!r}]'
    names = call(ros, client.list_parameters()).result.names
    assert '' not in names and 'no_such_parameter' not in names


@pytest.mark.parametrize('name, parameter, low, high, constraint', [
    ('controller', 'pd.wn', 1e-9, 1e4, '2 values: one per joint, each from 1e-09 to 10000'),
    ('controller', 'ctc.poles', -1e4, sys.float_info.max, '4 values: 2 per joint, each at '
                                                          'least -10000'),
    ('plant', 'arm.L', 1e-3, 10.0, '2 values, each from 0.001 to 10'),
    ('reference', 'waypoints.times', 0.0, 1e6, 'each from 0 to 1e+06'),
    ('controller', 'pd.K', 1e-12, 1e6, '')])
def test_describe_gives_the_range_of_each_element_of_a_list(ros, tmp_path, name, parameter,
                                                            low, high, constraint):
    """`ros2 param describe` shows a list's element range; a list within it is still taken."""
    node = ros.add(NODES[name](ros.context, tmp_path))
    client = AsyncParameterClient(ros.node('param_client'), f'/{name}')
    assert client.wait_for_services(timeout_sec=5.0)
    d, = call(ros, client.describe_parameters([parameter])).descriptors
    r, = d.floating_point_range
    assert (r.from_value, r.to_value, r.step) == (low, high, 0.0)
    assert d.additional_constraints == constraint
    value = node.get_parameter(parameter).value
    result, = call(ros, client.set_parameters([Parameter(parameter, value=value)])).results
    assert result.successful, result.reason
