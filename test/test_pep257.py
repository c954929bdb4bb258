# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Docstrings checked by ament_pep257 (pydocstyle), as in the ros2 pkg create template.

The package writes Google-style docstrings (a one-line summary on the line of the opening
quotes, ``Args:`` / ``Returns:`` sections), so ament_pep257 runs with its ``google``
convention; like ament's default convention it does not ask for a docstring where there is
none (D100-D107). ament's default convention would instead want the summary on the second
line (D213) and numpy-style underlined sections (D406, D407, D413). ament_flake8's run
(test_flake8.py) adds the imperative mood and the period of the summary (D400, D401).
"""

from pathlib import Path

from ament_pep257.main import main
import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
CHECKED = ('moor_ros', 'test', 'setup.py')
CONVENTION = ['--convention', 'google',
              '--add-ignore', 'D100', 'D101', 'D102', 'D103', 'D104', 'D105', 'D106', 'D107']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=[*CONVENTION, '--', *(str(PACKAGE_ROOT / name) for name in CHECKED)])
    assert rc == 0, 'Found code style errors / warnings'
