# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The code refers only to documents inside the repository, and to sections that exist.

Every ``docs/<file>.md §n`` (also ``§n, §m``) in ``moor_ros/``, ``test/``, ``docs/`` and the
README must name a file under ``docs/`` and a section ``## n. ...`` in it; no file in
``moor_ros/`` or ``test/`` may refer to the reference texts outside the repository. The
README's package tree names exactly the packages on disk.
"""

from pathlib import Path
import re

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / 'docs'
DOCUMENTS = ('model.md', 'interface.md', 'validation.md', 'performance.md', 'scenario.md',
             'moordyn.md')
SOURCE_SUFFIXES = {'.py', '.yaml', '.yml', '.xml', '.cfg', '.md', '.txt'}
REFERENCE = re.compile(r'docs/([\w-]+\.md) (§\d+(?:, §\d+)*)')
HEADING = re.compile(r'^## (\d+)\. \S', re.MULTILINE)
OUTSIDE = re.compile(r'MODEL\.md|DESIGN\.md|STYLE\.md|shared/|\bMODEL §|\bDESIGN §|\bMODEL \d'
                     r'|\bDESIGN\b')
THIS_FILE = Path(__file__).resolve()


def _sources():
    """Text files of the package and the tests (this file excluded: it names the patterns)."""
    for folder in ('moor_ros', 'test'):
        for path in sorted((ROOT / folder).rglob('*')):
            if (path.is_file() and path.suffix in SOURCE_SUFFIXES and '__pycache__' not in
                    path.parts and path.resolve() != THIS_FILE):
                yield path


def _sections(name: str) -> set:
    """Section numbers ``n`` of the ``## n. Title`` headings of docs/<name>."""
    return {int(n) for n in HEADING.findall((DOCS / name).read_text(encoding='utf-8'))}


def _references():
    """(file, line number, document, section) of every docs reference."""
    out = []
    for path in list(_sources()) + [ROOT / 'README.md'] + sorted(DOCS.glob('*.md')):
        for number, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1):
            for match in REFERENCE.finditer(line):
                for section in re.findall(r'§(\d+)', match.group(2)):
                    out.append((path.relative_to(ROOT), number, match.group(1), int(section)))
    return out


def test_the_documents_exist_with_their_numbered_sections():
    assert _sections('model.md') >= set(range(1, 13))  # §1 frames ... §12 field monitoring
    assert _sections('interface.md') >= set(range(1, 10))  # §1 what it is ... §9 tests
    assert _sections('validation.md') >= set(range(1, 9))  # §1 what it computes ... §8 field
    assert _sections('performance.md') >= set(range(1, 8))  # §1 the bench table ... §7 tests
    assert _sections('moordyn.md') >= set(range(1, 6))  # §1 the format ... §5 MoorPy, MoorDyn
    assert sorted(path.name for path in DOCS.glob('*.md')) == sorted(DOCUMENTS)


def test_the_references_are_found_at_all():
    refs = _references()
    documents = {doc for _, _, doc, _ in refs}
    assert len(refs) >= 50 and documents == set(DOCUMENTS)


@pytest.mark.parametrize('document', DOCUMENTS)
def test_every_reference_names_an_existing_section(document):
    sections = _sections(document)
    refs = [r for r in _references() if r[2] == document]
    missing = [f'{path}:{number}: docs/{doc} §{section}' for path, number, doc, section in refs
               if section not in sections]
    assert refs and missing == []


def test_every_referenced_document_exists():
    missing = sorted({doc for _, _, doc, _ in _references() if not (DOCS / doc).is_file()})
    assert missing == []


def test_no_file_refers_to_texts_outside_the_repository():
    hits = []
    for path in _sources():
        for number, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f'{path.relative_to(ROOT)}:{number}: {line.strip()}')
    assert hits == []


def test_the_checks_catch_a_bad_reference():
    assert OUTSIDE.search('see MODEL §3') and OUTSIDE.search('(MODEL 8)')
    assert OUTSIDE.search('from shared/MODEL.md section 8') and OUTSIDE.search('DESIGN.md §5')
    assert not OUTSIDE.search('MODEL_ERROR_PARAMETERS, moor_ros.model, docs/model.md §8')
    match = REFERENCE.search('(docs/model.md §1, §8)')
    assert match.group(1) == 'model.md' and re.findall(r'§(\d+)', match.group(2)) == ['1', '8']
    assert 99 not in _sections('model.md')


def _readme_tree() -> set:
    """Folders of the README's package tree, as paths relative to the repository root."""
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    block = re.search(r'^## Code layout$.*?^```text$(.*?)^```$', text, re.MULTILINE | re.DOTALL)
    assert block is not None, 'README.md: no ```text tree under "## Code layout"'
    folders, stack = set(), []
    for line in block.group(1).strip('\n').splitlines():
        name = line.split()[0]
        depth = (len(line) - len(line.lstrip(' '))) // 2
        assert name.endswith('/'), f'README tree: {line.strip()!r} is not a folder'
        stack[depth:] = [name.rstrip('/')]
        folders.add('/'.join(stack))
    return folders


def _packages() -> set:
    """Every directory of ``moor_ros/`` with an ``__init__.py``, relative to the root."""
    return {str(path.parent.relative_to(ROOT)) for path in (ROOT / 'moor_ros').rglob('__init__.py')
            if '__pycache__' not in path.parts}


DATA_FOLDERS = {'moor_ros/model/scenarios', 'moor_ros/config', 'moor_ros/docs', 'docs', 'test'}
"""Folders the README's tree may name besides the packages."""


def test_the_readme_tree_names_every_package_and_only_those():
    tree = _readme_tree()
    assert {path for path in tree if path not in DATA_FOLDERS} == _packages()
    assert all((ROOT / path).is_dir() for path in tree)
    assert {'docs', 'test', 'moor_ros', 'moor_ros/model/lines/drag'} <= tree
