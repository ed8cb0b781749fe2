"""
Declare what a parameter is, hold a node's parameter values, and refuse a bad one by name.

What a parameter is: its declaration (`Param`: name, default, description, check) and the
error every refusal raises, naming the parameter; and the typed, read-only values a node
holds (`Params`: `p.arm.tau_max`).

The parameters themselves are declared once, in `declarations`; `validation` completes,
validates and loads a node's values from them.
"""

import copy
from dataclasses import dataclass

import numpy as np


class ConfigError(ValueError):
    """A parameter file or value that cannot be used; the message names the parameter."""


@dataclass(frozen=True)
class Param:
    """
    Declare one parameter: its default fixes the type (float, int, bool, str, or a list of them).

    A parameter `per_joint` is a list of that many values per joint of the arm in use when its
    default on that arm is a list (`Arm.defaults`: its length follows the arm's joints); a
    `closed_form` one belongs to the source's arm alone (its closed form) and a URDF arm has
    none (its URDF holds what it would say).

    Parameters
    ----------
    name : str
        Dotted name, as the node declares it ('arm.tau_max', 'pd.wn').
    default : float, int, bool, str or list
        Value on the source's arm; its type (a list's: its elements') is the parameter's.
    description : str
        What it is, for users: `docs` writes it into README.md, docs/parameters.md and
        config/arm.yaml.
    low, high : float, optional
        Inclusive bounds on the value (on each element of a list); None: unbounded.
    one_of : tuple of str, optional
        The values accepted; None: any.
    length : int, optional
        Required length of a list on any arm; None: any length (or `per_joint`'s).
    read_only : bool, optional
        Whether a running node refuses to change it.
    off : float, optional
        A value below `low` that is accepted too, meaning the effect is off.
    per_joint : int, optional
        Values per joint of a list default (0: not per joint).
    closed_form : bool, optional
        Whether it belongs to the source's closed-form arm alone.

    """

    name: str
    default: object
    description: str
    low: float = None       # inclusive bound on the value (on each element of a list)
    high: float = None
    one_of: tuple = None
    length: int = None      # required length of a list on any arm
    read_only: bool = False
    off: float = None       # a value below `low` that is accepted too: the effect is off
    per_joint: int = 0
    closed_form: bool = False

    def check(self, value, arm, joints=None):
        """
        Tell why `value` is not acceptable for this parameter, or None if it is.

        Parameters
        ----------
        value : object
            The value given (a list for a list parameter).
        arm : arms.Arm
            The arm in use, whose defaults fix the type and a per-joint length.
        joints : list of str, optional
            The names of the arm's joints, for the message: a per-joint value's reason names its
            joint; None: no joint named there, and the arm's own in a wrong-length reason.

        Returns
        -------
        str or None
            The reason, naming the parameter (and the joint of a per-joint value), or None.

        """
        default = arm.defaults.get(self.name, self.default)
        kind = type(default[0] if isinstance(default, list) else default)
        items = value if isinstance(default, list) else [value]
        if isinstance(default, list) and not isinstance(value, (list, tuple)):
            each = ', one per joint' if self.per_joint == 1 else ''
            got = ('no value (ROS reads an empty list, -p NAME:=[], as a parameter not set)'
                   if value is None else repr(value))
            return f'{self.name}: expected a list of {kind.__name__}{each}, got {got}'
        joint = self.per_joint == 1 and joints is not None and len(items) == len(joints)
        for k, v in enumerate(items):
            reason = self._check_one(v, kind)
            if reason:
                return f'{self.name}: {reason}' + (f' ({joints[k]})' if joint else '')
        if self.length is not None and len(items) != self.length:
            return f'{self.name}: expected {self.length} values, got {len(items)}'
        if self.per_joint and isinstance(default, list) and len(items) != len(default):
            names = list(joints if joints is not None else arm.defaults['joints'])
            need = '' if self.per_joint == 1 else \
                f', needs {len(default)} ({self.per_joint} per joint)'
            return (f'{self.name}: {len(items)} value{"s" if len(items) != 1 else ""}{need} '
                    f'for the {len(names)} joints of {arm.name} {names}')
        return None

    def _check_one(self, v, kind):
        if kind is float and isinstance(v, int) and not isinstance(v, bool):
            return f'expected a floating-point value, got the integer {v} (write {v}.0)'
        if type(v) is not kind:
            return f'expected {kind.__name__}, got {v!r}'
        if kind is float and not np.isfinite(v):
            return f'must be finite, got {v}'
        if self.low is not None and v < self.low and v != self.off:
            off = f' (or {self.off:g}: off)' if self.off is not None else ''
            return f'{v} is below its minimum {self.low}{off}'
        if self.high is not None and v > self.high:
            return f'{v} is above its maximum {self.high}'
        if self.one_of is not None and v not in self.one_of:
            return f'{v!r} is not one of {", ".join(self.one_of)}'
        return None


def defaults(specs):
    """
    Give the default value of every parameter in `specs` on the source's arm.

    Parameters
    ----------
    specs : iterable of Param
        The declarations (a table of `declarations`).

    Returns
    -------
    Params
        Each parameter's default, a copy.

    """
    return Params({p.name: copy.deepcopy(p.default) for p in specs})


class Params:
    """
    Hold a node's parameter values, read-only, by attribute.

    The dotted names of the table become nested attributes, `p.arm.tau_max`, `p.pd.wn`,
    `p.diagnostics.saturation.warn`, `p.type` (as generate_parameter_library gives
    ros2_controllers `params_.pd.wn`).

    `replace(changes)` is a new object with some values changed (by dotted name, unchecked;
    `validation.change` checks them); `to_dict()` gives the dotted names and values, as a
    params file and the ROS parameter interface speak them. Values are as declared: a list
    stays a list (compare it with the table's defaults), so do not change it in place.

    Parameters
    ----------
    values : dict or iterable of (str, object) pairs, optional
        {dotted name: value}; empty by default.

    Examples
    --------
    >>> from arm_control.params.schema import Params
    >>> p = Params({'type': 'pd', 'arm.tau_max': 50.0, 'pd.wn': [20.0, 20.0]})
    >>> p.arm.tau_max, p.pd.wn, 'type' in p
    (50.0, [20.0, 20.0], True)
    >>> weaker = p.replace({'arm.tau_max': 20.0})
    >>> weaker.arm.tau_max, p.arm.tau_max
    (20.0, 50.0)
    >>> weaker.to_dict()
    {'type': 'pd', 'arm.tau_max': 20.0, 'pd.wn': [20.0, 20.0]}
    >>> p.arm.tau_max = 20.0  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    AttributeError: parameters are read-only: arm.tau_max is changed by Params.replace ...

    """

    def __init__(self, values=()):
        flat = dict(values)
        self.__dict__.update(_attributes('', _tree(flat)), _values=flat)

    def replace(self, changes):
        """
        Give a new set: these values with `changes` set (unchecked).

        Parameters
        ----------
        changes : dict
            {dotted name: value} to set; `validation.change` is the checked way.

        Returns
        -------
        Params
            The new set; this one is unchanged.

        """
        return Params({**self._values, **changes})

    def to_dict(self):
        """
        Give the values by dotted name, as a params file and the ROS parameters speak them.

        Returns
        -------
        dict
            {dotted name: value}, a copy.

        """
        return dict(self._values)

    def __contains__(self, name):
        return name in self._values

    def __eq__(self, other):
        return isinstance(other, Params) and self._values == other._values

    __hash__ = None

    def __reduce__(self):
        return Params, (self._values,)

    def __repr__(self):
        return f'Params({self._values!r})'

    def __setattr__(self, name, value):
        raise AttributeError(f'parameters are read-only: replace({{{name!r}: ...}}) gives a new '
                             'set, validation.change a checked one')

    def __delattr__(self, name):
        self.__setattr__(name, None)

    def __getattr__(self, name):    # only called for a name that is not there
        raise AttributeError(f'no parameter {name!r} in this set')


class _Group:
    """Hold the parameters under one prefix (`arm`, `pd`, `diagnostics.saturation`), read-only."""

    def __init__(self, prefix, tree):
        self.__dict__.update(_attributes(prefix + '.', tree), _prefix=prefix)

    def __setattr__(self, name, value):
        raise AttributeError(f'parameters are read-only: {self._prefix}.{name} is changed by '
                             'Params.replace or validation.change')

    def __delattr__(self, name):
        self.__setattr__(name, None)

    def __getattr__(self, name):
        raise AttributeError(f'no parameter {self._prefix}.{name} in this set')

    def __repr__(self):
        names = [name for name in self.__dict__ if name != '_prefix']
        return f'<parameters {self._prefix}.*: {", ".join(names)}>'


def _attributes(prefix, tree):
    """Give the attributes of a level of `tree`: its values, a `_Group` for each subtree."""
    return {key: _Group(prefix + key, value) if isinstance(value, dict) else value
            for key, value in tree.items()}


def _tree(flat):
    """Turn {dotted name: value} into nested dicts of its parts."""
    tree = {}
    for name, value in flat.items():
        *groups, leaf = name.split('.')
        node = tree
        for group in groups:
            node = node.setdefault(group, {})
        node[leaf] = value
    return tree
