# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Sweeps on Dask distributed: the same catastrophe sets, bit for bit, everywhere.

In process, on the default LocalCluster and on a separately started `dask scheduler` +
`dask worker` on 127.0.0.1; a worker killed mid-sweep; a task that raises; the cluster options;
nothing listens beyond loopback.

Two small sets: paper-g1 at 750 m (an open static boundary: both traces run) and paper-g2 at
700 m over buoy diameter x current speed (a closed Hopf island: the speculative backward trace
is started and dropped), 352 equilibria and eigen-analyses in all.
"""

import json
import logging
import os
from pathlib import Path
import pickle
import signal
import subprocess
import sys
import time

import dask
from moor_ros.model import scenario
from moor_ros.model.catastrophe.plane import Axis, PlaneSpec
from moor_ros.tools.catastrophe_run import run_sets
from moor_ros.tools.sweep import (choose_cluster, machine_workers, ONE_BLAS_THREAD,
                                  SCHEDULER_VARIABLE, sweep_client, SweepError)
import psutil
import pytest

REPO = Path(__file__).resolve().parents[1]
DASK = [sys.executable, '-m', 'dask']
LOOPBACK = '127.0.0.1'
START_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 20.0

pytestmark = [pytest.mark.timeout(300), pytest.mark.xdist_group('sweep')]  # conftest.py


@pytest.fixture(scope='module')
def specs():
    g1 = PlaneSpec('paper-g1', scenario.load_raw('paper-g1'), 750.0,
                   Axis('buoy_diameter', 5.0, 7.0, 5), Axis('suspended_length', 600.0, 750.0, 4))
    island = PlaneSpec('paper-g2', scenario.load_raw('paper-g2'), 700.0,
                       Axis('buoy_diameter', 5.0, 7.0, 5), Axis('current_speed', 1.5, 3.0, 4))
    return [g1, island]


@pytest.fixture(scope='module')
def reference(specs, tmp_path_factory):
    """Return the sets by the plain in-process loop, in a fresh interpreter.

    The loop is :func:`compute_set`, no Dask, with one BLAS thread like the workers (this
    process's BLAS may have more, which only makes it slower: the bits are the same).
    """
    path = tmp_path_factory.mktemp('reference') / 'sets.pickle'
    code = ('import pickle, sys\n'
            'from moor_ros.model.catastrophe.plan import compute_set\n'
            'specs = pickle.loads(sys.stdin.buffer.read())\n'
            f'open({str(path)!r}, "wb").write(pickle.dumps([compute_set(s) for s in specs]))\n')
    env = dict(os.environ, PYTHONPATH=str(REPO), **ONE_BLAS_THREAD)
    subprocess.run([sys.executable, '-c', code], input=pickle.dumps(specs), env=env,
                   check=True, timeout=240)
    return pickle.loads(path.read_bytes())


@pytest.fixture(scope='module')
def local():
    with sweep_client(2) as client:
        yield client


def _hex(value):
    return complex(value).real.hex() + complex(value).imag.hex()


def digest(result) -> list:
    """Everything a set holds, as exact values (floats in hex, arrays as bytes)."""
    out = [result.evaluations, result.restarts,
           sorted((k, v.hex()) for k, v in result.fractions.items())]
    for row in result.grid:
        for p in row:
            out.append((p.s.hex(), p.t.hex(), p.converged, p.restarted, p.state.tobytes(),
                        p.region, p.unstable_real, p.unstable_pairs,
                        None if p.eigenvalues is None else p.eigenvalues.tobytes())
                       + tuple(_hex(getattr(p, k)) for k in ('margin', 'static_margin',
                                                             'dynamic_margin', 'static_test',
                                                             'hopf_test')))
    for p in result.seeds:
        out.append((p.s.hex(), p.t.hex(), p.kind, _hex(p.eigenvalue), p.state.tobytes(), p.edge))
    for c in result.curves:
        out.append((c.kind, c.points.tobytes(), c.scaled.tobytes(), c.closed, c.ends))
    return out


def _sweep(client, specs, progress=None):
    finished = []
    results, interrupted = run_sets(specs, client, lambda k, r: finished.append(k), progress)
    assert not interrupted and sorted(finished) == list(range(len(specs)))
    return results


def test_the_sets_cover_both_kinds_of_trace(reference):
    g1, island = reference
    assert [(c.kind, c.closed) for c in g1.curves] == [('static', False)]
    assert [(c.kind, c.closed) for c in island.curves] == [('dynamic', True)]
    assert g1.evaluations + island.evaluations == 352


def test_the_default_local_cluster_gives_the_in_process_sets_bit_for_bit(specs, reference,
                                                                         local):
    results = _sweep(local, specs)
    for got, want in zip(results, reference):
        assert digest(got) == digest(want)
    assert list(local.nthreads().values()) == [1, 1]  # one thread per worker process
    assert set(local.run(os.getenv, 'OPENBLAS_NUM_THREADS').values()) == {'1'}
    assert set(local.run(dask.config.get, 'distributed.worker.profile.enabled').values()) == {
        False}
    _assert_loopback_only(local, [os.getpid()] + list(local.run(os.getpid).values()))


def _assert_loopback_only(client, pids):
    """Assert that the cluster's processes listen on 127.0.0.1 only.

    The scheduler, every nanny and worker listen on 127.0.0.1 and nothing else does in the
    worker processes (psutil, as `ss -tlnp` shows it).
    """
    info = client.scheduler_info()
    addresses = [info['address']] + [w['nanny'] for w in info['workers'].values()
                                     if w.get('nanny')] + list(info['workers'])
    assert all(a.startswith(f'tcp://{LOOPBACK}:') for a in addresses), addresses
    listening = [c.laddr.ip for pid in pids
                 for c in psutil.Process(pid).net_connections(kind='inet')
                 if c.status == psutil.CONN_LISTEN]
    assert listening and set(listening) == {LOOPBACK}


def _inject(local, error):
    """Make the workers' model raise ``error`` at D_B = 6 m, l_w2 = 650 m (plane system)."""
    patch = ('import moor_ros.model.catastrophe.plane as c\n'
             'from moor_ros.model.errors import LineSolveError\n'
             'c._system = c.PlaneSpec.system\n'
             'def system(self, s, t):\n'
             '    if abs(s - 0.5) < 1e-12 and abs(t - 1.0 / 3.0) < 1e-12:\n'
             f'        raise {error}\n'
             '    return c._system(self, s, t)\n'
             'c.PlaneSpec.system = system\n')
    local.run(exec, patch, {})


def _restore(local):
    local.run(exec, 'import moor_ros.model.catastrophe.plane as c\n'
                    'c.PlaneSpec.system = c._system\n', {})


def test_a_task_that_raises_is_one_line_naming_the_grid_point(specs, local):
    """A bug (not a model failure) in a task ends the sweep with one line naming the point."""
    _inject(local, 'RuntimeError("injected\\nfault")')
    try:
        with pytest.raises(SweepError) as caught:
            run_sets(specs[:1], local, lambda k, r: None)
    finally:
        _restore(local)
    text = str(caught.value)
    assert '\n' not in text
    assert text == ('paper-g1 750 m, grid row 1 (suspended_length = 650 m): failed at '
                    'buoy_diameter = 6 m, suspended_length = 650 m: RuntimeError: injected fault')
    assert _sweep(local, specs[:1])[0].evaluations == 88  # the cluster is fine afterwards


def test_a_model_failure_at_one_point_is_that_points_result_on_the_cluster(specs, local):
    """A LineSolveError at one grid point: the set completes, that point region none."""
    _inject(local, 'LineSolveError("line1 segment 2: injected")')
    try:
        results, interrupted = run_sets(specs[:1], local, lambda k, r: None)
    finally:
        _restore(local)
    (result,) = results
    assert not interrupted
    failures = result.failures()
    assert failures == [(6.0, 650.0, 'line1 segment 2: injected')]
    assert result.regions()[1, 2] == 'none'
    assert sum(p.region == 'none' for row in result.grid for p in row) == 1


def _wait_for(predicate, what, timeout=START_TIMEOUT_S):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    raise AssertionError(f'{what}: not within {timeout:g} s')


def _stop(procs):
    """Stop processes by PID (SIGTERM, then SIGKILL), their children with them."""
    family = []
    for proc in procs:
        try:
            family += psutil.Process(proc.pid).children(recursive=True)
        except psutil.NoSuchProcess:
            pass
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(STOP_TIMEOUT_S)
    _, alive = psutil.wait_procs(family, timeout=STOP_TIMEOUT_S)
    for child in alive:
        child.kill()
    assert not alive, f'left running: {[c.pid for c in alive]}'


@pytest.fixture(scope='module')
def external(tmp_path_factory):
    """Start `dask scheduler` and `dask worker` on 127.0.0.1; stop them by PID.

    Two worker processes of one thread.
    """
    folder = tmp_path_factory.mktemp('cluster')
    env = dict(os.environ, PYTHONPATH=str(REPO))
    env.pop(SCHEDULER_VARIABLE, None)
    file = folder / 'scheduler.json'
    # --no-dashboard leaves Dask's health/metrics HTTP endpoint on all interfaces unless it is
    # given an address too
    http = ['--no-dashboard', '--dashboard-address', f'{LOOPBACK}:0']
    procs = [subprocess.Popen(DASK + ['scheduler', '--host', LOOPBACK, '--port', '0'] + http
                              + ['--scheduler-file', str(file)],
                              cwd=folder, env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        _wait_for(lambda: file.exists() and file.stat().st_size > 0, 'scheduler file')
        address = json.loads(file.read_text())['address']
        procs.append(subprocess.Popen(DASK + ['worker', address, '--host', LOOPBACK] + http
                                      + ['--nworkers', '2', '--nthreads', '1',
                                         '--local-directory', str(folder)],
                                      cwd=folder, env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        with sweep_client(scheduler=address) as client:
            _wait_for(lambda: len(client.nthreads()) == 2, 'two workers')
            yield client, procs
    finally:
        _stop(list(reversed(procs)))


def test_a_separately_started_cluster_gives_the_in_process_sets_bit_for_bit(specs, reference,
                                                                            external, local):
    client, procs = external
    results = _sweep(client, specs)
    for got, want in zip(results, reference):
        assert digest(got) == digest(want)
    # the local cluster still works beside it (each sweep waits on its own client)
    assert digest(_sweep(local, specs[:1])[0]) == digest(reference[0])
    _assert_loopback_only(client, [p.pid for p in procs] + list(client.run(os.getpid).values()))


class _KillOnce:
    """A progress bar that kills a busy worker once the first set is finished.

    It kills, by PID, a worker busy with a task of the unfinished set.
    """

    def __init__(self, client):
        self.client = client
        self.pids = client.run(os.getpid)
        self.killed = None

    def update(self, fraction, sets_done, evaluations, force=False):
        if self.killed is not None or sets_done < 1 or fraction >= 1.0:
            return
        deadline = time.monotonic() + 5.0  # a task just submitted may not be assigned yet
        while time.monotonic() < deadline:
            busy = [address for address, keys in self.client.processing().items() if keys]
            if busy:
                self.killed = self.pids[busy[0]]
                os.kill(self.killed, signal.SIGKILL)
                return
            time.sleep(0.02)


def test_a_worker_killed_mid_sweep_changes_nothing(specs, reference, external):
    client, _ = external
    killer = _KillOnce(client)
    results = _sweep(client, specs, killer)
    assert killer.killed is not None  # a busy worker was killed before the sweep ended
    assert not psutil.pid_exists(killer.killed) or \
        psutil.Process(killer.killed).status() == psutil.STATUS_ZOMBIE
    for got, want in zip(results, reference):
        assert digest(got) == digest(want)
    _wait_for(lambda: len(client.nthreads()) == 2, 'the worker restarted by its nanny')


def test_cluster_options_are_checked_before_anything_starts():
    assert choose_cluster(None, None, {}) == (min(machine_workers(), 64), None)
    assert choose_cluster(3, None, {}) == (3, None)
    assert choose_cluster(None, 'tcp://10.0.0.5:8786', {}) == (None, 'tcp://10.0.0.5:8786')
    assert choose_cluster(None, None, {SCHEDULER_VARIABLE: '10.0.0.5:8786'}) == (
        None, 'tcp://10.0.0.5:8786')
    assert choose_cluster(None, 'tls://[::1]:8786', {SCHEDULER_VARIABLE: 'x:1'}) == (
        None, 'tls://[::1]:8786')
    for workers, scheduler, environ, message in (
            (0, None, {}, 'must lie in 1..64'), (65, None, {}, 'must lie in 1..64'),
            (None, 'tcp://10.0.0.5', {}, 'expected PROTOCOL://HOST:PORT'),
            (None, 'http://h:1', {}, 'expected PROTOCOL://HOST:PORT'),
            (None, None, {SCHEDULER_VARIABLE: 'nope'}, f"{SCHEDULER_VARIABLE} 'nope'"),
            (2, 'tcp://h:1', {}, '--workers sizes the local cluster'),
            (2, None, {SCHEDULER_VARIABLE: 'h:1'}, SCHEDULER_VARIABLE)):
        with pytest.raises(SweepError, match=message):
            choose_cluster(workers, scheduler, environ)


def test_the_local_clusters_own_log_prints_no_traceback():
    """Check that the local cluster's own log prints no traceback.

    On Ctrl-C a worker's heartbeat can meet the stopped scheduler, and Dask logs that as an
    ERROR with a traceback. Dask's loggers and the event loop's (tornado, asyncio) are silenced
    below CRITICAL in the workers and, while the cluster runs, in the client's process; a
    CRITICAL record still shows (the check sees the workers' stderr).
    """
    code = ('import logging\n'
            'from moor_ros.tools.sweep import sweep_client\n'
            'def log(level, name="distributed.worker"):\n'
            '    try:\n'
            '        raise OSError("stream closed")\n'
            '    except OSError:\n'
            '        logging.getLogger(name).log(level, "heartbeat %s", level, exc_info=True)\n'
            'with sweep_client(1) as client:\n'
            '    for name in ("distributed.worker", "tornado.application", "asyncio"):\n'
            '        client.run(log, logging.ERROR, name)\n'
            '        log(logging.ERROR, name)\n'
            '    client.run(log, logging.CRITICAL)\n'
            'log(logging.ERROR, "asyncio")\n')  # the client's own levels are back afterwards
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert f'heartbeat {logging.CRITICAL}' in done.stderr  # the worker's stderr is seen
    assert done.stderr.count(f'heartbeat {logging.ERROR}') == 1  # the one after the cluster
    assert done.stderr.count('Traceback') == 2  # of that one and of the CRITICAL record
