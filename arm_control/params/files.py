"""
ROS 2 params files and `-p` values read the way rcl reads them, without rclpy.

A params file maps node names to `ros__parameters`; nested maps become dotted names (`pd.wn`).
A node name may be `/**` (every node), a fully qualified name (`/controller`, `controller`) or
a pattern of them (`/**/controller`, `/arm/*`).

`given` lists every value a node's command line gives it, in rcl's order of precedence. rcl
keeps one entry per section key (`/**`, `plant` and `/plant` are three), in the order the keys
first appear on the command line, files and `-p` (whose key is `/**`) alike; an entry's values
are merged in command-line order, and the node takes the entries that match its name one after
the other, a later one's values over an earlier one's. So a `-p` after a file overrides the
file's `/**` values, but not those of a section naming the node that comes after the file's
`/**`, as a node's section usually does.

A later value of another type than an earlier one is lost besides: rcl's parser sets the
variant's field of the new type and leaves the old one, and rclpy reads the first field set in
the order bool, integer, double, string, arrays. So `torque_limit: [1.0, 2.0]` or `abc` after
arm.yaml's 1.18 reaches the node as 1.18; the node checks what `given` lists to see it.
"""

import re
from typing import NamedTuple

import yaml

from ..messages.ros_yaml import Loader

WILDCARD = '/**'    # the section key rcl gives a -p value


class Value(NamedTuple):
    """
    One value a command line gives a node.

    Attributes
    ----------
    where : str
        The file and section, or the -p argument, for messages.
    section : str or None
        The section's key; None for a -p value (which rcl keeps under WILDCARD).
    name : str
        The parameter's dotted name.
    value : object
        Its value as YAML reads it.

    """

    where: str
    section: object
    name: str
    value: object

    @property
    def shared(self):
        """Whether the value is every node's: a -p, or under a section with a wildcard."""
        return self.section is None or '*' in str(self.section)


class ParamsFileError(ValueError):
    """A params file or value that cannot be read; the message names the file or value."""


def flatten(tree, prefix=''):
    """
    Walk the leaves of a ros__parameters map, nested maps as dotted names.

    Parameters
    ----------
    tree : dict
        The map.
    prefix : str, optional
        The dotted name of the map itself, with its trailing '.'.

    Yields
    ------
    name : str
        The dotted name of a leaf.
    value : object
        Its value.

    Examples
    --------
    >>> list(flatten({'pd': {'wn': 12.0, 'zeta': 1.0}, 'type': 'pd'}))
    [('pd.wn', 12.0), ('pd.zeta', 1.0), ('type', 'pd')]

    """
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from flatten(value, f'{prefix}{key}.')
        else:
            yield f'{prefix}{key}', value


def read(path):
    """
    Read a params file as rcl does (1e-3 a float).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    dict
        Its map of node names to sections.

    Raises
    ------
    ParamsFileError
        A missing, unreadable, non-YAML or non-map file.

    """
    try:
        with open(path) as f:
            tree = yaml.load(f, Loader=Loader)
    except OSError as err:
        raise ParamsFileError(f'cannot read params file {path}: {err.strerror}') from None
    except UnicodeDecodeError:
        raise ParamsFileError(f'{path} is not UTF-8 text') from None
    except yaml.YAMLError as err:
        raise ParamsFileError(f'{path} is not valid YAML: {str(err).splitlines()[0]}') from None
    if not isinstance(tree, dict):
        raise ParamsFileError(f'{path}: expected a map of node names to ros__parameters')
    return tree


def _pattern(section):
    """Compile the node names a section's key matches (rcl's wildcards) as a pattern."""
    tokens = str(section).lstrip('/').split('/')
    parts = ['(/[^/]+)*' if t == '**' else '/' + re.escape(t).replace(r'\*', '[^/]*')
             for t in tokens]
    return re.compile(''.join(parts))


def sections(tree, path, fqn):
    """
    Give the sections of a params file that apply to a node, in the file's order.

    Parameters
    ----------
    tree : dict
        The file's map (`read`).
    path : str
        The file, for error messages.
    fqn : str
        The node's fully qualified name ('/controller').

    Yields
    ------
    section : str
        The section's key.
    params : dict
        Its ros__parameters map.

    Raises
    ------
    ParamsFileError
        A matching section with no ros__parameters map.

    """
    for key, entry in tree.items():
        if not _pattern(key).fullmatch(fqn):
            continue
        if not isinstance(entry, dict) or not isinstance(entry.get('ros__parameters', 0),
                                                         (dict, type(None))):
            raise ParamsFileError(f'{path}: section {key!r} has no ros__parameters map')
        yield key, entry['ros__parameters'] or {}


def value_of(text):
    """
    Read one value as rcl reads `-p NAME:=VALUE`: YAML, 1e-3 a float; text that is not YAML.

    Parameters
    ----------
    text : str
        The value as written.

    Returns
    -------
    object
        The value (float, int, bool, str or a list of them).

    Examples
    --------
    >>> value_of('1e-3'), value_of('[0.2,0.1]'), value_of('true')
    (0.001, [0.2, 0.1], True)

    """
    try:
        return yaml.load(text, Loader=Loader)
    except yaml.YAMLError:
        return text


def given(argv, fqn):
    """
    List every value the ROS arguments of a command line give a node, in rcl's precedence.

    Lowest first: the last value of a name is the one rcl gives the node (see the module).

    Parameters
    ----------
    argv : sequence of str
        The command line.
    fqn : str
        The node's fully qualified name.

    Returns
    -------
    list of Value
        The values, each saying where it is.

    Raises
    ------
    ParamsFileError
        A params file that cannot be read.

    Examples
    --------
    >>> [(v.where, v.value) for v in given(['--ros-args', '-p', 'pd.K:=2.0'], '/controller')]
    [('-p pd.K:=2.0', 2.0)]

    """
    entries, ros, args = {}, False, iter(argv)
    for arg in args:
        if arg in ('--ros-args', '--'):
            ros = arg == '--ros-args'
        elif ros and arg == '--params-file':
            path = next(args, '')
            for key, params in sections(read(path), path, fqn):
                entries.setdefault(str(key), []).extend(
                    Value(f'{path}, section {key}', key, name, value)
                    for name, value in flatten(params))
        elif ros and arg in ('-p', '--param'):
            arg = next(args, '')
            name, _, text = arg.partition(':=')
            value = value_of(text)
            entries.setdefault(WILDCARD, []).append(Value(f'-p {arg}', None, name, value))
    return [value for values in entries.values() for value in values]
