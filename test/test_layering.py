"""The core is free of rclpy: the layering the nodes stand on."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CORE = sorted(p.stem for p in (ROOT / 'arm_control').glob('*.py'))


@pytest.mark.parametrize('module', CORE)
def test_core_module_does_not_import_rclpy(module):
    """Importing arm_control.<module> in a fresh interpreter leaves rclpy unimported."""
    name = 'arm_control' if module == '__init__' else f'arm_control.{module}'
    code = f"import {name}, sys; assert 'rclpy' not in sys.modules, 'rclpy imported'"
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60, cwd=ROOT)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize('module', CORE)
def test_core_source_has_no_rclpy_import(module):
    """The core module's source has no import of rclpy, static or by name."""
    tree = ast.parse((ROOT / 'arm_control' / f'{module}.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            assert not any(a.name.split('.')[0] == 'rclpy' for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            assert (node.module or '').split('.')[0] != 'rclpy'
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            assert node.value.split('.')[0] != 'rclpy'


def test_core_list_is_complete():
    """The core modules checked are those the design names, nodes/ excluded."""
    assert {'model', 'control_laws', 'design', 'reference', 'simulate', 'analysis', 'cli',
            'scenarios', 'param_schema', 'param_table', 'param_values', 'arms',
            'builders'} <= set(CORE)
    assert 'nodes' not in CORE
