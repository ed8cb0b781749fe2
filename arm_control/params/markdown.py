"""Write parameters as the Markdown tables of docs/parameters.md."""

from .yaml_text import yaml_value


def ros_type(p):
    """
    Give the ROS parameter type of `p`, from its default as the nodes declare it.

    Parameters
    ----------
    p : schema.Param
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


def bounds(p):
    """
    Give the range column of a parameter's row: bounds, choices, lengths.

    Parameters
    ----------
    p : schema.Param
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
    p : schema.Param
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
    specs : iterable of schema.Param
        The declarations, one row each.

    Returns
    -------
    str
        The table, a newline after each line.

    """
    rows = ['| name | type | default | range | description | read-only |',
            '| --- | --- | --- | --- | --- | --- |']
    return '\n'.join(rows + [row(p) for p in specs]) + '\n'
