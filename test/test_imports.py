# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The package's import graph: no module imports, directly or through others, itself."""

import ast
from pathlib import Path

import pytest

pytestmark = pytest.mark.model

PACKAGE = Path(__file__).resolve().parents[1] / 'moor_ros'


def import_graph() -> dict:
    """Return ``{module: {modules of the package it imports}}``.

    Every import is counted, also those inside functions: a late import still ties the two
    modules together.
    """
    modules = {}
    for path in PACKAGE.rglob('*.py'):
        parts = path.relative_to(PACKAGE.parent).with_suffix('').parts
        name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
        modules[name] = path
    graph = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == '__init__.py' else name.rpartition('.')[0]
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split('.')[:len(package.split('.')) - node.level + 1]
                    target = '.'.join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ''
                for alias in node.names:
                    full = f'{target}.{alias.name}'
                    if full in modules:
                        graph[name].add(full)
                    elif target in modules:
                        graph[name].add(target)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names if a.name in modules)
        graph[name].discard(name)
    return graph


def cycles(graph: dict) -> list:
    """Return the strongly connected groups of more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    group = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        group.append(member)
                        if member == node:
                            break
                    if len(group) > 1:
                        out.append(sorted(group))
            elif child not in index:
                index[child] = low[child] = counter[0]
                counter[0] += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph[child]))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return out


def test_the_cycle_finder_finds_a_planted_cycle():
    assert cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c']]
    assert cycles({'a': {'b'}, 'b': set()}) == []


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert len(graph) > 50
    assert 'moor_ros.model.system' in graph['moor_ros.model.equilibrium']  # edges are found
    assert cycles(graph) == []


def test_the_model_imports_nothing_of_ros_or_the_tools():
    for name, imported in import_graph().items():
        if name.startswith('moor_ros.model'):
            assert all(m.startswith('moor_ros.model') for m in imported), (name, imported)


def test_the_bag_package_imports_only_itself_and_the_error_hierarchy():
    graph = import_graph()
    bag = {name: imported for name, imported in graph.items()
           if name == 'moor_ros.bag' or name.startswith('moor_ros.bag.')}
    assert len(bag) >= 8
    assert 'moor_ros.model.errors' in bag['moor_ros.bag.writer']  # edges are found
    for name, imported in bag.items():
        outside = {m for m in imported if not m.startswith('moor_ros.bag')}
        assert outside <= {'moor_ros.model.errors'}, (name, outside)
