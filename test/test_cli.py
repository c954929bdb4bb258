# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The `moor` command line: JSON contract, CSV output, and one-line errors with exit 2."""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

MOOR = [sys.executable, '-m', 'moor_ros.cli']


def run(*args, cwd=None):
    return subprocess.run(MOOR + list(args), capture_output=True, text=True, timeout=300,
                          cwd=cwd, env=dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1])))


@pytest.fixture(scope='module')
def g1_json():
    proc = run('equilibrium', '--scenario', 'paper-g1', '--json')
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_equilibrium_json_has_the_contract_keys(g1_json):
    doc = g1_json
    assert doc['converged'] is True
    assert set(doc['vessel']) == {'x', 'y', 'yaw'}
    assert doc['g'] == 9.81 and doc['water_depth'] == 750.0
    keys = {'name', 'h1', 'h2A', 'h2B', 'tension_fairlead', 'tension_anchor',
            'horizontal_tension_ac', 'horizontal_tension_sc', 'anchor', 'fairlead',
            'length_ac', 'length_sc', 'weight_per_length'}
    assert len(doc['lines']) == 4
    for line in doc['lines']:
        assert keys <= set(line)
        assert line['length_ac'] + line['length_sc'] == 1500.0
        assert line['anchor'][2] == -750.0 and line['fairlead'][2] == 0.0
    for buoy in doc['buoys']:
        assert {'x', 'y', 'z', 'diameter', 'net_buoyancy', 'position'} <= set(buoy)
    st = doc['stability']
    assert st['region'] in ('I', 'II', 'III')
    assert st['margin'] == pytest.approx(-st['eigenvalues'][0][0])
    assert len(st['eigenvalues']) == 30
    reals = [e[0] for e in st['eigenvalues']]
    assert reals == sorted(reals, reverse=True)


def test_equilibrium_text_report(g1_json):
    proc = run('equilibrium', '--scenario', 'paper-g1')
    assert proc.returncode == 0
    assert 'region I' in proc.stdout and 'line1' in proc.stdout
    assert f"x = {g1_json['vessel']['x']:.3f} m" in proc.stdout


def test_region_two_reports_its_mirror_equilibria():
    proc = run('equilibrium', '--scenario', 'paper-g1', '--set', 'buoy_diameter=5.5', '--json')
    doc = json.loads(proc.stdout)
    assert doc['stability']['region'] == 'II'
    yaws = sorted(m['vessel']['yaw'] for m in doc['mirror_equilibria'])
    assert len(yaws) == 2 and yaws[0] == pytest.approx(-yaws[1]) and yaws[1] > 0.01


MIRRORS = (('line1', 'line2'), ('line3', 'line4'))
CONDITIONS = ['intact'] + [f'line{k} failed' for k in range(1, 5)] + \
    [f'line{k}.buoy1 lost' for k in range(1, 5)]


@pytest.fixture(scope='module', params=['paper-g1', 'paper-g2'])
def damaged_json(request):
    proc = run('equilibrium', '--scenario', request.param, '--damaged', '--json')
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def _mirror(name):
    return {a: b for pair in MIRRORS for a, b in (pair, pair[::-1])}.get(name, name)


def test_damaged_check_mirrors_symmetric_lines_and_loads_the_rest_more(damaged_json):
    doc = damaged_json
    assert doc['water_depth'] == 750.0
    by = {d['condition']: d for d in doc['damaged']}
    assert [d['condition'] for d in doc['damaged']] == CONDITIONS
    assert all(d['converged'] for d in doc['damaged'])
    intact = by['intact']
    assert intact['offset'] == 0.0 and intact['heading_change'] == 0.0
    assert intact['allowed_utilisation'] == pytest.approx(1 / 1.67, rel=1e-12)
    assert doc['safety_factors'] == {'intact': 1.67, 'damaged': 1.25}
    # the intact check is the plain equilibrium; utilisation >= every end tension / MBS
    for line in doc['lines']:
        u = line['utilisation']
        assert u == pytest.approx(intact['utilisation'][line['name']], rel=1e-9)
        assert u * 5.159e6 >= max(line['tension_fairlead'], line['tension_anchor']) * (1 - 1e-9)
    for a, b in MIRRORS:
        for kind in ('{} failed', '{}.buoy1 lost'):
            first, second = by[kind.format(a)], by[kind.format(b)]
            assert first['allowed_utilisation'] == pytest.approx(1 / 1.25, rel=1e-12)
            assert first['offset'] > 1.0
            assert second['offset'] == pytest.approx(first['offset'], rel=1e-6)
            assert second['vessel']['x'] == pytest.approx(first['vessel']['x'], rel=1e-6)
            assert second['vessel']['y'] == pytest.approx(-first['vessel']['y'], rel=1e-6)
            assert second['vessel']['yaw'] == pytest.approx(-first['vessel']['yaw'], rel=1e-6)
            assert second['max_utilisation'] == pytest.approx(first['max_utilisation'],
                                                              rel=1e-6)
            assert second['max_utilisation_line'] == _mirror(first['max_utilisation_line'])
            for name, u in first['utilisation'].items():
                assert second['utilisation'][_mirror(name)] == pytest.approx(u, rel=1e-6)
    for a, b in MIRRORS + tuple(m[::-1] for m in MIRRORS):
        failed = by[f'{a} failed']
        assert set(failed['utilisation']) == set(intact['utilisation']) - {a}
        # the symmetric partner of a failed line takes over part of its load
        assert failed['utilisation'][b] > intact['utilisation'][b] * 1.01
        lost = by[f'{a}.buoy1 lost']  # a line without its buoy hangs heavier
        assert lost['utilisation'][a] > intact['utilisation'][a] * 1.2
        assert lost['max_utilisation_line'] == a


def test_damaged_check_prints_one_row_per_condition():
    proc = run('equilibrium', '--scenario', 'paper-g2', '--damaged')
    assert proc.returncode == 0, proc.stderr
    table = proc.stdout.split('one-line-damaged check')[1].splitlines()
    rows = [r for r in table if r.split('  ')[0] in CONDITIONS]
    assert [r.split('  ')[0] for r in rows] == CONDITIONS
    assert all(' I ' in r for r in rows) and '1/1.25 = 0.800 damaged' in table[1]


def test_simulate_writes_csv_atomically_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / 'run.csv'
    proc = run('simulate', '--scenario', 'paper-g2', '--duration', '60', '--interval', '5',
               '--perturb', 'vessel.y=2', '--output', str(out))
    assert proc.returncode == 0, proc.stderr
    rows = out.read_text().splitlines()
    header = rows[0].split(',')
    assert header[:7] == ['t', 'vessel.u', 'vessel.v', 'vessel.r', 'vessel.x', 'vessel.y',
                          'vessel.psi'] and len(header) == 31
    assert len(rows) == 1 + 13
    first = dict(zip(header, map(float, rows[1].split(','))))
    last = dict(zip(header, map(float, rows[-1].split(','))))
    assert first['t'] == 0.0 and last['t'] == 60.0
    assert first['vessel.y'] == pytest.approx(2.0, abs=1e-9)
    assert abs(last['vessel.y']) < 2.0  # region I: the sway offset starts to decay
    before = out.read_text()
    again = run('simulate', '--duration', '10', '--output', str(out))
    assert again.returncode == 2 and 'exists' in again.stderr and '--force' in again.stderr
    assert out.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ['run.csv']  # no temporary left behind


BAD_YAML = 'name: x\nwater: {density: 1025\n'


@pytest.mark.parametrize('args,needle', [
    (['equilibrium', '--set', 'buoy_diameter=-1'], 'diameter = -1: must be > 0'),
    (['equilibrium', '--set', 'buoy_diameter=0'], 'diameter = 0: must be > 0'),
    (['equilibrium', '--set', 'suspended_length=1600'], 'suspended_length'),
    (['equilibrium', '--set', 'water_depth=3000'], 'cannot reach the seabed'),
    (['equilibrium', '--set', 'current_speed=-1'], 'current.speed = -1: must be >= 0'),
    (['equilibrium', '--set', 'current_speed=nan'], 'must be finite'),
    (['equilibrium', '--set', 'wind=3'], "unknown override key 'wind'"),
    (['equilibrium', '--set', 'buoy_diameter'], 'expected key=value'),
    (['equilibrium', '--set', 'buoy_diameter=big'], 'not a number'),
    (['equilibrium', '--scenario', 'paper-g9'], "unknown scenario 'paper-g9'"),
    (['equilibrium', '--scenario', '/nonexistent/file.yaml'], 'cannot read scenario file'),
    (['equilibrium', '--scenario', 'BAD'], 'malformed YAML'),
    (['equilibrium', '--nonsense'], 'unrecognized arguments'),
    (['equilibrium', '--damaged', '--safety-factors', '1.67'], 'expected INTACT,DAMAGED'),
    (['equilibrium', '--damaged', '--safety-factors', '0.9,1.25'], 'finite number >= 1'),
    (['equilibrium', '--damaged', '--safety-factors', '1.67,x'], "'x' is not a number"),
    (['simulate', '--duration', '-5'], '--duration'),
    (['simulate', '--perturb', 'vessel.q=1', '--output', 'OUT'], '--perturb'),
    (['simulate', '--output', '/nonexistent/dir/x.csv'], 'does not exist'),
    (['teleport'], 'invalid choice'),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(BAD_YAML)
    args = [str(bad) if a == 'BAD' else str(tmp_path / 'o.csv') if a == 'OUT' else a
            for a in args]
    proc = run(*args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert needle in lines[0]
    assert 'Traceback' not in proc.stderr
    assert not (tmp_path / 'o.csv').exists()


def test_damaged_table_flags_overloads_and_names_missing_equilibria():
    from moor_ros.tools.results import damaged_text
    over = {'condition': 'line1.buoy1 lost', 'converged': True, 'reason': 'converged',
            'vessel': {'x': 1.0, 'y': 2.0, 'yaw': 0.0}, 'offset': 2.2,
            'max_utilisation': 0.9, 'max_utilisation_line': 'line1', 'allowed_utilisation': 0.8,
            'lines_over_allowed': ['line1'], 'region': 'II', 'margin': -1e-4}
    lost = {'condition': 'line1 failed', 'converged': False, 'reason': 'Newton failed'}
    rows = damaged_text([over, lost], (1.67, 1.25)).splitlines()
    assert rows[3].startswith('line1.buoy1 lost') and '0.900! ' in rows[3]
    assert rows[4] == f"{'line1 failed':20} no equilibrium: Newton failed"
    assert rows[5] == '! a line above the allowed utilisation'


def test_help_lists_exactly_the_registered_subcommands_and_each_has_help(capsys):
    from importlib.metadata import entry_points
    import pkgutil

    import moor_ros.cli
    from moor_ros.cli.main import COMMANDS, main
    names = [name for name, _, _ in COMMANDS]
    proc = run('--help')
    assert proc.returncode == 0, proc.stderr
    section = proc.stdout.split('positional arguments:')[1].split('options:')[0]
    listed = [line.split()[0] for line in section.splitlines()
              if line.startswith('    ') and not line.startswith('     ')]
    assert listed == names
    assert 'sensitivity' in names and 'field-eval' in names
    for name, module, text in COMMANDS:
        with pytest.raises(SystemExit) as stop:
            main([name, '--help'])
        assert stop.value.code == 0, name
        out = ' '.join(capsys.readouterr().out.split())
        assert out.startswith(f'usage: moor {name} ') and module.DESCRIPTION[:40] in out
    # one module per subcommand: every module of the package but the parser's own is registered
    modules = {info.name for info in pkgutil.iter_modules(moor_ros.cli.__path__)}
    assert modules - {'main', 'arguments', '__main__'} == {m.__name__.rsplit('.', 1)[1]
                                                           for _, m, _ in COMMANDS}
    (script,) = entry_points(group='console_scripts', name='moor')
    assert script.value == 'moor_ros.cli.main:main'
