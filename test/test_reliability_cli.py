# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Bad input to every `moor` subcommand (and `moor_replay`): exit 2, one line, no file left.

Each row of :data:`CASES` runs the command line as a separate process in a folder holding
broken scenario files and bags; it must end with exit status 2 and exactly one line on
stderr that names the problem, with no traceback, and leave no file behind (what was in the
folder before is unchanged, byte for byte). Then: atomic outputs (no half file, no silent
overwrite) and safe scenario loading (a safe loader only; loading writes nothing).
"""

from concurrent.futures import ThreadPoolExecutor
import copy
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys

from hypothesis import given, HealthCheck, settings, strategies as st
from moor_ros.bag import BagWriter
from moor_ros.model.scenario import load, load_raw
from moor_ros.ros import topics
from moor_ros.ros.dds import loopback_environment
from moor_ros.tools.outputs import OutputError, write_atomic, write_csv
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64, String

REPO = Path(__file__).resolve().parents[1]
MOOR = [sys.executable, '-m', 'moor_ros.cli']
REPLAY = [sys.executable, '-m', 'moor_ros.ros.replay']
SCENARIOS = REPO / 'moor_ros' / 'model' / 'scenarios'
CATASTROPHE = ['catastrophe', '--out', 'cat_out', '--resolution', '2x2', '--workers', '1',
               '--no-plot']
SENSITIVITY = ['sensitivity', '--out', 'sens_out', '--resolution', '2x2', '--workers', '1']
MARKER = 'PWNED'  # a file the python-tagged scenario would create if it were executed

pytestmark = [pytest.mark.timeout(300), pytest.mark.xdist_group('reliability_cli')]  # conftest.py


def _scenario_files(folder: Path):
    """Broken variants of paper-g2 beside each other in ``folder``."""
    good = (SCENARIOS / 'paper-g2.yaml').read_text()
    for text in ('  depth: 750.0', '  mass: 1.5374e8', '\nlines:\n', 'chain: paper_chain',
                 'length: 1500.0'):
        assert text in good
    head = good[:good.index('\nlines:\n')]
    files = {
        'nodepth.yaml': good.replace('  depth: 750.0', '  # depth removed'),
        'wrongtype.yaml': good.replace('  depth: 750.0', '  depth: deep'),
        'negmass.yaml': good.replace('  mass: 1.5374e8', '  mass: -1.0'),
        'nolines.yaml': head + '\nlines: 5\n',
        'chainlist.yaml': good.replace('chain: paper_chain', 'chain: [paper_chain]', 1),
        'hugeint.yaml': good.replace('  depth: 750.0', '  depth: 1' + '0' * 400),
        'longline.yaml': good.replace('length: 1500.0', 'length: 3.0e12', 1),
        'nested.yaml': 'a: ' + '[' * 5000 + ']' * 5000 + '\n',
        'malformed.yaml': 'name: x\nwater: {density: 1025\n',
        'pytag.yaml': f'!!python/object/apply:os.system ["touch {folder / MARKER}"]\n',
        'empty.yaml': '',
        'list.yaml': '- 1\n- 2\n',
    }
    for name, text in files.items():
        (folder / name).write_text(text)
    (folder / 'binary.yaml').write_bytes(b'\xff\xfe\x00 not text \x80')
    (folder / 'dir.yaml').mkdir()
    (folder / 'dir.yaml' / 'keep').write_text('')  # so the folder shows in the snapshot


def _bags(folder: Path):
    """Return a good bag, and broken copies of it, in ``folder``."""
    good = folder / 'good_bag'
    with BagWriter(good, chunk_size=4096) as writer:
        writer.add_topic('/moor/stability/margin', 'std_msgs/msg/Float64', [topics.RELIABLE_10])
        writer.add_topic('/moor/stability/region', 'std_msgs/msg/String', [topics.LATCHED])
        for i in range(400):
            stamp = 1_750_000_000_000_000_000 + i * 10_000_000
            writer.write('/moor/stability/margin', serialize_message(Float64(data=1e-3 * i)),
                         stamp)
            writer.write('/moor/stability/region', serialize_message(String(data='I')),
                         stamp + 1)
    mcap = 'good_bag_0.mcap'
    for name in ('garbage_bag', 'empty_mcap_bag', 'bad_metadata_bag', 'missing_file_bag',
                 'reported_bag'):
        shutil.copytree(good, folder / name)
    (folder / 'garbage_bag' / mcap).write_bytes(b'this is not an mcap file' * 10)
    (folder / 'empty_mcap_bag' / mcap).write_bytes(b'')
    (folder / 'bad_metadata_bag' / 'metadata.yaml').write_text(
        'rosbag2_bagfile_information: [unclosed\n')
    (folder / 'missing_file_bag' / mcap).unlink()
    (folder / 'empty_bag').mkdir()
    (folder / 'empty_bag' / 'notes.txt').write_text('no mcap here\n')
    report = folder / 'reported_bag' / 'report'
    report.mkdir()
    (report / 'margin_region.png').write_bytes(b'an earlier report')
    (folder / 'existing.csv').write_text('an earlier run\n')


@pytest.fixture(scope='module')
def workdir(tmp_path_factory):
    folder = tmp_path_factory.mktemp('bad_input')
    _scenario_files(folder)
    _bags(folder)
    return folder


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob('*')) if p.is_file()}


# (command line, text the one stderr line must contain)
CASES = [
    # equilibrium: scenario names and files
    (['equilibrium', '--scenario', 'paper-g9'], "unknown scenario 'paper-g9'"),
    (['equilibrium', '--scenario', 'missing.yaml'],
     'cannot read scenario file missing.yaml: No such file'),
    (['equilibrium', '--scenario', 'dir.yaml'], 'cannot read scenario file dir.yaml'),
    (['equilibrium', '--scenario', 'binary.yaml'], 'not UTF-8 text'),
    (['equilibrium', '--scenario', 'malformed.yaml'], 'malformed YAML at line 3'),
    (['equilibrium', '--scenario', 'nodepth.yaml'], 'water.depth: required field is missing'),
    (['equilibrium', '--scenario', 'wrongtype.yaml'], "water.depth = 'deep': must be a number"),
    (['equilibrium', '--scenario', 'nolines.yaml'], 'lines = 5: must be a non-empty list'),
    (['equilibrium', '--scenario', 'negmass.yaml'], 'vessel.mass = -1: must be > 0'),
    (['equilibrium', '--scenario', 'pytag.yaml'], 'python/object/apply:os.system'),
    (['equilibrium', '--scenario', 'empty.yaml'], 'must be a YAML mapping, got NoneType'),
    (['equilibrium', '--scenario', 'list.yaml'], 'must be a YAML mapping, got list'),
    (['equilibrium', '--scenario', 'chainlist.yaml'], "chain = ['paper_chain']: not one of"),
    (['equilibrium', '--scenario', 'hugeint.yaml'], 'water.depth = 1000'),
    (['equilibrium', '--scenario', 'longline.yaml'], 'length = 3e+12: must be <= 100000'),
    (['equilibrium', '--scenario', 'nested.yaml'], 'nested too deeply'),
    (['equilibrium', '--scenario', '/dev/zero'], '/dev/zero: not a regular file'),
    (['equilibrium', '--distances', '--parameters', 'wind'], "parameter 'wind'"),
    # scenario: usage (an invalid file is exit 1, test/test_scenario_cli.py)
    (['scenario', 'check', 'missing.yaml'], 'missing.yaml: no such file'),
    (['scenario', 'show', 'paper-g9'], "unknown built-in scenario 'paper-g9'"),
    # equilibrium: overrides
    (['equilibrium', '--set', 'buoy_diameter=0'], 'diameter = 0: must be > 0'),
    (['equilibrium', '--set', 'suspended_length=1600'], 'the line length 1500 m'),
    (['equilibrium', '--set', 'water_depth=3000'], 'cannot reach the seabed'),
    (['equilibrium', '--set', 'current_speed=nan'], 'must be finite'),
    (['equilibrium', '--set', '=3'], 'expected key=value'),
    (['equilibrium', '--nonsense'], 'unrecognized arguments'),
    # simulate
    (['simulate', '--scenario', 'nodepth.yaml', '--output', 'o.csv'],
     'water.depth: required field is missing'),
    (['simulate', '--scenario', 'pytag.yaml', '--output', 'o.csv'], 'safe loader'),
    (['simulate', '--set', 'water_depth=0', '--output', 'o.csv'], 'water.depth = 0: must be > 0'),
    (['simulate', '--set', 'buoy_diameter=-2', '--output', 'o.csv'],
     'diameter = -2: must be > 0'),
    (['simulate', '--set', 'current_speed=-1', '--output', 'o.csv'],
     'current.speed = -1: must be >= 0'),
    (['simulate', '--set', 'current_speed=inf', '--output', 'o.csv'], 'must be finite'),
    (['simulate', '--set', 'wind=3', '--output', 'o.csv'], "unknown override key 'wind'"),
    (['simulate', '--set', 'water_depth=deep', '--output', 'o.csv'], 'not a number'),
    (['simulate', '--duration', 'nan', '--output', 'o.csv'], '--duration nan'),
    (['simulate', '--interval', '0', '--output', 'o.csv'], '--interval 0'),
    (['simulate', '--perturb', 'vessel.y=inf', '--output', 'o.csv'], 'must be finite'),
    (['simulate', '--output', 'existing.csv'], 'existing.csv exists; pass --force'),
    (['simulate', '--output', 'no/such/folder/o.csv'], 'does not exist'),
    (['simulate', '--duration', '10', '--output', '/proc/x.csv'], 'cannot write /proc/x.csv'),
    # demo (validated before any node starts or any file is written)
    (['demo', '--scenario', 'paper-g9', '--output', 'bag'], "unknown scenario 'paper-g9'"),
    (['demo', '--scenario', 'binary.yaml', '--output', 'bag'], 'not UTF-8 text'),
    (['demo', '--scenario', 'wrongtype.yaml', '--output', 'bag'], 'must be a number'),
    (['demo', '--set', 'water_depth=3000', '--output', 'bag'], 'cannot reach the seabed'),
    (['demo', '--set', 'suspended_length=1500', '--output', 'bag'], 'the line length 1500 m'),
    (['demo', '--monitor-rate', '0', '--output', 'bag'], '--monitor-rate 0'),
    (['demo', '--set', 'current_speed=-0.5', '--output', 'bag'], 'must be >= 0'),
    (['demo', '--set', 'buoy_diameter=0', '--output', 'bag'], 'must be > 0'),
    (['demo', '--perturb', 'vessel.q=1', '--output', 'bag'], "--perturb 'vessel.q=1'"),
    (['demo', '--duration', '-1', '--output', 'bag'], '--duration -1'),
    (['demo', '--time-scale', '0', '--output', 'bag'], '--time-scale 0'),
    (['demo', '--output', 'existing.csv'], 'existing.csv exists; pass --force'),
    (['demo', '--output', '/proc/x'], 'cannot create bag directory /proc/x'),
    # report
    (['report', 'no_such_bag'], 'bag no_such_bag does not exist'),
    (['report', 'empty_bag'], 'holds neither metadata.yaml nor an .mcap file'),
    (['report', 'garbage_bag'], 'is not an MCAP file'),
    (['report', 'empty_mcap_bag'], 'is not an MCAP file'),
    (['report', 'bad_metadata_bag'], 'is not a rosbag2 metadata file'),
    (['report', 'missing_file_bag'], 'bag file missing'),
    (['report', 'reported_bag'], 'margin_region.png exists; pass --force'),
    (['report', 'good_bag', '--output', '/proc/r'], '/proc/r'),
    # bench: flags only
    (['bench', '--frobnicate'], 'unrecognized arguments: --frobnicate'),
    (['bench', 'extra'], 'unrecognized arguments: extra'),
    # catastrophe: ranges, depths, scenarios, overrides
    (CATASTROPHE + ['--x', 'buoy_diameter:5'], 'expected NAME:MIN:MAX'),
    (CATASTROPHE + ['--x', 'wind:1:2'], "unknown parameter 'wind'"),
    (CATASTROPHE + ['--x', 'buoy_diameter:7:5'], 'MIN must be below MAX'),
    (CATASTROPHE + ['--y', 'suspended_length:a:b'], 'MIN and MAX must be numbers'),
    (CATASTROPHE + ['--x', 'buoy_diameter:nan:7'], 'MIN and MAX must be finite'),
    (CATASTROPHE + ['--x', 'buoy_diameter:-1:7'], 'diameter = -1: must be > 0'),
    (CATASTROPHE + ['--y', 'suspended_length:600:1600'], 'below 1500 m (line1'),
    (CATASTROPHE + ['--depths', '700,,800'], "'' is not a number"),
    (CATASTROPHE + ['--depths', '700,abc'], "'abc' is not a number"),
    (CATASTROPHE + ['--depths', '-5'], 'each depth must lie in (0, 12000] m'),
    (CATASTROPHE + ['--depths', '0'], 'each depth must lie in (0, 12000] m'),
    (CATASTROPHE + ['--depths', '700,700'], '700 m given twice'),
    (CATASTROPHE + ['--depths', '750,3000'], 'cannot reach the seabed'),
    (CATASTROPHE + ['--scenario', 'malformed.yaml'], 'malformed YAML'),
    (CATASTROPHE + ['--scenario', 'binary.yaml'], 'not UTF-8 text'),
    (CATASTROPHE + ['--scenario', 'missing.yaml'], 'cannot read scenario file'),
    (CATASTROPHE + ['--set', 'current_speed=nan'], 'must be finite'),
    (CATASTROPHE + ['--set', 'current_speed=-1'], 'current.speed = -1: must be >= 0'),
    (CATASTROPHE + ['--set', 'wind=1'], "unknown override key 'wind'"),
    (['catastrophe', '--out', '/proc/z', '--resolution', '2x2', '--workers', '1'],
     'No such file or directory: /proc/z'),
    (CATASTROPHE + ['--sensitivity'], 'unrecognized arguments: --sensitivity'),  # own command
    # sensitivity: everything checked before the output folder is made or a cluster starts
    (SENSITIVITY + ['--x', 'water_depth:700:800'], 'water_depth cannot be an axis'),
    (SENSITIVITY + ['--depths', '750,3000'], 'cannot reach the seabed'),
    (SENSITIVITY + ['--x', 'buoy_diameter:-1:7'], 'diameter = -1: must be > 0'),
    (SENSITIVITY + ['--scenario', 'paper-g9'], "unknown scenario 'paper-g9'"),
    (SENSITIVITY + ['--workers', '0'], '--workers 0: must lie in 1..64'),
    (['sensitivity', '--out', '/proc/s', '--resolution', '2x2', '--workers', '1'],
     'No such file or directory: /proc/s'),
    # moor corner-study: bad numbers, a point or depth the scenarios refuse
    (['corner-study', '--at', '5'], 'comma-separated numbers expected'),
    (['corner-study', '--depths', '800,x'], 'comma-separated numbers expected'),
    (['corner-study', '--depths', '3000'], 'cannot reach the seabed 3000 m'),
    (['corner-study', '--at', '5,-600'], 'distance_from_fairlead = -600: must be > 0'),
    # moor field-eval: a bad model error, an unknown line (nothing written to --output)
    (['field-eval', '--intact', '--model-error', 'hull=0'], 'must be a finite number > 0'),
    (['field-eval', '--fail', 'line9@600', '--output', 'runs.jsonl'], 'line9'),
    (['field-eval', '--intact', '--output', '/proc/x.jsonl'], '/proc/x.jsonl'),
    # moor import / export moordyn and equilibrium --hold-vessel (docs/moordyn.md)
    (['import', 'moordyn', 'binary.yaml', '-o', 'o.yaml'], 'not UTF-8 text'),
    (['import', 'moordyn', '/dev/zero', '-o', 'o.yaml'], '/dev/zero: not a regular file'),
    (['import', 'moordyn', 'nodepth.yaml', '-o', 'o.yaml'], 'no LINES section'),
    (['import', 'moordyn', 'nodepth.yaml', '-o', 'existing.csv'], 'existing.csv exists'),
    (['import', 'orcaflex', 'nodepth.yaml', '-o', 'o.yaml'], 'invalid choice'),
    (['export', 'moordyn', '--damaged', 'line9', '-o', 'x.dat'], "line 'line9'"),
    (['export', 'moordyn', '--damaged', 'a b c', '-o', 'x.dat'], "--damaged 'a b c'"),
    (['export', 'moordyn', '--hold-vessel', '1,2', '-o', 'x.dat'], "--hold-vessel '1,2'"),
    (['export', 'moordyn', '--hold-vessel', '-o', '/proc/x.dat'], 'cannot write /proc/x.dat'),
    (['equilibrium', '--hold-vessel', '--distances'], '--hold-vessel: not with'),
    # no subcommand of that name
    (['teleport'], 'invalid choice'),
    # moor_replay: a missing or corrupt bag
    (['REPLAY', 'no_such_bag'], 'does not exist'),
    (['REPLAY', 'garbage_bag'], 'is not an MCAP file'),
    (['REPLAY', 'bad_metadata_bag'], 'is not a rosbag2 metadata file'),
    (['REPLAY', 'missing_file_bag'], 'bag file missing'),
    (['REPLAY', 'good_bag', '--rate', 'nan'], '--rate must be >= 0'),
]


def _ids():
    return [f'{k:02d}-' + '_'.join(a for a in args if not a.startswith('--')
                                   and a not in CATASTROPHE[1:] + SENSITIVITY[1:])[:40]
            for k, (args, _) in enumerate(CASES)]


def _run_case(folder, args):
    """Run one case in its own copy of the work folder; return (proc, before, after)."""
    before = _snapshot(folder)
    cmd = REPLAY + args[1:] if args[0] == 'REPLAY' else MOOR + args
    env = dict(loopback_environment(), PYTHONPATH=str(REPO))
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=folder,
                          env=env)
    return proc, before, _snapshot(folder)


@pytest.fixture(scope='module')
def outcomes(workdir, tmp_path_factory):
    """Every case, run two at a time (each process is short and mostly start-up)."""
    base = tmp_path_factory.mktemp('cases')
    folders = []
    for k in range(len(CASES)):
        folders.append(base / f'case{k:02d}')
        shutil.copytree(workdir, folders[-1])
    with ThreadPoolExecutor(max_workers=2) as pool:
        return list(pool.map(_run_case, folders, [args for args, _ in CASES]))


def test_the_table_covers_every_subcommand_with_at_least_20_cases():
    from moor_ros.cli.main import COMMANDS
    used = {args[0] for args, _ in CASES}
    assert {name for name, _, _ in COMMANDS} <= used and 'REPLAY' in used
    assert len(CASES) >= 20


def test_every_subcommand_that_writes_has_an_unwritable_output_case():
    writers = {'simulate': '--output', 'demo': '--output', 'report': '--output',
               'catastrophe': '--out', 'sensitivity': '--out', 'field-eval': '--output'}
    for command, option in writers.items():
        assert any(args[0] == command and args[args.index(option) + 1].startswith('/proc/')
                   for args, _ in CASES if option in args), command


@pytest.mark.parametrize('k', range(len(CASES)), ids=_ids())
def test_bad_input_exits_2_with_one_line_and_leaves_no_file(outcomes, k):
    args, needle = CASES[k]
    proc, before, after = outcomes[k]
    prefix = 'moor_replay: error: ' if args[0] == 'REPLAY' else f'moor {args[0]}: error: '
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1, proc.stderr
    assert 'Traceback' not in proc.stderr
    assert lines[0].startswith((prefix, 'moor: error: ')), lines[0]  # argparse: 'moor: '
    assert needle in lines[0]
    assert after == before  # nothing written, nothing changed
    assert MARKER not in after


# --- outputs: atomic, never clobbered --------------------------------------------------------

def test_a_failed_write_leaves_no_half_file_and_keeps_the_old_one(tmp_path):
    out = tmp_path / 'run.csv'

    def rows():
        yield [1.0, 2.0]
        raise KeyboardInterrupt  # Ctrl-C in the middle of writing

    with pytest.raises(KeyboardInterrupt):
        write_csv(out, ['a', 'b'], rows(), force=False)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary
    out.write_text('old\n')
    with pytest.raises(KeyboardInterrupt):
        write_csv(out, ['a', 'b'], rows(), force=True)
    assert out.read_text() == 'old\n' and list(tmp_path.iterdir()) == [out]
    with pytest.raises(OutputError, match='exists; pass --force'):
        write_csv(out, ['a', 'b'], [[1.0, 2.0]], force=False)
    write_csv(out, ['a', 'b'], [[1.0, 2.0]], force=True)
    assert out.read_text() == 'a,b\n1,2\n'
    mask = os.umask(0o022)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask  # an ordinary file, not 0600
    with pytest.raises(OutputError, match='does not exist'):
        write_atomic(tmp_path / 'missing' / 'x.txt', lambda h: h.write('x'), force=True)


def test_report_writes_atomically_and_replaces_only_with_force(workdir, tmp_path):
    bag = tmp_path / 'bag'
    shutil.copytree(workdir / 'good_bag', bag)
    env = dict(loopback_environment(), PYTHONPATH=str(REPO))
    first = subprocess.run(MOOR + ['report', str(bag), '--json'], capture_output=True,
                           text=True, timeout=120, env=env)
    assert first.returncode == 0, first.stderr
    doc = json.loads(first.stdout)
    assert doc['complete'] and doc['messages'] == {'/moor/stability/margin': 400,
                                                   '/moor/stability/region': 400}
    folder = bag / 'report'
    written = _snapshot(folder)
    assert sorted(written) == ['margin_region.png', 'summary.txt']
    again = subprocess.run(MOOR + ['report', str(bag)], capture_output=True, text=True,
                           timeout=120, env=env)
    assert again.returncode == 2 and 'pass --force' in again.stderr
    assert _snapshot(folder) == written
    forced = subprocess.run(MOOR + ['report', str(bag), '--force'], capture_output=True,
                            text=True, timeout=120, env=env)
    assert forced.returncode == 0, forced.stderr
    assert sorted(_snapshot(folder)) == sorted(written)  # replaced, no temporary left


def test_report_of_a_truncated_bag_reads_what_is_readable_and_says_where_it_stopped(
        workdir, tmp_path):
    bag = tmp_path / 'cut_bag'
    shutil.copytree(workdir / 'good_bag', bag)
    mcap = bag / 'good_bag_0.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])
    env = dict(loopback_environment(), PYTHONPATH=str(REPO))
    proc = subprocess.run(MOOR + ['report', str(bag), '--json'], capture_output=True,
                          text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert not doc['complete'] and 'stopped reading' in doc['problem']
    assert 'good_bag_0.mcap at byte' in doc['problem']
    counts = doc['messages']
    assert 0 < counts['/moor/stability/margin'] < 400
    assert abs(counts['/moor/stability/margin'] - counts['/moor/stability/region']) <= 1


# --- scenario loading: a safe loader, nothing written ----------------------------------------

AUDIT = r"""
import json, os, sys
from moor_ros.model.scenario import load, load_raw
from moor_ros.model.system import MooringSystem
MooringSystem(load('paper-g1'))  # import everything lazily imported first
writes = []
def hook(event, args):
    if event == 'open':
        path, mode, flags = args
        if (isinstance(mode, str) and any(c in mode for c in 'wax+')) or (
                isinstance(flags, int) and flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT)):
            writes.append([event, str(path)])
    elif event in ('os.remove', 'os.rename', 'os.mkdir', 'os.rmdir', 'os.truncate',
                   'os.chmod', 'shutil.copyfile', 'shutil.move', 'os.symlink', 'os.link'):
        writes.append([event, str(args[0])])
    elif event in ('subprocess.Popen', 'os.system', 'os.exec', 'os.posix_spawn'):
        writes.append([event, str(args)])
sys.addaudithook(hook)
results = {}
for name in sys.argv[1:]:
    try:
        MooringSystem(load(name, {'buoy_diameter': 6.0, 'water_depth': 760.0}))
        results[name] = 'ok'
    except ValueError as err:
        results[name] = f'{type(err).__name__}: {err}'
print(json.dumps({'writes': writes, 'results': results}))
"""


def test_loading_scenarios_writes_nothing_and_runs_no_python_tag(workdir, tmp_path):
    scenario = tmp_path / 'copy.yaml'
    shutil.copy(SCENARIOS / 'paper-g2.yaml', scenario)
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in tmp_path.iterdir()}
    proc = subprocess.run([sys.executable, '-c', AUDIT, 'paper-g2', str(scenario),
                           str(workdir / 'pytag.yaml'), str(workdir / 'malformed.yaml')],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path,
                          env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc['writes'] == []
    results = doc['results']
    assert results['paper-g2'] == 'ok' and results[str(scenario)] == 'ok'
    assert results[str(workdir / 'pytag.yaml')].startswith('ScenarioError: ')
    assert 'safe loader' in results[str(workdir / 'pytag.yaml')]
    assert 'malformed YAML' in results[str(workdir / 'malformed.yaml')]
    assert not (workdir / MARKER).exists()
    assert {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in tmp_path.iterdir()} == before


def test_python_tags_are_refused_anywhere_in_a_scenario(tmp_path):
    from moor_ros.model.errors import ScenarioError
    tag = f'!!python/object/apply:os.system ["touch {tmp_path / MARKER}"]'
    text = (SCENARIOS / 'paper-g1.yaml').read_text().replace('  depth: 750.0', f'  depth: {tag}')
    path = tmp_path / 'tagged.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError, match='safe loader'):
        load_raw(str(path))
    with pytest.raises(ScenarioError, match='safe loader'):
        load(str(path))
    assert not (tmp_path / MARKER).exists()


def _leaves(data, path=()):
    """Paths of every leaf (and every container) of a nested scenario dictionary."""
    yield path
    items = data.items() if isinstance(data, dict) else (
        enumerate(data) if isinstance(data, list) else ())
    for key, value in items:
        yield from _leaves(value, path + (key,))


ODD_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10 ** 30, 10 ** 30), st.just(10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.lists(st.integers(-5, 5), max_size=4), st.dictionaries(st.text(max_size=3),
                                                              st.integers(), max_size=2))
RAW_G2 = load_raw('paper-g2')
PATHS = list(_leaves(RAW_G2))[1:]


@settings(derandomize=True, database=None, deadline=None, max_examples=150,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(PATHS), ODD_VALUES), min_size=1, max_size=3))
def test_any_field_of_the_wrong_kind_is_a_scenario_error_never_a_crash(edits):
    from moor_ros.model.errors import ModelError
    from moor_ros.model.scenario import parse
    from moor_ros.model.system import MooringSystem
    raw = copy.deepcopy(RAW_G2)
    for path, value in edits:
        target = raw
        try:
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed this branch
    try:
        MooringSystem(parse(raw))
    except ModelError as err:
        assert str(err) and '\n' not in str(err).strip()
