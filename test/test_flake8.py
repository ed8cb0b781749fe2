"""The linter test every ROS Python package carries (ament_flake8's line length, setup.cfg)."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_flake8():
    result = subprocess.run([sys.executable, '-m', 'flake8', 'arm_control', 'benchmarks', 'test',
                             'setup.py'], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
