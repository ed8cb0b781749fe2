"""
A node's parameter values from the tables (`param_table`): completed with the defaults of the
arm they name, validated one by one and as a whole, changed at runtime, and read from ROS 2
params files the way rcl reads them.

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
    Every parameter of `specs`: those `given`, the others at their default on the arm that
    `given` ({dotted name: value}) names (`arm_of`), as `Params`. Not validated.
    """
    arm = arm_of(Params(given))
    values = {p.name: copy.deepcopy(arm.defaults[p.name]) for p in specs
              if arm.closed_form or not p.closed_form}
    values.update(given)
    return Params(values)


def validate(specs, values):
    """
    Check every value on the arm the values name (`arm_of`) and then the whole set (model,
    design stability, the plant's step); raise ConfigError naming the parameter, or the
    parameters a check of the whole set reads.

    `values` is {dotted name: value} or `Params`; returns them as `Params`, so
    `p = validate(specs, values)` reads as an assignment.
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
    `values` (`Params`) with the parameters `new` ({dotted name: value}) set, validated: what a
    runtime change is checked with. A refusal names the parameters of `new` when its reason
    names none of them.
    """
    try:
        return validate(specs, values.replace(new))
    except ConfigError as err:
        raise ConfigError(_naming(str(err), ', '.join(new), new)) from None


def _naming(reason, names, params):
    """`reason` as it is if it names one of `params`, else prefixed with `names`."""
    named = any(re.search(rf'(?<![\w.]){re.escape(p)}(?!\w)', reason) for p in params)
    return reason if named else f'{names}: {reason}'


def _whole_checks(p):
    """The checks of the set as a whole that the parameters present call for: (the
    parameters each reads, the check)."""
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
    Read a ROS 2 params file the way rcl does for node `node`: `/**` (and other patterns that
    match it) first, then `node`; then the values `overrides` (the command line's) over them.

    Returns every parameter of that node (its defaults on the arm the file names for those not
    in the file, `complete`). Raises ConfigError for a missing or unreadable file, a key no node
    declares, or a bad value.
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
    Check each (where, name, value) of `given` (`params_files.given`) that names a parameter
    of `specs` on `arm` (None: the source's): a value that rcl's merge of several files would
    hide must not pass either. Raises ConfigError saying where the value is.
    """
    known = {p.name: p for p in specs}
    try:
        for where, name, value in given:
            reason = known[name].check(value, arm) if name in known else None
            if reason:
                raise ConfigError(f'{where}: {reason}')
    except params_files.ParamsFileError as err:
        raise ConfigError(str(err)) from None
