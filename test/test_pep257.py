# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Docstrings checked by ament_pep257 (pydocstyle), as in the ros2 pkg create template.

ament_pep257's default convention (``ament``): every pydocstyle check except the missing
docstring ones (D100-D107), D203, D212 and D404; so a multi-line docstring starts its summary
on the line after the opening quotes, and the summary is one imperative line ending in a
period.
"""

from pathlib import Path

from ament_pep257.main import main
import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
CHECKED = ('moor_ros', 'test', 'setup.py')


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=[str(PACKAGE_ROOT / name) for name in CHECKED])
    assert rc == 0, 'Found code style errors / warnings'
