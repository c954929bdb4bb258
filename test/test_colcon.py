# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""colcon builds moor_ros as ``ros.ament_python``, installs its executables and tests it.

The test copies the package into a temporary workspace (``<tmp>/src/moor_ros``) and runs the
colcon that sits beside this interpreter (installed by the ``test`` extra), so the build uses
the same Python, with rclpy and the rest, as this test run.

``colcon test`` runs this suite again, this module included. colcon sets ``COLCON=1`` in the
environment of everything it starts, and this test also passes its own marker,
``MOOR_ROS_IN_COLCON=1``, to the colcon it starts; when either is set, the module steps aside
(is skipped) instead of building a workspace inside a workspace.
"""

import configparser
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import sysconfig
import xml.etree.ElementTree as ElementTree

import pytest

PACKAGE = 'moor_ros'
REPO = Path(__file__).resolve().parents[1]
MARKER = 'MOOR_ROS_IN_COLCON'
# The nested `colcon test` runs these modules only (``-k``; the names end in .py so that a test
# function named like a module is not picked up elsewhere) and the tests named in INNER_TESTS:
# it shows that the suite is collected and passes in the workspace, with the installed
# simulator, monitor, recorder and replay nodes started (test_estimate_live, test_recorder's
# and test_replay's cases below). Every other module, the long ones and the lint tests among
# them, is left to the outer run, which runs them all anyway: a second run of nearly all of
# them here took about 6 minutes of one CI core.
INNER_MODULES = (
    'test_colcon', 'test_bag_internals', 'test_buoy_naming', 'test_catenary',
    'test_condition_spelling', 'test_current_path', 'test_dds_loopback', 'test_docs',
    'test_equilibrium', 'test_errors', 'test_estimate', 'test_estimate_live',
    'test_foxglove_layout', 'test_hull', 'test_hull_models', 'test_layouts', 'test_parameters',
    'test_registries', 'test_scenario', 'test_schema')
INNER_TESTS = {'test_signal_finishes_bag': 'test_recorder',
               'test_every_message_republished_with_clock': 'test_replay'}
INNER_SELECTED = ' or '.join([f'{m}.py' for m in INNER_MODULES] + list(INNER_TESTS))
EXECUTABLES = {
    'moor_simulator': 'moor_ros.ros.simulator_node:main',
    'moor_monitor': 'moor_ros.ros.monitor_node:main',
    'moor_recorder': 'moor_ros.ros.recorder:main',
    'moor_replay': 'moor_ros.ros.replay:main',
}
PACKAGE_DATA = ('model/scenarios/*.yaml', 'config/*.xml')
# Top-level entries of a checkout that are not part of the package source.
NOT_SOURCE = ('build', 'install', 'log', 'moor_run', 'venv')

LIST_TIMEOUT = 120
BUILD_TIMEOUT = 600
TEST_TIMEOUT = 1200
SHORT_TIMEOUT = 120

IN_COLCON = bool(os.environ.get(MARKER) or os.environ.get('COLCON'))

pytestmark = [
    pytest.mark.skipif(
        IN_COLCON,
        reason='already running inside colcon (COLCON or MOOR_ROS_IN_COLCON is set): '
        'building and testing a workspace here would recurse',
    ),
    pytest.mark.timeout(BUILD_TIMEOUT * 2 + TEST_TIMEOUT + 10 * SHORT_TIMEOUT),
    pytest.mark.xdist_group('colcon'),  # one worker builds the workspace, once; see conftest
]


def _colcon():
    colcon = Path(sysconfig.get_path('scripts')) / 'colcon'
    if not colcon.is_file():
        pytest.fail(
            f'colcon is not installed beside {sys.executable} ({colcon} is missing); '
            "install the test extra: pip install -e '.[test]'"
        )
    return str(colcon)


def _run(cmd, cwd, env, timeout):
    """Run ``cmd`` in its own process group; kill the whole group if it overruns."""
    proc = subprocess.Popen(
        cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True,
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        pytest.fail(f'{cmd} timed out after {timeout} s; output tail:\n{out[-4000:]}')
    return subprocess.CompletedProcess(cmd, proc.returncode, out, None)


def _check(result):
    assert result.returncode == 0, (
        f'{result.args} exited with {result.returncode}; output tail:\n{result.stdout[-4000:]}'
    )
    return result


def _source_files():
    """Yield the package's source files, relative to the repository root."""
    try:
        listed = subprocess.run(
            ['git', '-C', str(REPO), 'ls-files', '-z', '--cached', '--others',
             '--exclude-standard'],
            capture_output=True, check=True, timeout=SHORT_TIMEOUT,
        ).stdout.decode()
    except (OSError, subprocess.SubprocessError):
        listed = None
    if listed:
        for name in sorted(set(filter(None, listed.split('\0')))):
            if (REPO / name).is_file():
                yield Path(name)
        return
    # Not a git checkout: walk the tree, leaving out build products, caches and venvs.
    for root, dirs, files in os.walk(REPO):
        here = Path(root)
        dirs[:] = [
            d for d in dirs
            if d != '__pycache__' and not d.endswith('.egg-info')
            and not (here == REPO and (d.startswith('.') or d in NOT_SOURCE))
        ]
        for name in files:
            yield (here / name).relative_to(REPO)


def _copy_package(destination):
    for relative in _source_files():
        target = destination / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / relative, target)


def _install_env(env, install):
    """Return the environment ``. install/setup.bash`` gives, without needing bash."""
    env = dict(env)
    site = next((install / PACKAGE / 'lib').glob('python3*/site-packages'))
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(site), env.get('PYTHONPATH')]))
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        filter(None, [str(install / PACKAGE), env.get('AMENT_PREFIX_PATH')])
    )
    return env


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build a colcon workspace holding a copy of this package, with the default options."""
    root = tmp_path_factory.mktemp('colcon_ws')
    _copy_package(root / 'src' / PACKAGE)
    # Neither an outer colcon's variables nor an xdist worker's reach the (serial) inner run.
    env = {k: v for k, v in os.environ.items() if not k.startswith(('COLCON', 'PYTEST_XDIST_'))}
    # Keep the user's ~/.colcon defaults (for example symlink-install) out of the test.
    env['COLCON_HOME'] = str(tmp_path_factory.mktemp('colcon_home'))
    env[MARKER] = '1'
    colcon = _colcon()
    listed = _check(_run([colcon, 'list'], root, env, LIST_TIMEOUT)).stdout
    _check(_run([colcon, 'build'], root, env, BUILD_TIMEOUT))
    return {'root': root, 'env': env, 'colcon': colcon, 'list': listed,
            'install': root / 'install'}


def test_colcon_identifies_ros_ament_python(workspace):
    assert re.search(
        rf'^{PACKAGE}\s+src/{PACKAGE}\s+\(ros\.ament_python\)\s*$', workspace['list'], re.M
    ), f"colcon list did not report {PACKAGE} as ros.ament_python:\n{workspace['list']}"


def test_executables_installed_where_ros2_run_looks(workspace):
    lib = workspace['install'] / PACKAGE / 'lib' / PACKAGE
    for name in [*EXECUTABLES, 'moor']:
        exe = lib / name
        assert exe.is_file(), f'{exe} missing; is script_dir set in setup.cfg?'
        assert os.access(exe, os.X_OK), f'{exe} is not executable'
        head = exe.read_text().splitlines()[:3]
        assert head and head[0].startswith('#!'), head
        # The wrapper must run the interpreter that has rclpy, i.e. this one's environment.
        assert str(Path(sys.executable).parent) in '\n'.join(head), head


def test_entry_points_name_the_node_mains(workspace):
    site = next((workspace['install'] / PACKAGE / 'lib').glob('python3*/site-packages'))
    (entry_points,) = site.glob(f'{PACKAGE}*.egg-info/entry_points.txt')
    parser = configparser.ConfigParser()
    parser.read(entry_points)
    scripts = {k: v.replace(' ', '') for k, v in parser['console_scripts'].items()}
    for name, target in dict(EXECUTABLES, moor='moor_ros.cli.main:main').items():
        assert scripts.get(name) == target, f'{name}: {scripts.get(name)!r} != {target!r}'


def test_entry_points_load_from_install_space(workspace):
    code = (
        'import importlib, sys\n'
        'for spec in sys.argv[1:]:\n'
        '    module, _, attr = spec.partition(":")\n'
        '    mod = importlib.import_module(module)\n'
        '    assert callable(getattr(mod, attr)), spec\n'
        '    print("module-file", mod.__file__)\n'
    )
    env = _install_env(workspace['env'], workspace['install'])
    result = _check(_run(
        [sys.executable, '-c', code, *EXECUTABLES.values()], workspace['root'], env,
        SHORT_TIMEOUT,
    ))
    files = [line.split(' ', 1)[1] for line in result.stdout.splitlines()
             if line.startswith('module-file ')]
    assert len(files) == len(EXECUTABLES), result.stdout
    for name in files:
        assert Path(name).is_relative_to(workspace['install']), name


def test_share_space_and_package_data(workspace):
    prefix = workspace['install'] / PACKAGE
    assert (prefix / 'share' / PACKAGE / 'package.xml').is_file()
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE
    assert marker.is_file(), f'ament index marker {marker} missing'
    installed = next((prefix / 'lib').glob(f'python3*/site-packages/{PACKAGE}'))
    for pattern in PACKAGE_DATA:
        source = sorted(p.name for p in (REPO / PACKAGE).glob(pattern))
        assert source, f'no {pattern} in the source tree'
        assert sorted(p.name for p in installed.glob(pattern)) == source, pattern


def test_moor_runs_after_sourcing_setup_bash(workspace):
    """``. install/setup.bash`` works without a ROS installation and selects the install."""
    bash = shutil.which('bash')
    if bash is None:
        pytest.skip('bash is not available')
    script = (
        '. install/setup.bash && install/moor_ros/lib/moor_ros/moor --help >/dev/null'
        ' && install/moor_ros/lib/moor_ros/moor sensitivity --help >/dev/null'
        ' && "$0" -c "import moor_ros.bench.run, moor_ros; print(moor_ros.__file__)"'
    )
    result = _check(_run(
        [bash, '-c', script, sys.executable], workspace['root'], workspace['env'],
        SHORT_TIMEOUT,
    ))
    location = Path(result.stdout.strip().splitlines()[-1])
    assert location.is_relative_to(workspace['install'] / PACKAGE), location


def test_symlink_install_builds_too(workspace):
    root, env, colcon = workspace['root'], workspace['env'], workspace['colcon']
    _check(_run(
        [colcon, 'build', '--symlink-install', '--build-base', 'build_symlink',
         '--install-base', 'install_symlink'],
        root, env, BUILD_TIMEOUT,
    ))
    install = root / 'install_symlink'
    for name in EXECUTABLES:
        assert os.access(install / PACKAGE / 'lib' / PACKAGE / name, os.X_OK), name
    assert (install / PACKAGE / 'share' / PACKAGE / 'package.xml').is_file()
    env = dict(env)
    env['PYTHONPATH'] = os.pathsep.join(
        filter(None, [str(root / 'build_symlink' / PACKAGE), env.get('PYTHONPATH')])
    )
    _check(_run(
        [str(install / PACKAGE / 'lib' / PACKAGE / 'moor'), '--help'], root, env,
        SHORT_TIMEOUT,
    ))


def test_colcon_test_runs_the_suite_and_passes(workspace):
    root, env, colcon = workspace['root'], workspace['env'], workspace['colcon']
    # -x: the outer run has already reported every failure; stop the inner one at the first.
    # INNER_SELECTED only: the other modules are left to the outer run, so that CI stays
    # within its time budget; a plain `colcon test` runs everything.
    tested = _run(
        [colcon, 'test', '--return-code-on-test-failure', '--event-handlers',
         'console_cohesion+', '--pytest-args', '-x', '-q', '-k', INNER_SELECTED],
        root, env, TEST_TIMEOUT,
    )
    results = _run(
        [colcon, 'test-result', '--all', '--verbose'], root, env, SHORT_TIMEOUT
    ).stdout
    assert tested.returncode == 0, (
        f'colcon test failed ({tested.returncode}):\n{tested.stdout[-6000:]}\n{results}'
    )
    summary = re.search(
        r'Summary: (\d+) tests?, (\d+) errors?, (\d+) failures?, (\d+) skipped', results
    )
    assert summary, results
    total, errors, failures, _ = map(int, summary.groups())
    assert (errors, failures) == (0, 0), results
    assert total > 0, results
    # The copy of this module saw the marker and stepped aside instead of recursing.
    junit = ElementTree.parse(root / 'build' / PACKAGE / 'pytest.xml')
    mine = [c for c in junit.iter('testcase') if 'test_colcon' in c.get('classname', '')]
    assert mine, 'test_colcon.py was not collected by colcon test'
    assert all(c.find('skipped') is not None for c in mine), 'test_colcon.py did not step aside'
    ran = {c.get('classname', '').split('.')[-1] for c in junit.iter('testcase')
           if c.find('skipped') is None}
    assert ran == set(INNER_MODULES) - {'test_colcon'} | set(INNER_TESTS.values()), ran


def test_the_nested_run_selects_existing_modules_and_tests():
    for name in INNER_MODULES:
        assert (REPO / 'test' / f'{name}.py').is_file(), name
    for test, module in INNER_TESTS.items():  # defined there, and nowhere else
        assert [p.stem for p in (REPO / 'test').glob('*.py')
                if f'def {test}(' in p.read_text()] == [module], test
