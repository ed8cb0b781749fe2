"""
Complete, validate, change and load a node's parameter values from the tables (`declarations`).

A node's values are completed with the defaults of the arm they name, validated one by one and
as a whole, changed at runtime, and read from ROS 2 params files the way rcl reads them. The
checks of the set as a whole build what the values describe (`builders.Built`) and check what
was built, which `build` gives to the node or the run that uses it.

A params file is the ROS 2 format: node name (or `/**`) -> `ros__parameters` -> nested maps,
which become dotted names (`pd.wn`).
"""

import copy
import re

from . import builders
from ..params import files
from .. import robots
from ..sim import step_check
from .arms import arm_of, source_arm
from ..params.declarations import ALL, NODES, ROS_OWN
from ..params.schema import ConfigError, Params


def complete(specs, given):
    """
    Fill in every parameter of `specs`: those `given`, the others at their default.

    The defaults are those of the arm that `given` names (`arm_of`); a URDF arm gets none of the
    closed-form parameters. The values are not validated (`validate` does that).

    Parameters
    ----------
    specs : iterable of schema.Param
        The node's declarations (`declarations.NODES[node]`).
    given : dict
        {dotted name: value} set so far.

    Returns
    -------
    schema.Params
        Every parameter of `specs` that the arm has, `given` over the defaults.

    """
    arm = arm_of(Params(given))
    values = {p.name: copy.deepcopy(arm.defaults[p.name]) for p in specs
              if arm.closed_form or not p.closed_form}
    values.update(given)
    return Params(values)


def build(specs, values):
    """
    Check every value on the arm the values name (`arm_of`), then build and check the set whole.

    The checks of the whole set build the model, the controller's laws, the reference and the
    plant, as far as the parameters present call for them, and check those: the controller's
    design and stability, the plant's step at `rate_hz`.

    Parameters
    ----------
    specs : iterable of schema.Param
        The node's declarations (`declarations.NODES[node]`).
    values : dict or schema.Params
        {dotted name: value} to check.

    Returns
    -------
    builders.Built
        The values (its `p`) and what the checks built from them, to be used as it is.

    Raises
    ------
    schema.ConfigError
        An unknown parameter or a bad value, naming the parameter (and the joint of a
        per-joint one), or a set that fails as a whole, naming the parameters that check reads.

    Examples
    --------
    >>> from arm_control.params.declarations import NODES
    >>> from arm_control.configure.validation import build, change, complete
    >>> built = build(NODES['controller'], complete(NODES['controller'], {'type': 'pid'}))
    >>> built.p.type, built.p.pd.wn, type(built.law).__name__
    ('pid', [12.0, 12.0], 'PID')
    >>> change(NODES['controller'], built.p, {'pd.wn': [-1.0, 12.0]})
    Traceback (most recent call last):
        ...
    arm_control.params.schema.ConfigError: pd.wn: -1.0 is below its minimum 1e-09 (joint1)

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
    built = builders.Built(p)
    for reads, check in _whole_checks(built):
        try:
            check()
        except (ValueError, ArithmeticError) as err:
            raise ConfigError(_naming(str(err), reads, known)) from None
    return built


def validate(specs, values):
    """
    Check the values as `build` does, for a caller that needs only the values.

    Parameters
    ----------
    specs : iterable of schema.Param
        The node's declarations (`declarations.NODES[node]`).
    values : dict or schema.Params
        {dotted name: value} to check.

    Returns
    -------
    schema.Params
        The values, so `p = validate(specs, values)` reads as an assignment.

    Raises
    ------
    schema.ConfigError
        As `build`.

    """
    return build(specs, values).p


def change(specs, values, new):
    """
    Set the parameters `new` in `values`, validate and build the result, as a runtime change is.

    Parameters
    ----------
    specs : iterable of schema.Param
        The node's declarations.
    values : schema.Params
        The node's current values.
    new : dict
        {dotted name: value} to set.

    Returns
    -------
    builders.Built
        `values` with `new` set, validated (`build`), and what they build.

    Raises
    ------
    schema.ConfigError
        As `build`; a reason that names none of the parameters of `new` is prefixed with
        their names.

    """
    try:
        return build(specs, values.replace(new))
    except ConfigError as err:
        raise ConfigError(_naming(str(err), ', '.join(new), new)) from None


def _naming(reason, names, params):
    """Give `reason` as it is if it names one of `params`, else prefixed with `names`."""
    named = any(re.search(rf'(?<![\w.]){re.escape(p)}(?!\w)', reason) for p in params)
    return reason if named else f'{names}: {reason}'


def _whole_checks(built):
    """
    Yield the checks of the set as a whole that the parameters present call for.

    Each is (the parameters it reads, the check), on the parts of `built`.
    """
    p = built.p
    if 'robot' in p:
        yield 'arm.*', lambda: built.model
    if 'type' in p:
        yield 'type, torque_limit, pd.*, pid.ki, ctc.*, motor.*', lambda: \
            builders.check_controller(built)
    if 'kind' in p:
        yield 'kind, step.*, sine.*, waypoints.*, trajectory.file', lambda: built.trajectory
    if getattr(p, 'publish_robot_description', False) and p.robot == 'topic':
        yield 'publish_robot_description', _no_echo
    if 'rate_hz' in p:
        yield 'rate_hz, substeps, arm.*, motor.*, backlash.*, sensor.*', lambda: \
            step_check.check_step(built.plant, 1.0 / p.rate_hz)


def _no_echo():
    raise ValueError('publish_robot_description: the plant takes its URDF from the '
                     'robot_description topic (robot: topic); it cannot publish it there too')


def read(path, node, overrides=None):
    """
    Read a ROS 2 params file for node `node` the way rcl does, completed but not validated.

    The sections that match the node (`/**`, patterns, its own) are merged in rcl's order
    (`files.given`); then the values `overrides` (the command line's) over them. A value
    that is another node's (`theirs`) is skipped, as are ROS's own parameters (use_sim_time).

    Parameters
    ----------
    path : str or os.PathLike or None
        The params file (YAML); None for none (the defaults).
    node : str
        The node's name: 'plant', 'controller', 'reference' or 'recorder'.
    overrides : dict, optional
        {dotted name: value} set over the file's.

    Returns
    -------
    schema.Params
        Every parameter of that node, its defaults on the arm the file names for those not
        in the file (`complete`), to be validated (`build`, `validate`).

    Raises
    ------
    schema.ConfigError
        A missing or unreadable file, or a key the node does not declare.

    """
    specs = NODES[node]
    known, given = {p.name for p in specs}, {}
    try:
        values = [] if path is None else files.given(
            ['--ros-args', '--params-file', str(path)], '/' + node)
    except files.ParamsFileError as err:
        raise ConfigError(str(err)) from None
    for v in values:
        if v.name in ROS_OWN or theirs(v, known):
            continue
        if v.name not in known:
            raise ConfigError(f'{path}: unknown parameter {v.name!r} for node {node!r}')
        given[v.name] = v.value
    return complete(specs, {**given, **(overrides or {})})


def load(path, node, overrides=None):
    """
    Read a ROS 2 params file for node `node` the way rcl does (`read`), and validate the result.

    Parameters
    ----------
    path : str or os.PathLike or None
        The params file (YAML); None for none (the defaults).
    node : str
        The node's name: 'plant', 'controller', 'reference' or 'recorder'.
    overrides : dict, optional
        {dotted name: value} set over the file's.

    Returns
    -------
    schema.Params
        Every parameter of that node, its defaults on the arm the file names for those not
        in the file (`complete`), validated.

    Raises
    ------
    schema.ConfigError
        A missing or unreadable file, a key the node does not declare, or a bad value.

    """
    return validate(NODES[node], read(path, node, overrides))


def theirs(value, known):
    """
    Tell whether a params-file value is another node's, which a node skips.

    It is when every node gets it (a `/**` or other wildcard section, or `-p`) and names a
    parameter that some node declares but not this one: one config/arm.yaml, all under
    `/**`, serves every node.

    Parameters
    ----------
    value : files.Value
        The value.
    known : set of str
        The names the node declares.

    Returns
    -------
    bool
        True to skip it; a value of the node's own section, or one no node declares, is the
        node's (to refuse if it does not declare it).

    """
    return value.shared and value.name in ALL and value.name not in known


def unheeded(specs, values):
    """
    Say which `-p` values a node does not take, and why.

    A `-p` is rcl's `/**`: a later section naming the node (a second params file's `plant:`)
    wins over it, and a parameter of another node is not this one's.

    Parameters
    ----------
    specs : iterable of schema.Param
        The node's declarations.
    values : sequence of files.Value
        Every value its command line gives it, in rcl's precedence (`files.given`).

    Returns
    -------
    list of str
        One line per such `-p`, naming it and what the node does instead.

    Examples
    --------
    >>> from arm_control.params.files import Value
    >>> unheeded(NODES['plant'], [Value('-p type:=ctc', None, 'type', 'ctc')])
    ['-p type:=ctc ignored: type is not a parameter of this node']

    """
    known, last = {p.name: p for p in specs}, {v.name: v for v in values}
    out = []
    for v in values:
        winner = last[v.name]
        if v.section is not None or (winner.section is None and winner is not v):
            continue        # not a -p, or one a later -p of its name replaces
        if v.name not in known:
            if v.name in ALL:
                out.append(f'{v.where} ignored: {v.name} is not a parameter of this node')
        elif winner is not v:
            out.append(f'{v.where} has no effect: {winner.where} gives {v.name} = '
                       f'{winner.value!r}, and rcl gives that section precedence over -p (a '
                       f'/** value); set it in a params file after that one' +
                       ('' if known[v.name].read_only else ', or by ros2 param set'))
    return out


def check_given(specs, given, arm=None):
    """
    Check each value of `given` that names a parameter of `specs`, saying where it is.

    A value that rcl's merge of several files would hide must not pass either.

    Parameters
    ----------
    specs : iterable of schema.Param
        The declarations to check against.
    given : iterable of files.Value
        The values and where they are (`files.given`); names `specs` lacks are
        skipped.
    arm : arms.Arm, optional
        The arm in use; None: the source's.

    Raises
    ------
    schema.ConfigError
        A bad value, prefixed with where it is.

    """
    known, arm = {p.name: p for p in specs}, arm or source_arm()
    for v in given:
        reason = known[v.name].check(v.value, arm) if v.name in known else None
        if reason:
            raise ConfigError(f'{v.where}: {reason}')
