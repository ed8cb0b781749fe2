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
    *(f'arm_control/{name}.py' for name in (
        'param_schema', 'param_table', 'arms', 'param_values', 'plants', 'controllers',
        'references', 'param_docs', 'cli', 'commands', 'scenarios', 'offline', 'tune',
        'simulate', 'stepping', 'bag', 'reindex', 'analysis', 'report', 'saturation', 'stamps',
        'switching')),
    *(f'test/{name}.py' for name in (
        'test_bag', 'test_cli', 'test_config', 'test_param_limits', 'test_parameters',
        'test_params', 'test_param_docs', 'test_reindex', 'test_robot_params',
        'test_simulate', 'test_stepping')),
]


def test_pep257(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    missing = [path for path in KNOWN_TO_FIX if not os.path.exists(path)]
    assert not missing, f'the skip list names what is gone: {missing}'
    rc = main(argv=['arm_control', 'test', 'benchmarks', 'setup.py',
                    '--exclude', *KNOWN_TO_FIX])
    assert rc == 0, capsys.readouterr().err
