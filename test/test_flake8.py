# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""flake8 with ament_flake8's configuration, as in the ros2 pkg create ament_python template.

ament_flake8 runs flake8 with its own ``ament_flake8.ini`` (99 columns, Google import order,
single quotes, the docstring checks of flake8-docstrings less the ones ament ignores) and the
plugins ROS 2 Jazzy installs with it. The package source, the tests and ``setup.py`` are
checked, named explicitly so that a ``build/`` or ``install/`` left in the checkout is not.
"""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
CHECKED = ('moor_ros', 'test', 'setup.py')


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(monkeypatch):
    # main_with_errors walks the working directory for AMENT_IGNORE markers: keep it small.
    monkeypatch.chdir(PACKAGE_ROOT / 'moor_ros')
    rc, errors = main_with_errors(argv=[str(PACKAGE_ROOT / name) for name in CHECKED])
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
