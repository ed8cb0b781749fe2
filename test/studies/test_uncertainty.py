"""The distribution file of a robustness study: its checks and its draws."""

import pytest

from arm_control.cli import commands
from arm_control.params.schema import ConfigError
from arm_control.studies.uncertainty import MAX_SAMPLES, Study

PLANT = commands.read_all(None, 'planar_3dof')[0]


@pytest.mark.parametrize('doc, named', [
    ({'mass_scael': 1.0}, 'mass_scael'),
    ({'mass_scale': {'uniform': [-0.5, 1.2]}}, 'mass_scale'),
    ({'position_noise': {'normal': [-1e-3, 1e-4]}}, 'position_noise'),
    ({'velocity_noise': {'normal': [1e-3, -1e-4]}}, 'velocity_noise'),
    ({'payload': {'uniform': [2.0, 1.0]}}, 'payload'),
    ({'payload': {'beta': [2.0, 1.0]}}, 'payload'),
    ({'payload': {'uniform': [0.0, '.inf']}}, 'payload'),
    ({'coulomb': [0.1, 0.2]}, 'coulomb'),
    ({'deadzone': [0.1, {'uniform': [0.0, -0.1]}, 0.0]}, r'deadzone\[1\]'),
    ({'constraints': {'goal': 0.1, 'goal_tolerance': 0.2}}, 'constraints.goal_tolerance'),
])
def test_a_bad_distribution_is_refused_naming_its_key(doc, named):
    with pytest.raises(ConfigError, match=f'^{named}'):
        Study.parse(doc, 3)


@pytest.mark.parametrize('count', [0, MAX_SAMPLES + 1])
def test_a_sample_count_out_of_range_is_refused(count):
    with pytest.raises(ConfigError, match='--samples.*100000'):
        Study.parse({}, 3).sample(PLANT, count, 0)


def test_the_same_seed_draws_the_same_scenarios_whatever_the_file_order():
    doc = {'payload': {'uniform': [0.0, 1.0]}, 'mass_scale': {'normal': [1.0, 0.1]},
           'position_noise': 1e-4}
    one = Study.parse(doc, 3).sample(PLANT, 20, 5)
    two = Study.parse(dict(reversed(list(doc.items()))), 3).sample(PLANT, 20, 5)
    other = Study.parse(doc, 3).sample(PLANT, 20, 6)
    assert [one.of(i) for i in range(20)] == [two.of(i) for i in range(20)]
    assert one.of(3) != other.of(3)
    assert len({d['sensor.seed'] for d in map(one.of, range(20))}) == 20   # noise of its own


def test_factors_offsets_and_clipped_normals():
    doc = {'viscous': {'uniform': [2.0, 2.0]},
           'initial_position': [0.0, {'uniform': [0.5, 0.5]}, 0.0],
           'payload': {'normal': [0.0, 1.0]}}
    draws = Study.parse(doc, 3).sample(PLANT, 50, 1)
    s = draws.of(0)
    assert s['arm.b'] == [2.0 * b for b in PLANT.arm.b]
    assert s['initial_position'] == [PLANT.initial_position[0], PLANT.initial_position[1] + 0.5,
                                     PLANT.initial_position[2]]
    payload = draws.changes['arm.payload']
    assert payload.min() == 0.0 and payload.max() > 0.0          # clipped at the bound, kg >= 0
    assert set(draws.columns) == {'payload', 'viscous[0]', 'viscous[1]', 'viscous[2]',
                                  'initial_position[0]', 'initial_position[1]',
                                  'initial_position[2]'}


def test_numbers_without_a_dot_are_numbers_as_in_a_params_file(tmp_path):
    """1e-4 and 2e0 (YAML 1.1 strings) are read as rcl reads them in a params file: floats."""
    path = tmp_path / 'distributions.yaml'
    path.write_text('payload: {uniform: [0, 2e0]}\nposition_noise: 1e-4\n'
                    'constraints: {trajectory: 25e-2}\n')
    study = Study.read(path, 3)
    draws = study.sample(PLANT, 10, 0)
    assert draws.of(0)['sensor.position_noise'] == 1e-4
    assert 0.0 < draws.changes['arm.payload'].max() <= 2.0
    assert study.controller_changes(3) == Study.parse(
        {'constraints': {'trajectory': 0.25}}, 3).controller_changes(3)
