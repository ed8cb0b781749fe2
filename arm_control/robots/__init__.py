"""
The arms shipped with the package and the default design of each.

Each is a URDF file of this folder with the sources of its figures in a comment; its design has
the gains under which PD+G and CTC hold a pose and track on it.

- source_2dof: the source's arm, the URDF `ArmModel().urdf()` prints (its model is the closed
  form, `closed_form.ArmModel`);
- planar_3dof: a 3-DOF planar arm in the vertical plane;
- ur5_like: a 6-DOF arm in the proportions of a UR5 (UR's DH lengths, link masses and torque
  limits; link inertias of uniform cylinders).

`load` names a robot the way the `robot` parameter does: a shipped arm's name or a URDF file's
path. ur5_like_poses.yaml is the JointTrajectory the demo moves ur5_like through (`path`).
setup.py installs the files with the package and into share/arm_control/robots.
"""

import functools
import os
import xml.etree.ElementTree as ET
from importlib import resources

import numpy as np

ARMS = ('source_2dof', 'planar_3dof', 'ur5_like')
SOURCE = 'source_2dof'      # the default arm

# Per arm: the pose it starts at and holds (rad), eq. 38's zeta and wn per joint (Jp: None takes
# the diagonal of D at `home`, `design.joint_inertias`), PID's Ki (None: Jp wn^3 / 10, a
# twentieth of the largest Ki that Routh's criterion lets eq. 39 have with eq. 38's gains, 2 zeta
# Jp wn^3), the pair of CTC poles of eq. 46 every joint gets (ctc.poles holds it n times: the 2n
# eigenvalues of A - B K, which place makes each joint's own), and CTC's Ki. The source's arm
# has the source's figures; on the others CTC's poles (-8, -16) with Ki = 100 put the outer
# loop's poles at -16.7, -6.4 and -0.94 (the integrator takes a model error out in about 1 s).
DESIGNS = {
    'source_2dof': dict(home=(0.0, 0.0), zeta=(1.0, 1.0), wn=(12.0, 12.0), Jp=(0.0263, 0.0236),
                        pid_ki=(4.0, 4.0), ctc_poles=(-4.0, -9.0), ctc_ki=(0.6, 0.6)),
    'planar_3dof': dict(home=(0.5, 0.5, 0.5), zeta=(1.0,) * 3, wn=(15.0,) * 3, Jp=None,
                        pid_ki=None, ctc_poles=(-8.0, -16.0), ctc_ki=(100.0,) * 3),
    'ur5_like': dict(home=(0.0, -1.2, 1.2, -1.5, -1.5, 0.0), zeta=(1.0,) * 6,
                     wn=(15.0,) * 6, Jp=None, pid_ki=None, ctc_poles=(-8.0, -16.0),
                     ctc_ki=(100.0,) * 6),
}


# The defaults keep each joint this share of its range inside its position limits
MARGIN = 0.1


def inner_limits(model):
    """
    Give the range a URDF arm's default poses keep within: its limits less a margin.

    The margin is MARGIN of each joint's range, so a default never puts a joint at a stop
    (`joint_limits`); a joint without limits (continuous) has none.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm, with its `position_limits`.

    Returns
    -------
    tuple of ndarray, shape (n,)
        (lower, upper) (rad, or m for a prismatic joint); -inf and inf for a continuous joint.

    """
    lower, upper = model.position_limits
    span = upper - lower
    margin = np.where(np.isfinite(span), MARGIN * span, 0.0)   # none on a continuous joint
    return lower + margin, upper - margin


def generic_design(model):
    """
    Give the design of an arm of no shipped name (a URDF of one's own).

    That of the shipped n-joint arms on each of its joints, from its home pose: the URDF's zero
    pose (q = 0) on each joint where that lies within the joint's limits less their margin
    (`inner_limits`), else the middle of its range (its limit, if unbounded on the other side).
    A starting point to tune, not a design checked on that arm.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.

    Returns
    -------
    dict
        As an entry of DESIGNS: home (rad), zeta, wn (rad/s), Jp (None: D's diagonal at home),
        pid_ki (None), ctc_poles (1/s), ctc_ki (1/s^3).

    """
    n, (lower, upper) = model.n, inner_limits(model)
    home = np.clip(0.0, lower, upper)             # 0, or the limit nearest it
    outside = (home != 0.0) & np.isfinite(lower) & np.isfinite(upper)
    home[outside] = (lower[outside] + upper[outside]) / 2     # (inf - inf gave a NaN warning)
    return dict(home=tuple(home.tolist()), zeta=(1.0,) * n,
                wn=(15.0,) * n, Jp=None, pid_ki=None, ctc_poles=(-8.0, -16.0),
                ctc_ki=(100.0,) * n)


def urdf(name):
    """
    Read the URDF of a shipped arm.

    Parameters
    ----------
    name : str
        One of ARMS.

    Returns
    -------
    str
        The URDF text.

    Examples
    --------
    >>> [name for name in ARMS if '<robot' in urdf(name)] == list(ARMS)
    True

    """
    if name not in ARMS:
        raise ValueError(f'no shipped arm {name!r}; the arms are {", ".join(ARMS)}')
    return (resources.files(__name__) / f'{name}.urdf').read_text(encoding='utf-8')


def shipped(text):
    """
    Name the shipped arm whose URDF a text is, comments and whitespace aside.

    As the plant publishes the source's arm, without its file's comment.

    Parameters
    ----------
    text : str
        A URDF.

    Returns
    -------
    str or None
        The arm's name, or None.

    """
    mine = _canonical(text)
    return next((name for name in ARMS if _canonical(urdf(name)) == mine), None)


@functools.lru_cache(maxsize=8)
def _canonical(text):
    """Give the canonical XML of a text, without whitespace and comments (None if not XML)."""
    try:
        return ET.canonicalize(text, strip_text=True)
    except ET.ParseError:
        return None


def path(name):
    """
    Give the path of a file of this folder.

    Parameters
    ----------
    name : str
        The file's name (a URDF, or the demo's trajectory).

    Returns
    -------
    str
        Its path.

    """
    return str(resources.files(__name__) / name)


def load(robot, g=9.81):
    """
    Load the model of a robot.

    The source's arm is the closed form (`closed_form.ArmModel`, the oracle its URDF is checked
    against and the batched path); every other arm is a `urdf.UrdfModel`.

    Parameters
    ----------
    robot : str
        The name of a shipped arm, or the path of a URDF file.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    model.ArmModel or urdf.UrdfModel
        The arm.

    Raises
    ------
    urdf.UrdfError
        A ValueError with one line.

    Examples
    --------
    >>> load('source_2dof').n, load('ur5_like').n
    (2, 6)

    """
    if robot == 'source_2dof':
        from ..model.closed_form import ArmModel
        return ArmModel(g=g)
    from ..model.urdf_xml import UrdfError
    from ..model.urdf import UrdfModel
    if robot in ARMS:
        return UrdfModel(urdf(robot), g, source=f'the shipped arm {robot}')
    if not os.path.isfile(robot):
        raise UrdfError(f'robot {robot!r} is neither a shipped arm ({", ".join(ARMS)}) nor a '
                        f'URDF file')
    return UrdfModel.from_file(robot, g)


def default_design(name, model=None):
    """
    Give the default controller design of an arm as the controller's parameters.

    Parameters
    ----------
    name : str
        A shipped arm (`generic_design` for another name: a URDF file's).
    model : model.ArmModel or urdf.UrdfModel, optional
        The arm's model, loaded if not given (for Jp at home).

    Returns
    -------
    dict
        Lists of one value per joint: initial_position (rad), pd.zeta, pd.wn (rad/s), pd.Jp
        (kg m^2), pid.ki (N m/(rad s)), ctc.poles (1/s, 2n), ctc.ki (1/s^3), torque_limit
        (N m, the URDF's effort limits).

    """
    from ..control.design import joint_inertias
    model = load(name) if model is None else model
    d = DESIGNS[name] if name in DESIGNS else generic_design(model)
    n, (first, second) = model.n, d['ctc_poles']
    Jp = joint_inertias(model, d['home']) if d['Jp'] is None else np.asarray(d['Jp'], float)
    ki = Jp * np.asarray(d['wn']) ** 3 / 10 if d['pid_ki'] is None else d['pid_ki']
    return {
        'initial_position': list(d['home']), 'pd.zeta': list(d['zeta']), 'pd.wn': list(d['wn']),
        'pd.Jp': Jp.tolist(), 'pid.ki': list(np.asarray(ki, float).tolist()),
        'ctc.poles': [first] * n + [second] * n, 'ctc.ki': list(d['ctc_ki']),
        'torque_limit': np.broadcast_to(model.torque_limit, (n,)).tolist(),
    }
