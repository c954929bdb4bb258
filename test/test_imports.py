# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The package's import graph: a declared table of layers, and no import circle.

:data:`LAYERS` names every part of the package and the parts it may import. The physics
(``model``) knows nothing of the monitor, ROS, the bag or the command line; the monitor's logic
(``monitor``) knows no ROS; the nodes (``ros``) adapt the monitor and the model; the offline
tools, the benchmark and the command line sit on top.
"""

import ast
from pathlib import Path

import pytest

pytestmark = pytest.mark.model

PACKAGE = Path(__file__).resolve().parents[1] / 'moor_ros'


def module_sources() -> dict:
    """Return ``{module: (is_package, source)}`` of every module of the package."""
    out = {}
    for path in PACKAGE.rglob('*.py'):
        parts = path.relative_to(PACKAGE.parent).with_suffix('').parts
        name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
        out[name] = (path.name == '__init__.py', path.read_text(encoding='utf-8'))
    return out


def imported(source: str, package: str) -> list:
    """Return ``(module, name)`` of every import in ``source``, relative ones made absolute.

    ``from A import n`` gives ``(A, 'n')``, ``import A`` gives ``(A, None)``; every import is
    counted, also those inside functions.

    Args:
        source: a module's text.
        package: the package the module's relative imports start from.
    """
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split('.')[:len(package.split('.')) - node.level + 1]
                target = '.'.join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ''
            out += [(target, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            out += [(alias.name, None) for alias in node.names]
    return out


def import_graph() -> dict:
    """Return ``{module: {modules of the package it imports}}``.

    Every import is counted, also those inside functions: a late import still ties the two
    modules together.
    """
    modules = module_sources()
    graph = {name: set() for name in modules}
    for name, (is_package, source) in modules.items():
        package = name if is_package else name.rpartition('.')[0]
        for target, alias in imported(source, package):
            full = f'{target}.{alias}' if alias else target
            if full in modules:
                graph[name].add(full)
            elif target in modules:
                graph[name].add(target)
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


MODEL_CORE = 'moor_ros.model'
MODEL = {'moor_ros.model.errors', 'moor_ros.model.parameters', 'moor_ros.model.registry',
         'moor_ros.model.lines', 'moor_ros.model.lines.drag', 'moor_ros.model.hull', MODEL_CORE,
         'moor_ros.model.catastrophe', 'moor_ros.model.integrity', 'moor_ros.model.checks'}
LAYERS = {  # part -> the other parts it may import
    'moor_ros.model.errors': set(),
    'moor_ros.model.parameters': set(),
    'moor_ros.model.registry': {'moor_ros.model.errors'},  # the registries' shared check
    'moor_ros.model.lines': {'moor_ros.model.errors'},
    'moor_ros.model.lines.drag': {'moor_ros.model.errors', 'moor_ros.model.registry',
                                  'moor_ros.model.lines'},
    'moor_ros.model.hull': {'moor_ros.model.errors', 'moor_ros.model.registry'},
    MODEL_CORE: {'moor_ros.model.errors', 'moor_ros.model.parameters', 'moor_ros.model.lines',
                 'moor_ros.model.lines.drag', 'moor_ros.model.hull'},
    # the distances to overload use the integrity's line utilisation and safety factors
    'moor_ros.model.catastrophe': {'moor_ros.model.errors', 'moor_ros.model.parameters',
                                   MODEL_CORE, 'moor_ros.model.integrity'},
    'moor_ros.model.integrity': {'moor_ros.model.errors', 'moor_ros.model.parameters',
                                 'moor_ros.model.lines', MODEL_CORE},
    'moor_ros.model.checks': {'moor_ros.model.errors', MODEL_CORE, 'moor_ros.model.integrity'},
    'moor_ros.monitor': MODEL,
    'moor_ros.bag': {'moor_ros.model.errors'},
    'moor_ros.ros': MODEL | {'moor_ros.monitor', 'moor_ros.bag'},
    'moor_ros.tools': MODEL | {'moor_ros.monitor', 'moor_ros.bag', 'moor_ros.ros'},
    'moor_ros.bench': MODEL | {'moor_ros.bag', 'moor_ros.ros', 'moor_ros.tools'},
    'moor_ros.cli': MODEL | {'moor_ros.tools', 'moor_ros.bench'},
    'moor_ros': set(),
}
# modules of the model's core that are a floor of their own
SEPARATE = {'moor_ros.model.errors', 'moor_ros.model.parameters', 'moor_ros.model.registry'}


def part(module: str) -> str:
    """Return the part of :data:`LAYERS` a module belongs to: the longest that contains it."""
    if module in SEPARATE:
        return module
    found = [p for p in LAYERS if module == p or module.startswith(p + '.')]
    return max(found, key=len)


def layer_violations(graph: dict) -> list:
    """Return the imports between two parts that :data:`LAYERS` does not allow."""
    out = []
    for name, imported in sorted(graph.items()):
        for target in sorted(imported):
            if part(target) != part(name) and part(target) not in LAYERS[part(name)]:
                out.append(f'{name} -> {target}')
    return out


def test_the_layer_table_is_itself_without_a_circle():
    assert set().union(*LAYERS.values()) <= set(LAYERS)
    assert cycles(LAYERS) == []


def test_every_module_belongs_to_a_declared_part():
    graph = import_graph()
    assert {part(name) for name in graph} == set(LAYERS)  # every part exists and holds code


def test_every_import_keeps_to_the_layer_table():
    assert layer_violations(import_graph()) == []


def test_the_layer_check_catches_a_forbidden_import():
    graph = import_graph()
    graph['moor_ros.model.lines.catenary'] = {'moor_ros.model.system'}  # down to the core
    graph['moor_ros.monitor.worker'] = {'moor_ros.ros.convert'}  # the monitor into ROS
    graph['moor_ros.model.errors'] = {'moor_ros.model.scenario'}  # the floor of all
    assert layer_violations(graph) == ['moor_ros.model.errors -> moor_ros.model.scenario',
                                       'moor_ros.model.lines.catenary -> moor_ros.model.system',
                                       'moor_ros.monitor.worker -> moor_ros.ros.convert']


# --- private names stay in their package ----------------------------------------------------

def _private(segment: str) -> bool:
    return segment.startswith('_') and not segment.startswith('__')


def private_imports(sources: dict) -> list:
    """Return the imports of a private name from outside the package that owns it.

    The rule: an import names a dotted path (``from A import n``: ``A.n``; ``import A``: ``A``).
    Its first private segment (one leading underscore: ``_name``, not ``__name__``) is owned by
    the path before it if that is a package, else by that module's package. Only the owner and
    the modules below it may import the name: ``moor_ros.model.lines.line`` may import
    ``moor_ros.model.lines.catenary._x`` (both in ``moor_ros.model.lines``), and
    ``moor_ros.bag.writer`` ``moor_ros.bag._mcap_internals``; ``moor_ros.model.system`` (in
    ``moor_ros.model``, above ``lines``) may not, nor may ``moor_ros.cli`` import a private
    name of ``moor_ros.tools``. Imports inside functions count too.

    Args:
        sources: ``{module: (is_package, source)}`` (see :func:`module_sources`).

    Returns:
        ``'importer: path'`` for each import that breaks the rule.
    """
    out = []
    for name, (is_package, source) in sorted(sources.items()):
        package = name if is_package else name.rpartition('.')[0]
        paths = [f'{target}.{alias}' if alias else target
                 for target, alias in imported(source, package)]
        for path in paths:
            segments = path.split('.')
            if segments[0] != 'moor_ros':
                continue
            private = next((k for k, s in enumerate(segments) if _private(s)), None)
            if private is None:
                continue
            holder = '.'.join(segments[:private])
            owner = holder if sources.get(holder, (False,))[0] else holder.rpartition('.')[0]
            if name != owner and not name.startswith(owner + '.'):
                out.append(f'{name}: {path}')
    return out


def test_no_module_imports_a_private_name_of_another_package():
    sources = module_sources()
    found = private_imports(sources)
    assert found == []


def test_the_private_import_check_catches_a_planted_import_and_allows_the_package_own():
    sources = module_sources()
    sources['moor_ros.tools.planted'] = (False, 'def f():\n'
                                                '    from moor_ros.model.lines.catenary import '
                                                'segment_raw, _solve\n')
    sources['moor_ros.model.planted'] = (False, 'from moor_ros.model.lines.catenary import _x\n'
                                                'from .lines.catenary import _y\n'
                                                'import moor_ros.bag._mcap_internals\n'
                                                'from moor_ros.bag import _mcap_internals\n')
    sources['moor_ros.model.lines.planted'] = (False, 'from .catenary import _x\n'
                                                      'from moor_ros.model.lines import _y\n'
                                                      'from moor_ros.model.lines.drag.morison '
                                                      'import _morison\n'
                                                      'print(__name__)\n')
    sources['moor_ros.bag.planted'] = (False, 'from moor_ros.bag._mcap_internals import A\n'
                                              'from moor_ros.bag.writer import __doc__\n')
    found = [v for v in private_imports(sources) if 'planted' in v]
    assert found == ['moor_ros.model.lines.planted: moor_ros.model.lines.drag.morison._morison',
                     'moor_ros.model.planted: moor_ros.model.lines.catenary._x',
                     'moor_ros.model.planted: moor_ros.model.lines.catenary._y',
                     'moor_ros.model.planted: moor_ros.bag._mcap_internals',
                     'moor_ros.model.planted: moor_ros.bag._mcap_internals',
                     'moor_ros.tools.planted: moor_ros.model.lines.catenary._solve']


# --- the tools take typed values; the command line parses ----------------------------------

def tools_parse_arguments(sources: dict) -> list:
    """Return where a module of ``moor_ros.tools`` touches the command line's arguments.

    That is: an import of argparse (anywhere in the module), a parameter named ``args`` or
    annotated ``argparse.Namespace`` / ``Namespace``, or an attribute read of a name ``args``
    (``args.out``). The tools take typed values; :mod:`moor_ros.cli` parses the strings.
    """
    out = []
    for name, (_, source) in sorted(sources.items()):
        if not (name == 'moor_ros.tools' or name.startswith('moor_ros.tools.')):
            continue
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.Import):
                out += [(name, node.lineno, f'imports {a.name}') for a in node.names
                        if a.name.split('.')[0] == 'argparse']
            elif isinstance(node, ast.ImportFrom) and (node.module or '') == 'argparse':
                out.append((name, node.lineno, 'imports from argparse'))
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                arguments = node.args
                for arg in (arguments.posonlyargs + arguments.args + arguments.kwonlyargs
                            + [a for a in (arguments.vararg, arguments.kwarg) if a]):
                    annotation = ast.unparse(arg.annotation) if arg.annotation else ''
                    if arg.arg == 'args' or annotation.endswith('Namespace'):
                        out.append((name, node.lineno, f'takes {arg.arg} {annotation}'.strip()))
            elif (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id == 'args'):
                out.append((name, node.lineno, f'reads args.{node.attr}'))
    return [f'{name}:{line} {what}' for name, line, what in sorted(out)]


def test_the_tools_parse_no_command_line():
    sources = module_sources()
    assert len([n for n in sources if n.startswith('moor_ros.tools.')]) >= 10
    assert tools_parse_arguments(sources) == []


def test_the_tools_check_catches_argparse_and_a_namespace():
    sources = {'moor_ros.tools.planted': (False, 'import argparse\n'
                                                 'def run(args, out):\n'
                                                 '    return args.out\n'
                                                 'def other(options: argparse.Namespace):\n'
                                                 '    from argparse import Namespace\n'
                                                 'def typed(out: str, workers: int = 1):\n'
                                                 '    return out\n'),
               'moor_ros.cli.planted': (False, 'import argparse\ndef main(args):\n'
                                               '    return args.out\n')}
    assert tools_parse_arguments(sources) == [
        'moor_ros.tools.planted:1 imports argparse',
        'moor_ros.tools.planted:2 takes args',
        'moor_ros.tools.planted:3 reads args.out',
        'moor_ros.tools.planted:4 takes options argparse.Namespace',
        'moor_ros.tools.planted:5 imports from argparse']
