"""
The layers of the package (docs/development.md): each imports only from itself and below.

LEVELS is the table of docs/development.md. Every module of arm_control is read (its imports at
any depth, lazy ones included), so a new module or subpackage is checked without being listed.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / 'arm_control'

# subpackage (or top-level module) -> level; a module may import its own level and the ones below
LEVELS = {
    'model': 0,
    'control': 1,
    'reference': 1,
    'messages': 2,
    'sim': 2,
    'robots': 2,
    'params': 3,
    'configure': 4,
    'runtime': 5,
    'bags': 6,
    'studies': 7,
    'identify': 7,
    'nodes': 8,
    'cli': 9,
    'executables': 10,
}
ROS = 'nodes'          # the one layer that imports rclpy and the ROS messages


def module_name(path):
    parts = path.relative_to(ROOT).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob('*.py'))}


def layer(module):
    """Give the layer a module of arm_control belongs to: its subpackage, or itself at the top."""
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else None


def imports(module):
    """(line, imported module, imported name or None) of every import of arm_control's."""
    path = MODULES[module]
    package = module if path.name == '__init__.py' else module.rpartition('.')[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split('.')[0] == 'arm_control':
                    yield node.lineno, a.name, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split('.')[:len(package.split('.')) - node.level + 1]
                source = '.'.join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ''
            if source.split('.')[0] != 'arm_control':
                continue
            for a in node.names:
                sub = f'{source}.{a.name}'
                yield (node.lineno, sub, None) if sub in MODULES else \
                    (node.lineno, source, a.name)


@pytest.mark.parametrize('module', sorted(MODULES))
def test_every_module_has_a_level(module):
    """A module is in a layer of the table (or is the package's own __init__)."""
    assert module == 'arm_control' or layer(module) in LEVELS, \
        f'{module}: its layer is not in LEVELS (docs/development.md)'


@pytest.mark.parametrize('module', sorted(MODULES))
def test_imports_go_down(module):
    """Every import of the package's goes to the module's own layer or one below."""
    if module == 'arm_control':
        return
    level = LEVELS[layer(module)]
    for line, target, _ in imports(module):
        assert target != 'arm_control', f'{module}:{line}: imports the package itself'
        there = LEVELS[layer(target)]
        assert there <= level, (f'{module}:{line} ({layer(module)}, level {level}) imports '
                                f'{target} ({layer(target)}, level {there})')


def test_no_import_circle():
    """The modules' imports (lazy ones too) have no circle."""
    graph = {m: {t for _, t, _ in imports(m) if t in MODULES and t != m} for m in MODULES}
    state = {}

    def visit(m, path):
        state[m] = 'open'
        for t in graph[m]:
            if state.get(t) == 'open':
                raise AssertionError('import circle: ' + ' -> '.join(path[path.index(t):] +
                                                                     [t]))
            if t not in state:
                visit(t, path + [t])
        state[m] = 'done'
    for m in graph:
        if m not in state:
            visit(m, [m])


def defined(module):
    """Give the names a module defines at its top level (def, class, assignment)."""
    names = set()
    for node in ast.parse(MODULES[module].read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            for target in (node.targets if isinstance(node, ast.Assign) else [node.target]):
                names |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
    return names


@pytest.mark.parametrize('module', sorted(MODULES))
def test_names_are_imported_from_where_they_are_defined(module):
    """No re-exports: a name is imported from the module that defines it, never a private one."""
    for line, source, name in imports(module):
        if name is None:
            continue
        assert source in MODULES, f'{module}:{line}: {source} is not a module of the package'
        assert name in defined(source), (f'{module}:{line}: {name} is imported from {source}, '
                                         f'which does not define it')
        assert not name.startswith('_') or source == module, \
            f'{module}:{line}: imports the private {name} of {source}'


@pytest.mark.parametrize('module', sorted(m for m in MODULES if layer(m) != ROS))
def test_core_source_has_no_rclpy_import(module):
    """Outside nodes/, no module imports rclpy or a ROS message package, static or by name."""
    ros = {'rclpy', 'rcl_interfaces', 'sensor_msgs', 'std_msgs', 'trajectory_msgs',
           'diagnostic_msgs', 'rosgraph_msgs', 'builtin_interfaces', 'std_srvs'}
    for node in ast.walk(ast.parse(MODULES[module].read_text())):
        if isinstance(node, ast.Import):
            assert not any(a.name.split('.')[0] in ros for a in node.names), module
        elif isinstance(node, ast.ImportFrom):
            assert (node.module or '').split('.')[0] not in ros, module
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            assert node.value.split('.')[0] != 'rclpy', module


def test_core_imports_without_rclpy():
    """Importing every module outside nodes/ in a fresh interpreter leaves rclpy unimported."""
    core = [m for m in MODULES if layer(m) not in (ROS, 'cli', 'executables')]
    code = (f'import importlib, sys\nfor m in {core!r}:\n    importlib.import_module(m)\n'
            f"assert 'rclpy' not in sys.modules, 'rclpy imported'")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120, cwd=ROOT)
    assert result.returncode == 0, result.stderr
