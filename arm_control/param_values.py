"""
Complete, validate, change and load a node's parameter values from the tables (`param_table`).

A node's values are completed with the defaults of the arm they name, validated one by one and
as a whole, changed at runtime, and read from ROS 2 params files the way rcl reads them.

A params file is the ROS 2 format: node name (or `/**`) -> `ros__parameters` -> nested maps,
which become dotted names (`pd.wn`).
"""

import copy
import re

from . import controllers, params_files, plants, references, robots, stability
from .arms import arm_of
from .param_table import ALL, NODES, ROS_OWN
from .param_schema import ConfigError, Params


def complete(specs, given):
    """
    Fill in every parameter of `specs`: those `given`, the others at their default.

    The defaults are those of the arm that `given` names (`arm_of`); a URDF arm gets none of the
    closed-form parameters. The values are not validated (`validate` does that).

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The node's declarations (`param_table.NODES[node]`).
    given : dict
        {dotted name: value} set so far.

    Returns
    -------
    param_schema.Params
        Every parameter of `specs` that the arm has, `given` over the defaults.

    """
    arm = arm_of(Params(given))
    values = {p.name: copy.deepcopy(arm.defaults[p.name]) for p in specs
              if arm.closed_form or not p.closed_form}
    values.update(given)
    return Params(values)


def validate(specs, values):
    """
    Check every value on the arm the values name (`arm_of`), then the set as a whole.

    The checks of the whole set build the model, check the controller's design and stability,
    the reference, and the plant's step at `rate_hz`, as far as the parameters present call for
    them.

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The node's declarations (`param_table.NODES[node]`).
    values : dict or param_schema.Params
        {dotted name: value} to check.

    Returns
    -------
    param_schema.Params
        The values, so `p = validate(specs, values)` reads as an assignment.

    Raises
    ------
    param_schema.ConfigError
        An unknown parameter or a bad value, naming the parameter (and the joint of a
        per-joint one), or a set that fails as a whole, naming the parameters that check reads.

    Examples
    --------
    >>> from arm_control.param_table import NODES
    >>> from arm_control.param_values import change, complete, validate
    >>> p = validate(NODES['controller'], complete(NODES['controller'], {'type': 'pid'}))
    >>> p.type, p.pd.wn
    ('pid', [12.0, 12.0])
    >>> change(NODES['controller'], p, {'pd.wn': [-1.0, 12.0]})
    Traceback (most recent call last):
        ...
    arm_control.param_schema.ConfigError: pd.wn: -1.0 is below its minimum 1e-09 (joint1)

    """
    values = values.to_dict() if isinstance(values, Params) else dict(values)
    known = {p.name: p for p in specs}
    for name in values:
        if name not in known:
            raise ConfigError(f'unknown parameter {name!r}')
    p = Params(values)
    arm = arm_of(p)
    joints = arm.defaults['joints']
    if 'joints' in values:
        if not arm.closed_form and values['joints'] != joints:
            raise ConfigError(f'joints: {values["joints"]} are not the joints of {arm.name}, '
                              f'which its URDF names {joints} (leave joints unset: a URDF '
                              f"arm's are its own)")
        reason = known['joints'].check(values['joints'], arm)
        if reason:
            raise ConfigError(reason)
        joints = values['joints']
    for name, value in values.items():
        if known[name].closed_form and not arm.closed_form:
            raise ConfigError(f'{name}: {arm.name} is a URDF arm, whose links, masses and '
                              f"inertias are its URDF's; arm.L, arm.m, arm.lc, arm.I, "
                              f"arm.coulomb, arm.coulomb_band and arm.fs are the source's arm's "
                              f'alone (robot {robots.SOURCE})')
        reason = known[name].check(value, arm, joints)
        if reason:
            raise ConfigError(reason)
    for reads, check in _whole_checks(p):
        try:
            check()
        except (ValueError, ArithmeticError) as err:
            raise ConfigError(_naming(str(err), reads, known)) from None
    return p


def change(specs, values, new):
    """
    Set the parameters `new` in `values` and validate the result, as a runtime change is.

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The node's declarations.
    values : param_schema.Params
        The node's current values.
    new : dict
        {dotted name: value} to set.

    Returns
    -------
    param_schema.Params
        `values` with `new` set, validated.

    Raises
    ------
    param_schema.ConfigError
        As `validate`; a reason that names none of the parameters of `new` is prefixed with
        their names.

    """
    try:
        return validate(specs, values.replace(new))
    except ConfigError as err:
        raise ConfigError(_naming(str(err), ', '.join(new), new)) from None


def _naming(reason, names, params):
    """Give `reason` as it is if it names one of `params`, else prefixed with `names`."""
    named = any(re.search(rf'(?<![\w.]){re.escape(p)}(?!\w)', reason) for p in params)
    return reason if named else f'{names}: {reason}'


def _whole_checks(p):
    """
    Yield the checks of the set as a whole that the parameters present call for.

    Each is (the parameters it reads, the check).
    """
    if 'robot' in p:
        yield 'arm.*', lambda: plants.build_model(p)
    if 'type' in p:
        yield 'type, torque_limit, pd.*, pid.ki, ctc.*, motor.*', lambda: \
            controllers.check_controller(p)
    if 'kind' in p:
        yield 'kind, step.*, sine.*, waypoints.*, trajectory.file', lambda: \
            references.build_trajectory(p)
    if getattr(p, 'publish_robot_description', False) and p.robot == 'topic':
        yield 'publish_robot_description', _no_echo
    if 'rate_hz' in p:
        yield 'rate_hz, substeps, arm.*, motor.*, backlash.*, sensor.*', lambda: \
            stability.check_step(plants.build_plant(p), 1.0 / p.rate_hz)


def _no_echo():
    raise ValueError('publish_robot_description: the plant takes its URDF from the '
                     'robot_description topic (robot: topic); it cannot publish it there too')


def load(path, node, overrides=None):
    """
    Read a ROS 2 params file for node `node` the way rcl does, and validate the result.

    The sections `/**` (and other patterns that match the node) come first, then `node`'s own;
    then the values `overrides` (the command line's) over them. A key of a wildcard section
    that another node declares is skipped, as are ROS's own parameters (use_sim_time).

    Parameters
    ----------
    path : str or os.PathLike
        The params file (YAML).
    node : str
        The node's name: 'plant', 'controller', 'reference' or 'recorder'.
    overrides : dict, optional
        {dotted name: value} set over the file's.

    Returns
    -------
    param_schema.Params
        Every parameter of that node, its defaults on the arm the file names for those not
        in the file (`complete`), validated.

    Raises
    ------
    param_schema.ConfigError
        A missing or unreadable file, a key the node does not declare, or a bad value.

    """
    specs = NODES[node]
    known, given = {p.name for p in specs}, {}
    try:
        for section, params in params_files.sections(params_files.read(path), path, '/' + node):
            for name, value in params_files.flatten(params):
                if name in ROS_OWN or ('*' in str(section) and name in ALL and
                                       name not in known):
                    continue
                if name not in known:
                    raise ConfigError(f'{path}: unknown parameter {name!r} for node {node!r}')
                given[name] = value
    except params_files.ParamsFileError as err:
        raise ConfigError(str(err)) from None
    return validate(specs, complete(specs, {**given, **(overrides or {})}))


def check_given(specs, given, arm=None):
    """
    Check each value of `given` that names a parameter of `specs`, saying where it is.

    A value that rcl's merge of several files would hide must not pass either.

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The declarations to check against.
    given : iterable of (str, str, object)
        (where, dotted name, value) triples (`params_files.given`); names `specs` lacks are
        skipped.
    arm : arms.Arm, optional
        The arm in use; None: the source's.

    Raises
    ------
    param_schema.ConfigError
        A bad value (or an unreadable file), prefixed with where it is.

    """
    known = {p.name: p for p in specs}
    try:
        for where, name, value in given:
            reason = known[name].check(value, arm) if name in known else None
            if reason:
                raise ConfigError(f'{where}: {reason}')
    except params_files.ParamsFileError as err:
        raise ConfigError(str(err)) from None
