# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Every Python file of the package carries the project's copyright and license header.

ament_copyright (the template's copyright test) is not installable from PyPI; this test checks
the header every file here carries instead: its first two lines (after a ``#!`` line, if any)
are ``# Copyright <year> moor_ros maintainers`` and
``# Licensed under the Apache License, Version 2.0``.
"""

from pathlib import Path
import re

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
COPYRIGHT = re.compile(r'# Copyright (\d{4})(-\d{4})? moor_ros maintainers')
LICENSE = '# Licensed under the Apache License, Version 2.0'


def header_problem(path):
    """Return why ``path`` lacks the header, or None when it carries it."""
    lines = path.read_text(encoding='utf-8').splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    if not lines or not COPYRIGHT.fullmatch(lines[0]):
        return f'{path}: first line is not "# Copyright <year> moor_ros maintainers"'
    if len(lines) < 2 or lines[1] != LICENSE:
        return f'{path}: second line is not "{LICENSE}"'
    return None


def checked_files():
    """Return the Python files of the package source, the tests and setup.py."""
    files = [PACKAGE_ROOT / 'setup.py']
    for folder in ('moor_ros', 'test'):
        files += sorted(p for p in (PACKAGE_ROOT / folder).rglob('*.py')
                        if not any(part.startswith('.')
                                   for part in p.relative_to(PACKAGE_ROOT).parts))
    return files


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    files = checked_files()
    assert len(files) > 50, files
    problems = [p for p in map(header_problem, files) if p]
    assert not problems, 'Found files without the copyright header:\n' + '\n'.join(problems)


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_check_catches_a_missing_header(tmp_path):
    good = tmp_path / 'good.py'
    good.write_text('#!/usr/bin/env python3\n# Copyright 2026 moor_ros maintainers\n'
                    f'{LICENSE}\n"""Doc."""\n')
    bare = tmp_path / 'bare.py'
    bare.write_text('"""Doc."""\n')
    no_license = tmp_path / 'no_license.py'
    no_license.write_text('# Copyright 2026 moor_ros maintainers\n"""Doc."""\n')
    assert header_problem(good) is None
    assert 'first line' in header_problem(bare)
    assert 'second line' in header_problem(no_license)
