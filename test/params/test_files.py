"""Params files read as rcl reads them: sections by node name, every value and where it is."""

import pytest

from arm_control.params import declarations, files
from arm_control.configure import validation
from arm_control.params.schema import ConfigError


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
    assert bool(list(files.sections(tree, 'x.yaml', fqn))) is applies


def test_given_lists_every_value_of_every_file_and_p(tmp_path):
    """
    Every value for the node in rcl's precedence, lowest first, each saying where it is.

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
    got = [(v.where.replace(f'{tmp_path}/', ''), v.name, v.value, v.shared)
           for v in files.given(argv, '/controller')]
    assert got == [('a.yaml, section controller', 'torque_limit', 1.18, False),
                   ('b.yaml, section controller', 'torque_limit', 'abc', False),
                   ('b.yaml, section /**', 'arm.g', 1.62, True),
                   ('-p pd.K:=2.0', 'pd.K', 2.0, True)]
    with pytest.raises(ConfigError, match=r'b\.yaml, section controller: torque_limit'):
        validation.check_given(declarations.CONTROLLER, files.given(argv, '/controller'))


FILES = {
    'wild_then_own': '/**:\n  ros__parameters:\n    x: wild\n    y: wild\n'
                     'plant:\n  ros__parameters:\n    y: own\n',
    'own_then_wild': 'plant:\n  ros__parameters:\n    y: own\n'
                     '/**:\n  ros__parameters:\n    y: wild\n',
    'fqn_and_pattern': '/plant:\n  ros__parameters:\n    y: fqn\n'
                       '/**/plant:\n  ros__parameters:\n    y: pattern\n    z: pattern\n',
    'name': 'plant:\n  ros__parameters:\n    y: name\n    z: name\n',
}


@pytest.mark.parametrize('args', [
    ['wild_then_own', '-p', 'x:=p', '-p', 'y:=p'],
    ['-p', 'x:=p', '-p', 'y:=p', 'wild_then_own'],
    ['own_then_wild', '-p', 'y:=p'],
    ['wild_then_own', 'own_then_wild'],
    ['own_then_wild', 'wild_then_own'],
    ['fqn_and_pattern', 'name', '-p', 'z:=p'],
    ['-p', 'z:=p', 'name', 'wild_then_own', 'fqn_and_pattern'],
], ids=lambda args: ' '.join(args))
def test_the_last_value_given_is_the_one_rclpy_gives_the_node(tmp_path, args):
    """The order `given` lists values in is rcl's: a node's overrides are each name's last."""
    import rclpy
    from conftest import new_domain_id, release_domain_id
    argv = ['probe', '--ros-args']
    for arg in args:
        if arg in FILES:
            argv += ['--params-file', str(write(tmp_path, FILES[arg], f'{arg}.yaml'))]
        else:
            argv.append(arg)
    context, domain = rclpy.Context(), new_domain_id()
    rclpy.init(args=argv, context=context, domain_id=domain)
    try:
        node = rclpy.create_node('plant', context=context)
        seen = {name: p.value for name, p in node._parameter_overrides.items()}
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
        release_domain_id(domain)
    assert seen == {v.name: v.value for v in files.given(argv, '/plant')}
