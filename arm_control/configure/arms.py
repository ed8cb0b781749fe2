"""
Find the arm a set of parameters names (`robot`, `robot_description`), and its defaults.

The arm is the source's closed form or a URDF's model, with every parameter's default on it.
"""

import functools
from dataclasses import dataclass

import numpy as np

from .. import robots
from ..params.declarations import ALL
from ..params.schema import ConfigError


@dataclass(frozen=True, eq=False)
class Arm:
    """
    Describe the arm a set of parameters names (`robot`, `robot_description`).

    Parameters
    ----------
    name : str
        How messages name the arm: "the source's arm", a shipped arm, a URDF file's path, or
        '<model name> (robot_description)'.
    defaults : dict
        {dotted name: value}, the default of every parameter on this arm.
    model : urdf.UrdfModel, optional
        The URDF's model; None: the closed form of the source's arm (`closed_form.ArmModel`, built
        from the arm.* parameters).
    urdf : str, optional
        The URDF text of a URDF arm; None for the source's arm.

    """

    name: str
    defaults: dict
    model: object = None
    urdf: str = None        # the URDF text of a URDF arm

    @property
    def closed_form(self):
        """Whether this is the source's closed-form arm (no URDF model)."""
        return self.model is None

    @property
    def mimic(self):
        """(joint, the joint it follows, multiplier, offset) of each mimic joint of the URDF."""
        return () if self.model is None else self.model.mimic


@functools.lru_cache(maxsize=1)
def source_arm():
    """
    Give the source's arm: its closed form with the tables' defaults.

    Returns
    -------
    Arm
        The same object at every call.

    """
    return Arm("the source's arm", {name: p.default for name, p in ALL.items()})


def arm_of(p):
    """
    Find the arm the parameters `p` name: `robot_description` if set, else `robot`.

    Parameters
    ----------
    p : schema.Params
        Parameters holding `robot` (the source's arm, a shipped arm or a URDF file) and
        `robot_description` (URDF text, '' for none); the source's arm if `p` has neither.

    Returns
    -------
    Arm
        The arm, a URDF's cached by its name and text.

    Raises
    ------
    schema.ConfigError
        A bad value, `robot: topic` (no node to take the URDF from), or a URDF that cannot be
        read or used, naming the parameter and the reason.

    """
    robot, text = getattr(p, 'robot', robots.SOURCE), getattr(p, 'robot_description', '')
    for name, value in (('robot', robot), ('robot_description', text)):
        reason = ALL[name].check(value, source_arm())
        if reason:
            raise ConfigError(reason)
    if text:
        return _urdf_arm('robot_description', text)
    if robot == robots.SOURCE:
        return source_arm()
    if robot == 'topic':
        raise ConfigError('robot: topic is the URDF a node takes from the robot_description '
                          'topic; without a node, give a shipped arm, a URDF file or '
                          'robot_description')
    if robot in robots.ARMS:
        return _urdf_arm(robot, robots.urdf(robot))
    try:
        with open(robot, encoding='utf-8') as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as err:
        why = getattr(err, 'strerror', None) or 'not UTF-8 text'
        raise ConfigError(f'robot: {robot!r} is neither a shipped arm ({", ".join(robots.ARMS)}) '
                          f'nor a URDF file it can read ({why})') from None
    return _urdf_arm(robot, text)


@functools.lru_cache(maxsize=16)
def _urdf_arm(name, text):
    """Build the arm of a URDF (cached: a node checks its parameters at every change)."""
    from ..model.urdf import UrdfModel
    try:
        model = UrdfModel(text, source=name)
    except ValueError as err:   # named by its source: a path, a shipped arm, robot_description
        raise ConfigError(str(err) if name == 'robot_description' else f'robot: {err}') from None
    shipped = robots.shipped(text) or name
    if name == 'robot_description':
        name = f'{model.name} (robot_description)'
    return Arm(name, _urdf_defaults(shipped, model), model, text)


def _urdf_defaults(name, model):
    """
    Give every parameter's default on a URDF arm.

    The defaults are the figures the URDF holds (joints, friction, torque limits), the design
    of `robots.default_design` (a shipped arm's own, whatever channel its URDF came by; the
    generic one for another URDF) at the arm's home pose, and references about home, as the
    source's are about its home, q = 0: each stays within the joints' limits less their margin
    (`robots.inner_limits`), so that none puts a joint at a stop. A step goes 1 rad (1 m on a
    prismatic joint) up from home, stopping at the margin, or down where that goes further;
    the waypoints go there and back; a sine is about home, its amplitude at most 1 and at most
    the room from home to the margin on either side. Any other per-joint list has the source's
    first value on every joint (a two-per-joint list: its first and last values).
    """
    n, (lower, upper) = model.n, robots.inner_limits(model)
    design = robots.default_design(name, model)
    home = np.asarray(design['initial_position'])
    up, down = np.minimum(home + 1.0, upper), np.maximum(home - 1.0, lower)
    target = np.where(up - home >= home - down - 1e-12, up, down)     # a tie goes up
    room = np.clip(np.minimum(home - lower, upper - home), 0.0, 1.0)

    out = {}
    for p_name, p in ALL.items():
        out[p_name] = p.default
        if p.per_joint and isinstance(p.default, list):
            out[p_name] = [p.default[0]] * n + ([p.default[-1]] * n if p.per_joint == 2 else [])
    out.update(design)
    out.update({
        'joints': list(model.joint_names), 'arm.b': model.b.tolist(),
        'arm.fc': model.fc.tolist(), 'arm.tau_max': model.tau_max.tolist(),
        'step.target': target.tolist(), 'sine.offset': home.tolist(),
        'sine.amplitude': room.tolist(), 'waypoints.positions': target.tolist() + home.tolist()})
    return out
