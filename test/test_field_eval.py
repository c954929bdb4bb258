# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor field-eval`: the identification on a simulated sensor stream, without ROS."""

import ast
import dataclasses
import json
import math
from pathlib import Path

from moor_ros.cli.main import main
from moor_ros.model.errors import ScenarioError
from moor_ros.model.integrity.identify import Identifier
from moor_ros.model.scenario import load
from moor_ros.monitor import integrity as integrity_module
from moor_ros.tools import field_eval
from moor_ros.tools.field_eval import parse_model_error, run_one, RunSettings
import pytest

ERROR_A = 'hull=1.15,weight=0.85,surge=50e3,sway=30e3,yaw=0'

pytestmark = pytest.mark.timeout(300)


def _run(capsys, *args):
    code = main(['field-eval', '--scenario', 'paper-g2', '--json', *args])
    out, err = capsys.readouterr()
    return code, json.loads(out), err


def test_line_failure_with_load_cells_is_identified(capsys):
    code, doc, err = _run(capsys, '--fail', 'line3@300', '--duration', '800', '--rate', '1',
                          '--model-error', ERROR_A)
    assert code == 0
    (run,) = doc['runs']
    assert doc['settings']['model_error'] == 'hull=1.15,weight=0.85,surge=50000,sway=30000,yaw=0'
    assert run['injected'] == [{'at_s': 300.0, 'condition': 'line3 failed'}]
    assert (run['identified'], run['correct'], run['final_state']) == (
        'line3 failed', True, 'identified')
    assert run['false_identifications'] == 0
    assert 0.0 < run['delay'] <= 300.0  # declared within 5 minutes of the failure
    assert run['residual_true'] <= 1.0 < run['runner_up']['residual']
    assert run['declared'] - run['first_reached'] >= 60.0  # held for the confirm time
    progress = [line for line in err.splitlines() if line.startswith('moor field-eval: run')]
    assert len(progress) == 1 and 'wall' in progress[0]


def test_intact_run_identifies_nothing(capsys):
    # 10 Hz as the simulator publishes: at 1 Hz the filtered current is noisier and the current
    # correction (700 m of sway per m/s of cross current) turns it into a false event
    code, doc, _ = _run(capsys, '--intact', '--duration', '600', '--no-load-cells',
                        '--model-error', ERROR_A)
    assert code == 0
    (run,) = doc['runs']
    assert run['injected'] == [] and run['true_condition'] == 'intact'
    assert run['identified'] is None and run['false_identifications'] == 0
    assert run['final_state'] == 'intact'


def test_the_table_marks_an_intact_run_as_nothing_to_identify():
    """Check the ``ok`` column: ``-`` for an intact run, ``yes``/``loc``/``no`` for a failure."""
    nan = math.nan
    intact = field_eval.RunResult(
        injected=(), true_condition='intact', identified=None, correct=False,
        first_reached=nan, declared=nan, delay=nan, false_identifications=0, events=0,
        first_event=nan, event_time=nan, final_state='intact', final_message='', residual_true=nan,
        runner_up=(None, nan), best_two=(), undetectable=(), candidates=(), located=False, seed=0,
        signature_currents=(), simulated=600.0, failure='', wall=1.0)
    assert field_eval.run_line(intact).split()[:3] == ['intact', '-', '-']
    missed = dataclasses.replace(intact, injected=((300.0, 'line3 failed'),),
                                 true_condition='line3 failed', final_state='event')
    assert field_eval.run_line(missed).split()[3] == 'no'
    located = dataclasses.replace(missed, located=True)
    assert field_eval.run_line(located).split()[3] == 'loc'
    found = dataclasses.replace(missed, identified='line3 failed', correct=True)
    assert field_eval.run_line(found).split()[4] == 'yes'


def test_seeds_repeat_every_run_with_the_next_noise_seeds(capsys):
    code, doc, err = _run(capsys, '--intact', '--duration', '30', '--rate', '1', '--seed', '4',
                          '--seeds', '2')
    assert code == 0
    assert [run['seed'] for run in doc['runs']] == [4, 5]
    assert all(run['located'] is False and run['candidates'] == [] for run in doc['runs'])
    assert [line for line in err.splitlines() if 'seed 5' in line]


def test_model_error_values():
    error = parse_model_error('hull=0.85,sway=30e3')
    assert (error.hull_scale, error.chain_weight_scale, error.external_load) == (
        0.85, 1.0, (0.0, 30e3, 0.0))
    assert parse_model_error('none').none
    with pytest.raises(ScenarioError, match='not a number'):
        parse_model_error('hull=big')


@pytest.mark.parametrize('args, needle', [
    ([], 'exactly one of --fail, --all or --intact'),
    (['--intact', '--all'], 'exactly one of'),
    (['--fail', 'line9@600'], 'line9'),
    (['--fail', 'line3@5000'], 'the time must lie in'),
    (['--fail', 'line3'], 'expected LINE@SECONDS'),
    (['--all', '--at', '-1'], '--at -1.0'),
    (['--intact', '--rate', '0'], '--rate 0.0'),
    (['--intact', '--duration', 'nan'], '--duration nan'),
    (['--intact', '--model-error', 'hull=0'], 'must be a finite number > 0'),
    (['--intact', '--model-error', 'mass=2'], 'KEY one of hull, weight'),
    (['--intact', '--weather', 'gust=-0.1'], 'weather.gust = -0.1: must be a finite number >= 0'),
    (['--intact', '--weather', 'storm=2'], 'KEY one of gust, gust_time'),
    (['--intact', '--weather', 'turn=far'], "'far' is not a number"),
    (['--intact', '--seed', 'x'], 'invalid int value'),
    (['--intact', '--seeds', '0'], '--seeds 0'),
    (['--intact', '--set', 'current_speed=-1'], 'must be >= 0'),
])
def test_bad_input_exits_2_with_one_line(capsys, args, needle):
    assert main(['field-eval', *args]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0] and 'Traceback' not in err and not out


def test_a_run_goes_through_the_monitors_integrity_policy(monkeypatch):
    """Check that a field-eval run is the monitor's integrity policy at work.

    Every sample reaches the identifier through :meth:`Integrity.add`, every identifier update
    is one of :meth:`Integrity.update` (whose last verdict is the run's), the far check is the
    policy's, and the signature computations are exactly the ones :meth:`Integrity.request`
    asked for.
    """
    policy = integrity_module.Integrity
    calls = {'add': 0, 'update': [], 'request': [], 'far': 0, 'identifier': 0}
    add, update, request = policy.add, policy.update, policy.request
    far, identifier_update = integrity_module.far, Identifier.update

    def counted_add(self, sample):
        calls['add'] += 1
        return add(self, sample)

    def counted_update(self, t):
        verdict = update(self, t)
        calls['update'].append((t, verdict))
        return verdict

    def counted_request(self, scenario):
        asked = request(self, scenario)
        if asked:
            calls['request'].append(scenario)
        return asked

    def counted_far(a, b):
        calls['far'] += 1
        return far(a, b)

    def counted_identifier_update(self, t=None):
        calls['identifier'] += 1
        return identifier_update(self, t)

    monkeypatch.setattr(policy, 'add', counted_add)
    monkeypatch.setattr(policy, 'update', counted_update)
    monkeypatch.setattr(policy, 'request', counted_request)
    monkeypatch.setattr(integrity_module, 'far', counted_far)
    monkeypatch.setattr(Identifier, 'update', counted_identifier_update)
    # 150 s: the signatures wait for the measured current to settle (some 100 samples)
    result = run_one(load('paper-g2'), (), RunSettings(duration=150.0, rate=1.0))
    assert calls['add'] == 151
    assert [t for t, _ in calls['update']] == [10.0 * k for k in range(16)]
    assert calls['identifier'] == len(calls['update'])  # no identifier beside the policy's
    assert result.final_state == calls['update'][-1][1].state
    assert len(calls['request']) == len(result.signature_currents) >= 1
    asked_at = result.signature_currents[0][0]
    assert calls['far'] >= len([t for t, _ in calls['update'] if t > asked_at])  # after it
    for scenario, (_, speed, direction) in zip(calls['request'], result.signature_currents):
        assert (scenario.current_speed, scenario.current_direction) == pytest.approx(
            (speed, math.radians(direction)), abs=1e-12)


def test_the_monitor_node_and_field_eval_share_one_integrity_policy():
    from moor_ros.ros import monitor_node
    assert monitor_node.Integrity is integrity_module.Integrity
    assert field_eval.Integrity is integrity_module.Integrity
    tree = ast.parse(Path(field_eval.__file__).read_text(encoding='utf-8'))
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    names |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    names |= {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
    copied = {'Identifier', 'set_signatures', 'compute', 'compute_with_confusions', 'far',
              'RECOMPUTE_SPEED', 'RECOMPUTE_TURN', 'SIGNATURE_DURATION', 'add_pose',
              'add_current', 'add_tensions'}
    assert not names & copied  # no identifier, far check or signature cache of its own


WEATHER = 'gust=0.07,gust_time=130,turn=10,turn_time=1800,current=0.05,current_time=3600,step=20'
"""The slowly varying weather of docs/validation.md §12 (NPD's slow gusts at 10 m/s)."""


def test_a_failure_in_slowly_varying_weather_is_seen_and_located(capsys):
    """Check the short CI version of the 3-hour weather runs (issue 20, partly met).

    10 m/s of wind toward 150 deg with NPD's slow gusts, a turning wind and a varying current:
    line3 failing after 5 minutes is an event at the first update after it, line3 failed is the
    best-fitting condition by far and nothing wrong is identified. (It is not identified: the
    environment correction's error before the failure, 2-2.5 m in these gusts, is in the fitted
    history and keeps line3 failed just above the accept bar, residual 1.2; docs/validation.md
    §12.)
    """
    code = main(['field-eval', '--scenario', 'paper-g2-ocimf', '--set', 'wind_speed=10',
                 '--set', 'wind_direction=150', '--fail', 'line3@300', '--duration', '480',
                 '--rate', '1', '--weather', WEATHER, '--json'])
    out, _ = capsys.readouterr()
    doc = json.loads(out)
    assert code == 0
    assert doc['settings']['weather'] == ('gust=0.07,gust_time=130,turn=10,turn_time=1800,'
                                          'current=0.05,current_turn=0,current_time=3600,'
                                          'step=20')
    (run,) = doc['runs']
    assert run['false_identifications'] == 0 and run['identified'] in (None, 'line3 failed')
    assert 300.0 <= run['first_event'] <= 320.0 and run['events'] == 1
    (best, best_r), (_, second_r) = [(b['key'], b['residual']) for b in run['best_two']]
    assert best == 'line3_failed' and second_r > 3.0 * best_r
