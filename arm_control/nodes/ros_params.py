"""
Declare a node's parameters from the core's tables and validate changes with the core.

The arm comes from the parameters or, with `robot: topic`, from the robot_description topic.
"""

import array
import sys

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String

from ..configure import arms, validation
from ..params import files, schema
from ..params.declarations import ROS_OWN


def _python(value):
    return list(value) if isinstance(value, (array.array, tuple)) else value


def _each(p):
    """Say the range of each element of a list p, as its additional constraints do."""
    if p.high is None:
        return f'each at least {p.low:g}'
    if p.low is None:
        return f'each at most {p.high:g}'
    return f'each from {p.low:g} to {p.high:g}'


def _descriptor(p, default):
    """
    Build the descriptor of p, whose default on the node's arm is `default`.

    A list's range is that of each element: in floating_point_range or integer_range too
    (rclpy and rclcpp check those on scalars only, and `ros2 param describe` shows them), and
    in the additional constraints.
    """
    extra, ranged = [], p.low is not None or p.high is not None
    if p.off is not None:
        extra.append(f'{p.off:g} (off) or from {p.low:g} to {p.high:g}')
    if p.one_of:
        extra.append('one of: ' + ', '.join(p.one_of))
    values = [f'{p.length} values'] if p.length else []
    if p.per_joint and isinstance(default, list):
        values = [f'{len(default)} values: ' + ('one per joint' if p.per_joint == 1 else
                                                f'{p.per_joint} per joint')]
    if isinstance(default, list) and ranged:
        values.append(_each(p))
    if values:
        extra.append(', '.join(values))
    d = ParameterDescriptor(description=p.description, read_only=p.read_only,
                            additional_constraints='; '.join(extra))
    element = default[0] if isinstance(default, list) and default else default
    if ranged and isinstance(element, float):
        d.floating_point_range = [FloatingPointRange(
            from_value=next(v for v in (p.off, p.low, -sys.float_info.max) if v is not None),
            to_value=p.high if p.high is not None else sys.float_info.max, step=0.0)]
    elif ranged and isinstance(element, int) and not isinstance(element, bool):
        d.integer_range = [IntegerRange(
            from_value=int(p.low) if p.low is not None else -2**63,
            to_value=int(p.high) if p.high is not None else 2**63 - 1, step=1)]
    return d


def _given(node, specs, values):
    """
    Collect the values the node's overrides (its params files and -p) give `specs`.

    `values` lists the command line's (`files.given`): one another node's in all of
    them (`validation.theirs`) is skipped. schema.ConfigError for any other key the
    node does not declare.
    """
    known, given = {p.name for p in specs}, {}
    theirs = ({v.name for v in values if validation.theirs(v, known)} -
              {v.name for v in values if not validation.theirs(v, known)})
    for name, override in node._parameter_overrides.items():
        if name in ROS_OWN or name.startswith('qos_overrides.') or name in theirs:
            continue
        if name not in known:
            raise schema.ConfigError(f'unknown parameter {name!r} for node '
                                     f'{node.get_name()!r}')
        given[name] = _python(override.value)
    return given


def declare(node, specs, on_change, start=None, check=None, description=None):
    """
    Declare `specs` on `node` with the values of its params files, checked by the core.

    The values are on the arm they name (`arms.arm_of`; the URDF text `description` of the
    robot_description topic instead, for `robot: topic`): a parameter the files do not give has
    its default on that arm (`validation.complete`). Every value the command line gives
    (sys.argv, as rclpy.init reads it), in each params file and section, is checked too: rcl's
    merge would hide a later file's value of another type (`files`); a `-p` that the
    node does not take (a later section naming the node outranks it, or it is another node's)
    is logged as a warning (`validation.unheeded`). The values are validated once, and what
    the checks built is the node's (`validation.build`). Runtime changes are refused with a
    reason unless `validation.change` accepts the whole new set (and `check`, if given);
    accepted ones call `on_change` with what that check built. A name the node has not
    declared is refused with rclpy's ParameterNotDeclaredException, which names it ('' too,
    which rclpy's own check lets through).

    Parameters
    ----------
    node : rclpy.node.Node
        The node to declare them on.
    specs : sequence of schema.Param
        The node's parameter table (`declarations`).
    on_change : callable
        Called as on_change(built) after an accepted change, with every parameter's value and
        what they build (`builders.Built`, as `declare` returns them).
    start : dict, optional
        Values by name that take precedence over the files' (an executable's own controller
        type).
    check : callable, optional
        A node's own check, check(built) of a `builders.Built`, that raises
        schema.ConfigError.
    description : str, optional
        The URDF text of the robot_description topic, for `robot: topic`.

    Returns
    -------
    builders.Built
        Every parameter's value (its `p`) and what they build.

    Raises
    ------
    schema.ConfigError
        Naming the first bad or unknown key.

    """
    try:
        line = files.given(sys.argv, node.get_fully_qualified_name())
    except files.ParamsFileError as err:
        raise schema.ConfigError(str(err)) from None
    given = {**_given(node, specs, line), **(start or {})}
    if description is not None:
        given['robot_description'] = description
    values = validation.complete(specs, given).to_dict()   # by dotted name, as ROS has them
    arm = arms.arm_of(schema.Params(values))
    validation.check_given(specs, line, arm)
    built = validation.build(specs, values)
    if check:
        check(built)
    node.declare_parameters('', [(p.name, values[p.name], _descriptor(p, arm.defaults[p.name]))
                                 for p in specs if p.name in values], ignore_override=True)
    for warning in validation.unheeded(specs, line):
        node.get_logger().warning(warning)

    def ours(params):
        """Pick the parameters of `specs` among those set; ROS's own (use_sim_time) are rclpy's."""
        return {p.name: _python(p.value) for p in params if p.name in values}

    def declared(params):
        """Refuse undeclared names as rclpy does, '' too (rclpy tests the names for truth)."""
        unknown = [p.name for p in params if not node.has_parameter(p.name)]
        if unknown:
            raise ParameterNotDeclaredException(unknown)
        return params

    accepted = {}   # id(params) -> what on_set built for them, which apply hands on

    def on_set(params):
        changed = ours(params)
        if not changed:
            return SetParametersResult(successful=True)
        try:
            new = validation.change(specs, schema.Params(values), changed)
            if check:
                check(new)
        except schema.ConfigError as err:
            return SetParametersResult(successful=False, reason=str(err))
        accepted[id(params)] = new      # rclpy gives apply the same list, right after
        return SetParametersResult(successful=True)

    def apply(params):
        changed = ours(params)
        if changed:
            values.update(changed)
            on_change(accepted.pop(id(params)))

    node.add_pre_set_parameters_callback(declared)
    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(apply)
    return built


class Robot:
    """
    Give a node its arm, from its parameters or the robot_description topic.

    From its parameters, at once: `start(None)` is called from here
    (a schema.ConfigError from it goes to the caller). With `robot: topic` (and no
    robot_description) from the robot_description topic, as Jazzy's controller_manager takes
    it: std_msgs/String, transient local, so that robot_state_publisher's latched URDF reaches
    a node started after it; `start(text)` at each URDF until one is taken. A URDF it refuses
    (schema.ConfigError) is logged with the reason and the node goes on waiting, commanding
    nothing (`refused` counts them); one that comes after the arm is taken is ignored (the
    robot is read-only).

    Loading a URDF captures file descriptor 2 for the millisecond urdfdom takes
    (`urdf`): what another thread writes to stderr meanwhile is lost.

    Parameters
    ----------
    node : rclpy.node.Node
        The node; its parameter overrides say where the arm comes from.
    start : callable
        Called as start(description) with the URDF text taken, None for the parameters' arm.

    Attributes
    ----------
    taken : str or None
        The URDF text taken ('' for the parameters' arm); None while waiting.
    refused : int
        The URDFs refused.

    """

    def __init__(self, node, start):
        self.node, self.start, self.taken, self.refused = node, start, None, 0
        given = {k: node._parameter_overrides[k].value for k in ('robot', 'robot_description')
                 if k in node._parameter_overrides}
        if given.get('robot') != 'topic' or given.get('robot_description'):
            self.taken = ''
            start(None)
            return
        self.node.create_subscription(String, 'robot_description', self.on_description,
                                      QoSProfile(depth=1,
                                                 durability=DurabilityPolicy.TRANSIENT_LOCAL))
        topic = node.resolve_topic_name('robot_description')
        node.get_logger().info(f'waiting for the URDF on {topic} (robot: topic)')

    def on_description(self, msg):
        """
        Take a URDF from the robot_description topic, unless one was taken.

        Parameters
        ----------
        msg : std_msgs.msg.String
            The URDF text.

        """
        if self.taken is not None:
            if msg.data != self.taken:
                self.node.get_logger().warning('a new robot_description ignored: the robot is '
                                               'read-only once running (restart the node)')
            return
        try:
            self.start(msg.data)
        except schema.ConfigError as err:
            self.refused += 1
            self.node.get_logger().error(f'robot_description refused, still waiting: {err}')
            return
        self.taken = msg.data
