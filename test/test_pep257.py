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


def test_pep257(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    rc = main(argv=['arm_control', 'test', 'benchmarks', 'setup.py'])
    assert rc == 0, capsys.readouterr().err
