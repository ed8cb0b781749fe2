"""
Every public function, class and method of arm_control has a numpydoc docstring.

In the spirit of python-control's docstrings test: each argument of a signature is named in the
docstring's Parameters section with a type (a class's constructor arguments in the class
docstring, as numpydoc has it), no documented parameter is missing from the signature, and a
function that returns a value has a Returns section (a generator, Yields). The runnable
examples (``>>>``) of the modules run as doctests.
"""

import ast
import doctest
import importlib
import inspect
import pkgutil
import re
import textwrap

import pytest

import arm_control

# The modules whose examples a newcomer reads first: each must hold at least one.
WITH_EXAMPLES = {'model.closed_form', 'control.independent_joint', 'control.design',
                 'control.ctc_design', 'reference.signals'}

SECTION = re.compile(r'^(\w[\w ]*)\n-+$', re.MULTILINE)
ENTRY = re.compile(r'^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::.*)?$')


def modules():
    """List arm_control's modules and subpackages by short name ('model', 'nodes.plant')."""
    names = ['']
    for info in pkgutil.walk_packages(arm_control.__path__, 'arm_control.'):
        names.append(info.name[len('arm_control.'):])
    return sorted(names)


def sections(docstring):
    """Split a numpydoc docstring into sections: {'Parameters': body, ...}, the summary ''."""
    text = inspect.cleandoc(docstring)
    parts, found = SECTION.split(text), {}
    found[''] = parts[0]
    for title, body in zip(parts[1::2], parts[2::2]):
        found[title.strip()] = body
    return found


def documented_parameters(docstring, untyped=None):
    """
    Find the names the Parameters (and Other Parameters) sections of a docstring document.

    The names of entries without a type (no ' : type') are added to the list `untyped`.
    """
    names = []
    for title, body in sections(docstring).items():
        if title not in ('Parameters', 'Other Parameters'):
            continue
        for line in body.split('\n'):
            if line[:1].strip() and ENTRY.match(line):
                entry = [n.strip() for n in ENTRY.match(line).group(1).split(',')]
                names += entry
                if untyped is not None and not re.search(r'\s:\s*\S', line):
                    untyped += entry
    return names


def signature_parameters(function, skip_first=False):
    """List the argument names of a signature, '*args' and '**kwargs' written so."""
    names = []
    parameters = list(inspect.signature(function).parameters.values())
    for parameter in parameters[1:] if skip_first else parameters:
        prefix = {parameter.VAR_POSITIONAL: '*', parameter.VAR_KEYWORD: '**'}.get(
            parameter.kind, '')
        names.append(prefix + parameter.name)
    return names


class _Returns(ast.NodeVisitor):
    """Whether a function's own body returns a value or yields (nested definitions aside)."""

    def __init__(self):
        self.returns = self.yields = False

    def visit_Return(self, node):
        if node.value is not None and not (isinstance(node.value, ast.Constant)
                                           and node.value.value is None):
            self.returns = True

    def visit_Yield(self, node):
        self.yields = True

    visit_YieldFrom = visit_Yield

    def visit_FunctionDef(self, node):
        pass        # a nested function's returns are its own

    visit_AsyncFunctionDef = visit_Lambda = visit_ClassDef = visit_FunctionDef


def returns_value(function):
    """Tell (returns, yields) of a function, read from its source."""
    try:
        source = textwrap.dedent(inspect.getsource(function))
    except (OSError, TypeError):
        return False, False
    tree = ast.parse(source).body[0]
    visitor = _Returns()
    for statement in getattr(tree, 'body', []):
        visitor.visit(statement)
    return visitor.returns, visitor.yields


def problems_of(name, function, docstring, skip_first=False):
    """Say what the docstring of one callable lacks or has wrong, as sentences."""
    if not docstring or not docstring.strip():
        return [f'{name}: no docstring']
    found, untyped = [], []
    documented = documented_parameters(docstring, untyped)
    signature = signature_parameters(function, skip_first)
    for argument in untyped:
        found.append(f'{name}: parameter {argument!r} has no type (name : type)')
    for argument in signature:
        if argument not in documented:
            found.append(f'{name}: argument {argument!r} is not in its Parameters section')
    for argument in documented:
        if argument not in signature:
            found.append(f'{name}: documents {argument!r}, which its signature lacks')
    titles = sections(docstring)
    returns, yields = returns_value(function)
    if returns and 'Returns' not in titles and not isinstance(function, type):
        found.append(f'{name}: returns a value but has no Returns section')
    if yields and 'Yields' not in titles:
        found.append(f'{name}: yields but has no Yields section')
    return found


def public_members(module):
    """Yield the public functions and classes a module defines (not those it imports)."""
    for name, obj in sorted(vars(module).items()):
        if name.startswith('_') or getattr(obj, '__module__', None) != module.__name__:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield name, obj


def class_problems(name, cls):
    """Check a class: its docstring documents its constructor; each public method its own."""
    found = []
    init = cls.__dict__.get('__init__')
    if init is None and '__dataclass_fields__' in cls.__dict__:
        init = cls.__init__
    if init is None and issubclass(cls, tuple) and hasattr(cls, '_fields'):
        init = cls.__dict__.get('__new__')      # a NamedTuple: its fields
    if init is not None and inspect.isfunction(init):
        found += problems_of(name, init, cls.__doc__, skip_first=True)
    elif not (cls.__doc__ or '').strip():
        found.append(f'{name}: no docstring')
    for attribute, member in sorted(cls.__dict__.items()):
        if attribute.startswith('_'):
            continue
        full = f'{name}.{attribute}'
        if isinstance(member, property):
            if not (member.__doc__ or '').strip():
                found.append(f'{full}: no docstring')
            continue
        if isinstance(member, staticmethod):
            found += problems_of(full, member.__func__, member.__func__.__doc__)
        elif isinstance(member, classmethod):
            found += problems_of(full, member.__func__, member.__func__.__doc__, True)
        elif inspect.isfunction(member):
            found += problems_of(full, member, member.__doc__, skip_first=True)
    return found


def module_problems(short):
    """Every problem the docstrings of one arm_control module have."""
    module = importlib.import_module('arm_control' + (f'.{short}' if short else ''))
    found = []
    for name, obj in public_members(module):
        if inspect.isclass(obj):
            found += class_problems(name, obj)
        else:
            found += problems_of(name, obj, obj.__doc__)
    return found


@pytest.mark.parametrize('short', modules())
def test_public_api_has_numpydoc_docstrings(short):
    problems = module_problems(short)
    assert not problems, '\n'.join(problems)


@pytest.mark.parametrize('short', sorted(m for m in modules() if m))
def test_examples_run(short):
    """The ``>>>`` examples of a module's docstrings give what they show."""
    module = importlib.import_module(f'arm_control.{short}')
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE, report=True)
    assert result.failed == 0, f'{result.failed} of the examples of {short} failed (above)'
    if short in WITH_EXAMPLES:
        assert result.attempted > 0, f'{short} shows no example'


def _documented(q, dq=0.0):
    """
    Add, a function with a documented signature.

    Parameters
    ----------
    q : float
        Angle (rad).
    dq : float, optional
        Rate (rad/s).

    Returns
    -------
    float
        Their sum.

    """
    return q + dq


def test_the_check_fails_on_what_it_checks():
    """The check itself: an undocumented or a stale argument, or no Returns, is reported."""
    assert problems_of('f', _documented, _documented.__doc__) == []

    def undocumented(q, dq, tau):
        return q
    undocumented.__doc__ = _documented.__doc__
    assert problems_of('f', undocumented, undocumented.__doc__) == [
        "f: argument 'tau' is not in its Parameters section"]

    def stale(q):
        return q
    assert problems_of('f', stale, _documented.__doc__) == [
        "f: documents 'dq', which its signature lacks"]
    untyped = _documented.__doc__.replace('\n    q : float\n', '\n    q\n')
    assert problems_of('f', _documented, untyped) == ["f: parameter 'q' has no type (name : type)"]
    no_returns = _documented.__doc__.split('Returns')[0]
    assert problems_of('f', _documented, no_returns) == [
        'f: returns a value but has no Returns section']
    assert problems_of('f', _documented, '') == ['f: no docstring']

    class Arm:
        """
        An arm.

        Parameters
        ----------
        mass : float
            Mass (kg).

        """

        def __init__(self, mass, length):
            self.mass = mass

        def weight(self, g):
            """Give the weight."""
            return self.mass * g
    assert class_problems('Arm', Arm) == [
        "Arm: argument 'length' is not in its Parameters section",
        "Arm.weight: argument 'g' is not in its Parameters section",
        'Arm.weight: returns a value but has no Returns section']
