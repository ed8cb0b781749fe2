"""YAML as ROS 2 reads it: 1e-3 a float, an alias refused, in every file a user gives."""

import pytest
import yaml

from arm_control.messages.ros_yaml import Loader
from arm_control.messages.trajectory_file import trajectory_file
from arm_control.params import files
from arm_control.params.schema import ConfigError
from arm_control.studies.uncertainty import Study


def bomb(levels=9):
    """Give a map of nine aliases of a map of nine aliases ...: 9^levels leaves, 800 bytes."""
    lines = ['l0: &l0 {a: 1.0, b: 1.0, c: 1.0, d: 1.0, e: 1.0, f: 1.0, g: 1.0, h: 1.0, i: 1.0}']
    lines += [f'l{k}: &l{k} {{' + ', '.join(f'{c}: *l{k - 1}' for c in 'abcdefghi') + '}'
              for k in range(1, levels)]
    return '\n'.join(lines) + '\n'


def test_numbers_with_an_exponent_are_floats_and_anchors_alone_are_taken():
    assert yaml.load('[1e-3, 2E+2, 1.5e0, 1e, e3, 7]', Loader=Loader) == [
        0.001, 200.0, 1.5, '1e', 'e3', 7]
    assert yaml.load('a: &x 1.0\nb: 2.0\n', Loader=Loader) == {'a': 1.0, 'b': 2.0}


@pytest.mark.parametrize('text', ['a: &x [1.0]\nb: *x\n', 'a: &x {k: 1.0}\nb: {<<: *x}\n',
                                  'a: &x [*x]\n', bomb()])
def test_an_alias_is_refused_naming_the_anchors_line(text):
    """A plain alias, a merge key, a recursive one, and a tree of 9^9 leaves in 800 bytes."""
    with pytest.raises(yaml.YAMLError, match=r'aliases \(\*name\) are not taken.*anchored at '
                                             r'line 1 '):
        yaml.load(text, Loader=Loader)


def test_every_file_a_user_gives_refuses_an_alias(tmp_path):
    """A params file, a trajectory file and a distribution file, each refused in one line."""
    params = tmp_path / 'params.yaml'
    params.write_text('controller:\n  ros__parameters:\n    ' + bomb().replace('\n', '\n    '))
    with pytest.raises(files.ParamsFileError, match='aliases'):
        files.read(params)
    trajectory = tmp_path / 'trajectory.yaml'
    trajectory.write_text('joint_names: [joint1, joint2]\nq: &q [0.1, 0.2]\npoints:\n'
                          '  - positions: *q\n    time_from_start: {sec: 1}\n')
    with pytest.raises(ValueError, match='aliases'):
        trajectory_file(trajectory)
    distributions = tmp_path / 'distributions.yaml'
    distributions.write_text('a: &a {uniform: [0.0, 1.0]}\npayload: *a\n')
    with pytest.raises(ConfigError, match='aliases'):
        Study.read(distributions, 2)
