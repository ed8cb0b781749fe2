"""
The checks of a URDF that need its XML (`urdf.UrdfModel` reads the dynamics with Pinocchio).

Well formed, a <robot> root, a fixed base and known joint types; urdfdom's own reason when it
refuses one; and the attributes of a joint's children Pinocchio does not keep (a mimic joint's
damping, friction and limits).
"""

import os
import tempfile
import xml.etree.ElementTree as ET
from contextlib import contextmanager

JOINT_TYPES = ('revolute', 'continuous', 'prismatic', 'fixed')


class UrdfError(ValueError):
    """A URDF that is not an arm this package simulates; the message is one line."""


def local_tag(tag):
    """
    Give an element's tag without its XML namespace.

    Parameters
    ----------
    tag : str or object
        The element's tag (a comment's or processing instruction's is not a str).

    Returns
    -------
    str
        The local name; '' for an element that is not a tag.

    """
    return tag.rsplit('}', 1)[-1] if isinstance(tag, str) else ''


@contextmanager
def stderr_captured():
    """
    Send file descriptor 2 to a temporary file meanwhile.

    urdfdom reports why a URDF does not parse through console_bridge on stderr (the Python
    exception only says "not a valid URDF"): its reason goes into the one-line error instead.

    Yields
    ------
    callable
        A function of no argument that returns what was written to stderr so far (str).

    """
    with tempfile.TemporaryFile() as captured:
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            yield lambda: (captured.seek(0), captured.read().decode(errors='replace'))[1]
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def urdfdom_reason(log):
    """
    Find the first error urdfdom logged.

    Parameters
    ----------
    log : str
        What urdfdom wrote to stderr.

    Returns
    -------
    str or None
        The error without console_bridge's 'Error:' and source line; None if it logged none.

    """
    for line in log.splitlines():
        if line.strip().startswith('Error:'):
            return line.strip()[len('Error:'):].strip()
    return None


def joints_of(text, source):
    """
    Check the XML of a URDF and give its joints.

    The checks that need the XML itself: well formed, a <robot> root, no floating or planar
    joint, known joint types (`JOINT_TYPES`).

    Parameters
    ----------
    text : str
        The URDF.
    source : str
        How the URDF is named in error messages.

    Returns
    -------
    dict of str to xml.etree.ElementTree.Element
        The <joint> elements by name.

    Raises
    ------
    UrdfError
        One line naming what is wrong.

    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise UrdfError(f'{source}: not well-formed XML ({err})') from None
    if local_tag(root.tag) != 'robot':
        raise UrdfError(f'{source}: the root element is <{local_tag(root.tag)}>, a URDF has '
                        f'<robot>')
    joints = {}
    for joint in root:
        if local_tag(joint.tag) != 'joint':
            continue
        name, kind = joint.get('name'), joint.get('type')
        if kind in ('floating', 'planar'):
            raise UrdfError(f'{source}: joint {name!r} is {kind}: only a fixed base is '
                            f'simulated (revolute, continuous, prismatic and fixed joints)')
        if kind not in JOINT_TYPES:
            raise UrdfError(f'{source}: joint {name!r} has type {kind!r}, not one of '
                            f'{", ".join(JOINT_TYPES)}')
        joints[name] = joint
    return joints


def attribute(element, tag, name, default):
    """
    Read a float attribute of a child of an element.

    Parameters
    ----------
    element : xml.etree.ElementTree.Element
        The parent, e.g. a <joint>.
    tag : str
        The child's tag, e.g. 'dynamics'.
    name : str
        The attribute, e.g. 'damping'.
    default : float
        The value when the child or its attribute is missing.

    Returns
    -------
    float
        The attribute's value (in the URDF's units: m, kg, N m, rad).

    """
    child = next((c for c in element if local_tag(c.tag) == tag), None)
    value = None if child is None else child.get(name)
    return default if value is None else float(value)     # urdfdom has checked it is a number
