"""
The docstring linter every ROS Python package carries beside flake8: ament_pep257.

It is pydocstyle with ament's convention, which ignores D100-D107 (a missing docstring: the
numpydoc test, test_docstrings.py, asks for those where they matter), D203 (one blank line
before a class docstring), D212 (a multi-line summary on the first line: ours starts on the
second, D213) and D404 (a first word 'This').
"""

import os

from ament_pep257.main import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# Being restructured by parallel work (see test_docstrings.KNOWN_TO_FIX), with the tests of
# that code: skipped until they settle, then this list empties.
KNOWN_TO_FIX = [
    'arm_control/nodes',
    *(f'test/{name}.py' for name in (
        'conftest', 'test_faults', 'test_fuzz', 'test_install', 'test_nodes_arms',
        'test_nodes_controller', 'test_nodes_diagnostics', 'test_nodes_effects',
        'test_nodes_lockstep', 'test_nodes_plant')),
]


def test_pep257(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    missing = [path for path in KNOWN_TO_FIX if not os.path.exists(path)]
    assert not missing, f'the skip list names what is gone: {missing}'
    rc = main(argv=['arm_control', 'test', 'benchmarks', 'setup.py',
                    '--exclude', *KNOWN_TO_FIX])
    assert rc == 0, capsys.readouterr().err
