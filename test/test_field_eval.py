# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor field-eval`: the identification on a simulated sensor stream, without ROS."""

import json

from moor_ros.cli.main import main
from moor_ros.model.errors import ScenarioError
from moor_ros.tools.field_eval import parse_model_error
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
    (['--intact', '--seed', 'x'], 'invalid int value'),
    (['--intact', '--set', 'current_speed=-1'], 'must be >= 0'),
])
def test_bad_input_exits_2_with_one_line(capsys, args, needle):
    assert main(['field-eval', *args]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0] and 'Traceback' not in err and not out
