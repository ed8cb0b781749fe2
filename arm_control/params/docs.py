"""
Write the parameter reference from the one table (`declarations`).

The reference is docs/parameters.md and config/arm.yaml below its hand-written header (each
value its default, each comment its description).

    python -m arm_control.params.docs           # write them (make docs)
    python -m arm_control.params.docs --check   # list the files that differ, exit 1 if any
"""

import argparse
import os
import sys
import textwrap

from .markdown import table
from .declarations import NODES, SHARED
from .yaml_text import WIDTH, yaml_section

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PAGE, ARM_YAML = 'docs/parameters.md', 'config/arm.yaml'
# config/arm.yaml: the lines above this one are written by hand and kept as they are
GENERATED = ('# Written below by `make docs` (python -m arm_control.params.docs) from the '
             'table of\n# arm_control/params/declarations.py: edit descriptions and defaults '
             'there, not here.\n')
SHARED_NAMES = {p.name for p in SHARED}
# Who declares what, in the order of the reference's tables: the arm and its motors (every node
# but the recorder reads them), then each node's own parameters.
SECTIONS = (('/**', SHARED),) + tuple(
    (node, tuple(p for p in specs if p.name not in SHARED_NAMES)) for node, specs in NODES.items())


class StaleMarkers(ValueError):
    """Refuse a file that lacks the marker lines the generated text goes between."""


def page():
    """
    Write docs/parameters.md: every node's parameters, a section each.

    Returns
    -------
    str
        The page's text.

    """
    intro = ('Every parameter of every node, as `arm_control/params/declarations.py` declares it '
             '(written by `make docs`; do not edit). Defaults are those of the source\'s arm '
             '(`robot: source_2dof`); on a URDF arm every per-joint list has one value per joint '
             'and defaults to the arm\'s own. Ranges are inclusive. A read-only parameter is set '
             'at start only. `ros2 param describe` shows the same descriptions and ranges.')
    parts = ['# Parameters\n\n', textwrap.fill(intro, WIDTH) + '\n']
    for section, specs in SECTIONS:
        title = ('Shared: the arm and its motors (plant, controller, reference)'
                 if section == '/**' else f'{section}')
        parts.append(f'\n## {title}\n\n' + table(specs))
    return ''.join(parts)


def _listed(names):
    """Write node names as a heading lists them: 'plant', 'plant and controller'."""
    return ' and '.join(filter(None, (', '.join(names[:-1]), names[-1])))


def _tree_order(specs):
    """Order declarations so that each nested map's names are together, in first-seen order."""
    first = {}
    for k, p in enumerate(specs):
        parts = p.name.split('.')
        for depth in range(1, len(parts) + 1):
            first.setdefault('.'.join(parts[:depth]), k)
    return sorted(specs, key=lambda p: [first['.'.join(p.name.split('.')[:depth])]
                                        for depth in range(1, p.name.count('.') + 2)])


def arm_sections(sections=None):
    """
    Lay out config/arm.yaml: every parameter under `/**`, in blocks by the nodes that read it.

    Under `/**` a `-p` after the file (a `/**` value too, merged after it) overrides any value,
    and each node skips the values of the parameters it does not declare
    (`validation.theirs`). The blocks: the one of the first section's readers (the arm),
    then one per node, then each top-level group several nodes read (diagnostics), whose
    entries name their node when not all of them read it. A name that nodes declare with
    different defaults or descriptions is under each node's own name instead, after `/**`;
    a `-p` does not override it there (the node warns, `validation.unheeded`).

    Parameters
    ----------
    sections : sequence of (str, sequence of schema.Param), optional
        Who declares what; SECTIONS by default.

    Returns
    -------
    list of (str, list of (str or None, list of (schema.Param, str)))
        The sections as `yaml_text.yaml_section` takes them.

    """
    sections = SECTIONS if sections is None else sections
    found = {}
    for _, specs in sections:
        for p in specs:
            found.setdefault(p.name, []).append(p)
    readers = {name: [node for node, specs in NODES.items() if any(p.name == name for p in specs)]
               for name in found}
    shared, own = {}, {}
    for section, specs in sections:
        for p in specs:
            if any(q != p for q in found[p.name]):
                own.setdefault(section, []).append((p, ''))
            else:
                shared.setdefault(p.name, p)
    shared = _tree_order(list(shared.values()))
    by_group = {}
    for p in shared:
        by_group.setdefault(p.name.split('.')[0], set()).update(readers[p.name])
    blocks = {}
    for p in shared:
        group = by_group[p.name.split('.')[0]]
        key = tuple(node for node in NODES if node in group)
        note = '' if set(readers[p.name]) == group else _listed(readers[p.name])
        blocks.setdefault(key, []).append((p, note))
    first = list(blocks)
    keys = sorted(first, key=lambda k: (k != first[0], len(k) > 1, first.index(k)))
    return [('/**', [(_listed(k), blocks[k]) for k in keys])] + [
        (section, [(None, entries)]) for section, entries in own.items()]


def arm_yaml(current):
    """
    Write config/arm.yaml: `current`'s lines down to GENERATED, then every section.

    Parameters
    ----------
    current : str
        The file's text now, whose hand-written header is kept.

    Returns
    -------
    str
        The new config/arm.yaml.

    Raises
    ------
    StaleMarkers
        `current` lacks the GENERATED lines.

    """
    if GENERATED not in current:
        raise StaleMarkers(f'{ARM_YAML}: no line {GENERATED.splitlines()[0]!r} to write under')
    head = current[:current.index(GENERATED) + len(GENERATED)]
    return head + ''.join('\n' + yaml_section(s, blocks) for s, blocks in arm_sections())


def generated(root=ROOT):
    """
    Give the generated files as `make docs` writes them.

    Parameters
    ----------
    root : str, optional
        The checkout whose config/arm.yaml is read; this one by default.

    Returns
    -------
    dict
        {path relative to root: its text}.

    Raises
    ------
    StaleMarkers
        A file lacks its marker lines.

    """
    def read(path):
        with open(os.path.join(root, path), encoding='utf-8') as f:
            return f.read()
    return {PAGE: page(), ARM_YAML: arm_yaml(read(ARM_YAML))}


def stale(root=ROOT):
    """
    Tell why the committed reference differs from the table.

    Parameters
    ----------
    root : str, optional
        The checkout to check; this one by default.

    Returns
    -------
    list of str
        One line per stale or missing file (or missing markers), [] if none.

    """
    try:
        texts = generated(root)
    except StaleMarkers as err:
        return [f'{err} (add them, then run `make docs`)']
    out = []
    for path, text in texts.items():
        full = os.path.join(root, path)
        if not os.path.isfile(full):
            out.append(f'{path} is missing: run `make docs`')
            continue
        with open(full, encoding='utf-8') as f:
            if f.read() != text:
                out.append(f'{path} differs from arm_control/params/declarations.py: '
                           'run `make docs`')
    return out


def main(argv=None):
    """
    Write the generated files, or with --check list those that differ.

    Parameters
    ----------
    argv : list of str, optional
        The command line's arguments; None: sys.argv's.

    Returns
    -------
    int
        0 when written or up to date, 1 for stale files (--check), 2 for missing markers.

    """
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--check', action='store_true', help='only list the stale files')
    parser.add_argument('--root', default=ROOT, help='the checkout to write in')
    args = parser.parse_args(argv)
    if args.check:
        problems = stale(args.root)
        print('\n'.join(problems) or 'the parameter reference is up to date')
        return 1 if problems else 0
    try:
        texts = generated(args.root)
    except StaleMarkers as err:
        print(err, file=sys.stderr)
        return 2
    for path, text in texts.items():
        with open(os.path.join(args.root, path), 'w', encoding='utf-8') as f:
            f.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
