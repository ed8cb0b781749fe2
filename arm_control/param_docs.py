"""
Write the parameter reference from the one table (`param_table`).

The reference is docs/parameters.md, config/arm.yaml below its hand-written header (each value
its default, each comment its description) and the README's tables between its
`<!-- BEGIN generated: <node> parameters -->` and `<!-- END generated: <node> parameters -->`
lines.

    python -m arm_control.param_docs           # write them (make docs)
    python -m arm_control.param_docs --check   # list the files that differ, exit 1 if any
"""

import argparse
import os
import re
import sys
import textwrap

import yaml

from .param_table import NODES, SHARED

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGE, ARM_YAML, README = 'docs/parameters.md', 'config/arm.yaml', 'README.md'
# config/arm.yaml: the lines above this one are written by hand and kept as they are
GENERATED = ('# Written below by `make docs` (python -m arm_control.param_docs) from the table '
             'of\n# arm_control/param_table.py: edit descriptions and defaults there, not here.\n')
COMMENT_COLUMN, WIDTH = 34, 99
SHARED_NAMES = {p.name for p in SHARED}
# What each params-file section holds: the arm and its motors under /** (every node but the
# recorder reads them), each node's own parameters under its name.
SECTIONS = (('/**', SHARED),) + tuple(
    (node, tuple(p for p in specs if p.name not in SHARED_NAMES)) for node, specs in NODES.items())


class StaleMarkers(ValueError):
    """Refuse a file that lacks the marker lines the generated text goes between."""


def ros_type(p):
    """
    Give the ROS parameter type of `p`, from its default as the nodes declare it.

    Parameters
    ----------
    p : param_schema.Param
        The declaration, whose default gives the type.

    Returns
    -------
    str
        'bool', 'integer', 'double' or 'string', with '[]' for a list.

    """
    names = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}
    if isinstance(p.default, list):
        return names[type(p.default[0])] + '[]'
    return names[type(p.default)]


def yaml_value(value):
    """
    Write `value` as a params file does, read back the same by rcl and by `params_files`.

    Parameters
    ----------
    value : bool, int, float, str or list of them
        A parameter's value.

    Returns
    -------
    str
        The YAML text.

    Examples
    --------
    >>> yaml_value([5e-06, 1.0]), yaml_value(True), yaml_value('1.0'), yaml_value('pd')
    ('[5.0e-06, 1.0]', 'true', "'1.0'", 'pd')

    """
    if isinstance(value, list):
        return '[' + ', '.join(yaml_value(v) for v in value) + ']'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        text = repr(value)
        # YAML 1.1 reads 5e-06 as a string: a float's mantissa needs its point
        return re.sub(r'^(-?\d+)e', r'\1.0e', text)
    if isinstance(value, str) and (value == '' or yaml.safe_load(value) != value or
                                   ':' in value or '#' in value):
        return "'" + value.replace("'", "''") + "'"
    return str(value)


def bounds(p):
    """
    Give the range column of a parameter's row: bounds, choices, lengths.

    Parameters
    ----------
    p : param_schema.Param
        The declaration: its low, high, off, one_of, length, per_joint, closed_form.

    Returns
    -------
    str
        Its bounds, choices and lengths, '; ' between them ('' for none).

    """
    parts = []
    if p.one_of is not None:
        parts.append('one of ' + ', '.join(p.one_of))
    if p.low is not None or p.high is not None:
        low = '-inf' if p.low is None else f'{p.low:g}'
        high = 'inf' if p.high is None else f'{p.high:g}'
        parts.append(f'[{low}, {high}]' + (f' or {p.off:g} (off)' if p.off is not None else ''))
    if p.length is not None:
        parts.append(f'{p.length} values')
    if p.per_joint:
        parts.append('one per joint' if p.per_joint == 1 else f'{p.per_joint} per joint')
    if p.closed_form:
        parts.append("the source's arm only")
    return '; '.join(parts)


def cell(text):
    """
    Escape `text` for a Markdown table cell, where a bar is a column and <limit effort> a tag.

    Parameters
    ----------
    text : object
        What the cell shows (its str).

    Returns
    -------
    str
        The text with |, < and > escaped.

    """
    return str(text).replace('|', '\\|').replace('<', '&lt;').replace('>', '&gt;')


def row(p):
    """
    Write a parameter's line of `table`.

    Parameters
    ----------
    p : param_schema.Param
        The declaration, each of its fields in a column.

    Returns
    -------
    str
        The Markdown row: name, type, default, range, description, read-only.

    """
    return (f'| `{p.name}` | {ros_type(p)} | `{cell(yaml_value(p.default))}` | '
            f'{cell(bounds(p))} | {cell(p.description)} | {"yes" if p.read_only else ""} |')


def table(specs):
    """
    Write a Markdown table of `specs`: name, type, default, range, description, read-only.

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The declarations, one row each.

    Returns
    -------
    str
        The table, a newline after each line.

    """
    rows = ['| name | type | default | range | description | read-only |',
            '| --- | --- | --- | --- | --- | --- |']
    return '\n'.join(rows + [row(p) for p in specs]) + '\n'


def summary(specs, link):
    """
    Write the README's table of `specs`: name, default and description.

    Type, range and read-only in full are on the page `link` points to; here a read-only
    parameter says so, and the /diagnostics thresholds take one line that names them.

    Parameters
    ----------
    specs : iterable of param_schema.Param
        The declarations of one node.
    link : str
        The node's section of docs/parameters.md.

    Returns
    -------
    str
        The table, a newline after each line.

    """
    rows = ['| name | default | description |', '| --- | --- | --- |']
    thresholds = [p for p in specs if p.name.endswith(('.warn', '.error'))]
    rows += [f'| `{p.name}` | `{cell(yaml_value(p.default))}` | {cell(p.description)}'
             f'{" (read-only)" if p.read_only else ""} |' for p in specs if p not in thresholds]
    if thresholds:
        checks = sorted({p.name.rsplit('.', 1)[0] for p in thresholds})
        prefix = checks[0].split('.', 1)[0]
        names = ', '.join(c.split('.', 1)[1] for c in checks)
        rows.append(f'| `{prefix}.<check>.warn`, `.error` | | /diagnostics thresholds of '
                    f'{names} |')
    rows.append(f'\nTypes, ranges and every threshold: [docs/parameters.md]({link}).')
    return '\n'.join(rows) + '\n'


def page():
    """
    Write docs/parameters.md: every node's parameters, a section each.

    Returns
    -------
    str
        The page's text.

    """
    intro = ('Every parameter of every node, as `arm_control/param_table.py` declares it '
             '(written by `make docs`; do not edit). Defaults are those of the source\'s arm '
             '(`robot: source_2dof`); on a URDF arm every per-joint list has one value per joint '
             'and defaults to the arm\'s own. Ranges are inclusive. A read-only parameter is set '
             'at start only. `ros2 param describe` shows the same descriptions and ranges.')
    parts = ['# Parameters\n\n', textwrap.fill(intro, WIDTH) + '\n']
    for section, specs in SECTIONS:
        title = ('Shared: the arm and its motors (`/**`: plant, controller, reference)'
                 if section == '/**' else f'{section}')
        parts.append(f'\n## {title}\n\n' + table(specs))
    return ''.join(parts)


def _comment_lines(line, description):
    """Give `line` with `description` as its comment, wrapped within WIDTH under COMMENT_COLUMN."""
    start = max(COMMENT_COLUMN, len(line) + 2)
    if start > WIDTH - 30:      # a long value: its comment on the lines below
        return [line] + [' ' * COMMENT_COLUMN + '# ' + text for text in
                         textwrap.wrap(description, WIDTH - COMMENT_COLUMN - 2)]
    lines = textwrap.wrap(description, WIDTH - start - 2)
    rest = textwrap.wrap(' '.join(lines[1:]), WIDTH - COMMENT_COLUMN - 2)
    return [line.ljust(start) + '# ' + lines[0]] + [
        ' ' * COMMENT_COLUMN + '# ' + text for text in rest]


def _value_lines(key, value):
    """Give `key` and `value` on one line, or a long list over lines within WIDTH (YAML flow)."""
    line = key + yaml_value(value)
    if len(line) <= WIDTH or not isinstance(value, list):
        return [line]
    lines, indent = [key + '['], ' ' * (len(key) + 1)
    for k, item in enumerate(value):
        piece = yaml_value(item) + (', ' if k < len(value) - 1 else ']')
        if len(lines[-1]) + len(piece.rstrip()) > WIDTH:
            lines[-1] = lines[-1].rstrip()
            lines.append(indent)
        lines[-1] += piece
    return lines


def yaml_section(section, specs):
    """
    Write one section of config/arm.yaml: nested maps of the dotted names, as rcl reads them.

    Parameters
    ----------
    section : str
        The node's name, or '/**' for the shared parameters.
    specs : iterable of param_schema.Param
        The section's declarations, each written with its default and description.

    Returns
    -------
    str
        The section's YAML.

    """
    out, opened = [f'{section}:', '  ros__parameters:'], []
    for p in specs:
        *groups, leaf = p.name.split('.')
        common = 0
        while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
            common += 1
        opened = opened[:common]
        for group in groups[common:]:
            out.append('    ' + '  ' * len(opened) + f'{group}:')
            opened.append(group)
        *lines, last = _value_lines('    ' + '  ' * len(groups) + f'{leaf}: ', p.default)
        out += lines + _comment_lines(last, p.description)
    return '\n'.join(out) + '\n'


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
    return head + ''.join('\n' + yaml_section(s, specs) for s, specs in SECTIONS)


def readme(current):
    """
    Write README.md with each node's table between its marker lines.

    Parameters
    ----------
    current : str
        The README's text now; all but the tables is kept.

    Returns
    -------
    str
        The new README, its other text as it was.

    Raises
    ------
    StaleMarkers
        A node's marker lines are missing.

    """
    for node, specs in SECTIONS[1:]:
        begin = f'<!-- BEGIN generated: {node} parameters -->\n'
        end = f'<!-- END generated: {node} parameters -->'
        if begin not in current or end not in current.split(begin, 1)[-1]:
            raise StaleMarkers(f'{README}: no {begin.strip()} ... {end} lines for the {node} '
                               'table')
        before, rest = current.split(begin, 1)
        current = before + begin + summary(specs, f'{PAGE}#{node}') + end + rest.split(end, 1)[1]
    return current


def generated(root=ROOT):
    """
    Give the generated files as `make docs` writes them.

    Parameters
    ----------
    root : str, optional
        The checkout whose config/arm.yaml and README.md are read; this one by default.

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
    return {PAGE: page(), ARM_YAML: arm_yaml(read(ARM_YAML)), README: readme(read(README))}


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
                out.append(f'{path} differs from arm_control/param_table.py: run `make docs`')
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
