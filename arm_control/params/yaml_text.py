"""Write parameters as config/arm.yaml holds them: values as YAML, sections with comments."""

import re
import textwrap

import yaml

COMMENT_COLUMN, WIDTH = 34, 99


def yaml_value(value):
    """
    Write `value` as a params file does, read back the same by rcl and by `files`.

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


def yaml_section(section, blocks):
    """
    Write one section of config/arm.yaml: nested maps of the dotted names, as rcl reads them.

    Parameters
    ----------
    section : str
        The section's key: '/**', or a node's name.
    blocks : iterable of (str or None, iterable of (schema.Param, str))
        Its blocks in order: a heading written as a comment line (None: none), then the
        declarations, each written with its default and description, the description after
        the note if there is one ('[plant] ...'). A nested map must lie within one block.

    Returns
    -------
    str
        The section's YAML.

    """
    out, opened = [f'{section}:', '  ros__parameters:'], []
    for heading, entries in blocks:
        if heading:
            out.append(f'    # {heading}')
        for p, note in entries:
            *groups, leaf = p.name.split('.')
            common = 0
            while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
                common += 1
            opened = opened[:common]
            for group in groups[common:]:
                out.append('    ' + '  ' * len(opened) + f'{group}:')
                opened.append(group)
            *lines, last = _value_lines('    ' + '  ' * len(groups) + f'{leaf}: ', p.default)
            out += lines + _comment_lines(last, f'[{note}] {p.description}' if note else
                                          p.description)
    return '\n'.join(out) + '\n'
