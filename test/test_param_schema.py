"""
Test the typed parameter objects: a node's values by attribute, read-only.

The attributes mirror the dotted names of the table (`p.arm.tau_max` is `arm.tau_max`); a
change gives a new object.
"""

import copy
import pickle

import pytest

from arm_control import param_schema, param_table, param_values


@pytest.mark.parametrize('node', list(param_table.NODES))
def test_every_declared_name_is_an_attribute_path(node):
    p = param_values.validate(param_table.NODES[node],
                              param_schema.defaults(param_table.NODES[node]))
    values = p.to_dict()
    assert sorted(values) == sorted(spec.name for spec in param_table.NODES[node])
    for name, value in values.items():
        got = p
        for part in name.split('.'):
            got = getattr(got, part)
        assert got is value, name
        assert name in p


def test_a_missing_name_is_an_attribute_error_naming_it():
    p = param_schema.defaults(param_table.RECORDER)
    with pytest.raises(AttributeError, match="'arm'"):
        p.arm
    with pytest.raises(AttributeError, match='pd.nope'):
        param_schema.defaults(param_table.CONTROLLER).pd.nope
    assert 'arm.tau_max' not in p


def test_values_are_read_only():
    p = param_schema.defaults(param_table.CONTROLLER)
    for target, name in ((p, 'type'), (p.pd, 'wn'), (p.diagnostics.saturation, 'warn'),
                         (p, 'new_name')):
        with pytest.raises(AttributeError, match='read-only'):
            setattr(target, name, 1.0)
        with pytest.raises(AttributeError, match='read-only'):
            delattr(target, name)
    assert p.type == 'pd' and p.pd.wn == [12.0, 12.0]


def test_replace_and_change_give_a_new_object_and_leave_the_old():
    specs = param_table.CONTROLLER
    p = param_values.validate(specs, param_schema.defaults(specs))
    q = p.replace({'pd.wn': [10.0, 10.0], 'type': 'pid'})
    assert (q.pd.wn, q.type, q.pd.zeta) == ([10.0, 10.0], 'pid', [1.0, 1.0])
    assert (p.pd.wn, p.type) == ([12.0, 12.0], 'pd')
    changed = param_values.change(specs, p, {'type': 'ctc'})
    assert isinstance(changed, param_schema.Params) and changed.type == 'ctc'
    assert p.type == 'pd'
    assert changed != p and changed == p.replace({'type': 'ctc'})
    with pytest.raises(param_schema.ConfigError, match='^type: '):
        param_values.change(specs, p, {'type': 'pdq'})


def test_copies_are_equal_and_independent():
    p = param_schema.defaults(param_table.PLANT)
    for twin in (copy.deepcopy(p), pickle.loads(pickle.dumps(p))):
        assert twin == p and twin.arm.m == p.arm.m
        assert twin.arm.m is not p.arm.m
