# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor scenario check FILE` and `moor scenario show NAME` (docs/scenario.md §1).

check: exit 0 when the file is valid and no plausibility check has error severity, 1 when it
is invalid or one has, 2 on a usage error; show: a built-in as YAML that loads back to the same
scenario, every key commented with its unit and description.
"""

from dataclasses import replace
import json
from pathlib import Path
import subprocess
import sys
import types

from moor_ros.cli.main import main
from moor_ros.model import scenario
import pytest
import yaml

FPSO_CHAIN = Path(__file__).resolve().parent / 'data' / 'fpso_chain.yaml'
MOOR = [sys.executable, '-m', 'moor_ros.cli']


def moor(*args, cwd=None):
    return subprocess.run(MOOR + list(args), capture_output=True, text=True, timeout=120,
                          cwd=cwd)


@pytest.fixture
def no_checks(monkeypatch):
    """Run without the plausibility checks (whether or not the module is there)."""
    monkeypatch.setitem(sys.modules, 'moor_ros.model.checks', None)  # import -> ImportError


def _fake_checks(monkeypatch, *found):
    module = types.ModuleType('moor_ros.model.checks')
    module.run_checks = lambda sc: [types.SimpleNamespace(code=c, severity=s, message=m,
                                                          values={'line': 'line5'})
                                    for c, s, m in found]
    monkeypatch.setitem(sys.modules, 'moor_ros.model.checks', module)


def test_check_of_a_valid_file_exits_0(no_checks, capsys):
    assert main(['scenario', 'check', str(FPSO_CHAIN)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == (f'{FPSO_CHAIN}: valid: scenario fpso, 8 lines, 1 line types, 8 buoys, '
                      f'0 clump weights')
    assert out[1] == 'checks: plausibility checks not available (no moor_ros.model.checks)'


def test_check_of_an_invalid_file_exits_1_with_the_reason(tmp_path):
    text = FPSO_CHAIN.read_text().replace('external_load:', 'external_laod:')
    path = tmp_path / 'typo.yaml'
    path.write_text(text)
    proc = moor('scenario', 'check', str(path))
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout == (f'{path}: invalid: vessel.external_laod: unknown key; did you mean '
                           f'external_load?\n')
    proc = moor('scenario', 'check', str(path), '--json')
    doc = json.loads(proc.stdout)
    assert proc.returncode == 1 and doc['valid'] is False and doc['ok'] is False
    assert doc['error'].startswith('vessel.external_laod: unknown key')


def test_check_of_malformed_yaml_exits_1(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('name: x\nwater: {density: 1025\n')
    assert moor('scenario', 'check', str(path)).returncode == 1


@pytest.mark.parametrize('argv, needle', [
    (['scenario'], 'give an action: check FILE or show NAME'),
    (['scenario', 'check', 'no-such-file.yaml'], 'no-such-file.yaml: no such file'),
    (['scenario', 'show', 'paper-g9'], "unknown built-in scenario 'paper-g9'"),
    (['scenario', 'show', str(FPSO_CHAIN)], 'unknown built-in scenario'),
    (['scenario', 'lint', 'x.yaml'], 'invalid choice'),
])
def test_usage_errors_exit_2_with_one_line(argv, needle):
    proc = moor(*argv)
    assert proc.returncode == 2 and proc.stdout == ''
    assert len(proc.stderr.splitlines()) == 1 and needle in proc.stderr, proc.stderr


def test_check_runs_the_plausibility_checks_and_an_error_fails_it(monkeypatch, capsys):
    _fake_checks(monkeypatch, ('utilisation', 'warn', 'line5 at 0.7 of its MBL'))
    assert main(['scenario', 'check', 'fpso']) == 0
    assert capsys.readouterr().out.splitlines()[1:] == [
        'checks:', '  warn  utilisation: line5 at 0.7 of its MBL']
    _fake_checks(monkeypatch, ('kilonewtons', 'error', 'breaking_strength looks like kN'),
                 ('clearance', 'info', 'fine'))
    assert main(['scenario', 'check', 'fpso', '--json']) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc['valid'] is True and doc['ok'] is False and doc['checks_available'] is True
    assert doc['checks'][0] == {'code': 'kilonewtons', 'severity': 'error',
                                'message': 'breaking_strength looks like kN',
                                'values': {'line': 'line5'}}
    assert doc['summary'] == {'name': 'fpso', 'lines': 8, 'line_types': 2, 'buoys': 8,
                              'clumps': 1}


@pytest.mark.parametrize('name', scenario.builtin_names())
def test_show_prints_a_builtin_that_loads_back_to_the_same_scenario(name, capsys):
    assert main(['scenario', 'show', name]) == 0
    text = capsys.readouterr().out
    again = scenario.parse(yaml.safe_load(text))
    assert replace(again, source=None) == replace(scenario.load(name), source=None)
    keyed = [line for line in text.splitlines()
             if ':' in line.split('#')[0] and not line.lstrip().startswith('#')]
    entries = {'paper_chain', 'r4_studless_120', 'polyester_200'}  # names of line types
    uncommented = [line for line in keyed if '  # ' not in line
                   and line.strip().rstrip(':') not in entries]
    assert uncommented == []


def test_show_comments_each_key_with_unit_and_description(capsys):
    assert main(['scenario', 'show', 'fpso']) == 0
    lines = capsys.readouterr().out.splitlines()
    assert '  depth: 1200.0  # [m] water depth h (the seabed is flat, at z = −h)' in lines
    assert any(line.strip().startswith('- distance_from_anchor: 800.0  # [m] where the clump '
                                       'weight is attached') for line in lines)
    assert any(line.strip() == 'pretension: 1.5e+06  # [N] horizontal tension at the fairlead '
                               'from which the anchor is placed (the pretension rule, §2)'
               for line in lines)
    assert not any('x-' in line.split('#')[0] for line in lines)
