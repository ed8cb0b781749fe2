"""
YAML as ROS 2 reads it: by libyaml, a number with an exponent a float, and no aliases.

rcl's params-file parser reads `1e-3` as a float, where YAML 1.1 (PyYAML's safe loader) reads a
string, and refuses an alias ("Will not support aliasing"). An alias lets a file of a few
hundred bytes stand for a tree of billions of nodes: a params file of nine anchored maps of
nine aliases each kept `arm-control simulate --config` walking it until it was killed, and a
trajectory file of nested aliased lists made numpy build an array of 43 million positions. The
params, trajectory and distribution files a user gives the package are all read by `Loader`.
"""

import re

import yaml


class Loader(yaml.CSafeLoader):
    """
    YAML as rcl reads it: by libyaml, 1e-3 a float, and an alias (*name) refused.

    libyaml parses config/arm.yaml in 3 ms, PyYAML's own parser in 30 ms; every node and
    command reads it at its start. libyaml's composer gives an alias the node of its anchor, so
    a node constructed a second time is an alias: refused there, before anything expands it.
    """

    def construct_object(self, node, deep=False):
        """
        Construct a node once, as PyYAML's constructor does, and refuse one met again.

        Parameters
        ----------
        node : yaml.Node
            The node composed by libyaml.
        deep : bool, optional
            Construct its children now (PyYAML's meaning).

        Returns
        -------
        object
            The value.

        Raises
        ------
        yaml.constructor.ConstructorError
            A node met again: an alias (or a merge key, which is one), naming its anchor's line.

        """
        if node in self.constructed_objects or node in self.recursive_objects:
            raise yaml.constructor.ConstructorError(
                None, None, f'YAML aliases (*name) are not taken, as rcl refuses them: the '
                f'node anchored at line {node.start_mark.line + 1} is used again',
                node.start_mark)
        return super().construct_object(node, deep)


Loader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$'), list('-+0123456789.'))
