"""Params files read as rcl reads them: sections by node name, every value and where it is."""

import pytest

from arm_control import param_table, param_values, params_files
from arm_control.param_schema import ConfigError


def write(tmp_path, text, name='params.yaml'):
    """Write a params file with `text`."""
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize('key, fqn, applies', [
    ('/**', '/controller', True), ('controller', '/controller', True),
    ('/controller', '/controller', True), ('/**/controller', '/arm/controller', True),
    ('/arm/*', '/arm/controller', True), ('/arm/*', '/controller', False),
    ('plant', '/controller', False), ('/*/controller', '/controller', False)])
def test_params_file_sections_match_node_names_as_rcl_does(tmp_path, key, fqn, applies):
    """A section applies to a node by its name, its fully qualified name or rcl's wildcards."""
    tree = {key: {'ros__parameters': {'pd': {'wn': [1.0, 1.0]}}}}
    assert bool(list(params_files.sections(tree, 'x.yaml', fqn))) is applies


def test_given_lists_every_value_of_every_file_and_p(tmp_path):
    """
    Each file's sections for the node in order, then -p values, each saying where it is.

    Arguments outside --ros-args and other nodes' sections are not the node's.
    """
    first = write(tmp_path, 'controller:\n  ros__parameters:\n    torque_limit: 1.18\n', 'a.yaml')
    second = write(tmp_path, '/**:\n  ros__parameters:\n    arm: {g: 1.62}\n'
                             'plant:\n  ros__parameters:\n    substeps: 2\n'
                             'controller:\n  ros__parameters:\n    torque_limit: abc\n',
                   'b.yaml')
    argv = ['controller', '--params-file', 'not-ros.yaml', '--ros-args', '--params-file',
            str(first), '-r', '__node:=controller', '--params-file', str(second), '-p',
            'pd.K:=2.0', '--', '-p', 'x:=1']
    got = [(where.replace(f'{tmp_path}/', ''), name, value)
           for where, name, value in params_files.given(argv, '/controller')]
    assert got == [('a.yaml, section controller', 'torque_limit', 1.18),
                   ('b.yaml, section /**', 'arm.g', 1.62),
                   ('b.yaml, section controller', 'torque_limit', 'abc'),
                   ('-p pd.K:=2.0', 'pd.K', 2.0)]
    with pytest.raises(ConfigError, match=r'b\.yaml, section controller: torque_limit'):
        param_values.check_given(param_table.CONTROLLER, params_files.given(argv, '/controller'))
