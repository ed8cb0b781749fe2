"""
Test the typed parameter objects: a node's values by attribute, read-only.

The attributes mirror the dotted names of the table (`p.arm.tau_max` is `arm.tau_max`); a
change gives a new object.
"""

import copy
import pickle

import pytest

from arm_control.params import declarations, schema
from arm_control.configure import validation


@pytest.mark.parametrize('node', list(declarations.NODES))
def test_every_declared_name_is_an_attribute_path(node):
    p = validation.validate(declarations.NODES[node],
                            schema.defaults(declarations.NODES[node]))
    values = p.to_dict()
    assert sorted(values) == sorted(spec.name for spec in declarations.NODES[node])
    for name, value in values.items():
        got = p
        for part in name.split('.'):
            got = getattr(got, part)
        assert got is value, name
        assert name in p


def test_a_missing_name_is_an_attribute_error_naming_it():
    p = schema.defaults(declarations.RECORDER)
    with pytest.raises(AttributeError, match="'arm'"):
        p.arm
    with pytest.raises(AttributeError, match='pd.nope'):
        schema.defaults(declarations.CONTROLLER).pd.nope
    assert 'arm.tau_max' not in p


def test_values_are_read_only():
    p = schema.defaults(declarations.CONTROLLER)
    for target, name in ((p, 'type'), (p.pd, 'wn'), (p.diagnostics.saturation, 'warn'),
                         (p, 'new_name')):
        with pytest.raises(AttributeError, match='read-only'):
            setattr(target, name, 1.0)
        with pytest.raises(AttributeError, match='read-only'):
            delattr(target, name)
    assert p.type == 'pd' and p.pd.wn == [12.0, 12.0]


def test_replace_and_change_give_a_new_object_and_leave_the_old():
    specs = declarations.CONTROLLER
    p = validation.validate(specs, schema.defaults(specs))
    q = p.replace({'pd.wn': [10.0, 10.0], 'type': 'pid'})
    assert (q.pd.wn, q.type, q.pd.zeta) == ([10.0, 10.0], 'pid', [1.0, 1.0])
    assert (p.pd.wn, p.type) == ([12.0, 12.0], 'pd')
    changed = validation.change(specs, p, {'type': 'ctc'}).p
    assert isinstance(changed, schema.Params) and changed.type == 'ctc'
    assert p.type == 'pd'
    assert changed != p and changed == p.replace({'type': 'ctc'})
    with pytest.raises(schema.ConfigError, match='^type: '):
        validation.change(specs, p, {'type': 'pdq'})


def test_copies_are_equal_and_independent():
    p = schema.defaults(declarations.PLANT)
    for twin in (copy.deepcopy(p), pickle.loads(pickle.dumps(p))):
        assert twin == p and twin.arm.m == p.arm.m
        assert twin.arm.m is not p.arm.m
