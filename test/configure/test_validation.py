import copy
import os
from pathlib import Path

import pytest

from arm_control.params import declarations, schema
from arm_control.configure import validation
from arm_control.params.schema import ConfigError

ROOT = Path(__file__).resolve().parents[2]
ARM_YAML = ROOT / 'config' / 'arm.yaml'


@pytest.mark.parametrize('node', list(declarations.NODES))
def test_arm_yaml_is_the_defaults(node):
    """config/arm.yaml loaded for each node gives exactly config's defaults, as it claims."""
    values = validation.load(ARM_YAML, node)
    want = schema.defaults(declarations.NODES[node])
    assert {'plant', 'controller', 'reference'} <= set(declarations.NODES)
    assert values == want
    for name, value in values.to_dict().items():
        assert type(value) is type(want.to_dict()[name]), name


def test_arm_yaml_as_rcl_reads_it(monkeypatch):
    """
    The values rclpy's reader gives from arm.yaml are load's, for every node.

    All of them are under /**, where -p can override them; a node skips the other nodes'.
    """
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_DOMAIN_ID', os.environ.get('ROS_DOMAIN_ID', '61'))
    rclpy_parameter = pytest.importorskip('rclpy.parameter')
    if not hasattr(rclpy_parameter, 'parameter_dict_from_yaml_file'):
        pytest.skip('rclpy has no parameter_dict_from_yaml_file')
    msgs = rclpy_parameter.parameter_dict_from_yaml_file(str(ARM_YAML), use_wildcard=True)
    seen = {name: rclpy_parameter.Parameter.from_parameter_msg(msg).value
            for name, msg in msgs.items()}
    assert set(seen) == set(declarations.ALL)
    for node, specs in declarations.NODES.items():
        loaded = validation.load(ARM_YAML, node).to_dict()
        assert set(loaded) == {p.name for p in specs}
        for name, value in loaded.items():
            got = list(seen[name]) if not isinstance(seen[name], (str, bool, int, float)) \
                else seen[name]
            assert got == value, name
            want = value[0] if isinstance(value, list) else value
            got = got[0] if isinstance(got, list) else got
            assert type(got) is type(want), name


def write(tmp_path, text, name='params.yaml'):
    """Write a params file with `text`."""
    path = tmp_path / name
    path.write_text(text)
    return path


def controller_file(tmp_path, body):
    """Write a params file whose controller section has `body` (under ros__parameters)."""
    lines = ''.join(f'    {line}\n' for line in body.splitlines())
    return write(tmp_path, f'controller:\n  ros__parameters:\n{lines}')


BAD_VALUES = [
    ('wm: [12.0, 12.0]', ['wm']),
    ('pd:\n  wm: [12.0, 12.0]', ['pd.wm']),
    ('arm:\n  g: 10', ['arm.g', 'integer']),
    ('pd:\n  B: 0', ['pd.B', 'integer']),
    ('pd:\n  wn: [12.0, 12]', ['pd.wn', 'integer']),
    ('pd:\n  wn: [12.0]', ['pd.wn', '2']),
    ('ctc:\n  poles: [-4.0, -4.0, -9.0]', ['ctc.poles', '4']),
    ('arm:\n  m: [0.0, 0.37]', ['arm.m']),
    ('arm:\n  m: [0.095, -0.37]', ['arm.m']),
    ('arm:\n  L: [0.095, 0.0]', ['arm.L']),
    ('type: lqr', ['type', 'lqr']),
    ('type: ctc\nctc:\n  poles: [-4.0, -4.0, 1.5, -9.0]', ['CTC', '1.5']),
    ('type: ctc\nctc:\n  ki: [-0.6, 0.6]', ['ctc.ki']),
    ('type: pid\npid:\n  ki: [200.0, 4.0]', ['PID', 'joint 1']),
    ('joints: joint1', ['joints']),
    ('type: 3', ['type']),
    ('antiwindup: clamp', ['antiwindup', 'clamp']),
    ('plant_only:\n  rate_hz: 10.0', ['plant_only']),
    ('rate_hz: 500.0', ['rate_hz']),
]


@pytest.mark.parametrize('name', declarations.ROS_OWN)
def test_load_takes_the_parameters_rclpy_declares_itself(tmp_path, name):
    """use_sim_time and start_type_description_service are rclpy's own: never unknown."""
    path = tmp_path / 'own.yaml'
    path.write_text(f'/**:\n  ros__parameters:\n    {name}: false\n')
    for node in declarations.NODES:
        validation.load(path, node)
    assert 'start_type_description_service' in declarations.ROS_OWN


@pytest.mark.parametrize('body, words', BAD_VALUES,
                         ids=[f'{k}-{words[0]}' for k, (_, words) in enumerate(BAD_VALUES)])
def test_load_refuses_bad_values(tmp_path, body, words):
    """A bad value in the controller's section raises ConfigError naming the problem."""
    path = controller_file(tmp_path, body)
    with pytest.raises(ConfigError) as err:
        validation.load(path, 'controller')
    message = str(err.value)
    assert '\n' not in message
    for word in words:
        assert word in message


def test_load_refuses_missing_file(tmp_path):
    """A params file that does not exist raises ConfigError naming the file."""
    with pytest.raises(ConfigError, match='nowhere.yaml'):
        validation.load(tmp_path / 'nowhere.yaml', 'controller')


def test_load_refuses_a_directory(tmp_path):
    """A path that cannot be read as a file raises ConfigError naming it."""
    with pytest.raises(ConfigError, match=tmp_path.name):
        validation.load(tmp_path, 'controller')


@pytest.mark.parametrize('text, words', [
    ('controller: [1, 2\n', 'YAML'), ('a: b: c\n', 'YAML'), ('{\n', 'YAML'),
    ('\tcontroller:\n', 'YAML'),
    ('- controller\n- plant\n', 'map'), ('42\n', 'map'), ('', 'map'), ('just text\n', 'map')],
    ids=['open_list', 'nested_colon', 'open_brace', 'tab', 'list', 'number', 'empty', 'string'])
def test_load_refuses_what_is_not_a_yaml_map(tmp_path, text, words):
    """
    A file that is not YAML, or YAML that is not a map of node names, raises ConfigError.

    The message says which of the two it is.
    """
    with pytest.raises(ConfigError, match=words):
        validation.load(write(tmp_path, text), 'controller')


def test_load_refuses_non_utf8_file(tmp_path):
    """A binary file (not UTF-8 text) raises ConfigError naming the file."""
    path = tmp_path / 'image.yaml'
    path.write_bytes(b'\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR')
    with pytest.raises(ConfigError, match='image.yaml'):
        validation.load(path, 'controller')


@pytest.mark.parametrize('text', [
    'controller: 5\n',
    'controller:\n  pd:\n    wn: [1.0, 1.0]\n',
    'controller:\n  ros__parameters: [1, 2]\n',
    'controller:\n  ros__parameters: 7\n',
], ids=['scalar', 'no_ros__parameters', 'list', 'integer'])
def test_load_refuses_section_without_parameter_map(tmp_path, text):
    """A node section that is not a ros__parameters map raises ConfigError naming the section."""
    with pytest.raises(ConfigError, match='controller'):
        validation.load(write(tmp_path, text), 'controller')


def test_load_node_section_overrides_wildcard(tmp_path):
    """The node's own section overrides /**, other nodes' sections are ignored."""
    path = write(tmp_path, '/**:\n  ros__parameters:\n    arm:\n      g: 1.62\n'
                           '    type: pdg\n    rate_hz: 200.0\n'
                           'controller:\n  ros__parameters:\n    type: ctc\n'
                           'plant:\n  ros__parameters:\n    substeps: 3\n')
    controller = validation.load(path, 'controller')
    assert controller.type == 'ctc' and controller.arm.g == 1.62
    assert 'rate_hz' not in controller
    plant = validation.load(path, 'plant')
    assert plant.substeps == 3 and plant.rate_hz == 200.0 and plant.arm.g == 1.62


def test_load_refuses_unknown_wildcard_parameter(tmp_path):
    """A /** parameter that no node declares is refused."""
    path = write(tmp_path, '/**:\n  ros__parameters:\n    arm:\n      gee: 9.81\n')
    with pytest.raises(ConfigError, match='arm.gee'):
        validation.load(path, 'plant')


@pytest.mark.parametrize('text', ['controller:\n  ros__parameters: {}\n', None],
                         ids=['defaults_only', 'arm_yaml'])
def test_load_does_not_share_lists_between_calls(tmp_path, text):
    """Changing a loaded list changes neither the defaults nor the next load."""
    path = ARM_YAML if text is None else write(tmp_path, text)
    saved = {p.name: copy.deepcopy(p.default) for p in declarations.CONTROLLER}
    try:
        values = validation.load(path, 'controller')
        values.pd.wn[0] = 99.0
        values.arm.m.append(1.0)
        assert schema.defaults(declarations.CONTROLLER).pd.wn == [12.0, 12.0]
        assert schema.defaults(declarations.CONTROLLER).arm.m == [0.095, 0.37]
        assert validation.load(path, 'controller').pd.wn == [12.0, 12.0]
    finally:
        # leave the tables as they were for the other tests, whatever happened above
        for p in declarations.CONTROLLER:
            if isinstance(p.default, list):
                p.default[:] = saved[p.name]
